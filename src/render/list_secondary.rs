//! Display lists replayed from pre-recorded secondary command buffers (SPEC D2).
//!
//! A secondary command buffer cannot receive per-call data: it inherits no push constants,
//! bound buffers or pipeline, so everything it reads is fixed when it is recorded. GL's
//! call-time matrices therefore reach it through memory: each call of a list in a frame gets
//! a call slot, slot (list, k) owns one modelview-projection in a matrix buffer that the
//! secondary reads as a per-instance vertex attribute (`shaders/color_instanced.vert`), and
//! the CPU writes the call-time matrix there before the frame is submitted. The matrix
//! buffers form a ring, one copy per frame in flight plus one, so a frame never writes a
//! matrix an earlier frame still reads; a secondary is recorded once per (list, slot, ring
//! copy, call-time state) and replayed with vkCmdExecuteCommands from then on.
//!
//! Costs: one matrix write per call instead of re-recording the list's commands; a render
//! pass instance switch (end + begin with LOAD) wherever inline draws and list calls alternate,
//! because Vulkan 1.0 subpasses hold either inline commands or secondaries; secondaries and
//! matrix slots proportional to the most calls of a list in one frame × ring copies.
//! Lists whose operations include matrix or state changes or nested calls, or whose draws
//! need the CPU-side paths (polygon-mode shader, flat-shading expansion) or converted indices
//! other than the renderer's quad pattern (`render::quad_pattern`), are replayed into the
//! primary instead (`GlContext::call_list`).

use std::collections::hash_map::DefaultHasher;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use ash::vk;

use super::raster::RasterState;
use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::command::Serial;
use crate::gpu::error::VkResultExt;
use crate::gpu::render_pass::RenderPassDesc;
use crate::gpu::{Device, Error, Result};

/// Owner of the command pool secondaries are allocated from; destroying it frees them. Kept
/// alive by every submission that executes one of its buffers.
pub(crate) struct SecondaryPool {
    device: Arc<Device>,
    pool: vk::CommandPool,
}

impl SecondaryPool {
    fn new(device: &Arc<Device>) -> Result<Self> {
        let info =
            vk::CommandPoolCreateInfo::default().queue_family_index(device.info().queue_family);
        // SAFETY: valid device and create info; the pool is destroyed in Drop.
        let pool = unsafe { device.handle().create_command_pool(&info, None) }
            .vk("vkCreateCommandPool")?;
        Ok(Self {
            device: Arc::clone(device),
            pool,
        })
    }

    pub(crate) fn allocate(&self) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::SECONDARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is used from one thread (the caller's).
        let buffers = unsafe { self.device.handle().allocate_command_buffers(&info) }
            .vk("vkAllocateCommandBuffers")?;
        buffers
            .into_iter()
            .next()
            .ok_or_else(|| Error::Usage("no secondary command buffer allocated".into()))
    }
}

impl Drop for SecondaryPool {
    fn drop(&mut self) {
        // SAFETY: every submission that executed one of its buffers holds an Arc to the pool,
        // so none is pending now.
        unsafe { self.device.handle().destroy_command_pool(self.pool, None) };
    }
}

struct RingCopy {
    buffer: Arc<Buffer>,
    /// Last submission that reads it (and was handed its keep-alive).
    last_use: Serial,
}

/// The draws of a list as a secondary holds them: (primitive, first vertex, count).
pub(crate) type ReplayDraws = Arc<[(crate::geometry::Primitive, u32, u32)]>;

/// Key of a recorded secondary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Key {
    list: u32,
    slot: u32,
    ring: usize,
    state: u64,
}

/// The secondary-replay state of a list name space.
pub(crate) struct Replay {
    pub(crate) pool: Arc<SecondaryPool>,
    ring: Vec<RingCopy>,
    current: usize,
    capacity: u32,
    slot_index: HashMap<(u32, u32), u32>,
    calls: HashMap<u32, u32>,
    cache: HashMap<Key, vk::CommandBuffer>,
    /// Per (list, state key): its draws, or `None` when it must be replayed into the primary.
    plans: HashMap<(u32, u64), Option<ReplayDraws>>,
    /// Secondaries recorded so far (for tests and benches).
    pub(crate) recorded: u64,
}

const INITIAL_SLOTS: u32 = 256;

impl Replay {
    pub(crate) fn new(
        device: &Arc<Device>,
        frames_in_flight: usize,
        capacity: u32,
    ) -> Result<Self> {
        let pool = Arc::new(SecondaryPool::new(device)?);
        let capacity = capacity.max(INITIAL_SLOTS);
        let mut ring = Vec::new();
        for copy in 0..frames_in_flight.clamp(1, 8) + 1 {
            let buffer = Buffer::new(
                device,
                BufferDesc::upload(
                    format!("display-list matrices {copy}"),
                    u64::from(capacity) * 64,
                    vk::BufferUsageFlags::VERTEX_BUFFER,
                ),
            )?;
            ring.push(RingCopy {
                buffer: Arc::new(buffer),
                last_use: 0,
            });
        }
        Ok(Self {
            pool,
            ring,
            current: 0,
            capacity,
            slot_index: HashMap::new(),
            calls: HashMap::new(),
            cache: HashMap::new(),
            plans: HashMap::new(),
            recorded: 0,
        })
    }

