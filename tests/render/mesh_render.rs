//! SPEC T2–T4 rendered: the bunny drawn in file order, in the cache-optimised order, as
//! degenerate-joined triangle strips and as the progressive mesh refined back to 100 % gives
//! one image, pixel for pixel (the same triangles, only their order or packing differs); a
//! 10 % LOD renders validation-clean and visibly differs. `ashlar terrain` renders the DEM.

use crate::common;

use ashlar::geometry::Primitive;
use ashlar::gpu::Vertex;
use ashlar::mesh::{cache, simplify, strip, LoadOptions, TriMesh};
use ashlar::render::{Clear, Draw, Elements, RasterState, Renderer, Target};
use common::*;
use glam::Vec3;

const SIZE: u32 = 200;

fn bunny() -> TriMesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bunny.obj");
    ashlar::mesh::load(path, &LoadOptions::default())
        .expect("bunny loads")
        .mesh
}

/// Vertices coloured by their normal (n/2 + 1/2), so any change of geometry shows.
fn vertices(mesh: &TriMesh) -> Vec<Vertex> {
    mesh.positions
        .iter()
        .zip(mesh.compute_normals())
        .map(|(p, n)| {
            Vertex::new(
                p.to_array(),
                (n * 0.5 + Vec3::splat(0.5)).extend(1.0).to_array(),
            )
        })
        .collect()
}

fn draw(
    r: &mut Renderer,
    target: &Target,
    mesh: &TriMesh,
    vertices: &[Vertex],
    primitive: Primitive,
    indices: &[u32],
) -> image::RgbaImage {
    let (lo, hi) = mesh.bounds().expect("non-empty");
    let center = (lo + hi) * 0.5;
    let radius = (hi - lo).length() * 0.5;
    let state = RasterState {
        depth_test: true,
        ..RasterState::default()
    };
    {
        let mut pass = r
            .begin_pass(
                target,
                &Clear {
                    color: Some(BLACK),
                    ..Clear::default()
                },
            )
            .expect("pass");
        pass.draw_elements(
            &Draw {
                primitive,
                vertices,
                edge_flags: None,
                modelview: ashlar::math::look_at(
                    center + Vec3::new(0.3, 0.2, 1.0).normalize() * radius * 3.0,
                    center,
                    Vec3::Y,
                ),
                projection: ashlar::math::perspective(40.0, 1.0, radius, radius * 6.0),
                state: &state,
            },
            Elements::U32(indices),
        )
        .expect("draw");
        pass.end().expect("end");
    }
    r.read_color(target).expect("readback")
}

fn flat(triangles: &[[u32; 3]]) -> Vec<u32> {
    triangles.iter().flatten().copied().collect()
}

#[test]
fn reordered_stripified_and_fully_refined_meshes_render_the_original_image() {
    let mesh = bunny();
    let verts = vertices(&mesh);
    let reordered = cache::forsyth_order(&mesh.triangles);
    let strips = strip::stripify(&mesh.triangles, &strip::StripOptions::default());
    let joined = strips.degenerate_joined();
    let mut progressive = simplify::simplify(
        &mesh,
        &simplify::SimplifyOptions {
            target_triangles: Some(mesh.triangles.len() / 10),
            ..Default::default()
        },
    )
    .expect("simplifies");
    let coarse_level = progressive.level_for_triangles(mesh.triangles.len() / 10);
    progressive.set_level(coarse_level);
    let coarse = progressive.mesh();
    progressive.set_level(0);
    let refined = progressive.mesh();
    gpu(|r| {
        let target = r.create_target(SIZE, SIZE).expect("target");
        let original = draw(
            r,
            &target,
            &mesh,
            &verts,
            Primitive::Triangles,
            &flat(&mesh.triangles),
        );
        let covered = original.pixels().filter(|p| p.0 != rgba8(BLACK)).count();
        assert!(covered > 4000, "the bunny covers {covered} pixels");
        // Strips start a triangle at another of its corners, which changes the rounding of
        // interpolated depth: where two surfaces are within an ulp (silhouette folds) a pixel
        // may flip. At most 0.1 % of the covered pixels there; the other two must be exact.
        let strip_allowed = covered / 1000;
        for (name, image, allowed) in [
            (
                "Forsyth order",
                draw(
                    r,
                    &target,
                    &mesh,
                    &verts,
                    Primitive::Triangles,
                    &flat(&reordered),
                ),
                0,
            ),
            (
                "degenerate-joined strips",
                draw(r, &target, &mesh, &verts, Primitive::TriangleStrip, &joined),
                strip_allowed,
            ),
            (
                "progressive mesh at 100 %",
                draw(
                    r,
                    &target,
                    &refined,
                    &verts,
                    Primitive::Triangles,
                    &flat(&refined.triangles),
                ),
                0,
            ),
        ] {
            let differing = original
                .pixels()
                .zip(image.pixels())
                .filter(|(a, b)| a != b)
                .count();
            assert!(
                differing <= allowed,
                "{name}: {differing} pixels differ from the original (allowed {allowed})"
            );
        }
        let lod = draw(
            r,
            &target,
            &coarse,
            &vertices(&coarse),
            Primitive::Triangles,
            &flat(&coarse.triangles),
        );
        let differing = original
            .pixels()
            .zip(lod.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            differing > 100,
            "a 10 % LOD should look different ({differing} pixels)"
        );
    });
}

#[test]
fn terrain_command_renders_the_dem_and_counts_triangles() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("terrain.png");
    let dem = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/jacksboro_dem.png");
    let run = |threshold: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
            .arg("terrain")
            .arg(&dem)
            .args([
                "--cell",
                "80",
                "--camera",
                "16000,4000,-9000",
                "--threshold",
                threshold,
                "--size",
                "160x120",
                "-o",
            ])
            .arg(&out)
            .output()
            .expect("run ashlar")
    };
    let count = |o: &std::process::Output| -> usize {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout)
            .split_whitespace()
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or(0)
    };
    let coarse = count(&run("8"));
    let fine = count(&run("2"));
    assert!(
        coarse > 100 && fine > coarse,
        "coarse {coarse}, fine {fine} triangles"
    );
    let image = image::open(&out).expect("a PNG").to_rgba8();
    let sky = image.get_pixel(0, 0).0;
    let ground = image.pixels().filter(|p| p.0 != sky).count();
    assert!(
        ground > 160 * 120 / 10,
        "the terrain covers {ground} pixels"
    );
}
