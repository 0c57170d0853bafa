//! GL's lighting and fog state (glLight, glLightModel, glMaterial, glColorMaterial, glFog,
//! glHint(GL_FOG_HINT)) as values, with GL's defaults, and the transformations GL applies when
//! the state is set: light positions and spot directions are stored in eye coordinates,
//! transformed by the modelview current at the call. [`crate::render::GlContext`] and the
//! scene loader both set lights through [`Shading::set_light_position`] and
//! [`Shading::set_spot_direction`], so the two paths cannot disagree. Pure: no device.
//!
//! The equation these values feed is evaluated in `shaders/shading.glsl` (the textbook's
//! 5.17, with GL's clamping); the std140 blocks the shaders read are packed by
//! [`crate::gpu::shader::LightingBlock::new`] and [`crate::gpu::shader::DrawBlock`].

use glam::{Mat4, Vec3, Vec4};

use crate::gpu::shader::{DrawBlock, LightBlock, LightingBlock, MaterialBlock};
use serde::{Deserialize, Serialize};

/// GL_MAX_LIGHTS of every device here: the lights live in a uniform block, not in push
/// constants, so the figure is the block's array size.
pub const MAX_LIGHTS: usize = 8;

/// A light's number, GL_LIGHT0 + i, below [`MAX_LIGHTS`]: the ops that name a light cannot
/// name one that does not exist.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LightIndex(usize);

impl LightIndex {
    /// GL_LIGHT0 + `i`, if `i < MAX_LIGHTS`.
    pub fn new(i: usize) -> Option<Self> {
        (i < MAX_LIGHTS).then_some(Self(i))
    }

    /// The index into [`Shading::lights`].
    pub fn get(self) -> usize {
        self.0
    }
}

/// The specular term of a material (L2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecularModel {
    /// Blinn's (n·h)^s with the half vector h (5.5–5.6): GL's own.
    #[default]
    Blinn,
    /// Phong's (r·v)^s with r the reflection of the light direction about n (5.3–5.4, as
    /// corrected in SPEC: r reflects l, not v).
    Phong,
    /// Schlick's rational approximation t / (s − s·t + t) of t^s, t = r·v (5.9).
    Schlick,
}

impl SpecularModel {
    /// The code `shaders/shading.glsl` switches on.
    pub fn code(self) -> u32 {
        match self {
            Self::Blinn => 0,
            Self::Phong => 1,
            Self::Schlick => 2,
        }
    }
}

/// One face's material (glMaterial).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// GL_AMBIENT.
    pub ambient: [f32; 4],
    /// GL_DIFFUSE; its alpha is the lit vertex's alpha.
    pub diffuse: [f32; 4],
    /// GL_SPECULAR.
    pub specular: [f32; 4],
    /// GL_EMISSION.
    pub emission: [f32; 4],
    /// GL_SHININESS, 0..=128.
    pub shininess: f32,
    /// Which specular term (Ashlar's addition; GL's is Blinn).
    pub specular_model: SpecularModel,
}

impl Default for Material {
    /// GL's initial material.
    fn default() -> Self {
        Self {
            ambient: [0.2, 0.2, 0.2, 1.0],
            diffuse: [0.8, 0.8, 0.8, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            emission: [0.0, 0.0, 0.0, 1.0],
            shininess: 0.0,
            specular_model: SpecularModel::Blinn,
        }
    }
}

/// One light (glLight), positions and directions in eye coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// glEnable(GL_LIGHTi).
    pub enabled: bool,
    /// GL_AMBIENT.
    pub ambient: [f32; 4],
    /// GL_DIFFUSE.
    pub diffuse: [f32; 4],
    /// GL_SPECULAR.
    pub specular: [f32; 4],
    /// GL_POSITION in eye coordinates; w = 0: a directional light shining from this
    /// direction.
    pub position: [f32; 4],
    /// GL_SPOT_DIRECTION in eye coordinates.
    pub spot_direction: [f32; 3],
    /// GL_SPOT_EXPONENT, 0..=128.
    pub spot_exponent: f32,
    /// GL_SPOT_CUTOFF in degrees: 0..=90, or 180 (no spot).
    pub spot_cutoff: f32,
    /// GL_CONSTANT_ATTENUATION, GL_LINEAR_ATTENUATION, GL_QUADRATIC_ATTENUATION (5.12).
    pub attenuation: [f32; 3],
}

