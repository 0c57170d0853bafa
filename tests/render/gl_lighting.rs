//! Issue 14, GL side: GlContext's lighting and fog calls (glLight, glLightModel, glMaterial,
//! glColorMaterial, glFog, glEnable of their capabilities) and the normal, fog coordinate and
//! texture coordinates through every data path.
//!
//! - One lit object through every data path (immediate mode, client arrays of every draw
//!   call, interleaved arrays with normals, buffer objects, display lists called both ways)
//!   renders one image, exactly; dropping the normals changes it (the test can fail).
//! - Flat quads lit by a directional and by a positional light, and fogged through the fog
//!   coordinate, against GL's lighting equation (GL 2.1 §2.14.1) and fog factor (§3.10)
//!   evaluated in f64 at pixel centres whose eye position is known exactly.
//! - Lighting calls recorded in display lists take the call-time modelview; glMaterial
//!   between glBegin and glEnd changes the following vertices, also inside a primitive; lists
//!   that light replay lit however they are called.

use crate::common;

use std::ops::Range;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::ShadeModel;
use ashlar::gpu::Vertex;
use ashlar::render::shading::{
    ColorMaterialMode, Faces, FogCoord, FogMode, FogParam, Hint, LightModelParam, LightParam,
    MaterialParam,
};
use ashlar::render::{
    BufferDraw, BufferKind, BufferSource, Capability, Clear, ClientArray, ComponentType,
    DisplayLists, Elements, GlContext, IndexSize, InterleavedFormat, ListMode, Pass, Renderer,
    Target, UsageHint, VertexArrays,
};
use common::*;
use glam::{DVec3, Mat4, Vec3};

// ---------------------------------------------------------------------------------------
// The oracle: GL's lighting equation for one light, in f64, written from GL 2.1 §2.14.1.
// ---------------------------------------------------------------------------------------

/// One light in eye coordinates.
#[derive(Clone, Copy)]
struct OracleLight {
    /// Homogeneous eye-space position (w = 0: directional, towards the light).
    position: [f64; 4],
    ambient: [f64; 3],
    diffuse: [f64; 3],
    specular: [f64; 3],
    /// Constant, linear, quadratic.
    attenuation: [f64; 3],
}

#[derive(Clone, Copy)]
struct OracleMaterial {
    emission: [f64; 3],
    ambient: [f64; 3],
    diffuse: [f64; 3],
    specular: [f64; 3],
    shininess: f64,
}

/// GL's primary colour at eye-space point `p` with unit normal `n` (no spot light, one light,
/// single-colour model): e + a_m a_s + att (a_m a_l + (n·l) d_m d_l + f (n·h)^s s_m s_l),
/// clamped to [0, 1] per channel.
fn gl_lit(
    p: DVec3,
    n: DVec3,
    light: &OracleLight,
    m: &OracleMaterial,
    global_ambient: [f64; 3],
    local_viewer: bool,
) -> [f64; 3] {
    let [x, y, z, w] = light.position;
    let (l, attenuation) = if w == 0.0 {
        (DVec3::new(x, y, z).normalize(), 1.0)
    } else {
        let to_light = DVec3::new(x, y, z) / w - p;
        let d = to_light.length();
        let [k0, k1, k2] = light.attenuation;
        (to_light / d, 1.0 / (k0 + k1 * d + k2 * d * d))
    };
    let v = if local_viewer {
        (-p).normalize()
    } else {
        DVec3::Z
    };
    let n_dot_l = n.dot(l);
    let h = (l + v).normalize();
    let specular = if n_dot_l > 0.0 {
        let t = n.dot(h).max(0.0);
        if m.shininess == 0.0 {
            1.0
        } else {
            t.powf(m.shininess)
        }
    } else {
        0.0
    };
    std::array::from_fn(|c| {
        let term = m.ambient[c] * light.ambient[c]
            + n_dot_l.max(0.0) * m.diffuse[c] * light.diffuse[c]
            + specular * m.specular[c] * light.specular[c];
        (m.emission[c] + m.ambient[c] * global_ambient[c] + attenuation * term).clamp(0.0, 1.0)
    })
}

/// GL's initial global ambient (GL_LIGHT_MODEL_AMBIENT).
const GL_GLOBAL_AMBIENT: [f64; 3] = [0.2, 0.2, 0.2];

fn rgb4(c: [f64; 3]) -> [f32; 4] {
    [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]
}

/// Sets GL_LIGHT0's colours and attenuation and enables lighting with it.
fn set_light_colors(gl: &mut GlContext, light: &OracleLight) {
    gl.light(0, LightParam::Ambient(rgb4(light.ambient)))
        .expect("ambient");
    gl.light(0, LightParam::Diffuse(rgb4(light.diffuse)))
        .expect("diffuse");
    gl.light(0, LightParam::Specular(rgb4(light.specular)))
        .expect("specular");
    let [k0, k1, k2] = light.attenuation.map(|k| k as f32);
    gl.light(0, LightParam::ConstantAttenuation(k0))
        .expect("k0");
    gl.light(0, LightParam::LinearAttenuation(k1)).expect("k1");
    gl.light(0, LightParam::QuadraticAttenuation(k2))
        .expect("k2");
    gl.enable(Capability::Light(0)).expect("light 0");
    gl.enable(Capability::Lighting).expect("lighting");
}

fn set_material(gl: &mut GlContext, m: &OracleMaterial) {
    let faces = Faces::FrontAndBack;
    for param in [
        MaterialParam::Emission(rgb4(m.emission)),
        MaterialParam::Ambient(rgb4(m.ambient)),
        MaterialParam::Diffuse(rgb4(m.diffuse)),
        MaterialParam::Specular(rgb4(m.specular)),
        MaterialParam::Shininess(m.shininess as f32),
    ] {
        gl.material(faces, param).expect("material");
    }
}

/// Largest per-channel difference between a pixel and an expected colour, in 8-bit steps.
fn channel_error(pixel: [u8; 4], expected: [f64; 3]) -> u8 {
    (0..3)
        .map(|c| pixel[c].abs_diff(unorm8(expected[c] as f32)))
        .max()
        .unwrap_or(0)
}

/// Pixels where two images differ.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
}

/// Compiles (GL_COMPILE) what `body` calls on `gl` into a new list and returns its name.
fn compile_list(
    r: &mut Renderer,
    lists: &mut DisplayLists,
    gl: &mut GlContext,
    body: impl FnOnce(&mut GlContext),
) -> u32 {
    let name = lists.gen_lists(1);
    gl.new_list(name, ListMode::Compile).expect("new list");
    body(gl);
    gl.end_list(r, lists).expect("compile");
    name
}

// ---------------------------------------------------------------------------------------
// One lit sphere through every data path.
// ---------------------------------------------------------------------------------------

const SIZE: u32 = 64;

/// A latitude-longitude sphere of radius 1: unit normals, counter-clockwise outward triangles
/// (degenerate ones at the poles left out), and the index range of each stack.
struct Sphere {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
    stacks: Vec<Range<usize>>,
}

