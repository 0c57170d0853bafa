//! A CPU oracle for GL's lighting and fog, in f64, written from the GL 1.x specification
//! (§2.14.1, §3.10) and the textbook's 5.17, sharing no code with the shaders: the lit colour
//! of a point, the fog factor, and what a pixel of a triangle should hold under each shading
//! frequency (per-vertex values interpolated perspective-correctly, per-fragment values
//! evaluated at the exact eye-space point under the pixel centre).

use ashlar::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, Fog, FogCoord, FogMode, Light, Material, Shading,
    SpecularModel,
};
use glam::{DMat4, DVec2, DVec3, DVec4, Mat4};

fn d3(v: [f32; 3]) -> DVec3 {
    DVec3::new(v[0].into(), v[1].into(), v[2].into())
}

fn d4(v: [f32; 4]) -> DVec4 {
    DVec4::new(v[0].into(), v[1].into(), v[2].into(), v[3].into())
}

/// The material of one face with glColorMaterial's replacement done.
fn effective_material(shading: &Shading, face: usize, color: DVec4) -> [DVec4; 4] {
    let m: &Material = &shading.materials[face];
    let mut colors = [d4(m.ambient), d4(m.diffuse), d4(m.specular), d4(m.emission)];
    if let Some(ColorMaterial { faces, mode }) = shading.color_material {
        let applies = matches!(
            (faces, face),
            (Faces::FrontAndBack, _) | (Faces::Front, 0) | (Faces::Back, 1)
        );
        if applies {
            let slots: &[usize] = match mode {
                ColorMaterialMode::Ambient => &[0],
                ColorMaterialMode::Diffuse => &[1],
                ColorMaterialMode::AmbientAndDiffuse => &[0, 1],
                ColorMaterialMode::Specular => &[2],
                ColorMaterialMode::Emission => &[3],
            };
            for &slot in slots {
                colors[slot] = color;
            }
        }
    }
    colors
}

/// GL's lit colour at eye-space point `p` with eye-space normal `n` (used as given: the
/// caller normalizes where GL does), face 0 (front) or 1 (back, `n` already negated):
/// (primary RGBA, secondary RGB), both clamped as GL clamps them.
pub fn lit(shading: &Shading, face: usize, p: DVec3, n: DVec3, color: DVec4) -> (DVec4, DVec3) {
    let [ambient, diffuse, specular, emission] = effective_material(shading, face, color);
    let material = &shading.materials[face];
    let shininess = f64::from(material.shininess);
    let v = if shading.model.local_viewer {
        (-p).normalize()
    } else {
        DVec3::Z
    };
    let mut sum =
        emission.truncate() + ambient.truncate() * d4(shading.model.global_ambient).truncate();
    let mut specular_sum = DVec3::ZERO;
    for light in shading.lights.iter().filter(|l| l.enabled) {
        let Light {
            position,
            spot_direction,
            spot_exponent,
            spot_cutoff,
            attenuation: [k0, k1, k2],
            ..
        } = *light;
        let position = d4(position);
        let (l, attenuation) = if position.w == 0.0 {
            // Directional: not attenuated.
            (position.truncate().normalize(), 1.0)
        } else {
            let to_light = position.truncate() / position.w - p;
            let d = to_light.length();
            let l = to_light / d;
            (
                l,
                1.0 / (f64::from(k0) + f64::from(k1) * d + f64::from(k2) * d * d),
            )
        };
        // GL's spot factor, for every light with a cutoff other than 180.
        let spot = if spot_cutoff == 180.0 {
            1.0
        } else {
            let cos_angle = (-l).dot(d3(spot_direction).normalize());
            if cos_angle >= f64::from(spot_cutoff).to_radians().cos() {
                cos_angle.max(0.0).powf(spot_exponent.into())
            } else {
                0.0
            }
        };
        let factor = attenuation * spot;
        let n_dot_l = n.dot(l);
        let term = ambient.truncate() * d4(light.ambient).truncate()
            + n_dot_l.max(0.0) * diffuse.truncate() * d4(light.diffuse).truncate();
        let mut highlight = DVec3::ZERO;
        if n_dot_l > 0.0 {
            let power = |t: f64| {
                if shininess == 0.0 {
                    1.0
                } else {
                    t.powf(shininess)
                }
            };
            let r = 2.0 * n_dot_l * n - l;
            let s = match material.specular_model {
                SpecularModel::Blinn => power(n.dot((l + v).normalize()).max(0.0)),
                SpecularModel::Phong => power(r.dot(v).max(0.0)),
                SpecularModel::Schlick => {
                    let t = r.dot(v).max(0.0);
                    t / (shininess - shininess * t + t)
                }
            };
            highlight = s * specular.truncate() * d4(light.specular).truncate();
        }
        sum += factor * term;
        specular_sum += factor * highlight;
    }
    let clamp = |c: DVec3| c.clamp(DVec3::ZERO, DVec3::ONE);
    let alpha = diffuse.w.clamp(0.0, 1.0);
    if shading.model.separate_specular {
        (clamp(sum).extend(alpha), clamp(specular_sum))
    } else {
        (clamp(sum + specular_sum).extend(alpha), DVec3::ZERO)
    }
}

