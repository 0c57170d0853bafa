//! Offscreen render targets: a colour and a depth/stencil attachment with their framebuffer.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use ash::vk;

use crate::gpu::image::{Image, ImageDesc};
use crate::gpu::render_pass::{Framebuffer, Load, RenderPass, RenderPassDesc};
use crate::gpu::{Device, Error, Result};

/// The colour format of every target: 8-bit RGBA, like a GL window with destination alpha.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// Shared innards, kept alive by submissions that render into the target.
pub(crate) struct TargetInner {
    pub(crate) color: Image,
    pub(crate) depth_stencil: Image,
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

impl Target {
    /// Creates a `width × height` target.
    pub fn new(device: &Arc<Device>, width: u32, height: u32) -> Result<Self> {
        let limits = &device.info().limits;
        let (max_w, max_h) = (
            limits
                .max_framebuffer_width
                .min(limits.max_image_dimension_2d),
            limits
                .max_framebuffer_height
                .min(limits.max_image_dimension_2d),
        );
        if width == 0 || height == 0 || width > max_w || height > max_h {
            return Err(Error::OutOfRange {
                what: "output size".into(),
                value: format!("{width}x{height}"),
                expected: format!("1..={max_w} by 1..={max_h} on {}", device.info().name),
            });
        }
        let depth_format = device.info().depth_stencil_vk;
        let color = Image::new(
            device,
            ImageDesc::color_attachment("target colour", width, height, COLOR_FORMAT),
        )?;
        let depth_stencil = Image::new(
            device,
            ImageDesc::depth_stencil_attachment(
                "target depth/stencil",
                width,
                height,
                depth_format,
            ),
        )?;
        let formats = RenderPassDesc {
            color: Some((COLOR_FORMAT, Load::Keep)),
            depth_stencil: Some((depth_format, Load::Keep, Load::Keep)),
        };
        let pass = Arc::new(RenderPass::new(device, formats)?);
        let framebuffer = Framebuffer::new(
            device,
            &pass,
            &[color.view(), depth_stencil.view()],
            width,
            height,
            "target framebuffer",
        )?;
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

    /// The depth/stencil image.
    pub fn depth_stencil(&self) -> &Image {
        &self.inner.depth_stencil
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
