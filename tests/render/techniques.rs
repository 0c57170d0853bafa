//! The frame-level techniques of `render::technique` and the user clip planes they rest on,
//! each against a CPU oracle that never calls the code under test:
//!
//! - clip planes on the rasterizer path, the forced fragment path and the feature-masked
//!   fragment path against the analytic half-planes in window coordinates;
//! - planar reflections against plain renders of the mirror, of the real objects and of the
//!   objects mirrored on the CPU by the Householder formula, composited per pixel with the
//!   mirror's alpha inside the mirror's own pixels (and, without the stencil, the leak the
//!   textbook describes);
//! - projected shadows against the occluders' triangles projected on the CPU by eq. 9.14 (and
//!   its directional form) and rasterized by the edge-function oracle; false shadows
//!   (occluders behind the receiver, beyond the light, straddling the light) against plain
//!   renders and against the occluder clipped on the CPU to the slab between plane and light;
//! - depth peeling and sorted transparency against a per-pixel ray cast that sorts every
//!   surface hit and composites back to front with the over operator (5.18);
//! - the errors of settings no frame can use.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{BlendState, CullFace};
use ashlar::gpu::Vertex;
use ashlar::math::{look_at, perspective};
use ashlar::render::technique::{
    render_frame, DepthPeeling, Frame, FrameReport, FrameResources, Object, PlanarShadow,
    Reflection, Shape, SortedTransparency, Technique,
};
use ashlar::render::{Clear, PathOverrides, RasterState, Renderer, RendererOptions};
use common::oracle::{clip_polygon, convex_coverage, triangle_coverage, union_coverage, Coverage};
use common::{gl_pixel, pixel_ortho, rect, unorm8, with_overrides, with_renderer, BLACK, WHITE};
use glam::{DMat4, DVec3, DVec4, Mat4, Vec3, Vec4};
use image::RgbaImage;

const W: u32 = 128;
const H: u32 = 96;

type Rgb8 = [u8; 3];

/// A colour of 8-bit channels. Colours here are exact multiples of 1/255: a channel halfway
/// between two 8-bit values (0.5, 0.1, 0.3, …) would round either way as interpolation
/// wobbles, and a uniform surface would not read back uniform.
const fn c8(r: u8, g: u8, b: u8, a: u8) -> [f32; 4] {
    [
        r as f32 / 255.0,
        g as f32 / 255.0,
        b as f32 / 255.0,
        a as f32 / 255.0,
    ]
}

// ---------------------------------------------------------------------------------------------
// Pixels

fn pixels() -> impl Iterator<Item = (u32, u32)> {
    (0..H).flat_map(|y| (0..W).map(move |x| (x, y)))
}

/// RGB of GL window pixel (x, y), y up.
fn rgb_at(image: &RgbaImage, x: u32, y: u32) -> Rgb8 {
    let [r, g, b, _] = gl_pixel(image, x, y);
    [r, g, b]
}

/// RGB8 of a colour as the GPU stores it.
fn rgb8(c: [f32; 4]) -> Rgb8 {
    [unorm8(c[0]), unorm8(c[1]), unorm8(c[2])]
}

/// RGB8 of a colour computed in f64.
fn to8(c: DVec3) -> Rgb8 {
    [c.x, c.y, c.z].map(|v| unorm8(v as f32))
}

/// An 8-bit colour as [0, 1] floats.
fn from8(c: Rgb8) -> DVec3 {
    DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) / 255.0
}

/// RGB of a colour in f64.
fn rgb_f(c: [f32; 4]) -> DVec3 {
    DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64)
}

/// Largest per-channel difference.
fn diff(a: Rgb8, b: Rgb8) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0)
}

/// The over operator (5.18): `alpha · src + (1 − alpha) · dst`.
fn over(src: DVec3, alpha: f64, dst: DVec3) -> DVec3 {
    src * alpha + dst * (1.0 - alpha)
}

/// Whether the 3×3 neighbourhood of (x, y) (clamped to the image) is one colour.
fn uniform_3x3(image: &RgbaImage, x: u32, y: u32) -> bool {
    let centre = gl_pixel(image, x, y);
    (y.saturating_sub(1)..=(y + 1).min(H - 1)).all(|j| {
        (x.saturating_sub(1)..=(x + 1).min(W - 1)).all(|i| gl_pixel(image, i, j) == centre)
    })
}

/// Counts what `predicate` accepts.
fn count(mut predicate: impl FnMut(u32, u32) -> bool) -> usize {
    pixels().filter(|&(x, y)| predicate(x, y)).count()
}

// ---------------------------------------------------------------------------------------------
// Geometry

/// Two triangles of the planar convex loop `corners`, counter-clockwise seen from the side
/// `front` points to.
fn quad(corners: [Vec3; 4], front: Vec3, color: [f32; 4]) -> Vec<Vertex> {
    let [a, b, c, d] = corners;
    let [a, b, c, d] = if (b - a).cross(c - a).dot(front) > 0.0 {
        [a, b, c, d]
    } else {
        [a, d, c, b]
    };
    [a, b, c, a, c, d]
        .iter()
        .map(|p| Vertex::new(p.to_array(), color))
        .collect()
}

/// An axis-aligned box: 12 triangles counter-clockwise seen from outside, one colour per face
/// (−x, +x, −y, +y, −z, +z).
fn cuboid(min: Vec3, max: Vec3, colors: [[f32; 4]; 6]) -> Vec<Vertex> {
    let c = |i: usize, j: usize, k: usize| {
        Vec3::new([min.x, max.x][i], [min.y, max.y][j], [min.z, max.z][k])
    };
    let faces = [
        ([c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)], -Vec3::X),
        ([c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)], Vec3::X),
        ([c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)], -Vec3::Y),
        ([c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)], Vec3::Y),
        ([c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)], -Vec3::Z),
        ([c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)], Vec3::Z),
    ];
    faces
        .iter()
        .zip(colors)
        .flat_map(|((corners, front), color)| quad(*corners, *front, color))
        .collect()
}

/// The triangles of a GL_TRIANGLES vertex list in world space.
fn world_triangles(vertices: &[Vertex], model: Mat4) -> Vec<[DVec3; 3]> {
    let model = model.as_dmat4();
    vertices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| model.transform_point3(Vec3::from(t[k].position).as_dvec3())))
        .collect()
}

fn tris(vertices: &[Vertex]) -> Shape<'_> {
    Shape {
        primitive: Primitive::Triangles,
        vertices,
        edge_flags: None,
        front_face: None,
    }
}

fn object(vertices: &[Vertex], model: Mat4, state: RasterState) -> Object<'_> {
    Object {
        shapes: vec![tris(vertices)],
        model,
        state,
    }
}

/// Depth-tested, back faces culled: what closed opaque objects are drawn with.
fn opaque() -> RasterState {
    RasterState {
        depth_test: true,
        cull_face: CullFace::Back,
        ..RasterState::default()
    }
}

/// A plane `[a, b, c, d]` with a unit normal, in f64.
fn unit_plane(plane: Vec4) -> (DVec3, f64) {
    let plane = plane.as_dvec4();
    let length = plane.truncate().length();
    (plane.truncate() / length, plane.w / length)
}

/// A plane `[a, b, c, d]` of a frame's local coordinates in world coordinates, for world =
/// frame · local: (frame⁻¹)ᵀ · plane (lengths kept for a rigid frame).
fn world_plane(frame: DMat4, local: DVec4) -> DVec4 {
    frame.inverse().transpose() * local
}

fn arr(p: DVec3) -> [f64; 3] {
    p.to_array()
}

// ---------------------------------------------------------------------------------------------
// Camera

/// A perspective camera over the `W × H` window, with the maps the oracles need.
#[derive(Clone, Copy)]
struct Camera {
    view: Mat4,
    projection: Mat4,
}

impl Camera {
    fn new(eye: Vec3, center: Vec3) -> Self {
        Self::looking(eye, center, Vec3::Y)
    }

    /// gluLookAt with `up`.
    fn looking(eye: Vec3, center: Vec3, up: Vec3) -> Self {
        Self {
            view: look_at(eye, center, up),
            projection: perspective(45.0, W as f32 / H as f32, 0.5, 30.0),
        }
    }

    fn frame<'a>(&self, objects: Vec<Object<'a>>, clear: [f32; 4]) -> Frame<'a> {
        Frame {
            objects,
            view: self.view,
            projection: self.projection,
            clear: Clear {
                color: Some(clear),
                ..Clear::default()
            },
        }
    }

    fn clip(&self) -> DMat4 {
        (self.projection * self.view).as_dmat4()
    }

    /// GL window coordinates of a world point (in front of the eye).
    fn window(&self, p: DVec3) -> [f64; 2] {
        let c = self.clip() * p.extend(1.0);
        [
            (c.x / c.w + 1.0) / 2.0 * W as f64,
            (c.y / c.w + 1.0) / 2.0 * H as f64,
        ]
    }

    /// The ray through GL window point (wx, wy): origin on the near plane and direction to
    /// the far plane (t = 1), so a larger t is farther.
    fn ray(&self, wx: f64, wy: f64) -> (DVec3, DVec3) {
        let inverse = self.clip().inverse();
        let nx = 2.0 * wx / W as f64 - 1.0;
        let ny = 2.0 * wy / H as f64 - 1.0;
        let unproject = |z: f64| {
            let p = inverse * DVec4::new(nx, ny, z, 1.0);
            p.truncate() / p.w
        };
        let near = unproject(-1.0);
        (near, unproject(1.0) - near)
    }
}

/// Records `frame` with `techniques` into a fresh `W × H` target and reads it back.
fn draw_frame(
    r: &mut Renderer,
    frame: &Frame<'_>,
    techniques: &[&dyn Technique],
) -> (RgbaImage, FrameReport) {
    draw_frame_with(r, frame, techniques, &mut FrameResources::default())
}

/// [`draw_frame`] with the techniques' resources of earlier frames.
fn draw_frame_with(
    r: &mut Renderer,
    frame: &Frame<'_>,
    techniques: &[&dyn Technique],
    resources: &mut FrameResources,
) -> (RgbaImage, FrameReport) {
    let target = r.create_target(W, H).expect("target");
    let report = render_frame(r, &target, frame, techniques, resources).expect("render_frame");
    (r.read_color(&target).expect("readback"), report)
}

/// [`draw_frame`] without techniques: every object as the scene says.
fn plain(
    r: &mut Renderer,
    camera: &Camera,
    objects: Vec<Object<'_>>,
    clear: [f32; 4],
) -> RgbaImage {
    draw_frame(r, &camera.frame(objects, clear), &[]).0
}

// ---------------------------------------------------------------------------------------------
// 1. Clip planes

/// Pixel centres nearer than this (in pixels) to a clip plane's line may go either way: the
/// rasterizer clips the polygon in floating point, the fragment path interpolates the
/// distance; both are exact to far less. The planes below keep every centre ≥ 0.1 px away.
const CLIP_BAND: f64 = 0.01;

/// GL's answer for pixel (x, y) under eye-space `planes` when eye coordinates are window
/// coordinates: kept iff every plane · (x + ½, y + ½, 0, 1) ≥ 0; `None` inside the band.
fn clip_oracle(planes: &[[f32; 4]], x: u32, y: u32) -> Option<bool> {
    let p = DVec4::new(x as f64 + 0.5, y as f64 + 0.5, 0.0, 1.0);
    let mut uncertain = false;
    for plane in planes {
        let plane = Vec4::from(*plane).as_dvec4();
        let distance = plane.dot(p) / plane.truncate().length();
        if distance < -CLIP_BAND {
            return Some(false);
        }
        uncertain |= distance.abs() < CLIP_BAND;
    }
    if uncertain {
        None
    } else {
        Some(true)
    }
}

/// Runs `body` on the rasterizer's clip path, the forced fragment path and the fragment path
/// of a device without shaderClipDistance.
pub(crate) fn on_all_clip_paths(mut body: impl FnMut(&mut Renderer, &str)) {
    with_renderer(RendererOptions::default(), |r| {
        let path = if r.device().features().shader_clip_distance {
            "rasterizer"
        } else {
            "fragment (device lacks shaderClipDistance)"
        };
        body(r, path)
    });
    with_overrides(
        PathOverrides {
            force_fragment_clip: true,
            ..PathOverrides::default()
        },
        |r| body(r, "fragment (forced)"),
    );
    with_renderer(
        RendererOptions {
            disabled_features: vec!["shaderClipDistance".into()],
            ..RendererOptions::default()
        },
        |r| body(r, "fragment (feature masked)"),
    );
}

/// The window-filling `quad` drawn under `state` over black in pixel coordinates.
fn window_quad(
    r: &mut Renderer,
    target: &ashlar::render::Target,
    quad: &[Vertex],
    state: RasterState,
) -> RgbaImage {
    common::render(
        r,
        target,
        Clear {
            color: Some(BLACK),
            ..Clear::default()
        },
        pixel_ortho(W, H),
        &[common::Object {
            primitive: Primitive::Triangles,
            vertices: quad,
            state,
        }],
    )
}

