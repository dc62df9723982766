//! The corner braking the quarter vehicle (docs/model.md §8) as a co-simulation of two
//! subsystems coupled at a communication step h, against the monolithic scipy reference.
//!
//! Couplings: Gauss–Seidel (the corner steps first, the vehicle then steps with the corner's
//! new ω2), Jacobi (both step with the other's output at the start of the step, what fixed-step
//! masters do), and Jacobi with each input held at the midpoint of its linear extrapolation from
//! the last two communication values, u_k + ½(u_k − u_{k−1}). Each is run at h = 2⁻¹³, 2⁻¹¹,
//! 2⁻⁹, 2⁻⁷ and 1e-2 s and compared with the reference: standstill, the vehicle speed at 5, 10
//! and 15 s, and T̄pp per regime.
//!
//! T̄pp is read over the reference's regime windows (docs/model.md §6a: all of an impact
//! regime, the core of a full-contact one), so that it measures the coupling error and not a
//! shifted regime boundary; the run's own regime table (brake_corner::analysis::regimes) is
//! shown beside it. The corner is sampled at the reference's rate inside every communication
//! step (its outputs do not depend on that), so a coarse h is not also a coarse sampling.
//!
//!     python tests/python/vehicle_reference.py        # writes target/vehicle_reference.json
//!     cargo run --release --example vehicle_coupling [-- --scheme gs|jacobi|jacobi-mid
//!         --h 2^-11 --reference FILE --check]
//!
//! `--scheme` and `--h` may repeat (default: all); `--check` exits with an error unless
//! Gauss–Seidel at 2⁻¹¹ s is within 1 % of the reference in every regime (over the reference's
//! windows, and in its own regime table) and within 1e-3 m/s in v;
//! `--figure FILE` draws the Gauss–Seidel stop at 2⁻¹¹ s (wheel and vehicle speed, T̄, Fx) as
//! docs/fig_vehicle_stop.png is drawn.
//!
//! The midpoint extrapolation is the FMUs' own (`brake_corner::vehicle::coupling`, their
//! parameter input_extrapolation = 1): this study predicts what the masters do.

use brake_corner::numeric::max_or_nan;
use std::path::PathBuf;

use brake_corner::analysis::regimes::{reading_window, regime_table, ContactKind};
use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{SimError, Simulation, SolverOptions};
use brake_corner::vehicle::coupling::{Extrapolation, InputHistory};
use brake_corner::vehicle::{corner_as_wheel, QuarterVehicle, VehicleParams, WHEEL_INERTIA};
use serde_json::Value;

/// The communication steps of the study [s].
const STEPS: [(&str, f64); 5] =
    [("2^-13", 1.0 / 8192.0), ("2^-11", 1.0 / 2048.0), ("2^-9", 1.0 / 512.0), ("2^-7", 1.0 / 128.0), ("1e-2", 1e-2)];
/// A run that has not stopped by then never will (the reference stops at ≈ 20.15 s) [s].
const T_MAX: f64 = 40.0;
/// Beyond these the coupling has gone unstable: stop before the integrators grind [rad/s, N·m].
const OMEGA_LIMIT: f64 = 1e3;
const TORQUE_LIMIT: f64 = 1e6;
/// `--check` limits for Gauss–Seidel at 2⁻¹¹ s.
const CHECK_PP: f64 = 0.01;
const CHECK_V: f64 = 1e-3;
/// The step size study reports the largest h within this of the reference in every regime.
const STUDY_PP: f64 = 0.02;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scheme {
    GaussSeidel,
    Jacobi,
    JacobiMidpoint,
}

impl Scheme {
    const ALL: [Scheme; 3] = [Scheme::GaussSeidel, Scheme::Jacobi, Scheme::JacobiMidpoint];

