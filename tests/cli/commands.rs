//! The `ashlar` binary end to end: exit codes, messages, and that a failed render never
//! touches an existing output file.

use std::path::Path;
use std::process::Command;

fn ashlar() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ashlar"))
}

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

#[test]
fn render_writes_a_png_of_the_requested_size() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("triangle.png");
    let status = ashlar()
        .args(["render"])
        .arg(repo("scenes/triangle.toml"))
        .arg("-o")
        .arg(&out)
        .args(["--size", "64x48"])
        .output()
        .expect("run ashlar");
    assert!(
        status.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let image = image::open(&out).expect("a PNG").to_rgba8();
    assert_eq!(image.dimensions(), (64, 48));
    // Corners show the clear colour [0.1, 0.1, 0.15]; the centre is inside the triangle.
    assert_eq!(image.get_pixel(0, 0).0, [26, 26, 38, 255]);
    assert_ne!(image.get_pixel(32, 28).0, [26, 26, 38, 255]);
}

#[test]
fn a_bad_scene_fails_cleanly_and_leaves_the_output_alone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("keep.png");
    std::fs::write(&out, b"previous contents").expect("write sentinel");
    for bad in [
        "tests/scenes/bad/nan_vertex.toml",
        "tests/scenes/bad/line_width_beyond_device.toml",
    ] {
        let result = ashlar()
            .arg("render")
            .arg(repo(bad))
            .arg("-o")
            .arg(&out)
            .output()
            .expect("run ashlar");
        assert_eq!(result.status.code(), Some(1), "{bad}");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(
            stderr.starts_with("error: ") && stderr.contains(bad),
            "{bad}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(
            std::fs::read(&out).expect("sentinel still there"),
            b"previous contents"
        );
    }
    // No temporary file is left behind either.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).expect("list").collect();
    assert_eq!(leftovers.len(), 1);
}

#[test]
fn bad_arguments_are_usage_errors() {
    for args in [
        vec!["render", "x.toml", "-o", "y.png", "--size", "0x10"],
        vec!["render", "x.toml"],
        vec!["frobnicate"],
    ] {
        let result = ashlar().args(&args).output().expect("run ashlar");
        assert_eq!(result.status.code(), Some(2), "{args:?}");
    }
    let result = ashlar()
        .args(["render", "/nonexistent/scene.toml", "-o", "/tmp/never.png"])
        .output()
        .expect("run ashlar");
    assert_eq!(result.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&result.stderr).contains("/nonexistent/scene.toml: cannot read")
    );
}

#[test]
fn info_json_lists_the_devices() {
    let result = ashlar()
        .args(["info", "--json"])
        .output()
        .expect("run ashlar");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let value: serde_json::Value = serde_json::from_slice(&result.stdout).expect("JSON");
    let devices = value["devices"].as_array().expect("devices array");
    assert!(!devices.is_empty());
    let selected = value["selected"].as_u64().expect("selected index");
    assert!(devices
        .iter()
        .any(|d| d["index"].as_u64() == Some(selected)));
    assert!(devices[0]["limits"]["max_image_dimension_2d"]
        .as_u64()
        .is_some_and(|n| n >= 4096));
    // GL's figures the fixed-function state is sized by: at least GL 1.x's minimums.
    assert!(value["gl_max_lights"].as_u64().is_some_and(|n| n >= 8));
    assert!(value["gl_max_clip_planes"].as_u64().is_some_and(|n| n >= 6));
    // Texturing: Vulkan's guaranteed minimum 3D size, the lead's two units, the optional paths.
    assert_eq!(value["gl_max_texture_units"].as_u64(), Some(2));
    let limits = &devices[0]["limits"];
    assert!(limits["max_image_dimension_3d"]
        .as_u64()
        .is_some_and(|n| n >= 256));
    assert!(devices[0]["features"]["custom_border_colors"].is_boolean());
    let table = ashlar().arg("info").output().expect("run ashlar");
    let table = String::from_utf8_lossy(&table.stdout);
    assert!(table.contains("fillModeNonSolid") && table.contains("GL_MAX_LIGHTS"));
    assert!(table.contains("samplerAnisotropy") && table.contains("customBorderColors"));
}

#[test]
fn an_unknown_device_selector_names_the_available_devices() {
    let result = ashlar()
        .args(["--device", "no-such-gpu", "info"])
        .output()
        .expect("run ashlar");
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("\"no-such-gpu\" matches no device; available: 0:"),
        "{stderr}"
    );
}

