//! Puts the FMUs that `cargo run --release -p fmu` wrote (target/fmu/) into the package, as
//! brakecorner/fmu/, so that maturin packs them into the wheel beside the extension (the
//! FMU archives are files of the package, not code of the extension). BRAKECORNER_FMU_DIR
//! points elsewhere; without the FMUs the build warns and `fmu_path()` raises FileNotFoundError.

use std::path::PathBuf;

/// The archives of `BrakeCorner::ARCHIVES`, under target/fmu and under brakecorner/fmu alike.
const ARCHIVES: [&str; 2] = ["BrakeCorner.fmu", "fmi3/BrakeCorner.fmu"];

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-env-changed=BRAKECORNER_FMU_DIR");
    let built = std::env::var_os("BRAKECORNER_FMU_DIR").map_or(manifest.join("../target/fmu"), PathBuf::from);
    for archive in ARCHIVES {
        let from = built.join(archive);
        let to = manifest.join("brakecorner/fmu").join(archive);
        println!("cargo:rerun-if-changed={}", from.display());
        if !from.exists() {
            println!(
                "cargo:warning={} not found: run `cargo run --release -p fmu` first; the wheel has no {archive}",
                from.display()
            );
            continue;
        }
        let copied = to.parent().map_or(Ok(()), std::fs::create_dir_all).and_then(|()| std::fs::copy(&from, &to));
        if let Err(e) = copied {
            panic!("cannot copy {} to {}: {e}", from.display(), to.display());
        }
    }
}
