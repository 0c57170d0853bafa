//! GlContext's lighting and fog calls (glEnable of GL_LIGHTING, GL_LIGHTi, GL_COLOR_MATERIAL,
//! GL_NORMALIZE, GL_RESCALE_NORMAL, GL_FOG, GL_ALPHA_TEST; glLight, glLightModel, glMaterial,
//! glColorMaterial, glFog, glHint(GL_FOG_HINT)).
//!
//! Each call checks GL's ranges (a value GL refuses with GL_INVALID_VALUE is an
//! [`Error::OutOfRange`] naming the call, and changes nothing), then becomes a [`ShadingOp`]
//! applied with the modelview current now, or, while a list is compiled, recorded so that
//! glCallList applies it with the modelview current at the call, as GL does.
//!
//! glMaterial is the one of them GL allows between glBegin and glEnd, where it changes the
//! material of the vertices that follow: each vertex is lit with its own material, through
//! material slots (`gl/vertex_materials.rs`, which also says the limits). While lighting is
//! off and no list is compiled the call acts at once, since no vertex of the batch is lit
//! (lighting cannot change before glEnd).

use super::GlContext;
use crate::gpu::{Error, Result};
use crate::render::display_list::{ColorMaterialCall, ListOp};
use crate::render::shading::{
    ColorMaterial, ColorMaterialMode, Faces, FogParam, Hint, LightIndex, LightModelParam,
    LightParam, MaterialParam, ShadingOp, MAX_LIGHTS,
};

/// The glEnable/glDisable capabilities of lighting and fog (the other capabilities are
/// fields of [`crate::render::RasterState`] set through [`crate::render::StatePatch`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Capability {
    /// GL_LIGHTING.
    Lighting,
    /// GL_LIGHTi, i below [`MAX_LIGHTS`].
    Light(usize),
    /// GL_COLOR_MATERIAL.
    ColorMaterial,
    /// GL_NORMALIZE.
    Normalize,
    /// GL_RESCALE_NORMAL.
    RescaleNormal,
    /// GL_FOG.
    Fog,
    /// GL_ALPHA_TEST (the function and reference: [`GlContext::alpha_func`]).
    AlphaTest,
}

fn out_of_range(call: &str, value: impl ToString, expected: &str) -> Error {
    Error::OutOfRange {
        what: call.into(),
        value: value.to_string(),
        expected: format!("{expected} (GL_INVALID_VALUE)"),
    }
}

fn check_light_index(call: &str, light: usize) -> Result<LightIndex> {
    LightIndex::new(light).ok_or_else(|| Error::OutOfRange {
        what: format!("{call}(GL_LIGHTi)"),
        value: format!("GL_LIGHT{light}"),
        expected: format!(
            "GL_LIGHT0 … GL_LIGHT{} (GL_MAX_LIGHTS = {MAX_LIGHTS}; GL_INVALID_ENUM)",
            MAX_LIGHTS - 1
        ),
    })
}

/// GL's ranges of glLight's parameters.
fn check_light_param(light: usize, param: LightParam) -> Result<()> {
    let call = |name: &str| format!("light(GL_LIGHT{light}, {name})");
    let non_negative = |name: &str, k: f32| {
        if k >= 0.0 {
            Ok(())
        } else {
            Err(out_of_range(&call(name), k, "a value >= 0"))
        }
    };
    match param {
        LightParam::SpotExponent(e) if !(0.0..=128.0).contains(&e) => {
            Err(out_of_range(&call("GL_SPOT_EXPONENT"), e, "0..=128"))
        }
        LightParam::SpotCutoff(c) if !((0.0..=90.0).contains(&c) || c == 180.0) => {
            Err(out_of_range(&call("GL_SPOT_CUTOFF"), c, "0..=90 or 180"))
        }
        LightParam::ConstantAttenuation(k) => non_negative("GL_CONSTANT_ATTENUATION", k),
        LightParam::LinearAttenuation(k) => non_negative("GL_LINEAR_ATTENUATION", k),
        LightParam::QuadraticAttenuation(k) => non_negative("GL_QUADRATIC_ATTENUATION", k),
        _ => Ok(()),
    }
}

