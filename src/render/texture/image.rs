//! [`TextureImage`]: texels in a GL base format, from an image file (PNG, JPEG, BMP) or given.

use std::path::{Path, PathBuf};

use image::{DynamicImage, ImageReader};

use crate::gpu::texture::{BaseFormat, Dims, Texels};
use crate::gpu::Limits;

/// What can go wrong making a [`TextureImage`]; file errors name the file.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    /// The file cannot be opened or read.
    #[error("texture file {}: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not an image the decoders read (corrupt, truncated, unknown format).
    #[error("texture file {}: cannot decode it as PNG, JPEG or BMP: {source}", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        source: image::ImageError,
    },
    /// A pixel type that is not 8- or 16-bit luminance, luminance-alpha, RGB or RGBA.
    #[error("texture {name}: unsupported pixel type {pixel_type} (expected 8- or 16-bit L, LA, RGB or RGBA)")]
    UnsupportedPixelType {
        /// The file, or what the texels came from.
        name: String,
        /// The decoder's pixel type.
        pixel_type: String,
    },
    /// Larger than the device's `maxImageDimension1D/2D/3D`.
    #[error("texture {name}: {dims:?} texture of {width}x{height}x{depth} texels is larger than {max} in some direction ({limit})")]
    TooLarge {
        /// The file, or what the texels came from.
        name: String,
        /// Dimensionality asked for.
        dims: Dims,
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Depth.
        depth: u32,
        /// The largest size.
        max: u32,
        /// The limit's Vulkan name.
        limit: &'static str,
    },
    /// The size does not fit the dimensionality: a 1D file more than one row high, or a 3D
    /// file (a vertical stack of square slices, slice 0 at the top) whose height is not a
    /// multiple of its width.
    #[error(
        "texture {name}: a {width}x{height} image is not a {dims:?} texture: expected {expected}"
    )]
    Shape {
        /// The file, or what the texels came from.
        name: String,
        /// Dimensionality asked for.
        dims: Dims,
        /// Width of the picture.
        width: u32,
        /// Height of the picture.
        height: u32,
        /// What the dimensionality needs.
        expected: &'static str,
    },
    /// Given texels whose count does not match their size and format.
    #[error("texture {name}: {len} bytes of texels; expected {expected}")]
    Texels {
        /// What the texels came from.
        name: String,
        /// Bytes given.
        len: usize,
        /// What was expected, in words.
        expected: String,
    },
    /// Making the texture on the GPU.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::Error),
}

/// The largest texture sizes accepted, per dimensionality (a device's
/// `maxImageDimension1D/2D/3D`): checked against a file's header before its texels are
/// decoded, so a hostile size fails before it allocates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaxExtent {
    /// `maxImageDimension1D`.
    pub one_d: u32,
    /// `maxImageDimension2D`.
    pub two_d: u32,
    /// `maxImageDimension3D`.
    pub three_d: u32,
}

impl Default for MaxExtent {
    /// The limits of common desktop GPUs and lavapipe, for loading without a device
    /// (`Texture::new` checks the real device again).
    fn default() -> Self {
        Self {
            one_d: 16384,
            two_d: 16384,
            three_d: 2048,
        }
    }
}

impl MaxExtent {
    /// A device's limits.
    pub fn of_limits(limits: &Limits) -> Self {
        Self {
            one_d: limits.max_image_dimension_1d,
            two_d: limits.max_image_dimension_2d,
            three_d: limits.max_image_dimension_3d,
        }
    }

    /// The limit for `dims` and its name.
    fn for_dims(&self, dims: Dims) -> (u32, &'static str) {
        match dims {
            Dims::One => (self.one_d, "maxImageDimension1D"),
            Dims::Two => (self.two_d, "maxImageDimension2D"),
            Dims::Three => (self.three_d, "maxImageDimension3D"),
        }
    }
}

