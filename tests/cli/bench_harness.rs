//! `ashlar bench`: every strategy renders the same image for the same scene (pixel-exact),
//! the sweep reports every cell, and the CLI writes its table, JSON, CSV and plot.

use crate::common;

use ashlar::bench::{self, BenchOptions, Strategy};
use ashlar::gpu::CommandRecycle;

#[test]
fn every_strategy_renders_the_baseline_image() {
    common::gpu(|r| {
        let options = BenchOptions {
            objects: vec![1, 12],
            frames: 2,
            warmup: 1,
            progress: false,
            ..BenchOptions::quick()
        };
        let report = bench::run(r, &options).expect("bench runs");
        assert_eq!(report.cells.len(), 2 * Strategy::ALL.len());
        for cell in &report.cells {
            assert!(
                cell.identical,
                "{:?} with {} objects differs from vbo_static",
                cell.measured.strategy, cell.measured.objects
            );
            assert!(cell.measured.draws >= cell.measured.objects, "{cell:?}");
            assert!(
                cell.measured.frame.min_ms <= cell.measured.frame.median_ms
                    && cell.measured.frame.median_ms <= cell.measured.frame.max_ms
            );
        }
        let csv = bench::csv(&report);
        assert_eq!(csv.lines().count(), 1 + report.cells.len());
        assert!(bench::table(&report).contains("list_secondary"));
    });
}

#[test]
fn the_cli_writes_table_json_csv_and_plot() {
    let dir = tempfile::tempdir().expect("temp dir");
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .args([
            "bench",
            "--quick",
            "--objects",
            "1,4",
            "--frames",
            "1",
            "--warmup",
            "0",
            "--strategies",
            "vbo-static,immediate",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .expect("run ashlar");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains("vbo_static") && stdout.contains("immediate"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("bench.json")).expect("json"))
            .expect("valid JSON");
    assert_eq!(json["cells"].as_array().map(Vec::len), Some(4));
    assert!(std::fs::read_to_string(dir.path().join("bench.csv"))
        .expect("csv")
        .starts_with("strategy,recycle,threads,frames_in_flight,objects"));
    let plot = image::open(dir.path().join("bench.png")).expect("a PNG plot");
    assert_eq!((plot.width(), plot.height()), (960, 640));
}

#[test]
fn the_techniques_suite_times_every_technique_against_its_plain_scene() {
    let dir = tempfile::tempdir().expect("temp dir");
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .args([
            "bench",
            "techniques",
            "--sizes",
            "48",
            "--layers",
            "1,2",
            "--frames",
            "1",
            "--warmup",
            "0",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .expect("run ashlar");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("one more peeling layer"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("techniques.json")).expect("json"))
            .expect("valid JSON");
    let cells = json["cells"].as_array().expect("cells");
    // Three scenes: mirror (plain, stencil, none), shadow (same), quads (plain, sorted, the
    // two fixed layer counts, the early end).
    assert_eq!(cells.len(), 11, "{cells:?}");
    let layers: Vec<u64> = cells
        .iter()
        .filter(|c| {
            c["technique"]
                .as_str()
                .is_some_and(|t| t.starts_with("peel"))
        })
        .map(|c| c["layers_drawn"].as_u64().unwrap_or(0))
        .collect();
    // Two crossing quads: 2 layers, and the early end stops at the empty third.
    assert_eq!(layers, vec![1, 2, 3]);
    for (args, flag) in [
        (vec!["bench", "techniques", "--objects", "3"], "--objects"),
        (vec!["bench", "--layers", "2"], "--layers"),
    ] {
        let result = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .expect("run ashlar");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
    }
}

/// With three frames in flight the CPU records ahead of the GPU: per-frame updates (dynamic
/// and stream buffers, the display-list matrix ring, timestamp pools) must not race, which
/// validation with synchronization checks, and the images stay the baseline's.
#[test]
fn frames_in_flight_keep_every_strategy_correct() {
    common::gpu(|r| {
        let options = BenchOptions {
            objects: vec![8],
            frames: 4,
            warmup: 1,
            frames_in_flight: vec![3],
            progress: false,
            ..BenchOptions::quick()
        };
        let report = bench::run(r, &options).expect("bench runs");
        for cell in &report.cells {
            assert!(
                cell.identical,
                "{:?}: {} pixels differ",
                cell.measured.strategy, cell.differing_pixels
            );
        }
    });
}

/// The submission variants (every recycle mode, inline vs two recording threads) are swept
/// as cells of their own; thread-recorded cells exist only for buffer-object strategies, and
/// every cell renders the baseline's image.
#[test]
fn submission_variants_are_swept_and_render_the_baseline_image() {
    common::gpu(|r| {
        let options = BenchOptions {
            objects: vec![1, 6],
            frames: 2,
            warmup: 1,
            strategies: vec![
                Strategy::VboStatic,
                Strategy::Immediate,
                Strategy::VboStream,
            ],
            recycle: CommandRecycle::ALL.to_vec(),
            threads: vec![0, 2],
            frames_in_flight: vec![2],
            progress: false,
            ..BenchOptions::quick()
        };
        let report = bench::run(r, &options).expect("bench runs");
        // Per recycle mode and object count: 3 inline cells + 2 threaded (no immediate).
        assert_eq!(report.cells.len(), 3 * 2 * (3 + 2));
        assert!(
            report
                .cells
                .iter()
                .all(|c| c.measured.variant.threads == 0
                    || c.measured.strategy != Strategy::Immediate)
        );
        for cell in &report.cells {
            assert!(
                cell.identical,
                "{:?} [{}] with {} objects: {} pixels differ",
                cell.measured.strategy,
                cell.measured.variant.label(),
                cell.measured.objects,
                cell.differing_pixels
            );
        }
        let threaded = report
            .cells
            .iter()
            .filter(|c| c.measured.variant.threads == 2 && c.measured.objects == 6)
            .count();
        assert_eq!(threaded, 3 * 2);
        assert!(bench::table(&report).contains("reset-pool t2 f2"));
        // The renderer's own settings are restored.
        assert_eq!(r.command_recycle(), CommandRecycle::ResetBuffer);
    });
}

#[test]
fn out_of_range_sweeps_are_errors() {
    common::gpu(|r| {
        let base = BenchOptions {
            progress: false,
            ..BenchOptions::quick()
        };
        for (options, needle) in [
            (
                BenchOptions {
                    frames_in_flight: vec![0],
                    ..base.clone()
                },
                "frames_in_flight",
            ),
            (
                BenchOptions {
                    threads: vec![],
                    ..base.clone()
                },
                "threads",
            ),
            (
                BenchOptions {
                    frames: 0,
                    ..base.clone()
                },
                "frames",
            ),
            (
                BenchOptions {
                    sides: 2,
                    ..base.clone()
                },
                "sides",
            ),
        ] {
            let error = bench::run(r, &options).expect_err("an error");
            assert!(error.to_string().contains(needle), "{error}");
        }
    });
}
