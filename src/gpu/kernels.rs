//! The compute kernels: their WGSL sources, entry points and bind slots, named in one place.
//!
//! All kernels share one bind group (`shaders/shared/bindings.wgsl`); the slot numbers are
//! the `Binding` enum below. The module is the concatenation of the shared files and one
//! file per stage (WGSL has no includes).

/// Bind slots of group 0 (mirror of shaders/shared/bindings.wgsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Binding {
    Params = 0,
    Pos = 1,
    Vel = 2,
    Omega = 3,
    Force = 4,
    Torque = 5,
    Props = 6,
    Flags = 7,
    Temp = 8,
    SlotsOld = 9,
    SlotsNew = 10,
    WallSlots = 11,
    CellCount = 12,
    CellStart = 13,
    Sorted = 14,
    Pairs = 15,
    Walls = 16,
    Scalars = 17,
    Status = 18,
    PosFrac = 19,
    Nbr = 20,
    RefPos = 21,
    Heaps = 22,
    Scattered = 23,
}

impl Binding {
    pub const ALL: [Binding; 24] = [
        Binding::Params,
        Binding::Pos,
        Binding::Vel,
        Binding::Omega,
        Binding::Force,
        Binding::Torque,
        Binding::Props,
        Binding::Flags,
        Binding::Temp,
        Binding::SlotsOld,
        Binding::SlotsNew,
        Binding::WallSlots,
        Binding::CellCount,
        Binding::CellStart,
        Binding::Sorted,
        Binding::Pairs,
        Binding::Walls,
        Binding::Scalars,
        Binding::Status,
        Binding::PosFrac,
        Binding::Nbr,
        Binding::RefPos,
        Binding::Heaps,
        Binding::Scattered,
    ];
}

/// The shared struct definitions (tests/layout.rs parses this alone).
pub const LAYOUT_WGSL: &str = include_str!("../../shaders/shared/layout.wgsl");
pub const BINDINGS_WGSL: &str = include_str!("../../shaders/shared/bindings.wgsl");

/// One file per stage, in the order they are concatenated.
pub const STAGES: [(&str, &str); 4] = [
    ("grid.wgsl", include_str!("../../shaders/grid.wgsl")),
    (
        "integrate.wgsl",
        include_str!("../../shaders/integrate.wgsl"),
    ),
    ("forces.wgsl", include_str!("../../shaders/forces.wgsl")),
    ("reduce.wgsl", include_str!("../../shaders/reduce.wgsl")),
];

/// Entry points, with the workgroup size each declares.
pub const ENTRY_POINTS: [(&str, u32); 9] = [
    ("kick_drift", 64),
    ("count_cells", 64),
    ("scan_cells", 256),
    ("scatter", 64),
    ("sort_cells", 64),
    ("build_list", 64),
    ("forces", 64),
    ("kick_heat", 64),
    ("reduce", 256),
];

/// The compute kernels, in the order of `ENTRY_POINTS` (the pipelines' order too).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    KickDrift,
    CountCells,
    ScanCells,
    Scatter,
    SortCells,
    BuildList,
    Forces,
    KickHeat,
    Reduce,
}

impl Kernel {
    pub const ALL: [Kernel; 9] = [
        Kernel::KickDrift,
        Kernel::CountCells,
        Kernel::ScanCells,
        Kernel::Scatter,
        Kernel::SortCells,
        Kernel::BuildList,
        Kernel::Forces,
        Kernel::KickHeat,
        Kernel::Reduce,
    ];

    /// The WGSL entry point.
    pub fn name(self) -> &'static str {
        ENTRY_POINTS[self as usize].0
    }

    /// Threads per workgroup, as the WGSL declares.
    pub fn workgroup_size(self) -> u32 {
        ENTRY_POINTS[self as usize].1
    }
}

/// The reorder module (its own bindings; with the shared structs).
pub const REORDER_WGSL: &str = include_str!("../../shaders/reorder.wgsl");

/// Bind slots of the reorder module.
pub mod reorder_binding {
    pub const PARAMS: u32 = 0;
    pub const PERM: u32 = 1;
    pub const SRC: u32 = 2;
    pub const DST: u32 = 3;
}

pub fn reorder_source() -> String {
    format!("{LAYOUT_WGSL}{REORDER_WGSL}")
}

/// The whole compute module source.
pub fn compute_source() -> String {
    let mut s = String::new();
    s += LAYOUT_WGSL;
    s += BINDINGS_WGSL;
    for (_, src) in STAGES {
        s += src;
    }
    s
}

/// Workgroups to cover `items` with `size` threads each.
pub fn groups(items: u32, size: u32) -> u32 {
    items.div_ceil(size).max(1)
}
