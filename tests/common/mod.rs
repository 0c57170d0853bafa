//! Shared test harness: a validated renderer per test, GL-style helpers and CPU oracles.
#![allow(dead_code)]

pub mod oracle;
pub mod texture_oracle;

use std::sync::{Arc, Weak};

use ashlar::geometry::Primitive;
use ashlar::gpu::{Device, ValidationLog, Vertex};
use ashlar::render::{Clear, Draw, PathOverrides, RasterState, Renderer, RendererOptions, Target};
use glam::Mat4;

/// Whether the environment demands validation (`ASHLAR_VALIDATION=1`, as `make test` sets).
pub fn validation_demanded() -> bool {
    std::env::var("ASHLAR_VALIDATION").as_deref() == Ok("1")
}

/// Runs `body` with a fresh renderer (validation on when the layer is installed) and fails
/// the test if the validation layer reported any error, including at teardown (the device
/// must really be destroyed when the renderer is dropped). With
/// `ASHLAR_VALIDATION=1` the test also fails when validation did not actually come up, so a
/// "validation-clean" result is never vacuous.
pub fn with_renderer(options: RendererOptions, body: impl FnOnce(&mut Renderer)) {
    let mut renderer =
        Renderer::new(&options).expect("a Vulkan device (run scripts/install-deps.sh)");
    assert!(
        !validation_demanded() || renderer.device().instance().validation_enabled(),
        "ASHLAR_VALIDATION=1 but the renderer runs without the validation layer"
    );
    let teardown = Teardown::of(renderer.device());
    body(&mut renderer);
    drop(renderer);
    teardown.assert_clean("its renderer");
}

/// What checks a device's teardown once its owner is gone: the device itself, weakly, and its
/// validation log.
pub struct Teardown {
    device: Weak<Device>,
    log: Arc<ValidationLog>,
}

impl Teardown {
    /// Watches `device` (keep no other `Arc` of it past its owner).
    pub fn of(device: &Arc<Device>) -> Self {
        Self {
            device: Arc::downgrade(device),
            log: Arc::clone(device.validation_log()),
        }
    }

    /// The device was destroyed when `owner` went, and the validation layer reported no error
    /// at any time, its teardown included. A leaked `Arc<Device>` would skip
    /// `vkDestroyDevice`, and the layer would never check the teardown of what the device
    /// still owns: the zero would be vacuous.
    pub fn assert_clean(self, owner: &str) {
        assert!(
            self.device.upgrade().is_none(),
            "the device outlived {owner}: something leaked an Arc<Device>"
        );
        assert_eq!(
            self.log.errors(),
            0,
            "validation errors:\n{}",
            self.log.messages().join("\n")
        );
    }
}

/// [`with_renderer`] with default options.
pub fn gpu(body: impl FnOnce(&mut Renderer)) {
    with_renderer(RendererOptions::default(), body);
}

/// A vertex with a colour.
pub fn v(x: f32, y: f32, z: f32, color: [f32; 4]) -> Vertex {
    Vertex::new([x, y, z], color)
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
    pub vertices: &'a [Vertex],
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

/// [`with_renderer`] with paths forced by `overrides`.
pub fn with_overrides(overrides: PathOverrides, body: impl FnOnce(&mut Renderer)) {
    with_renderer(
        RendererOptions {
            overrides,
            ..RendererOptions::default()
        },
        body,
    );
}

/// Two counter-clockwise triangles (GL_TRIANGLES) covering the window rectangle
/// [x0, x1] × [y0, y1] at object z `z`, in one colour.
pub fn rect(x0: f32, y0: f32, x1: f32, y1: f32, z: f32, color: [f32; 4]) -> Vec<Vertex> {
    vec![
        v(x0, y0, z, color),
        v(x1, y0, z, color),
        v(x1, y1, z, color),
        v(x0, y0, z, color),
        v(x1, y1, z, color),
        v(x0, y1, z, color),
    ]
}

/// Index of GL window pixel (x, y) (y up) in a readback buffer whose row 0 is the top row.
pub fn gl_index(width: u32, height: u32, x: u32, y: u32) -> usize {
    ((height - 1 - y) * width + x) as usize
}

/// GL window depth of a vertex at object z `z` under [`pixel_ortho`] and identity modelview
/// with glDepthRange(n, f). glOrtho(.., -1, 1) maps eye z to NDC z = -z (eye z = +1 is the
/// near plane), and window z = n + (z_ndc + 1) / 2 · (f − n).
pub fn ortho_window_depth(z: f64, n: f64, f: f64) -> f64 {
    let z_ndc = -z;
    n + (z_ndc + 1.0) / 2.0 * (f - n)
}

/// Tolerance for comparing read-back window depths with analytic ones: a few steps of the
/// depth format's resolution.
pub fn depth_tolerance(renderer: &Renderer) -> f64 {
    let format = &renderer.device().info().depth_stencil_format;
    if format.starts_with("D16") {
        4.0 / 65536.0
    } else if format.starts_with("D24") || format.starts_with("X8_D24") {
        4.0 / 16_777_216.0
    } else {
        1e-6
    }
}

/// Draws `objects` in one pass after `clear` and reads back colour, depth and stencil.
pub fn render_all(
    renderer: &mut Renderer,
    target: &Target,
    clear: Clear,
    projection: Mat4,
    objects: &[Object<'_>],
) -> (image::RgbaImage, Vec<f32>, Vec<u8>) {
    let color = render(renderer, target, clear, projection, objects);
    let depth = renderer.read_depth(target).expect("depth readback");
    let stencil = renderer.read_stencil(target).expect("stencil readback");
    (color, depth, stencil)
}

/// glCallList(name) into `pass`: replayed into the primary (`replayed` false), or from a
/// pre-recorded secondary where the list allows it (`call_list_replayed`).
pub fn call_list(
    gl: &mut ashlar::render::GlContext,
    pass: &mut ashlar::render::Pass<'_>,
    lists: &mut ashlar::render::DisplayLists,
    name: u32,
    replayed: bool,
) {
    if replayed {
        gl.call_list_replayed(pass, lists, name)
            .expect("replayed call");
    } else {
        gl.call_list(pass, lists, name).expect("primary call");
    }
}
