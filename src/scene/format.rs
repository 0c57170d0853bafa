//! The scene file as written: serde types that mirror the TOML one to one. Validation and
//! meaning live in `load`.

use serde::de::{self, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};
use toml::Spanned;

use crate::geometry::Primitive;
use crate::gpu::state::{
    BlendEquation, BlendFactor, CompareFunc, CullFace, FrontFace, PolygonMode, ShadeModel,
    StencilOp,
};
use crate::render::shading::{FogCoord, FogMode, Hint, SpecularModel};

/// The whole file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSpec,
    /// `[camera]`.
    #[serde(default)]
    pub camera: CameraSpec,
    /// `[state]`: the state every object starts from.
    #[serde(default)]
    pub state: StateSpec,
    /// `[[object]]`, drawn in file order.
    #[serde(default, rename = "object")]
    pub objects: Vec<Spanned<ObjectSpec>>,
    /// `[reflection]`: a planar mirror.
    pub reflection: Option<Spanned<ReflectionSpec>>,
    /// `[shadow]`: a planar projected shadow.
    pub shadow: Option<Spanned<ShadowSpec>>,
    /// `[transparency]`: how transparent objects are drawn.
    pub transparency: Option<Spanned<TransparencySpec>>,
    /// `[lighting]`: glLightModel.
    pub lighting: Option<Spanned<LightModelSpec>>,
    /// `[[light]]`: GL_LIGHT0, GL_LIGHT1, … in file order, each enabled.
    #[serde(default, rename = "light")]
    pub lights: Vec<Spanned<LightSpec>>,
}

/// `[lighting]`: glLightModel.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightModelSpec {
    /// GL_LIGHT_MODEL_AMBIENT.
    pub global_ambient: Option<Spanned<Vec<f32>>>,
    /// GL_LIGHT_MODEL_TWO_SIDE.
    pub two_side: Option<bool>,
    /// GL_LIGHT_MODEL_LOCAL_VIEWER.
    pub local_viewer: Option<bool>,
    /// GL_LIGHT_MODEL_COLOR_CONTROL = GL_SEPARATE_SPECULAR_COLOR.
    pub separate_specular: Option<bool>,
}

/// `[[light]]`: one glLight, its position and spot direction in world space.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// GL_POSITION `[x, y, z, w]` in world space (w = 0: the direction towards the light).
    pub position: Option<Spanned<[f32; 4]>>,
    /// GL_AMBIENT.
    pub ambient: Option<Spanned<Vec<f32>>>,
    /// GL_DIFFUSE.
    pub diffuse: Option<Spanned<Vec<f32>>>,
    /// GL_SPECULAR.
    pub specular: Option<Spanned<Vec<f32>>>,
    /// GL_SPOT_DIRECTION in world space.
    pub spot_direction: Option<Spanned<[f32; 3]>>,
    /// GL_SPOT_EXPONENT, 0..=128.
    pub spot_exponent: Option<Spanned<f32>>,
    /// GL_SPOT_CUTOFF, 0..=90 or 180.
    pub spot_cutoff: Option<Spanned<f32>>,
    /// GL_CONSTANT_ATTENUATION, >= 0.
    pub constant_attenuation: Option<Spanned<f32>>,
    /// GL_LINEAR_ATTENUATION, >= 0.
    pub linear_attenuation: Option<Spanned<f32>>,
    /// GL_QUADRATIC_ATTENUATION, >= 0.
    pub quadratic_attenuation: Option<Spanned<f32>>,
}

/// `material = { .. }`, `front_material`, `back_material`: glMaterial's parameters.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// GL_AMBIENT.
    pub ambient: Option<Spanned<Vec<f32>>>,
    /// GL_DIFFUSE.
    pub diffuse: Option<Spanned<Vec<f32>>>,
    /// GL_SPECULAR.
    pub specular: Option<Spanned<Vec<f32>>>,
    /// GL_EMISSION.
    pub emission: Option<Spanned<Vec<f32>>>,
    /// GL_SHININESS, 0..=128.
    pub shininess: Option<Spanned<f32>>,
    /// The specular term: blinn (GL's), phong or schlick.
    pub specular_model: Option<SpecularModel>,
}