    fn parse(s: &str) -> Option<Scheme> {
        Scheme::ALL.into_iter().find(|k| k.key() == s)
    }
    fn key(self) -> &'static str {
        match self {
            Scheme::GaussSeidel => "gs",
            Scheme::Jacobi => "jacobi",
            Scheme::JacobiMidpoint => "jacobi-mid",
        }
    }
    fn title(self) -> &'static str {
        match self {
            Scheme::GaussSeidel => "Gauss–Seidel: the corner first, then the vehicle with the corner's new ω2",
            Scheme::Jacobi => "Jacobi: both with the other's output at the start of the step",
            Scheme::JacobiMidpoint => "Jacobi, each input held at u_k + ½(u_k − u_{k−1})",
        }
    }
}

/// What the Python reference wrote.
struct Reference {
    stop_time: f64,
    speed_times: Vec<f64>,
    v: Vec<f64>,
    sample_rate: f64,
    /// The regimes after the start-up: kind, start, end [s], T̄pp.
    regimes: Vec<(ContactKind, f64, f64, f64)>,
}

impl Reference {
    fn read(path: &PathBuf) -> Result<Reference, String> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            format!("{}: {e}\nwrite it first: python tests/python/vehicle_reference.py", path.display())
        })?;
        let json: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let number =
            |v: &Value, what: &str| v.as_f64().ok_or_else(|| format!("{}: `{what}` is not a number", path.display()));
        let numbers = |key: &str| -> Result<Vec<f64>, String> {
            json[key].as_array().ok_or(format!("no `{key}` list"))?.iter().map(|v| number(v, key)).collect()
        };
        let mut regimes = Vec::new();
        for row in json["regime_table"]["rows"].as_array().ok_or("no regime_table.rows")? {
            if row["startup"].as_bool() == Some(true) {
                continue;
            }
            let kind: ContactKind = row["kind"].as_str().ok_or("a regime without kind")?.parse()?;
            regimes.push((
                kind,
                number(&row["t_start"], "t_start")?,
                number(&row["t_end"], "t_end")?,
                number(&row["t_norm_pp"], "t_norm_pp")?,
            ));
        }
        Ok(Reference {
            stop_time: number(&json["stop_time"], "stop_time")?,
            speed_times: numbers("speed_times")?,
            v: numbers("v")?,
            sample_rate: number(&json["sample_rate"], "sample_rate")?,
            regimes,
        })
    }
}

/// Samples of one coupled run.
#[derive(Default)]
struct Run {
    time: Vec<f64>,
    t_norm: Vec<f64>,
    omega1: Vec<f64>,
    omega2: Vec<f64>,
    delta: Vec<f64>,
    /// (t, v, Fx) of the vehicle at every communication point.
    vehicle: Vec<(f64, f64, f64)>,
    /// The vehicle speed at the reference's speed times (as far as the run got).
    v: Vec<f64>,
    standstill: Option<f64>,
    switches: u64,
    /// Why the run ended early (instability), with the time.
    failure: Option<String>,
}

/// The two subsystems, each with its input held over a communication step.
struct Coupled {
    corner: Simulation,
    vehicle: QuarterVehicle,
    p_r: f64,
}

impl Coupled {
    fn new() -> Result<Coupled, SimError> {
        let options = SolverOptions { max_steps_per_advance: 100_000, ..SolverOptions::default() };
        let params = corner_as_wheel(&Params::paper(), WHEEL_INERTIA)?;
        let p_r = params.p_nom;
        let corner = Simulation::with_inputs(params, Inputs { p_r, t_ext: 0.0 }, options)?;
        let vehicle = QuarterVehicle::new(VehicleParams::default(), options)?;
        Ok(Coupled { corner, vehicle, p_r })
    }

    /// Advances the corner to `t`, sampling it at every sample time on the way.
    fn advance_corner(&mut self, t: f64, rate: f64, run: &mut Run) -> Result<(), SimError> {
        loop {
            let sample_time = run.time.len() as f64 / rate;
            if sample_time > t {
                break;
            }
            self.corner.advance_to(sample_time)?;
            let out = self.corner.outputs();
            run.time.push(sample_time);
            run.t_norm.push(out.t_norm);
            run.omega1.push(out.omega1);
            run.omega2.push(out.omega2);
            run.delta.push(out.delta);
        }
        self.corner.advance_to(t)
    }

