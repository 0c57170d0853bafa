//! SPEC D5: buffer objects with STATIC / DYNAMIC / STREAM memory strategies render what client
//! arrays render, updates are visible to later draws and never to earlier ones (validation
//! and synchronization validation clean), and misuse is an error.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{PolygonMode, ShadeModel};
use ashlar::gpu::Vertex;
use ashlar::render::{
    BufferDraw, BufferKind, BufferObject, BufferSource, Clear, Draw, Elements, FacePolygonModes,
    IndexSize, RasterState, Renderer, RendererOptions, Target, UsageHint,
};
use common::*;
use glam::Mat4;

const W: u32 = 40;
const H: u32 = 32;
const HINTS: [UsageHint; 3] = [UsageHint::Static, UsageHint::Dynamic, UsageHint::Stream];

/// Two quads (GL_QUADS, 8 vertices) with per-vertex colours k/255.
fn quads(color: [f32; 4]) -> Vec<Vertex> {
    let c2 = [color[2], color[0], color[1], 1.0];
    vec![
        v(2.0, 2.0, 0.0, color),
        v(18.0, 3.0, 0.0, color),
        v(17.0, 28.0, 0.0, c2),
        v(3.0, 27.0, 0.0, c2),
        v(21.0, 4.0, 0.0, c2),
        v(38.0, 2.0, 0.0, color),
        v(37.0, 30.0, 0.0, color),
        v(22.0, 29.0, 0.0, c2),
    ]
}

fn clear() -> Clear {
    Clear {
        color: Some(BLACK),
        ..Clear::default()
    }
}

