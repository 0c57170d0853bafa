//! Recording a pass's buffer-object draws on several threads, each into its own secondary
//! command buffer, executed by the pass in GL order.
//!
//! Vulkan lets any thread record a command buffer as long as its pool is used by that thread
//! only, so a [`ParallelRecorder`] keeps one command pool per thread. A set of pools serves
//! one submission at a time: the pass keeps the set alive until the submission's fence
//! signalled, and the recorder resets a set (`vkResetCommandPool`) only once that happened.
//! Planning a draw (raster plan, pipeline lookup) needs only shared borrows of the renderer
//! (`pass::DrawContext`), so the threads do that part too; only the pipeline cache's
//! misses serialise on its write lock. The worker threads are a pool owned by the recorder;
//! a recording of a single chunk runs on the calling thread.
//!
//! Limits: every draw must bind its buffers as they are. Draws that need vertices rebuilt on
//! the CPU or indices generated (e.g. a flat-shaded GL_QUAD_STRIP, edge flags, per-face
//! polygon modes drawn by the CPU path) are reported as errors: they stream data, and the
//! streaming arena belongs to the recording thread of the primary. Polygons in point mode,
//! which a pass draws through the polygon-mode shader to put their points on GL's pixel grid,
//! are recorded natively here, with Vulkan's unsnapped points.

use std::sync::Arc;

use ash::vk;
use glam::Mat4;

use super::pass::{draw_blocks, NativeBufferDraw, Pass};
use super::pass::{
    record_bound_buffer_draw, record_pattern_buffer_draw, BoundState, BufferDraw, BufferPlan,
    DrawContext,
};
use super::uniforms::BlockSlice;
use crate::gpu::buffer::Buffer;
use crate::gpu::error::VkResultExt;
use crate::gpu::render_pass::Load;
use crate::gpu::{Device, Error, Result, Serial};

/// One command pool and one secondary command buffer per thread.
struct PoolSet {
    device: Arc<Device>,
    pools: Vec<vk::CommandPool>,
    buffers: Vec<vk::CommandBuffer>,
}

impl PoolSet {
    fn new(device: &Arc<Device>, threads: usize) -> Result<Self> {
        let mut set = Self {
            device: Arc::clone(device),
            pools: Vec::with_capacity(threads),
            buffers: Vec::with_capacity(threads),
        };
        let vkd = device.handle();
        for _ in 0..threads {
            let info = vk::CommandPoolCreateInfo::default()
                .queue_family_index(device.info().queue_family)
                .flags(vk::CommandPoolCreateFlags::TRANSIENT);
            // SAFETY: valid device and create info; `set` destroys the pool on every path.
            let pool = unsafe { vkd.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
            device.set_name(pool, "ashlar recording-thread pool");
            set.pools.push(pool);
            let alloc = vk::CommandBufferAllocateInfo::default()
                .command_pool(pool)
                .level(vk::CommandBufferLevel::SECONDARY)
                .command_buffer_count(1);
            // SAFETY: the pool was just created on this device and is used by no other thread.
            let buffer = unsafe { vkd.allocate_command_buffers(&alloc) }
                .vk("vkAllocateCommandBuffers")?
                .into_iter()
                .next()
                .ok_or_else(|| {
                    Error::Usage("vkAllocateCommandBuffers returned no buffer".into())
                })?;
            set.buffers.push(buffer);
        }
        Ok(set)
    }

    /// Returns every buffer to the initial state. The set's last submission must be complete.
    fn reset(&self) -> Result<()> {
        for &pool in &self.pools {
            // SAFETY: no buffer of the pool is pending (the caller checked the set's serial)
            // and no thread records into it now (the recorder is borrowed mutably).
            unsafe {
                self.device
                    .handle()
                    .reset_command_pool(pool, vk::CommandPoolResetFlags::empty())
            }
            .vk("vkResetCommandPool")?;
        }
        Ok(())
    }
}

impl Drop for PoolSet {
    fn drop(&mut self) {
        for &pool in &self.pools {
            // SAFETY: the set is dropped when neither the recorder nor any submission holds
            // it (submissions keep it alive until their fence signalled), so nothing is
            // pending; destroying the pool frees its buffer.
            unsafe { self.device.handle().destroy_command_pool(pool, None) };
        }
    }
}

/// Records buffer-object draws on `threads` threads into secondaries (see the module docs).
/// The threads live as long as the recorder, so a recording pays no thread start-up.
pub struct ParallelRecorder {
    device: Arc<Device>,
    threads: usize,
    workers: rayon::ThreadPool,
    /// Pool sets with the serial of the submission that last executed their buffers.
    sets: Vec<(Arc<PoolSet>, Serial)>,
}

/// Most recording threads a recorder accepts.
pub const MAX_RECORDING_THREADS: usize = 64;

impl ParallelRecorder {
    /// A recorder for `threads` threads (1..=[`MAX_RECORDING_THREADS`]).
    pub fn new(device: &Arc<Device>, threads: usize) -> Result<Self> {
        if !(1..=MAX_RECORDING_THREADS).contains(&threads) {
            return Err(Error::OutOfRange {
                what: "recording threads".into(),
                value: threads.to_string(),
                expected: format!("1..={MAX_RECORDING_THREADS}"),
            });
        }
        let workers = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("ashlar-record-{i}"))
            .build()
            .map_err(|e| Error::Usage(format!("starting {threads} recording threads: {e}")))?;
        Ok(Self {
            device: Arc::clone(device),
            threads,
            workers,
            sets: Vec::new(),
        })
    }

