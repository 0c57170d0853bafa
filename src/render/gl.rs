//! GL's client-side state machine on top of [`Pass`]: the current state, the matrix stacks,
//! the current vertex attributes, immediate mode (glBegin/glVertex/glEnd, SPEC D1) and vertex
//! arrays from client memory (glVertexPointer … glInterleavedArrays, glDrawArrays,
//! glDrawElements, glDrawRangeElements, glMultiDrawArrays/Elements; D3, D4).
//!
//! Immediate mode is the deliberately slow path, done as a driver does it: every glVertex
//! call appends the current attributes to a CPU batch, and glEnd streams the batch into
//! host-visible memory (the renderer's stream arena, which moves to a new chunk when one is
//! full) and records one draw. Client arrays are read at draw time, so changing them between
//! frames changes the picture. Normals and texture coordinates are gathered but not yet
//! streamed: no program reads them until lighting and texturing exist.

use glam::Mat4;

use super::assemble::{Elements, IndexData};
use std::sync::Arc;

use super::display_list::{DisplayLists, ListMode, ListOp, MatrixOp, Recording, MAX_NESTING};
use super::list_secondary::{state_key, Replay};
use super::pass::{BufferDraw, BufferSource, Draw, Pass, SubDraw};
use super::quad_pattern::QuadPatterns;
use super::raster::RasterState;
use super::raster::StatePatch;
use super::renderer::Renderer;
use crate::geometry::Primitive;
use crate::gpu::vertex::Vertex;
use crate::gpu::{Error, Result};
use crate::math::stack::{MatrixStack, MODELVIEW_DEPTH, PROJECTION_DEPTH};

/// Which matrix stack matrix calls change (GL: glMatrixMode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MatrixMode {
    /// GL_MODELVIEW.
    #[default]
    Modelview,
    /// GL_PROJECTION.
    Projection,
}

/// Component type of a client array (GL: the `type` of glVertexPointer/glColorPointer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComponentType {
    /// GL_FLOAT.
    F32,
    /// GL_UNSIGNED_BYTE, normalised to [0, 1] (colours).
    U8Norm,
}

impl ComponentType {
    fn size(self) -> usize {
        match self {
            Self::F32 => 4,
            Self::U8Norm => 1,
        }
    }
}

/// One client array (GL: gl*Pointer(size, type, stride, pointer)) over bytes the caller
/// owns. `stride` 0 means tightly packed, as in GL.
#[derive(Clone, Copy, Debug)]
pub struct ClientArray<'a> {
    /// The bytes.
    pub data: &'a [u8],
    /// Components per element (2, 3 or 4).
    pub size: usize,
    /// Component type.
    pub kind: ComponentType,
    /// Bytes from one element to the next; 0 is `size` × component size.
    pub stride: usize,
    /// Byte offset of element 0.
    pub offset: usize,
}

impl<'a> ClientArray<'a> {
    /// A tightly packed `f32` array with `size` components.
    pub fn f32(data: &'a [f32], size: usize) -> Self {
        Self {
            data: bytemuck::cast_slice(data),
            size,
            kind: ComponentType::F32,
            stride: 0,
            offset: 0,
        }
    }

    fn stride(&self) -> usize {
        if self.stride == 0 {
            self.size * self.kind.size()
        } else {
            self.stride
        }
    }

    /// Number of whole elements in the data.
    pub fn len(&self) -> usize {
        let element = self.size * self.kind.size();
        if self.data.len() < self.offset + element {
            0
        } else {
            (self.data.len() - self.offset - element) / self.stride() + 1
        }
    }

    /// Whether it holds no whole element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn read(&self, i: usize, out: &mut [f32; 4]) {
        let base = self.offset + i * self.stride();
        for (c, slot) in out.iter_mut().enumerate().take(self.size.min(4)) {
            *slot = match self.kind {
                ComponentType::F32 => {
                    let at = base + 4 * c;
                    f32::from_le_bytes([
                        self.data[at],
                        self.data[at + 1],
                        self.data[at + 2],
                        self.data[at + 3],
                    ])
                }
                ComponentType::U8Norm => f32::from(self.data[base + c]) / 255.0,
            };
        }
    }
}

/// glInterleavedArrays formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum InterleavedFormat {
    V2f,
    V3f,
    C4ubV2f,
    C4ubV3f,
    C3fV3f,
    N3fV3f,
    C4fN3fV3f,
    T2fV3f,
    T4fV4f,
    T2fC4ubV3f,
    T2fC3fV3f,
    T2fN3fV3f,
    T2fC4fN3fV3f,
    T4fC4fN3fV4f,
}

