//! Depth peeling (textbook 5.4, last paragraph; SPEC L5): order-independent transparency,
//! front to back, one depth layer per pass with two depth buffers ping-ponged.
//!
//! After the main pass has drawn the opaque scene:
//! 1. the opaque objects are drawn once more, depth only, into a sampled depth buffer
//!    (`opaque`), in the peeling depth format;
//! 2. layer k draws every transparent object into `layers[k % 2]` (colour cleared to 0,
//!    depth to 1, depth test LESS) with `Program::Color { peel }`, which discards fragments at
//!    or in front of the depth of layer k − 1 (sampled from `layers[(k + 1) % 2]`; layer 0
//!    has no such bound, `Peel::First`) and at or behind the opaque depth: the test leaves,
//!    per pixel, the nearest fragment behind the previous layer. Layers are drawn with the
//!    depth test on whatever the object's state says (the test is what orders them); sorted
//!    transparency keeps the object's own depth test;
//! 3. the layer is composited under the layers before it into `accumulation` (half-float,
//!    premultiplied): C += (1 − A) a c, A += (1 − A) a (`shaders/peel_under.frag`);
//! 4. an occlusion query counts the layer's samples; when it counts none, every fragment
//!    has been peeled and the loop ends (else it ends after `layers` layers, dropping the
//!    farthest ones);
//! 5. the accumulation is blended over the target: C = C_acc + (1 − A_acc) C_target
//!    (`shaders/peel_resolve.frag`).
//!
//! The result is that of sorting every fragment per pixel and compositing back to front with
//! the over operator (5.18) on colour and coverage on alpha (`BlendState::over_coverage`,
//! as sorted transparency blends): `A_acc + (1 − A_acc) A`.
//!
//! Fragments of two surfaces at exactly the same depth in one pixel are peeled once (the
//! second is discarded as "not behind" the first): pixels on an intersection line, and all of
//! a transparent surface coplanar with another (a decal) where they overlap.

use std::sync::Arc;

use ash::vk;

use super::{
    draw_object, is_transparent, Frame, FrameReport, FrameResources, ObjectDraw, Result, Stage,
    Technique,
};
use crate::gpu::query::{QueryKind, QueryPool};
use crate::gpu::render_pass::{Load, RenderPassDesc};
use crate::gpu::shader::spirv;
use crate::gpu::state::{BlendFactor, BlendState, ColorMask, CompareFunc, StencilState};
use crate::gpu::{
    Binding, CustomPipeline, CustomPipelineDesc, DescriptorPool, DescriptorSetLayout, Error, Peel,
    Result as GpuResult, Sampler,
};
use crate::render::pass::Pass;
use crate::render::renderer::{Clear, Renderer};
use crate::render::target::{Target, TargetDesc};

/// The depth format of the peeling buffers: exact floats, so a fragment compares equal to the
/// depth it wrote in the layer before. Sampling and depth-attachment use are both required.
pub const PEEL_DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Most layers a frame may ask for.
pub const MAX_LAYERS: u32 = 64;

/// Depth peeling of the transparent objects (any vertex alpha < 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DepthPeeling {
    /// Most layers peeled, 1..=[`MAX_LAYERS`].
    pub layers: u32,
    /// Wait for each layer's occlusion query and stop at the first empty layer. Without it
    /// exactly `layers` layers are drawn in one submission (what the benchmarks time).
    pub early_end: bool,
}

impl DepthPeeling {
    fn check(&self) -> Result<()> {
        if !(1..=MAX_LAYERS).contains(&self.layers) {
            return Err(Error::OutOfRange {
                what: "transparency.layers".into(),
                value: self.layers.to_string(),
                expected: format!("1..={MAX_LAYERS}"),
            }
            .into());
        }
        Ok(())
    }
}

