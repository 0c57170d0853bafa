//! GL lighting and fog (SPEC L1–L3, L6) rendered headless and checked pixel by pixel against
//! the f64 CPU evaluation of `lighting_oracle`: each light type, attenuation, the spot cone,
//! two-sided lighting, colour material, the local viewer, separate specular, the three
//! specular models, GL_NORMALIZE / GL_RESCALE_NORMAL, for each shading frequency (flat: the
//! provoking vertex's lit colour), and the fog factor of the three modes per vertex and per
//! fragment.

use ashlar::geometry::Primitive;
use ashlar::gpu::state::ShadeModel;
use ashlar::gpu::Vertex;
use ashlar::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, Fog, FogCoord, FogMode, Hint, Light, Material,
    Shading, SpecularModel,
};
use ashlar::render::{Clear, Draw, PathOverrides, RasterState, Renderer};
use glam::{DVec4, Mat4, Vec3};
use image::RgbaImage;

use crate::common::gpu;
use crate::lighting_oracle::{Frequency, OracleVertex, PixelOracle};

const W: u32 = 64;
const H: u32 = 64;

/// 8-bit units a pixel may differ from the oracle: rounding to 8 bits (half a unit) plus f32
/// arithmetic and interpolation in the rasterizer (the oracle is f64 and exact). On lavapipe
/// every case here stays within 0.5.
const TOLERANCE: f64 = 1.0;

/// A surface in front of the camera: a 3×3 grid of quads on a bent slope receding upwards
/// (z = −3 − 0.6 (y + 2.5) + 0.1 x², z from −3 to about −7), each vertex's normal the analytic
/// normal of the surface, so per-vertex and per-fragment lighting differ and normals vary
/// across each triangle. `ccw`: counter-clockwise on screen (front-facing) or clockwise.
fn surface(ccw: bool) -> Vec<Vertex> {
    let n = 3;
    let point = |i: usize, j: usize| {
        let x = -2.5 + 5.0 * i as f32 / n as f32;
        let y = -2.5 + 6.5 * j as f32 / n as f32;
        let z = -3.0 - 0.6 * (y + 2.5) + 0.1 * x * x;
        let normal = Vec3::new(-0.2 * x, 0.6, 1.0).normalize();
        let color = [0.3 + 0.2 * i as f32, 0.8 - 0.2 * j as f32, 0.5, 1.0];
        Vertex::new([x, y, z], color).with_normal(normal.to_array())
    };
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            if ccw {
                out.extend([a, b, c, a, c, d]);
            } else {
                out.extend([a, c, b, a, d, c]);
            }
        }
    }
    out
}

fn floor() -> Vec<Vertex> {
    surface(true)
}

fn projection() -> Mat4 {
    ashlar::math::frustum(-1.0, 1.0, -1.0, 1.0, 1.0, 20.0)
}

fn white_light() -> Light {
    Light {
        enabled: true,
        ..Light::gl_default(0)
    }
}

fn shiny() -> Material {
    Material {
        ambient: [0.2, 0.25, 0.3, 1.0],
        diffuse: [0.7, 0.6, 0.5, 0.8],
        specular: [0.9, 0.9, 0.9, 1.0],
        emission: [0.02, 0.0, 0.05, 1.0],
        shininess: 24.0,
        specular_model: SpecularModel::Blinn,
    }
}

fn lit_state(shading: Shading, shade_model: ShadeModel) -> RasterState {
    RasterState {
        shade_model,
        shading: Shading {
            lighting: true,
            ..shading
        },
        ..RasterState::default()
    }
}

/// One draw into a fresh cleared `W × H` target, read back.
fn render_draw(
    r: &mut Renderer,
    primitive: Primitive,
    vertices: &[Vertex],
    (modelview, projection): (Mat4, Mat4),
    state: &RasterState,
) -> RgbaImage {
    let target = r.create_target(W, H).expect("target");
    {
        let mut pass = r.begin_pass(&target, &Clear::default()).expect("pass");
        pass.draw(&Draw {
            primitive,
            vertices,
            edge_flags: None,
            modelview,
            projection,
            state,
        })
        .expect("draw");
        pass.end().expect("end");
    }
    r.read_color(&target).expect("read")
}

/// The square orthographic projection of the line and quad tests.
fn unit_ortho() -> Mat4 {
    ashlar::math::ortho(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0)
}

fn draw_triangles(
    r: &mut Renderer,
    vertices: &[Vertex],
    modelview: Mat4,
    state: &RasterState,
) -> RgbaImage {
    render_draw(
        r,
        Primitive::Triangles,
        vertices,
        (modelview, projection()),
        state,
    )
}

/// What comparing an image with the oracle found.
#[derive(Debug, Default)]
struct Comparison {
    /// Pixels whose expected value is known (interior, away from edges).
    checked: usize,
    /// The largest difference among them, in 8-bit units.
    max_error: f64,
    /// Of those, pixels where the expected value jumps by more than 4 units between
    /// neighbours (compared with a wider tolerance).
    steep: usize,
    /// Pixels outside the tolerance, and the first of them.
    failures: usize,
    first_failure: Option<String>,
}

fn frequency_of(shade_model: ShadeModel) -> Frequency {
    match shade_model {
        ShadeModel::Smooth => Frequency::Gouraud,
        ShadeModel::Flat => Frequency::Flat,
        ShadeModel::Phong => Frequency::Phong,
    }
}

