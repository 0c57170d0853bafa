//! X1: textures from image files. Every file is written here with `image`'s encoders from
//! texels the test chooses, then loaded; the oracle is the texel grid written, turned upside
//! down (the file's bottom row is t = 0, as glTexImage2D of a bottom-up BMP shows it).

use std::path::{Path, PathBuf};

use ashlar::render::texture::{BaseFormat, Dims, MaxExtent, TextureError, TextureImage};
use image::{DynamicImage, ImageFormat};

/// A picture whose every channel of every pixel differs: value = 16·x + 4·y + channel·50 + 3
/// (mod 256), so a swapped row, column or channel shows.
fn distinct_pixels(width: u32, height: u32, channels: usize) -> Vec<u8> {
    let mut bytes = Vec::new();
    for y in 0..height {
        for x in 0..width {
            for c in 0..channels {
                bytes.push(((16 * x + 4 * y + 50 * c as u32 + 3) % 256) as u8);
            }
        }
    }
    bytes
}

/// The oracle: the rows of a top-first picture reversed (bottom row first).
fn bottom_row_first(top_first: &[u8], row_bytes: usize) -> Vec<u8> {
    top_first
        .chunks_exact(row_bytes)
        .rev()
        .flatten()
        .copied()
        .collect()
}

fn picture(width: u32, height: u32, channels: usize, bytes: Vec<u8>) -> DynamicImage {
    let picture = match channels {
        1 => image::GrayImage::from_raw(width, height, bytes).map(DynamicImage::ImageLuma8),
        2 => image::GrayAlphaImage::from_raw(width, height, bytes).map(DynamicImage::ImageLumaA8),
        3 => image::RgbImage::from_raw(width, height, bytes).map(DynamicImage::ImageRgb8),
        _ => image::RgbaImage::from_raw(width, height, bytes).map(DynamicImage::ImageRgba8),
    };
    picture.expect("picture of the right size")
}

fn save(dir: &Path, name: &str, picture: &DynamicImage, format: ImageFormat) -> PathBuf {
    let path = dir.join(name);
    picture
        .save_with_format(&path, format)
        .expect("write test image");
    path
}

/// Writes a [`distinct_pixels`] picture as `name` in `format`; returns its bytes (top row
/// first) and the file.
fn save_distinct(
    dir: &Path,
    name: &str,
    (width, height, channels): (u32, u32, usize),
    format: ImageFormat,
) -> (Vec<u8>, PathBuf) {
    let written = distinct_pixels(width, height, channels);
    let file = picture(width, height, channels, written.clone());
    (written, save(dir, name, &file, format))
}

fn expect_error_naming(result: Result<TextureImage, TextureError>, path: &Path) -> TextureError {
    let error = result.expect_err("loading must fail");
    let message = error.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "the error does not name the file: {message}"
    );
    error
}

#[test]
fn png_of_every_channel_count_and_bmp_load_exactly_and_upright() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bases = [
        BaseFormat::Luminance,
        BaseFormat::LuminanceAlpha,
        BaseFormat::Rgb,
        BaseFormat::Rgba,
    ];
    // Non-power-of-two sizes; BMP is written from RGB and RGBA only.
    for (format, size, channel_counts) in [
        (ImageFormat::Png, (5, 3), 1..=4),
        (ImageFormat::Bmp, (3, 4), 3..=4),
    ] {
        let (width, height) = size;
        for channels in channel_counts {
            let what = format!("{format:?} of {channels} channels");
            let (written, path) = save_distinct(
                dir.path(),
                &format!("c{channels}.{}", format.extensions_str()[0]),
                (width, height, channels),
                format,
            );
            let loaded = TextureImage::load(&path, Dims::Two).expect("load");
            assert_eq!(loaded.base, bases[channels - 1], "{what}");
            assert_eq!(
                (loaded.width, loaded.height, loaded.depth),
                (width, height, 1)
            );
            let oracle = bottom_row_first(&written, width as usize * channels);
            assert_eq!(loaded.texels, oracle, "{what}");
            // This test can fail: the file's own (top-first) order is not what GL shows.
            assert_ne!(loaded.texels, written);
        }
    }
}

#[test]
fn jpeg_grey_and_colour_load_as_luminance_and_rgb_upright() {
    // JPEG is lossy, so the oracle is the decoded picture (image::open) turned upside down:
    // what is checked is the base format and the row order, not the codec.
    let dir = tempfile::tempdir().expect("temp dir");
    let (width, height) = (16, 8);
    for (channels, base) in [(1, BaseFormat::Luminance), (3, BaseFormat::Rgb)] {
        let (_, path) = save_distinct(
            dir.path(),
            &format!("c{channels}.jpg"),
            (width, height, channels),
            ImageFormat::Jpeg,
        );
        let decoded = image::open(&path).expect("decode JPEG");
        let top_first = match channels {
            1 => decoded.to_luma8().into_raw(),
            _ => decoded.to_rgb8().into_raw(),
        };
        let loaded = TextureImage::load(&path, Dims::Two).expect("load JPEG");
        assert_eq!(loaded.base, base);
        assert_eq!(
            loaded.texels,
            bottom_row_first(&top_first, width as usize * channels)
        );
    }
}

