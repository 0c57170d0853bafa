//! Polygon techniques of the textbook's chapter 8.5, on the CPU (SPEC T1–T5).
//!
//! * [`load`]: OBJ (through `tobj`) and PLY (ASCII or binary, optionally gzipped, through
//!   `ply-rs-bw`) into an indexed triangle mesh [`TriMesh`]; welding and a topology report.
//! * [`tessellate`] (T1, 8.5.1): planar 3D polygons, with holes, by ear clipping in the plane
//!   chosen by the largest normal component.
//! * [`strip`] (T2, 8.5.2): sequential strips with swaps, the improved SGI stripifier, fans,
//!   primitive-restart and degenerate-joined index buffers, and a checker.
//! * [`cache`] (T3, 8.5.2 "Általános renderelési szekvenciák"): FIFO/LRU vertex-cache
//!   simulation (ACMR, ATVR), Forsyth's cache-aware reordering, the buffer-friendly strip order
//!   and the universal order by recursive bisection of the dual graph.
//! * [`simplify`] (T4, 8.5.3): edge collapse with the Garland–Heckbert quadric (8.3), recorded
//!   as a progressive mesh that refines back to the original, and discrete LODs.
//! * [`terrain`] (T5, 8.5.3 "Nézőpont-függő egyszerűsítés"): a binary triangle tree over a
//!   heightfield refined to a screen-space error, crack-free.
//!
//! Every algorithm takes a [`TriMesh`] and copes with the flaws of real scans (holes,
//! non-manifold edges, repeated indices): what it cannot use it skips and reports.

pub mod cache;
pub mod indexed;
pub mod load;
pub mod save;
pub mod simplify;
pub mod strip;
pub mod terrain;
pub mod tessellate;

pub use indexed::{TopologyReport, TriMesh};
pub use load::{load, LoadOptions, LoadReport, Loaded};

use std::fmt;
use std::path::PathBuf;

/// Where in an input file something was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A 1-based line of a text file.
    Line(usize),
    /// The `index`-th (0-based) element of a PLY element list, with its line in ASCII files.
    Element {
        /// The element's name in the header (`vertex`, `face`).
        element: String,
        /// 0-based index among the elements of that name.
        index: usize,
        /// 1-based line in an ASCII file; `None` for binary payloads.
        line: Option<usize>,
    },
    /// The file as a whole (a missing element, an empty file).
    File,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(line) => write!(f, "line {line}"),
            Location::Element {
                element,
                index,
                line: Some(line),
            } => write!(f, "{element} {index} (line {line})"),
            Location::Element {
                element,
                index,
                line: None,
            } => write!(f, "{element} {index}"),
            Location::File => write!(f, "file"),
        }
    }
}

/// Errors of the mesh layer. Each names the file, where in it, the value found and what was
/// expected, so a user can fix the input without a debugger.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be opened or read (this includes a truncated gzip stream).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The extension names no format this loader knows.
    #[error("{}: unknown mesh format (expected .obj, .ply or .ply.gz)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// An OBJ statement that does not parse.
    #[error("{}: {location}: `{statement}`: expected {expected}", path.display())]
    ObjSyntax {
        /// The file.
        path: PathBuf,
        /// The line.
        location: Location,
        /// The offending statement, trimmed.
        statement: String,
        /// What the loader expected there.
        expected: &'static str,
    },
    /// `tobj` rejected the file and no line could be pinned down.
    #[error("{}: OBJ load failed: {source}", path.display())]
    Obj {
        /// The file.
        path: PathBuf,
        /// The loader's error.
        #[source]
        source: tobj::LoadError,
    },
    /// `tobj` and the line scan read the file differently (a bug, not a file problem).
    #[error("{}: OBJ readers disagree at face corner {corner}", path.display())]
    ObjMismatch {
        /// The file.
        path: PathBuf,
        /// 0-based index of the first corner that differs.
        corner: usize,
    },
    /// The PLY header or payload does not parse (truncated payload, bad number, bad header).
    #[error("{}: PLY parse error: {source}", path.display())]
    Ply {
        /// The file.
        path: PathBuf,
        /// The parser's error (carries the line for ASCII files).
        #[source]
        source: ply_rs_bw::parser::ParseError,
    },
    /// A PLY file without an element the mesh needs.
    #[error("{}: missing element `{element}` (expected `element {element} N` in the header)", path.display())]
    MissingElement {
        /// The file.
        path: PathBuf,
        /// `vertex` or `face`.
        element: &'static str,
    },
    /// A PLY element without a property the mesh needs, or with an unusable type.
    #[error("{}: element `{element}`: property `{property}`: expected {expected}", path.display())]
    BadProperty {
        /// The file.
        path: PathBuf,
        /// The element's name.
        element: String,
        /// The property's name.
        property: String,
        /// What was expected of it.
        expected: &'static str,
    },
    /// A vertex coordinate that is NaN or infinite.
    #[error("{}: {location}: coordinate {axis} is {value} (expected a finite number)", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The vertex.
        location: Location,
        /// `x`, `y` or `z`.
        axis: char,
        /// The value read.
        value: f32,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{}: {location}: vertex index {index} out of range (the file has {vertex_count} vertices; expected 0..{vertex_count} for PLY, 1..={vertex_count} or negative for OBJ)", path.display())]
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// The face.
        location: Location,
        /// The index as written in the file.
        index: i64,
        /// Number of vertices in the file.
        vertex_count: usize,
    },
    /// A face with fewer than three vertices.
    #[error("{}: {location}: face has {count} vertices (expected at least 3)", path.display())]
    ShortFace {
        /// The file.
        path: PathBuf,
        /// The face.
        location: Location,
        /// Its vertex count.
        count: usize,
    },
    /// A parameter of an algorithm outside its range.
    #[error("parameter `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given, formatted.
        value: String,
        /// The accepted range.
        expected: &'static str,
    },
    /// A mesh given to an algorithm refers to vertices it does not have.
    #[error(
        "triangle {triangle} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    BadMesh {
        /// The triangle.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// The heightfield image could not be read.
    #[error("{}: heightfield: {source}", path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// The decoder's error.
        #[source]
        source: image::ImageError,
    },
    /// The heightfield is too small or has a pixel format other than grey.
    #[error("{}: heightfield: found {found}, expected {expected}", path.display())]
    Heightfield {
        /// The file.
        path: PathBuf,
        /// What the file holds.
        found: String,
        /// What is needed.
        expected: &'static str,
    },
    /// Tessellation failed (T1).
    #[error(transparent)]
    Tessellate(#[from] tessellate::TessError),
}

/// Result with the mesh layer's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
