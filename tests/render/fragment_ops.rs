//! Per-fragment operations against CPU oracles: depth test (every function, mask, range, off),
//! stencil test (every function and operation, masks, depth-fail, two-sided state, also on the
//! polygon-mode shader path), the viewport transform (sub-viewports, degenerate and oversized
//! viewports), blending, colour mask and scissor. Expected values come from GL's formulas
//! evaluated on the CPU by helpers in this file, not by the library.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{
    BlendFactor, BlendState, ColorMask, CompareFunc, FrontFace, PolygonMode, StencilFace,
    StencilOp, StencilState,
};
use ashlar::render::{Clear, RasterState, Renderer, Target};
use common::oracle::{convex_coverage, segment_distance, twice_signed_area, Coverage};
use common::*;

/// A clear of every buffer: colour `color`, depth `depth`, stencil `stencil`.
fn clear(color: [f32; 4], depth: f32, stencil: u32) -> Clear {
    Clear {
        color: Some(color),
        depth: Some(depth),
        stencil: Some(stencil),
    }
}

fn tris<'a>(vertices: &'a [ashlar::gpu::Vertex], state: RasterState) -> Object<'a> {
    Object {
        primitive: Primitive::Triangles,
        vertices,
        state,
    }
}

/// Depth test enabled with `func`, depth writes on.
fn depth_state(func: CompareFunc) -> RasterState {
    RasterState {
        depth_test: true,
        depth_func: func,
        ..RasterState::default()
    }
}

/// The eight comparison functions of GL table 4.1, listed here rather than taken from the
/// library.
pub(crate) const ALL_FUNCS: [CompareFunc; 8] = [
    CompareFunc::Never,
    CompareFunc::Less,
    CompareFunc::Equal,
    CompareFunc::Lequal,
    CompareFunc::Greater,
    CompareFunc::Notequal,
    CompareFunc::Gequal,
    CompareFunc::Always,
];

/// GL table 4.1: whether a fragment passes `incoming FUNC stored` (the depth test compares
/// the incoming window z with the stored depth; the stencil test compares the masked
/// reference with the masked stored value).
pub(crate) fn gl_compare<T: PartialOrd>(func: CompareFunc, incoming: T, stored: T) -> bool {
    match func {
        CompareFunc::Never => false,
        CompareFunc::Less => incoming < stored,
        CompareFunc::Equal => incoming == stored,
        CompareFunc::Lequal => incoming <= stored,
        CompareFunc::Greater => incoming > stored,
        CompareFunc::Notequal => incoming != stored,
        CompareFunc::Gequal => incoming >= stored,
        CompareFunc::Always => true,
    }
}

/// The largest value of an 8-bit stencil buffer, 2^8 − 1.
const STENCIL_MAX: u8 = 0xff;

/// glStencilOp on an 8-bit stencil value, then glStencilMask: only the bits set in
/// `write_mask` take the new value, the others keep the stored one.
fn gl_stencil_op(op: StencilOp, stored: u8, reference: u8, write_mask: u8) -> u8 {
    let new = match op {
        StencilOp::Keep => stored,
        StencilOp::Zero => 0,
        StencilOp::Replace => reference,
        // GL_INCR / GL_DECR clamp to [0, 2^s − 1].
        StencilOp::Incr => {
            if stored == STENCIL_MAX {
                STENCIL_MAX
            } else {
                stored + 1
            }
        }
        StencilOp::Decr => {
            if stored == 0 {
                0
            } else {
                stored - 1
            }
        }
        StencilOp::Invert => !stored,
        // GL_INCR_WRAP / GL_DECR_WRAP wrap modulo 2^s.
        StencilOp::IncrWrap => ((u16::from(stored) + 1) % 256) as u8,
        StencilOp::DecrWrap => ((u16::from(stored) + 255) % 256) as u8,
    };
    (stored & !write_mask) | (new & write_mask)
}

/// Hand-computed cases of the two oracles above, so that a slip in them cannot hide behind a
/// matching slip in the library.
#[test]
fn oracles_follow_the_gl_tables() {
    let table = [
        (CompareFunc::Never, [false, false, false]),
        (CompareFunc::Less, [true, false, false]),
        (CompareFunc::Equal, [false, true, false]),
        (CompareFunc::Lequal, [true, true, false]),
        (CompareFunc::Greater, [false, false, true]),
        (CompareFunc::Notequal, [true, false, true]),
        (CompareFunc::Gequal, [false, true, true]),
        (CompareFunc::Always, [true, true, true]),
    ];
    for (func, [lt, eq, gt]) in table {
        assert_eq!(gl_compare(func, 1u8, 2u8), lt, "{func:?} 1 vs 2");
        assert_eq!(gl_compare(func, 2u8, 2u8), eq, "{func:?} 2 vs 2");
        assert_eq!(gl_compare(func, 3u8, 2u8), gt, "{func:?} 3 vs 2");
    }
    let cases = [
        (StencilOp::Keep, 0x5a, 0x5a),
        (StencilOp::Zero, 0x5a, 0x00),
        (StencilOp::Replace, 0x5a, 0xc3),
        (StencilOp::Incr, 0x5a, 0x5b),
        (StencilOp::Incr, 0xff, 0xff),
        (StencilOp::Decr, 0x5a, 0x59),
        (StencilOp::Decr, 0x00, 0x00),
        (StencilOp::Invert, 0x5a, 0xa5),
        (StencilOp::IncrWrap, 0xff, 0x00),
        (StencilOp::DecrWrap, 0x00, 0xff),
    ];
    for (op, stored, expected) in cases {
        assert_eq!(gl_stencil_op(op, stored, 0xc3, 0xff), expected, "{op:?}");
    }
    // Write mask 0x0f: the high nibble is kept.
    assert_eq!(gl_stencil_op(StencilOp::Replace, 0x5a, 0xc3, 0x0f), 0x53);
    assert_eq!(gl_stencil_op(StencilOp::Invert, 0x5a, 0, 0x81), 0xdb);
}

const ALL_STENCIL_OPS: [StencilOp; 8] = [
    StencilOp::Keep,
    StencilOp::Zero,
    StencilOp::Replace,
    StencilOp::Incr,
    StencilOp::Decr,
    StencilOp::Invert,
    StencilOp::IncrWrap,
    StencilOp::DecrWrap,
];

// ---------------------------------------------------------------------------------------------
// Depth

