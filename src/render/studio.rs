//! The pictures of a run or of a checkpoint: the renderer on the GPU solver's own device and
//! buffers, or on a device of its own over an upload of the CPU state.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use super::renderer::{self, Picture, Prepared, Renderer};
use super::source::{Source, Uploaded};
use super::Camera;
use crate::gpu::context::GpuContext;
use crate::image::{self, Rgba};
use crate::measure::{self, MeasuredTwice};
use crate::output::Checkpoint;
use crate::scene::{SimParams, ViewKind};

/// Where the state of a picture is: on the GPU already, or on the host.
pub enum State<'a> {
    Gpu(&'a GpuContext, Source<'a>),
    Host(&'a Checkpoint),
}

/// One video: its frames so far and its camera (fixed at the first frame).
struct Track {
    view: ViewKind,
    camera: Option<Camera>,
    frames: Vec<PathBuf>,
}

/// A renderer with the scene's picture settings and the videos being recorded.
pub struct Studio {
    /// The renderer's device: the GPU solver's (a clone, the same device), or one of its
    /// own (CPU backend, checkpoints); host states are uploaded to it.
    ctx: GpuContext,
    renderer: Renderer,
    tracks: Vec<Track>,
    title: String,
}

impl Studio {
    /// A studio on `ctx` (the GPU solver's device) or, with `None`, on a device of its own.
    pub fn new(ctx: Option<&GpuContext>, params: &SimParams) -> anyhow::Result<Studio> {
        let (ctx, renderer) = match ctx {
            Some(c) => (c.clone(), Renderer::new(c)?),
            None => renderer::open()?,
        };
        let tracks = params
            .render
            .video
            .iter()
            .map(|&view| Track {
                view,
                camera: None,
                frames: Vec::new(),
            })
            .collect();
        Ok(Studio {
            ctx,
            renderer,
            tracks,
            title: params.name.clone(),
        })
    }

    /// Prepare `state` and hand it to `f`.
    pub fn with_state<R>(
        &self,
        state: State<'_>,
        params: &SimParams,
        f: impl FnOnce(&GpuContext, &Renderer, &Prepared) -> anyhow::Result<R>,
    ) -> anyhow::Result<R> {
        match state {
            State::Gpu(ctx, src) => {
                let p = self.renderer.prepare(ctx, src, params)?;
                f(ctx, &self.renderer, &p)
            }
            State::Host(c) => {
                let ctx = &self.ctx;
                let up = Uploaded::new(ctx, c, params)?;
                let p = self.renderer.prepare(ctx, up.source(), params)?;
                f(ctx, &self.renderer, &p)
            }
        }
    }

    /// The still of `view` as the scene sets it (size, camera), framed on the state.
    pub fn picture(
        &self,
        view: ViewKind,
        size: (u32, u32),
        azimuth_deg: f64,
        params: &SimParams,
    ) -> Picture {
        Picture {
            view,
            width: size.0,
            height: size.1,
            camera: None,
            azimuth_deg,
            pixel_m: params.measure.pixel_m(),
            title: self.title.clone(),
        }
    }

    /// Render one picture of `state`.
    pub fn render(
        &self,
        state: State<'_>,
        params: &SimParams,
        pic: &Picture,
    ) -> anyhow::Result<Rgba> {
        self.with_state(state, params, |ctx, r, p| {
            r.picture(ctx, p, pic, &params.render)
        })
    }

    /// Frame the videos afresh at their next frame (at each stage: the loose fill, then the
    /// heap as it runs off).
    pub fn reframe(&mut self) {
        for t in &mut self.tracks {
            t.camera = None;
        }
    }

