//! `cargo run --release -p fmu`: writes target/fmu/BrakeCorner.fmu.

fn main() -> std::process::ExitCode {
    BrakeCorner::FMU.package_main("fmu")
}
