//! Textures: sampled 1D, 2D and 3D images holding GL's base internal formats (luminance,
//! luminance-alpha, RGB, RGBA; 8 bits a channel), uploaded through a staging buffer, with an
//! optional mip chain made on the GPU.
//!
//! Texel rows are stored as GL uploads them: the first row given (the bottom row of a picture,
//! t = 0) is row 0 of the image, which Vulkan also samples at t = 0, so no coordinate flips.
//!
//! The mip chain (GL_GENERATE_MIPMAP) is a chain of linear blits, level i from level i − 1,
//! each a 2×2 (2×2×2) box filter: the source region is the largest even one, so an odd size's
//! last row or column is not read, and GL's level sizes max(1, ⌊size / 2⌋) are kept. sRGB
//! formats are decoded by the blit's filter and encoded on write, so the average is
//! gamma-correct. Formats whose blits cannot filter linearly take a compute shader that does
//! the same box filter ([`mip_compute`]).

mod mip_compute;

use std::sync::Arc;

use ash::vk;

use super::buffer::{Buffer, BufferDesc};
use super::command::Commands;
use super::device::Device;
use super::error::{Error, Result};
use super::image::{levels_range, Image, ImageDesc, IDENTITY_SWIZZLE};
use super::sampler::{MinFilter, SamplerDesc};
use super::transfer::{self, Scope};

/// GL's texture targets by dimensionality.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dims {
    /// GL_TEXTURE_1D: height and depth are 1.
    One,
    /// GL_TEXTURE_2D: depth is 1.
    Two,
    /// GL_TEXTURE_3D.
    Three,
}

impl Dims {
    fn image_type(self) -> vk::ImageType {
        match self {
            Dims::One => vk::ImageType::TYPE_1D,
            Dims::Two => vk::ImageType::TYPE_2D,
            Dims::Three => vk::ImageType::TYPE_3D,
        }
    }
}

/// GL's base internal formats, which decide what each texture environment does to the
/// fragment's colour and alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseFormat {
    /// GL_LUMINANCE: one channel L, sampled as (L, L, L, 1).
    Luminance,
    /// GL_LUMINANCE_ALPHA: L and A, sampled as (L, L, L, A).
    LuminanceAlpha,
    /// GL_RGB: sampled as (R, G, B, 1).
    Rgb,
    /// GL_RGBA.
    Rgba,
}

impl BaseFormat {
    /// Channels a texel of this format has (1 to 4).
    pub fn channels(self) -> usize {
        match self {
            BaseFormat::Luminance => 1,
            BaseFormat::LuminanceAlpha => 2,
            BaseFormat::Rgb => 3,
            BaseFormat::Rgba => 4,
        }
    }

    /// The base format of an image file with `channels` channels.
    pub fn from_channels(channels: usize) -> Option<Self> {
        Some(match channels {
            1 => BaseFormat::Luminance,
            2 => BaseFormat::LuminanceAlpha,
            3 => BaseFormat::Rgb,
            4 => BaseFormat::Rgba,
            _ => return None,
        })
    }

    /// GL's border colour as a texture of this base format returns it (GL 2.1 §3.8.5: the
    /// border is converted to the base format like a texel, then expanded to RGBA like one):
    /// luminance (R, R, R, 1), luminance-alpha (R, R, R, A), RGB (R, G, B, 1), RGBA as given.
    /// This is the colour to give the sampler of a texture of this format.
    pub fn border_as_sampled(self, [r, g, b, a]: [f32; 4]) -> [f32; 4] {
        match self {
            BaseFormat::Luminance => [r, r, r, 1.0],
            BaseFormat::LuminanceAlpha => [r, r, r, a],
            BaseFormat::Rgb => [r, g, b, 1.0],
            BaseFormat::Rgba => [r, g, b, a],
        }
    }

    /// GL's name of the format.
    pub fn gl_name(self) -> &'static str {
        match self {
            BaseFormat::Luminance => "GL_LUMINANCE",
            BaseFormat::LuminanceAlpha => "GL_LUMINANCE_ALPHA",
            BaseFormat::Rgb => "GL_RGB",
            BaseFormat::Rgba => "GL_RGBA",
        }
    }
}

