//! Graphics pipelines outside the GL-state cache: a technique's own shaders, vertex layout
//! and descriptor sets (e.g. vertex blending's readback pass, depth peeling's composites).
//! Fixed state: no depth or stencil test, one colour attachment with optional blending,
//! dynamic viewport and scissor.

use std::ffi::CStr;
use std::sync::Arc;

use ash::vk;

use super::conv;
use super::descriptor::DescriptorSetLayout;
use super::device::Device;
use super::error::{Error, Result, VkResultExt};
use super::shader::ShaderModule;
use super::state::BlendState;

/// What a [`CustomPipeline`] is made of.
pub struct CustomPipelineDesc<'a> {
    /// Debug name.
    pub name: &'a str,
    /// Vertex shader SPIR-V (`gpu::shader::spirv::*`) and its name.
    pub vertex: (&'static str, &'static [u8]),
    /// Fragment shader SPIR-V and its name.
    pub fragment: (&'static str, &'static [u8]),
    /// Vertex bindings.
    pub bindings: &'a [vk::VertexInputBindingDescription],
    /// Vertex attributes.
    pub attributes: &'a [vk::VertexInputAttributeDescription],
    /// Topology.
    pub topology: vk::PrimitiveTopology,
    /// Descriptor set layouts, set 0 first.
    pub set_layouts: &'a [Arc<DescriptorSetLayout>],
    /// Push-constant bytes visible to the vertex and fragment stages (0: none).
    pub push_constant_bytes: u32,
    /// A render pass compatible with the ones it will be used in.
    pub render_pass: vk::RenderPass,
    /// Blending into the colour attachment (`None`: written as is).
    pub blend: Option<BlendState>,
}

/// A pipeline and its layout, destroyed in `Drop`; keeps its descriptor set layouts alive.
/// Owners keep it alive (e.g. `Commands::keep_alive`) while submitted work binds it.
pub struct CustomPipeline {
    device: Arc<Device>,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    _set_layouts: Vec<Arc<DescriptorSetLayout>>,
}

const ENTRY: &CStr = c"main";

impl CustomPipeline {
    /// Creates it.
    pub fn new(device: &Arc<Device>, desc: &CustomPipelineDesc<'_>) -> Result<Self> {
        let vkd = device.handle();
        let raw_sets: Vec<vk::DescriptorSetLayout> =
            desc.set_layouts.iter().map(|l| l.raw()).collect();
        let range = vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
            offset: 0,
            size: desc.push_constant_bytes,
        };
        let limit = device.info().limits.max_push_constants_size;
        if desc.push_constant_bytes > limit {
            return Err(Error::OutOfRange {
                what: format!("push constants of {}", desc.name),
                value: desc.push_constant_bytes.to_string(),
                expected: format!("at most maxPushConstantsSize = {limit}"),
            });
        }
        let ranges: &[vk::PushConstantRange] = if desc.push_constant_bytes > 0 {
            std::slice::from_ref(&range)
        } else {
            &[]
        };
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&raw_sets)
            .push_constant_ranges(ranges);
        // SAFETY: valid device; the set layouts are alive; the range fits the device limit.
        let layout =
            unsafe { vkd.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        let mut this = Self {
            device: Arc::clone(device),
            layout,
            pipeline: vk::Pipeline::null(),
            _set_layouts: desc.set_layouts.to_vec(),
        };
        let vertex = ShaderModule::new(device, desc.vertex.0, desc.vertex.1)?;
        let fragment = ShaderModule::new(device, desc.fragment.0, desc.fragment.1)?;
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex.raw())
                .name(ENTRY),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment.raw())
                .name(ENTRY),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(desc.bindings)
            .vertex_attribute_descriptions(desc.attributes);
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
        let viewport_state = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth_stencil = vk::PipelineDepthStencilStateCreateInfo::default();
        let attachment = conv::map_blend_attachment(desc.blend, [true; 4]);
        let blend = vk::PipelineColorBlendStateCreateInfo::default()
            .attachments(std::slice::from_ref(&attachment))
            .blend_constants(desc.blend.map_or([0.0; 4], |b| b.constant()));
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport_state)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth_stencil)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout)
            .render_pass(desc.render_pass)
            .subpass(0);
        // SAFETY: every referenced object is alive for the call; the render pass has one
        // colour attachment (and maybe depth, which this pipeline leaves untested).
        let created = unsafe {
            vkd.create_graphics_pipelines(
                vk::PipelineCache::null(),
                std::slice::from_ref(&info),
                None,
            )
        };
        this.pipeline = match created {
            Ok(pipelines) => pipelines.into_iter().next().ok_or_else(|| {
                Error::Usage("vkCreateGraphicsPipelines returned no pipeline".into())
            })?,
            Err((_, result)) => {
                return Err(Error::Vulkan {
                    call: "vkCreateGraphicsPipelines",
                    result,
                })
            }
        };
        device.set_name(this.pipeline, desc.name);
        Ok(this)
    }

    /// The pipeline.
    pub fn raw(&self) -> vk::Pipeline {
        self.pipeline
    }

    /// Its layout (for binding descriptor sets and push constants).
    pub fn layout(&self) -> vk::PipelineLayout {
        self.layout
    }
}

impl Drop for CustomPipeline {
    fn drop(&mut self) {
        let vkd = self.device.handle();
        if self.pipeline != vk::Pipeline::null() {
            // SAFETY: owners keep the pipeline alive until work binding it has completed.
            unsafe { vkd.destroy_pipeline(self.pipeline, None) };
        }
        // SAFETY: as above; no pipeline is being created with it.
        unsafe { vkd.destroy_pipeline_layout(self.layout, None) };
    }
}