/// `color_material`: glEnable(GL_COLOR_MATERIAL) + glColorMaterial(GL_FRONT_AND_BACK, mode),
/// or "none" (glDisable).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorMaterialSpec {
    /// glDisable(GL_COLOR_MATERIAL).
    None,
    /// GL_AMBIENT.
    Ambient,
    /// GL_DIFFUSE.
    Diffuse,
    /// GL_SPECULAR.
    Specular,
    /// GL_EMISSION.
    Emission,
    /// GL_AMBIENT_AND_DIFFUSE.
    AmbientAndDiffuse,
}

/// A capability given as a table of its parameters (glEnable with them) or as `true | false`
/// (glEnable/glDisable, the parameters kept): `fog`, `alpha_test`.
#[derive(Clone, Debug)]
pub enum Toggle<T> {
    /// `key = true | false`.
    Enabled(bool),
    /// `key = { .. }`.
    Table(T),
}

/// `fog = { .. }` (glEnable(GL_FOG) with these parameters) or `fog = true | false`
/// (glEnable/glDisable(GL_FOG), the parameters kept).
pub type FogToggle = Toggle<FogSpec>;

/// `alpha_test = { func, ref }` (glEnable(GL_ALPHA_TEST) + glAlphaFunc) or
/// `alpha_test = true | false`.
pub type AlphaTestToggle = Toggle<AlphaTestSpec>;

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Toggle<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ToggleVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for ToggleVisitor<T> {
            type Value = Toggle<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a table of parameters, or true / false")
            }
            fn visit_bool<E: de::Error>(self, on: bool) -> Result<Toggle<T>, E> {
                Ok(Toggle::Enabled(on))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Toggle<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Toggle::Table)
            }
        }
        deserializer.deserialize_any(ToggleVisitor(std::marker::PhantomData))
    }
}

/// glAlphaFunc's parameters; a key left out keeps the inherited value.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaTestSpec {
    /// The comparison: never less equal lequal greater notequal gequal always.
    pub func: Option<CompareFunc>,
    /// The reference, in [0, 1].
    #[serde(rename = "ref")]
    pub reference: Option<Spanned<f32>>,
}

/// glFog's parameters and glHint(GL_FOG_HINT).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FogSpec {
    /// GL_FOG_MODE: linear, exp (GL's default), exp2.
    pub mode: Option<FogMode>,
    /// GL_FOG_COLOR, each in [0, 1].
    pub color: Option<Spanned<Vec<f32>>>,
    /// GL_FOG_START.
    pub start: Option<Spanned<f32>>,
    /// GL_FOG_END.
    pub end: Option<Spanned<f32>>,
    /// GL_FOG_DENSITY, >= 0.
    pub density: Option<Spanned<f32>>,
    /// glHint(GL_FOG_HINT): fastest, nicest, dont_care.
    pub hint: Option<Hint>,
    /// Where the distance comes from: depth, radial, fog_coord.
    pub coord: Option<FogCoord>,
}

/// `[reflection]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflectionSpec {
    /// Object index of the mirror polygon.
    pub mirror: Spanned<i64>,
    /// `[a, b, c, d]`: a x + b y + c z + d = 0 in world space.
    pub plane: Spanned<[f32; 4]>,
    /// Opacity of the mirror surface over the reflection (default 0.5).
    pub alpha: Option<Spanned<f32>>,
    /// Keep the reflection inside the mirror with the stencil buffer (default true).
    pub stencil: Option<bool>,
}

/// `[shadow]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadowSpec {
    /// Object index of the receiver.
    pub receiver: Spanned<i64>,
    /// `[a, b, c, d]` of the receiver's plane in world space.
    pub plane: Spanned<[f32; 4]>,
    /// `[x, y, z, w]`: a point light (w ≠ 0) or the direction towards the light (w = 0).
    pub light: Spanned<[f32; 4]>,
    /// Shadow colour `[r, g, b, a]` (default `[0, 0, 0, 0.5]`).
    pub color: Option<Spanned<[f32; 4]>>,
    /// Object indices that cast the shadow (default: all but the receiver).
    pub occluders: Option<Spanned<Vec<i64>>>,
    /// Darken each receiver pixel at most once and only on the receiver (default true).
    pub stencil: Option<bool>,
}