/// Depth peeling's attachments, descriptor sets, composite pipelines and queries, made for
/// one target size and format and reused while they match.
pub struct PeelResources {
    size: (u32, u32),
    target_formats: RenderPassDesc,
    layers: [Target; 2],
    opaque: Target,
    accumulation: Target,
    sampler: Arc<Sampler>,
    peel_pool: Arc<DescriptorPool>,
    /// `peel_sets[k]`: previous-layer depth `layers[1 − k]`, opaque depth.
    peel_sets: [vk::DescriptorSet; 2],
    composite_pool: Arc<DescriptorPool>,
    layer_color_sets: [vk::DescriptorSet; 2],
    accumulation_set: vk::DescriptorSet,
    under: Arc<CustomPipeline>,
    resolve: Arc<CustomPipeline>,
    queries: Arc<QueryPool>,
}

impl PeelResources {
    fn new(renderer: &Renderer, target: &Target) -> GpuResult<Self> {
        let device = renderer.device();
        let (width, height) = (target.width(), target.height());
        let peel_target = |color: vk::Format, depth: Option<vk::Format>| {
            renderer.create_target_with(TargetDesc {
                width,
                height,
                color_format: color,
                depth_stencil: depth.map(Some),
                sampled: true,
            })
        };
        let unsupported = |e: Error| match e {
            Error::Unsupported { .. } => device.unsupported(
                format!("{PEEL_DEPTH_FORMAT:?} as a sampled depth attachment"),
                "depth peeling",
            ),
            other => other,
        };
        let layer_color = vk::Format::R8G8B8A8_UNORM;
        let layers = [
            peel_target(layer_color, Some(PEEL_DEPTH_FORMAT)).map_err(unsupported)?,
            peel_target(layer_color, Some(PEEL_DEPTH_FORMAT)).map_err(unsupported)?,
        ];
        let opaque = peel_target(layer_color, Some(PEEL_DEPTH_FORMAT)).map_err(unsupported)?;
        // Half floats keep the accumulated layers from rounding at every composite; the
        // format's blending is required by Vulkan.
        let accumulation = peel_target(vk::Format::R16G16B16A16_SFLOAT, None)?;
        let sampler = Arc::new(Sampler::nearest(device, "depth peeling")?);

        let technique_layout = renderer.pipelines.technique_set_layout();
        let peel_pool = Arc::new(DescriptorPool::for_layout(device, technique_layout, 2)?);
        let mut peel_sets = [vk::DescriptorSet::null(); 2];
        for (k, set) in peel_sets.iter_mut().enumerate() {
            *set = peel_pool.allocate(technique_layout)?;
            let previous = layers[1 - k]
                .depth_stencil()
                .ok_or_else(|| Error::Usage("peel layer without depth".into()))?;
            peel_pool.write_sampled_image(*set, 0, &sampler, previous);
            let opaque_depth = opaque
                .depth_stencil()
                .ok_or_else(|| Error::Usage("opaque depth target without depth".into()))?;
            peel_pool.write_sampled_image(*set, 1, &sampler, opaque_depth);
        }

        let composite_layout = Arc::new(DescriptorSetLayout::new(
            device,
            "depth peeling composite",
            &[Binding {
                binding: 0,
                kind: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                stages: vk::ShaderStageFlags::FRAGMENT,
            }],
        )?);
        let composite_pool = Arc::new(DescriptorPool::for_layout(device, &composite_layout, 3)?);
        let mut layer_color_sets = [vk::DescriptorSet::null(); 2];
        for (set, layer) in layer_color_sets.iter_mut().zip(&layers) {
            *set = composite_pool.allocate(&composite_layout)?;
            composite_pool.write_sampled_image(*set, 0, &sampler, layer.color());
        }
        let accumulation_set = composite_pool.allocate(&composite_layout)?;
        composite_pool.write_sampled_image(accumulation_set, 0, &sampler, accumulation.color());

        let composite = |name: &str, fragment, into: &Target, blend| -> GpuResult<CustomPipeline> {
            let render_pass = into.render_pass(device, Load::Keep, Load::Keep, Load::Keep)?;
            CustomPipeline::new(
                device,
                &CustomPipelineDesc {
                    name,
                    vertex: ("fullscreen.vert", spirv::FULLSCREEN_VERT),
                    fragment,
                    bindings: &[],
                    attributes: &[],
                    topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                    set_layouts: &[Arc::clone(&composite_layout)],
                    push_constant_bytes: 0,
                    render_pass: render_pass.raw(),
                    blend: Some(blend),
                },
            )
        };
        let under = Arc::new(composite(
            "depth peeling: layer under the accumulation",
            ("peel_under.frag", spirv::PEEL_UNDER_FRAG),
            &accumulation,
            BlendState::func(BlendFactor::OneMinusDstAlpha, BlendFactor::One),
        )?);
        let resolve = Arc::new(composite(
            "depth peeling: accumulation over the target",
            ("peel_resolve.frag", spirv::PEEL_RESOLVE_FRAG),
            target,
            BlendState::func(BlendFactor::One, BlendFactor::OneMinusSrcAlpha),
        )?);
        let queries = renderer.create_queries(QueryKind::Occlusion, MAX_LAYERS)?;
        Ok(Self {
            size: (width, height),
            target_formats: target.formats(),
            layers,
            opaque,
            accumulation,
            sampler,
            peel_pool,
            peel_sets,
            composite_pool,
            layer_color_sets,
            accumulation_set,
            under,
            resolve,
            queries,
        })
    }

