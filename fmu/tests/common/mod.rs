//! What the import tests share.

use std::path::PathBuf;
use std::sync::OnceLock;

use fmi_export::package::{build_cdylib, Fmu};

/// The FMU's library, freshly built: `cargo test` links the tests against the rlib and leaves
/// an older cdylib in place, which would then be compared with the current engine. Cargo's
/// lock is free while tests run, so building it here is safe; it is built once per test binary.
pub fn fresh_library(fmu: &Fmu) -> PathBuf {
    static PROFILE_DIR: OnceLock<PathBuf> = OnceLock::new();
    let profile_dir = PROFILE_DIR.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable");
        let profile_dir = exe.parent().and_then(|deps| deps.parent()).expect("target/<profile>/deps").to_path_buf();
        build_cdylib("fmu", &profile_dir, true).expect("build the FMU library");
        profile_dir
    });
    fmu.library_in(profile_dir)
}
