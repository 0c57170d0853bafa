//! `ashlar bench`: the same scene, a grid of N unlit coloured tori, through every data path
//! of SPEC D1–D5, with CPU recording time, submit+wait time and GPU time (timestamps) per
//! frame, summarised as median/min/max per (strategy, object count), each strategy's final
//! image checked against the static-VBO baseline of the same run.
//!
//! Besides the data paths the sweep covers submission variants ([`Variant`]): how command
//! buffers are recycled, recording on 1..T threads into secondaries, and frames in flight.

pub mod lighting;
pub mod plot;
pub mod scene;
pub mod techniques;

use std::time::{Duration, Instant};

use glam::{Mat4, Vec3};
use serde::Serialize;

use crate::geometry::Primitive;
use crate::gpu::query::QueryKind;
use crate::gpu::CommandRecycle;
use crate::render::{
    BufferDraw, BufferKind, BufferSource, Clear, ClientArray, DisplayLists, Elements, GlContext,
    ListMode, ParallelRecorder, RasterState, Renderer, UsageHint, VertexArrays,
    MAX_RECORDING_THREADS,
};

/// A data path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// glBegin/glVertex/glEnd per strip.
    Immediate,
    /// glDrawArrays per strip from client arrays.
    VertexArrays,
    /// One glMultiDrawElements per torus (u16 quad-strip index lists) from client arrays.
    IndexedArrays,
    /// Vertex buffer object, GL_STATIC_DRAW, one draw per strip.
    VboStatic,
    /// GL_DYNAMIC_DRAW, rewritten every frame.
    VboDynamic,
    /// GL_STREAM_DRAW, rewritten every frame.
    VboStream,
    /// A display list per torus, replayed into the frame's command buffer.
    ListPrimary,
    /// A display list per torus, executed from pre-recorded secondary command buffers.
    ListSecondary,
}

impl Strategy {
    /// Every strategy, baseline first.
    pub const ALL: [Strategy; 8] = [
        Strategy::VboStatic,
        Strategy::Immediate,
        Strategy::VertexArrays,
        Strategy::IndexedArrays,
        Strategy::VboDynamic,
        Strategy::VboStream,
        Strategy::ListPrimary,
        Strategy::ListSecondary,
    ];

    /// The name used in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Immediate => "immediate",
            Strategy::VertexArrays => "vertex_arrays",
            Strategy::IndexedArrays => "indexed_arrays",
            Strategy::VboStatic => "vbo_static",
            Strategy::VboDynamic => "vbo_dynamic",
            Strategy::VboStream => "vbo_stream",
            Strategy::ListPrimary => "list_primary",
            Strategy::ListSecondary => "list_secondary",
        }
    }

    /// Whether its draws can be recorded on several threads: only buffer objects are drawn
    /// without streaming data through the primary's arena.
    pub fn records_on_threads(self) -> bool {
        matches!(
            self,
            Strategy::VboStatic | Strategy::VboDynamic | Strategy::VboStream
        )
    }
}

/// How frames are recorded and submitted, orthogonal to the data path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct Variant {
    /// How completed command buffers are recycled.
    pub recycle: CommandRecycle,
    /// 0: draws recorded inline into the frame's primary command buffer; T ≥ 1: recorded on
    /// T threads into secondaries (buffer-object strategies only).
    pub threads: usize,
    /// Frames in flight: after submitting frame N the CPU waits only for frame N − k + 1
    /// before recording the next (1 = wait for every frame).
    pub frames_in_flight: usize,
}

impl Variant {
    /// Short label, e.g. `reset-pool t2 f3`.
    pub fn label(&self) -> String {
        format!(
            "{} t{} f{}",
            self.recycle.name(),
            self.threads,
            self.frames_in_flight
        )
    }
}

