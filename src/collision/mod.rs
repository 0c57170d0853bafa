//! Collision detection on the CPU: chapter 7 of the textbook (SPEC C1–C4), on glam types and
//! usable without the GPU layers.
//!
//! - [`ray`] (C1, section 7.1): ray–triangle (Möller–Trumbore), ray–plane, ray–AABB (slab),
//!   ray–sphere, validated [`TriangleMesh`] input and brute-force nearest hits.
//! - [`road`] (C1, section 7.1): the car on a hilly road, one downward ray per wheel.
//! - [`kdtree`] (C2, section 7.2.1): the axis-aligned BSP tree over triangles.
//! - [`polygon`]: validated convex [`PolygonMesh`]es, the input of both polygon-aligned trees.
//! - [`bsp`] (C3, section 7.2.2): the polygon-aligned BSP tree and its exact back-to-front order.
//! - [`sweep`] (C4, section 7.3): a point, sphere, vertical cylinder or convex hull moving
//!   against a solid BSP by dynamic plane shifting (listing 7.1, equations 7.2–7.4).
//!
//! Conventions: planes are written as the textbook writes them, `n · x + d = 0` with a unit
//! normal; the positive half-space is "in front". Where chapter 7 needs an up direction (the
//! road, the vertical cylinder) it is +z, as in equations 7.3–7.4.

pub mod bsp;
pub mod kdtree;
pub mod polygon;
pub mod ray;
pub mod road;
pub mod sweep;

pub use bsp::{BspOptions, BspPiece, BspStats, PolygonBsp, TriangleBsp};
pub use kdtree::{AxisRule, KdOptions, KdStats, KdTree, SplitRule, Straddlers};
pub use polygon::PolygonMesh;
pub use ray::{
    ray_aabb, ray_plane, ray_sphere, ray_triangle, Aabb, Hit, Plane, Ray, RayCast, TriangleHit,
    TriangleMesh,
};
pub use road::{place_car, wheel_contacts, Car, CarPose, HillyRoad, WheelContact, PLACE_ROUNDS};
pub use sweep::{
    cylinder_touch_point, Bevels, Shape, SolidBsp, SolidBspOptions, SolidBspStats, SweepHit,
};

use glam::Vec3;

/// What the collision layer refuses, with the offending value and what was expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A mesh vertex with a NaN or infinite coordinate.
    #[error("vertex {vertex} is {position}; expected finite coordinates")]
    NonFiniteVertex {
        /// Index of the vertex in the position list.
        vertex: usize,
        /// The position as given.
        position: Vec3,
    },
    /// A triangle corner that names a vertex the mesh does not have.
    #[error(
        "triangle {triangle} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    TriangleIndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index as given.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// A polygon corner that names a vertex the mesh does not have.
    #[error(
        "polygon {polygon} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    PolygonIndexOutOfRange {
        /// Index of the polygon.
        polygon: usize,
        /// The vertex index as given.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// A polygon with fewer than three corners.
    #[error("polygon {polygon} has {count} vertices; expected at least 3")]
    PolygonTooSmall {
        /// Index of the polygon.
        polygon: usize,
        /// How many corners it has.
        count: usize,
    },
    /// A polygon whose corners do not lie in one plane.
    #[error(
        "polygon {polygon} has a vertex {deviation} away from its plane; expected a planar \
         polygon (tolerance {tolerance})"
    )]
    NonPlanarPolygon {
        /// Index of the polygon.
        polygon: usize,
        /// The largest distance of a corner from the polygon's best plane.
        deviation: f64,
        /// The distance that was allowed.
        tolerance: f64,
    },
    /// A polygon that turns the wrong way at one of its corners.
    #[error("polygon {polygon} is not convex at its corner {corner}; expected a convex polygon")]
    NonConvexPolygon {
        /// Index of the polygon.
        polygon: usize,
        /// Position of the corner in the polygon's index list.
        corner: usize,
    },
    /// An edge without its opposite edge: the mesh does not bound a solid.
    #[error(
        "the mesh is not closed: edge {from}→{to} of polygon {polygon} has no opposite edge \
         {to}→{from}; a solid BSP needs closed meshes with consistent outward winding"
    )]
    OpenMesh {
        /// Index of the polygon that owns the edge.
        polygon: usize,
        /// First vertex of the edge.
        from: u32,
        /// Second vertex of the edge.
        to: u32,
    },
    /// A point or direction argument with a NaN or infinite component.
    #[error("{what} is {value}; expected finite coordinates")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// The value as given.
        value: Vec3,
    },
    /// A ray whose direction has no length.
    #[error("ray direction {direction} from {origin} has no usable length; expected a non-zero direction")]
    ZeroDirection {
        /// The ray's origin.
        origin: Vec3,
        /// The direction as given.
        direction: Vec3,
    },
    /// A scalar argument outside its range.
    #[error("{what} is {value}; expected {expected}")]
    InvalidParameter {
        /// Which argument.
        what: &'static str,
        /// The value as given.
        value: f64,
        /// The accepted range.
        expected: &'static str,
    },
    /// A convex hull without vertices.
    #[error("the convex hull has no vertices; expected at least one")]
    EmptyHull,
    /// A mesh too large for 32-bit indices.
    #[error("{what} has {count} elements; expected at most {max} (32-bit indices)")]
    TooLarge {
        /// Which list.
        what: &'static str,
        /// Its length.
        count: usize,
        /// The largest length accepted.
        max: usize,
    },
    /// A polygon BSP deeper than the layer allows (runaway input).
    #[error("the polygon BSP reached depth {depth}; expected at most {limit}")]
    TreeTooDeep {
        /// The depth reached.
        depth: usize,
        /// The limit.
        limit: usize,
    },
    /// A wheel whose downward ray does not meet the road.
    #[error("wheel {wheel} at {position}: the downward ray misses the road")]
    WheelOffRoad {
        /// Wheel index (0 front left, 1 front right, 2 rear left, 3 rear right).
        wheel: usize,
        /// Where the wheel's contact point would be, in world coordinates.
        position: Vec3,
    },
}

/// Result with the collision layer's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Fails with [`Error::NonFinite`] unless every component of `value` is finite.
pub(crate) fn check_finite(what: &'static str, value: Vec3) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite { what, value })
    }
}

/// Converts a list length to a 32-bit index, failing with [`Error::TooLarge`].
pub(crate) fn index_u32(what: &'static str, count: usize) -> Result<u32> {
    u32::try_from(count).map_err(|_| Error::TooLarge {
        what,
        count,
        max: u32::MAX as usize,
    })
}