    /// Render every video view of the scene as the next frame, into `out/<view>/`.
    pub fn video_frame(
        &mut self,
        state: State<'_>,
        params: &SimParams,
        out: &Path,
    ) -> anyhow::Result<()> {
        if self.tracks.is_empty() {
            return Ok(());
        }
        let cfg = &params.render;
        let size = (cfg.video_width, cfg.video_height);
        let aspect = size.0 as f32 / size.1 as f32;
        let title = self.title.clone();
        let mut tracks = std::mem::take(&mut self.tracks);
        let res = self.with_state(state, params, |ctx, r, p| {
            for t in tracks.iter_mut() {
                let cam = *t
                    .camera
                    .get_or_insert_with(|| r.frame_camera(p, cfg, aspect));
                let pic = Picture {
                    view: t.view,
                    width: size.0,
                    height: size.1,
                    camera: Some(cam),
                    azimuth_deg: cfg.silhouette_azimuth_deg,
                    pixel_m: params.measure.pixel_m(),
                    title: title.clone(),
                };
                let img = r.picture(ctx, p, &pic, cfg)?;
                let dir = out.join(t.view.name());
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                let path = dir.join(format!("frame_{:05}.png", t.frames.len()));
                image::write_png(&path, &img)?;
                t.frames.push(path);
            }
            Ok(())
        });
        self.tracks = tracks;
        res
    }

    /// Join each video's frames into `out/<view>_animation.png` (APNG); returns the files.
    pub fn finish_videos(&self, params: &SimParams, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        for t in &self.tracks {
            if t.frames.is_empty() {
                continue;
            }
            let path = out.join(format!("{}_animation.png", t.view.name()));
            image::write_apng(&path, &t.frames, params.render.fps)?;
            files.push(path);
        }
        Ok(files)
    }

    /// Write the scene's stills of `state` as `out/<view>.png`; returns the files.
    pub fn stills(
        &self,
        state: State<'_>,
        params: &SimParams,
        out: &Path,
    ) -> anyhow::Result<Vec<PathBuf>> {
        let cfg = &params.render;
        let pics: Vec<Picture> = cfg
            .stills
            .iter()
            .map(|&v| {
                self.picture(
                    v,
                    (cfg.width, cfg.height),
                    cfg.silhouette_azimuth_deg,
                    params,
                )
            })
            .collect();
        self.with_state(state, params, |ctx, r, p| {
            let mut files = Vec::new();
            for pic in &pics {
                let path = out.join(format!("{}.png", pic.view.name()));
                if pic.view == ViewKind::Silhouette {
                    // The binary silhouette as the measurement sees it (8-bit grey).
                    let sil = r.silhouette(ctx, p, pic.azimuth_deg, pic.pixel_m)?;
                    measure::write_png(&sil.image, &path)?;
                } else {
                    image::write_png(&path, &r.picture(ctx, p, pic, cfg)?)?;
                }
                files.push(path);
            }
            Ok(files)
        })
    }

    /// The measurement on GPU silhouettes (docs/procedure.md 2, `measure::measure_twice`): the
    /// scene's azimuths and pixel, and twice the pixel (the sensitivity). `None` without a
    /// base or with measuring off. No particle left: empty silhouettes, angle 0 (as the CPU
    /// raster).
    pub fn measure(
        &self,
        state: State<'_>,
        params: &SimParams,
    ) -> anyhow::Result<Option<MeasuredTwice>> {
        let Some(m) = params.heap_setup() else {
            return Ok(None);
        };
        self.with_state(state, params, |ctx, r, p| {
            measure::measure_twice(m.base_diameter_m, m.azimuths, m.pixel_m, |az, pixel| {
                az.iter()
                    .map(|&a| r.silhouette(ctx, p, a, pixel))
                    .collect::<anyhow::Result<Vec<_>>>()
            })
            .map(Some)
        })
    }

    /// The drum's axial silhouette on the GPU (looking along its axis, azimuth 0, from its
    /// lowest inner point) at pixel `pixel_m` (m): what the dynamic angle is measured on.
    pub fn drum_silhouette(
        &self,
        state: State<'_>,
        params: &SimParams,
        pixel_m: f64,
    ) -> anyhow::Result<measure::Silhouette> {
        self.with_state(state, params, |ctx, r, p| {
            r.silhouette(ctx, p, 0.0, pixel_m)
        })
    }
}
