//! Writing images without ever leaving a half-written or clobbered file behind.

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `image` as a PNG through a temporary file in the same directory and a rename, so an
/// existing file at `path` is replaced only by a complete new one and kept on any failure.
pub fn save_atomic(image: &image::RgbaImage, path: &Path) -> Result<()> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: format!("cannot encode PNG: {e}"),
        })?;
    write_atomic(path, bytes.get_ref())
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename:
/// readers never see a partial file, and a failure leaves an existing file as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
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
    if let Err(e) = std::fs::write(&temp, bytes) {
        let _ = std::fs::remove_file(&temp);
        return Err(fail(format!("cannot write: {e}")));
    }
    std::fs::rename(&temp, path).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        fail(format!("cannot move the finished file into place: {e}"))
    })
}