impl Light {
    /// GL's initial light `index`: light 0 has white diffuse and specular colours, the others
    /// black; all are directional along +z of the eye, disabled.
    pub fn gl_default(index: usize) -> Self {
        let first = if index == 0 { 1.0 } else { 0.0 };
        Self {
            enabled: false,
            ambient: [0.0, 0.0, 0.0, 1.0],
            diffuse: [first, first, first, 1.0],
            specular: [first, first, first, 1.0],
            position: [0.0, 0.0, 1.0, 0.0],
            spot_direction: [0.0, 0.0, -1.0],
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    }
}

/// glLightModel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightModel {
    /// GL_LIGHT_MODEL_AMBIENT.
    pub global_ambient: [f32; 4],
    /// GL_LIGHT_MODEL_TWO_SIDE: back faces take the back material and the negated normal.
    pub two_side: bool,
    /// GL_LIGHT_MODEL_LOCAL_VIEWER: the eye direction is towards the eye, not +z.
    pub local_viewer: bool,
    /// GL_LIGHT_MODEL_COLOR_CONTROL = GL_SEPARATE_SPECULAR_COLOR: the specular term is
    /// added after texturing (here: after the primary colour is clamped).
    pub separate_specular: bool,
}

impl Default for LightModel {
    fn default() -> Self {
        Self {
            global_ambient: [0.2, 0.2, 0.2, 1.0],
            two_side: false,
            local_viewer: false,
            separate_specular: false,
        }
    }
}

/// Which faces a material call sets (GL_FRONT, GL_BACK, GL_FRONT_AND_BACK).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Faces {
    /// GL_FRONT.
    Front,
    /// GL_BACK.
    Back,
    /// GL_FRONT_AND_BACK.
    #[default]
    FrontAndBack,
}

impl Faces {
    /// Indices into [`Shading::materials`] (0 front, 1 back).
    pub fn indices(self) -> &'static [usize] {
        match self {
            Self::Front => &[0],
            Self::Back => &[1],
            Self::FrontAndBack => &[0, 1],
        }
    }
}

/// glColorMaterial's mode: which material colour the current colour replaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorMaterialMode {
    /// GL_AMBIENT.
    Ambient,
    /// GL_DIFFUSE.
    Diffuse,
    /// GL_SPECULAR.
    Specular,
    /// GL_EMISSION.
    Emission,
    /// GL_AMBIENT_AND_DIFFUSE (GL's default mode).
    AmbientAndDiffuse,
}

impl ColorMaterialMode {
    /// The code `shaders/shading.glsl` switches on (0 is "off").
    pub fn code(self) -> u32 {
        match self {
            Self::Ambient => 1,
            Self::Diffuse => 2,
            Self::Specular => 3,
            Self::Emission => 4,
            Self::AmbientAndDiffuse => 5,
        }
    }
}

/// glEnable(GL_COLOR_MATERIAL) + glColorMaterial(face, mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColorMaterial {
    /// The faces whose material follows the current colour.
    pub faces: Faces,
    /// Which colour of theirs.
    pub mode: ColorMaterialMode,
}

/// GL_FOG_MODE.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FogMode {
    /// f = (end − c) / (end − start).
    Linear,
    /// f = e^(−density·c) (GL's default mode).
    #[default]
    Exp,
    /// f = e^(−(density·c)²) (5.22, corrected).
    Exp2,
}

impl FogMode {
    /// The specialization constant of `shaders/shading.glsl` (0 is "no fog").
    pub fn code(self) -> u32 {
        match self {
            Self::Linear => 1,
            Self::Exp => 2,
            Self::Exp2 => 3,
        }
    }
}

/// Where fog takes its distance c from (GL_FOG_COORD_SRC, and GL_NV_fog_distance's radial
/// mode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FogCoord {
    /// |z_eye|, the eye-plane depth (GL_FRAGMENT_DEPTH: GL's default).
    #[default]
    Depth,
    /// The eye distance |p_eye| (GL_EYE_RADIAL_NV).
    Radial,
    /// The vertex's fog coordinate (GL_FOG_COORD, glFogCoord).
    FogCoord,
}