/// Texels in a GL base format, tightly packed, bottom row first (t = 0), slice 0 first: what
/// glTexImage1D/2D/3D reads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextureImage {
    /// Where the texels came from (a file's path, or what the caller named them).
    pub name: String,
    /// Dimensionality.
    pub dims: Dims,
    /// Width in texels.
    pub width: u32,
    /// Height in texels (1 for 1D).
    pub height: u32,
    /// Depth in texels (1 unless 3D).
    pub depth: u32,
    /// GL's base internal format.
    pub base: BaseFormat,
    /// `width × height × depth × base.channels()` bytes.
    pub texels: Vec<u8>,
}

impl TextureImage {
    /// Loads an image file (PNG, JPEG or BMP) as a texture of `dims`, with the
    /// [`MaxExtent::default`] size limits.
    pub fn load(path: impl AsRef<Path>, dims: Dims) -> Result<Self, TextureError> {
        Self::load_with_max(path, dims, &MaxExtent::default())
    }

    /// Loads an image file as a texture of `dims`, at most `max` texels in each direction.
    ///
    /// The file's channels give the base format (1 luminance, 2 luminance-alpha, 3 RGB,
    /// 4 RGBA; 16-bit files rounded to 8 bits). It is shown upright: the file's bottom row
    /// is t = 0. A 1D file is one row; a 3D file is a vertical stack of square slices,
    /// slice 0 at the top.
    pub fn load_with_max(
        path: impl AsRef<Path>,
        dims: Dims,
        max: &MaxExtent,
    ) -> Result<Self, TextureError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let reader = || {
            ImageReader::open(path)
                .and_then(ImageReader::with_guessed_format)
                .map_err(|source| TextureError::Open {
                    path: path.to_owned(),
                    source,
                })
        };
        let decode_error = |source| TextureError::Decode {
            path: path.to_owned(),
            source,
        };
        let (width, height) = reader()?.into_dimensions().map_err(decode_error)?;
        let [w, h, d] = shape(&name, dims, width, height)?;
        check_size(&name, dims, [w, h, d], max)?;
        let mut reader = reader()?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(width);
        limits.max_image_height = Some(height);
        // The decoded picture at its largest (16-bit RGBA) and as much again for the
        // decoders' own buffers: a file cannot make the decoder allocate beyond its header.
        let largest = u64::from(width) * u64::from(height) * 8;
        limits.max_alloc = Some(largest * 2 + (16 << 20));
        reader.limits(limits);
        let picture = reader.decode().map_err(decode_error)?;
        Self::from_picture(name, picture, dims)
    }

    /// A decoded picture (rows top first, as image files store them) as a texture of `dims`.
    pub fn from_picture(
        name: impl Into<String>,
        picture: DynamicImage,
        dims: Dims,
    ) -> Result<Self, TextureError> {
        let name = name.into();
        let (width, height) = (picture.width(), picture.height());
        let [w, h, d] = shape(&name, dims, width, height)?;
        let (channels, file_rows) = match picture {
            DynamicImage::ImageLuma8(p) => (1, p.into_raw()),
            DynamicImage::ImageLumaA8(p) => (2, p.into_raw()),
            DynamicImage::ImageRgb8(p) => (3, p.into_raw()),
            DynamicImage::ImageRgba8(p) => (4, p.into_raw()),
            DynamicImage::ImageLuma16(p) => (1, reduce_to_8_bits(p.as_raw())),
            DynamicImage::ImageLumaA16(p) => (2, reduce_to_8_bits(p.as_raw())),
            DynamicImage::ImageRgb16(p) => (3, reduce_to_8_bits(p.as_raw())),
            DynamicImage::ImageRgba16(p) => (4, reduce_to_8_bits(p.as_raw())),
            other => {
                return Err(TextureError::UnsupportedPixelType {
                    name,
                    pixel_type: format!("{:?}", other.color()),
                })
            }
        };
        let base = BaseFormat::from_channels(channels).ok_or_else(|| {
            TextureError::UnsupportedPixelType {
                name: name.clone(),
                pixel_type: format!("{channels} channels"),
            }
        })?;
        // Each slice's rows bottom first; slices in file order (slice 0 at the top).
        let row_bytes = w as usize * channels;
        let slice_rows = h as usize;
        let mut texels = Vec::with_capacity(file_rows.len());
        for slice in file_rows.chunks_exact(row_bytes * slice_rows) {
            for row in slice.chunks_exact(row_bytes).rev() {
                texels.extend_from_slice(row);
            }
        }
        Self::from_texels(dims, w, h, d, base, texels).map(|image| image.named(name))
    }

    /// Texels as glTexImage takes them (bottom row first, slice 0 first), checked against
    /// their size, dimensionality and base format.
    pub fn from_texels(
        dims: Dims,
        width: u32,
        height: u32,
        depth: u32,
        base: BaseFormat,
        texels: Vec<u8>,
    ) -> Result<Self, TextureError> {
        let name = "texels";
        let flat = match dims {
            Dims::One => height == 1 && depth == 1,
            Dims::Two => depth == 1,
            Dims::Three => true,
        };
        if !flat || width == 0 || height == 0 || depth == 0 {
            return Err(TextureError::Shape {
                name: name.into(),
                dims,
                width,
                height: height.saturating_mul(depth),
                expected: "a non-empty size, height 1 in 1D, depth 1 in 1D and 2D",
            });
        }
        let expected = u64::from(width)
            .checked_mul(u64::from(height))
            .and_then(|n| n.checked_mul(u64::from(depth)))
            .and_then(|n| n.checked_mul(base.channels() as u64));
        if expected != Some(texels.len() as u64) {
            return Err(TextureError::Texels {
                name: name.into(),
                len: texels.len(),
                expected: format!(
                    "{width}x{height}x{depth} texels of {}, {} bytes each",
                    base.gl_name(),
                    base.channels()
                ),
            });
        }
        Ok(Self {
            name: name.into(),
            dims,
            width,
            height,
            depth,
            base,
            texels,
        })
    }

    /// The same texels under another name (what errors and debug names show).
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Checks the size against `max` (a device's limits), naming the texture.
    pub fn check_size(&self, max: &MaxExtent) -> Result<(), TextureError> {
        check_size(
            &self.name,
            self.dims,
            [self.width, self.height, self.depth],
            max,
        )
    }

    /// The texels as the GPU layer takes them.
    pub fn texels(&self) -> Texels<'_> {
        Texels {
            dims: self.dims,
            width: self.width,
            height: self.height,
            depth: self.depth,
            base: self.base,
            bytes: &self.texels,
        }
    }
}

