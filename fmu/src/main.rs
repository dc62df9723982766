//! `cargo run --release -p fmu`: writes target/fmu/BrakeCorner.fmu (FMI 2.0) and
//! target/fmu/fmi3/BrakeCorner.fmu (FMI 3.0).

fn main() -> std::process::ExitCode {
    fmi_export::package::package_all("fmu", &BrakeCorner::ARCHIVES)
}
