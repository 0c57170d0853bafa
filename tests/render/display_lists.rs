//! SPEC D2: display lists use the matrices and state current at call time, nest, persist
//! their matrix and state changes, refuse compiling inside a compile, and free their memory
//! when deleted; a list renders exactly what the same immediate-mode calls render.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{PolygonMode, ShadeModel};
use ashlar::render::{
    Clear, DisplayLists, FacePolygonModes, GlContext, ListMode, Pass, Renderer, StatePatch, Target,
};
use common::oracle::{triangle_coverage, Coverage};
use common::*;

const W: u32 = 64;
const H: u32 = 48;

/// A small triangle at the origin, in immediate mode.
fn triangle(gl: &mut GlContext) {
    gl.begin(Primitive::Triangles).expect("begin");
    gl.color3(1.0, 0.0, 0.0);
    gl.vertex2(0.0, 0.0);
    gl.color3(0.0, 1.0, 0.0);
    gl.vertex2(10.0, 0.0);
    gl.color3(0.0, 0.0, 1.0);
    gl.vertex2(0.0, 10.0);
}

fn frame(
    r: &mut Renderer,
    target: &Target,
    gl: &mut GlContext,
    body: impl FnOnce(&mut GlContext, &mut Pass<'_>),
) -> image::RgbaImage {
    gl.projection.load(pixel_ortho(W, H));
    {
        let mut pass = r
            .begin_pass(
                target,
                &Clear {
                    color: Some(BLACK),
                    ..Clear::default()
                },
            )
            .expect("pass");
        body(gl, &mut pass);
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

#[test]
fn calls_use_the_matrices_current_at_call_time() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile).expect("new list");
        triangle(&mut gl);
        gl.end_recorded().expect("end into the list");
        assert_eq!(gl.end_list(r, &mut lists).expect("compile"), None);
        let offsets = [(2.0f32, 3.0f32), (30.0, 5.0), (12.0, 30.0)];
        let image = frame(r, &target, &mut gl, |gl, pass| {
            for &(x, y) in &offsets {
                gl.push_matrix().expect("push");
                gl.translate(x, y, 0.0).expect("translate");
                gl.call_list(pass, &lists, name).expect("call");
                gl.pop_matrix().expect("pop");
            }
        });
        // Oracle: the three translated triangles' coverage.
        for y in 0..H {
            for x in 0..W {
                let covs: Vec<Coverage> = offsets
                    .iter()
                    .map(|&(dx, dy)| {
                        let t = [
                            [dx as f64, dy as f64],
                            [dx as f64 + 10.0, dy as f64],
                            [dx as f64, dy as f64 + 10.0],
                        ];
                        triangle_coverage(t, x, y, 0.01)
                    })
                    .collect();
                let lit = gl_pixel(&image, x, y) != rgba8(BLACK);
                if covs.contains(&Coverage::Inside) {
                    assert!(lit, "({x},{y}) inside a copy");
                } else if covs.iter().all(|c| *c == Coverage::Outside) {
                    assert!(!lit, "({x},{y}) outside every copy");
                }
            }
        }
    });
}

#[test]
fn a_thousand_calls_equal_a_thousand_immediate_draws() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile).expect("new list");
        // A small quad strip ring, like a coarse torus seen from above.
        gl.begin(Primitive::QuadStrip).expect("begin");
        for i in 0..=8 {
            let a = i as f32 / 8.0 * std::f32::consts::TAU;
            gl.color3(i as f32 / 8.0, 1.0 - i as f32 / 8.0, 0.5);
            gl.vertex2(3.0 * a.cos(), 3.0 * a.sin());
            gl.vertex2(1.5 * a.cos(), 1.5 * a.sin());
        }
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile");
        let place = |gl: &mut GlContext, k: usize| {
            gl.load_identity().expect("identity");
            gl.translate(
                4.0 + (k % 40) as f32 * 1.45,
                4.0 + (k / 40) as f32 * 1.6,
                0.0,
            )
            .expect("translate");
            gl.rotate(k as f32 * 7.0, 0.0, 0.0, 1.0).expect("rotate");
        };
        let listed = frame(r, &target, &mut gl, |gl, pass| {
            for k in 0..1000 {
                place(gl, k);
                gl.call_list(pass, &lists, name).expect("call");
            }
        });
        let immediate = frame(r, &target, &mut gl, |gl, pass| {
            for k in 0..1000 {
                place(gl, k);
                gl.begin(Primitive::QuadStrip).expect("begin");
                for i in 0..=8 {
                    let a = i as f32 / 8.0 * std::f32::consts::TAU;
                    gl.color3(i as f32 / 8.0, 1.0 - i as f32 / 8.0, 0.5);
                    gl.vertex2(3.0 * a.cos(), 3.0 * a.sin());
                    gl.vertex2(1.5 * a.cos(), 1.5 * a.sin());
                }
                gl.end(pass).expect("end");
            }
        });
        assert!(listed.pixels().filter(|p| p.0 != rgba8(BLACK)).count() > 500);
        let differing = listed
            .pixels()
            .zip(immediate.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "the list draws exactly what immediate mode draws"
        );
    });
}

