//! `cargo run --release -p fmi-oscillator`: writes target/fmu/Oscillator.fmu.

fn main() -> std::process::ExitCode {
    Oscillator::FMU.package_main("fmi-oscillator")
}