fn client_image(
    r: &mut Renderer,
    target: &Target,
    vertices: &[Vertex],
    state: &RasterState,
) -> image::RgbaImage {
    {
        let mut pass = r.begin_pass(target, &clear()).expect("pass");
        pass.draw(&Draw {
            primitive: Primitive::Quads,
            vertices,
            edge_flags: None,
            modelview: Mat4::IDENTITY,
            projection: pixel_ortho(W, H),
            state,
        })
        .expect("client draw");
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

fn buffer_image(r: &mut Renderer, target: &Target, draw: &BufferDraw<'_>) -> image::RgbaImage {
    {
        let mut pass = r.begin_pass(target, &clear()).expect("pass");
        pass.draw_buffers(draw).expect("buffer draw");
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

fn bytes(vertices: &[Vertex]) -> &[u8] {
    bytemuck::cast_slice(vertices)
}

#[test]
fn every_hint_and_source_renders_what_client_arrays_render() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let vertices = quads([1.0, 0.2, 0.6, 1.0]);
        let states = [
            RasterState::default(),
            RasterState {
                shade_model: ShadeModel::Flat,
                ..RasterState::default()
            },
            // Line mode on quads takes the polygon-mode shader, which reads the shadow copy.
            RasterState {
                polygon_mode: FacePolygonModes::both(PolygonMode::Line),
                ..RasterState::default()
            },
        ];
        for state in &states {
            let reference = client_image(r, &target, &vertices, state);
            assert!(
                reference.pixels().any(|p| p.0 != rgba8(BLACK)),
                "something drawn"
            );
            for hint in HINTS {
                let vbo = r
                    .create_buffer("quads", BufferKind::Vertices, hint, bytes(&vertices))
                    .expect("vbo");
                let arrays = BufferDraw {
                    primitive: Primitive::Quads,
                    vertices: &vbo,
                    source: BufferSource::Arrays { first: 0, count: 8 },
                    modelview: Mat4::IDENTITY,
                    projection: pixel_ortho(W, H),
                    state,
                };
                assert!(
                    buffer_image(r, &target, &arrays) == reference,
                    "{hint:?} arrays, {state:?}"
                );
                let idx16: Vec<u16> = (0..8).collect();
                let idx32: Vec<u32> = (0..8).collect();
                let idx8: Vec<u8> = (0..8).collect();
                for (size, data) in [
                    (
                        IndexSize::U16,
                        bytemuck::cast_slice::<u16, u8>(&idx16).to_vec(),
                    ),
                    (
                        IndexSize::U32,
                        bytemuck::cast_slice::<u32, u8>(&idx32).to_vec(),
                    ),
                    (IndexSize::U8, idx8.clone()),
                ] {
                    let ibo = r
                        .create_buffer("indices", BufferKind::Indices, hint, &data)
                        .expect("ibo");
                    let elements = BufferDraw {
                        source: BufferSource::Elements {
                            indices: &ibo,
                            size,
                            first: 0,
                            count: 8,
                        },
                        ..arrays
                    };
                    assert!(
                        buffer_image(r, &target, &elements) == reference,
                        "{hint:?} {size:?} elements, {state:?}"
                    );
                }
            }
        }
        // A native primitive straight from the buffers: GL_TRIANGLES, indexed, no conversion.
        let tris: Vec<Vertex> = vec![
            v(2.0, 2.0, 0.0, RED),
            v(30.0, 4.0, 0.0, GREEN),
            v(10.0, 28.0, 0.0, BLUE),
            v(36.0, 30.0, 0.0, WHITE),
        ];
        let reference = {
            let mut pass = r.begin_pass(&target, &clear()).expect("pass");
            let state = RasterState::default();
            let draw = Draw {
                primitive: Primitive::Triangles,
                vertices: &tris,
                edge_flags: None,
                modelview: Mat4::IDENTITY,
                projection: pixel_ortho(W, H),
                state: &state,
            };
            pass.draw_elements(&draw, Elements::U16(&[0, 1, 2, 2, 1, 3]))
                .expect("client");
            pass.end().expect("end");
            r.read_color(&target).expect("readback")
        };
        let state = RasterState::default();
        let vbo = r
            .create_buffer(
                "tris",
                BufferKind::Vertices,
                UsageHint::Static,
                bytes(&tris),
            )
            .expect("vbo");
        let ibo = r
            .create_buffer(
                "tri indices",
                BufferKind::Indices,
                UsageHint::Static,
                bytemuck::cast_slice::<u16, u8>(&[9, 9, 0, 1, 2, 2, 1, 3]),
            )
            .expect("ibo");
        let draw = BufferDraw {
            primitive: Primitive::Triangles,
            vertices: &vbo,
            source: BufferSource::Elements {
                indices: &ibo,
                size: IndexSize::U16,
                first: 2,
                count: 6,
            },
            modelview: Mat4::IDENTITY,
            projection: pixel_ortho(W, H),
            state: &state,
        };
        assert!(
            buffer_image(r, &target, &draw) == reference,
            "indices from an offset into the index buffer"
        );
    });
}

/// Updates made while an earlier frame is still in flight must not change that frame.
#[test]
fn updates_never_reach_draws_recorded_before_them() {
    gpu(|r| {
        let first = r.create_target(W, H).expect("target");
        let second = r.create_target(W, H).expect("target");
        for hint in HINTS {
            let red = quads(RED);
            let blue = quads(BLUE);
            let mut vbo = r
                .create_buffer("updated", BufferKind::Vertices, hint, bytes(&red))
                .expect("vbo");
            let state = RasterState {
                shade_model: ShadeModel::Flat,
                ..RasterState::default()
            };
            let draw_into = |r: &mut Renderer, target: &Target, vbo: &BufferObject| {
                let mut pass = r.begin_pass(target, &clear()).expect("pass");
                pass.draw_buffers(&BufferDraw {
                    primitive: Primitive::Quads,
                    vertices: vbo,
                    source: BufferSource::Arrays { first: 0, count: 8 },
                    modelview: Mat4::IDENTITY,
                    projection: pixel_ortho(W, H),
                    state: &state,
                })
                .expect("draw");
                pass.end().expect("end");
            };
            draw_into(r, &first, &vbo);
            // Frame 1 is recorded (and maybe submitted, not waited for) before the update.
            if hint != UsageHint::Dynamic {
                r.flush().expect("flush");
            }
            r.buffer_data(&mut vbo, bytes(&blue)).expect("update");
            draw_into(r, &second, &vbo);
            r.finish().expect("finish");
            let a = r.read_color(&first).expect("first");
            let b = r.read_color(&second).expect("second");
            // Flat shading: each quad takes its last vertex's colour (vertex 3 and 7).
            assert_eq!(
                gl_pixel(&a, 10, 15),
                rgba8(quads(RED)[3].color),
                "{hint:?}: frame 1 keeps the old data"
            );
            assert_eq!(
                gl_pixel(&b, 10, 15),
                rgba8(quads(BLUE)[3].color),
                "{hint:?}: frame 2 sees the update"
            );
            assert_eq!(
                gl_pixel(&b, 30, 15),
                rgba8(quads(BLUE)[7].color),
                "{hint:?}: second quad too"
            );
            if hint == UsageHint::Dynamic {
                assert!(
                    vbo.renames() >= 1,
                    "a busy dynamic buffer is renamed, not overwritten"
                );
            }
        }
    });
}

#[test]
fn sub_data_updates_a_range_between_passes_of_one_frame() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        for hint in HINTS {
            let mut vertices = quads(RED);
            let mut vbo = r
                .create_buffer("partial", BufferKind::Vertices, hint, bytes(&vertices))
                .expect("vbo");
            let state = RasterState {
                shade_model: ShadeModel::Flat,
                ..RasterState::default()
            };
            fn draw<'a>(
                vbo: &'a BufferObject,
                first: u32,
                state: &'a RasterState,
            ) -> BufferDraw<'a> {
                BufferDraw {
                    primitive: Primitive::Quads,
                    vertices: vbo,
                    source: BufferSource::Arrays { first, count: 4 },
                    modelview: Mat4::IDENTITY,
                    projection: pixel_ortho(W, H),
                    state,
                }
            }
            {
                let mut pass = r.begin_pass(&target, &clear()).expect("pass");
                pass.draw_buffers(&draw(&vbo, 0, &state))
                    .expect("left quad, old colour");
                pass.end().expect("end");
            }
            // Only vertex 7 (the right quad's provoking vertex) changes, mid-frame.
            vertices[7].color = GREEN;
            let offset = 7 * std::mem::size_of::<Vertex>();
            r.buffer_sub_data(&mut vbo, offset, bytemuck::bytes_of(&vertices[7]))
                .expect("sub data");
            {
                let mut pass = r
                    .begin_pass(&target, &Clear::none())
                    .expect("second pass keeps the picture");
                pass.draw_buffers(&draw(&vbo, 4, &state))
                    .expect("right quad, new colour");
                pass.end().expect("end");
            }
            let image = r.read_color(&target).expect("readback");
            assert_eq!(
                gl_pixel(&image, 10, 15),
                rgba8(quads(RED)[3].color),
                "{hint:?}: left keeps its colour"
            );
            assert_eq!(
                gl_pixel(&image, 30, 15),
                rgba8(GREEN),
                "{hint:?}: right sees the sub-data"
            );
            assert_eq!(vbo.contents(), bytes(&vertices));
        }
    });
}