#[test]
fn nested_lists_state_and_matrix_changes_persist() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let first = lists.gen_lists(2);
        let (inner, outer) = (first, first + 1);
        gl.new_list(inner, ListMode::Compile).expect("inner");
        triangle(&mut gl);
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile inner");
        gl.new_list(outer, ListMode::Compile).expect("outer");
        assert!(
            gl.new_list(99, ListMode::Compile).is_err(),
            "compiling inside a compile"
        );
        gl.translate(20.0, 10.0, 0.0).expect("recorded translate");
        gl.patch_state(StatePatch {
            shade_model: Some(ShadeModel::Flat),
            ..StatePatch::default()
        });
        gl.record_call_list(inner).expect("nested call");
        gl.end_list(r, &mut lists).expect("compile outer");
        // Compiling executed nothing: the context's matrix and state are unchanged.
        assert_eq!(gl.modelview.top(), glam::Mat4::IDENTITY);
        assert_eq!(gl.state.shade_model, ShadeModel::Smooth);
        let image = frame(r, &target, &mut gl, |gl, pass| {
            gl.call_list(pass, &lists, outer).expect("call outer")
        });
        // The inner triangle drawn translated by (20, 10), flat with its last vertex (blue).
        assert_eq!(gl_pixel(&image, 22, 12), rgba8(BLUE));
        assert_eq!(gl_pixel(&image, 2, 2), rgba8(BLACK));
        // GL: the list's translate and glShadeModel persist after the call.
        assert_eq!(
            gl.modelview.top(),
            glam::Mat4::from_translation(glam::Vec3::new(20.0, 10.0, 0.0))
        );
        assert_eq!(gl.state.shade_model, ShadeModel::Flat);
        // Calling a name without a list does nothing.
        frame(r, &target, &mut gl, |gl, pass| {
            gl.call_list(pass, &lists, 12345).expect("no-op")
        });
    });
}

#[test]
fn lists_render_the_textbook_cylinder_exactly() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let mantle = |gl: &mut GlContext| {
            gl.begin(Primitive::QuadStrip).expect("begin");
            let mut angle = 0.0f32;
            let mut pivot = 1;
            while angle < std::f32::consts::TAU {
                if pivot % 2 == 0 {
                    gl.color3(0.0, 1.0, 0.0);
                } else {
                    gl.color3(1.0, 0.0, 0.0);
                }
                pivot += 1;
                gl.vertex3(20.0 * angle.sin(), 20.0 * angle.cos(), -20.0);
                gl.vertex3(20.0 * angle.sin(), 20.0 * angle.cos(), 20.0);
                angle += std::f32::consts::PI / 8.0;
            }
        };
        gl.state.depth_test = true;
        gl.state.shade_model = ShadeModel::Flat;
        gl.state.polygon_mode = FacePolygonModes {
            front: PolygonMode::Fill,
            back: PolygonMode::Line,
        };
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::CompileAndExecute)
            .expect("new list");
        mantle(&mut gl);
        gl.end_recorded().expect("end");
        assert_eq!(gl.end_list(r, &mut lists).expect("compile"), Some(name));
        let setup = |gl: &mut GlContext| {
            gl.projection
                .load(ashlar::math::ortho(-32.0, 32.0, -24.0, 24.0, -40.0, 40.0));
            gl.modelview
                .load(glam::Mat4::from_rotation_x((-85.0f32).to_radians()));
        };
        let mut listed = None;
        let mut immediate = None;
        for use_list in [true, false] {
            setup(&mut gl);
            {
                let mut pass = r
                    .begin_pass(
                        &target,
                        &Clear {
                            color: Some(BLACK),
                            ..Clear::default()
                        },
                    )
                    .expect("pass");
                if use_list {
                    gl.call_list(&mut pass, &lists, name).expect("call");
                } else {
                    mantle(&mut gl);
                    gl.end(&mut pass).expect("end");
                }
                pass.end().expect("end pass");
            }
            let image = r.read_color(&target).expect("readback");
            if use_list {
                listed = Some(image)
            } else {
                immediate = Some(image)
            }
        }
        let (listed, immediate) = (listed.expect("listed"), immediate.expect("immediate"));
        assert!(
            listed.pixels().any(|p| p.0 == rgba8(RED))
                && listed.pixels().any(|p| p.0 == rgba8(GREEN))
        );
        assert!(
            listed == immediate,
            "display list and immediate mode differ"
        );
    });
}

