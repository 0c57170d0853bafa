//! From TOML text to a validated [`Scene`]: every rule a scene must follow, each broken rule
//! reported with the file, the line and the key path.

use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use super::format::{
    AlphaTestToggle, AxisName, CameraSpec, ColorMaterialSpec, ColorSpec, FogToggle, LightModelSpec,
    LightSpec, LineStippleSpec, LookAtSpec, MaterialSpec, NormalsSpec, ObjectSpec, OutputSpec,
    ProjectionSpec, QuadricDrawStyle, QuadricNormals, QuadricOrientation, SceneFile, ShapeSpec,
    SkinSpec, StateSpec, TransformSpec, TransparencyMethod,
};
use super::{Error, Scene, SceneDraw, SceneObject};
use crate::geometry::Primitive;
use crate::gpu::state::{
    BlendState, ColorMask, LineStipple, PolygonStipple, StencilFace, StencilState,
};
use crate::gpu::Vertex;
use crate::math;
use crate::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, FogMode, FogParam, LightIndex, LightModelParam,
    LightParam, MaterialParam, Shading, ShadingOp, MAX_LIGHTS,
};
use crate::render::{technique, Clear, FacePolygonModes, RasterState};

mod tex_coords;

/// Output size when neither the file nor `--size` gives one.
pub const DEFAULT_SIZE: (u32, u32) = (256, 256);
/// Largest output side a scene may ask for (devices may allow less; checked at render time).
pub const MAX_SIZE: i64 = 16384;

struct Ctx<'a> {
    text: &'a str,
    file: &'a Path,
}

impl Ctx<'_> {
    fn line(&self, span: Option<Range<usize>>) -> Option<usize> {
        span.map(|s| {
            self.text[..s.start.min(self.text.len())]
                .matches('\n')
                .count()
                + 1
        })
    }

    fn error(
        &self,
        span: Option<Range<usize>>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Error {
        Error::Invalid {
            file: self.file.to_path_buf(),
            line: self.line(span),
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Parses and validates a scene. `file` is used in messages only.
///
/// # Example
///
/// A scene is TOML (the README's "Scene format"); mistakes come back naming the file, the
/// line and the key:
///
/// ```
/// use std::path::Path;
///
/// let scene = ashlar::scene::parse(
///     r#"
///     [output]
///     width = 64
///     height = 48
///
///     [[object]]
///     primitive = "triangles"
///     vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]
///     colors = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
///     "#,
///     Path::new("triangle.toml"),
/// )?;
/// assert_eq!((scene.width, scene.height, scene.objects.len()), (64, 48, 1));
///
/// let error = ashlar::scene::parse("[output]\nwidth = -3\n", Path::new("bad.toml"))
///     .expect_err("a negative width is refused");
/// let message = error.to_string();
/// assert!(message.starts_with("bad.toml:2"), "{message}");
/// assert!(message.contains("output.width"), "{message}");
///
/// // Rendering needs a device; `Scene::render` makes the image the file asks for.
/// let mut renderer = ashlar::render::Renderer::new(&Default::default())?;
/// let image = scene.render(&mut renderer)?;
/// assert_eq!(image.dimensions(), (64, 48));
/// # assert_eq!(renderer.validation_errors(), 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse(text: &str, file: &Path) -> Result<Scene, Error> {
    let ctx = Ctx { text, file };
    let deserializer = toml::Deserializer::new(text);
    let raw: SceneFile = serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let key = e
            .path()
            .to_string()
            .replace(".$__serde_spanned_private_value", "")
            .replace("$__serde_spanned_private_value", "");
        let key = if key == "." { String::new() } else { key };
        let inner = e.into_inner();
        // toml's messages may span lines and name Rust types; keep them on one line in the
        // file format's words.
        let message = inner
            .message()
            .trim()
            .lines()
            .map(str::trim)
            .collect::<Vec<_>>()
            .join("; ")
            .replace("expected i64", "expected an integer")
            .replace("expected f32", "expected a number");
        ctx.error(inner.span(), key, message)
    })?;
    build(&ctx, raw)
}

/// Reads and parses a scene file.
pub fn load(path: &Path) -> Result<Scene, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        file: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

fn finite(
    ctx: &Ctx<'_>,
    span: Option<Range<usize>>,
    key: &str,
    values: &[f32],
) -> Result<(), Error> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let key = element_key(key, values.len(), i);
            Err(ctx.error(
                span,
                key,
                format!("expected a finite number, got {}", values[i]),
            ))
        }
    }
}

/// `key` for a single value, `key[i]` for element `i` of an array.
fn element_key(key: &str, len: usize, i: usize) -> String {
    if len == 1 {
        key.to_owned()
    } else {
        format!("{key}[{i}]")
    }
}

fn unit_interval(
    ctx: &Ctx<'_>,
    span: Option<Range<usize>>,
    key: &str,
    values: &[f32],
) -> Result<(), Error> {
    finite(ctx, span.clone(), key, values)?;
    match values.iter().position(|v| !(0.0..=1.0).contains(v)) {
        None => Ok(()),
        Some(i) => {
            let is_color = key.contains("color");
            let hint = if is_color && values[i] > 1.0 && values[i] <= 255.0 {
                " (values are normalised to [0, 1], not 0..255)"
            } else {
                ""
            };
            let key = element_key(key, values.len(), i);
            Err(ctx.error(
                span,
                key,
                format!("expected a value in [0, 1], got {}{hint}", values[i]),
            ))
        }
    }
}

fn build(ctx: &Ctx<'_>, raw: SceneFile) -> Result<Scene, Error> {
    let (width, height, clear) = output(ctx, &raw.output)?;
    let (view, projection) = camera(ctx, &raw.camera)?;
    let mut base_state = state(ctx, &raw.state, RasterState::default(), "state", view)?;
    // Scene-wide lights are set as a GL program sets them after gluLookAt: under the view as
    // the modelview, so they are stored in eye space and every object inherits them.
    light_model(ctx, raw.lighting.as_ref(), &mut base_state.shading)?;
    lights(ctx, &raw.lights, &mut base_state.shading, view)?;
    let mut objects = Vec::with_capacity(raw.objects.len());
    for (index, spanned) in raw.objects.iter().enumerate() {
        let span = spanned.span();
        objects.push(object(
            ctx,
            spanned.get_ref(),
            span,
            index,
            &base_state,
            view,
        )?);
    }
    let (reflection, shadow, transparency) = techniques(ctx, &raw, objects.len())?;
    Ok(Scene {
        source: ctx.file.to_path_buf(),
        width,
        height,
        clear,
        view,
        projection,
        objects,
        reflection,
        shadow,
        transparency,
    })
}

/// An object index from the file: in range, as `usize`.
fn object_index(
    ctx: &Ctx<'_>,
    value: &toml::Spanned<i64>,
    key: &str,
    count: usize,
) -> Result<usize, Error> {
    let index = *value.get_ref();
    match usize::try_from(index) {
        Ok(i) if i < count => Ok(i),
        _ => Err(ctx.error(
            Some(value.span()),
            key,
            format!("expected the index of an [[object]] (0..{count}, in file order), got {index}"),
        )),
    }
}

/// A plane `[a, b, c, d]` from the file: finite, with a normal.
fn plane(ctx: &Ctx<'_>, value: &toml::Spanned<[f32; 4]>, key: &str) -> Result<glam::Vec4, Error> {
    finite(ctx, Some(value.span()), key, value.get_ref())?;
    let plane = glam::Vec4::from(*value.get_ref());
    if plane.truncate() == Vec3::ZERO {
        return Err(ctx.error(
            Some(value.span()),
            key,
            "expected [a, b, c, d] with (a, b, c) not all 0: a x + b y + c z + d = 0 needs a normal",
        ));
    }
    Ok(plane)
}

type Techniques = (
    Option<technique::Reflection>,
    Option<technique::PlanarShadow>,
    technique::Transparency,
);