/// Full-screen quad at object z `za` (depth test GL_ALWAYS), then a smaller quad at `zb` with
/// the function under test. Per pixel: the second colour exactly where
/// `depth_b FUNC depth_a` holds (GL table 4.1), and the stored depth follows.
#[test]
fn every_depth_function_against_a_stored_depth() {
    gpu(|r| {
        let (w, h) = (32, 32);
        let target = r.create_target(w, h).expect("target");
        let tol = depth_tolerance(r);
        let za = 0.0f32;
        let (bx0, by0, bx1, by1) = (8u32, 6u32, 24u32, 20u32);
        let first = rect(0.0, 0.0, w as f32, h as f32, za, RED);
        // Nearer by a lot, nearer by a little, exactly equal, farther by a little and a lot.
        for zb in [0.9f32, 0.2, 0.0, -0.1, -0.8] {
            let second = rect(bx0 as f32, by0 as f32, bx1 as f32, by1 as f32, zb, GREEN);
            let da = ortho_window_depth(f64::from(za), 0.0, 1.0);
            let db = ortho_window_depth(f64::from(zb), 0.0, 1.0);
            for func in ALL_FUNCS {
                let (image, depth, _) = render_all(
                    r,
                    &target,
                    clear(BLACK, 1.0, 0),
                    pixel_ortho(w, h),
                    &[
                        tris(&first, depth_state(CompareFunc::Always)),
                        tris(&second, depth_state(func)),
                    ],
                );
                let passes = gl_compare(func, db, da);
                for y in 0..h {
                    for x in 0..w {
                        let inside = (bx0..bx1).contains(&x) && (by0..by1).contains(&y);
                        let (color, d) = if inside && passes {
                            (GREEN, db)
                        } else {
                            (RED, da)
                        };
                        assert_eq!(
                            gl_pixel(&image, x, y),
                            rgba8(color),
                            "{func:?} zb={zb} at ({x},{y})"
                        );
                        let got = f64::from(depth[gl_index(w, h, x, y)]);
                        assert!(
                            (got - d).abs() <= tol,
                            "{func:?} zb={zb} depth at ({x},{y}): {got} vs {d}"
                        );
                    }
                }
            }
        }
    });
}

/// A quad whose depth varies across x, tested against a constant stored depth: the per-pixel
/// outcome follows the analytic depth at each pixel centre (pixels within 1e-4 of the crossing
/// are not judged).
#[test]
fn depth_functions_per_pixel_on_a_slanted_quad() {
    gpu(|r| {
        let (w, h) = (48, 8);
        let target = r.create_target(w, h).expect("target");
        let first = rect(0.0, 0.0, w as f32, h as f32, 0.0, RED);
        let (z0, z1) = (-0.6f64, 0.45f64);
        let second = vec![
            v(0.0, 0.0, z0 as f32, GREEN),
            v(w as f32, 0.0, z1 as f32, GREEN),
            v(w as f32, h as f32, z1 as f32, GREEN),
            v(0.0, 0.0, z0 as f32, GREEN),
            v(w as f32, h as f32, z1 as f32, GREEN),
            v(0.0, h as f32, z0 as f32, GREEN),
        ];
        let stored = ortho_window_depth(0.0, 0.0, 1.0);
        for func in ALL_FUNCS {
            let image = render(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                pixel_ortho(w, h),
                &[
                    tris(&first, depth_state(CompareFunc::Always)),
                    tris(&second, depth_state(func)),
                ],
            );
            let mut judged = 0;
            for y in 0..h {
                for x in 0..w {
                    let z = z0 + (z1 - z0) * (f64::from(x) + 0.5) / f64::from(w);
                    let incoming = ortho_window_depth(z, 0.0, 1.0);
                    if (incoming - stored).abs() < 1e-4 {
                        continue;
                    }
                    judged += 1;
                    let expected = if gl_compare(func, incoming, stored) {
                        GREEN
                    } else {
                        RED
                    };
                    assert_eq!(
                        gl_pixel(&image, x, y),
                        rgba8(expected),
                        "{func:?} at ({x},{y}), incoming {incoming}"
                    );
                }
            }
            assert!(judged > (w * h) as usize * 9 / 10);
        }
    });
}

/// glDepthMask(GL_FALSE): the object passes the test and is drawn but leaves the depth buffer
/// alone, so a later object between the two depths still passes there. With the mask on (the
/// control) the same later object is hidden.
#[test]
fn depth_mask_off_draws_without_writing_depth() {
    gpu(|r| {
        let (w, h) = (32, 32);
        let target = r.create_target(w, h).expect("target");
        let tol = depth_tolerance(r);
        let back = rect(0.0, 0.0, w as f32, h as f32, 0.0, RED); // depth 0.5
        let masked = rect(8.0, 8.0, 24.0, 24.0, 0.5, GREEN); // depth 0.25
        let third = rect(4.0, 12.0, 28.0, 20.0, 0.25, BLUE); // depth 0.375
        let (d_back, d_masked, d_third) = (
            ortho_window_depth(0.0, 0.0, 1.0),
            ortho_window_depth(0.5, 0.0, 1.0),
            ortho_window_depth(0.25, 0.0, 1.0),
        );
        let in_masked = |x: u32, y: u32| (8..24).contains(&x) && (8..24).contains(&y);
        let in_third = |x: u32, y: u32| (4..28).contains(&x) && (12..20).contains(&y);
        for mask in [false, true] {
            let masked_state = RasterState {
                depth_mask: mask,
                ..depth_state(CompareFunc::Less)
            };
            // Two draws: colour written, depth only where the mask allows.
            let (image, depth, _) = render_all(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                pixel_ortho(w, h),
                &[
                    tris(&back, depth_state(CompareFunc::Always)),
                    tris(&masked, masked_state),
                ],
            );
            for y in 0..h {
                for x in 0..w {
                    let inside = in_masked(x, y);
                    let color = if inside { GREEN } else { RED };
                    assert_eq!(
                        gl_pixel(&image, x, y),
                        rgba8(color),
                        "mask {mask} ({x},{y})"
                    );
                    let expected = if inside && mask { d_masked } else { d_back };
                    let got = f64::from(depth[gl_index(w, h, x, y)]);
                    assert!(
                        (got - expected).abs() <= tol,
                        "mask {mask} depth ({x},{y}): {got} vs {expected}"
                    );
                }
            }
            // A third object between the two depths.
            let (image, depth, _) = render_all(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                pixel_ortho(w, h),
                &[
                    tris(&back, depth_state(CompareFunc::Always)),
                    tris(&masked, masked_state),
                    tris(&third, depth_state(CompareFunc::Less)),
                ],
            );
            for y in 0..h {
                for x in 0..w {
                    let stored = if in_masked(x, y) && mask {
                        d_masked
                    } else {
                        d_back
                    };
                    let third_passes = in_third(x, y) && d_third < stored;
                    let (color, d) = if third_passes {
                        (BLUE, d_third)
                    } else if in_masked(x, y) {
                        (GREEN, stored)
                    } else {
                        (RED, stored)
                    };
                    assert_eq!(
                        gl_pixel(&image, x, y),
                        rgba8(color),
                        "mask {mask} ({x},{y})"
                    );
                    let got = f64::from(depth[gl_index(w, h, x, y)]);
                    assert!(
                        (got - d).abs() <= tol,
                        "mask {mask} ({x},{y}): {got} vs {d}"
                    );
                }
            }
        }
    });
}

