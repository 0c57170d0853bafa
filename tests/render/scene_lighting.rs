//! Lit and fogged scenes rendered and compared, pixel by pixel, with GL's lighting equation
//! (GL 2.1 §2.14.1) and fog blend (§3.10) evaluated here in f64: one scene per key family —
//! `[[light]]` and `[lighting]` with per-object materials and a moved camera, per-vertex
//! normals under flat shading, colour material, GLU's normals through per-fragment lighting,
//! and fog (linear, from the eye depth, and exp2, from the vertices' fog coordinates). Each
//! expectation's eye-space light vectors are worked out by hand from the camera, not taken
//! from the loader.
//!
//! Tolerance: one 8-bit level (the shaders' f32 arithmetic against f64, then rounding to
//! UNORM8), except where a tessellated sphere stands in for the analytic one (stated there).

use crate::common;

use common::*;
use glam::DVec3;

const SIZE: u32 = 64;

/// One light in eye space, as GL stores it.
#[derive(Clone, Copy)]
struct EyeLight {
    /// w = 0: the direction towards the light; else a point.
    position: [f64; 4],
    ambient: DVec3,
    diffuse: DVec3,
    specular: DVec3,
    spot_direction: DVec3,
    spot_exponent: f64,
    spot_cutoff: f64,
    attenuation: [f64; 3],
}

impl EyeLight {
    fn directional(towards: DVec3, diffuse: DVec3) -> Self {
        Self {
            position: [towards.x, towards.y, towards.z, 0.0],
            ambient: DVec3::ZERO,
            diffuse,
            specular: DVec3::ZERO,
            spot_direction: DVec3::NEG_Z,
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    }
}

#[derive(Clone, Copy)]
struct Surface {
    ambient: DVec3,
    diffuse: DVec3,
    specular: DVec3,
    emission: DVec3,
    shininess: f64,
}

impl Default for Surface {
    /// GL's initial material.
    fn default() -> Self {
        Self {
            ambient: DVec3::splat(0.2),
            diffuse: DVec3::splat(0.8),
            specular: DVec3::ZERO,
            emission: DVec3::ZERO,
            shininess: 0.0,
        }
    }
}

/// GL 2.1 (2.1)'s primary colour at eye-space `eye` with unit normal `n`, single colour
/// (specular summed in), Blinn's half vector, clamped to [0, 1].
fn gl_lighting(
    eye: DVec3,
    n: DVec3,
    m: &Surface,
    lights: &[EyeLight],
    global_ambient: DVec3,
    local_viewer: bool,
) -> DVec3 {
    let to_eye = if local_viewer {
        (-eye).normalize()
    } else {
        DVec3::Z
    };
    let mut c = m.emission + m.ambient * global_ambient;
    for light in lights {
        let [x, y, z, w] = light.position;
        let (vp, attenuation, spot) = if w == 0.0 {
            (DVec3::new(x, y, z).normalize(), 1.0, 1.0)
        } else {
            let to_light = DVec3::new(x, y, z) / w - eye;
            let d = to_light.length();
            let [k0, k1, k2] = light.attenuation;
            let vp = to_light / d;
            let spot = if light.spot_cutoff == 180.0 {
                1.0
            } else {
                let cos = (-vp).dot(light.spot_direction.normalize());
                if cos >= light.spot_cutoff.to_radians().cos() {
                    cos.max(0.0).powf(light.spot_exponent)
                } else {
                    0.0
                }
            };
            (vp, 1.0 / (k0 + k1 * d + k2 * d * d), spot)
        };
        let n_dot_l = n.dot(vp);
        let mut term = m.ambient * light.ambient + n_dot_l.max(0.0) * m.diffuse * light.diffuse;
        if n_dot_l > 0.0 {
            let h = (vp + to_eye).normalize();
            let f = if m.shininess == 0.0 {
                1.0
            } else {
                n.dot(h).max(0.0).powf(m.shininess)
            };
            term += f * m.specular * light.specular;
        }
        c += attenuation * spot * term;
    }
    c.clamp(DVec3::ZERO, DVec3::ONE)
}

fn to_rgba8(c: DVec3) -> [u8; 4] {
    rgba8([c.x as f32, c.y as f32, c.z as f32, 1.0])
}

/// Every channel within `levels` of the expectation.
fn near(got: [u8; 4], want: [u8; 4], levels: u8) -> bool {
    got.iter().zip(&want).all(|(g, w)| g.abs_diff(*w) <= levels)
}

fn render_scene(toml: &str) -> image::RgbaImage {
    let scene = ashlar::scene::parse(toml, std::path::Path::new("lit.toml"))
        .unwrap_or_else(|e| panic!("scene parses: {e}"));
    let mut out = None;
    gpu(|r| out = Some(scene.render(r).expect("renders")));
    out.expect("rendered")
}

/// Pixel centre (x, y) as the world point of the z = 0 plane under the scenes' `ortho`
/// of [-1, 1]².
fn world_xy(x: u32, y: u32) -> (f64, f64) {
    let unit = |i: u32| (i as f64 + 0.5) / SIZE as f64 * 2.0 - 1.0;
    (unit(x), unit(y))
}

/// `[output]` and `[camera]` of the scenes: glOrtho over [-1, 1]², looking along −z from
/// `eye` on the z axis (gluLookAt, near 1 and far 10 in front of it), or with no gluLookAt
/// (near −1, far 1).
fn head(eye_z: Option<f64>) -> String {
    let (look_at, near, far) = match eye_z {
        Some(z) => (
            format!("look_at = {{ eye = [0, 0, {z}], center = [0, 0, 0], up = [0, 1, 0] }}\n"),
            1,
            10,
        ),
        None => (String::new(), -1, 1),
    };
    format!(
        "[output]\nwidth = {SIZE}\nheight = {SIZE}\n\n[camera]\n{look_at}\
         projection = {{ ortho = {{ left = -1, right = 1, bottom = -1, top = 1, near = {near}, far = {far} }} }}\n"
    )
}

/// Checks every pixel `expected` gives a colour for against it within `levels`; returns how
/// many it checked.
fn check_pixels(
    image: &image::RgbaImage,
    levels: u8,
    expected: impl Fn(u32, u32) -> Option<[u8; 4]>,
) -> usize {
    let mut checked = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            if let Some(want) = expected(x, y) {
                let got = gl_pixel(image, x, y);
                assert!(
                    near(got, want, levels),
                    "({x}, {y}): {got:?}, expected {want:?}"
                );
                checked += 1;
            }
        }
    }
    checked
}

