//! Benchmarks of the engine core: draw recording, submission and colour readback.
//!
//! What is measured (validation layer off unless `ASHLAR_VALIDATION=1`):
//!
//! * `draws/record/N` and `draws/submit_wait/N`, for N = 1, 100 and 10 000: one frame of N
//!   GL_TRIANGLES draws, each one small triangle with its own colour, the identity modelview,
//!   a pixel ortho projection and the default [`RasterState`], recorded into one render pass
//!   on a 256×256 target and submitted with [`Renderer::finish`]. Every iteration renders a
//!   whole frame; `record` times only `begin_pass` … draws … `end` (CPU command recording) and
//!   `submit_wait` times only `finish()` (queue submission plus waiting for the device, which
//!   on lavapipe is the CPU rasterizing the frame). Throughput is in draws (elements/s).
//!   `record` includes what a real frame loop pays at `begin_pass`: the renderer reuses the
//!   previous frame's command buffer, and `vkBeginCommandBuffer` implicitly resets it.
//! * `readback/clear_read/WxH` for 256×256 and 1024×1024: a pass that only clears, then
//!   [`Renderer::read_color`] (copy to a staging buffer, submit, wait, copy to host). Throughput
//!   is in bytes of RGBA8 pixels.
//!
//! How to read the figures: criterion prints its own estimates per benchmark. At the end a
//! plain summary table follows, computed from the same measurement samples (the median over
//! samples of time per iteration): nanoseconds per draw for recording and for submit+wait, and
//! MB/s for readback, each with its ratio to a baseline measured in the same run (N = 1 for
//! the draws, 256×256 for readback). A per-draw ratio well below 1 means fixed per-frame costs
//! dominate at N = 1; a ratio near 1 means the cost scales linearly with the draw count.
//! Absolute times depend on the machine and driver; compare ratios across runs.
//!
//! Run with `cargo bench --bench core`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use ashlar::geometry::Primitive;
use ashlar::gpu::{Validation, Vertex};
use ashlar::render::{Clear, Draw, RasterState, Renderer, RendererOptions, Target};
use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use glam::Mat4;

/// Size of the target the draws render into.
const DRAW_TARGET: u32 = 256;
/// Draw counts per frame; the first is the baseline of the summary.
const DRAW_COUNTS: [u64; 3] = [1, 100, 10_000];
/// Readback frame sizes (square); the first is the baseline of the summary.
const READBACK_SIZES: [u32; 2] = [256, 1024];

/// Criterion settings per benchmark; with the 8 benchmarks the whole run stays well under
/// 3 minutes on a 2-core lavapipe machine. (The minimum sample size criterion accepts is 10.)
const SAMPLE_SIZE: usize = 20;
const WARM_UP: Duration = Duration::from_secs(1);
const MEASUREMENT: Duration = Duration::from_secs(3);

/// Time per iteration of every measurement sample, by benchmark id, for the summary table.
#[derive(Default)]
struct Samples(RefCell<BTreeMap<String, Vec<Duration>>>);

impl Samples {
    /// Records one `iter_custom` call: `iters` iterations took `total`.
    fn record(&self, id: &str, iters: u64, total: Duration) {
        let per_iter = total.div_f64(iters.max(1) as f64);
        self.0
            .borrow_mut()
            .entry(id.to_owned())
            .or_default()
            .push(per_iter);
    }

    /// Median time per iteration over the last `count` calls (criterion's measurement samples;
    /// the calls before them are its warm-up). `None` when the benchmark did not run.
    fn median(&self, id: &str, count: usize) -> Option<Duration> {
        let map = self.0.borrow();
        let all = map.get(id)?;
        let mut last: Vec<Duration> = all[all.len().saturating_sub(count)..].to_vec();
        last.sort();
        let mid = last.len() / 2;
        Some(if last.len().is_multiple_of(2) {
            (last[mid - 1] + last[mid]) / 2
        } else {
            last[mid]
        })
    }
}

/// The N-triangle scene: three vertices per draw.
struct Scene {
    triangles: Vec<[Vertex; 3]>,
    projection: Mat4,
    state: RasterState,
}

impl Scene {
    /// `count` small (3-pixel) triangles tiled over the target, each with its own colour.
    fn new(count: usize, size: u32) -> Self {
        let columns = (size / 4).max(1) as usize;
        let rows = columns;
        let triangles = (0..count)
            .map(|i| {
                let cell = i % (columns * rows);
                let x = (cell % columns) as f32 * 4.0;
                let y = (cell / columns) as f32 * 4.0;
                let t = i as f32 / count.max(1) as f32;
                let color = [t, 1.0 - t, (i % 7) as f32 / 6.0, 1.0];
                // Counter-clockwise in GL window coordinates (front-facing by default).
                [
                    Vertex::new([x, y, 0.0], color),
                    Vertex::new([x + 3.0, y, 0.0], color),
                    Vertex::new([x, y + 3.0, 0.0], color),
                ]
            })
            .collect();
        Self {
            triangles,
            projection: ashlar::math::ortho(0.0, size as f32, 0.0, size as f32, -1.0, 1.0),
            state: RasterState::default(),
        }
    }

