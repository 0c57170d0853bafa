//! The textbook's mapping functions (6.1.1, footnote 1): texture coordinates (s, t) computed
//! from a vertex's position. "A gömbi leképezés a pontokat egy pont körül elhelyezkedő
//! képzeletbeli gömbre vetíti. A henger leképezés az u textúra-koordinátákat a gömbi
//! leképezésekhez hasonlóan számítja ki, a v textúra-koordinátákat a henger tengelye mentén,
//! mint távolságot számítja ki."
//!
//! The book gives no formulas; these follow its own conventions. The axis is the object's z
//! axis (4.1: "a z tengely lehet a henger szimmetria tengelye"; every listing, GLU and GLUT
//! model round z), through the centre of the object's bounding box ([`MappingFrame`]). The
//! longitude α is measured as the book's circles are drawn (x = R sin α, y = R cos α: from +y
//! towards +x), and s = 1 − α / 2π, t growing towards +z, which are GLU's gluSphere and
//! gluCylinder conventions: the texture reads unmirrored from outside, and a gluSphere or
//! gluCylinder mapped here gets gluQuadricTexture's coordinates back.
//!
//! - spherical: s from the longitude, t = 1 − θ / π with θ the angle from +z (1 at the north
//!   pole, 0 at the south pole, ½ on the equator through the centre);
//! - cylindrical: s from the longitude, t = (z − z_min) / (z_max − z_min), the distance along the
//!   axis over the box's height (0 when the box is flat).
//!
//! The seam and the poles: per vertex, s jumps from 1 to 0 across α = 0, and points on the
//! axis have no longitude. The book leaves this to the modeller ("gyakran a felhasználónak
//! kell a modellt szétdarabolni"); [`map_primitive`] fixes what can be fixed without new
//! vertices: within each piece of a primitive whose vertices are connected (one triangle,
//! quad or line of the independent primitives, the whole of a strip, fan, loop or polygon) s
//! is unwrapped, each vertex moved by a whole number of turns to within ½ of the previous one,
//! so a primitive across the seam runs on past 1 (or below 0) instead of back across the whole
//! texture; under GL_REPEAT (the book's choice, listing 6.1) that samples the same texels as
//! the wrapped value. A vertex on the axis takes the mean s of its neighbours in the piece.

use std::f64::consts::PI;
use std::ops::Range;

use glam::{DVec3, Vec2, Vec3};

use crate::geometry::{Aabb, Primitive};

/// Which of the textbook's mapping functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mapping {
    /// Onto a sphere round the centre.
    Spherical,
    /// Onto a cylinder round the z axis through the centre.
    Cylindrical,
}

/// Where a mapping sits: the centre of the object's bounding box, the axis through it parallel
/// to z, and the box's extent along z (for the cylinder's t).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MappingFrame {
    /// The sphere's centre; a point of the cylinder's axis.
    pub centre: Vec3,
    /// Lowest z of the object.
    pub z_min: f32,
    /// Highest z of the object.
    pub z_max: f32,
}

impl MappingFrame {
    /// The frame of the axis-aligned bounding box of `positions`; `None` when there are none.
    pub fn bounding(positions: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let bounds = Aabb::from_points(positions)?;
        Some(Self {
            centre: (bounds.min + bounds.max) * 0.5,
            z_min: bounds.min.z,
            z_max: bounds.max.z,
        })
    }
}

/// One vertex's mapped coordinates; `on_axis` when the position has no longitude (s is then
/// ½, a placeholder [`map_primitive`] replaces).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mapped {
    /// (s, t).
    pub st: Vec2,
    /// The position lies on the mapping's axis (a pole of the sphere, the cylinder's axis).
    pub on_axis: bool,
}

/// s = 1 − α / 2π of the direction `d` from the axis, α = atan2(x, y) in [0, 2π) (from +y
/// towards +x); `None` on the axis.
fn longitude(d: DVec3) -> Option<f64> {
    if d.x == 0.0 && d.y == 0.0 {
        return None;
    }
    Some(1.0 - d.x.atan2(d.y).rem_euclid(2.0 * PI) / (2.0 * PI))
}