    /// Threads per recording.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// A pool set no pending submission uses, reset; a new one if every set is in use.
    fn free_set(&mut self, completed: Serial) -> Result<usize> {
        if let Some(i) = self.sets.iter().position(|(_, s)| *s <= completed) {
            self.sets[i].0.reset()?;
            return Ok(i);
        }
        let set = PoolSet::new(&self.device, self.threads)?;
        self.sets.push((Arc::new(set), 0));
        Ok(self.sets.len() - 1)
    }
}

/// What one thread recorded.
#[derive(Default)]
struct ChunkRecord {
    draws: u64,
    skipped: u64,
    keep: Vec<Arc<Buffer>>,
}

/// Records `draws` into `cmd`, a secondary continuing the pass described by `inheritance`.
fn record_chunk(
    context: DrawContext<'_>,
    cmd: vk::CommandBuffer,
    inheritance: &vk::CommandBufferInheritanceInfo<'_>,
    draws: &[BufferDraw<'_>],
    blocks: &[Option<[BlockSlice; 2]>],
    first_index: usize,
    serial: Serial,
) -> Result<ChunkRecord> {
    let renderer = context.renderer;
    let vkd = renderer.device.handle();
    let begin = vk::CommandBufferBeginInfo::default()
        .flags(
            vk::CommandBufferUsageFlags::RENDER_PASS_CONTINUE
                | vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT,
        )
        .inheritance_info(inheritance);
    // SAFETY: `cmd` is in the initial state (its pool was reset or it is new) and only this
    // thread uses its pool; the inherited pass is compatible with the pass executing it.
    unsafe { vkd.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
    let mut out = ChunkRecord::default();
    let mut bound = BoundState::default();
    for (i, d) in draws.iter().enumerate() {
        let why = match context.resolve_buffer_draw(d, None)? {
            BufferPlan::Skip => {
                out.skipped += 1;
                continue;
            }
            BufferPlan::Native {
                setup,
                native: NativeBufferDraw::Bound { count },
            } => {
                bound.record(vkd, cmd, &renderer.pipelines, &setup, blocks[i]);
                record_bound_buffer_draw(vkd, cmd, d, count, serial, &mut out.keep);
                out.draws += 1;
                continue;
            }
            BufferPlan::Native {
                setup,
                native:
                    NativeBufferDraw::Pattern {
                        range,
                        vertex_offset,
                    },
            } => {
                bound.record(vkd, cmd, &renderer.pipelines, &setup, blocks[i]);
                let patterns = &renderer.quad_patterns;
                let pattern = (range, vertex_offset);
                record_pattern_buffer_draw(vkd, cmd, d, patterns, pattern, serial, &mut out.keep);
                out.draws += 1;
                continue;
            }
            BufferPlan::Native {
                native: NativeBufferDraw::Generated { .. },
                ..
            } => "indices generated for it",
            BufferPlan::OnCpu => "its vertices rebuilt on the CPU",
        };
        return Err(Error::Usage(format!(
            "draw {} ({:?}) of a parallel recording needs {why}; parallel recording binds buffer objects as they are, record this draw with Pass::draw_buffers",
            first_index + i,
            d.primitive
        )));
    }
    // SAFETY: `cmd` is recording.
    unsafe { vkd.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
    Ok(out)
}

impl Pass<'_> {
    /// Records `draws` (buffer objects bound as they are) on the recorder's threads, each
    /// thread a contiguous run of them into its own secondary, and executes the secondaries
    /// in order, so the result is the same as [`Pass::draw_buffers`] on each draw.
    pub fn draw_buffers_parallel(
        &mut self,
        draws: &[BufferDraw<'_>],
        recorder: &mut ParallelRecorder,
    ) -> Result<()> {
        if draws.is_empty() {
            return Ok(());
        }
        if self.context().peel != crate::gpu::Peel::Off {
            return Err(Error::Usage(
                "draws of a depth-peeling pass are recorded inline, not on threads".into(),
            ));
        }
        if !Arc::ptr_eq(&recorder.device, &self.renderer.device) {
            return Err(Error::Usage(
                "the parallel recorder belongs to another device".into(),
            ));
        }
        let serial = self.renderer.commands.open_serial()?;
        self.renderer.commands.retire()?;
        let set_index = recorder.free_set(self.renderer.commands.completed_serial())?;
        let set = Arc::clone(&recorder.sets[set_index].0);
        let device = Arc::clone(&self.renderer.device);
        let render_pass = self
            .target
            .render_pass(&device, Load::Keep, Load::Keep, Load::Keep)?;
        let inheritance = vk::CommandBufferInheritanceInfo::default()
            .render_pass(render_pass.raw())
            .subpass(0);
        // The threads cannot stream: each draw's uniform blocks are streamed here first (they
        // depend on its state and matrices only, not on its plan).
        let mut blocks = Vec::with_capacity(draws.len());
        for d in draws {
            blocks.push(self.block_slices(&draw_blocks(
                d.state,
                d.modelview,
                Mat4::IDENTITY,
                &[],
            ))?);
        }
        let per_thread = draws.len().div_ceil(recorder.threads);
        let chunks: Vec<&[BufferDraw<'_>]> = draws.chunks(per_thread).collect();
        let block_chunks: Vec<&[Option<[BlockSlice; 2]>]> = blocks.chunks(per_thread).collect();
        let context = DrawContext {
            can_stream: false,
            ..self.context()
        };
        let results: Vec<Result<ChunkRecord>> = if chunks.len() == 1 {
            vec![record_chunk(
                context,
                set.buffers[0],
                &inheritance,
                chunks[0],
                block_chunks[0],
                0,
                serial,
            )]
        } else {
            use rayon::prelude::*;
            // Chunk t always records into pool t's buffer, whichever worker runs it, so no
            // pool is used by two threads at once.
            let (buffers, inheritance, block_chunks) = (&set.buffers, &inheritance, &block_chunks);
            recorder.workers.install(|| {
                chunks
                    .par_iter()
                    .enumerate()
                    .map(|(t, chunk)| {
                        record_chunk(
                            context,
                            buffers[t],
                            inheritance,
                            chunk,
                            block_chunks[t],
                            t * per_thread,
                            serial,
                        )
                    })
                    .collect()
            })
        };
        let mut records = Vec::with_capacity(results.len());
        for result in results {
            records.push(result?);
        }
        self.ensure_contents(vk::SubpassContents::SECONDARY_COMMAND_BUFFERS)?;
        let secondaries = &set.buffers[..records.len()];
        // SAFETY: the instance records secondaries; each was recorded for a compatible pass
        // (subpass 0) and ended; what they reference is kept alive below.
        unsafe { device.handle().cmd_execute_commands(self.cmd, secondaries) };
        self.forget_bound_state();
        for record in records {
            self.renderer.draws += record.draws;
            self.renderer.skipped_draws += record.skipped;
            for buffer in record.keep {
                self.renderer.commands.keep_alive(buffer)?;
            }
        }
        self.renderer.commands.keep_alive(render_pass)?;
        self.renderer.commands.keep_alive(set)?;
        recorder.sets[set_index].1 = serial;
        Ok(())
    }
}
