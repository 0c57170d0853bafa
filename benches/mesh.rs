//! The project's mesh algorithms (SPEC T2–T4) side by side with meshoptimizer's, in one run.
//!
//! Timed with criterion, per mesh: `strip/{ours,meshopt}` (the SGI stripifier vs
//! `meshopt::stripify` on the triangle list as loaded), `vcache/{ours,meshopt}` (Forsyth's
//! ordering vs `meshopt::optimize_vertex_cache`) and `simplify50/{ours,meshopt}` (QEM edge
//! collapse to half the triangles vs `meshopt::simplify`). Meshes: the dragon at res4 (from
//! `tests/data/`) and, when `../shared/data/` has them, res3 and res2 (the run says when they
//! are absent); bunny and teapot join the quality table only.
//!
//! After criterion's own report a summary prints, from the same measurement samples, the
//! median time per call and the ratio ours/meshopt (above 1: ours is slower), then the quality
//! of the results: ACMR at FIFO 16 and 32, strip index counts (primitive restart), and
//! simplification to 50/10/1 % with the sampled symmetric Hausdorff distance (relative to the
//! bounding-box diagonal) and our largest QEM cost, with the ratio ours/meshopt.
//!
//! Run with `cargo bench --bench mesh` (a few minutes with res2 present).

#![allow(clippy::unwrap_used)]

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use ashlar::mesh::cache::{forsyth_order, simulate, CachePolicy};
use ashlar::mesh::simplify::{hausdorff_distance, simplify, SimplifyOptions};
use ashlar::mesh::strip::{stripify, StripOptions, RESTART};
use ashlar::mesh::{load, LoadOptions, TriMesh};
use criterion::Criterion;

const SAMPLE_SIZE: usize = 10;
const WARM_UP: Duration = Duration::from_millis(500);
const MEASUREMENT: Duration = Duration::from_secs(2);

/// Time per call of every measurement sample, by benchmark id.
#[derive(Default)]
struct Samples(RefCell<BTreeMap<String, Vec<Duration>>>);

impl Samples {
    fn record(&self, id: &str, iters: u64, total: Duration) {
        self.0
            .borrow_mut()
            .entry(id.to_owned())
            .or_default()
            .push(total.div_f64(iters.max(1) as f64));
    }

    /// Median over the last `SAMPLE_SIZE` records (criterion's measurement; earlier calls are
    /// its warm-up).
    fn median(&self, id: &str) -> Option<Duration> {
        let map = self.0.borrow();
        let all = map.get(id)?;
        let mut v = all[all.len().saturating_sub(SAMPLE_SIZE)..].to_vec();
        v.sort();
        v.get(v.len() / 2).copied()
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load_mesh(path: &PathBuf) -> TriMesh {
    load(path, &LoadOptions::default()).unwrap().mesh
}

fn meshopt_positions(m: &TriMesh) -> Vec<[f32; 3]> {
    m.positions.iter().map(|p| p.to_array()).collect()
}

fn meshopt_simplify(m: &TriMesh, pos: &[[f32; 3]], target: usize) -> (Vec<u32>, f32) {
    let adapter = meshopt::VertexDataAdapter::new(meshopt::typed_to_bytes(pos), 12, 0).unwrap();
    let mut err = 0.0;
    let out = meshopt::simplify(
        &m.indices(),
        &adapter,
        target * 3,
        1.0,
        meshopt::SimplifyOptions::None,
        Some(&mut err),
    );
    (out, err)
}

fn ours_simplify(m: &TriMesh, target: usize) -> ashlar::mesh::simplify::ProgressiveMesh {
    simplify(
        m,
        &SimplifyOptions {
            target_triangles: Some(target),
            ..SimplifyOptions::default()
        },
    )
    .unwrap()
}

fn with_triangles(m: &TriMesh, indices: &[u32]) -> TriMesh {
    TriMesh {
        positions: m.positions.clone(),
        triangles: indices.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        normals: None,
    }
}

fn bench_mesh(c: &mut Criterion, samples: &Samples, name: &str, mesh: &TriMesh) {
    let idx = mesh.indices();
    let n = mesh.positions.len();
    let pos = meshopt_positions(mesh);
    let half = mesh.triangles.len() / 2;
    let mut g = c.benchmark_group(name);
    g.sample_size(SAMPLE_SIZE)
        .warm_up_time(WARM_UP)
        .measurement_time(MEASUREMENT);
    let mut run = |id: &str, f: &mut dyn FnMut()| {
        let key = format!("{name}/{id}");
        g.bench_function(id, |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    f();
                }
                let d = t.elapsed();
                samples.record(&key, iters, d);
                d
            })
        });
    };
    run("strip/ours", &mut || {
        std::hint::black_box(stripify(&mesh.triangles, &StripOptions::default()));
    });
    run("strip/meshopt", &mut || {
        std::hint::black_box(meshopt::stripify(&idx, n, RESTART).unwrap());
    });
    run("vcache/ours", &mut || {
        std::hint::black_box(forsyth_order(&mesh.triangles));
    });
    run("vcache/meshopt", &mut || {
        std::hint::black_box(meshopt::optimize_vertex_cache(&idx, n));
    });
    run("simplify50/ours", &mut || {
        std::hint::black_box(ours_simplify(mesh, half));
    });
    run("simplify50/meshopt", &mut || {
        std::hint::black_box(meshopt_simplify(mesh, &pos, half));
    });
    g.finish();
}