impl FogCoord {
    /// The code the shaders switch on.
    pub fn code(self) -> u32 {
        match self {
            Self::Depth => 0,
            Self::Radial => 1,
            Self::FogCoord => 2,
        }
    }
}

/// glHint's values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hint {
    /// GL_DONT_CARE.
    #[default]
    DontCare,
    /// GL_FASTEST.
    Fastest,
    /// GL_NICEST.
    Nicest,
}

/// glEnable(GL_FOG) + glFog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// GL_FOG_MODE.
    pub mode: FogMode,
    /// GL_FOG_COLOR (its alpha is unused: fog blends the RGB only).
    pub color: [f32; 4],
    /// GL_FOG_START.
    pub start: f32,
    /// GL_FOG_END.
    pub end: f32,
    /// GL_FOG_DENSITY, at least 0.
    pub density: f32,
    /// Where the distance comes from.
    pub coord: FogCoord,
    /// glHint(GL_FOG_HINT): GL_FASTEST evaluates the factor per vertex, the others per
    /// fragment.
    pub hint: Hint,
}

impl Default for Fog {
    /// GL's initial fog parameters.
    fn default() -> Self {
        Self {
            mode: FogMode::Exp,
            color: [0.0; 4],
            start: 0.0,
            end: 1.0,
            density: 1.0,
            coord: FogCoord::Depth,
            hint: Hint::DontCare,
        }
    }
}

impl Fog {
    /// Whether the factor is evaluated per vertex (GL_FASTEST) rather than per fragment.
    pub fn per_vertex(&self) -> bool {
        self.hint == Hint::Fastest
    }

    /// GL's fog factor at distance `c`, clamped to [0, 1]: 1 keeps the fragment's colour, 0
    /// is all fog.
    pub fn factor(&self, c: f32) -> f32 {
        let f = match self.mode {
            FogMode::Linear => (self.end - c) * linear_fog_scale(self),
            FogMode::Exp => (-self.density * c).exp(),
            FogMode::Exp2 => (-(self.density * c).powi(2)).exp(),
        };
        f.clamp(0.0, 1.0)
    }
}

/// The lighting and fog state of a draw: part of [`crate::render::RasterState`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// glEnable(GL_LIGHTING).
    pub lighting: bool,
    /// GL_LIGHT0 … GL_LIGHT7.
    pub lights: [Light; MAX_LIGHTS],
    /// glLightModel.
    pub model: LightModel,
    /// Front (0) and back (1) material.
    pub materials: [Material; 2],
    /// glEnable(GL_COLOR_MATERIAL) + glColorMaterial.
    pub color_material: Option<ColorMaterial>,
    /// glEnable(GL_NORMALIZE).
    pub normalize: bool,
    /// glEnable(GL_RESCALE_NORMAL).
    pub rescale_normal: bool,
    /// glEnable(GL_FOG).
    pub fog_enabled: bool,
    /// glFog and glHint(GL_FOG_HINT) (kept while fog is disabled, as GL keeps them).
    pub fog: Fog,
}

impl Default for Shading {
    fn default() -> Self {
        Self {
            lighting: false,
            lights: std::array::from_fn(Light::gl_default),
            model: LightModel::default(),
            materials: [Material::default(); 2],
            color_material: None,
            normalize: false,
            rescale_normal: false,
            fog_enabled: false,
            fog: Fog::default(),
        }
    }
}

impl Shading {
    /// glLightfv(GL_LIGHTi, GL_POSITION, position) under `modelview`: stored in eye
    /// coordinates.
    pub fn set_light_position(&mut self, index: usize, position: [f32; 4], modelview: Mat4) {
        self.lights[index].position = (modelview * Vec4::from(position)).to_array();
    }

    /// glLightfv(GL_LIGHTi, GL_SPOT_DIRECTION, direction) under `modelview`: GL transforms the
    /// direction by the modelview's upper 3×3.
    pub fn set_spot_direction(&mut self, index: usize, direction: [f32; 3], modelview: Mat4) {
        self.lights[index].spot_direction = modelview
            .transform_vector3(Vec3::from(direction))
            .to_array();
    }

