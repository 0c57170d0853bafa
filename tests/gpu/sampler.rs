//! X2/X3 on the device: samplers of every GL filter and wrap combination are created
//! validation-clean, equal descriptions share one `VkSampler`, and the optional paths
//! (anisotropy, custom border colours) work where present and are errors where absent.

use std::sync::Arc;

use ashlar::gpu::sampler::{MagFilter, MinFilter, SamplerCache, SamplerDesc, Wrap};
use ashlar::render::RendererOptions;

use crate::common;

const WRAPS: [Wrap; 4] = [
    Wrap::Repeat,
    Wrap::MirroredRepeat,
    Wrap::ClampToEdge,
    Wrap::ClampToBorder,
];

#[test]
fn every_filter_and_wrap_combination_makes_a_sampler_and_equal_ones_share_it() {
    common::gpu(|r| {
        let cache = SamplerCache::new(r.device());
        let mut made = 0;
        for wrap in WRAPS {
            for mag in [MagFilter::Nearest, MagFilter::Linear] {
                for min in MinFilter::ALL {
                    let desc = SamplerDesc {
                        wrap: [wrap, Wrap::Repeat, wrap],
                        mag,
                        min,
                        lod_bias: 0.5,
                        ..SamplerDesc::default()
                    };
                    let first = cache.get(&desc).expect("sampler");
                    let again = cache.get(&desc).expect("sampler");
                    assert!(Arc::ptr_eq(&first, &again), "{desc:?}");
                    made += 1;
                    assert_eq!(cache.len(), made, "a new description is a new sampler");
                }
            }
        }
        // One bit of one field is another sampler.
        let base = SamplerDesc::default();
        let biased = SamplerDesc {
            lod_bias: f32::from_bits(base.lod_bias.to_bits() + 1),
            ..base
        };
        let a = cache.get(&base).expect("sampler");
        let b = cache.get(&biased).expect("sampler");
        assert!(!Arc::ptr_eq(&a, &b));
    });
}

#[test]
fn anisotropy_up_to_the_device_limit_else_an_error_naming_value_and_limit() {
    common::gpu(|r| {
        let cache = SamplerCache::new(r.device());
        let info = r.device().info();
        let aniso = |max_anisotropy| {
            cache.get(&SamplerDesc {
                max_anisotropy,
                min: MinFilter::LinearMipmapLinear,
                ..SamplerDesc::default()
            })
        };
        if info.features.sampler_anisotropy {
            let max = info.limits.max_sampler_anisotropy;
            aniso(max).expect("the device's maximum");
            let message = aniso(max * 2.0)
                .err()
                .expect("beyond the limit")
                .to_string();
            assert!(message.contains(&(max * 2.0).to_string()), "{message}");
            assert!(message.contains(&max.to_string()), "{message}");
        } else {
            println!("skipped the anisotropic sampler: the device has no samplerAnisotropy");
        }
    });
    // The fallback: the same request on the device without the feature.
    common::with_renderer(
        RendererOptions {
            disabled_features: vec!["samplerAnisotropy".into()],
            ..RendererOptions::default()
        },
        |r| {
            let cache = SamplerCache::new(r.device());
            let error = cache
                .get(&SamplerDesc {
                    max_anisotropy: 2.0,
                    ..SamplerDesc::default()
                })
                .err()
                .expect("no samplerAnisotropy");
            assert!(error.to_string().contains("samplerAnisotropy"), "{error}");
            cache
                .get(&SamplerDesc::default())
                .expect("anisotropy 1 needs nothing");
        },
    );
}

fn border_desc(border_color: [f32; 4]) -> SamplerDesc {
    SamplerDesc {
        wrap: [Wrap::ClampToBorder; 3],
        border_color,
        ..SamplerDesc::default()
    }
}

const CORE_COLOURS: [[f32; 4]; 3] = [[0.0; 4], [0.0, 0.0, 0.0, 1.0], [1.0; 4]];
const CUSTOM_COLOUR: [f32; 4] = [0.25, 0.5, 0.75, 1.0];

#[test]
fn custom_border_colours_where_the_extension_is_else_core_colours_only() {
    common::gpu(|r| {
        let cache = SamplerCache::new(r.device());
        for colour in CORE_COLOURS {
            cache.get(&border_desc(colour)).expect("core colour");
        }
        if r.device().features().custom_border_colors {
            cache
                .get(&border_desc(CUSTOM_COLOUR))
                .expect("VK_EXT_custom_border_color");
        } else {
            println!("skipped the custom border colour: no VK_EXT_custom_border_color");
        }
    });
    common::with_renderer(
        RendererOptions {
            disabled_features: vec!["customBorderColors".into()],
            ..RendererOptions::default()
        },
        |r| {
            let cache = SamplerCache::new(r.device());
            for colour in CORE_COLOURS {
                cache.get(&border_desc(colour)).expect("core colour");
            }
            let error = cache
                .get(&border_desc(CUSTOM_COLOUR))
                .err()
                .expect("no custom border colours");
            assert!(error.to_string().contains("0.25"), "{error}");
        },
    );
}
