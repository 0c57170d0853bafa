//! Real OpenGL as an independent oracle: Mesa's OSMesa (GL 1.x fixed function on the CPU)
//! runs a C program the test writes, and its picture is compared with Ashlar's.
//!
//! [`render_gl`] compiles `tests/real_gl/osmesa_main.c` with the test's GL calls as the body
//! of `draw()` (system `cc`, `-lOSMesa -lGLU -lm`, in a temporary directory), runs it and
//! reads back its PAM. GL's semantics (quad strips, glPolygonMode per face, edge flags,
//! GL_FLAT's provoking vertex, glOrtho, point sizes) are Mesa's GL front end, not Ashlar.
//! Mesa 22 has no classic swrast any more: OSMesa rasterizes on a Gallium driver, llvmpipe
//! ([`Driver::Llvmpipe`], the default) or softpipe. llvmpipe's aliased lines follow GL's
//! diamond-exit rule with its (ε, ε²) tie-break exactly; softpipe's do not (a vertical line
//! from (10, 5) to (10, 15): llvmpipe column 9, rows 5–14 as GL says, softpipe column 10,
//! rows 4–13), so llvmpipe is the oracle. It shares its triangle rasterizer with lavapipe;
//! softpipe's shares nothing with it, and `filled_figures_match_softpipe_too` checks the
//! filled figures there as well. [`scene_program`] writes the GL program of a scene from the scene's own data (its
//! TOML's camera and transform calls, its objects' state, draws, vertices, colours and edge
//! flags), so the two cannot drift apart.
//!
//! Without `cc` or OSMesa a test that needs them fails under `ASHLAR_VALIDATION=1` (which
//! `make test` sets after `scripts/install-deps.sh` installed them) and is skipped, saying
//! so, otherwise.

use crate::common;

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use ashlar::geometry::Primitive;
use ashlar::gpu::state::{CompareFunc, CullFace, FrontFace, PolygonMode, ShadeModel};
use ashlar::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, FogCoord, FogMode, Hint, Shading, SpecularModel,
};
use ashlar::render::{RasterState, Renderer};
use ashlar::scene::format::{ObjectSpec, ProjectionSpec, SceneFile, TransformSpec};
use ashlar::scene::Scene;
use image::RgbaImage;

use crate::image_diff::{difference_picture, distance, save_for_inspection, shifted, Tolerance};

/// The C side: context, `draw()`, readback.
const OSMESA_MAIN: &str = include_str!("../real_gl/osmesa_main.c");

/// The Gallium driver OSMesa rasterizes with (`GALLIUM_DRIVER`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Driver {
    /// GL-conformant lines; its triangle rasterizer is lavapipe's.
    Llvmpipe,
    /// Gallium's reference driver: shares no rasterizer code with lavapipe.
    Softpipe,
}

impl Driver {
    fn name(self) -> &'static str {
        match self {
            Self::Llvmpipe => "llvmpipe",
            Self::Softpipe => "softpipe",
        }
    }
}

fn compiler() -> String {
    std::env::var("CC").unwrap_or_else(|_| "cc".to_owned())
}

