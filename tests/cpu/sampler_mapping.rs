//! X2/X3: GL texture parameters → Vulkan sampler state (`gpu::sampler::map_sampler`), checked
//! against tables written from the GL and Vulkan specifications, and the filter selection
//! Vulkan performs with the mapped LOD range, evaluated here on the CPU.

use ash::vk;
use ashlar::gpu::sampler::{
    map_sampler, BorderColor, MagFilter, MinFilter, SamplerCaps, SamplerDesc, Wrap,
};

const CAPS: SamplerCaps = SamplerCaps {
    max_anisotropy: Some(16.0),
    custom_border_colors: true,
    max_lod_bias: 14.0,
};

fn mapped(desc: SamplerDesc) -> ashlar::gpu::sampler::SamplerInfo {
    map_sampler(&desc, &CAPS).expect("a valid description")
}

#[test]
fn the_six_minification_filters_map_to_gl_on_vulkan_filters_and_mipmap_modes() {
    use vk::Filter as F;
    use vk::SamplerMipmapMode as M;
    // (GL filter, Vulkan minFilter, mipmapMode, reads beyond level 0)
    let table = [
        (MinFilter::Nearest, F::NEAREST, M::NEAREST, false),
        (MinFilter::Linear, F::LINEAR, M::NEAREST, false),
        (
            MinFilter::NearestMipmapNearest,
            F::NEAREST,
            M::NEAREST,
            true,
        ),
        (MinFilter::LinearMipmapNearest, F::LINEAR, M::NEAREST, true),
        (MinFilter::NearestMipmapLinear, F::NEAREST, M::LINEAR, true),
        (MinFilter::LinearMipmapLinear, F::LINEAR, M::LINEAR, true),
    ];
    for (min, filter, mode, mipmapped) in table {
        let info = mapped(SamplerDesc {
            min,
            ..SamplerDesc::default()
        });
        assert_eq!(
            (info.min_filter, info.mipmap_mode),
            (filter, mode),
            "{min:?}"
        );
        assert_eq!(min.is_mipmapped(), mipmapped, "{min:?}");
        assert_eq!(info.min_lod, 0.0);
        if mipmapped {
            assert!(
                info.max_lod >= 1000.0,
                "{min:?}: GL's GL_TEXTURE_MAX_LOD is 1000"
            );
        }
    }
    for (mag, filter) in [
        (MagFilter::Nearest, F::NEAREST),
        (MagFilter::Linear, F::LINEAR),
    ] {
        let info = mapped(SamplerDesc {
            mag,
            ..SamplerDesc::default()
        });
        assert_eq!(info.mag_filter, filter);
    }
}

/// Vulkan's choice for a sample at unclamped λ (spec "Level-of-Detail Operation" and "Texel
/// Filtering"): λ' = clamp(λ, minLod, maxLod); magFilter when λ' ≤ 0, else minFilter; with
/// mipmapMode NEAREST the level is ⌈λ' + ½⌉ − 1 (clamped at 0).
fn vulkan_choice(lambda: f32, min_lod: f32, max_lod: f32) -> (bool, u32) {
    let clamped = lambda.clamp(min_lod, max_lod);
    let minified = clamped > 0.0;
    let level = ((clamped + 0.5).ceil() - 1.0).max(0.0) as u32;
    (minified, level)
}

#[test]
fn non_mipmapped_minification_uses_max_lod_a_quarter_so_the_min_filter_still_applies() {
    for min in [MinFilter::Nearest, MinFilter::Linear] {
        let info = mapped(SamplerDesc {
            min,
            mag: MagFilter::Nearest,
            ..SamplerDesc::default()
        });
        assert_eq!(info.max_lod, 0.25);
        for lambda in [0.1, 0.5, 1.0, 3.0, 12.0] {
            // GL: λ > 0 minifies, from level 0 only.
            assert_eq!(
                vulkan_choice(lambda, info.min_lod, info.max_lod),
                (true, 0),
                "λ {lambda}"
            );
        }
        for lambda in [-2.0, 0.0] {
            assert!(
                !vulkan_choice(lambda, info.min_lod, info.max_lod).0,
                "λ {lambda}"
            );
        }
        // This test can fail: with maxLod = 0 every sample would be magnified.
        assert!(!vulkan_choice(3.0, 0.0, 0.0).0);
    }
}