/// Texels of one image, tightly packed in their base format's channels, bottom row first,
/// slice 0 first (what glTexImage reads).
#[derive(Clone, Copy, Debug)]
pub struct Texels<'a> {
    /// Dimensionality.
    pub dims: Dims,
    /// Width in texels.
    pub width: u32,
    /// Height in texels (1 for 1D).
    pub height: u32,
    /// Depth in texels (1 unless 3D).
    pub depth: u32,
    /// Base format.
    pub base: BaseFormat,
    /// `width × height × depth × base.channels()` bytes.
    pub bytes: &'a [u8],
}

/// How a base format is stored: the Vulkan format, the channels a stored texel has, and the
/// view's swizzle that makes sampling return GL's (R, G, B, A) for the base format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StoredFormat {
    /// The Vulkan format.
    pub format: vk::Format,
    /// Bytes (8-bit channels) a stored texel has: 1, 2 or 4.
    pub stored_channels: usize,
    /// The view's component mapping.
    pub swizzle: [vk::ComponentSwizzle; 4],
}

impl StoredFormat {
    /// Whether colour channels are sRGB-encoded.
    pub fn is_srgb(&self) -> bool {
        matches!(
            self.format,
            vk::Format::R8_SRGB | vk::Format::R8G8_SRGB | vk::Format::R8G8B8A8_SRGB
        )
    }
}

/// What a texture format must support: sampling with GL_LINEAR, uploads and readback.
pub const REQUIRED_FORMAT_FEATURES: vk::FormatFeatureFlags = vk::FormatFeatureFlags::from_raw(
    vk::FormatFeatureFlags::SAMPLED_IMAGE.as_raw()
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR.as_raw()
        | vk::FormatFeatureFlags::TRANSFER_SRC.as_raw()
        | vk::FormatFeatureFlags::TRANSFER_DST.as_raw(),
);

/// What the mip chain by blits needs of a format; without it the compute fallback runs.
pub const BLIT_FORMAT_FEATURES: vk::FormatFeatureFlags = vk::FormatFeatureFlags::from_raw(
    vk::FormatFeatureFlags::BLIT_SRC.as_raw()
        | vk::FormatFeatureFlags::BLIT_DST.as_raw()
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR.as_raw(),
);

/// The formats that can store `base`, best first (`srgb`: GL_SRGB8 / GL_SRGB8_ALPHA8 /
/// GL_SLUMINANCE8 / GL_SLUMINANCE8_ALPHA8: colour channels sRGB-encoded, alpha linear).
///
/// Luminance is R8 seen as (R, R, R, 1), luminance-alpha R8G8 seen as (R, R, R, G), but only
/// where border colours go through a view's swizzle (`swizzled_borders`: the device's
/// `borderColorSwizzleFromImage`); a custom or opaque-black border with a swizzled view is
/// undefined otherwise, so both fall back to RGBA8 with the channels expanded, identity view.
/// RGB is RGBA8 with alpha 255 and an identity view: three-byte formats are rarely
/// sampleable, and stored alpha 255 already reads as GL's 1, so no swizzle is needed (a
/// border colour is given as [`BaseFormat::border_as_sampled`]). An sRGB luminance-alpha
/// texture is always expanded: R8G8_SRGB would decode its alpha too.
pub fn format_candidates(
    base: BaseFormat,
    srgb: bool,
    swizzled_borders: bool,
) -> Vec<StoredFormat> {
    use vk::ComponentSwizzle as S;
    let pick = |unorm, srgb_format| if srgb { srgb_format } else { unorm };
    let rgba = StoredFormat {
        format: pick(vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB),
        stored_channels: 4,
        swizzle: IDENTITY_SWIZZLE,
    };
    let compact = match base {
        BaseFormat::Luminance => Some(StoredFormat {
            format: pick(vk::Format::R8_UNORM, vk::Format::R8_SRGB),
            stored_channels: 1,
            swizzle: [S::R, S::R, S::R, S::ONE],
        }),
        BaseFormat::LuminanceAlpha if !srgb => Some(StoredFormat {
            format: vk::Format::R8G8_UNORM,
            stored_channels: 2,
            swizzle: [S::R, S::R, S::R, S::G],
        }),
        _ => None,
    };
    compact
        .filter(|_| swizzled_borders)
        .into_iter()
        .chain(std::iter::once(rgba))
        .collect()
}

