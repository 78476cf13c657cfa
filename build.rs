//! Build script: restrict the cdylib's dynamic symbol table to the FMI 2.0 and FMI 3.0
//! functions.
//!
//! The FMI 2.0 standard (section 2.1, "Header files and naming of functions") requires a
//! binary FMU to export the `fmi2*` functions under their plain names; a host loads
//! `binaries/linux64/<modelIdentifier>.so` and resolves them with `dlsym`. Everything else in
//! the library stays local, so the FMU cannot clash with other libraries in the host process.
//! The version script `fmi2.map` at the repository root says so; it is passed to the linker
//! for the cdylib only (the rlib is unaffected). FMI 3.0 (section 2.2.1) asks the same of
//! the `fmi3*` functions: the FMI 2.0 and the FMI 3.0 FMU ship the same library, so it
//! exports both sets.

use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=fmi2.map");
    println!("cargo:rerun-if-changed=build.rs");
    let target_os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os == "linux" {
        let manifest_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
        let map = manifest_dir.join("fmi2.map");
        println!(
            "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
            map.display()
        );
    }
}