/// glDepthRange(n, f): window depth n + (z_ndc + 1)/2 · (f − n), read back, for several ranges
/// including reversed and empty ones, on constant-depth stripes and on a slanted quad.
#[test]
fn depth_range_maps_ndc_depth_linearly() {
    gpu(|r| {
        let (w, h) = (40, 16);
        let target = r.create_target(w, h).expect("target");
        let tol = depth_tolerance(r);
        let stripes = [-0.9f32, -0.5, 0.0, 0.3, 0.9];
        let stripe_w = w / stripes.len() as u32;
        let (z0, z1) = (-0.95f64, 0.95f64);
        let slanted = vec![
            v(0.0, 8.0, z0 as f32, WHITE),
            v(w as f32, 8.0, z1 as f32, WHITE),
            v(w as f32, 16.0, z1 as f32, WHITE),
            v(0.0, 8.0, z0 as f32, WHITE),
            v(w as f32, 16.0, z1 as f32, WHITE),
            v(0.0, 16.0, z0 as f32, WHITE),
        ];
        for (n, f) in [
            (0.0f32, 1.0f32),
            (0.25, 0.75),
            (0.8, 0.2),
            (1.0, 0.0),
            (0.1, 0.9),
            (0.5, 0.5),
        ] {
            let state = RasterState {
                depth_range: [n, f],
                ..depth_state(CompareFunc::Always)
            };
            let quads: Vec<_> = stripes
                .iter()
                .enumerate()
                .map(|(i, &z)| {
                    let x0 = (i as u32 * stripe_w) as f32;
                    rect(x0, 0.0, x0 + stripe_w as f32, 8.0, z, WHITE)
                })
                .collect();
            let mut objects: Vec<_> = quads.iter().map(|q| tris(q, state)).collect();
            objects.push(tris(&slanted, state));
            let (_, depth, _) = render_all(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                pixel_ortho(w, h),
                &objects,
            );
            let (n, f) = (f64::from(n), f64::from(f));
            for y in 0..h {
                for x in 0..w {
                    let z = if y < 8 {
                        f64::from(stripes[(x / stripe_w) as usize])
                    } else {
                        z0 + (z1 - z0) * (f64::from(x) + 0.5) / f64::from(w)
                    };
                    let expected = ortho_window_depth(z, n, f);
                    let got = f64::from(depth[gl_index(w, h, x, y)]);
                    assert!(
                        (got - expected).abs() <= tol,
                        "range ({n},{f}) z={z} at ({x},{y}): {got} vs {expected}"
                    );
                }
            }
        }
    });
}

/// With GL_DEPTH_TEST disabled later objects overwrite earlier ones whatever their depth and
/// the depth function, and the depth buffer is not written at all (GL: "if the depth test is
/// disabled, no depth value is written"). Control: with the test on, the read-back depth does
/// change.
#[test]
fn depth_test_off_overwrites_and_leaves_depth_alone() {
    gpu(|r| {
        let (w, h) = (24, 24);
        let target = r.create_target(w, h).expect("target");
        let tol = depth_tolerance(r);
        let near = rect(0.0, 0.0, w as f32, h as f32, 0.8, RED);
        let far = rect(6.0, 4.0, 18.0, 12.0, -0.8, GREEN);
        let off = |func| RasterState {
            depth_test: false,
            depth_func: func,
            ..RasterState::default()
        };
        let clear_depth = 0.75f32;
        let (image, depth, _) = render_all(
            r,
            &target,
            clear(BLACK, clear_depth, 0),
            pixel_ortho(w, h),
            &[
                tris(&near, off(CompareFunc::Less)),
                tris(&far, off(CompareFunc::Never)),
            ],
        );
        for y in 0..h {
            for x in 0..w {
                let inside = (6..18).contains(&x) && (4..12).contains(&y);
                let color = if inside { GREEN } else { RED };
                assert_eq!(gl_pixel(&image, x, y), rgba8(color), "({x},{y})");
                let got = f64::from(depth[gl_index(w, h, x, y)]);
                assert!(
                    (got - f64::from(clear_depth)).abs() <= tol,
                    "depth written with the test off at ({x},{y}): {got}"
                );
            }
        }
        // Control: the same first object with the test on writes its depth.
        let (_, depth, _) = render_all(
            r,
            &target,
            clear(BLACK, clear_depth, 0),
            pixel_ortho(w, h),
            &[tris(&near, depth_state(CompareFunc::Always))],
        );
        let expected = ortho_window_depth(0.8, 0.0, 1.0);
        assert!(depth
            .iter()
            .all(|&d| (f64::from(d) - expected).abs() <= tol));
    });
}

// ---------------------------------------------------------------------------------------------
// Stencil

const STRIPE: u32 = 6;
const STRIPES: u32 = 8;
const SW: u32 = STRIPE * STRIPES;
const SH: u32 = 12;