/// What to run.
#[derive(Clone, Debug, Serialize)]
pub struct BenchOptions {
    /// Object (torus) counts swept.
    pub objects: Vec<usize>,
    /// Torus tube segments.
    pub sides: usize,
    /// Torus ring segments (one quad strip each).
    pub rings: usize,
    /// Measured frames per cell.
    pub frames: usize,
    /// Unmeasured frames first.
    pub warmup: usize,
    /// Strategies, in order.
    pub strategies: Vec<Strategy>,
    /// Target size.
    pub width: u32,
    /// Target size.
    pub height: u32,
    /// Submit every object in its own render pass and submission instead of one per frame.
    pub submit_per_object: bool,
    /// Command-buffer recycling modes swept.
    pub recycle: Vec<CommandRecycle>,
    /// Recording thread counts swept (0 = inline, see [`Variant::threads`]).
    pub threads: Vec<usize>,
    /// Frames-in-flight counts swept (1..=8).
    pub frames_in_flight: Vec<usize>,
    /// Show a progress bar.
    #[serde(skip)]
    pub progress: bool,
}

impl BenchOptions {
    /// The full sweep of the issue: 1, 100, 1 000, 10 000 tori.
    pub fn full() -> Self {
        Self {
            objects: vec![1, 100, 1000, 10_000],
            sides: 12,
            rings: 16,
            frames: 10,
            warmup: 3,
            strategies: Strategy::ALL.to_vec(),
            width: 256,
            height: 256,
            frames_in_flight: vec![1],
            recycle: vec![CommandRecycle::ResetBuffer],
            threads: vec![0],
            submit_per_object: false,
            progress: true,
        }
    }

    /// `--quick`: under a minute on a 2-core lavapipe machine.
    pub fn quick() -> Self {
        Self {
            objects: vec![1, 100, 1000],
            sides: 8,
            rings: 6,
            frames: 5,
            warmup: 2,
            width: 128,
            height: 128,
            ..Self::full()
        }
    }

    /// Triangles per torus.
    pub fn triangles_per_object(&self) -> usize {
        2 * self.sides * self.rings
    }

    /// The strategies with cells in `variant`: all of them inline, those that can record on
    /// threads in thread-recorded variants.
    pub fn strategies_for<'s>(
        &'s self,
        variant: &'s Variant,
    ) -> impl Iterator<Item = Strategy> + 's {
        self.strategies
            .iter()
            .copied()
            .filter(move |s| variant.threads == 0 || s.records_on_threads())
    }

    /// Every submission variant of the sweep: recycle × threads × frames in flight, in the
    /// order given (the first is the baseline's).
    pub fn variants(&self) -> Vec<Variant> {
        let mut out = Vec::new();
        for &recycle in &self.recycle {
            for &threads in &self.threads {
                for &frames_in_flight in &self.frames_in_flight {
                    out.push(Variant {
                        recycle,
                        threads,
                        frames_in_flight,
                    });
                }
            }
        }
        out
    }

    /// Checks the ranges the sweep relies on.
    pub fn check(&self) -> Result<(), crate::gpu::Error> {
        let range = |what: &str, value: String, expected: &str| crate::gpu::Error::OutOfRange {
            what: format!("bench {what}"),
            value,
            expected: expected.into(),
        };
        for (what, empty) in [
            ("objects", self.objects.is_empty()),
            ("strategies", self.strategies.is_empty()),
            ("recycle", self.recycle.is_empty()),
            ("threads", self.threads.is_empty()),
            ("frames_in_flight", self.frames_in_flight.is_empty()),
        ] {
            if empty {
                return Err(range(what, "an empty list".into(), "at least one value"));
            }
        }
        if let Some(&f) = self.frames_in_flight.iter().find(|f| !(1..=8).contains(*f)) {
            return Err(range("frames_in_flight", f.to_string(), "1..=8"));
        }
        if let Some(&t) = self.threads.iter().find(|&&t| t > MAX_RECORDING_THREADS) {
            return Err(range(
                "threads",
                t.to_string(),
                &format!("0..={MAX_RECORDING_THREADS}"),
            ));
        }
        if self.frames == 0 {
            return Err(range("frames", "0".into(), "at least 1"));
        }
        if self.sides < 3 || self.rings < 3 {
            return Err(range(
                "torus segments",
                format!("sides {}, rings {}", self.sides, self.rings),
                "at least 3 each",
            ));
        }
        Ok(())
    }
}

/// Median, minimum and maximum of a measurement, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    /// Median.
    pub median_ms: f64,
    /// Minimum.
    pub min_ms: f64,
    /// Maximum.
    pub max_ms: f64,
}