impl InterleavedFormat {
    /// (texture coordinate size, colour (size, type), normal?, vertex size) of the format.
    fn layout(self) -> (usize, Option<(usize, ComponentType)>, bool, usize) {
        use ComponentType::{U8Norm, F32};
        use InterleavedFormat as F;
        match self {
            F::V2f => (0, None, false, 2),
            F::V3f => (0, None, false, 3),
            F::C4ubV2f => (0, Some((4, U8Norm)), false, 2),
            F::C4ubV3f => (0, Some((4, U8Norm)), false, 3),
            F::C3fV3f => (0, Some((3, F32)), false, 3),
            F::N3fV3f => (0, None, true, 3),
            F::C4fN3fV3f => (0, Some((4, F32)), true, 3),
            F::T2fV3f => (2, None, false, 3),
            F::T4fV4f => (4, None, false, 4),
            F::T2fC4ubV3f => (2, Some((4, U8Norm)), false, 3),
            F::T2fC3fV3f => (2, Some((3, F32)), false, 3),
            F::T2fN3fV3f => (2, None, true, 3),
            F::T2fC4fN3fV3f => (2, Some((4, F32)), true, 3),
            F::T4fC4fN3fV4f => (4, Some((4, F32)), true, 4),
        }
    }
}

/// The enabled client arrays (GL: glEnableClientState + gl*Pointer). A missing colour array
/// means the current colour, as in GL.
#[derive(Clone, Copy, Debug, Default)]
pub struct VertexArrays<'a> {
    /// GL_VERTEX_ARRAY (required to draw).
    pub position: Option<ClientArray<'a>>,
    /// GL_COLOR_ARRAY.
    pub color: Option<ClientArray<'a>>,
    /// GL_NORMAL_ARRAY.
    pub normal: Option<ClientArray<'a>>,
    /// GL_TEXTURE_COORD_ARRAY.
    pub tex_coord: Option<ClientArray<'a>>,
    /// GL_EDGE_FLAG_ARRAY.
    pub edge_flags: Option<&'a [bool]>,
}

impl<'a> VertexArrays<'a> {
    /// glInterleavedArrays(format, stride, pointer): the arrays of one interleaved block.
    /// `stride` 0 is the format's own size.
    pub fn interleaved(format: InterleavedFormat, stride: usize, data: &'a [u8]) -> Self {
        let (t, c, n, v) = format.layout();
        let mut offset = 0;
        let mut arrays = VertexArrays::default();
        let tex = (t > 0).then(|| {
            let a = (offset, t);
            offset += 4 * t;
            a
        });
        let color = c.map(|(size, kind)| {
            let a = (offset, size, kind);
            // C4UB takes 4 bytes; float colours 4 bytes a component.
            offset += size * kind.size();
            a
        });
        let normal = n.then(|| {
            let a = offset;
            offset += 12;
            a
        });
        let position = offset;
        offset += 4 * v;
        let stride = if stride == 0 { offset } else { stride };
        let array = |offset, size, kind| ClientArray {
            data,
            size,
            kind,
            stride,
            offset,
        };
        arrays.tex_coord = tex.map(|(o, s)| array(o, s, ComponentType::F32));
        arrays.color = color.map(|(o, s, k)| array(o, s, k));
        arrays.normal = normal.map(|o| array(o, 3, ComponentType::F32));
        arrays.position = Some(array(position, v, ComponentType::F32));
        arrays
    }

    /// Vertices `first..first + count` as the renderer's vertex format, read now.
    fn gather(&self, first: usize, count: usize, current_color: [f32; 4]) -> Result<Vec<Vertex>> {
        let position = self.position.ok_or_else(|| {
            Error::Usage("drawing vertex arrays needs a position array (GL_VERTEX_ARRAY)".into())
        })?;
        if !(2..=4).contains(&position.size) {
            return Err(Error::OutOfRange {
                what: "position array size".into(),
                value: position.size.to_string(),
                expected: "2, 3 or 4 components".into(),
            });
        }
        let end = first + count;
        for (name, array) in [("position", Some(position)), ("color", self.color)] {
            if let Some(array) = array {
                if array.len() < end {
                    return Err(Error::OutOfRange {
                        what: format!("{name} array"),
                        value: format!("{} elements", array.len()),
                        expected: format!("at least {end} for vertices {first}..{end}"),
                    });
                }
            }
        }
        let mut out = Vec::with_capacity(count);
        for i in first..end {
            let mut p = [0.0, 0.0, 0.0, 1.0];
            position.read(i, &mut p);
            let w = if position.size == 4 && p[3] != 0.0 {
                p[3]
            } else {
                1.0
            };
            let mut color = current_color;
            if let Some(c) = &self.color {
                color[3] = 1.0;
                c.read(i, &mut color);
            }
            out.push(Vertex::new([p[0] / w, p[1] / w, p[2] / w], color));
        }
        Ok(out)
    }
}