    /// Applies glMaterial to `faces`.
    pub fn set_material(&mut self, faces: Faces, set: impl Fn(&mut Material)) {
        for &i in faces.indices() {
            set(&mut self.materials[i]);
        }
    }

    /// The lights as seen after `world` is applied before the view: every eye-space position
    /// and direction is moved by `view · world · view⁻¹` (R3: the mirrored scene is lit by
    /// mirrored lights).
    pub fn moved_lights(&self, view: Mat4, world: Mat4) -> Self {
        let motion = view * world * view.inverse();
        let mut moved = *self;
        for light in &mut moved.lights {
            light.position = (motion * Vec4::from(light.position)).to_array();
            light.spot_direction = motion
                .transform_vector3(Vec3::from(light.spot_direction))
                .to_array();
        }
        moved
    }

    /// Whether draws light or fog (and so read their own uniform blocks).
    pub fn is_active(&self) -> bool {
        self.lighting || self.fog_enabled
    }

    /// The fog of draws, if enabled.
    pub fn active_fog(&self) -> Option<Fog> {
        self.fog_enabled.then_some(self.fog)
    }

    /// Applies one GL call.
    pub fn apply(&mut self, op: ShadingOp, modelview: Mat4) {
        match op {
            ShadingOp::Lighting(on) => self.lighting = on,
            ShadingOp::LightEnabled(i, on) => self.lights[i.get()].enabled = on,
            ShadingOp::Light(i, param) => {
                let i = i.get();
                let light = &mut self.lights[i];
                match param {
                    LightParam::Ambient(c) => light.ambient = c,
                    LightParam::Diffuse(c) => light.diffuse = c,
                    LightParam::Specular(c) => light.specular = c,
                    LightParam::Position(p) => self.set_light_position(i, p, modelview),
                    LightParam::SpotDirection(d) => self.set_spot_direction(i, d, modelview),
                    LightParam::SpotExponent(e) => light.spot_exponent = e,
                    LightParam::SpotCutoff(c) => light.spot_cutoff = c,
                    LightParam::ConstantAttenuation(k) => light.attenuation[0] = k,
                    LightParam::LinearAttenuation(k) => light.attenuation[1] = k,
                    LightParam::QuadraticAttenuation(k) => light.attenuation[2] = k,
                }
            }
            ShadingOp::LightModel(param) => match param {
                LightModelParam::Ambient(c) => self.model.global_ambient = c,
                LightModelParam::TwoSide(on) => self.model.two_side = on,
                LightModelParam::LocalViewer(on) => self.model.local_viewer = on,
                LightModelParam::SeparateSpecular(on) => self.model.separate_specular = on,
            },
            ShadingOp::Material(faces, param) => self.set_material(faces, |m| match param {
                MaterialParam::Ambient(c) => m.ambient = c,
                MaterialParam::Diffuse(c) => m.diffuse = c,
                MaterialParam::AmbientAndDiffuse(c) => (m.ambient, m.diffuse) = (c, c),
                MaterialParam::Specular(c) => m.specular = c,
                MaterialParam::Emission(c) => m.emission = c,
                MaterialParam::Shininess(s) => m.shininess = s,
                MaterialParam::SpecularModel(model) => m.specular_model = model,
            }),
            ShadingOp::ColorMaterial(c) => self.color_material = c,
            ShadingOp::Normalize(on) => self.normalize = on,
            ShadingOp::RescaleNormal(on) => self.rescale_normal = on,
            ShadingOp::FogEnabled(on) => self.fog_enabled = on,
            ShadingOp::Fog(param) => match param {
                FogParam::Mode(mode) => self.fog.mode = mode,
                FogParam::Color(c) => self.fog.color = c,
                FogParam::Start(v) => self.fog.start = v,
                FogParam::End(v) => self.fog.end = v,
                FogParam::Density(v) => self.fog.density = v,
                FogParam::Coord(c) => self.fog.coord = c,
                FogParam::Hint(h) => self.fog.hint = h,
            },
        }
    }
}

