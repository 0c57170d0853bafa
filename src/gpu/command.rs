//! Command pool, primary command buffers and their submission with fences.
//!
//! Work is recorded into one open command buffer. [`Commands::flush`] submits it without
//! waiting (GL `glFlush`); [`Commands::finish`] submits and waits for everything (GL
//! `glFinish`). Each submission gets a serial number; serials complete in order because there is
//! one queue. Objects a submission uses can be handed to [`Commands::keep_alive`] and are
//! dropped once its fence has signalled: that is how destruction is deferred past the GPU's use.
//!
//! How a command buffer is made ready for its next recording is selectable
//! ([`CommandRecycle`]), because the three ways Vulkan offers cost differently on different
//! drivers and `ashlar bench --recycle` compares them.

use std::any::Any;
use std::collections::VecDeque;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::error::{Error, Result, VkResultExt};

/// Serial number of a submission. Serial 0 is "nothing", complete from the start.
pub type Serial = u64;

type KeepAlive = Box<dyn Any + Send + Sync>;

/// How a command buffer whose submission completed is prepared for the next recording.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum CommandRecycle {
    /// One pool created with `RESET_COMMAND_BUFFER`; `vkBeginCommandBuffer` resets each buffer
    /// implicitly.
    #[default]
    ResetBuffer,
    /// A pool per command buffer, reset as a whole with `vkResetCommandPool`, which lets the
    /// driver recycle the pool's memory in one step.
    ResetPool,
    /// One `TRANSIENT` pool; a completed buffer is freed (`vkFreeCommandBuffers`) and the next
    /// recording allocates a new one.
    Reallocate,
}

impl CommandRecycle {
    /// Every mode, default first.
    pub const ALL: [CommandRecycle; 3] = [
        CommandRecycle::ResetBuffer,
        CommandRecycle::ResetPool,
        CommandRecycle::Reallocate,
    ];

    /// The name used in tables, files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CommandRecycle::ResetBuffer => "reset-buffer",
            CommandRecycle::ResetPool => "reset-pool",
            CommandRecycle::Reallocate => "reallocate",
        }
    }

    fn pool_flags(self) -> vk::CommandPoolCreateFlags {
        match self {
            CommandRecycle::ResetBuffer => vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER,
            CommandRecycle::ResetPool | CommandRecycle::Reallocate => {
                vk::CommandPoolCreateFlags::TRANSIENT
            }
        }
    }
}

/// A command buffer and its fence. In [`CommandRecycle::ResetPool`] mode `pool` is the slot's
/// own; otherwise it is the shared pool. `cmd` is null between recordings in
/// [`CommandRecycle::Reallocate`] mode.
struct Slot {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
}

struct Open {
    slot: Slot,
    serial: Serial,
    keep_alive: Vec<KeepAlive>,
}

struct InFlight {
    slot: Slot,
    serial: Serial,
    keep_alive: Vec<KeepAlive>,
}

/// Owner of the command pool and of every command buffer and fence made from it.
///
/// Dropping it waits for every submission it made (bounded by the device timeout).
pub struct Commands {
    device: Arc<Device>,
    recycle: CommandRecycle,
    /// The pool shared by every slot, except in `ResetPool` mode (null there).
    pool: vk::CommandPool,
    open: Option<Open>,
    in_flight: VecDeque<InFlight>,
    free: Vec<Slot>,
    next_serial: Serial,
    completed: Serial,
    submissions: u64,
}

impl Commands {
    /// Creates the submission state on the device's graphics queue family, recycling command
    /// buffers the default way ([`CommandRecycle::ResetBuffer`]).
    pub fn new(device: Arc<Device>) -> Result<Self> {
        Self::with_recycle(device, CommandRecycle::default())
    }

    /// Creates the submission state with a recycling mode.
    pub fn with_recycle(device: Arc<Device>, recycle: CommandRecycle) -> Result<Self> {
        let pool = match recycle {
            CommandRecycle::ResetPool => vk::CommandPool::null(),
            _ => create_pool(&device, recycle, "ashlar command pool")?,
        };
        Ok(Self {
            device,
            recycle,
            pool,
            open: None,
            in_flight: VecDeque::new(),
            free: Vec::new(),
            next_serial: 1,
            completed: 0,
            submissions: 0,
        })
    }