fn techniques(ctx: &Ctx<'_>, raw: &SceneFile, count: usize) -> Result<Techniques, Error> {
    let reflection = match &raw.reflection {
        None => None,
        Some(spec) => {
            let spec = spec.get_ref();
            let alpha = match &spec.alpha {
                None => 0.5,
                Some(a) => {
                    unit_interval(ctx, Some(a.span()), "reflection.alpha", &[*a.get_ref()])?;
                    *a.get_ref()
                }
            };
            Some(technique::Reflection {
                mirror: object_index(ctx, &spec.mirror, "reflection.mirror", count)?,
                plane: plane(ctx, &spec.plane, "reflection.plane")?,
                alpha,
                stencil: spec.stencil.unwrap_or(true),
            })
        }
    };
    let shadow = match &raw.shadow {
        None => None,
        Some(spec) => {
            let spec = spec.get_ref();
            let receiver = object_index(ctx, &spec.receiver, "shadow.receiver", count)?;
            if reflection.is_some_and(|r| r.mirror == receiver) {
                return Err(ctx.error(
                    Some(spec.receiver.span()),
                    "shadow.receiver",
                    format!("object {receiver} is the mirror of [reflection]; a receiver must be another object"),
                ));
            }
            let plane = plane(ctx, &spec.plane, "shadow.plane")?;
            finite(
                ctx,
                Some(spec.light.span()),
                "shadow.light",
                spec.light.get_ref(),
            )?;
            let light = glam::Vec4::from(*spec.light.get_ref());
            if let Err(e) = math::try_shadow_matrix(plane, light) {
                return Err(ctx.error(
                    Some(spec.light.span()),
                    "shadow.light",
                    format!(
                        "expected a point light [x, y, z, 1] off the plane or a direction [x, y, z, 0] not parallel to it: {e}"
                    ),
                ));
            }
            let color = match &spec.color {
                None => [0.0, 0.0, 0.0, 0.5],
                Some(c) => {
                    unit_interval(ctx, Some(c.span()), "shadow.color", c.get_ref())?;
                    *c.get_ref()
                }
            };
            let occluders = match &spec.occluders {
                None => None,
                Some(list) => {
                    let mut out = Vec::new();
                    for (i, &index) in list.get_ref().iter().enumerate() {
                        let key = format!("shadow.occluders[{i}]");
                        let spanned = toml::Spanned::new(list.span(), index);
                        let index = object_index(ctx, &spanned, &key, count)?;
                        if index == receiver {
                            return Err(ctx.error(
                                Some(list.span()),
                                key,
                                format!("object {index} is the receiver; it cannot shadow itself"),
                            ));
                        }
                        out.push(index);
                    }
                    Some(out)
                }
            };
            Some(technique::PlanarShadow {
                receiver,
                plane,
                light,
                color,
                occluders,
                stencil: spec.stencil.unwrap_or(true),
            })
        }
    };
    let transparency = match &raw.transparency {
        None => technique::Transparency::None,
        Some(spec) => {
            let spec = spec.get_ref();
            match (spec.method, &spec.layers) {
                (TransparencyMethod::DepthPeeling, layers) => {
                    let layers = match layers {
                        None => 8,
                        Some(l) => {
                            let max = i64::from(technique::peel::MAX_LAYERS);
                            if !(1..=max).contains(l.get_ref()) {
                                return Err(ctx.error(
                                    Some(l.span()),
                                    "transparency.layers",
                                    format!(
                                        "expected a layer count from 1 to {max}, got {}",
                                        l.get_ref()
                                    ),
                                ));
                            }
                            *l.get_ref() as u32
                        }
                    };
                    technique::Transparency::DepthPeeling { layers }
                }
                (method, Some(l)) => {
                    return Err(ctx.error(
                        Some(l.span()),
                        "transparency.layers",
                        format!("layers applies to method = \"depth_peeling\", not {method:?}")
                            .to_lowercase(),
                    ))
                }
                (TransparencyMethod::Sorted, None) => technique::Transparency::Sorted,
                (TransparencyMethod::None, None) => technique::Transparency::None,
            }
        }
    };
    Ok((reflection, shadow, transparency))
}

fn output(ctx: &Ctx<'_>, spec: &OutputSpec) -> Result<(u32, u32, Clear), Error> {
    let size =
        |value: &Option<toml::Spanned<i64>>, key: &str, default: u32| -> Result<u32, Error> {
            match value {
                None => Ok(default),
                Some(v) if (1..=MAX_SIZE).contains(v.get_ref()) => Ok(*v.get_ref() as u32),
                Some(v) => Err(ctx.error(
                    Some(v.span()),
                    format!("output.{key}"),
                    format!(
                        "expected a size in pixels from 1 to {MAX_SIZE}, got {}",
                        v.get_ref()
                    ),
                )),
            }
        };
    let width = size(&spec.width, "width", DEFAULT_SIZE.0)?;
    let height = size(&spec.height, "height", DEFAULT_SIZE.1)?;
    let mut clear = Clear {
        color: Some([0.0, 0.0, 0.0, 1.0]),
        depth: Some(1.0),
        stencil: Some(0),
    };
    if let Some(color) = &spec.clear_color {
        unit_interval(
            ctx,
            Some(color.span()),
            "output.clear_color",
            color.get_ref(),
        )?;
        clear.color = Some(*color.get_ref());
    }
    if let Some(depth) = &spec.clear_depth {
        unit_interval(
            ctx,
            Some(depth.span()),
            "output.clear_depth",
            &[*depth.get_ref()],
        )?;
        clear.depth = Some(*depth.get_ref());
    }
    if let Some(stencil) = &spec.clear_stencil {
        clear.stencil = Some(byte(
            ctx,
            Some(stencil.span()),
            "output.clear_stencil",
            *stencil.get_ref(),
        )?);
    }
    Ok((width, height, clear))
}

fn byte(ctx: &Ctx<'_>, span: Option<Range<usize>>, key: &str, value: i64) -> Result<u32, Error> {
    if (0..=255).contains(&value) {
        Ok(value as u32)
    } else {
        Err(ctx.error(
            span,
            key,
            format!("expected an 8-bit stencil value 0..=255, got {value}"),
        ))
    }
}

/// A colour of the lighting equation (a light's, a material's, the global ambient): `[r, g,
/// b]` or `[r, g, b, a]`, finite. GL neither clamps nor limits these, so neither does the
/// format (a light brighter than 1 is GL's way to overexpose).
fn lighting_color(
    ctx: &Ctx<'_>,
    value: &toml::Spanned<Vec<f32>>,
    key: &str,
) -> Result<[f32; 4], Error> {
    let span = Some(value.span());
    let rgba = rgba_components(ctx, span.clone(), key, value.get_ref())?;
    finite(ctx, span, key, &rgba)?;
    Ok(rgba)
}

/// `[r, g, b]` (alpha 1) or `[r, g, b, a]` as RGBA; any other length is an error.
fn rgba_components(
    ctx: &Ctx<'_>,
    span: Option<Range<usize>>,
    key: &str,
    components: &[f32],
) -> Result<[f32; 4], Error> {
    match *components {
        [r, g, b] => Ok([r, g, b, 1.0]),
        [r, g, b, a] => Ok([r, g, b, a]),
        _ => Err(ctx.error(
            span,
            key,
            format!(
                "expected [r, g, b] or [r, g, b, a], got {} components",
                components.len()
            ),
        )),
    }
}

/// A number that must satisfy `ok`; the error names the key, the value and `expected`.
fn ranged(
    ctx: &Ctx<'_>,
    value: &toml::Spanned<f32>,
    key: &str,
    expected: &str,
    ok: impl Fn(f32) -> bool,
) -> Result<f32, Error> {
    let x = *value.get_ref();
    if x.is_finite() && ok(x) {
        Ok(x)
    } else {
        Err(ctx.error(
            Some(value.span()),
            key,
            format!("expected {expected}, got {x}"),
        ))
    }
}

/// `[lighting]`: glLightModel.
fn light_model(
    ctx: &Ctx<'_>,
    spec: Option<&toml::Spanned<LightModelSpec>>,
    shading: &mut Shading,
) -> Result<(), Error> {
    let Some(spec) = spec.map(toml::Spanned::get_ref) else {
        return Ok(());
    };
    let mut ops = Vec::new();
    if let Some(c) = &spec.global_ambient {
        let c = lighting_color(ctx, c, "lighting.global_ambient")?;
        ops.push(LightModelParam::Ambient(c));
    }
    ops.extend(spec.two_side.map(LightModelParam::TwoSide));
    ops.extend(spec.local_viewer.map(LightModelParam::LocalViewer));
    ops.extend(
        spec.separate_specular
            .map(LightModelParam::SeparateSpecular),
    );
    for op in ops {
        // Light-model parameters have no position: the modelview does not matter.
        shading.apply(ShadingOp::LightModel(op), Mat4::IDENTITY);
    }
    Ok(())
}

