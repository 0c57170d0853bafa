//! Planar reflections (textbook 9.3.1, SPEC R3): the scene drawn a second time through the
//! reflection matrix M = F⁻¹ S(1, −1, 1) F, only where the mirror polygon is.
//!
//! With the stencil (the textbook's "throwing away what sticks out"):
//! 1. the mirror polygon sets [`MIRROR_STENCIL_BIT`] where it is visible (colour and depth
//!    writes off);
//! 2. every other object is drawn through M where the bit is set, with the winding reversed
//!    (a reflection turns counter-clockwise faces clockwise: the textbook switches back-face
//!    culling to front-face culling; reversing glFrontFace culls the same triangles and keeps
//!    per-face states such as polygon modes on the right faces), and clipped to the far side
//!    of the mirror plane so objects behind the mirror do not appear in front of it;
//! 3. the mirror surface is blended over the reflection with its alpha, writing depth, so the
//!    real scene drawn afterwards is hidden behind it where it should be.
//!
//! Without the stencil, step 1 is skipped and the reflection shows wherever it projects.

use glam::Vec4;

use super::Result;
use super::{
    draw_object, object_out_of_range, ColorOverride, Frame, ObjectDraw, Stage, Technique,
    MIRROR_STENCIL_BIT,
};
use crate::gpu::state::{BlendState, ColorMask, StencilOp, StencilState};
use crate::gpu::Error;
use crate::render::pass::Pass;

/// A planar mirror.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflection {
    /// Index of the mirror polygon's object.
    pub mirror: usize,
    /// The mirror plane `[a, b, c, d]` in world space.
    pub plane: Vec4,
    /// Opacity of the mirror surface blended over the reflection, in [0, 1].
    pub alpha: f32,
    /// Keep the reflection inside the mirror polygon with the stencil buffer.
    pub stencil: bool,
}

impl Reflection {
    /// Checks the settings against `frame`.
    pub fn check(&self, frame: &Frame<'_>) -> Result<()> {
        if self.mirror >= frame.objects.len() {
            return Err(
                object_out_of_range("reflection.mirror", self.mirror, frame.objects.len()).into(),
            );
        }
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err(Error::OutOfRange {
                what: "reflection.alpha".into(),
                value: self.alpha.to_string(),
                expected: "a value in [0, 1]".into(),
            }
            .into());
        }
        crate::math::try_reflection_matrix(self.plane).map_err(|e| Error::OutOfRange {
            what: "reflection.plane".into(),
            value: format!("{:?}", self.plane.to_array()),
            expected: format!("a plane [a, b, c, d] with (a, b, c) ≠ 0 ({e})"),
        })?;
        Ok(())
    }

    /// The state of the reflected objects: theirs, stencil-tested against the mirror's bit
    /// and clipped to the far side of the mirror as seen from the eye.
    fn reflected_state(
        &self,
        frame: &Frame<'_>,
        state: crate::render::RasterState,
        reflection: glam::Mat4,
    ) -> crate::gpu::Result<crate::render::RasterState> {
        let mut state = state;
        let plane = self.plane;
        // The viewer's side: the eye for a perspective camera, the direction it looks from
        // for a parallel one (the view's origin can lie anywhere along it).
        let eye_side = plane.dot(frame.viewer());
        // Reflected geometry must lie on the side away from the eye.
        let far_side = if eye_side >= 0.0 { -plane } else { plane };
        // The object's own planes clip it before the reflection: in the reflected pass's eye
        // space they are mapped by V M V⁻¹.
        state.clip_planes = super::compose_clip_planes(
            &state,
            &[frame.eye_plane(far_side)],
            frame.view * reflection * frame.view.inverse(),
        )?;
        state.stencil = if self.stencil {
            super::stencil_where(MIRROR_STENCIL_BIT, StencilOp::Keep)
        } else {
            StencilState::default()
        };
        Ok(state)
    }
}

impl Technique for Reflection {
    fn name(&self) -> &'static str {
        "reflection"
    }

    fn claims(&self, _frame: &Frame<'_>, index: usize) -> bool {
        index == self.mirror
    }

    fn stage(&self) -> Stage {
        Stage::BeforeOpaque
    }

    fn record(&self, pass: &mut Pass<'_>, frame: &Frame<'_>, owned: &[usize]) -> Result<()> {
        self.check(frame)?;
        if !owned.contains(&self.mirror) {
            return Ok(());
        }
        if self.stencil {
            super::require_stencil(pass, "reflection.stencil")?;
        }
        let mirror = &frame.objects[self.mirror];
        let mirror_index = self.mirror;
        let reflection = crate::math::try_reflection_matrix(self.plane)
            .map_err(|e| Error::Usage(format!("reflection.plane: {e}")))?;
        if self.stencil {
            let mut mask = mirror.state;
            mask.color_mask = ColorMask([false; 4]);
            mask.depth_mask = false;
            mask.blend = None;
            mask.stencil = super::stencil_mark(MIRROR_STENCIL_BIT);
            draw_object(pass, frame, mirror_index, &ObjectDraw::plain(mask))?;
        }
        for (index, object) in frame.objects.iter().enumerate() {
            if index == self.mirror {
                continue;
            }
            let how = ObjectDraw {
                world: reflection,
                flip_winding: true,
                ..ObjectDraw::plain(
                    self.reflected_state(frame, object.state, reflection)
                        .map_err(super::FrameError::on_object(index))?,
                )
            };
            draw_object(pass, frame, index, &how)?;
        }
        let mut surface = mirror.state;
        surface.blend = Some(BlendState::over_coverage());
        surface.stencil = StencilState::default();
        let how = ObjectDraw {
            color: ColorOverride::Alpha(self.alpha),
            ..ObjectDraw::plain(surface)
        };
        draw_object(pass, frame, mirror_index, &how)
    }
}
