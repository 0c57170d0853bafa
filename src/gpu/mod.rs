//! The Vulkan layer: one file per object kind, over raw `ash`. Nothing here knows about GL
//! semantics beyond the state values of [`state`]; `render` builds the techniques on top.

pub mod adapter;
pub mod buffer;
pub mod command;
pub mod conv;
pub mod custom_pipeline;
pub mod descriptor;
pub mod device;
pub mod error;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod query;
pub mod render_pass;
pub mod sampler;
pub mod shader;
pub mod state;
pub mod texture;
pub mod transfer;
pub mod vertex;

pub use adapter::{Adapter, AdapterInfo, DeviceKind, Features, Limits};
pub use buffer::{Buffer, BufferDesc, MemoryKind};
pub use command::{CommandRecycle, Commands, Serial};
pub use custom_pipeline::{CustomPipeline, CustomPipelineDesc};
pub use descriptor::{Binding, DescriptorPool, DescriptorSetLayout};
pub use device::{live_devices, Device, MemoryUsage};
pub use error::{Error, Result};
pub use image::{Image, ImageDesc};
pub use instance::{process_validation_errors, Instance, Validation, ValidationLog};
pub use pipeline::{
    CacheStats, ClipMode, DynamicState, LineRasterization, Peel, PipelineCache, PipelineDesc,
    Program, TECHNIQUE_SET,
};
pub use render_pass::{Framebuffer, Load, RenderPass, RenderPassDesc};
pub use sampler::{MagFilter, MinFilter, Sampler, SamplerCache, SamplerDesc, Wrap};
pub use texture::{
    BaseFormat, Dims, MipGeneration, MipPath, TexelRect, Texels, Texture, TextureDesc,
};
pub use vertex::{StippleVertex, Vertex, VertexInputs};