fn sphere() -> Sphere {
    const SLICES: u32 = 20;
    const STACKS: u32 = 12;
    let mut positions = Vec::new();
    for i in 0..=STACKS {
        let theta = std::f32::consts::PI * i as f32 / STACKS as f32;
        for j in 0..=SLICES {
            let phi = std::f32::consts::TAU * j as f32 / SLICES as f32;
            positions.push([
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ]);
        }
    }
    let mut indices = Vec::new();
    let mut stacks = Vec::new();
    for i in 0..STACKS {
        let start = indices.len();
        for j in 0..SLICES {
            let a = i * (SLICES + 1) + j;
            let b = a + SLICES + 1;
            for [p, q, s] in [[a, b, b + 1], [a, b + 1, a + 1]] {
                let [pp, pq, ps] = [p, q, s].map(|k| Vec3::from(positions[k as usize]));
                let cross = (pq - pp).cross(ps - pp);
                if cross.length() < 1e-6 {
                    continue; // a pole's degenerate triangle
                }
                // Outward: counter-clockwise seen from outside.
                if cross.dot(pp + pq + ps) > 0.0 {
                    indices.extend([p, q, s]);
                } else {
                    indices.extend([p, s, q]);
                }
            }
        }
        stacks.push(start..indices.len());
    }
    Sphere {
        normals: positions.clone(),
        positions,
        indices,
        stacks,
    }
}

/// The sphere's colour, k/255 per channel so that byte colour arrays carry it exactly.
const SPHERE_COLOR: [f32; 4] = [204.0 / 255.0, 77.0 / 255.0, 51.0 / 255.0, 1.0];

fn view() -> Mat4 {
    Mat4::from_translation(Vec3::new(0.0, 0.0, -4.0))
}

fn model() -> Mat4 {
    Mat4::from_rotation_y(0.5) * Mat4::from_rotation_x(0.3)
}

/// The scene's lighting, set while the modelview is the view (the light is placed in world
/// coordinates), then the model matrix: a positional, attenuated light, a local viewer, a
/// shiny material whose ambient and diffuse colours follow the current colour. Everything is
/// GL calls, so a display list can record it.
fn light_the_scene(gl: &mut GlContext) {
    gl.light(0, LightParam::Position([2.0, 2.5, 3.0, 1.0]))
        .expect("position");
    gl.light(0, LightParam::Ambient([0.1, 0.1, 0.15, 1.0]))
        .expect("ambient");
    gl.light(0, LightParam::Specular([1.0; 4]))
        .expect("specular");
    gl.light(0, LightParam::LinearAttenuation(0.05))
        .expect("attenuation");
    gl.light_model(LightModelParam::LocalViewer(true))
        .expect("local viewer");
    gl.material(Faces::FrontAndBack, MaterialParam::Specular([0.8; 4]))
        .expect("specular");
    gl.material(Faces::FrontAndBack, MaterialParam::Shininess(40.0))
        .expect("shininess");
    gl.color_material(Faces::FrontAndBack, ColorMaterialMode::AmbientAndDiffuse)
        .expect("color material");
    gl.enable(Capability::ColorMaterial)
        .expect("color material");
    gl.enable(Capability::Light(0)).expect("light 0");
    gl.enable(Capability::Lighting).expect("lighting");
    let [r, g, b, a] = SPHERE_COLOR;
    gl.color4(r, g, b, a);
    gl.mult_matrix(model()).expect("model");
}

/// The sphere in immediate mode, one glNormal per vertex.
fn immediate_sphere(gl: &mut GlContext, s: &Sphere) {
    gl.begin(Primitive::Triangles).expect("begin");
    for &i in &s.indices {
        let ([x, y, z], [nx, ny, nz]) = (s.positions[i as usize], s.normals[i as usize]);
        gl.normal3(nx, ny, nz);
        gl.vertex3(x, y, z);
    }
}

