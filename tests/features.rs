//! Devices that lack optional features: the renderer takes a fallback where one exists and
//! otherwise fails with an error naming the Vulkan feature and the state that needs it.
//! Features are masked with `RendererOptions::disabled_features`, so this runs on any device.

mod common;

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
    vertices: &[ashlar::gpu::ColorVertex],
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

fn triangle() -> Vec<ashlar::gpu::ColorVertex> {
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
