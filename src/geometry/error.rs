//! The geometry layer's error: bad generator parameters, bad control nets, malformed meshes
//! and violated mesh invariants, each naming what was given and what was expected.

/// Errors of the modelling generators and mesh operations.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Error {
    /// A generator parameter out of its domain (GLU's GLU_INVALID_VALUE, with the reason).
    #[error("{function}: {parameter} = {value} is invalid; expected {expected}")]
    InvalidParameter {
        /// The GL/GLU/GLUT or textbook function, e.g. `gluSphere`.
        function: &'static str,
        /// The parameter's name as the GL call spells it.
        parameter: &'static str,
        /// The value given, formatted.
        value: String,
        /// What the parameter must be.
        expected: &'static str,
    },
    /// A Bézier control polygon or net without points.
    #[error("{function}: the control {what} is empty; expected at least one control point")]
    EmptyControlNet {
        /// The function, e.g. `glMap2`.
        function: &'static str,
        /// `polygon` (curves) or `net` / `net row` (surfaces).
        what: &'static str,
    },
    /// A Bézier control net whose rows differ in length.
    #[error("{function}: control net row {row} has {len} points; expected {expected} like row 0")]
    RaggedControlNet {
        /// The function, e.g. `glMap2`.
        function: &'static str,
        /// The offending row (v index).
        row: usize,
        /// Its length.
        len: usize,
        /// The length of row 0.
        expected: usize,
    },
    /// A control point, parameter or mesh attribute that is NaN or infinite.
    #[error("{context}: {what} is not finite ({value}); expected finite numbers")]
    NonFinite {
        /// Where it was found.
        context: &'static str,
        /// Which value, e.g. `position of vertex 3`.
        what: String,
        /// The value, formatted.
        value: String,
    },
    /// A mesh index that points past the vertex arrays.
    #[error(
        "mesh: index {position} is {index}; expected less than the vertex count {vertex_count}"
    )]
    IndexOutOfRange {
        /// Position in the index list.
        position: usize,
        /// The index.
        index: u32,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// An index count that does not make whole primitives.
    #[error("mesh: {count} indices for {primitive}; expected a multiple of {per_primitive}")]
    IndexCount {
        /// Number of indices.
        count: usize,
        /// The mesh primitive kind.
        primitive: &'static str,
        /// Indices per primitive.
        per_primitive: usize,
    },
    /// A vertex attribute array whose length is neither zero nor the vertex count.
    #[error(
        "mesh: {attribute} has {len} entries; expected 0 (absent) or {expected} (one per vertex)"
    )]
    AttributeLength {
        /// Attribute name.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The number of positions.
        expected: usize,
    },
    /// An operation that needs an attribute the mesh does not have.
    #[error("{operation}: the mesh has no {attribute}; expected it to be present")]
    MissingAttribute {
        /// The operation.
        operation: &'static str,
        /// The missing attribute.
        attribute: &'static str,
    },
    /// Meshes or draws of different primitive kinds combined into one mesh.
    #[error("{operation}: cannot combine {first} with {second}; expected one primitive kind")]
    MixedPrimitives {
        /// The operation.
        operation: &'static str,
        /// The kind seen first.
        first: &'static str,
        /// The conflicting kind.
        second: &'static str,
    },
    /// Immediate-mode calls out of order (GL's GL_INVALID_OPERATION), e.g. glVertex outside
    /// glBegin/glEnd or glBegin inside glBegin.
    #[error("immediate mode: {call} {problem}")]
    InvalidOperation {
        /// The GL call.
        call: &'static str,
        /// What was wrong.
        problem: &'static str,
    },
    /// A mesh invariant (watertightness, winding, unit normals…) that does not hold.
    #[error("mesh invariant `{check}` violated: {detail}")]
    Invariant {
        /// The check.
        check: &'static str,
        /// The first offending element.
        detail: String,
    },
}

/// Result with the geometry layer's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Shorthand for [`Error::InvalidParameter`].
pub(crate) fn invalid(
    function: &'static str,
    parameter: &'static str,
    value: impl std::fmt::Display,
    expected: &'static str,
) -> Error {
    Error::InvalidParameter {
        function,
        parameter,
        value: value.to_string(),
        expected,
    }
}

/// Checks that a length-like parameter is finite and at least zero.
pub(crate) fn non_negative(
    function: &'static str,
    parameter: &'static str,
    value: f32,
) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(function, parameter, value, "a finite number ≥ 0"))
    }
}

/// Checks that a length-like parameter is finite and greater than zero.
pub(crate) fn positive(function: &'static str, parameter: &'static str, value: f32) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(function, parameter, value, "a finite number > 0"))
    }
}

/// Checks that a parameter is finite.
pub(crate) fn finite(function: &'static str, parameter: &'static str, value: f32) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(function, parameter, value, "a finite number"))
    }
}

/// Checks an integer count against its minimum.
pub(crate) fn at_least(
    function: &'static str,
    parameter: &'static str,
    value: i32,
    min: i32,
    expected: &'static str,
) -> Result<()> {
    if value >= min {
        Ok(())
    } else {
        Err(invalid(function, parameter, value, expected))
    }
}

/// The most vertices one generator call may lay out on its grid (2²⁴): far beyond any useful
/// tessellation (GLU itself stops at 239 slices), and small enough that a mistyped count is an
/// error rather than an allocation that exhausts memory.
pub const MAX_GRID_VERTICES: u64 = 1 << 24;

/// Checks that `copies` grids of (a + 1) × (b + 1) vertices stay within [`MAX_GRID_VERTICES`].
pub(crate) fn grid_size(
    function: &'static str,
    parameters: &'static str,
    a: i64,
    b: i64,
    copies: u64,
) -> Result<()> {
    let vertices = (a.max(0) as u64 + 1)
        .saturating_mul(b.max(0) as u64 + 1)
        .saturating_mul(copies);
    if vertices <= MAX_GRID_VERTICES {
        Ok(())
    } else {
        Err(invalid(
            function,
            parameters,
            format!("{a} × {b}"),
            "a grid of at most 2²⁴ = 16777216 vertices",
        ))
    }
}