/// A frame of the sphere scene: perspective projection, the view on the modelview, depth
/// test, black clear.
fn sphere_frame(
    r: &mut Renderer,
    target: &Target,
    body: impl FnOnce(&mut GlContext, &mut Pass<'_>),
) -> image::RgbaImage {
    let mut gl = GlContext::new();
    gl.projection
        .load(ashlar::math::perspective(40.0, 1.0, 1.0, 10.0));
    gl.modelview.load(view());
    gl.state.depth_test = true;
    {
        let clear = Clear {
            color: Some(BLACK),
            depth: Some(1.0),
            ..Clear::default()
        };
        let mut pass = r.begin_pass(target, &clear).expect("pass");
        body(&mut gl, &mut pass);
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

fn flatten<const N: usize>(items: impl IntoIterator<Item = [f32; N]>) -> Vec<f32> {
    items.into_iter().flatten().collect()
}

/// The sphere's vertices in one glInterleavedArrays block of `format` (texture coordinates
/// 0.5, the sphere colour, a homogeneous w = 2 for V4F with the position scaled to match).
fn interleaved_block(format: InterleavedFormat, s: &Sphere) -> Vec<f32> {
    use InterleavedFormat as F;
    let mut out = Vec::new();
    for (p, n) in s.positions.iter().zip(&s.normals) {
        match format {
            F::T2fN3fV3f | F::T2fC4fN3fV3f => out.extend([0.5, 0.5]),
            F::T4fC4fN3fV4f => out.extend([0.5, 0.5, 0.0, 1.0]),
            _ => {}
        }
        if matches!(format, F::C4fN3fV3f | F::T2fC4fN3fV3f | F::T4fC4fN3fV4f) {
            out.extend(SPHERE_COLOR);
        }
        out.extend(n);
        if format == F::T4fC4fN3fV4f {
            // Scaling by 2 and dividing by w = 2 are exact in binary floating point.
            out.extend(p.map(|c| 2.0 * c));
            out.push(2.0);
        } else {
            out.extend(p);
        }
    }
    out
}

/// "The same lit object through every data path renders one image": a sphere with per-vertex
/// normals under a positional light with a shiny, colour-tracking material, drawn through
/// immediate mode, every client-array draw (float and double normals, byte colours),
/// glInterleavedArrays' five formats with normals, buffer objects and display lists (called
/// into the primary and "replayed"; the lit list falls back to the primary), with the
/// lighting set by GL calls directly or recorded in the list. All images are identical: every
/// path hands the shaders the same vertices, so nothing differs but the data path.
#[test]
fn lit_sphere_renders_one_image_through_every_data_path() {
    gpu(|r| {
        let target = r.create_target(SIZE, SIZE).expect("target");
        let s = sphere();
        let reference = sphere_frame(r, &target, |gl, pass| {
            light_the_scene(gl);
            immediate_sphere(gl, &s);
            gl.end(pass).expect("end");
        });

        let positions = flatten(s.positions.iter().copied());
        let normals = flatten(s.normals.iter().copied());
        let normals_f64: Vec<f64> = normals.iter().map(|&c| f64::from(c)).collect();
        let expand = |items: &[[f32; 3]]| flatten(s.indices.iter().map(|&i| items[i as usize]));
        let (expanded_positions, expanded_normals) = (expand(&s.positions), expand(&s.normals));
        let byte_colors: Vec<u8> = s
            .positions
            .iter()
            .flat_map(|_| SPHERE_COLOR.map(unorm8))
            .collect();
        let indexed = VertexArrays {
            position: Some(ClientArray::f32(&positions, 3)),
            normal: Some(ClientArray::f32(&normals, 3)),
            ..Default::default()
        };
        let expanded = VertexArrays {
            position: Some(ClientArray::f32(&expanded_positions, 3)),
            normal: Some(ClientArray::f32(&expanded_normals, 3)),
            ..Default::default()
        };
        let count = s.indices.len();
        let short_indices: Vec<u16> = s.indices.iter().map(|&i| i as u16).collect();
        let last = s.positions.len() as u32 - 1;

        let mut images: Vec<(String, image::RgbaImage)> = Vec::new();
        type Body<'a> = Box<dyn FnOnce(&mut GlContext, &mut Pass<'_>) + 'a>;
        let array_paths: Vec<(&str, Body)> = vec![
            (
                "draw_arrays",
                Box::new(|gl, pass| {
                    gl.draw_arrays(pass, Primitive::Triangles, &expanded, 0, count)
                        .expect("draw_arrays")
                }),
            ),
            (
                "draw_arrays, double normals, byte colours",
                Box::new(|gl, pass| {
                    let arrays = VertexArrays {
                        normal: Some(ClientArray::f64(&normals_f64, 3)),
                        color: Some(ClientArray::of(&byte_colors, 4, ComponentType::U8Norm)),
                        ..indexed
                    };
                    let elements = Elements::U32(&s.indices);
                    gl.draw_elements(pass, Primitive::Triangles, &arrays, elements)
                        .expect("draw_elements")
                }),
            ),
            (
                "draw_elements u32",
                Box::new(|gl, pass| {
                    let elements = Elements::U32(&s.indices);
                    gl.draw_elements(pass, Primitive::Triangles, &indexed, elements)
                        .expect("draw_elements")
                }),
            ),
            (
                "draw_range_elements u16",
                Box::new(|gl, pass| {
                    let elements = Elements::U16(&short_indices);
                    gl.draw_range_elements(pass, Primitive::Triangles, &indexed, 0, last, elements)
                        .expect("draw_range_elements")
                }),
            ),
            (
                "multi_draw_arrays",
                Box::new(|gl, pass| {
                    let ranges: Vec<(u32, u32)> = s
                        .stacks
                        .iter()
                        .map(|r| (r.start as u32, r.len() as u32))
                        .collect();
                    gl.multi_draw_arrays(pass, Primitive::Triangles, &expanded, &ranges)
                        .expect("multi_draw_arrays")
                }),
            ),
            (
                "multi_draw_elements",
                Box::new(|gl, pass| {
                    let lists: Vec<Elements> = s
                        .stacks
                        .iter()
                        .map(|r| Elements::U32(&s.indices[r.clone()]))
                        .collect();
                    gl.multi_draw_elements(pass, Primitive::Triangles, &indexed, &lists)
                        .expect("multi_draw_elements")
                }),
            ),
        ];
        for (name, body) in array_paths {
            let image = sphere_frame(r, &target, |gl, pass| {
                light_the_scene(gl);
                body(gl, pass);
            });
            images.push((name.into(), image));
        }
        for format in [
            InterleavedFormat::N3fV3f,
            InterleavedFormat::C4fN3fV3f,
            InterleavedFormat::T2fN3fV3f,
            InterleavedFormat::T2fC4fN3fV3f,
            InterleavedFormat::T4fC4fN3fV4f,
        ] {
            let block = interleaved_block(format, &s);
            let image = sphere_frame(r, &target, |gl, pass| {
                light_the_scene(gl);
                let arrays = VertexArrays::interleaved(format, 0, bytemuck::cast_slice(&block));
                gl.draw_elements(
                    pass,
                    Primitive::Triangles,
                    &arrays,
                    Elements::U32(&s.indices),
                )
                .expect("interleaved");
            });
            images.push((format!("interleaved {format:?}"), image));
        }

        // Buffer objects holding gpu::Vertex with their normals.
        let vertices: Vec<Vertex> = s
            .positions
            .iter()
            .zip(&s.normals)
            .map(|(&p, &n)| Vertex::new(p, SPHERE_COLOR).with_normal(n))
            .collect();
        let vbo = r
            .create_buffer(
                "sphere",
                BufferKind::Vertices,
                UsageHint::Static,
                bytemuck::cast_slice(&vertices),
            )
            .expect("vbo");
        let ibo = r
            .create_buffer(
                "sphere indices",
                BufferKind::Indices,
                UsageHint::Static,
                bytemuck::cast_slice(&s.indices),
            )
            .expect("ibo");
        let image = sphere_frame(r, &target, |gl, pass| {
            light_the_scene(gl);
            let (modelview, projection) = gl.matrices();
            pass.draw_buffers(&BufferDraw {
                primitive: Primitive::Triangles,
                vertices: &vbo,
                source: BufferSource::Elements {
                    indices: &ibo,
                    size: IndexSize::U32,
                    first: 0,
                    count: count as u32,
                },
                modelview,
                projection,
                state: &gl.state,
            })
            .expect("draw_buffers");
        });
        images.push(("buffer objects".into(), image));

        // Display lists: the geometry alone, and the lighting calls with the geometry.
        let mut lists = DisplayLists::default();
        let mut compiler = GlContext::new();
        let geometry = compile_list(r, &mut lists, &mut compiler, |gl| {
            immediate_sphere(gl, &s);
            gl.end_recorded().expect("end");
        });
        let lit_geometry = compile_list(r, &mut lists, &mut compiler, |gl| {
            light_the_scene(gl);
            immediate_sphere(gl, &s);
            gl.end_recorded().expect("end");
        });
        assert!(
            !compiler.is_enabled(Capability::Lighting),
            "GL_COMPILE executed a recorded glEnable(GL_LIGHTING)"
        );
        for replayed in [false, true] {
            for (name, setup_in_list) in [(geometry, false), (lit_geometry, true)] {
                lists.begin_frame(r).expect("begin frame");
                let image = sphere_frame(r, &target, |gl, pass| {
                    if !setup_in_list {
                        light_the_scene(gl);
                    }
                    call_list(gl, pass, &mut lists, name, replayed);
                });
                let how = if replayed {
                    "call_list_replayed"
                } else {
                    "call_list"
                };
                let what = if setup_in_list {
                    "lighting in the list"
                } else {
                    "geometry"
                };
                images.push((format!("display list ({what}), {how}"), image));
            }
        }

        for (name, image) in &images {
            assert_eq!(
                differing(&reference, image),
                0,
                "{name} differs from immediate mode"
            );
        }

        // The image is lit: without lighting the sphere would be one flat colour.
        let unlit = sphere_frame(r, &target, |gl, pass| {
            let [r, g, b, a] = SPHERE_COLOR;
            gl.color4(r, g, b, a);
            gl.mult_matrix(model()).expect("model");
            immediate_sphere(gl, &s);
            gl.end(pass).expect("end");
        });
        let covered = unlit.pixels().filter(|p| p.0 != [0, 0, 0, 255]).count();
        assert!(covered > 1000, "the sphere covers {covered} pixels");
        let shades: std::collections::BTreeSet<[u8; 4]> = reference.pixels().map(|p| p.0).collect();
        assert!(shades.len() > 100, "only {} shades: not lit", shades.len());
        // This test can fail: the same arrays without the normal array light every vertex
        // with the current normal (0, 0, 1) (GL's rule), a different image.
        let without_normals = sphere_frame(r, &target, |gl, pass| {
            light_the_scene(gl);
            let arrays = VertexArrays {
                normal: None,
                ..indexed
            };
            gl.draw_elements(
                pass,
                Primitive::Triangles,
                &arrays,
                Elements::U32(&s.indices),
            )
            .expect("draw_elements");
        });
        assert!(
            differing(&reference, &without_normals) > covered / 2,
            "normals make no difference"
        );
        lists.delete_lists(geometry, 1);
        lists.delete_lists(lit_geometry, 1);
        r.finish().expect("finish");
    });
}

// ---------------------------------------------------------------------------------------
// Lit and fogged quads against GL's equations.
// ---------------------------------------------------------------------------------------

const W: u32 = 48;
const H: u32 = 40;
/// The quads' window rectangle [4, W − 4] × [4, H − 4]: every pixel centre inside is
/// covered, none outside.
const QUAD: [f32; 4] = [4.0, 4.0, (W - 4) as f32, (H - 4) as f32];

fn inside_quad(x: u32, y: u32) -> bool {
    let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
    cx > QUAD[0] && cx < QUAD[2] && cy > QUAD[1] && cy < QUAD[3]
}

/// A frame with `projection` and an identity modelview, black clear.
fn quad_frame(
    r: &mut Renderer,
    target: &Target,
    projection: Mat4,
    body: impl FnOnce(&mut GlContext, &mut Pass<'_>),
) -> image::RgbaImage {
    let mut gl = GlContext::new();
    gl.projection.load(projection);
    {
        let clear = Clear {
            color: Some(BLACK),
            ..Clear::default()
        };
        let mut pass = r.begin_pass(target, &clear).expect("pass");
        body(&mut gl, &mut pass);
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

/// The quad as two GL_TRIANGLES, (0, 1, 2) and (0, 2, 3) counter-clockwise, at eye z `z`.
fn quad_corners(z: f32) -> [[f32; 3]; 6] {
    let [x0, y0, x1, y1] = QUAD;
    [
        [x0, y0, z],
        [x1, y0, z],
        [x1, y1, z],
        [x0, y0, z],
        [x1, y1, z],
        [x0, y1, z],
    ]
}

/// glBegin(GL_TRIANGLES) and the quad's six vertices at z = 0 (glEnd is the caller's).
fn quad_batch(gl: &mut GlContext) {
    gl.begin(Primitive::Triangles).expect("begin");
    for [x, y, z] in quad_corners(0.0) {
        gl.vertex3(x, y, z);
    }
}

/// Checks every pixel: inside the quad within `tolerance` 8-bit steps of `expected(x, y)`
/// (pixel centre in window coordinates), outside the clear colour.
fn check_quad(
    image: &image::RgbaImage,
    tolerance: u8,
    what: &str,
    expected: impl Fn(f64, f64) -> [f64; 3],
) {
    let mut worst = 0;
    for y in 0..H {
        for x in 0..W {
            let pixel = gl_pixel(image, x, y);
            if inside_quad(x, y) {
                let want = expected(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let error = channel_error(pixel, want);
                worst = worst.max(error);
                assert!(
                    error <= tolerance,
                    "{what}: pixel ({x}, {y}) is {pixel:?}, GL's equation gives {want:?}"
                );
            } else {
                assert_eq!(pixel, [0, 0, 0, 255], "{what}: ({x}, {y}) outside the quad");
            }
        }
    }
    eprintln!("{what}: worst channel error {worst}");
}

const QUAD_MATERIAL: OracleMaterial = OracleMaterial {
    emission: [0.05, 0.1, 0.0],
    ambient: [0.3, 0.2, 0.1],
    diffuse: [0.5, 0.6, 0.7],
    specular: [0.4, 0.4, 0.3],
    shininess: 10.0,
};

/// A flat quad facing the eye (current normal (0, 0, 1)) under a directional light placed by
/// glLight(GL_POSITION, (0, 0, 1, 0)) while the modelview turns 60° about y: GL stores the
/// direction (sin 60°, 0, cos 60°) in eye space, so n·l = 1/2 and n·h = cos 30° at every
/// vertex and fragment, and the colour is GL's equation evaluated once. Smooth, flat and
/// per-fragment (phong) shading all give it. Tolerance: 1 step of 8 bits, for the shaders'
/// f32 arithmetic and pow() against the f64 oracle; a wrong light direction (the position not
/// transformed at the call) is rejected.
#[test]
fn directional_light_on_a_flat_quad_matches_gls_equation() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let light = OracleLight {
            position: [60f64.to_radians().sin(), 0.0, 60f64.to_radians().cos(), 0.0],
            ambient: [0.1, 0.1, 0.1],
            diffuse: [0.9, 0.8, 0.7],
            specular: [1.0, 1.0, 1.0],
            attenuation: [1.0, 0.0, 0.0],
        };
        let expected = gl_lit(
            DVec3::ZERO,
            DVec3::Z,
            &light,
            &QUAD_MATERIAL,
            GL_GLOBAL_AMBIENT,
            false,
        );
        // The test can fail: the untransformed direction (0, 0, 1) gives another colour.
        let untransformed = OracleLight {
            position: [0.0, 0.0, 1.0, 0.0],
            ..light
        };
        let wrong = gl_lit(
            DVec3::ZERO,
            DVec3::Z,
            &untransformed,
            &QUAD_MATERIAL,
            GL_GLOBAL_AMBIENT,
            false,
        );
        let expected_bytes = expected.map(|c| unorm8(c as f32));
        assert!(
            channel_error(
                [expected_bytes[0], expected_bytes[1], expected_bytes[2], 255],
                wrong
            ) > 1,
            "the oracle cannot tell the directions apart"
        );
        for shade_model in [ShadeModel::Smooth, ShadeModel::Flat, ShadeModel::Phong] {
            let image = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                gl.state.shade_model = shade_model;
                set_light_colors(gl, &light);
                set_material(gl, &QUAD_MATERIAL);
                gl.rotate(60.0, 0.0, 1.0, 0.0).expect("rotate");
                gl.light(0, LightParam::Position([0.0, 0.0, 1.0, 0.0]))
                    .expect("position");
                gl.load_identity().expect("identity");
                gl.normal3(0.0, 0.0, 1.0);
                quad_batch(gl);
                gl.end(pass).expect("end");
            });
            check_quad(&image, 1, &format!("{shade_model:?}"), |_, _| expected);
        }
    });
}

/// A positional, attenuated light and a local viewer over a quad at eye z = −50 (glOrtho
/// with near 1, far 100: eye (x, y) = window (x, y)). The light is placed by glLight(GL_POSITION,
/// (0, 0, 0, 1)) under a translation, so GL stores the translation's offset as its eye
/// position. Per-fragment lighting (the phong shade model) is GL's equation at each pixel
/// centre; GL's smooth shading lights the four corners and interpolates linearly (the
/// oracle interpolates the corner colours barycentrically in the triangle holding the
/// centre). Tolerance: 1 step of 8 bits (f32 shading and interpolation against f64).
#[test]
fn positional_light_matches_gls_equation_at_pixel_centres() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let z = -50.0;
        let light_at = [0.3 * f64::from(W), 0.7 * f64::from(H), -20.0];
        let light = OracleLight {
            position: [light_at[0], light_at[1], light_at[2], 1.0],
            ambient: [0.05, 0.05, 0.05],
            diffuse: [0.8, 0.7, 0.6],
            specular: [0.9, 0.9, 0.9],
            attenuation: [0.6, 0.01, 0.0002],
        };
        let material = OracleMaterial {
            shininess: 24.0,
            ..QUAD_MATERIAL
        };
        let lit_at = |x: f64, y: f64| {
            gl_lit(
                DVec3::new(x, y, f64::from(z)),
                DVec3::Z,
                &light,
                &material,
                GL_GLOBAL_AMBIENT,
                true,
            )
        };
        let corners = quad_corners(z);
        let corner_colors: Vec<[f64; 3]> = corners
            .iter()
            .map(|c| lit_at(f64::from(c[0]), f64::from(c[1])))
            .collect();
        // GL's smooth shading: the barycentric mix of the lit corners of the triangle that
        // holds (x, y).
        let interpolated = |x: f64, y: f64| {
            for t in 0..2 {
                let [a, b, c] = [0, 1, 2].map(|k| {
                    let p = corners[3 * t + k];
                    (f64::from(p[0]), f64::from(p[1]))
                });
                let area = (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1);
                let wa = ((b.0 - x) * (c.1 - y) - (c.0 - x) * (b.1 - y)) / area;
                let wb = ((c.0 - x) * (a.1 - y) - (a.0 - x) * (c.1 - y)) / area;
                let wc = 1.0 - wa - wb;
                if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
                    let colors = &corner_colors[3 * t..3 * t + 3];
                    return std::array::from_fn(|ch| {
                        wa * colors[0][ch] + wb * colors[1][ch] + wc * colors[2][ch]
                    });
                }
            }
            unreachable!("({x}, {y}) is inside the quad")
        };
        let projection = ashlar::math::ortho(0.0, W as f32, 0.0, H as f32, 1.0, 100.0);
        for shade_model in [ShadeModel::Smooth, ShadeModel::Phong] {
            let image = quad_frame(r, &target, projection, |gl, pass| {
                gl.state.shade_model = shade_model;
                set_light_colors(gl, &light);
                set_material(gl, &material);
                gl.light_model(LightModelParam::LocalViewer(true))
                    .expect("local viewer");
                gl.push_matrix().expect("push");
                let [lx, ly, lz] = light_at.map(|c| c as f32);
                gl.translate(lx, ly, lz).expect("translate");
                gl.light(0, LightParam::Position([0.0, 0.0, 0.0, 1.0]))
                    .expect("position");
                gl.pop_matrix().expect("pop");
                gl.normal3(0.0, 0.0, 1.0);
                gl.begin(Primitive::Triangles).expect("begin");
                for [x, y, z] in corners {
                    gl.vertex3(x, y, z);
                }
                gl.end(pass).expect("end");
            });
            match shade_model {
                ShadeModel::Phong => check_quad(&image, 1, "per fragment", lit_at),
                _ => check_quad(&image, 1, "per vertex, interpolated", interpolated),
            }
        }
        // The test can fail: per-vertex and per-fragment lighting differ by more than the
        // tolerance somewhere on this quad (the highlight), so each check could catch the
        // other's image.
        let largest = (0..H)
            .flat_map(|y| (0..W).map(move |x| (x, y)))
            .filter(|&(x, y)| inside_quad(x, y))
            .map(|(x, y)| {
                let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let a = lit_at(cx, cy);
                let b = interpolated(cx, cy);
                (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(
            largest > 3.0 / 255.0,
            "per-vertex ≈ per-fragment: {largest}"
        );
    });
}