/// `method` of `[transparency]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransparencyMethod {
    /// Scene order, each object's own state.
    #[default]
    None,
    /// Opaque first, then transparent objects back to front.
    Sorted,
    /// Depth peeling.
    DepthPeeling,
}

/// `[transparency]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransparencySpec {
    /// The method (default "none").
    #[serde(default)]
    pub method: TransparencyMethod,
    /// Most depth-peeling layers (default 8).
    pub layers: Option<Spanned<i64>>,
}

/// `[output]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Width in pixels.
    pub width: Option<Spanned<i64>>,
    /// Height in pixels.
    pub height: Option<Spanned<i64>>,
    /// glClearColor.
    pub clear_color: Option<Spanned<[f32; 4]>>,
    /// glClearDepth.
    pub clear_depth: Option<Spanned<f32>>,
    /// glClearStencil.
    pub clear_stencil: Option<Spanned<i64>>,
}

/// `[camera]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// gluLookAt.
    pub look_at: Option<Spanned<LookAtSpec>>,
    /// The projection.
    pub projection: Option<Spanned<ProjectionSpec>>,
}

/// `look_at = { eye, center, up }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookAtSpec {
    /// Eye position.
    pub eye: [f32; 3],
    /// Point looked at.
    pub center: [f32; 3],
    /// Up direction.
    pub up: [f32; 3],
}

/// `projection = { perspective = {..} } | { ortho = {..} } | { frustum = {..} }`.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ProjectionSpec {
    /// gluPerspective.
    Perspective(PerspectiveSpec),
    /// glOrtho.
    Ortho(VolumeSpec),
    /// glFrustum.
    Frustum(VolumeSpec),
}

/// gluPerspective's parameters.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerspectiveSpec {
    /// Vertical field of view in degrees.
    pub fovy: f32,
    /// Width / height.
    pub aspect: f32,
    /// Near plane distance (> 0).
    pub near: f32,
    /// Far plane distance (> near).
    pub far: f32,
}

/// glOrtho's and glFrustum's parameters.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VolumeSpec {
    /// Left.
    pub left: f32,
    /// Right.
    pub right: f32,
    /// Bottom.
    pub bottom: f32,
    /// Top.
    pub top: f32,
    /// Near.
    pub near: f32,
    /// Far.
    pub far: f32,
}

/// `polygon_mode = { front, back }`.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonModeSpec {
    /// Front faces.
    pub front: Option<PolygonMode>,
    /// Back faces.
    pub back: Option<PolygonMode>,
}

/// `blend = { src, dst, equation, src_alpha, dst_alpha, equation_alpha, color }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendSpec {
    /// Source factor (glBlendFunc; of RGB with glBlendFuncSeparate).
    pub src: BlendFactor,
    /// Destination factor (of RGB when `dst_alpha` is given).
    pub dst: BlendFactor,
    /// Equation (glBlendEquation; of RGB when `equation_alpha` is given; default "add").
    #[serde(default)]
    pub equation: BlendEquation,
    /// glBlendFuncSeparate's source alpha factor (default `src`).
    pub src_alpha: Option<BlendFactor>,
    /// glBlendFuncSeparate's destination alpha factor (default `dst`).
    pub dst_alpha: Option<BlendFactor>,
    /// glBlendEquationSeparate's alpha equation (default `equation`).
    pub equation_alpha: Option<BlendEquation>,
    /// glBlendColor `[r, g, b, a]`, each in [0, 1] (default GL's `[0, 0, 0, 0]`).
    pub color: Option<[f32; 4]>,
}