#[test]
fn wrap_modes_map_per_axis() {
    use vk::SamplerAddressMode as A;
    let info = mapped(SamplerDesc {
        wrap: [Wrap::MirroredRepeat, Wrap::ClampToEdge, Wrap::ClampToBorder],
        ..SamplerDesc::default()
    });
    assert_eq!(
        info.address_modes,
        [A::MIRRORED_REPEAT, A::CLAMP_TO_EDGE, A::CLAMP_TO_BORDER]
    );
    assert_eq!(mapped(SamplerDesc::default()).address_modes, [A::REPEAT; 3]);
}

#[test]
fn anisotropy_is_off_at_one_and_an_error_beyond_the_limit_or_without_the_feature() {
    let with = |max_anisotropy, caps: &SamplerCaps| {
        map_sampler(
            &SamplerDesc {
                max_anisotropy,
                ..SamplerDesc::default()
            },
            caps,
        )
    };
    assert_eq!(with(1.0, &CAPS).expect("1 is off").anisotropy, None);
    assert_eq!(with(4.0, &CAPS).expect("4 of 16").anisotropy, Some(4.0));
    assert_eq!(with(16.0, &CAPS).expect("the limit").anisotropy, Some(16.0));
    let beyond = with(17.0, &CAPS).expect_err("17 > 16").to_string();
    assert!(beyond.contains("17") && beyond.contains("16"), "{beyond}");
    let no_feature = SamplerCaps {
        max_anisotropy: None,
        ..CAPS
    };
    let missing = with(2.0, &no_feature)
        .expect_err("no samplerAnisotropy")
        .to_string();
    assert!(
        missing.contains('2') && missing.contains("samplerAnisotropy"),
        "{missing}"
    );
    assert!(with(1.0, &no_feature).is_ok());
    assert!(with(0.5, &CAPS).is_err());
    assert!(with(f32::NAN, &CAPS).is_err());
}

#[test]
fn border_colours_are_core_where_they_can_be_custom_where_the_device_can_else_errors() {
    use vk::BorderColor as B;
    let border = |border_color: [f32; 4], caps: &SamplerCaps| {
        map_sampler(
            &SamplerDesc {
                wrap: [Wrap::ClampToBorder, Wrap::Repeat, Wrap::Repeat],
                border_color,
                ..SamplerDesc::default()
            },
            caps,
        )
        .map(|info| info.border)
    };
    let core_only = SamplerCaps {
        custom_border_colors: false,
        ..CAPS
    };
    for caps in [&CAPS, &core_only] {
        let core = |c| border(c, caps).expect("a core colour");
        assert_eq!(
            core([0.0; 4]),
            BorderColor::Core(B::FLOAT_TRANSPARENT_BLACK)
        );
        assert_eq!(
            core([0.0, 0.0, 0.0, 1.0]),
            BorderColor::Core(B::FLOAT_OPAQUE_BLACK)
        );
        assert_eq!(core([1.0; 4]), BorderColor::Core(B::FLOAT_OPAQUE_WHITE));
        // GL clamps the border colour to [0, 1].
        assert_eq!(
            core([2.0, 3.0, 1.5, 9.0]),
            BorderColor::Core(B::FLOAT_OPAQUE_WHITE)
        );
    }
    let colour = [0.25, 0.5, 0.75, 1.0];
    assert_eq!(
        border(colour, &CAPS).expect("custom"),
        BorderColor::Custom(colour)
    );
    let error = border(colour, &core_only)
        .expect_err("not a core colour")
        .to_string();
    assert!(
        error.contains("0.25") && error.contains("custom_border_color"),
        "{error}"
    );
    // The border colour matters only where a wrap mode reads it.
    let unused = map_sampler(
        &SamplerDesc {
            border_color: colour,
            ..SamplerDesc::default()
        },
        &core_only,
    );
    assert!(unused.is_ok());
}

#[test]
fn lod_bias_is_clamped_to_the_device_range_as_gl_clamps_it() {
    let bias = |lod_bias| {
        map_sampler(
            &SamplerDesc {
                lod_bias,
                ..SamplerDesc::default()
            },
            &CAPS,
        )
    };
    assert_eq!(bias(1.5).expect("in range").mip_lod_bias, 1.5);
    assert_eq!(bias(-100.0).expect("clamped").mip_lod_bias, -14.0);
    assert_eq!(bias(100.0).expect("clamped").mip_lod_bias, 14.0);
    assert!(bias(f32::NAN).is_err());
}