#[test]
fn names_misuse_and_deletion() {
    gpu(|r| {
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        assert_eq!(lists.gen_lists(0), 0);
        let a = lists.gen_lists(3);
        let b = lists.gen_lists(2);
        assert!(b >= a + 3, "ranges do not overlap: {a}, {b}");
        assert!(!lists.is_list(a), "reserved is not compiled");
        assert!(
            gl.end_list(r, &mut lists).is_err(),
            "end_list without new_list"
        );
        assert!(gl.new_list(0, ListMode::Compile).is_err(), "name 0");
        assert!(gl.end_recorded().is_err(), "end_recorded outside a list");
        r.finish().expect("settle");
        let before = r.device().memory_usage().allocated_bytes;
        gl.new_list(a, ListMode::Compile).expect("new");
        gl.begin(Primitive::Points).expect("begin");
        for i in 0..2000 {
            gl.vertex2(i as f32, 0.0);
        }
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile");
        r.finish().expect("upload done");
        assert!(lists.is_list(a));
        assert_eq!(
            lists.gpu_bytes(),
            2000 * std::mem::size_of::<ashlar::gpu::Vertex>() as u64
        );
        assert!(
            r.device().memory_usage().allocated_bytes
                >= before + 2000 * std::mem::size_of::<ashlar::gpu::Vertex>() as u64
        );
        lists.delete_lists(a, 3);
        assert!(!lists.is_list(a));
        assert_eq!(lists.gpu_bytes(), 0);
        r.finish().expect("nothing pending");
        assert!(
            r.device().memory_usage().allocated_bytes <= before,
            "deleting freed the list's GPU memory"
        );
        // Deleted names can be handed out again.
        assert_eq!(lists.gen_lists(1), a);
    });
}

/// The secondary-command-buffer replay renders exactly what primary replay renders, over
/// several frames, recording each call slot's secondary once and replaying it afterwards.
#[test]
fn secondary_replay_equals_primary_replay_and_records_once() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(2);
        let with_state = name + 1;
        for (list, patch) in [(name, false), (with_state, true)] {
            gl.new_list(list, ListMode::Compile).expect("new list");
            if patch {
                // A state change inside the list: replayed into the primary instead.
                gl.patch_state(StatePatch {
                    shade_model: Some(ShadeModel::Flat),
                    ..StatePatch::default()
                });
            }
            gl.begin(Primitive::QuadStrip).expect("begin");
            for i in 0..=6 {
                let a = i as f32 / 6.0 * std::f32::consts::TAU;
                gl.color3(i as f32 / 6.0, 0.3, 1.0 - i as f32 / 6.0);
                gl.vertex2(3.0 * a.cos(), 3.0 * a.sin());
                gl.vertex2(1.2 * a.cos(), 1.2 * a.sin());
            }
            gl.end_recorded().expect("end");
            gl.end_list(r, &mut lists).expect("compile");
        }
        let place = |gl: &mut GlContext, k: usize| {
            gl.load_identity().expect("identity");
            gl.translate(
                4.0 + (k % 20) as f32 * 3.0,
                4.0 + (k / 20 % 14) as f32 * 3.0,
                0.0,
            )
            .expect("translate");
        };
        let mut reference = None;
        for frame_index in 0..4 {
            let replayed = frame_index > 0;
            lists.begin_frame(r).expect("begin frame");
            let image = frame(r, &target, &mut gl, |gl, pass| {
                gl.state.shade_model = ShadeModel::Smooth;
                for k in 0..300 {
                    place(gl, k);
                    common::call_list(gl, pass, &mut lists, name, replayed);
                    if k % 50 == 0 {
                        // Inline work between list calls (the pass switches instances).
                        triangle(gl);
                        gl.end(pass).expect("inline triangle");
                    }
                }
                place(gl, 299);
                gl.call_list_replayed(pass, &mut lists, with_state)
                    .expect("falls back to primary replay");
            });
            match &reference {
                None => reference = Some(image),
                Some(reference) => {
                    let differing = reference
                        .pixels()
                        .zip(image.pixels())
                        .filter(|(a, b)| a != b)
                        .count();
                    assert_eq!(
                        differing, 0,
                        "frame {frame_index}: secondaries differ from primary replay"
                    );
                }
            }
            if frame_index >= 1 {
                // Frame 1 records 300 secondaries (one per call slot and ring copy); frames 2-3
                // use the other ring copies (frames in flight 2 → 3 copies), then replay.
                let recorded = lists.secondaries_recorded();
                assert_eq!(
                    recorded,
                    300 * frame_index.min(3) as u64,
                    "after frame {frame_index}"
                );
            }
        }
        // A fourth replayed frame reuses the first ring copy's secondaries: nothing new.
        lists.begin_frame(r).expect("begin frame");
        frame(r, &target, &mut gl, |gl, pass| {
            for k in 0..300 {
                place(gl, k);
                gl.call_list_replayed(pass, &mut lists, name)
                    .expect("replayed call");
            }
        });
        assert_eq!(
            lists.secondaries_recorded(),
            900,
            "steady state: replay only"
        );
        lists.delete_lists(name, 2);
        r.finish().expect("finish");
    });
}

