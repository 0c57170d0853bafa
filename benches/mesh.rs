//! Mesh benchmarks (stub).
fn main() {}