/// Compares every interior pixel of every triangle of `vertices` with the oracle.
fn compare(
    image: &RgbaImage,
    vertices: &[Vertex],
    modelview: Mat4,
    state: &RasterState,
) -> Comparison {
    let fog_per_vertex = state.shading.fog.hint == Hint::Fastest;
    let oracle = PixelOracle {
        shading: &state.shading,
        modelview,
        projection: projection(),
        width: W,
        height: H,
        frequency: frequency_of(state.shade_model),
        fog_per_vertex,
        margin: 1.0,
    };
    let mut result = Comparison::default();
    for triangle in vertices.chunks_exact(3) {
        let t = [0, 1, 2].map(|i| OracleVertex::of(&triangle[i]));
        for row in 0..H {
            for column in 0..W {
                let Some(expected) = oracle.pixel(&t, column, row) else {
                    continue;
                };
                let to8 = |c: DVec4| c * 255.0;
                let neighbours = [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
                    .into_iter()
                    .filter_map(|(dx, dy)| {
                        let (x, y) = (column as i32 + dx, row as i32 + dy);
                        if x < 0 || y < 0 || x >= W as i32 || y >= H as i32 {
                            return None;
                        }
                        oracle.pixel(&t, x as u32, y as u32)
                    });
                let jump = neighbours
                    .map(|n| (to8(n) - to8(expected)).abs().max_element())
                    .fold(0.0, f64::max);
                let got = image.get_pixel(column, row).0.map(f64::from);
                let error = (DVec4::from_array(got) - to8(expected)).abs().max_element();
                // Where the expected value changes fast between neighbours (a Gouraud
                // highlight's flank, the spot cone's rim per fragment), a twentieth of the change
                // is allowed on top: sub-pixel differences of where f32 interpolation lands.
                let tolerance = TOLERANCE + 0.05 * jump;
                if jump > 4.0 {
                    result.steep += 1;
                }
                result.checked += 1;
                if error > result.max_error {
                    result.max_error = error;
                }
                if error > tolerance {
                    result.failures += 1;
                    result.first_failure.get_or_insert_with(|| {
                        format!(
                            "pixel ({column}, {row}): got {got:?}, expected {:?} (error {error:.2}, neighbours differ by {jump:.1})",
                            to8(expected)
                        )
                    });
                }
            }
        }
    }
    result
}

/// Renders and compares; the comparison must have covered most of the floor.
fn check(
    r: &mut Renderer,
    what: &str,
    vertices: &[Vertex],
    modelview: Mat4,
    state: &RasterState,
) -> Comparison {
    let image = draw_triangles(r, vertices, modelview, state);
    let comparison = compare(&image, vertices, modelview, state);
    assert!(
        comparison.checked > 1200,
        "{what}: only {} pixels checked",
        comparison.checked
    );
    assert_eq!(
        comparison.failures, 0,
        "{what}: {:?}",
        comparison.first_failure
    );
    eprintln!("{what}: {comparison:?}");
    comparison
}

const FREQUENCIES: [ShadeModel; 3] = [ShadeModel::Smooth, ShadeModel::Flat, ShadeModel::Phong];

#[test]
fn each_light_type_follows_equation_5_17_at_every_shading_frequency() {
    let directional = Light {
        position: [0.3, 1.0, 0.6, 0.0],
        ..white_light()
    };
    let positional = Light {
        position: [0.5, 1.0, -3.0, 1.0],
        ambient: [0.1, 0.1, 0.05, 1.0],
        diffuse: [1.0, 0.9, 0.8, 1.0],
        attenuation: [0.6, 0.15, 0.05],
        ..white_light()
    };
    let spot = Light {
        position: [0.0, 0.5, -2.0, 1.0],
        spot_direction: [0.1, -0.3, -1.0],
        spot_exponent: 6.0,
        spot_cutoff: 35.0,
        attenuation: [1.0, 0.05, 0.0],
        ..white_light()
    };
    // Light 1 is black by GL's defaults; give it colours.
    let second = Light {
        diffuse: [0.2, 0.3, 0.9, 1.0],
        specular: [0.5, 0.5, 1.0, 1.0],
        position: [-1.0, 0.5, 0.2, 0.0],
        ..Light::gl_default(1)
    };
    // GL's spot cone applies to directional lights too (all or nothing across a surface, as
    // the direction is the same everywhere): 4.5° off the spot axis, inside an 8° cone, the
    // factor is cos(4.5°)². (Outside the cone: `lighting_matches_real_gl`.)
    let directional_spot = Light {
        spot_direction: [-0.2, -1.0, -0.6],
        spot_cutoff: 8.0,
        spot_exponent: 2.0,
        ..directional
    };
    let cases: [(&str, Vec<Light>); 5] = [
        ("directional", vec![directional]),
        ("directional spot", vec![directional_spot]),
        ("positional with attenuation", vec![positional]),
        ("spot", vec![spot]),
        (
            "three lights",
            vec![
                directional,
                positional,
                Light {
                    enabled: true,
                    ..second
                },
            ],
        ),
    ];
    gpu(|r| {
        for (name, lights) in &cases {
            let mut shading = Shading {
                materials: [shiny(); 2],
                ..Shading::default()
            };
            for (i, light) in lights.iter().enumerate() {
                shading.lights[i] = *light;
            }
            for shade_model in FREQUENCIES {
                let state = lit_state(shading, shade_model);
                check(
                    r,
                    &format!("{name}, {shade_model:?}"),
                    &floor(),
                    Mat4::IDENTITY,
                    &state,
                );
            }
        }
    });
}

/// The oracle itself can tell GL's equation from near misses: the textbook's 5.13 (ambient
/// not attenuated) and the specular highlight on unlit sides would both be rejected.
#[test]
fn the_comparison_rejects_a_light_that_is_not_gls() {
    gpu(|r| {
        let positional = Light {
            position: [0.5, 1.0, -3.0, 1.0],
            ambient: [0.4, 0.4, 0.4, 1.0],
            attenuation: [0.3, 0.3, 0.1],
            ..white_light()
        };
        let mut shading = Shading {
            materials: [shiny(); 2],
            ..Shading::default()
        };
        shading.lights[0] = positional;
        let state = lit_state(shading, ShadeModel::Phong);
        let image = draw_triangles(r, &floor(), Mat4::IDENTITY, &state);
        // Drawn with a different light, judged as if it were the first: must fail.
        let mut other = state;
        other.shading.lights[0].attenuation = [1.0, 0.0, 0.0];
        let comparison = compare(&image, &floor(), Mat4::IDENTITY, &other);
        assert!(
            comparison.failures > comparison.checked / 2,
            "a light without attenuation passed as the attenuated one: {comparison:?}"
        );
        // The textbook's 5.13 leaves the light's ambient term unattenuated; GL does not.
        other.shading.lights[0].attenuation = positional.attenuation;
        other.shading.lights[0].ambient = [0.0, 0.0, 0.0, 1.0];
        let mut textbook = other;
        let unattenuated = positional.ambient;
        textbook.shading.model.global_ambient = [
            0.2 + unattenuated[0],
            0.2 + unattenuated[1],
            0.2 + unattenuated[2],
            1.0,
        ];
        let comparison = compare(&image, &floor(), Mat4::IDENTITY, &textbook);
        assert!(
            comparison.failures > comparison.checked / 2,
            "5.13's unattenuated ambient passed as GL's: {comparison:?}"
        );
    });
}

#[test]
fn two_sided_lighting_uses_the_back_material_and_the_negated_normal() {
    // Clockwise on screen: every triangle is back-facing.
    let below = surface(false);
    let back = Material {
        diffuse: [0.1, 0.8, 0.3, 1.0],
        ambient: [0.3, 0.1, 0.1, 1.0],
        ..shiny()
    };
    gpu(|r| {
        for two_side in [false, true] {
            let mut shading = Shading {
                materials: [shiny(), back],
                ..Shading::default()
            };
            shading.model.two_side = two_side;
            // Light from behind the surface, so that the negated normal is the lit side.
            shading.lights[0] = Light {
                position: [0.2, -0.3, -1.0, 0.0],
                ..white_light()
            };
            for shade_model in FREQUENCIES {
                let state = lit_state(shading, shade_model);
                check(
                    r,
                    &format!("two_side {two_side}, {shade_model:?}"),
                    &below,
                    Mat4::IDENTITY,
                    &state,
                );
            }
        }
    });
}

#[test]
fn color_material_replaces_each_selected_colour() {
    let modes = [
        ColorMaterialMode::Ambient,
        ColorMaterialMode::Diffuse,
        ColorMaterialMode::Specular,
        ColorMaterialMode::Emission,
        ColorMaterialMode::AmbientAndDiffuse,
    ];
    gpu(|r| {
        for mode in modes {
            let mut shading = Shading {
                materials: [shiny(); 2],
                color_material: Some(ColorMaterial {
                    faces: Faces::FrontAndBack,
                    mode,
                }),
                ..Shading::default()
            };
            shading.lights[0] = Light {
                position: [0.3, 1.0, 0.6, 0.0],
                ..white_light()
            };
            for shade_model in [ShadeModel::Smooth, ShadeModel::Phong] {
                let state = lit_state(shading, shade_model);
                check(
                    r,
                    &format!("{mode:?}, {shade_model:?}"),
                    &floor(),
                    Mat4::IDENTITY,
                    &state,
                );
            }
        }
    });
}

#[test]
fn specular_models_local_viewer_and_separate_specular() {
    gpu(|r| {
        let mut images = Vec::new();
        for model in [
            SpecularModel::Blinn,
            SpecularModel::Phong,
            SpecularModel::Schlick,
        ] {
            for local_viewer in [false, true] {
                for separate_specular in [false, true] {
                    let material = Material {
                        specular_model: model,
                        shininess: 40.0,
                        ..shiny()
                    };
                    let mut shading = Shading {
                        materials: [material; 2],
                        ..Shading::default()
                    };
                    shading.model.local_viewer = local_viewer;
                    shading.model.separate_specular = separate_specular;
                    shading.lights[0] = Light {
                        position: [0.0, 1.5, -3.5, 1.0],
                        ..white_light()
                    };
                    let state = lit_state(shading, ShadeModel::Phong);
                    let what =
                        format!("{model:?}, local {local_viewer}, separate {separate_specular}");
                    check(r, &what, &floor(), Mat4::IDENTITY, &state);
                    if local_viewer && !separate_specular {
                        images.push(draw_triangles(r, &floor(), Mat4::IDENTITY, &state));
                    }
                }
            }
        }
        // The three terms give three different highlights.
        assert!(images[0] != images[1] && images[1] != images[2] && images[0] != images[2]);
    });
}

#[test]
fn normals_are_transformed_rescaled_and_normalized_as_gl_does() {
    // A modelview that scales by 2 (and moves the floor back into view): transformed normals
    // have length 1/2 unless GL_NORMALIZE or GL_RESCALE_NORMAL.
    let modelview = Mat4::from_translation(glam::Vec3::new(0.0, 0.0, -3.0))
        * Mat4::from_scale(glam::Vec3::splat(2.0))
        * Mat4::from_translation(glam::Vec3::new(0.0, 0.0, 1.5));
    gpu(|r| {
        for (normalize, rescale_normal) in [(false, false), (true, false), (false, true)] {
            let mut shading = Shading {
                materials: [shiny(); 2],
                normalize,
                rescale_normal,
                ..Shading::default()
            };
            shading.lights[0] = Light {
                position: [0.3, 1.0, 0.6, 0.0],
                ..white_light()
            };
            // The oracle's GL_RESCALE_NORMAL: a uniform scale makes it GL_NORMALIZE.
            let mut judged = lit_state(shading, ShadeModel::Smooth);
            if rescale_normal {
                judged.shading.normalize = true;
            }
            let state = lit_state(shading, ShadeModel::Smooth);
            let image = draw_triangles(r, &floor(), modelview, &state);
            let comparison = compare(&image, &floor(), modelview, &judged);
            assert!(
                comparison.checked > 300 && comparison.failures == 0,
                "{comparison:?}"
            );
        }
    });
}

#[test]
fn fog_factors_follow_the_three_formulas_per_vertex_and_per_fragment() {
    let fogs = [
        (FogMode::Linear, 1.0, 2.0, 9.0),
        (FogMode::Exp, 0.25, 0.0, 1.0),
        (FogMode::Exp2, 0.2, 0.0, 1.0),
    ];
    // Fog coordinates that vary differently from depth.
    let vertices: Vec<Vertex> = floor()
        .into_iter()
        .map(|v| v.with_fog_coord(2.0 + 2.0 * v.position[0]))
        .collect();
    gpu(|r| {
        for (mode, density, start, end) in fogs {
            for hint in [Hint::Fastest, Hint::Nicest] {
                for coord in [FogCoord::Depth, FogCoord::Radial, FogCoord::FogCoord] {
                    for lighting in [false, true] {
                        let mut shading = Shading {
                            materials: [shiny(); 2],
                            fog_enabled: true,
                            fog: Fog {
                                mode,
                                color: [0.6, 0.7, 0.9, 1.0],
                                start,
                                end,
                                density,
                                coord,
                                hint,
                            },
                            ..Shading::default()
                        };
                        shading.lights[0] = Light {
                            position: [0.3, 1.0, 0.6, 0.0],
                            ..white_light()
                        };
                        let mut state = lit_state(shading, ShadeModel::Smooth);
                        state.shading.lighting = lighting;
                        let what = format!("{mode:?} {hint:?} {coord:?} lit {lighting}");
                        check(r, &what, &vertices, Mat4::IDENTITY, &state);
                    }
                }
            }
        }
    });
}

/// Flat shading on devices without VK_EXT_provoking_vertex (forced here): expanded triangles
/// drawn from GL's provoking vertex, so the lit colour is the one computed at it.
#[test]
fn flat_lighting_without_the_provoking_vertex_extension_is_the_provoking_vertexs() {
    let overrides = ashlar::render::PathOverrides {
        force_flat_expansion: true,
        ..Default::default()
    };
    crate::common::with_overrides(overrides, |r| {
        let mut shading = Shading {
            materials: [shiny(); 2],
            ..Shading::default()
        };
        shading.lights[0] = Light {
            position: [0.5, 1.0, -3.0, 1.0],
            attenuation: [0.6, 0.15, 0.05],
            ..white_light()
        };
        shading.model.local_viewer = true;
        let state = lit_state(shading, ShadeModel::Flat);
        check(r, "flat, expanded", &floor(), Mat4::IDENTITY, &state);
    });
}

/// A C literal of an f32 array.
fn c_array(values: &[f32]) -> String {
    let items: Vec<String> = values.iter().map(|v| format!("{v:?}f")).collect();
    format!("{{{}}}", items.join(", "))
}

/// The GL calls that set up `shading` (lights in eye space: set under an identity modelview,
/// as the stored positions are) and draw `vertices` as GL_TRIANGLES under glFrustum.
fn gl_program(vertices: &[Vertex], state: &RasterState) -> String {
    let shading = &state.shading;
    let mut c = String::new();
    let mut line = |s: String| {
        c.push_str("    ");
        c.push_str(&s);
        c.push('\n');
    };
    line("glMatrixMode(GL_PROJECTION); glLoadIdentity(); glFrustum(-1, 1, -1, 1, 1, 20);".into());
    line("glMatrixMode(GL_MODELVIEW); glLoadIdentity();".into());
    line("glClearColor(0, 0, 0, 0); glClear(GL_COLOR_BUFFER_BIT);".into());
    line(format!(
        "glShadeModel({});",
        if state.shade_model == ShadeModel::Flat {
            "GL_FLAT"
        } else {
            "GL_SMOOTH"
        }
    ));
    if shading.lighting {
        line("glEnable(GL_LIGHTING);".into());
    }
    for (i, light) in shading.lights.iter().enumerate().filter(|(_, l)| l.enabled) {
        let id = format!("GL_LIGHT0 + {i}");
        line(format!("glEnable({id});"));
        for (name, value) in [
            ("GL_AMBIENT", light.ambient),
            ("GL_DIFFUSE", light.diffuse),
            ("GL_SPECULAR", light.specular),
            ("GL_POSITION", light.position),
        ] {
            line(format!(
                "{{ GLfloat v[] = {}; glLightfv({id}, {name}, v); }}",
                c_array(&value)
            ));
        }
        line(format!(
            "{{ GLfloat v[] = {}; glLightfv({id}, GL_SPOT_DIRECTION, v); }}",
            c_array(&light.spot_direction)
        ));
        for (name, value) in [
            ("GL_SPOT_EXPONENT", light.spot_exponent),
            ("GL_SPOT_CUTOFF", light.spot_cutoff),
            ("GL_CONSTANT_ATTENUATION", light.attenuation[0]),
            ("GL_LINEAR_ATTENUATION", light.attenuation[1]),
            ("GL_QUADRATIC_ATTENUATION", light.attenuation[2]),
        ] {
            line(format!("glLightf({id}, {name}, {value:?}f);"));
        }
    }
    let model = &shading.model;
    line(format!(
        "{{ GLfloat v[] = {}; glLightModelfv(GL_LIGHT_MODEL_AMBIENT, v); }}",
        c_array(&model.global_ambient)
    ));
    line(format!(
        "glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {});",
        u8::from(model.two_side)
    ));
    line(format!(
        "glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {});",
        u8::from(model.local_viewer)
    ));
    line(format!(
        "glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {});",
        if model.separate_specular {
            "GL_SEPARATE_SPECULAR_COLOR"
        } else {
            "GL_SINGLE_COLOR"
        }
    ));
    for (face, m) in ["GL_FRONT", "GL_BACK"].iter().zip(&shading.materials) {
        assert_eq!(
            m.specular_model,
            SpecularModel::Blinn,
            "GL has only Blinn's term"
        );
        for (name, value) in [
            ("GL_AMBIENT", m.ambient),
            ("GL_DIFFUSE", m.diffuse),
            ("GL_SPECULAR", m.specular),
            ("GL_EMISSION", m.emission),
        ] {
            line(format!(
                "{{ GLfloat v[] = {}; glMaterialfv({face}, {name}, v); }}",
                c_array(&value)
            ));
        }
        line(format!(
            "glMaterialf({face}, GL_SHININESS, {:?}f);",
            m.shininess
        ));
    }
    if let Some(cm) = shading.color_material {
        line(format!(
            "{} glEnable(GL_COLOR_MATERIAL);",
            crate::real_gl::gl_color_material(cm)
        ));
    }
    if shading.normalize {
        line("glEnable(GL_NORMALIZE);".into());
    }
    if let Some(fog) = shading.active_fog() {
        line(format!(
            "glEnable(GL_FOG); glFogi(GL_FOG_MODE, {});",
            crate::real_gl::gl_fog_mode(fog.mode)
        ));
        line(format!(
            "{{ GLfloat v[] = {}; glFogfv(GL_FOG_COLOR, v); }}",
            c_array(&fog.color)
        ));
        line(format!(
            "glFogf(GL_FOG_START, {:?}f); glFogf(GL_FOG_END, {:?}f); glFogf(GL_FOG_DENSITY, {:?}f);",
            fog.start, fog.end, fog.density
        ));
        line(format!(
            "glHint(GL_FOG_HINT, {});",
            crate::real_gl::gl_hint(fog.hint)
        ));
        assert_eq!(
            fog.coord,
            FogCoord::Depth,
            "the program sets no fog coordinates"
        );
    }
    line("glBegin(GL_TRIANGLES);".into());
    for v in vertices {
        line(format!(
            "glColor4fv((GLfloat[]){}); glNormal3fv((GLfloat[]){}); glVertex3fv((GLfloat[]){});",
            c_array(&v.color),
            c_array(&v.normal),
            c_array(&v.position)
        ));
    }
    line("glEnd();".into());
    c
}

/// The same lit surfaces through Mesa's fixed-function GL (OSMesa): the GL semantics the
/// oracle encodes — the light's ambient attenuated, no spot cone for directional lights,
/// specular only where n·l > 0, two-sided back material with −n, colour material, separate
/// specular, fog — are real GL's. Interior pixels (outside a 1-px edge band) within 2 units:
/// Mesa lights in f32 too, in its own order of operations.
#[test]
fn lighting_matches_real_gl() {
    let spot = Light {
        position: [0.0, 0.5, -2.0, 1.0],
        spot_direction: [0.1, -0.3, -1.0],
        spot_exponent: 6.0,
        spot_cutoff: 35.0,
        attenuation: [1.0, 0.05, 0.0],
        ..white_light()
    };
    let directional_spot = Light {
        position: [0.3, 1.0, 0.6, 0.0],
        spot_direction: [0.0, 0.0, -1.0],
        spot_cutoff: 10.0,
        ..white_light()
    };
    let positional = Light {
        position: [0.5, 1.0, -3.0, 1.0],
        ambient: [0.3, 0.2, 0.1, 1.0],
        attenuation: [0.6, 0.15, 0.05],
        ..Light::gl_default(1)
    };
    let positional = Light {
        enabled: true,
        diffuse: [0.8, 0.7, 0.2, 1.0],
        specular: [1.0, 1.0, 1.0, 1.0],
        ..positional
    };
    let back = Material {
        diffuse: [0.1, 0.8, 0.3, 1.0],
        ..shiny()
    };
    let mut cases: Vec<(&str, bool, RasterState)> = Vec::new();
    for shade_model in [ShadeModel::Smooth, ShadeModel::Flat] {
        let mut shading = Shading {
            materials: [shiny(), back],
            ..Shading::default()
        };
        shading.lights[0] = spot;
        shading.lights[1] = positional;
        cases.push(("spot and attenuated", true, lit_state(shading, shade_model)));
        let mut directional = shading;
        directional.lights = Shading::default().lights;
        directional.lights[0] = directional_spot;
        cases.push((
            "directional with a cutoff",
            true,
            lit_state(directional, shade_model),
        ));
        let mut two = shading;
        two.model.two_side = true;
        two.model.local_viewer = true;
        two.model.separate_specular = true;
        cases.push(("two-sided from behind", false, lit_state(two, shade_model)));
        let mut material = shading;
        material.color_material = Some(ColorMaterial {
            faces: Faces::FrontAndBack,
            mode: ColorMaterialMode::AmbientAndDiffuse,
        });
        material.fog_enabled = true;
        material.fog = Fog {
            mode: FogMode::Exp2,
            color: [0.5, 0.6, 0.7, 1.0],
            density: 0.15,
            hint: Hint::Fastest,
            ..Fog::default()
        };
        cases.push((
            "colour material, fogged",
            true,
            lit_state(material, shade_model),
        ));
    }
    gpu(|r| {
        for (name, ccw, state) in &cases {
            let vertices = surface(*ccw);
            let Some(gl) = crate::real_gl::render_gl(&gl_program(&vertices, state), W, H) else {
                return;
            };
            let ours = draw_triangles(r, &vertices, Mat4::IDENTITY, state);
            let distance = crate::image_diff::distance(&gl, &ours, 2);
            assert!(
                distance.outside_edge_band == 0,
                "{name} {:?}: {distance:?}; pictures: {} {}",
                state.shade_model,
                crate::image_diff::save_for_inspection(&gl, "lighting", "gl"),
                crate::image_diff::save_for_inspection(&ours, "lighting", "ashlar"),
            );
        }
    });
}

/// The polygon-mode geometry shader (front faces filled, back faces as lines: a mix only the
/// shader draws) hands every lit and fogged attribute through: the filled front faces equal
/// the oracle at every shading frequency.
#[test]
fn the_polygon_mode_shader_path_lights_and_fogs_as_gl() {
    gpu(|r| {
        if !r.device().features().geometry_shader {
            eprintln!("skipped: no geometryShader, so no polygon-mode shader path");
            return;
        }
        let mut shading = Shading {
            materials: [shiny(); 2],
            fog_enabled: true,
            fog: Fog {
                mode: FogMode::Linear,
                color: [0.6, 0.7, 0.9, 1.0],
                start: 2.0,
                end: 12.0,
                ..Fog::default()
            },
            ..Shading::default()
        };
        shading.lights[0] = Light {
            position: [0.5, 1.0, -3.0, 1.0],
            attenuation: [0.6, 0.15, 0.05],
            ..white_light()
        };
        for shade_model in FREQUENCIES {
            let mut state = lit_state(shading, shade_model);
            state.polygon_mode = ashlar::render::FacePolygonModes {
                front: ashlar::gpu::state::PolygonMode::Fill,
                back: ashlar::gpu::state::PolygonMode::Line,
            };
            check(
                r,
                &format!("polygon-mode shader, {shade_model:?}"),
                &floor(),
                Mat4::IDENTITY,
                &state,
            );
        }
    });
}

/// Lit lines, native and stippled in the fragment shader: each drawn pixel of a horizontal
/// segment along a pixel row holds the vertices' lit colours interpolated at its centre.
#[test]
fn lit_lines_interpolate_the_lit_vertex_colours_on_the_native_and_stipple_paths() {
    for force_line_stipple_shader in [false, true] {
        let overrides = ashlar::render::PathOverrides {
            force_line_stipple_shader,
            ..Default::default()
        };
        crate::common::with_overrides(overrides, |r| {
            for stippled in [false, true] {
                check_lit_line(r, stippled, force_line_stipple_shader);
            }
        });
    }
}

fn check_lit_line(r: &mut Renderer, stippled: bool, shader: bool) {
    // Along the centres of pixel row 20 (GL window y 20.5).
    let y = (20.5 / H as f32) * 2.0 - 1.0;
    let (x0, x1) = (-0.8f32, 0.8f32);
    let ends = [
        Vertex::new([x0, y, -0.5], [1.0; 4]).with_normal([-0.6, 0.0, 0.8]),
        Vertex::new([x1, y, -0.5], [1.0; 4]).with_normal([0.6, 0.3, 0.74]),
    ];
    let mut shading = Shading {
        materials: [shiny(); 2],
        ..Shading::default()
    };
    shading.lights[0] = Light {
        position: [0.3, 0.2, 1.0, 0.0],
        ..white_light()
    };
    let mut state = lit_state(shading, ShadeModel::Smooth);
    if stippled {
        state.line_stipple = Some(ashlar::gpu::state::LineStipple {
            factor: 2,
            pattern: 0x0f0f,
        });
    }
    let lit_end = |v: &Vertex| {
        let d = |a: [f32; 3]| glam::DVec3::new(a[0].into(), a[1].into(), a[2].into());
        crate::lighting_oracle::lit(&state.shading, 0, d(v.position), d(v.normal), DVec4::ONE).0
    };
    let (c0, c1) = (lit_end(&ends[0]), lit_end(&ends[1]));
    let window_x = |x: f32| (f64::from(x) + 1.0) * 0.5 * f64::from(W);
    let image = draw_lines(r, &ends, &state);
    let mut drawn = 0;
    for (column, row, pixel) in image.enumerate_pixels() {
        if pixel.0 == [0, 0, 0, 0] {
            continue;
        }
        drawn += 1;
        let t = (f64::from(column) + 0.5 - window_x(x0)) / (window_x(x1) - window_x(x0));
        let expected = (c0 * (1.0 - t) + c1 * t) * 255.0;
        let got = DVec4::from_array(pixel.0.map(f64::from));
        let error = (got - expected).abs().max_element();
        // The rasterizer interpolates lines at the pixel's projection on the segment, which
        // for a segment along the row is its centre; a unit for rounding on top.
        assert!(
            error <= TOLERANCE + 1.0,
            "stippled {stippled} (shader {shader}) pixel ({column}, {row}): got {got:?}, expected {expected:?}"
        );
    }
    assert!(
        drawn > if stippled { 20 } else { 45 },
        "{drawn} pixels drawn"
    );
}

/// Lights, materials, the light model and fog parameters are uniforms: changing them between
/// draws creates no pipeline; only what changes the shader code (GL_LIGHTING, the shading
/// frequency, the fog mode and hint) does. And a draw whose blocks repeat the previous ones
/// streams no new copy.
#[test]
fn per_draw_shading_changes_cost_no_pipeline() {
    gpu(|r| {
        let target = r.create_target(W, H).expect("target");
        let vertices = floor();
        let base = {
            let mut shading = Shading {
                materials: [shiny(); 2],
                fog_enabled: true,
                fog: Fog {
                    mode: FogMode::Exp,
                    density: 0.1,
                    ..Fog::default()
                },
                ..Shading::default()
            };
            shading.lights[0] = white_light();
            lit_state(shading, ShadeModel::Smooth)
        };
        let draw_all = |r: &mut Renderer, states: &[RasterState]| {
            let mut pass = r.begin_pass(&target, &Clear::default()).expect("pass");
            for state in states {
                pass.draw(&Draw {
                    primitive: Primitive::Triangles,
                    vertices: &vertices,
                    edge_flags: None,
                    modelview: Mat4::IDENTITY,
                    projection: projection(),
                    state,
                })
                .expect("draw");
            }
            pass.end().expect("end");
            r.finish().expect("finish");
        };
        draw_all(r, &[base]);
        let created = r.stats().pipelines.created;
        let varied: Vec<RasterState> = (0..24)
            .map(|i| {
                let t = i as f32 / 24.0;
                let mut s = base;
                s.shading.materials[0].diffuse = [t, 1.0 - t, 0.5, 1.0];
                s.shading.materials[1].shininess = 100.0 * t;
                s.shading.lights[0].position = [t, 1.0, 0.5, 0.0];
                s.shading.lights[1 + i % 7] = Light {
                    enabled: i % 2 == 0,
                    ..Light::gl_default(1)
                };
                s.shading.model.two_side = i % 3 == 0;
                s.shading.model.local_viewer = i % 4 == 0;
                s.shading.color_material = (i % 5 == 0).then_some(ColorMaterial {
                    faces: Faces::Front,
                    mode: ColorMaterialMode::Specular,
                });
                s.shading.materials[0].specular_model = [
                    SpecularModel::Blinn,
                    SpecularModel::Phong,
                    SpecularModel::Schlick,
                ][i % 3];
                s.shading.fog.color = [t, t, t, 1.0];
                s.shading.fog.density = 0.05 + t;
                s
            })
            .collect();
        draw_all(r, &varied);
        assert_eq!(
            r.stats().pipelines.created,
            created,
            "uniform changes made pipelines"
        );
        // The shader variants do make pipelines.
        let mut per_fragment = base;
        per_fragment.shade_model = ShadeModel::Phong;
        let mut linear = base;
        linear.shading.fog.mode = FogMode::Linear;
        linear.shading.fog.end = 10.0;
        draw_all(r, &[per_fragment, linear]);
        assert_eq!(r.stats().pipelines.created, created + 2);
        // Repeated blocks are bound again, not streamed again.
        let before = r.stats().bytes_streamed;
        draw_all(r, &[base; 10]);
        let streamed = r.stats().bytes_streamed - before;
        let vertex_bytes = (10 * vertices.len() * std::mem::size_of::<Vertex>()) as u64;
        let blocks = (std::mem::size_of::<ashlar::gpu::shader::DrawBlock>()
            + std::mem::size_of::<ashlar::gpu::shader::LightingBlock>())
            as u64;
        assert_eq!(
            streamed,
            vertex_bytes + blocks,
            "one copy of each block for ten draws"
        );
    });
}

fn draw_lines(r: &mut Renderer, ends: &[Vertex], state: &RasterState) -> RgbaImage {
    render_draw(
        r,
        Primitive::Lines,
        ends,
        (Mat4::IDENTITY, unit_ortho()),
        state,
    )
}

/// A flat lit line takes the colour lit at its provoking (last) vertex, and its fog
/// coordinate stays interpolated (flat shading selects colours only): the same pixels with
/// VK_EXT_provoking_vertex and with the expansion fallback (which draws lit segments from
/// their provoking vertex; an end fragment may differ, as a reversed line's may).
#[test]
fn flat_lit_fogged_lines_are_lit_at_the_provoking_vertex_on_every_path() {
    let y = (20.5 / H as f32) * 2.0 - 1.0;
    let ends = [
        Vertex::new([-0.8, y, 0.0], [1.0; 4]).with_fog_coord(0.0),
        Vertex::new([0.8, y, 0.0], [1.0; 4]).with_fog_coord(10.0),
    ];
    let mut shading = Shading {
        materials: [shiny(); 2],
        fog_enabled: true,
        fog: Fog {
            mode: FogMode::Linear,
            start: 0.0,
            end: 10.0,
            coord: FogCoord::FogCoord,
            ..Fog::default()
        },
        ..Shading::default()
    };
    // Near the provoking vertex, strongly attenuated: the two ends light very differently.
    shading.lights[0] = Light {
        position: [0.8, y + 0.05, 0.3, 1.0],
        attenuation: [0.2, 1.5, 0.0],
        ..white_light()
    };
    let state = lit_state(shading, ShadeModel::Flat);
    // A stipple with every bit set takes the stipple path without hiding a fragment.
    let solid_stipple = RasterState {
        line_stipple: Some(ashlar::gpu::state::LineStipple {
            factor: 1,
            pattern: 0xffff,
        }),
        ..state
    };
    let mut images = Vec::new();
    let paths = [
        (PathOverrides::default(), state),
        (
            PathOverrides {
                force_flat_expansion: true,
                ..Default::default()
            },
            state,
        ),
        (
            PathOverrides {
                force_line_stipple_shader: true,
                ..Default::default()
            },
            solid_stipple,
        ),
    ];
    for (overrides, state) in paths {
        crate::common::with_overrides(overrides, |r| images.push(draw_lines(r, &ends, &state)));
    }
    let lit = crate::lighting_oracle::lit(
        &state.shading,
        0,
        glam::DVec3::new(0.8, f64::from(y), 0.0),
        glam::DVec3::Z,
        DVec4::ONE,
    )
    .0;
    let window_x = |x: f64| (x + 1.0) * 0.5 * f64::from(W);
    let row = H - 1 - 20;
    let names = [
        "provoking-vertex extension",
        "expansion",
        "line-stipple shader",
    ];
    for (path, image) in names.iter().zip(&images) {
        let mut checked = 0;
        for column in 0..W {
            let got = image.get_pixel(column, row).0;
            let x = f64::from(column) + 0.5;
            // Skip the two end fragments (which a reversed segment may swap).
            if got == [0, 0, 0, 0] || x < window_x(-0.8) + 1.0 || x > window_x(0.8) - 1.0 {
                continue;
            }
            checked += 1;
            let t = (x - window_x(-0.8)) / (window_x(0.8) - window_x(-0.8));
            // Fog colour black: the lit colour times the factor 1 - t.
            let expected = (lit.truncate() * (1.0 - t) * 255.0).extend(lit.w * 255.0);
            let error = (DVec4::from_array(got.map(f64::from)) - expected)
                .abs()
                .max_element();
            assert!(
                error <= TOLERANCE + 1.0,
                "{path}: column {column}: got {got:?}, expected {expected:?}"
            );
        }
        assert!(checked > 40, "{path}: {checked} pixels");
    }
}

/// The line-stipple shader draws a flat lit segment from its provoking vertex, with the
/// stipple counted from GL's first vertex as before: the same fragments as the unlit,
/// unreversed segment.
#[test]
fn reversed_flat_lit_stippled_lines_keep_their_pattern() {
    let y = (20.5 / H as f32) * 2.0 - 1.0;
    let ends = [
        Vertex::new([-0.83, y, 0.0], [1.0; 4]),
        Vertex::new([0.77, y, 0.0], [1.0; 4]),
    ];
    let mut shading = Shading {
        materials: [Material {
            emission: [1.0; 4],
            ..shiny()
        }; 2],
        ..Shading::default()
    };
    shading.lights[0] = white_light();
    let stipple = Some(ashlar::gpu::state::LineStipple {
        factor: 2,
        pattern: 0x31f5,
    });
    let lit = RasterState {
        line_stipple: stipple,
        ..lit_state(shading, ShadeModel::Flat)
    };
    let unlit = RasterState {
        shading: Shading::default(),
        ..lit
    };
    let overrides = PathOverrides {
        force_line_stipple_shader: true,
        ..Default::default()
    };
    crate::common::with_overrides(overrides, |r| {
        let drawn = |image: &RgbaImage| -> Vec<bool> {
            image.pixels().map(|p| p.0 != [0, 0, 0, 0]).collect()
        };
        let lit_image = draw_lines(r, &ends, &lit);
        let unlit_image = draw_lines(r, &ends, &unlit);
        let (a, b) = (drawn(&lit_image), drawn(&unlit_image));
        let count = a.iter().filter(|&&d| d).count();
        assert!(
            count > 20 && count < 90,
            "{count} fragments: a pattern, not all or none"
        );
        // The two may differ only in the end fragment a reversed segment may add or drop.
        let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(differing <= 2, "{differing} fragments differ");
    });
}

/// A singular modelview (glScalef(1, 1, 0), as squashing "shadows" use) has no inverse: Mesa
/// lights with the identity normal matrix, and so does Ashlar, instead of infinities.
#[test]
fn a_singular_modelview_lights_with_the_identity_normal_matrix() {
    let quad: Vec<Vertex> = [
        [-0.8, -0.8],
        [0.8, -0.8],
        [0.8, 0.8],
        [-0.8, -0.8],
        [0.8, 0.8],
        [-0.8, 0.8],
    ]
    .iter()
    .map(|&[x, y]| Vertex::new([x, y, 0.0], [1.0; 4]).with_normal([0.0, 0.0, 1.0]))
    .collect();
    let mut shading = Shading {
        materials: [shiny(); 2],
        ..Shading::default()
    };
    shading.lights[0] = Light {
        position: [0.3, 0.4, 1.0, 0.0],
        ..white_light()
    };
    let state = lit_state(shading, ShadeModel::Smooth);
    gpu(|r| {
        let draw = |r: &mut Renderer, modelview: Mat4| {
            render_draw(
                r,
                Primitive::Triangles,
                &quad,
                (modelview, unit_ortho()),
                &state,
            )
        };
        let squashed = draw(r, Mat4::from_scale(glam::Vec3::new(1.0, 1.0, 0.0)));
        let identity = draw(r, Mat4::IDENTITY);
        let centre = identity.get_pixel(W / 2, H / 2).0;
        assert!(centre[0] > 100, "the quad is lit: {centre:?}");
        assert!(squashed == identity, "the squashed quad is lit otherwise");
    });
}
