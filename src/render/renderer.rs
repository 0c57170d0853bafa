//! The renderer: device, command submission, pipeline cache and streamed geometry, with GL's
//! draw semantics on top.

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

use super::raster::{self, GeometryPath, PathOverrides, RasterState};
use super::stream::StreamArena;
use super::target::{Target, TargetDesc};
use crate::geometry::primitive::{self, Primitive};
use crate::gpu::command::{Commands, Serial};
use crate::gpu::pipeline::{CacheStats, DynamicState, LineRasterization, PipelineCache};
use crate::gpu::render_pass::Load;
use crate::gpu::shader::PushConstants;
use crate::gpu::state::{PolygonMode, Topology};
use crate::gpu::vertex::{ColorVertex, FLAG_EDGE, FLAG_POINT};
use crate::gpu::{transfer, Device, Error, Result, Validation};
use crate::math::projection::{gl_to_vulkan_clip, viewport_to_vulkan};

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

/// One GL draw: glBegin(primitive) … glEnd with the current matrices and state.
#[derive(Clone, Copy, Debug)]
pub struct Draw<'a> {
    /// GL primitive type.
    pub primitive: Primitive,
    /// Vertices in GL order.
    pub vertices: &'a [ColorVertex],
    /// GL: glEdgeFlag per vertex; `None` is all true.
    pub edge_flags: Option<&'a [bool]>,
    /// GL_MODELVIEW.
    pub modelview: Mat4,
    /// GL_PROJECTION (GL convention).
    pub projection: Mat4,
    /// Fixed-function state.
    pub state: &'a RasterState,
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
pub struct Renderer {
    // Field order is drop order: `commands` waits for every submission in its Drop, before the
    // pipelines and streamed buffers those submissions use are destroyed.
    commands: Commands,
    pipelines: PipelineCache,
    stream: StreamArena,
    overrides: PathOverrides,
    draws: u64,
    skipped_draws: u64,
    device: Arc<Device>,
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
        Ok(Self {
            commands: Commands::new(Arc::clone(&device))?,
            pipelines: PipelineCache::new(&device)?,
            stream: StreamArena::new(&device),
            overrides,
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
            bytes_streamed: self.stream.bytes_streamed(),
            submissions: self.commands.submissions(),
        }
    }

    /// Creates a `width × height` target.
    pub fn create_target(&self, width: u32, height: u32) -> Result<Target> {
        Target::new(&self.device, width, height)
    }

