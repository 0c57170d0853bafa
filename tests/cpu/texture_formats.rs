//! How GL's base formats are stored (`gpu::texture::format_candidates`, `pack_texels`) and
//! what a border colour becomes for each (`BaseFormat::border_as_sampled`), against GL's
//! rules written here: a texel of base format L reads (L, L, L, 1), LA (L, L, L, A), RGB
//! (R, G, B, 1), RGBA as is.

use ash::vk;
use ashlar::gpu::texture::{format_candidates, pack_texels, unpack_texels, BaseFormat};
use vk::ComponentSwizzle as S;

const BASES: [BaseFormat; 4] = [
    BaseFormat::Luminance,
    BaseFormat::LuminanceAlpha,
    BaseFormat::Rgb,
    BaseFormat::Rgba,
];

/// GL's RGBA of one texel (8-bit units).
fn gl_rgba(texel: &[u8]) -> [u8; 4] {
    match *texel {
        [l] => [l, l, l, 255],
        [l, a] => [l, l, l, a],
        [r, g, b] => [r, g, b, 255],
        [r, g, b, a] => [r, g, b, a],
        _ => panic!("1 to 4 channels"),
    }
}

/// What a view with `swizzle` returns for stored channels `stored` (IDENTITY = own channel).
fn through_swizzle(stored: &[u8], swizzle: [S; 4]) -> [u8; 4] {
    let channel = |i: usize| {
        stored
            .get(i)
            .copied()
            .unwrap_or(if i == 3 { 255 } else { 0 })
    };
    std::array::from_fn(|i| match swizzle[i] {
        S::IDENTITY => channel(i),
        S::R => channel(0),
        S::G => channel(1),
        S::B => channel(2),
        S::A => channel(3),
        S::ONE => 255,
        _ => 0,
    })
}

#[test]
fn every_candidate_format_reads_back_gl_rgba_of_every_base_format() {
    for base in BASES {
        for srgb in [false, true] {
            for swizzled_borders in [false, true] {
                let candidates = format_candidates(base, srgb, swizzled_borders);
                assert!(!candidates.is_empty());
                for stored in &candidates {
                    let texels: Vec<u8> = (0..base.channels() as u8 * 3)
                        .map(|i| 40 + i * 17)
                        .collect();
                    let packed = pack_texels(base, stored.stored_channels, &texels);
                    assert_eq!(packed.len(), 3 * stored.stored_channels);
                    for (texel, stored_texel) in texels
                        .chunks_exact(base.channels())
                        .zip(packed.chunks_exact(stored.stored_channels))
                    {
                        assert_eq!(
                            through_swizzle(stored_texel, stored.swizzle),
                            gl_rgba(texel),
                            "{base:?} as {:?}",
                            stored.format
                        );
                    }
                    assert_eq!(unpack_texels(base, stored.stored_channels, &packed), texels);
                    assert_eq!(stored.is_srgb(), srgb, "{base:?} {:?}", stored.format);
                }
            }
        }
    }
}

#[test]
fn swizzled_views_only_where_border_colours_go_through_them() {
    for base in BASES {
        for srgb in [false, true] {
            let plain = format_candidates(base, srgb, false);
            assert!(
                plain.iter().all(|f| f.swizzle == [S::IDENTITY; 4]),
                "{base:?}: without borderColorSwizzleFromImage a custom border needs identity"
            );
        }
    }
    let compact = format_candidates(BaseFormat::Luminance, false, true);
    assert_eq!(compact[0].format, vk::Format::R8_UNORM);
    assert_eq!(compact[0].swizzle, [S::R, S::R, S::R, S::ONE]);
    let compact = format_candidates(BaseFormat::LuminanceAlpha, false, true);
    assert_eq!(compact[0].format, vk::Format::R8G8_UNORM);
    // R8G8_SRGB would decode alpha as colour: sRGB luminance-alpha is always RGBA8_SRGB.
    let srgb_la = format_candidates(BaseFormat::LuminanceAlpha, true, true);
    assert_eq!(srgb_la[0].format, vk::Format::R8G8B8A8_SRGB);
}

#[test]
fn border_colours_become_what_a_texel_of_the_base_format_reads() {
    let border = [0.25, 0.5, 0.75, 0.125];
    assert_eq!(
        BaseFormat::Luminance.border_as_sampled(border),
        [0.25, 0.25, 0.25, 1.0]
    );
    assert_eq!(
        BaseFormat::LuminanceAlpha.border_as_sampled(border),
        [0.25, 0.25, 0.25, 0.125]
    );
    assert_eq!(
        BaseFormat::Rgb.border_as_sampled(border),
        [0.25, 0.5, 0.75, 1.0]
    );
    assert_eq!(BaseFormat::Rgba.border_as_sampled(border), border);
}