/// Checks an image of a white window-filling quad against [`clip_oracle`].
fn check_clipped(image: &RgbaImage, planes: &[[f32; 4]], what: &str) {
    let (white, black) = (rgb8(WHITE), rgb8(BLACK));
    let mut kept = 0;
    let mut wrong = Vec::new();
    for (x, y) in pixels() {
        let Some(keep) = clip_oracle(planes, x, y) else {
            continue;
        };
        kept += usize::from(keep);
        let expected = if keep { white } else { black };
        if rgb_at(image, x, y) != expected {
            wrong.push((x, y));
        }
    }
    assert!(
        wrong.is_empty(),
        "{what}: {} pixels differ from the half-planes {planes:?}, first {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(8)]
    );
    // Neither everything nor nothing: the planes cut the window.
    assert!(
        kept > 500 && kept < (W * H) as usize - 500,
        "{what}: {kept} kept"
    );
}

#[test]
fn clip_planes_keep_the_analytic_half_planes_on_every_path() {
    let one = [[1.0, 0.5, 0.0, -30.0]];
    let two = [[1.0, 0.5, 0.0, -30.0], [-0.25, 1.0, 0.0, -10.0]];
    let mut images: Vec<(String, Vec<RgbaImage>)> = Vec::new();
    on_all_clip_paths(|r, path| {
        let target = r.create_target(W, H).expect("target");
        let quad = rect(0.0, 0.0, W as f32, H as f32, 0.0, WHITE);
        let mut out = Vec::new();
        for planes in [&one[..], &two[..]] {
            let mut clip_planes = [None; 6];
            for (slot, plane) in clip_planes.iter_mut().zip(planes) {
                *slot = Some(*plane);
            }
            let state = RasterState {
                clip_planes,
                ..RasterState::default()
            };
            let image = window_quad(r, &target, &quad, state);
            check_clipped(
                &image,
                planes,
                &format!("{path}, {} plane(s)", planes.len()),
            );
            out.push(image);
        }

        // The planes are in eye coordinates: a modelling and a viewing translation move the
        // quad (here: onto the window again) but not the planes.
        let moved = rect(-2.0, -1.0, W as f32, H as f32, 0.0, WHITE);
        let frame = Frame {
            objects: vec![Object {
                shapes: vec![tris(&moved)],
                model: Mat4::from_translation(Vec3::new(5.0, 2.0, 0.0)),
                state: RasterState {
                    clip_planes: [Some(one[0]), None, None, None, None, None],
                    ..RasterState::default()
                },
            }],
            view: Mat4::from_translation(Vec3::new(-3.0, -1.0, 0.0)),
            projection: pixel_ortho(W, H),
            clear: Clear {
                color: Some(BLACK),
                ..Clear::default()
            },
        };
        let (image, _) = draw_frame(r, &frame, &[]);
        check_clipped(&image, &one, &format!("{path}, eye-space plane"));
        out.push(image);
        images.push((path.to_owned(), out));
    });
    // Every path, the same pictures.
    let (first_path, first) = &images[0];
    for (path, others) in &images[1..] {
        for (k, (a, b)) in first.iter().zip(others).enumerate() {
            assert!(a == b, "case {k}: {first_path} and {path} differ");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Planar reflection

/// RGB tolerance of the reflection composite: the GPU rounds the reflection to 8 bits and
/// then the blend of the mirror over it once more; the oracle blends over the 8-bit read-back
/// reflection and rounds once. Two steps cover both roundings.
const MIRROR_TOLERANCE: u8 = 2;
/// Mismatches allowed at edge pixels (3×3 neighbourhood not uniform in the reflection, the
/// real objects or the mirror mask): the GPU reflects with a matrix, the oracle's vertices
/// are reflected on the CPU, so a pixel centre within rounding of an edge may flip. Expected
/// count: a handful at most.
const MIRROR_EDGE_MISMATCHES: usize = 12;

const MIRROR: [f32; 4] = c8(51, 77, 230, 255);
const MIRROR_ALPHA: f32 = 0.4;
const MIRROR_CLEAR: [f32; 4] = c8(26, 26, 26, 255);
/// The object behind the mirror; its colour (or blended with the mirror's) must show nowhere.
const BEHIND: [f32; 4] = c8(255, 0, 255, 255);

const FACES_A: [[f32; 4]; 6] = [
    c8(230, 51, 51, 255),
    c8(51, 204, 51, 255),
    c8(230, 204, 26, 255),
    c8(26, 204, 204, 255),
    c8(204, 128, 26, 255),
    c8(153, 51, 179, 255),
];
const FACES_B: [[f32; 4]; 6] = [
    c8(128, 230, 128, 255),
    c8(230, 153, 153, 255),
    c8(77, 128, 77, 255),
    c8(230, 230, 230, 255),
    c8(179, 179, 51, 255),
    c8(77, 77, 153, 255),
];

/// The Householder reflection p' = p − 2(n·p + d)n of every vertex, each triangle's winding
/// reversed (a reflection turns counter-clockwise faces clockwise), in world space.
fn reflected_on_cpu(vertices: &[Vertex], model: Mat4, plane: Vec4) -> Vec<Vertex> {
    let (n, d) = unit_plane(plane);
    let model = model.as_dmat4();
    vertices
        .chunks_exact(3)
        .flat_map(|t| [t[0], t[2], t[1]])
        .map(|v| {
            let p = model.transform_point3(Vec3::from(v.position).as_dvec3());
            let p = p - 2.0 * (n.dot(p) + d) * n;
            Vertex::new(p.as_vec3().to_array(), v.color)
        })
        .collect()
}

/// The mirror scene of the reflection tests, in the mirror's frame (the mirror in its plane
/// y = 0), placed in the world by the rigid `frame`, and seen by a camera whose up is `up`
/// (world): the same view of the scene for the frame's own up, a rolled one otherwise.
fn check_reflection(name: &str, frame: Mat4, up: Vec3) {
    // y = 0 in the mirror's frame, deliberately with a non-unit normal.
    let plane = world_plane(frame.as_dmat4(), DVec4::new(0.0, 2.0, 0.0, 0.0)).as_vec4();
    let at = |p: Vec3| frame.transform_point3(p);
    let camera = Camera::looking(
        at(Vec3::new(0.3, 1.9, 2.6)),
        at(Vec3::new(0.1, 0.0, 0.0)),
        up,
    );
    let floor = quad(
        [
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.0, 1.0),
        ]
        .map(at),
        frame.transform_vector3(Vec3::Y),
        MIRROR,
    );
    // A hangs over the mirror's +x edge, so its reflection sticks out of the mirror on
    // screen; B is over the middle; the third is entirely below the floor.
    let cube_a = cuboid(Vec3::splat(-0.25), Vec3::splat(0.25), FACES_A);
    let model_a = frame * Mat4::from_translation(Vec3::new(0.95, 0.35, 0.6));
    let cube_b = cuboid(
        Vec3::new(-0.2, -0.15, -0.2),
        Vec3::new(0.2, 0.15, 0.2),
        FACES_B,
    );
    let model_b =
        frame * Mat4::from_translation(Vec3::new(-0.4, 0.25, -0.3)) * Mat4::from_rotation_y(0.5);
    let behind = cuboid(Vec3::splat(-0.15), Vec3::splat(0.15), [BEHIND; 6]);
    let model_behind = frame * Mat4::from_translation(Vec3::new(0.0, -0.35, -0.3));
    let mirror_state = opaque();

    let above = [(&cube_a, model_a), (&cube_b, model_b)];
    let reflected: Vec<Vec<Vertex>> = above
        .iter()
        .map(|(v, m)| reflected_on_cpu(v, *m, plane))
        .collect();
    let reflected_behind = reflected_on_cpu(&behind, model_behind, plane);

    with_renderer(RendererOptions::default(), |r| {
        let scene = || {
            vec![
                object(&floor, Mat4::IDENTITY, mirror_state),
                object(&cube_a, model_a, opaque()),
                object(&cube_b, model_b, opaque()),
                object(&behind, model_behind, opaque()),
            ]
        };
        let mask = plain(
            r,
            &camera,
            vec![object(&floor, Mat4::IDENTITY, mirror_state)],
            MIRROR_CLEAR,
        );
        let real = plain(
            r,
            &camera,
            above.iter().map(|(v, m)| object(v, *m, opaque())).collect(),
            MIRROR_CLEAR,
        );
        let mirrored = plain(
            r,
            &camera,
            reflected
                .iter()
                .map(|v| object(v, Mat4::IDENTITY, opaque()))
                .collect(),
            MIRROR_CLEAR,
        );
        let behind_alone = plain(
            r,
            &camera,
            vec![object(&behind, model_behind, opaque())],
            MIRROR_CLEAR,
        );
        let behind_mirrored = plain(
            r,
            &camera,
            vec![object(&reflected_behind, Mat4::IDENTITY, opaque())],
            MIRROR_CLEAR,
        );
        let clear = rgb8(MIRROR_CLEAR);
        let in_mask = |x, y| rgb_at(&mask, x, y) != clear;
        let in_real = |x, y| rgb_at(&real, x, y) != clear;
        let in_mirrored = |x, y| rgb_at(&mirrored, x, y) != clear;
        let edge = |x, y| {
            !(uniform_3x3(&mask, x, y) && uniform_3x3(&real, x, y) && uniform_3x3(&mirrored, x, y))
        };

        // The scene is what the test needs: the object behind the mirror is hidden by it (so
        // the real-object oracle may leave it out) and its reflection would show above the
        // floor; part of the reflection lies outside the mirror on screen.
        let behind_visible = count(|x, y| {
            rgb_at(&behind_alone, x, y) != clear && !(in_mask(x, y) && uniform_3x3(&mask, x, y))
        });
        assert_eq!(
            behind_visible, 0,
            "the object behind the mirror must project inside it"
        );
        let false_reflection = count(|x, y| {
            rgb_at(&behind_mirrored, x, y) != clear && in_mask(x, y) && !in_real(x, y)
        });
        assert!(
            false_reflection > 50,
            "the unclipped reflection of the object behind would show ({false_reflection} px)"
        );
        let outside =
            count(|x, y| !in_mask(x, y) && !in_real(x, y) && in_mirrored(x, y) && !edge(x, y));
        assert!(
            outside > 20,
            "part of the reflection must project outside the mirror ({outside} px)"
        );

        let mirror_rgb = rgb_f(MIRROR);
        let behind_colours = [
            rgb8(BEHIND),
            to8(over(mirror_rgb, MIRROR_ALPHA as f64, rgb_f(BEHIND))),
        ];
        // Last, the same plane with its normal the other way (and another scale): the eye on
        // its negative side.
        for (plane, stencil) in [(plane, true), (plane, false), (-0.5 * plane, true)] {
            let reflection = Reflection {
                mirror: 0,
                plane,
                alpha: MIRROR_ALPHA,
                stencil,
            };
            let (image, _) = draw_frame(r, &camera.frame(scene(), MIRROR_CLEAR), &[&reflection]);
            let what = format!("{name}: plane {plane}, stencil {stencil}");
            let mut edge_mismatches = 0;
            let mut mismatches = Vec::new();
            let mut leaked = 0;
            for (x, y) in pixels() {
                let got = rgb_at(&image, x, y);
                let expected = if in_real(x, y) {
                    rgb_at(&real, x, y)
                } else if in_mask(x, y) {
                    to8(over(
                        mirror_rgb,
                        MIRROR_ALPHA as f64,
                        from8(rgb_at(&mirrored, x, y)),
                    ))
                } else if stencil {
                    clear
                } else {
                    // Without the stencil the reflection shows wherever it projects.
                    rgb_at(&mirrored, x, y)
                };
                if diff(got, expected) > MIRROR_TOLERANCE {
                    if edge(x, y) {
                        edge_mismatches += 1;
                    } else {
                        mismatches.push((x, y, got, expected));
                    }
                }
                if !in_mask(x, y)
                    && !in_real(x, y)
                    && in_mirrored(x, y)
                    && !edge(x, y)
                    && got == rgb_at(&mirrored, x, y)
                {
                    leaked += 1;
                }
                for colour in behind_colours {
                    assert!(
                        diff(got, colour) > MIRROR_TOLERANCE + 1,
                        "{what}: the object behind the mirror shows at ({x}, {y}): {got:?}"
                    );
                }
            }
            println!(
                "reflection, {what}: {} mismatches off edges, {edge_mismatches} at edge pixels, {leaked} px of reflection outside the mirror",
                mismatches.len()
            );
            assert!(
                mismatches.is_empty(),
                "{what}: {} pixels (x, y, got, expected) differ from the oracle, first {:?}",
                mismatches.len(),
                &mismatches[..mismatches.len().min(8)]
            );
            assert!(
                edge_mismatches <= MIRROR_EDGE_MISMATCHES,
                "{what}: {edge_mismatches} edge mismatches"
            );
            if stencil {
                assert_eq!(
                    leaked, 0,
                    "with the stencil no reflection shows outside the mirror"
                );
            } else {
                assert!(
                    leaked > 20,
                    "without the stencil the reflection leaks out of the mirror ({leaked} px)"
                );
            }
        }
        // The test can fail for an offset plane: a reflection right only for d = 0 (the
        // parallel plane through the origin) gives another frame.
        if plane.w != 0.0 {
            let checked = Reflection {
                mirror: 0,
                plane,
                alpha: MIRROR_ALPHA,
                stencil: true,
            };
            let through_origin = Reflection {
                plane: plane.truncate().extend(0.0),
                ..checked
            };
            let frame = camera.frame(scene(), MIRROR_CLEAR);
            let (right, _) = draw_frame(r, &frame, &[&checked]);
            let (wrong, _) = draw_frame(r, &frame, &[&through_origin]);
            let differ =
                count(|x, y| diff(rgb_at(&right, x, y), rgb_at(&wrong, x, y)) > MIRROR_TOLERANCE);
            println!("{name}: the mirror plane through the origin changes {differ} px");
            assert!(differ > 100, "{name}: d changes only {differ} px");
        }
    });
}

#[test]
fn reflection_equals_the_scene_mirrored_on_the_cpu_inside_the_mirror() {
    check_reflection("floor mirror", Mat4::IDENTITY, Vec3::Y);
}

/// The mirror plane neither through the origin nor axis-aligned (the reflection matrix's
/// translation −2 d n and every entry of its linear part matter), seen once from the frame's
/// own up and once rolled by keeping the world's y up.
#[test]
fn reflection_in_a_tilted_offset_mirror_equals_the_scene_mirrored_on_the_cpu() {
    let frame = Mat4::from_translation(Vec3::new(-1.1, 0.8, -2.4))
        * Mat4::from_axis_angle(Vec3::new(-0.3, 0.5, 1.0).normalize(), 0.7);
    let (n, d) = unit_plane(world_plane(frame.as_dmat4(), DVec4::Y).as_vec4());
    assert!(
        d.abs() > 0.5 && n.abs().max_element() < 0.95,
        "the mirror plane {n} · x + {d} is off the origin and not axis-aligned"
    );
    check_reflection("tilted mirror", frame, frame.transform_vector3(Vec3::Y));
    check_reflection("tilted mirror, rolled view", frame, Vec3::Y);
}

// ---------------------------------------------------------------------------------------------
// 3. and 4. Projected shadows

/// Edge band of the coverage oracle, in pixels: the GPU's projected vertices differ from the
/// oracle's by rounding only, far less than this.
const COVERAGE_EDGE: f64 = 0.5;
/// RGB tolerance of a shadow pixel: one blend into RGBA8 (one rounding step) against the
/// oracle's own rounding.
const SHADOW_TOLERANCE: u8 = 2;

const GREY: [f32; 4] = c8(160, 160, 160, 255);
const SHADOW: [f32; 4] = [0.0, 0.0, 0.0, 0.5];
/// Not black, so a shadow drawn off the receiver shows.
const SHADOW_CLEAR: [f32; 4] = c8(77, 128, 179, 255);

/// The receiver's plane in its own frame, y = 0, and its quad there, x and z in [−1, 1].
const RECEIVER_PLANE: Vec4 = Vec4::new(0.0, 1.0, 0.0, 0.0);
const RECEIVER_HALF: f64 = 1.0;

/// A shadow receiver: the quad of [`RECEIVER_PLANE`] in its own frame, placed in the world by
/// the rigid `frame`, with everything of its scene (camera, occluders, lights) given in that
/// frame. The identity is the floor y = 0; [`Receiver::tilted`] is neither through the origin
/// nor axis-aligned.
#[derive(Clone, Copy)]
struct Receiver {
    frame: Mat4,
}

impl Receiver {
    const FLOOR: Self = Self {
        frame: Mat4::IDENTITY,
    };

    /// Tilted 35° about a skew axis and moved off the origin.
    fn tilted() -> Self {
        Self {
            frame: Mat4::from_translation(Vec3::new(0.7, 1.3, 2.1))
                * Mat4::from_axis_angle(Vec3::new(1.0, 0.4, -0.7).normalize(), 0.61),
        }
    }

    /// A local point in the world.
    fn world(&self, local: Vec3) -> Vec3 {
        self.frame.transform_point3(local)
    }

    /// The receiver's world plane (the unit normal's sign and length of [`RECEIVER_PLANE`]).
    fn plane(&self) -> Vec4 {
        self.world_plane([0.0, 1.0, 0.0, 0.0]).as_vec4()
    }

    /// A local plane in the world.
    fn world_plane(&self, local: [f64; 4]) -> DVec4 {
        world_plane(self.frame.as_dmat4(), DVec4::from(local))
    }

    /// A local light (point w = 1 or direction w = 0) in the world.
    fn light(&self, local: Vec4) -> Vec4 {
        self.frame * local
    }

    /// The quad's corners in the world, counter-clockwise seen from above.
    fn corners(&self) -> [Vec3; 4] {
        let h = RECEIVER_HALF as f32;
        [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, z)| self.world(Vec3::new(x, 0.0, z)))
    }

    /// The receiver's vertices, grey, front face up.
    fn quad(&self) -> Vec<Vertex> {
        let up = self.frame.transform_vector3(Vec3::Y);
        quad(self.corners(), up, GREY)
    }

    /// The shadow camera, above the receiver in its frame (the same view of it for every
    /// frame).
    fn camera(&self) -> Camera {
        Camera::looking(
            self.world(Vec3::new(0.0, 2.0, 2.4)),
            self.world(Vec3::new(0.2, 0.0, 0.0)),
            self.frame.transform_vector3(Vec3::Y),
        )
    }

    /// The technique for `light` (world) onto this receiver, object 0.
    fn shadow(&self, light: Vec4, stencil: bool) -> PlanarShadow {
        PlanarShadow {
            receiver: 0,
            plane: self.plane(),
            light,
            color: SHADOW,
            occluders: None,
            stencil,
        }
    }

    /// Projection of a world point onto the receiver plane from `light` (world; w = 0:
    /// directional).
    fn project(&self, v: DVec3, light: Vec4) -> DVec3 {
        let plane = unit_plane(self.plane());
        let l = light.as_dvec4();
        if l.w == 0.0 {
            project_along(v, l.truncate(), plane)
        } else {
            project_from_point(v, l.truncate() / l.w, plane)
        }
    }

    /// Coverage of the receiver quad.
    fn coverage(&self, camera: &Camera) -> CoverageMap {
        let corners: Vec<[f64; 2]> = self
            .corners()
            .iter()
            .map(|c| camera.window(c.as_dvec3()))
            .collect();
        CoverageMap::new(|x, y| convex_coverage(&corners, x, y, COVERAGE_EDGE))
    }

    /// The planes keeping the quad on its plane: |x|, |z| ≤ half in the local frame.
    fn edges(&self) -> [[f64; 4]; 4] {
        let h = RECEIVER_HALF;
        [
            [1.0, 0.0, 0.0, h],
            [-1.0, 0.0, 0.0, h],
            [0.0, 0.0, 1.0, h],
            [0.0, 0.0, -1.0, h],
        ]
        .map(|local| self.world_plane(local).to_array())
    }
}

/// Eq. 9.14: the point of the plane (n, d) on the line from the point light l through v.
fn project_from_point(v: DVec3, l: DVec3, (n, d): (DVec3, f64)) -> DVec3 {
    l - (d + n.dot(l)) / n.dot(v - l) * (v - l)
}

/// The directional form: v moved along the direction l (towards the light) onto the plane.
fn project_along(v: DVec3, l: DVec3, (n, d): (DVec3, f64)) -> DVec3 {
    v - ((n.dot(v) + d) / n.dot(l)) * l
}

/// Per pixel coverage, row-major from the bottom.
struct CoverageMap(Vec<Coverage>);

impl CoverageMap {
    fn new(mut f: impl FnMut(u32, u32) -> Coverage) -> Self {
        Self(pixels().map(|(x, y)| f(x, y)).collect())
    }

    fn at(&self, x: u32, y: u32) -> Coverage {
        self.0[(y * W + x) as usize]
    }
}

/// The colour a shadow blended once over `base` leaves.
fn shadowed(base: Rgb8) -> Rgb8 {
    to8(over(rgb_f(SHADOW), SHADOW[3] as f64, from8(base)))
}

/// A frame of the receiver (object 0) and occluders, all opaque.
fn shadow_scene<'a>(
    receiver: &'a [Vertex],
    occluders: &'a [(Vec<Vertex>, Mat4)],
) -> Vec<Object<'a>> {
    let mut objects = vec![object(receiver, Mat4::IDENTITY, opaque())];
    objects.extend(occluders.iter().map(|(v, m)| object(v, *m, opaque())));
    objects
}

