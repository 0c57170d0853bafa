//! CPU-side geometry: GL primitive assembly into the topologies Vulkan has.

pub mod primitive;
pub mod stipple;

pub use primitive::{IndexedPrimitives, PolygonTriangle, Primitive};