/// One stencil experiment. The stencil buffer is cleared to `clear`; stripe `i` (columns
/// `i·STRIPE ..`) is then given `stored[i]` by a GL_REPLACE draw (or keeps the clear value when
/// `None`); the top half of the target gets a depth nearer than the test object's, so there
/// the depth test fails. Then a full-screen green quad is drawn with `face` (both faces) and
/// the depth test GL_LESS. Checks colour and stencil of every pixel against the GL rules:
/// stencil test `(ref & mask) FUNC (stored & mask)`; on failure `fail`; on success with a
/// failing depth test `depth_fail`; else `pass`, which also writes the colour.
fn stencil_case(
    r: &mut Renderer,
    target: &Target,
    clear_value: u8,
    stored: &[Option<u8>; 8],
    face: StencilFace,
) {
    let no_color = ColorMask([false; 4]);
    let prep: Vec<(Vec<_>, RasterState)> = stored
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.map(|s| (i, s)))
        .map(|(i, s)| {
            let x0 = (i as u32 * STRIPE) as f32;
            let state = RasterState {
                color_mask: no_color,
                stencil: StencilState::both(StencilFace {
                    func: CompareFunc::Always,
                    reference: u32::from(s),
                    pass: StencilOp::Replace,
                    ..StencilFace::default()
                }),
                ..RasterState::default()
            };
            (
                rect(x0, 0.0, x0 + STRIPE as f32, SH as f32, 0.0, RED),
                state,
            )
        })
        .collect();
    // Depth 0.25 in the top half; the test object is at depth 0.5.
    let near = rect(0.0, (SH / 2) as f32, SW as f32, SH as f32, 0.5, RED);
    let near_state = RasterState {
        color_mask: no_color,
        ..depth_state(CompareFunc::Always)
    };
    let object = rect(0.0, 0.0, SW as f32, SH as f32, 0.0, GREEN);
    let object_state = RasterState {
        stencil: StencilState::both(face),
        ..depth_state(CompareFunc::Less)
    };
    let mut objects: Vec<_> = prep.iter().map(|(q, s)| tris(q, *s)).collect();
    objects.push(tris(&near, near_state));
    objects.push(tris(&object, object_state));
    let (image, _, stencil) = render_all(
        r,
        target,
        clear(BLACK, 1.0, u32::from(clear_value)),
        pixel_ortho(SW, SH),
        &objects,
    );
    // GL clamps the reference to [0, 2^s - 1] (s = 8 stencil bits here).
    let reference = face.reference.min(255) as u8;
    let value_mask = face.value_mask as u8;
    let write_mask = face.write_mask as u8;
    for y in 0..SH {
        for x in 0..SW {
            let s = stored[(x / STRIPE) as usize].unwrap_or(clear_value);
            let depth_fails = y >= SH / 2;
            let stencil_passes = gl_compare(face.func, reference & value_mask, s & value_mask);
            let (op, drawn) = if !stencil_passes {
                (face.fail, false)
            } else if depth_fails {
                (face.depth_fail, false)
            } else {
                (face.pass, true)
            };
            let expected = gl_stencil_op(op, s, reference, write_mask);
            let got = stencil[gl_index(SW, SH, x, y)];
            assert_eq!(
                got, expected,
                "stencil at ({x},{y}), stored {s:#04x}, {face:?}"
            );
            let color = if drawn { GREEN } else { BLACK };
            assert_eq!(
                gl_pixel(&image, x, y),
                rgba8(color),
                "colour at ({x},{y}), stored {s:#04x}, {face:?}"
            );
        }
    }
}

/// Stored values: the clear value, both ends of the range, and values around the references
/// used below.
const STORED: [Option<u8>; 8] = [
    None,
    Some(0x00),
    Some(0x01),
    Some(0x5a),
    Some(0x80),
    Some(0xa5),
    Some(0xfe),
    Some(0xff),
];
const STENCIL_CLEAR: u8 = 0x3c;

#[test]
fn stencil_clear_value_is_stored() {
    gpu(|r| {
        let target = r.create_target(SW, SH).expect("target");
        for value in [0u8, 0x3c, 0xff] {
            let (_, _, stencil) = render_all(
                r,
                &target,
                clear(BLACK, 1.0, u32::from(value)),
                pixel_ortho(SW, SH),
                &[],
            );
            assert!(stencil.iter().all(|&s| s == value), "clear {value:#x}");
        }
    });
}

/// Each of the eight functions with several references and value masks; distinct operations
/// for fail, depth-fail and pass make every outcome visible in the stencil buffer.
#[test]
fn every_stencil_function_with_reference_and_mask() {
    gpu(|r| {
        let target = r.create_target(SW, SH).expect("target");
        for func in ALL_FUNCS {
            for (reference, value_mask) in [
                (0x80u32, 0xffu32),
                (0x5a, 0xff),
                (0x05, 0x0f),
                (0xf0, 0xf0),
                (0x3c, 0xff),
                (0x00, 0x00),
            ] {
                stencil_case(
                    r,
                    &target,
                    STENCIL_CLEAR,
                    &STORED,
                    StencilFace {
                        func,
                        reference,
                        value_mask,
                        write_mask: 0xff,
                        fail: StencilOp::Invert,
                        depth_fail: StencilOp::IncrWrap,
                        pass: StencilOp::DecrWrap,
                    },
                );
            }
        }
    });
}

/// Each of the eight operations in each of the three slots (stencil fail, depth fail, pass),
/// on stored values that include 0 and 255 (clamping and wrapping), with full and partial
/// write masks.
#[test]
fn every_stencil_operation_in_every_slot() {
    gpu(|r| {
        let target = r.create_target(SW, SH).expect("target");
        for op in ALL_STENCIL_OPS {
            for write_mask in [0xffu32, 0x3c, 0x81] {
                let base = StencilFace {
                    func: CompareFunc::Always,
                    reference: 0xc3,
                    value_mask: 0xff,
                    write_mask,
                    fail: StencilOp::Keep,
                    depth_fail: StencilOp::Keep,
                    pass: StencilOp::Keep,
                };
                // Stencil test fails everywhere.
                stencil_case(
                    r,
                    &target,
                    STENCIL_CLEAR,
                    &STORED,
                    StencilFace {
                        func: CompareFunc::Never,
                        fail: op,
                        ..base
                    },
                );
                // Passes; the depth test fails in the top half.
                stencil_case(
                    r,
                    &target,
                    STENCIL_CLEAR,
                    &STORED,
                    StencilFace {
                        depth_fail: op,
                        ..base
                    },
                );
                stencil_case(
                    r,
                    &target,
                    STENCIL_CLEAR,
                    &STORED,
                    StencilFace { pass: op, ..base },
                );
            }
        }
    });
}

/// References above 2^s − 1 are clamped as GL does (not reduced to their low bits): for
/// GL_REPLACE and for the comparison.
#[test]
fn stencil_reference_is_clamped_to_the_stencil_range() {
    gpu(|r| {
        let target = r.create_target(SW, SH).expect("target");
        for reference in [0x100u32, 0x1c3, 0xffff_ffff] {
            for func in [CompareFunc::Equal, CompareFunc::Less, CompareFunc::Gequal] {
                stencil_case(
                    r,
                    &target,
                    STENCIL_CLEAR,
                    &STORED,
                    StencilFace {
                        func,
                        reference,
                        value_mask: 0xff,
                        write_mask: 0xff,
                        fail: StencilOp::Zero,
                        depth_fail: StencilOp::Replace,
                        pass: StencilOp::Replace,
                    },
                );
            }
        }
    });
}

