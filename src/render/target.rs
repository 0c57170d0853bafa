//! Offscreen render targets: a colour attachment and, optionally, a depth/stencil attachment,
//! with their framebuffer.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use ash::vk;

use crate::gpu::conv;
use crate::gpu::image::{Image, ImageDesc};
use crate::gpu::render_pass::{Framebuffer, Load, RenderPass, RenderPassDesc};
use crate::gpu::{Device, Error, Result};

/// The default colour format: 8-bit RGBA, like a GL window with destination alpha.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// What a target is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TargetDesc {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour attachment format; must support colour attachment and transfer-source use.
    pub color_format: vk::Format,
    /// Depth/stencil attachment: `Some(None)` is the device's preferred depth/stencil format,
    /// `Some(Some(format))` a given one, `None` no depth or stencil buffer (GL: a visual
    /// without GLUT_DEPTH; the depth test then always passes).
    pub depth_stencil: Option<Option<vk::Format>>,
    /// Whether shaders may sample its attachments (techniques reading an earlier pass's
    /// colour or depth, e.g. depth peeling); the formats must support sampling.
    pub sampled: bool,
}

impl TargetDesc {
    /// RGBA8 colour and the device's depth/stencil format.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            color_format: COLOR_FORMAT,
            depth_stencil: Some(None),
            sampled: false,
        }
    }
}

/// Shared innards, kept alive by submissions that render into the target.
pub(crate) struct TargetInner {
    pub(crate) color: Image,
    pub(crate) depth_stencil: Option<Image>,
    pub(crate) framebuffer: Framebuffer,
    /// Render passes by load operations (formats are fixed per target).
    pub(crate) passes: Mutex<HashMap<RenderPassDesc, Arc<RenderPass>>>,
    pub(crate) formats: RenderPassDesc,
}

/// An offscreen frame (GL: the default framebuffer of a window of this size).
#[derive(Clone)]
pub struct Target {
    pub(crate) inner: Arc<TargetInner>,
}

fn require_format(
    device: &Device,
    format: vk::Format,
    features: vk::FormatFeatureFlags,
    role: &str,
) -> Result<()> {
    if device.format_supports(format, features) {
        Ok(())
    } else {
        Err(device.unsupported(
            format!("{format:?} with {features:?} (optimal tiling)"),
            role.to_owned(),
        ))
    }
}

impl Target {
    /// Creates a `width × height` target with RGBA8 colour and depth/stencil.
    pub fn new(device: &Arc<Device>, width: u32, height: u32) -> Result<Self> {
        Self::with_desc(device, TargetDesc::new(width, height))
    }

    /// Creates a target of any formats the device supports as attachments.
    pub fn with_desc(device: &Arc<Device>, desc: TargetDesc) -> Result<Self> {
        let TargetDesc {
            width,
            height,
            color_format,
            depth_stencil,
            sampled,
        } = desc;
        let sampling = if sampled {
            vk::FormatFeatureFlags::SAMPLED_IMAGE
        } else {
            vk::FormatFeatureFlags::empty()
        };
        let limits = &device.info().limits;
        let max_w = limits
            .max_framebuffer_width
            .min(limits.max_image_dimension_2d);
        let max_h = limits
            .max_framebuffer_height
            .min(limits.max_image_dimension_2d);
        if width == 0 || height == 0 || width > max_w || height > max_h {
            return Err(Error::OutOfRange {
                what: "output size".into(),
                value: format!("{width}x{height}"),
                expected: format!("1..={max_w} by 1..={max_h} on {}", device.info().name),
            });
        }
        if conv::format_aspect(color_format) != vk::ImageAspectFlags::COLOR {
            return Err(Error::Usage(format!(
                "{color_format:?} is not a colour format"
            )));
        }
        // The fragment shaders write floating-point colour; integer formats would need
        // integer outputs.
        let name = format!("{color_format:?}");
        if name.contains("UINT") || name.contains("SINT") {
            return Err(Error::Usage(format!(
                "{color_format:?} is an integer format; colour targets must be normalised or float"
            )));
        }
        require_format(
            device,
            color_format,
            vk::FormatFeatureFlags::COLOR_ATTACHMENT
                | vk::FormatFeatureFlags::TRANSFER_SRC
                | sampling,
            "a colour target",
        )?;
        let depth_format = depth_stencil.map(|f| f.unwrap_or(device.info().depth_stencil_vk));
        if let Some(format) = depth_format {
            if !conv::format_aspect(format).contains(vk::ImageAspectFlags::DEPTH) {
                return Err(Error::Usage(format!("{format:?} is not a depth format")));
            }
            require_format(
                device,
                format,
                vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT
                    | vk::FormatFeatureFlags::TRANSFER_SRC
                    | sampling,
                "a depth/stencil target",
            )?;
            if sampled && conv::format_aspect(format).contains(vk::ImageAspectFlags::STENCIL) {
                return Err(Error::Usage(format!(
                    "{format:?} has a stencil aspect; a sampled depth target needs a depth-only format"
                )));
            }
        }
        let sampled_usage = if sampled {
            vk::ImageUsageFlags::SAMPLED
        } else {
            vk::ImageUsageFlags::empty()
        };
        let mut color_desc =
            ImageDesc::color_attachment("target colour", width, height, color_format);
        color_desc.usage |= sampled_usage;
        let color = Image::new(device, color_desc)?;
        let depth_stencil = match depth_format {
            Some(format) => {
                let mut desc = ImageDesc::depth_stencil_attachment(
                    "target depth/stencil",
                    width,
                    height,
                    format,
                );
                desc.usage |= sampled_usage;
                Some(Image::new(device, desc)?)
            }
            None => None,
        };
        let formats = RenderPassDesc {
            color: Some((color_format, Load::Keep)),
            depth_stencil: depth_format.map(|format| (format, Load::Keep, Load::Keep)),
        };
        let pass = Arc::new(RenderPass::new(device, formats)?);
        let mut views = vec![color.view()];
        views.extend(depth_stencil.as_ref().map(Image::view));
        let framebuffer =
            Framebuffer::new(device, &pass, &views, width, height, "target framebuffer")?;
        let mut passes = HashMap::new();
        passes.insert(formats, pass);
        Ok(Self {
            inner: Arc::new(TargetInner {
                color,
                depth_stencil,
                framebuffer,
                passes: Mutex::new(passes),
                formats,
            }),
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.inner.color.desc().width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.inner.color.desc().height
    }

    /// Attachment formats.
    pub fn formats(&self) -> RenderPassDesc {
        self.inner.formats
    }

    /// The colour image.
    pub fn color(&self) -> &Image {
        &self.inner.color
    }

    /// The depth/stencil image, if the target has one.
    pub fn depth_stencil(&self) -> Option<&Image> {
        self.inner.depth_stencil.as_ref()
    }

    pub(crate) fn render_pass(
        &self,
        device: &Arc<Device>,
        color: Load,
        depth: Load,
        stencil: Load,
    ) -> Result<Arc<RenderPass>> {
        let key = RenderPassDesc {
            color: self.inner.formats.color.map(|(f, _)| (f, color)),
            depth_stencil: self
                .inner
                .formats
                .depth_stencil
                .map(|(f, _, _)| (f, depth, stencil)),
        };
        let mut passes = match self.inner.passes.lock() {
            Ok(passes) => passes,
            Err(poisoned) => poisoned.into_inner(),
        };
        if let Some(pass) = passes.get(&key) {
            return Ok(Arc::clone(pass));
        }
        let pass = Arc::new(RenderPass::new(device, key)?);
        passes.insert(key, Arc::clone(&pass));
        Ok(pass)
    }
}
