//! The paper's Tables 2, 3 and 4 beside this model's numbers, as data and as Markdown.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Serialize;

use super::{Run, Runs, SHARP_TANH, SMOOTH_TANH};
use crate::analysis::orders::{order_tracks, OrderConfig, OrderTracks};
use crate::analysis::regimes::RegimeRow;
use crate::analytic::QuasiLinear;
use crate::model::{rpm_to_rad_s, ClearanceModel, Params};
use crate::paper::{PaperComparison, Table3Row, Table4Row, TABLE_2_RPM, TABLE_3, TABLE_4};

// Table 3 reads its bands over the same windows as Table 4 (`RegimeRow::reading_window`).

// ---------------------------------------------------------------------------------------------
// Table 2: order amplitudes at 975 and 635 rev/min
// ---------------------------------------------------------------------------------------------

// The paper's tables (`crate::paper`), under the names this report's rows read well with.
use crate::paper::{
    TABLE_2_DISTORTION as PAPER_TABLE_2_DISTORTION, TABLE_2_PRESSURE as PAPER_TABLE_2_PRESSURE,
    TABLE_2_TORQUE as PAPER_TABLE_2_TORQUE,
};

/// One normalized signal's order amplitudes at the Table 2 speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalOrders {
    /// T̄, p̄ or Δx̄.
    pub symbol: &'static str,
    /// How the signal is normalized, in words.
    pub normalization: String,
    /// `model[order − 1][speed]`; NaN where the run does not pass the speed.
    pub model: Vec<[f64; 2]>,
    pub paper: &'static [[f64; 2]],
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2 {
    pub speeds_rpm: [f64; 2],
    pub torque: SignalOrders,
    pub pressure: SignalOrders,
    pub distortion: SignalOrders,
    /// The speed below which neighbouring orders share a band [rev/min].
    pub separated_above_rpm: f64,
}

fn orders_at_table_2_speeds(run: &Run, signal: &[f64]) -> Result<Vec<[f64; 2]>, String> {
    let tracks = tracks_of(run, signal)?;
    let at = |rpm: f64| tracks.amplitudes_at(rpm).unwrap_or_else(|| vec![f64::NAN; tracks.orders()]);
    let (high, low) = (at(TABLE_2_RPM[0]), at(TABLE_2_RPM[1]));
    Ok(high.into_iter().zip(low).map(|(h, l)| [h, l]).collect())
}

/// Order tracks (the paper's settings, docs/model.md §6) of a signal of the run, on its rotor speed.
pub fn tracks_of(run: &Run, signal: &[f64]) -> Result<OrderTracks, String> {
    order_tracks(&run.column("time"), signal, &run.column("omega1"), &OrderConfig::default()).map_err(|e| e.to_string())
}

/// Table 2 from the method-B stop: T̄ = T_norm, p̄ = p/p_nom, Δx̄ = dtv / mean|dtv|.
pub fn table_2(run: &Run, params: &Params) -> Result<Table2, String> {
    let torque = run.column("T_norm");
    let pressure: Vec<f64> = run.column("p").iter().map(|p| p / params.p_nom).collect();
    let dtv = run.column("dtv");
    let mean_abs_dtv = dtv.iter().map(|x| x.abs()).sum::<f64>() / dtv.len().max(1) as f64;
    if mean_abs_dtv.is_nan() || mean_abs_dtv <= 0.0 {
        return Err("the distortion at the pads is zero over the stop: Δx̄ is undefined".into());
    }
    let distortion: Vec<f64> = dtv.iter().map(|x| x / mean_abs_dtv).collect();
    let signal = |symbol, normalization: String, values: &[f64], paper| -> Result<SignalOrders, String> {
        Ok(SignalOrders { symbol, normalization, model: orders_at_table_2_speeds(run, values)?, paper })
    };
    Ok(Table2 {
        speeds_rpm: [TABLE_2_RPM[0], TABLE_2_RPM[1]],
        torque: signal("T̄", "T / Tr (Tr = μ·R·p_nom·A)".into(), &torque, PAPER_TABLE_2_TORQUE.as_slice())?,
        pressure: signal(
            "p̄",
            format!("p / p_nom (p_nom = {} Pa)", params.p_nom),
            &pressure,
            PAPER_TABLE_2_PRESSURE.as_slice(),
        )?,
        distortion: signal(
            "Δx̄",
            format!("dtv / mean|dtv| (mean|dtv| = {:.3e} m over the stop)", mean_abs_dtv),
            &distortion,
            PAPER_TABLE_2_DISTORTION.as_slice(),
        )?,
        separated_above_rpm: OrderConfig::default().separated_above_rpm(run.recording.rate),
    })
}