impl Stats {
    fn of(samples: &[f64]) -> Self {
        let mut v = samples.to_vec();
        v.sort_by(|a, b| a.total_cmp(b));
        if v.is_empty() {
            return Self::default();
        }
        let mid = v.len() / 2;
        let median = if v.len().is_multiple_of(2) {
            (v[mid - 1] + v[mid]) / 2.0
        } else {
            v[mid]
        };
        Self {
            median_ms: median,
            min_ms: v[0],
            max_ms: v[v.len() - 1],
        }
    }
}

/// Least-squares slope of y over x (0 with fewer than two distinct x).
pub(crate) fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if points.len() < 2 {
        return 0.0;
    }
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    if sxx == 0.0 {
        return 0.0;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    sxy / sxx
}

/// What every cell of a torus-grid sweep (data paths, lighting) says: which strategy,
/// variant and object count it ran and how long its frames took.
#[derive(Clone, Debug, Serialize)]
pub struct Measured {
    /// Strategy.
    pub strategy: Strategy,
    /// Submission variant.
    pub variant: Variant,
    /// Objects per frame.
    pub objects: usize,
    /// Draw calls per frame.
    pub draws: usize,
    /// CPU time recording the frame (including per-frame buffer updates).
    pub record: Stats,
    /// CPU time submitting and waiting for it.
    pub submit_wait: Stats,
    /// record + submit_wait.
    pub frame: Stats,
    /// GPU time between timestamps at the start and end of the frame, when supported.
    pub gpu: Option<Stats>,
}

/// One (strategy, object count) cell.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    /// What it ran and its times.
    #[serde(flatten)]
    pub measured: Measured,
    /// GPU memory the strategy's resources hold.
    pub memory_bytes: u64,
    /// Whether its final image equals the static-VBO baseline's, pixel for pixel.
    pub identical: bool,
    /// How many pixels of its final image differ from the baseline's.
    pub differing_pixels: usize,
    /// Frame time median / the baseline's median at the same object count (the baseline is
    /// the first strategy in the first variant, `vbo_static` by default).
    pub ratio_to_baseline: f64,
}

/// The whole run.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Device name.
    pub device: String,
    /// Whether validation was on (it slows everything).
    pub validation: bool,
    /// What was run.
    pub options: BenchOptions,
    /// Triangles per object.
    pub triangles_per_object: usize,
    /// The cells.
    pub cells: Vec<Cell>,
}

/// Runs the sweep on `renderer`: for every variant, object count and strategy one cell. Cells
/// of thread-recorded variants exist only for strategies that can record on threads.
pub fn run(renderer: &mut Renderer, options: &BenchOptions) -> crate::Result<Report> {
    options.check()?;
    let unlit = scene::unlit_state();
    let sweep = Sweep::new(renderer, options, |v| {
        options.strategies_for(v).count() * options.objects.len()
    })?;
    // Baseline per object count: the first cell run at that count.
    let mut baselines: std::collections::HashMap<usize, (image::RgbaImage, f64)> =
        std::collections::HashMap::new();
    let mut cells = Vec::new();
    sweep.run(renderer, |renderer, variant| {
        let strategies: Vec<Strategy> = options.strategies_for(&variant.variant).collect();
        for &objects in &options.objects {
            let placements = scene::grid(objects, options.width, options.height);
            for &strategy in &strategies {
                let run = variant.cell(
                    renderer,
                    &placements,
                    std::slice::from_ref(&unlit),
                    strategy,
                    &format!("{} × {objects}", strategy.name()),
                )?;
                let measured = run.measured(strategy, variant.variant, objects);
                let median = measured.frame.median_ms;
                let (differing_pixels, ratio) = match baselines.get(&objects) {
                    None => {
                        baselines.insert(objects, (run.image.clone(), median));
                        (0, 1.0)
                    }
                    Some((image, baseline)) => {
                        (run.differing_pixels(image), median / baseline.max(1e-9))
                    }
                };
                cells.push(Cell {
                    measured,
                    memory_bytes: run.memory,
                    identical: differing_pixels == 0,
                    differing_pixels,
                    ratio_to_baseline: ratio,
                });
            }
        }
        Ok(())
    })?;
    Ok(Report {
        device: renderer.device().info().name.clone(),
        validation: renderer.device().instance().validation_enabled(),
        triangles_per_object: options.triangles_per_object(),
        options: options.clone(),
        cells,
    })
}

