//! The CPU reference sampler (`tests/common/texture_oracle.rs`) against values computed by
//! hand from GL's formulas, so the draw tests that lean on it stand on checked ground.

use crate::texture_oracle::{
    rgba_of_base, wrap_index, Derivatives, OracleFilter, OracleLevel, OracleMin, OracleSampler,
    OracleTexture, OracleWrap,
};

use OracleFilter::{Linear, Nearest};
use OracleWrap::{ClampToBorder, ClampToEdge, MirroredRepeat, Repeat};

fn grey(v: f32) -> [f32; 4] {
    [v, v, v, 1.0]
}

/// 2×2 grey texels: (0, 0) = 0, (1, 0) = 0.2, (0, 1) = 0.4, (1, 1) = 0.8.
fn two_by_two() -> OracleTexture {
    OracleTexture {
        dims: 2,
        levels: vec![OracleLevel {
            width: 2,
            height: 2,
            depth: 1,
            texels: [0.0, 0.2, 0.4, 0.8].map(grey).to_vec(),
        }],
        border: [1.0, 0.0, 0.0, 1.0],
    }
}

/// 4×4 of 0, then 2×2 of 1, then 1×1 of 0.5: each level tells itself apart.
fn three_levels() -> OracleTexture {
    let level = |side: usize, v: f32| OracleLevel {
        width: side,
        height: side,
        depth: 1,
        texels: vec![grey(v); side * side],
    };
    OracleTexture {
        dims: 2,
        levels: vec![level(4, 0.0), level(2, 1.0), level(1, 0.5)],
        border: [0.0; 4],
    }
}

fn sampler(wrap: OracleWrap, mag: OracleFilter, min: OracleMin) -> OracleSampler {
    OracleSampler {
        wrap: [wrap; 3],
        mag,
        min,
        lod_bias: 0.0,
    }
}

fn assert_close(got: [f32; 4], want: [f32; 4], what: &str) {
    for c in 0..4 {
        assert!(
            (got[c] - want[c]).abs() < 1e-6,
            "{what}: {got:?} != {want:?}"
        );
    }
}

/// One level-0 lookup of [`two_by_two`] and its hand-computed value.
struct Lookup {
    filter: OracleFilter,
    wrap: OracleWrap,
    st: (f32, f32),
    want: [f32; 4],
    why: &'static str,
}

fn check_lookups(lookups: &[Lookup]) {
    let tex = two_by_two();
    for l in lookups {
        let got = tex.sample_level(0, l.filter, [l.wrap; 3], [l.st.0, l.st.1, 0.0]);
        assert_close(got, l.want, l.why);
    }
}

const fn lookup(
    filter: OracleFilter,
    wrap: OracleWrap,
    st: (f32, f32),
    want: [f32; 4],
    why: &'static str,
) -> Lookup {
    Lookup {
        filter,
        wrap,
        st,
        want,
        why,
    }
}

const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];

#[test]
fn nearest_and_bilinear_inside_the_texture() {
    check_lookups(&[
        lookup(Nearest, Repeat, (0.25, 0.25), grey(0.0), "texel (0, 0)"),
        lookup(Nearest, Repeat, (0.75, 0.25), grey(0.2), "texel (1, 0)"),
        lookup(Nearest, Repeat, (0.25, 0.75), grey(0.4), "texel (0, 1)"),
        lookup(Nearest, Repeat, (0.75, 0.75), grey(0.8), "texel (1, 1)"),
        // Centre: all four at ¼: (0 + 0.2 + 0.4 + 0.8) / 4.
        lookup(Linear, Repeat, (0.5, 0.5), grey(0.35), "centre"),
        // u = 0.75: α = ¼ between texels 0 and 1 of row 0 (v = 0.5: β = 0).
        lookup(Linear, Repeat, (0.375, 0.25), grey(0.05), "α = ¼"),
        lookup(
            Linear,
            Repeat,
            (0.75, 0.75),
            grey(0.8),
            "a texel centre is the texel",
        ),
    ]);
}