/// Two-sided stencil: back-facing polygons use the back state, front-facing ones the front
/// state, with facing decided by glFrontFace.
#[test]
fn stencil_state_follows_polygon_facing() {
    gpu(|r| {
        let (w, h) = (32, 16);
        let target = r.create_target(w, h).expect("target");
        let ccw = rect(0.0, 0.0, 16.0, 16.0, 0.0, RED);
        let mut cw = rect(16.0, 0.0, 32.0, 16.0, 0.0, RED);
        cw.reverse();
        let replace = |reference| StencilFace {
            reference,
            pass: StencilOp::Replace,
            ..StencilFace::default()
        };
        for front_face in [FrontFace::Ccw, FrontFace::Cw] {
            let state = RasterState {
                front_face,
                stencil: StencilState {
                    enabled: true,
                    front: replace(1),
                    back: replace(2),
                },
                ..RasterState::default()
            };
            let (_, _, stencil) = render_all(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                pixel_ortho(w, h),
                &[tris(&ccw, state), tris(&cw, state)],
            );
            for y in 0..h {
                for x in 0..w {
                    let is_ccw = x < 16;
                    let front = is_ccw == (front_face == FrontFace::Ccw);
                    let expected = if front { 1 } else { 2 };
                    assert_eq!(
                        stencil[gl_index(w, h, x, y)],
                        expected,
                        "{front_face:?} at ({x},{y})"
                    );
                }
            }
        }
    });
}

/// Perpendicular distance from pixel centre (x, y) to the line through a–b, and where along
/// a–b its foot lies (0 at a, 1 at b).
fn line_distance_and_position(a: [f64; 2], b: [f64; 2], x: u32, y: u32) -> (f64, f64) {
    let p = [f64::from(x) + 0.5, f64::from(y) + 0.5];
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (len * len);
    let distance = ((p[1] - a[1]) * d[0] - (p[0] - a[0]) * d[1]).abs() / len;
    (distance, t)
}

/// What the polygon-mode tests expect of one polygon at one pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Expect {
    /// Must carry the polygon's stencil value.
    Written,
    /// Must not (unless another polygon writes it).
    Untouched,
    /// Near an edge of what GL draws: either.
    Either,
}

/// Whether GL's rasterization of `poly` in `mode` (lines of width 1, points of `point_size`)
/// covers pixel (x, y).
fn polygon_mode_expectation(
    poly: &[[f64; 2]],
    mode: PolygonMode,
    point_size: f64,
    x: u32,
    y: u32,
) -> Expect {
    match mode {
        PolygonMode::Fill => match convex_coverage(poly, x, y, 0.01) {
            Coverage::Inside => Expect::Written,
            Coverage::Outside => Expect::Untouched,
            Coverage::Edge => Expect::Either,
        },
        PolygonMode::Line => {
            // Each edge is a 1-pixel-wide rectangle along the segment: centres well inside
            // one are covered; centres more than a pixel from every edge are not.
            let mut far = true;
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                let (d, t) = line_distance_and_position(a, b, x, y);
                if d < 0.4 && t > 0.05 && t < 0.95 {
                    return Expect::Written;
                }
                if segment_distance(a, b, x, y) <= 1.0 {
                    far = false;
                }
            }
            if far {
                Expect::Untouched
            } else {
                Expect::Either
            }
        }
        PolygonMode::Point => {
            // Squares of side `point_size` centred on the vertices (which the fixtures put
            // on pixel centres, so there are no ties).
            let c = [f64::from(x) + 0.5, f64::from(y) + 0.5];
            let h = point_size / 2.0;
            if poly
                .iter()
                .any(|p| (c[0] - p[0]).abs() < h && (c[1] - p[1]).abs() < h)
            {
                Expect::Written
            } else {
                Expect::Untouched
            }
        }
    }
}

/// Two-sided stencil on the polygon-mode geometry-shader path: front state GL_ALWAYS /
/// GL_REPLACE with reference 1, back state reference 2. GL keeps a polygon's facing for the
/// lines and points its polygon mode produces, so the front-facing polygon's fill, edges or
/// vertex squares write 1 and the back-facing one's write 2, whatever glFrontFace says. Facing
/// is decided here from the signed area in GL window coordinates. Mixed modes per face take
/// the shader path on their own; uniform non-fill modes are forced onto it.
#[test]
fn two_sided_stencil_on_the_polygon_mode_shader_path() {
    use ashlar::render::{FacePolygonModes, PathOverrides};
    let (w, h) = (64u32, 32u32);
    // Vertices on pixel centres (point squares without ties); one triangle of each winding.
    let left: Vec<[f64; 2]> = vec![[5.5, 4.5], [27.5, 7.5], [12.5, 27.5]];
    let right: Vec<[f64; 2]> = vec![[36.5, 4.5], [45.5, 27.5], [59.5, 8.5]];
    let polys = [left, right];
    let ccw = polys.clone().map(|p| twice_signed_area(&p) > 0.0);
    assert_eq!(ccw, [true, false], "one polygon of each winding");
    let cases = [
        (PolygonMode::Fill, PolygonMode::Line, 1.0, false),
        (PolygonMode::Fill, PolygonMode::Point, 5.0, false),
        (PolygonMode::Line, PolygonMode::Line, 1.0, true),
        (PolygonMode::Point, PolygonMode::Point, 5.0, true),
        (PolygonMode::Line, PolygonMode::Fill, 1.0, false),
    ];
    for (front_mode, back_mode, point_size, force) in cases {
        let overrides = PathOverrides {
            force_polygon_mode_shader: force,
            ..PathOverrides::default()
        };
        with_overrides(overrides, |r| {
            let target = r.create_target(w, h).expect("target");
            let replace = |reference| StencilFace {
                func: CompareFunc::Always,
                reference,
                pass: StencilOp::Replace,
                ..StencilFace::default()
            };
            for front_face in [FrontFace::Ccw, FrontFace::Cw] {
                let state = RasterState {
                    front_face,
                    polygon_mode: FacePolygonModes {
                        front: front_mode,
                        back: back_mode,
                    },
                    point_size: point_size as f32,
                    stencil: StencilState {
                        enabled: true,
                        front: replace(1),
                        back: replace(2),
                    },
                    ..RasterState::default()
                };
                let vs: Vec<Vec<_>> = polys
                    .iter()
                    .map(|p| {
                        p.iter()
                            .map(|q| v(q[0] as f32, q[1] as f32, 0.0, WHITE))
                            .collect()
                    })
                    .collect();
                let (_, _, stencil) = render_all(
                    r,
                    &target,
                    clear(BLACK, 1.0, 0),
                    pixel_ortho(w, h),
                    &[tris(&vs[0], state), tris(&vs[1], state)],
                );
                let what = format!(
                    "front {front_mode:?} back {back_mode:?} forced={force} {front_face:?}"
                );
                let mut written = [0usize; 2];
                for y in 0..h {
                    for x in 0..w {
                        let got = stencil[gl_index(w, h, x, y)];
                        let mut allowed = vec![0u8];
                        let mut required = None;
                        for (i, poly) in polys.iter().enumerate() {
                            let front = ccw[i] == (front_face == FrontFace::Ccw);
                            let (mode, value) = if front {
                                (front_mode, 1u8)
                            } else {
                                (back_mode, 2u8)
                            };
                            match polygon_mode_expectation(poly, mode, point_size, x, y) {
                                Expect::Written => {
                                    required = Some(value);
                                    written[i] += usize::from(got == value);
                                }
                                Expect::Either => allowed.push(value),
                                Expect::Untouched => {}
                            }
                        }
                        match required {
                            Some(value) => {
                                assert_eq!(got, value, "{what}: stencil at ({x},{y})")
                            }
                            None => assert!(
                                allowed.contains(&got),
                                "{what}: stencil {got} at ({x},{y}), allowed {allowed:?}"
                            ),
                        }
                    }
                }
                assert!(
                    written.iter().all(|&n| n >= 20),
                    "{what}: written pixels per polygon {written:?}"
                );
            }
        });
    }
}