/// One GL call that changes [`Shading`]: what [`crate::render::GlContext`] applies at once or
/// records into a display list, and what the scene loader applies. Positions and directions
/// are transformed by the modelview current when the op is applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadingOp {
    /// glEnable/glDisable(GL_LIGHTING).
    Lighting(bool),
    /// glEnable/glDisable(GL_LIGHTi).
    LightEnabled(LightIndex, bool),
    /// glLight(GL_LIGHTi, …).
    Light(LightIndex, LightParam),
    /// glLightModel.
    LightModel(LightModelParam),
    /// glMaterial.
    Material(Faces, MaterialParam),
    /// glEnable(GL_COLOR_MATERIAL) + glColorMaterial, or glDisable (`None`).
    ColorMaterial(Option<ColorMaterial>),
    /// glEnable/glDisable(GL_NORMALIZE).
    Normalize(bool),
    /// glEnable/glDisable(GL_RESCALE_NORMAL).
    RescaleNormal(bool),
    /// glEnable/glDisable(GL_FOG).
    FogEnabled(bool),
    /// glFog, glHint(GL_FOG_HINT).
    Fog(FogParam),
}

/// glLight's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum LightParam {
    Ambient([f32; 4]),
    Diffuse([f32; 4]),
    Specular([f32; 4]),
    /// Object coordinates of the call; stored in eye coordinates.
    Position([f32; 4]),
    /// Object coordinates of the call; stored in eye coordinates.
    SpotDirection([f32; 3]),
    SpotExponent(f32),
    SpotCutoff(f32),
    ConstantAttenuation(f32),
    LinearAttenuation(f32),
    QuadraticAttenuation(f32),
}

/// glLightModel's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum LightModelParam {
    Ambient([f32; 4]),
    TwoSide(bool),
    LocalViewer(bool),
    /// GL_LIGHT_MODEL_COLOR_CONTROL: GL_SEPARATE_SPECULAR_COLOR (true) or GL_SINGLE_COLOR.
    SeparateSpecular(bool),
}

/// glMaterial's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum MaterialParam {
    Ambient([f32; 4]),
    Diffuse([f32; 4]),
    AmbientAndDiffuse([f32; 4]),
    Specular([f32; 4]),
    Emission([f32; 4]),
    Shininess(f32),
    /// Ashlar's addition: the specular term.
    SpecularModel(SpecularModel),
}

/// glFog's parameters, and the fog hint.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum FogParam {
    Mode(FogMode),
    Color([f32; 4]),
    Start(f32),
    End(f32),
    Density(f32),
    /// GL_FOG_COORD_SRC (with the radial distance as a third source).
    Coord(FogCoord),
    /// glHint(GL_FOG_HINT).
    Hint(Hint),
}

/// Checks GL's ranges on the shading state; the error names the value and the range.
pub fn check(shading: &Shading) -> Result<(), String> {
    for (i, light) in shading.lights.iter().enumerate() {
        if !(0.0..=128.0).contains(&light.spot_exponent) {
            return Err(format!(
                "light[{i}].spot_exponent {}: expected 0..=128",
                light.spot_exponent
            ));
        }
        let cutoff = light.spot_cutoff;
        if !((0.0..=90.0).contains(&cutoff) || cutoff == 180.0) {
            return Err(format!(
                "light[{i}].spot_cutoff {cutoff}: expected 0..=90 or 180"
            ));
        }
        if light
            .attenuation
            .iter()
            .any(|&a| !(a >= 0.0 && a.is_finite()))
        {
            return Err(format!(
                "light[{i}] attenuation {:?}: expected finite values >= 0",
                light.attenuation
            ));
        }
    }
    for (face, material) in ["front", "back"].iter().zip(&shading.materials) {
        if !(0.0..=128.0).contains(&material.shininess) {
            return Err(format!(
                "{face} material shininess {}: expected 0..=128",
                material.shininess
            ));
        }
    }
    if let Some(fog) = shading.active_fog() {
        if !(fog.density >= 0.0 && fog.density.is_finite()) {
            return Err(format!("fog density {}: expected >= 0", fog.density));
        }
    }
    Ok(())
}