    /// The device.
    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// The recycling mode.
    pub fn recycle(&self) -> CommandRecycle {
        self.recycle
    }

    /// Switches the recycling mode: waits for every submission, then replaces the pools and
    /// command buffers. Recorded but unsubmitted work is submitted first.
    pub fn set_recycle(&mut self, recycle: CommandRecycle) -> Result<()> {
        if recycle == self.recycle {
            return Ok(());
        }
        self.finish()?;
        let pool = match recycle {
            CommandRecycle::ResetPool => vk::CommandPool::null(),
            _ => create_pool(&self.device, recycle, "ashlar command pool")?,
        };
        for slot in std::mem::take(&mut self.free) {
            self.destroy_slot(slot);
        }
        if self.pool != vk::CommandPool::null() {
            // SAFETY: every submission completed (finish) and no slot refers to it any more.
            unsafe { self.device.handle().destroy_command_pool(self.pool, None) };
        }
        self.pool = pool;
        self.recycle = recycle;
        Ok(())
    }

    fn new_slot(&mut self) -> Result<Slot> {
        // SAFETY: valid device; the fence is owned by the slot and destroyed with it.
        let fence = unsafe {
            self.device
                .handle()
                .create_fence(&vk::FenceCreateInfo::default(), None)
        }
        .vk("vkCreateFence")?;
        let pool = match self.recycle {
            CommandRecycle::ResetPool => {
                match create_pool(&self.device, self.recycle, "ashlar frame command pool") {
                    Ok(pool) => pool,
                    Err(error) => {
                        // SAFETY: the fence was just created and never submitted.
                        unsafe { self.device.handle().destroy_fence(fence, None) };
                        return Err(error);
                    }
                }
            }
            _ => self.pool,
        };
        Ok(Slot {
            pool,
            cmd: vk::CommandBuffer::null(),
            fence,
        })
    }

    /// Allocates the slot's command buffer if it has none.
    fn ensure_buffer(&self, slot: &mut Slot) -> Result<()> {
        if slot.cmd != vk::CommandBuffer::null() {
            return Ok(());
        }
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(slot.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool belongs to this device and is only used from `self`.
        slot.cmd = unsafe { self.device.handle().allocate_command_buffers(&info) }
            .vk("vkAllocateCommandBuffers")?
            .into_iter()
            .next()
            .ok_or_else(|| Error::Usage("vkAllocateCommandBuffers returned no buffer".into()))?;
        Ok(())
    }

    /// Makes a slot whose buffer is not pending ready to be begun, the mode's way.
    fn recycle_slot(&self, slot: &mut Slot) -> Result<()> {
        let device = self.device.handle();
        match self.recycle {
            // vkBeginCommandBuffer resets the buffer implicitly.
            CommandRecycle::ResetBuffer => Ok(()),
            CommandRecycle::ResetPool => {
                // SAFETY: the slot's pool holds only its buffer, which is not pending.
                unsafe { device.reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty()) }
                    .vk("vkResetCommandPool")
            }
            CommandRecycle::Reallocate => {
                if slot.cmd != vk::CommandBuffer::null() {
                    // SAFETY: the buffer is not pending; the pool is only used from `self`.
                    unsafe { device.free_command_buffers(slot.pool, &[slot.cmd]) };
                    slot.cmd = vk::CommandBuffer::null();
                }
                Ok(())
            }
        }
    }

    /// Destroys a slot whose buffer is not pending.
    fn destroy_slot(&self, slot: Slot) {
        let device = self.device.handle();
        // SAFETY: the fence is not in use by any queue operation.
        unsafe { device.destroy_fence(slot.fence, None) };
        if self.recycle == CommandRecycle::ResetPool {
            // SAFETY: the pool is the slot's own and its buffer is not pending.
            unsafe { device.destroy_command_pool(slot.pool, None) };
        } else if slot.cmd != vk::CommandBuffer::null() {
            // SAFETY: the buffer is not pending; the shared pool is only used from `self`.
            unsafe { device.free_command_buffers(slot.pool, &[slot.cmd]) };
        }
    }