// ---------------------------------------------------------------------------------------------
// Viewport

/// GL window coordinates of NDC `ndc` under glViewport(x, y, w, h) (GL spec 13.6.1):
/// x_w = x + (x_ndc + 1) · w / 2, likewise for y.
fn ndc_to_window(ndc: [f64; 2], viewport: [f64; 4]) -> [f64; 2] {
    [
        viewport[0] + (ndc[0] + 1.0) * viewport[2] / 2.0,
        viewport[1] + (ndc[1] + 1.0) * viewport[3] / 2.0,
    ]
}

/// The NDC coordinate that lands on window coordinate `window` (one axis) under a viewport
/// of origin `origin` and size `size`.
fn window_to_ndc(window: f64, origin: f64, size: f64) -> f64 {
    (window - origin) * 2.0 / size - 1.0
}

fn viewport_state(viewport: [i32; 4]) -> RasterState {
    RasterState {
        viewport: Some(viewport),
        ..RasterState::default()
    }
}

/// Checks that exactly the pixels whose centres lie in the window rectangle `[x0, x1) ×
/// [y0, y1)` have `color` and all others `background`.
fn assert_lit_rect(
    image: &image::RgbaImage,
    [x0, y0, x1, y1]: [f64; 4],
    color: [f32; 4],
    background: [f32; 4],
    what: &str,
) {
    for y in 0..image.height() {
        for x in 0..image.width() {
            let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let inside = cx > x0 && cx < x1 && cy > y0 && cy < y1;
            let expected = if inside { color } else { background };
            assert_eq!(
                gl_pixel(image, x, y),
                rgba8(expected),
                "{what} at ({x},{y})"
            );
        }
    }
}

/// glViewport(8, 4, 16, 16) on a 32×32 target: a quad covering all of NDC lights exactly
/// x in 8..24 and GL y in 4..20 (y up); a quad over part of NDC lands where the viewport
/// transform puts it; pixels outside keep the clear colour (no scissor is set).
#[test]
fn sub_viewport_maps_ndc_to_its_window_rectangle() {
    gpu(|r| {
        let (w, h) = (32, 32);
        let target = r.create_target(w, h).expect("target");
        let viewport = [8, 4, 16, 16];
        let vp = viewport.map(f64::from);
        let full = rect(-1.0, -1.0, 1.0, 1.0, 0.0, GREEN);
        let image = render(
            r,
            &target,
            clear(BLUE, 1.0, 0),
            glam::Mat4::IDENTITY,
            &[tris(&full, viewport_state(viewport))],
        );
        assert_lit_rect(&image, [8.0, 4.0, 24.0, 20.0], GREEN, BLUE, "full NDC");
        // Part of NDC: corners mapped by the viewport transform.
        let (a, b) = ([-0.55, -0.3], [0.7, 0.45]);
        let part = rect(a[0] as f32, a[1] as f32, b[0] as f32, b[1] as f32, 0.0, RED);
        let image = render(
            r,
            &target,
            clear(BLUE, 1.0, 0),
            glam::Mat4::IDENTITY,
            &[tris(&part, viewport_state(viewport))],
        );
        let (wa, wb) = (ndc_to_window(a, vp), ndc_to_window(b, vp));
        assert_lit_rect(
            &image,
            [wa[0], wa[1], wb[0], wb[1]],
            RED,
            BLUE,
            "part of NDC",
        );
    });
}

/// The polygon-mode geometry shader sizes points and lines in window pixels of the viewport:
/// point-mode squares of size 3 centred on vertices that the viewport (8, 4, 16, 16) maps to
/// pixel centres are exactly 3×3 pixels there.
#[test]
fn sub_viewport_on_the_polygon_mode_shader_path() {
    use ashlar::render::{FacePolygonModes, PathOverrides};
    with_overrides(
        PathOverrides {
            force_polygon_mode_shader: true,
            ..PathOverrides::default()
        },
        |r| {
            let (w, h) = (32, 32);
            let target = r.create_target(w, h).expect("target");
            let viewport = [8, 4, 16, 16];
            let vp = viewport.map(f64::from);
            let window: [[f64; 2]; 3] = [[10.5, 6.5], [21.5, 8.5], [14.5, 17.5]];
            let vs: Vec<_> = window
                .iter()
                .map(|p| {
                    v(
                        window_to_ndc(p[0], vp[0], vp[2]) as f32,
                        window_to_ndc(p[1], vp[1], vp[3]) as f32,
                        0.0,
                        WHITE,
                    )
                })
                .collect();
            let state = RasterState {
                polygon_mode: FacePolygonModes::both(PolygonMode::Point),
                point_size: 3.0,
                ..viewport_state(viewport)
            };
            let image = render(
                r,
                &target,
                clear(BLACK, 1.0, 0),
                glam::Mat4::IDENTITY,
                &[tris(&vs, state)],
            );
            for y in 0..h {
                for x in 0..w {
                    let c = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                    let lit = window
                        .iter()
                        .any(|p| (c[0] - p[0]).abs() < 1.5 && (c[1] - p[1]).abs() < 1.5);
                    let expected = if lit { WHITE } else { BLACK };
                    assert_eq!(gl_pixel(&image, x, y), rgba8(expected), "({x},{y})");
                }
            }
        },
    );
}

