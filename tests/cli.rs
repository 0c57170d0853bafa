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
    let table = ashlar().arg("info").output().expect("run ashlar");
    assert!(String::from_utf8_lossy(&table.stdout).contains("fillModeNonSolid"));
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