    /// Records one frame of the first `count` triangles into `target`: begin_pass with the
    /// default (GL) clear, one draw per triangle, end. Does not submit.
    fn record(&self, renderer: &mut Renderer, target: &Target, count: usize) {
        let mut pass = renderer
            .begin_pass(target, &Clear::default())
            .expect("begin_pass on the 256×256 draw target");
        for triangle in &self.triangles[..count] {
            pass.draw(&Draw {
                primitive: Primitive::Triangles,
                vertices: triangle,
                edge_flags: None,
                modelview: Mat4::IDENTITY,
                projection: self.projection,
                state: &self.state,
            })
            .expect("recording a triangle draw");
        }
        pass.end().expect("ending the draw pass");
    }
}

/// One frame, checked: every draw is recorded (none skipped) and something is rasterized.
fn check_scene(renderer: &mut Renderer, target: &Target, scene: &Scene, count: usize) {
    let before = renderer.stats();
    scene.record(renderer, target, count);
    renderer.finish().expect("finish() of the check frame");
    let after = renderer.stats();
    assert_eq!(
        after.draws - before.draws,
        count as u64,
        "every draw of the check frame should be recorded"
    );
    assert_eq!(
        after.skipped_draws, before.skipped_draws,
        "no draw of the check frame should be skipped"
    );
    let image = renderer
        .read_color(target)
        .expect("reading back the check frame");
    let drawn = image.pixels().filter(|p| p.0 != [0, 0, 0, 0]).count();
    assert!(drawn > 0, "the check frame should cover some pixels");
}

fn bench_draws(c: &mut Criterion, renderer: &mut Renderer, samples: &Samples, sample_size: usize) {
    let target = renderer
        .create_target(DRAW_TARGET, DRAW_TARGET)
        .expect("creating the 256×256 draw target");
    let max = DRAW_COUNTS.iter().copied().max().unwrap_or(1) as usize;
    let scene = Scene::new(max, DRAW_TARGET);
    // Also warms the pipeline cache, so no pipeline is created inside a measurement.
    check_scene(renderer, &target, &scene, 100);

    let mut group = c.benchmark_group("draws");
    group
        .sample_size(sample_size)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(WARM_UP)
        .measurement_time(MEASUREMENT);
    for &n in &DRAW_COUNTS {
        let count = n as usize;
        group.throughput(Throughput::Elements(n));

        let id = format!("draws/record/{n}");
        group.bench_with_input(BenchmarkId::new("record", n), &count, |b, &count| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let start = Instant::now();
                    scene.record(renderer, &target, count);
                    total += start.elapsed();
                    // Untimed: submit so that streamed memory and command buffers recycle.
                    renderer.finish().expect("finish() after a recorded frame");
                }
                samples.record(&id, iters, total);
                total
            });
        });

        let id = format!("draws/submit_wait/{n}");
        group.bench_with_input(BenchmarkId::new("submit_wait", n), &count, |b, &count| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    // Untimed: record the frame to submit.
                    scene.record(renderer, &target, count);
                    let start = Instant::now();
                    renderer.finish().expect("finish() of a recorded frame");
                    total += start.elapsed();
                }
                samples.record(&id, iters, total);
                total
            });
        });
    }
    group.finish();
}

fn bench_readback(
    c: &mut Criterion,
    renderer: &mut Renderer,
    samples: &Samples,
    sample_size: usize,
) {
    let mut group = c.benchmark_group("readback");
    group
        .sample_size(sample_size)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(WARM_UP)
        .measurement_time(MEASUREMENT);
    let clear = Clear {
        color: Some([0.25, 0.5, 0.75, 1.0]),
        ..Clear::default()
    };
    for &size in &READBACK_SIZES {
        let target = renderer
            .create_target(size, size)
            .expect("creating a readback target");
        group.throughput(Throughput::Bytes(u64::from(size) * u64::from(size) * 4));
        let id = format!("readback/clear_read/{size}x{size}");
        group.bench_function(
            BenchmarkId::new("clear_read", format!("{size}x{size}")),
            |b| {
                b.iter_custom(|iters| {
                    let start = Instant::now();
                    for _ in 0..iters {
                        renderer
                            .begin_pass(&target, &clear)
                            .expect("begin_pass with a clear")
                            .end()
                            .expect("ending the clear pass");
                        let image = renderer
                            .read_color(&target)
                            .expect("reading back the cleared frame");
                        std::hint::black_box(image);
                    }
                    let total = start.elapsed();
                    samples.record(&id, iters, total);
                    total
                });
            },
        );
    }
    group.finish();
}

