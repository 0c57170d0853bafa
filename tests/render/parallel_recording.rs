//! SPEC D2/D6 submission variants: draws recorded on 1..T threads into secondary command
//! buffers keep GL's order and give the image a CPU oracle predicts, in every command-buffer
//! recycling mode and with several frames in flight; draws the threads cannot record are
//! refused with an error, not drawn wrongly.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::ShadeModel;
use ashlar::gpu::{CommandRecycle, Vertex};
use ashlar::render::{
    BufferDraw, BufferKind, BufferObject, BufferSource, Clear, ParallelRecorder, RasterState,
    Renderer, Target, UsageHint,
};
use common::*;
use glam::{Mat4, Vec3};

const W: u32 = 48;
const H: u32 = 40;
const RECTS: usize = 23;

/// Rectangle `i` in window pixels (x0, y0, x1, y1), before its modelview translation.
fn rect_of(i: usize) -> [u32; 4] {
    let x0 = (i * 7) % 31;
    let y0 = (i * 5) % 23;
    [
        x0 as u32,
        y0 as u32,
        (x0 + 9 + i % 5) as u32,
        (y0 + 8 + i % 4) as u32,
    ]
}

/// Per-draw translation, so every draw carries its own push constants.
fn shift_of(i: usize, frame: usize) -> [u32; 2] {
    [((i + frame) % 3) as u32, (i % 2) as u32]
}

fn color_of(i: usize, frame: usize) -> [f32; 4] {
    let k = (i * 37 + frame * 11) % 200 + 40;
    [k as f32 / 255.0, ((i * 53) % 256) as f32 / 255.0, 0.5, 1.0]
}

/// Every rectangle as a 4-vertex triangle strip with its frame's colour.
fn vertices(frame: usize) -> Vec<Vertex> {
    (0..RECTS)
        .flat_map(|i| {
            let [x0, y0, x1, y1] = rect_of(i).map(|c| c as f32);
            let c = color_of(i, frame);
            [
                v(x0, y0, 0.0, c),
                v(x1, y0, 0.0, c),
                v(x0, y1, 0.0, c),
                v(x1, y1, 0.0, c),
            ]
        })
        .collect()
}

/// CPU oracle: the last rectangle (in draw order) covering each pixel centre wins.
fn expected(frame: usize) -> image::RgbaImage {
    let mut image = image::RgbaImage::from_pixel(W, H, image::Rgba(rgba8(BLACK)));
    for i in 0..RECTS {
        let [x0, y0, x1, y1] = rect_of(i);
        let [dx, dy] = shift_of(i, frame);
        for gy in (y0 + dy)..(y1 + dy).min(H) {
            for gx in (x0 + dx)..(x1 + dx).min(W) {
                // Images are stored top row first; GL's y grows upwards.
                image.put_pixel(gx, H - 1 - gy, image::Rgba(rgba8(color_of(i, frame))));
            }
        }
    }
    image
}

fn draws<'a>(vbo: &'a BufferObject, state: &'a RasterState, frame: usize) -> Vec<BufferDraw<'a>> {
    (0..RECTS)
        .map(|i| {
            let [dx, dy] = shift_of(i, frame);
            BufferDraw {
                primitive: Primitive::TriangleStrip,
                vertices: vbo,
                source: BufferSource::Arrays {
                    first: 4 * i as u32,
                    count: 4,
                },
                modelview: Mat4::from_translation(Vec3::new(dx as f32, dy as f32, 0.0)),
                projection: pixel_ortho(W, H),
                state,
            }
        })
        .collect()
}

fn clear() -> Clear {
    Clear {
        color: Some(BLACK),
        ..Clear::default()
    }
}

