//! CPU-only checks of the GPU code: every shared struct has the same size and field offsets
//! in WGSL (parsed by naga) as in Rust, and the whole compute module (every kernel) passes
//! naga's validation, and so do the render modules and the render uniform.

use std::mem::{offset_of, size_of};

use repose::gpu::kernels;
use repose::gpu::layout::*;
use repose::render::renderer as render;

fn parse(src: &str) -> naga::Module {
    naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)))
}

/// (size, [(field, offset)]) of a WGSL struct.
fn wgsl_struct(m: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(m.to_ctx()).unwrap();
    for (h, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                assert_eq!(layouter[h].size, *span);
                return (
                    *span,
                    members
                        .iter()
                        .map(|mb| (mb.name.clone().unwrap(), mb.offset))
                        .collect(),
                );
            }
        }
    }
    panic!("struct {name} not in shaders/shared/layout.wgsl");
}

macro_rules! check {
    ($m:expr, $t:ty, [$($f:ident),* $(,)?]) => {{
        let (size, fields) = wgsl_struct($m, stringify!($t));
        assert_eq!(size as usize, size_of::<$t>(), "size of {}", stringify!($t));
        let rust: Vec<(String, u32)> = vec![$((stringify!($f).to_string(), offset_of!($t, $f) as u32)),*];
        assert_eq!(fields, rust, "fields and offsets of {}", stringify!($t));
    }};
}

#[test]
fn shared_structs_match_rust_layout() {
    let m = parse(kernels::LAYOUT_WGSL);
    check!(
        &m,
        Params,
        [
            n,
            n_walls,
            n_materials,
            flags,
            dt,
            unit_m,
            inv_unit,
            heat_area,
            gravity,
            grid_origin,
            grid_dims,
            cell_and_removal,
            n_heaps,
            pad0,
            pad1,
            pad2
        ]
    );
    check!(
        &m,
        PairGpu,
        [
            e_star,
            g_star,
            beta,
            mu_s,
            mu_r,
            eta_r,
            k_heat,
            area_correction,
            shear_damping_ratio,
            pad0,
            pad1,
            pad2
        ]
    );
    check!(
        &m,
        Props,
        [
            radius,
            mass,
            inertia,
            material,
            heat_capacity,
            id,
            heap,
            pad1
        ]
    );
    check!(&m, HeapGpu, [frozen, wall_base, pair_base, pad0]);
    check!(&m, Slot, [xi, partner, mk, normal_n]);
    check!(
        &m,
        WallGpu,
        [kind, material, flags, spin_up_s, point, normal, dims]
    );
    check!(
        &m,
        Scalars,
        [
            ke_trans,
            ke_rot,
            max_overlap_ratio,
            active_count,
            status,
            max_contacts,
            too_fast_speed,
            pad1
        ]
    );
}

#[test]
fn shared_constants_match_rust() {
    let m = parse(kernels::LAYOUT_WGSL);
    let get = |name: &str| -> u32 {
        let (_, c) = m
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("const {name}"));
        match m.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref e => panic!("{name}: {e:?}"),
        }
    };
    for (name, v) in [
        ("FLAG_ROLLING", FLAG_ROLLING),
        ("FLAG_HEAT", FLAG_HEAT),
        ("FLAG_CLAMP", FLAG_CLAMP),
        ("P_ACTIVE", P_ACTIVE),
        ("P_FIXED", P_FIXED),
        ("WALL_DISK", WALL_DISK),
        ("WALL_CYLINDER", WALL_CYLINDER),
        ("WALL_PLANE", WALL_PLANE),
        ("WALL_DRUM", WALL_DRUM),
        ("W_ACTIVE", W_ACTIVE),
        ("W_FIXED_T", W_FIXED_T),
        ("W_LIFTING", W_LIFTING),
        ("W_SPINNING", W_SPINNING),
        ("K_SLOTS", K_SLOTS),
        ("NB_SLOTS", NB_SLOTS),
        ("STATUS_NB_OVERFLOW", STATUS_NB_OVERFLOW),
        ("STATUS_OVERFLOW", STATUS_OVERFLOW),
        ("STATUS_NONFINITE", STATUS_NONFINITE),
        ("STATUS_TOO_FAST", STATUS_TOO_FAST),
    ] {
        assert_eq!(get(name), v, "{name}");
    }
}

/// Parse and validate a module with naga (every check on), panicking with its diagnostics.
fn validated(src: &str) -> naga::Module {
    let m = parse(src);
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&m)
    .unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    m
}

/// Every kernel compiles: the concatenated module passes naga's validator, and every entry
/// point the solver dispatches exists with the workgroup size it assumes, in the order the
/// `Kernel` enum indexes the pipelines by.
#[test]
fn every_kernel_validates() {
    let m = validated(&kernels::compute_source());
    assert_eq!(kernels::Kernel::ALL.len(), kernels::ENTRY_POINTS.len());
    for (i, k) in kernels::Kernel::ALL.iter().enumerate() {
        assert_eq!(*k as usize, i);
    }
    for (name, size) in kernels::ENTRY_POINTS {
        let ep = m
            .entry_points
            .iter()
            .find(|e| e.name == name)
            .unwrap_or_else(|| panic!("entry point {name} missing"));
        assert_eq!(ep.workgroup_size, [size, 1, 1], "{name}");
    }
}