/// The material parameter glColorMaterial's `mode` makes track `color`.
fn tracked(mode: ColorMaterialMode, color: [f32; 4]) -> MaterialParam {
    match mode {
        ColorMaterialMode::Ambient => MaterialParam::Ambient(color),
        ColorMaterialMode::Diffuse => MaterialParam::Diffuse(color),
        ColorMaterialMode::Specular => MaterialParam::Specular(color),
        ColorMaterialMode::Emission => MaterialParam::Emission(color),
        ColorMaterialMode::AmbientAndDiffuse => MaterialParam::AmbientAndDiffuse(color),
    }
}

impl GlContext {
    /// Applies `op` now with the current modelview, or records it into the list being
    /// compiled.
    fn shading(&mut self, op: ShadingOp) {
        match &mut self.compiling {
            Some(list) => list.ops.push(ListOp::Shading(op)),
            None => self.state.shading.apply(op, self.modelview.top()),
        }
    }

    /// glEnable(capability) (GL_INVALID_OPERATION between begin and end).
    pub fn enable(&mut self, capability: Capability) -> Result<()> {
        self.set_capability(capability, true)
    }

    /// glDisable(capability).
    pub fn disable(&mut self, capability: Capability) -> Result<()> {
        self.set_capability(capability, false)
    }

    fn set_capability(&mut self, capability: Capability, on: bool) -> Result<()> {
        let call = if on { "enable" } else { "disable" };
        self.no_open_begin(call)?;
        let op = match capability {
            Capability::Lighting => ShadingOp::Lighting(on),
            Capability::Light(i) => ShadingOp::LightEnabled(check_light_index(call, i)?, on),
            Capability::Normalize => ShadingOp::Normalize(on),
            Capability::RescaleNormal => ShadingOp::RescaleNormal(on),
            Capability::Fog => ShadingOp::FogEnabled(on),
            Capability::ColorMaterial => {
                self.color_material_call(ColorMaterialCall::Enable(on));
                return Ok(());
            }
            Capability::AlphaTest => {
                self.patch_state(crate::render::StatePatch {
                    alpha_test: Some(on),
                    ..Default::default()
                });
                return Ok(());
            }
        };
        self.shading(op);
        Ok(())
    }

    /// glIsEnabled for the lighting and fog capabilities (`false` for a light index at or
    /// beyond [`MAX_LIGHTS`]).
    pub fn is_enabled(&self, capability: Capability) -> bool {
        let shading = &self.state.shading;
        match capability {
            Capability::Lighting => shading.lighting,
            Capability::Light(i) => shading.lights.get(i).is_some_and(|l| l.enabled),
            Capability::ColorMaterial => shading.color_material.is_some(),
            Capability::Normalize => shading.normalize,
            Capability::RescaleNormal => shading.rescale_normal,
            Capability::Fog => shading.fog_enabled,
            Capability::AlphaTest => self.state.alpha_test,
        }
    }

    /// glLightfv(GL_LIGHTi, pname, params): positions and spot directions are transformed by
    /// the modelview current now (or at the list's call) and stored in eye coordinates.
    /// A light beyond GL_MAX_LIGHTS, a spot exponent outside 0..=128, a cutoff outside
    /// [0, 90] ∪ {180} and a negative attenuation are errors.
    pub fn light(&mut self, light: usize, param: LightParam) -> Result<()> {
        self.no_open_begin("light")?;
        let index = check_light_index("light", light)?;
        check_light_param(light, param)?;
        self.shading(ShadingOp::Light(index, param));
        Ok(())
    }

    /// glLightModel(pname, params).
    pub fn light_model(&mut self, param: LightModelParam) -> Result<()> {
        self.no_open_begin("light_model")?;
        self.shading(ShadingOp::LightModel(param));
        Ok(())
    }

