//! `ashlar bench lighting`: the torus grid has the surface's normals, the lit sweep reports
//! every cell against the unlit frame of the same run, and lit frames render alike through
//! every path that carries normals. No timing is asserted: only the report's shape.

use std::collections::BTreeSet;

use crate::common;

use ashlar::bench::lighting::{self, LightingBenchOptions};
use ashlar::bench::{scene, BenchOptions, Strategy};

/// The bench torus's ring and tube radii (`bench::scene::torus`'s documentation).
const RING_RADIUS: f64 = 1.0;
const TUBE_RADIUS: f64 = 0.35;

/// The unit outward normal of the torus `(ρ − R)² + z² = r²` at `p`, from the gradient of
/// that implicit equation (not from the generator's parametrisation).
fn implicit_normal(p: [f32; 3]) -> [f64; 3] {
    let [x, y, z] = p.map(f64::from);
    let rho = x.hypot(y);
    let g = [
        (rho - RING_RADIUS) * x / rho,
        (rho - RING_RADIUS) * y / rho,
        z,
    ];
    let length = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    g.map(|c| c / length)
}

fn angle_between(a: [f64; 3], b: [f32; 3]) -> f64 {
    let b = b.map(f64::from);
    let dot: f64 = (0..3).map(|i| a[i] * b[i]).sum();
    let length = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (dot / length).clamp(-1.0, 1.0).acos()
}