/// Linear fog on an unlit quad whose fog coordinate (GL_FOG_COORD_SRC = GL_FOG_COORD) runs
/// from 0 at the left edge to 8 at the right: f = (end − c) / (end − start) is linear in c,
/// so per-vertex (GL_FASTEST) and per-fragment fog agree, and the colour at a pixel centre is
/// f C + (1 − f) C_fog with c interpolated linearly in x. The coordinates come from
/// glFogCoord in immediate mode, from float and double fog-coordinate arrays, and (constant
/// across the quad) from the current fog coordinate of a draw without a fog array. Tolerance:
/// 1 step of 8 bits.
#[test]
fn fog_coordinates_reach_gls_fog_factor_through_every_source() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let color = [0.9, 0.8, 0.1];
        let fog_color = [0.2, 0.4, 0.6];
        let (start, end) = (0.0, 10.0);
        let fogged = |c: f64| -> [f64; 3] {
            let f = ((end - c) / (end - start)).clamp(0.0, 1.0);
            std::array::from_fn(|ch| f * color[ch] + (1.0 - f) * fog_color[ch])
        };
        let ramp = |x: f64| 8.0 * (x - f64::from(QUAD[0])) / f64::from(QUAD[2] - QUAD[0]);
        let corners = quad_corners(0.0);
        let coords: Vec<f32> = corners
            .iter()
            .map(|p| ramp(f64::from(p[0])) as f32)
            .collect();
        let coords_f64: Vec<f64> = coords.iter().map(|&c| f64::from(c)).collect();
        let positions = flatten(corners);
        let set_fog = |gl: &mut GlContext, hint: Hint| {
            gl.enable(Capability::Fog).expect("fog");
            gl.fog(FogParam::Mode(FogMode::Linear)).expect("mode");
            gl.fog(FogParam::Start(start as f32)).expect("start");
            gl.fog(FogParam::End(end as f32)).expect("end");
            gl.fog(FogParam::Color(rgb4(fog_color))).expect("colour");
            gl.fog(FogParam::Coord(FogCoord::FogCoord)).expect("source");
            gl.hint_fog(hint).expect("hint");
            gl.color4(color[0] as f32, color[1] as f32, color[2] as f32, 1.0);
        };
        for hint in [Hint::Nicest, Hint::Fastest] {
            let immediate = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                set_fog(gl, hint);
                gl.begin(Primitive::Triangles).expect("begin");
                for ([x, y, z], &c) in corners.iter().zip(&coords) {
                    gl.fog_coord(c);
                    gl.vertex3(*x, *y, *z);
                }
                gl.end(pass).expect("end");
            });
            check_quad(&immediate, 1, &format!("glFogCoord, {hint:?}"), |x, _| {
                fogged(ramp(x))
            });
            for (what, fog_array) in [
                ("float", ClientArray::f32(&coords, 1)),
                ("double", ClientArray::f64(&coords_f64, 1)),
            ] {
                let image = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                    set_fog(gl, hint);
                    let arrays = VertexArrays {
                        position: Some(ClientArray::f32(&positions, 3)),
                        fog_coord: Some(fog_array),
                        ..Default::default()
                    };
                    gl.draw_arrays(pass, Primitive::Triangles, &arrays, 0, 6)
                        .expect("draw_arrays");
                });
                assert_eq!(
                    differing(&immediate, &image),
                    0,
                    "{what} fog array, {hint:?}"
                );
            }
        }
        // No fog array: every vertex takes the current fog coordinate, 2.5 (f = 0.75).
        let current = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
            set_fog(gl, Hint::Nicest);
            gl.fog_coord(2.5);
            let arrays = VertexArrays {
                position: Some(ClientArray::f32(&positions, 3)),
                ..Default::default()
            };
            gl.draw_arrays(pass, Primitive::Triangles, &arrays, 0, 6)
                .expect("draw_arrays");
        });
        check_quad(&current, 1, "current fog coordinate", |_, _| fogged(2.5));
    });
}

