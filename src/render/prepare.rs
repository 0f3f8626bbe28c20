//! The prepare pass (shaders/render/prepare.wgsl): one small compute pass over a state that
//! builds the id map and reduces the stats every picture frames itself on (64 bytes come
//! back), and the view uniform anchored on the state.

use anyhow::bail;
use glam::{DVec3, Vec3};

use super::renderer::{Renderer, READ_SLOTS};
use super::source::Source;
use super::view::{
    self, slot, Anchor, AnchorFrac, BaseDisk, Counts, Cylinder, HeapOf, Light, Stats, View,
    Viewport, STAT_COUNT,
};
use crate::gpu::context::GpuContext;
use crate::scene::{SimParams, WallKind};

/// A state ready to render: the id map and the stats of one `prepare` pass.
pub struct Prepared<'a> {
    pub(super) src: Source<'a>,
    _id_map: wgpu::Buffer,
    pub(super) group: wgpu::BindGroup,
    /// The view's anchor: the base's top centre, the drum's lowest inner point, or the
    /// state's centre without either, m.
    pub anchor: DVec3,
    /// The base wall: its index and radius (m).
    pub(super) base: Option<(usize, f64)>,
    /// The half width of the silhouettes' frame from the anchor: the base's radius or the
    /// drum's, m.
    pub(super) frame_radius: Option<f64>,
    /// The active cylinder (from the anchor), drawn.
    pub(super) cylinder: Option<Cylinder>,
    n_walls: u32,
    pub stats: Stats,
}

/// The base disk of the scene: its wall index, top centre (m) and radius (m).
fn base_disk(params: &SimParams) -> Option<(usize, DVec3, f64)> {
    params.base_wall.and_then(|w| match params.walls[w].kind {
        WallKind::Disk { centre, radius } => Some((w, DVec3::from(centre), radius)),
        _ => None,
    })
}

/// The cylinder while it holds the fill (it is lifted by `src.lift_m`), from the anchor.
fn active_cylinder(params: &SimParams, src: &Source, anchor: DVec3) -> Option<Cylinder> {
    params
        .cylinder_wall
        .and_then(|w| match params.walls[w].kind {
            WallKind::Cylinder {
                centre,
                radius,
                z_top,
                ..
            } if src.wall_active.get(w).copied().unwrap_or(false) => {
                let z0 = centre[2] + src.lift_m - anchor.z;
                Some(Cylinder {
                    radius_m: radius as f32,
                    bottom_m: z0 as f32,
                    top_m: (z_top + src.lift_m - anchor.z) as f32,
                    drawn: 1.0,
                })
            }
            _ => None,
        })
}

/// The counts of `n` particles with `walls` wall slots each, the base wall (`u32::MAX`:
/// none) and the material colour mode.
fn counts(n: u32, walls: u32, base_wall: Option<usize>) -> Counts {
    Counts {
        n,
        mode: view::MODE_MATERIAL,
        walls,
        base_wall: base_wall.map_or(u32::MAX, |w| w as u32),
    }
}

/// A zeroed uniform with the anchor in the source's units.
fn anchor_view(src: &Source, anchor: DVec3) -> View {
    let q = ((anchor - src.origin) / src.unit_m).round();
    let rem = anchor - (src.origin + q * src.unit_m);
    View {
        anchor: Anchor {
            units: [q.x as i32, q.y as i32, q.z as i32],
            unused: 0,
        },
        anchor_frac: AnchorFrac {
            rem_m: [rem.x as f32, rem.y as f32, rem.z as f32],
            unit_m: src.unit_m as f32,
        },
        heap: HeapOf {
            heap: src.heap,
            unused: [0; 3],
        },
        ..View::default()
    }
}