/// Compiles `osmesa_main.c` with `body` as `draw()`'s body into `dir/gl`.
fn compile(dir: &Path, body: &str) -> Result<std::path::PathBuf, String> {
    let main = dir.join("osmesa_main.c");
    let draw = dir.join("draw.c");
    let program = dir.join("gl");
    std::fs::write(&main, OSMESA_MAIN).map_err(|e| format!("{}: {e}", main.display()))?;
    std::fs::write(
        &draw,
        format!("#include <GL/gl.h>\n#include <GL/glu.h>\n\nvoid draw(void) {{\n{body}}}\n"),
    )
    .map_err(|e| format!("{}: {e}", draw.display()))?;
    let output = Command::new(compiler())
        .arg("-O1")
        .arg("-o")
        .arg(&program)
        .arg(&main)
        .arg(&draw)
        .args(["-lOSMesa", "-lGLU", "-lm"])
        .output()
        .map_err(|e| format!("cannot run `{}`: {e}", compiler()))?;
    if !output.status.success() {
        return Err(format!(
            "`{} … -lOSMesa -lGLU -lm` failed:\n{}",
            compiler(),
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    Ok(program)
}

/// Runs a compiled program at `width × height`; its picture and GL_RENDERER.
fn run(
    program: &Path,
    driver: Driver,
    width: u32,
    height: u32,
) -> Result<(RgbaImage, String), String> {
    let output = Command::new(program)
        .arg(width.to_string())
        .arg(height.to_string())
        .env("GALLIUM_DRIVER", driver.name())
        .output()
        .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    if !output.status.success() {
        return Err(format!(
            "{} failed ({}):\n{stderr}",
            program.display(),
            output.status
        ));
    }
    let renderer = stderr
        .lines()
        .find_map(|l| l.strip_prefix("GL_RENDERER "))
        .unwrap_or("unknown")
        .to_owned();
    Ok((parse_pam(&output.stdout, width, height)?, renderer))
}

/// A binary PAM of `width × height` RGB_ALPHA pixels, as `osmesa_main.c` writes it.
fn parse_pam(bytes: &[u8], width: u32, height: u32) -> Result<RgbaImage, String> {
    const END: &[u8] = b"ENDHDR\n";
    let end = bytes
        .windows(END.len())
        .position(|w| w == END)
        .ok_or("no PAM header")?;
    let header = String::from_utf8_lossy(&bytes[..end]);
    let expected =
        format!("P7\nWIDTH {width}\nHEIGHT {height}\nDEPTH 4\nMAXVAL 255\nTUPLTYPE RGB_ALPHA\n");
    if header != expected {
        return Err(format!("unexpected PAM header {header:?}"));
    }
    RgbaImage::from_raw(width, height, bytes[end + END.len()..].to_vec())
        .ok_or_else(|| "PAM data of the wrong length".to_owned())
}

/// Whether cc and OSMesa work here: an empty program compiled and run once per process.
fn availability() -> &'static Result<String, String> {
    static AVAILABLE: OnceLock<Result<String, String>> = OnceLock::new();
    AVAILABLE.get_or_init(|| {
        let dir = tempfile::tempdir().map_err(|e| format!("temporary directory: {e}"))?;
        let program = compile(dir.path(), "")?;
        run(&program, Driver::Llvmpipe, 1, 1).map(|(_, renderer)| renderer)
    })
}

/// GL's picture of `c_body` (statements of `void draw(void)`, after `#include <GL/gl.h>` and
/// `<GL/glu.h>`) in a `width × height` OSMesa context, row 0 the top row as Ashlar's.
/// `None` (with a note on stderr) when cc or OSMesa is missing and `ASHLAR_VALIDATION=1` is
/// not set; a panic when it is. A body that does not compile, or a GL error, panics.
pub fn render_gl(c_body: &str, width: u32, height: u32) -> Option<RgbaImage> {
    render_gl_on(Driver::Llvmpipe, c_body, width, height)
}

/// [`render_gl`] on the given driver. Panics when Mesa runs another one than asked for.
pub fn render_gl_on(driver: Driver, c_body: &str, width: u32, height: u32) -> Option<RgbaImage> {
    match availability() {
        Ok(_) => {}
        Err(why) if common::validation_demanded() => panic!(
            "real GL (OSMesa) is unavailable and ASHLAR_VALIDATION=1: {why}\n\
             install a C compiler and libosmesa6-dev libglu1-mesa-dev (scripts/install-deps.sh)"
        ),
        Err(why) => {
            eprintln!("skipped: real GL (OSMesa) is unavailable: {why}");
            return None;
        }
    }
    let dir = tempfile::tempdir().expect("temporary directory");
    let program = compile(dir.path(), c_body).unwrap_or_else(|e| panic!("GL program: {e}"));
    let (image, renderer) =
        run(&program, driver, width, height).unwrap_or_else(|e| panic!("GL program: {e}"));
    assert!(
        renderer.starts_with(driver.name()),
        "asked Mesa for {}, got GL_RENDERER {renderer}",
        driver.name()
    );
    Some(image)
}

/// A C float literal that converts back to exactly `x`: 9 significant digits round-trip an
/// f32, and lie too far from a midpoint between two f32s for the trip through a C double to
/// round differently.
fn c_float(x: f32) -> String {
    assert!(x.is_finite(), "{x} has no C literal");
    format!("{x:.8e}")
}

pub(crate) fn c_floats(values: &[f32]) -> String {
    values
        .iter()
        .map(|&x| c_float(x))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn gl_primitive(primitive: Primitive) -> &'static str {
    match primitive {
        Primitive::Points => "GL_POINTS",
        Primitive::Lines => "GL_LINES",
        Primitive::LineStrip => "GL_LINE_STRIP",
        Primitive::LineLoop => "GL_LINE_LOOP",
        Primitive::Triangles => "GL_TRIANGLES",
        Primitive::TriangleStrip => "GL_TRIANGLE_STRIP",
        Primitive::TriangleFan => "GL_TRIANGLE_FAN",
        Primitive::Quads => "GL_QUADS",
        Primitive::QuadStrip => "GL_QUAD_STRIP",
        Primitive::Polygon => "GL_POLYGON",
    }
}

fn gl_compare(func: CompareFunc) -> &'static str {
    match func {
        CompareFunc::Never => "GL_NEVER",
        CompareFunc::Less => "GL_LESS",
        CompareFunc::Equal => "GL_EQUAL",
        CompareFunc::Lequal => "GL_LEQUAL",
        CompareFunc::Greater => "GL_GREATER",
        CompareFunc::Notequal => "GL_NOTEQUAL",
        CompareFunc::Gequal => "GL_GEQUAL",
        CompareFunc::Always => "GL_ALWAYS",
    }
}

fn gl_polygon_mode(mode: PolygonMode) -> &'static str {
    match mode {
        PolygonMode::Fill => "GL_FILL",
        PolygonMode::Line => "GL_LINE",
        PolygonMode::Point => "GL_POINT",
    }
}

fn gl_front_face(face: FrontFace) -> &'static str {
    match face {
        FrontFace::Ccw => "GL_CCW",
        FrontFace::Cw => "GL_CW",
    }
}

fn gl_enable(capability: &str, on: bool) -> String {
    format!(
        "    {}({capability});\n",
        if on { "glEnable" } else { "glDisable" }
    )
}

/// The GL calls that set `state` (every translated piece of it, so objects do not inherit
/// each other's), for a `width × height` window. Panics on state not translated yet.
fn state_calls(state: &RasterState, width: u32, height: u32) -> String {
    assert!(
        state.blend.is_none()
            && !state.stencil.enabled
            && state.line_stipple.is_none()
            && state.polygon_stipple.is_none()
            && !state.clips()
            && state.color_mask.0 == [true; 4],
        "scene_program does not translate blending, stencil, stipples, clip planes or colour \
         masks yet: {state:?}"
    );
    let mut c = gl_enable("GL_DEPTH_TEST", state.depth_test);
    let [near, far] = state.depth_range;
    let _ = writeln!(
        c,
        "    glDepthFunc({});\n    glDepthMask({});\n    glDepthRange({}, {});",
        gl_compare(state.depth_func),
        if state.depth_mask {
            "GL_TRUE"
        } else {
            "GL_FALSE"
        },
        c_float(near),
        c_float(far)
    );
    let culled = match state.cull_face {
        CullFace::None => None,
        CullFace::Front => Some("GL_FRONT"),
        CullFace::Back => Some("GL_BACK"),
        CullFace::FrontAndBack => Some("GL_FRONT_AND_BACK"),
    };
    c += &gl_enable("GL_CULL_FACE", culled.is_some());
    if let Some(face) = culled {
        let _ = writeln!(c, "    glCullFace({face});");
    }
    let _ = writeln!(
        c,
        "    glFrontFace({});\n    glPolygonMode(GL_FRONT, {});\n    glPolygonMode(GL_BACK, {});",
        gl_front_face(state.front_face),
        gl_polygon_mode(state.polygon_mode.front),
        gl_polygon_mode(state.polygon_mode.back)
    );
    let _ = writeln!(
        c,
        "    glShadeModel({});\n    glLineWidth({});\n    glPointSize({});",
        match state.shade_model {
            ShadeModel::Smooth => "GL_SMOOTH",
            ShadeModel::Flat => "GL_FLAT",
            ShadeModel::Phong => panic!("the phong shade model is Ashlar's: no GL equivalent"),
        },
        c_float(state.line_width),
        c_float(state.point_size)
    );
    c += &gl_enable("GL_POINT_SMOOTH", state.point_smooth);
    c += &gl_enable("GL_ALPHA_TEST", state.alpha_test);
    let alpha = state.alpha_func;
    let _ = writeln!(
        c,
        "    glAlphaFunc({}, {});",
        gl_compare(alpha.func),
        c_float(alpha.reference)
    );
    c += &gl_enable("GL_SCISSOR_TEST", state.scissor.is_some());
    if let Some([x, y, w, h]) = state.scissor {
        let _ = writeln!(c, "    glScissor({x}, {y}, {w}, {h});");
    }
    let [x, y, w, h] = state
        .viewport
        .unwrap_or([0, 0, width as i32, height as i32]);
    let _ = writeln!(c, "    glViewport({x}, {y}, {w}, {h});");
    c
}

