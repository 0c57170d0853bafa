//! Empty on purpose: this crate exists for its build script, which tells the linker where the
//! glslang and SPIRV-Tools static libraries are. Ashlar's own `build.rs` uses `shaderc`, and the
//! build script binary only links when these libraries come along with it.
