//! X1/X3 on the GPU: textures uploaded, their mip chains generated (by blits, and by the
//! compute fallback), read back level by level against a CPU 2×2 box filter written here,
//! glTexSubImage, completeness and size errors.

use ashlar::gpu::sampler::{MinFilter, SamplerDesc};
use ashlar::gpu::texture::{
    full_chain_levels, level_extent, MipGeneration, MipPath, BLIT_FORMAT_FEATURES,
};
use ashlar::render::texture::{BaseFormat, Dims, TexelRect, TextureDesc, TextureImage};
use ashlar::render::{Renderer, RendererOptions};

use crate::common;

/// Deterministic texels spread over 0..=255 (a linear congruential generator), so a box
/// average differs from any single texel almost everywhere.
fn noise(count: usize, seed: u32) -> Vec<u8> {
    let mut state = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
    (0..count)
        .map(|_| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 24) as u8
        })
        .collect()
}

fn texture_image(dims: Dims, extent: [u32; 3], base: BaseFormat, seed: u32) -> TextureImage {
    let count = extent.iter().product::<u32>() as usize * base.channels();
    TextureImage::from_texels(
        dims,
        extent[0],
        extent[1],
        extent[2],
        base,
        noise(count, seed),
    )
    .expect("valid texels")
}

/// The sRGB decoding (EOTF) of an 8-bit value.
fn srgb_to_linear(byte: u8) -> f64 {
    let c = f64::from(byte) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB encoding of a linear value, in 8-bit units (not rounded).
fn linear_to_srgb(linear: f64) -> f64 {
    let c = if linear <= 0.003_130_8 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    };
    c * 255.0
}

/// How a mip level is derived from the previous one, for the oracle and for the wrong
/// variants it must reject.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Downsample {
    /// GL's box: the average of 2 texels per axis (1 where the axis has one), in linear
    /// space (sRGB colour channels decoded, averaged, encoded).
    Box,
    /// A wrong variant: the texel at (2x, 2y, 2z).
    Nearest,
    /// A wrong variant for sRGB textures: the bytes averaged as they are.
    BoxIgnoringSrgb,
}

/// The next level of `prev` (`extent` texels of `channels` channels), unrounded, in 8-bit
/// units. `srgb_channels`: how many leading channels are sRGB-encoded (3 for sRGB colour
/// textures, whatever their alpha).
fn downsample(
    prev: &[u8],
    extent: [u32; 3],
    channels: usize,
    srgb_channels: usize,
    how: Downsample,
) -> Vec<f64> {
    let next = extent.map(|s| (s / 2).max(1));
    let step = extent.map(|s| if s > 1 { 2 } else { 1 });
    let at = |x: u32, y: u32, z: u32, c: usize| {
        prev[(((z * extent[1] + y) * extent[0] + x) as usize) * channels + c]
    };
    let mut out = Vec::new();
    for z in 0..next[2] {
        for y in 0..next[1] {
            for x in 0..next[0] {
                for c in 0..channels {
                    let srgb = c < srgb_channels && how == Downsample::Box;
                    if how == Downsample::Nearest {
                        out.push(f64::from(at(x * 2, y * 2, z * 2, c)));
                        continue;
                    }
                    let mut sum = 0.0;
                    for dz in 0..step[2] {
                        for dy in 0..step[1] {
                            for dx in 0..step[0] {
                                let byte =
                                    at(x * step[0] + dx, y * step[1] + dy, z * step[2] + dz, c);
                                sum += if srgb {
                                    srgb_to_linear(byte)
                                } else {
                                    f64::from(byte)
                                };
                            }
                        }
                    }
                    let mean = sum / f64::from(step[0] * step[1] * step[2]);
                    out.push(if srgb { linear_to_srgb(mean) } else { mean });
                }
            }
        }
    }
    out
}

/// The largest difference between GPU bytes and the oracle's unrounded values.
fn max_error(got: &[u8], oracle: &[f64]) -> f64 {
    assert_eq!(got.len(), oracle.len(), "level size");
    got.iter()
        .zip(oracle)
        .map(|(&g, &o)| (f64::from(g) - o).abs())
        .fold(0.0, f64::max)
}

/// Tolerance: 1/255. A blit or the compute shader may round the exact average either way,
/// and the GPU's filter weights are finite-precision; nothing more is allowed.
const TOLERANCE: f64 = 1.0;

/// Tolerance of a level made from a 3D level: 1.5/255. A 3D linear blit is a trilinear
/// interpolation, three stages of lerps; a device that rounds each stage to the format's
/// 8 bits (lavapipe does: its worst case here is 1.375) is off by up to ½ per stage. The
/// compute fallback averages in floats and stays within [`TOLERANCE`].
const TOLERANCE_3D_BLIT: f64 = 1.5;