/// Compares a stencilled shadow frame with the oracle: the occluders' own pixels from their
/// plain render; on the receiver grey, darkened once where `shadow` covers; elsewhere the
/// clear colour. Edge pixels of the receiver or the shadow are skipped. Returns the number of
/// shadowed pixels checked.
fn check_shadow(
    image: &RgbaImage,
    occluders_alone: &RgbaImage,
    receiver: &CoverageMap,
    shadow: &CoverageMap,
    what: &str,
) -> usize {
    let clear = rgb8(SHADOW_CLEAR);
    let mut shadowed_pixels = 0;
    let mut mismatches = Vec::new();
    for (x, y) in pixels() {
        let occluder = rgb_at(occluders_alone, x, y);
        let expected = if occluder != clear {
            occluder
        } else {
            match (receiver.at(x, y), shadow.at(x, y)) {
                (Coverage::Outside, _) => clear,
                (Coverage::Inside, Coverage::Outside) => rgb8(GREY),
                (Coverage::Inside, Coverage::Inside) => {
                    shadowed_pixels += 1;
                    shadowed(rgb8(GREY))
                }
                _ => continue,
            }
        };
        let got = rgb_at(image, x, y);
        if diff(got, expected) > SHADOW_TOLERANCE {
            mismatches.push((x, y, got, expected));
        }
    }
    assert!(
        mismatches.is_empty(),
        "{what}: {} pixels (x, y, got, expected) differ from the projected shadow, first {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(8)]
    );
    shadowed_pixels
}

/// The cube near the receiver's +x edge (local coordinates), so that its shadow falls partly
/// off the receiver.
fn edge_cube(receiver: &Receiver) -> Vec<(Vec<Vertex>, Mat4)> {
    vec![(
        cuboid(Vec3::splat(-0.2), Vec3::splat(0.2), FACES_A),
        receiver.frame * Mat4::from_translation(Vec3::new(0.65, 0.6, 0.0)),
    )]
}

/// The projected shadow of a cube near the receiver's +x edge, from `local_light` (in the
/// receiver's frame), against the CPU projection; with the stencil kept on the receiver and
/// darkened once, without it falling off the receiver and darkened twice where the cube's
/// front and back project.
fn check_projected_shadow(name: &str, receiver: Receiver, local_light: Vec4) {
    let camera = receiver.camera();
    let light = receiver.light(local_light);
    let receiver_vertices = receiver.quad();
    let occluders = edge_cube(&receiver);
    let triangles: Vec<[DVec3; 3]> = occluders
        .iter()
        .flat_map(|(v, m)| world_triangles(v, *m))
        .collect();
    with_renderer(RendererOptions::default(), |r| {
        let receiver_cov = receiver.coverage(&camera);
        let occluders_alone = plain(
            r,
            &camera,
            occluders
                .iter()
                .map(|(v, m)| object(v, *m, opaque()))
                .collect(),
            SHADOW_CLEAR,
        );
        let clear = rgb8(SHADOW_CLEAR);
        let once = shadowed(rgb8(GREY));
        {
            let projected: Vec<[[f64; 2]; 3]> = triangles
                .iter()
                .map(|t| t.map(|v| camera.window(receiver.project(v, light))))
                .collect();
            let shadow = CoverageMap::new(|x, y| {
                union_coverage(
                    projected
                        .iter()
                        .map(|t| triangle_coverage(*t, x, y, COVERAGE_EDGE)),
                )
            });
            let off_receiver = |x, y| {
                receiver_cov.at(x, y) == Coverage::Outside
                    && shadow.at(x, y) == Coverage::Inside
                    && rgb_at(&occluders_alone, x, y) == clear
            };
            assert!(
                count(off_receiver) > 20,
                "{name}: part of the shadow must fall off the receiver"
            );

            let frame = camera.frame(shadow_scene(&receiver_vertices, &occluders), SHADOW_CLEAR);
            let (image, _) = draw_frame(r, &frame, &[&receiver.shadow(light, true)]);
            let checked = check_shadow(&image, &occluders_alone, &receiver_cov, &shadow, name);
            // The test can fail for an offset receiver: a shadow matrix right only for d = 0
            // (the parallel plane through the origin) gives another frame.
            let plane = receiver.plane();
            if plane.w != 0.0 {
                let through_origin = PlanarShadow {
                    plane: plane.truncate().extend(0.0),
                    ..receiver.shadow(light, true)
                };
                let (wrong, _) = draw_frame(r, &frame, &[&through_origin]);
                let differ = count(|x, y| {
                    diff(rgb_at(&image, x, y), rgb_at(&wrong, x, y)) > SHADOW_TOLERANCE
                });
                println!("{name}: the receiver plane through the origin changes {differ} px");
                assert!(differ > 50, "{name}: d changes only {differ} px");
            }
            let outside = count(|x, y| {
                receiver_cov.at(x, y) == Coverage::Outside
                    && rgb_at(&occluders_alone, x, y) == clear
                    && rgb_at(&image, x, y) != clear
            });
            let darker = count(|x, y| {
                receiver_cov.at(x, y) == Coverage::Inside
                    && diff(rgb_at(&image, x, y), once) > SHADOW_TOLERANCE
                    && rgb_at(&image, x, y)[0] < once[0]
            });
            println!("{name}, stencil: {checked} shadowed pixels match, {outside} outside the receiver, {darker} darkened twice");
            assert!(
                checked > 100,
                "{name}: the shadow must cover a fair area ({checked} px)"
            );
            assert_eq!(
                outside, 0,
                "{name}: with the stencil no shadow falls off the receiver"
            );
            assert_eq!(
                darker, 0,
                "{name}: with the stencil no pixel is darkened twice"
            );

            let (image, _) = draw_frame(r, &frame, &[&receiver.shadow(light, false)]);
            let outside = count(|x, y| {
                off_receiver(x, y) && diff(rgb_at(&image, x, y), clear) > SHADOW_TOLERANCE
            });
            let darker = count(|x, y| {
                receiver_cov.at(x, y) == Coverage::Inside
                    && shadow.at(x, y) == Coverage::Inside
                    && rgb_at(&occluders_alone, x, y) == clear
                    && rgb_at(&image, x, y)[0] + SHADOW_TOLERANCE < once[0]
            });
            println!("{name}, no stencil: {outside} shadow pixels outside the receiver, {darker} darkened twice");
            assert!(
                outside > 20,
                "{name}: without the stencil the shadow falls off the receiver ({outside} px)"
            );
            assert!(
                darker > 20,
                "{name}: without the stencil overlapping projections darken twice ({darker} px)"
            );
        }
    });
}

