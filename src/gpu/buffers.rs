//! The GPU solver's buffers: `BufferSizes` (every buffer's size in bytes, in one place),
//! `Buffers` (the buffers themselves, made from a packed state), and the map from the step's
//! bind slots (`kernels::Binding`) to them.

use anyhow::bail;
use std::mem::size_of;
use wgpu::util::DeviceExt;

use super::kernels::Binding;
use super::layout::*;
use super::packing::Packed;

/// Bytes of each buffer, for `entries` particle entries, `wall_stride` wall slots an entry,
/// `ncell` grid cells, `n_pairs` material pairs, `n_walls` walls and `n_heaps` heaps (all
/// heaps' pairs and walls).
#[derive(Clone, Copy, Debug)]
pub struct BufferSizes {
    /// Particle entries (the per-particle buffers keep this length through reorders).
    pub entries: u64,
    pub params: u64,
    /// One vec4 an entry: pos, vel, omega, force, torque, pos_frac, ref_pos.
    pub vec4s: u64,
    pub props: u64,
    /// One 32-bit word an entry: flags, temp, sorted, scattered.
    pub words: u64,
    pub slots: u64,
    pub wall_slots: u64,
    pub cell_count: u64,
    pub cell_start: u64,
    pub pairs: u64,
    pub walls: u64,
    /// One `Scalars` a heap.
    pub scalars: u64,
    pub status: u64,
    pub heaps: u64,
    pub nbr: u64,
    /// One per-particle buffer at a time passes through it (the largest: the slots).
    pub reorder_scratch: u64,
    pub reorder_params: u64,
}

/// Byte offset in `status` of word 2, the neighbour list's stale flag (set: the next step
/// rebuilds the grid and the list).
pub const STALE_FLAG_OFFSET: u64 = 2 * size_of::<u32>() as u64;

/// The smallest buffer made (an empty state still binds something).
pub const MIN_BUFFER: u64 = 16;

impl BufferSizes {
    pub fn new(
        entries: usize,
        wall_stride: usize,
        ncell: u32,
        n_pairs: usize,
        n_walls: usize,
        n_heaps: usize,
    ) -> Self {
        let n = entries as u64;
        let slot = size_of::<Slot>() as u64;
        let slots = n * K_SLOTS as u64 * slot;
        let wall_slots = n * wall_stride as u64 * slot;
        BufferSizes {
            entries: n,
            params: size_of::<Params>() as u64,
            vec4s: n * size_of::<[f32; 4]>() as u64,
            props: n * size_of::<Props>() as u64,
            words: n * size_of::<u32>() as u64,
            slots,
            wall_slots,
            cell_count: ncell as u64 * size_of::<u32>() as u64,
            cell_start: (ncell as u64 + 1) * size_of::<u32>() as u64,
            pairs: (n_pairs * size_of::<PairGpu>()) as u64,
            walls: (n_walls.max(1) * size_of::<WallGpu>()) as u64,
            scalars: (n_heaps * size_of::<Scalars>()) as u64,
            // The head (word 2: list stale), then each heap's words.
            status: ((STATUS_HEAD_WORDS + STATUS_HEAP_WORDS * n_heaps) * size_of::<u32>()) as u64,
            heaps: (n_heaps * size_of::<HeapGpu>()) as u64,
            nbr: n * NB_SLOTS as u64 * size_of::<u32>() as u64,
            reorder_scratch: slots.max(wall_slots),
            reorder_params: size_of::<ReorderParams>() as u64,
        }
    }

    /// Byte offset of heap `h`'s entry in the heaps buffer.
    pub fn heap_offset(&self, h: usize) -> u64 {
        (h * size_of::<HeapGpu>()) as u64
    }

    /// Byte offset of wall `w` in the walls buffer.
    pub fn wall_offset(&self, w: usize) -> u64 {
        (w * size_of::<WallGpu>()) as u64
    }

    /// Refuse a state whose contact slots exceed the adapter's storage binding limit.
    pub fn check(&self, entries: usize, limits: &wgpu::Limits) -> anyhow::Result<()> {
        let max_bind = limits.max_storage_buffer_binding_size;
        if self.slots > max_bind {
            bail!(
                "{entries} particles need {} bytes of contact slots, above this adapter's {max_bind}-byte storage binding limit",
                self.slots
            );
        }
        Ok(())
    }
}

pub struct Buffers {
    pub sizes: BufferSizes,
    pub params: wgpu::Buffer,
    pub pos: wgpu::Buffer,
    pub vel: wgpu::Buffer,
    pub omega: wgpu::Buffer,
    pub force: wgpu::Buffer,
    pub torque: wgpu::Buffer,
    pub props: wgpu::Buffer,
    pub flags: wgpu::Buffer,
    pub temp: wgpu::Buffer,
    /// Contact slots, old and new (swapped every step).
    pub slots: [wgpu::Buffer; 2],
    pub wall_slots: wgpu::Buffer,
    pub cell_count: wgpu::Buffer,
    pub cell_start: wgpu::Buffer,
    pub sorted: wgpu::Buffer,
    pub scattered: wgpu::Buffer,
    pub pairs: wgpu::Buffer,
    pub walls: wgpu::Buffer,
    pub scalars: wgpu::Buffer,
    pub status: wgpu::Buffer,
    pub heaps: wgpu::Buffer,
    pub pos_frac: wgpu::Buffer,
    pub nbr: wgpu::Buffer,
    pub ref_pos: wgpu::Buffer,
}

