//! Debian 12's `libshaderc_combined.a` is not combined: it leaves glslang and SPIRV-Tools symbols
//! unresolved. The static archives that define them ship in the multiarch library directory, so
//! link them explicitly. Elsewhere (other distributions, `SHADERC_LIB_DIR` set) nothing is added.

use std::env;
use std::path::PathBuf;

const STATIC_LIBS: &[&str] = &[
    "glslang",
    "SPIRV",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "HLSL",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
    "glslang-default-resource-limits",
];

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    println!("cargo:rerun-if-env-changed=ASHLAR_GLSLANG_LIB_DIR");
    let os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let arch = env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    if os != "linux" {
        return;
    }
    let dir = match env::var_os("ASHLAR_GLSLANG_LIB_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(format!("/usr/lib/{arch}-linux-gnu")),
    };
    // Only when the split archives exist: a shaderc built from source or a real combined
    // archive needs none of this.
    if !dir.join("libglslang.a").exists() || !dir.join("libSPIRV-Tools.a").exists() {
        return;
    }
    println!("cargo:rustc-link-search=native={}", dir.display());
    for lib in STATIC_LIBS {
        if dir.join(format!("lib{lib}.a")).exists() {
            println!("cargo:rustc-link-lib=static={lib}");
        }
    }
}