fn quality(name: &str, mesh: &TriMesh) {
    let idx = mesh.indices();
    let n = mesh.positions.len();
    let ours: Vec<u32> = forsyth_order(&mesh.triangles)
        .into_iter()
        .flatten()
        .collect();
    let theirs = meshopt::optimize_vertex_cache(&idx, n);
    for size in [16usize, 32] {
        let a = simulate(&ours, size, CachePolicy::Fifo).acmr();
        let b = simulate(&theirs, size, CachePolicy::Fifo).acmr();
        println!(
            "{name:12} ACMR FIFO {size}: ours {a:.3}, meshopt {b:.3}, ratio {:.3}",
            a / b
        );
    }
    let s = stripify(&mesh.triangles, &StripOptions::default());
    let ours_idx = s.restart_indices();
    let mo = meshopt::stripify(&idx, n, RESTART).unwrap();
    let mo_opt = meshopt::stripify(&theirs, n, RESTART).unwrap();
    let strips = |v: &[u32]| v.split(|&i| i == RESTART).count();
    println!(
        "{name:12} strips: ours {} strips / {} indices; meshopt {} / {} on the input order, {} / {} \
         after its cache optimisation; index ratio ours/meshopt {:.3} and {:.3}",
        s.strips.len(),
        ours_idx.len(),
        strips(&mo),
        mo.len(),
        strips(&mo_opt),
        mo_opt.len(),
        ours_idx.len() as f64 / mo.len() as f64,
        ours_idx.len() as f64 / mo_opt.len() as f64
    );
    let (lo, hi) = mesh.bounds().unwrap();
    let diag = f64::from((hi - lo).length());
    let pos = meshopt_positions(mesh);
    for fraction in [0.5, 0.1, 0.01] {
        let target = ((fraction * mesh.triangles.len() as f64) as usize).max(1);
        let t = Instant::now();
        let pm = ours_simplify(mesh, target);
        let t_ours = t.elapsed();
        let t = Instant::now();
        let (mo, mo_err) = meshopt_simplify(mesh, &pos, target);
        let t_mo = t.elapsed();
        let ours_mesh = pm.mesh();
        let mo_mesh = with_triangles(mesh, &mo);
        let h_ours = hausdorff_distance(mesh, &ours_mesh) / diag;
        let h_mo = hausdorff_distance(mesh, &mo_mesh) / diag;
        println!(
            "{name:12} simplify {:>4.0} %: ours {} triangles, Hausdorff {h_ours:.5}, QEM {:.3e}, \
             {:.1} ms; meshopt {} triangles, Hausdorff {h_mo:.5}, its relative error {mo_err:.3e}, {:.1} ms; \
             Hausdorff ratio {:.2}, time ratio {:.2}",
            fraction * 100.0,
            ours_mesh.triangles.len(),
            pm.error_at(pm.level()),
            t_ours.as_secs_f64() * 1e3,
            mo_mesh.triangles.len(),
            t_mo.as_secs_f64() * 1e3,
            h_ours / h_mo,
            t_ours.as_secs_f64() / t_mo.as_secs_f64()
        );
    }
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    let samples = Samples::default();
    let mut timed: Vec<(String, TriMesh)> = vec![(
        "dragon-res4".into(),
        load_mesh(&root().join("tests/data/dragon_vrip_res4.ply.gz")),
    )];
    for res in ["res3", "res2"] {
        let p = root().join(format!("../shared/data/dragon_vrip_{res}.ply.gz"));
        if p.exists() {
            timed.push((format!("dragon-{res}"), load_mesh(&p)));
        } else {
            println!("dragon {res}: {} absent, skipped", p.display());
        }
    }
    for (name, mesh) in &timed {
        bench_mesh(&mut criterion, &samples, name, mesh);
    }
    criterion.final_summary();

    println!("\nTimes (median per call) and ratio ours/meshopt, same run:");
    for (name, _) in &timed {
        for op in ["strip", "vcache", "simplify50"] {
            let ours = samples.median(&format!("{name}/{op}/ours"));
            let theirs = samples.median(&format!("{name}/{op}/meshopt"));
            if let (Some(a), Some(b)) = (ours, theirs) {
                println!(
                    "{name:12} {op:10}: ours {:9.3} ms, meshopt {:9.3} ms, ratio {:6.2}",
                    a.as_secs_f64() * 1e3,
                    b.as_secs_f64() * 1e3,
                    a.as_secs_f64() / b.as_secs_f64()
                );
            }
        }
    }
    println!("\nQuality:");
    let mut all = vec![
        (
            "bunny".to_string(),
            load_mesh(&root().join("tests/data/bunny.obj")),
        ),
        (
            "teapot".to_string(),
            load_mesh(&root().join("tests/data/teapot.obj")),
        ),
    ];
    all.extend(timed);
    for (name, mesh) in &all {
        quality(name, mesh);
    }
}