/// What every sweep over the torus grid shares: the torus, the target, a progress bar, one
/// unmeasured cell for the process's cold start, per submission variant the renderer's
/// settings, recorder and timestamp pools, and the renderer's settings restored at the end.
struct Sweep<'a> {
    options: &'a BenchOptions,
    torus: scene::Torus,
    target: crate::render::Target,
    bar: Option<indicatif::ProgressBar>,
}

/// One submission variant of a [`Sweep`], set up on the renderer.
struct VariantRun<'s, 'a> {
    sweep: &'s Sweep<'a>,
    variant: Variant,
    recorder: Option<ParallelRecorder>,
    /// One timestamp pool per frame in flight (a pool is reset only after its frame
    /// finished); empty without timestamps.
    timestamps: Vec<std::sync::Arc<crate::gpu::query::QueryPool>>,
}

impl<'a> Sweep<'a> {
    /// `cells_per_variant` sizes the progress bar.
    fn new(
        renderer: &mut Renderer,
        options: &'a BenchOptions,
        cells_per_variant: impl Fn(&Variant) -> usize,
    ) -> crate::Result<Self> {
        let total = (options
            .variants()
            .iter()
            .map(cells_per_variant)
            .sum::<usize>()
            * (options.frames + options.warmup)) as u64;
        let bar = options.progress.then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        Ok(Self {
            options,
            torus: scene::torus(options.sides, options.rings),
            target: renderer.create_target(options.width, options.height)?,
            bar,
        })
    }

    /// Calls `each` once per variant, after one unmeasured cell: the run's first cell (the
    /// baseline) would otherwise pay for the process's cold start (first pipelines,
    /// allocations, driver shader compilation), which its own warm-up frames do not all
    /// cover.
    fn run(
        &self,
        renderer: &mut Renderer,
        mut each: impl FnMut(&mut Renderer, &mut VariantRun<'_, 'a>) -> crate::Result<()>,
    ) -> crate::Result<()> {
        let recycle_before = renderer.command_recycle();
        let frames_in_flight_before = renderer.frames_in_flight();
        let options = self.options;
        let result = (|| {
            if let (Some(&strategy), Some(&objects), Some(&variant)) = (
                options.strategies.first(),
                options.objects.first(),
                options.variants().first(),
            ) {
                let mut cold = self.variant(renderer, variant, false)?;
                let placements = scene::grid(objects, options.width, options.height);
                let unlit = scene::unlit_state();
                cold.measure(
                    renderer,
                    &placements,
                    std::slice::from_ref(&unlit),
                    strategy,
                    None,
                )?;
            }
            for variant in options.variants() {
                let mut run = self.variant(renderer, variant, true)?;
                each(renderer, &mut run)?;
            }
            Ok(())
        })();
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        renderer.set_command_recycle(recycle_before)?;
        renderer.set_frames_in_flight(frames_in_flight_before);
        result
    }

    /// Sets the renderer up for `variant`, with timestamp pools when `timed` and the device
    /// has timestamps.
    fn variant(
        &self,
        renderer: &mut Renderer,
        variant: Variant,
        timed: bool,
    ) -> crate::Result<VariantRun<'_, 'a>> {
        renderer.set_command_recycle(variant.recycle)?;
        renderer.set_frames_in_flight(variant.frames_in_flight);
        let recorder = match variant.threads {
            0 => None,
            t => Some(ParallelRecorder::new(renderer.device(), t)?),
        };
        let timestamps = if timed && renderer.device().features().timestamps {
            (0..variant.frames_in_flight)
                .map(|_| renderer.create_queries(QueryKind::Timestamp, 2))
                .collect::<Result<Vec<_>, _>>()?
        } else {
            Vec::new()
        };
        Ok(VariantRun {
            sweep: self,
            variant,
            recorder,
            timestamps,
        })
    }
}

impl VariantRun<'_, '_> {
    /// One measured cell: `placements` drawn through `strategy`, each with its state of
    /// `states` (or all with the one state given); `label` names it on the progress bar.
    fn cell(
        &mut self,
        renderer: &mut Renderer,
        placements: &[Mat4],
        states: &[RasterState],
        strategy: Strategy,
        label: &str,
    ) -> crate::Result<CellRun> {
        let bar = self.sweep.bar.as_ref();
        if let Some(bar) = bar {
            bar.set_message(format!("{label}, {}", self.variant.label()));
        }
        self.measure(renderer, placements, states, strategy, bar)
    }

