//! The renderer: device, command submission, pipeline cache and streamed geometry, with GL's
//! draw semantics on top.

use std::sync::Arc;

use ash::vk;

use super::buffer_object::{BufferKind, BufferObject, UsageHint};
use super::pass::Pass;
use super::quad_pattern::QuadPatterns;
use super::raster::PathOverrides;
use super::stream::StreamArena;
use super::target::{Target, TargetDesc};
use super::uniforms::{DefaultBlocks, UniformArena};
use crate::gpu::command::{CommandRecycle, Commands, Serial};
use crate::gpu::pipeline::{CacheStats, PipelineCache};
use crate::gpu::query::{QueryKind, QueryPool};
use crate::gpu::render_pass::Load;
use crate::gpu::{transfer, Device, Error, Result, Validation};

/// How to set up a [`Renderer`].
#[derive(Clone, Debug, Default)]
pub struct RendererOptions {
    /// Validation layer policy (`ASHLAR_VALIDATION` overrides it).
    pub validation: Validation,
    /// Device selector: an index or a name substring (`ASHLAR_DEVICE` when `None`).
    pub device: Option<String>,
    /// Forces fallback paths, for tests.
    pub overrides: PathOverrides,
    /// Device features (Vulkan spelling, e.g. `wideLines`) to treat as absent, to exercise
    /// fallbacks and feature errors; `ASHLAR_DISABLE_FEATURES` adds to it.
    pub disabled_features: Vec<String>,
}

/// What a pass clears (GL: glClearColor/glClearDepth/glClearStencil + glClear). `None` keeps
/// the previous contents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clear {
    /// GL_COLOR_BUFFER_BIT with this colour.
    pub color: Option<[f32; 4]>,
    /// GL_DEPTH_BUFFER_BIT with this depth.
    pub depth: Option<f32>,
    /// GL_STENCIL_BUFFER_BIT with this value.
    pub stencil: Option<u32>,
}

impl Default for Clear {
    /// GL's clear values: black with alpha 0, depth 1, stencil 0.
    fn default() -> Self {
        Self {
            color: Some([0.0, 0.0, 0.0, 0.0]),
            depth: Some(1.0),
            stencil: Some(0),
        }
    }
}

impl Clear {
    /// Keep everything.
    pub fn none() -> Self {
        Self {
            color: None,
            depth: None,
            stencil: None,
        }
    }
}

/// Counters since the renderer was created.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Draw calls recorded.
    pub draws: u64,
    /// Draws GL would not rasterize at all (e.g. both faces culled) or with no complete
    /// primitive.
    pub skipped_draws: u64,
    /// Pipeline cache counters.
    pub pipelines: CacheStats,
    /// Bytes of vertex and index data streamed.
    pub bytes_streamed: u64,
    /// Queue submissions.
    pub submissions: u64,
}

/// A headless renderer with GL semantics.
///
/// # Example
///
/// Clear a target, draw a triangle that covers it and read the pixels back (GL: glClear,
/// glBegin … glEnd, glReadPixels). Runs headless, on lavapipe as on a GPU:
///
/// ```
/// use ashlar::geometry::Primitive;
/// use ashlar::gpu::Vertex;
/// use ashlar::render::{Clear, Draw, RasterState, Renderer, RendererOptions};
/// use glam::Mat4;
///
/// let mut renderer = Renderer::new(&RendererOptions::default())?;
/// let target = renderer.create_target(8, 8)?;
/// let red = [1.0, 0.0, 0.0, 1.0];
/// // One triangle in normalised device coordinates that contains the whole square.
/// let covering = [
///     Vertex::new([-1.0, -1.0, 0.0], red),
///     Vertex::new([3.0, -1.0, 0.0], red),
///     Vertex::new([-1.0, 3.0, 0.0], red),
/// ];
/// let mut pass = renderer.begin_pass(&target, &Clear::default())?;
/// pass.draw(&Draw {
///     primitive: Primitive::Triangles,
///     vertices: &covering,
///     edge_flags: None,
///     modelview: Mat4::IDENTITY,
///     projection: Mat4::IDENTITY,
///     state: &RasterState::default(),
/// })?;
/// pass.end()?;
/// let image = renderer.read_color(&target)?;
/// assert!(image.pixels().all(|p| p.0 == [255, 0, 0, 255]));
/// assert_eq!(renderer.validation_errors(), 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Renderer {
    // Field order is drop order: `commands` waits for every submission in its Drop, before the
    // pipelines and streamed buffers those submissions use are destroyed.
    pub(crate) commands: Commands,
    pub(crate) pipelines: PipelineCache,
    pub(crate) stream: StreamArena,
    pub(crate) uniforms: UniformArena,
    pub(crate) default_blocks: DefaultBlocks,
    pub(crate) quad_patterns: QuadPatterns,
    pub(crate) overrides: PathOverrides,
    pub(crate) frames_in_flight: usize,
    pub(crate) draws: u64,
    pub(crate) skipped_draws: u64,
    pub(crate) device: Arc<Device>,
}