/// `[[light]]`: GL_LIGHT0, GL_LIGHT1, … enabled in file order, positions and spot directions
/// given in world space and set under `view` (GL after gluLookAt), so stored in eye space.
fn lights(
    ctx: &Ctx<'_>,
    specs: &[toml::Spanned<LightSpec>],
    shading: &mut Shading,
    view: Mat4,
) -> Result<(), Error> {
    if let Some(extra) = specs.get(MAX_LIGHTS) {
        return Err(ctx.error(
            Some(extra.span()),
            format!("light[{MAX_LIGHTS}]"),
            format!(
                "expected at most {MAX_LIGHTS} [[light]] tables (GL_MAX_LIGHTS of the device path, \
                 render::shading::MAX_LIGHTS), got {}",
                specs.len()
            ),
        ));
    }
    for (i, spanned) in specs.iter().enumerate() {
        let spec = spanned.get_ref();
        let key = |field: &str| format!("light[{i}].{field}");
        let mut params = Vec::new();
        for (name, value, param) in [
            ("ambient", &spec.ambient, LightParam::Ambient as fn(_) -> _),
            ("diffuse", &spec.diffuse, LightParam::Diffuse),
            ("specular", &spec.specular, LightParam::Specular),
        ] {
            if let Some(c) = value {
                params.push(param(lighting_color(ctx, c, &key(name))?));
            }
        }
        if let Some(p) = &spec.position {
            finite(ctx, Some(p.span()), &key("position"), p.get_ref())?;
            params.push(LightParam::Position(*p.get_ref()));
        }
        if let Some(d) = &spec.spot_direction {
            finite(ctx, Some(d.span()), &key("spot_direction"), d.get_ref())?;
            params.push(LightParam::SpotDirection(*d.get_ref()));
        }
        if let Some(e) = &spec.spot_exponent {
            let e = ranged(ctx, e, &key("spot_exponent"), "0..=128", |x| {
                (0.0..=128.0).contains(&x)
            })?;
            params.push(LightParam::SpotExponent(e));
        }
        if let Some(c) = &spec.spot_cutoff {
            let c = ranged(
                ctx,
                c,
                &key("spot_cutoff"),
                "0..=90 or 180 (no spot)",
                |x| (0.0..=90.0).contains(&x) || x == 180.0,
            )?;
            params.push(LightParam::SpotCutoff(c));
        }
        for (name, value, param) in [
            (
                "constant_attenuation",
                &spec.constant_attenuation,
                LightParam::ConstantAttenuation as fn(_) -> _,
            ),
            (
                "linear_attenuation",
                &spec.linear_attenuation,
                LightParam::LinearAttenuation,
            ),
            (
                "quadratic_attenuation",
                &spec.quadratic_attenuation,
                LightParam::QuadraticAttenuation,
            ),
        ] {
            if let Some(k) = value {
                params.push(param(ranged(ctx, k, &key(name), "a value >= 0", |x| {
                    x >= 0.0
                })?));
            }
        }
        // Fewer than MAX_LIGHTS specs (checked above).
        let Some(index) = LightIndex::new(i) else {
            break;
        };
        shading.apply(ShadingOp::LightEnabled(index, true), view);
        for param in params {
            shading.apply(ShadingOp::Light(index, param), view);
        }
    }
    Ok(())
}

/// `material`, then `front_material` and `back_material`: glMaterial calls on the object's
/// state (each object starts from GL's initial material).
fn materials(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    key: &str,
    shading: &mut Shading,
) -> Result<(), Error> {
    for (name, value, faces) in [
        ("material", &spec.material, Faces::FrontAndBack),
        ("front_material", &spec.front_material, Faces::Front),
        ("back_material", &spec.back_material, Faces::Back),
    ] {
        let Some(m) = value.as_ref().map(toml::Spanned::get_ref) else {
            continue;
        };
        let mkey = |field: &str| format!("{key}.{name}.{field}");
        let MaterialSpec {
            ambient,
            diffuse,
            specular,
            emission,
            shininess,
            specular_model,
        } = m;
        let mut params = Vec::new();
        for (field, value, param) in [
            ("ambient", ambient, MaterialParam::Ambient as fn(_) -> _),
            ("diffuse", diffuse, MaterialParam::Diffuse),
            ("specular", specular, MaterialParam::Specular),
            ("emission", emission, MaterialParam::Emission),
        ] {
            if let Some(c) = value {
                params.push(param(lighting_color(ctx, c, &mkey(field))?));
            }
        }
        if let Some(s) = shininess {
            let s = ranged(ctx, s, &mkey("shininess"), "0..=128", |x| {
                (0.0..=128.0).contains(&x)
            })?;
            params.push(MaterialParam::Shininess(s));
        }
        params.extend(specular_model.map(MaterialParam::SpecularModel));
        for param in params {
            // Materials have no position: the modelview does not matter.
            shading.apply(ShadingOp::Material(faces, param), Mat4::IDENTITY);
        }
    }
    Ok(())
}

/// The lighting and fog keys of a state table, applied as the GL calls they name.
fn shading_state(
    ctx: &Ctx<'_>,
    spec: &StateSpec,
    key: &str,
    shading: &mut Shading,
) -> Result<(), Error> {
    let mut ops = Vec::new();
    ops.extend(spec.lighting.map(ShadingOp::Lighting));
    ops.extend(spec.normalize.map(ShadingOp::Normalize));
    ops.extend(spec.rescale_normal.map(ShadingOp::RescaleNormal));
    if let Some(mode) = spec.color_material {
        let mode = match mode {
            ColorMaterialSpec::None => None,
            ColorMaterialSpec::Ambient => Some(ColorMaterialMode::Ambient),
            ColorMaterialSpec::Diffuse => Some(ColorMaterialMode::Diffuse),
            ColorMaterialSpec::Specular => Some(ColorMaterialMode::Specular),
            ColorMaterialSpec::Emission => Some(ColorMaterialMode::Emission),
            ColorMaterialSpec::AmbientAndDiffuse => Some(ColorMaterialMode::AmbientAndDiffuse),
        };
        ops.push(ShadingOp::ColorMaterial(mode.map(|mode| ColorMaterial {
            faces: Faces::FrontAndBack,
            mode,
        })));
    }
    if let Some(fog) = &spec.fog {
        let fkey = |field: &str| format!("{key}.fog.{field}");
        match fog.get_ref() {
            FogToggle::Enabled(on) => ops.push(ShadingOp::FogEnabled(*on)),
            FogToggle::Table(f) => {
                ops.push(ShadingOp::FogEnabled(true));
                ops.extend(f.mode.map(|m| ShadingOp::Fog(FogParam::Mode(m))));
                if let Some(c) = &f.color {
                    let c = color(ctx, Some(c.span()), &fkey("color"), c.get_ref())?;
                    ops.push(ShadingOp::Fog(FogParam::Color(c)));
                }
                for (field, value, param) in [
                    ("start", &f.start, FogParam::Start as fn(_) -> _),
                    ("end", &f.end, FogParam::End),
                ] {
                    if let Some(v) = value {
                        let v = ranged(ctx, v, &fkey(field), "a finite distance", |_| true)?;
                        ops.push(ShadingOp::Fog(param(v)));
                    }
                }
                if let Some(d) = &f.density {
                    let d = ranged(ctx, d, &fkey("density"), "a density >= 0", |x| x >= 0.0)?;
                    ops.push(ShadingOp::Fog(FogParam::Density(d)));
                }
                ops.extend(f.hint.map(|h| ShadingOp::Fog(FogParam::Hint(h))));
                ops.extend(f.coord.map(|c| ShadingOp::Fog(FogParam::Coord(c))));
            }
        }
    }
    for op in ops {
        // None of these has a position: the modelview does not matter.
        shading.apply(op, Mat4::IDENTITY);
    }
    // Linear fog divides by end − start: where the state is settled (the object's keys over
    // the inherited ones), equal values are an error.
    if let (Some(fog), Some(spanned)) = (shading.active_fog(), &spec.fog) {
        if fog.mode == FogMode::Linear && fog.start == fog.end {
            return Err(ctx.error(
                Some(spanned.span()),
                format!("{key}.fog"),
                format!(
                    "start = end = {} in linear mode: expected start != end (the factor divides by end - start)",
                    fog.start
                ),
            ));
        }
    }
    Ok(())
}

/// gluLookAt's matrix, after checking the view direction and up vector.
fn look_at(
    ctx: &Ctx<'_>,
    span: Option<Range<usize>>,
    key: &str,
    l: &LookAtSpec,
) -> Result<Mat4, Error> {
    for (field, v) in [("eye", l.eye), ("center", l.center), ("up", l.up)] {
        finite(ctx, span.clone(), &format!("{key}.{field}"), &v)?;
    }
    let (eye, center, up) = (Vec3::from(l.eye), Vec3::from(l.center), Vec3::from(l.up));
    let forward = center - eye;
    if forward.length() < 1e-12 {
        return Err(ctx.error(
            span,
            key,
            "eye and center are the same point: no view direction",
        ));
    }
    if forward.cross(up).length() < 1e-6 * forward.length() * up.length().max(1e-30)
        || up.length() < 1e-12
    {
        return Err(ctx.error(
            span,
            format!("{key}.up"),
            "up must be non-zero and not parallel to center - eye",
        ));
    }
    Ok(math::look_at(eye, center, up))
}

