//! Writing triangle meshes as OBJ or ASCII PLY, vertex order kept, through
//! [`crate::png::write_atomic`] so a failed write never damages an existing file.

use std::fmt::Write as _;
use std::path::Path;

use super::TriMesh;

/// The mesh as Wavefront OBJ: `v` lines in vertex order, `f` lines with 1-based indices.
pub fn to_obj(mesh: &TriMesh) -> String {
    let mut out = String::with_capacity(mesh.positions.len() * 32 + mesh.triangles.len() * 24);
    let _ = writeln!(
        out,
        "# written by ashlar: {} vertices, {} triangles",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    for p in &mesh.positions {
        let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    out
}

/// The mesh as ASCII PLY with `vertex` (x, y, z) and `face` (vertex_indices) elements.
pub fn to_ply(mesh: &TriMesh) -> String {
    let mut out = String::with_capacity(mesh.positions.len() * 32 + mesh.triangles.len() * 24);
    let _ = write!(
        out,
        "ply\nformat ascii 1.0\ncomment written by ashlar\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    for p in &mesh.positions {
        let _ = writeln!(out, "{} {} {}", p.x, p.y, p.z);
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "3 {a} {b} {c}");
    }
    out
}

/// Writes OBJ (`.obj`) or PLY (`.ply`) by the path's extension.
pub fn save(mesh: &TriMesh, path: &Path) -> crate::Result<()> {
    let name = path.to_string_lossy().to_ascii_lowercase();
    let text = if name.ends_with(".obj") {
        to_obj(mesh)
    } else if name.ends_with(".ply") {
        to_ply(mesh)
    } else {
        return Err(crate::Error::Output {
            path: path.to_path_buf(),
            message: "expected an output ending in .obj or .ply".into(),
        });
    };
    crate::png::write_atomic(path, text.as_bytes())
}