impl Renderer {
    /// Creates an instance, picks a device and sets up submission.
    pub fn new(options: &RendererOptions) -> Result<Self> {
        let device = Device::headless_without(
            options.validation,
            options.device.as_deref(),
            &options.disabled_features,
        )?;
        Self::with_device(device, options.overrides)
    }

    /// A renderer on an existing device.
    pub fn with_device(device: Arc<Device>, overrides: PathOverrides) -> Result<Self> {
        let pipelines = PipelineCache::new(&device)?;
        let default_blocks = DefaultBlocks::new(&device, pipelines.block_set_layouts())?;
        Ok(Self {
            commands: Commands::new(Arc::clone(&device))?,
            pipelines,
            stream: StreamArena::new(&device),
            uniforms: UniformArena::new(&device),
            default_blocks,
            quad_patterns: QuadPatterns::new(&device)?,
            overrides,
            frames_in_flight: 2,
            draws: 0,
            skipped_draws: 0,
            device,
        })
    }

    /// The device.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// Validation errors reported so far (0 when validation is off).
    pub fn validation_errors(&self) -> u64 {
        self.device.validation_log().errors()
    }

    /// Counters.
    pub fn stats(&self) -> RenderStats {
        RenderStats {
            draws: self.draws,
            skipped_draws: self.skipped_draws,
            pipelines: self.pipelines.stats(),
            bytes_streamed: self.stream.bytes_streamed() + self.uniforms.bytes_streamed(),
            submissions: self.commands.submissions(),
        }
    }

    /// glGenBuffers + glBufferData: a buffer object holding `data`, its memory chosen by
    /// `hint` (see `render::buffer_object`). Streamed buffers get one copy per frame in
    /// flight (`frames_in_flight`, default 2) plus one. Call outside a render pass.
    pub fn create_buffer(
        &mut self,
        name: &str,
        kind: BufferKind,
        hint: UsageHint,
        data: &[u8],
    ) -> Result<BufferObject> {
        BufferObject::new(
            &mut self.commands,
            name,
            kind,
            hint,
            data,
            self.frames_in_flight,
        )
    }

    /// glBufferSubData. Call outside a render pass; never races a draw that reads the buffer.
    pub fn buffer_sub_data(
        &mut self,
        buffer: &mut BufferObject,
        offset: usize,
        data: &[u8],
    ) -> Result<()> {
        buffer.sub_data(&mut self.commands, offset, data)
    }

    /// glBufferData with the buffer's size: replaces its contents.
    pub fn buffer_data(&mut self, buffer: &mut BufferObject, data: &[u8]) -> Result<()> {
        buffer.data(&mut self.commands, data)
    }

    /// A query pool for GPU timestamps or pipeline statistics (SPEC D6).
    pub fn create_queries(&self, kind: QueryKind, count: u32) -> Result<Arc<QueryPool>> {
        Ok(Arc::new(QueryPool::new(&self.device, kind, count)?))
    }