    /// Advances the vehicle to `t`, reading v at the speed times on the way.
    fn advance_vehicle(&mut self, t: f64, speed_times: &[f64], run: &mut Run) -> Result<(), SimError> {
        while let Some(&s) = speed_times.get(run.v.len()).filter(|&&s| s <= t) {
            self.vehicle.advance_to(s)?;
            run.v.push(self.vehicle.outputs().v);
        }
        self.vehicle.advance_to(t)?;
        let out = self.vehicle.outputs();
        run.vehicle.push((t, out.v, out.fx));
        Ok(())
    }
}

fn couple(scheme: Scheme, h: f64, reference: &Reference) -> Result<Run, SimError> {
    let mut sys = Coupled::new()?;
    let mut run = Run::default();
    let rate = reference.sample_rate;
    // Run on a little past the standstill, so that a sample at rest ends the regime table.
    let mut t_end = T_MAX;
    let extrapolation = if scheme == Scheme::JacobiMidpoint { Extrapolation::Midpoint } else { Extrapolation::Hold };
    let (mut torque_history, mut omega_history) = (InputHistory::<1>::default(), InputHistory::<1>::default());
    let mut k = 0u64;
    while (k as f64) * h < t_end {
        let (t_now, t_next) = (k as f64 * h, (k + 1) as f64 * h);
        let (omega_now, torque_now) = (sys.corner.outputs().omega2, sys.vehicle.outputs().t_wheel);
        let step = (|| {
            let [t_ext] = torque_history.held(extrapolation, t_now, h, [torque_now]);
            sys.corner.set_inputs(Inputs { p_r: sys.p_r, t_ext })?;
            if scheme != Scheme::GaussSeidel {
                let [omega_w] = omega_history.held(extrapolation, t_now, h, [omega_now]);
                sys.vehicle.set_omega_w(omega_w)?;
            }
            sys.advance_corner(t_next, rate, &mut run)?;
            if scheme == Scheme::GaussSeidel {
                sys.vehicle.set_omega_w(sys.corner.outputs().omega2)?;
            }
            sys.advance_vehicle(t_next, &reference.speed_times, &mut run)
        })();
        let (omega, torque) = (sys.corner.outputs().omega2, sys.vehicle.outputs().t_wheel);
        let failure = match step {
            Err(e) => Some(e.to_string()),
            Ok(()) if !(omega.abs() < OMEGA_LIMIT && torque.abs() < TORQUE_LIMIT) => {
                Some(format!("diverged: ω2 = {omega:.3e} rad/s, T_wheel = {torque:.3e} N·m"))
            }
            Ok(()) => None,
        };
        if let Some(why) = failure {
            run.failure = Some(format!("at t = {t_next:.4} s: {why}"));
            break;
        }
        if let (Some(stop), true) = (sys.corner.standstill_time(), t_end == T_MAX) {
            t_end = stop + 2.0 / rate;
        }
        k += 1;
    }
    run.standstill = sys.corner.standstill_time();
    run.switches = sys.corner.standstill_switches().unwrap_or(sys.corner.contact_switches());
    Ok(run)
}

/// T̄pp of the run over each reference regime's window, relative to the reference's.
fn windowed_errors(run: &Run, reference: &Reference) -> Option<Vec<f64>> {
    reference
        .regimes
        .iter()
        .map(|&(kind, t0, t1, pp_ref)| {
            let (w0, w1) = reading_window(kind, t0, t1);
            if run.time.last().is_none_or(|&t| t < w1) {
                return None; // the run did not get there
            }
            let inside = run.time.iter().zip(&run.t_norm).filter(|(t, _)| (w0..=w1).contains(*t)).map(|(_, v)| *v);
            let (lo, hi) = inside.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
            Some((hi - lo) / pp_ref - 1.0)
        })
        .collect()
}