impl Renderer {
    /// Build the id map and reduce the stats of a state (one small compute pass; 64 bytes
    /// come back).
    pub fn prepare<'a>(
        &self,
        ctx: &GpuContext,
        src: Source<'a>,
        params: &SimParams,
    ) -> anyhow::Result<Prepared<'a>> {
        let dev = &ctx.device;
        let base = base_disk(params);
        let anchor = match (base, params.drum) {
            (Some((_, c, _)), _) => c,
            (None, Some(d)) => DVec3::from(d.bottom()),
            (None, None) => src.origin,
        };
        let frame_radius = base.map(|b| b.2).or(params.drum.map(|d| d.radius_m));
        let n_walls = src.wall_slots_per_particle;
        let cylinder = active_cylinder(params, &src, anchor);
        let mut v = anchor_view(&src, anchor);
        v.counts = counts(src.n, n_walls, base.map(|(w, _, _)| w));
        if let Some((_, _, r)) = base {
            v.base.radius_m = r as f32;
        }
        ctx.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&v));
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        use wgpu::util::DeviceExt;
        let id_map = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("id_map"),
            size: 4 * src.id_count.max(1) as u64,
            usage: storage,
            mapped_at_creation: false,
        });
        let stats = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("stats"),
            contents: bytemuck::cast_slice(&Stats::initial()),
            usage: storage,
        });
        let (group, prep_group) = self.groups(dev, &src, &id_map, &stats);
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.prepare);
            pass.set_bind_group(0, &prep_group, &[]);
            pass.dispatch_workgroups(src.n.div_ceil(64), 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        let raw = ctx.read_buffer(&stats, (4 * STAT_COUNT) as u64)?;
        let stats = Stats::decode(bytemuck::cast_slice(&raw));
        if let Some(e) = ctx.take_error() {
            bail!("render preparation failed on the GPU: {e}");
        }
        Ok(Prepared {
            src,
            _id_map: id_map,
            group,
            anchor,
            base: base.map(|(w, _, r)| (w, r)),
            frame_radius,
            cylinder,
            n_walls,
            stats,
        })
    }

    /// The render group and the prepare group over a state. They differ only in the stats
    /// buffer (and in the id map being writable, which the layouts say).
    fn groups(
        &self,
        dev: &wgpu::Device,
        src: &Source,
        id_map: &wgpu::Buffer,
        stats: &wgpu::Buffer,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let bufs = [
            src.pos,
            src.vel,
            src.props,
            src.flags,
            src.temp,
            src.slots,
            src.wall_slots,
        ];
        let mut entries: Vec<wgpu::BindGroupEntry> = vec![wgpu::BindGroupEntry {
            binding: slot::VIEW,
            resource: self.uniform.as_entire_binding(),
        }];
        for (s, b) in READ_SLOTS.iter().zip(bufs) {
            entries.push(wgpu::BindGroupEntry {
                binding: *s,
                resource: b.as_entire_binding(),
            });
        }
        entries.push(wgpu::BindGroupEntry {
            binding: slot::ID_MAP,
            resource: id_map.as_entire_binding(),
        });
        let group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render"),
            layout: &self.render_bgl,
            entries: &entries,
        });
        entries.push(wgpu::BindGroupEntry {
            binding: slot::STATS,
            resource: stats.as_entire_binding(),
        });
        let prep_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("prepare"),
            layout: &self.prepare_bgl,
            entries: &entries,
        });
        (group, prep_group)
    }
}

impl Prepared<'_> {
    /// The uniform of a `width` x `height` picture of this state: the anchor, counts,
    /// base, viewport and light set, the rest zero.
    pub(super) fn view(&self, width: u32, height: u32) -> View {
        let mut v = anchor_view(&self.src, self.anchor);
        v.counts = counts(self.src.n, self.n_walls, self.base.map(|(w, _)| w));
        v.base = BaseDisk {
            centre_m: [0.0; 3],
            radius_m: self.base.map_or(0.0, |(_, r)| r as f32),
        };
        v.viewport = Viewport {
            width_px: width as f32,
            height_px: height as f32,
            centre_col: 0.0,
            m_per_px: 0.0,
        };
        let l = Vec3::new(-0.4, -0.6, 0.8).normalize();
        v.light = Light {
            dir: l.to_array(),
            ambient: 0.3,
        };
        v
    }
}
