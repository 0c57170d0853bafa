//! Devices that lack optional features: the renderer takes a fallback where one exists and
//! otherwise fails with an error naming the Vulkan feature and the state that needs it.
//! Features are masked with `RendererOptions::disabled_features`, so this runs on any device.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{PolygonMode, ShadeModel};
use ashlar::render::{Clear, Draw, FacePolygonModes, RasterState, Renderer, RendererOptions};
use common::oracle::segment_distance;
use common::*;
use glam::Mat4;

fn without(features: &[&str]) -> RendererOptions {
    RendererOptions {
        disabled_features: features.iter().map(|s| s.to_string()).collect(),
        ..Default::default()
    }
}

/// Draws one object; returns the image or the draw's error message.
fn try_draw(
    r: &mut Renderer,
    primitive: Primitive,
    vertices: &[ashlar::gpu::Vertex],
    state: RasterState,
) -> Result<image::RgbaImage, String> {
    let target = r.create_target(48, 48).expect("target");
    let result = {
        let mut pass = r
            .begin_pass(
                &target,
                &Clear {
                    color: Some(BLACK),
                    ..Clear::default()
                },
            )
            .expect("pass");
        pass.draw(&Draw {
            primitive,
            vertices,
            edge_flags: None,
            modelview: Mat4::IDENTITY,
            projection: pixel_ortho(48, 48),
            state: &state,
        })
    };
    match result {
        Ok(()) => Ok(r.read_color(&target).expect("readback")),
        Err(e) => {
            // The failed draw recorded nothing; the pass still ends and submits cleanly.
            r.finish().expect("finish after a failed draw");
            Err(e.to_string())
        }
    }
}

fn triangle() -> Vec<ashlar::gpu::Vertex> {
    vec![
        v(6.0, 6.0, 0.0, WHITE),
        v(42.0, 8.0, 0.0, WHITE),
        v(20.0, 40.0, 0.0, WHITE),
    ]
}

#[test]
fn wide_native_lines_need_wide_lines() {
    with_renderer(without(&["wideLines"]), |r| {
        let line = [v(4.0, 24.0, 0.0, WHITE), v(44.0, 24.0, 0.0, WHITE)];
        let err = try_draw(
            r,
            Primitive::Lines,
            &line,
            RasterState {
                line_width: 3.0,
                ..Default::default()
            },
        )
        .expect_err("no wide lines");
        assert!(
            err.contains("does not support wideLines, which line_width = 3 needs"),
            "{err}"
        );
        // Width 1 needs nothing.
        try_draw(r, Primitive::Lines, &line, RasterState::default()).expect("thin line");
        // Polygon outlines are drawn by the shader instead, at any width.
        let state = RasterState {
            line_width: 3.0,
            polygon_mode: FacePolygonModes::both(PolygonMode::Line),
            ..Default::default()
        };
        let image = try_draw(r, Primitive::Triangles, &triangle(), state)
            .expect("outline through the shader");
        let tri = [[6.0, 6.0], [42.0, 8.0], [20.0, 40.0]];
        let on_edge = (0..48u32)
            .flat_map(|y| (0..48u32).map(move |x| (x, y)))
            .filter(|&(x, y)| gl_pixel(&image, x, y) == rgba8(WHITE))
            .all(|(x, y)| (0..3).any(|k| segment_distance(tri[k], tri[(k + 1) % 3], x, y) <= 2.0));
        assert!(on_edge, "lit pixels lie within the 3-pixel-wide outline");
    });
}

#[test]
fn large_native_points_need_large_points() {
    with_renderer(without(&["largePoints"]), |r| {
        let point = [v(24.0, 24.0, 0.0, WHITE)];
        let err = try_draw(
            r,
            Primitive::Points,
            &point,
            RasterState {
                point_size: 4.0,
                ..Default::default()
            },
        )
        .expect_err("no large points");
        assert!(
            err.contains("largePoints") && err.contains("point_size = 4"),
            "{err}"
        );
    });
}

#[test]
fn polygon_modes_fall_back_to_the_shader_then_fail_clearly() {
    let line_mode = RasterState {
        polygon_mode: FacePolygonModes::both(PolygonMode::Line),
        ..Default::default()
    };
    with_renderer(without(&["fillModeNonSolid"]), |r| {
        let image = try_draw(r, Primitive::Triangles, &triangle(), line_mode).expect("shader path");
        assert_eq!(
            gl_pixel(&image, 22, 18),
            rgba8(BLACK),
            "interior stays background"
        );
        assert!(image.pixels().any(|p| p.0 == rgba8(WHITE)), "edges drawn");
    });
    with_renderer(without(&["fillModeNonSolid", "geometryShader"]), |r| {
        let err = try_draw(r, Primitive::Triangles, &triangle(), line_mode)
            .expect_err("no way to draw it");
        assert!(err.contains("geometryShader"), "{err}");
        // Fill needs neither.
        try_draw(r, Primitive::Triangles, &triangle(), RasterState::default()).expect("fill");
    });
    with_renderer(without(&["geometryShader"]), |r| {
        let mixed = RasterState {
            polygon_mode: FacePolygonModes {
                front: PolygonMode::Fill,
                back: PolygonMode::Line,
            },
            ..Default::default()
        };
        let err = try_draw(r, Primitive::Triangles, &triangle(), mixed)
            .expect_err("per-face modes need the shader");
        assert!(
            err.contains("does not support geometryShader, which different polygon modes per face"),
            "{err}"
        );
    });
}

