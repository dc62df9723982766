//! `fit --report DIR`: the fit in a Markdown table, the objective's profile along each free
//! parameter (the others held at the fit), and measured-vs-fitted figures.

use std::fmt::Write as _;
use std::path::Path;

use brake_corner::fit::record::FitRecord;
use brake_corner::fit::{FitOutcome, FreeParam, Objective};

use crate::fit::Args;

/// Points of each profile, spread over ±10 % of the fitted value (within the bounds).
const PROFILE_POINTS: usize = 9;
const PROFILE_SPAN: f64 = 0.10;

pub fn write(
    dir: &Path,
    objective: &dyn Objective,
    outcome: &FitOutcome,
    free: &[FreeParam],
    record: &FitRecord,
    _args: &Args,
) -> Result<(), String> {
    use rayon::prelude::*;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Fit\n\nobjective {:.4e} after {} stops, {:.1} s\n",
        record.objective, record.evaluations, record.wall_s
    );
    let _ = writeln!(md, "| parameter | fitted | 95 % interval | bounds |\n|---|---|---|---|");
    for (f, (value, ci)) in free.iter().zip(outcome.values.iter().zip(&outcome.intervals)) {
        let _ = writeln!(
            md,
            "| {} | {value:.6e} | [{:.6e}, {:.6e}] | [{:.4e}, {:.4e}] |",
            f.name, ci[0], ci[1], f.lo, f.hi
        );
    }
    let _ = writeln!(
        md,
        "\n| regime | contact | speed [rev/min] | T̄pp measured | T̄pp fitted | Δ |\n|---|---|---|---|---|---|"
    );
    for (i, r) in record.regimes.iter().enumerate() {
        let fitted = r.t_norm_pp_fitted.map_or("-".to_string(), |v| format!("{v:.3}"));
        let diff = r
            .t_norm_pp_fitted
            .map_or("-".to_string(), |v| format!("{:+.1} %", 100.0 * (v / r.t_norm_pp_measured - 1.0)));
        let _ = writeln!(
            md,
            "| {i} | {} | {:.0} → {:.0} | {:.3} | {fitted} | {diff} |",
            r.kind.label(),
            r.rpm_start,
            r.rpm_end,
            r.t_norm_pp_measured
        );
    }

    // Profiles: the objective along each free parameter, the others at the fit.
    let mut csv = String::from("parameter,value,objective\n");
    let points: Vec<(usize, f64)> = (0..free.len())
        .flat_map(|i| {
            let v = outcome.values[i];
            (0..PROFILE_POINTS).map(move |k| {
                let x = v * (1.0 + PROFILE_SPAN * (2.0 * k as f64 / (PROFILE_POINTS - 1) as f64 - 1.0));
                (i, x)
            })
        })
        .filter(|&(i, x)| x >= free[i].lo && x <= free[i].hi)
        .collect();
    let costs: Vec<f64> = points
        .par_iter()
        .map(|&(i, x)| {
            let mut p = outcome.params.clone();
            let _ = p.set(&free[i].name, x);
            objective.residuals(&p).iter().map(|r| r * r).sum()
        })
        .collect();
    let _ = writeln!(md, "\n## Objective profiles (others at the fit)\n");
    for ((i, x), c) in points.iter().zip(&costs) {
        let _ = writeln!(csv, "{},{x:e},{c:e}", free[*i].name);
    }
    let _ = writeln!(md, "See `profiles.csv` and `profile_<name>.png`.");
    std::fs::write(dir.join("profiles.csv"), csv).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("fit.md"), md).map_err(|e| e.to_string())?;
    Ok(())
}