fn camera(ctx: &Ctx<'_>, spec: &CameraSpec) -> Result<(Mat4, Mat4), Error> {
    let mut view = Mat4::IDENTITY;
    if let Some(look) = &spec.look_at {
        view = look_at(ctx, Some(look.span()), "camera.look_at", look.get_ref())?;
    }
    let mut projection = Mat4::IDENTITY;
    if let Some(proj) = &spec.projection {
        let span = Some(proj.span());
        projection = match proj.get_ref() {
            ProjectionSpec::Perspective(p) => {
                let key = "camera.projection.perspective";
                finite(ctx, span.clone(), key, &[p.fovy, p.aspect, p.near, p.far])?;
                if !(p.fovy > 0.0 && p.fovy < 180.0) {
                    return Err(ctx.error(
                        span,
                        format!("{key}.fovy"),
                        format!("expected degrees in (0, 180), got {}", p.fovy),
                    ));
                }
                if p.aspect <= 0.0 {
                    return Err(ctx.error(
                        span,
                        format!("{key}.aspect"),
                        format!("expected a ratio > 0, got {}", p.aspect),
                    ));
                }
                if !(p.near > 0.0 && p.far > p.near) {
                    return Err(ctx.error(
                        span,
                        format!("{key}.near"),
                        format!(
                            "expected 0 < near < far, got near = {}, far = {}",
                            p.near, p.far
                        ),
                    ));
                }
                math::perspective(p.fovy, p.aspect, p.near, p.far)
            }
            ProjectionSpec::Ortho(v) | ProjectionSpec::Frustum(v) => {
                let is_frustum = matches!(proj.get_ref(), ProjectionSpec::Frustum(_));
                let key = if is_frustum {
                    "camera.projection.frustum"
                } else {
                    "camera.projection.ortho"
                };
                finite(
                    ctx,
                    span.clone(),
                    key,
                    &[v.left, v.right, v.bottom, v.top, v.near, v.far],
                )?;
                if v.left == v.right || v.bottom == v.top || v.near == v.far {
                    return Err(ctx.error(
                        span,
                        key,
                        "left/right, bottom/top and near/far must differ",
                    ));
                }
                if is_frustum {
                    if !(v.near > 0.0 && v.far > v.near) {
                        return Err(ctx.error(
                            span,
                            format!("{key}.near"),
                            format!(
                                "expected 0 < near < far, got near = {}, far = {}",
                                v.near, v.far
                            ),
                        ));
                    }
                    math::frustum(v.left, v.right, v.bottom, v.top, v.near, v.far)
                } else {
                    math::ortho(v.left, v.right, v.bottom, v.top, v.near, v.far)
                }
            }
        };
    }
    Ok((view, projection))
}

fn state(
    ctx: &Ctx<'_>,
    spec: &StateSpec,
    base: RasterState,
    key: &str,
    view: Mat4,
) -> Result<RasterState, Error> {
    let mut s = base;
    if let Some(planes) = &spec.clip_planes {
        let k = format!("{key}.clip_planes");
        if planes.get_ref().len() > crate::render::raster::MAX_CLIP_PLANES {
            return Err(ctx.error(
                Some(planes.span()),
                k,
                format!(
                    "expected at most {} planes (GL_MAX_CLIP_PLANES here), got {}",
                    crate::render::raster::MAX_CLIP_PLANES,
                    planes.get_ref().len()
                ),
            ));
        }
        s.clip_planes = [None; crate::render::raster::MAX_CLIP_PLANES];
        // GL transforms glClipPlane's plane by the inverse modelview current at the call; in
        // a scene the planes are in world space, so the view is that modelview.
        let to_eye = view.inverse();
        for (i, p) in planes.get_ref().iter().enumerate() {
            let plane_key = format!("{k}[{i}]");
            let spanned = toml::Spanned::new(planes.span(), *p);
            let world = plane(ctx, &spanned, &plane_key)?;
            s.clip_planes[i] = Some(math::plane_in(world, to_eye).to_array());
        }
    }
    if let Some(v) = spec.depth_test {
        s.depth_test = v;
    }
    if let Some(v) = spec.depth_func {
        s.depth_func = v;
    }
    if let Some(v) = spec.depth_mask {
        s.depth_mask = v;
    }
    if let Some(v) = &spec.depth_range {
        unit_interval(
            ctx,
            Some(v.span()),
            &format!("{key}.depth_range"),
            v.get_ref(),
        )?;
        s.depth_range = *v.get_ref();
    }
    if let Some(v) = spec.cull_face {
        s.cull_face = v;
    }
    if let Some(v) = spec.front_face {
        s.front_face = v;
    }
    if let Some(v) = spec.polygon_mode {
        s.polygon_mode = FacePolygonModes {
            front: v.front.unwrap_or(s.polygon_mode.front),
            back: v.back.unwrap_or(s.polygon_mode.back),
        };
    }
    if let Some(v) = spec.shade_model {
        s.shade_model = v;
    }
    for (name, value, target) in [
        ("line_width", &spec.line_width, &mut s.line_width),
        ("point_size", &spec.point_size, &mut s.point_size),
    ] {
        if let Some(v) = value {
            let x = *v.get_ref();
            if !(x.is_finite() && x > 0.0) {
                return Err(ctx.error(
                    Some(v.span()),
                    format!("{key}.{name}"),
                    format!("expected a finite size > 0 pixels, got {x}"),
                ));
            }
            *target = x;
        }
    }
    for (name, value, target) in [
        ("scissor", &spec.scissor, &mut s.scissor),
        ("viewport", &spec.viewport, &mut s.viewport),
    ] {
        if let Some(v) = value {
            let [x, y, w, h] = *v.get_ref();
            let fits = |n: i64| i32::try_from(n).is_ok();
            if w < 0 || h < 0 || ![x, y, w, h].into_iter().all(fits) {
                return Err(ctx.error(
                    Some(v.span()),
                    format!("{key}.{name}"),
                    format!(
                        "expected [x, y, width, height] with width, height >= 0, got {:?}",
                        [x, y, w, h]
                    ),
                ));
            }
            *target = Some([x as i32, y as i32, w as i32, h as i32]);
        }
    }
    if let Some(v) = spec.point_smooth {
        s.point_smooth = v;
    }
    if let Some(v) = &spec.line_stipple {
        let LineStippleSpec { factor, pattern } = *v.get_ref();
        let k = |field: &str| format!("{key}.line_stipple.{field}");
        if !(1..=256).contains(&factor) {
            return Err(ctx.error(
                Some(v.span()),
                k("factor"),
                format!("expected 1..=256, got {factor}"),
            ));
        }
        let Ok(pattern) = u16::try_from(pattern) else {
            return Err(ctx.error(
                Some(v.span()),
                k("pattern"),
                format!("expected a 16-bit pattern 0..=0xffff, got {pattern}"),
            ));
        };
        s.line_stipple = Some(LineStipple {
            factor: factor as u32,
            pattern,
        });
    }
    if let Some(v) = &spec.polygon_stipple {
        let given = v.get_ref();
        let k = format!("{key}.polygon_stipple");
        if given.len() != 32 {
            return Err(ctx.error(
                Some(v.span()),
                k,
                format!("expected 32 rows (bottom first), got {}", given.len()),
            ));
        }
        let mut rows = [0u32; 32];
        for (i, (row, &value)) in rows.iter_mut().zip(given).enumerate() {
            *row = u32::try_from(value).map_err(|_| {
                ctx.error(
                    Some(v.span()),
                    format!("{k}[{i}]"),
                    format!("expected a 32-bit row 0..=0xffffffff, got {value}"),
                )
            })?;
        }
        s.polygon_stipple = Some(PolygonStipple { rows });
    }
    if let Some(b) = &spec.blend {
        let (span, b) = (Some(b.span()), b.get_ref());
        // The table replaces the inherited blending whole: unset keys take their defaults
        // (GL's initial GL_BLEND_COLOR is transparent black), not the [state] values.
        let constant = b.color.unwrap_or([0.0; 4]);
        unit_interval(ctx, span, &format!("{key}.blend.color"), &constant)?;
        let blend = BlendState {
            src_color: b.src,
            dst_color: b.dst,
            src_alpha: b.src_alpha.unwrap_or(b.src),
            dst_alpha: b.dst_alpha.unwrap_or(b.dst),
            equation_color: b.equation,
            equation_alpha: b.equation_alpha.unwrap_or(b.equation),
            constant_bits: [0; 4],
        };
        s.blend = Some(blend.with_constant(constant));
    }
    if let Some(m) = spec.color_mask {
        s.color_mask = ColorMask(m);
    }
    if let Some(st) = &spec.stencil {
        let span = Some(st.span());
        let st = st.get_ref();
        let k = |field: &str| format!("{key}.stencil.{field}");
        let mut face = StencilFace::default();
        if let Some(f) = st.func {
            face.func = f;
        }
        if let Some(r) = st.reference {
            face.reference = byte(ctx, span.clone(), &k("ref"), r)?;
        }
        if let Some(m) = st.value_mask {
            face.value_mask = byte(ctx, span.clone(), &k("value_mask"), m)?;
        }
        if let Some(m) = st.write_mask {
            face.write_mask = byte(ctx, span.clone(), &k("write_mask"), m)?;
        }
        face.fail = st.fail.unwrap_or(face.fail);
        face.depth_fail = st.depth_fail.unwrap_or(face.depth_fail);
        face.pass = st.pass.unwrap_or(face.pass);
        s.stencil = StencilState::both(face);
    }
    match &spec.alpha_test {
        None => {}
        Some(AlphaTestToggle::Enabled(on)) => s.alpha_test = *on,
        Some(AlphaTestToggle::Table(alpha)) => {
            s.alpha_test = true;
            if let Some(func) = alpha.func {
                s.alpha_func.func = func;
            }
            if let Some(r) = &alpha.reference {
                let k = format!("{key}.alpha_test.ref");
                s.alpha_func.reference = ranged(ctx, r, &k, "a value in [0, 1]", |x| {
                    (0.0..=1.0).contains(&x)
                })?;
            }
        }
    }
    shading_state(ctx, spec, key, &mut s.shading)?;
    Ok(s)
}

