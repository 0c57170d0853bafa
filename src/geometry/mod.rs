//! CPU-side geometry: GL primitive assembly into the topologies Vulkan has.

pub mod primitive;

pub use primitive::{IndexedPrimitives, PolygonTriangle, Primitive};