fn tolerance(dims: Dims, path: MipPath) -> f64 {
    if dims == Dims::Three && path == MipPath::Blit {
        TOLERANCE_3D_BLIT
    } else {
        TOLERANCE
    }
}

struct ChainCase {
    dims: Dims,
    extent: [u32; 3],
    base: BaseFormat,
    srgb: bool,
}

/// Makes the texture, checks level 0 exactly and every further level against the box
/// filter of the level read before it; returns the path that made the chain.
fn check_chain(
    renderer: &mut Renderer,
    case: &ChainCase,
    generation: MipGeneration,
    seed: u32,
) -> MipPath {
    let image = texture_image(case.dims, case.extent, case.base, seed);
    let desc = TextureDesc {
        name: format!(
            "{:?} {:?} {:?} srgb={}",
            case.dims, case.base, case.extent, case.srgb
        ),
        srgb: case.srgb,
        mipmaps: true,
        mip_generation: generation,
    };
    let texture = renderer.create_texture(&image, &desc).expect("texture");
    assert_eq!(
        texture.levels(),
        full_chain_levels(case.extent),
        "{}",
        desc.name
    );
    let blits = renderer
        .device()
        .format_supports(texture.stored_format().format, BLIT_FORMAT_FEATURES);
    let expected_path = match generation {
        MipGeneration::Auto if blits => MipPath::Blit,
        _ => MipPath::Compute,
    };
    assert_eq!(texture.mip_path(), expected_path, "{}", desc.name);
    let channels = case.base.channels();
    let srgb_channels = match (case.srgb, case.base) {
        (false, _) => 0,
        (true, BaseFormat::Luminance | BaseFormat::LuminanceAlpha) => 1,
        (true, _) => 3,
    };
    let mut prev = renderer.read_texture_level(&texture, 0).expect("level 0");
    assert_eq!(
        prev.texels, image.texels,
        "{}: level 0 is the upload",
        desc.name
    );
    for level in 1..texture.levels() {
        let read = renderer
            .read_texture_level(&texture, level)
            .expect("read level");
        let extent = [prev.width, prev.height, prev.depth];
        assert_eq!(
            [read.width, read.height, read.depth],
            level_extent(case.extent, level),
            "GL's level size"
        );
        let oracle = downsample(
            &prev.texels,
            extent,
            channels,
            srgb_channels,
            Downsample::Box,
        );
        let error = max_error(&read.texels, &oracle);
        assert!(
            error <= tolerance(case.dims, texture.mip_path()),
            "{} ({generation:?}) level {level}: off the box filter by {error}",
            desc.name
        );
        prev = read;
    }
    texture.mip_path()
}

/// The wrong oracles: nearest downsampling, and for sRGB a box over the encoded bytes, are
/// rejected by the same comparison on a level where texels differ.
fn check_wrong_oracles_are_rejected(renderer: &mut Renderer, case: &ChainCase) {
    let image = texture_image(case.dims, case.extent, case.base, 99);
    let desc = TextureDesc {
        name: "wrong oracle check".into(),
        srgb: case.srgb,
        mipmaps: true,
        ..TextureDesc::default()
    };
    let texture = renderer.create_texture(&image, &desc).expect("texture");
    let level_1 = renderer.read_texture_level(&texture, 1).expect("level 1");
    let channels = case.base.channels();
    let extent = case.extent;
    let nearest = downsample(&image.texels, extent, channels, 0, Downsample::Nearest);
    assert!(max_error(&level_1.texels, &nearest) > TOLERANCE * 8.0);
    if case.srgb {
        let naive = downsample(
            &image.texels,
            extent,
            channels,
            0,
            Downsample::BoxIgnoringSrgb,
        );
        assert!(max_error(&level_1.texels, &naive) > TOLERANCE * 4.0);
    }
}