    /// Records the reset of a query pool; call outside a render pass before writing it.
    pub fn reset_queries(&mut self, pool: &Arc<QueryPool>) -> Result<()> {
        pool.reset(&mut self.commands)?;
        self.commands.keep_alive(Arc::clone(pool))
    }

    /// Writes a GPU timestamp outside a render pass, after all earlier commands.
    pub fn write_timestamp(&mut self, pool: &Arc<QueryPool>, index: u32) -> Result<()> {
        let cmd = self.commands.cmd()?;
        pool.write_timestamp(cmd, index, vk::PipelineStageFlags::BOTTOM_OF_PIPE)?;
        self.commands.keep_alive(Arc::clone(pool))
    }

    /// How completed command buffers are recycled.
    pub fn command_recycle(&self) -> CommandRecycle {
        self.commands.recycle()
    }

    /// Changes how completed command buffers are recycled (waits for all submitted work).
    pub fn set_command_recycle(&mut self, recycle: CommandRecycle) -> Result<()> {
        self.commands.set_recycle(recycle)
    }

    /// How many frames may be in flight (for streamed buffer rings and `wait_for_frames`).
    pub fn set_frames_in_flight(&mut self, frames: usize) {
        self.frames_in_flight = frames.clamp(1, 8);
    }

    /// Frames allowed in flight.
    pub fn frames_in_flight(&self) -> usize {
        self.frames_in_flight
    }

    /// Creates a `width × height` target.
    pub fn create_target(&self, width: u32, height: u32) -> Result<Target> {
        Target::new(&self.device, width, height)
    }

    /// Submits recorded work without waiting (GL: glFlush).
    pub fn flush(&mut self) -> Result<Serial> {
        self.commands.flush()
    }

    /// Waits until submission `serial` (from [`Renderer::flush`]) has completed.
    pub fn wait(&mut self, serial: Serial) -> Result<()> {
        self.commands.wait(serial)
    }

    /// Submits recorded work and waits for it (GL: glFinish).
    pub fn finish(&mut self) -> Result<()> {
        self.commands.finish()
    }