// ---------------------------------------------------------------------------------------
// GL calls in display lists and between glBegin and glEnd.
// ---------------------------------------------------------------------------------------

/// A light placed inside a display list takes the modelview of each glCallList, not the one
/// current when the list was compiled (which GL_COMPILE leaves untouched), and a list
/// compiled with GL_COMPILE_AND_EXECUTE leaves the same state.
#[test]
fn lighting_calls_in_a_list_take_the_call_time_modelview() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        gl.rotate(90.0, 1.0, 0.0, 0.0)
            .expect("compile-time modelview");
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            gl.light(2, LightParam::Position([0.0, 0.0, 1.0, 1.0]))
                .expect("position");
            gl.light(2, LightParam::SpotDirection([0.0, 0.0, -1.0]))
                .expect("spot direction");
            gl.enable(Capability::Light(2)).expect("enable");
        });
        let initial = GlContext::new().state.shading;
        assert_eq!(gl.state.shading, initial, "GL_COMPILE executed the calls");

        let call_time = [
            Mat4::from_translation(Vec3::new(3.0, 0.0, -5.0)),
            Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2),
        ];
        for modelview in call_time {
            quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                gl.load_matrix(modelview).expect("call-time modelview");
                gl.call_list(pass, &lists, name).expect("call");
                let light = gl.state.shading.lights[2];
                assert!(light.enabled);
                let position = modelview * glam::Vec4::new(0.0, 0.0, 1.0, 1.0);
                let direction = modelview.transform_vector3(Vec3::new(0.0, 0.0, -1.0));
                assert!(
                    (glam::Vec4::from(light.position) - position).length() < 1e-6,
                    "{:?} under {modelview}",
                    light.position
                );
                assert!((Vec3::from(light.spot_direction) - direction).length() < 1e-6);
            });
        }

        let mut executed = GlContext::new();
        executed.translate(1.0, 2.0, 3.0).expect("translate");
        executed
            .new_list(name, ListMode::CompileAndExecute)
            .expect("new list");
        executed
            .light(0, LightParam::Position([0.0, 0.0, 0.0, 1.0]))
            .expect("position");
        let execute = executed.end_list(r, &mut lists).expect("compile");
        assert_eq!(execute, Some(name));
        quad_frame(r, &target, pixel_ortho(W, H), |_, pass| {
            executed.call_list(pass, &lists, name).expect("execute");
        });
        assert_eq!(
            executed.state.shading.lights[0].position,
            [1.0, 2.0, 3.0, 1.0]
        );
    });
}