    /// The open command buffer, begun on first use.
    pub fn cmd(&mut self) -> Result<vk::CommandBuffer> {
        if let Some(open) = &self.open {
            return Ok(open.slot.cmd);
        }
        self.retire()?;
        let mut slot = match self.free.pop() {
            Some(slot) => slot,
            None => self.new_slot()?,
        };
        if let Err(error) = self.ensure_buffer(&mut slot) {
            self.free.push(slot);
            return Err(error);
        }
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the slot's buffer is not pending (it came back through retire or is new); in
        // ResetBuffer mode the pool allows the implicit reset, in the other modes the buffer is
        // in the initial state (fresh, or its pool was reset).
        if let Err(result) = unsafe { self.device.handle().begin_command_buffer(slot.cmd, &begin) }
        {
            self.free.push(slot);
            return Err(Error::Vulkan {
                call: "vkBeginCommandBuffer",
                result,
            });
        }
        let serial = self.next_serial;
        self.next_serial += 1;
        let cmd = slot.cmd;
        self.open = Some(Open {
            slot,
            serial,
            keep_alive: Vec::new(),
        });
        Ok(cmd)
    }

    /// Serial the open command buffer will be submitted as (opens one if none is open).
    pub fn open_serial(&mut self) -> Result<Serial> {
        self.cmd()?;
        Ok(self.open.as_ref().map_or(0, |open| open.serial))
    }

    /// Highest serial known to be complete on the GPU.
    pub fn completed_serial(&self) -> Serial {
        self.completed
    }

    /// Number of `vkQueueSubmit` calls so far.
    pub fn submissions(&self) -> u64 {
        self.submissions
    }

    /// Keeps `object` alive until the open command buffer has executed.
    pub fn keep_alive(&mut self, object: impl Any + Send + Sync) -> Result<()> {
        self.cmd()?;
        if let Some(open) = &mut self.open {
            open.keep_alive.push(Box::new(object));
        }
        Ok(())
    }

    /// Submits the open command buffer without waiting (GL `glFlush`). Returns its serial, or
    /// the last submitted serial when nothing was recorded.
    pub fn flush(&mut self) -> Result<Serial> {
        let Some(open) = self.open.take() else {
            return Ok(self.next_serial - 1);
        };
        let device = self.device.handle();
        // SAFETY: the buffer is in the recording state (begun in `cmd`).
        if let Err(result) = unsafe { device.end_command_buffer(open.slot.cmd) } {
            self.abandon(open);
            return Err(Error::Vulkan {
                call: "vkEndCommandBuffer",
                result,
            });
        }
        let submit =
            vk::SubmitInfo::default().command_buffers(std::slice::from_ref(&open.slot.cmd));
        let result = {
            let queue = self.device.queue();
            // SAFETY: the queue is externally synchronised by the mutex guard; the fence is
            // unsignalled (new, or reset in retire) and not in use by another submission.
            unsafe { device.queue_submit(*queue, std::slice::from_ref(&submit), open.slot.fence) }
        };
        if let Err(result) = result {
            self.abandon(open);
            return Err(Error::Vulkan {
                call: "vkQueueSubmit",
                result,
            });
        }
        self.submissions += 1;
        let serial = open.serial;
        self.in_flight.push_back(InFlight {
            slot: open.slot,
            serial,
            keep_alive: open.keep_alive,
        });
        Ok(serial)
    }

    /// A recording that could not be submitted: recycle it so the slot can be reused.
    fn abandon(&mut self, open: Open) {
        let mut slot = open.slot;
        let recycled = match self.recycle {
            // SAFETY: the buffer was never submitted, so it is not pending; its pool was
            // created with RESET_COMMAND_BUFFER.
            CommandRecycle::ResetBuffer => unsafe {
                self.device
                    .handle()
                    .reset_command_buffer(slot.cmd, vk::CommandBufferResetFlags::empty())
            }
            .vk("vkResetCommandBuffer"),
            _ => self.recycle_slot(&mut slot),
        };
        match recycled {
            Ok(()) => self.free.push(slot),
            Err(error) => {
                log::warn!("dropping a command buffer that could not be recycled: {error}");
                self.destroy_slot(slot);
            }
        }
    }

