//! Per-draw costs of the data paths (SPEC D1–D5): recording one draw of the same small
//! quad-strip ring through immediate mode, client vertex arrays, a static vertex buffer
//! object, a display-list call replayed into the primary ("display_list") and one replayed
//! from its pre-recorded secondary command buffer ("list_secondary", warm: recorded in the
//! warm-up); and updating 1 KiB of a buffer object per usage hint.
//!
//! Each recording benchmark records a frame of `DRAWS` draws into one render pass and times
//! only the recording (begin_pass … draws … end); the frame is then submitted and waited for
//! outside the timing. The update benchmark times `buffer_sub_data` alone (a staging copy for
//! STATIC, a mapped write or rename for DYNAMIC, the next ring copy for STREAM), submitting
//! every 64 updates. Figures are per draw / per update; the summary prints each path's ratio
//! to the static-VBO draw measured in the same run. Validation is off (ASHLAR_VALIDATION=1
//! turns it on).
//!
//! Run with `cargo bench --bench data_paths`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use ashlar::geometry::Primitive;
use ashlar::gpu::{Validation, Vertex};
use ashlar::render::{
    BufferDraw, BufferKind, BufferObject, BufferSource, Clear, ClientArray, DisplayLists,
    GlContext, ListMode, Renderer, RendererOptions, Target, UsageHint, VertexArrays,
};
use criterion::{Criterion, SamplingMode, Throughput};
use glam::Mat4;

const DRAWS: usize = 1000;
const SIZE: u32 = 128;
const SEGMENTS: usize = 12;

#[derive(Default)]
struct Samples(RefCell<BTreeMap<String, Vec<Duration>>>);

impl Samples {
    fn record(&self, id: &str, per_item: Duration) {
        self.0
            .borrow_mut()
            .entry(id.to_owned())
            .or_default()
            .push(per_item);
    }

    fn median(&self, id: &str) -> Option<Duration> {
        let map = self.0.borrow();
        let mut v = map.get(id)?.clone();
        v.sort();
        v.get(v.len() / 2).copied()
    }
}

/// The ring: a quad strip of 2 × (SEGMENTS + 1) vertices.
fn ring() -> Vec<Vertex> {
    (0..=SEGMENTS)
        .flat_map(|i| {
            let a = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
            let c = [i as f32 / SEGMENTS as f32, 0.5, 1.0, 1.0];
            [
                Vertex::new([3.0 * a.cos(), 3.0 * a.sin(), 0.0], c),
                Vertex::new([1.5 * a.cos(), 1.5 * a.sin(), 0.0], c),
            ]
        })
        .collect()
}

fn place(gl: &mut GlContext, k: usize) {
    gl.modelview.load(Mat4::from_translation(glam::Vec3::new(
        4.0 + (k % 30) as f32 * 4.0,
        4.0 + (k / 30 % 30) as f32 * 4.0,
        0.0,
    )));
}

struct Fixture {
    renderer: Renderer,
    target: Target,
    ring: Vec<Vertex>,
    positions: Vec<f32>,
    colors: Vec<f32>,
    vbo: BufferObject,
    lists: DisplayLists,
    list: u32,
}

fn fixture() -> Fixture {
    let mut renderer = Renderer::new(&RendererOptions {
        validation: Validation::Off,
        ..Default::default()
    })
    .expect("a Vulkan device");
    let target = renderer.create_target(SIZE, SIZE).expect("target");
    let ring = ring();
    let positions = ring.iter().flat_map(|v| v.position).collect();
    let colors = ring.iter().flat_map(|v| v.color).collect();
    let vbo = renderer
        .create_buffer(
            "ring",
            BufferKind::Vertices,
            UsageHint::Static,
            bytemuck::cast_slice(&ring),
        )
        .expect("vbo");
    let mut lists = DisplayLists::default();
    let list = lists.gen_lists(1);
    let mut gl = GlContext::new();
    gl.new_list(list, ListMode::Compile).expect("new list");
    gl.begin(Primitive::QuadStrip).expect("begin");
    for v in &ring {
        gl.color4(v.color[0], v.color[1], v.color[2], v.color[3]);
        gl.vertex3(v.position[0], v.position[1], v.position[2]);
    }
    gl.end_recorded().expect("end");
    gl.end_list(&mut renderer, &mut lists).expect("compile");
    renderer.finish().expect("uploads");
    Fixture {
        renderer,
        target,
        ring,
        positions,
        colors,
        vbo,
        lists,
        list,
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    Immediate,
    ClientArrays,
    VboStatic,
    DisplayList,
    DisplayListSecondary,
}

impl Path {
    const ALL: [Path; 5] = [
        Path::VboStatic,
        Path::Immediate,
        Path::ClientArrays,
        Path::DisplayList,
        Path::DisplayListSecondary,
    ];

    fn name(self) -> &'static str {
        match self {
            Path::Immediate => "immediate",
            Path::ClientArrays => "client_arrays",
            Path::VboStatic => "vbo_static",
            Path::DisplayList => "display_list",
            Path::DisplayListSecondary => "list_secondary",
        }
    }
}