/// The vertex count rule of each primitive, as a scene demands it (GL silently ignores
/// incomplete primitives; in a file they are almost always a typo).
fn count_rule(primitive: Primitive, n: usize) -> Option<&'static str> {
    let ok = match primitive {
        Primitive::Points => n >= 1,
        Primitive::Lines => n >= 2 && n.is_multiple_of(2),
        Primitive::LineStrip | Primitive::LineLoop => n >= 2,
        Primitive::Triangles => n >= 3 && n.is_multiple_of(3),
        Primitive::TriangleStrip | Primitive::TriangleFan | Primitive::Polygon => n >= 3,
        Primitive::Quads => n >= 4 && n.is_multiple_of(4),
        Primitive::QuadStrip => n >= 4 && n.is_multiple_of(2),
    };
    if ok {
        return None;
    }
    Some(match primitive {
        Primitive::Points => "at least 1 vertex",
        Primitive::Lines => "an even number of vertices, at least 2",
        Primitive::LineStrip | Primitive::LineLoop => "at least 2 vertices",
        Primitive::Triangles => "a multiple of 3 vertices, at least 3",
        Primitive::TriangleStrip | Primitive::TriangleFan | Primitive::Polygon => {
            "at least 3 vertices"
        }
        Primitive::Quads => "a multiple of 4 vertices, at least 4",
        Primitive::QuadStrip => "an even number of vertices, at least 4",
    })
}

fn object(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    span: Range<usize>,
    index: usize,
    base: &RasterState,
    view: Mat4,
) -> Result<SceneObject, Error> {
    let key = format!("object[{index}]");
    let normals_keyword = matches!(
        spec.normals.as_ref().map(toml::Spanned::get_ref),
        Some(NormalsSpec::Quadric(_))
    );
    let normals_list = matches!(
        spec.normals.as_ref().map(toml::Spanned::get_ref),
        Some(NormalsSpec::List(_))
    );
    let quadric_keys = [
        ("draw_style", spec.draw_style.is_some()),
        ("normals", normals_keyword),
        ("orientation", spec.orientation.is_some()),
        ("texture_coords", spec.texture_coords.is_some()),
    ];
    // The first key of `keys` that is set, as an error at that key.
    let refuse = |keys: &[(&str, bool)], message: &str| -> Result<(), Error> {
        match keys.iter().find(|(_, set)| *set) {
            Some((name, _)) => Err(ctx.error(
                Some(span.clone()),
                format!("{key}.{name}"),
                message.to_owned(),
            )),
            None => Ok(()),
        }
    };
    let mut draws = match (&spec.mesh, &spec.shape, spec.primitive, &spec.vertices) {
        (Some(mesh), None, None, None) => {
            refuse(
                &[
                    quadric_keys.as_slice(),
                    &[
                        ("normals", normals_list),
                        ("colors", spec.colors.is_some()),
                        ("fog_coords", spec.fog_coords.is_some()),
                        ("skin", spec.skin.is_some()),
                        ("edge_flags", spec.edge_flags.is_some()),
                    ],
                ]
                .concat(),
                "a mesh brings its own normals and takes `color` (one colour or \"normal\"), \
                 `transform`, `state` and materials only",
            )?;
            mesh_draws(ctx, spec, mesh, &key)?
        }
        (Some(mesh), _, _, _) => {
            return Err(ctx.error(
                Some(mesh.span()),
                format!("{key}.mesh"),
                "`mesh` replaces `shape` and `primitive` + `vertices`: give one of them",
            ))
        }
        (None, Some(shape), None, None) => {
            if spec.skin.is_some() || spec.colors.is_some() {
                return Err(ctx.error(
                    Some(shape.span()),
                    key.clone(),
                    "a shape takes `color` (one colour or \"normal\"), not `colors`, and no `skin`",
                ));
            }
            refuse(
                &[
                    ("normals", normals_list),
                    ("fog_coords", spec.fog_coords.is_some()),
                ],
                "a shape makes its own normals and no fog coordinates: on glu_* shapes \
                 `normals` is \"none\", \"flat\" or \"smooth\" (gluQuadricNormals); \
                 [[x, y, z], ...] and `fog_coords` belong to listed vertices",
            )?;
            shape_draws(ctx, spec, shape, &key)?
        }
        (None, Some(shape), _, _) => {
            return Err(ctx.error(
                Some(shape.span()),
                key,
                "`shape` replaces `primitive` and `vertices`: give one or the other",
            ))
        }
        (None, None, Some(primitive), Some(vertices)) => {
            refuse(
                &quadric_keys,
                "only shapes made by glu_* take draw_style, orientation, texture_coords and a \
                 normals keyword (none, flat, smooth); listed vertices take normals = [[x, y, z], ...]",
            )?;
            if spec.color.is_some() || spec.edge_flags.is_some() {
                return Err(ctx.error(
                    Some(span.clone()),
                    key.clone(),
                    "listed vertices take `colors` (one per vertex or one for all); `color` and `edge_flags` belong to shapes",
                ));
            }
            let mut draws = vec![SceneDraw {
                primitive,
                vertices: listed_vertices(ctx, spec, primitive, vertices, &key)?,
                edge_flags: None,
                front_face: None,
            }];
            // Mapped from the vertices as listed (the bind pose), then blended.
            tex_coords::apply(ctx, spec, &key, &mut draws, true)?;
            if let Some(skin) = &spec.skin {
                blend(ctx, skin, &format!("{key}.skin"), &mut draws[0].vertices)?;
            }
            draws
        }
        (None, None, None, _) => {
            return Err(ctx.error(
                Some(span),
                key,
                "missing field `primitive` (with `vertices`), a `shape` or a `mesh`",
            ))
        }
        (None, None, Some(_), None) => {
            return Err(ctx.error(
                Some(span),
                key,
                "missing field `vertices` (or give a `shape` instead of `primitive`)",
            ))
        }
    };
    if spec.primitive.is_none() {
        // A shape's or mesh's (listed vertices had theirs before blending).
        tex_coords::apply(ctx, spec, &key, &mut draws, false)?;
    }
    let model = transforms(ctx, &span, &format!("{key}.transform"), &spec.transform)?;
    let mut state = match &spec.state {
        Some(overrides) => state(ctx, overrides, *base, &format!("{key}.state"), view)?,
        None => *base,
    };
    materials(ctx, spec, &key, &mut state.shading)?;
    if let Some(modes) = spec
        .shape
        .as_ref()
        .and_then(|s| shape_polygon_modes(s.get_ref()))
    {
        state.polygon_mode = modes;
    }
    Ok(SceneObject {
        index,
        line: ctx.line(Some(span)),
        draws,
        model,
        state,
    })
}

/// The polygon modes a shape sets around its own draws: glutWireTorus draws the solid
/// torus's quads under glPolygonMode(GL_FRONT_AND_BACK, GL_LINE) (GLUT 3.7 pushes and pops
/// GL_POLYGON_BIT around it), so its object takes line mode whatever its state says.
fn shape_polygon_modes(shape: &ShapeSpec) -> Option<FacePolygonModes> {
    matches!(shape, ShapeSpec::GlutWireTorus { .. }).then_some(FacePolygonModes {
        front: crate::gpu::state::PolygonMode::Line,
        back: crate::gpu::state::PolygonMode::Line,
    })
}

/// The colour of a shape's or mesh's vertices from the object's `color`: one colour, or
/// "normal" (`by_normal`: each vertex coloured n/2 + 1/2).
struct ShapeColor {
    fixed: Option<[f32; 4]>,
    by_normal: bool,
}