/// GL's default light 0 (white, from +z) on a quad facing it, with only the material's
/// diffuse colour `diffuse`: emission 0, ambient 0.2 × 0.2 (GL's defaults), n·l = 1, no
/// specular.
fn default_light_color(diffuse: [f64; 3]) -> [f64; 3] {
    let light = OracleLight {
        position: [0.0, 0.0, 1.0, 0.0],
        ambient: [0.0; 3],
        diffuse: [1.0; 3],
        specular: [1.0; 3],
        attenuation: [1.0, 0.0, 0.0],
    };
    let material = OracleMaterial {
        emission: [0.0; 3],
        ambient: [0.2; 3],
        diffuse,
        specular: [0.0; 3],
        shininess: 0.0,
    };
    gl_lit(
        DVec3::ZERO,
        DVec3::Z,
        &light,
        &material,
        GL_GLOBAL_AMBIENT,
        false,
    )
}

const RED_DIFFUSE: [f64; 3] = [0.7, 0.1, 0.1];
const GREEN_DIFFUSE: [f64; 3] = [0.1, 0.6, 0.2];

/// Two triangles of one GL_TRIANGLES batch, the left with a red material and the right (after a
/// glMaterial between them) with a green one, facing GL's default light 0.
fn two_materials_in_one_batch(gl: &mut GlContext) {
    gl.enable(Capability::Light(0)).expect("light");
    gl.enable(Capability::Lighting).expect("lighting");
    let half = W as f32 / 2.0;
    gl.begin(Primitive::Triangles).expect("begin");
    for (diffuse, x0) in [(RED_DIFFUSE, 0.0), (GREEN_DIFFUSE, half)] {
        gl.material(Faces::Front, MaterialParam::Diffuse(rgb4(diffuse)))
            .expect("material between triangles");
        for (x, y) in [(x0, 0.0), (x0 + half, 0.0), (x0, H as f32)] {
            gl.vertex2(x, y);
        }
    }
}

/// glMaterial between glBegin and glEnd changes the material of the following primitives:
/// the left triangle is lit red, the right green (GL's equation), in immediate mode and from
/// a display list (called both ways), and under the phong shade model (per fragment); afterwards
/// the material is the last one set.
#[test]
fn material_between_begin_and_end_changes_the_following_primitives() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let red = default_light_color(RED_DIFFUSE);
        let green = default_light_color(GREEN_DIFFUSE);
        let check = |image: &image::RgbaImage, what: &str| {
            // Pixel centres inside the left (red) and the right (green) triangle.
            for (x, y, want) in [(2, 4, red), (4, 30, red), (26, 4, green), (28, 30, green)] {
                let pixel = gl_pixel(image, x, y);
                assert!(
                    channel_error(pixel, want) <= 1,
                    "{what}: ({x}, {y}) is {pixel:?}, expected {want:?}"
                );
            }
        };
        let mut gl = GlContext::new();
        let immediate = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
            two_materials_in_one_batch(gl);
            gl.end(pass).expect("end");
            assert_eq!(
                gl.state.shading.materials[0].diffuse,
                rgb4(GREEN_DIFFUSE),
                "the last material stays"
            );
        });
        check(&immediate, "immediate");

        let mut lists = DisplayLists::default();
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            two_materials_in_one_batch(gl);
            gl.end_recorded().expect("end");
        });
        for replayed in [false, true] {
            lists.begin_frame(r).expect("begin frame");
            let image = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                call_list(gl, pass, &mut lists, name, replayed);
                assert_eq!(gl.state.shading.materials[0].diffuse, rgb4(GREEN_DIFFUSE));
            });
            assert_eq!(
                differing(&immediate, &image),
                0,
                "list, replayed: {replayed}"
            );
        }

        // Per fragment, a change between whole primitives lights each with its own.
        let phong = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
            gl.state.shade_model = ShadeModel::Phong;
            two_materials_in_one_batch(gl);
            gl.end(pass).expect("end");
        });
        check(&phong, "phong");
    });
}

/// Diffuse colours of the four corners of the strip, in vertex order.
const CORNER_DIFFUSE: [[f64; 3]; 4] = [
    [0.9, 0.1, 0.1],
    [0.1, 0.8, 0.1],
    [0.1, 0.2, 0.9],
    [0.8, 0.7, 0.2],
];