#[test]
fn reorder_kernel_validates() {
    let m = validated(&kernels::reorder_source());
    let ep = m
        .entry_points
        .iter()
        .find(|e| e.name == "gather")
        .expect("gather");
    assert_eq!(ep.workgroup_size, [64, 1, 1]);
    use kernels::reorder_binding::*;
    for (name, slot) in [("rp", PARAMS), ("perm", PERM), ("src", SRC), ("dst", DST)] {
        let g = m
            .global_variables
            .iter()
            .find(|(_, g)| g.name.as_deref() == Some(name))
            .unwrap()
            .1;
        assert_eq!(g.binding.as_ref().unwrap().binding, slot, "{name}");
    }
}

/// The bind slots named in Rust are the ones the WGSL declares, with the same names.
#[test]
fn bind_slots_match_bindings_wgsl() {
    let src = kernels::compute_source();
    let m = parse(&src);
    use kernels::Binding;
    let names = [
        (Binding::Params, "params"),
        (Binding::Pos, "pos"),
        (Binding::Vel, "vel"),
        (Binding::Omega, "omega"),
        (Binding::Force, "force"),
        (Binding::Torque, "torque"),
        (Binding::Props, "props"),
        (Binding::Flags, "pflags"),
        (Binding::Temp, "temp"),
        (Binding::SlotsOld, "slots_old"),
        (Binding::SlotsNew, "slots_new"),
        (Binding::WallSlots, "wall_slots"),
        (Binding::CellCount, "cell_count"),
        (Binding::CellStart, "cell_start"),
        (Binding::Sorted, "sorted"),
        (Binding::Pairs, "pairs"),
        (Binding::Walls, "walls"),
        (Binding::Scalars, "scalars"),
        (Binding::Status, "status"),
        (Binding::PosFrac, "pos_frac"),
        (Binding::Nbr, "nbr"),
        (Binding::RefPos, "ref_pos"),
        (Binding::Heaps, "heaps"),
        (Binding::Scattered, "scattered"),
    ];
    assert_eq!(names.len(), Binding::ALL.len());
    for (b, name) in names {
        let g = m
            .global_variables
            .iter()
            .find(|(_, g)| g.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name} not declared"))
            .1;
        let rb = g.binding.as_ref().unwrap();
        assert_eq!((rb.group, rb.binding), (0, b as u32), "{name}");
    }
}

/// The render uniform: WGSL `View` (shaders/render/view.wgsl) against Rust `View`.
#[test]
fn render_view_matches_rust_layout() {
    use repose::render::view::View;
    let m = parse(&render::module_source(render::Module::Shaded));
    check!(
        &m,
        View,
        [
            view_proj,
            eye,
            forward,
            right,
            up,
            light,
            anchor,
            anchor_frac,
            base,
            range,
            style,
            cut,
            cut_point,
            viewport,
            counts,
            sil,
            cylinder,
            content,
            heap
        ]
    );
}

/// Every render module passes naga's validator (with every capability: the impostors'
/// per-sample interpolation needs MULTISAMPLED_SHADING, which Vulkan devices with
/// sampleRateShading have, lavapipe included), has the entry points the renderer names, and
/// declares the bind slots of src/render/view.rs under the same names.
#[test]
fn every_render_module_validates_with_its_slots() {
    use repose::render::view::slot;
    for module in render::Module::ALL {
        let src = render::module_source(module);
        let m = parse(&src);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&m)
        .unwrap_or_else(|e| panic!("{module:?}: {}", e.emit_to_string(&src)));
        let entries: &[&str] = match module {
            render::Module::Prepare => &["prepare"],
            render::Module::Shaded | render::Module::Temperature => &[
                "sphere_vs",
                "sphere_fs",
                "base_vs",
                "base_fs",
                "cylinder_vs",
                "cylinder_fs",
            ],
            render::Module::ForceChains => &["chain_vs", "chain_fs"],
            render::Module::Silhouette => &["sil_vs", "sil_fs"],
            render::Module::BaseStress => &["stress_vs", "stress_fs"],
        };
        for e in entries {
            assert!(
                m.entry_points.iter().any(|p| p.name == *e),
                "{module:?}: entry point {e} missing"
            );
        }
        let mut names = vec![
            (slot::VIEW, "view"),
            (slot::POS, "pos"),
            (slot::VEL, "vel"),
            (slot::PROPS, "props"),
            (slot::FLAGS, "pflags"),
            (slot::TEMP, "temp"),
            (slot::SLOTS, "slots"),
            (slot::WALL_SLOTS, "wall_slots"),
            (slot::ID_MAP, "id_map"),
        ];
        if module == render::Module::Prepare {
            names.push((slot::STATS, "stats"));
        }
        for (b, name) in names {
            let g = m
                .global_variables
                .iter()
                .find(|(_, g)| g.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("{module:?}: {name} not declared"))
                .1;
            let rb = g.binding.as_ref().unwrap();
            assert_eq!((rb.group, rb.binding), (0, b), "{module:?}: {name}");
        }
    }
}

/// The stats' ordered encoding keeps the order of f32 (for atomic min/max) and inverts.
#[test]
fn ordered_floats_sort_as_floats() {
    use repose::render::view::{ordered, unordered};
    let v = [-3.5e3f32, -1.0, -1e-30, 0.0, 1e-30, 0.002, 1.0, 7e5];
    for w in v.windows(2) {
        assert!(ordered(w[0]) < ordered(w[1]), "{} vs {}", w[0], w[1]);
    }
    for x in v {
        assert_eq!(unordered(ordered(x)), x);
    }
}
