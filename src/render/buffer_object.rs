//! GL buffer objects (glGenBuffers/glBufferData/glBufferSubData, SPEC D5) with the usage
//! hints mapped to real memory strategies:
//!
//! * `Static` (GL_STATIC_DRAW): device-local memory, filled through a staging buffer and a
//!   copy with barriers; an update is another ordered copy.
//! * `Dynamic` (GL_DYNAMIC_DRAW): host-visible memory, device-local where the device has
//!   such memory (UMA, resizable BAR); written through the mapping. When a submitted frame may
//!   still read it, an update renames it: a fresh allocation gets the contents and the update,
//!   and the old one is released once the GPU is done (what drivers call buffer renaming).
//! * `Stream` (GL_STREAM_DRAW): a ring of host-visible copies, one per frame in flight plus
//!   one; each update goes to the next copy the GPU is done with, waiting (with the device
//!   timeout) only if every copy is still in use.
//!
//! No update ever writes memory that a submitted or recorded draw still reads. Every buffer
//! keeps a CPU copy of its contents (the shadow), used by the paths that rebuild vertices on
//! the CPU (polygon-mode shader, flat-shading expansion) and by renaming.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use ash::vk;

use crate::gpu::buffer::{Buffer, BufferDesc};
use crate::gpu::command::{Commands, Serial};
use crate::gpu::{transfer, Error, Result};

/// GL's usage hints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UsageHint {
    /// GL_STATIC_DRAW: set once, drawn many times.
    Static,
    /// GL_DYNAMIC_DRAW: updated now and then, drawn many times.
    Dynamic,
    /// GL_STREAM_DRAW: updated about every frame.
    Stream,
}

/// What the buffer holds (GL: the binding target).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BufferKind {
    /// GL_ARRAY_BUFFER: vertices in the renderer's vertex format (`Vertex`).
    Vertices,
    /// GL_ELEMENT_ARRAY_BUFFER: indices.
    Indices,
}

struct Backing {
    buffer: Arc<Buffer>,
    /// Last submission serial that reads it (0: none).
    last_use: AtomicU64,
}

impl Backing {
    fn new(buffer: Buffer) -> Self {
        Self {
            buffer: Arc::new(buffer),
            last_use: AtomicU64::new(0),
        }
    }

    fn busy(&self, completed: Serial) -> bool {
        self.last_use.load(Ordering::Relaxed) > completed
    }
}

/// A GL buffer object.
pub struct BufferObject {
    name: String,
    hint: UsageHint,
    kind: BufferKind,
    shadow: Vec<u8>,
    /// The copies; `current` is the one draws read. Static and dynamic have one.
    backings: Vec<Backing>,
    current: usize,
    renames: u64,
    /// Largest element of the whole buffer read as u8/u16/u32, computed on first need and
    /// dropped on every update: draws validate indices without scanning them each time.
    max_element: [std::sync::OnceLock<u32>; 3],
}

impl std::fmt::Debug for BufferObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BufferObject")
            .field("name", &self.name)
            .field("hint", &self.hint)
            .field("kind", &self.kind)
            .field("size", &self.shadow.len())
            .finish()
    }
}

fn usage(kind: BufferKind) -> vk::BufferUsageFlags {
    let base = match kind {
        BufferKind::Vertices => vk::BufferUsageFlags::VERTEX_BUFFER,
        BufferKind::Indices => vk::BufferUsageFlags::INDEX_BUFFER,
    };
    base | vk::BufferUsageFlags::TRANSFER_SRC
}

impl BufferObject {
    /// glBufferData(target, data, hint): creates the storage and fills it. Records a staging
    /// copy for static buffers, so it must be called outside a render pass.
    pub fn new(
        commands: &mut Commands,
        name: &str,
        kind: BufferKind,
        hint: UsageHint,
        data: &[u8],
        frames_in_flight: usize,
    ) -> Result<Self> {
        if data.is_empty() {
            return Err(Error::OutOfRange {
                what: format!("size of buffer object {name:?}"),
                value: "0".into(),
                expected: "at least 1 byte".into(),
            });
        }
        let device = Arc::clone(commands.device());
        let size = data.len() as u64;
        let copies = match hint {
            UsageHint::Static | UsageHint::Dynamic => 1,
            UsageHint::Stream => frames_in_flight.clamp(1, 8) + 1,
        };
        let mut backings = Vec::with_capacity(copies);
        for copy in 0..copies {
            let label = format!("{name} ({hint:?} {copy})");
            let buffer = match hint {
                UsageHint::Static => {
                    Buffer::new(&device, BufferDesc::device_local(label, size, usage(kind)))?
                }
                UsageHint::Dynamic | UsageHint::Stream => {
                    let mut buffer =
                        Buffer::new(&device, BufferDesc::upload(label, size, usage(kind)))?;
                    buffer.write(0, data)?;
                    buffer
                }
            };
            backings.push(Backing::new(buffer));
        }
        if hint == UsageHint::Static {
            transfer::upload_to_buffer(commands, &backings[0].buffer, 0, data)?;
        }
        Ok(Self {
            name: name.to_owned(),
            hint,
            kind,
            shadow: data.to_vec(),
            backings,
            current: 0,
            renames: 0,
            max_element: Default::default(),
        })
    }

    /// Its usage hint.
    pub fn hint(&self) -> UsageHint {
        self.hint
    }

    /// What it holds.
    pub fn kind(&self) -> BufferKind {
        self.kind
    }

