//! GL techniques built on `gpu`: targets, the GL draw model and its state.

pub mod raster;
pub mod renderer;
pub mod stream;
pub mod target;

pub use raster::{FacePolygonModes, PathOverrides, RasterState};
pub use renderer::{Clear, Draw, Pass, RenderStats, Renderer, RendererOptions};
pub use target::{Target, TargetDesc};