/// A colour key of the scene format as GL's four floats: `[r, g, b]` has alpha 1.
fn rgba(value: &[f32]) -> Vec<f32> {
    let mut rgba = value.to_vec();
    if rgba.len() == 3 {
        rgba.push(1.0);
    }
    rgba
}

/// A `gl*fv` call with `values` as a static array: `call` is the call up to its last
/// argument, e.g. `glLightfv(GL_LIGHT0, GL_POSITION`.
fn vector_call(call: &str, values: &[f32]) -> String {
    format!(
        "    {{ static const GLfloat v[] = {{{}}}; {call}, v); }}\n",
        c_floats(values)
    )
}

/// The `[[light]]` and `[lighting]` tables as the glLight and glLightModel calls a GL program
/// makes right after gluLookAt: GL itself takes the world-space positions and spot directions
/// through the modelview current at the call (the view) into eye space. Keys a table leaves
/// out are not set and keep GL's initial values.
fn light_calls(file: &SceneFile) -> String {
    let mut c = String::new();
    for (i, light) in file.lights.iter().map(|l| l.get_ref()).enumerate() {
        let id = format!("GL_LIGHT0 + {i}");
        c += &gl_enable(&id, true);
        for (pname, value) in [
            ("GL_AMBIENT", &light.ambient),
            ("GL_DIFFUSE", &light.diffuse),
            ("GL_SPECULAR", &light.specular),
        ] {
            if let Some(value) = value {
                c += &vector_call(&format!("glLightfv({id}, {pname}"), &rgba(value.get_ref()));
            }
        }
        if let Some(position) = &light.position {
            c += &vector_call(&format!("glLightfv({id}, GL_POSITION"), position.get_ref());
        }
        if let Some(direction) = &light.spot_direction {
            c += &vector_call(
                &format!("glLightfv({id}, GL_SPOT_DIRECTION"),
                direction.get_ref(),
            );
        }
        for (pname, value) in [
            ("GL_SPOT_EXPONENT", &light.spot_exponent),
            ("GL_SPOT_CUTOFF", &light.spot_cutoff),
            ("GL_CONSTANT_ATTENUATION", &light.constant_attenuation),
            ("GL_LINEAR_ATTENUATION", &light.linear_attenuation),
            ("GL_QUADRATIC_ATTENUATION", &light.quadratic_attenuation),
        ] {
            if let Some(value) = value {
                let _ = writeln!(
                    c,
                    "    glLightf({id}, {pname}, {});",
                    c_float(*value.get_ref())
                );
            }
        }
    }
    if let Some(model) = file.lighting.as_ref().map(|m| m.get_ref()) {
        if let Some(ambient) = &model.global_ambient {
            c += &vector_call(
                "glLightModelfv(GL_LIGHT_MODEL_AMBIENT",
                &rgba(ambient.get_ref()),
            );
        }
        for (pname, value) in [
            ("GL_LIGHT_MODEL_TWO_SIDE", model.two_side),
            ("GL_LIGHT_MODEL_LOCAL_VIEWER", model.local_viewer),
        ] {
            if let Some(on) = value {
                let _ = writeln!(c, "    glLightModeli({pname}, {});", u8::from(on));
            }
        }
        if let Some(separate) = model.separate_specular {
            let control = if separate {
                "GL_SEPARATE_SPECULAR_COLOR"
            } else {
                "GL_SINGLE_COLOR"
            };
            let _ = writeln!(
                c,
                "    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {control});"
            );
        }
    }
    c
}

/// GL's initial material (GL 2.1 §2.14.2), where every scene object starts.
const GL_INITIAL_MATERIAL: [(&str, [f32; 4]); 4] = [
    ("GL_AMBIENT", [0.2, 0.2, 0.2, 1.0]),
    ("GL_DIFFUSE", [0.8, 0.8, 0.8, 1.0]),
    ("GL_SPECULAR", [0.0, 0.0, 0.0, 1.0]),
    ("GL_EMISSION", [0.0, 0.0, 0.0, 1.0]),
];

/// An object's `material`, `front_material` and `back_material` as glMaterial calls, from
/// GL's initial material, with colour tracking off while they are made (an enabled
/// glColorMaterial would overwrite its colour at once).
fn material_calls(spec: &ObjectSpec) -> String {
    let mut c = gl_enable("GL_COLOR_MATERIAL", false);
    for (pname, value) in GL_INITIAL_MATERIAL {
        c += &vector_call(&format!("glMaterialfv(GL_FRONT_AND_BACK, {pname}"), &value);
    }
    c += "    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 0);\n";
    for (face, material) in [
        ("GL_FRONT_AND_BACK", &spec.material),
        ("GL_FRONT", &spec.front_material),
        ("GL_BACK", &spec.back_material),
    ] {
        let Some(material) = material.as_ref().map(|m| m.get_ref()) else {
            continue;
        };
        assert!(
            matches!(material.specular_model, None | Some(SpecularModel::Blinn)),
            "GL has only Blinn's specular term"
        );
        for (pname, value) in [
            ("GL_AMBIENT", &material.ambient),
            ("GL_DIFFUSE", &material.diffuse),
            ("GL_SPECULAR", &material.specular),
            ("GL_EMISSION", &material.emission),
        ] {
            if let Some(value) = value {
                c += &vector_call(
                    &format!("glMaterialfv({face}, {pname}"),
                    &rgba(value.get_ref()),
                );
            }
        }
        if let Some(shininess) = &material.shininess {
            let _ = writeln!(
                c,
                "    glMaterialf({face}, GL_SHININESS, {});",
                c_float(*shininess.get_ref())
            );
        }
    }
    c
}