/// Converts texels of `base` to the stored format's channels (expanding where it has more).
pub fn pack_texels(base: BaseFormat, stored_channels: usize, texels: &[u8]) -> Vec<u8> {
    let channels = base.channels();
    if channels == stored_channels {
        return texels.to_vec();
    }
    let mut out = Vec::with_capacity(texels.len() / channels * stored_channels);
    for texel in texels.chunks_exact(channels) {
        let stored: [u8; 4] = match base {
            BaseFormat::Luminance => [texel[0], texel[0], texel[0], 255],
            BaseFormat::LuminanceAlpha => [texel[0], texel[0], texel[0], texel[1]],
            BaseFormat::Rgb => [texel[0], texel[1], texel[2], 255],
            BaseFormat::Rgba => [texel[0], texel[1], texel[2], texel[3]],
        };
        out.extend_from_slice(&stored[..stored_channels]);
    }
    out
}

/// The inverse of [`pack_texels`]: stored texels back to the base format's channels.
pub fn unpack_texels(base: BaseFormat, stored_channels: usize, stored: &[u8]) -> Vec<u8> {
    let channels = base.channels();
    if channels == stored_channels {
        return stored.to_vec();
    }
    let mut out = Vec::with_capacity(stored.len() / stored_channels * channels);
    for texel in stored.chunks_exact(stored_channels) {
        match base {
            BaseFormat::Luminance => out.push(texel[0]),
            // Expanded: (L, L, L, A); stored as R8G8 it has the same channel count.
            BaseFormat::LuminanceAlpha => out.extend_from_slice(&[texel[0], texel[3]]),
            BaseFormat::Rgb | BaseFormat::Rgba => out.extend_from_slice(&texel[..channels]),
        }
    }
    out
}

/// A rectangle of texels in a level (glTexSubImage2D's xoffset, yoffset, width, height): y
/// counts rows from the first, bottom, row. 1D textures have y = 0 and height 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TexelRect {
    /// First column.
    pub x: u32,
    /// First row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

/// How the mip chain is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MipGeneration {
    /// Linear blits where the format supports them, else the compute shader.
    #[default]
    Auto,
    /// The compute shader whatever the format supports (to test the fallback on devices
    /// that blit everything).
    ForceCompute,
}

/// Which path made a texture's mip chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MipPath {
    /// No mip chain: one level.
    None,
    /// `vkCmdBlitImage` with linear filtering.
    Blit,
    /// `shaders/mip_box_*.comp`.
    Compute,
}

/// How to make a [`Texture`].
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct TextureDesc {
    /// Debug name; errors name it (a file's path, when loaded from one).
    pub name: String,
    /// Colour channels are sRGB-encoded (GL_SRGB8, GL_SRGB8_ALPHA8, GL_SLUMINANCE8…).
    pub srgb: bool,
    /// Make the full mip chain (GL_GENERATE_MIPMAP): on creation, and again after each
    /// [`Texture::sub_image`] of level 0.
    pub mipmaps: bool,
    /// How the chain is made.
    pub mip_generation: MipGeneration,
}

/// Levels of a full mip chain of this extent: ⌊log2(largest side)⌋ + 1.
pub fn full_chain_levels(extent: [u32; 3]) -> u32 {
    32 - extent
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(1)
        .leading_zeros()
}

/// GL's size of mip level `level` of `extent`: max(1, ⌊size / 2^level⌋) per axis.
pub fn level_extent(extent: [u32; 3], level: u32) -> [u32; 3] {
    extent.map(|size| size.checked_shr(level).unwrap_or(0).max(1))
}