/// GL's fog factor at distance `c`, clamped to [0, 1].
pub fn fog_factor(fog: &Fog, c: f64) -> f64 {
    let (start, end, density) = (
        f64::from(fog.start),
        f64::from(fog.end),
        f64::from(fog.density),
    );
    let f = match fog.mode {
        FogMode::Linear => (end - c) / (end - start),
        FogMode::Exp => (-density * c).exp(),
        FogMode::Exp2 => (-(density * c).powi(2)).exp(),
    };
    f.clamp(0.0, 1.0)
}

/// The fog distance of eye-space point `p` (fog coordinate `coord`).
pub fn fog_distance(fog: &Fog, p: DVec3, coord: f64) -> f64 {
    match fog.coord {
        FogCoord::Depth => p.z.abs(),
        FogCoord::Radial => p.length(),
        FogCoord::FogCoord => coord,
    }
}

/// One vertex of an oracle triangle: object-space position and normal, colour, fog coordinate.
#[derive(Clone, Copy, Debug)]
pub struct OracleVertex {
    pub position: DVec3,
    pub normal: DVec3,
    pub color: DVec4,
    pub fog_coord: f64,
}

impl OracleVertex {
    pub fn of(v: &ashlar::gpu::Vertex) -> Self {
        Self {
            position: d3(v.position),
            normal: d3(v.normal),
            color: d4(v.color),
            fog_coord: v.fog_coord.into(),
        }
    }
}

/// How a triangle is shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frequency {
    /// GL_SMOOTH: lit per vertex, interpolated.
    Gouraud,
    /// GL_FLAT: the last vertex's lit colour.
    Flat,
    /// Per fragment.
    Phong,
}

/// What the oracle knows of a pixel: its expected RGBA in [0, 1], or `None` when the pixel
/// centre lies within `margin` pixels of the triangle's edges or outside (edge pixels depend on
/// rasterization rules the oracle does not model).
pub struct PixelOracle<'a> {
    pub shading: &'a Shading,
    pub modelview: Mat4,
    pub projection: Mat4,
    pub width: u32,
    pub height: u32,
    pub frequency: Frequency,
    /// GL_FOG_HINT = GL_FASTEST: the factor per vertex.
    pub fog_per_vertex: bool,
    pub margin: f64,
}