#[test]
fn the_bench_torus_carries_the_implicit_surfaces_unit_normals() {
    let torus = scene::torus(12, 16);
    assert_eq!(torus.vertices.len(), 16 * 2 * 13);
    // f32 positions and normals from f32 trigonometry: a few ulps of angle.
    const ANGLE_TOLERANCE: f64 = 1e-5;
    for v in &torus.vertices {
        let [x, y, z] = v.position.map(f64::from);
        let on_surface = (x.hypot(y) - RING_RADIUS).powi(2) + z * z - TUBE_RADIUS.powi(2);
        assert!(on_surface.abs() < 1e-6, "{v:?} is off the torus");
        let length = v
            .normal
            .iter()
            .map(|&c| f64::from(c).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((length - 1.0).abs() < 1e-6, "{v:?}: |n| = {length}");
        let angle = angle_between(implicit_normal(v.position), v.normal);
        assert!(
            angle < ANGLE_TOLERANCE,
            "{v:?}: {angle} rad off the gradient"
        );
    }
    // The check can fail: GL's initial normal (what a path that drops normals lights with)
    // is rejected on most of the surface.
    let wrong = torus
        .vertices
        .iter()
        .filter(|v| angle_between(implicit_normal(v.position), [0.0, 0.0, 1.0]) > 0.1)
        .count();
    assert!(wrong > torus.vertices.len() / 2, "{wrong}");
}

/// A lit sweep small enough for a test: 48² target, coarse tori, one frame per cell.
fn tiny(
    objects: Vec<usize>,
    lights: Vec<usize>,
    strategies: Vec<Strategy>,
) -> LightingBenchOptions {
    LightingBenchOptions {
        grid: BenchOptions {
            objects,
            strategies,
            sides: 8,
            rings: 6,
            width: 48,
            height: 48,
            frames: 1,
            warmup: 0,
            progress: false,
            ..BenchOptions::quick()
        },
        lights,
    }
}

/// The buffer-object paths inline and on two recording threads draw every torus with its own
/// lit state (per-object materials borrowed by the threaded draws): the same image as the
/// first, inline static VBO, for every light count and frequency.
#[test]
fn lit_frames_render_alike_through_buffer_objects_inline_and_on_threads() {
    common::gpu(|r| {
        let mut options = tiny(
            vec![5],
            vec![0, 3],
            vec![
                Strategy::VboStatic,
                Strategy::VboDynamic,
                Strategy::VboStream,
            ],
        );
        options.grid.threads = vec![0, 2];
        let report = lighting::run(r, &options).expect("lighting bench runs");
        // 2 variants × 3 strategies × (unlit + 2 frequencies × 2 light counts).
        assert_eq!(report.cells.len(), 2 * 3 * 5);
        for cell in &report.cells {
            assert!(
                cell.identical,
                "{:?} [{}] {:?}: {} pixels differ",
                cell.measured.strategy,
                cell.measured.variant.label(),
                cell.lit,
                cell.differing_pixels
            );
        }
        // Lit draws stream their blocks (each torus a new material), unlit ones bind the
        // default copies.
        for cell in &report.cells {
            assert_eq!(cell.lit.is_some(), cell.bytes_streamed > 0, "{cell:?}");
        }
    });
}

/// Immediate mode, client arrays and display lists send the torus's normals too (glNormal3f,
/// GL_NORMAL_ARRAY), so their lit frames must be the VBO's.
#[test]
fn lit_frames_render_alike_through_every_data_path() {
    common::gpu(|r| {
        let options = tiny(vec![3], vec![2], Strategy::ALL.to_vec());
        let report = lighting::run(r, &options).expect("lighting bench runs");
        let differing: Vec<String> = report
            .cells
            .iter()
            .filter(|c| !c.identical)
            .map(|c| {
                format!(
                    "{:?} {:?}: {} pixels",
                    c.measured.strategy, c.lit, c.differing_pixels
                )
            })
            .collect();
        assert!(differing.is_empty(), "{differing:#?}");
    });
}

fn ashlar_bench(args: &[&str], out: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .arg("bench")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("run ashlar")
}

#[test]
fn the_cli_lighting_suite_reports_every_cell_against_the_unlit_frame() {
    let dir = tempfile::tempdir().expect("temp dir");
    let lights = [0u64, 1, 2];
    let result = ashlar_bench(
        &[
            "lighting",
            "--objects",
            "1,4",
            "--lights",
            "0,1,2",
            "--sides",
            "4",
            "--rings",
            "3",
            "--size",
            "32x32",
            "--frames",
            "2",
            "--warmup",
            "0",
        ],
        dir.path(),
    );
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("cost per added light"), "{stdout}");
    assert!(stdout.contains("each torus its own material"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("lighting.json")).expect("json"))
            .expect("valid JSON");
    let cells = json["cells"].as_array().expect("cells");
    // Per object count: the unlit frame, then gouraud and phong at each light count.
    let mut expected = BTreeSet::new();
    for objects in [1u64, 4] {
        expected.insert((objects, "unlit".to_owned(), None));
        for frequency in ["gouraud", "phong"] {
            for &n in &lights {
                expected.insert((objects, frequency.to_owned(), Some(n)));
            }
        }
    }
    let mut seen = BTreeSet::new();
    for cell in cells {
        let objects = cell["objects"].as_u64().expect("objects");
        let (shading, n) = match &cell["lit"] {
            serde_json::Value::Null => ("unlit".to_owned(), None),
            lit => (
                lit["frequency"].as_str().expect("frequency").to_owned(),
                Some(lit["lights"].as_u64().expect("lights")),
            ),
        };
        let ratio = cell["ratio_to_unlit"].as_f64().expect("ratio");
        assert!(ratio.is_finite() && ratio > 0.0, "{cell}");
        if n.is_none() {
            assert_eq!(ratio, 1.0, "the unlit frame is its own baseline: {cell}");
        }
        let frame = &cell["frame"];
        let (min, median, max) = (
            frame["min_ms"].as_f64().expect("min"),
            frame["median_ms"].as_f64().expect("median"),
            frame["max_ms"].as_f64().expect("max"),
        );
        assert!(0.0 < min && min <= median && median <= max, "{cell}");
        assert_eq!(
            cell["draws"].as_u64(),
            Some(objects * 3),
            "3 strips per torus: {cell}"
        );
        assert!(cell["identical"].as_bool().expect("identical"), "{cell}");
        assert!(seen.insert((objects, shading, n)), "a cell twice: {cell}");
    }
    assert_eq!(seen, expected);
    let costs = json["light_costs"].as_array().expect("light_costs");
    assert_eq!(
        costs.len(),
        2 * 2,
        "per object count and frequency: {costs:?}"
    );
    for cost in costs {
        for key in ["ms_per_light", "ratio_per_light"] {
            assert!(cost[key].as_f64().is_some_and(f64::is_finite), "{cost}");
        }
    }
    let csv = std::fs::read_to_string(dir.path().join("lighting.csv")).expect("csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    assert_eq!(
        &header[..7],
        [
            "strategy",
            "recycle",
            "threads",
            "frames_in_flight",
            "objects",
            "shading",
            "lights"
        ]
    );
    assert_eq!(header.last(), Some(&"ratio_to_unlit"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), expected.len());
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        if row[5] == "unlit" {
            assert_eq!((row[6], row[row.len() - 1]), ("", "1.0000"), "{row:?}");
        }
    }
    let plot = image::open(dir.path().join("lighting.png")).expect("a PNG plot");
    assert_eq!((plot.width(), plot.height()), (960, 640));
}

#[test]
fn lighting_flags_belong_to_the_lighting_suite() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (args, flag) in [
        (vec!["lighting", "--layers", "2"], "--layers"),
        (vec!["--lights", "2"], "--lights"),
        (vec!["techniques", "--lights", "1"], "--lights"),
    ] {
        let result = ashlar_bench(&args, dir.path());
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
    }
    // GL_MAX_LIGHTS is 8: a ninth light is an error, not a silently shorter sweep.
    let result = ashlar_bench(&["lighting", "--lights", "9", "--objects", "1"], dir.path());
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("lights") && stderr.contains("0..=8"),
        "{stderr}"
    );
}
