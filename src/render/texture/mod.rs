//! Textures on the CPU and their creation on the renderer: [`TextureImage`] (texels in GL's
//! base formats, loaded from image files or given as glTexImage would take them) and the
//! [`Renderer`] calls that turn one into a [`Texture`] (glTexImage, glTexSubImage) and read its
//! levels back. The GPU side (formats, upload, mip chains) is `gpu::texture`; samplers are
//! `gpu::sampler`.

mod image;

pub use self::image::{MaxExtent, TextureError, TextureImage};
pub use crate::gpu::texture::{
    BaseFormat, Dims, MipGeneration, MipPath, TexelRect, Texture, TextureDesc,
};

use crate::gpu::Result;
use crate::render::Renderer;

impl Renderer {
    /// The largest texture sizes this device takes, for [`TextureImage::load_with_max`].
    pub fn max_texture_extent(&self) -> MaxExtent {
        MaxExtent::of_limits(&self.device.info().limits)
    }

    /// glTexImage1D/2D/3D: a texture of `image` (named after it when `desc.name` is empty),
    /// with its mip chain when `desc.mipmaps`. Call outside a render pass.
    pub fn create_texture(&mut self, image: &TextureImage, desc: &TextureDesc) -> Result<Texture> {
        let mut desc = desc.clone();
        if desc.name.is_empty() {
            desc.name.clone_from(&image.name);
        }
        Texture::new(&mut self.commands, &image.texels(), &desc)
    }

    /// glTexSubImage1D/2D on `texture` (see [`Texture::sub_image`]). Call outside a render
    /// pass.
    pub fn texture_sub_image(
        &mut self,
        texture: &Texture,
        level: u32,
        rect: TexelRect,
        texels: &[u8],
    ) -> Result<()> {
        texture.sub_image(&mut self.commands, level, rect, texels)
    }

    /// Level `level` of `texture` as a [`TextureImage`] (texels in its base format, bottom
    /// row first). Submits and waits.
    pub fn read_texture_level(&mut self, texture: &Texture, level: u32) -> Result<TextureImage> {
        let texels = texture.read_level(&mut self.commands, level)?;
        let [width, height, depth] = crate::gpu::texture::level_extent(texture.extent(), level);
        Ok(TextureImage {
            name: format!("level {level} of {}", texture.desc().name),
            dims: texture.dims(),
            width,
            height,
            depth,
            base: texture.base(),
            texels,
        })
    }
}