impl ShapeColor {
    fn parse(ctx: &Ctx<'_>, spec: &ObjectSpec, key: &str) -> Result<Self, Error> {
        let Some(spanned) = &spec.color else {
            return Ok(Self {
                fixed: None,
                by_normal: false,
            });
        };
        let span = Some(spanned.span());
        match spanned.get_ref() {
            ColorSpec::Keyword(k) if k == "normal" => Ok(Self {
                fixed: None,
                by_normal: true,
            }),
            ColorSpec::Keyword(k) => Err(ctx.error(
                span,
                format!("{key}.color"),
                format!("expected [r, g, b], [r, g, b, a] or \"normal\", got {k:?}"),
            )),
            ColorSpec::Rgba(c) => Ok(Self {
                fixed: Some(color(ctx, span, &format!("{key}.color"), c)?),
                by_normal: false,
            }),
        }
    }

    /// The vertex at `position` with `normal`; `own` is the generator's colour, if it set one
    /// (else GL's initial white).
    fn vertex(&self, position: Vec3, normal: Vec3, own: Option<glam::Vec4>) -> Vertex {
        let color = if self.by_normal {
            (normal * 0.5 + Vec3::splat(0.5)).extend(1.0).to_array()
        } else if let Some(c) = self.fixed {
            c
        } else {
            own.map_or([1.0; 4], |c| c.to_array())
        };
        Vertex::new(position.to_array(), color).with_normal(normal.to_array())
    }
}

/// The triangles of an OBJ/PLY file (relative to the scene file) as one GL_TRIANGLES draw,
/// with the file's normals, or smooth (area-weighted) normals when it has none, and the
/// file's texture coordinates on unit 0.
fn mesh_draws(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    mesh: &toml::Spanned<String>,
    key: &str,
) -> Result<Vec<SceneDraw>, Error> {
    let span = Some(mesh.span());
    let mkey = format!("{key}.mesh");
    let colors = ShapeColor::parse(ctx, spec, key)?;
    let given = Path::new(mesh.get_ref());
    let path = match ctx.file.parent() {
        Some(dir) if given.is_relative() => dir.join(given),
        _ => given.to_path_buf(),
    };
    let crate::mesh::Loaded {
        mesh: loaded,
        tex_coords,
        ..
    } = crate::mesh::load(&path, &crate::mesh::LoadOptions::default())
        .map_err(|e| ctx.error(span.clone(), mkey.clone(), e.to_string()))?;
    if loaded.triangles.is_empty() {
        return Err(ctx.error(
            span,
            mkey,
            format!("{} has no triangles to draw", path.display()),
        ));
    }
    // The loaders give one normal per position or none; anything else is treated as none.
    let normals = match &loaded.normals {
        Some(n) if n.len() == loaded.positions.len() => n.clone(),
        _ => loaded.compute_normals(),
    };
    let vertices = loaded
        .triangles
        .iter()
        .enumerate()
        .flat_map(|(t, triangle)| triangle.iter().enumerate().map(move |(c, &i)| (t, c, i)))
        .map(|(t, corner, i)| {
            let mut vertex = colors.vertex(loaded.positions[i as usize], normals[i as usize], None);
            // The file's (s, t, r) of this corner, q = 1; without any, GL's initial value.
            if let Some(st) = tex_coords.as_ref().map(|tex| tex[t][corner]) {
                vertex.tex_coords[0] = [st.x, st.y, st.z, 1.0];
            }
            vertex
        })
        .collect();
    Ok(vec![SceneDraw {
        primitive: Primitive::Triangles,
        vertices,
        edge_flags: None,
        front_face: None,
    }])
}

/// The GL draws of a generated shape, coloured by the object's `color`.
fn shape_draws(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    shape: &toml::Spanned<ShapeSpec>,
    key: &str,
) -> Result<Vec<SceneDraw>, Error> {
    use crate::geometry::{self as g, solids, teapot, textbook, EvalMode, Style};
    let span = Some(shape.span());
    let skey = format!("{key}.shape");
    let is_quadric = matches!(
        shape.get_ref(),
        ShapeSpec::GluSphere { .. }
            | ShapeSpec::GluCylinder { .. }
            | ShapeSpec::GluDisk { .. }
            | ShapeSpec::GluPartialDisk { .. }
    );
    let normals = match spec.normals.as_ref().map(toml::Spanned::get_ref) {
        Some(NormalsSpec::Quadric(n)) => Some(*n),
        // Refused by `object` before shapes are made.
        Some(NormalsSpec::List(_)) | None => None,
    };
    if !is_quadric
        && (spec.draw_style.is_some()
            || normals.is_some()
            || spec.orientation.is_some()
            || spec.texture_coords.is_some())
    {
        return Err(ctx.error(
            span,
            key,
            "draw_style, normals, orientation and texture_coords apply to glu_* shapes only (GLUT solids choose solid or wire by name)",
        ));
    }
    let quadric = g::Quadric {
        draw_style: match spec.draw_style.unwrap_or(QuadricDrawStyle::Fill) {
            QuadricDrawStyle::Fill => g::DrawStyle::Fill,
            QuadricDrawStyle::Line => g::DrawStyle::Line,
            QuadricDrawStyle::Point => g::DrawStyle::Point,
            QuadricDrawStyle::Silhouette => g::DrawStyle::Silhouette,
        },
        normals: match normals.unwrap_or(QuadricNormals::Smooth) {
            QuadricNormals::None => g::Normals::None,
            QuadricNormals::Flat => g::Normals::Flat,
            QuadricNormals::Smooth => g::Normals::Smooth,
        },
        orientation: match spec.orientation.unwrap_or(QuadricOrientation::Outside) {
            QuadricOrientation::Outside => g::Orientation::Outside,
            QuadricOrientation::Inside => g::Orientation::Inside,
        },
        texture: spec.texture_coords.unwrap_or(false),
    };
    let mode = |m: &str, allowed: &[&str]| -> Result<EvalMode, Error> {
        if !allowed.contains(&m) {
            return Err(ctx.error(
                span.clone(),
                format!("{skey}.mode"),
                format!("expected one of {allowed:?}, got {m:?}"),
            ));
        }
        Ok(match m {
            "point" => EvalMode::Point,
            "line" => EvalMode::Line,
            _ => EvalMode::Fill,
        })
    };
    // The object's colour, also what the textbook's coloured models are given.
    let colors = ShapeColor::parse(ctx, spec, key)?;
    let model_color = glam::Vec4::from(colors.fixed.unwrap_or([0.0, 0.2, 1.0, 1.0]));
    let generated: Result<Vec<g::Draw>, g::Error> = match shape.get_ref() {
        ShapeSpec::GluSphere {
            radius,
            slices,
            stacks,
        } => quadric.sphere_draws(*radius, *slices, *stacks),
        ShapeSpec::GluCylinder {
            base,
            top,
            height,
            slices,
            stacks,
        } => quadric.cylinder_draws(*base, *top, *height, *slices, *stacks),
        ShapeSpec::GluDisk {
            inner,
            outer,
            slices,
            loops,
        } => quadric.disk_draws(*inner, *outer, *slices, *loops),
        ShapeSpec::GluPartialDisk {
            inner,
            outer,
            slices,
            loops,
            start,
            sweep,
        } => quadric.partial_disk_draws(*inner, *outer, *slices, *loops, *start, *sweep),
        ShapeSpec::GlutSolidSphere {
            radius,
            slices,
            stacks,
        } => solids::sphere_draws(Style::Solid, *radius, *slices, *stacks),
        ShapeSpec::GlutWireSphere {
            radius,
            slices,
            stacks,
        } => solids::sphere_draws(Style::Wire, *radius, *slices, *stacks),
        ShapeSpec::GlutSolidCube { size } => solids::cube_draws(Style::Solid, *size),
        ShapeSpec::GlutWireCube { size } => solids::cube_draws(Style::Wire, *size),
        ShapeSpec::GlutSolidCone {
            base,
            height,
            slices,
            stacks,
        } => solids::cone_draws(Style::Solid, *base, *height, *slices, *stacks),
        ShapeSpec::GlutWireCone {
            base,
            height,
            slices,
            stacks,
        } => solids::cone_draws(Style::Wire, *base, *height, *slices, *stacks),
        ShapeSpec::GlutSolidTorus {
            inner,
            outer,
            sides,
            rings,
        } => solids::torus_draws(Style::Solid, *inner, *outer, *sides, *rings),
        ShapeSpec::GlutWireTorus {
            inner,
            outer,
            sides,
            rings,
        } => solids::torus_draws(Style::Wire, *inner, *outer, *sides, *rings),
        ShapeSpec::GlutSolidTetrahedron {} => solids::tetrahedron_draws(Style::Solid),
        ShapeSpec::GlutWireTetrahedron {} => solids::tetrahedron_draws(Style::Wire),
        ShapeSpec::GlutSolidOctahedron {} => solids::octahedron_draws(Style::Solid),
        ShapeSpec::GlutWireOctahedron {} => solids::octahedron_draws(Style::Wire),
        ShapeSpec::GlutSolidDodecahedron {} => solids::dodecahedron_draws(Style::Solid),
        ShapeSpec::GlutWireDodecahedron {} => solids::dodecahedron_draws(Style::Wire),
        ShapeSpec::GlutSolidIcosahedron {} => solids::icosahedron_draws(Style::Solid),
        ShapeSpec::GlutWireIcosahedron {} => solids::icosahedron_draws(Style::Wire),
        ShapeSpec::GlutSolidTeapot { size } => teapot::teapot_draws(Style::Solid, *size),
        ShapeSpec::GlutWireTeapot { size } => teapot::teapot_draws(Style::Wire, *size),
        ShapeSpec::BezierCurve {
            points,
            segments,
            mode: m,
        } => {
            let mode = mode(m, &["line", "point"])?;
            let points: Vec<Vec3> = points.iter().map(|p| Vec3::from(*p)).collect();
            g::Map1::new(0.0, 1.0, points)
                .and_then(|map| {
                    Ok(g::Evaluator1 {
                        vertex: Some(g::bezier::VertexMap1::Vertex3(map)),
                        grid: g::MapGrid1::new(*segments, 0.0, 1.0)?,
                        ..g::Evaluator1::default()
                    })
                })
                .and_then(|e| e.eval_mesh(mode, 0, *segments))
        }
        ShapeSpec::BezierSurface {
            points,
            segments: [nu, nv],
            mode: m,
            auto_normal,
            normal_map,
        } => {
            let mode = mode(m, &["fill", "line", "point"])?;
            let auto_normal = auto_normal.unwrap_or(true);
            if auto_normal && normal_map.is_some() {
                return Err(ctx.error(
                    span,
                    format!("{skey}.bezier_surface.normal_map"),
                    "GL_AUTO_NORMAL replaces GL_MAP2_NORMAL: a normal_map needs auto_normal = false",
                ));
            }
            let net = |rows: &[Vec<[f32; 3]>]| -> Vec<Vec<Vec3>> {
                rows.iter()
                    .map(|row| row.iter().map(|p| Vec3::from(*p)).collect())
                    .collect()
            };
            g::Map2::new(0.0, 1.0, 0.0, 1.0, net(points)).and_then(|map| {
                let mut e = g::Evaluator2::with_vertex_map(map);
                e.auto_normal = auto_normal;
                if let Some(rows) = normal_map {
                    e.normal = Some(g::Map2::new(0.0, 1.0, 0.0, 1.0, net(rows))?);
                }
                e.grid = g::MapGrid2::new(*nu, 0.0, 1.0, *nv, 0.0, 1.0)?;
                e.eval_mesh(mode, 0, *nu, 0, *nv)
            })
        }
        ShapeSpec::TextbookCylinder {
            radius,
            height,
            steps,
        } => textbook::cylinder_draws(*radius, *height, *steps),
        ShapeSpec::TextbookGear { teeth, radius } => {
            textbook::gear_draws(*teeth, *radius, 0.0, 0.0, true)
        }
        ShapeSpec::TextbookGlass {} => textbook::listing_5_4_glass_draws(),
        ShapeSpec::TextbookStraw {
            sides,
            radius,
            height,
        } => textbook::straw_draws(*sides, *radius, *height, model_color),
        ShapeSpec::TextbookUmbrella {
            sides,
            radius1,
            radius2,
            height,
        } => textbook::umbrella_draws(*sides, *radius1, *radius2, *height, model_color),
    };
    let generated = generated.map_err(|e| ctx.error(span.clone(), skey.clone(), e.to_string()))?;
    Ok(generated
        .into_iter()
        .map(|d| {
            // The generator's glNormal calls (GLU_NONE and the listings without normals make
            // none: the vertices keep GL's current normal, the initial (0, 0, 1)).
            let vertices = d
                .vertices
                .iter()
                .map(|v| {
                    let own = d.attributes.color.then_some(v.color);
                    // The generator's glTexCoord2f (s, t): GL's r = 0, q = 1; a generator that
                    // sets none leaves GL's initial (0, 0, 0, 1), which is also Vertex's value.
                    let mut vertex = colors.vertex(v.position, v.normal, own);
                    vertex.tex_coords[0] = [v.tex_coord.x, v.tex_coord.y, 0.0, 1.0];
                    vertex
                })
                .collect();
            SceneDraw {
                primitive: d.primitive,
                vertices,
                edge_flags: d.edge_flags.filter(|_| spec.edge_flags.unwrap_or(true)),
                // Generators start from GL's CCW and call glFrontFace(GL_CW) only for parts
                // wound the other way (the glass's inner wall, the teapot's patches), as the
                // GL code does between saving and restoring the state: those keep it; the
                // rest follow the object's `front_face`, as they would in GL.
                front_face: (d.front_face == crate::gpu::state::FrontFace::Cw)
                    .then_some(d.front_face),
            }
        })
        .collect())
}