    /// Whether these resources serve `target` of `renderer`: same device (sets and pipelines
    /// belong to one), size and formats.
    fn fits(&self, renderer: &Renderer, target: &Target) -> bool {
        Arc::ptr_eq(self.sampler.device(), renderer.device())
            && self.size == (target.width(), target.height())
            && self.target_formats == target.formats()
    }

    /// Keeps what the recorded commands read alive until their submission completed.
    fn keep_alive(&self, pass: &mut Pass<'_>) -> GpuResult<()> {
        pass.keep_alive(Arc::clone(&self.sampler))?;
        pass.keep_alive(Arc::clone(&self.peel_pool))?;
        pass.keep_alive(Arc::clone(&self.composite_pool))?;
        pass.keep_alive(Arc::clone(&self.under))?;
        pass.keep_alive(Arc::clone(&self.resolve))?;
        for target in self.layers.iter().chain([&self.opaque, &self.accumulation]) {
            pass.keep_alive(Arc::clone(&target.inner))?;
        }
        Ok(())
    }
}

/// Records a full-screen composite: `pipeline` reading `set`.
fn composite(
    pass: &mut Pass<'_>,
    pipeline: &CustomPipeline,
    set: vk::DescriptorSet,
) -> GpuResult<()> {
    // The set matches the pipeline's set 0, its image is in SHADER_READ_ONLY_OPTIMAL
    // (Renderer::sample_image before the pass) and stays alive until the submission
    // completed (PeelResources::keep_alive).
    pass.record_custom(pipeline, &[set], |vkd, cmd| {
        // SAFETY: three vertices of the full-screen triangle, no vertex buffers.
        unsafe { vkd.cmd_draw(cmd, 3, 1, 0, 0) };
    })
}