#[derive(Clone, Debug)]
struct Immediate {
    primitive: Primitive,
    vertices: Vec<Vertex>,
    normals: Vec<[f32; 3]>,
    tex_coords: Vec<[f32; 4]>,
    edge_flags: Vec<bool>,
}

/// GL's state machine (one per "context"); persists across frames like GL state does.
///
/// # Example
///
/// Immediate mode as a GL 1.x program writes it: a projection, glBegin(GL_QUADS), a colour
/// per vertex, glEnd.
///
/// ```
/// use ashlar::geometry::Primitive;
/// use ashlar::math::ortho;
/// use ashlar::render::{Clear, GlContext, MatrixMode, Renderer, RendererOptions};
///
/// let mut renderer = Renderer::new(&RendererOptions::default())?;
/// let target = renderer.create_target(16, 16)?;
/// let mut gl = GlContext::new();
/// gl.matrix_mode = MatrixMode::Projection;
/// gl.load_matrix(ortho(0.0, 16.0, 0.0, 16.0, -1.0, 1.0))?; // glOrtho: one unit per pixel
/// gl.matrix_mode = MatrixMode::Modelview;
///
/// let mut pass = renderer.begin_pass(&target, &Clear::default())?;
/// gl.begin(Primitive::Quads)?;
/// gl.color3(1.0, 1.0, 0.0);
/// for (x, y) in [(0.0, 0.0), (8.0, 0.0), (8.0, 16.0), (0.0, 16.0)] {
///     gl.vertex3(x, y, 0.0);
/// }
/// gl.end(&mut pass)?;
/// pass.end()?;
///
/// let image = renderer.read_color(&target)?;
/// assert_eq!(image.get_pixel(3, 5).0, [255, 255, 0, 255]); // the left half is yellow,
/// assert_eq!(image.get_pixel(12, 5).0, [0, 0, 0, 0]); // the right half keeps the clear
/// # assert_eq!(renderer.validation_errors(), 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct GlContext {
    /// Fixed-function state (glEnable, glDepthFunc, …).
    pub state: RasterState,
    /// GL_MODELVIEW stack.
    pub modelview: MatrixStack,
    /// GL_PROJECTION stack.
    pub projection: MatrixStack,
    /// glMatrixMode.
    pub matrix_mode: MatrixMode,
    color: [f32; 4],
    normal: [f32; 3],
    tex_coord: [f32; 4],
    edge_flag: bool,
    immediate: Option<Immediate>,
    compiling: Option<Recording>,
    error: Option<String>,
}

impl Default for GlContext {
    fn default() -> Self {
        Self::new()
    }
}

impl GlContext {
    /// GL's initial state: identity matrices, white current colour, normal (0, 0, 1).
    pub fn new() -> Self {
        Self {
            state: RasterState::default(),
            modelview: MatrixStack::new(MODELVIEW_DEPTH),
            projection: MatrixStack::new(PROJECTION_DEPTH),
            matrix_mode: MatrixMode::Modelview,
            color: [1.0; 4],
            normal: [0.0, 0.0, 1.0],
            tex_coord: [0.0, 0.0, 0.0, 1.0],
            edge_flag: true,
            immediate: None,
            compiling: None,
            error: None,
        }
    }

    /// The stack glMatrixMode selects.
    pub fn matrix(&mut self) -> &mut MatrixStack {
        match self.matrix_mode {
            MatrixMode::Modelview => &mut self.modelview,
            MatrixMode::Projection => &mut self.projection,
        }
    }

    /// glColor4f.
    pub fn color4(&mut self, r: f32, g: f32, b: f32, a: f32) {
        self.color = [r, g, b, a];
        if let (Some(list), None) = (&mut self.compiling, &self.immediate) {
            // Outside begin/end the colour is state the list leaves behind.
            list.ops.push(ListOp::Color([r, g, b, a]));
        }
    }

    /// glColor3f (alpha 1).
    pub fn color3(&mut self, r: f32, g: f32, b: f32) {
        self.color4(r, g, b, 1.0);
    }

    /// The current colour.
    pub fn current_color(&self) -> [f32; 4] {
        self.color
    }

    /// glNormal3f.
    pub fn normal3(&mut self, x: f32, y: f32, z: f32) {
        self.normal = [x, y, z];
    }

    /// glTexCoord2f.
    pub fn tex_coord2(&mut self, s: f32, t: f32) {
        self.tex_coord = [s, t, 0.0, 1.0];
    }

    /// glEdgeFlag.
    pub fn edge_flag(&mut self, flag: bool) {
        self.edge_flag = flag;
    }