/// A sampled image with GL's base format, owned by its caller; the [`Image`] is shared with
/// the submissions that use it.
pub struct Texture {
    image: Arc<Image>,
    dims: Dims,
    base: BaseFormat,
    stored: StoredFormat,
    extent: [u32; 3],
    desc: TextureDesc,
    mip_path: MipPath,
}

impl Texture {
    /// glTexImage1D/2D/3D (+ GL_GENERATE_MIPMAP): creates the image in the best supported
    /// format for `texels.base`, records the upload of level 0 (and the mip chain), and leaves
    /// it in SHADER_READ_ONLY_OPTIMAL. Recorded outside a render pass.
    pub fn new(commands: &mut Commands, texels: &Texels<'_>, desc: &TextureDesc) -> Result<Self> {
        let device = Arc::clone(commands.device());
        check_texels(&desc.name, texels)?;
        let stored = choose_format(&device, texels.base, desc.srgb, &desc.name)?;
        let extent = [texels.width, texels.height, texels.depth];
        let mip_levels = if desc.mipmaps {
            full_chain_levels(extent)
        } else {
            1
        };
        let image_desc = ImageDesc {
            name: desc.name.clone(),
            width: texels.width,
            height: texels.height,
            depth: texels.depth,
            mip_levels,
            image_type: texels.dims.image_type(),
            format: stored.format,
            usage: vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST
                | vk::ImageUsageFlags::TRANSFER_SRC,
            swizzle: stored.swizzle,
        };
        let image = Arc::new(Image::new(&device, image_desc)?);
        let mip_path = match (mip_levels, desc.mip_generation) {
            (1, _) => MipPath::None,
            (_, MipGeneration::Auto)
                if device.format_supports(stored.format, BLIT_FORMAT_FEATURES) =>
            {
                MipPath::Blit
            }
            _ => MipPath::Compute,
        };
        let texture = Self {
            image,
            dims: texels.dims,
            base: texels.base,
            stored,
            extent,
            desc: desc.clone(),
            mip_path,
        };
        texture.upload(commands, 0, [0; 3], extent, texels.bytes)?;
        texture.finish_update(commands, 0)?;
        Ok(texture)
    }

    /// The image (for descriptor writes; hand it to `keep_alive` of the work that reads it).
    pub fn image(&self) -> &Arc<Image> {
        &self.image
    }

    /// The view of every level, swizzled to GL's (R, G, B, A) of the base format.
    pub fn view(&self) -> vk::ImageView {
        self.image.view()
    }

    /// Dimensionality.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// GL's base format (what the texture environments look at).
    pub fn base(&self) -> BaseFormat {
        self.base
    }

    /// How it is stored.
    pub fn stored_format(&self) -> StoredFormat {
        self.stored
    }

    /// How it was made.
    pub fn desc(&self) -> &TextureDesc {
        &self.desc
    }

    /// Width, height and depth of level 0.
    pub fn extent(&self) -> [u32; 3] {
        self.extent
    }

    /// Mip levels, level 0 included.
    pub fn levels(&self) -> u32 {
        self.image.desc().mip_levels
    }

    /// Which path made the mip chain.
    pub fn mip_path(&self) -> MipPath {
        self.mip_path
    }

    /// GL's texture completeness for this minification filter: a mipmapped filter needs the
    /// mip chain. An incomplete texture draws as if texturing were off (GL 2.1 §3.8.10).
    pub fn is_complete(&self, min_filter: MinFilter) -> bool {
        !min_filter.is_mipmapped() || self.levels() == full_chain_levels(self.extent)
    }

    /// `desc` as a sampler of this texture needs it: the border colour as GL samples it from
    /// a texture of this base format ([`BaseFormat::border_as_sampled`]), since views of RGB
    /// (and, without border swizzles, luminance) textures are not swizzled.
    pub fn sampler_desc(&self, desc: &SamplerDesc) -> SamplerDesc {
        SamplerDesc {
            border_color: self.base.border_as_sampled(desc.border_color),
            ..*desc
        }
    }