#[test]
fn wrap_modes_at_and_beyond_the_edges() {
    check_lookups(&[
        // s = 0: u − ½ = −½, i0 = −1, α = ½, in row 0.
        lookup(
            Linear,
            Repeat,
            (0.0, 0.25),
            grey(0.1),
            "repeat: texels 1 and 0",
        ),
        lookup(
            Linear,
            MirroredRepeat,
            (0.0, 0.25),
            grey(0.0),
            "mirrored: 0 twice",
        ),
        lookup(Linear, ClampToEdge, (0.0, 0.25), grey(0.0), "edge: 0 twice"),
        // Half the red border, half texel 0 (black, alpha 1).
        lookup(
            Linear,
            ClampToBorder,
            (0.0, 0.25),
            [0.5, 0.0, 0.0, 1.0],
            "border",
        ),
        lookup(
            Nearest,
            ClampToBorder,
            (-3.0, 0.25),
            RED,
            "far outside: border",
        ),
        lookup(
            Nearest,
            ClampToEdge,
            (7.0, 0.75),
            grey(0.8),
            "far outside: edge",
        ),
        lookup(Nearest, Repeat, (1.25, 0.25), grey(0.0), "1.25 ≡ 0.25"),
        lookup(
            Nearest,
            MirroredRepeat,
            (1.25, 0.25),
            grey(0.2),
            "1.25 ↦ 0.75",
        ),
        lookup(
            Nearest,
            MirroredRepeat,
            (1.75, 0.25),
            grey(0.0),
            "1.75 ↦ 0.25",
        ),
        lookup(
            Nearest,
            MirroredRepeat,
            (-0.25, 0.25),
            grey(0.0),
            "−0.25 ↦ 0.25",
        ),
    ]);
}

#[test]
fn wrapped_indices_follow_gl_for_every_mode() {
    // Size 3: repeat 0 1 2 0 1 2 …, mirrored … 2 1 0 | 0 1 2 | 2 1 0 | 0 …
    let indices = -3..=6;
    let mirrored: Vec<Option<usize>> = indices
        .clone()
        .map(|i| wrap_index(MirroredRepeat, i, 3))
        .collect();
    let want = [2, 1, 0, 0, 1, 2, 2, 1, 0, 0].map(Some);
    assert_eq!(mirrored, want);
    let repeat: Vec<Option<usize>> = indices.clone().map(|i| wrap_index(Repeat, i, 3)).collect();
    assert_eq!(repeat, [0, 1, 2, 0, 1, 2, 0, 1, 2, 0].map(Some));
    let edge: Vec<Option<usize>> = indices
        .clone()
        .map(|i| wrap_index(ClampToEdge, i, 3))
        .collect();
    assert_eq!(edge, [0, 0, 0, 0, 1, 2, 2, 2, 2, 2].map(Some));
    let border: Vec<Option<usize>> = indices.map(|i| wrap_index(ClampToBorder, i, 3)).collect();
    assert_eq!(
        border,
        [
            None,
            None,
            None,
            Some(0),
            Some(1),
            Some(2),
            None,
            None,
            None,
            None
        ]
    );
}

#[test]
fn lambda_is_log2_of_the_longer_derivative_in_texels_plus_the_bias() {
    let tex = three_levels();
    let derivatives = Derivatives {
        dx: [0.5, 0.0, 0.0],
        dy: [0.0, 0.25, 0.0],
    };
    // ∂u/∂x = 0.5 · 4 = 2, ∂v/∂y = 1: ρ = 2, λ = 1.
    assert!((tex.lambda_base(&derivatives) - 1.0).abs() < 1e-6);
    // Diagonal: (1, 1) texels per pixel, ρ = √2, λ = ½.
    let diagonal = Derivatives {
        dx: [0.25, 0.25, 0.0],
        dy: [0.0; 3],
    };
    assert!((tex.lambda_base(&diagonal) - 0.5).abs() < 1e-6);
    // λ = 1 picks level 1 (1.0); with bias −1, λ = 0 magnifies from level 0 (0.0).
    let mut s = sampler(Repeat, Nearest, OracleMin::MipmapNearest(Nearest));
    assert_close(
        tex.sample(&s, [0.3, 0.3, 0.0], &derivatives),
        grey(1.0),
        "λ = 1",
    );
    s.lod_bias = -1.0;
    assert_close(
        tex.sample(&s, [0.3, 0.3, 0.0], &derivatives),
        grey(0.0),
        "λ = 0",
    );
}