/// `stencil = { func, ref, value_mask, write_mask, fail, depth_fail, pass }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StencilSpec {
    /// glStencilFunc's function.
    pub func: Option<CompareFunc>,
    /// Reference value, 0..=255.
    #[serde(rename = "ref")]
    pub reference: Option<i64>,
    /// glStencilFunc's mask, 0..=255.
    pub value_mask: Option<i64>,
    /// glStencilMask, 0..=255.
    pub write_mask: Option<i64>,
    /// glStencilOp sfail.
    pub fail: Option<StencilOp>,
    /// glStencilOp dpfail.
    pub depth_fail: Option<StencilOp>,
    /// glStencilOp dppass.
    pub pass: Option<StencilOp>,
}

/// `[state]` or an object's `state = {..}`: every key optional; unset keys inherit.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// glEnable(GL_DEPTH_TEST).
    pub depth_test: Option<bool>,
    /// glDepthFunc.
    pub depth_func: Option<CompareFunc>,
    /// glDepthMask.
    pub depth_mask: Option<bool>,
    /// glDepthRange.
    pub depth_range: Option<Spanned<[f32; 2]>>,
    /// glCullFace (with GL_CULL_FACE).
    pub cull_face: Option<CullFace>,
    /// glFrontFace.
    pub front_face: Option<FrontFace>,
    /// glPolygonMode per face.
    pub polygon_mode: Option<PolygonModeSpec>,
    /// glShadeModel.
    pub shade_model: Option<ShadeModel>,
    /// glLineWidth.
    pub line_width: Option<Spanned<f32>>,
    /// glPointSize.
    pub point_size: Option<Spanned<f32>>,
    /// glScissor (with GL_SCISSOR_TEST).
    pub scissor: Option<Spanned<[i64; 4]>>,
    /// glBlendFunc(Separate), glBlendEquation(Separate), glBlendColor (with GL_BLEND).
    pub blend: Option<Spanned<BlendSpec>>,
    /// glColorMask.
    pub color_mask: Option<[bool; 4]>,
    /// glStencilFunc/glStencilOp/glStencilMask (with GL_STENCIL_TEST).
    pub stencil: Option<Spanned<StencilSpec>>,
    /// glViewport.
    pub viewport: Option<Spanned<[i64; 4]>>,
    /// glLineStipple (with GL_LINE_STIPPLE).
    pub line_stipple: Option<Spanned<LineStippleSpec>>,
    /// glPolygonStipple (with GL_POLYGON_STIPPLE): 32 rows, bottom first, bit 31 leftmost.
    pub polygon_stipple: Option<Spanned<Vec<i64>>>,
    /// glEnable(GL_POINT_SMOOTH).
    pub point_smooth: Option<bool>,
    /// glClipPlane + GL_CLIP_PLANEi: up to six `[a, b, c, d]` in world space.
    pub clip_planes: Option<Spanned<Vec<[f32; 4]>>>,
    /// glEnable(GL_LIGHTING).
    pub lighting: Option<bool>,
    /// glEnable(GL_NORMALIZE).
    pub normalize: Option<bool>,
    /// glEnable(GL_RESCALE_NORMAL).
    pub rescale_normal: Option<bool>,
    /// glEnable(GL_COLOR_MATERIAL) + glColorMaterial(GL_FRONT_AND_BACK, mode).
    pub color_material: Option<ColorMaterialSpec>,
    /// glEnable(GL_FOG) + glFog, or glDisable(GL_FOG).
    pub fog: Option<Spanned<FogToggle>>,
    /// glEnable(GL_ALPHA_TEST) + glAlphaFunc, or glDisable(GL_ALPHA_TEST).
    pub alpha_test: Option<AlphaTestToggle>,
}

/// `line_stipple = { factor, pattern }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineStippleSpec {
    /// Repeat count per bit, 1..=256.
    pub factor: i64,
    /// 16-bit pattern, bit 0 first.
    pub pattern: i64,
}