impl Technique for DepthPeeling {
    fn name(&self) -> &'static str {
        "depth peeling"
    }

    fn claims(&self, frame: &Frame<'_>, index: usize) -> bool {
        is_transparent(&frame.objects[index])
    }

    fn stage(&self) -> Stage {
        // Nothing is drawn in the main pass.
        Stage::AfterOpaque
    }

    fn record(&self, _pass: &mut Pass<'_>, _frame: &Frame<'_>, _owned: &[usize]) -> Result<()> {
        self.check()
    }

    fn after_main_pass(
        &self,
        renderer: &mut Renderer,
        target: &Target,
        frame: &Frame<'_>,
        owned: &[usize],
        resources: &mut FrameResources,
        report: &mut FrameReport,
    ) -> Result<()> {
        self.check()?;
        if owned.is_empty() {
            return Ok(());
        }
        if !resources
            .peel
            .as_ref()
            .is_some_and(|r| r.fits(renderer, target))
        {
            resources.peel = Some(PeelResources::new(renderer, target)?);
        }
        let Some(res) = resources.peel.as_ref() else {
            return Ok(());
        };
        renderer.reset_queries(&res.queries)?;

        // 1. The opaque depth, in the peeling format.
        {
            let clear = Clear {
                color: Some([0.0; 4]),
                depth: Some(1.0),
                stencil: None,
            };
            let mut pass = renderer.begin_pass(&res.opaque, &clear)?;
            for (index, object) in frame.objects.iter().enumerate() {
                if owned.contains(&index) {
                    continue;
                }
                let mut state = object.state;
                state.color_mask = ColorMask([false; 4]);
                state.blend = None;
                state.stencil = StencilState::default();
                draw_object(&mut pass, frame, index, &ObjectDraw::plain(state))?;
            }
            pass.end()?;
        }
        // The "layer before the first" is at depth 0: everything is behind it.
        let nothing_peeled = Clear {
            color: Some([0.0; 4]),
            depth: Some(0.0),
            stencil: None,
        };
        renderer
            .begin_pass(&res.layers[1], &nothing_peeled)?
            .end()?;

        let layer_clear = Clear {
            color: Some([0.0; 4]),
            depth: Some(1.0),
            stencil: None,
        };
        for k in 0..self.layers {
            let current = (k % 2) as usize;
            let previous = 1 - current;
            for image in [
                res.layers[previous].depth_stencil(),
                res.opaque.depth_stencil(),
            ]
            .into_iter()
            .flatten()
            {
                renderer.sample_image(image)?;
            }
            {
                let mut pass = renderer.begin_pass(&res.layers[current], &layer_clear)?;
                res.keep_alive(&mut pass)?;
                let layer = if k == 0 { Peel::First } else { Peel::Next };
                pass.set_depth_peeling(Some((res.peel_sets[current], layer)))?;
                pass.begin_occlusion(&res.queries, k)?;
                let drawn = owned.iter().try_for_each(|&index| {
                    let mut state = frame.objects[index].state;
                    state.depth_test = true;
                    state.depth_func = CompareFunc::Less;
                    state.depth_mask = true;
                    state.blend = None;
                    state.color_mask = ColorMask::default();
                    state.stencil = StencilState::default();
                    draw_object(&mut pass, frame, index, &ObjectDraw::plain(state))
                });
                // The query ends even when a draw failed: the command buffer stays valid.
                pass.end_occlusion(&res.queries, k)?;
                pass.set_depth_peeling(None)?;
                pass.end()?;
                drawn?;
            }
            renderer.sample_image(res.layers[current].color())?;
            {
                let clear = if k == 0 {
                    Clear {
                        color: Some([0.0; 4]),
                        depth: None,
                        stencil: None,
                    }
                } else {
                    Clear::none()
                };
                let mut pass = renderer.begin_pass(&res.accumulation, &clear)?;
                res.keep_alive(&mut pass)?;
                composite(&mut pass, &res.under, res.layer_color_sets[current])?;
                pass.end()?;
            }
            report.peel_layers = k + 1;
            if self.early_end {
                renderer.finish()?;
                let samples = res.queries.samples_passed(k, 1)?[0];
                report.peel_samples.push(samples);
                if samples == 0 {
                    break;
                }
            }
        }

        renderer.sample_image(res.accumulation.color())?;
        let mut pass = renderer.begin_pass(target, &Clear::none())?;
        res.keep_alive(&mut pass)?;
        composite(&mut pass, &res.resolve, res.accumulation_set)?;
        Ok(pass.end()?)
    }
}