/// Viewports from user data that are empty, far outside the framebuffer or larger than the
/// device allows never panic and never make invalid Vulkan calls. GL: an empty viewport
/// draws nothing; the origin is clamped to VIEWPORT_BOUNDS_RANGE (at least ±2·max viewport
/// size, far outside a 32×32 target) and the size to MAX_VIEWPORT_DIMS, so a quad inside
/// such a viewport lands where the clamped transform puts it.
#[test]
fn degenerate_viewports_are_safe_and_follow_gl() {
    gpu(|r| {
        let (w, h) = (32, 32);
        let target = r.create_target(w, h).expect("target");
        let full = rect(-1.0, -1.0, 1.0, 1.0, 0.0, GREEN);
        let nothing = [0.0; 4];
        for viewport in [
            [0, 0, 0, 10],
            [0, 0, 10, 0],
            [5, 5, 0, 0],
            [0, 2_147_483_000, 64, 2000],
            [-2_147_483_000, 0, 64, 64],
            [0, -2_147_483_000, 64, 64],
            [2_147_483_000, 2_147_483_000, i32::MAX, i32::MAX],
            [i32::MIN, i32::MIN, i32::MAX, i32::MAX],
        ] {
            let image = render(
                r,
                &target,
                clear(BLUE, 1.0, 0),
                glam::Mat4::IDENTITY,
                &[tris(&full, viewport_state(viewport))],
            );
            // All of NDC maps outside the framebuffer (or to no area at all) whichever way
            // the origin is clamped: nothing is drawn.
            assert_lit_rect(&image, nothing, GREEN, BLUE, &format!("{viewport:?}"));
        }
        // Negative sizes are GL_INVALID_VALUE: an error, not a panic.
        for viewport in [[0, 0, -1, 10], [0, 0, 10, i32::MIN]] {
            let mut pass = r.begin_pass(&target, &Clear::default()).expect("pass");
            let err = pass
                .draw(&ashlar::render::Draw {
                    primitive: Primitive::Triangles,
                    vertices: &full,
                    edge_flags: None,
                    modelview: glam::Mat4::IDENTITY,
                    projection: glam::Mat4::IDENTITY,
                    state: &viewport_state(viewport),
                })
                .expect_err("negative viewport size");
            assert!(err.to_string().contains("viewport"), "{err}");
            pass.end().expect("end");
        }
        // Sizes above the device maximum, in every direction: no panic, no invalid call.
        for viewport in [
            [0, 0, 1 << 30, 64],
            [0, 0, 64, 1 << 30],
            [0, 0, i32::MAX, i32::MAX],
            [-(1 << 30), -(1 << 30), i32::MAX, i32::MAX],
        ] {
            render(
                r,
                &target,
                clear(BLUE, 1.0, 0),
                glam::Mat4::IDENTITY,
                &[tris(&full, viewport_state(viewport))],
            );
        }
        // A width above the device maximum is clamped to it: a quad over the first 20
        // pixels of the clamped viewport lights exactly those.
        let max_w = f64::from(r.device().info().limits.max_viewport_dimensions[0]);
        clamped_viewport_case(r, &target, [0, 0, 1 << 30, 64], [max_w, 64.0]);
    });
}

/// Draws a quad over window x 0..20 and y 0..10 of a viewport at the origin whose size GL
/// clamps to `clamped`, and checks exactly those pixels are lit.
fn clamped_viewport_case(r: &mut Renderer, target: &Target, viewport: [i32; 4], clamped: [f64; 2]) {
    let x1 = window_to_ndc(20.0, 0.0, clamped[0]);
    let y1 = window_to_ndc(10.0, 0.0, clamped[1]);
    let quad = rect(-1.0, -1.0, x1 as f32, y1 as f32, 0.0, GREEN);
    let image = render(
        r,
        target,
        clear(BLUE, 1.0, 0),
        glam::Mat4::IDENTITY,
        &[tris(&quad, viewport_state(viewport))],
    );
    assert_lit_rect(
        &image,
        [0.0, 0.0, 20.0, 10.0],
        GREEN,
        BLUE,
        &format!("{viewport:?} clamped to {clamped:?}"),
    );
}

/// A height above the device maximum is clamped with the GL origin (the bottom edge) kept:
/// glViewport(0, 0, 64, 2^30) on a 32×32 target behaves as glViewport(0, 0, 64, max).
/// (Clamping the height after flipping to Vulkan's top-left origin would move the bottom edge
/// far off-screen and draw nothing.)
#[test]
fn viewport_height_above_the_maximum_keeps_the_gl_origin() {
    gpu(|r| {
        let target = r.create_target(32, 32).expect("target");
        let [max_w, max_h] = r
            .device()
            .info()
            .limits
            .max_viewport_dimensions
            .map(f64::from);
        clamped_viewport_case(r, &target, [0, 0, 64, 1 << 30], [64.0, max_h]);
        clamped_viewport_case(r, &target, [0, 0, i32::MAX, i32::MAX], [max_w, max_h]);
    });
}

// ---------------------------------------------------------------------------------------------
// Blending, colour mask, scissor

fn assert_close(got: [u8; 4], expected: [f64; 4], tolerance: f64, what: &str) {
    for c in 0..4 {
        let e = (expected[c].clamp(0.0, 1.0) * 255.0).round();
        assert!(
            (f64::from(got[c]) - e).abs() <= tolerance,
            "{what}: channel {c} is {} expected {e} ({got:?} vs {expected:?})",
            got[c]
        );
    }
}

/// The quantized value of a channel as the framebuffer stores it.
fn stored(c: f32) -> f64 {
    f64::from(unorm8(c)) / 255.0
}

/// GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA over a known background, for several alphas:
/// every channel (alpha too) is a·src + (1 − a)·dst, ±1 step.
#[test]
fn blend_over_is_the_alpha_weighted_mean() {
    gpu(|r| {
        let alphas = [0.0f32, 0.1, 0.25, 0.4, 0.6, 0.75, 0.9, 1.0];
        let (w, h) = (8 * alphas.len() as u32, 8);
        let target = r.create_target(w, h).expect("target");
        let dst = [0.2f32, 0.6, 0.88, 0.52];
        let src = [1.0f32, 0.3, 0.05];
        let quads: Vec<_> = alphas
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                let x0 = (i * 8) as f32;
                rect(
                    x0,
                    0.0,
                    x0 + 8.0,
                    h as f32,
                    0.0,
                    [src[0], src[1], src[2], a],
                )
            })
            .collect();
        let state = RasterState {
            blend: Some(BlendState::over()),
            ..RasterState::default()
        };
        let objects: Vec<_> = quads.iter().map(|q| tris(q, state)).collect();
        let image = render(r, &target, clear(dst, 1.0, 0), pixel_ortho(w, h), &objects);
        for y in 0..h {
            for x in 0..w {
                let a = f64::from(alphas[(x / 8) as usize]);
                let s = [f64::from(src[0]), f64::from(src[1]), f64::from(src[2]), a];
                let expected: [f64; 4] =
                    std::array::from_fn(|c| a * s[c] + (1.0 - a) * stored(dst[c]));
                assert_close(
                    gl_pixel(&image, x, y),
                    expected,
                    1.0,
                    &format!("a={a} ({x},{y})"),
                );
            }
        }
    });
}

