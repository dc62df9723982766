//! `fit --report DIR`: the fit in a Markdown table, the objective's profile along each free
//! parameter (the others held at the fit), and measured-vs-fitted figures.

use std::fmt::Write as _;
use std::path::Path;

use brake_corner::fit::record::FitRecord;
use brake_corner::fit::{FitOutcome, FreeParam, Objective};

use brake_corner::fit::Target;
use brake_corner::record::{record_for_regimes, StopAt};
use brake_corner::report::plot::{draw_axes, plot_error, register_font, slice_extremes, text};
use brake_corner::sim::{Simulation, SolverOptions};
use plotters::prelude::*;

/// One curve of a figure: its label, points and colour.
type Curve = (String, Vec<(f64, f64)>, RGBColor);

const MEASURED: RGBColor = RGBColor(31, 119, 180);
const FITTED: RGBColor = RGBColor(214, 39, 40);
/// Orders 1–3: measured in blues, fitted in reds, darker for higher orders.
const MEASURED_ORDERS: [RGBColor; 3] = [RGBColor(120, 170, 220), RGBColor(31, 119, 180), RGBColor(10, 50, 110)];
const FITTED_ORDERS: [RGBColor; 3] = [RGBColor(240, 140, 130), RGBColor(214, 39, 40), RGBColor(130, 10, 20)];

/// Points of each profile, spread over ±10 % of the fitted value (within the bounds).
const PROFILE_POINTS: usize = 9;
const PROFILE_SPAN: f64 = 0.10;

pub fn write(
    dir: &Path,
    objective: &dyn Objective,
    measured: Option<&Target>,
    outcome: &FitOutcome,
    free: &[FreeParam],
    record: &FitRecord,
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
    register_font()?;
    for (i, f) in free.iter().enumerate() {
        let curve: Vec<(f64, f64)> =
            points.iter().zip(&costs).filter(|((k, _), _)| *k == i).map(|(&(_, x), &c)| (x, c)).collect();
        let file = format!("profile_{}.png", f.name.replace(['[', ']'], "_"));
        line_chart(
            &dir.join(&file),
            &format!("objective along {} (the others at the fit)", f.name),
            &f.name,
            "objective",
            &[("objective".into(), curve, FITTED)],
        )?;
        let _ = writeln!(md, "![{}]({file})", f.name);
    }
    std::fs::write(dir.join("profiles.csv"), csv).map_err(|e| e.to_string())?;
    if let Some(target) = measured {
        measured_vs_fitted(dir, target, outcome, &mut md)?;
    }
    std::fs::write(dir.join("fit.md"), md).map_err(|e| e.to_string())?;
    Ok(())
}

/// T̄ against speed (the swing of each, per slice of the speed axis) and the order tracks 1–3,
/// measured against the fitted stop read as the measurement is read.
fn measured_vs_fitted(dir: &Path, target: &Target, outcome: &FitOutcome, md: &mut String) -> Result<(), String> {
    let m = &target.measurement;
    let mut sim: Simulation = Simulation::with_inputs(outcome.params.clone(), target.inputs, SolverOptions::default())
        .map_err(|e| e.to_string())?;
    let fitted =
        record_for_regimes(&mut sim, m.rate, StopAt::Standstill { max_time: 120.0 }).map_err(|e| e.to_string())?;
    let rpm = |w: f64| brake_corner::model::rad_s_to_rpm(w);
    let swing = |points: Vec<(f64, f64)>| {
        let extremes = slice_extremes(points, (0.0, 1100.0), 300);
        let hi = extremes.iter().map(|&(x, _, hi)| (x, hi)).collect::<Vec<_>>();
        let lo = extremes.iter().map(|&(x, lo, _)| (x, lo)).collect::<Vec<_>>();
        (hi, lo)
    };
    let (m_hi, m_lo) = swing(m.omega1.iter().zip(&m.t_norm).map(|(&w, &t)| (rpm(w), t)).collect());
    let (f_hi, f_lo) = swing(fitted.samples.iter().map(|s| (rpm(s.omega1), s.t_norm)).collect());
    line_chart(
        &dir.join("torque_vs_speed.png"),
        "T / Tr against rotor speed: measured and fitted (the swing's bounds)",
        "rotor speed [rev/min]",
        "T / Tr",
        &[
            ("measured".into(), m_hi, MEASURED),
            (String::new(), m_lo, MEASURED),
            ("fitted".into(), f_hi, FITTED),
            (String::new(), f_lo, FITTED),
        ],
    )?;
    let model = target.model_features(&outcome.params)?;
    let mut curves = Vec::new();
    for n in 1..=3 {
        let track = |t: &brake_corner::analysis::orders::OrderTracks| {
            t.rpm.iter().copied().zip(t.order(n).unwrap_or_default().iter().copied()).collect::<Vec<_>>()
        };
        curves.push((format!("order {n} measured"), track(&target.features.tracks), MEASURED_ORDERS[n - 1]));
        curves.push((format!("order {n} fitted"), track(&model.tracks), FITTED_ORDERS[n - 1]));
    }
    line_chart(
        &dir.join("order_tracks.png"),
        "order tracks of T / Tr: measured and fitted",
        "rotor speed [rev/min]",
        "amplitude [T / Tr]",
        &curves,
    )?;
    let _ = writeln!(
        md,
        "\n## Measured and fitted\n\n![torque vs speed](torque_vs_speed.png)\n\n![order tracks](order_tracks.png)"
    );
    Ok(())
}

/// A PNG of curves on linear axes fitted to their points.
fn line_chart(path: &Path, caption: &str, x_desc: &str, y_desc: &str, curves: &[Curve]) -> Result<(), String> {
    let all = || curves.iter().flat_map(|(_, points, _)| points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite());
    let (x_lo, x_hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y_lo, y_hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    if !x_lo.is_finite() || x_lo >= x_hi || !y_lo.is_finite() {
        return Ok(());
    }
    let pad = 0.05 * (y_hi - y_lo).max(1e-12);
    let root = BitMapBackend::new(path, (1100, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, text(22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x_lo..x_hi, (y_lo - pad)..(y_hi + pad))
        .map_err(plot_error)?;
    draw_axes(&mut chart, x_desc, y_desc, true)?;
    for (label, points, colour) in curves {
        let series =
            chart.draw_series(LineSeries::new(points.iter().copied(), colour.stroke_width(2))).map_err(plot_error)?;
        if !label.is_empty() {
            let colour = *colour;
            series
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(text(15))
        .draw()
        .map_err(plot_error)?;
    root.present().map_err(plot_error)
}