#[test]
fn flat_shading_without_the_provoking_vertex_extension_expands() {
    with_renderer(without(&["provokingVertexLast"]), |r| {
        let tri = [
            v(6.0, 6.0, 0.0, RED),
            v(42.0, 8.0, 0.0, GREEN),
            v(20.0, 40.0, 0.0, BLUE),
        ];
        let state = RasterState {
            shade_model: ShadeModel::Flat,
            ..Default::default()
        };
        let image = try_draw(r, Primitive::Triangles, &tri, state).expect("expanded flat shading");
        // GL's provoking vertex of a triangle is its last: blue everywhere inside.
        assert_eq!(gl_pixel(&image, 22, 18), rgba8(BLUE));
        assert_eq!(gl_pixel(&image, 10, 9), rgba8(BLUE));
    });
}

#[test]
fn unknown_feature_names_are_refused() {
    let err = Renderer::new(&without(&["warpDrive"]))
        .err()
        .expect("unknown name");
    let message = err.to_string();
    assert!(
        message.contains("unknown feature \"warpDrive\"") && message.contains("wideLines"),
        "{message}"
    );
}

#[test]
fn the_cli_names_the_scene_line_and_feature() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("wide.toml");
    std::fs::write(
        &scene,
        "[[object]]\nprimitive = \"line_strip\"\nvertices = [[-1, 0, 0], [1, 0, 0]]\nstate = { line_width = 4 }\n",
    )
    .expect("write scene");
    let out = dir.path().join("wide.png");
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .env("ASHLAR_DISABLE_FEATURES", "wideLines")
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run ashlar");
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("wide.toml:1: object[0]: ")
            && stderr.contains("does not support wideLines, which line_width = 4 needs"),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// Renders `draws` into a fresh 48×48 target after a black clear.
fn picture(
    r: &mut Renderer,
    draws: &[(Primitive, &[ashlar::gpu::Vertex], RasterState)],
) -> image::RgbaImage {
    let objects: Vec<Object> = draws
        .iter()
        .map(|&(primitive, vertices, state)| Object {
            primitive,
            vertices,
            state,
        })
        .collect();
    let target = r.create_target(48, 48).expect("target");
    render(
        r,
        &target,
        Clear {
            color: Some(BLACK),
            ..Clear::default()
        },
        pixel_ortho(48, 48),
        &objects,
    )
}

/// Distinct opaque colours for per-vertex colouring.
const VERTEX_COLOURS: [[f32; 4]; 7] = [
    RED,
    GREEN,
    BLUE,
    WHITE,
    [1.0, 1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0, 1.0],
    [1.0, 0.0, 1.0, 1.0],
];

/// A triangle fan and convex polygons of 5 to 7 vertices at several rotations, every vertex
/// with its own colour.
fn fan_fixtures() -> Vec<(Primitive, Vec<ashlar::gpu::Vertex>)> {
    let fan_points = [
        [24.3, 23.1],
        [44.2, 20.4],
        [38.7, 40.9],
        [21.5, 45.2],
        [5.1, 33.8],
        [7.9, 6.3],
        [30.6, 3.2],
    ];
    let fan = fan_points
        .iter()
        .enumerate()
        .map(|(i, p)| v(p[0], p[1], 0.0, VERTEX_COLOURS[i]))
        .collect();
    let mut fixtures = vec![(Primitive::TriangleFan, fan)];
    for k in 0..8 {
        let n = 5 + k % 3;
        let phase = 0.3 + 0.17 * k as f32;
        let polygon = (0..n)
            .map(|i| {
                let a = i as f32 * std::f32::consts::TAU / n as f32 + phase;
                let color = VERTEX_COLOURS[i];
                v(24.2 + 19.0 * a.cos(), 23.7 + 17.0 * a.sin(), 0.0, color)
            })
            .collect();
        fixtures.push((Primitive::Polygon, polygon));
    }
    fixtures
}