impl PixelOracle<'_> {
    fn eye(&self, p: DVec3) -> DVec3 {
        let m = self.modelview.as_dmat4();
        let e = m * p.extend(1.0);
        e.truncate() / e.w
    }

    fn eye_normal(&self, n: DVec3) -> DVec3 {
        let m = glam::DMat3::from_mat4(self.modelview.as_dmat4());
        let n = m.inverse().transpose() * n;
        if self.shading.normalize {
            n.normalize()
        } else {
            n
        }
    }

    /// Window position (GL: x right, y up, pixels) of eye point `e`.
    fn window(&self, e: DVec3) -> DVec2 {
        let clip = self.projection.as_dmat4() * e.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        DVec2::new(
            (ndc.x + 1.0) * 0.5 * f64::from(self.width),
            (ndc.y + 1.0) * 0.5 * f64::from(self.height),
        )
    }

    /// The expected colour at image pixel (column, row), row 0 the top, for triangle `t`.
    pub fn pixel(&self, t: &[OracleVertex; 3], column: u32, row: u32) -> Option<DVec4> {
        let eye = t.map(|v| self.eye(v.position));
        let win = eye.map(|e| self.window(e));
        let centre = DVec2::new(
            f64::from(column) + 0.5,
            f64::from(self.height) - (f64::from(row) + 0.5),
        );
        // Signed area and edge distances in window space.
        let cross = |a: DVec2, b: DVec2, c: DVec2| (b - a).perp_dot(c - a);
        let area = cross(win[0], win[1], win[2]);
        if area.abs() < 1e-9 {
            return None;
        }
        for i in 0..3 {
            let (a, b) = (win[i], win[(i + 1) % 3]);
            let distance = cross(a, b, centre) / area.signum() / (b - a).length();
            if distance < self.margin {
                return None;
            }
        }
        // The eye-space point under the centre: the ray through it meets the triangle's plane.
        let inverse: DMat4 = self.projection.as_dmat4().inverse();
        let ndc = DVec2::new(
            centre.x / f64::from(self.width) * 2.0 - 1.0,
            centre.y / f64::from(self.height) * 2.0 - 1.0,
        );
        let unproject = |z: f64| {
            let p = inverse * DVec4::new(ndc.x, ndc.y, z, 1.0);
            p.truncate() / p.w
        };
        let (a, b) = (unproject(-1.0), unproject(1.0));
        let normal = (eye[1] - eye[0]).cross(eye[2] - eye[0]);
        let s = normal.dot(eye[0] - a) / normal.dot(b - a);
        let p = a + s * (b - a);
        // Perspective-correct barycentrics: those of the eye-space point.
        let total = normal.length_squared();
        let weight = |i: usize| {
            let (q, r) = (eye[(i + 1) % 3], eye[(i + 2) % 3]);
            (q - p).cross(r - p).dot(normal) / total
        };
        let w = [weight(0), weight(1), weight(2)];
        let mix3 = |values: [DVec3; 3]| values[0] * w[0] + values[1] * w[1] + values[2] * w[2];
        let mix1 = |values: [f64; 3]| values[0] * w[0] + values[1] * w[1] + values[2] * w[2];
        let mix4 = |values: [DVec4; 3]| values[0] * w[0] + values[1] * w[1] + values[2] * w[2];
        // Facing as GL decides it: counter-clockwise in window space is front (glFrontFace
        // GL_CCW, the state these tests use).
        let back = area < 0.0 && self.shading.model.two_side;
        let face = usize::from(back);
        let sign = if back { -1.0 } else { 1.0 };
        let normals = t.map(|v| self.eye_normal(v.normal));
        let (mut color, secondary) = if !self.shading.lighting {
            match self.frequency {
                Frequency::Flat => (t[2].color, DVec3::ZERO),
                _ => (mix4(t.map(|v| v.color)), DVec3::ZERO),
            }
        } else {
            let at_vertex =
                |i: usize| lit(self.shading, face, eye[i], sign * normals[i], t[i].color);
            match self.frequency {
                Frequency::Flat => at_vertex(2),
                Frequency::Gouraud => {
                    let lits = [at_vertex(0), at_vertex(1), at_vertex(2)];
                    (mix4(lits.map(|l| l.0)), mix3(lits.map(|l| l.1)))
                }
                Frequency::Phong => {
                    // Per fragment the interpolated normal is made unit again.
                    let n = mix3(normals).normalize() * sign;
                    lit(self.shading, face, p, n, mix4(t.map(|v| v.color)))
                }
            }
        };
        color = (color.truncate() + secondary)
            .min(DVec3::ONE)
            .extend(color.w);
        if let Some(fog) = self.shading.active_fog() {
            let f = if self.fog_per_vertex {
                mix1(
                    [0, 1, 2].map(|i| fog_factor(&fog, fog_distance(&fog, eye[i], t[i].fog_coord))),
                )
            } else {
                let coord = mix1(t.map(|v| v.fog_coord));
                fog_factor(&fog, fog_distance(&fog, p, coord))
            };
            let rgb = color.truncate() * f + d4(fog.color).truncate() * (1.0 - f);
            color = rgb.extend(color.w);
        }
        Some(color)
    }
}
