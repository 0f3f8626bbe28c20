//! Headless wgpu instance, adapter and device; readback helper.
//!
//! The device is requested with the adapter's own limits (the defaults are the WebGPU
//! minimums, too small for large storage buffers). On machines without a GPU, Mesa's
//! software Vulkan driver (lavapipe, Debian package `mesa-vulkan-drivers`) serves.

use anyhow::{anyhow, Context as _};

/// A device and its queue, with what we know of the adapter (a clone is the same device).
#[derive(Clone)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    /// The first error the device reported outside an error scope (instead of wgpu's
    /// default, a panic); `take_error` hands it to the caller.
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

/// The hint printed when no adapter is found.
pub const INSTALL_HINT: &str = "no GPU adapter found (Vulkan). On Debian/Ubuntu install Mesa's software \
Vulkan driver: `apt-get install mesa-vulkan-drivers` (lavapipe); elsewhere install your GPU's Vulkan driver. \
`scripts/test` installs it when apt is available.";

impl GpuContext {
    /// Open the first Vulkan adapter (a discrete or integrated GPU before lavapipe).
    pub fn new() -> anyhow::Result<Self> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        desc.flags = wgpu::InstanceFlags::empty();
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| anyhow!("{INSTALL_HINT} ({e})"))?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("repose"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .context("cannot open the GPU device")?;
        let errors = std::sync::Arc::new(std::sync::Mutex::new(None));
        let sink = errors.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            let mut slot = sink.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| e.to_string());
        }));
        Ok(GpuContext {
            device,
            queue,
            info,
            limits,
            errors,
        })
    }

    /// The first uncaptured device error since the last call, if any.
    pub fn take_error(&self) -> Option<String> {
        self.errors.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// One line naming the adapter.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            self.info.name,
            self.info.device_type,
            self.info.backend,
            self.info.driver,
            self.info.driver_info
        )
    }

    /// Copy `size` bytes of `src` to the host (blocks).
    pub fn read_buffer(&self, src: &wgpu::Buffer, size: u64) -> anyhow::Result<Vec<u8>> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let slice = staging.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("GPU poll failed: {e}"))?;
        rx.recv()
            .context("readback channel closed")?
            .map_err(|e| anyhow!("cannot map the readback buffer: {e}"))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("cannot read the mapped buffer: {e:?}"))?
            .to_vec();
        staging.unmap();
        Ok(data)
    }
}
