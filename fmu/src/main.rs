//! `cargo run --release -p fmu`: writes target/fmu/BrakeCorner.fmu.
//!
//! Cargo builds this package's cdylib together with this binary, into the same directory
//! (target/<profile>/libBrakeCorner.so); should it be missing, the binary asks cargo for it.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use BrakeCorner::package::write_fmu;
use BrakeCorner::variables::MODEL_IDENTIFIER;

fn library_beside(exe_dir: &Path) -> PathBuf {
    exe_dir.join(format!("lib{MODEL_IDENTIFIER}.so"))
}

fn build_library(exe_dir: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let release = exe_dir.file_name().is_some_and(|d| d == "release");
    let mut command = Command::new(cargo);
    command.args(["build", "-p", "fmu", "--lib"]);
    if release {
        command.arg("--release");
    }
    let status = command.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    status.success().then_some(()).ok_or_else(|| format!("cargo build of the FMU library failed ({status})"))
}

fn run() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    let exe_dir = exe.parent().ok_or("the executable has no directory")?;
    let library = library_beside(exe_dir);
    if !library.exists() {
        build_library(exe_dir)?;
    }
    let target_dir = exe_dir.parent().ok_or("the executable is not inside a cargo target directory")?;
    let fmu = target_dir.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu"));
    write_fmu(&library, &fmu).map_err(|e| format!("cannot write {}: {e}", fmu.display()))?;
    Ok(fmu)
}

fn main() -> ExitCode {
    match run() {
        Ok(fmu) => {
            println!("{}", fmu.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