/// The run's own regime table against the reference's: how it reads, and its worst T̄pp
/// error when the regime sequence is the reference's.
fn own_table(run: &Run, reference: &Reference, b: f64) -> (String, Option<f64>) {
    let Ok(table) = regime_table(&run.time, &run.t_norm, &run.omega1, &run.delta, b) else {
        return ("-".into(), None);
    };
    let rows: Vec<_> = table.rows.iter().filter(|r| !r.startup).collect();
    let same = rows.len() == reference.regimes.len() && rows.iter().zip(&reference.regimes).all(|(r, q)| r.kind == q.0);
    if same {
        let worst = max_or_nan(rows.iter().zip(&reference.regimes).map(|(r, q)| (r.t_norm_pp / q.3 - 1.0).abs()));
        (format!("same regimes, worst {:+.2} %", 100.0 * worst), Some(worst))
    } else {
        let kinds: Vec<&str> = rows.iter().map(|r| r.kind.label().split(' ').next().unwrap_or("")).collect();
        (format!("other regimes: {}", kinds.join(", ")), None)
    }
}

struct Outcome {
    errors: Option<Vec<f64>>,
    dv: Option<f64>,
    /// The worst T̄pp error of the run's own regime table (None: other regimes).
    own_worst: Option<f64>,
}

fn report(scheme: Scheme, label: &str, h: f64, reference: &Reference, b: f64) -> Result<Outcome, SimError> {
    let wall = std::time::Instant::now();
    let run = couple(scheme, h, reference)?;
    let errors = windowed_errors(&run, reference);
    let dv = (run.v.len() == reference.v.len())
        .then(|| max_or_nan(run.v.iter().zip(&reference.v).map(|(a, b)| (a - b).abs())));
    let stop = match run.standstill {
        Some(t) => format!("{t:>9.4} ({:+7.1} ms)", 1e3 * (t - reference.stop_time)),
        None => format!("{:>22}", "none"),
    };
    let (own, own_worst) = own_table(&run, reference, b);
    let pp = match &errors {
        Some(e) => e.iter().map(|x| format!("{:>+8.2}", 100.0 * x)).collect::<Vec<_>>().join(""),
        None => format!("{:>8}", "-"),
    };
    println!(
        "{label:<7} {stop} {:>6} {:>9} {pp}   {}  [{:.1} s]",
        run.switches,
        dv.map_or("-".into(), |d| format!("{d:.1e}")),
        own,
        wall.elapsed().as_secs_f64()
    );
    if let Some(why) = &run.failure {
        println!("        unstable {why}");
    }
    Ok(Outcome { errors, dv, own_worst })
}

struct Args {
    reference: PathBuf,
    schemes: Vec<Scheme>,
    steps: Vec<(String, f64)>,
    check: bool,
    figure: Option<PathBuf>,
}