/// Records one frame of DRAWS draws through `path`; returns the recording time.
fn record_frame(f: &mut Fixture, path: Path) -> Duration {
    let mut gl = GlContext::new();
    gl.projection.load(ashlar::math::ortho(
        0.0,
        SIZE as f32,
        0.0,
        SIZE as f32,
        -1.0,
        1.0,
    ));
    let start = Instant::now();
    {
        let mut pass = f
            .renderer
            .begin_pass(&f.target, &Clear::default())
            .expect("pass");
        let arrays = VertexArrays {
            position: Some(ClientArray::f32(&f.positions, 3)),
            color: Some(ClientArray::f32(&f.colors, 4)),
            ..Default::default()
        };
        for k in 0..DRAWS {
            place(&mut gl, k);
            match path {
                Path::Immediate => {
                    gl.begin(Primitive::QuadStrip).expect("begin");
                    for v in &f.ring {
                        gl.color4(v.color[0], v.color[1], v.color[2], v.color[3]);
                        gl.vertex3(v.position[0], v.position[1], v.position[2]);
                    }
                    gl.end(&mut pass).expect("end");
                }
                Path::ClientArrays => gl
                    .draw_arrays(&mut pass, Primitive::QuadStrip, &arrays, 0, f.ring.len())
                    .expect("arrays"),
                Path::VboStatic => pass
                    .draw_buffers(&BufferDraw {
                        primitive: Primitive::QuadStrip,
                        vertices: &f.vbo,
                        source: BufferSource::Arrays {
                            first: 0,
                            count: f.ring.len() as u32,
                        },
                        modelview: gl.modelview.top(),
                        projection: gl.projection.top(),
                        state: &gl.state,
                    })
                    .expect("vbo"),
                Path::DisplayList => gl.call_list(&mut pass, &f.lists, f.list).expect("call"),
                Path::DisplayListSecondary => gl
                    .call_list_replayed(&mut pass, &mut f.lists, f.list)
                    .expect("replayed call"),
            }
        }
        pass.end().expect("end");
    }
    let elapsed = start.elapsed();
    f.renderer.finish().expect("finish");
    elapsed
}

fn main() {
    let samples = Samples::default();
    let mut f = fixture();
    eprintln!(
        "device: {} (validation {})",
        f.renderer.device().info().name,
        if f.renderer.device().instance().validation_enabled() {
            "on"
        } else {
            "off"
        }
    );
    let mut criterion = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    {
        let mut group = criterion.benchmark_group("record_draw");
        group
            .sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Elements(DRAWS as u64));
        for path in Path::ALL {
            group.bench_function(path.name(), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let t = record_frame(&mut f, path);
                        samples.record(path.name(), t / DRAWS as u32);
                        total += t;
                    }
                    total
                })
            });
        }
        group.finish();
    }
    {
        let mut group = criterion.benchmark_group("update_1KiB");
        group
            .sampling_mode(SamplingMode::Flat)
            .throughput(Throughput::Bytes(1024));
        for hint in [UsageHint::Static, UsageHint::Dynamic, UsageHint::Stream] {
            let name = format!("{hint:?}").to_lowercase();
            let data = vec![7u8; 64 * 1024];
            let mut buffer = f
                .renderer
                .create_buffer("updated", BufferKind::Vertices, hint, &data)
                .expect("buffer");
            let update = vec![1u8; 1024];
            group.bench_function(&name, |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for i in 0..iters {
                        let offset = (i as usize % 64) * 1024;
                        let start = Instant::now();
                        f.renderer
                            .buffer_sub_data(&mut buffer, offset, &update)
                            .expect("update");
                        let t = start.elapsed();
                        samples.record(&format!("update_{name}"), t);
                        total += t;
                        if i % 64 == 63 {
                            f.renderer.finish().expect("finish");
                        }
                    }
                    f.renderer.finish().expect("finish");
                    total
                })
            });
        }
        group.finish();
    }
    criterion.final_summary();

    println!("\n== per-draw recording cost, {DRAWS} draws of a {}-vertex quad strip (ratio to vbo_static of this run) ==", 2 * (SEGMENTS + 1));
    let base = samples.median("vbo_static").map(|d| d.as_nanos() as f64);
    for path in Path::ALL {
        if let Some(m) = samples.median(path.name()) {
            let ns = m.as_nanos() as f64;
            let ratio = base.map_or(f64::NAN, |b| ns / b);
            println!(
                "  {:<14} {:>9.0} ns/draw   ratio {:>5.2}",
                path.name(),
                ns,
                ratio
            );
        }
    }
    println!("\n== buffer_sub_data of 1 KiB (ratio to static) ==");
    let base = samples.median("update_static").map(|d| d.as_nanos() as f64);
    for hint in ["static", "dynamic", "stream"] {
        if let Some(m) = samples.median(&format!("update_{hint}")) {
            let ns = m.as_nanos() as f64;
            println!(
                "  {:<8} {:>9.0} ns/update ratio {:>5.2}",
                hint,
                ns,
                base.map_or(f64::NAN, |b| ns / b)
            );
        }
    }
    let errors = f.renderer.validation_errors();
    assert_eq!(errors, 0, "validation errors during the benchmark");
}