/// 16-bit channels to 8 bits, rounded to nearest: v · 255 / 65535.
fn reduce_to_8_bits(channels: &[u16]) -> Vec<u8> {
    channels
        .iter()
        .map(|&v| ((u32::from(v) * 255 + 32767) / 65535) as u8)
        .collect()
}

/// Width, height and depth of a `width × height` picture as a texture of `dims`.
fn shape(name: &str, dims: Dims, width: u32, height: u32) -> Result<[u32; 3], TextureError> {
    let error = |expected| TextureError::Shape {
        name: name.into(),
        dims,
        width,
        height,
        expected,
    };
    match dims {
        Dims::One if height != 1 => Err(error("one row of texels")),
        Dims::One | Dims::Two => Ok([width, height, 1]),
        Dims::Three if width == 0 || !height.is_multiple_of(width) => Err(error(
            "a vertical stack of square slices: a height that is a multiple of the width",
        )),
        Dims::Three => Ok([width, width, height / width]),
    }
}

fn check_size(
    name: &str,
    dims: Dims,
    extent: [u32; 3],
    max: &MaxExtent,
) -> Result<(), TextureError> {
    let (limit_value, limit) = max.for_dims(dims);
    if extent.iter().any(|&size| size > limit_value) {
        return Err(TextureError::TooLarge {
            name: name.into(),
            dims,
            width: extent[0],
            height: extent[1],
            depth: extent[2],
            max: limit_value,
            limit,
        });
    }
    Ok(())
}