/// One transform step, applied in GL order (each post-multiplies).
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TransformSpec {
    /// glTranslatef(x, y, z).
    Translate([f32; 3]),
    /// glRotatef(degrees, x, y, z).
    Rotate([f32; 4]),
    /// glScalef(x, y, z).
    Scale([f32; 3]),
    /// glMultMatrixf, column-major.
    Matrix([f32; 16]),
    /// Shear H_ij(s) (textbook 3.13): coordinate `axis` += `amount` × coordinate `by`.
    Shear(ShearSpec),
    /// Euler E(h, p, r) = R_z(r) R_x(p) R_y(h) (3.28), degrees.
    Euler([f32; 3]),
    /// Rotation by a quaternion [x, y, z, w] (normalised; zero is an error).
    Quat([f32; 4]),
    /// Rotation about an axis by Goldman's formula (3.37).
    AxisAngle(AxisAngleSpec),
    /// gluLookAt, multiplied onto the current matrix as GL does.
    LookAt(LookAtSpec),
}

/// `shear = { axis, by, amount }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSpec {
    /// The coordinate that changes: "x", "y" or "z".
    pub axis: AxisName,
    /// The coordinate it changes by (another axis).
    pub by: AxisName,
    /// The shear factor.
    pub amount: f32,
}

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisName {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// `axis_angle = { axis, degrees }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisAngleSpec {
    /// Rotation axis (non-zero, normalised).
    pub axis: [f32; 3],
    /// Angle in degrees, counter-clockwise looking down the axis.
    pub degrees: f32,
}

/// `[object.skin]`: vertex blending (textbook 3.69) applied to the object's vertices.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkinSpec {
    /// The bones, parents before children.
    pub bones: Vec<BoneSpec>,
    /// Per vertex, up to four `[bone, weight]` pairs (normalised; negative or all-zero
    /// weights are errors).
    pub weights: Spanned<Vec<Vec<(i64, f32)>>>,
    /// The local transform of each bone (B_i = B_parent · L_i) — or use `keys` + `time`.
    pub pose: Option<Vec<Vec<TransformSpec>>>,
    /// Key poses at times, interpolated at `time` (translation and scale linearly, rotation
    /// by slerp).
    pub keys: Option<Vec<SkinKeySpec>>,
    /// The time `keys` are evaluated at.
    pub time: Option<f32>,
}

/// One bone.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoneSpec {
    /// M_i: the bone's frame in model space at bind time, as transform steps.
    #[serde(default)]
    pub bind: Vec<TransformSpec>,
    /// Index of the parent bone (lower than this bone's).
    pub parent: Option<i64>,
}

/// A key pose.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkinKeySpec {
    /// Its time.
    pub time: f32,
    /// The local transform of each bone.
    pub pose: Vec<Vec<TransformSpec>>,
}

/// `[[object]]`: either `primitive` + `vertices`, a generated `shape`, or a loaded `mesh`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// glBegin's mode.
    pub primitive: Option<Primitive>,
    /// glVertex3f calls, in order.
    pub vertices: Option<Spanned<Vec<[f32; 3]>>>,
    /// A generated shape (GLU quadric, GLUT solid, Bézier evaluator, textbook model).
    pub shape: Option<Spanned<ShapeSpec>>,
    /// An OBJ, PLY or PLY.gz file (relative to the scene file) drawn as triangles.
    pub mesh: Option<Spanned<String>>,
    /// GLU draw style of a quadric: fill, line, point, silhouette.
    pub draw_style: Option<QuadricDrawStyle>,
    /// GLU normals of a quadric (none, flat, smooth), or glNormal per listed vertex.
    pub normals: Option<Spanned<NormalsSpec>>,
    /// glFogCoord per listed vertex, or one for all.
    pub fog_coords: Option<Spanned<Vec<f32>>>,
    /// glMaterial(GL_FRONT_AND_BACK, ..).
    pub material: Option<Spanned<MaterialSpec>>,
    /// glMaterial(GL_FRONT, ..), applied after `material`.
    pub front_material: Option<Spanned<MaterialSpec>>,
    /// glMaterial(GL_BACK, ..), applied after `material`.
    pub back_material: Option<Spanned<MaterialSpec>>,
    /// GLU orientation of a quadric: outside, inside.
    pub orientation: Option<QuadricOrientation>,
    /// gluQuadricTexture: generate texture coordinates.
    pub texture_coords: Option<bool>,
    /// Unit 0's texture coordinates: glTexCoord per listed vertex, or a mapping function.
    pub tex_coords: Option<Spanned<TexCoordsSpec>>,
    /// glMultiTexCoord: one `tex_coords` value per texture unit, from unit 0.
    pub tex_coords_units: Option<Spanned<Vec<TexCoordsSpec>>>,
    /// One colour for a shape, or "normal" to show its normals as colours (n/2 + 1/2).
    pub color: Option<Spanned<ColorSpec>>,
    /// Whether a shape's glEdgeFlag calls are honoured (default true; false draws every
    /// edge, as fig. 4.5(a)).
    pub edge_flags: Option<bool>,
    /// glColor per vertex, or one for all; RGB or RGBA.
    #[serde(default)]
    pub colors: Option<Spanned<Vec<Vec<f32>>>>,
    /// Modelling transform.
    #[serde(default)]
    pub transform: Vec<TransformSpec>,
    /// State overrides for this object.
    #[serde(default)]
    pub state: Option<StateSpec>,
    /// Vertex blending of the vertices.
    #[serde(default)]
    pub skin: Option<Spanned<SkinSpec>>,
}