/// The point light of the shadow tests, in the receiver's frame.
const POINT_LIGHT: Vec4 = Vec4::new(-0.6, 2.2, -0.8, 1.0);
/// The directional light of the shadow tests, in the receiver's frame.
const DIRECTIONAL_LIGHT: Vec4 = Vec4::new(-0.6, 1.0, -0.5, 0.0);

#[test]
fn point_light_shadow_equals_the_cpu_projection_of_9_14_stencilled_onto_the_receiver() {
    check_projected_shadow("point light", Receiver::FLOOR, POINT_LIGHT);
}

#[test]
fn directional_light_shadow_equals_the_cpu_projection_stencilled_onto_the_receiver() {
    check_projected_shadow("directional light", Receiver::FLOOR, DIRECTIONAL_LIGHT);
}

#[test]
fn shadows_on_a_tilted_offset_receiver_equal_the_cpu_projection() {
    let tilted = Receiver::tilted();
    let (n, d) = unit_plane(tilted.plane());
    assert!(
        d.abs() > 0.5 && n.abs().max_element() < 0.95,
        "the receiver plane {n} · x + {d} is off the origin and not axis-aligned"
    );
    check_projected_shadow("tilted receiver, point light", tilted, POINT_LIGHT);
    check_projected_shadow(
        "tilted receiver, directional light",
        tilted,
        DIRECTIONAL_LIGHT,
    );
}

/// The stencilled point-light shadow of the cube with `plane` for the receiver plane (y = 0
/// written another way) equals the one with [`RECEIVER_PLANE`].
fn check_same_shadow_with_plane(plane: Vec4) {
    let floor = Receiver::FLOOR;
    let camera = floor.camera();
    let receiver = floor.quad();
    let occluders = edge_cube(&floor);
    with_renderer(RendererOptions::default(), |r| {
        let frame = camera.frame(shadow_scene(&receiver, &occluders), SHADOW_CLEAR);
        let (reference, _) = draw_frame(r, &frame, &[&floor.shadow(POINT_LIGHT, true)]);
        let (without, _) = draw_frame(r, &frame, &[]);
        let shadowed = count(|x, y| gl_pixel(&reference, x, y) != gl_pixel(&without, x, y));
        assert!(
            shadowed > 100,
            "the reference frame has a shadow ({shadowed} px)"
        );
        let shadow = PlanarShadow {
            plane,
            ..floor.shadow(POINT_LIGHT, true)
        };
        let (image, _) = draw_frame(r, &frame, &[&shadow]);
        let differ =
            count(|x, y| diff(rgb_at(&image, x, y), rgb_at(&reference, x, y)) > SHADOW_TOLERANCE);
        println!("shadow with plane {plane}: {differ} px differ from plane {RECEIVER_PLANE} ({shadowed} px shadowed)");
        assert_eq!(differ, 0, "plane {plane}: the shadow differs");
    });
}

#[test]
fn shadow_does_not_depend_on_the_plane_equations_scale() {
    check_same_shadow_with_plane(2.5 * RECEIVER_PLANE);
}

#[test]
fn shadow_does_not_depend_on_the_plane_equations_sign() {
    check_same_shadow_with_plane(-RECEIVER_PLANE);
}

/// The shadow region on the receiver of the parts of `triangles` kept by `keep` (world
/// planes, each keeping `plane · (p, 1) ≥ 0`), projected from `light` and cut to the receiver
/// quad on the plane before the window map (so no projected point lies at or behind the eye).
fn clipped_shadow(
    receiver: &Receiver,
    camera: &Camera,
    triangles: &[[DVec3; 3]],
    keep: &[[f64; 4]],
    light: Vec4,
) -> CoverageMap {
    let polygons: Vec<Vec<[f64; 2]>> = triangles
        .iter()
        .filter_map(|t| {
            let mut poly: Vec<[f64; 3]> = t.iter().map(|&p| arr(p)).collect();
            for plane in keep {
                poly = clip_polygon(&poly, *plane);
            }
            let mut flat: Vec<[f64; 3]> = poly
                .iter()
                .map(|&p| arr(receiver.project(DVec3::from(p), light)))
                .collect();
            for plane in receiver.edges() {
                flat = clip_polygon(&flat, plane);
            }
            (flat.len() >= 3).then(|| {
                flat.iter()
                    .map(|&p| camera.window(DVec3::from(p)))
                    .collect()
            })
        })
        .collect();
    CoverageMap::new(|x, y| {
        union_coverage(
            polygons
                .iter()
                .map(|p| convex_coverage(p, x, y, COVERAGE_EDGE)),
        )
    })
}

/// Keeps points at least `margin` below height `y` (the slab under a point light, shy of the
/// light's own height, where the projection goes to infinity), in the receiver's frame.
fn below(y: f64, margin: f64) -> [f64; 4] {
    [0.0, -1.0, 0.0, y - margin]
}

/// Keeps points at least `margin` above height `y`, in the receiver's frame.
fn above(y: f64, margin: f64) -> [f64; 4] {
    [0.0, 1.0, 0.0, -y - margin]
}

/// Margin below the light of the slab oracle: the part of an occluder this close below the
/// light projects more than 1000 units away, far off the receiver.
const SLAB_MARGIN: f64 = 1e-4;

/// Occluders behind the receiver, above a point light and straddling its height, in the
/// receiver's frame: no false shadow, and the straddler's shadow is exactly its part between
/// plane and light.
fn check_no_false_shadows(receiver: Receiver) {
    let camera = receiver.camera();
    let receiver_vertices = receiver.quad();
    let world_planes = |local: &[[f64; 4]]| -> Vec<[f64; 4]> {
        local
            .iter()
            .map(|&p| receiver.world_plane(p).to_array())
            .collect()
    };
    with_renderer(RendererOptions::default(), |r| {
        let receiver_cov = receiver.coverage(&camera);
        let grey = rgb8(GREY);
        let cases = [
            (
                "occluder below the receiver",
                Vec4::new(0.0, 2.5, 0.0, 1.0),
                Vec3::new(0.2, -0.6, -0.2),
                Vec3::new(0.5, -0.3, 0.2),
            ),
            (
                "occluder above the point light",
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                Vec3::new(0.2, 1.5, -0.2),
                Vec3::new(0.5, 2.0, 0.2),
            ),
        ];
        for (name, local_light, min, max) in cases {
            let light = receiver.light(local_light);
            let occluders = vec![(cuboid(min, max, FACES_B), receiver.frame)];
            let frame = camera.frame(shadow_scene(&receiver_vertices, &occluders), SHADOW_CLEAR);
            let (without, _) = draw_frame(r, &frame, &[]);
            // The false shadow a projection of the whole occluder would cast lies on the
            // visible receiver, so the test can fail.
            let triangles = world_triangles(&occluders[0].0, occluders[0].1);
            let naive = clipped_shadow(&receiver, &camera, &triangles, &[], light);
            let exposed = count(|x, y| {
                receiver_cov.at(x, y) == Coverage::Inside
                    && naive.at(x, y) == Coverage::Inside
                    && rgb_at(&without, x, y) == grey
            });
            assert!(
                exposed > 50,
                "{name}: the false shadow would cover {exposed} px"
            );
            for stencil in [true, false] {
                let (image, _) = draw_frame(r, &frame, &[&receiver.shadow(light, stencil)]);
                let differ = count(|x, y| gl_pixel(&image, x, y) != gl_pixel(&without, x, y));
                println!("{name}, stencil {stencil}: {differ} pixels differ from the frame without shadow ({exposed} would be falsely shadowed)");
                assert_eq!(differ, 0, "{name}, stencil {stencil}: a false shadow");
            }
        }

        // Straddling a point light's height: only the part between plane and light casts.
        let light = receiver.light(Vec4::new(0.0, 1.5, 0.0, 1.0));
        let occluders = vec![(
            cuboid(
                Vec3::new(0.25, 0.5, -0.15),
                Vec3::new(0.55, 3.0, 0.15),
                FACES_B,
            ),
            receiver.frame,
        )];
        let triangles = world_triangles(&occluders[0].0, occluders[0].1);
        let slab = clipped_shadow(
            &receiver,
            &camera,
            &triangles,
            &world_planes(&[above(0.0, 0.0), below(1.5, SLAB_MARGIN)]),
            light,
        );
        let beyond = clipped_shadow(
            &receiver,
            &camera,
            &triangles,
            &world_planes(&[above(1.5, SLAB_MARGIN)]),
            light,
        );
        let occluders_alone = plain(
            r,
            &camera,
            occluders
                .iter()
                .map(|(v, m)| object(v, *m, opaque()))
                .collect(),
            SHADOW_CLEAR,
        );
        let clear = rgb8(SHADOW_CLEAR);
        let false_region = count(|x, y| {
            receiver_cov.at(x, y) == Coverage::Inside
                && beyond.at(x, y) == Coverage::Inside
                && slab.at(x, y) == Coverage::Outside
                && rgb_at(&occluders_alone, x, y) == clear
        });
        assert!(
            false_region > 50,
            "the part above the light would project onto {false_region} visible receiver px"
        );
        let frame = camera.frame(shadow_scene(&receiver_vertices, &occluders), SHADOW_CLEAR);
        let (image, _) = draw_frame(r, &frame, &[&receiver.shadow(light, true)]);
        let checked = check_shadow(
            &image,
            &occluders_alone,
            &receiver_cov,
            &slab,
            "straddling occluder",
        );
        println!("straddling occluder: {checked} shadowed pixels match the slab oracle, {false_region} px of false shadow stay grey");
        assert!(checked > 50, "the slab's shadow covers {checked} px");
    });
}

#[test]
fn occluders_behind_the_receiver_or_beyond_the_light_cast_no_false_shadows() {
    check_no_false_shadows(Receiver::FLOOR);
}

#[test]
fn a_tilted_offset_receiver_gets_no_false_shadows_either() {
    check_no_false_shadows(Receiver::tilted());
}

// ---------------------------------------------------------------------------------------------
// 5. and 6. Transparency

/// RGB tolerance of transparency composites: depth peeling stores each layer in RGBA8 (colour
/// and alpha rounded) and accumulates in half floats; sorted transparency rounds to 8 bits
/// after every blend. Either is at most a step or two off the exact composite.
const TRANSPARENCY_TOLERANCE: u8 = 3;
/// Pixels on which sorted transparency must differ beyond the tolerance where per-object and
/// per-pixel order disagree (the disagreeing region is several hundred pixels).
const SORT_DIFFERENCES: usize = 100;

const TRANSPARENCY_CLEAR: [f32; 4] = c8(13, 13, 26, 255);

/// A planar parallelogram: corner 0, then corners 1 and 3 along its two edges.
#[derive(Clone, Copy)]
struct Surface {
    corners: [Vec3; 4],
    color: [f32; 4],
}

impl Surface {
    fn vertices(&self) -> Vec<Vertex> {
        let [a, b, c, d] = self.corners;
        [a, b, c, a, c, d]
            .iter()
            .map(|p| Vertex::new(p.to_array(), self.color))
            .collect()
    }

