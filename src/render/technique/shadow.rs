//! Planar projected shadows (textbook 9.4.1, SPEC R5): the occluders drawn a second time,
//! flattened onto the receiver's plane by the shadow matrix (9.15), dark and unlit.
//!
//! The receiver is drawn first; then the flattened occluders with the depth test off, so the
//! shadow never fights the receiver's depth (the textbook's method), then the rest of the
//! scene, whose depth test hides the shadow behind nearer objects. With the stencil, the
//! receiver sets [`SHADOW_STENCIL_BIT`] where it is visible and each shadow fragment passes
//! only where the bit is set and clears it: no shadow outside the receiver, and no pixel
//! darkened twice where projected triangles overlap (every closed occluder's front and back
//! project onto the same pixels). Parts of an occluder behind the receiver's plane, or
//! farther from it than a point light, would project to false shadows; two clip planes
//! evaluated on the unprojected occluder remove them (the textbook clips on the CPU "before
//! the projection"; here the projection is folded into GL_PROJECTION so that eye-space clip
//! planes see the occluder as it is).

use glam::Vec4;

use super::Result;
use super::{
    draw_object, object_out_of_range, ColorOverride, Frame, ObjectDraw, Stage, Technique,
    SHADOW_STENCIL_BIT,
};
use crate::gpu::state::{BlendState, CullFace, StencilOp, StencilState};
use crate::gpu::Error;
use crate::render::pass::Pass;

/// A shadow cast onto a planar receiver.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarShadow {
    /// Index of the receiver object.
    pub receiver: usize,
    /// The receiver's plane `[a, b, c, d]` in world space.
    pub plane: Vec4,
    /// The light: a point `(x, y, z, 1)` or a direction towards the light `(x, y, z, 0)`.
    pub light: Vec4,
    /// Colour of the shadow, blended over the receiver with its alpha.
    pub color: [f32; 4],
    /// Objects that cast the shadow; `None` is every object but the receiver.
    pub occluders: Option<Vec<usize>>,
    /// Keep the shadow on the receiver and darken each pixel once, with the stencil buffer.
    pub stencil: bool,
}

impl PlanarShadow {
    /// Checks the settings against `frame`.
    pub fn check(&self, frame: &Frame<'_>) -> Result<()> {
        let count = frame.objects.len();
        if self.receiver >= count {
            return Err(object_out_of_range("shadow.receiver", self.receiver, count).into());
        }
        for (i, &occluder) in self.occluders.iter().flatten().enumerate() {
            if occluder >= count {
                return Err(object_out_of_range(
                    &format!("shadow.occluders[{i}]"),
                    occluder,
                    count,
                )
                .into());
            }
            if occluder == self.receiver {
                return Err(Error::OutOfRange {
                    what: format!("shadow.occluders[{i}]"),
                    value: occluder.to_string(),
                    expected: "an object other than the receiver".into(),
                }
                .into());
            }
        }
        if !self.color.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err(Error::OutOfRange {
                what: "shadow.color".into(),
                value: format!("{:?}", self.color),
                expected: "four values in [0, 1]".into(),
            }
            .into());
        }
        crate::math::try_shadow_matrix(self.plane, self.light).map_err(|e| Error::OutOfRange {
            what: "shadow.plane and shadow.light".into(),
            value: format!(
                "{:?} and {:?}",
                self.plane.to_array(),
                self.light.to_array()
            ),
            expected: format!("a plane with (a, b, c) ≠ 0 and a light off it ({e})"),
        })?;
        Ok(())
    }

    fn casts(&self, index: usize) -> bool {
        match &self.occluders {
            Some(list) => list.contains(&index),
            None => index != self.receiver,
        }
    }
}

impl Technique for PlanarShadow {
    fn name(&self) -> &'static str {
        "shadow"
    }

    fn claims(&self, _frame: &Frame<'_>, index: usize) -> bool {
        index == self.receiver
    }

    fn stage(&self) -> Stage {
        Stage::BeforeOpaque
    }

    fn record(&self, pass: &mut Pass<'_>, frame: &Frame<'_>, owned: &[usize]) -> Result<()> {
        self.check(frame)?;
        if !owned.contains(&self.receiver) {
            return Ok(());
        }
        if self.stencil {
            super::require_stencil(pass, "shadow.stencil")?;
        }
        let projection = crate::math::try_shadow_matrix(self.plane, self.light)
            .map_err(|e| Error::Usage(format!("shadow: {e}")))?;
        let clip = crate::math::shadow_clip_planes(self.plane, self.light)
            .map_err(|e| Error::Usage(format!("shadow: {e}")))?;
        let receiver = &frame.objects[self.receiver];
        let mut receiver_state = receiver.state;
        if self.stencil {
            receiver_state.stencil = super::stencil_mark(SHADOW_STENCIL_BIT);
        }
        draw_object(
            pass,
            frame,
            self.receiver,
            &ObjectDraw::plain(receiver_state),
        )?;
        for (index, occluder) in frame.objects.iter().enumerate() {
            if !self.casts(index) {
                continue;
            }
            let mut state = occluder.state;
            state.depth_test = false;
            state.depth_mask = false;
            state.blend = Some(BlendState::over_coverage());
            // Front and back faces both land on the plane; the stencil (or, without it, the
            // double darkening the demo shows) decides what overlaps do.
            state.cull_face = CullFace::None;
            // The shadow's draws keep the object's modelview (the projection is folded into
            // GL_PROJECTION), so the object's own planes apply as they are.
            let slab: Vec<[f32; 4]> = std::iter::once(clip.0)
                .chain(clip.1)
                .map(|plane| frame.eye_plane(plane))
                .collect();
            state.clip_planes = super::compose_clip_planes(&state, &slab, glam::Mat4::IDENTITY)
                .map_err(super::FrameError::on_object(index))?;
            state.stencil = if self.stencil {
                super::stencil_where(SHADOW_STENCIL_BIT, StencilOp::Zero)
            } else {
                StencilState::default()
            };
            let how = ObjectDraw {
                post_clip: Some(projection),
                color: ColorOverride::All(self.color),
                ..ObjectDraw::plain(state)
            };
            draw_object(pass, frame, index, &how)?;
        }
        Ok(())
    }
}