fn chain_cases() -> Vec<ChainCase> {
    let case = |dims, extent, base, srgb| ChainCase {
        dims,
        extent,
        base,
        srgb,
    };
    vec![
        case(Dims::Two, [16, 8, 1], BaseFormat::Rgba, false),
        // Non-power-of-two sizes: odd sides lose their last texel, 1-wide sides stay.
        case(Dims::Two, [13, 7, 1], BaseFormat::Rgb, false),
        case(Dims::Two, [9, 6, 1], BaseFormat::Luminance, false),
        case(Dims::Two, [7, 10, 1], BaseFormat::LuminanceAlpha, false),
        case(Dims::Two, [12, 12, 1], BaseFormat::Rgba, true),
        case(Dims::Two, [5, 3, 1], BaseFormat::Rgb, true),
        case(Dims::Two, [6, 6, 1], BaseFormat::Luminance, true),
        case(Dims::Two, [6, 5, 1], BaseFormat::LuminanceAlpha, true),
        case(Dims::One, [17, 1, 1], BaseFormat::Rgba, false),
        case(Dims::Three, [6, 4, 5], BaseFormat::Rgba, false),
        case(Dims::Three, [4, 4, 4], BaseFormat::Luminance, true),
    ]
}

#[test]
fn blitted_mip_levels_are_the_box_filter_of_the_previous_level() {
    common::gpu(|r| {
        // Auto blits where the format can be blitted linearly (checked in check_chain); the
        // fallback otherwise.
        let blitted = chain_cases()
            .iter()
            .enumerate()
            .filter(|(seed, case)| {
                check_chain(r, case, MipGeneration::Auto, *seed as u32) == MipPath::Blit
            })
            .count();
        println!("{blitted} of {} chains made by blits", chain_cases().len());
        check_wrong_oracles_are_rejected(r, &chain_cases()[0]);
        check_wrong_oracles_are_rejected(r, &chain_cases()[4]);
    });
}

#[test]
fn the_compute_fallback_makes_the_same_box_filter() {
    common::gpu(|r| {
        for (seed, case) in chain_cases().iter().enumerate() {
            let path = check_chain(r, case, MipGeneration::ForceCompute, seed as u32 + 100);
            assert_eq!(path, MipPath::Compute);
        }
    });
}

#[test]
fn without_mipmaps_only_non_mipmapped_filters_are_complete() {
    common::gpu(|r| {
        let image = texture_image(Dims::Two, [8, 4, 1], BaseFormat::Rgba, 7);
        let plain = r
            .create_texture(&image, &TextureDesc::default())
            .expect("texture");
        assert_eq!(plain.levels(), 1);
        assert_eq!(plain.mip_path(), MipPath::None);
        for min in MinFilter::ALL {
            assert_eq!(plain.is_complete(min), !min.is_mipmapped(), "{min:?}");
        }
        let mipmapped = r
            .create_texture(
                &image,
                &TextureDesc {
                    mipmaps: true,
                    ..TextureDesc::default()
                },
            )
            .expect("texture");
        assert_eq!(mipmapped.levels(), 4);
        assert!(MinFilter::ALL.iter().all(|&min| mipmapped.is_complete(min)));
        assert_eq!(mipmapped.desc().name, "texels", "named after its image");
    });
}

fn rect(x: u32, y: u32, width: u32, height: u32) -> TexelRect {
    TexelRect {
        x,
        y,
        width,
        height,
    }
}

/// `texels` (w × h, bottom row first) with the rectangle at (x, y) replaced by `patch`.
fn patched(
    texels: &[u8],
    width: u32,
    channels: usize,
    (x, y, w, h): (u32, u32, u32, u32),
    patch: &[u8],
) -> Vec<u8> {
    let mut out = texels.to_vec();
    for row in 0..h {
        let dst = ((y + row) * width + x) as usize * channels;
        let src = (row * w) as usize * channels;
        let len = w as usize * channels;
        out[dst..dst + len].copy_from_slice(&patch[src..src + len]);
    }
    out
}

#[test]
fn sub_image_replaces_a_rectangle_and_regenerates_the_chain() {
    common::gpu(|r| {
        let (width, height) = (8u32, 6u32);
        for base in [BaseFormat::Rgb, BaseFormat::LuminanceAlpha] {
            let channels = base.channels();
            let image = texture_image(Dims::Two, [width, height, 1], base, 3);
            let desc = TextureDesc {
                mipmaps: true,
                ..TextureDesc::default()
            };
            let texture = r.create_texture(&image, &desc).expect("texture");
            let area = (2, 3, 5, 2);
            let patch = noise(5 * 2 * channels, 11);
            r.texture_sub_image(&texture, 0, rect(area.0, area.1, area.2, area.3), &patch)
                .expect("glTexSubImage2D");
            let want = patched(&image.texels, width, channels, area, &patch);
            let level_0 = r.read_texture_level(&texture, 0).expect("level 0");
            assert_eq!(level_0.texels, want, "{base:?}");
            let level_1 = r.read_texture_level(&texture, 1).expect("level 1");
            let oracle = downsample(&want, [width, height, 1], channels, 0, Downsample::Box);
            assert!(max_error(&level_1.texels, &oracle) <= TOLERANCE, "{base:?}");
            // A level other than 0 is replaced as given, the chain left alone.
            let patch_1 = noise(2 * channels, 12);
            r.texture_sub_image(&texture, 1, rect(3, 1, 1, 2), &patch_1)
                .expect("sub image of level 1");
            let level_1_after = r.read_texture_level(&texture, 1).expect("level 1");
            let want_1 = patched(&level_1.texels, 4, channels, (3, 1, 1, 2), &patch_1);
            assert_eq!(level_1_after.texels, want_1);
        }
    });
}