    /// The ray parameter of the hit, if the ray meets the parallelogram in front of its
    /// origin.
    fn hit(&self, o: DVec3, dir: DVec3) -> Option<f64> {
        let [c0, c1, _, c3] = self.corners.map(|c| c.as_dvec3());
        let (e1, e2) = (c1 - c0, c3 - c0);
        let n = e1.cross(e2);
        let denominator = n.dot(dir);
        if denominator == 0.0 {
            return None;
        }
        let t = n.dot(c0 - o) / denominator;
        let q = o + dir * t - c0;
        // q = u e1 + v e2 by the 2×2 normal equations.
        let (a, b, c) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let (p1, p2) = (q.dot(e1), q.dot(e2));
        let det = a * c - b * b;
        let u = (p1 * c - p2 * b) / det;
        let v = (p2 * a - p1 * b) / det;
        (t > 0.0 && (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then_some(t)
    }

    /// Eye-space z of the centre of the corners' bounding box (larger is nearer).
    fn eye_depth(&self, camera: &Camera) -> f64 {
        let lo = self
            .corners
            .iter()
            .fold(Vec3::splat(f32::INFINITY), |m, &c| m.min(c));
        let hi = self
            .corners
            .iter()
            .fold(Vec3::splat(f32::NEG_INFINITY), |m, &c| m.max(c));
        let centre = ((lo + hi) * 0.5).as_dvec3();
        camera.view.as_dmat4().transform_point3(centre).z
    }
}

struct TransparentScene {
    camera: Camera,
    opaque: Vec<Surface>,
    /// In the frame's (file) order, after the opaque ones.
    transparent: Vec<Surface>,
}

/// What the ray through a point hits: the opaque surface (nearest) and the transparent ones in
/// front of it, nearest first.
#[derive(Clone, Debug, PartialEq)]
struct Hits {
    opaque: Option<usize>,
    transparent: Vec<usize>,
}

/// How the oracle orders the transparent hits.
#[derive(Clone, Copy)]
enum Order<'a> {
    /// Per pixel, keeping the nearest `layers` (depth peeling drops the farthest).
    PerPixel { layers: usize },
    /// Per object, in this back-to-front list of transparent indices.
    Objects(&'a [usize]),
}

impl TransparentScene {
    fn hits(&self, wx: f64, wy: f64) -> Hits {
        let (o, dir) = self.camera.ray(wx, wy);
        let nearest_opaque = self
            .opaque
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.hit(o, dir).map(|t| (t, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let limit = nearest_opaque.map_or(f64::INFINITY, |(t, _)| t);
        let mut transparent: Vec<(f64, usize)> = self
            .transparent
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.hit(o, dir).filter(|&t| t < limit).map(|t| (t, i)))
            .collect();
        transparent.sort_by(|a, b| a.0.total_cmp(&b.0));
        Hits {
            opaque: nearest_opaque.map(|(_, i)| i),
            transparent: transparent.into_iter().map(|(_, i)| i).collect(),
        }
    }

    /// The composite at the centre of pixel (x, y) and whether the pixel is an edge pixel
    /// (the hits at its four corners are not those at its centre).
    fn oracle(&self, x: u32, y: u32, order: Order<'_>) -> (Rgb8, bool, Hits) {
        let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
        let hits = self.hits(cx, cy);
        let edge = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .iter()
            .any(|&(dx, dy)| self.hits(x as f64 + dx, y as f64 + dy) != hits);
        let mut colour = match hits.opaque {
            Some(i) => rgb_f(self.opaque[i].color),
            None => rgb_f(TRANSPARENCY_CLEAR),
        };
        let back_to_front: Vec<usize> = match order {
            Order::PerPixel { layers } => hits
                .transparent
                .iter()
                .take(layers)
                .rev()
                .copied()
                .collect(),
            Order::Objects(list) => list
                .iter()
                .filter(|i| hits.transparent.contains(i))
                .copied()
                .collect(),
        };
        for i in back_to_front {
            let c = self.transparent[i].color;
            colour = over(rgb_f(c), c[3] as f64, colour);
        }
        (to8(colour), edge, hits)
    }

    /// Back-to-front order of the transparent surfaces by bounding-box centre depth, ties in
    /// file order (the documented sort, computed here).
    fn object_order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.transparent.len()).collect();
        order.sort_by(|&a, &b| {
            self.transparent[a]
                .eye_depth(&self.camera)
                .total_cmp(&self.transparent[b].eye_depth(&self.camera))
        });
        order
    }

    /// Renders the scene with `techniques`.
    fn render(&self, r: &mut Renderer, techniques: &[&dyn Technique]) -> (RgbaImage, FrameReport) {
        self.render_with(r, techniques, &mut FrameResources::default())
    }

    /// Renders the scene with `techniques` and the resources of earlier frames.
    fn render_with(
        &self,
        r: &mut Renderer,
        techniques: &[&dyn Technique],
        resources: &mut FrameResources,
    ) -> (RgbaImage, FrameReport) {
        let opaque: Vec<Vec<Vertex>> = self.opaque.iter().map(Surface::vertices).collect();
        let transparent: Vec<Vec<Vertex>> =
            self.transparent.iter().map(Surface::vertices).collect();
        let opaque_state = RasterState {
            depth_test: true,
            ..RasterState::default()
        };
        let transparent_state = RasterState {
            depth_test: true,
            blend: Some(BlendState::over()),
            ..RasterState::default()
        };
        let mut objects: Vec<Object<'_>> = opaque
            .iter()
            .map(|v| object(v, Mat4::IDENTITY, opaque_state))
            .collect();
        objects.extend(
            transparent
                .iter()
                .map(|v| object(v, Mat4::IDENTITY, transparent_state)),
        );
        draw_frame_with(
            r,
            &self.camera.frame(objects, TRANSPARENCY_CLEAR),
            techniques,
            resources,
        )
    }

    /// Compares `image` with the oracle under `order` on every non-edge pixel; returns the
    /// mismatches (x, y, got, expected).
    fn mismatches(
        &self,
        image: &RgbaImage,
        order: Order<'_>,
        mut only: impl FnMut(&Hits) -> bool,
    ) -> Vec<(u32, u32, Rgb8, Rgb8)> {
        pixels()
            .filter_map(|(x, y)| {
                let (expected, edge, hits) = self.oracle(x, y, order);
                let got = rgb_at(image, x, y);
                (!edge && only(&hits) && diff(got, expected) > TRANSPARENCY_TOLERANCE)
                    .then_some((x, y, got, expected))
            })
            .collect()
    }
}

fn assert_none(mismatches: &[(u32, u32, Rgb8, Rgb8)], what: &str) {
    assert!(
        mismatches.is_empty(),
        "{what}: {} pixels (x, y, got, expected) differ from the oracle, first {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(8)]
    );
}

/// Two transparent quads crossing along x ≈ −0.09 (red, alpha 0.5, and blue, alpha 0.6), a far
/// wall covering the left of the view and a small opaque patch in front that hides part of
/// the blue quad.
fn crossing_scene() -> TransparentScene {
    TransparentScene {
        camera: Camera::new(Vec3::new(0.0, 0.3, 3.0), Vec3::ZERO),
        opaque: vec![
            Surface {
                corners: [
                    Vec3::new(-4.0, -3.0, -1.2),
                    Vec3::new(0.4, -3.0, -1.2),
                    Vec3::new(0.4, 3.0, -1.2),
                    Vec3::new(-4.0, 3.0, -1.2),
                ],
                color: c8(204, 204, 77, 255),
            },
            Surface {
                corners: [
                    Vec3::new(0.5, -1.0, 0.0),
                    Vec3::new(1.3, -1.0, 0.0),
                    Vec3::new(1.3, -0.2, 0.0),
                    Vec3::new(0.5, -0.2, 0.0),
                ],
                color: c8(51, 179, 77, 255),
            },
        ],
        transparent: vec![
            // z = 0.5 x.
            Surface {
                corners: [
                    Vec3::new(-0.9, -0.6, -0.45),
                    Vec3::new(0.9, -0.6, 0.45),
                    Vec3::new(0.9, 0.6, 0.45),
                    Vec3::new(-0.9, 0.6, -0.45),
                ],
                color: c8(255, 51, 26, 128),
            },
            // z = −0.6 x − 0.1.
            Surface {
                corners: [
                    Vec3::new(-0.8, -0.45, 0.38),
                    Vec3::new(0.8, -0.45, -0.58),
                    Vec3::new(0.8, 0.75, -0.58),
                    Vec3::new(-0.8, 0.75, 0.38),
                ],
                color: c8(26, 77, 255, 153),
            },
        ],
    }
}

#[test]
fn depth_peeling_equals_a_per_pixel_sort_of_intersecting_surfaces() {
    let scene = crossing_scene();
    with_renderer(RendererOptions::default(), |r| {
        // The samples each layer's occlusion query should count: layer k draws the surfaces
        // behind the k nearest in file order with depth test LESS, and every fragment that
        // passes counts (one sample per pixel). Edge pixels may add up to two each.
        let mut samples = [0usize; 3];
        let mut edges = 0;
        for (x, y) in pixels() {
            let (_, edge, hits) = scene.oracle(x, y, Order::PerPixel { layers: usize::MAX });
            if edge {
                edges += 1;
                continue;
            }
            for (k, layer) in samples.iter_mut().enumerate() {
                // Ranks (0 nearest) of the layer's candidates, in drawing order.
                let mut candidates: Vec<(usize, usize)> = hits
                    .transparent
                    .iter()
                    .enumerate()
                    .skip(k)
                    .map(|(rank, &i)| (i, rank))
                    .collect();
                candidates.sort_unstable();
                let mut nearest = usize::MAX;
                for (_, rank) in candidates {
                    if rank < nearest {
                        *layer += 1;
                        nearest = rank;
                    }
                }
            }
        }
        assert!(
            samples[1] > 500,
            "two surfaces overlap on a fair area: {samples:?}"
        );

        let (image, report) = scene.render(
            r,
            &[&DepthPeeling {
                layers: 8,
                early_end: true,
            }],
        );
        let mismatches = scene.mismatches(&image, Order::PerPixel { layers: usize::MAX }, |_| true);
        println!(
            "depth peeling, 8 layers, early end: {} mismatches, {edges} edge pixels skipped, report {report:?}",
            mismatches.len()
        );
        assert_none(&mismatches, "depth peeling");
        // Two surfaces: two layers, then an empty one ends the loop.
        assert_eq!(report.peel_layers, 3, "{report:?}");
        assert_eq!(report.peel_samples.len(), 3, "{report:?}");
        assert_eq!(report.peel_samples[2], 0, "{report:?}");
        // Counts are exact only with occlusionQueryPrecise; without it any non-zero value
        // means "some samples passed".
        let precise = r.device().features().occlusion_query_precise;
        for (k, (&got, &expected)) in report.peel_samples.iter().zip(&samples).enumerate() {
            let got = got as usize;
            let plausible = if precise {
                expected <= got && got <= expected + 2 * edges
            } else {
                (got == 0) == (expected == 0)
            };
            assert!(
                plausible,
                "layer {k}: {got} samples, oracle {expected} + up to {} at edges (precise: {precise})",
                2 * edges
            );
        }

        // A fixed number of layers without waiting draws them all; the empty ones add nothing.
        // Frames that reuse the resources give the same pictures.
        let mut resources = FrameResources::default();
        let fixed = DepthPeeling {
            layers: 4,
            early_end: false,
        };
        let (image, report) = scene.render_with(r, &[&fixed], &mut resources);
        assert_none(
            &scene.mismatches(&image, Order::PerPixel { layers: usize::MAX }, |_| true),
            "depth peeling, 4 layers",
        );
        assert_eq!(
            (report.peel_layers, report.peel_samples.len()),
            (4, 0),
            "{report:?}"
        );
        let (again, report) = scene.render_with(r, &[&fixed], &mut resources);
        assert_eq!(
            (report.peel_layers, report.peel_samples.len()),
            (4, 0),
            "{report:?}"
        );
        assert!(
            again == image,
            "a second frame on the same resources differs"
        );
        // Exactly as many layers as surfaces: no empty layer is drawn.
        let (again, report) = scene.render_with(
            r,
            &[&DepthPeeling {
                layers: 2,
                early_end: true,
            }],
            &mut resources,
        );
        assert_none(
            &scene.mismatches(&again, Order::PerPixel { layers: usize::MAX }, |_| true),
            "depth peeling, 2 layers",
        );
        assert_eq!(report.peel_layers, 2, "{report:?}");
        assert_eq!(report.peel_samples.len(), 2, "{report:?}");

        // One layer: only the nearest surface.
        let (image, report) = scene.render(
            r,
            &[&DepthPeeling {
                layers: 1,
                early_end: false,
            }],
        );
        let mismatches = scene.mismatches(&image, Order::PerPixel { layers: 1 }, |_| true);
        assert_none(&mismatches, "depth peeling, 1 layer");
        assert_eq!(
            (report.peel_layers, report.peel_samples.len()),
            (1, 0),
            "{report:?}"
        );
        // … which is not the full composite where two surfaces overlap.
        let dropped = scene
            .mismatches(&image, Order::PerPixel { layers: usize::MAX }, |_| true)
            .len();
        assert!(
            dropped > SORT_DIFFERENCES,
            "one layer differs from all on {dropped} px"
        );
    });
}

#[test]
fn sorted_transparency_is_right_only_where_object_order_is_pixel_order() {
    let scene = crossing_scene();
    let order = scene.object_order();
    with_renderer(RendererOptions::default(), |r| {
        let (image, _) = scene.render(r, &[&SortedTransparency]);
        // The technique does what it documents: per-object order everywhere.
        assert_none(
            &scene.mismatches(&image, Order::Objects(&order), |_| true),
            "sorted transparency vs its object order",
        );

        let in_object_order = |hits: &Hits| {
            let back_to_front: Vec<usize> = hits.transparent.iter().rev().copied().collect();
            let expected: Vec<usize> = order
                .iter()
                .filter(|i| hits.transparent.contains(i))
                .copied()
                .collect();
            back_to_front == expected
        };
        let agree = count(|x, y| {
            let (_, edge, hits) = scene.oracle(x, y, Order::PerPixel { layers: usize::MAX });
            !edge && hits.transparent.len() == 2 && in_object_order(&hits)
        });
        let disagree = count(|x, y| {
            let (_, edge, hits) = scene.oracle(x, y, Order::PerPixel { layers: usize::MAX });
            !edge && !in_object_order(&hits)
        });
        let right = scene.mismatches(&image, Order::PerPixel { layers: usize::MAX }, |h| {
            in_object_order(h)
        });
        let wrong = scene.mismatches(&image, Order::PerPixel { layers: usize::MAX }, |h| {
            !in_object_order(h)
        });
        println!(
            "sorted transparency (back to front {order:?}): {agree} overlapping px in object order, {} differ from the per-pixel sort; {disagree} px out of order, {} differ",
            right.len(),
            wrong.len()
        );
        assert!(
            agree > SORT_DIFFERENCES && disagree > SORT_DIFFERENCES,
            "both orders occur: {agree}, {disagree}"
        );
        assert_none(
            &right,
            "sorted transparency where object order is pixel order",
        );
        assert!(
            wrong.len() > SORT_DIFFERENCES,
            "out of order, sorting per object must be wrong: {} px",
            wrong.len()
        );
    });
}

#[test]
fn sorted_transparency_of_separate_surfaces_equals_the_per_pixel_sort_and_depth_peeling() {
    // Parallel quads at different depths, the nearer first in the file.
    let scene = TransparentScene {
        camera: Camera::new(Vec3::new(0.0, 0.3, 3.0), Vec3::ZERO),
        opaque: crossing_scene().opaque,
        transparent: vec![
            Surface {
                corners: [
                    Vec3::new(-0.9, -0.6, 0.4),
                    Vec3::new(0.3, -0.6, 0.4),
                    Vec3::new(0.3, 0.5, 0.4),
                    Vec3::new(-0.9, 0.5, 0.4),
                ],
                color: c8(255, 51, 26, 128),
            },
            Surface {
                corners: [
                    Vec3::new(-0.4, -0.3, -0.3),
                    Vec3::new(1.0, -0.3, -0.3),
                    Vec3::new(1.0, 0.8, -0.3),
                    Vec3::new(-0.4, 0.8, -0.3),
                ],
                color: c8(26, 77, 255, 153),
            },
        ],
    };
    assert_eq!(scene.object_order(), vec![1, 0]);
    let file_order = [0, 1];
    with_renderer(RendererOptions::default(), |r| {
        let (sorted, _) = scene.render(r, &[&SortedTransparency]);
        let all = Order::PerPixel { layers: usize::MAX };
        assert_none(
            &scene.mismatches(&sorted, all, |_| true),
            "sorted transparency",
        );
        // Drawn in file order the composite would be wrong: the sort matters here.
        let unsorted = count(|x, y| {
            let (expected, edge, _) = scene.oracle(x, y, all);
            let (file, _, _) = scene.oracle(x, y, Order::Objects(&file_order));
            !edge && diff(expected, file) > TRANSPARENCY_TOLERANCE
        });
        assert!(
            unsorted > SORT_DIFFERENCES,
            "file order differs on {unsorted} px"
        );

        let (peeled, _) = scene.render(
            r,
            &[&DepthPeeling {
                layers: 8,
                early_end: true,
            }],
        );
        let differ = count(|x, y| {
            let (_, edge, _) = scene.oracle(x, y, all);
            !edge && diff(rgb_at(&sorted, x, y), rgb_at(&peeled, x, y)) > TRANSPARENCY_TOLERANCE
        });
        println!("separate surfaces: sorted and peeled differ on {differ} px; file order would be wrong on {unsorted} px");
        assert_eq!(differ, 0, "sorted transparency and depth peeling agree");
    });
}

// ---------------------------------------------------------------------------------------------
// 7. Errors

/// The error message of a frame that must fail.
fn frame_error(r: &mut Renderer, frame: &Frame<'_>, technique: &dyn Technique) -> String {
    let target = r.create_target(W, H).expect("target");
    let mut resources = FrameResources::default();
    match render_frame(r, &target, frame, &[technique], &mut resources) {
        Ok(report) => panic!("{}: expected an error, got {report:?}", technique.name()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unusable_settings_are_errors_naming_the_setting() {
    let camera = Receiver::FLOOR.camera();
    let receiver = Receiver::FLOOR.quad();
    let cube = cuboid(Vec3::splat(-0.2), Vec3::splat(0.2), FACES_A);
    let translucent = rect(-0.5, -0.5, 0.5, 0.5, 0.0, c8(255, 0, 0, 128));
    with_renderer(RendererOptions::default(), |r| {
        let scene = || {
            vec![
                object(&receiver, Mat4::IDENTITY, opaque()),
                object(
                    &cube,
                    Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0)),
                    opaque(),
                ),
                object(&translucent, Mat4::IDENTITY, RasterState::default()),
            ]
        };
        let frame = camera.frame(scene(), SHADOW_CLEAR);
        let (before, _) = draw_frame(r, &frame, &[]);
        let mirror = Reflection {
            mirror: 0,
            plane: RECEIVER_PLANE,
            alpha: 0.5,
            stencil: true,
        };
        let shadow = Receiver::FLOOR.shadow(Vec4::new(0.0, 2.0, 0.0, 1.0), true);
        let cases: Vec<(Box<dyn Technique>, &str)> = vec![
            (
                Box::new(Reflection {
                    mirror: 3,
                    ..mirror
                }),
                "reflection.mirror",
            ),
            (
                Box::new(Reflection {
                    alpha: 1.5,
                    ..mirror
                }),
                "reflection.alpha",
            ),
            (
                Box::new(Reflection {
                    plane: Vec4::W,
                    ..mirror
                }),
                "reflection.plane",
            ),
            (
                Box::new(PlanarShadow {
                    receiver: 7,
                    ..shadow.clone()
                }),
                "shadow.receiver",
            ),
            (
                Box::new(PlanarShadow {
                    occluders: Some(vec![1, 9]),
                    ..shadow.clone()
                }),
                "shadow.occluders[1]",
            ),
            (
                Box::new(PlanarShadow {
                    occluders: Some(vec![0]),
                    ..shadow.clone()
                }),
                "shadow.occluders[0]",
            ),
            (
                Box::new(PlanarShadow {
                    color: [0.0, 0.0, 0.0, 2.0],
                    ..shadow.clone()
                }),
                "shadow.color",
            ),
            // A point light in the receiver plane.
            (
                Box::new(PlanarShadow {
                    light: Vec4::new(0.5, 0.0, 0.3, 1.0),
                    ..shadow.clone()
                }),
                "shadow.light",
            ),
            // A directional light parallel to it.
            (
                Box::new(PlanarShadow {
                    light: Vec4::new(1.0, 0.0, 0.3, 0.0),
                    ..shadow.clone()
                }),
                "shadow.light",
            ),
            (
                Box::new(DepthPeeling {
                    layers: 0,
                    early_end: true,
                }),
                "transparency.layers",
            ),
            (
                Box::new(DepthPeeling {
                    layers: 65,
                    early_end: false,
                }),
                "transparency.layers",
            ),
        ];
        for (technique, setting) in &cases {
            let message = frame_error(r, &frame, technique.as_ref());
            println!("{}: {message}", technique.name());
            assert!(
                message.contains(setting),
                "{}: the error names {setting}: {message}",
                technique.name()
            );
        }
        // One floor as both mirror and receiver: both would draw it first.
        let target = r.create_target(W, H).expect("target");
        let both = render_frame(
            r,
            &target,
            &frame,
            &[&mirror, &shadow],
            &mut FrameResources::default(),
        )
        .expect_err("mirror and receiver on one object");
        let message = both.to_string();
        println!("mirror + shadow on one object: {message}");
        assert!(
            message.contains("object[0]") && message.contains("reflection and shadow"),
            "the error names the object and both techniques: {message}"
        );
        // The renderer is still usable after the failed frames.
        let (after, _) = draw_frame(r, &frame, &[]);
        assert!(after == before, "a frame after the errors differs");
    });
}

/// Depth peeling of objects with a user clip plane (peel and clip in one fragment shader on
/// the fallback path): every clip path gives the image of peeling the scene whose clipped
/// half is cut away on the CPU (here: a plane x = 0 in world space, so the quads are simply
/// narrower), except at edge pixels of the cut.
#[test]
fn depth_peeling_honours_clip_planes_on_every_path() {
    let camera = Camera::new(Vec3::new(0.4, 0.3, 3.0), Vec3::ZERO);
    let red = c8(255, 40, 30, 153);
    let blue = c8(30, 80, 255, 128);
    let wall = c8(40, 110, 60, 255);
    let surface = |corners: [Vec3; 4], color| Surface { corners, color };
    let crossing = |x0: f32, x1: f32| {
        [
            surface(
                [
                    Vec3::new(x0, -0.8, 0.6 * x0),
                    Vec3::new(x1, -0.8, 0.6 * x1),
                    Vec3::new(x1, 0.8, 0.6 * x1),
                    Vec3::new(x0, 0.8, 0.6 * x0),
                ],
                red,
            ),
            surface(
                [
                    Vec3::new(x0, -0.6, -0.6 * x0),
                    Vec3::new(x1, -0.6, -0.6 * x1),
                    Vec3::new(x1, 0.6, -0.6 * x1),
                    Vec3::new(x0, 0.6, -0.6 * x0),
                ],
                blue,
            ),
        ]
    };
    let back = surface(
        [
            Vec3::new(-2.0, -1.5, -1.2),
            Vec3::new(2.0, -1.5, -1.2),
            Vec3::new(2.0, 1.5, -1.2),
            Vec3::new(-2.0, 1.5, -1.2),
        ],
        wall,
    );
    let full = crossing(-1.0, 1.0);
    let cut = crossing(0.0, 1.0);
    let peel = DepthPeeling {
        layers: 8,
        early_end: true,
    };
    // World x >= 0, in eye coordinates for RasterState.
    let eye_plane = (camera.view.inverse().transpose() * Vec4::X).to_array();
    let wall_vertices = back.vertices();
    let full_vertices: Vec<Vec<Vertex>> = full.iter().map(Surface::vertices).collect();
    let cut_vertices: Vec<Vec<Vertex>> = cut.iter().map(Surface::vertices).collect();
    let opaque = RasterState {
        depth_test: true,
        ..RasterState::default()
    };
    let clipped = RasterState {
        clip_planes: [Some(eye_plane), None, None, None, None, None],
        ..opaque
    };
    fn frame_of<'a>(
        camera: &Camera,
        wall: &'a [Vertex],
        vertices: &'a [Vec<Vertex>],
        state: RasterState,
    ) -> Frame<'a> {
        let mut objects = vec![object(
            wall,
            Mat4::IDENTITY,
            RasterState {
                clip_planes: [None; 6],
                ..state
            },
        )];
        for v in vertices {
            objects.push(object(v, Mat4::IDENTITY, state));
        }
        camera.frame(objects, TRANSPARENCY_CLEAR)
    }
    let mut expected = None;
    with_renderer(RendererOptions::default(), |r| {
        let frame = frame_of(&camera, &wall_vertices, &cut_vertices, opaque);
        expected = Some(draw_frame(r, &frame, &[&peel]).0);
    });
    let expected = expected.expect("reference image");
    on_all_clip_paths(|r, path| {
        let frame = frame_of(&camera, &wall_vertices, &full_vertices, clipped);
        let (image, report) = draw_frame(r, &frame, &[&peel]);
        assert_eq!(report.peel_layers, 3, "{path}: two layers and an empty one");
        let differing: Vec<(u32, u32)> = pixels()
            .filter(|&(x, y)| diff(rgb_at(&image, x, y), rgb_at(&expected, x, y)) > 0)
            .collect();
        // The cut runs along one screen line: only pixels whose 3×3 block straddles it may
        // differ (rasterizing a clipped polygon and a narrower one round differently there).
        let off_edge: Vec<&(u32, u32)> = differing
            .iter()
            .filter(|&&(x, y)| uniform_3x3(&expected, x, y))
            .collect();
        println!(
            "{path}: {} px differ from the CPU-cut scene, {} of them off the cut's edge",
            differing.len(),
            off_edge.len()
        );
        assert!(off_edge.is_empty(), "{path}: {off_edge:?}");
        assert!(
            differing.len() <= H as usize,
            "{path}: {} px",
            differing.len()
        );
    });
}