#[test]
fn mipmap_nearest_rounds_lambda_and_mipmap_linear_blends_two_levels() {
    let tex = three_levels();
    let at = |min, lambda| {
        tex.sample_at_lambda(&sampler(Repeat, Nearest, min), [0.3, 0.6, 0.0], lambda)[0]
    };
    let nearest = OracleMin::MipmapNearest(Nearest);
    // Level ⌈λ + ½⌉ − 1: 0.4 → 0, 0.6 → 1, 1.4 → 1, 1.6 → 2, beyond → the last.
    for (lambda, v) in [(0.4, 0.0), (0.6, 1.0), (1.4, 1.0), (1.6, 0.5), (10.0, 0.5)] {
        assert!(
            (at(nearest, lambda) - v).abs() < 1e-6,
            "MIPMAP_NEAREST at λ {lambda}"
        );
    }
    let linear = OracleMin::MipmapLinear(Linear);
    // (1 − frac) · level ⌊λ⌋ + frac · level ⌊λ⌋ + 1.
    for (lambda, v) in [(0.25, 0.25), (1.5, 0.75), (5.0, 0.5)] {
        assert!(
            (at(linear, lambda) - v).abs() < 1e-6,
            "MIPMAP_LINEAR at λ {lambda}"
        );
    }
    // Non-mipmapped minification stays on level 0 whatever λ.
    assert_eq!(at(OracleMin::Level0(Linear), 3.0), 0.0);
}

#[test]
fn magnification_up_to_lambda_zero_then_minification() {
    let tex = two_by_two();
    let s = sampler(Repeat, Linear, OracleMin::Level0(Nearest));
    let centre = [0.5, 0.5, 0.0];
    assert_close(
        tex.sample_at_lambda(&s, centre, -1.0),
        grey(0.35),
        "λ < 0: bilinear",
    );
    assert_close(
        tex.sample_at_lambda(&s, centre, 0.0),
        grey(0.35),
        "λ = 0: still magnified",
    );
    // u = 1 exactly: nearest takes texel 1 of each axis.
    assert_close(
        tex.sample_at_lambda(&s, centre, 0.01),
        grey(0.8),
        "λ > 0: nearest",
    );
}

#[test]
fn one_and_three_dimensional_textures_filter_only_their_axes() {
    let line = OracleTexture {
        dims: 1,
        levels: vec![OracleLevel {
            width: 2,
            height: 1,
            depth: 1,
            texels: vec![grey(0.0), grey(1.0)],
        }],
        border: [0.0; 4],
    };
    // t and r are ignored.
    assert_close(
        line.sample_level(0, Linear, [Repeat; 3], [0.5, 123.4, -7.0]),
        grey(0.5),
        "1D",
    );
    let bytes: Vec<u8> = (0..8).collect();
    let cube = OracleTexture {
        dims: 3,
        levels: vec![OracleLevel::from_base(2, 2, 2, 1, &bytes)],
        border: [0.0; 4],
    };
    // The mean of 0..=7 is 3.5.
    let v = 3.5 / 255.0;
    assert_close(
        cube.sample_level(0, Linear, [Repeat; 3], [0.5, 0.5, 0.5]),
        grey(v),
        "3D centre",
    );
    // Texel (1, 0, 1) = 1 + 4 = 5.
    assert_close(
        cube.sample_level(0, Nearest, [Repeat; 3], [0.75, 0.25, 0.75]),
        grey(5.0 / 255.0),
        "3D",
    );
}

#[test]
fn base_formats_become_gl_rgba() {
    let f = |b: u8| f32::from(b) / 255.0;
    assert_eq!(rgba_of_base(&[10]), [f(10), f(10), f(10), 1.0]);
    assert_eq!(rgba_of_base(&[10, 20]), [f(10), f(10), f(10), f(20)]);
    assert_eq!(rgba_of_base(&[1, 2, 3]), [f(1), f(2), f(3), 1.0]);
    assert_eq!(rgba_of_base(&[1, 2, 3, 4]), [f(1), f(2), f(3), f(4)]);
}
