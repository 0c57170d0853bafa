//! GL's client-side state machine on top of [`Pass`]: the current state, the matrix stacks,
//! the current vertex attributes, immediate mode (glBegin/glVertex/glEnd, SPEC D1) and vertex
//! arrays from client memory (glVertexPointer … glInterleavedArrays, glDrawArrays,
//! glDrawElements, glDrawRangeElements, glMultiDrawArrays/Elements; D3, D4).
//!
//! Immediate mode is the deliberately slow path, done as a driver does it: every glVertex
//! call appends the current attributes to a CPU batch, and glEnd streams the batch into
//! host-visible memory (the renderer's stream arena, which moves to a new chunk when one is
//! full) and records one draw. Client arrays are read at draw time, so changing them between
//! frames changes the picture. Every vertex carries GL's current (or array-given) colour,
//! normal, fog coordinate and texture coordinates in [`Vertex`]; the lighting and fog calls
//! (glLight, glMaterial, glFog, …) live in `gl/lighting.rs`, the client arrays in
//! `gl/arrays.rs`.

mod arrays;
mod lighting;
mod vertex_materials;

pub use arrays::{ClientArray, ComponentType, InterleavedFormat, VertexArrays};
pub use lighting::Capability;

use glam::Mat4;

use super::assemble::{Elements, IndexData};
use std::sync::Arc;

use super::display_list::{
    CurrentAttribute, DisplayLists, ListMode, ListOp, MatrixOp, Recording, VertexMaterialCalls,
    MAX_NESTING,
};
use super::list_secondary::{state_key, Replay};
use super::pass::{BufferDraw, BufferSource, Draw, Pass, SubDraw};
use super::quad_pattern::QuadPatterns;
use super::raster::RasterState;
use super::raster::StatePatch;
use super::renderer::Renderer;
use super::shading::{ColorMaterial, ShadingOp};
use crate::geometry::Primitive;
use crate::gpu::vertex::{Vertex, MAX_TEXTURE_UNITS};
use crate::gpu::{Error, Result};
use crate::math::stack::{MatrixStack, MODELVIEW_DEPTH, PROJECTION_DEPTH};
use vertex_materials::{slot_materials, BatchMaterials, MaterialPiece};

/// Which matrix stack matrix calls change (GL: glMatrixMode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MatrixMode {
    /// GL_MODELVIEW.
    #[default]
    Modelview,
    /// GL_PROJECTION.
    Projection,
}

#[derive(Clone, Debug)]
struct Immediate {
    primitive: Primitive,
    vertices: Vec<Vertex>,
    edge_flags: Vec<bool>,
    /// glMaterial calls between begin and end that change lit vertices (see
    /// [`GlContext::material`]).
    materials: BatchMaterials,
    /// The current attributes at glBegin: what a compiled batch compares against to record
    /// the attributes it leaves behind.
    current_at_begin: Vertex,
}

impl Immediate {
    /// The batch's draws.
    fn pieces(&self) -> Vec<MaterialPiece> {
        self.materials.pieces(self.primitive, self.vertices.len())
    }

    /// Under the phong shade model with lighting, a material change inside a primitive is
    /// an error: per-fragment lighting lights a primitive with one material.
    fn check_phong(&self, state: &RasterState) -> Result<()> {
        let mixes = (self.materials).mixes_within_primitives(self.primitive, self.vertices.len());
        if mixes && lights_per_fragment(state) {
            return Err(Error::Usage(format!(
                "material inside begin({}) … end changes the material inside a primitive, and \
                 shade_model phong lights each primitive with one material (per fragment; GL's \
                 per-vertex lighting is smooth or flat): change it between whole primitives",
                self.primitive.gl_name()
            )));
        }
        Ok(())
    }
}

