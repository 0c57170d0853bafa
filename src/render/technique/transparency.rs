//! Transparency with the over operator (textbook 5.4, eq. 5.18; SPEC L4): opaque objects
//! first, then the transparent ones back to front with depth writes off. Alpha is blended
//! as coverage (`BlendState::over_coverage`), so the target's alpha stays 1 over an opaque
//! background.
//!
//! An object is transparent when any of its vertex colours has alpha < 1. The sort key is the
//! eye-space depth of the centre of the object's bounding box (its vertices' box in object
//! coordinates, through the modelview): farthest first, ties in scene order. Objects are
//! sorted whole, so surfaces that intersect or interleave in depth come out in the wrong
//! order somewhere; depth peeling ([`super::DepthPeeling`]) sorts per pixel instead.

use glam::{Vec3, Vec4Swizzles};

use super::{draw_object, Frame, Object, ObjectDraw, Result, Stage, Technique};
use crate::gpu::state::BlendState;
use crate::render::pass::Pass;
use crate::render::shading::ColorMaterialMode;

/// How a frame draws its transparent objects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Transparency {
    /// In scene order with their own state.
    #[default]
    None,
    /// After the opaque objects, sorted back to front ([`SortedTransparency`]).
    Sorted,
    /// Per-pixel order by depth peeling, at most `layers` layers ([`super::DepthPeeling`]).
    DepthPeeling {
        /// Most layers peeled; fewer when an occlusion query finds a layer empty.
        layers: u32,
    },
}

/// Whether the object draws alpha < 1 anywhere: a vertex's alpha unlit; lit, the diffuse
/// material's alpha of either face, or the vertices' where glColorMaterial makes the current
/// colour that face's diffuse colour.
pub fn is_transparent(object: &Object<'_>) -> bool {
    let vertex_alpha = || {
        object
            .shapes
            .iter()
            .any(|shape| shape.vertices.iter().any(|v| v.color[3] < 1.0))
    };
    let shading = &object.state.shading;
    if !shading.lighting {
        return vertex_alpha();
    }
    let diffuse_from_color = |face: usize| {
        shading.color_material.is_some_and(|cm| {
            cm.faces.indices().contains(&face)
                && matches!(
                    cm.mode,
                    ColorMaterialMode::Diffuse | ColorMaterialMode::AmbientAndDiffuse
                )
        })
    };
    (0..2).any(|face| {
        if diffuse_from_color(face) {
            vertex_alpha()
        } else {
            shading.materials[face].diffuse[3] < 1.0
        }
    })
}

/// The eye-space z of the centre of an object's bounding box (GL eye space looks down −z, so
/// smaller is farther). `None` for an object without vertices.
pub fn eye_depth(frame: &Frame<'_>, object: &Object<'_>) -> Option<f32> {
    let mut points = object
        .shapes
        .iter()
        .flat_map(|s| s.vertices.iter().map(|v| Vec3::from(v.position)));
    let first = points.next()?;
    let (lo, hi) = points.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
    let centre = (lo + hi) * 0.5;
    Some((frame.view * object.model * centre.extend(1.0)).xyz().z)
}

/// `indices` ordered back to front by [`eye_depth`], stable for ties.
pub fn sort_back_to_front(frame: &Frame<'_>, indices: &[usize]) -> Vec<usize> {
    let mut keyed: Vec<(f32, usize)> = indices
        .iter()
        .map(|&i| {
            (
                eye_depth(frame, &frame.objects[i]).unwrap_or(f32::NEG_INFINITY),
                i,
            )
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Sorted transparency: claims the transparent objects and draws them after the opaque ones,
/// back to front, blended with the over operator, depth test as the object says, depth
/// writes off.
#[derive(Clone, Copy, Debug, Default)]
pub struct SortedTransparency;

impl Technique for SortedTransparency {
    fn name(&self) -> &'static str {
        "sorted transparency"
    }

    fn claims(&self, frame: &Frame<'_>, index: usize) -> bool {
        is_transparent(&frame.objects[index])
    }

    fn stage(&self) -> Stage {
        Stage::AfterOpaque
    }

    fn record(&self, pass: &mut Pass<'_>, frame: &Frame<'_>, owned: &[usize]) -> Result<()> {
        for index in sort_back_to_front(frame, owned) {
            let object = &frame.objects[index];
            let mut state = object.state;
            state.blend = Some(BlendState::over_coverage());
            state.depth_mask = false;
            draw_object(pass, frame, index, &ObjectDraw::plain(state))?;
        }
        Ok(())
    }
}