/// The glColorMaterial call of colour tracking.
pub fn gl_color_material(tracking: ColorMaterial) -> String {
    let face = match tracking.faces {
        Faces::Front => "GL_FRONT",
        Faces::Back => "GL_BACK",
        Faces::FrontAndBack => "GL_FRONT_AND_BACK",
    };
    let mode = match tracking.mode {
        ColorMaterialMode::Ambient => "GL_AMBIENT",
        ColorMaterialMode::Diffuse => "GL_DIFFUSE",
        ColorMaterialMode::Specular => "GL_SPECULAR",
        ColorMaterialMode::Emission => "GL_EMISSION",
        ColorMaterialMode::AmbientAndDiffuse => "GL_AMBIENT_AND_DIFFUSE",
    };
    format!("glColorMaterial({face}, {mode});")
}

/// GL_FOG_MODE's value.
pub fn gl_fog_mode(mode: FogMode) -> &'static str {
    match mode {
        FogMode::Linear => "GL_LINEAR",
        FogMode::Exp => "GL_EXP",
        FogMode::Exp2 => "GL_EXP2",
    }
}

/// glHint's value.
pub fn gl_hint(hint: Hint) -> &'static str {
    match hint {
        Hint::Fastest => "GL_FASTEST",
        Hint::Nicest => "GL_NICEST",
        Hint::DontCare => "GL_DONT_CARE",
    }
}

/// The lighting switches, colour tracking and fog of an object's settled state (its
/// `[state]` keys with its own), each set or reset so objects do not inherit each other's.
fn shading_calls(shading: &Shading) -> String {
    let mut c = gl_enable("GL_LIGHTING", shading.lighting);
    c += &gl_enable("GL_NORMALIZE", shading.normalize);
    c += &gl_enable("GL_RESCALE_NORMAL", shading.rescale_normal);
    if let Some(tracking) = shading.color_material {
        let _ = writeln!(c, "    {}", gl_color_material(tracking));
        c += &gl_enable("GL_COLOR_MATERIAL", true);
    }
    let fog = shading.active_fog();
    c += &gl_enable("GL_FOG", fog.is_some());
    if let Some(fog) = fog {
        assert_eq!(
            fog.coord,
            FogCoord::Depth,
            "scene_program translates the eye-depth fog distance only"
        );
        let _ = writeln!(
            c,
            "    glFogi(GL_FOG_MODE, {});\n    glHint(GL_FOG_HINT, {});",
            gl_fog_mode(fog.mode),
            gl_hint(fog.hint)
        );
        c += &vector_call("glFogfv(GL_FOG_COLOR", &fog.color);
        for (pname, value) in [
            ("GL_FOG_START", fog.start),
            ("GL_FOG_END", fog.end),
            ("GL_FOG_DENSITY", fog.density),
        ] {
            let _ = writeln!(c, "    glFogf({pname}, {});", c_float(value));
        }
    }
    c
}

/// The GL call of one modelling step, as the scene format names them after GL.
fn transform_call(step: &TransformSpec) -> String {
    match step {
        TransformSpec::Translate(t) => format!("    glTranslatef({});\n", c_floats(t)),
        TransformSpec::Rotate(r) => format!("    glRotatef({});\n", c_floats(r)),
        TransformSpec::Scale(s) => format!("    glScalef({});\n", c_floats(s)),
        TransformSpec::Matrix(m) => format!(
            "    {{ static const GLfloat m[16] = {{{}}}; glMultMatrixf(m); }}\n",
            c_floats(m)
        ),
        other => panic!("scene_program does not translate {other:?} (no GL 1.x call)"),
    }
}