/// A closed cube [-1, 1]³ as OBJ, counter-clockwise outside.
fn cube_obj(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("cube.obj");
    let mut text = String::new();
    for z in [-1, 1] {
        for y in [-1, 1] {
            for x in [-1, 1] {
                text.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    // Vertex (x, y, z) is 1 + (x > 0) + 2 (y > 0) + 4 (z > 0).
    for face in [
        "1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6",
    ] {
        text.push_str(&format!("f {face}\n"));
    }
    std::fs::write(&path, text).expect("write cube");
    path
}

#[test]
fn ray_lists_one_line_per_ray_and_every_accelerator_agrees() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cube = cube_obj(dir.path());
    let rays = dir.path().join("rays.csv");
    std::fs::write(
        &rays,
        "# comment\n0,0,5,0,0,-1\n0.5,0.25,-4,0,0,1\n3,3,3,1,0,0\n",
    )
    .expect("rays");
    let mut outputs = Vec::new();
    for accel in ["none", "aabsp", "bsp"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
            .args(["ray"])
            .arg(&cube)
            .arg("--rays")
            .arg(&rays)
            .args(["--accel", accel])
            .output()
            .expect("run ashlar");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        outputs.push(String::from_utf8_lossy(&out.stdout).into_owned());
    }
    assert!(outputs.iter().all(|o| *o == outputs[0]), "{outputs:?}");
    let lines: Vec<&str> = outputs[0].lines().collect();
    assert_eq!(lines[0], "index,hit,t,triangle,u,v");
    assert_eq!(lines.len(), 4);
    // The first ray meets the top face z = 1 after 4 units, the second the bottom after 3.
    let t = |line: &str| line.split(',').nth(2).and_then(|v| v.parse::<f32>().ok());
    assert!(lines[1].starts_with("0,1,") && (t(lines[1]).unwrap_or(0.0) - 4.0).abs() < 1e-5);
    assert!(lines[2].starts_with("1,1,") && (t(lines[2]).unwrap_or(0.0) - 3.0).abs() < 1e-5);
    assert_eq!(lines[3], "2,0,,,,");

    std::fs::write(&rays, "0,0,5,0,0\n").expect("rays");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .arg("ray")
        .arg(&cube)
        .arg("--rays")
        .arg(&rays)
        .output()
        .expect("run ashlar");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("rays.csv:1") && err.contains("got 5"),
        "{err}"
    );
}

#[test]
fn sweep_reports_the_first_contact_of_a_sphere() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cube = cube_obj(dir.path());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .arg("sweep")
        .arg(&cube)
        .args(["--shape", "sphere:0.5", "--from", "0,0,5", "--to", "0,0,-5"])
        .output()
        .expect("run ashlar");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The sphere touches the top face when its centre is at z = 1.5: t = 3.5 / 10.
    let t: f32 = text
        .split("t = ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(f32::NAN);
    assert!((t - 0.35).abs() < 1e-4, "{text}");
    let miss = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .arg("sweep")
        .arg(&cube)
        .args(["--shape", "point", "--from", "3,0,5", "--to", "3,0,-5"])
        .output()
        .expect("run ashlar");
    assert_eq!(String::from_utf8_lossy(&miss.stdout).trim(), "no contact");
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
        .arg("sweep")
        .arg(&cube)
        .args(["--shape", "blob:1", "--from", "0,0,0", "--to", "1,1,1"])
        .output()
        .expect("run ashlar");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sphere:R"));
}

#[test]
fn mesh_commands_write_what_they_print() {
    use ashlar::mesh::{load, strip, LoadOptions};
    let dir = tempfile::tempdir().expect("temp dir");
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bunny.obj");
    let original = load(&bunny, &LoadOptions::default()).expect("bunny").mesh;
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ashlar"))
            .arg("mesh")
            .args(args)
            .output()
            .expect("run ashlar");
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let b = bunny.to_str().expect("utf-8 path");
    let (ok, stats, _) = run(&["stats", b]);
    assert!(
        ok && stats.contains("1839 vertices, 3674 triangles") && stats.contains("ACMR"),
        "{stats}"
    );

    let optimized = dir.path().join("opt.obj");
    let (ok, text, err) = run(&["optimize", b, "-o", optimized.to_str().expect("utf-8")]);
    assert!(ok, "{err}");
    assert!(text.contains("after:"), "{text}");
    let reordered = load(&optimized, &LoadOptions::default())
        .expect("written OBJ loads")
        .mesh;
    assert_eq!(
        reordered.positions, original.positions,
        "vertex numbering kept"
    );
    assert_eq!(
        ashlar::mesh::indexed::canonical_triangle_set(&reordered.triangles),
        ashlar::mesh::indexed::canonical_triangle_set(&original.triangles)
    );

    let strips_file = dir.path().join("strips.txt");
    let (ok, _, err) = run(&["strip", b, "-o", strips_file.to_str().expect("utf-8")]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&strips_file).expect("strips");
    let mut triangles = Vec::new();
    for line in text.lines() {
        let s: Vec<u32> = line
            .split_whitespace()
            .map(|v| v.parse().expect("index"))
            .collect();
        triangles.extend(strip::expand_strip(&s, None));
    }
    assert_eq!(
        ashlar::mesh::indexed::canonical_triangle_set(&triangles),
        ashlar::mesh::indexed::canonical_triangle_set(&original.triangles)
    );

    let simplified = dir.path().join("half.ply");
    let (ok, text, err) = run(&[
        "simplify",
        b,
        "--ratio",
        "0.5",
        "-o",
        simplified.to_str().expect("utf-8"),
    ]);
    assert!(ok && text.contains("Hausdorff"), "{text}{err}");
    let half = load(&simplified, &LoadOptions::default())
        .expect("written PLY loads")
        .mesh;
    assert!(
        half.triangles.len() <= original.triangles.len() / 2 + 2,
        "{}",
        half.triangles.len()
    );
    let (ok, _, err) = run(&["simplify", b, "--ratio", "1.5"]);
    assert!(!ok && err.contains("--ratio"), "{err}");
    let (ok, _, err) = run(&[
        "optimize",
        b,
        "-o",
        dir.path().join("x.stl").to_str().expect("utf-8"),
    ]);
    assert!(!ok && err.contains(".obj or .ply"), "{err}");
}