    fn measure(
        &mut self,
        renderer: &mut Renderer,
        placements: &[Mat4],
        states: &[RasterState],
        strategy: Strategy,
        bar: Option<&indicatif::ProgressBar>,
    ) -> crate::Result<CellRun> {
        run_cell(
            renderer,
            &CellSetup {
                target: &self.sweep.target,
                timestamps: &self.timestamps,
                torus: &self.sweep.torus,
                placements,
                states,
                strategy,
                frames_in_flight: self.variant.frames_in_flight,
                options: self.sweep.options,
            },
            self.recorder.as_mut(),
            bar,
        )
    }
}

/// What one cell draws and measures with.
struct CellSetup<'a> {
    target: &'a crate::render::Target,
    timestamps: &'a [std::sync::Arc<crate::gpu::query::QueryPool>],
    torus: &'a scene::Torus,
    placements: &'a [Mat4],
    /// The state of each placement's draws, or one state shared by all of them.
    states: &'a [RasterState],
    strategy: Strategy,
    frames_in_flight: usize,
    options: &'a BenchOptions,
}

impl<'a> CellSetup<'a> {
    /// The state placement `i` is drawn with.
    fn state(&self, i: usize) -> crate::Result<&'a RasterState> {
        let index = if self.states.len() == 1 { 0 } else { i };
        self.states.get(index).ok_or_else(|| {
            crate::gpu::Error::Usage(format!(
                "bench cell: {} states for {} placements",
                self.states.len(),
                self.placements.len()
            ))
            .into()
        })
    }

    /// Whether any draw lights (and so needs normals from every data path).
    fn lit(&self) -> bool {
        self.states.iter().any(|s| s.shading.lighting)
    }
}

struct CellRun {
    record: Vec<f64>,
    submit: Vec<f64>,
    gpu: Vec<f64>,
    draws: usize,
    /// Vertex, index and uniform bytes streamed by the last measured frame.
    bytes_streamed: u64,
    memory: u64,
    image: image::RgbaImage,
}

impl CellRun {
    /// The cell's times: frame = record + submit_wait, GPU time if the device has
    /// timestamps.
    fn measured(&self, strategy: Strategy, variant: Variant, objects: usize) -> Measured {
        let frame: Vec<f64> = self
            .record
            .iter()
            .zip(&self.submit)
            .map(|(r, s)| r + s)
            .collect();
        Measured {
            strategy,
            variant,
            objects,
            draws: self.draws,
            record: Stats::of(&self.record),
            submit_wait: Stats::of(&self.submit),
            frame: Stats::of(&frame),
            gpu: (!self.gpu.is_empty()).then(|| Stats::of(&self.gpu)),
        }
    }