    /// Size in bytes.
    pub fn size(&self) -> usize {
        self.shadow.len()
    }

    /// The contents as last written (the CPU shadow).
    pub fn contents(&self) -> &[u8] {
        &self.shadow
    }

    /// GPU bytes held by this buffer (all copies).
    pub fn gpu_bytes(&self) -> u64 {
        self.backings.iter().map(|b| b.buffer.size()).sum()
    }

    /// Number of times an update had to rename (dynamic) or found every copy busy (stream).
    pub fn renames(&self) -> u64 {
        self.renames
    }

    /// The name given at creation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The largest index in the whole buffer read as `size`-byte elements (1, 2 or 4).
    pub(crate) fn max_element(&self, size: usize) -> u32 {
        let slot = match size {
            1 => 0,
            2 => 1,
            _ => 2,
        };
        *self.max_element[slot].get_or_init(|| match size {
            1 => self
                .shadow
                .iter()
                .copied()
                .map(u32::from)
                .max()
                .unwrap_or(0),
            2 => self
                .shadow
                .chunks_exact(2)
                .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
                .max()
                .unwrap_or(0),
            _ => self
                .shadow
                .chunks_exact(4)
                .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .max()
                .unwrap_or(0),
        })
    }

    /// The buffer draws read now, marked as read by submission `serial`. Returns it to be
    /// kept alive by the submission when this is its first use in it.
    pub(crate) fn use_in(&self, serial: Serial) -> (vk::Buffer, Option<Arc<Buffer>>) {
        let backing = &self.backings[self.current];
        let previous = backing.last_use.swap(serial, Ordering::Relaxed);
        let first_use = previous != serial;
        (
            backing.buffer.raw(),
            first_use.then(|| Arc::clone(&backing.buffer)),
        )
    }

    /// glBufferSubData(offset, data). Must be called outside a render pass (static buffers
    /// record a copy). Never writes memory a recorded or submitted draw still reads.
    pub fn sub_data(&mut self, commands: &mut Commands, offset: usize, data: &[u8]) -> Result<()> {
        let end = offset
            .checked_add(data.len())
            .filter(|&end| end <= self.shadow.len());
        let Some(end) = end else {
            return Err(Error::OutOfRange {
                what: format!("sub_data of buffer object {:?}", self.name),
                value: format!("{} bytes at offset {offset}", data.len()),
                expected: format!("a range inside its {} bytes", self.shadow.len()),
            });
        };
        if data.is_empty() {
            return Ok(());
        }
        self.shadow[offset..end].copy_from_slice(data);
        self.max_element = Default::default();
        // Draws recorded into the open command buffer count as users too: they have not run.
        commands.retire()?;
        let completed = commands.completed_serial();
        match self.hint {
            UsageHint::Static => {
                // Ordered after every earlier read by the copy's own barriers.
                transfer::upload_to_buffer(commands, &self.backings[0].buffer, offset as u64, data)
            }
            UsageHint::Dynamic => {
                let backing = &mut self.backings[0];
                if backing.busy(completed) {
                    self.renames += 1;
                    self.backings[0] = self.fresh_copy(commands)?;
                    return Ok(());
                }
                write_mapped(&mut self.backings[0], offset as u64, data, &self.name)
            }
            UsageHint::Stream => {
                let n = self.backings.len();
                let next = (1..=n)
                    .map(|k| (self.current + k) % n)
                    .find(|&i| !self.backings[i].busy(completed));
                let next = match next {
                    Some(i) => i,
                    None => {
                        // Every copy is in use: wait for the oldest frame that reads the next one.
                        self.renames += 1;
                        let i = (self.current + 1) % n;
                        commands.wait(self.backings[i].last_use.load(Ordering::Relaxed))?;
                        i
                    }
                };
                let shadow = std::mem::take(&mut self.shadow);
                let result = write_mapped(&mut self.backings[next], 0, &shadow, &self.name);
                self.shadow = shadow;
                result?;
                self.current = next;
                Ok(())
            }
        }
    }

    /// glBufferData on an existing buffer of the same size: replaces all contents.
    pub fn data(&mut self, commands: &mut Commands, data: &[u8]) -> Result<()> {
        if data.len() != self.shadow.len() {
            return Err(Error::Usage(format!(
                "data of {} bytes for buffer object {:?} of {} bytes: create a new buffer to resize",
                data.len(),
                self.name,
                self.shadow.len()
            )));
        }
        self.sub_data(commands, 0, data)
    }

    /// A new host-visible copy holding the shadow (renaming). The old copy stays alive
    /// through the submissions that hold it (keep-alive), so it may be dropped here.
    fn fresh_copy(&self, commands: &mut Commands) -> Result<Backing> {
        let device = Arc::clone(commands.device());
        let label = format!("{} ({:?} renamed {})", self.name, self.hint, self.renames);
        let mut buffer = Buffer::new(
            &device,
            BufferDesc::upload(label, self.shadow.len() as u64, usage(self.kind)),
        )?;
        buffer.write(0, &self.shadow)?;
        Ok(Backing::new(buffer))
    }
}

fn write_mapped(backing: &mut Backing, offset: u64, data: &[u8], name: &str) -> Result<()> {
    let buffer = Arc::get_mut(&mut backing.buffer).ok_or_else(|| {
        Error::Usage(format!(
            "buffer object {name:?} is still referenced by a submission it was not marked busy for"
        ))
    })?;
    buffer.write(offset, data)
}
