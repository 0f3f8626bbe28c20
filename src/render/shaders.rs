//! The WGSL of the render passes: which files make up each shader module (shared structs,
//! the view, colour maps, bindings, then the pass's own file) and the module on a device.

use super::colormap;
use crate::gpu::context::GpuContext;

const LAYOUT: &str = include_str!("../../shaders/shared/layout.wgsl");
const VIEW: &str = include_str!("../../shaders/render/view.wgsl");
const BINDINGS: &str = include_str!("../../shaders/render/bindings.wgsl");
const PREPARE: &str = include_str!("../../shaders/render/prepare.wgsl");
const SPHERES: &str = include_str!("../../shaders/render/spheres.wgsl");
const SHADED: &str = include_str!("../../shaders/render/shaded.wgsl");
const TEMPERATURE: &str = include_str!("../../shaders/render/temperature.wgsl");
const FORCE_CHAINS: &str = include_str!("../../shaders/render/force_chains.wgsl");
const SILHOUETTE: &str = include_str!("../../shaders/render/silhouette.wgsl");
const BASE_STRESS: &str = include_str!("../../shaders/render/base_stress.wgsl");

/// The shader modules of the renderer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Module {
    Prepare,
    Shaded,
    Temperature,
    ForceChains,
    Silhouette,
    BaseStress,
}

impl Module {
    pub const ALL: [Module; 6] = [
        Module::Prepare,
        Module::Shaded,
        Module::Temperature,
        Module::ForceChains,
        Module::Silhouette,
        Module::BaseStress,
    ];
}

/// The WGSL module of each pass: shared structs, view, colour maps, bindings, pass files.
pub fn module_source(kind: Module) -> String {
    let parts: &[&str] = match kind {
        Module::Prepare => &[LAYOUT, VIEW, PREPARE],
        Module::Shaded => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SPHERES, SHADED],
        Module::Temperature => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SPHERES, TEMPERATURE],
        Module::ForceChains => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, FORCE_CHAINS],
        Module::Silhouette => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SILHOUETTE],
        Module::BaseStress => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, BASE_STRESS],
    };
    parts.join("\n")
}

/// The module `m` compiled on `ctx`'s device.
pub(super) fn module(ctx: &GpuContext, label: &str, m: Module) -> wgpu::ShaderModule {
    ctx.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(module_source(m).into()),
        })
}