    /// glTexSubImage1D/2D: replaces the rectangle `rect` of `level` with `texels` in the
    /// base format, bottom row first. With [`TextureDesc::mipmaps`], an update of level 0
    /// regenerates the chain (GL_GENERATE_MIPMAP). Recorded outside a render pass.
    pub fn sub_image(
        &self,
        commands: &mut Commands,
        level: u32,
        rect: TexelRect,
        texels: &[u8],
    ) -> Result<()> {
        let TexelRect {
            x,
            y,
            width,
            height,
        } = rect;
        if self.dims == Dims::Three {
            return Err(Error::Usage(format!(
                "texture {:?} is 3D: glTexSubImage2D updates 1D and 2D textures",
                self.desc.name
            )));
        }
        let [level_width, level_height, _] = self.level_extent_checked(level)?;
        let fits = |start: u32, size: u32, limit: u32| {
            size > 0 && start.checked_add(size).is_some_and(|end| end <= limit)
        };
        if !fits(x, width, level_width) || !fits(y, height, level_height) {
            return Err(Error::OutOfRange {
                what: format!("glTexSubImage region of texture {:?}", self.desc.name),
                value: format!("{width}x{height} at ({x}, {y})"),
                expected: format!(
                    "a non-empty region inside level {level}'s {level_width}x{level_height}"
                ),
            });
        }
        let expected = width as usize * height as usize * self.base.channels();
        if texels.len() != expected {
            return Err(Error::OutOfRange {
                what: format!("texels for texture {:?}", self.desc.name),
                value: format!("{} bytes", texels.len()),
                expected: format!(
                    "{expected} ({width}x{height} texels of {})",
                    self.base.gl_name()
                ),
            });
        }
        self.upload(commands, level, [x, y, 0], [width, height, 1], texels)?;
        self.finish_update(commands, level)
    }

