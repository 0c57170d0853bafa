//! GL techniques built on `gpu`: targets, the GL draw model and its state.

pub mod assemble;
pub mod buffer_object;
pub mod display_list;
pub mod gl;
pub mod list_secondary;
pub mod parallel;
pub mod pass;
pub(crate) mod quad_pattern;
pub mod raster;
pub mod renderer;
pub mod shading;
pub mod skinning;
pub mod stream;
pub mod target;
pub mod technique;
pub mod texture;
pub(crate) mod uniforms;

pub use assemble::Elements;
pub use buffer_object::{BufferKind, BufferObject, UsageHint};
pub use display_list::{
    ColorMaterialCall, CurrentAttribute, DisplayList, DisplayLists, ListMode, ListOp, MatrixOp,
};
pub use gl::{
    Capability, ClientArray, ComponentType, GlContext, InterleavedFormat, MatrixMode, VertexArrays,
};
pub use parallel::{ParallelRecorder, MAX_RECORDING_THREADS};
pub use pass::{BufferDraw, BufferSource, Draw, IndexSize, Pass, SubDraw};
pub use raster::{AlphaFunc, FacePolygonModes, PathOverrides, RasterState, StatePatch};
pub use renderer::{Clear, RenderStats, Renderer, RendererOptions};
pub use target::{Target, TargetDesc};
pub use technique::{render_frame, Frame, FrameReport, FrameResources, Object, Shape, Technique};
