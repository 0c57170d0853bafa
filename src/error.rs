//! The crate's top-level error: what the CLI reports.

use std::path::PathBuf;

/// Any error of the library, by layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// From the Vulkan layer.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::Error),
    /// From a scene file.
    #[error(transparent)]
    Scene(#[from] crate::scene::Error),
    /// From loading or making a texture.
    #[error(transparent)]
    Texture(#[from] crate::render::texture::TextureError),
    /// From the modelling generators (degenerate parameters).
    #[error(transparent)]
    Geometry(#[from] crate::geometry::Error),
    /// From the math layer (e.g. invalid skinning weights).
    #[error(transparent)]
    Math(#[from] crate::math::Error),
    /// From collision detection.
    #[error(transparent)]
    Collision(#[from] crate::collision::Error),
    /// A malformed input file other than a scene (a ray list, a mesh).
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Input {
        /// The file.
        path: PathBuf,
        /// 1-based line, when known.
        line: Option<usize>,
        /// What was expected.
        message: String,
    },
    /// From the mesh loaders and polygon techniques.
    #[error(transparent)]
    Mesh(#[from] crate::mesh::Error),
    /// Writing an output file.
    #[error("{}: {message}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Result with the crate's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
