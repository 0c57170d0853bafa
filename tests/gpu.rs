//! The Vulkan layer on its own: buffers (upload and mapped paths), readback, the pipeline
//! cache, submission, device selection.

mod common;

use std::sync::Arc;

use ash::vk;
use ashlar::geometry::Primitive;
use ashlar::gpu::buffer::{Buffer, BufferDesc};
use ashlar::gpu::command::Commands;
use ashlar::gpu::{adapter, transfer, Device, Instance, Validation};
use ashlar::render::{Clear, RasterState};
use common::*;

fn device() -> Arc<Device> {
    Device::headless(Validation::WhenPresent, None).expect("a Vulkan device")
}

fn assert_clean(device: &Arc<Device>) {
    let log = device.validation_log();
    assert_eq!(log.errors(), 0, "validation errors: {:?}", log.messages());
}

#[test]
fn device_local_upload_round_trips_through_staging() {
    let device = device();
    {
        let mut commands = Commands::new(Arc::clone(&device)).expect("commands");
        let bytes: Vec<u8> = (0..100_003u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
            .collect();
        for usage in [
            vk::BufferUsageFlags::VERTEX_BUFFER,
            vk::BufferUsageFlags::INDEX_BUFFER,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            vk::BufferUsageFlags::STORAGE_BUFFER,
        ] {
            let desc = BufferDesc::device_local(
                format!("{usage:?}"),
                bytes.len() as u64,
                usage | vk::BufferUsageFlags::TRANSFER_SRC,
            );
            let buffer = Arc::new(Buffer::new(&device, desc).expect("buffer"));
            transfer::upload_to_buffer(&mut commands, &buffer, 0, &bytes).expect("upload");
            // A second upload into the middle overwrites a range after the first.
            transfer::upload_to_buffer(&mut commands, &buffer, 1000, &[7u8; 17])
                .expect("sub-upload");
            let back = transfer::read_buffer(&mut commands, &buffer).expect("readback");
            let mut expected = bytes.clone();
            expected[1000..1017].fill(7);
            assert!(back == expected, "{usage:?} round trip");
        }
        let buffer = Arc::new(
            Buffer::new(
                &device,
                BufferDesc::device_local("small", 16, vk::BufferUsageFlags::VERTEX_BUFFER),
            )
            .expect("buffer"),
        );
        let err = transfer::upload_to_buffer(&mut commands, &buffer, 8, &[0; 9])
            .expect_err("out of range");
        assert!(err.to_string().contains("9 bytes at offset 8"), "{err}");
    }
    assert_clean(&device);
}

#[test]
fn mapped_writes_are_bounds_checked() {
    let device = device();
    let mut buffer = Buffer::new(
        &device,
        BufferDesc::upload("mapped", 64, vk::BufferUsageFlags::VERTEX_BUFFER),
    )
    .expect("buffer");
    buffer.write(60, &[1, 2, 3, 4]).expect("in range");
    assert_eq!(&buffer.mapped().expect("mapped")[60..64], &[1, 2, 3, 4]);
    let err = buffer.write(61, &[0; 4]).expect_err("past the end");
    assert!(err.to_string().contains("\"mapped\""), "{err}");
    let err = Buffer::new(
        &device,
        BufferDesc::upload("empty", 0, vk::BufferUsageFlags::VERTEX_BUFFER),
    )
    .err()
    .expect("zero size is refused");
    assert!(err.to_string().contains("at least 1 byte"));
    drop(buffer);
    assert_clean(&device);
}

#[test]
fn equal_pipeline_descriptions_share_one_pipeline() {
    gpu(|r| {
        let target = r.create_target(16, 16).expect("target");
        let tri = [
            v(0.0, 0.0, 0.0, RED),
            v(16.0, 0.0, 0.0, RED),
            v(0.0, 16.0, 0.0, RED),
        ];
        let state = RasterState::default();
        let other = RasterState {
            depth_test: true,
            ..RasterState::default()
        };
        // Scissor, depth range and point size are dynamic: they must not create pipelines.
        let dynamic_only = RasterState {
            scissor: Some([0, 0, 8, 8]),
            depth_range: [0.2, 0.4],
            point_size: 3.0,
            ..state
        };
        let objects: Vec<Object> = [state, state, other, dynamic_only, other]
            .into_iter()
            .map(|state| Object {
                primitive: Primitive::Triangles,
                vertices: &tri,
                state,
            })
            .collect();
        let before = r.stats().pipelines;
        render(r, &target, Clear::default(), pixel_ortho(16, 16), &objects);
        let after = r.stats().pipelines;
        assert_eq!(after.created - before.created, 2);
        assert_eq!(after.hits - before.hits, 3);
    });
}

#[test]
fn flush_submits_without_waiting_and_finish_waits() {
    gpu(|r| {
        let target = r.create_target(32, 32).expect("target");
        let submissions = r.stats().submissions;
        {
            let pass = r
                .begin_pass(
                    &target,
                    &Clear {
                        color: Some(GREEN),
                        ..Clear::default()
                    },
                )
                .expect("pass");
            pass.end().expect("end");
        }
        let serial = r.flush().expect("flush");
        assert!(serial > 0);
        assert_eq!(r.stats().submissions, submissions + 1);
        // Nothing recorded since: flush again submits nothing.
        assert_eq!(r.flush().expect("flush"), serial);
        assert_eq!(r.stats().submissions, submissions + 1);
        r.finish().expect("finish");
        let image = r.read_color(&target).expect("readback");
        assert!(image.pixels().all(|p| p.0 == rgba8(GREEN)));
    });
}

#[test]
fn odd_sizes_read_back_exactly() {
    gpu(|r| {
        for (w, h) in [(1, 1), (3, 517), (1023, 2)] {
            let target = r.create_target(w, h).expect("target");
            let color = [0.25, 0.5, 0.75, 1.0];
            let clear = Clear {
                color: Some(color),
                depth: Some(0.375),
                stencil: Some(201),
            };
            let image = render(r, &target, clear, glam::Mat4::IDENTITY, &[]);
            assert_eq!(image.dimensions(), (w, h));
            assert!(image.pixels().all(|p| p.0 == rgba8(color)));
            let depth = r.read_depth(&target).expect("depth");
            assert_eq!(depth.len(), (w * h) as usize);
            assert!(
                depth.iter().all(|&d| (d - 0.375).abs() < 1e-6),
                "{:?}",
                &depth[..1]
            );
            let stencil = r.read_stencil(&target).expect("stencil");
            assert!(stencil.iter().all(|&s| s == 201));
        }
        let err = r.create_target(0, 10).err().expect("zero size refused");
        assert!(err.to_string().contains("0x10"), "{err}");
        let err = r
            .create_target(1 << 20, 1)
            .err()
            .expect("too large refused");
        assert!(err.to_string().contains("out of range"), "{err}");
    });
}

#[test]
fn device_selection_by_index_name_and_error() {
    let instance = Instance::new(Validation::Off).expect("instance");
    let all = adapter::enumerate(&instance).expect("enumerate");
    let first = &all[0].info;
    let by_index = adapter::select(&instance, Some(&first.index.to_string())).expect("by index");
    assert_eq!(by_index.info.index, first.index);
    let needle = first
        .name
        .chars()
        .take(4)
        .collect::<String>()
        .to_uppercase();
    let by_name = adapter::select(&instance, Some(&needle)).expect("by case-insensitive name");
    assert!(by_name.info.name.to_uppercase().contains(&needle));
    let err = adapter::select(&instance, Some("no such device"))
        .err()
        .expect("no match");
    assert!(
        err.to_string()
            .contains(&format!("{}: {}", first.index, first.name)),
        "{err}"
    );
    // With no selector the preferred kind wins.
    let best = adapter::select(&instance, None).expect("default");
    assert!(all.iter().all(|a| best.info.kind <= a.info.kind));
}

#[test]
fn depth_and_stencil_clear_independently() {
    gpu(|r| {
        let target = r.create_target(8, 8).expect("target");
        let _ = render(
            r,
            &target,
            Clear {
                color: Some(BLACK),
                depth: Some(0.25),
                stencil: Some(9),
            },
            glam::Mat4::IDENTITY,
            &[],
        );
        // glClear(GL_DEPTH_BUFFER_BIT) alone keeps the stencil, and the reverse.
        let _ = render(
            r,
            &target,
            Clear {
                color: None,
                depth: Some(0.75),
                stencil: None,
            },
            glam::Mat4::IDENTITY,
            &[],
        );
        assert!(r
            .read_stencil(&target)
            .expect("stencil")
            .iter()
            .all(|&s| s == 9));
        assert!(r
            .read_depth(&target)
            .expect("depth")
            .iter()
            .all(|&d| (d - 0.75).abs() < 1e-6));
        let image = render(
            r,
            &target,
            Clear {
                color: None,
                depth: None,
                stencil: Some(3),
            },
            glam::Mat4::IDENTITY,
            &[],
        );
        assert!(image.pixels().all(|p| p.0 == rgba8(BLACK)), "colour kept");
        assert!(r
            .read_stencil(&target)
            .expect("stencil")
            .iter()
            .all(|&s| s == 3));
        assert!(r
            .read_depth(&target)
            .expect("depth")
            .iter()
            .all(|&d| (d - 0.75).abs() < 1e-6));
    });
}

/// IEEE half → f32, written out so the test does not trust a library for it.
fn half_to_f32(bits: u16) -> f32 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((bits >> 10) & 0x1f);
    let mantissa = f32::from(bits & 0x3ff);
    match exponent {
        0 => sign * mantissa * 2f32.powi(-24),
        31 => f32::NAN,
        e => sign * (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

#[test]
fn targets_of_other_formats_render_and_read_back() {
    use ashlar::render::{Draw, TargetDesc};
    gpu(|r| {
        // Half-float colour, no depth buffer: values outside [0, 1] survive, depth test passes.
        let desc = TargetDesc {
            width: 16,
            height: 16,
            color_format: vk::Format::R16G16B16A16_SFLOAT,
            depth_stencil: None,
        };
        let target = r.create_target_with(desc).expect("half-float target");
        let tri = [
            v(0.0, 0.0, 0.0, [0.3, 0.6, 0.9, 1.0]),
            v(32.0, 0.0, 0.0, [0.3, 0.6, 0.9, 1.0]),
            v(0.0, 32.0, 0.0, [0.3, 0.6, 0.9, 1.0]),
        ];
        let state = RasterState {
            depth_test: true,
            depth_func: ashlar::gpu::state::CompareFunc::Never,
            ..RasterState::default()
        };
        {
            let mut pass = r
                .begin_pass(
                    &target,
                    &Clear {
                        color: Some([2.5, -1.0, 0.0, 1.0]),
                        depth: None,
                        stencil: None,
                    },
                )
                .expect("pass");
            pass.draw(&Draw {
                primitive: Primitive::Triangles,
                vertices: &tri,
                edge_flags: None,
                modelview: glam::Mat4::IDENTITY,
                projection: pixel_ortho(16, 16),
                state: &state,
            })
            .expect("draw");
            pass.end().expect("end");
        }
        let bytes = r.read_color_bytes(&target).expect("raw readback");
        assert_eq!(bytes.len(), 16 * 16 * 8);
        let texel = |x: usize, y_gl: usize| -> [f32; 4] {
            let i = ((15 - y_gl) * 16 + x) * 8;
            std::array::from_fn(|c| {
                half_to_f32(u16::from_le_bytes([bytes[i + 2 * c], bytes[i + 2 * c + 1]]))
            })
        };
        // Covered (x + y < 32 for every pixel of a 16x16 target): the triangle colour, since
        // without a depth buffer GL's depth test always passes.
        let got = texel(3, 3);
        for (g, want) in got.iter().zip([0.3, 0.6, 0.9, 1.0]) {
            assert!((g - want).abs() < 1e-3, "{got:?}");
        }
        assert!(r.read_depth(&target).is_err(), "no depth buffer to read");
        // read_color refuses formats it cannot express as RGBA8.
        assert!(r.read_color(&target).is_err());

        // BGRA8 reads back as RGBA.
        let desc = TargetDesc {
            width: 4,
            height: 4,
            color_format: vk::Format::B8G8R8A8_UNORM,
            depth_stencil: Some(None),
        };
        let target = r.create_target_with(desc).expect("BGRA target");
        let image = render(
            r,
            &target,
            Clear {
                color: Some([1.0, 0.0, 0.5, 1.0]),
                ..Clear::default()
            },
            glam::Mat4::IDENTITY,
            &[],
        );
        assert!(image.pixels().all(|p| p.0 == [255, 0, 128, 255]));

        // A format that cannot be a colour attachment is refused with its name.
        let desc = TargetDesc {
            width: 4,
            height: 4,
            color_format: vk::Format::D32_SFLOAT,
            depth_stencil: None,
        };
        let err = r
            .create_target_with(desc)
            .err()
            .expect("not a colour format");
        assert!(err.to_string().contains("D32_SFLOAT"), "{err}");
    });
}