// ---------------------------------------------------------------------------------------------
// Table 4: the nonlinear model by method A (s = 1e6, 100) and method B
// ---------------------------------------------------------------------------------------------

/// One method's regime table, beside the paper's Table 4.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodTable {
    pub method: String,
    pub regimes: PaperComparison,
    /// The paper's value for this method, per paper regime.
    pub paper: [f64; 6],
}

impl MethodTable {
    /// The six paper regimes (after the start-up bounce), if the sequence is the paper's.
    pub fn paper_rows(&self) -> Option<Vec<&RegimeRow>> {
        self.regimes.paper_regime_rows()
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table4 {
    pub method_a_sharp: MethodTable,
    pub method_a_smooth: MethodTable,
    pub method_b: MethodTable,
}

impl Table4 {
    pub fn methods(&self) -> [&MethodTable; 3] {
        [&self.method_a_sharp, &self.method_a_smooth, &self.method_b]
    }
}

fn method_table(method: String, run: &Run, paper: [f64; 6]) -> Result<MethodTable, String> {
    Ok(MethodTable { method, regimes: PaperComparison::of(run.recording.regime_table()?), paper })
}

pub fn table_4(runs: &Runs) -> Result<Table4, String> {
    let column = |pick: fn(&Table4Row) -> f64| {
        let mut values = [0.0; 6];
        for (value, row) in values.iter_mut().zip(TABLE_4.iter()) {
            *value = pick(row);
        }
        values
    };
    Ok(Table4 {
        method_a_sharp: method_table(
            format!("method A, s = {SHARP_TANH:e}"),
            &runs.method_a_sharp,
            column(|r| r.method_a_s1e6),
        )?,
        method_a_smooth: method_table(
            format!("method A, s = {SMOOTH_TANH}"),
            &runs.method_a_smooth,
            column(|r| r.method_a_s100),
        )?,
        method_b: method_table("method B (exact events)".into(), &runs.method_b, column(|r| r.method_b))?,
    })
}

// ---------------------------------------------------------------------------------------------
// Table 3: the quasi-linear model over the nonlinear run's bands
// ---------------------------------------------------------------------------------------------

/// A speed band of the nonlinear run [rev/min], read where Table 4 reads it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpeedBand {
    pub rpm_high: f64,
    pub rpm_low: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuasiLinearRow {
    pub band: SpeedBand,
    pub analytical: f64,
    pub numerical_undamped: f64,
    pub numerical_damped: f64,
    pub paper: Table3Row,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table3 {
    pub rows: Vec<QuasiLinearRow>,
    /// The ζ1 = 0 run stuck before the end of the stop (its swing took ω1 to zero) [s, rev/min].
    pub undamped_stuck_at: Option<(f64, f64)>,
    /// Table 4's method-B T̄pp over the first band (full contact: must equal the damped column).
    pub nonlinear_first_band_pp: f64,
    /// Half the swing of ω1 against its mean in the undamped run over the last band (θ̇a1/θ̇r1).
    pub undamped_speed_swing: f64,
}

/// The samples of a run's first crossing of a speed band (its averaged speed falls through it).
fn band_samples(run: &Run, band: SpeedBand) -> Option<std::ops::RangeInclusive<usize>> {
    let first = run.first_at_or_below(band.rpm_high)?;
    let last = run.first_at_or_below(band.rpm_low)?;
    Some(first..=last.max(first))
}

fn extremes(values: &[f64]) -> (f64, f64) {
    values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

/// T̄pp of a run over its first crossing of a speed band.
fn band_pp(run: &Run, band: SpeedBand) -> f64 {
    band_samples(run, band).map_or(f64::NAN, |samples| {
        let (lo, hi) = extremes(&run.column("T_norm")[samples]);
        hi - lo
    })
}

/// Half the swing of ω1 over a speed band, against its mean: how far θ̇a1 reaches against θ̇r1.
fn band_speed_swing(run: &Run, band: SpeedBand) -> f64 {
    band_samples(run, band).map_or(f64::NAN, |samples| {
        let omega1 = &run.column("omega1")[samples];
        let (lo, hi) = extremes(omega1);
        let mean = omega1.iter().sum::<f64>() / omega1.len() as f64;
        0.5 * (hi - lo) / mean
    })
}

/// The four bands of Table 3 from the nonlinear run's six regimes (ΩA…ΩF).
pub fn table_3_bands(method_b: &Run, six: &[&RegimeRow]) -> [SpeedBand; 4] {
    let band_over = |t0: f64, t1: f64| SpeedBand { rpm_high: method_b.rpm_at(t0), rpm_low: method_b.rpm_at(t1) };
    let window = |row: &RegimeRow| row.reading_window();
    [
        // ΩB<Ω1<ΩA: the core of the first full-contact regime.
        {
            let (a, b) = window(six[0]);
            band_over(a, b)
        },
        // ΩD<Ω1<ΩB: both impact regimes of the order-2 resonance.
        band_over(six[1].t_start, six[2].t_end),
        // ΩE<Ω1<ΩD: the core of the full contact after the resonance.
        {
            let (a, b) = window(six[3]);
            band_over(a, b)
        },
        // ΩF<Ω1<ΩE: the order-3 single-sided impacts.
        band_over(six[4].t_start, six[4].t_end),
    ]
}

pub fn table_3(runs: &Runs, table_4: &Table4) -> Result<Table3, String> {
    let six = table_4.method_b.paper_rows().ok_or_else(|| {
        format!(
            "the method-B stop does not show the paper's six regimes, so Table 3 has no bands:\n{}",
            table_4.method_b.regimes.to_text()
        )
    })?;
    let mut params = runs.params.clone();
    params.clearance = ClearanceModel::None;
    let closed_form = QuasiLinear::from_params(&params).map_err(|e| e.to_string())?;
    let at_rpm = |rpm: f64| closed_form.time_at_rotor_speed(rpm_to_rad_s(rpm));
    let bands = table_3_bands(&runs.method_b, &six);
    let undamped_speed_swing = band_speed_swing(&runs.quasi_linear_undamped, bands[3]);
    let rows = bands
        .into_iter()
        .zip(TABLE_3)
        .map(|(band, paper)| QuasiLinearRow {
            band,
            analytical: closed_form.torque_norm_pp(at_rpm(band.rpm_high), at_rpm(band.rpm_low)),
            numerical_undamped: band_pp(&runs.quasi_linear_undamped, band),
            numerical_damped: band_pp(&runs.quasi_linear_damped, band),
            paper,
        })
        .collect();
    let undamped = &runs.quasi_linear_undamped;
    let undamped_stuck_at = undamped.recording.standstill_time.map(|t| (t, undamped.rpm_at(t - 0.2)));
    Ok(Table3 { rows, undamped_stuck_at, nonlinear_first_band_pp: six[0].t_norm_pp, undamped_speed_swing })
}

// ---------------------------------------------------------------------------------------------
// All tables and the Markdown
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tables {
    pub table_2: Table2,
    pub table_3: Table3,
    pub table_4: Table4,
    /// Method B: rotor standstill [s] and contact switches up to it.
    pub standstill_time: Option<f64>,
    pub contact_switches: u64,
}

impl Tables {
    pub fn from_runs(runs: &Runs) -> Result<Tables, String> {
        let table_4 = table_4(runs)?;
        Ok(Tables {
            table_2: table_2(&runs.method_b, &runs.params)?,
            table_3: table_3(runs, &table_4)?,
            table_4,
            standstill_time: runs.method_b.recording.standstill_time,
            contact_switches: runs.method_b.recording.contact_switches,
        })
    }

    /// `tables.md`: the three tables beside the paper's, the disagreements in words, the figures.
    pub fn to_markdown(&self, figures: &[PathBuf], simulate_seconds: f64) -> String {
        let mut md = String::new();
        md.push_str("# BrakeCorner against Sen, Dreyer & Singh (J. Sound Vib. 2012)\n\n");
        md.push_str("All numbers below are computed by `brake-corner report` from the calibrated parameter set ");
        md.push_str(
            "(`data/paper-params.json`); the paper's values stand beside them. T̄ = T/Tr with Tr = μ·R·p_nom·A.\n\n",
        );
        let _ = writeln!(
            md,
            "Method-B stop (exact events, the default): rotor standstill at **t = {}**, **{}** contact switches \
             (crossings of |δ| = b) up to it. The five runs took {:.2} s of wall time.\n",
            self.standstill_time.map_or("— (not reached)".to_string(), |t| format!("{t:.4} s")),
            self.contact_switches,
            simulate_seconds
        );
        md.push_str(&self.table_4_markdown());
        md.push_str(&self.table_3_markdown());
        md.push_str(&self.table_2_markdown());
        md.push_str("## Figures\n\n");
        for path in figures {
            if let Some(name) = path.file_name().and_then(|n| n.to_str()) {
                let _ = writeln!(md, "![{name}]({name})\n");
            }
        }
        md
    }

    fn table_4_markdown(&self) -> String {
        let t4 = &self.table_4;
        let mut md = String::from("## Table 4 — nonlinear model, T̄pp per speed regime (docs/model.md §6a)\n\n");
        md.push_str("Each cell: this model / the paper. Impact regimes are read over their whole span, full-contact ");
        md.push_str("regimes over their core (1.7 s in from either end).\n\n");
        let method_tables = t4.methods();
        let methods: Vec<&str> = method_tables.iter().map(|m| m.method.as_str()).collect();
        md.push_str(&markdown_header(&["regime", "contact", "measured"], &methods));
        let rows: Vec<Option<Vec<&RegimeRow>>> = t4.methods().iter().map(|m| m.paper_rows()).collect();
        for (i, paper) in TABLE_4.iter().enumerate() {
            let kind = rows.iter().flatten().next().map_or("—", |r| r[i].kind.label());
            let _ = write!(md, "| {} | {} | {:.2} | ", paper.label, kind, paper.measured);
            for (m, r) in t4.methods().iter().zip(&rows) {
                match r {
                    Some(r) => {
                        let _ = write!(md, "{:.2} / {:.2} | ", r[i].t_norm_pp, m.paper[i]);
                    }
                    None => {
                        let _ = write!(md, "— / {:.2} | ", m.paper[i]);
                    }
                }
            }
            md.push('\n');
        }
        md.push_str("\nSpeed bands found [rev/min] (Ω1 averaged over 0.25 s), and impacts (contact entries):\n\n");
        md.push_str(&markdown_header(&["regime"], &methods));
        let startup: Vec<Option<&RegimeRow>> =
            t4.methods().iter().map(|m| m.regimes.table.rows.iter().find(|r| r.startup)).collect();
        md.push_str("| start-up bounce | ");
        for s in &startup {
            match s {
                Some(r) => {
                    let _ = write!(
                        md,
                        "{:.0} → {:.0} ({} impacts, T̄pp {:.2}) | ",
                        r.rpm_start, r.rpm_end, r.impacts, r.t_norm_pp
                    );
                }
                None => md.push_str("— | "),
            }
        }
        md.push('\n');
        for (i, paper) in TABLE_4.iter().enumerate() {
            let _ = write!(md, "| {} | ", paper.label);
            for r in &rows {
                match r {
                    Some(r) => {
                        let _ = write!(md, "{:.0} → {:.0} ({}) | ", r[i].rpm_start, r[i].rpm_end, r[i].impacts);
                    }
                    None => md.push_str("— | "),
                }
            }
            md.push('\n');
        }
        for m in t4.methods() {
            if !m.regimes.matches_paper() {
                let _ = writeln!(
                    md,
                    "\n**{}**: the regime sequence differs from the paper's six:\n\n```\n{}```",
                    m.method,
                    m.regimes.to_text()
                );
            }
        }
        md.push_str(&self.table_4_notes());
        md
    }

    fn table_4_notes(&self) -> String {
        let t4 = &self.table_4;
        let mut md = String::from("\n**How it compares, and why.** ");
        let (Some(b), Some(sharp), Some(smooth)) =
            (t4.method_b.paper_rows(), t4.method_a_sharp.paper_rows(), t4.method_a_smooth.paper_rows())
        else {
            md.push_str(
                "A method's regime sequence differs from the paper's (see above), so its rows are not compared.\n\n",
            );
            return md;
        };
        let deviation = |rows: &[&RegimeRow], paper: &[f64; 6]| {
            rows.iter().zip(paper).map(|(r, p)| 100.0 * (r.t_norm_pp / p - 1.0)).collect::<Vec<f64>>()
        };
        let b_dev = deviation(&b, &t4.method_b.paper);
        let worst = b_dev.iter().fold(0.0_f64, |w, d| w.max(d.abs()));
        let _ = write!(
            md,
            "Method B is within {worst:.1} % of the paper's method-B column in every regime (largest: {:+.1} % in \
             the single-sided regime ΩC<Ω1<ΩB, {:+.1} % in the double-sided one). The parameter set was calibrated \
             to this table (R, X_n, φ_n in data/paper-params.json), so the agreement is a fit, not an independent \
             prediction. ",
            b_dev[1], b_dev[2]
        );
        let spread = sharp.iter().zip(&b).map(|(a, b)| (a.t_norm_pp - b.t_norm_pp).abs()).fold(0.0_f64, f64::max);
        let _ = write!(
            md,
            "Method A with s = 1e6 agrees with method B to {spread:.3} in T̄pp, as in the paper: its smoothing width \
             1/s = 1e-6 rad is far below b = 7e-3 rad. "
        );
        // Impact rows between ΩF's and the last regime are ΩF's too (docs/model.md §6a): the band ends with them.
        let extra: Vec<&RegimeRow> = t4
            .method_a_smooth
            .regimes
            .rows()
            .skip_while(|(r, _)| !std::ptr::eq(*r, smooth[4]))
            .skip(1)
            .take_while(|(_, paper)| paper.is_none())
            .map(|(r, _)| r)
            .collect();
        let order_3_band_end = extra.last().map_or(smooth[4].rpm_end, |r| r.rpm_end);
        let split_note = match extra.as_slice() {
            [] => String::new(),
            rows => format!(
                " (single-sided to {:.0} rev/min, then {} with +b contacts, which the table lists as a regime \
                 of its own beside ΩF)",
                smooth[4].rpm_end,
                rows.iter().map(|r| format!("{:.0} → {:.0}", r.rpm_start, r.rpm_end)).collect::<Vec<_>>().join(", ")
            ),
        };
        let raise = |i: usize| 100.0 * (smooth[i].t_norm_pp / b[i].t_norm_pp - 1.0);
        let paper_raise = |i: usize| 100.0 * (t4.method_a_smooth.paper[i] / t4.method_b.paper[i] - 1.0);
        let _ = write!(
            md,
            "Method A with s = 100 (s·b ≈ 0.7: the smoothing is wider than the clearance) raises T̄pp after the \
             resonance against method B, as the paper's column does ({:+.0} %, {:+.0} %, {:+.0} % in the last three \
             regimes; the paper: {:+.0} %, {:+.0} %, {:+.0} %), and widens the order-3 impact band to {:.0} → {:.0} \
             rev/min{}. \
             It does **not** reproduce the paper's {:.2} for Ω1 < ΩF ({:.2} here): the paper's value comes from \
             contacts that barely graze zero torque (its Fig 10b), and how strongly the smoothing turns them into \
             impacts depends on the order-3 forcing and on b·K12/Trf, which here are calibrated values, not the \
             paper's (unknown) ones. ",
            raise(3),
            raise(4),
            raise(5),
            paper_raise(3),
            paper_raise(4),
            paper_raise(5),
            smooth[4].rpm_start,
            order_3_band_end,
            split_note,
            t4.method_a_smooth.paper[5],
            smooth[5].t_norm_pp
        );
        let _ = write!(
            md,
            "Against the measured column, method B under-predicts the order-3 regimes ({:.2} vs {:.2} and {:.2} vs \
             {:.2}), as the paper's model does ({:.2} and {:.2}).\n\n",
            b[4].t_norm_pp,
            TABLE_4[4].measured,
            b[5].t_norm_pp,
            TABLE_4[5].measured,
            t4.method_b.paper[4],
            t4.method_b.paper[5]
        );
        md
    }

    fn table_3_markdown(&self) -> String {
        let t3 = &self.table_3;
        let mut md = String::from("## Table 3 — quasi-linear model (no clearance), T̄pp\n\n");
        md.push_str(
            "Read over the method-B run's bands (the same windows as Table 4: the core of a full-contact regime, \
             the whole of the impact regimes), as the paper does. Analytical: the closed form of docs/model.md §7 \
             (C12 = cp = 0, `QuasiLinear::torque_norm_pp`). Numerical: the engine with clearance_model = 3 \
             (no clearance), ζ1 = 0 and ζ1 = 0.008, pad damping as in the parameter set, started on the mean \
             motion δ(0) = (Λ·I1 − Trf)/K12 so that no free oscillation from the start is carried. \
             Each cell: this model / the paper.\n\n",
        );
        md.push_str("| band | speed [rev/min] | measured | analytical | numerical ζ1 = 0 | numerical ζ1 = 0.008 |\n");
        md.push_str("|---|---|---|---|---|---|\n");
        for r in &t3.rows {
            let _ = writeln!(
                md,
                "| {} | {:.0} → {:.0} | {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} |",
                r.paper.label,
                r.band.rpm_high,
                r.band.rpm_low,
                r.paper.measured,
                r.analytical,
                r.paper.analytical,
                r.numerical_undamped,
                r.paper.numerical_undamped,
                r.numerical_damped,
                r.paper.numerical_damped
            );
        }
        md.push_str(&self.table_3_notes());
        md
    }

    fn table_3_notes(&self) -> String {
        let t3 = &self.table_3;
        let mut md = String::from("\n**Where this parameter set cannot match the paper, and why.** ");
        if let Some(first) = t3.rows.first() {
            let _ = write!(
                md,
                "Before the resonance (ΩB<Ω1<ΩA) the closed form and the undamped numerical model agree \
                 ({:.2} vs {:.2}, {:+.1} %; the paper: {:.2} vs {:.2}): the closed form's assumptions (θa2 ≈ 0, θ̇a1 \
                 small against θ̇r1 in the friction torque) hold there. Both undamped columns lie above the damped \
                 one already there because the onset of the forcing at t = 0 excites a free oscillation at ωn that \
                 without damping never decays (the closed form carries it too, in the lower limits of its Fresnel \
                 integrals). ",
                first.analytical,
                first.numerical_undamped,
                100.0 * (first.numerical_undamped / first.analytical - 1.0),
                first.paper.analytical,
                first.paper.numerical_undamped
            );
            let _ = write!(
                md,
                "In full contact the nonlinear model is the quasi-linear one with its twist shifted by b, so over \
                 this band the damped quasi-linear value must equal Table 4's method B: here it does ({:.2} vs \
                 {:.2}), while the paper's two tables give {:.2} and {:.2} — the paper's quasi-linear runs cannot \
                 have used the parameters of its nonlinear runs (or were read over other windows), so no one \
                 parameter set reproduces both Table 3 and Table 4. ",
                first.numerical_damped,
                t3.nonlinear_first_band_pp,
                first.paper.numerical_damped,
                self.table_4.method_b.paper[0]
            );
        }
        let ratios = |pick: fn(&QuasiLinearRow) -> (f64, f64)| {
            t3.rows
                .iter()
                .map(|r| pick(r).0 / pick(r).1)
                .fold((f64::INFINITY, 0.0_f64), |(lo, hi), q| (lo.min(q), hi.max(q)))
        };
        let analytical = ratios(|r| (r.analytical, r.paper.analytical));
        let undamped = ratios(|r| (r.numerical_undamped, r.paper.numerical_undamped));
        let damped = ratios(|r| (r.numerical_damped, r.paper.numerical_damped));
        let _ = write!(
            md,
            "This set is calibrated to Table 4 (R, X_n, φ_n in data/paper-params.json), not to the quasi-linear \
             model, whose resonant amplitude is set by X_n and the damping alone (no clearance to limit it); \
             against the paper the analytical values come out {:.2}–{:.2} times, the undamped numerical ones \
             {:.2}–{:.2} times and the damped ones {:.2}–{:.2} times the paper's. ",
            analytical.0, analytical.1, undamped.0, undamped.1, damped.0, damped.1
        );
        if let Some(last) = t3.rows.last() {
            let _ = write!(
                md,
                "Past the order-2 resonance the analytical and undamped numerical values part ({:.2} vs {:.2} for \
                 ΩF<Ω1<ΩE): there θ̇a1 swings to {:.0} % of θ̇r1 in the undamped run (the paper: almost 40 %), so \
                 its feedback into the friction torque (and the pad damping cp, which the closed form drops) is no \
                 longer negligible — the paper gives the same cause for its own gap. Neither undamped model lets \
                 the resonant amplitude decay, as in the paper. ",
                last.analytical,
                last.numerical_undamped,
                100.0 * t3.undamped_speed_swing
            );
        }
        if let Some((t, rpm)) = t3.undamped_stuck_at {
            let _ = write!(
                md,
                "The undamped run's torque swing takes the rotor speed itself to zero at t = {t:.2} s (mean speed \
                 ≈ {rpm:.0} rev/min), where the rotor sticks: its stop ends early, below every band of the table."
            );
        }
        md.push_str("\n\n");
        md
    }

    fn table_2_markdown(&self) -> String {
        let t2 = &self.table_2;
        let mut md = String::from("## Table 2 — order amplitudes (normalized) at 975 and 635 rev/min\n\n");
        let _ = write!(
            md,
            "Order tracks of the method-B stop (4096-point Hamming STFT, hop 98, 5 Hz band per order; docs/model.md §6), \
             read at Ω1 = {:.0} and {:.0} rev/min. Each cell: this model / the paper's measurement.\n\n",
            t2.speeds_rpm[0], t2.speeds_rpm[1]
        );
        md.push_str("| n | T̄ 975 | T̄ 635 | p̄ 975 | p̄ 635 | Δx̄ 975 | Δx̄ 635 |\n|---|---|---|---|---|---|---|\n");
        for n in 0..5 {
            let _ = write!(md, "| {} |", n + 1);
            for signal in [&t2.torque, &t2.pressure, &t2.distortion] {
                for speed in 0..2 {
                    let model = signal.model.get(n).map_or(f64::NAN, |m| m[speed]);
                    let _ = write!(md, " {:.3} / {:.3} |", model, signal.paper[n][speed]);
                }
            }
            md.push('\n');
        }
        md.push('\n');
        for signal in [&t2.torque, &t2.pressure, &t2.distortion] {
            let _ = writeln!(md, "- {} = {}", signal.symbol, signal.normalization);
        }
        md.push_str(&self.table_2_notes());
        md
    }

    fn table_2_notes(&self) -> String {
        let t2 = &self.table_2;
        let ratio = |s: &SignalOrders, n: usize, speed: usize| s.model[n][speed] / s.model[1][speed];
        let paper_ratio = |s: &SignalOrders, n: usize, speed: usize| s.paper[n][speed] / s.paper[1][speed];
        let mut md = String::from("\n**Where this parameter set cannot match the paper.** ");
        let _ = write!(
            md,
            "T̄: the distortion amplitudes were calibrated to the Table 4 torques (order 2 sets the resonant peak, \
             order 3 the second single-sided regime), not to these order amplitudes. At 975 rev/min the model's \
             order 1 is {:.3} against the measured {:.3}: the rig's torque carries more order-1 content than a \
             distortion of X_1/X_2 = {:.2} gives. At 635 rev/min, on the order-2 resonance, the model's order 2 \
             is {:.2} against {:.2} although its double-sided T̄pp is the smaller ({:.2} vs {:.2}, Table 4): the \
             measured swing is spread over more orders (orders 1, 3, 5 there: {:.3}, {:.3}, {:.3} measured, \
             {:.3}, {:.3}, {:.3} here). ",
            t2.torque.model[0][0],
            t2.torque.paper[0][0],
            ratio(&t2.distortion, 0, 0),
            t2.torque.model[1][1],
            t2.torque.paper[1][1],
            self.table_4.method_b.paper_rows().map_or(f64::NAN, |rows| rows[2].t_norm_pp),
            TABLE_4[2].measured,
            t2.torque.paper[0][1],
            t2.torque.paper[2][1],
            t2.torque.paper[4][1],
            t2.torque.model[0][1],
            t2.torque.model[2][1],
            t2.torque.model[4][1],
        );
        let _ = write!(
            md,
            "p̄: the model's p is the pad contact pressure (pr·A + kp·x + cp·ẋ)/A, whose order n is ≈ kp·X_n/(A·p_nom) \
             at every speed ({:.3} for n = 2 here), while the paper measured the hydraulic line pressure behind an \
             overdamped hydraulic system that the model does not have (the paper: its higher orders diminish for \
             that reason) — a different quantity, so p̄ cannot match. ",
            t2.pressure.model[1][0]
        );
        let _ = write!(
            md,
            "Δx̄: normalized by the mean of |dtv| of the model's zero-mean distortion; the paper's reference \
             (\"the mean value of Δx\") is not defined precisely enough to reproduce, so only the ratios between \
             orders compare: order 1/order 2 = {:.2} here vs {:.2} measured at 975 rev/min, order 3/order 2 = {:.2} \
             vs {:.2}, order 5/order 2 = {:.2} vs {:.2}. \
             Below {:.0} rev/min neighbouring orders share a 5 Hz band, so no track there is one order's.\n\n",
            ratio(&t2.distortion, 0, 0),
            paper_ratio(&t2.distortion, 0, 0),
            ratio(&t2.distortion, 2, 0),
            paper_ratio(&t2.distortion, 2, 0),
            ratio(&t2.distortion, 4, 0),
            paper_ratio(&t2.distortion, 4, 0),
            t2.separated_above_rpm
        );
        md
    }
}

/// A Markdown table's header row and separator: the fixed leading columns, then `columns`.
fn markdown_header(leading: &[&str], columns: &[&str]) -> String {
    let names: Vec<&str> = leading.iter().chain(columns).copied().collect();
    format!("| {} |\n|{}\n", names.join(" | "), "---|".repeat(names.len()))
}