fn parse_step(s: &str) -> Result<(String, f64), String> {
    let value = match s.strip_prefix("2^") {
        Some(exp) => exp.parse::<i32>().map(|e| 2f64.powi(e)).map_err(|e| format!("--h {s}: {e}"))?,
        None => s.parse::<f64>().map_err(|e| format!("--h {s}: {e}"))?,
    };
    if !(value > 0.0 && value.is_finite()) {
        return Err(format!("--h {s}: a step must be > 0"));
    }
    Ok((s.to_string(), value))
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        reference: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/vehicle_reference.json"),
        schemes: Vec::new(),
        steps: Vec::new(),
        check: false,
        figure: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--reference" => args.reference = PathBuf::from(value()?),
            "--scheme" => {
                let v = value()?;
                args.schemes.push(Scheme::parse(&v).ok_or(format!("--scheme {v}: gs, jacobi or jacobi-mid"))?);
            }
            "--h" => args.steps.push(parse_step(&value()?)?),
            "--check" => args.check = true,
            "--figure" => args.figure = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if args.schemes.is_empty() {
        args.schemes = Scheme::ALL.to_vec();
    }
    if args.steps.is_empty() {
        args.steps = STEPS.iter().map(|&(l, h)| (l.to_string(), h)).collect();
    }
    Ok(args)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    let reference = Reference::read(&args.reference)?;
    let b = Params::paper().b;
    let regimes: Vec<String> = reference.regimes.iter().map(|r| format!("{:.2}", r.3)).collect();
    println!(
        "reference ({}): standstill {:.4} s, v = {:?} m/s, T̄pp {}",
        args.reference.display(),
        reference.stop_time,
        reference.v,
        regimes.join(" / ")
    );
    if let Some(path) = &args.figure {
        let run = couple(Scheme::GaussSeidel, 1.0 / 2048.0, &reference)?;
        figure::draw(&run, b, path)?;
        println!("drew the Gauss–Seidel stop at 2^-11 s into {}", path.display());
        return Ok(());
    }
    let mut check_failures = Vec::new();
    for &scheme in &args.schemes {
        println!("\n{}", scheme.title());
        println!(
            "{:<7} {:>22} {:>6} {:>9} {:^32}   own regime table",
            "h", "standstill [s]", "events", "max|Δv|", "T̄pp error per regime [%]"
        );
        let mut within = None;
        let mut broken = false;
        let mut steps = args.steps.clone();
        steps.sort_by(|a, b| a.1.total_cmp(&b.1));
        for (label, h) in &steps {
            let outcome = report(scheme, label, *h, &reference, b)?;
            let worst = outcome.errors.as_ref().map(|e| e.iter().fold(0.0f64, |m, x| m.max(x.abs())));
            broken |= worst.is_none_or(|w| w >= STUDY_PP);
            if !broken {
                within = Some(label.clone());
            }
            if args.check && scheme == Scheme::GaussSeidel && label == "2^-11" {
                if worst.is_none_or(|w| w >= CHECK_PP) {
                    check_failures.push(format!("Gauss–Seidel at 2^-11: T̄pp off by {worst:?} (limit {CHECK_PP})"));
                }
                if outcome.own_worst.is_none_or(|w| w >= CHECK_PP) {
                    let off = outcome.own_worst;
                    check_failures.push(format!(
                        "Gauss–Seidel at 2^-11: its own regime table is off by {off:?} (limit {CHECK_PP})"
                    ));
                }
                if outcome.dv.is_none_or(|d| d >= CHECK_V) {
                    check_failures
                        .push(format!("Gauss–Seidel at 2^-11: v off by {:?} m/s (limit {CHECK_V})", outcome.dv));
                }
            }
        }
        println!(
            "largest step within {:.0} % in every regime (from the smallest up): {}",
            100.0 * STUDY_PP,
            within.unwrap_or_else(|| "none".into())
        );
    }
    if args.check {
        if !args.schemes.contains(&Scheme::GaussSeidel) || !args.steps.iter().any(|s| s.0 == "2^-11") {
            check_failures.push("--check needs the Gauss–Seidel run at --h 2^-11".into());
        }
        if !check_failures.is_empty() {
            return Err(check_failures.join("\n").into());
        }
        println!("\ncheck passed: Gauss–Seidel at 2^-11 within {:.0} % per regime and {CHECK_V} m/s", 100.0 * CHECK_PP);
    }
    Ok(())
}

/// docs/fig_vehicle_stop.png: the coupled stop over time, three panels sharing the time axis
/// with the run's regimes shaded.
mod figure {
    use std::path::Path;

    use brake_corner::analysis::regimes::{regime_table, ContactKind};
    use brake_corner::report::plot::{
        draw_axes, draw_legend, kind_colour, padded_range, plot_error, register_font, slice_extremes, text,
    };
    use brake_corner::vehicle::VehicleParams;
    use plotters::prelude::*;

    use super::Run;

    /// Time slices for the oscillating torque: ≈ 0.04 s each, about one period of the shaft mode.
    const SLICES: usize = 500;
    const WHEEL: RGBColor = RGBColor(31, 119, 180);
    const VEHICLE: RGBColor = RGBColor(214, 39, 40);

    /// The outline of the band a dense oscillating curve fills, slice by slice.
    fn swing(points: impl IntoIterator<Item = (f64, f64)>, t_end: f64) -> Vec<(f64, f64)> {
        let band = slice_extremes(points, (0.0, t_end), SLICES);
        band.iter().map(|&(x, _, hi)| (x, hi)).chain(band.iter().rev().map(|&(x, lo, _)| (x, lo))).collect()
    }