/// GL_ONE, GL_ONE: additive, saturating at 1, in one and two layers.
#[test]
fn blend_additive_saturates() {
    gpu(|r| {
        let (w, h) = (32, 16);
        let target = r.create_target(w, h).expect("target");
        let dst = [0.6f32, 0.32, 0.12, 0.52];
        let src = [0.7f32, 0.2, 0.15, 0.3];
        let a = rect(0.0, 0.0, 24.0, 16.0, 0.0, src);
        let b = rect(8.0, 0.0, 32.0, 16.0, 0.0, src);
        let state = RasterState {
            blend: Some(BlendState::func(BlendFactor::One, BlendFactor::One)),
            ..RasterState::default()
        };
        let image = render(
            r,
            &target,
            clear(dst, 1.0, 0),
            pixel_ortho(w, h),
            &[tris(&a, state), tris(&b, state)],
        );
        for y in 0..h {
            for x in 0..w {
                let layers = u32::from(x < 24) + u32::from(x >= 8);
                // Each layer adds src to the stored 8-bit value and saturates.
                let expected: [f64; 4] = std::array::from_fn(|c| {
                    let mut value = stored(dst[c]);
                    for _ in 0..layers {
                        value = ((value + f64::from(src[c])).min(1.0) * 255.0).round() / 255.0;
                    }
                    value
                });
                assert_close(
                    gl_pixel(&image, x, y),
                    expected,
                    1.0,
                    &format!("{layers} layers ({x},{y})"),
                );
            }
        }
        // The red channel really saturated: 0.6 + 0.7 > 1.
        assert_eq!(gl_pixel(&image, 4, 4)[0], 255);
    });
}

/// glColorMask: all 16 combinations side by side; masked-off channels keep the clear colour,
/// the others take the object's, exactly.
#[test]
fn color_mask_writes_only_enabled_channels() {
    gpu(|r| {
        let (w, h) = (16 * 4, 8);
        let target = r.create_target(w, h).expect("target");
        let background = [0.2f32, 0.4, 0.6, 0.8];
        // Channel values away from x.5 after scaling by 255, so rounding is unambiguous.
        let object = [0.92f32, 0.12, 0.72, 0.32];
        let masks: Vec<[bool; 4]> = (0..16u32)
            .map(|m| std::array::from_fn(|c| m & (1 << c) != 0))
            .collect();
        let quads: Vec<_> = (0..16)
            .map(|i| {
                let x0 = (i * 4) as f32;
                rect(x0, 0.0, x0 + 4.0, h as f32, 0.0, object)
            })
            .collect();
        let objects: Vec<_> = quads
            .iter()
            .zip(&masks)
            .map(|(q, &mask)| {
                tris(
                    q,
                    RasterState {
                        color_mask: ColorMask(mask),
                        ..RasterState::default()
                    },
                )
            })
            .collect();
        let image = render(
            r,
            &target,
            clear(background, 1.0, 0),
            pixel_ortho(w, h),
            &objects,
        );
        for y in 0..h {
            for x in 0..w {
                let mask = masks[(x / 4) as usize];
                let expected: [u8; 4] = std::array::from_fn(|c| {
                    unorm8(if mask[c] { object[c] } else { background[c] })
                });
                assert_eq!(gl_pixel(&image, x, y), expected, "mask {mask:?} ({x},{y})");
            }
        }
    });
}

/// glScissor boxes in GL window coordinates (origin bottom-left), including boxes partly or
/// wholly outside the framebuffer and an empty one: a full-screen object lands exactly inside
/// the box.
#[test]
fn scissor_box_uses_gl_window_coordinates() {
    gpu(|r| {
        let (w, h) = (64, 48);
        let target = r.create_target(w, h).expect("target");
        let object = rect(0.0, 0.0, w as f32, h as f32, 0.0, GREEN);
        for scissor in [
            [5, 3, 20, 10],
            [0, 0, 64, 48],
            [-10, 30, 25, 40],
            [50, -5, 30, 20],
            [-5, -5, 100, 100],
            [10, 10, 0, 5],
            [70, 10, 5, 5],
            [20, 47, 10, 1],
        ] {
            let image = render(
                r,
                &target,
                clear(BLUE, 1.0, 0),
                pixel_ortho(w, h),
                &[tris(
                    &object,
                    RasterState {
                        scissor: Some(scissor),
                        ..RasterState::default()
                    },
                )],
            );
            let [sx, sy, sw, sh] = scissor;
            for y in 0..h {
                for x in 0..w {
                    let (xi, yi) = (x as i32, y as i32);
                    let inside = xi >= sx && xi < sx + sw && yi >= sy && yi < sy + sh;
                    let expected = if inside { GREEN } else { BLUE };
                    assert_eq!(
                        gl_pixel(&image, x, y),
                        rgba8(expected),
                        "scissor {scissor:?} at ({x},{y})"
                    );
                }
            }
        }
    });
}

/// Scissor is per draw: two draws in one pass with different boxes, and a third without.
#[test]
fn scissor_changes_between_draws_of_a_pass() {
    gpu(|r| {
        let (w, h) = (32, 32);
        let target = r.create_target(w, h).expect("target");
        let full = |c| rect(0.0, 0.0, w as f32, h as f32, 0.0, c);
        let (a, b, c) = (full(RED), full(GREEN), rect(0.0, 0.0, 4.0, 4.0, 0.0, WHITE));
        let with = |s| RasterState {
            scissor: Some(s),
            ..RasterState::default()
        };
        let image = render(
            r,
            &target,
            clear(BLACK, 1.0, 0),
            pixel_ortho(w, h),
            &[
                tris(&a, with([0, 0, 16, 8])),
                tris(&b, with([16, 24, 16, 8])),
                tris(&c, RasterState::default()),
            ],
        );
        for y in 0..h {
            for x in 0..w {
                let expected = if x < 4 && y < 4 {
                    WHITE
                } else if x < 16 && y < 8 {
                    RED
                } else if x >= 16 && y >= 24 {
                    GREEN
                } else {
                    BLACK
                };
                assert_eq!(gl_pixel(&image, x, y), rgba8(expected), "({x},{y})");
            }
        }
    });
}
