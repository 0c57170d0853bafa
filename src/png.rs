//! Writing images without ever leaving a half-written or clobbered file behind.

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `image` as PNG to `path` atomically: into a temporary file in the same directory,
/// then renamed over `path`. If anything fails, an existing `path` is left untouched.
pub fn save_atomic(image: &image::RgbaImage, path: &Path) -> Result<()> {
    let fail = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    let dir = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(fail(format!("directory {} does not exist", dir.display())));
    }
    let file_name = path
        .file_name()
        .ok_or_else(|| fail("expected a file name".into()))?
        .to_string_lossy()
        .into_owned();
    let temp = dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let written = image
        .save_with_format(&temp, image::ImageFormat::Png)
        .map_err(|e| fail(format!("cannot write PNG: {e}")));
    if let Err(error) = written {
        let _ = std::fs::remove_file(&temp);
        return Err(error);
    }
    std::fs::rename(&temp, path).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        fail(format!("cannot move the finished PNG into place: {e}"))
    })
}