#[test]
fn world_lights_lit_through_a_moved_camera_match_gls_equation() {
    // gluLookAt(eye (5, 0, 0), centre 0, up +y): eye coordinates of a world direction d are
    // (−d_z, d_y, d_x) (worked out in tests/cpu/scene_lighting.rs). The quad in the plane
    // x = 0 faces the camera: its world normal (1, 0, 0) is eye +z, and the light's world
    // direction (1, 1, 0) is eye (0, 1, 1)/√2. Left half: material colours; right half:
    // glColorMaterial(GL_DIFFUSE) with green vertex colours.
    let image = render_scene(&format!(
        r#"[output]
width = {SIZE}
height = {SIZE}

[camera]
look_at = {{ eye = [5, 0, 0], center = [0, 0, 0], up = [0, 1, 0] }}
projection = {{ ortho = {{ left = -1, right = 1, bottom = -1, top = 1, near = 1, far = 10 }} }}

[state]
lighting = true

[lighting]
global_ambient = [0.2, 0.2, 0.2, 1]

[[light]]
position = [1, 1, 0, 0]
diffuse = [1, 1, 1, 1]
ambient = [0.1, 0.1, 0.1, 1]

[[object]]
primitive = "quads"
vertices = [[0, -1, 1], [0, -1, 0], [0, 1, 0], [0, 1, 1]]
normals = [[1, 0, 0]]
material = {{ diffuse = [0.8, 0.4, 0.2, 1], ambient = [0.5, 0.5, 0.5, 1], emission = [0, 0, 0.1, 1] }}

[[object]]
primitive = "quads"
vertices = [[0, -1, 0], [0, -1, -1], [0, 1, -1], [0, 1, 0]]
normals = [[1, 0, 0]]
colors = [[0, 1, 0]]
state = {{ color_material = "diffuse" }}
"#
    ));
    let light = EyeLight {
        ambient: DVec3::splat(0.1),
        ..EyeLight::directional(DVec3::new(0.0, 1.0, 1.0), DVec3::ONE)
    };
    let material = Surface {
        ambient: DVec3::splat(0.5),
        diffuse: DVec3::new(0.8, 0.4, 0.2),
        emission: DVec3::new(0.0, 0.0, 0.1),
        ..Surface::default()
    };
    let colour_material = Surface {
        diffuse: DVec3::new(0.0, 1.0, 0.0),
        ..Surface::default()
    };
    let lit = |m: &Surface| {
        // Directional light, infinite viewer: the same colour at every point of the plane.
        gl_lighting(DVec3::ZERO, DVec3::Z, m, &[light], DVec3::splat(0.2), false)
    };
    let (left, right) = (to_rgba8(lit(&material)), to_rgba8(lit(&colour_material)));
    // The wrong variant, the light left in world space (eye (1, 1, 0)·n = 0): ambient only.
    let unmoved = EyeLight::directional(DVec3::new(1.0, 1.0, 0.0), DVec3::ONE);
    let wrong = to_rgba8(gl_lighting(
        DVec3::ZERO,
        DVec3::Z,
        &material,
        &[EyeLight {
            ambient: DVec3::splat(0.1),
            ..unmoved
        }],
        DVec3::splat(0.2),
        false,
    ));
    assert!(!near(wrong, left, 10), "the oracle tells the two apart");
    // World z = 1 is eye x = −1: the first quad covers the left half.
    let checked = check_pixels(&image, 1, |x, _| {
        Some(if x < SIZE / 2 { left } else { right })
    });
    assert_eq!(checked, (SIZE * SIZE) as usize);
}