/// Every fixture drawn with `state`, on an unmasked renderer (native fans) and on one without
/// `triangleFans` (triangle lists): pairs of (what, native picture, fallback picture).
fn fans_native_and_masked(state: RasterState) -> Vec<(String, image::RgbaImage, image::RgbaImage)> {
    let fixtures = fan_fixtures();
    let mut native = Vec::new();
    with_renderer(RendererOptions::default(), |r| {
        assert!(
            r.device().features().triangle_fans,
            "the reference device draws fans natively"
        );
        for (primitive, vertices) in &fixtures {
            native.push(picture(r, &[(*primitive, vertices, state)]));
        }
    });
    let mut masked = Vec::new();
    with_renderer(without(&["triangleFans"]), |r| {
        assert!(!r.device().features().triangle_fans, "masked");
        for (primitive, vertices) in &fixtures {
            masked.push(picture(r, &[(*primitive, vertices, state)]));
        }
    });
    fixtures
        .iter()
        .enumerate()
        .zip(native.into_iter().zip(masked))
        .map(|((i, (primitive, vertices)), (a, b))| {
            let what = format!(
                "fixture {i}: {primitive:?} of {} vertices, {:?}",
                vertices.len(),
                state.shade_model
            );
            (what, a, b)
        })
        .collect()
}

/// Pixels where two pictures differ, and the largest channel difference among them.
fn differences(a: &image::RgbaImage, b: &image::RgbaImage) -> (usize, u8) {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p != q)
        .fold((0, 0), |(n, worst), (p, q)| {
            let d = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
            (n + 1, worst.max(d))
        })
}

/// Without `triangleFans` (portability devices) GL_TRIANGLE_FAN and GL_POLYGON become
/// triangle lists with the same triangles. Flat-shaded (one colour per triangle, GL's
/// provoking vertex) the pictures equal the native fans' exactly; smooth-shaded, the same
/// pixels are covered and colours agree to within one 8-bit step (see the ignored test below
/// for exact equality).
#[test]
fn triangle_fans_fall_back_to_the_same_triangles() {
    let flat = RasterState {
        shade_model: ShadeModel::Flat,
        ..RasterState::default()
    };
    for (what, native, masked) in fans_native_and_masked(flat) {
        assert_eq!(differences(&native, &masked), (0, 0), "{what}");
        let lit = masked.pixels().filter(|p| p.0 != rgba8(BLACK)).count();
        assert!(lit > 500, "{what}: {lit} pixels drawn");
    }
    for (what, native, masked) in fans_native_and_masked(RasterState::default()) {
        let coverage = |image: &image::RgbaImage| -> Vec<bool> {
            image.pixels().map(|p| p.0 != rgba8(BLACK)).collect()
        };
        assert!(coverage(&native) == coverage(&masked), "{what}: coverage");
        let (_, worst) = differences(&native, &masked);
        assert!(worst <= 1, "{what}: colours differ by {worst}");
    }
}

/// Smooth shading through the fallback lists is pixel-identical to native fans.
#[test]
fn triangle_fan_fallback_is_pixel_identical_when_smooth() {
    for (what, native, masked) in fans_native_and_masked(RasterState::default()) {
        assert_eq!(differences(&native, &masked), (0, 0), "{what}");
    }
}

/// Without `pointPolygons`, GL_POINT polygon mode goes through the geometry shader and still
/// draws exactly the squares of the point size centred on the polygon's vertices (which are
/// on pixel centres, so no pixel is a tie), for point size 1 and 3, on triangles and on a
/// GL_POLYGON.
#[test]
fn point_mode_polygons_without_point_polygons() {
    with_renderer(without(&["pointPolygons"]), |r| {
        assert!(!r.device().features().point_polygons, "masked");
        let triangle: Vec<[f32; 2]> = vec![[6.5, 6.5], [41.5, 9.5], [19.5, 40.5]];
        let pentagon: Vec<[f32; 2]> = vec![
            [24.5, 4.5],
            [43.5, 18.5],
            [36.5, 42.5],
            [11.5, 42.5],
            [4.5, 18.5],
        ];
        for (primitive, points) in [
            (Primitive::Triangles, &triangle),
            (Primitive::Polygon, &pentagon),
        ] {
            let vs: Vec<_> = points.iter().map(|p| v(p[0], p[1], 0.0, WHITE)).collect();
            for size in [1.0f32, 3.0] {
                let state = RasterState {
                    point_size: size,
                    polygon_mode: FacePolygonModes::both(PolygonMode::Point),
                    ..Default::default()
                };
                let image = picture(r, &[(primitive, &vs, state)]);
                let half = f64::from(size) / 2.0;
                for y in 0..48u32 {
                    for x in 0..48u32 {
                        let c = [f64::from(x) + 0.5, f64::from(y) + 0.5];
                        let on_square = points.iter().any(|p| {
                            (c[0] - f64::from(p[0])).abs() < half
                                && (c[1] - f64::from(p[1])).abs() < half
                        });
                        let expected = if on_square { WHITE } else { BLACK };
                        assert_eq!(
                            gl_pixel(&image, x, y),
                            rgba8(expected),
                            "{primitive:?} point size {size} at ({x},{y})"
                        );
                    }
                }
            }
        }
    });
}