    /// Reads level `level` back: its texels in the base format, bottom row first, slice 0
    /// first. Submits and waits; the texture stays in SHADER_READ_ONLY_OPTIMAL.
    pub fn read_level(&self, commands: &mut Commands, level: u32) -> Result<Vec<u8>> {
        let extent = self.level_extent_checked(level)?;
        let device = Arc::clone(commands.device());
        let size = texel_count(extent) * self.stored.stored_channels as u64;
        let staging = Buffer::new(
            &device,
            BufferDesc::readback(format!("readback of {}", self.desc.name), size),
        )?;
        let cmd = commands.cmd()?;
        self.image
            .transition(cmd, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        let region = copy_region(level, [0; 3], extent);
        // SAFETY: the image is in TRANSFER_SRC_OPTIMAL (barrier above); the buffer holds the
        // whole level tightly packed.
        unsafe {
            device.handle().cmd_copy_image_to_buffer(
                cmd,
                self.image.raw(),
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                staging.raw(),
                &[region],
            )
        };
        self.image
            .transition(cmd, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        let stored = transfer::finish_readback(commands, &staging, size)?;
        Ok(unpack_texels(
            self.base,
            self.stored.stored_channels,
            &stored,
        ))
    }

    /// The extent of `level`, or an error naming the texture when it has no such level.
    fn level_extent_checked(&self, level: u32) -> Result<[u32; 3]> {
        if level >= self.levels() {
            return Err(Error::OutOfRange {
                what: format!("mip level of texture {:?}", self.desc.name),
                value: level.to_string(),
                expected: format!("0..{}", self.levels()),
            });
        }
        Ok(level_extent(self.extent, level))
    }

    /// Records the copy of `bytes` (base format) into `extent` texels of `level` at `offset`,
    /// through a staging buffer, after a barrier from every earlier use. Leaves the image in
    /// TRANSFER_DST_OPTIMAL.
    fn upload(
        &self,
        commands: &mut Commands,
        level: u32,
        offset: [u32; 3],
        extent: [u32; 3],
        bytes: &[u8],
    ) -> Result<()> {
        let device = Arc::clone(commands.device());
        let stored = pack_texels(self.base, self.stored.stored_channels, bytes);
        let mut staging = Buffer::new(
            &device,
            BufferDesc::staging(
                format!("staging for {}", self.desc.name),
                stored.len() as u64,
            ),
        )?;
        staging.write(0, &stored)?;
        let cmd = commands.cmd()?;
        self.image
            .transition(cmd, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
        self.copy_to_level(cmd, &staging, level, offset, extent);
        commands.keep_alive(staging)?;
        commands.keep_alive(Arc::clone(&self.image))
    }

    /// Records the copy of `buffer` (tightly packed stored texels) into `extent` texels of
    /// `level` at `offset`. The level must be in TRANSFER_DST_OPTIMAL and the region inside it
    /// (the callers' checks and barriers see to both).
    fn copy_to_level(
        &self,
        cmd: vk::CommandBuffer,
        buffer: &Buffer,
        level: u32,
        offset: [u32; 3],
        extent: [u32; 3],
    ) {
        let region = copy_region(level, offset, extent);
        // SAFETY: `cmd` records outside a render pass; the level is in TRANSFER_DST_OPTIMAL,
        // the region lies inside it and the buffer holds it tightly packed (see above).
        unsafe {
            self.image.device().handle().cmd_copy_buffer_to_image(
                cmd,
                buffer.raw(),
                self.image.raw(),
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            )
        };
    }

    /// After an upload to `level`: remakes the mip chain when level 0 changed and the texture
    /// has one, and moves every level to SHADER_READ_ONLY_OPTIMAL.
    fn finish_update(&self, commands: &mut Commands, level: u32) -> Result<()> {
        match self.mip_path {
            MipPath::Blit if level == 0 => self.blit_chain(commands),
            MipPath::Compute if level == 0 => mip_compute::generate(commands, self),
            _ => {
                let cmd = commands.cmd()?;
                self.image
                    .transition(cmd, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
                Ok(())
            }
        }
    }

    /// The chain by blits. Every level is in TRANSFER_DST_OPTIMAL, level 0 holding the
    /// texels. Per level: the previous level becomes a blit source, then the 2×2 box blit.
    fn blit_chain(&self, commands: &mut Commands) -> Result<()> {
        let device = Arc::clone(commands.device());
        let cmd = commands.cmd()?;
        let levels = self.levels();
        for level in 1..levels {
            self.level_barrier(
                cmd,
                level - 1,
                1,
                (vk::ImageLayout::TRANSFER_DST_OPTIMAL, TRANSFER_WRITE),
                (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, TRANSFER_READ),
            );
            let src = level_extent(self.extent, level - 1);
            let dst = level_extent(self.extent, level);
            let blit = vk::ImageBlit {
                src_subresource: layers(level - 1),
                src_offsets: [vk::Offset3D::default(), offset_of(box_source(src))],
                dst_subresource: layers(level),
                dst_offsets: [vk::Offset3D::default(), offset_of(dst)],
            };
            // SAFETY: level − 1 is in TRANSFER_SRC_OPTIMAL and `level` in
            // TRANSFER_DST_OPTIMAL (barriers above and at upload); both regions lie inside
            // their levels; the format supports linear blits (BLIT_FORMAT_FEATURES, checked
            // when the path was chosen).
            unsafe {
                device.handle().cmd_blit_image(
                    cmd,
                    self.image.raw(),
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    self.image.raw(),
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    vk::Filter::LINEAR,
                )
            };
        }
        self.finish_chain(cmd, (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, TRANSFER_READ));
        Ok(())
    }

    /// The end of a chain: every level but the last was last used in `earlier` (layout and
    /// scope), the last was written by a transfer; all become SHADER_READ_ONLY_OPTIMAL for the
    /// shaders that sample them.
    fn finish_chain(&self, cmd: vk::CommandBuffer, earlier: (vk::ImageLayout, Scope)) {
        let levels = self.levels();
        let sampled = (vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, shader_read());
        self.level_barrier(cmd, 0, levels - 1, earlier, sampled);
        self.level_barrier(
            cmd,
            levels - 1,
            1,
            (vk::ImageLayout::TRANSFER_DST_OPTIMAL, TRANSFER_WRITE),
            sampled,
        );
        self.image
            .assume_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
    }

    /// A barrier on `count` levels from `base`: layout and scope `from` to `to`.
    fn level_barrier(
        &self,
        cmd: vk::CommandBuffer,
        base: u32,
        count: u32,
        from: (vk::ImageLayout, Scope),
        to: (vk::ImageLayout, Scope),
    ) {
        let range = levels_range(self.image.aspect(), base, count);
        self.image.barrier(cmd, range, from, to);
    }
}

const TRANSFER_WRITE: Scope = (
    vk::PipelineStageFlags::TRANSFER,
    vk::AccessFlags::TRANSFER_WRITE,
);
const TRANSFER_READ: Scope = (
    vk::PipelineStageFlags::TRANSFER,
    vk::AccessFlags::TRANSFER_READ,
);

/// Where a sampled texture is read: what the tracked SHADER_READ_ONLY_OPTIMAL layout stands
/// for in later barriers (`conv::layout_sync`).
fn shader_read() -> Scope {
    super::conv::layout_sync(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
}

/// The part of a level a 2×2 box reads: the largest even extent, or 1 where the side is 1.
fn box_source(extent: [u32; 3]) -> [u32; 3] {
    extent.map(|size| if size > 1 { size & !1 } else { 1 })
}

fn offset_of(extent: [u32; 3]) -> vk::Offset3D {
    vk::Offset3D {
        x: extent[0] as i32,
        y: extent[1] as i32,
        z: extent[2] as i32,
    }
}

fn layers(level: u32) -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        mip_level: level,
        base_array_layer: 0,
        layer_count: 1,
    }
}

fn texel_count(extent: [u32; 3]) -> u64 {
    extent.iter().map(|&size| u64::from(size)).product()
}

/// A tightly packed buffer ↔ image copy of `extent` texels of `level` at `offset`.
fn copy_region(level: u32, offset: [u32; 3], extent: [u32; 3]) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: layers(level),
        image_offset: offset_of(offset),
        image_extent: vk::Extent3D {
            width: extent[0],
            height: extent[1],
            depth: extent[2],
        },
    }
}

/// The texels' sizes agree with their dimensionality and their byte count.
fn check_texels(name: &str, texels: &Texels<'_>) -> Result<()> {
    let flat = match texels.dims {
        Dims::One => texels.height == 1 && texels.depth == 1,
        Dims::Two => texels.depth == 1,
        Dims::Three => true,
    };
    let extent = [texels.width, texels.height, texels.depth];
    if !flat || extent.contains(&0) {
        return Err(Error::OutOfRange {
            what: format!("size of texture {name:?}"),
            value: format!("{}x{}x{}", texels.width, texels.height, texels.depth),
            expected: format!(
                "a non-empty {:?} texture (height 1 in 1D, depth 1 in 1D and 2D)",
                texels.dims
            ),
        });
    }
    let expected = texel_count(extent).checked_mul(texels.base.channels() as u64);
    if expected != Some(texels.bytes.len() as u64) {
        return Err(Error::OutOfRange {
            what: format!("texels of texture {name:?}"),
            value: format!("{} bytes", texels.bytes.len()),
            expected: format!(
                "{}x{}x{} texels of {}",
                texels.width,
                texels.height,
                texels.depth,
                texels.base.gl_name()
            ),
        });
    }
    Ok(())
}

/// The first candidate format the device can sample, filter, upload and read back.
fn choose_format(
    device: &Device,
    base: BaseFormat,
    srgb: bool,
    name: &str,
) -> Result<StoredFormat> {
    let candidates = format_candidates(base, srgb, device.features().border_color_swizzle);
    candidates
        .iter()
        .copied()
        .find(|c| device.format_supports(c.format, REQUIRED_FORMAT_FEATURES))
        .ok_or_else(|| {
            device.unsupported(
                format!(
                    "sampled, linearly filtered, transferable {}",
                    candidates
                        .iter()
                        .map(|c| format!("{:?}", c.format))
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
                format!(
                    "texture {name:?} ({}{})",
                    base.gl_name(),
                    if srgb { ", sRGB" } else { "" }
                ),
            )
        })
}
