//! `cargo run --release -p vehicle-fmu`: writes target/fmu/QuarterVehicle.fmu
//! (`cargo run --release -p fmu` writes it too, with BrakeCorner.fmu and the systems).

fn main() -> std::process::ExitCode {
    QuarterVehicle::FMU.package_main("vehicle-fmu")
}