/// The mapping of one position, without seam or pole handling (see [`map_primitive`]).
pub fn map_position(mapping: Mapping, frame: &MappingFrame, position: Vec3) -> Mapped {
    let d = (position - frame.centre).as_dvec3();
    let s = longitude(d);
    let t = match mapping {
        Mapping::Spherical => {
            let r = d.length();
            if r == 0.0 {
                0.5
            } else {
                1.0 - (d.z / r).clamp(-1.0, 1.0).acos() / PI
            }
        }
        Mapping::Cylindrical => {
            let height = f64::from(frame.z_max) - f64::from(frame.z_min);
            if height > 0.0 {
                (f64::from(position.z) - f64::from(frame.z_min)) / height
            } else {
                0.0
            }
        }
    };
    Mapped {
        st: Vec2::new(s.unwrap_or(0.5) as f32, t as f32),
        on_axis: s.is_none(),
    }
}

/// The pieces of `count` vertices of `primitive` whose vertices are connected, and whether a
/// piece closes back on its first vertex.
fn pieces(primitive: Primitive, count: usize) -> (Vec<Range<usize>>, bool) {
    let independent = |size: usize| {
        (
            (0..count / size)
                .map(|k| k * size..k * size + size)
                .collect(),
            size > 2,
        )
    };
    match primitive {
        Primitive::Points => independent(1),
        Primitive::Lines => independent(2),
        Primitive::Triangles => independent(3),
        Primitive::Quads => independent(4),
        Primitive::LineLoop | Primitive::Polygon => (std::iter::once(0..count).collect(), true),
        Primitive::LineStrip
        | Primitive::TriangleStrip
        | Primitive::TriangleFan
        | Primitive::QuadStrip => (std::iter::once(0..count).collect(), false),
    }
}

/// The mapping of one GL draw's vertices, in order, with the seam unwrapped and the vertices on
/// the axis given their neighbours' mean s, piece by piece (see the module documentation).
/// Vertices beyond the primitive's last whole piece (which GL ignores) keep their plain value.
pub fn map_primitive(
    mapping: Mapping,
    frame: &MappingFrame,
    primitive: Primitive,
    positions: &[Vec3],
) -> Vec<Vec2> {
    let mapped: Vec<Mapped> = positions
        .iter()
        .map(|&p| map_position(mapping, frame, p))
        .collect();
    let mut st: Vec<Vec2> = mapped.iter().map(|m| m.st).collect();
    let (pieces, closed) = pieces(primitive, positions.len());
    for piece in pieces {
        // Unwrap s along the piece's off-axis vertices.
        let mut previous: Option<f32> = None;
        for i in piece.clone().filter(|&i| !mapped[i].on_axis) {
            if let Some(p) = previous {
                st[i].x += (p - st[i].x).round();
            }
            previous = Some(st[i].x);
        }
        // Vertices on the axis: the mean s of their off-axis neighbours in the piece.
        let len = piece.len();
        for k in 0..len {
            let i = piece.start + k;
            if !mapped[i].on_axis {
                continue;
            }
            let mut neighbours = Vec::with_capacity(2);
            if k > 0 {
                neighbours.push(piece.start + k - 1);
            } else if closed && len > 1 {
                neighbours.push(piece.end - 1);
            }
            if k + 1 < len {
                neighbours.push(i + 1);
            } else if closed && len > 1 {
                neighbours.push(piece.start);
            }
            let off_axis: Vec<f32> = neighbours
                .into_iter()
                .filter(|&n| !mapped[n].on_axis)
                .map(|n| st[n].x)
                .collect();
            if !off_axis.is_empty() {
                st[i].x = off_axis.iter().sum::<f32>() / off_axis.len() as f32;
            }
        }
    }
    st
}