    /// How many pixels differ from `baseline`'s.
    fn differing_pixels(&self, baseline: &image::RgbaImage) -> usize {
        baseline
            .pixels()
            .zip(self.image.pixels())
            .filter(|(a, b)| a != b)
            .count()
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn run_cell(
    renderer: &mut Renderer,
    cell: &CellSetup<'_>,
    mut recorder: Option<&mut ParallelRecorder>,
    bar: Option<&indicatif::ProgressBar>,
) -> crate::Result<CellRun> {
    let CellSetup {
        target,
        timestamps,
        torus,
        placements,
        strategy,
        frames_in_flight,
        options,
        ..
    } = *cell;
    let lit = cell.lit();
    renderer.finish()?;
    let memory_before = renderer.device().memory_usage().allocated_bytes;
    let vertex_bytes: &[u8] = bytemuck::cast_slice(&torus.vertices);
    let hint = match strategy {
        Strategy::VboDynamic => Some(UsageHint::Dynamic),
        Strategy::VboStream => Some(UsageHint::Stream),
        Strategy::VboStatic => Some(UsageHint::Static),
        _ => None,
    };
    let mut vbo = match hint {
        Some(hint) => {
            Some(renderer.create_buffer("bench torus", BufferKind::Vertices, hint, vertex_bytes)?)
        }
        None => None,
    };
    let mut lists = DisplayLists::default();
    let mut gl = GlContext::new();
    let list = if matches!(strategy, Strategy::ListPrimary | Strategy::ListSecondary) {
        let name = lists.gen_lists(1);
        gl.new_list(name, ListMode::Compile)?;
        torus.immediate(&mut gl, lit);
        gl.end_list(renderer, &mut lists)?;
        name
    } else {
        0
    };
    renderer.finish()?;
    let memory = renderer
        .device()
        .memory_usage()
        .allocated_bytes
        .saturating_sub(memory_before);
    let positions: Vec<f32> = torus.vertices.iter().flat_map(|v| v.position).collect();
    let colors: Vec<f32> = torus.vertices.iter().flat_map(|v| v.color).collect();
    let normals: Vec<f32> = torus.vertices.iter().flat_map(|v| v.normal).collect();
    // Lit frames enable GL_NORMAL_ARRAY too; unlit ones only the arrays they use.
    let arrays = VertexArrays {
        position: Some(ClientArray::f32(&positions, 3)),
        color: Some(ClientArray::f32(&colors, 4)),
        normal: lit.then(|| ClientArray::f32(&normals, 3)),
        ..Default::default()
    };
    let projection = crate::math::ortho(
        0.0,
        options.width as f32,
        0.0,
        options.height as f32,
        -100.0,
        100.0,
    );
    let (mut record, mut submit, mut gpu) = (Vec::new(), Vec::new(), Vec::new());
    let (mut draws, mut bytes_streamed) = (0, 0);
    let mut in_flight = std::collections::VecDeque::new();
    for frame in 0..options.warmup + options.frames {
        lists.begin_frame(renderer)?;
        let start = Instant::now();
        if let (Some(vbo), Some(UsageHint::Dynamic | UsageHint::Stream)) = (vbo.as_mut(), hint) {
            // The per-frame rewrite these hints are for.
            renderer.buffer_data(vbo, vertex_bytes)?;
        }
        let pool_index = frame % timestamps.len().max(1);
        let pool = timestamps.get(pool_index);
        if let Some(pool) = pool {
            renderer.reset_queries(pool)?;
            renderer.write_timestamp(pool, 0)?;
        }
        let stats_before = renderer.stats();
        // One render pass and submission per frame, or (--submit-per-object) one per object.
        let chunk = if options.submit_per_object {
            1
        } else {
            placements.len().max(1)
        };
        let chunks: Vec<&[Mat4]> = placements.chunks(chunk).collect();
        for (c, objects) in chunks.iter().enumerate() {
            let clear = if c == 0 {
                Clear {
                    color: Some([0.05, 0.05, 0.1, 1.0]),
                    ..Clear::default()
                }
            } else {
                Clear::none()
            };
            let mut pass = renderer.begin_pass(target, &clear)?;
            gl.projection.load(projection);
            let mut threaded: Vec<BufferDraw<'_>> = Vec::new();
            for (k, placement) in objects.iter().enumerate() {
                // Buffer draws borrow their state from the cell (threaded recording keeps
                // them for the whole chunk); the other paths draw with GL's current state.
                let state = cell.state(c * chunk + k)?;
                gl.state = *state;
                gl.modelview.load(*placement);
                match strategy {
                    Strategy::Immediate => {
                        for strip in &torus.strips {
                            gl.begin(Primitive::QuadStrip)?;
                            for v in &torus.vertices[strip.clone()] {
                                scene::vertex(&mut gl, v, lit);
                            }
                            gl.end(&mut pass)?;
                        }
                    }
                    Strategy::VertexArrays => {
                        for strip in &torus.strips {
                            gl.draw_arrays(
                                &mut pass,
                                Primitive::QuadStrip,
                                &arrays,
                                strip.start,
                                strip.len(),
                            )?;
                        }
                    }
                    Strategy::IndexedArrays => {
                        let lists: Vec<Elements> = torus
                            .strip_indices
                            .iter()
                            .map(|e| Elements::U16(e))
                            .collect();
                        gl.multi_draw_elements(&mut pass, Primitive::QuadStrip, &arrays, &lists)?
                    }
                    Strategy::VboStatic | Strategy::VboDynamic | Strategy::VboStream => {
                        let vbo = vbo
                            .as_ref()
                            .ok_or_else(|| crate::gpu::Error::Usage("no vbo".into()))?;
                        let draws = torus.strips.iter().map(|strip| BufferDraw {
                            primitive: Primitive::QuadStrip,
                            vertices: vbo,
                            source: BufferSource::Arrays {
                                first: strip.start as u32,
                                count: strip.len() as u32,
                            },
                            modelview: *placement,
                            projection,
                            state,
                        });
                        if recorder.is_some() {
                            // Gathered for the whole chunk and recorded below.
                            threaded.extend(draws);
                        } else {
                            for draw in draws {
                                pass.draw_buffers(&draw)?;
                            }
                        }
                    }
                    Strategy::ListPrimary => gl.call_list(&mut pass, &lists, list)?,
                    Strategy::ListSecondary => {
                        gl.call_list_replayed(&mut pass, &mut lists, list)?
                    }
                }
            }
            if let Some(recorder) = recorder.as_deref_mut() {
                pass.draw_buffers_parallel(&threaded, recorder)?;
            }
            let last = c + 1 == chunks.len();
            if let (true, Some(pool)) = (last, pool) {
                pass.write_timestamp(pool, 1)?;
            }
            pass.end()?;
            if !last {
                renderer.flush()?;
            }
        }
        if placements.is_empty() {
            // Nothing drawn: still clear, so every frame has a pass.
            let pass = renderer.begin_pass(target, &Clear::default())?;
            pass.end()?;
        }
        let recorded = Instant::now();
        let serial = renderer.flush()?;
        in_flight.push_back((serial, frame, pool_index));
        // Wait for the oldest frame once `frames_in_flight` are submitted.
        while in_flight.len() >= frames_in_flight {
            let Some((serial, done_frame, done_pool)) = in_flight.pop_front() else {
                break;
            };
            renderer.wait(serial)?;
            if done_frame >= options.warmup {
                if let Some(pool) = timestamps.get(done_pool) {
                    let t = pool.timestamps_ns(0, 2)?;
                    gpu.push((t[1] - t[0]) / 1e6);
                }
            }
        }
        let done = Instant::now();
        if frame >= options.warmup {
            record.push(ms(recorded - start));
            submit.push(ms(done - recorded));
            let stats = renderer.stats();
            draws = (stats.draws - stats_before.draws) as usize;
            bytes_streamed = stats.bytes_streamed - stats_before.bytes_streamed;
        }
        if let Some(bar) = bar {
            bar.inc(1);
        }
    }
    while let Some((serial, done_frame, done_pool)) = in_flight.pop_front() {
        renderer.wait(serial)?;
        if done_frame >= options.warmup {
            if let Some(pool) = timestamps.get(done_pool) {
                let t = pool.timestamps_ns(0, 2)?;
                gpu.push((t[1] - t[0]) / 1e6);
            }
        }
    }
    let image = renderer.read_color(target)?;
    Ok(CellRun {
        record,
        submit,
        gpu,
        draws,
        bytes_streamed,
        memory,
        image,
    })
}

/// The report as a table.
pub fn table(report: &Report) -> String {
    let baseline = report.cells.first().map_or(String::from("-"), |c| {
        format!(
            "{} [{}]",
            c.measured.strategy.name(),
            c.measured.variant.label()
        )
    });
    let mut out = format!(
        "{} tori of {} triangles on {} (validation {}), {} frames after {} warm-up, {}; ms per frame, median (min..max); ratio = frame median / {baseline} at the same object count\n",
        report.options.objects.iter().map(|n| n.to_string()).collect::<Vec<_>>().join("/"),
        report.triangles_per_object,
        report.device,
        if report.validation { "on" } else { "off" },
        report.options.frames,
        report.options.warmup,
        if report.options.submit_per_object { "a submission per object" } else { "a submission per frame" }
    );
    out.push_str(
        "variant = command-buffer recycling, t = recording threads (0: inline in the primary; T: T threads into secondaries, VBO strategies only), f = frames in flight\n",
    );
    out.push_str(&format!(
        "{} {} {:>7} {:>9} {:>4}\n",
        Measured::table_key_header(),
        Measured::table_times_header(),
        "ratio",
        "memory",
        "same"
    ));
    for c in &report.cells {
        let row = &c.measured;
        out.push_str(&format!(
            "{} {} {:>7.2} {:>8}K {:>4}\n",
            row.table_key(),
            row.table_times(),
            c.ratio_to_baseline,
            c.memory_bytes / 1024,
            same(c.identical)
        ));
    }
    out
}

/// `yes` or `NO`, the table's `same` column.
fn same(identical: bool) -> &'static str {
    if identical {
        "yes"
    } else {
        "NO"
    }
}

/// The columns every torus-grid cell has, written alike by the tables and CSVs of the
/// data-path and lighting suites: the key (strategy, variant, objects) first, then the suite's
/// own key columns, then the times, then the suite's own figures.
impl Measured {
    /// Whether `other` ran the same strategy, variant and object count.
    pub fn same_configuration(&self, other: &Measured) -> bool {
        self.strategy == other.strategy
            && self.variant == other.variant
            && self.objects == other.objects
    }