    pub fn draw(run: &Run, b: f64, path: &Path) -> Result<(), String> {
        register_font()?;
        let table = regime_table(&run.time, &run.t_norm, &run.omega1, &run.delta, b).map_err(|e| e.to_string())?;
        let t_end = run.standstill.unwrap_or(*run.time.last().unwrap_or(&1.0)) + 0.5;
        let root = BitMapBackend::new(path, (1100, 960)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root
            .titled("The corner braking a quarter vehicle (Gauss–Seidel, h = 2⁻¹¹ s)", text(22))
            .map_err(plot_error)?;
        let panels = root.split_evenly((3, 1));
        let shade = |chart: &mut ChartContext<
            BitMapBackend,
            Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
        >,
                     (y0, y1): (f64, f64)|
         -> Result<(), String> {
            for kind in [ContactKind::SingleSided, ContactKind::DoubleSided] {
                let spans = table.rows.iter().filter(|r| r.kind == kind && !r.startup);
                chart
                    .draw_series(
                        spans.map(|r| Rectangle::new([(r.t_start, y0), (r.t_end, y1)], kind_colour(kind).filled())),
                    )
                    .map_err(plot_error)?
                    .label(kind.label())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], kind_colour(kind).filled()));
            }
            Ok(())
        };
        let chart = |area, y_desc: &str, y_range: (f64, f64)| -> Result<_, String> {
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..t_end, y_range.0..y_range.1)
                .map_err(plot_error)?;
            draw_axes(&mut chart, "time [s]", y_desc, true)?;
            Ok(chart)
        };

        // Wheel and vehicle speed: the wheel's rim r_w·ω2 against v, in km/h.
        let r_w = VehicleParams::default().r_w;
        let kmh = 3.6;
        let mut speeds = chart(&panels[0], "speed [km/h]", (0.0, 130.0))?;
        shade(&mut speeds, (0.0, 130.0))?;
        let rim = run.time.iter().zip(&run.omega2).step_by(16).map(|(&t, &w)| (t, kmh * r_w * w));
        speeds
            .draw_series(LineSeries::new(rim, WHEEL.stroke_width(2)))
            .map_err(plot_error)?
            .label("wheel rim r_w·ω2")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], WHEEL.stroke_width(2)));
        let vehicle = run.vehicle.iter().step_by(16).map(|&(t, v, _)| (t, kmh * v));
        speeds
            .draw_series(LineSeries::new(vehicle, VEHICLE.stroke_width(2)))
            .map_err(plot_error)?
            .label("vehicle v")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], VEHICLE.stroke_width(2)));
        draw_legend(&mut speeds, SeriesLabelPosition::UpperRight)?;

        // T̄ = T/Tr: its oscillation drawn as the band it fills in each slice.
        let torque_range = padded_range(run.t_norm.iter().copied(), 0.06);
        let mut torque = chart(&panels[1], "T / Tr [–]", torque_range)?;
        shade(&mut torque, torque_range)?;
        let outline = swing(run.time.iter().copied().zip(run.t_norm.iter().copied()), t_end);
        torque
            .draw_series(std::iter::once(Polygon::new(outline, WHEEL.mix(0.8).filled())))
            .map_err(plot_error)?
            .label("T / Tr (its swing)")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], WHEEL.mix(0.8).filled()));
        draw_legend(&mut torque, SeriesLabelPosition::UpperRight)?;

        // Fx, the tire's force on the vehicle (negative while braking).
        let fx: Vec<(f64, f64)> = run.vehicle.iter().map(|&(t, _, fx)| (t, fx / 1000.0)).collect();
        let fx_range = padded_range(fx.iter().map(|p| p.1), 0.08);
        let mut force = chart(&panels[2], "Fx [kN]", fx_range)?;
        shade(&mut force, fx_range)?;
        let outline = swing(fx.iter().copied(), t_end);
        force
            .draw_series(std::iter::once(Polygon::new(outline, VEHICLE.mix(0.8).filled())))
            .map_err(plot_error)?
            .label("tire force Fx")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], VEHICLE.mix(0.8).filled()));
        draw_legend(&mut force, SeriesLabelPosition::LowerRight)?;
        root.present().map_err(plot_error)
    }
}
