//! Explicit `VkRenderPass` and `VkFramebuffer` objects.
//!
//! Attachments enter and leave a render pass in their attachment-optimal layout; every other
//! layout change is an explicit barrier recorded by `Image::transition`. The external
//! dependency orders attachment writes of an earlier pass before this pass's loads, clears and
//! writes.

use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::error::{Result, VkResultExt};

/// What happens to an attachment's contents when the pass begins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Load {
    /// Cleared to the pass's clear value (GL: glClear).
    Clear,
    /// Kept from before.
    Keep,
    /// Undefined; the pass overwrites every pixel it reads.
    DontCare,
}

impl Load {
    fn op(self) -> vk::AttachmentLoadOp {
        match self {
            Self::Clear => vk::AttachmentLoadOp::CLEAR,
            Self::Keep => vk::AttachmentLoadOp::LOAD,
            Self::DontCare => vk::AttachmentLoadOp::DONT_CARE,
        }
    }
}

/// Formats and load operations of a single-subpass render pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RenderPassDesc {
    /// Colour attachment format and its load.
    pub color: Option<(vk::Format, Load)>,
    /// Depth/stencil attachment format and the loads of its depth and stencil aspects.
    pub depth_stencil: Option<(vk::Format, Load, Load)>,
}

impl RenderPassDesc {
    /// The same formats with every load set to `Keep`: the canonical pass pipelines are built
    /// against (load operations do not affect compatibility).
    pub fn compatible(&self) -> Self {
        Self {
            color: self.color.map(|(format, _)| (format, Load::Keep)),
            depth_stencil: self
                .depth_stencil
                .map(|(format, _, _)| (format, Load::Keep, Load::Keep)),
        }
    }
}

/// A `VkRenderPass`, destroyed in `Drop`.
pub struct RenderPass {
    device: Arc<Device>,
    raw: vk::RenderPass,
    desc: RenderPassDesc,
}

impl RenderPass {
    /// Creates a one-subpass render pass.
    pub fn new(device: &Arc<Device>, desc: RenderPassDesc) -> Result<Self> {
        let mut attachments = Vec::new();
        let mut color_ref = None;
        let mut depth_ref = None;
        if let Some((format, load)) = desc.color {
            color_ref = Some(
                vk::AttachmentReference::default()
                    .attachment(attachments.len() as u32)
                    .layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            );
            attachments.push(
                vk::AttachmentDescription::default()
                    .format(format)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .load_op(load.op())
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                    .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .initial_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            );
        }
        if let Some((format, depth_load, stencil_load)) = desc.depth_stencil {
            depth_ref = Some(
                vk::AttachmentReference::default()
                    .attachment(attachments.len() as u32)
                    .layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
            );
            attachments.push(
                vk::AttachmentDescription::default()
                    .format(format)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .load_op(depth_load.op())
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .stencil_load_op(stencil_load.op())
                    .stencil_store_op(vk::AttachmentStoreOp::STORE)
                    .initial_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
                    .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
            );
        }
        let color_refs: Vec<_> = color_ref.into_iter().collect();
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs);
        if let Some(depth_ref) = depth_ref.as_ref() {
            subpass = subpass.depth_stencil_attachment(depth_ref);
        }
        let attachment_stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
            | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
            | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
        let dependency = vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(attachment_stages)
            .dst_stage_mask(attachment_stages)
            .src_access_mask(
                vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                    | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
            )
            .dst_access_mask(
                vk::AccessFlags::COLOR_ATTACHMENT_READ
                    | vk::AccessFlags::COLOR_ATTACHMENT_WRITE
                    | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ
                    | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE,
            );
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(std::slice::from_ref(&subpass))
            .dependencies(std::slice::from_ref(&dependency));
        // SAFETY: the arrays referenced by `info` are locals that outlive the call.
        let raw =
            unsafe { device.handle().create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;
        device.set_name(raw, &format!("render pass {desc:?}"));
        Ok(Self {
            device: Arc::clone(device),
            raw,
            desc,
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::RenderPass {
        self.raw
    }

    /// Its description.
    pub fn desc(&self) -> &RenderPassDesc {
        &self.desc
    }
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        // SAFETY: owners keep render passes alive past the command buffers that use them.
        unsafe { self.device.handle().destroy_render_pass(self.raw, None) };
    }
}

/// A `VkFramebuffer`, destroyed in `Drop`. Its owner keeps the views it names alive.
pub struct Framebuffer {
    device: Arc<Device>,
    raw: vk::Framebuffer,
    width: u32,
    height: u32,
}

impl Framebuffer {
    /// Creates a framebuffer for `render_pass` over `views` (in attachment order). Crate-only:
    /// the views must be live attachments of this size and formats, which `Target` ensures.
    pub(crate) fn new(
        device: &Arc<Device>,
        render_pass: &RenderPass,
        views: &[vk::ImageView],
        width: u32,
        height: u32,
        name: &str,
    ) -> Result<Self> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass.raw())
            .attachments(views)
            .width(width)
            .height(height)
            .layers(1);
        // SAFETY: the views are live, match the pass's attachments and have this size.
        let raw =
            unsafe { device.handle().create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
        device.set_name(raw, name);
        Ok(Self {
            device: Arc::clone(device),
            raw,
            width,
            height,
        })
    }

    /// The raw handle.
    pub fn raw(&self) -> vk::Framebuffer {
        self.raw
    }

    /// Size in pixels.
    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D {
            width: self.width,
            height: self.height,
        }
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: the owner keeps the framebuffer alive past the work that uses it.
        unsafe { self.device.handle().destroy_framebuffer(self.raw, None) };
    }
}