    /// glBegin. Beginning twice is an error (GL_INVALID_OPERATION).
    pub fn begin(&mut self, primitive: Primitive) -> Result<()> {
        if let Some(open) = &self.immediate {
            return Err(Error::Usage(format!(
                "begin({}) inside begin({}) … end",
                primitive.gl_name(),
                open.primitive.gl_name()
            )));
        }
        self.immediate = Some(Immediate {
            primitive,
            vertices: Vec::new(),
            normals: Vec::new(),
            tex_coords: Vec::new(),
            edge_flags: Vec::new(),
        });
        Ok(())
    }

    /// glVertex3f: a vertex with the current attributes. Outside begin/end GL's result is
    /// undefined; here the call is remembered and reported by the next `end`.
    pub fn vertex3(&mut self, x: f32, y: f32, z: f32) {
        match &mut self.immediate {
            Some(batch) => {
                batch.vertices.push(Vertex::new([x, y, z], self.color));
                batch.normals.push(self.normal);
                batch.tex_coords.push(self.tex_coord);
                batch.edge_flags.push(self.edge_flag);
            }
            None => {
                self.error
                    .get_or_insert_with(|| "vertex called outside begin … end".into());
            }
        }
    }

    /// glVertex2f (z = 0).
    pub fn vertex2(&mut self, x: f32, y: f32) {
        self.vertex3(x, y, 0.0);
    }