/// The GL program (a `draw()` body for [`render_gl`]) that draws `scene`, parsed from `toml`:
/// glClear with its clear values; its projection as glOrtho, glFrustum or gluPerspective and
/// its gluLookAt, with the TOML's parameters; its lights and light model as the TOML gives
/// them, after gluLookAt ([`light_calls`]); per object its state, its TOML materials and its
/// lighting and fog switches, its transform steps as glTranslatef/glRotatef/glScalef/
/// glMultMatrixf between glPushMatrix and glPopMatrix, and each draw as glBegin, per vertex
/// glEdgeFlag (when the draw has edge flags), glColor4f, glNormal3f and glVertex3f, glEnd.
/// Panics on what it does not translate yet (techniques, blending, stencil, stipples, clip
/// planes, Euler/quaternion steps, fog coordinates) and on what GL lacks (the phong shade
/// model, specular terms other than Blinn's).
pub fn scene_program(toml: &str, scene: &Scene) -> String {
    assert!(
        scene.reflection.is_none()
            && scene.shadow.is_none()
            && scene.transparency == ashlar::render::technique::Transparency::None,
        "scene_program does not translate the multi-pass techniques"
    );
    let file: SceneFile = toml::from_str(toml).expect("the scene's TOML");
    let mut c = String::new();
    let clear = &scene.clear;
    let mut bits = Vec::new();
    if let Some(color) = clear.color {
        let _ = writeln!(c, "    glClearColor({});", c_floats(&color));
        bits.push("GL_COLOR_BUFFER_BIT");
    }
    if let Some(depth) = clear.depth {
        let _ = writeln!(c, "    glClearDepth({});", c_float(depth));
        bits.push("GL_DEPTH_BUFFER_BIT");
    }
    if let Some(stencil) = clear.stencil {
        let _ = writeln!(c, "    glClearStencil({stencil});");
        bits.push("GL_STENCIL_BUFFER_BIT");
    }
    if !bits.is_empty() {
        let _ = writeln!(c, "    glClear({});", bits.join(" | "));
    }
    c += "    glMatrixMode(GL_PROJECTION);\n    glLoadIdentity();\n";
    match file.camera.projection.as_ref().map(|p| p.get_ref()) {
        None => {}
        Some(ProjectionSpec::Ortho(v)) => {
            let args = [v.left, v.right, v.bottom, v.top, v.near, v.far];
            let _ = writeln!(c, "    glOrtho({});", c_floats(&args));
        }
        Some(ProjectionSpec::Frustum(v)) => {
            let args = [v.left, v.right, v.bottom, v.top, v.near, v.far];
            let _ = writeln!(c, "    glFrustum({});", c_floats(&args));
        }
        Some(ProjectionSpec::Perspective(p)) => {
            let args = [p.fovy, p.aspect, p.near, p.far];
            let _ = writeln!(c, "    gluPerspective({});", c_floats(&args));
        }
    }
    c += "    glMatrixMode(GL_MODELVIEW);\n    glLoadIdentity();\n";
    if let Some(look) = file.camera.look_at.as_ref().map(|l| l.get_ref()) {
        let args: Vec<f32> = [look.eye, look.center, look.up].concat();
        let _ = writeln!(c, "    gluLookAt({});", c_floats(&args));
    }
    c += &light_calls(&file);
    assert_eq!(file.objects.len(), scene.objects.len(), "objects");
    for (spec, object) in file.objects.iter().zip(&scene.objects) {
        assert!(
            spec.get_ref().skin.is_none(),
            "scene_program does not translate vertex blending"
        );
        let _ = writeln!(c, "    /* object {} */", object.index);
        c += &state_calls(&object.state, scene.width, scene.height);
        c += &material_calls(spec.get_ref());
        c += &shading_calls(&object.state.shading);
        c += "    glPushMatrix();\n";
        for step in &spec.get_ref().transform {
            c += &transform_call(step);
        }
        for draw in &object.draws {
            let front_face = draw.front_face.unwrap_or(object.state.front_face);
            let _ = writeln!(c, "    glFrontFace({});", gl_front_face(front_face));
            // Ashlar splits quads and quad strips as Mesa does (`quad_split`): the draw goes
            // to GL as it is.
            // The vertices as static data (colour, normal, position) and one loop of the
            // immediate-mode calls over them: the same calls, and a program that compiles in
            // a fraction of the time of one statement per call for the large meshes.
            c += "    {\n        static const GLfloat v[][10] = {\n";
            for vertex in &draw.vertices {
                let _ = writeln!(
                    c,
                    "            {{{}, {}, {}}},",
                    c_floats(&vertex.color),
                    c_floats(&vertex.normal),
                    c_floats(&vertex.position)
                );
            }
            c += "        };\n";
            if let Some(flags) = &draw.edge_flags {
                let flags: Vec<&str> = flags
                    .iter()
                    .map(|&f| if f { "GL_TRUE" } else { "GL_FALSE" })
                    .collect();
                let _ = writeln!(
                    c,
                    "        static const GLboolean e[] = {{{}}};",
                    flags.join(", ")
                );
            }
            let _ = writeln!(c, "        glBegin({});", gl_primitive(draw.primitive));
            c += "        for (unsigned i = 0; i < sizeof v / sizeof v[0]; ++i) {\n";
            if draw.edge_flags.is_some() {
                c += "            glEdgeFlag(e[i]);\n";
            }
            c += "            glColor4fv(v[i]);\n            glNormal3fv(v[i] + 4);\n            glVertex3fv(v[i] + 7);\n        }\n";
            c += "        glEnd();\n        glEdgeFlag(GL_TRUE);\n    }\n";
        }
        c += "    glPopMatrix();\n";
    }
    c
}

#[test]
fn real_gl_pictures_are_top_row_first() {
    // A red rectangle over GL window pixels x in [0, 3), y in [0, 2): the bottom-left corner.
    let body = "    glClearColor(0, 0, 1, 1);\n    glClear(GL_COLOR_BUFFER_BIT);\n\
                glMatrixMode(GL_PROJECTION);\n    glLoadIdentity();\n    glOrtho(0, 8, 0, 4, -1, 1);\n\
                glColor3f(1, 0, 0);\n    glRecti(0, 0, 3, 2);\n";
    let Some(image) = render_gl(body, 8, 4) else {
        return;
    };
    for (x, y, pixel) in image.enumerate_pixels() {
        // Row 0 of the picture is GL's top row (y = 3).
        let inside = x < 3 && y >= 2;
        let want = if inside {
            [255, 0, 0, 255]
        } else {
            [0, 0, 255, 255]
        };
        assert_eq!(pixel.0, want, "pixel ({x}, {y}) from the top left");
    }
}

/// A scene's picture by Ashlar and by real GL, both from the scene's own data.
pub(crate) fn ashlar_and_gl(
    r: &mut Renderer,
    toml: &str,
    scene: &Scene,
) -> Option<(RgbaImage, RgbaImage)> {
    let gl = render_gl(&scene_program(toml, scene), scene.width, scene.height)?;
    Some((scene.render(r).expect("renders"), gl))
}

fn scene_from(toml: &str) -> Scene {
    ashlar::scene::parse(toml, Path::new("real_gl.toml")).expect("scene parses")
}

/// `image` with every alpha 1: Mesa's GL_POINT_SMOOTH writes no coverage into alpha (below).
fn opaque(image: &RgbaImage) -> RgbaImage {
    let mut image = image.clone();
    for pixel in image.pixels_mut() {
        pixel.0[3] = 255;
    }
    image
}

/// How a figure is compared with GL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channels {
    Rgba,
    /// Colour only: see `point_smooth` below.
    Rgb,
}

/// A chapter-4 figure, its tolerance against real GL and what that tolerance allows for.
struct GlFigure {
    name: &'static str,
    channels: Channels,
    tolerance: Tolerance,
}

const fn gl_figure(
    name: &'static str,
    channels: Channels,
    differing: usize,
    outside_edge_band: usize,
) -> GlFigure {
    GlFigure {
        name,
        channels,
        tolerance: Tolerance {
            differing,
            outside_edge_band,
        },
    }
}

