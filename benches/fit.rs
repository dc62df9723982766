//! The fit's acceptance run (docs/model.md §8b): the synthetic rig measurement (b, X[2], X[3],
//! ζ1 moved 15–40 %, 1 % noise of Tr, a 4096-count encoder, 2048 Hz) fitted with
//! `--free b,X[2],X[3],zeta1` from the paper's set with seeds 1, 2, 3. Prints per seed the
//! recovered parameters against the truth, every regime's T̄pp and the standstill of the fitted
//! stop against the truth's, stops/s and wall time, and the ratio of the wall time to one stop
//! of the objective timed in the same run (the baseline), with the machine's load.
//!
//!     cargo bench --bench fit

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use brake_corner::fit::synthetic::{acceptance_truth, measure, Rig};
use brake_corner::fit::{clean_table, fit, parse_free, FitOptions, Objective, Target};
use brake_corner::model::{Inputs, Params};
use brake_corner::rig::{Measurement, Speed, Torque};

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let truth = acceptance_truth();
    let rig = measure(&truth, &Rig::default())?;
    let paper = Params::paper();
    let inputs = Inputs { p_r: paper.p_nom, t_ext: 0.0 };
    let measurement = Measurement::from_columns(
        "synthetic",
        &rig.time,
        Torque::Absolute(&rig.torque),
        Speed::Angle(&rig.theta1),
        paper.derived().tr,
    )?;
    let target = Target::new(measurement, inputs)?;
    let base = target.start_params(&paper);
    let free = parse_free(&["b,X[2],X[3],zeta1".to_string()], &base)?;
    let truth_table = clean_table(&truth, inputs, 2048.0)?;
    let truth_standstill = truth_table.t_end;

    // Baseline: one stop of the objective (run, sampled, read) on one thread.
    let started = Instant::now();
    let baseline_runs = 5;
    for _ in 0..baseline_runs {
        std::hint::black_box(Objective::residuals(&target, &truth));
    }
    let one_stop = started.elapsed().as_secs_f64() / baseline_runs as f64;
    println!("one stop of the objective: {:.1} ms (load {})", one_stop * 1e3, load());
    println!("rayon threads: {}", rayon::current_num_threads());

    let mut all_pass = true;
    for seed in 1..=3 {
        let options = FitOptions { seed, ..FitOptions::default() };
        let load_before = load();
        let outcome = fit(&target, &base, &free, &options, &AtomicBool::new(false), &|_| {})?;
        println!(
            "\nseed {seed}: {} stops in {:.1} s = {:.1} stops/s, {:.0}× one stop (load before {load_before}, after {})",
            outcome.evaluations,
            outcome.wall_s,
            outcome.evaluations as f64 / outcome.wall_s,
            outcome.wall_s / one_stop,
            load()
        );
        for (f, (v, ci)) in free.iter().zip(outcome.values.iter().zip(&outcome.intervals)) {
            let want = truth.get(&f.name).unwrap_or(f64::NAN);
            let error = v / want - 1.0;
            let limit = if f.name == "b" || f.name == "X[2]" { 0.03 } else { 0.10 };
            let pass = error.abs() < limit;
            all_pass &= pass;
            println!(
                "  {:<6} {v:.5e} truth {want:.5e} {:+.2} % (limit {:.0} %) ci [{:.4e}, {:.4e}] {}",
                f.name,
                100.0 * error,
                100.0 * limit,
                ci[0],
                ci[1],
                if pass { "ok" } else { "FAIL" }
            );
        }
        let fitted_table = clean_table(&outcome.params, inputs, 2048.0)?;
        let same = fitted_table.rows.len() == truth_table.rows.len()
            && fitted_table.rows.iter().zip(&truth_table.rows).all(|(a, b)| a.kind == b.kind);
        all_pass &= same;
        for (f, t) in fitted_table.rows.iter().zip(&truth_table.rows).filter(|(_, t)| !t.startup) {
            let error = f.t_norm_pp / t.t_norm_pp - 1.0;
            all_pass &= error.abs() < 0.02;
            println!(
                "  {:<22} {:4.0} → {:4.0} rev/min  T̄pp {:.3} truth {:.3} {:+.2} % {}",
                f.kind.label(),
                f.rpm_start,
                f.rpm_end,
                f.t_norm_pp,
                t.t_norm_pp,
                100.0 * error,
                if error.abs() < 0.02 { "ok" } else { "FAIL" }
            );
        }
        let standstill_error = fitted_table.t_end - truth_standstill;
        all_pass &= standstill_error.abs() < 0.020 && outcome.wall_s < 60.0;
        println!(
            "  regimes {} the truth's; standstill {:.4} s, truth {truth_standstill:.4} s ({:+.1} ms); wall {:.1} s {}",
            if same { "as" } else { "NOT as" },
            fitted_table.t_end,
            1e3 * standstill_error,
            outcome.wall_s,
            if outcome.wall_s < 60.0 { "< 60 s" } else { "> 60 s" }
        );
    }
    println!("\n{}", if all_pass { "acceptance: every check passed" } else { "acceptance: a check FAILED (above)" });
    Ok(())
}