    /// The matrices and state a draw uses now.
    fn draw_of<'a>(
        &'a self,
        primitive: Primitive,
        vertices: &'a [Vertex],
        edge_flags: Option<&'a [bool]>,
    ) -> Draw<'a> {
        Draw {
            primitive,
            vertices,
            edge_flags,
            modelview: self.modelview.top(),
            projection: self.projection.top(),
            state: &self.state,
        }
    }

    fn take_error(&mut self) -> Result<()> {
        match self.error.take() {
            Some(message) => Err(Error::Usage(message)),
            None => Ok(()),
        }
    }

    /// glEnd: streams the batch and records its draw into `pass`; while a list is being
    /// compiled the batch goes into the list instead (the pass is not used).
    pub fn end(&mut self, pass: &mut Pass<'_>) -> Result<()> {
        if self.compiling.is_some() {
            return self.end_recorded();
        }
        let batch = self.immediate.take();
        self.take_error()?;
        let batch = batch.ok_or_else(|| Error::Usage("end without begin".into()))?;
        let flags = batch
            .edge_flags
            .contains(&false)
            .then_some(batch.edge_flags.as_slice());
        pass.draw(&self.draw_of(batch.primitive, &batch.vertices, flags))
    }

    /// glEnd while compiling a list (no pass needed): the batch becomes a draw of the list.
    pub fn end_recorded(&mut self) -> Result<()> {
        let batch = self.immediate.take();
        self.take_error()?;
        let batch = batch.ok_or_else(|| Error::Usage("end without begin".into()))?;
        let list = self
            .compiling
            .as_mut()
            .ok_or_else(|| Error::Usage("end_recorded outside new_list … end_list".into()))?;
        let first = list.vertices.len() as u32;
        list.ops.push(ListOp::Draw {
            primitive: batch.primitive,
            first,
            count: batch.vertices.len() as u32,
        });
        list.vertices.extend_from_slice(&batch.vertices);
        list.edge_flags.extend_from_slice(&batch.edge_flags);
        Ok(())
    }

    /// glNewList(name, mode): following begin/end batches, matrix and state operations and
    /// list calls are recorded into list `name` until [`GlContext::end_list`]. Compiling
    /// inside a compile is an error (GL_INVALID_OPERATION), as is name 0 (GL_INVALID_VALUE).
    pub fn new_list(&mut self, name: u32, mode: ListMode) -> Result<()> {
        if let Some(open) = &self.compiling {
            return Err(Error::Usage(format!(
                "new_list({name}) while list {} is being compiled",
                open.name
            )));
        }
        self.no_open_begin("new_list")?;
        if name == 0 {
            return Err(Error::Usage(
                "display list name 0 is not a valid name".into(),
            ));
        }
        self.compiling = Some(Recording {
            name,
            mode,
            ops: Vec::new(),
            vertices: Vec::new(),
            edge_flags: Vec::new(),
            color_before: self.color,
        });
        Ok(())
    }

    /// Whether a list is being compiled.
    pub fn is_compiling(&self) -> bool {
        self.compiling.is_some()
    }

    /// glEndList: compiles the recorded list into `lists` (its vertices go to device-local
    /// memory; call outside a render pass). Returns the list's name when it was begun with
    /// [`ListMode::CompileAndExecute`]: the caller executes it with `call_list`.
    pub fn end_list(
        &mut self,
        renderer: &mut Renderer,
        lists: &mut DisplayLists,
    ) -> Result<Option<u32>> {
        self.no_open_begin("end_list")?;
        let recording = self
            .compiling
            .take()
            .ok_or_else(|| Error::Usage("end_list without new_list".into()))?;
        // GL_COMPILE does not execute glColor: the current colour is what it was before.
        self.color = recording.color_before;
        let execute = (recording.mode == ListMode::CompileAndExecute).then_some(recording.name);
        lists.compile(&mut renderer.commands, recording)?;
        Ok(execute)
    }

    /// glCallList(name): runs the list with the state and matrices current now; its matrix
    /// and state operations persist afterwards, as in GL. A name without a list does nothing.
    /// While compiling, the call is recorded instead.
    pub fn call_list(
        &mut self,
        pass: &mut Pass<'_>,
        lists: &DisplayLists,
        name: u32,
    ) -> Result<()> {
        if self.record_call_if_compiling(name) {
            return Ok(());
        }
        self.no_open_begin("call_list")?;
        self.run_list(pass, lists, name, 1)
    }

    /// glCallList through a pre-recorded secondary command buffer (see
    /// `render::list_secondary`): the same image as [`GlContext::call_list`], with the
    /// list's commands recorded once per call slot and replayed with vkCmdExecuteCommands.
    /// Lists or states the secondary path cannot express are replayed into the primary.
    /// Call [`DisplayLists::begin_frame`] once per frame.
    pub fn call_list_replayed(
        &mut self,
        pass: &mut Pass<'_>,
        lists: &mut DisplayLists,
        name: u32,
    ) -> Result<()> {
        if self.record_call_if_compiling(name) {
            return Ok(());
        }
        self.no_open_begin("call_list")?;
        if !lists.is_list(name) {
            return Ok(());
        }
        let key = state_key(
            &self.state,
            pass.target().formats(),
            pass.target().width(),
            pass.target().height(),
        );
        let frames = pass.renderer().frames_in_flight();
        let device = Arc::clone(pass.renderer().device());
        if lists.replay.is_none() {
            lists.replay = Some(Replay::new(&device, frames, 0)?);
        }
        // What the list's draws are under this state, decided once per (list, state).
        let cached_plan = lists.replay.as_ref().and_then(|r| r.plan(name, key));
        let draws = match cached_plan {
            Some(draws) => draws,
            None => {
                let draws = self.replay_plan(pass, lists, name)?;
                if let Some(replay) = &mut lists.replay {
                    replay.set_plan(name, key, draws.clone());
                }
                draws
            }
        };
        let Some(draws) = draws else {
            return self.run_list(pass, lists, name, 1);
        };
        let serial = pass.open_serial()?;
        let (list, replay) = lists.list_and_replay(name);
        let (Some(list), Some(replay)) = (list, replay) else {
            return Ok(());
        };
        let (slot, index) = match replay.next_slot(name) {
            Some(found) => found,
            None => {
                // Every matrix slot is taken: start over with twice the room. Submissions that
                // used the old secondaries keep their pool and matrices alive.
                let capacity = replay.capacity() * 2;
                let recorded = replay.recorded;
                *replay = Replay::new(&device, replay.ring_len() - 1, capacity)?;
                replay.recorded = recorded;
                replay
                    .next_slot(name)
                    .ok_or_else(|| Error::Usage("no display-list call slot".into()))?
            }
        };
        let mvp = (crate::math::gl_to_vulkan_clip() * self.projection.top() * self.modelview.top())
            .to_cols_array();
        let (matrices, first_use_of_copy) = replay.write_matrix(index, &mvp, serial)?;
        let vbo = list
            .vertices
            .as_ref()
            .ok_or_else(|| Error::Usage("list without vertices".into()))?;
        let (vertex_buffer, keep_vbo) = vbo.use_in(serial);
        let secondary = match replay.cached(name, slot, key) {
            Some(cmd) => cmd,
            None => {
                let pool = Arc::clone(&replay.pool);
                let cmd = pass.record_list_secondary(
                    &pool,
                    &draws,
                    vertex_buffer,
                    matrices,
                    u64::from(index) * 64,
                    &self.state,
                )?;
                replay.insert(name, slot, key, cmd);
                cmd
            }
        };
        // The pool and this frame's matrix copy are kept alive once per submission.
        if let Some((pool, copy)) = first_use_of_copy {
            pass.keep_alive(pool)?;
            pass.keep_alive(copy)?;
        }
        if let Some(keep) = keep_vbo {
            pass.keep_alive(keep)?;
        }
        pass.execute_secondary(secondary)
    }

    /// The draws of list `name` if all of them can live in a secondary under the current
    /// state (the native path, no generated indices but the quad pattern's), else `None`.
    fn replay_plan(
        &self,
        pass: &Pass<'_>,
        lists: &DisplayLists,
        name: u32,
    ) -> Result<Option<super::list_secondary::ReplayDraws>> {
        let Some(list) = lists.get(name) else {
            return Ok(None);
        };
        // The instanced program of secondaries has no clip planes (and their object-space
        // planes depend on the call-time modelview): replay into the primary instead.
        if !DisplayLists::replayable(list) || self.state.clips() || self.state.shading.is_active() {
            return Ok(None);
        }
        let flat = self.state.shade_model == crate::gpu::state::ShadeModel::Flat;
        let features = *pass.renderer().device().features();
        let mut draws = Vec::new();
        for op in list.ops() {
            if let ListOp::Draw {
                primitive,
                first,
                count,
            } = *op
            {
                let plan = pass.plan_for(primitive, &self.state)?;
                let native = plan.is_some_and(|p| p.path == super::raster::GeometryPath::Native);
                let direct = primitive.draws_all_natively(count as usize)
                    || QuadPatterns::range(primitive, count as usize, flat).is_some()
                    || super::assemble::is_identity(
                        &crate::geometry::primitive::to_native(primitive, count as usize, flat)
                            .indices,
                    );
                let fans = features.triangle_fans
                    || !matches!(primitive, Primitive::TriangleFan | Primitive::Polygon);
                if !(native && direct && fans) {
                    return Ok(None);
                }
                draws.push((primitive, first, count));
            }
        }
        Ok(Some(draws.into()))
    }

    /// While compiling, a list call is recorded, not executed (GL_COMPILE).
    fn record_call_if_compiling(&mut self, name: u32) -> bool {
        match &mut self.compiling {
            Some(list) => {
                list.ops.push(ListOp::Call(name));
                true
            }
            None => false,
        }
    }

    /// glCallLists(names): each list in turn (GL's list base is added by the caller).
    pub fn call_lists(
        &mut self,
        pass: &mut Pass<'_>,
        lists: &DisplayLists,
        names: &[u32],
    ) -> Result<()> {
        for &name in names {
            self.call_list(pass, lists, name)?;
        }
        Ok(())
    }

    /// A call to list `name` recorded into the list being compiled (no pass needed).
    pub fn record_call_list(&mut self, name: u32) -> Result<()> {
        let list = self
            .compiling
            .as_mut()
            .ok_or_else(|| Error::Usage("record_call_list outside new_list … end_list".into()))?;
        list.ops.push(ListOp::Call(name));
        Ok(())
    }

    fn run_list(
        &mut self,
        pass: &mut Pass<'_>,
        lists: &DisplayLists,
        name: u32,
        depth: usize,
    ) -> Result<()> {
        if depth > MAX_NESTING {
            return Err(Error::Usage(format!(
                "display lists nest deeper than {MAX_NESTING} (GL_MAX_LIST_NESTING)"
            )));
        }
        let Some(list) = lists.get(name) else {
            return Ok(());
        };
        for op in list.ops() {
            match op {
                ListOp::Draw {
                    primitive,
                    first,
                    count,
                } => {
                    let Some(vertices) = &list.vertices else {
                        continue;
                    };
                    let draw = BufferDraw {
                        primitive: *primitive,
                        vertices,
                        source: BufferSource::Arrays {
                            first: *first,
                            count: *count,
                        },
                        modelview: self.modelview.top(),
                        projection: self.projection.top(),
                        state: &self.state,
                    };
                    pass.draw_buffers_with_flags(&draw, list.edge_flags.as_deref())?;
                }
                ListOp::Matrix(mode, op) => {
                    let stack = match mode {
                        MatrixMode::Modelview => &mut self.modelview,
                        MatrixMode::Projection => &mut self.projection,
                    };
                    apply_matrix_op(stack, *op)?;
                }
                ListOp::State(patch) => patch.apply(&mut self.state),
                ListOp::Color(c) => self.color = *c,
                ListOp::Call(inner) => self.run_list(pass, lists, *inner, depth + 1)?,
            }
        }
        Ok(())
    }

    fn matrix_op(&mut self, op: MatrixOp) -> Result<()> {
        let mode = self.matrix_mode;
        if let Some(list) = &mut self.compiling {
            list.ops.push(ListOp::Matrix(mode, op));
            return Ok(());
        }
        apply_matrix_op(self.matrix(), op)
    }

    /// glPushMatrix on the current stack (recorded while compiling).
    pub fn push_matrix(&mut self) -> Result<()> {
        self.matrix_op(MatrixOp::Push)
    }

    /// glPopMatrix.
    pub fn pop_matrix(&mut self) -> Result<()> {
        self.matrix_op(MatrixOp::Pop)
    }

    /// glLoadIdentity.
    pub fn load_identity(&mut self) -> Result<()> {
        self.matrix_op(MatrixOp::Load(Mat4::IDENTITY))
    }

    /// glLoadMatrix.
    pub fn load_matrix(&mut self, m: Mat4) -> Result<()> {
        self.matrix_op(MatrixOp::Load(m))
    }

    /// glMultMatrix.
    pub fn mult_matrix(&mut self, m: Mat4) -> Result<()> {
        self.matrix_op(MatrixOp::Mult(m))
    }

    /// glTranslatef.
    pub fn translate(&mut self, x: f32, y: f32, z: f32) -> Result<()> {
        self.mult_matrix(Mat4::from_translation(glam::Vec3::new(x, y, z)))
    }

    /// glRotatef(degrees, axis); a zero axis changes nothing.
    pub fn rotate(&mut self, degrees: f32, x: f32, y: f32, z: f32) -> Result<()> {
        match crate::math::stack::gl_rotation(degrees, x, y, z) {
            Some(m) => self.mult_matrix(m),
            None => Ok(()),
        }
    }

    /// glScalef.
    pub fn scale(&mut self, x: f32, y: f32, z: f32) -> Result<()> {
        self.mult_matrix(Mat4::from_scale(glam::Vec3::new(x, y, z)))
    }

    /// State changes (glEnable, glDepthFunc, …), recorded while compiling.
    pub fn patch_state(&mut self, patch: StatePatch) {
        match &mut self.compiling {
            Some(list) => list.ops.push(ListOp::State(Box::new(patch))),
            None => patch.apply(&mut self.state),
        }
    }

    fn no_open_begin(&self, call: &str) -> Result<()> {
        match &self.immediate {
            Some(open) => Err(Error::Usage(format!(
                "{call} inside begin({}) … end",
                open.primitive.gl_name()
            ))),
            None => Ok(()),
        }
    }

    /// glDrawArrays(primitive, first, count) from `arrays`, read now.
    pub fn draw_arrays(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        first: usize,
        count: usize,
    ) -> Result<()> {
        self.no_open_begin("draw_arrays")?;
        let vertices = arrays.gather(first, count, self.color)?;
        let flags = edge_flag_range(arrays.edge_flags, first, count)?;
        pass.draw(&self.draw_of(primitive, &vertices, flags))
    }

    /// glDrawElements(primitive, elements) from `arrays`: only the referenced vertices are
    /// read.
    pub fn draw_elements(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        elements: Elements<'_>,
    ) -> Result<()> {
        self.draw_elements_in(pass, primitive, arrays, None, elements)
    }

    /// glDrawRangeElements(primitive, start, end, elements): every element must lie in
    /// `start..=end`, the vertices read.
    pub fn draw_range_elements(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        start: u32,
        end: u32,
        elements: Elements<'_>,
    ) -> Result<()> {
        self.draw_elements_in(pass, primitive, arrays, Some((start, end)), elements)
    }

    fn draw_elements_in(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        range: Option<(u32, u32)>,
        elements: Elements<'_>,
    ) -> Result<()> {
        self.no_open_begin("draw_elements")?;
        if elements.is_empty() {
            return Ok(());
        }
        let (lo, hi) = match range {
            Some((start, end)) if start <= end => (start, end),
            Some((start, end)) => {
                return Err(Error::OutOfRange {
                    what: "draw_range_elements range".into(),
                    value: format!("{start}..={end}"),
                    expected: "start <= end".into(),
                })
            }
            None => {
                let values = (0..elements.len()).map(|i| elements.get(i));
                (values.clone().min().unwrap_or(0), values.max().unwrap_or(0))
            }
        };
        // Read only [lo, hi], then index it from 0 (what glDrawRangeElements lets a driver do).
        let vertices = arrays.gather(lo as usize, (hi - lo) as usize + 1, self.color)?;
        let flags = edge_flag_range(arrays.edge_flags, lo as usize, (hi - lo) as usize + 1)?;
        let rebased = IndexData::rebased(elements, lo)?;
        let draw = self.draw_of(primitive, &vertices, flags);
        pass.draw_range_elements(&draw, 0, hi - lo, rebased.as_elements())
    }

    /// glMultiDrawArrays(primitive, firsts, counts).
    pub fn multi_draw_arrays(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        ranges: &[(u32, u32)],
    ) -> Result<()> {
        self.no_open_begin("multi_draw_arrays")?;
        let end = ranges
            .iter()
            .map(|&(first, count)| first as usize + count as usize)
            .max()
            .unwrap_or(0);
        let vertices = arrays.gather(0, end, self.color)?;
        let flags = edge_flag_range(arrays.edge_flags, 0, end)?;
        let subs: Vec<SubDraw> = ranges
            .iter()
            .map(|&(first, count)| SubDraw::Range { first, count })
            .collect();
        pass.multi_draw(&self.draw_of(primitive, &vertices, flags), &subs)
    }

    /// glMultiDrawElements(primitive, element lists).
    pub fn multi_draw_elements(
        &mut self,
        pass: &mut Pass<'_>,
        primitive: Primitive,
        arrays: &VertexArrays<'_>,
        lists: &[Elements<'_>],
    ) -> Result<()> {
        self.no_open_begin("multi_draw_elements")?;
        let end = lists
            .iter()
            .flat_map(|e| (0..e.len()).map(|i| e.get(i) as usize + 1))
            .max()
            .unwrap_or(0);
        let vertices = arrays.gather(0, end, self.color)?;
        let flags = edge_flag_range(arrays.edge_flags, 0, end)?;
        let subs: Vec<SubDraw> = lists.iter().map(|&e| SubDraw::Elements(e)).collect();
        pass.multi_draw(&self.draw_of(primitive, &vertices, flags), &subs)
    }

    /// The current modelview-projection, for callers that draw through [`Pass`] directly.
    pub fn matrices(&self) -> (Mat4, Mat4) {
        (self.modelview.top(), self.projection.top())
    }
}