/// `tex_coords = [[s], [s, t], [s, t, r], ...]` (one per vertex) or `tex_coords =
/// "spherical" | "cylindrical"` (the textbook's mapping functions).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum TexCoordsSpec {
    /// One coordinate list per vertex, 1 to 3 components.
    List(Vec<Vec<f32>>),
    /// A mapping function's name.
    Mapping(String),
}

/// `color = [r, g, b(, a)]` or `color = "normal"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum ColorSpec {
    /// A colour.
    Rgba(Vec<f32>),
    /// A keyword: "normal".
    Keyword(String),
}

/// GLU_FILL / GLU_LINE / GLU_POINT / GLU_SILHOUETTE.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadricDrawStyle {
    /// GLU_FILL.
    Fill,
    /// GLU_LINE.
    Line,
    /// GLU_POINT.
    Point,
    /// GLU_SILHOUETTE.
    Silhouette,
}

/// `normals`: a gluQuadricNormals keyword on glu_* shapes, a list of glNormal3f calls on
/// listed vertices; told apart by type.
#[derive(Clone, Debug)]
pub enum NormalsSpec {
    /// `normals = "none" | "flat" | "smooth"`.
    Quadric(QuadricNormals),
    /// `normals = [[x, y, z], ...]`.
    List(Vec<[f32; 3]>),
}

impl<'de> Deserialize<'de> for NormalsSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NormalsVisitor;
        impl<'de> Visitor<'de> for NormalsVisitor {
            type Value = NormalsSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "\"none\", \"flat\" or \"smooth\" (glu_* shapes) or [[x, y, z], ...] (listed vertices)",
                )
            }
            fn visit_str<E: de::Error>(self, keyword: &str) -> Result<NormalsSpec, E> {
                QuadricNormals::deserialize(keyword.into_deserializer()).map(NormalsSpec::Quadric)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<NormalsSpec, A::Error> {
                let mut list = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(normal) = seq.next_element::<[f32; 3]>()? {
                    list.push(normal);
                }
                Ok(NormalsSpec::List(list))
            }
        }
        deserializer.deserialize_any(NormalsVisitor)
    }
}

/// GLU_NONE / GLU_FLAT / GLU_SMOOTH.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadricNormals {
    /// GLU_NONE.
    None,
    /// GLU_FLAT.
    Flat,
    /// GLU_SMOOTH.
    Smooth,
}

/// GLU_OUTSIDE / GLU_INSIDE.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QuadricOrientation {
    /// GLU_OUTSIDE.
    Outside,
    /// GLU_INSIDE.
    Inside,
}