/// What a buffer starts with: the packed contents of the state, or zeros.
pub struct Contents<'a> {
    pub gp: &'a Params,
    pub packed: &'a Packed,
    pub force: &'a [[f32; 4]],
    pub torque: &'a [[f32; 4]],
    pub pairs: &'a [PairGpu],
    pub walls: &'a [WallGpu],
    pub heaps: &'a [HeapGpu],
}

/// Storage buffers: bound by the kernels, read back, written between batches.
const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_SRC)
    .union(wgpu::BufferUsages::COPY_DST);

/// A storage buffer of `size` bytes (at least `MIN_BUFFER`), zeroed.
pub fn zeroed(dev: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(MIN_BUFFER),
        usage: STORAGE,
        mapped_at_creation: false,
    })
}

/// The step's uniform: written between batches (a stage change, a reorder).
const UNIFORM: wgpu::BufferUsages = wgpu::BufferUsages::UNIFORM.union(wgpu::BufferUsages::COPY_DST);

/// A buffer of `size` bytes holding `data` (which must be that long).
fn init_as<T: bytemuck::Pod>(
    dev: &wgpu::Device,
    label: &str,
    data: &[T],
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    assert_eq!(
        bytes.len() as u64,
        size,
        "buffer {label}: contents against BufferSizes"
    );
    dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage,
    })
}

/// A storage buffer of `size` bytes holding `data` (which must be that long).
fn init<T: bytemuck::Pod>(dev: &wgpu::Device, label: &str, data: &[T], size: u64) -> wgpu::Buffer {
    init_as(dev, label, data, size, STORAGE)
}

impl Buffers {
    pub fn new(dev: &wgpu::Device, sizes: BufferSizes, c: &Contents) -> Self {
        let s = &sizes;
        let p = c.packed;
        let walls = if c.walls.is_empty() {
            zeroed(dev, "walls", s.walls)
        } else {
            init(dev, "walls", c.walls, s.walls)
        };
        Buffers {
            params: init_as(dev, "params", &[*c.gp], s.params, UNIFORM),
            pos: init(dev, "pos", &p.pos, s.vec4s),
            vel: init(dev, "vel", &p.vel, s.vec4s),
            omega: init(dev, "omega", &p.omega, s.vec4s),
            force: init(dev, "force", c.force, s.vec4s),
            torque: init(dev, "torque", c.torque, s.vec4s),
            props: init(dev, "props", &p.props, s.props),
            flags: init(dev, "flags", &p.flags, s.words),
            temp: init(dev, "temp", &p.temp, s.words),
            slots: [
                init(dev, "slots_a", &p.slots, s.slots),
                init(dev, "slots_b", &p.slots, s.slots),
            ],
            wall_slots: init(dev, "wall_slots", &p.wall_slots, s.wall_slots),
            cell_count: zeroed(dev, "cell_count", s.cell_count),
            cell_start: zeroed(dev, "cell_start", s.cell_start),
            sorted: zeroed(dev, "sorted", s.words),
            scattered: zeroed(dev, "scattered", s.words),
            pairs: init(dev, "pairs", c.pairs, s.pairs),
            walls,
            scalars: zeroed(dev, "scalars", s.scalars),
            status: zeroed(dev, "status", s.status),
            heaps: init(dev, "heaps", c.heaps, s.heaps),
            pos_frac: zeroed(dev, "pos_frac", s.vec4s),
            nbr: zeroed(dev, "nbr", s.nbr),
            ref_pos: zeroed(dev, "ref_pos", s.vec4s),
            sizes,
        }
    }

    /// The buffer of a bind slot, with `old` and `new` the slot buffers of this parity.
    pub fn binding<'a>(
        &'a self,
        b: Binding,
        old: &'a wgpu::Buffer,
        new: &'a wgpu::Buffer,
    ) -> &'a wgpu::Buffer {
        match b {
            Binding::Params => &self.params,
            Binding::Pos => &self.pos,
            Binding::Vel => &self.vel,
            Binding::Omega => &self.omega,
            Binding::Force => &self.force,
            Binding::Torque => &self.torque,
            Binding::Props => &self.props,
            Binding::Flags => &self.flags,
            Binding::Temp => &self.temp,
            Binding::SlotsOld => old,
            Binding::SlotsNew => new,
            Binding::WallSlots => &self.wall_slots,
            Binding::CellCount => &self.cell_count,
            Binding::CellStart => &self.cell_start,
            Binding::Sorted => &self.sorted,
            Binding::Pairs => &self.pairs,
            Binding::Walls => &self.walls,
            Binding::Scalars => &self.scalars,
            Binding::Status => &self.status,
            Binding::PosFrac => &self.pos_frac,
            Binding::Nbr => &self.nbr,
            Binding::RefPos => &self.ref_pos,
            Binding::Heaps => &self.heaps,
            Binding::Scattered => &self.scattered,
        }
    }

    /// Every per-particle buffer with the 32-bit words of one entry, the slots of `parity`
    /// (what the reorder permutes).
    pub fn per_particle(&self, parity: usize) -> [(&wgpu::Buffer, u32); 11] {
        let s = &self.sizes;
        let words = |bytes: u64| (bytes / (s.entries * size_of::<u32>() as u64)) as u32;
        [
            (&self.pos, s.vec4s),
            (&self.vel, s.vec4s),
            (&self.omega, s.vec4s),
            (&self.force, s.vec4s),
            (&self.torque, s.vec4s),
            (&self.props, s.props),
            (&self.flags, s.words),
            (&self.temp, s.words),
            (&self.pos_frac, s.vec4s),
            (&self.slots[parity], s.slots),
            (&self.wall_slots, s.wall_slots),
        ]
        .map(|(b, bytes)| (b, words(bytes)))
    }
}