/// Renders `frames` frames, each rewriting the buffer and recording its draws in parallel,
/// with up to two frames in flight; returns the image of every frame.
fn render_frames(
    r: &mut Renderer,
    targets: &[Target],
    recorder: &mut ParallelRecorder,
    hint: UsageHint,
    frames: usize,
) -> Vec<image::RgbaImage> {
    let state = RasterState::default();
    let mut vbo = r
        .create_buffer(
            "parallel rects",
            BufferKind::Vertices,
            hint,
            bytemuck::cast_slice(&vertices(0)),
        )
        .expect("vbo");
    for frame in 0..frames {
        r.buffer_data(&mut vbo, bytemuck::cast_slice(&vertices(frame)))
            .expect("update");
        let target = &targets[frame % targets.len()];
        let mut pass = r.begin_pass(target, &clear()).expect("pass");
        pass.draw_buffers_parallel(&draws(&vbo, &state, frame), recorder)
            .expect("parallel draws");
        pass.end().expect("end");
        // Submit without waiting: the next frame's recording reuses pools only once this
        // frame is done.
        r.flush().expect("flush");
    }
    // The last frames.len() frames, one per target (the targets were rendered in rotation).
    (frames.saturating_sub(targets.len())..frames)
        .map(|frame| {
            r.read_color(&targets[frame % targets.len()])
                .expect("readback")
        })
        .collect()
}

#[test]
fn threads_keep_gl_order_in_every_recycle_mode() {
    gpu(|r| {
        let targets: Vec<Target> = (0..2)
            .map(|_| r.create_target(W, H).expect("target"))
            .collect();
        for recycle in CommandRecycle::ALL {
            r.set_command_recycle(recycle).expect("recycle mode");
            for threads in [1, 2, 3, 4] {
                let mut recorder = ParallelRecorder::new(r.device(), threads).expect("recorder");
                let draws_before = r.stats().draws;
                let frames = 4;
                let images = render_frames(r, &targets, &mut recorder, UsageHint::Dynamic, frames);
                assert_eq!(
                    r.stats().draws - draws_before,
                    (frames * RECTS) as u64,
                    "{recycle:?}, {threads} threads: draws counted"
                );
                for (k, image) in images.iter().enumerate() {
                    let frame = frames - images.len() + k;
                    let want = expected(frame);
                    let bad = image
                        .enumerate_pixels()
                        .filter(|(x, y, p)| *p != want.get_pixel(*x, *y))
                        .count();
                    assert_eq!(
                        bad, 0,
                        "{recycle:?}, {threads} threads, frame {frame}: {bad} pixels differ from the oracle"
                    );
                }
            }
        }
    });
}

#[test]
fn the_same_frame_recorded_inline_and_in_parallel_is_identical() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let state = RasterState::default();
        let vbo = r
            .create_buffer(
                "rects",
                BufferKind::Vertices,
                UsageHint::Static,
                bytemuck::cast_slice(&vertices(1)),
            )
            .expect("vbo");
        let list = draws(&vbo, &state, 1);
        {
            let mut pass = r.begin_pass(&target, &clear()).expect("pass");
            for d in &list {
                pass.draw_buffers(d).expect("inline draw");
            }
            pass.end().expect("end");
        }
        let inline = r.read_color(&target).expect("readback");
        let mut recorder = ParallelRecorder::new(r.device(), 3).expect("recorder");
        {
            let mut pass = r.begin_pass(&target, &clear()).expect("pass");
            // Inline, parallel and inline again in one pass: the pass switches render pass
            // instances between inline and secondary contents.
            pass.draw_buffers(&list[0]).expect("inline draw");
            pass.draw_buffers_parallel(&list[1..RECTS - 1], &mut recorder)
                .expect("parallel draws");
            pass.draw_buffers(&list[RECTS - 1]).expect("inline draw");
            pass.end().expect("end");
        }
        let mixed = r.read_color(&target).expect("readback");
        assert!(inline == mixed, "mixed inline/parallel recording differs");
        assert!(
            inline == expected(1),
            "inline recording differs from the oracle"
        );
    });
}