/// `shape = { name = { parameters } }`, named after the GL/GLU/GLUT call or textbook listing.
/// The fields are that call's parameters under their manual-page names (README "Scene
/// format" lists them).
#[allow(missing_docs)]
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// gluSphere.
    GluSphere {
        radius: f32,
        slices: i32,
        stacks: i32,
    },
    /// gluCylinder (a cone when top = 0).
    GluCylinder {
        base: f32,
        top: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    },
    /// gluDisk.
    GluDisk {
        inner: f32,
        outer: f32,
        slices: i32,
        loops: i32,
    },
    /// gluPartialDisk (angles in degrees).
    GluPartialDisk {
        inner: f32,
        outer: f32,
        slices: i32,
        loops: i32,
        start: f32,
        sweep: f32,
    },
    /// glutSolidSphere.
    GlutSolidSphere {
        radius: f32,
        slices: i32,
        stacks: i32,
    },
    /// glutWireSphere.
    GlutWireSphere {
        radius: f32,
        slices: i32,
        stacks: i32,
    },
    /// glutSolidCube.
    GlutSolidCube { size: f32 },
    /// glutWireCube.
    GlutWireCube { size: f32 },
    /// glutSolidCone.
    GlutSolidCone {
        base: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    },
    /// glutWireCone.
    GlutWireCone {
        base: f32,
        height: f32,
        slices: i32,
        stacks: i32,
    },
    /// glutSolidTorus.
    GlutSolidTorus {
        inner: f32,
        outer: f32,
        sides: i32,
        rings: i32,
    },
    /// glutWireTorus.
    GlutWireTorus {
        inner: f32,
        outer: f32,
        sides: i32,
        rings: i32,
    },
    /// glutSolidTetrahedron.
    GlutSolidTetrahedron {},
    /// glutWireTetrahedron.
    GlutWireTetrahedron {},
    /// glutSolidOctahedron.
    GlutSolidOctahedron {},
    /// glutWireOctahedron.
    GlutWireOctahedron {},
    /// glutSolidDodecahedron.
    GlutSolidDodecahedron {},
    /// glutWireDodecahedron.
    GlutWireDodecahedron {},
    /// glutSolidIcosahedron.
    GlutSolidIcosahedron {},
    /// glutWireIcosahedron.
    GlutWireIcosahedron {},
    /// glutSolidTeapot.
    GlutSolidTeapot { size: f32 },
    /// glutWireTeapot.
    GlutWireTeapot { size: f32 },
    /// glMap1 + glMapGrid1 + glEvalMesh1: a Bézier curve of any order.
    BezierCurve {
        /// Control points.
        points: Vec<[f32; 3]>,
        /// Grid segments (glMapGrid1's un).
        segments: i32,
        /// "line" or "point".
        #[serde(default = "line_mode")]
        mode: String,
    },
    /// glMap2 + glMapGrid2 + glEvalMesh2: a tensor-product Bézier surface.
    BezierSurface {
        /// Control net, rows of points (u along a row, v across rows).
        points: Vec<Vec<[f32; 3]>>,
        /// Grid segments in u and v.
        segments: [i32; 2],
        /// "fill", "line" or "point".
        #[serde(default = "fill_mode")]
        mode: String,
        /// glEnable(GL_AUTO_NORMAL) (default true): normals from the partial derivatives.
        auto_normal: Option<bool>,
        /// GL_MAP2_NORMAL's control net (rows as `points`), read when `auto_normal` is false.
        normal_map: Option<Vec<Vec<[f32; 3]>>>,
    },
    /// Listing 4.1: the cylinder mantle (quad strip, alternating colours) with fan caps.
    TextbookCylinder {
        radius: f32,
        height: f32,
        steps: i32,
    },
    /// Listing 4.2: the gear, with edge flags hiding the inner edges when drawn as lines.
    TextbookGear { teeth: i32, radius: f32 },
    /// Listings 5.2–5.4: the glass (outer and inner wall, bottom), the listing's parameters.
    TextbookGlass {},
    /// Listing 6.3's straw.
    TextbookStraw {
        sides: i32,
        radius: f32,
        height: f32,
    },
    /// Listing 6.2's cocktail umbrella.
    TextbookUmbrella {
        sides: i32,
        radius1: f32,
        radius2: f32,
        height: f32,
    },
}

fn line_mode() -> String {
    "line".into()
}

fn fill_mode() -> String {
    "fill".into()
}