    /// glMaterial(faces, pname, params): shininess outside 0..=128 is an error. Between
    /// begin and end it changes the material of the following vertices; a batch whose
    /// primitives share vertices takes at most `MATERIAL_SLOTS` − 1 such changes (see
    /// `gl/vertex_materials.rs`).
    pub fn material(&mut self, faces: Faces, param: MaterialParam) -> Result<()> {
        if let MaterialParam::Shininess(s) = param {
            if !(0.0..=128.0).contains(&s) {
                return Err(out_of_range("material(GL_SHININESS)", s, "0..=128"));
            }
        }
        let op = ShadingOp::Material(faces, param);
        let lit = self.compiling.is_some() || self.state.shading.lighting;
        let Some(batch) = &mut self.immediate else {
            self.shading(op);
            return Ok(());
        };
        let at = batch.vertices.len();
        if at == 0 || !lit {
            // Nothing drawn so far takes the old material: the call acts as outside begin/end.
            self.shading(op);
            return Ok(());
        }
        batch
            .materials
            .push(batch.primitive, at, op)
            .map_err(Error::Usage)
    }

    /// glColorMaterial(faces, mode): which material colour follows the current colour while
    /// GL_COLOR_MATERIAL is enabled.
    pub fn color_material(&mut self, faces: Faces, mode: ColorMaterialMode) -> Result<()> {
        self.no_open_begin("color_material")?;
        self.color_material_call(ColorMaterialCall::Mode(ColorMaterial { faces, mode }));
        Ok(())
    }

    fn color_material_call(&mut self, call: ColorMaterialCall) {
        match &mut self.compiling {
            Some(list) => list.ops.push(ListOp::ColorMaterial(call)),
            None => self.apply_color_material(call),
        }
    }

    /// Applies a colour-material call to the state. While GL_COLOR_MATERIAL is enabled the
    /// tracked material colours *are* the current colour (the shaders read the vertex colour
    /// instead); when tracking stops or moves to other colours, GL leaves the last current
    /// colour in them, and when it starts they take the current colour at once.
    pub(super) fn apply_color_material(&mut self, call: ColorMaterialCall) {
        let modelview = self.modelview.top();
        let color = self.current.color;
        let shading = &mut self.state.shading;
        if let Some(was) = shading.color_material {
            shading.apply(
                ShadingOp::Material(was.faces, tracked(was.mode, color)),
                modelview,
            );
        }
        let next = match call {
            ColorMaterialCall::Enable(on) => on.then_some(self.color_material_mode),
            ColorMaterialCall::Mode(mode) => {
                self.color_material_mode = mode;
                shading.color_material.map(|_| mode)
            }
        };
        if let Some(now) = next {
            shading.apply(
                ShadingOp::Material(now.faces, tracked(now.mode, color)),
                modelview,
            );
        }
        shading.apply(ShadingOp::ColorMaterial(next), modelview);
    }

    /// glFog(pname, params): a negative density is an error.
    pub fn fog(&mut self, param: FogParam) -> Result<()> {
        self.no_open_begin("fog")?;
        if let FogParam::Density(d) = param {
            if d.is_nan() || d < 0.0 {
                return Err(out_of_range("fog(GL_FOG_DENSITY)", d, "a value >= 0"));
            }
        }
        self.shading(ShadingOp::Fog(param));
        Ok(())
    }

