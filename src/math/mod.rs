//! Transformations on top of glam: GL-convention projections and the one conversion from GL
//! clip space to Vulkan's.

pub mod projection;
pub mod stack;

pub use projection::{frustum, gl_to_vulkan_clip, look_at, ortho, perspective, viewport_to_vulkan};
pub use stack::{MatrixMode, MatrixStack, MatrixStacks, StackError};
