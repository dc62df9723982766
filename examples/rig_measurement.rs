//! The synthetic rig measurement of README "Calibrate to your rig": the engine's stop at
//! parameters moved away from the paper's (b, X[2], X[3], ζ1 by 15–40 %), recorded as a rig
//! records it — shaft torque with white noise of 1 % of Tr, the rotor angle from a 4096-count
//! encoder, 2048 Hz — into data/rig-synthetic.csv (time, T, theta1), and the truth's parameters
//! into data/rig-synthetic-truth.json.
//!
//!     cargo run --release --example rig_measurement [OUT_DIR]

use brake_corner::analysis::signals::write_csv;
use brake_corner::fit::record::parameters_of;
use brake_corner::fit::synthetic::{acceptance_truth, measure, Rig, ACCEPTANCE_MOVES};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "data".into()));
    let truth = acceptance_truth();
    let rig = Rig::default();
    let record = measure(&truth, &rig)?;
    let csv = dir.join("rig-synthetic.csv");
    write_csv(&csv, &["time", "T", "theta1"], &[&record.time, &record.torque, &record.theta1])?;
    let moves: serde_json::Map<String, serde_json::Value> =
        ACCEPTANCE_MOVES.iter().map(|(name, factor)| (name.to_string(), (*factor).into())).collect();
    let truth_json = serde_json::json!({
        "notes": "The parameters data/rig-synthetic.csv was made with (examples/rig_measurement.rs): the paper's set with `moves` applied as factors; recorded at 2048 Hz, T with white noise of 1 % of Tr (seed 1), theta1 quantized to a 4096-count encoder.",
        "moves": moves,
        "parameters": parameters_of(&truth),
    });
    std::fs::write(dir.join("rig-synthetic-truth.json"), serde_json::to_string_pretty(&truth_json)? + "\n")?;
    println!("{}: {} samples, {:.3} s", csv.display(), record.time.len(), record.time.last().unwrap_or(&0.0));
    Ok(())
}
