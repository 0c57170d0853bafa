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
    /// From the modelling generators (degenerate parameters).
    #[error(transparent)]
    Geometry(#[from] crate::geometry::Error),
    /// From the math layer (e.g. invalid skinning weights).
    #[error(transparent)]
    Math(#[from] crate::math::Error),
    /// From collision detection.
    #[error(transparent)]
    Collision(#[from] crate::collision::Error),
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