#[test]
fn a_spot_light_lit_per_fragment_matches_gls_equation_at_each_pixel() {
    // gluLookAt from (0, 0, 5): world p is eye p − (0, 0, 5). A positional spot light with
    // attenuation and a specular highlight, local viewer, shade model phong (per fragment).
    let image = render_scene(&format!(
        r#"{}

[state]
lighting = true
shade_model = "phong"

[lighting]
global_ambient = [0.05, 0.05, 0.05, 1]
local_viewer = true

[[light]]
position = [0.3, -0.2, 1.5, 1]
diffuse = [0.9, 0.9, 0.7, 1]
specular = [0.6, 0.6, 0.6, 1]
spot_direction = [-0.1, 0.1, -1]
spot_cutoff = 40
spot_exponent = 3
constant_attenuation = 0.8
linear_attenuation = 0.2
quadratic_attenuation = 0.1

[[object]]
primitive = "quads"
vertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
normals = [[0, 0, 1]]
material = {{ diffuse = [0.7, 0.5, 0.9, 1], specular = [1, 1, 1, 1], shininess = 20 }}
"#,
        head(Some(5.0))
    ));
    let light = EyeLight {
        position: [0.3, -0.2, 1.5 - 5.0, 1.0],
        ambient: DVec3::ZERO,
        diffuse: DVec3::new(0.9, 0.9, 0.7),
        specular: DVec3::splat(0.6),
        spot_direction: DVec3::new(-0.1, 0.1, -1.0),
        spot_exponent: 3.0,
        spot_cutoff: 40.0,
        attenuation: [0.8, 0.2, 0.1],
    };
    let material = Surface {
        diffuse: DVec3::new(0.7, 0.5, 0.9),
        specular: DVec3::ONE,
        shininess: 20.0,
        ..Surface::default()
    };
    let lit = std::cell::Cell::new(0);
    let checked = check_pixels(&image, 1, |x, y| {
        let (wx, wy) = world_xy(x, y);
        let eye = DVec3::new(wx, wy, -5.0);
        // Where the cone's edge crosses a pixel centre the f32 comparison may go either way;
        // those pixels are the only ones left out.
        let to_light = DVec3::new(0.3, -0.2, -3.5) - eye;
        let cos = (-to_light.normalize()).dot(light.spot_direction.normalize());
        if (cos - 40f64.to_radians().cos()).abs() < 1e-4 {
            return None;
        }
        let c = gl_lighting(eye, DVec3::Z, &material, &[light], DVec3::splat(0.05), true);
        lit.set(lit.get() + usize::from(c.x > 0.2));
        Some(to_rgba8(c))
    });
    // The cone lights part of the quad and leaves the rest at the ambient level.
    let (lit, dark) = (lit.get(), checked - lit.get());
    assert!(
        lit > 300 && dark > 300,
        "{lit} lit, {dark} outside the cone"
    );
}