/// `state.clip_planes` of the scene format is in world space: with the camera moved and
/// turned, the plane x = 0.25 still cuts the window-filling quad where world x = 0.25 lands.
#[test]
fn scene_clip_planes_are_world_space() {
    let text = r#"
[output]
width = 64
height = 32
clear_color = [0, 0, 0, 1]
[camera]
look_at = { eye = [0.5, 0, 2], center = [0.5, 0, 0], up = [0, 1, 0] }
projection = { ortho = { left = -1, right = 1, bottom = -1, top = 1, near = 0.1, far = 10 } }
[state]
clip_planes = [[1, 0, 0, -0.25]]
[[object]]
primitive = "quads"
vertices = [[-0.5, -1, 0], [1.5, -1, 0], [1.5, 1, 0], [-0.5, 1, 0]]
colors = [[1, 1, 1]]
"#;
    let scene = ashlar::scene::parse(text, std::path::Path::new("clip.toml")).expect("scene");
    with_renderer(RendererOptions::default(), |r| {
        let image = scene.render(r).expect("render");
        // World x = 0.5 + (window x + ½ − 32) / 32; kept where world x ≥ 0.25.
        for x in 0..64u32 {
            let world_x = 0.5 + (x as f64 + 0.5 - 32.0) / 32.0;
            let lit = gl_pixel(&image, x, 16)[0] == 255;
            assert_eq!(lit, world_x >= 0.25, "column {x} (world x {world_x})");
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Review follow-ups: each of these failed before its fix.

fn mirror_floor() -> Vec<Vertex> {
    quad(
        [
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.0, 1.0),
        ],
        Vec3::Y,
        MIRROR,
    )
}

fn floor_mirror(stencil: bool) -> Reflection {
    Reflection {
        mirror: 0,
        plane: Vec4::Y,
        alpha: MIRROR_ALPHA,
        stencil,
    }
}

/// A depth-peeled draw that cannot peel (a quad in line mode needs the polygon-mode geometry
/// shader) fails the frame with an error, and the command buffer left behind is valid: the
/// layer's occlusion query was ended (the validation layer, on in these tests, checks it at
/// the next submission).
#[test]
fn a_failed_peel_layer_leaves_a_valid_command_buffer() {
    let camera = Camera::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO);
    let glass = rect(-0.5, -0.5, 0.5, 0.5, 0.0, c8(255, 0, 0, 128));
    with_renderer(RendererOptions::default(), |r| {
        let wire = RasterState {
            depth_test: true,
            polygon_mode: ashlar::render::FacePolygonModes::both(
                ashlar::gpu::state::PolygonMode::Line,
            ),
            ..RasterState::default()
        };
        let shapes = vec![Shape {
            primitive: Primitive::Quads,
            vertices: &glass[..4],
            edge_flags: None,
            front_face: None,
        }];
        let frame = camera.frame(
            vec![Object {
                shapes,
                model: Mat4::IDENTITY,
                state: wire,
            }],
            TRANSPARENCY_CLEAR,
        );
        let peel = DepthPeeling {
            layers: 4,
            early_end: false,
        };
        let target = r.create_target(W, H).expect("target");
        let error = render_frame(r, &target, &frame, &[&peel], &mut FrameResources::default())
            .expect_err("line-mode quads cannot be peeled");
        assert!(error.to_string().contains("depth peeling"), "{error}");
        r.finish().expect("the recorded commands still submit");
        assert_eq!(r.validation_errors(), 0);
    });
}

/// Depth peeling keeps fragments at depth exactly 0 (glDepthRange(0, 0), the overlay idiom):
/// the first layer has no "previous depth" to be behind.
#[test]
fn the_first_peeled_layer_keeps_fragments_at_depth_zero() {
    let camera = Camera::new(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO);
    let wall = rect(-3.0, -3.0, 3.0, 3.0, -1.0, c8(40, 110, 60, 255));
    let overlay = rect(-0.5, -0.5, 0.5, 0.5, 0.0, c8(255, 0, 0, 128));
    with_renderer(RendererOptions::default(), |r| {
        let at_zero = RasterState {
            depth_test: true,
            depth_range: [0.0, 0.0],
            ..RasterState::default()
        };
        let frame = camera.frame(
            vec![
                object(&wall, Mat4::IDENTITY, opaque()),
                object(&overlay, Mat4::IDENTITY, at_zero),
            ],
            TRANSPARENCY_CLEAR,
        );
        let peel = DepthPeeling {
            layers: 4,
            early_end: true,
        };
        let (sorted, _) = draw_frame(r, &frame, &[&SortedTransparency]);
        let (peeled, report) = draw_frame(r, &frame, &[&peel]);
        assert_eq!(report.peel_layers, 2, "{report:?}");
        let differing = count(|x, y| diff(rgb_at(&sorted, x, y), rgb_at(&peeled, x, y)) > 1);
        assert_eq!(differing, 0, "peeled vs sorted");
        let centre = rgb_at(&peeled, W / 2, H / 2);
        assert!(centre[0] > 140, "the overlay is drawn: {centre:?}");
    });
}

/// Under a parallel projection the mirror clips to the side away from the viewer's
/// direction, not from the view's origin: here the origin lies behind the mirror plane and an
/// object behind the mirror must not appear reflected in front of it.
#[test]
fn an_orthographic_mirror_clips_to_the_viewer_s_far_side() {
    let floor = quad(
        [
            Vec3::new(-1.0, -1.0, 0.5),
            Vec3::new(1.0, -1.0, 0.5),
            Vec3::new(1.0, 1.0, 0.5),
            Vec3::new(-1.0, 1.0, 0.5),
        ],
        Vec3::Z,
        MIRROR,
    );
    let behind = cuboid(
        Vec3::new(-0.3, -0.3, -0.2),
        Vec3::new(0.3, 0.3, 0.2),
        [BEHIND; 6],
    );
    with_renderer(RendererOptions::default(), |r| {
        let frame = Frame {
            objects: vec![
                object(&floor, Mat4::IDENTITY, opaque()),
                object(&behind, Mat4::IDENTITY, opaque()),
            ],
            view: look_at(Vec3::ZERO, -Vec3::Z, Vec3::Y),
            projection: ashlar::math::ortho(-1.5, 1.5, -1.0, 1.0, -3.0, 10.0),
            clear: Clear {
                color: Some(MIRROR_CLEAR),
                ..Clear::default()
            },
        };
        let mirror = Reflection {
            mirror: 0,
            plane: Vec4::new(0.0, 0.0, 1.0, -0.5),
            alpha: MIRROR_ALPHA,
            stencil: true,
        };
        let (image, _) = draw_frame(r, &frame, &[&mirror]);
        let expected = to8(over(
            rgb_f(MIRROR),
            MIRROR_ALPHA as f64,
            rgb_f(MIRROR_CLEAR),
        ));
        let (cx, cy) = (W / 2, H / 2);
        assert!(
            diff(rgb_at(&image, cx, cy), expected) <= MIRROR_TOLERANCE,
            "the mirror shows nothing reflected: {:?} vs {expected:?}",
            rgb_at(&image, cx, cy)
        );
    });
}

/// Which technique owns a transparent mirror does not depend on the order techniques are
/// given in: the mirror draws before the opaque objects, so it keeps its polygon.
#[test]
fn technique_order_does_not_change_who_owns_the_mirror() {
    let camera = Camera::new(Vec3::new(0.3, 1.9, 2.6), Vec3::new(0.1, 0.0, 0.0));
    let glassy_floor: Vec<Vertex> = mirror_floor()
        .into_iter()
        .map(|v| Vertex::new(v.position, c8(51, 77, 230, 200)))
        .collect();
    let cube = cuboid(Vec3::splat(-0.2), Vec3::splat(0.2), FACES_A);
    with_renderer(RendererOptions::default(), |r| {
        let frame = camera.frame(
            vec![
                object(&glassy_floor, Mat4::IDENTITY, opaque()),
                object(
                    &cube,
                    Mat4::from_translation(Vec3::new(0.0, 0.4, 0.0)),
                    opaque(),
                ),
            ],
            MIRROR_CLEAR,
        );
        let mirror = floor_mirror(true);
        let peel = DepthPeeling {
            layers: 4,
            early_end: true,
        };
        let (a, _) = draw_frame(r, &frame, &[&mirror, &peel]);
        let (b, _) = draw_frame(r, &frame, &[&peel, &mirror]);
        assert!(a == b, "the order of the techniques changed the image");
    });
}

/// A technique that needs the stencil refuses a target without one instead of drawing as if
/// every stencil test passed.
#[test]
fn stencil_techniques_need_a_stencil_buffer() {
    let camera = Camera::new(Vec3::new(0.3, 1.9, 2.6), Vec3::new(0.1, 0.0, 0.0));
    let floor = mirror_floor();
    with_renderer(RendererOptions::default(), |r| {
        let frame = camera.frame(vec![object(&floor, Mat4::IDENTITY, opaque())], MIRROR_CLEAR);
        let depth_only = r
            .create_target_with(ashlar::render::TargetDesc {
                width: W,
                height: H,
                color_format: ashlar::render::target::COLOR_FORMAT,
                depth_stencil: Some(Some(ash::vk::Format::D32_SFLOAT)),
                sampled: false,
            })
            .expect("depth-only target");
        let shadow = PlanarShadow {
            receiver: 0,
            plane: Vec4::Y,
            light: Vec4::new(0.0, 3.0, 0.0, 1.0),
            color: SHADOW,
            occluders: None,
            stencil: true,
        };
        for (technique, setting) in [
            (&floor_mirror(true) as &dyn Technique, "reflection.stencil"),
            (&shadow, "shadow.stencil"),
        ] {
            let error = render_frame(
                r,
                &depth_only,
                &frame,
                &[technique],
                &mut FrameResources::default(),
            )
            .expect_err("no stencil buffer");
            assert!(error.to_string().contains(setting), "{error}");
        }
        // Without the stencil they draw.
        render_frame(
            r,
            &depth_only,
            &frame,
            &[&floor_mirror(false)],
            &mut FrameResources::default(),
        )
        .expect("no stencil needed");
    });
}

/// An object's own clip plane clips it before the reflection: its mirror image equals that
/// of the object cut on the CPU. With two planes of its own there is no room for the
/// mirror's: an error naming the object.
#[test]
fn reflected_objects_keep_their_own_clip_planes() {
    let camera = Camera::new(Vec3::new(0.3, 1.9, 2.6), Vec3::new(0.1, 0.0, 0.0));
    let floor = mirror_floor();
    let whole = cuboid(
        Vec3::new(-0.4, 0.1, -0.2),
        Vec3::new(0.4, 0.5, 0.2),
        FACES_A,
    );
    let cut = cuboid(Vec3::new(0.0, 0.1, -0.2), Vec3::new(0.4, 0.5, 0.2), FACES_A);
    with_renderer(RendererOptions::default(), |r| {
        // World x >= 0 in the eye coordinates of the plain draw.
        let plane = (camera.view.inverse().transpose() * Vec4::X).to_array();
        let clipped = RasterState {
            clip_planes: [Some(plane), None, None, None, None, None],
            ..opaque()
        };
        fn frame_of<'a>(
            camera: &Camera,
            floor: &'a [Vertex],
            vertices: &'a [Vertex],
            state: RasterState,
        ) -> Frame<'a> {
            camera.frame(
                vec![
                    object(floor, Mat4::IDENTITY, opaque()),
                    object(vertices, Mat4::IDENTITY, state),
                ],
                MIRROR_CLEAR,
            )
        }
        let mirror = floor_mirror(true);
        let (clipped_image, _) =
            draw_frame(r, &frame_of(&camera, &floor, &whole, clipped), &[&mirror]);
        let (cut_image, _) = draw_frame(r, &frame_of(&camera, &floor, &cut, opaque()), &[&mirror]);
        let off_edge = count(|x, y| {
            diff(rgb_at(&clipped_image, x, y), rgb_at(&cut_image, x, y)) > MIRROR_TOLERANCE
                && uniform_3x3(&cut_image, x, y)
        });
        assert_eq!(
            off_edge, 0,
            "clipped and CPU-cut reflections differ off edges"
        );
        let six = RasterState {
            clip_planes: [Some(plane); 6],
            ..opaque()
        };
        let target = r.create_target(W, H).expect("target");
        let error = render_frame(
            r,
            &target,
            &frame_of(&camera, &floor, &whole, six),
            &[&mirror],
            &mut FrameResources::default(),
        )
        .expect_err("seven planes");
        let message = error.to_string();
        assert!(
            message.contains("object[1]") && message.contains("clip plane"),
            "{message}"
        );
    });
}