#[test]
fn draws_that_need_streamed_data_are_refused() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let flat = RasterState {
            shade_model: ShadeModel::Flat,
            ..RasterState::default()
        };
        let vbo = r
            .create_buffer(
                "strip",
                BufferKind::Vertices,
                UsageHint::Static,
                bytemuck::cast_slice(&vertices(0)),
            )
            .expect("vbo");
        let draw = BufferDraw {
            primitive: Primitive::QuadStrip,
            vertices: &vbo,
            source: BufferSource::Arrays { first: 0, count: 8 },
            modelview: Mat4::IDENTITY,
            projection: pixel_ortho(W, H),
            state: &flat,
        };
        let mut recorder = ParallelRecorder::new(r.device(), 2).expect("recorder");
        let mut pass = r.begin_pass(&target, &clear()).expect("pass");
        let error = pass
            .draw_buffers_parallel(&[draw, draw], &mut recorder)
            .expect_err("a flat quad strip needs generated indices");
        let message = error.to_string();
        assert!(
            message.contains("parallel recording") && message.contains("QuadStrip"),
            "{message}"
        );
        pass.end().expect("end");
    });
}

#[test]
fn thread_counts_outside_the_limit_are_errors() {
    gpu(|r| {
        for threads in [0, ashlar::render::MAX_RECORDING_THREADS + 1] {
            let error = ParallelRecorder::new(r.device(), threads)
                .err()
                .expect("out of range");
            assert!(error.to_string().contains("recording threads"), "{error}");
        }
    });
}

/// Polygons in point mode, which an inline pass draws through the polygon-mode shader (to
/// put the points on GL's pixel grid), are recorded natively on the threads rather than
/// refused. Their vertices sit off every tie (x.3, y.6), where GL's rule and Vulkan's
/// unsnapped squares agree: each size-1 point lights exactly the pixel holding it.
#[test]
fn point_mode_polygons_record_natively_on_threads() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let points = RasterState {
            polygon_mode: ashlar::render::FacePolygonModes::both(
                ashlar::gpu::state::PolygonMode::Point,
            ),
            ..RasterState::default()
        };
        let corners: Vec<[f32; 2]> = [4.6, 20.6, 9.6, 30.6, 6.6, 25.6]
            .iter()
            .enumerate()
            .map(|(i, &y)| [3.3 + 7.0 * i as f32, y])
            .collect();
        let vertices: Vec<Vertex> = corners.iter().map(|&[x, y]| v(x, y, 0.0, WHITE)).collect();
        let vbo = r
            .create_buffer(
                "point-mode triangles",
                BufferKind::Vertices,
                UsageHint::Static,
                bytemuck::cast_slice(&vertices),
            )
            .expect("vbo");
        let draw = |first| BufferDraw {
            primitive: Primitive::Triangles,
            vertices: &vbo,
            source: BufferSource::Arrays { first, count: 3 },
            modelview: Mat4::IDENTITY,
            projection: pixel_ortho(W, H),
            state: &points,
        };
        let mut recorder = ParallelRecorder::new(r.device(), 2).expect("recorder");
        let mut pass = r.begin_pass(&target, &clear()).expect("pass");
        pass.draw_buffers_parallel(&[draw(0), draw(3)], &mut recorder)
            .expect("point mode records on threads");
        pass.end().expect("end");
        let image = r.read_color(&target).expect("readback");
        let mut expected = image::RgbaImage::from_pixel(W, H, image::Rgba(rgba8(BLACK)));
        for &[x, y] in &corners {
            expected.put_pixel(x as u32, H - 1 - y as u32, image::Rgba(rgba8(WHITE)));
        }
        let wrong: Vec<(u32, u32)> = (0..H)
            .flat_map(|y| (0..W).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y) != expected.get_pixel(x, y))
            .collect();
        assert!(
            wrong.is_empty(),
            "pixels (image rows) that differ: {wrong:?}"
        );
    });
}