/// Prints the summary table: per-draw times and readback rates with ratios to the baselines.
fn print_summary(samples: &Samples, sample_size: usize) {
    let median = |id: &str| samples.median(id, sample_size);
    let ns = |d: Duration| d.as_secs_f64() * 1e9;
    let ratio = |value: Option<f64>, base: Option<f64>| match (value, base) {
        (Some(v), Some(b)) if b > 0.0 => format!("{:.3}", v / b),
        _ => "-".to_owned(),
    };
    let cell = |value: Option<f64>, decimals: usize| {
        value.map_or_else(|| "-".to_owned(), |v| format!("{v:.decimals$}"))
    };

    println!();
    println!("== summary (median of criterion's samples; ratio = value / baseline of this run) ==");
    println!();
    println!(
        "draws on a {DRAW_TARGET}x{DRAW_TARGET} target, one frame per iteration (baseline N = 1):"
    );
    println!(
        "{:>8} | {:>14} {:>8} | {:>14} {:>8} | {:>12} {:>12}",
        "N", "record ns/draw", "ratio", "submit ns/draw", "ratio", "record/frame", "submit/frame"
    );
    let per_draw =
        |kind: &str, n: u64| median(&format!("draws/{kind}/{n}")).map(|d| (ns(d) / n as f64, d));
    let base_record = per_draw("record", DRAW_COUNTS[0]).map(|(v, _)| v);
    let base_submit = per_draw("submit_wait", DRAW_COUNTS[0]).map(|(v, _)| v);
    for &n in &DRAW_COUNTS {
        let record = per_draw("record", n);
        let submit = per_draw("submit_wait", n);
        let frame = |x: Option<(f64, Duration)>| {
            x.map_or_else(
                || "-".to_owned(),
                |(_, d)| format!("{:.3} ms", d.as_secs_f64() * 1e3),
            )
        };
        println!(
            "{:>8} | {:>14} {:>8} | {:>14} {:>8} | {:>12} {:>12}",
            n,
            cell(record.map(|(v, _)| v), 1),
            ratio(record.map(|(v, _)| v), base_record),
            cell(submit.map(|(v, _)| v), 1),
            ratio(submit.map(|(v, _)| v), base_submit),
            frame(record),
            frame(submit),
        );
    }

    println!();
    println!("clear + read_color, one frame per iteration (baseline 256x256; MB = 10^6 bytes):");
    println!(
        "{:>10} | {:>10} {:>8} | {:>12}",
        "size", "MB/s", "ratio", "time/frame"
    );
    let rate = |size: u32| {
        median(&format!("readback/clear_read/{size}x{size}")).map(|d| {
            let bytes = f64::from(size) * f64::from(size) * 4.0;
            (bytes / d.as_secs_f64() / 1e6, d)
        })
    };
    let base = rate(READBACK_SIZES[0]).map(|(v, _)| v);
    for &size in &READBACK_SIZES {
        let r = rate(size);
        println!(
            "{:>10} | {:>10} {:>8} | {:>12}",
            format!("{size}x{size}"),
            cell(r.map(|(v, _)| v), 1),
            ratio(r.map(|(v, _)| v), base),
            r.map_or_else(
                || "-".to_owned(),
                |(_, d)| format!("{:.3} ms", d.as_secs_f64() * 1e3)
            ),
        );
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    let sample_size = SAMPLE_SIZE;

    let mut renderer = Renderer::new(&RendererOptions {
        validation: Validation::Off,
        ..Default::default()
    })
    .expect("a Vulkan device for the benchmarks (run scripts/install-deps.sh)");
    let validation = if renderer.device().instance().validation_enabled() {
        "ON (ASHLAR_VALIDATION=1): figures include the validation layer's overhead"
    } else {
        "off"
    };
    println!(
        "ashlar core benchmarks on {}; validation {validation}",
        renderer.device().info().name
    );

    let samples = Samples::default();
    bench_draws(&mut criterion, &mut renderer, &samples, sample_size);
    bench_readback(&mut criterion, &mut renderer, &samples, sample_size);
    criterion.final_summary();

    print_summary(&samples, sample_size);
    assert_eq!(
        renderer.validation_errors(),
        0,
        "the validation layer reported errors during the benchmarks"
    );
}