    /// glHint(GL_FOG_HINT, hint): GL_FASTEST fogs per vertex, the others per fragment.
    pub fn hint_fog(&mut self, hint: Hint) -> Result<()> {
        self.fog(FogParam::Hint(hint))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Primitive;
    use glam::{Mat4, Vec3, Vec4};

    #[test]
    fn light_positions_and_spot_directions_are_stored_in_eye_space_at_the_call() {
        let mut gl = GlContext::new();
        let turn = Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let moved = Mat4::from_translation(Vec3::new(1.0, 2.0, -10.0)) * turn;
        gl.load_matrix(moved).expect("load");
        gl.light(3, LightParam::Position([0.0, 0.0, 1.0, 1.0]))
            .expect("position");
        gl.light(3, LightParam::SpotDirection([0.0, 0.0, -1.0]))
            .expect("direction");
        gl.light(4, LightParam::Position([0.0, 0.0, 1.0, 0.0]))
            .expect("directional");
        // Later modelview changes do not move them.
        gl.load_identity().expect("identity");
        let light = gl.state.shading.lights[3];
        // R_y(90°) takes +z to +x; the translation moves points, not directions.
        let expected = [2.0, 2.0, -10.0, 1.0];
        for (got, want) in light.position.iter().zip(expected) {
            assert!((got - want).abs() < 1e-6, "{:?}", light.position);
        }
        let spot = Vec3::from(light.spot_direction);
        assert!((spot - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-6, "{spot}");
        let directional = Vec4::from(gl.state.shading.lights[4].position);
        assert!((directional - Vec4::new(1.0, 0.0, 0.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn values_gl_refuses_are_errors_that_change_nothing() {
        let mut gl = GlContext::new();
        let before = gl.state.shading;
        let refused: [(&str, Result<()>); 9] = [
            ("GL_LIGHT8", gl.light(8, LightParam::Diffuse([1.0; 4]))),
            ("GL_LIGHT8", gl.enable(Capability::Light(MAX_LIGHTS))),
            (
                "0..=128",
                gl.material(Faces::Front, MaterialParam::Shininess(128.5)),
            ),
            (
                "0..=128",
                gl.material(Faces::Back, MaterialParam::Shininess(-1.0)),
            ),
            ("0..=90 or 180", gl.light(0, LightParam::SpotCutoff(90.5))),
            ("0..=90 or 180", gl.light(0, LightParam::SpotCutoff(-1.0))),
            ("0..=128", gl.light(0, LightParam::SpotExponent(129.0))),
            (">= 0", gl.light(1, LightParam::LinearAttenuation(-0.5))),
            (">= 0", gl.fog(FogParam::Density(-1.0))),
        ];
        for (expected, result) in refused {
            let err = result.expect_err(expected);
            assert!(matches!(err, Error::OutOfRange { .. }), "{err}");
            let message = err.to_string();
            assert!(message.contains(expected), "{message}");
            assert!(message.contains("GL_INVALID_"), "{message}");
        }
        assert!(gl.fog(FogParam::Density(f32::NAN)).is_err());
        assert_eq!(gl.state.shading, before, "refused calls changed the state");
        // The edges of the ranges are accepted.
        gl.light(0, LightParam::SpotCutoff(180.0)).expect("180");
        gl.light(0, LightParam::SpotCutoff(90.0)).expect("90");
        gl.light(7, LightParam::QuadraticAttenuation(0.0))
            .expect("GL_LIGHT7");
        gl.material(Faces::FrontAndBack, MaterialParam::Shininess(128.0))
            .expect("128");
    }

    #[test]
    fn only_material_is_allowed_between_begin_and_end() {
        let mut gl = GlContext::new();
        gl.begin(Primitive::Triangles).expect("begin");
        assert!(gl.light(0, LightParam::Ambient([1.0; 4])).is_err());
        assert!(gl.enable(Capability::Lighting).is_err());
        assert!(gl.fog(FogParam::Start(1.0)).is_err());
        assert!(gl.hint_fog(Hint::Nicest).is_err());
        assert!(gl
            .color_material(Faces::Front, ColorMaterialMode::Diffuse)
            .is_err());
        assert!(gl.light_model(LightModelParam::TwoSide(true)).is_err());
        // Lighting is off: a material inside a primitive changes no lit vertex.
        gl.vertex2(0.0, 0.0);
        gl.material(Faces::Front, MaterialParam::Emission([0.5; 4]))
            .expect("unlit: accepted");
        assert_eq!(gl.state.shading.materials[0].emission, [0.5; 4]);
    }

    #[test]
    fn material_inside_a_lit_batch_is_kept_for_the_following_vertices() {
        let mut gl = GlContext::new();
        gl.enable(Capability::Lighting).expect("lighting");
        let red = MaterialParam::Diffuse([1.0, 0.0, 0.0, 1.0]);
        for (primitive, vertices_before) in [
            (Primitive::Triangles, 3),
            (Primitive::Triangles, 4),
            (Primitive::Quads, 8),
            (Primitive::Lines, 3),
            (Primitive::Points, 5),
            (Primitive::TriangleStrip, 0),
            (Primitive::TriangleStrip, 3),
            (Primitive::Polygon, 4),
        ] {
            gl.begin(primitive).expect("begin");
            for i in 0..vertices_before {
                gl.vertex2(i as f32, 0.0);
            }
            gl.material(Faces::Front, red).expect("accepted");
            let batch = gl.immediate.take().expect("open batch");
            // Before the first vertex the call acts at once; after it, it waits for glEnd.
            let kept = batch.materials.first_change();
            let expected = (vertices_before > 0).then_some(vertices_before);
            assert_eq!(kept, expected, "{primitive:?} after {vertices_before}");
        }
        // A fan takes MATERIAL_SLOTS - 1 changes; the next is refused, naming the primitive.
        gl.begin(Primitive::TriangleFan).expect("begin");
        for i in 0..crate::gpu::shader::MATERIAL_SLOTS {
            gl.vertex2(i as f32, 0.0);
            let result = gl.material(Faces::Front, red);
            let last = i + 1 == crate::gpu::shader::MATERIAL_SLOTS;
            assert_eq!(result.is_err(), last, "change {}", i + 1);
            if let Err(e) = result {
                assert!(e.to_string().contains("GL_TRIANGLE_FAN"), "{e}");
            }
        }
    }

    #[test]
    fn color_material_leaves_the_last_colour_in_the_tracked_material() {
        let mut gl = GlContext::new();
        gl.color_material(Faces::Front, ColorMaterialMode::Emission)
            .expect("mode while disabled");
        assert_eq!(gl.state.shading.color_material, None);
        gl.color3(0.1, 0.2, 0.3);
        gl.enable(Capability::ColorMaterial).expect("enable");
        assert!(gl.is_enabled(Capability::ColorMaterial));
        assert_eq!(
            gl.state.shading.color_material,
            Some(ColorMaterial {
                faces: Faces::Front,
                mode: ColorMaterialMode::Emission
            })
        );
        gl.color3(0.4, 0.5, 0.6);
        // Moving the tracking to the back diffuse colour leaves the front emission at the
        // last colour, and the back diffuse takes the colour at once.
        gl.color_material(Faces::Back, ColorMaterialMode::Diffuse)
            .expect("mode while enabled");
        let [front, back] = gl.state.shading.materials;
        assert_eq!(front.emission, [0.4, 0.5, 0.6, 1.0]);
        assert_eq!(back.diffuse, [0.4, 0.5, 0.6, 1.0]);
        gl.color3(0.7, 0.8, 0.9);
        gl.disable(Capability::ColorMaterial).expect("disable");
        assert_eq!(gl.state.shading.color_material, None);
        assert_eq!(gl.state.shading.materials[1].diffuse, [0.7, 0.8, 0.9, 1.0]);
        // The back ambient was never tracked.
        assert_eq!(gl.state.shading.materials[1].ambient, [0.2, 0.2, 0.2, 1.0]);
    }

    #[test]
    fn capabilities_and_fog_calls_reach_the_state() {
        let mut gl = GlContext::new();
        for capability in [
            Capability::Lighting,
            Capability::Light(5),
            Capability::Normalize,
            Capability::RescaleNormal,
            Capability::Fog,
            Capability::AlphaTest,
        ] {
            assert!(!gl.is_enabled(capability));
            gl.enable(capability).expect("enable");
            assert!(gl.is_enabled(capability), "{capability:?}");
            gl.disable(capability).expect("disable");
            assert!(!gl.is_enabled(capability), "{capability:?}");
        }
        gl.hint_fog(Hint::Fastest).expect("hint");
        gl.fog(FogParam::Mode(crate::render::shading::FogMode::Linear))
            .expect("mode");
        gl.fog(FogParam::End(4.0)).expect("end");
        let fog = gl.state.shading.fog;
        assert!(fog.per_vertex());
        assert_eq!(fog.end, 4.0);
        gl.light_model(LightModelParam::LocalViewer(true))
            .expect("local viewer");
        assert!(gl.state.shading.model.local_viewer);
    }
}