    fn table_key_header() -> String {
        format!("{:<15} {:<20} {:>7}", "strategy", "variant", "objects")
    }

    fn table_times_header() -> String {
        format!(
            "{:>7} {:>26} {:>10} {:>12} {:>10}",
            "draws", "frame ms (min..max)", "record", "submit+wait", "gpu"
        )
    }
    const CSV_KEY_HEADER: &'static str = "strategy,recycle,threads,frames_in_flight,objects";
    const CSV_TIMES_HEADER: &'static str = "draws,frame_median_ms,frame_min_ms,frame_max_ms,record_median_ms,submit_wait_median_ms,gpu_median_ms";

    fn table_key(&self) -> String {
        format!(
            "{:<15} {:<20} {:>7}",
            self.strategy.name(),
            self.variant.label(),
            self.objects
        )
    }

    fn table_times(&self) -> String {
        let f = &self.frame;
        format!(
            "{:>7} {:>9.3} ({:>6.3}..{:>7.3}) {:>10.3} {:>12.3} {:>10}",
            self.draws,
            f.median_ms,
            f.min_ms,
            f.max_ms,
            self.record.median_ms,
            self.submit_wait.median_ms,
            self.gpu
                .map_or("-".to_owned(), |g| format!("{:.3}", g.median_ms)),
        )
    }

