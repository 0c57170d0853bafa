//! Rendering against CPU oracles, analytic expectations and reviewed goldens, headless with
//! validation: rasterization, fragment operations, the data paths, techniques and scenes.
//!
//! One test binary per area (modules inside) keeps linking to a few binaries; see the
//! README's "Tests" section.

#[path = "../common/mod.rs"]
mod common;

mod alpha_test;
mod blending;
mod buffer_objects;
mod clipping;
mod coverage;
mod data_paths;
mod demo;
mod display_lists;
mod fragment_ops;
mod gl_lighting;
mod image_diff;
mod lighting;
mod lighting_oracle;
mod mesh_render;
mod painter;
mod parallel_recording;
mod polygon;
mod quad_split;
mod raster;
mod raster_states;
mod real_gl;
mod scene_errors;
mod scene_lighting;
mod scene_shapes;
mod skinning;
mod techniques;