#[test]
fn memory_per_strategy() {
    let options = RendererOptions::default();
    with_renderer(options, |r| {
        let data = vec![0u8; 32 * 1024];
        let before = r.device().memory_usage().allocated_bytes;
        let stat = r
            .create_buffer("s", BufferKind::Vertices, UsageHint::Static, &data)
            .expect("static");
        let dynamic = r
            .create_buffer("d", BufferKind::Vertices, UsageHint::Dynamic, &data)
            .expect("dynamic");
        r.set_frames_in_flight(3);
        let stream = r
            .create_buffer("t", BufferKind::Vertices, UsageHint::Stream, &data)
            .expect("stream");
        assert_eq!(stat.gpu_bytes(), 32 * 1024);
        assert_eq!(dynamic.gpu_bytes(), 32 * 1024);
        assert_eq!(
            stream.gpu_bytes(),
            4 * 32 * 1024,
            "one copy per frame in flight plus one"
        );
        r.finish().expect("finish");
        assert!(r.device().memory_usage().allocated_bytes >= before + 6 * 32 * 1024);
    });
}

#[test]
fn misuse_is_an_error() {
    gpu(|r| {
        let target = r.create_target(8, 8).expect("target");
        let vertices = quads(RED);
        let vbo = r
            .create_buffer(
                "v",
                BufferKind::Vertices,
                UsageHint::Static,
                bytes(&vertices),
            )
            .expect("vbo");
        let ibo = r
            .create_buffer(
                "i",
                BufferKind::Indices,
                UsageHint::Static,
                bytemuck::cast_slice::<u16, u8>(&[0, 1, 8]),
            )
            .expect("ibo");
        let state = RasterState::default();
        let mut pass = r.begin_pass(&target, &clear()).expect("pass");
        let base = BufferDraw {
            primitive: Primitive::Triangles,
            vertices: &vbo,
            source: BufferSource::Arrays { first: 6, count: 3 },
            modelview: Mat4::IDENTITY,
            projection: Mat4::IDENTITY,
            state: &state,
        };
        let err = pass.draw_buffers(&base).expect_err("past the vertices");
        assert!(err.to_string().contains("first 6, count 3"), "{err}");
        let err = pass
            .draw_buffers(&BufferDraw {
                source: BufferSource::Elements {
                    indices: &ibo,
                    size: IndexSize::U16,
                    first: 0,
                    count: 3,
                },
                ..base
            })
            .expect_err("index 8 of 8 vertices");
        assert!(
            err.to_string().contains("below the vertex count 8"),
            "{err}"
        );
        let err = pass
            .draw_buffers(&BufferDraw {
                vertices: &ibo,
                ..base
            })
            .expect_err("not a vertex buffer");
        assert!(err.to_string().contains("not a vertex buffer"), "{err}");
        pass.end().expect("end");
        let err = r
            .create_buffer("empty", BufferKind::Vertices, UsageHint::Static, &[])
            .expect_err("empty");
        assert!(err.to_string().contains("at least 1 byte"), "{err}");
    });
}
