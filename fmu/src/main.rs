//! `cargo run --release -p fmu`: writes target/fmu/BrakeCorner.fmu, the vehicles
//! target/fmu/QuarterVehicle.fmu and target/fmu/BrushVehicle.fmu, the systems of the corner with
//! each, target/fmu/BrakeCornerVehicle.ssp and BrakeCornerBrushVehicle.ssp, and their OSP system
//! structures in target/fmu/osp/ and target/fmu/osp-brush/ (docs/model.md §8); BrakeCorner.fmu holds the FMI 2.0 and FMI 3.0 faces
//! as its archives say (`BrakeCorner::ARCHIVES`).

mod system;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi_export::package::build_cdylib;

/// target/<profile> and target/fmu of this executable.
fn directories() -> Result<(PathBuf, PathBuf), String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    let profile_dir = exe.parent().ok_or("the executable has no directory")?.to_path_buf();
    let fmu_dir = profile_dir.parent().ok_or("the executable is not inside a cargo target directory")?.join("fmu");
    Ok((profile_dir, fmu_dir))
}

/// The vehicle FMUs and the systems, once BrakeCorner.fmu is written.
fn vehicles_and_systems() -> Result<(), String> {
    let (profile_dir, fmu_dir) = directories()?;
    for vehicle in &system::VEHICLES {
        // Built every time: cargo builds only this package's library with this binary.
        build_cdylib(vehicle.package, &profile_dir, true)?;
        let library = vehicle.fmu.library_in(&profile_dir);
        let file = fmu_dir.join(vehicle.file);
        vehicle.fmu.write(&library, &file).map_err(|e| format!("cannot write {}: {e}", file.display()))?;
        println!("{}", file.display());
        let coupled = system::brake_corner_vehicle(vehicle);
        let ssp = fmu_dir.join(vehicle.ssp);
        coupled.write_ssp(&fmu_dir, &ssp).map_err(|e| format!("cannot write {}: {e}", ssp.display()))?;
        println!("{}", ssp.display());
        let osp = fmu_dir.join(vehicle.osp_dir);
        coupled.write_osp(&osp, "../").map_err(|e| format!("cannot write {}: {e}", osp.display()))?;
        println!("{}", Path::new(&osp).join("OspSystemStructure.xml").display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let corner = fmi_export::package::package_all("fmu", &BrakeCorner::ARCHIVES);
    if corner != ExitCode::SUCCESS {
        return corner;
    }
    match vehicles_and_systems() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
