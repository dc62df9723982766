//! `brake-corner simulate`: one stop, sampled, with its regime table.

use std::time::Instant;

use brake_corner::analysis::regimes::PaperColumn;
use brake_corner::model::{Inputs, Params};
use brake_corner::record::{record, StopAt};
use brake_corner::sim::{Simulation, SolverOptions};

use crate::cli;

/// Parameters and inputs from `--set NAME=VALUE` pairs.
pub fn apply_sets<'a>(sets: impl Iterator<Item = &'a str>) -> Result<(Params, Inputs), String> {
    let mut params = Params::paper();
    let mut p_r = None;
    let mut t_ext = 0.0;
    for set in sets {
        let (name, value) = set.split_once('=').ok_or_else(|| format!("--set `{set}`: expected NAME=VALUE"))?;
        let value = cli::parse_number(value).map_err(|e| format!("--set {name}: {e}"))?;
        match name {
            "p_r" if value < 0.0 => return Err(format!("--set p_r: pressure must be >= 0 (got {value})")),
            "p_r" => p_r = Some(value),
            "T_ext" => t_ext = value,
            _ => params.set(name, value).map_err(|e| format!("--set: {e} (see `brake-corner params`)"))?,
        }
    }
    let inputs = Inputs { p_r: p_r.unwrap_or(params.p_nom), t_ext };
    Ok((params, inputs))
}

pub fn run(args: &[String]) -> Result<(), String> {
    let parsed = cli::parse(args, &["--set", "--stop-time", "--rate", "--csv", "--rtol"], &["--json"])?;
    if let Some(word) = parsed.positional.first() {
        return Err(format!("simulate: unexpected argument `{word}`"));
    }
    let (params, inputs) = apply_sets(parsed.all("--set"))?;
    let rate = parsed.number("--rate")?.unwrap_or(2048.0);
    if rate <= 0.0 {
        return Err(format!("--rate: must be > 0 (got {rate})"));
    }
    let stop = match parsed.number("--stop-time")? {
        Some(t) if t <= 0.0 => return Err(format!("--stop-time: must be > 0 (got {t})")),
        Some(t) => StopAt::Time(t),
        None => StopAt::Standstill { max_time: 120.0 },
    };
    let mut options = SolverOptions::default();
    if let Some(rtol) = parsed.number("--rtol")? {
        options.rtol = rtol;
    }
    let started = Instant::now();
    let mut sim: Simulation = Simulation::with_inputs(params, inputs, options).map_err(|e| e.to_string())?;
    let recording = record(&mut sim, rate, stop).map_err(|e| e.to_string())?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(path) = parsed.last("--csv") {
        std::fs::write(path, recording.to_csv()).map_err(|e| format!("cannot write {path}: {e}"))?;
    }
    let table = recording.regime_table()?;
    if parsed.has("--json") {
        let json = serde_json::json!({
            "standstill_time": recording.standstill_time,
            "contact_switches": recording.contact_switches,
            "samples": recording.samples.len(),
            "rate": rate,
            "steps": recording.steps,
            "rhs_evals": recording.rhs_evals,
            "wall_s": wall,
            "table": table,
        });
        println!("{}", serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?);
    } else {
        let p = sim.params();
        println!("BrakeCorner stop: {}, Ω0 = {:.0} rev/min, b = {:.3}°, p_r = {} Pa", p.clearance.label(),
            brake_corner::model::rad_s_to_rpm(p.omega0), p.b.to_degrees(), inputs.p_r);
        match recording.standstill_time {
            Some(t) => println!("rotor standstill at t = {t:.6} s after {} contact switches", recording.contact_switches),
            None => println!("no standstill up to t = {:.3} s ({} contact switches)",
                recording.samples.last().map_or(0.0, |o| o.time), recording.contact_switches),
        }
        println!("{} samples at {rate} Hz, {} steps, {:.1} ms\n", recording.samples.len(), recording.steps, wall * 1e3);
        print!("{}", table.to_text_against(PaperColumn::for_model(p.clearance, p.s)));
    }
    Ok(())
}

pub fn list_params() -> Result<(), String> {
    let p = Params::paper();
    for name in Params::names() {
        println!("{name} = {}", p.get(&name).unwrap_or(f64::NAN));
    }
    println!("p_r = {} (input)\nT_ext = 0 (input)", p.p_nom);
    Ok(())
}