/// The chapter-4 figures compared with real GL (llvmpipe), with the demo's known-wrong
/// variants (and the 1-px shifts) as proof that each comparison can fail. Tolerances by the
/// rule of `demo::derived_tolerance`: halfway from Ashlar's distance to GL's picture to the
/// nearest wrong variant's (`cargo test --test render real_gl:: -- --nocapture` prints
/// them all).
const GL_FIGURES: &[GlFigure] = &[
    // Ashlar vs GL 3/0 and 7/0: the ends of back-face edges at the rims (the polygon-mode
    // shader's rectangles against GL's diamond-exit lines). Nearest wrong: 1-px shifts
    // 794/0 (x: 2228/1), back faces culled 483/474, depth test toggled 556/165.
    gl_figure("cylinder_depth_test", Channels::Rgba, 398, 0),
    gl_figure("cylinder_no_depth_test", Channels::Rgba, 496, 81),
    // Exact: filled flat quads. Nearest wrong: shift in y 400/0, culling off 485/476.
    gl_figure("cylinder_cull_back", Channels::Rgba, 200, 200),
    // Exact (since line-mode edges break ties as GL does). Nearest wrong: line width + 1
    // 416/0, back faces culled 420/420.
    gl_figure("winding", Channels::Rgba, 208, 208),
    gl_figure("cylinder_filled_back", Channels::Rgba, 300, 300),
    // Exact. Nearest wrong: shifts 80/0, point size + 1 81/0.
    gl_figure("point_square", Channels::Rgba, 40, 40),
    // Colour exact (the same disc of pixel centres); alpha: see
    // `smooth_point_differs_from_mesa_in_rim_alpha_only`. Nearest wrong: size + 1 40/0.
    gl_figure("point_smooth", Channels::Rgb, 20, 20),
    // 76/0 and 206/0, all Ashlar-only and in the edge band: pixels beside GL's diamond-exit
    // lines that the shader's 1-px edge rectangles also cover on the slanted tooth edges
    // (README: rectangles approximate GL's lines). Nearest wrong: edge flags toggled 478/240 and
    // 348/308, line width + 1 2288/40 and 2368/48.
    gl_figure("gear_all_edges", Channels::Rgba, 1596, 20),
    gl_figure("gear_edge_flags", Channels::Rgba, 1473, 24),
    // 346/0: the control polygon's horizontal segment lies on the pixel boundary y = 260.
    // GL takes row 259, Vulkan's Bresenham lines row 260 (their tie-break is GL's in
    // framebuffer coordinates, y down): 173 px each side; see
    // `native_lines_on_a_pixel_boundary_take_the_upper_row`. Nearest wrong: line width 1
    // 777/12, GL_POINT_SMOOTH 410/9, shift in y 945/0.
    gl_figure("bezier_curve", Channels::Rgba, 639, 4),
    // 13/13: back-face edge pixels near the silhouettes, colours within 6/255 of GL's or
    // drawn on one side only (rectangle vs line interpolation of the end colours). Nearest
    // wrong: shifts 40435/20 and 794/24.
    gl_figure("cylinder_smooth", Channels::Rgba, 16, 16),
];

/// The lit figures real GL can draw (Blinn's specular term, no phong shade model, no
/// techniques) against llvmpipe, by the same rule. GL is exact nowhere here: Mesa lights in
/// f32 too, in its own order of operations, and rounds its own way, so the tolerance is
/// derived as for the chapter-4 figures: halfway to the nearest wrong variant.
///
/// Measured: Ashlar and Mesa agree within the channel tolerance at every pixel of all four
/// (0/0; the quads split alike, `quad_split`). Outside the edge band nothing may differ, as in `lighting::lighting_matches_real_gl`; in all, halfway to
/// the nearest wrong variant (a 1-px shift each time: every other variant differs outside the
/// band).
const LIT_GL_FIGURES: &[GlFigure] = &[
    // Nearest wrong: shifted 1 px in x 4632/0.
    gl_figure("spot_and_point_lights", Channels::Rgba, 2316, 0),
    // Nearest wrong: shifted 1 px in y 526/0.
    gl_figure("two_sided_cylinder", Channels::Rgba, 263, 0),
    // Nearest wrong: shifted 1 px in y 519/0.
    gl_figure("one_sided_cylinder", Channels::Rgba, 259, 0),
    // Nearest wrong: shifted 1 px in y 8316/0.
    gl_figure("fog_modes", Channels::Rgba, 4158, 0),
];