// ---------------------------------------------------------------------------------------------
// Lit techniques (R3's mirrored lights, R5's unlit shadows, lit transparency)

use ashlar::render::shading::{Light, Material, Shading};

/// A UV sphere of GL_TRIANGLES with analytic normals, counter-clockwise from outside.
fn lit_sphere(center: Vec3, radius: f32, color: [f32; 4]) -> Vec<Vertex> {
    let (slices, stacks) = (24, 12);
    let point = |i: usize, j: usize| {
        let theta = std::f32::consts::TAU * i as f32 / slices as f32;
        let phi = std::f32::consts::PI * j as f32 / stacks as f32;
        let n = Vec3::new(phi.sin() * theta.cos(), phi.cos(), -phi.sin() * theta.sin());
        Vertex::new((center + radius * n).to_array(), color).with_normal(n.to_array())
    };
    let mut out = Vec::new();
    for j in 0..stacks {
        for i in 0..slices {
            let (a, b, c, d) = (
                point(i, j),
                point(i, j + 1),
                point(i + 1, j + 1),
                point(i + 1, j),
            );
            out.extend([a, b, c, a, c, d]);
        }
    }
    out
}

/// `vertices` mirrored in the plane y = 0 on the CPU: positions and normals reflected, each
/// triangle's order reversed so it stays counter-clockwise from outside.
fn mirrored_in_floor(vertices: &[Vertex]) -> Vec<Vertex> {
    let flip = |[x, y, z]: [f32; 3]| [x, -y, z];
    vertices
        .chunks_exact(3)
        .flat_map(|t| [t[0], t[2], t[1]])
        .map(|v| Vertex {
            position: flip(v.position),
            normal: flip(v.normal),
            ..v
        })
        .collect()
}

