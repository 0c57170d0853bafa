//! CPU algorithms against independent references: chapter-3 math, modelling (chapter 4),
//! mesh processing (chapter 8.5) and collision detection (chapter 7). No GPU.
//!
//! One test binary per area (modules inside) keeps linking to a few binaries; see the
//! README's "Tests" section.

mod collision;
mod math;
mod mesh;
mod modelling;
mod proptest_config;
mod ray_oracle;
mod sampler_mapping;
mod scene_alpha_test;
mod scene_lighting;
mod shape_normals;
mod shape_tex_coords;
mod surface_distance;
mod tex_mapping;
mod texture_formats;
mod texture_load;
#[path = "../common/texture_oracle.rs"]
mod texture_oracle;
mod texture_oracle_tests;
