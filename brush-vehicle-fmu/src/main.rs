//! `cargo run --release -p brush-vehicle-fmu`: writes target/fmu/BrushVehicle.fmu
//! (`cargo run --release -p fmu` writes it too, with the other FMUs and the systems).

fn main() -> std::process::ExitCode {
    BrushVehicle::FMU.package_main("brush-vehicle-fmu")
}