/// The lighting block of `shading` (std140, `shaders/shading.glsl`): the enabled lights
/// packed at the front in GL's order, their count, spot directions normalized, cos(cutoff)
/// precomputed. The shader's loop runs over the enabled lights only: a SIMD rasterizer such as
/// llvmpipe would evaluate every skipped light under a mask, a GPU branches per light.
///
/// Material slot 0 holds `shading`'s materials, slots 1… `vertex_materials` (the materials
/// glMaterial set between glBegin and glEnd, which vertices name in their flags); at most
/// [`crate::gpu::shader::MATERIAL_SLOTS`] − 1 of them are read.
pub fn lighting_block(shading: &Shading, vertex_materials: &[[Material; 2]]) -> LightingBlock {
    let mut block = LightingBlock::default();
    let mut count = 0u32;
    for light in shading.lights.iter().filter(|l| l.enabled) {
        let direction = Vec3::from(light.spot_direction).normalize_or_zero();
        let cos_cutoff = if light.spot_cutoff == 180.0 {
            -2.0
        } else {
            light.spot_cutoff.to_radians().cos()
        };
        let [k0, k1, k2] = light.attenuation;
        block.lights[count as usize] = LightBlock {
            ambient: light.ambient,
            diffuse: light.diffuse,
            specular: light.specular,
            position: light.position,
            spot: direction.extend(light.spot_exponent).to_array(),
            attenuation: [k0, k1, k2, cos_cutoff],
        };
        count += 1;
    }
    let slots = std::iter::once(&shading.materials).chain(vertex_materials);
    for (pair, faces) in block.materials.chunks_exact_mut(2).zip(slots) {
        for (out, m) in pair.iter_mut().zip(faces) {
            *out = MaterialBlock {
                ambient: m.ambient,
                diffuse: m.diffuse,
                specular: m.specular,
                emission: m.emission,
                params: [m.shininess, m.specular_model.code() as f32, 0.0, 0.0],
            };
        }
    }
    block.global_ambient = shading.model.global_ambient;
    block.model = [
        count,
        u32::from(shading.model.two_side),
        u32::from(shading.model.local_viewer),
        u32::from(shading.model.separate_specular),
    ];
    if let Some(cm) = shading.color_material {
        let faces = cm.faces.indices().iter().map(|&i| 1u32 << i).sum();
        block.color_material = [cm.mode.code(), faces, 0, 0];
    }
    block
}

/// 1 / (end − start) of linear fog, 1 where start = end (as Mesa).
fn linear_fog_scale(fog: &Fog) -> f32 {
    if fog.end == fog.start {
        1.0
    } else {
        1.0 / (fog.end - fog.start)
    }
}

