//! The paper's stop from Rust: run to standstill, print the event count and the regime table.
//!
//! cargo run --release --example paper_stop

use brake_corner::model::Params;
use brake_corner::paper::PaperComparison;
use brake_corner::record::record_stop;
use brake_corner::sim::SolverOptions;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut params = Params::paper();
    params.set("b", 0.4f64.to_radians())?; // any FMU parameter name works here
    let run = record_stop(params, SolverOptions::default(), 2048.0)?;
    println!("standstill at {:?} s after {} contact switches", run.standstill_time, run.contact_switches);
    print!("{}", PaperComparison::of(run.regime_table()?).to_text());
    Ok(())
}