    pub(crate) fn ring_len(&self) -> usize {
        self.ring.len()
    }

    /// Starts a frame: the next ring copy, once the GPU is done with it (the serial to wait
    /// for is returned), and call slots from 0.
    pub(crate) fn begin_frame(&mut self) -> Serial {
        self.current = (self.current + 1) % self.ring.len();
        self.calls.clear();
        self.ring[self.current].last_use
    }

    /// The next call slot of `list` in this frame and its matrix index; `None` when the
    /// matrix buffers are full (the caller rebuilds with more capacity).
    pub(crate) fn next_slot(&mut self, list: u32) -> Option<(u32, u32)> {
        let slot = *self.calls.get(&list).unwrap_or(&0);
        let index = match self.slot_index.get(&(list, slot)) {
            Some(&i) => i,
            None => {
                let i = self.slot_index.len() as u32;
                if i >= self.capacity {
                    return None;
                }
                self.slot_index.insert((list, slot), i);
                i
            }
        };
        self.calls.insert(list, slot + 1);
        Some((slot, index))
    }

    pub(crate) fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Writes the call's matrix into this frame's ring copy, marked as read by `serial`.
    /// Returns the copy's buffer and, on its first use by `serial`, the pool and the copy to
    /// keep alive for that submission.
    #[allow(clippy::type_complexity)]
    pub(crate) fn write_matrix(
        &mut self,
        index: u32,
        mvp: &[f32; 16],
        serial: Serial,
    ) -> Result<(vk::Buffer, Option<(Arc<SecondaryPool>, Arc<Buffer>)>)> {
        let copy = &mut self.ring[self.current];
        // SAFETY: this ring copy is not read by any submitted frame (begin_frame waited for its
        // last user), and within the frame each call slot owns its 64 bytes, written before
        // the secondary that reads them is submitted; nothing holds a mapped slice of it.
        unsafe {
            copy.buffer
                .write_shared(u64::from(index) * 64, bytemuck::cast_slice(mvp))
        }?;
        let first_use = copy.last_use != serial;
        copy.last_use = copy.last_use.max(serial);
        let keep = first_use.then(|| (Arc::clone(&self.pool), Arc::clone(&copy.buffer)));
        Ok((copy.buffer.raw(), keep))
    }

    /// The cached replay plan of `list` under `state`.
    pub(crate) fn plan(&self, list: u32, state: u64) -> Option<Option<ReplayDraws>> {
        self.plans.get(&(list, state)).cloned()
    }

    pub(crate) fn set_plan(&mut self, list: u32, state: u64, draws: Option<ReplayDraws>) {
        self.plans.insert((list, state), draws);
    }

    pub(crate) fn cached(&self, list: u32, slot: u32, state: u64) -> Option<vk::CommandBuffer> {
        self.cache
            .get(&Key {
                list,
                slot,
                ring: self.current,
                state,
            })
            .copied()
    }

    pub(crate) fn insert(&mut self, list: u32, slot: u32, state: u64, cmd: vk::CommandBuffer) {
        self.cache.insert(
            Key {
                list,
                slot,
                ring: self.current,
                state,
            },
            cmd,
        );
        self.recorded += 1;
    }

    /// Forgets every secondary of `list` (when it is deleted or replaced).
    pub(crate) fn forget_list(&mut self, list: u32) {
        self.cache.retain(|key, _| key.list != list);
        self.plans.retain(|&(l, _), _| l != list);
    }
}

/// A hash of everything of the call-time state a recorded secondary depends on.
pub(crate) fn state_key(
    state: &RasterState,
    formats: RenderPassDesc,
    width: u32,
    height: u32,
) -> u64 {
    let mut h = DefaultHasher::new();
    state.depth_test.hash(&mut h);
    state.depth_func.hash(&mut h);
    state.depth_mask.hash(&mut h);
    state.depth_range.map(f32::to_bits).hash(&mut h);
    state.cull_face.hash(&mut h);
    state.front_face.hash(&mut h);
    state.polygon_mode.hash(&mut h);
    state.shade_model.hash(&mut h);
    state.line_width.to_bits().hash(&mut h);
    state.point_size.to_bits().hash(&mut h);
    state.scissor.hash(&mut h);
    state.viewport.hash(&mut h);
    state.blend.hash(&mut h);
    state.color_mask.hash(&mut h);
    state.stencil.hash(&mut h);
    state.line_stipple.hash(&mut h);
    state.polygon_stipple.hash(&mut h);
    state.point_smooth.hash(&mut h);
    state
        .clip_planes
        .map(|p| p.map(|c| c.map(f32::to_bits)))
        .hash(&mut h);
    // Calls that need their own draw block are replayed into the primary (the secondaries'
    // program reads the default blocks): a plan made for an unlit call must not serve a lit
    // one.
    state.needs_own_draw_block().hash(&mut h);
    formats.hash(&mut h);
    // The default viewport and scissor are the target's size.
    (width, height).hash(&mut h);
    h.finish()
}
