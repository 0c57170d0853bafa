//! The mip chain without linear blits: `shaders/mip_box_{1,2,3}d.comp`, the same 2×2 (2×2×2)
//! box filter as the blit chain, level by level.
//!
//! Why a compute shader and not a render pass: a render pass would need the format to be a
//! colour attachment, and 3D levels would need one pass per slice. Why a storage buffer and
//! not a storage image: sRGB formats are almost never storage images, and the sampled read
//! decodes sRGB for free; the shader encodes what it writes, and a buffer-to-image copy puts
//! the bytes into the level. A pipeline is made per generation: this path only runs where a
//! format cannot be blitted, which no common device has for 8-bit formats.

use std::sync::Arc;

use ash::vk;

use super::{level_extent, texel_count, Dims, Scope, Texture, TRANSFER_READ, TRANSFER_WRITE};
use crate::gpu::buffer::{Buffer, BufferDesc, MemoryKind};
use crate::gpu::command::Commands;
use crate::gpu::descriptor::{Binding, DescriptorPool, DescriptorSetLayout};
use crate::gpu::device::Device;
use crate::gpu::error::{Result, VkResultExt};
use crate::gpu::image::levels_range;
use crate::gpu::sampler::Sampler;
use crate::gpu::shader::{spirv, ShaderModule};
use crate::gpu::transfer;

/// `local_size_x` of the shaders.
const GROUP_SIZE: u64 = 64;
/// `maxComputeWorkGroupCount[0]` every device offers; the shader loops over the rest.
const MAX_GROUPS: u64 = 65_535;

const COMPUTE_READ: Scope = (
    vk::PipelineStageFlags::COMPUTE_SHADER,
    vk::AccessFlags::SHADER_READ,
);
const COMPUTE_WRITE: Scope = (
    vk::PipelineStageFlags::COMPUTE_SHADER,
    vk::AccessFlags::SHADER_WRITE,
);

/// The shader's push constants (`Params` in `shaders/mip_box.glsl`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    dst_extent: [u32; 4],
    src_extent: [u32; 4],
}

/// The compute pipeline, its layout and its set layout, destroyed in `Drop`.
struct BoxPipeline {
    device: Arc<Device>,
    set_layout: DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

impl BoxPipeline {
    fn new(device: &Arc<Device>, dims: Dims) -> Result<Self> {
        let (name, code) = match dims {
            Dims::One => ("mip_box_1d.comp", spirv::MIP_BOX_1D_COMP),
            Dims::Two => ("mip_box_2d.comp", spirv::MIP_BOX_2D_COMP),
            Dims::Three => ("mip_box_3d.comp", spirv::MIP_BOX_3D_COMP),
        };
        let set_layout = DescriptorSetLayout::new(
            device,
            "mip box filter",
            &[
                Binding {
                    binding: 0,
                    kind: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                    stages: vk::ShaderStageFlags::COMPUTE,
                },
                Binding {
                    binding: 1,
                    kind: vk::DescriptorType::STORAGE_BUFFER,
                    stages: vk::ShaderStageFlags::COMPUTE,
                },
            ],
        )?;
        let module = ShaderModule::new(device, name, code)?;
        let vkd = device.handle();
        let range = vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::COMPUTE,
            offset: 0,
            size: std::mem::size_of::<Params>() as u32,
        };
        let sets = [set_layout.raw()];
        let layout_info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&sets)
            .push_constant_ranges(std::slice::from_ref(&range));
        // SAFETY: valid device and create info; destroyed in Drop.
        let layout = unsafe { vkd.create_pipeline_layout(&layout_info, None) }
            .vk("vkCreatePipelineLayout")?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.raw())
            .name(c"main");
        let info = vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(layout);
        // SAFETY: the module is SPIR-V compiled by build.rs whose interface matches `layout`.
        let created =
            unsafe { vkd.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) };
        let pipeline = match created {
            Ok(pipelines) => pipelines.into_iter().next(),
            Err((_, result)) => {
                // SAFETY: no pipeline uses the layout.
                unsafe { vkd.destroy_pipeline_layout(layout, None) };
                return Err(crate::gpu::Error::Vulkan {
                    call: "vkCreateComputePipelines",
                    result,
                });
            }
        };
        let Some(pipeline) = pipeline else {
            // SAFETY: as above.
            unsafe { vkd.destroy_pipeline_layout(layout, None) };
            return Err(crate::gpu::Error::Usage(
                "vkCreateComputePipelines returned no pipeline".into(),
            ));
        };
        device.set_name(pipeline, name);
        Ok(Self {
            device: Arc::clone(device),
            set_layout,
            layout,
            pipeline,
        })
    }
}

impl Drop for BoxPipeline {
    fn drop(&mut self) {
        // SAFETY: kept alive (Commands::keep_alive) until the work that binds it completed.
        unsafe {
            self.device.handle().destroy_pipeline(self.pipeline, None);
            self.device
                .handle()
                .destroy_pipeline_layout(self.layout, None);
        }
    }
}

/// A view of one mip level, destroyed in `Drop`.
struct LevelView {
    device: Arc<Device>,
    raw: vk::ImageView,
}