    fn csv_key(&self) -> String {
        format!(
            "{},{},{},{},{}",
            self.strategy.name(),
            self.variant.recycle.name(),
            self.variant.threads,
            self.variant.frames_in_flight,
            self.objects
        )
    }

    fn csv_times(&self) -> String {
        format!(
            "{},{:.6},{:.6},{:.6},{:.6},{:.6},{}",
            self.draws,
            self.frame.median_ms,
            self.frame.min_ms,
            self.frame.max_ms,
            self.record.median_ms,
            self.submit_wait.median_ms,
            self.gpu
                .map_or(String::new(), |g| format!("{:.6}", g.median_ms)),
        )
    }
}

/// The report as CSV.
pub fn csv(report: &Report) -> String {
    let mut out = format!(
        "{},{},memory_bytes,identical,ratio_to_baseline\n",
        Measured::CSV_KEY_HEADER,
        Measured::CSV_TIMES_HEADER
    );
    for c in &report.cells {
        let row = &c.measured;
        out.push_str(&format!(
            "{},{},{},{},{:.4}\n",
            row.csv_key(),
            row.csv_times(),
            c.memory_bytes,
            c.identical,
            c.ratio_to_baseline
        ));
    }
    out
}

/// Placement of object `i` of `n`: a grid over the target.
pub fn placement(i: usize, n: usize, width: u32, height: u32) -> Mat4 {
    let columns = (n as f32).sqrt().ceil().max(1.0) as usize;
    let rows = n.div_ceil(columns).max(1);
    let cell = (width as f32 / columns as f32).min(height as f32 / rows as f32);
    let (x, y) = ((i % columns) as f32 + 0.5, (i / columns) as f32 + 0.5);
    Mat4::from_translation(Vec3::new(x * cell, y * cell, 0.0))
        * Mat4::from_scale(Vec3::splat(cell * 0.45))
        * Mat4::from_rotation_x(1.0 + i as f32 * 0.1)
        * Mat4::from_rotation_y(0.5 + i as f32 * 0.07)
}

pub use scene::Torus;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_line() {
        let points = [(1.0, 3.0), (2.0, 5.0), (4.0, 9.0)];
        assert!((slope(&points) - 2.0).abs() < 1e-12);
        assert_eq!(slope(&[(1.0, 1.0)]), 0.0);
    }
}