#[test]
fn sixteen_bit_files_are_rounded_to_eight_bits() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 128/257 = 0.498 rounds down, 129/257 = 0.502 up; the others are exact or near halves.
    let values: [u16; 8] = [0, 128, 129, 257, 32767, 32768, 65406, 65535];
    let grey = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(8, 1, values.to_vec())
        .expect("16-bit grey picture");
    let path = dir.path().join("grey16.png");
    DynamicImage::ImageLuma16(grey)
        .save_with_format(&path, ImageFormat::Png)
        .expect("write 16-bit PNG");
    let loaded = TextureImage::load(&path, Dims::One).expect("load 16-bit PNG");
    let oracle: Vec<u8> = values
        .iter()
        .map(|&v| (f64::from(v) * 255.0 / 65535.0).round() as u8)
        .collect();
    assert_eq!(loaded.base, BaseFormat::Luminance);
    assert_eq!(loaded.dims, Dims::One);
    assert_eq!(loaded.texels, oracle);
    // This test can fail: truncation (v >> 8) gives other bytes.
    let truncated: Vec<u8> = values.iter().map(|&v| (v >> 8) as u8).collect();
    assert_ne!(loaded.texels, truncated);

    let rgba: Vec<u16> = values.iter().cycle().take(4 * 4).copied().collect();
    let rgba16 = image::ImageBuffer::<image::Rgba<u16>, _>::from_raw(2, 2, rgba.clone())
        .expect("16-bit RGBA picture");
    let path = dir.path().join("rgba16.png");
    DynamicImage::ImageRgba16(rgba16)
        .save_with_format(&path, ImageFormat::Png)
        .expect("write 16-bit RGBA PNG");
    let loaded = TextureImage::load(&path, Dims::Two).expect("load 16-bit RGBA PNG");
    let reduced: Vec<u8> = rgba
        .iter()
        .map(|&v| (f64::from(v) * 255.0 / 65535.0).round() as u8)
        .collect();
    assert_eq!(loaded.base, BaseFormat::Rgba);
    assert_eq!(loaded.texels, bottom_row_first(&reduced, 2 * 4));
}

#[test]
fn a_3d_file_is_a_stack_of_square_slices_slice_0_at_the_top() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (side, depth, channels) = (3u32, 4u32, 2usize);
    let written = distinct_pixels(side, side * depth, channels);
    let file = picture(side, side * depth, channels, written.clone());
    let path = save(dir.path(), "stack.png", &file, ImageFormat::Png);
    let loaded = TextureImage::load(&path, Dims::Three).expect("load 3D stack");
    assert_eq!(
        (loaded.width, loaded.height, loaded.depth),
        (side, side, depth)
    );
    // Texel (x, y, z), y counted from the bottom of its slice, is file pixel
    // (x, z·side + side − 1 − y).
    let (s, c) = (side as usize, channels);
    for z in 0..depth as usize {
        for y in 0..s {
            for x in 0..s {
                let file_row = z * s + (s - 1 - y);
                let want = &written[(file_row * s + x) * c..][..c];
                let got = &loaded.texels[((z * s + y) * s + x) * c..][..c];
                assert_eq!(got, want, "texel ({x}, {y}, {z})");
            }
        }
    }
}

#[test]
fn shapes_that_do_not_fit_the_dimensionality_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = picture(2, 5, 1, distinct_pixels(2, 5, 1));
    let path = save(dir.path(), "five_rows.png", &file, ImageFormat::Png);
    let error = expect_error_naming(TextureImage::load(&path, Dims::Three), &path);
    assert!(
        matches!(
            error,
            TextureError::Shape {
                dims: Dims::Three,
                ..
            }
        ),
        "{error}"
    );
    assert!(
        error.to_string().contains("multiple of the width"),
        "{error}"
    );
    let error = expect_error_naming(TextureImage::load(&path, Dims::One), &path);
    assert!(
        matches!(
            error,
            TextureError::Shape {
                dims: Dims::One,
                ..
            }
        ),
        "{error}"
    );
}

#[test]
fn missing_and_corrupt_files_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let missing = dir.path().join("nothing_here.png");
    let error = expect_error_naming(TextureImage::load(&missing, Dims::Two), &missing);
    assert!(matches!(error, TextureError::Open { .. }), "{error}");

    let corrupt = dir.path().join("corrupt.png");
    let mut bytes = Vec::new();
    picture(4, 4, 3, distinct_pixels(4, 4, 3))
        .write_to(&mut std::io::Cursor::new(&mut bytes), ImageFormat::Png)
        .expect("encode PNG");
    // Keep the signature and header, cut the image data short.
    bytes.truncate(40);
    std::fs::write(&corrupt, &bytes).expect("write corrupt file");
    let error = expect_error_naming(TextureImage::load(&corrupt, Dims::Two), &corrupt);
    assert!(matches!(error, TextureError::Decode { .. }), "{error}");

    let garbage = dir.path().join("garbage.bmp");
    std::fs::write(&garbage, b"this is not an image at all").expect("write garbage");
    let error = expect_error_naming(TextureImage::load(&garbage, Dims::Two), &garbage);
    assert!(matches!(error, TextureError::Decode { .. }), "{error}");
}