/// How a batch gives each vertex its own diffuse colour.
#[derive(Clone, Copy, PartialEq)]
enum PerVertexDiffuse {
    /// glMaterial(GL_FRONT, GL_DIFFUSE) before each glVertex.
    Material,
    /// glColorMaterial(GL_FRONT_AND_BACK, GL_DIFFUSE) and glColor before each glVertex.
    ColorMaterial,
}

fn set_diffuse(gl: &mut GlContext, how: PerVertexDiffuse, diffuse: [f64; 3]) {
    let [r, g, b, a] = rgb4(diffuse);
    match how {
        PerVertexDiffuse::Material => gl
            .material(Faces::Front, MaterialParam::Diffuse([r, g, b, a]))
            .expect("material between vertices"),
        PerVertexDiffuse::ColorMaterial => gl.color4(r, g, b, a),
    }
}

fn light_for(gl: &mut GlContext, how: PerVertexDiffuse) {
    gl.enable(Capability::Light(0)).expect("light");
    gl.enable(Capability::Lighting).expect("lighting");
    if how == PerVertexDiffuse::ColorMaterial {
        gl.color_material(Faces::FrontAndBack, ColorMaterialMode::Diffuse)
            .expect("mode");
        gl.enable(Capability::ColorMaterial)
            .expect("color material");
    }
}

/// A strip over the whole target, (0, 0) (W, 0) (0, H) (W, H), each vertex with its own
/// diffuse colour: the material changes after the first vertex the most times a strip takes.
fn strip_with_a_diffuse_per_vertex(gl: &mut GlContext, how: PerVertexDiffuse) {
    light_for(gl, how);
    gl.begin(Primitive::TriangleStrip).expect("begin");
    let (w, h) = (W as f32, H as f32);
    for (diffuse, (x, y)) in
        CORNER_DIFFUSE
            .into_iter()
            .zip([(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)])
    {
        set_diffuse(gl, how, diffuse);
        gl.vertex2(x, y);
    }
}

/// A `primitive` strip of 12 vertices zigzagging over the target, every vertex with its own
/// diffuse colour: more materials than one draw holds, so it is drawn in pieces that share
/// vertices.
fn long_strip_with_a_diffuse_per_vertex(
    gl: &mut GlContext,
    how: PerVertexDiffuse,
    primitive: Primitive,
) {
    light_for(gl, how);
    let w = W as f32 / 5.0;
    gl.begin(primitive).expect("begin");
    for i in 0..12 {
        let t = f64::from(i) / 11.0;
        set_diffuse(gl, how, [1.0 - t, 0.3 + 0.5 * t, t * t]);
        // Bottom, top, bottom, …, two vertices per column.
        gl.vertex2((i / 2) as f32 * w, (i % 2) as f32 * H as f32);
    }
}

fn long_triangle_strip(gl: &mut GlContext, how: PerVertexDiffuse) {
    long_strip_with_a_diffuse_per_vertex(gl, how, Primitive::TriangleStrip);
}

fn long_quad_strip(gl: &mut GlContext, how: PerVertexDiffuse) {
    long_strip_with_a_diffuse_per_vertex(gl, how, Primitive::QuadStrip);
}

/// A grid of GL_QUADS, each vertex of each quad with its own diffuse colour (64 materials in
/// one batch: more than one draw's material slots hold).
fn quads_with_a_diffuse_per_vertex(gl: &mut GlContext, how: PerVertexDiffuse) {
    light_for(gl, how);
    gl.begin(Primitive::Quads).expect("begin");
    let (w, h) = (W as f32 / 4.0, H as f32 / 4.0);
    for q in 0..16 {
        let (x0, y0) = ((q % 4) as f32 * w, (q / 4) as f32 * h);
        for (k, (dx, dy)) in [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
            .into_iter()
            .enumerate()
        {
            let t = (q * 4 + k) as f64 / 63.0;
            set_diffuse(gl, how, [t, 1.0 - t, 0.5 * t + 0.25]);
            gl.vertex2(x0 + dx, y0 + dy);
        }
    }
}

/// glMaterial inside a primitive lights each following vertex with the new material, as GL
/// does (GL 2.1 §2.14.3: the material is per vertex state). Oracles: GL's equation at each
/// vertex, interpolated across the strip's two triangles (barycentric, exact under an
/// orthographic projection), within 1 step; and GL's equivalence of a per-vertex glMaterial of
/// the diffuse colour with glColorMaterial(GL_DIFFUSE) and a per-vertex glColor, exactly, for
/// the strip and for batches of quads, a triangle strip and a quad strip needing many draws. Display lists (called both ways)
/// draw the immediate image. The phong shade model refuses a change inside a primitive.
#[test]
fn material_inside_a_primitive_lights_each_vertex_with_its_own() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let ortho = pixel_ortho(W, H);
        let draw = |r: &mut Renderer, body: fn(&mut GlContext, PerVertexDiffuse), how| {
            quad_frame(r, &target, ortho, |gl, pass| {
                body(gl, how);
                gl.end(pass).expect("end");
            })
        };
        let strip = draw(
            r,
            strip_with_a_diffuse_per_vertex,
            PerVertexDiffuse::Material,
        );
        let lit = CORNER_DIFFUSE.map(default_light_color);
        let (w, h) = (f64::from(W), f64::from(H));
        let mut worst = 0;
        for y in 0..H {
            for x in 0..W {
                let (u, v) = ((f64::from(x) + 0.5) / w, (f64::from(y) + 0.5) / h);
                // Triangle (v0, v1, v2) below the v1-v2 diagonal, (v2, v1, v3) above it.
                let weights = if u + v <= 1.0 {
                    [1.0 - u - v, u, v, 0.0]
                } else {
                    [0.0, 1.0 - v, 1.0 - u, u + v - 1.0]
                };
                let want: [f64; 3] =
                    std::array::from_fn(|c| (0..4).map(|i| weights[i] * lit[i][c]).sum());
                worst = worst.max(channel_error(gl_pixel(&strip, x, y), want));
            }
        }
        assert!(
            worst <= 1,
            "strip: {worst} steps from GL's per-vertex lighting"
        );
        // The test can fail: the strip's vertices lit with one material are far off.
        assert!(
            channel_error(gl_pixel(&strip, W - 1, H - 1), lit[0]) > 10,
            "the last corner looks like the first"
        );

        let bodies: [fn(&mut GlContext, PerVertexDiffuse); 4] = [
            strip_with_a_diffuse_per_vertex,
            quads_with_a_diffuse_per_vertex,
            long_triangle_strip,
            long_quad_strip,
        ];
        for body in bodies {
            let by_material = draw(r, body, PerVertexDiffuse::Material);
            let by_color = draw(r, body, PerVertexDiffuse::ColorMaterial);
            assert_eq!(
                differing(&by_material, &by_color),
                0,
                "glMaterial vs glColorMaterial"
            );
            let mut lists = DisplayLists::default();
            let mut gl = GlContext::new();
            let name = compile_list(r, &mut lists, &mut gl, |gl| {
                body(gl, PerVertexDiffuse::Material);
                gl.end_recorded().expect("end");
            });
            for replayed in [false, true] {
                lists.begin_frame(r).expect("begin frame");
                let image = quad_frame(r, &target, ortho, |gl, pass| {
                    call_list(gl, pass, &mut lists, name, replayed);
                });
                assert_eq!(
                    differing(&by_material, &image),
                    0,
                    "list, replayed: {replayed}"
                );
            }
            // Per fragment a primitive has one material: refused, from a list too.
            lists.begin_frame(r).expect("begin frame");
            quad_frame(r, &target, ortho, |gl, pass| {
                gl.state.shade_model = ShadeModel::Phong;
                body(gl, PerVertexDiffuse::Material);
                let err = gl.end(pass).expect_err("phong");
                assert!(err.to_string().contains("phong"), "{err}");
                let err = gl.call_list(pass, &lists, name).expect_err("phong list");
                assert!(err.to_string().contains("phong"), "{err}");
            });
        }
    });
}