/// Clip planes apply to display lists however they are replayed: a call replayed "from a
/// secondary" under a clip plane falls back to primary replay (the secondaries' instanced
/// program has no clip planes) and draws what glCallList draws: the part of the window-filling
/// rectangle at eye x >= 20.
#[test]
fn clip_planes_apply_to_replayed_list_calls() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile).expect("new list");
        // Triangles: a list that secondaries can replay as it is.
        gl.begin(Primitive::Triangles).expect("begin");
        gl.color3(1.0, 1.0, 1.0);
        let (w, h) = (W as f32, H as f32);
        for (x, y) in [(0.0, 0.0), (w, 0.0), (w, h), (0.0, 0.0), (w, h), (0.0, h)] {
            gl.vertex2(x, y);
        }
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile");
        // Eye x >= 20 (the modelview is the identity, so eye = window coordinates).
        gl.state.clip_planes = [Some([1.0, 0.0, 0.0, -20.0]), None, None, None, None, None];
        let mut images = Vec::new();
        for replayed in [false, true] {
            lists.begin_frame(r).expect("begin frame");
            images.push(frame(r, &target, &mut gl, |gl, pass| {
                gl.load_identity().expect("identity");
                common::call_list(gl, pass, &mut lists, name, replayed);
            }));
        }
        for image in &images {
            for x in 0..W {
                let lit = image.get_pixel(x, H / 2).0[0] == 255;
                assert_eq!(lit, x >= 20, "column {x}");
            }
        }
    });
}

/// A list replayed from a secondary recorded under one point state and called again under
/// another (GL_POINT_SMOOTH, then polygon stipple on a filled quad) draws what the primary
/// replay draws under the new state: the recorded secondary is not reused for it.
#[test]
fn replayed_calls_follow_point_smooth_and_stipple_changes() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile).expect("new list");
        gl.begin(Primitive::Points).expect("begin");
        gl.color3(1.0, 1.0, 1.0);
        gl.vertex2(20.5, 20.5);
        gl.end_recorded().expect("end");
        gl.begin(Primitive::Triangles).expect("begin");
        for (x, y) in [(40.0, 4.0), (60.0, 4.0), (60.0, 30.0)] {
            gl.vertex2(x, y);
        }
        gl.end_recorded().expect("end");
        gl.end_list(r, &mut lists).expect("compile");
        gl.state.point_size = 12.0;
        let stipple = ashlar::gpu::state::PolygonStipple {
            rows: [0xaaaa_aaaa; 32],
        };
        let states = [
            (false, None),
            (true, None),
            (true, Some(stipple)),
            (false, None),
        ];
        for (point_smooth, polygon_stipple) in states {
            gl.state.point_smooth = point_smooth;
            gl.state.polygon_stipple = polygon_stipple;
            // The primary replay, then replayed frames through every copy of the matrix ring
            // (secondaries are cached per copy: each must follow the new state).
            let mut images = Vec::new();
            for replayed in [false, true, true, true, true] {
                lists.begin_frame(r).expect("begin frame");
                images.push(frame(r, &target, &mut gl, |gl, pass| {
                    gl.load_identity().expect("identity");
                    common::call_list(gl, pass, &mut lists, name, replayed);
                }));
            }
            for (k, image) in images.iter().enumerate().skip(1) {
                assert!(
                    *image == images[0],
                    "point_smooth {point_smooth}, stipple {}: replayed frame {k} differs",
                    polygon_stipple.is_some()
                );
            }
        }
    });
}