/// Lit, depth-tested, culled: a shiny material under one positional light at world `light`
/// (set under the camera's view, as glLightfv after gluLookAt).
fn lit_state(camera: &Camera, light: Vec4) -> RasterState {
    let mut shading = Shading {
        lighting: true,
        materials: [Material {
            specular: [0.8, 0.8, 0.8, 1.0],
            shininess: 30.0,
            ..Material::default()
        }; 2],
        ..Shading::default()
    };
    shading.lights[0] = Light {
        enabled: true,
        attenuation: [0.5, 0.2, 0.0],
        ..Light::gl_default(0)
    };
    shading.set_light_position(0, light.to_array(), camera.view);
    RasterState {
        shading,
        ..opaque()
    }
}

/// R3: inside the mirror the reflected sphere is lit by the mirrored light, exactly as a
/// direct render of the sphere mirrored on the CPU under the light mirrored on the CPU; the
/// reflection lit by the unmirrored light would differ.
#[test]
fn the_reflection_is_lit_by_mirrored_lights() {
    let camera = Camera::new(Vec3::new(0.0, 2.2, 3.4), Vec3::new(0.0, -0.3, 0.0));
    let light = Vec4::new(0.8, 1.6, 0.6, 1.0);
    let mirrored_light = Vec4::new(0.8, -1.6, 0.6, 1.0);
    // A large mirror, fully transparent: inside it the picture is the reflection alone.
    let floor = quad(
        [
            Vec3::new(-9.0, 0.0, -9.0),
            Vec3::new(9.0, 0.0, -9.0),
            Vec3::new(9.0, 0.0, 9.0),
            Vec3::new(-9.0, 0.0, 9.0),
        ],
        Vec3::Y,
        MIRROR,
    );
    let sphere = lit_sphere(Vec3::new(0.0, 0.7, 0.0), 0.5, c8(230, 128, 51, 255));
    let reflected = mirrored_in_floor(&sphere);
    let mirror = Reflection {
        mirror: 0,
        plane: Vec4::Y,
        alpha: 0.0,
        stencil: true,
    };
    with_renderer(RendererOptions::default(), |r| {
        let lit = lit_state(&camera, light);
        let frame = camera.frame(
            vec![
                object(&floor, Mat4::IDENTITY, opaque()),
                object(&sphere, Mat4::IDENTITY, lit),
            ],
            BLACK,
        );
        let (image, _) = draw_frame(r, &frame, &[&mirror]);
        let mut direct = |light: Vec4| {
            plain(
                r,
                &camera,
                vec![
                    object(&sphere, Mat4::IDENTITY, lit),
                    object(&reflected, Mat4::IDENTITY, lit_state(&camera, light)),
                ],
                BLACK,
            )
        };
        let expected = direct(mirrored_light);
        let distance = crate::image_diff::distance(&expected, &image, MIRROR_TOLERANCE);
        let reflection_pixels = count(|x, y| {
            let (wx, wy) = (x as f64 + 0.5, y as f64 + 0.5);
            let (origin, direction) = camera.ray(wx, wy);
            // Below the floor's horizon and not black: the reflection's pixels.
            origin.y + direction.y < 0.0 && rgb_at(&expected, x, y) != [0, 0, 0]
        });
        assert!(
            reflection_pixels > 300,
            "{reflection_pixels} reflected pixels"
        );
        assert_eq!(
            distance.outside_edge_band,
            0,
            "{distance:?}: {} vs {}",
            crate::image_diff::save_for_inspection(&image, "lit-mirror", "mirror"),
            crate::image_diff::save_for_inspection(&expected, "lit-mirror", "direct")
        );
        // This test can fail: lit by the real light, the reflection is another picture.
        let unmirrored = direct(light);
        let wrong = crate::image_diff::distance(&unmirrored, &image, MIRROR_TOLERANCE);
        assert!(wrong.outside_edge_band > 100, "{wrong:?}");
    });
}

/// R5: a lit occluder's projected shadow is drawn dark and unlit: the same pixels, of the
/// same colour, as the shadow of the occluder unlit.
#[test]
fn projected_shadows_of_lit_objects_are_unlit() {
    let floor = Receiver::FLOOR;
    let camera = floor.camera();
    let receiver = floor.quad();
    let occluders = edge_cube(&floor);
    with_renderer(RendererOptions::default(), |r| {
        let unlit_frame = camera.frame(shadow_scene(&receiver, &occluders), SHADOW_CLEAR);
        let mut lit_objects = shadow_scene(&receiver, &occluders);
        lit_objects[1].state = lit_state(&camera, POINT_LIGHT);
        let lit_frame = camera.frame(lit_objects, SHADOW_CLEAR);
        let shadow = floor.shadow(POINT_LIGHT, true);
        let (unlit, _) = draw_frame(r, &unlit_frame, &[&shadow]);
        let (lit, _) = draw_frame(r, &lit_frame, &[&shadow]);
        let shadow_colour = shadowed(rgb8(GREY));
        let mut shadow_pixels = 0;
        for (x, y) in pixels() {
            if rgb_at(&unlit, x, y) == shadow_colour {
                shadow_pixels += 1;
                assert_eq!(rgb_at(&lit, x, y), shadow_colour, "shadow pixel ({x}, {y})");
            }
        }
        assert!(shadow_pixels > 100, "{shadow_pixels} shadow pixels");
        // The occluder itself is lit: its pixels differ.
        let differ = count(|x, y| rgb_at(&lit, x, y) != rgb_at(&unlit, x, y));
        assert!(
            differ > 100,
            "the lit occluder looks unlit ({differ} px differ)"
        );
    });
}

impl TransparentScene {
    /// The scene with every surface lit and coloured by its material alone: emission the
    /// surface's colour, diffuse alpha its alpha, no ambient; the vertex colours black. An
    /// unlit draw would show black, a lit one the oracle's colours.
    fn render_lit(&self, r: &mut Renderer, techniques: &[&dyn Technique]) -> RgbaImage {
        let lit = |surface: &Surface, base: RasterState| {
            let [red, green, blue, alpha] = surface.color;
            let material = Material {
                ambient: [0.0, 0.0, 0.0, 1.0],
                diffuse: [0.0, 0.0, 0.0, alpha],
                specular: [0.0, 0.0, 0.0, 1.0],
                emission: [red, green, blue, 1.0],
                ..Material::default()
            };
            let mut shading = Shading {
                lighting: true,
                materials: [material; 2],
                ..Shading::default()
            };
            shading.model.global_ambient = [0.0, 0.0, 0.0, 1.0];
            RasterState { shading, ..base }
        };
        let black = |surface: &Surface| -> Vec<Vertex> {
            surface
                .vertices()
                .into_iter()
                .map(|v| Vertex { color: BLACK, ..v })
                .collect()
        };
        let opaque: Vec<Vec<Vertex>> = self.opaque.iter().map(black).collect();
        let transparent: Vec<Vec<Vertex>> = self.transparent.iter().map(black).collect();
        let opaque_state = RasterState {
            depth_test: true,
            ..RasterState::default()
        };
        let transparent_state = RasterState {
            blend: Some(BlendState::over()),
            ..opaque_state
        };
        let mut objects: Vec<Object<'_>> = self
            .opaque
            .iter()
            .zip(&opaque)
            .map(|(s, v)| object(v, Mat4::IDENTITY, lit(s, opaque_state)))
            .collect();
        objects.extend(
            self.transparent
                .iter()
                .zip(&transparent)
                .map(|(s, v)| object(v, Mat4::IDENTITY, lit(s, transparent_state))),
        );
        draw_frame(
            r,
            &self.camera.frame(objects, TRANSPARENCY_CLEAR),
            techniques,
        )
        .0
    }
}

/// Depth-peeled and sorted lit transparency is lit like the opaque objects: the per-pixel
/// sort of the crossing surfaces, their colours coming from the lighting equation alone.
#[test]
fn lit_transparency_peels_and_sorts_like_the_unlit() {
    let scene = crossing_scene();
    with_renderer(RendererOptions::default(), |r| {
        let peeling = DepthPeeling {
            layers: 4,
            early_end: false,
        };
        let (unlit, _) = scene.render(r, &[&peeling]);
        assert_none(
            &scene.mismatches(&unlit, Order::PerPixel { layers: 4 }, |_| true),
            "unlit depth peeling",
        );
        let image = scene.render_lit(r, &[&peeling]);
        assert_none(
            &scene.mismatches(&image, Order::PerPixel { layers: 4 }, |_| true),
            "lit depth peeling",
        );
        let sorted = scene.render_lit(r, &[&SortedTransparency]);
        let order = scene.object_order();
        assert_none(
            &scene.mismatches(&sorted, Order::Objects(&order), |_| true),
            "lit sorted transparency",
        );
    });
}

/// GL's six clip planes at once, on the native path and on the polygon-mode geometry shader
/// (front faces filled, back faces as lines: a mix only the shader draws), which tests them
/// per fragment: both keep exactly the analytic hexagon.
#[test]
fn six_clip_planes_clip_on_the_native_and_the_polygon_mode_shader_paths() {
    let planes = [
        [1.0, 0.0, 0.0, -20.0],
        [-1.0, 0.0, 0.0, 100.5],
        [0.0, 1.0, 0.0, -12.0],
        [0.0, -1.0, 0.0, 80.0],
        [1.0, 1.0, 0.0, -50.0],
        [-1.0, 1.0, 0.0, 60.0],
    ];
    with_renderer(RendererOptions::default(), |r| {
        let shader = r.device().features().geometry_shader;
        let target = r.create_target(W, H).expect("target");
        let quad = rect(0.0, 0.0, W as f32, H as f32, 0.0, WHITE);
        for through_shader in [false, true] {
            if through_shader && !shader {
                eprintln!("skipped: no geometryShader, so no polygon-mode shader path");
                continue;
            }
            let mut state = RasterState {
                clip_planes: planes.map(Some),
                ..RasterState::default()
            };
            if through_shader {
                state.polygon_mode = ashlar::render::FacePolygonModes {
                    front: ashlar::gpu::state::PolygonMode::Fill,
                    back: ashlar::gpu::state::PolygonMode::Line,
                };
            }
            let image = window_quad(r, &target, &quad, state);
            check_clipped(
                &image,
                &planes,
                &format!("six planes, shader {through_shader}"),
            );
        }
    });
}

/// A fogged projected shadow is fogged where it lies, as GL fogs it with the shadow matrix on
/// GL_MODELVIEW: on the receiver, the shadow's fragment (its colour fogged by the floor
/// point's depth) blended over the fogged receiver, per pixel; fogging at the occluder's
/// depth instead is rejected.
#[test]
fn fogged_shadows_are_fogged_where_they_lie() {
    let floor = Receiver::FLOOR;
    let camera = floor.camera();
    let receiver = floor.quad();
    let occluders = edge_cube(&floor);
    let fog = ashlar::render::shading::Fog {
        mode: ashlar::render::shading::FogMode::Linear,
        color: [0.9, 0.6, 0.3, 1.0],
        start: 1.0,
        end: 6.0,
        ..ashlar::render::shading::Fog::default()
    };
    let fogged = |state: RasterState| RasterState {
        shading: Shading {
            fog_enabled: true,
            fog,
            ..state.shading
        },
        ..state
    };
    with_renderer(RendererOptions::default(), |r| {
        let shadow = floor.shadow(POINT_LIGHT, true);
        let plain_frame = camera.frame(shadow_scene(&receiver, &occluders), SHADOW_CLEAR);
        let (plain, _) = draw_frame(r, &plain_frame, &[&shadow]);
        let mut objects = shadow_scene(&receiver, &occluders);
        for object in &mut objects {
            object.state = fogged(object.state);
        }
        let (image, _) = draw_frame(r, &camera.frame(objects, SHADOW_CLEAR), &[&shadow]);
        let fog_rgb = rgb_f(fog.color);
        let (mut checked, mut wrong) = (0, Vec::new());
        for (x, y) in pixels() {
            // The shadow's pixels: darkened grey in the unfogged frame, away from its edges.
            let shadow_pixel = shadowed(rgb8(GREY));
            let all_shadow = (x.saturating_sub(1)..=(x + 1).min(W - 1)).all(|i| {
                (y.saturating_sub(1)..=(y + 1).min(H - 1))
                    .all(|j| rgb_at(&plain, i, j) == shadow_pixel)
            });
            if !all_shadow {
                continue;
            }
            // The floor point under the pixel centre and its eye depth.
            let (origin, direction) = camera.ray(x as f64 + 0.5, y as f64 + 0.5);
            let t = -origin.y / direction.y;
            let point = origin + t * direction;
            let eye = camera.view.as_dmat4().transform_point3(point);
            let f = ((f64::from(fog.end) - eye.z.abs()) / f64::from(fog.end - fog.start))
                .clamp(0.0, 1.0);
            let fog_mix = |c: DVec3| c * f + fog_rgb * (1.0 - f);
            let expected = over(
                fog_mix(rgb_f(SHADOW)),
                f64::from(SHADOW[3]),
                fog_mix(rgb_f(GREY)),
            );
            checked += 1;
            let got = rgb_at(&image, x, y);
            if diff(got, to8(expected)) > 2 {
                wrong.push((x, y, got, to8(expected)));
            }
        }
        assert!(checked > 100, "{checked} shadow pixels checked");
        assert!(
            wrong.is_empty(),
            "{} of {checked} differ, first {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(5)]
        );
    });
}