/// The draw block of a draw under `modelview` (std140, `shaders/common.glsl`): the normal
/// matrix with GL_RESCALE_NORMAL's factor, the clip planes moved to object coordinates
/// (`object_clip_planes`), the fog parameters, glAlphaFunc's reference (clamped to [0, 1] as
/// GL clamps it).
pub fn draw_block(
    shading: &Shading,
    modelview: Mat4,
    clip_planes: [[f32; 4]; 6],
    alpha_reference: f32,
) -> DrawBlock {
    // GL leaves the inverse of a singular modelview (glScalef(1, 1, 0)) undefined; Mesa uses
    // the identity, and so does Ashlar, rather than lighting with infinities.
    let linear = glam::Mat3::from_mat4(modelview);
    let inverse = if linear.determinant().abs() > f32::MIN_POSITIVE && linear.is_finite() {
        linear.inverse()
    } else {
        glam::Mat3::IDENTITY
    };
    let normal_matrix = inverse.transpose();
    // GL_RESCALE_NORMAL: 1 / the length of the inverse modelview's third row (GL 2.1
    // §2.11.3), exact for uniform scales; GL_NORMALIZE makes it moot.
    let row = Vec3::new(inverse.x_axis.z, inverse.y_axis.z, inverse.z_axis.z);
    let rescale = if shading.rescale_normal && !shading.normalize && row.length() > 0.0 {
        1.0 / row.length()
    } else {
        1.0
    };
    let fog = shading.fog;
    let column = |v: Vec3| v.extend(0.0).to_array();
    DrawBlock {
        modelview: modelview.to_cols_array(),
        normal_matrix: [
            column(normal_matrix.x_axis),
            column(normal_matrix.y_axis),
            column(normal_matrix.z_axis),
        ],
        clip_planes,
        fog_color: fog.color,
        // GL raises no error for start = end; Mesa then scales by 1 (the factor is a step at
        // the end distance), and so does Ashlar. (The scene format refuses it: in a file it is
        // a typo.)
        fog_params: [fog.start, fog.end, fog.density, linear_fog_scale(&fog)],
        normal_params: [rescale, if shading.normalize { 1.0 } else { 0.0 }, 0.0, 0.0],
        codes: [fog.coord.code(), 0, 0, 0],
        alpha_params: [alpha_reference.clamp(0.0, 1.0), 0.0, 0.0, 0.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_gls() {
        let s = Shading::default();
        assert_eq!(s.lights[0].diffuse, [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(s.lights[1].diffuse, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(s.materials[0].diffuse, [0.8, 0.8, 0.8, 1.0]);
        assert_eq!(s.model.global_ambient, [0.2, 0.2, 0.2, 1.0]);
        assert!(check(&s).is_ok());
    }

    #[test]
    fn positions_are_moved_by_the_modelview_at_the_call() {
        let mut s = Shading::default();
        let mv = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0));
        s.set_light_position(0, [1.0, 0.0, 0.0, 1.0], mv);
        assert_eq!(s.lights[0].position, [1.0, 0.0, -5.0, 1.0]);
        // Directions ignore the translation.
        s.set_light_position(1, [0.0, 1.0, 0.0, 0.0], mv);
        assert_eq!(s.lights[1].position, [0.0, 1.0, 0.0, 0.0]);
        s.set_spot_direction(0, [0.0, 0.0, -1.0], mv);
        assert_eq!(s.lights[0].spot_direction, [0.0, 0.0, -1.0]);
    }

    #[test]
    fn the_lighting_block_packs_the_enabled_lights_in_order() {
        let mut s = Shading::default();
        for (i, shade) in [(2, 0.25), (5, 0.5)] {
            s.lights[i] = Light {
                enabled: true,
                diffuse: [shade, 0.0, 0.0, 1.0],
                spot_cutoff: 60.0,
                ..Light::gl_default(i)
            };
        }
        let block = lighting_block(&s, &[]);
        assert_eq!(block.model[0], 2);
        assert_eq!(block.lights[0].diffuse, [0.25, 0.0, 0.0, 1.0]);
        assert_eq!(block.lights[1].diffuse, [0.5, 0.0, 0.0, 1.0]);
        assert!(
            (block.lights[1].attenuation[3] - 0.5).abs() < 1e-6,
            "cos 60°"
        );
        assert_eq!(block.lights[2], LightBlock::default());
    }

    #[test]
    fn fog_factors_follow_the_three_formulas() {
        let linear = Fog {
            mode: FogMode::Linear,
            start: 2.0,
            end: 6.0,
            ..Fog::default()
        };
        assert_eq!(linear.factor(4.0), 0.5);
        assert_eq!(linear.factor(10.0), 0.0);
        let exp2 = Fog {
            mode: FogMode::Exp2,
            density: 0.5,
            ..Fog::default()
        };
        assert!((exp2.factor(2.0) - (-1.0f32).exp()).abs() < 1e-6);
    }

    #[test]
    fn ranges_are_checked() {
        let mut s = Shading::default();
        s.lights[2].spot_cutoff = 120.0;
        assert!(check(&s).is_err_and(|e| e.contains("light[2].spot_cutoff")));
        let mut s = Shading::default();
        s.materials[1].shininess = 200.0;
        assert!(check(&s).is_err_and(|e| e.contains("back material shininess")));
        let s = Shading {
            fog_enabled: true,
            fog: Fog {
                density: -1.0,
                ..Fog::default()
            },
            ..Shading::default()
        };
        assert!(check(&s).is_err_and(|e| e.contains("fog density")));
        // GL takes start = end (Mesa scales by 1).
        let step = Fog {
            mode: FogMode::Linear,
            start: 1.0,
            end: 1.0,
            ..Fog::default()
        };
        assert_eq!((step.factor(0.5), step.factor(1.5)), (0.5, 0.0));
    }
}