/// Whether draws under `state` light per fragment (the phong shade model), which lights a
/// primitive with one material.
fn lights_per_fragment(state: &RasterState) -> bool {
    state.shading.lighting && state.shade_model == crate::gpu::state::ShadeModel::Phong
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
    /// GL's current colour, normal, fog coordinate and texture coordinates (the position and
    /// flags are unused): what glVertex copies into each vertex.
    current: Vertex,
    /// glColorMaterial's faces and mode, kept while GL_COLOR_MATERIAL is disabled.
    color_material_mode: ColorMaterial,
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
    /// GL's initial state: identity matrices, white current colour, normal (0, 0, 1), fog
    /// coordinate 0, texture coordinates (0, 0, 0, 1), GL_FRONT_AND_BACK /
    /// GL_AMBIENT_AND_DIFFUSE colour material (disabled).
    pub fn new() -> Self {
        Self {
            state: RasterState::default(),
            modelview: MatrixStack::new(MODELVIEW_DEPTH),
            projection: MatrixStack::new(PROJECTION_DEPTH),
            matrix_mode: MatrixMode::Modelview,
            current: Vertex::default(),
            color_material_mode: ColorMaterial {
                faces: super::shading::Faces::FrontAndBack,
                mode: super::shading::ColorMaterialMode::AmbientAndDiffuse,
            },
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

    /// Sets a current attribute; while compiling outside begin/end it is also recorded as
    /// state the list leaves behind (inside begin/end the batch records it, see
    /// [`GlContext::end_recorded`]).
    fn set_current(&mut self, attribute: CurrentAttribute) {
        self.apply_current(attribute);
        if let Some(list) = &mut self.compiling {
            let batch = self.immediate.as_ref().map_or(0, |b| b.vertices.len());
            list.inheritance.set(attribute, list.vertices.len() + batch);
            if self.immediate.is_none() {
                list.ops.push(ListOp::Current(attribute));
            }
        }
    }

    fn apply_current(&mut self, attribute: CurrentAttribute) {
        attribute.write(&mut self.current);
    }

    /// glColor4f.
    pub fn color4(&mut self, r: f32, g: f32, b: f32, a: f32) {
        self.set_current(CurrentAttribute::Color([r, g, b, a]));
    }

    /// glColor3f (alpha 1).
    pub fn color3(&mut self, r: f32, g: f32, b: f32) {
        self.color4(r, g, b, 1.0);
    }

    /// The current colour.
    pub fn current_color(&self) -> [f32; 4] {
        self.current.color
    }

    /// glNormal3f: the normal of the following vertices, and of every vertex of a draw
    /// without a normal array. GL does not normalize it (GL_NORMALIZE does, in eye space).
    pub fn normal3(&mut self, x: f32, y: f32, z: f32) {
        self.set_current(CurrentAttribute::Normal([x, y, z]));
    }

    /// The current normal.
    pub fn current_normal(&self) -> [f32; 3] {
        self.current.normal
    }

    /// glFogCoordf: the fog coordinate of the following vertices (read when fog takes its
    /// distance from it, GL_FOG_COORD_SRC = GL_FOG_COORD).
    pub fn fog_coord(&mut self, coord: f32) {
        self.set_current(CurrentAttribute::FogCoord(coord));
    }

    /// The current fog coordinate.
    pub fn current_fog_coord(&self) -> f32 {
        self.current.fog_coord
    }

    /// glTexCoord2f: unit 0's (s, t, 0, 1).
    pub fn tex_coord2(&mut self, s: f32, t: f32) {
        self.tex_coord4(s, t, 0.0, 1.0);
    }

    /// glTexCoord4f: unit 0's (s, t, r, q).
    pub fn tex_coord4(&mut self, s: f32, t: f32, r: f32, q: f32) {
        self.set_current(CurrentAttribute::TexCoord(0, [s, t, r, q]));
    }

    /// glMultiTexCoord4f(GL_TEXTUREi, s, t, r, q); a unit at or beyond
    /// [`MAX_TEXTURE_UNITS`] is an error (GL_INVALID_ENUM).
    pub fn multi_tex_coord4(&mut self, unit: usize, s: f32, t: f32, r: f32, q: f32) -> Result<()> {
        if unit >= MAX_TEXTURE_UNITS {
            return Err(Error::OutOfRange {
                what: "multi_tex_coord4 texture unit".into(),
                value: unit.to_string(),
                expected: format!("0..{MAX_TEXTURE_UNITS} (GL_MAX_TEXTURE_UNITS)"),
            });
        }
        self.set_current(CurrentAttribute::TexCoord(unit, [s, t, r, q]));
        Ok(())
    }

    /// The current texture coordinates of `unit` (`None` beyond [`MAX_TEXTURE_UNITS`]).
    pub fn current_tex_coord(&self, unit: usize) -> Option<[f32; 4]> {
        self.current.tex_coords.get(unit).copied()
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
            edge_flags: Vec::new(),
            materials: BatchMaterials::default(),
            current_at_begin: self.current,
        });
        Ok(())
    }

    /// glVertex3f: a vertex with the current attributes. Outside begin/end GL's result is
    /// undefined; here the call is remembered and reported by the next `end`.
    pub fn vertex3(&mut self, x: f32, y: f32, z: f32) {
        match &mut self.immediate {
            Some(batch) => {
                batch.vertices.push(Vertex {
                    position: [x, y, z],
                    ..self.current
                });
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
        let pieces = batch.pieces();
        let flags = batch
            .edge_flags
            .contains(&false)
            .then_some(batch.edge_flags.as_slice());
        let modelview = self.modelview.top();
        let mut result = batch.check_phong(&self.state);
        // The material versions applied to the state so far.
        let mut applied = 0;
        let mut advance_to = |gl: &mut Self, version: usize| {
            while applied < version {
                applied += 1;
                for &op in batch.materials.calls_of(applied) {
                    gl.state.shading.apply(op, modelview);
                }
            }
        };
        for piece in &pieces {
            advance_to(self, piece.first_version);
            if result.is_ok() && !piece.vertices.is_empty() {
                let calls = batch
                    .materials
                    .slot_calls(piece.first_version, piece.versions);
                let slots = slot_materials(&self.state.shading, calls);
                let piece_flags = flags.map(|f| &f[piece.vertices.clone()]);
                let vertices = batch.materials.stamped(&batch.vertices, piece);
                let draw = self.draw_of(batch.primitive, &vertices, piece_flags);
                result = pass.with_vertex_materials(&slots, |pass| pass.draw(&draw));
            }
        }
        // The calls change the state even when a draw failed, as in GL.
        advance_to(self, batch.materials.version_count());
        result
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
        let pieces = batch.pieces();
        let mixes_within_primitives = batch
            .materials
            .mixes_within_primitives(batch.primitive, batch.vertices.len());
        // The material versions recorded as state changes so far.
        let mut recorded = 0;
        let mut advance_to = |ops: &mut Vec<ListOp>, version: usize| {
            while recorded < version {
                recorded += 1;
                ops.extend(
                    batch
                        .materials
                        .calls_of(recorded)
                        .iter()
                        .map(|&op| ListOp::Shading(op)),
                );
            }
        };
        for piece in &pieces {
            advance_to(&mut list.ops, piece.first_version);
            if piece.vertices.is_empty() {
                continue;
            }
            if piece.versions > 1 {
                list.ops
                    .push(ListOp::VertexMaterials(Box::new(VertexMaterialCalls {
                        slots: (batch.materials)
                            .slot_calls(piece.first_version, piece.versions)
                            .map(<[ShadingOp]>::to_vec)
                            .collect(),
                        mixes_within_primitives,
                    })));
            }
            // Each piece's own copy: pieces of a strip share vertices with different slots.
            list.ops.push(ListOp::Draw {
                primitive: batch.primitive,
                first: list.vertices.len() as u32,
                count: piece.vertices.len() as u32,
            });
            (list.vertices).extend_from_slice(&batch.materials.stamped(&batch.vertices, piece));
            (list.edge_flags).extend_from_slice(&batch.edge_flags[piece.vertices.clone()]);
        }
        advance_to(&mut list.ops, batch.materials.version_count());
        // The attributes set between begin and end are current after the list, as in GL.
        let changed = CurrentAttribute::changed(&batch.current_at_begin, &self.current);
        list.ops.extend(changed.into_iter().map(ListOp::Current));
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
            current_before: self.current,
            inheritance: super::display_list::Inheritance::new(self.current),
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
        // GL_COMPILE does not execute glColor, glNormal, …: the current attributes are what
        // they were before.
        self.current = recording.current_before;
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
        // A secondary binds the list's buffer as it is, so calls whose vertices inherit other
        // attributes than the buffer holds are replayed into the primary too.
        let inherits = lists
            .get(name)
            .is_some_and(|list| list.inheritance.differs(&self.current));
        let (Some(draws), false) = (draws, inherits) else {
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
        pass.execute_secondary(secondary)?;
        // The secondary holds the draws; the attributes the list leaves behind (its only
        // other operations, see `DisplayLists::replayable`) are set here, as glCallList does.
        if let Some(list) = lists.get(name) {
            for op in list.ops() {
                if let ListOp::Current(attribute) = op {
                    self.apply_current(*attribute);
                }
            }
        }
        Ok(())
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
        // Secondaries read the default blocks (no lights, fog, clip planes in call-time
        // object space, alpha reference): calls needing their own replay into the primary.
        if !DisplayLists::replayable(list) || self.state.needs_own_draw_block() {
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
        // The material slots of the next draw (ListOp::VertexMaterials).
        let mut slots = Vec::new();
        for op in list.ops() {
            match op {
                ListOp::VertexMaterials(calls) => {
                    if calls.mixes_within_primitives && lights_per_fragment(&self.state) {
                        return Err(Error::Usage(format!(
                            "display list {name} changes the material inside a primitive \
                             (glMaterial between glBegin and glEnd), and shade_model phong \
                             lights each primitive with one material: call it under smooth or \
                             flat shading"
                        )));
                    }
                    let versions = calls.slots.iter().map(Vec::as_slice);
                    slots = slot_materials(&self.state.shading, versions);
                }
                &ListOp::Draw {
                    primitive,
                    first,
                    count,
                } => {
                    let slots = std::mem::take(&mut slots);
                    pass.with_vertex_materials(&slots, |pass| {
                        self.replay_draw(pass, list, primitive, first, count)
                    })?;
                }
                ListOp::Matrix(mode, op) => {
                    let stack = match mode {
                        MatrixMode::Modelview => &mut self.modelview,
                        MatrixMode::Projection => &mut self.projection,
                    };
                    apply_matrix_op(stack, *op)?;
                }
                ListOp::State(patch) => patch.apply(&mut self.state),
                ListOp::Shading(op) => self.state.shading.apply(*op, self.modelview.top()),
                ListOp::ColorMaterial(call) => self.apply_color_material(*call),
                ListOp::Current(attribute) => self.apply_current(*attribute),
                ListOp::Call(inner) => self.run_list(pass, lists, *inner, depth + 1)?,
            }
        }
        Ok(())
    }

    /// One glBegin … glEnd of a list: from its vertex buffer, or streamed where the list
    /// inherits attributes it did not set from the context.
    fn replay_draw(
        &self,
        pass: &mut Pass<'_>,
        list: &super::display_list::DisplayList,
        primitive: Primitive,
        first: u32,
        count: u32,
    ) -> Result<()> {
        let Some(vertices) = &list.vertices else {
            return Ok(());
        };
        let patched = list
            .inheritance
            .patched(vertices.contents(), first, count, &self.current);
        if let Some(patched) = patched {
            let range = first as usize..(first + count) as usize;
            let flags = list.edge_flags.as_ref().and_then(|f| f.get(range));
            return pass.draw(&self.draw_of(primitive, &patched, flags));
        }
        let draw = BufferDraw {
            primitive,
            vertices,
            source: BufferSource::Arrays { first, count },
            modelview: self.modelview.top(),
            projection: self.projection.top(),
            state: &self.state,
        };
        pass.draw_buffers_with_flags(&draw, list.edge_flags.as_deref())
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

    /// glAlphaFunc(func, reference): the reference is clamped to [0, 1] as GL clamps it; NaN
    /// is an error. Recorded while compiling; GL_ALPHA_TEST itself is enabled through
    /// [`StatePatch::alpha_test`], as the other capabilities of [`RasterState`].
    pub fn alpha_func(
        &mut self,
        func: crate::gpu::state::CompareFunc,
        reference: f32,
    ) -> Result<()> {
        self.no_open_begin("alpha_func")?;
        let alpha = super::raster::AlphaFunc::clamped(func, reference).ok_or_else(|| {
            Error::OutOfRange {
                what: "alpha_func reference".into(),
                value: reference.to_string(),
                expected: "a number (GL clamps it to [0, 1])".into(),
            }
        })?;
        self.patch_state(StatePatch {
            alpha_func: Some(alpha),
            ..StatePatch::default()
        });
        Ok(())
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
        let vertices = arrays.gather(first, count, &self.current)?;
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
        let vertices = arrays.gather(lo as usize, (hi - lo) as usize + 1, &self.current)?;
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
        let vertices = arrays.gather(0, end, &self.current)?;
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
        let vertices = arrays.gather(0, end, &self.current)?;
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
    fn immediate_vertices_carry_the_current_attributes() {
        let mut gl = GlContext::new();
        gl.begin(Primitive::Lines).expect("begin");
        gl.vertex2(0.0, 0.0);
        gl.normal3(0.0, 1.0, 0.0);
        gl.fog_coord(2.5);
        gl.tex_coord2(0.25, 0.75);
        gl.multi_tex_coord4(1, 1.0, 2.0, 3.0, 4.0).expect("unit 1");
        gl.color3(1.0, 0.0, 0.0);
        gl.vertex2(1.0, 0.0);
        let vertices = &gl.immediate.as_ref().expect("open batch").vertices;
        // GL's initial attributes, then the ones set before the second vertex.
        assert_eq!(vertices[0], Vertex::default());
        assert_eq!(
            vertices[1],
            Vertex {
                position: [1.0, 0.0, 0.0],
                color: [1.0, 0.0, 0.0, 1.0],
                flags: 0,
                normal: [0.0, 1.0, 0.0],
                fog_coord: 2.5,
                tex_coords: [[0.25, 0.75, 0.0, 1.0], [1.0, 2.0, 3.0, 4.0]],
            }
        );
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