/// An `[r, g, b]` or `[r, g, b, a]` colour with every component in [0, 1].
fn color(
    ctx: &Ctx<'_>,
    span: Option<Range<usize>>,
    key: &str,
    components: &[f32],
) -> Result<[f32; 4], Error> {
    let rgba = rgba_components(ctx, span.clone(), key, components)?;
    unit_interval(ctx, span, key, &rgba)?;
    Ok(rgba)
}

/// The vertices of `primitive` + `vertices` + `colors`.
fn listed_vertices(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    primitive: Primitive,
    vertices: &toml::Spanned<Vec<[f32; 3]>>,
    key: &str,
) -> Result<Vec<Vertex>, Error> {
    let positions = vertices.get_ref();
    let vspan = Some(vertices.span());
    for (i, p) in positions.iter().enumerate() {
        finite(ctx, vspan.clone(), &format!("{key}.vertices[{i}]"), p)?;
    }
    if let Some(rule) = count_rule(primitive, positions.len()) {
        return Err(ctx.error(
            vspan,
            format!("{key}.vertices"),
            format!(
                "{} needs {rule}, got {}",
                primitive.gl_name(),
                positions.len()
            ),
        ));
    }
    let mut colors = vec![[1.0, 1.0, 1.0, 1.0]];
    if let Some(given) = &spec.colors {
        let cspan = Some(given.span());
        let list = given.get_ref();
        if list.len() != 1 && list.len() != positions.len() {
            return Err(ctx.error(
                cspan,
                format!("{key}.colors"),
                format!(
                    "expected one colour per vertex ({}) or one for all, got {}",
                    positions.len(),
                    list.len()
                ),
            ));
        }
        colors = Vec::with_capacity(list.len());
        for (i, c) in list.iter().enumerate() {
            colors.push(color(ctx, cspan.clone(), &format!("{key}.colors[{i}]"), c)?);
        }
    }
    let normals = match spec.normals.as_ref() {
        Some(n) => match n.get_ref() {
            NormalsSpec::List(list) => per_vertex(
                ctx,
                n.span(),
                &format!("{key}.normals"),
                list,
                positions.len(),
            )?,
            // Refused by `object` before the vertices are made.
            NormalsSpec::Quadric(_) => vec![crate::gpu::vertex::INITIAL_NORMAL],
        },
        // No glNormal call: every vertex has GL's initial current normal.
        None => vec![crate::gpu::vertex::INITIAL_NORMAL],
    };
    let fog_coords = match &spec.fog_coords {
        Some(f) => {
            let singles: Vec<[f32; 1]> = f.get_ref().iter().map(|&c| [c]).collect();
            per_vertex(
                ctx,
                f.span(),
                &format!("{key}.fog_coords"),
                &singles,
                positions.len(),
            )?
        }
        None => vec![[0.0]],
    };
    let nth = |list_len: usize, i: usize| if list_len == 1 { 0 } else { i };
    Ok(positions
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            Vertex::new(p, colors[nth(colors.len(), i)])
                .with_normal(normals[nth(normals.len(), i)])
                .with_fog_coord(fog_coords[nth(fog_coords.len(), i)][0])
        })
        .collect())
}

/// A per-vertex attribute list: one value per vertex or one for all, every component finite.
fn per_vertex<const N: usize>(
    ctx: &Ctx<'_>,
    span: Range<usize>,
    key: &str,
    list: &[[f32; N]],
    vertex_count: usize,
) -> Result<Vec<[f32; N]>, Error> {
    if list.len() != 1 && list.len() != vertex_count {
        return Err(ctx.error(
            Some(span),
            key,
            format!(
                "expected one value per vertex ({vertex_count}) or one for all, got {}",
                list.len()
            ),
        ));
    }
    for (i, value) in list.iter().enumerate() {
        finite(ctx, Some(span.clone()), &format!("{key}[{i}]"), value)?;
    }
    Ok(list.to_vec())
}