#[test]
fn sub_image_outside_the_level_or_with_the_wrong_byte_count_is_an_error() {
    common::gpu(|r| {
        let image = texture_image(Dims::Two, [4, 4, 1], BaseFormat::Rgba, 5);
        let texture = r
            .create_texture(&image, &TextureDesc::default())
            .expect("texture");
        let outside = r.texture_sub_image(&texture, 0, rect(3, 0, 2, 1), &[0; 8]);
        let message = outside.expect_err("beyond the right edge").to_string();
        assert!(message.contains("2x1 at (3, 0)"), "{message}");
        let short = r.texture_sub_image(&texture, 0, rect(0, 0, 2, 1), &[0; 7]);
        assert!(short
            .expect_err("7 bytes for 2 RGBA texels")
            .to_string()
            .contains("7 bytes"));
        let level = r.texture_sub_image(&texture, 1, rect(0, 0, 1, 1), &[0; 4]);
        assert!(level
            .expect_err("no level 1")
            .to_string()
            .contains("mip level"));
    });
}

#[test]
fn textures_larger_than_the_device_allows_are_errors_naming_them() {
    common::gpu(|r| {
        let limits = r.device().info().limits;
        let width = limits.max_image_dimension_1d + 1;
        let image = TextureImage::from_texels(
            Dims::One,
            width,
            1,
            1,
            BaseFormat::Luminance,
            vec![0; width as usize],
        )
        .expect("valid texels")
        .named("too_wide.png");
        let error = r
            .create_texture(&image, &TextureDesc::default())
            .err()
            .expect("wider than maxImageDimension1D");
        let message = error.to_string();
        assert!(message.contains("too_wide.png"), "{message}");
        assert!(message.contains("maxImageDimension1D"), "{message}");
        // The CPU check against the same device limits says the same before any upload.
        let cpu = image.check_size(&r.max_texture_extent());
        assert!(cpu.is_err_and(|e| e.to_string().contains("too_wide.png")));
    });
}

fn luminance_cases() -> Vec<ChainCase> {
    chain_cases()
        .into_iter()
        .filter(|c| matches!(c.base, BaseFormat::Luminance | BaseFormat::LuminanceAlpha))
        .collect()
}

#[test]
fn luminance_is_compact_only_where_borders_follow_the_swizzle_and_expanded_otherwise() {
    common::gpu(|r| {
        let swizzled = r.device().features().border_color_swizzle;
        let image = texture_image(Dims::Two, [4, 4, 1], BaseFormat::Luminance, 1);
        let texture = r
            .create_texture(&image, &TextureDesc::default())
            .expect("texture");
        let stored = texture.stored_format();
        assert_eq!(
            stored.stored_channels,
            if swizzled { 1 } else { 4 },
            "{stored:?}"
        );
        // Its samplers get the border as a luminance texel reads: (R, R, R, 1).
        let desc = SamplerDesc {
            border_color: [0.25, 0.5, 0.75, 0.0],
            ..SamplerDesc::default()
        };
        assert_eq!(
            texture.sampler_desc(&desc).border_color,
            [0.25, 0.25, 0.25, 1.0]
        );
        if !swizzled {
            println!("the compact R8 luminance path is not on this device (no border swizzle)");
        }
    });
    // The expanded path on any device: both mip paths, every luminance case.
    common::with_renderer(
        RendererOptions {
            disabled_features: vec!["borderColorSwizzleFromImage".into()],
            ..RendererOptions::default()
        },
        |r| {
            for (seed, case) in luminance_cases().iter().enumerate() {
                for generation in [MipGeneration::Auto, MipGeneration::ForceCompute] {
                    check_chain(r, case, generation, seed as u32 + 200);
                }
                let image = texture_image(case.dims, case.extent, case.base, 0);
                let texture = r
                    .create_texture(&image, &TextureDesc::default())
                    .expect("texture");
                assert_eq!(texture.stored_format().stored_channels, 4, "expanded");
            }
        },
    );
}