    /// Submits recorded work without waiting (GL: glFlush).
    pub fn flush(&mut self) -> Result<Serial> {
        self.commands.flush()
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
        Ok(Pass {
            renderer: self,
            target: target.clone(),
            cmd,
            ended: false,
            bound_pipeline: vk::Pipeline::null(),
            last_viewport: None,
            last_scissor: None,
            last_push: None,
            last_dynamic: None,
        })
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

/// A render pass being recorded. Ends the Vulkan render pass when dropped or on [`Pass::end`].
pub struct Pass<'r> {
    renderer: &'r mut Renderer,
    target: Target,
    cmd: vk::CommandBuffer,
    ended: bool,
    bound_pipeline: vk::Pipeline,
    last_viewport: Option<[f32; 6]>,
    last_scissor: Option<[i32; 4]>,
    last_push: Option<PushConstants>,
    last_dynamic: Option<DynamicState>,
}

/// Records the dynamic part of a pipeline description (every pipeline of the cache declares
/// these states dynamic, so the values stay valid across pipeline binds in the pass).
fn record_dynamic_state(vkd: &ash::Device, cmd: vk::CommandBuffer, dynamic: &DynamicState) {
    let faces = [vk::StencilFaceFlags::FRONT, vk::StencilFaceFlags::BACK];
    // SAFETY: `cmd` is recording; LINE_WIDTH is dynamic in every pipeline and the width was
    // checked against wideLines and lineWidthRange by the pipeline cache.
    unsafe { vkd.cmd_set_line_width(cmd, dynamic.line_width.get()) };
    for (i, face) in faces.into_iter().enumerate() {
        // SAFETY: the stencil states are dynamic in every pipeline; any u32 is a valid value.
        unsafe { vkd.cmd_set_stencil_reference(cmd, face, dynamic.stencil_reference[i]) };
        // SAFETY: as above.
        unsafe { vkd.cmd_set_stencil_compare_mask(cmd, face, dynamic.stencil_compare_mask[i]) };
        // SAFETY: as above.
        unsafe { vkd.cmd_set_stencil_write_mask(cmd, face, dynamic.stencil_write_mask[i]) };
    }
    // SAFETY: BLEND_CONSTANTS is dynamic in every pipeline.
    unsafe { vkd.cmd_set_blend_constants(cmd, &dynamic.blend_constants.map(f32::from_bits)) };
}

fn check_state(state: &RasterState) -> Result<()> {
    let out_of_range = |what: &str, value: String, expected: &str| Error::OutOfRange {
        what: what.into(),
        value,
        expected: expected.into(),
    };
    for (i, &d) in state.depth_range.iter().enumerate() {
        if !(0.0..=1.0).contains(&d) {
            return Err(out_of_range(
                &format!("depth_range[{i}]"),
                d.to_string(),
                "a value in [0, 1]",
            ));
        }
    }
    if !(state.point_size.is_finite() && state.point_size > 0.0) {
        return Err(out_of_range(
            "point_size",
            state.point_size.to_string(),
            "a finite size greater than 0",
        ));
    }
    if !(state.line_width.is_finite() && state.line_width > 0.0) {
        return Err(out_of_range(
            "line_width",
            state.line_width.to_string(),
            "a finite width greater than 0",
        ));
    }
    for (name, rect) in [("scissor", state.scissor), ("viewport", state.viewport)] {
        if let Some([_, _, w, h]) = rect {
            if w < 0 || h < 0 {
                return Err(out_of_range(
                    name,
                    format!("{rect:?}"),
                    "a width and height of at least 0",
                ));
            }
        }
    }
    Ok(())
}

impl Pass<'_> {
    /// The target being rendered.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// Records one GL draw.
    pub fn draw(&mut self, draw: &Draw<'_>) -> Result<()> {
        let state = draw.state;
        check_state(state)?;
        if let Some(flags) = draw.edge_flags {
            if flags.len() != draw.vertices.len() {
                return Err(Error::Usage(format!(
                    "{} edge flags for {} vertices",
                    flags.len(),
                    draw.vertices.len()
                )));
            }
        }
        let renderer = &mut *self.renderer;
        let features = *renderer.device.features();
        let hides_edges = draw.edge_flags.is_some_and(|flags| flags.contains(&false));
        let Some(mut plan) = raster::plan_with_edge_flags(
            draw.primitive,
            hides_edges,
            state,
            self.target.formats(),
            &features,
            renderer.overrides,
        ) else {
            renderer.skipped_draws += 1;
            return Ok(());
        };
        let width = self.target.width();
        let height = self.target.height();
        let gl_viewport = state
            .viewport
            .unwrap_or([0, 0, width as i32, height as i32]);
        let Some(vulkan_viewport) = clamp_viewport(
            viewport_to_vulkan(gl_viewport, height),
            &renderer.device.info().limits,
        ) else {
            // A zero-sized viewport (GL: glViewport(x, y, 0, h)) rasterizes nothing.
            renderer.skipped_draws += 1;
            return Ok(());
        };
        let n = draw.vertices.len();
        let flat = state.shade_model == crate::gpu::state::ShadeModel::Flat;
        // Geometry for the chosen path: (topology, vertices to stream, optional indices).
        let (topology, expanded, indices): (Topology, Option<Vec<ColorVertex>>, Option<Vec<u32>>) =
            match plan.path {
                GeometryPath::Native if draw.primitive.draws_all_natively(n) => {
                    // Complete native primitives draw straight from the vertices.
                    let topology = draw
                        .primitive
                        .native_topology()
                        .unwrap_or(Topology::PointList);
                    (topology, None, None)
                }
                GeometryPath::Native => {
                    let native = primitive::to_native(draw.primitive, n, flat);
                    if native.indices.is_empty() {
                        renderer.skipped_draws += 1;
                        return Ok(());
                    }
                    // Native primitives given complete draw without an index buffer.
                    let identity = native.indices.len() == n
                        && native
                            .indices
                            .iter()
                            .enumerate()
                            .all(|(i, &v)| v as usize == i);
                    (native.topology, None, (!identity).then_some(native.indices))
                }
                GeometryPath::PolygonModes | GeometryPath::FlatExpanded
                    if draw.primitive.is_polygonal() =>
                {
                    let tris = primitive::to_triangles(draw.primitive, n, draw.edge_flags);
                    let mut out = Vec::with_capacity(tris.len() * 3);
                    for t in &tris {
                        let provoking = draw.vertices[t.vertices[2] as usize].color;
                        for k in 0..3 {
                            let mut v = draw.vertices[t.vertices[k] as usize];
                            if plan.path == GeometryPath::FlatExpanded {
                                v.color = provoking;
                            }
                            v.flags = if t.edges[k] { FLAG_EDGE } else { 0 }
                                | if t.points[k] { FLAG_POINT } else { 0 };
                            out.push(v);
                        }
                    }
                    (Topology::TriangleList, Some(out), None)
                }
                GeometryPath::PolygonModes | GeometryPath::FlatExpanded => {
                    if draw.primitive == Primitive::Points {
                        (Topology::PointList, None, None)
                    } else {
                        let segments = primitive::to_segments(draw.primitive, n);
                        let mut out = Vec::with_capacity(segments.len() * 2);
                        for s in &segments {
                            let provoking = draw.vertices[s[1] as usize].color;
                            for &i in s {
                                out.push(ColorVertex {
                                    color: provoking,
                                    ..draw.vertices[i as usize]
                                });
                            }
                        }
                        (Topology::LineList, Some(out), None)
                    }
                }
            };
        let vertices: &[ColorVertex] = expanded.as_deref().unwrap_or(draw.vertices);
        let (topology, indices) = if topology == Topology::TriangleFan && !features.triangle_fans {
            // Portability devices may lack fans: the same triangles, provoking vertex kept.
            let fan = indices.unwrap_or_else(|| (0..vertices.len() as u32).collect());
            (Topology::TriangleList, Some(primitive::fan_to_list(&fan)))
        } else {
            (topology, indices)
        };
        if vertices.is_empty() {
            renderer.skipped_draws += 1;
            return Ok(());
        }
        plan.pipeline.topology = topology;
        let rasterizes_lines = matches!(topology, Topology::LineList | Topology::LineStrip)
            || (topology.is_triangles() && plan.pipeline.polygon_mode == PolygonMode::Line);
        if !rasterizes_lines {
            // The width is meaningless there (the polygon-mode shader gets it as a push
            // constant); 1.0 keeps such draws valid without wideLines.
            plan.pipeline.line_width = crate::gpu::state::F32Bits::new(1.0);
        } else if features.bresenham_lines {
            // GL's aliased lines follow the diamond-exit rule, which is Vulkan's Bresenham mode.
            plan.pipeline.line_rasterization = LineRasterization::Bresenham;
        }

        let native_points = topology == Topology::PointList
            || (topology.is_triangles() && plan.pipeline.polygon_mode == PolygonMode::Point);
        if native_points && state.point_size != 1.0 && !plan.pipeline.program.uses_geometry_shader()
        {
            if !features.large_points {
                return Err(renderer
                    .device
                    .unsupported("largePoints", format!("point_size = {}", state.point_size)));
            }
            let [lo, hi] = renderer.device.info().limits.point_size_range;
            if state.point_size < lo || state.point_size > hi {
                return Err(Error::OutOfRange {
                    what: "point_size".into(),
                    value: state.point_size.to_string(),
                    expected: format!(
                        "{lo}..={hi} (pointSizeRange of {})",
                        renderer.device.info().name
                    ),
                });
            }
        }
        let pipeline = renderer.pipelines.get(&plan.pipeline)?;

        let serial = renderer.commands.open_serial()?;
        let completed = renderer.commands.completed_serial();
        let vertex_slice =
            renderer
                .stream
                .push(bytemuck::cast_slice(vertices), serial, completed)?;
        let index_slice = match &indices {
            Some(indices) => Some(renderer.stream.push(
                bytemuck::cast_slice(indices),
                serial,
                completed,
            )?),
            None => None,
        };

        let [vx, vy, vw, vh] = vulkan_viewport;
        let viewport = vk::Viewport {
            x: vx,
            y: vy,
            width: vw,
            height: vh,
            min_depth: state.depth_range[0],
            max_depth: state.depth_range[1],
        };
        let scissor = scissor_rect(state.scissor, width, height);
        let mvp = gl_to_vulkan_clip() * draw.projection * draw.modelview;
        let push = PushConstants {
            mvp: mvp.to_cols_array(),
            viewport: [vx, vy, vw, vh],
            point_size: state.point_size,
            line_width: state.line_width,
            face_modes: plan.face_modes,
            reserved: 0,
        };
        let vkd = renderer.device.handle();
        let cmd = self.cmd;
        if pipeline != self.bound_pipeline {
            // SAFETY: `cmd` is inside a render pass compatible with the pipeline's.
            unsafe { vkd.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline) };
            self.bound_pipeline = pipeline;
        }
        let dynamic = plan.pipeline.dynamic();
        if self.last_dynamic != Some(dynamic) {
            record_dynamic_state(vkd, cmd, &dynamic);
            self.last_dynamic = Some(dynamic);
        }
        // Dynamic state and push constants persist across binds of pipelines that all declare
        // them (every pipeline of the cache shares the layout and dynamic states), so only
        // changes are recorded.
        let viewport_key = [vx, vy, vw, vh, viewport.min_depth, viewport.max_depth];
        if self.last_viewport != Some(viewport_key) {
            // SAFETY: viewport and scissor are dynamic states of every pipeline of the cache;
            // the viewport size is non-negative.
            unsafe { vkd.cmd_set_viewport(cmd, 0, &[viewport]) };
            self.last_viewport = Some(viewport_key);
        }
        let scissor_key = [
            scissor.offset.x,
            scissor.offset.y,
            scissor.extent.width as i32,
            scissor.extent.height as i32,
        ];
        if self.last_scissor != Some(scissor_key) {
            // SAFETY: as above; the scissor lies inside the framebuffer.
            unsafe { vkd.cmd_set_scissor(cmd, 0, &[scissor]) };
            self.last_scissor = Some(scissor_key);
        }
        if self.last_push != Some(push) {
            self.last_push = Some(push);
            // SAFETY: the range matches the layout's push-constant range.
            unsafe {
                vkd.cmd_push_constants(
                    cmd,
                    renderer.pipelines.layout(),
                    renderer.pipelines.push_constant_stages(),
                    0,
                    bytemuck::bytes_of(&push),
                )
            };
        }
        // SAFETY: the stream chunk stays alive and unmodified until this submission completes.
        unsafe {
            vkd.cmd_bind_vertex_buffers(cmd, 0, &[vertex_slice.buffer], &[vertex_slice.offset])
        };
        match (index_slice, &indices) {
            (Some(slice), Some(indices)) => {
                // SAFETY: as above; indices are in range of the streamed vertices.
                unsafe {
                    vkd.cmd_bind_index_buffer(
                        cmd,
                        slice.buffer,
                        slice.offset,
                        vk::IndexType::UINT32,
                    )
                };
                // SAFETY: as above.
                unsafe { vkd.cmd_draw_indexed(cmd, indices.len() as u32, 1, 0, 0, 0) };
            }
            _ => {
                // SAFETY: the vertex buffer holds `vertices.len()` vertices.
                unsafe { vkd.cmd_draw(cmd, vertices.len() as u32, 1, 0, 0) };
            }
        }
        renderer.draws += 1;
        Ok(())
    }

    /// Ends the render pass.
    pub fn end(mut self) -> Result<()> {
        self.end_render_pass();
        Ok(())
    }

    fn end_render_pass(&mut self) {
        if !self.ended {
            // SAFETY: the pass was begun on this command buffer and not ended yet.
            unsafe { self.renderer.device.handle().cmd_end_render_pass(self.cmd) };
            self.ended = true;
        }
    }
}

