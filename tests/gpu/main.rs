//! The Vulkan layer: devices and their teardown, the validation messenger, queries and
//! optional device features (what happens without them).
//!
//! One test binary per area (modules inside) keeps linking to a few binaries; see the
//! README's "Tests" section.

#[path = "../common/mod.rs"]
mod common;

mod device;
mod features;
mod queries;
mod sampler;
mod texture;
mod validation;