/// Each figure of `figures` by Ashlar and by real GL within its tolerance, and each of its
/// demo wrong variants (and the 1-px shifts) outside it.
fn figures_match_real_gl(figures: &[GlFigure]) {
    use crate::demo;
    let mut failures = Vec::new();
    common::gpu(|r| {
        println!("figure | GL tolerance | Ashlar vs GL | wrong variants vs GL");
        for figure in figures {
            let builtin = demo::builtin(figure.name);
            let scene = builtin.scene().expect("parses");
            let Some((ours, gl)) = ashlar_and_gl(r, &builtin.toml, &scene) else {
                return;
            };
            let compared = |image: &RgbaImage| match figure.channels {
                Channels::Rgba => image.clone(),
                Channels::Rgb => opaque(image),
            };
            let gl = compared(&gl);
            let measure =
                |image: &RgbaImage| distance(&gl, &compared(image), demo::CHANNEL_TOLERANCE);
            let today = measure(&ours);
            let mut row = format!("{} | {} | {today}", figure.name, figure.tolerance);
            if !figure.tolerance.accepts(today) {
                failures.push(format!(
                    "{}: {today} from GL (allowed: {}); GL: {}, Ashlar: {}, where: {}",
                    figure.name,
                    figure.tolerance,
                    save_for_inspection(&gl, "real-gl", &format!("{}-gl", figure.name)),
                    save_for_inspection(&ours, "real-gl", &format!("{}-ashlar", figure.name)),
                    save_for_inspection(
                        &difference_picture(&gl, &compared(&ours), demo::CHANNEL_TOLERANCE),
                        "real-gl",
                        &format!("{}-difference", figure.name)
                    ),
                ));
            }
            let spec = demo::figure(figure.name);
            let mut wrong: Vec<(String, RgbaImage)> = spec
                .wrong
                .iter()
                .map(|w| demo::render_wrong(r, spec, w))
                .collect();
            wrong.extend(
                demo::SHIFTS
                    .iter()
                    .map(|&(label, dx, dy)| (label.to_owned(), shifted(&ours, dx, dy))),
            );
            let mut measured_wrong = Vec::new();
            for (label, image) in &wrong {
                let d = measure(image);
                measured_wrong.push(d);
                let _ = write!(row, " | {label}: {}/{}", d.differing, d.outside_edge_band);
                if figure.tolerance.accepts(d) {
                    failures.push(format!(
                        "{} {label}: {d} from GL is within the tolerance ({})",
                        figure.name, figure.tolerance
                    ));
                }
            }
            let derived = demo::derived_tolerance(today, &measured_wrong);
            println!(
                "{row} | derived: {}/{}",
                derived.differing, derived.outside_edge_band
            );
        }
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn chapter_4_figures_match_real_gl() {
    figures_match_real_gl(GL_FIGURES);
}

#[test]
fn lit_figures_match_real_gl() {
    figures_match_real_gl(LIT_GL_FIGURES);
}

#[test]
fn smooth_point_differs_from_mesa_in_rim_alpha_only() {
    // Mesa 22 (llvmpipe and softpipe alike, blending on or off) draws a GL_POINT_SMOOTH point
    // as the aliased disc of the pixel centres within size / 2, alpha 1: no coverage. Ashlar
    // draws the same pixels and puts the rim's coverage into alpha, as GL's antialiasing
    // asks. Measured at size 40: 1264 pixels lit in both, 80 of Ashlar's rim below alpha 1
    // (72 by more than the channel tolerance of 2).
    let builtin = crate::demo::builtin("point_smooth");
    let scene = builtin.scene().expect("parses");
    common::gpu(|r| {
        let Some((ours, gl)) = ashlar_and_gl(r, &builtin.toml, &scene) else {
            return;
        };
        assert_eq!(
            distance(&opaque(&gl), &opaque(&ours), 0).differing,
            0,
            "colour"
        );
        assert!(
            gl.pixels().all(|p| p.0[3] == 255),
            "Mesa wrote coverage into alpha"
        );
        let lit = |image: &RgbaImage| image.pixels().filter(|p| p.0[0] == 255).count();
        assert_eq!(lit(&ours), lit(&gl));
        let rim: Vec<(u32, u32)> = ours
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[3] < 255)
            .map(|(x, y, _)| (x, y))
            .collect();
        // Every partial pixel lies on the disc's rim: its centre within 1 px of the circle.
        for &(x, y) in &rim {
            let (dx, dy) = (f64::from(x) + 0.5 - 50.0, f64::from(y) + 0.5 - 50.0);
            let from_circle = (dx.hypot(dy) - 20.0).abs();
            assert!(
                from_circle <= 1.0,
                "alpha below 1 at ({x}, {y}), {from_circle} px off the rim"
            );
        }
        assert!(!rim.is_empty(), "Ashlar's smooth point has no rim coverage");
        println!(
            "smooth point: {} lit, {} rim pixels with alpha < 1",
            lit(&ours),
            rim.len()
        );
    });
}

/// Points of each size 1..=8 at positions with fractional parts 0, 0.25, 0.5 and 0.75, one
/// row per size, as a scene: GL_POINTS without and (`polygon_mode`) with the polygon-mode
/// shader's point squares.
fn points_scene(polygon_mode_points: bool) -> String {
    let mut objects = String::new();
    for size in 1..=8 {
        let y = 12.0 * size as f32 - 6.0;
        for (k, fraction) in [0.0f32, 0.25, 0.5, 0.75].iter().enumerate() {
            let x = 10.0 + 14.0 * k as f32 + fraction;
            let (y, state) = (y + fraction, format!("state = {{ point_size = {size}.0 }}"));
            objects += &if polygon_mode_points {
                // A tiny triangle in point mode: only its first vertex is inside the window
                // column drawn; the others are off to the right, out of the window.
                format!(
                    "[[object]]\nprimitive = \"triangles\"\nvertices = [[{x}, {y}, 0], [{}, {y}, 0], [{}, {}, 0]]\ncolors = [[1, 1, 1]]\n{state}\n\n",
                    x + 300.0,
                    x + 300.0,
                    y + 1.0
                )
            } else {
                format!("[[object]]\nprimitive = \"points\"\nvertices = [[{x}, {y}, 0]]\ncolors = [[1, 1, 1]]\n{state}\n\n")
            };
        }
    }
    let mode = if polygon_mode_points {
        "polygon_mode = { front = \"point\", back = \"point\" }\n"
    } else {
        ""
    };
    format!(
        "[output]\nwidth = 72\nheight = 100\nclear_color = [0, 0, 0, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = 0, right = 72, bottom = 0, top = 100, near = -1, far = 1 }} }}\n\n\
         [state]\n{mode}\n{objects}"
    )
}

#[test]
fn aliased_points_follow_gl_1x_centre_rule() {
    common::gpu(|r| {
        for polygon_mode_points in [false, true] {
            let toml = points_scene(polygon_mode_points);
            let scene = scene_from(&toml);
            let ours = scene.render(r).expect("renders");
            // GL 1.x's aliased-point rule (common::oracle, GL window coordinates) for every
            // point of the scene.
            let points: Vec<([f64; 2], f64)> = (1..=8)
                .flat_map(|size| {
                    [0.0, 0.25, 0.5, 0.75]
                        .iter()
                        .enumerate()
                        .map(move |(k, fraction)| {
                            let x = 10.0 + 14.0 * k as f64 + fraction;
                            let y = 12.0 * f64::from(size) - 6.0 + fraction;
                            ([x, y], f64::from(size))
                        })
                })
                .collect();
            let want = RgbaImage::from_fn(72, 100, |x, row| {
                let lit = points
                    .iter()
                    .any(|&(p, size)| common::oracle::gl_point_covers(p, size, x, 99 - row));
                image::Rgba(if lit { [255; 4] } else { [0, 0, 0, 255] })
            });
            let path = if polygon_mode_points {
                "polygon-mode points"
            } else {
                "GL_POINTS"
            };
            assert_eq!(
                distance(&want, &ours, 0).differing,
                0,
                "{path} against GL 1.x's rule at {:?}; where: {}",
                want.enumerate_pixels()
                    .filter(|(x, y, p)| ours.get_pixel(*x, *y) != *p)
                    .map(|(x, y, _)| (x, 99 - y))
                    .collect::<Vec<_>>(),
                save_for_inspection(
                    &difference_picture(&want, &ours, 0),
                    "real-gl",
                    "aliased-points"
                )
            );
            // Real GL's GL_POINTS agree with the rule written out above. Mesa's point-mode
            // polygons do not (104 of these pixels differ: it centres their squares on the
            // exact vertex, as Vulkan does), though GL rasterizes them as points.
            if let Some(gl) = render_gl(&scene_program(&toml, &scene), 72, 100) {
                let mesa = distance(&want, &gl, 0).differing;
                if polygon_mode_points {
                    println!("{path}: Mesa differs from GL 1.x's point rule in {mesa} pixels");
                } else {
                    assert_eq!(mesa, 0, "{path}: GL against the rule");
                }
            }
        }
    });
}

/// A square outline in polygon mode GL_LINE with every edge on a pixel boundary, through
/// the polygon-mode shader (front and back modes differ) and natively, and lines on pixel
/// boundaries: a vertical one at x = 10, a horizontal one at y = 30.
fn ties_scene(front: &str) -> String {
    format!(
        "[output]\nwidth = 48\nheight = 48\nclear_color = [0, 0, 0, 1]\n\n\
         [camera]\nprojection = {{ ortho = {{ left = 0, right = 48, bottom = 0, top = 48, near = -1, far = 1 }} }}\n\n\
         [state]\npolygon_mode = {{ front = \"{front}\", back = \"line\" }}\n\n\
         [[object]]\nprimitive = \"quads\"\nvertices = [[20, 4, 0], [20, 14, 0], [30, 14, 0], [30, 4, 0]]\ncolors = [[0, 1, 0]]\n\n\
         [[object]]\nprimitive = \"quads\"\nvertices = [[32, 20, 0], [44, 20, 0], [44, 40, 0], [32, 40, 0]]\ncolors = [[1, 1, 0]]\n"
    )
}

#[test]
fn polygon_mode_edges_on_pixel_boundaries_match_gl() {
    // GL's diamond-exit rule puts a line on a pixel boundary into the left column and the
    // lower row ((−ε, −ε²) perturbation). The first quad is clockwise (back, lines), the
    // second counter-clockwise (front: lines too, or filled so the shader path draws it).
    common::gpu(|r| {
        for front in ["line", "fill"] {
            let toml = ties_scene(front);
            let scene = scene_from(&toml);
            let Some((ours, gl)) = ashlar_and_gl(r, &toml, &scene) else {
                return;
            };
            let d = distance(&gl, &ours, 0);
            assert_eq!(
                d.differing,
                0,
                "front {front}: {d}; where: {}",
                save_for_inspection(
                    &difference_picture(&gl, &ours, 0),
                    "real-gl",
                    &format!("ties-{front}")
                )
            );
        }
    });
}

#[test]
fn native_lines_on_a_pixel_boundary_take_the_upper_row() {
    // A deliberate difference, left as it is: Vulkan's Bresenham lines apply GL's tie-break
    // in framebuffer coordinates (y down), so a horizontal line exactly on a pixel boundary
    // takes the row above it where GL takes the row below. A vertex-stage shift cannot mend
    // it (it would move y-major lines' ends, which agree with GL now). Measured: the whole
    // line, one row up; the vertical line on x = 10 and the pixel-centre lines agree.
    let toml = "[output]\nwidth = 40\nheight = 40\nclear_color = [0, 0, 0, 1]\n\n\
                [camera]\nprojection = { ortho = { left = 0, right = 40, bottom = 0, top = 40, near = -1, far = 1 } }\n\n\
                [[object]]\nprimitive = \"lines\"\n\
                vertices = [[10, 5, 0], [10, 15, 0], [5, 30, 0], [25, 30, 0], [2, 20.5, 0], [30, 20.5, 0], [35.5, 3, 0], [35.5, 37, 0]]\n\
                colors = [[1, 1, 1]]\n";
    let scene = scene_from(toml);
    common::gpu(|r| {
        let Some((ours, gl)) = ashlar_and_gl(r, toml, &scene) else {
            return;
        };
        let lit = |image: &RgbaImage| -> Vec<(u32, u32)> {
            image
                .enumerate_pixels()
                .filter(|(_, _, p)| p.0[0] == 255)
                .map(|(x, y, _)| (x, 39 - y))
                .collect()
        };
        let (ours, gl) = (lit(&ours), lit(&gl));
        // GL: x = 10 in column 9, rows 5..15; y = 30 in row 29, columns 5..25.
        for (name, pixels) in [("GL", &gl), ("Ashlar", &ours)] {
            assert!(
                pixels.contains(&(9, 5)) && pixels.contains(&(9, 14)),
                "{name}: vertical"
            );
            assert!(
                !pixels.contains(&(10, 10)),
                "{name}: vertical in the right column"
            );
        }
        assert!(
            gl.contains(&(5, 29)) && !gl.contains(&(5, 30)),
            "GL's horizontal row"
        );
        let only_gl: Vec<_> = gl.iter().filter(|p| !ours.contains(p)).collect();
        let only_ours: Vec<_> = ours.iter().filter(|p| !gl.contains(p)).collect();
        assert!(
            only_gl.iter().all(|&&(_, y)| y == 29) && only_ours.iter().all(|&&(_, y)| y == 30),
            "differences beyond the horizontal tie: GL only {only_gl:?}, Ashlar only {only_ours:?}"
        );
        assert_eq!(
            (only_gl.len(), only_ours.len()),
            (20, 20),
            "the tied line, one row up"
        );
    });
}

#[test]
fn filled_figures_match_softpipe_too() {
    // softpipe shares no rasterizer code with lavapipe: the filled figures agree exactly.
    common::gpu(|r| {
        for name in ["cylinder_cull_back", "cylinder_filled_back", "point_square"] {
            let builtin = crate::demo::builtin(name);
            let scene = builtin.scene().expect("parses");
            let program = scene_program(&builtin.toml, &scene);
            let Some(gl) = render_gl_on(Driver::Softpipe, &program, scene.width, scene.height)
            else {
                return;
            };
            let ours = scene.render(r).expect("renders");
            assert_eq!(
                distance(&gl, &ours, 0),
                crate::image_diff::Distance::default(),
                "{name}"
            );
        }
    });
}
