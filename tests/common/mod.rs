//! Shared test harness: a validated renderer per test, GL-style helpers and CPU oracles.
#![allow(dead_code)]

pub mod oracle;

use std::sync::Arc;

use ashlar::geometry::Primitive;
use ashlar::gpu::{ColorVertex, ValidationLog};
use ashlar::render::{Clear, Draw, RasterState, Renderer, RendererOptions, Target};
use glam::Mat4;

/// Runs `body` with a fresh renderer (validation on when the layer is installed) and fails
/// the test if the validation layer reported any error, including at teardown.
pub fn with_renderer(options: RendererOptions, body: impl FnOnce(&mut Renderer)) {
    let mut renderer =
        Renderer::new(&options).expect("a Vulkan device (run scripts/install-deps.sh)");
    let log: Arc<ValidationLog> = Arc::clone(renderer.device().validation_log());
    body(&mut renderer);
    drop(renderer);
    assert_eq!(
        log.errors(),
        0,
        "validation errors:\n{}",
        log.messages().join("\n")
    );
}

/// [`with_renderer`] with default options.
pub fn gpu(body: impl FnOnce(&mut Renderer)) {
    with_renderer(RendererOptions::default(), body);
}

/// A vertex with a colour.
pub fn v(x: f32, y: f32, z: f32, color: [f32; 4]) -> ColorVertex {
    ColorVertex::new([x, y, z], color)
}

/// Opaque colours.
pub const RED: [f32; 4] = [1.0, 0.0, 0.0, 1.0];
pub const GREEN: [f32; 4] = [0.0, 1.0, 0.0, 1.0];
pub const BLUE: [f32; 4] = [0.0, 0.0, 1.0, 1.0];
pub const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
pub const BLACK: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// Orthographic projection mapping window pixels 1:1 (GL: glOrtho(0, w, 0, h, -1, 1)).
pub fn pixel_ortho(width: u32, height: u32) -> Mat4 {
    ashlar::math::ortho(0.0, width as f32, 0.0, height as f32, -1.0, 1.0)
}

/// One object to draw: primitive, vertices, state.
pub struct Object<'a> {
    pub primitive: Primitive,
    pub vertices: &'a [ColorVertex],
    pub state: RasterState,
}

/// Renders objects in order with the identity modelview and `projection` after clearing.
pub fn render(
    renderer: &mut Renderer,
    target: &Target,
    clear: Clear,
    projection: Mat4,
    objects: &[Object<'_>],
) -> image::RgbaImage {
    {
        let mut pass = renderer.begin_pass(target, &clear).expect("begin pass");
        for object in objects {
            pass.draw(&Draw {
                primitive: object.primitive,
                vertices: object.vertices,
                edge_flags: None,
                modelview: Mat4::IDENTITY,
                projection,
                state: &object.state,
            })
            .expect("draw");
        }
        pass.end().expect("end pass");
    }
    renderer.read_color(target).expect("readback")
}

/// 8-bit value of a [0, 1] channel as the GPU stores it (round to nearest).
pub fn unorm8(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// RGBA8 of a colour.
pub fn rgba8(c: [f32; 4]) -> [u8; 4] {
    c.map(unorm8)
}

/// The pixel at GL window coordinates (x, y), y up.
pub fn gl_pixel(image: &image::RgbaImage, x: u32, y: u32) -> [u8; 4] {
    image.get_pixel(x, image.height() - 1 - y).0
}