impl Drop for Pass<'_> {
    fn drop(&mut self) {
        self.end_render_pass();
    }
}

/// Brings a Vulkan viewport rectangle inside the device's limits: GL clamps the size to
/// GL_MAX_VIEWPORT_DIMS; the origin is kept within viewportBoundsRange (GL leaves such extreme
/// origins implementation-defined). `None` when the viewport has no area.
pub fn clamp_viewport(viewport: [f32; 4], limits: &crate::gpu::Limits) -> Option<[f32; 4]> {
    let [x, y, w, h] = viewport;
    let w = w.min(limits.max_viewport_dimensions[0] as f32);
    let h = h.min(limits.max_viewport_dimensions[1] as f32);
    if w <= 0.0 || h <= 0.0 {
        return None;
    }
    let [lo, hi] = limits.viewport_bounds_range;
    Some([
        x.clamp(lo, (hi - w).max(lo)),
        y.clamp(lo, (hi - h).max(lo)),
        w,
        h,
    ])
}

/// GL scissor box (origin bottom-left) → Vulkan scissor (origin top-left), clipped to the
/// framebuffer; `None` is the whole framebuffer.
pub fn scissor_rect(scissor: Option<[i32; 4]>, width: u32, height: u32) -> vk::Rect2D {
    let Some([x, y, w, h]) = scissor else {
        return vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent: vk::Extent2D { width, height },
        };
    };
    let (fw, fh) = (i64::from(width), i64::from(height));
    let x0 = i64::from(x).clamp(0, fw);
    let x1 = (i64::from(x) + i64::from(w)).clamp(0, fw);
    // GL rows y..y+h counted from the bottom are Vulkan rows fh-(y+h)..fh-y from the top.
    let top = (fh - (i64::from(y) + i64::from(h))).clamp(0, fh);
    let bottom = (fh - i64::from(y)).clamp(0, fh);
    vk::Rect2D {
        offset: vk::Offset2D {
            x: x0 as i32,
            y: top as i32,
        },
        extent: vk::Extent2D {
            width: (x1 - x0).max(0) as u32,
            height: (bottom - top).max(0) as u32,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scissor_flips_to_a_top_left_origin_and_clips() {
        let r = scissor_rect(Some([10, 20, 30, 40]), 100, 100);
        assert_eq!(
            (r.offset.x, r.offset.y, r.extent.width, r.extent.height),
            (10, 40, 30, 40)
        );
        let r = scissor_rect(Some([-10, -10, 50, 50]), 100, 100);
        assert_eq!(
            (r.offset.x, r.offset.y, r.extent.width, r.extent.height),
            (0, 60, 40, 40)
        );
        let r = scissor_rect(Some([200, 0, 10, 10]), 100, 100);
        assert_eq!(r.extent.width, 0);
    }
}
