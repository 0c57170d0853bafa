//! CPU-side geometry: GL primitive assembly into the topologies Vulkan has, and the modelling
//! of chapter 4 (SPEC G1–G5).
//!
//! - [`primitive`]: GL's ten primitives and their conversion (SPEC P3).
//! - [`draw`]: immediate mode (glBegin/glVertex/glEnd with current attributes and edge flags)
//!   recorded as [`Draw`]s, the form in which the textbook, GLU and GLUT emit geometry.
//! - [`mesh`] and [`check`]: the indexed [`Mesh`] every generator returns, listing 5.1's
//!   normals, smooth normals with a crease angle, and the invariants tests check.
//! - [`textbook`]: the listings' models (cylinder mantle, gear, glass, straw, umbrella).
//! - [`quadric`]: GLU's quadrics (table 4.2's draw styles).
//! - [`bezier`]: Bézier curves and surfaces and GL's evaluators.
//! - [`solids`] and [`teapot`]: GLUT's solids of table 4.3.
//! - [`stipple`]: the CPU half of GL line stipple for devices that cannot stipple.
//! - [`texmap`]: the textbook's spherical and cylindrical mapping functions (6.1.1).
//!
//! Generators come in pairs: `*_draws` returns the GL primitives the original code draws
//! (for rendering the textbook's way, with edge flags and glFrontFace), the plain name the
//! mesh GL rasterizes from them. Besides the errors each documents, every generator rejects
//! counts whose grid would exceed [`error::MAX_GRID_VERTICES`] vertices.

pub mod bezier;
pub mod check;
pub mod draw;
pub mod error;
pub mod mesh;
pub mod primitive;
pub mod quadric;
pub mod solids;
pub mod stipple;
pub mod teapot;
pub mod texmap;
pub mod textbook;

pub use bezier::{
    BezierCurve, BezierSurface, Continuity, EvalMode, Evaluator1, Evaluator2, Map1, Map2, MapGrid1,
    MapGrid2,
};
pub use draw::{Draw, Immediate, Vertex};
pub use error::{Error, Result};
pub use mesh::{calc_normal, Aabb, Mesh, MeshPrimitive};
pub use primitive::{IndexedPrimitives, PolygonTriangle, Primitive};
pub use quadric::{DrawStyle, Normals, Orientation, Quadric};
pub use solids::Style;