/// A list that turns lighting on itself (glEnable(GL_LIGHTING) recorded in it) is lit
/// whichever way it is called, and "replaying" it from a secondary falls back to the primary
/// and draws what glCallList draws.
#[test]
fn a_list_that_turns_lighting_on_is_lit_however_it_is_called() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            gl.enable(Capability::Light(0)).expect("light");
            gl.enable(Capability::Lighting).expect("lighting");
            gl.material(Faces::Front, MaterialParam::Diffuse(rgb4(RED_DIFFUSE)))
                .expect("material");
            quad_batch(gl);
            gl.end_recorded().expect("end");
        });
        let red = default_light_color(RED_DIFFUSE);
        for replayed in [false, true] {
            lists.begin_frame(r).expect("begin frame");
            let image = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                call_list(gl, pass, &mut lists, name, replayed);
                assert!(gl.is_enabled(Capability::Lighting));
            });
            check_quad(&image, 1, &format!("replayed: {replayed}"), |_, _| red);
        }
    });
}

/// A list of plain draws "replayed" from a secondary while lighting is off, then called the
/// same way after lighting was turned on, is lit the second time: the replay plan cached for
/// the unlit call must not serve the lit one (the secondaries' program does not light).
#[test]
fn replayed_list_calls_light_once_lighting_is_turned_on() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            quad_batch(gl);
            gl.end_recorded().expect("end");
        });
        let mut gl = GlContext::new();
        gl.projection.load(pixel_ortho(W, H));
        let clear = Clear {
            color: Some(BLACK),
            ..Clear::default()
        };
        let mut images = Vec::new();
        for lit in [false, true] {
            if lit {
                gl.enable(Capability::Light(0)).expect("light");
                gl.enable(Capability::Lighting).expect("lighting");
                gl.material(Faces::Front, MaterialParam::Diffuse(rgb4(GREEN_DIFFUSE)))
                    .expect("material");
            }
            lists.begin_frame(r).expect("begin frame");
            {
                let mut pass = r.begin_pass(&target, &clear).expect("pass");
                gl.call_list_replayed(&mut pass, &mut lists, name)
                    .expect("replayed call");
                pass.end().expect("end");
            }
            images.push(r.read_color(&target).expect("readback"));
        }
        check_quad(&images[0], 0, "unlit", |_, _| [1.0; 3]);
        let green = default_light_color(GREEN_DIFFUSE);
        check_quad(&images[1], 1, "lit after an unlit call", |_, _| green);
    });
}

/// The current attributes a list sets (glNormal, glColor, glFogCoord, glTexCoord, outside or
/// inside glBegin/glEnd) are current after glCallList, however it is called, and are not
/// executed by GL_COMPILE.
#[test]
fn attributes_a_list_sets_are_current_after_the_call() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            gl.normal3(0.0, 1.0, 0.0);
            gl.begin(Primitive::Triangles).expect("begin");
            gl.color3(0.0, 0.5, 1.0);
            gl.fog_coord(3.0);
            gl.multi_tex_coord4(1, 0.1, 0.2, 0.3, 0.4).expect("unit 1");
            for [x, y, z] in &quad_corners(0.0)[..3] {
                gl.vertex3(*x, *y, *z);
            }
            gl.normal3(1.0, 0.0, 0.0);
            gl.end_recorded().expect("end");
        });
        let fresh = GlContext::new();
        assert_eq!(
            gl.current_normal(),
            fresh.current_normal(),
            "GL_COMPILE ran glNormal"
        );
        assert_eq!(gl.current_color(), fresh.current_color());
        assert_eq!(gl.current_fog_coord(), 0.0);
        assert!(gl.multi_tex_coord4(2, 0.0, 0.0, 0.0, 1.0).is_err());
        for replayed in [false, true] {
            lists.begin_frame(r).expect("begin frame");
            quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                call_list(gl, pass, &mut lists, name, replayed);
                assert_eq!(gl.current_normal(), [1.0, 0.0, 0.0], "replayed: {replayed}");
                assert_eq!(gl.current_color(), [0.0, 0.5, 1.0, 1.0]);
                assert_eq!(gl.current_fog_coord(), 3.0);
                assert_eq!(gl.current_tex_coord(1), Some([0.1, 0.2, 0.3, 0.4]));
                assert_eq!(gl.current_tex_coord(0), Some([0.0, 0.0, 0.0, 1.0]));
            });
        }
    });
}

/// A list records glVertex calls, not the attributes current at compile time: vertices
/// issued before the list sets an attribute take it from the context at each call (here the
/// left triangle takes the call-time colour, the right one the red the list sets between the
/// two), however the list is called. A call whose current colour is the compile-time one
/// still replays from a secondary.
#[test]
fn list_vertices_take_the_attributes_the_list_does_not_set_from_the_call() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let mut lists = DisplayLists::default();
        let mut gl = GlContext::new();
        let half = W as f32 / 2.0;
        let name = compile_list(r, &mut lists, &mut gl, |gl| {
            gl.begin(Primitive::Triangles).expect("begin");
            for x0 in [0.0, half] {
                if x0 > 0.0 {
                    gl.color3(1.0, 0.0, 0.0);
                }
                for (x, y) in [(x0, 0.0), (x0 + half, 0.0), (x0, H as f32)] {
                    gl.vertex2(x, y);
                }
            }
            gl.end_recorded().expect("end");
        });
        for (call_time, replayed) in [(GREEN, false), (GREEN, true), (BLUE, true), (WHITE, true)] {
            lists.begin_frame(r).expect("begin frame");
            let recorded = lists.secondaries_recorded();
            let image = quad_frame(r, &target, pixel_ortho(W, H), |gl, pass| {
                gl.color4(call_time[0], call_time[1], call_time[2], call_time[3]);
                call_list(gl, pass, &mut lists, name, replayed);
                assert_eq!(gl.current_color(), RED, "the list leaves its colour");
            });
            let what = format!("call-time colour {call_time:?}, replayed: {replayed}");
            assert_eq!(gl_pixel(&image, 2, 4), rgba8(call_time), "{what}");
            assert_eq!(gl_pixel(&image, 26, 4), rgba8(RED), "{what}");
            // Only the call whose colour matches the buffer's (GL's initial white) can use
            // a secondary.
            let secondary = lists.secondaries_recorded() > recorded;
            assert_eq!(secondary, call_time == WHITE, "{what}");
        }
    });
}