    /// Submits and waits for all work (GL `glFinish`).
    pub fn finish(&mut self) -> Result<()> {
        let serial = self.flush()?;
        self.wait(serial)
    }

    /// Waits until submission `serial` has completed.
    pub fn wait(&mut self, serial: Serial) -> Result<()> {
        if serial <= self.completed {
            return Ok(());
        }
        if self.open.as_ref().is_some_and(|open| open.serial <= serial) {
            self.flush()?;
        }
        let fences: Vec<vk::Fence> = self
            .in_flight
            .iter()
            .filter(|f| f.serial <= serial)
            .map(|f| f.slot.fence)
            .collect();
        if !fences.is_empty() {
            let timeout = self.device.timeout();
            // SAFETY: the fences belong to this device and were submitted.
            let result = unsafe {
                self.device.handle().wait_for_fences(
                    &fences,
                    true,
                    timeout.as_nanos().min(u64::MAX as u128) as u64,
                )
            };
            match result {
                Ok(()) => {}
                Err(vk::Result::TIMEOUT) => {
                    return Err(Error::Timeout {
                        what: format!("submission {serial}"),
                        seconds: timeout.as_secs(),
                    })
                }
                Err(result) => {
                    return Err(Error::Vulkan {
                        call: "vkWaitForFences",
                        result,
                    })
                }
            }
        }
        self.retire()
    }

    /// Releases every submission whose fence has signalled.
    pub fn retire(&mut self) -> Result<()> {
        while let Some(front) = self.in_flight.front() {
            // SAFETY: the fence belongs to this device.
            let signalled = unsafe { self.device.handle().get_fence_status(front.slot.fence) }
                .vk("vkGetFenceStatus")?;
            if !signalled {
                break;
            }
            let Some(done) = self.in_flight.pop_front() else {
                break;
            };
            // SAFETY: the fence has signalled, so no queue operation uses it.
            unsafe { self.device.handle().reset_fences(&[done.slot.fence]) }.vk("vkResetFences")?;
            self.completed = self.completed.max(done.serial);
            drop(done.keep_alive);
            let mut slot = done.slot;
            if let Err(error) = self.recycle_slot(&mut slot) {
                self.destroy_slot(slot);
                return Err(error);
            }
            self.free.push(slot);
        }
        Ok(())
    }
}

impl Drop for Commands {
    fn drop(&mut self) {
        if let Some(open) = self.open.take() {
            self.abandon(open);
        }
        let last = self.next_serial - 1;
        if let Err(error) = self.wait(last) {
            log::error!("dropping command buffers: {error}; waiting for the device instead");
            // SAFETY: teardown after a failed fence wait: nothing may be destroyed while in use.
            let _ = unsafe { self.device.handle().device_wait_idle() };
        }
        let slots: Vec<Slot> = self
            .free
            .drain(..)
            .chain(self.in_flight.drain(..).map(|f| f.slot))
            .collect();
        for slot in slots {
            // Every submission has completed (waited above), so nothing is pending.
            self.destroy_slot(slot);
        }
        if self.pool != vk::CommandPool::null() {
            // SAFETY: all buffers of the pool have completed; destroying the pool frees them.
            unsafe { self.device.handle().destroy_command_pool(self.pool, None) };
        }
    }
}

fn create_pool(device: &Device, recycle: CommandRecycle, name: &str) -> Result<vk::CommandPool> {
    let info = vk::CommandPoolCreateInfo::default()
        .queue_family_index(device.info().queue_family)
        .flags(recycle.pool_flags());
    // SAFETY: valid device and create info.
    let pool =
        unsafe { device.handle().create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
    device.set_name(pool, name);
    Ok(pool)
}
