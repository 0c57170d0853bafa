//! Ashlar: a headless Vulkan renderer on raw `ash` that implements the algorithms of a classic
//! real-time graphics textbook with OpenGL's semantics.
//!
//! Layers, bottom up: [`gpu`] (Vulkan objects), [`math`], [`geometry`] (CPU primitives),
//! [`render`] (GL techniques on `gpu`), [`scene`] (the file format and built-in scenes).
//! [`collision`] (chapter 7's ray queries, BSP trees and swept shapes) and [`mesh`] (the CPU
//! polygon techniques of ch. 8.5: loading, tessellation, strips, vertex caches,
//! simplification, terrain LOD) are CPU-only.
#![warn(missing_docs)]
#![warn(unsafe_op_in_unsafe_fn)]

pub mod bench;
pub mod collision;
pub mod error;
pub mod geometry;
pub mod gpu;
pub mod math;
pub mod mesh;
pub mod png;
pub mod render;
pub mod scene;

pub use error::{Error, Result};