    /// Begins a render pass into `target`, clearing what `clear` names.
    pub fn begin_pass(&mut self, target: &Target, clear: &Clear) -> Result<Pass<'_>> {
        let load = |clears: bool| if clears { Load::Clear } else { Load::Keep };
        let color_load = load(clear.color.is_some());
        let depth_load = load(clear.depth.is_some());
        let stencil_load = load(clear.stencil.is_some());
        let render_pass = target.render_pass(&self.device, color_load, depth_load, stencil_load)?;
        let cmd = self.commands.cmd()?;
        let inner = &target.inner;
        if inner.color.layout() != vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL {
            inner
                .color
                .transition(cmd, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
        }
        if let Some(depth_stencil) = &inner.depth_stencil {
            if depth_stencil.layout() != vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL {
                depth_stencil.transition(cmd, vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
            }
        }
        let clear_values = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: clear.color.unwrap_or_default(),
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    // GL clamps glClearDepth to [0, 1]; NaN clears to the far plane.
                    depth: clear.depth.map_or(1.0, |d| {
                        if d.is_nan() {
                            1.0
                        } else {
                            d.clamp(0.0, 1.0)
                        }
                    }),
                    stencil: clear.stencil.unwrap_or(0),
                },
            },
        ];
        let attachment_count = 1 + usize::from(inner.depth_stencil.is_some());
        let extent = inner.framebuffer.extent();
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(render_pass.raw())
            .framebuffer(inner.framebuffer.raw())
            .render_area(vk::Rect2D {
                offset: vk::Offset2D::default(),
                extent,
            })
            .clear_values(&clear_values[..attachment_count]);
        // SAFETY: both attachments are in the layouts the pass expects (transitions above);
        // the framebuffer was made for a pass with the same formats.
        unsafe {
            self.device
                .handle()
                .cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE)
        };
        self.commands.keep_alive(Arc::clone(&target.inner))?;
        self.commands.keep_alive(render_pass)?;
        Ok(Pass::new(self, target.clone(), cmd))
    }

    /// Makes `image` (an attachment of a sampled target) readable by shaders: a barrier from
    /// its current layout to SHADER_READ_ONLY_OPTIMAL, recorded outside a render pass. The next
    /// pass rendering into it moves it back.
    pub fn sample_image(&mut self, image: &crate::gpu::Image) -> Result<()> {
        if !image.desc().usage.contains(vk::ImageUsageFlags::SAMPLED) {
            return Err(Error::Usage(format!(
                "{} was not created for sampling",
                image.desc().name
            )));
        }
        let cmd = self.commands.cmd()?;
        if image.layout() != vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL {
            image.transition(cmd, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        }
        Ok(())
    }

    /// Creates a target of the given formats.
    pub fn create_target_with(&self, desc: TargetDesc) -> Result<Target> {
        Target::with_desc(&self.device, desc)
    }

    /// Reads the colour attachment back as RGBA8, row 0 at the top. Works for 8-bit RGBA and
    /// BGRA targets; other formats are read with [`Renderer::read_color_bytes`].
    pub fn read_color(&mut self, target: &Target) -> Result<image::RgbaImage> {
        let format = target.color().desc().format;
        let mut bytes = self.read_color_bytes(target)?;
        match format {
            vk::Format::R8G8B8A8_UNORM | vk::Format::R8G8B8A8_SRGB => {}
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB => {
                bytes.chunks_exact_mut(4).for_each(|px| px.swap(0, 2));
            }
            other => {
                return Err(Error::Usage(format!(
                    "read_color gives RGBA8; the target is {other:?}: use read_color_bytes"
                )))
            }
        }
        image::RgbaImage::from_raw(target.width(), target.height(), bytes)
            .ok_or_else(|| Error::Usage("colour readback has the wrong size".into()))
    }

    /// Reads the colour attachment back as the format's raw texels, rows tightly packed,
    /// row 0 at the top.
    pub fn read_color_bytes(&mut self, target: &Target) -> Result<Vec<u8>> {
        transfer::read_image(
            &mut self.commands,
            target.color(),
            vk::ImageAspectFlags::COLOR,
        )
    }

    fn depth_stencil_of(target: &Target) -> Result<&crate::gpu::Image> {
        target
            .depth_stencil()
            .ok_or_else(|| Error::Usage("the target has no depth/stencil attachment".into()))
    }

    /// Reads the depth attachment back as window-space depth in [0, 1], row 0 at the top.
    pub fn read_depth(&mut self, target: &Target) -> Result<Vec<f32>> {
        let image = Self::depth_stencil_of(target)?;
        let bytes = transfer::read_image(&mut self.commands, image, vk::ImageAspectFlags::DEPTH)?;
        Ok(match image.desc().format {
            vk::Format::D16_UNORM_S8_UINT | vk::Format::D16_UNORM => bytes
                .chunks_exact(2)
                .map(|c| f32::from(u16::from_le_bytes([c[0], c[1]])) / 65535.0)
                .collect(),
            vk::Format::D24_UNORM_S8_UINT | vk::Format::X8_D24_UNORM_PACK32 => bytes
                .chunks_exact(4)
                .map(|c| {
                    (u32::from_le_bytes([c[0], c[1], c[2], c[3]]) & 0x00ff_ffff) as f32
                        / 16_777_215.0
                })
                .collect(),
            _ => bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        })
    }

    /// Reads the stencil attachment back, row 0 at the top.
    pub fn read_stencil(&mut self, target: &Target) -> Result<Vec<u8>> {
        let image = Self::depth_stencil_of(target)?;
        transfer::read_image(&mut self.commands, image, vk::ImageAspectFlags::STENCIL)
    }
}