/// A PNG chunk: length, type, data, CRC of type and data.
fn png_chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut crc = flate2::Crc::new();
    crc.update(kind);
    crc.update(data);
    let mut chunk = (data.len() as u32).to_be_bytes().to_vec();
    chunk.extend_from_slice(kind);
    chunk.extend_from_slice(data);
    chunk.extend_from_slice(&crc.sum().to_be_bytes());
    chunk
}

/// A PNG whose header says `width × height` RGBA8, followed by the start of a zlib stream
/// and nothing else: valid as far as a decoder reads to learn the size.
fn png_header_only(width: u32, height: u32) -> Vec<u8> {
    let mut ihdr = width.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&height.to_be_bytes());
    // 8 bits, colour type 6 (RGBA), deflate, no filter, no interlace.
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    let mut bytes = b"\x89PNG\r\n\x1a\n".to_vec();
    bytes.extend(png_chunk(b"IHDR", &ihdr));
    bytes.extend(png_chunk(b"IDAT", &[0x78, 0x9c]));
    bytes
}

#[test]
fn sizes_beyond_the_device_limit_are_errors_before_any_texel_is_decoded() {
    let dir = tempfile::tempdir().expect("temp dir");
    let small = picture(5, 4, 3, distinct_pixels(5, 4, 3));
    let path = save(dir.path(), "five_wide.png", &small, ImageFormat::Png);
    let max = MaxExtent {
        one_d: 4,
        two_d: 4,
        three_d: 4,
    };
    let error = expect_error_naming(TextureImage::load_with_max(&path, Dims::Two, &max), &path);
    assert!(
        matches!(
            error,
            TextureError::TooLarge {
                width: 5,
                max: 4,
                ..
            }
        ),
        "{error}"
    );
    assert!(error.to_string().contains("maxImageDimension2D"), "{error}");
    // At the limit it loads.
    let fits = MaxExtent { two_d: 5, ..max };
    TextureImage::load_with_max(&path, Dims::Two, &fits).expect("5 fits in 5");

    // A hostile header: 65536 × 65536 RGBA is 16 GiB. The size check must come from the
    // header alone (the file has no data to decode).
    let hostile = dir.path().join("hostile.png");
    std::fs::write(&hostile, png_header_only(65536, 65536)).expect("write header");
    let error = expect_error_naming(TextureImage::load(&hostile, Dims::Two), &hostile);
    assert!(matches!(error, TextureError::TooLarge { .. }), "{error}");
}

#[test]
fn pixel_types_other_than_8_and_16_bit_l_la_rgb_rgba_are_errors_naming_the_source() {
    let float = DynamicImage::ImageRgb32F(image::Rgb32FImage::new(2, 2));
    let error = TextureImage::from_picture("hdr.exr", float, Dims::Two)
        .expect_err("float pixels are not a GL 1.x texture");
    assert!(
        matches!(error, TextureError::UnsupportedPixelType { .. }),
        "{error}"
    );
    assert!(error.to_string().contains("hdr.exr"), "{error}");
    assert!(error.to_string().contains("Rgb32F"), "{error}");
}

#[test]
fn texels_are_checked_against_size_and_format() {
    let ok = TextureImage::from_texels(Dims::Two, 3, 2, 1, BaseFormat::Rgb, vec![0; 18])
        .expect("3x2 RGB is 18 bytes");
    assert_eq!(ok.texels().bytes.len(), 18);
    let short = TextureImage::from_texels(Dims::Two, 3, 2, 1, BaseFormat::Rgb, vec![0; 17]);
    assert!(matches!(short, Err(TextureError::Texels { len: 17, .. })));
    let tall_1d = TextureImage::from_texels(Dims::One, 3, 2, 1, BaseFormat::Luminance, vec![0; 6]);
    assert!(matches!(tall_1d, Err(TextureError::Shape { .. })));
    let deep_2d = TextureImage::from_texels(Dims::Two, 1, 1, 2, BaseFormat::Luminance, vec![0; 2]);
    assert!(matches!(deep_2d, Err(TextureError::Shape { .. })));
    let empty = TextureImage::from_texels(Dims::Three, 0, 1, 1, BaseFormat::Rgba, vec![]);
    assert!(matches!(empty, Err(TextureError::Shape { .. })));
}

#[test]
fn the_real_photograph_loads_with_its_size() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/grace_hopper.jpg");
    let loaded = TextureImage::load(&path, Dims::Two).expect("load the photograph");
    assert_eq!((loaded.width, loaded.height, loaded.depth), (512, 600, 1));
    assert_eq!(loaded.base, BaseFormat::Rgb);
    assert_eq!(loaded.texels.len(), 512 * 600 * 3);
    assert_eq!(loaded.name, path.display().to_string());
}