/// A transform list's product in GL order (each step post-multiplies).
fn transforms(
    ctx: &Ctx<'_>,
    span: &Range<usize>,
    key: &str,
    list: &[TransformSpec],
) -> Result<Mat4, Error> {
    let mut model = Mat4::IDENTITY;
    for (i, t) in list.iter().enumerate() {
        let tkey = format!("{key}[{i}]");
        let step = match t {
            TransformSpec::Translate(v) => {
                finite(ctx, Some(span.clone()), &tkey, v)?;
                Mat4::from_translation(Vec3::from(*v))
            }
            TransformSpec::Rotate([deg, x, y, z]) => {
                finite(ctx, Some(span.clone()), &tkey, &[*deg, *x, *y, *z])?;
                crate::math::stack::gl_rotation(*deg, *x, *y, *z).ok_or_else(|| {
                    ctx.error(
                        Some(span.clone()),
                        tkey.clone(),
                        "rotate needs a non-zero axis [degrees, x, y, z]",
                    )
                })?
            }
            TransformSpec::Scale(v) => {
                finite(ctx, Some(span.clone()), &tkey, v)?;
                Mat4::from_scale(Vec3::from(*v))
            }
            TransformSpec::Matrix(m) => {
                finite(ctx, Some(span.clone()), &tkey, m)?;
                Mat4::from_cols_array(m)
            }
            TransformSpec::Shear(s) => {
                finite(ctx, Some(span.clone()), &tkey, &[s.amount])?;
                let axis = |a: AxisName| match a {
                    AxisName::X => math::Axis::X,
                    AxisName::Y => math::Axis::Y,
                    AxisName::Z => math::Axis::Z,
                };
                math::from_shear(axis(s.axis), axis(s.by), s.amount).map_err(|e| {
                    ctx.error(Some(span.clone()), format!("{tkey}.shear"), e.to_string())
                })?
            }
            TransformSpec::Euler(hpr) => {
                finite(ctx, Some(span.clone()), &tkey, hpr)?;
                let [h, p, r] = hpr.map(f32::to_radians);
                math::EulerAngles::new(h, p, r).to_mat4()
            }
            TransformSpec::Quat(q) => {
                finite(ctx, Some(span.clone()), &tkey, q)?;
                let q = glam::Quat::from_array(*q);
                if q.length() < 1e-12 {
                    return Err(ctx.error(
                        Some(span.clone()),
                        format!("{tkey}.quat"),
                        "expected a non-zero quaternion [x, y, z, w]",
                    ));
                }
                Mat4::from_quat(q.normalize())
            }
            TransformSpec::AxisAngle(a) => {
                finite(
                    ctx,
                    Some(span.clone()),
                    &tkey,
                    &[a.axis[0], a.axis[1], a.axis[2], a.degrees],
                )?;
                math::try_from_axis_angle(Vec3::from(a.axis), a.degrees.to_radians()).map_err(
                    |e| {
                        ctx.error(
                            Some(span.clone()),
                            format!("{tkey}.axis_angle.axis"),
                            e.to_string(),
                        )
                    },
                )?
            }
            TransformSpec::LookAt(l) => {
                look_at(ctx, Some(span.clone()), &format!("{tkey}.look_at"), l)?
            }
        };
        model *= step;
    }
    Ok(model)
}

/// Replaces the vertices' positions by their blend (textbook 3.69) under the skin's pose.
fn blend(
    ctx: &Ctx<'_>,
    skin: &toml::Spanned<SkinSpec>,
    key: &str,
    vertices: &mut [Vertex],
) -> Result<(), Error> {
    let span = skin.span();
    let spec = skin.get_ref();
    let invalid = |field: String, message: String| ctx.error(Some(span.clone()), field, message);
    let mut bones = Vec::with_capacity(spec.bones.len());
    for (i, b) in spec.bones.iter().enumerate() {
        let parent = match b.parent {
            None => None,
            Some(p) if (0..i as i64).contains(&p) => Some(p as usize),
            Some(p) => {
                return Err(invalid(
                    format!("{key}.bones[{i}].parent"),
                    format!("expected the index of an earlier bone (0..{i}), got {p}"),
                ))
            }
        };
        let bind = transforms(ctx, &span, &format!("{key}.bones[{i}].bind"), &b.bind)?;
        bones.push(math::Bone { bind, parent });
    }
    let skeleton =
        math::Skeleton::new(bones).map_err(|e| invalid(format!("{key}.bones"), e.to_string()))?;
    let weights = spec.weights.get_ref();
    if weights.len() != vertices.len() {
        return Err(ctx.error(
            Some(spec.weights.span()),
            format!("{key}.weights"),
            format!(
                "expected one list of [bone, weight] pairs per vertex ({}), got {}",
                vertices.len(),
                weights.len()
            ),
        ));
    }
    let mut pairs = Vec::with_capacity(weights.len());
    for (v, list) in weights.iter().enumerate() {
        let mut converted = Vec::with_capacity(list.len());
        for &(bone, w) in list {
            let Ok(bone) = u32::try_from(bone) else {
                return Err(ctx.error(
                    Some(spec.weights.span()),
                    format!("{key}.weights[{v}]"),
                    format!("expected a bone index >= 0, got {bone}"),
                ));
            };
            converted.push((bone, w));
        }
        pairs.push(converted);
    }
    let weights = math::SkinWeights::new(skeleton.bone_count(), &pairs).map_err(|e| {
        ctx.error(
            Some(spec.weights.span()),
            format!("{key}.weights"),
            e.to_string(),
        )
    })?;
    let pose_of = |list: &[Vec<TransformSpec>], pkey: &str| -> Result<Vec<Mat4>, Error> {
        if list.len() != skeleton.bone_count() {
            return Err(invalid(
                pkey.to_owned(),
                format!(
                    "expected one transform list per bone ({}), got {}",
                    skeleton.bone_count(),
                    list.len()
                ),
            ));
        }
        list.iter()
            .enumerate()
            .map(|(i, steps)| transforms(ctx, &span, &format!("{pkey}[{i}]"), steps))
            .collect()
    };
    let pose = match (&spec.pose, &spec.keys, spec.time) {
        (Some(pose), None, None) => pose_of(pose, &format!("{key}.pose"))?,
        (None, Some(keys), Some(time)) => {
            if keys.is_empty() || !time.is_finite() {
                return Err(invalid(
                    format!("{key}.keys"),
                    "expected at least one key and a finite time".into(),
                ));
            }
            let finite_times = keys.iter().all(|k| k.time.is_finite());
            if !finite_times || keys.windows(2).any(|w| w[0].time >= w[1].time) {
                return Err(invalid(
                    format!("{key}.keys"),
                    "expected keys with finite, increasing times".into(),
                ));
            }
            let poses: Vec<Vec<Mat4>> = keys
                .iter()
                .enumerate()
                .map(|(k, key_spec)| pose_of(&key_spec.pose, &format!("{key}.keys[{k}].pose")))
                .collect::<Result<_, _>>()?;
            // The bracketing keys; times outside hold the end poses.
            let next = keys
                .iter()
                .position(|k| k.time > time)
                .unwrap_or(keys.len());
            if next == 0 || next == keys.len() {
                poses[next.min(keys.len() - 1)].clone()
            } else {
                let (a, b) = (&keys[next - 1], &keys[next]);
                let t = (time - a.time) / (b.time - a.time);
                poses[next - 1]
                    .iter()
                    .zip(&poses[next])
                    .map(|(m0, m1)| {
                        let (s0, r0, t0) = m0.to_scale_rotation_translation();
                        let (s1, r1, t1) = m1.to_scale_rotation_translation();
                        Mat4::from_scale_rotation_translation(
                            s0.lerp(s1, t),
                            math::slerp(r0, r1, t),
                            t0.lerp(t1, t),
                        )
                    })
                    .collect()
            }
        }
        _ => {
            return Err(invalid(
                key.to_owned(),
                "expected either `pose` or `keys` with `time`".into(),
            ))
        }
    };
    let positions: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.position)).collect();
    let blended = skeleton
        .blend_positions(&positions, &weights, &pose)
        .map_err(|e| invalid(key.to_owned(), e.to_string()))?;
    // GL's vertex blending moves the normal with the same weights (through each bone's
    // normal matrix), the current normal included when the object lists none.
    let normals: Vec<Vec3> = vertices.iter().map(|v| Vec3::from(v.normal)).collect();
    let blended_normals = skeleton
        .blend_normals(&normals, &weights, &pose)
        .map_err(|e| invalid(key.to_owned(), e.to_string()))?;
    for ((v, p), n) in vertices.iter_mut().zip(blended).zip(blended_normals) {
        v.position = p.to_array();
        v.normal = n.to_array();
    }
    Ok(())
}

/// Where a scene came from, for messages about scenes built in code.
pub fn builtin_path(name: &str) -> PathBuf {
    PathBuf::from(format!("<built-in {name}>"))
}