impl LevelView {
    fn new(texture: &Texture, level: u32) -> Result<Self> {
        let image = &texture.image;
        let device = image.device();
        let view_type = match texture.dims {
            Dims::One => vk::ImageViewType::TYPE_1D,
            Dims::Two => vk::ImageViewType::TYPE_2D,
            Dims::Three => vk::ImageViewType::TYPE_3D,
        };
        // An identity mapping: the shader averages the stored channels, not GL's view of them.
        let info = vk::ImageViewCreateInfo::default()
            .image(image.raw())
            .view_type(view_type)
            .format(texture.stored.format)
            .subresource_range(levels_range(image.aspect(), level, 1));
        // SAFETY: the image is live and has `level`; the view type matches its type.
        let raw =
            unsafe { device.handle().create_image_view(&info, None) }.vk("vkCreateImageView")?;
        Ok(Self {
            device: Arc::clone(device),
            raw,
        })
    }
}

impl Drop for LevelView {
    fn drop(&mut self) {
        // SAFETY: kept alive until the work that reads it completed.
        unsafe { self.device.handle().destroy_image_view(self.raw, None) };
    }
}

/// Records the chain for `texture`, whose levels are all in TRANSFER_DST_OPTIMAL with level 0
/// filled; leaves every level in SHADER_READ_ONLY_OPTIMAL.
pub(super) fn generate(commands: &mut Commands, texture: &Texture) -> Result<()> {
    let device = Arc::clone(commands.device());
    let levels = texture.levels();
    let pipeline = Arc::new(BoxPipeline::new(&device, texture.dims)?);
    let pool = Arc::new(DescriptorPool::for_layout(
        &device,
        &pipeline.set_layout,
        levels - 1,
    )?);
    let sampler = Arc::new(Sampler::nearest(&device, "mip box filter source")?);
    let channels = texture.stored.stored_channels as u64;
    let srgb = u32::from(texture.stored.is_srgb());
    for level in 1..levels {
        let src = level_extent(texture.extent, level - 1);
        let dst = level_extent(texture.extent, level);
        let bytes = texel_count(dst) * channels;
        let words = bytes.div_ceil(4);
        let view = LevelView::new(texture, level - 1)?;
        let output = Buffer::new(
            &device,
            BufferDesc {
                name: format!("mip level {level} of {}", texture.desc.name),
                size: words * 4,
                usage: vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_SRC,
                memory: MemoryKind::DeviceLocal,
            },
        )?;
        let set = pool.allocate(&pipeline.set_layout)?;
        write_source(&device, set, &sampler, &view);
        pool.write_buffer(set, 1, vk::DescriptorType::STORAGE_BUFFER, &output);
        let cmd = commands.cmd()?;
        texture.level_barrier(
            cmd,
            level - 1,
            1,
            (vk::ImageLayout::TRANSFER_DST_OPTIMAL, TRANSFER_WRITE),
            (vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, COMPUTE_READ),
        );
        let params = Params {
            dst_extent: [dst[0], dst[1], dst[2], channels as u32],
            src_extent: [src[0], src[1], src[2], srgb],
        };
        let groups = words.div_ceil(GROUP_SIZE).min(MAX_GROUPS) as u32;
        let vkd = device.handle();
        // SAFETY: `cmd` records outside a render pass; the set's view is of level − 1, in
        // SHADER_READ_ONLY_OPTIMAL (barrier above); the buffer holds the level's words; the
        // push constants match the layout's range.
        unsafe {
            vkd.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.pipeline);
            vkd.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                pipeline.layout,
                0,
                &[set],
                &[],
            );
            vkd.cmd_push_constants(
                cmd,
                pipeline.layout,
                vk::ShaderStageFlags::COMPUTE,
                0,
                bytemuck::bytes_of(&params),
            );
            vkd.cmd_dispatch(cmd, groups, 1, 1);
        }
        transfer::buffer_barrier(
            commands,
            output.raw(),
            0,
            vk::WHOLE_SIZE,
            COMPUTE_WRITE,
            TRANSFER_READ,
        )?;
        // `level` is in TRANSFER_DST_OPTIMAL since the upload; the buffer holds it, written
        // by the dispatch (barrier above).
        texture.copy_to_level(cmd, &output, level, [0; 3], dst);
        commands.keep_alive(view)?;
        commands.keep_alive(output)?;
    }
    let cmd = commands.cmd()?;
    texture.finish_chain(
        cmd,
        (vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, COMPUTE_READ),
    );
    commands.keep_alive(pipeline)?;
    commands.keep_alive(pool)?;
    commands.keep_alive(sampler)?;
    commands.keep_alive(Arc::clone(&texture.image))
}

/// Points binding 0 of `set` at `view` read through `sampler`.
fn write_source(device: &Device, set: vk::DescriptorSet, sampler: &Sampler, view: &LevelView) {
    let info = vk::DescriptorImageInfo {
        sampler: sampler.raw(),
        image_view: view.raw,
        image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    };
    let write = vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(0)
        .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
        .image_info(std::slice::from_ref(&info));
    // SAFETY: the set was just allocated and is not in use; the view is of a SAMPLED image.
    unsafe {
        device
            .handle()
            .update_descriptor_sets(std::slice::from_ref(&write), &[])
    };
}
