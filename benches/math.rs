//! Fast paths of the transformation chapter against the general ones (SPEC M3, M6, M7):
//! the rigid-body inverse (3.18/3.20) vs the general 4×4 inverse, quaternion point rotation
//! q p q⁻¹ (3.52) vs the same rotation as a matrix, and CPU vertex blending (3.69) of 1 M
//! vertices with 1 and 4 influences. The summary prints each fast path's time as a ratio to
//! its general counterpart measured in the same run.
//!
//! Run with `cargo bench --bench math`.

use std::hint::black_box;
use std::time::Instant;

use ashlar::math::{self, Bone, Skeleton, SkinWeights};
use criterion::{Criterion, Throughput};
use glam::{Mat4, Quat, Vec3};

const POINTS: usize = 4096;
const SKINNED: usize = 1_000_000;

fn rigid() -> Mat4 {
    Mat4::from_rotation_translation(
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        Vec3::new(1.0, -2.0, 3.0),
    )
}

/// Median seconds per call of `f` over a few rounds (for the ratio table).
fn seconds(mut f: impl FnMut()) -> f64 {
    let mut rounds: Vec<f64> = (0..7)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[rounds.len() / 2]
}

fn skin_input(influences: usize) -> (Skeleton, Vec<Vec3>, SkinWeights, Vec<Mat4>) {
    let bones: Vec<Bone> = (0..8)
        .map(|i: usize| Bone {
            bind: Mat4::from_translation(Vec3::new(i as f32, 0.0, 0.0)),
            parent: i.checked_sub(1),
        })
        .collect();
    let skeleton = Skeleton::new(bones).expect("skeleton");
    let positions: Vec<Vec3> = (0..SKINNED)
        .map(|i| Vec3::new((i % 800) as f32 * 0.01, (i / 800 % 100) as f32 * 0.01, 0.0))
        .collect();
    let pairs: Vec<Vec<(u32, f32)>> = (0..SKINNED)
        .map(|i| {
            (0..influences)
                .map(|k| (((i + k) % 8) as u32, 1.0))
                .collect()
        })
        .collect();
    let weights = SkinWeights::new(8, &pairs).expect("weights");
    let pose: Vec<Mat4> = (0..8)
        .map(|i| Mat4::from_translation(Vec3::X) * Mat4::from_rotation_z(0.1 * i as f32))
        .collect();
    (skeleton, positions, weights, pose)
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let m = rigid();
    let mut group = c.benchmark_group("inverse");
    group.bench_function("rigid (3.18)", |b| {
        b.iter(|| math::try_rigid_inverse(black_box(m), math::DEFAULT_TOLERANCE))
    });
    group.bench_function("general (glam)", |b| b.iter(|| black_box(m).inverse()));
    group.bench_function("cheapest valid (3.1.6)", |b| {
        b.iter(|| math::try_inverse(black_box(m), math::DEFAULT_TOLERANCE))
    });
    group.finish();

    let q = Quat::from_axis_angle(Vec3::new(0.3, 1.0, -0.2).normalize(), 1.1);
    let r = Mat4::from_quat(q);
    let points: Vec<Vec3> = (0..POINTS).map(|i| Vec3::splat(i as f32 * 0.001)).collect();
    let mut group = c.benchmark_group("rotate points");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function("quaternion q p q^-1 (3.52)", |b| {
        b.iter(|| {
            points
                .iter()
                .map(|&p| math::rotate_point(black_box(q), p))
                .sum::<Vec3>()
        })
    });
    group.bench_function("matrix", |b| {
        b.iter(|| {
            points
                .iter()
                .map(|&p| black_box(r).transform_point3(p))
                .sum::<Vec3>()
        })
    });
    group.finish();

    let one = skin_input(1);
    let four = skin_input(4);
    let mut group = c.benchmark_group("blend 1M vertices (CPU)");
    group.sample_size(10);
    group.throughput(Throughput::Elements(SKINNED as u64));
    for (name, (skeleton, positions, weights, pose)) in
        [("1 influence", &one), ("4 influences", &four)]
    {
        group.bench_function(name, |b| {
            b.iter(|| skeleton.blend_positions(positions, weights, pose))
        });
    }
    group.finish();

    // Ratios measured in this run, fast path / general path.
    let n = 100_000;
    let rigid_s = seconds(|| {
        for _ in 0..n {
            black_box(math::try_rigid_inverse(black_box(m), math::DEFAULT_TOLERANCE).ok());
        }
    });
    let general_s = seconds(|| {
        for _ in 0..n {
            black_box(black_box(m).inverse());
        }
    });
    let quat_s = seconds(|| {
        black_box(
            points
                .iter()
                .map(|&p| math::rotate_point(q, p))
                .sum::<Vec3>(),
        );
    });
    let matrix_s = seconds(|| {
        black_box(points.iter().map(|&p| r.transform_point3(p)).sum::<Vec3>());
    });
    let blend1 = seconds(|| {
        black_box(one.0.blend_positions(&one.1, &one.2, &one.3).ok());
    });
    let blend4 = seconds(|| {
        black_box(four.0.blend_positions(&four.1, &four.2, &four.3).ok());
    });
    println!("\nsummary (median of 7 rounds, this run)");
    println!("{:<44} {:>12} {:>8}", "path", "ns/item", "ratio");
    println!(
        "{:<44} {:>12.2} {:>8.2}",
        "rigid inverse / general inverse",
        rigid_s / n as f64 * 1e9,
        rigid_s / general_s
    );
    println!(
        "{:<44} {:>12.2} {:>8}",
        "general inverse (baseline)",
        general_s / n as f64 * 1e9,
        "1.00"
    );
    println!(
        "{:<44} {:>12.2} {:>8.2}",
        "quaternion rotation / matrix",
        quat_s / POINTS as f64 * 1e9,
        quat_s / matrix_s
    );
    println!(
        "{:<44} {:>12.2} {:>8}",
        "matrix rotation (baseline)",
        matrix_s / POINTS as f64 * 1e9,
        "1.00"
    );
    println!(
        "{:<44} {:>12.2} {:>8.2}",
        "blend, 4 influences / 1 influence",
        blend4 / SKINNED as f64 * 1e9,
        blend4 / blend1
    );
    println!(
        "{:<44} {:>12.2} {:>8}",
        "blend, 1 influence (baseline)",
        blend1 / SKINNED as f64 * 1e9,
        "1.00"
    );
}