#[test]
fn flat_shading_lights_with_the_provoking_vertexs_normal() {
    // Three normals on one triangle; GL_FLAT takes the last vertex's lit colour.
    let image = render_scene(&format!(
        r#"{}

[state]
lighting = true
shade_model = "flat"

[[light]]
position = [0, 0, 1, 0]

[[object]]
primitive = "triangles"
vertices = [[-1, -1, 0], [1, -1, 0], [-1, 1, 0]]
normals = [[1, 0, 0], [0, 1, 0], [0.6, 0, 0.8]]
"#,
        head(None)
    ));
    let light = EyeLight {
        specular: DVec3::ONE,
        ..EyeLight::directional(DVec3::Z, DVec3::ONE)
    };
    let want = to_rgba8(gl_lighting(
        DVec3::ZERO,
        DVec3::new(0.6, 0.0, 0.8),
        &Surface::default(),
        &[light],
        DVec3::splat(0.2),
        false,
    ));
    // Inside the triangle by a pixel's margin: x + y < 0 in world units.
    let inside = check_pixels(&image, 0, |x, y| {
        let (wx, wy) = world_xy(x, y);
        (wx + wy < -0.05).then_some(want)
    });
    assert!(inside > 1500, "{inside}");
}

#[test]
fn a_glu_sphere_lit_per_fragment_shows_its_own_normals() {
    // A headlight (GL's initial light 0: eye (0, 0, 1, 0), white) on a white-diffuse sphere
    // seen along −z: the diffuse term is n_z = √(1 − r²/R²) at the pixel.
    let radius = 0.9;
    let image = render_scene(&format!(
        r#"{}

[state]
lighting = true
normalize = true
shade_model = "phong"
depth_test = true

[lighting]
global_ambient = [0, 0, 0, 1]

[[light]]

[[object]]
shape = {{ glu_sphere = {{ radius = {radius}, slices = 48, stacks = 24 }} }}
material = {{ diffuse = [1, 1, 1, 1] }}
"#,
        head(None)
    ));
    // Tolerance: the 48 × 24 facets (7.5°) stand in for the sphere. Interpolated normals,
    // renormalized, deviate from the sphere's at the same pixel by about the facet's sagitta
    // over the radius, (7.5° in radians)²/8 ≈ 0.002, growing with 1/n_z towards the rim;
    // within r < 0.8 R that is below 0.01: 3 levels.
    const LEVELS: u8 = 3;
    let off_flat = std::cell::Cell::new(0);
    let checked = check_pixels(&image, LEVELS, |x, y| {
        let (wx, wy) = world_xy(x, y);
        let r2 = (wx * wx + wy * wy) / (radius * radius);
        let want = (r2 < 0.64).then(|| to_rgba8(DVec3::splat((1.0 - r2).sqrt())))?;
        // A sphere whose vertices kept the current normal (0, 0, 1) would be white here.
        off_flat.set(off_flat.get() + usize::from(!near(to_rgba8(DVec3::ONE), want, LEVELS)));
        Some(want)
    });
    let off_flat = off_flat.get();
    assert!(
        checked > 1000 && off_flat > 500,
        "{checked} checked, {off_flat} tell normals apart"
    );
}

#[test]
fn fog_blends_towards_its_colour_by_depth_or_fog_coordinate() {
    // gluLookAt from (0, 0, 5): the quads at world z = −2 are 7 in front of the eye.
    // Left: linear fog from 2 to 12 by |z_eye|, f = (12 − 7)/10 = 0.5. Middle: fog = false.
    // Right: exp2 with density 0.5 from the fog coordinate 2: f = e^−(0.5·2)² = e^−1.
    let image = render_scene(&format!(
        r#"{}

[state]
fog = {{ mode = "linear", start = 2, end = 12, color = [0, 0, 1, 1] }}

[[object]]
primitive = "quads"
vertices = [[-1, -1, -2], [-0.5, -1, -2], [-0.5, 1, -2], [-1, 1, -2]]
colors = [[1, 0, 0]]

[[object]]
primitive = "quads"
vertices = [[-0.5, -1, -2], [0.5, -1, -2], [0.5, 1, -2], [-0.5, 1, -2]]
colors = [[1, 0, 0]]
state = {{ fog = false }}

[[object]]
primitive = "quads"
vertices = [[0.5, -1, -2], [1, -1, -2], [1, 1, -2], [0.5, 1, -2]]
colors = [[1, 0, 0]]
fog_coords = [2]
state = {{ fog = {{ mode = "exp2", density = 0.5, coord = "fog_coord" }} }}
"#,
        head(Some(5.0))
    ));
    let blend = |f: f64| DVec3::new(f, 0.0, 1.0 - f);
    let (linear, exp2) = (to_rgba8(blend(0.5)), to_rgba8(blend((-1.0f64).exp())));
    let red = to_rgba8(DVec3::X);
    check_pixels(&image, 1, |x, _| {
        Some(match x {
            0..16 => linear,
            16..48 => red,
            _ => exp2,
        })
    });
}