fn apply_matrix_op(stack: &mut MatrixStack, op: MatrixOp) -> Result<()> {
    match op {
        MatrixOp::Push => stack.push().map_err(|e| Error::Usage(e.to_string())),
        MatrixOp::Pop => stack.pop().map_err(|e| Error::Usage(e.to_string())),
        MatrixOp::Load(m) => {
            stack.load(m);
            Ok(())
        }
        MatrixOp::Mult(m) => {
            stack.mult(m);
            Ok(())
        }
    }
}

fn edge_flag_range(flags: Option<&[bool]>, first: usize, count: usize) -> Result<Option<&[bool]>> {
    match flags {
        None => Ok(None),
        Some(flags) if flags.len() >= first + count => Ok(Some(&flags[first..first + count])),
        Some(flags) => Err(Error::OutOfRange {
            what: "edge flag array".into(),
            value: format!("{} elements", flags.len()),
            expected: format!("at least {}", first + count),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_layouts_match_gl() {
        // GL_C4UB_V3F: 4 colour bytes then 3 floats, stride 16.
        let mut bytes = vec![255u8, 0, 51, 255];
        for f in [1.0f32, 2.0, 3.0] {
            bytes.extend(f.to_le_bytes());
        }
        let arrays = VertexArrays::interleaved(InterleavedFormat::C4ubV3f, 0, &bytes);
        let v = arrays.gather(0, 1, [0.0; 4]).expect("one vertex");
        assert_eq!(v[0].position, [1.0, 2.0, 3.0]);
        assert_eq!(v[0].color, [1.0, 0.0, 0.2, 1.0]);
        // GL_T2F_C4F_N3F_V3F: 2 + 4 + 3 + 3 floats = 48 bytes, vertex at 36.
        let floats: Vec<f32> = (0..12).map(|i| i as f32).collect();
        let arrays = VertexArrays::interleaved(
            InterleavedFormat::T2fC4fN3fV3f,
            0,
            bytemuck::cast_slice(&floats),
        );
        let v = arrays.gather(0, 1, [0.0; 4]).expect("one vertex");
        assert_eq!(v[0].position, [9.0, 10.0, 11.0]);
        assert_eq!(v[0].color, [2.0, 3.0, 4.0, 5.0]);
        assert_eq!(arrays.position.map(|p| p.stride), Some(48));
    }

    #[test]
    fn missing_colour_array_uses_the_current_colour_and_short_arrays_are_errors() {
        let positions = [0.0f32, 0.0, 1.0, 0.0];
        let arrays = VertexArrays {
            position: Some(ClientArray::f32(&positions, 2)),
            ..Default::default()
        };
        let v = arrays
            .gather(0, 2, [0.5, 0.5, 0.5, 1.0])
            .expect("two vertices");
        assert_eq!(v[1].color, [0.5, 0.5, 0.5, 1.0]);
        let err = arrays.gather(1, 2, [1.0; 4]).expect_err("only 2 positions");
        assert!(err.to_string().contains("at least 3"), "{err}");
    }

    #[test]
    fn begin_end_misuse_is_reported() {
        let mut gl = GlContext::new();
        gl.begin(Primitive::Lines).expect("first begin");
        assert!(gl.begin(Primitive::Points).is_err());
        let mut gl = GlContext::new();
        gl.vertex2(0.0, 0.0);
        assert!(gl.take_error().is_err());
    }
}
