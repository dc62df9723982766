//! The corner's side of a vehicle co-simulation alone (docs/model.md §8): which coupling makes a
//! fixed-step Jacobi master right when the vehicle FMU does nothing special (holds its input
//! ω_w over the communication step). The engines are driven directly, as the FMUs would be.
//!
//! Methods (all on the corner's side; the vehicle holds what it is given):
//! - `gs`: Gauss–Seidel, the corner first, plain ω2 to the vehicle, T_ext held (the yardstick);
//! - `hold`: Jacobi, T_ext held, plain ω2;
//! - `mid`: Jacobi, T_ext at the midpoint of its linear extrapolation (input_extrapolation = 1);
//! - `both-mid`: `mid`, and the vehicle extrapolates ω_w the same way (the cooperating partner);
//! - `predict`: `mid`, and the corner sends the mean of ω2 it predicts over the coming step from
//!   ω2, ω̇2 and ω̈2 at the communication point (T_ext extrapolated linearly for them);
//! - `predict-res`: `predict`, plus the angle residual: θ2 minus the angle the vehicle
//!   integrated from the values sent, fed back over the next step;
//! - `quad-res`: `predict-res` with T_ext's quadratic extrapolation from the last three
//!   values: the held value is its mean over the step, (23·T_k − 16·T_{k−1} + 5·T_{k−2})/12
//!   (the first choice; unstable from 2⁻⁸ s);
//! - `quad-res-nepce`: `quad-res` with the energy exchanged through the port balanced
//!   (NEPCE): the work the corner received over the last step, T̂·Δθ2, against what the vehicle
//!   delivered, ½(T_k + T_{k+1})·h·ω̂, the difference fed back into the next step's T_ext;
//! - `port`: `predict-res` with T_ext's mean over the step from a port model identified online,
//!   Ṫ ≈ Ṫ_k − K·(ω2 − ω2,k): K by regularized least squares over the last steps'
//!   changes of the backward differences of T against those of ω2, reset at contact switches;
//! - `implicit` (the chosen one, brake_corner::vehicle::predictive, the FMU's coupling = 1): the
//!   port's answer to the corner's own sent speed, identified online: a partner holding ω̂
//!   changes its torque rate by −K·Δω̂ (K by least squares with forgetting on the changes of T's
//!   rate against those of the values sent), so the held T_ext and the next ω̂ are solved
//!   together with the response to ω̂ itself (an implicit coupling step), with the residual.
//!
//! Scored as the masters are: the regime table (brake_corner::analysis::regimes) of T_norm,
//! ω1 and δ sampled at the communication points, against the monolithic reference's table from
//! samples at the same rate (tests/python/vehicle_reference.py --rate 1/h), up to the first
//! sample with ω1 ≤ 0.
//!
//!     for v in magic-formula brush; do for r in 8192 2048 1024 512 128 100; do
//!       python tests/python/vehicle_reference.py --vehicle $v --rate $r \
//!         --json-out target/coupling/ref_${v}_$r.json; done; done
//!     cargo run --release --example corner_coupling [-- --method M --h 2^-11 --vehicle brush
//!         --references DIR]

use std::collections::VecDeque;
use std::path::PathBuf;

use brake_corner::analysis::regimes::{regime_table, ContactKind};
use brake_corner::model::{Inputs, Motion, Params, DELTA, OMEGA2, THETA1};
use brake_corner::sim::{SimError, Simulation, SolverOptions};
use brake_corner::vehicle::coupling::{Extrapolation, InputHistory};
use brake_corner::vehicle::predictive::PredictiveFlange;
use brake_corner::vehicle::{
    corner_as_wheel, BrushVehicleParams, VehicleParams, VehicleSim, VehicleSpec, WHEEL_INERTIA,
};
use serde_json::Value;

const STEPS: [(&str, f64); 8] = [
    ("2^-13", 1.0 / 8192.0),
    ("2^-12", 1.0 / 4096.0),
    ("2^-11", 1.0 / 2048.0),
    ("2^-10", 1.0 / 1024.0),
    ("2^-9", 1.0 / 512.0),
    ("2^-8", 1.0 / 256.0),
    ("2^-7", 1.0 / 128.0),
    ("1e-2", 1e-2),
];
const T_MAX: f64 = 30.0;
const OMEGA_LIMIT: f64 = 1e3;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    GaussSeidel,
    Hold,
    Mid,
    BothMid,
    Predict,
    PredictResidual,
    QuadResidual,
    QuadResidualNepce,
    Port,
    Implicit,
}

impl Method {
    const ALL: [Method; 10] = [
        Method::GaussSeidel,
        Method::Hold,
        Method::Mid,
        Method::BothMid,
        Method::Predict,
        Method::PredictResidual,
        Method::QuadResidual,
        Method::QuadResidualNepce,
        Method::Port,
        Method::Implicit,
    ];
    fn key(self) -> &'static str {
        match self {
            Method::GaussSeidel => "gs",
            Method::Hold => "hold",
            Method::Mid => "mid",
            Method::BothMid => "both-mid",
            Method::Predict => "predict",
            Method::PredictResidual => "predict-res",
            Method::QuadResidual => "quad-res",
            Method::QuadResidualNepce => "quad-res-nepce",
            Method::Port => "port",
            Method::Implicit => "implicit",
        }
    }
    fn predicts(self) -> bool {
        matches!(
            self,
            Method::Predict | Method::PredictResidual | Method::QuadResidual | Method::QuadResidualNepce | Method::Port
        )
    }
    fn residual(self) -> bool {
        matches!(self, Method::PredictResidual | Method::QuadResidual | Method::QuadResidualNepce | Method::Port)
    }
    fn quadratic(self) -> bool {
        matches!(self, Method::QuadResidual | Method::QuadResidualNepce)
    }
}

/// The reference's regime table at one sample rate.
struct Reference {
    stop_time: f64,
    regimes: Vec<(ContactKind, f64)>,
}

impl Reference {
    fn read(path: &PathBuf) -> Result<Reference, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let json: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut regimes = Vec::new();
        for row in json["regime_table"]["rows"].as_array().ok_or("no regime_table.rows")? {
            if row["startup"].as_bool() == Some(true) {
                continue;
            }
            let kind: ContactKind = row["kind"].as_str().ok_or("a regime without kind")?.parse()?;
            regimes.push((kind, row["t_norm_pp"].as_f64().ok_or("no t_norm_pp")?));
        }
        Ok(Reference { stop_time: json["stop_time"].as_f64().ok_or("no stop_time")?, regimes })
    }
}

/// The corner and what its side of the coupling remembers.
struct CornerSide {
    sim: Simulation,
    method: Method,
    p_r: f64,
    /// T_ext received at the last communication points, newest first: (t, T).
    torques: VecDeque<(f64, f64)>,
    midpoint: InputHistory<1>,
    /// The last communication point, the partner's angle there and the ω value sent there.
    last: Option<(f64, f64, f64)>,
    /// The held T_ext of the step just taken.
    held: f64,
    /// NEPCE: the work owed to the corner, fed into the next step [J], and the work it took
    /// over the last step.
    energy_debt: f64,
    work_taken: f64,
    /// Port model: (Δ²T, Δω2) pairs since the last contact switch, and ω2 at the points.
    port_pairs: VecDeque<(f64, f64)>,
    omega_history: VecDeque<f64>,
    switches_seen: u64,
    /// `implicit`: the library's own (brake_corner::vehicle::predictive, the FMU's coupling = 1).
    flange: PredictiveFlange,
}

impl CornerSide {
    fn theta2(&self) -> f64 {
        let y = self.sim.state();
        y[THETA1] - y[DELTA]
    }

    /// What the corner's ω connector shows now, at the end of its step (before it receives T).
    fn omega_out(&mut self, h: f64) -> f64 {
        if self.method == Method::Implicit {
            return self.flange.flange_speed(&self.sim, h);
        }
        let y = self.sim.state();
        let omega2 = y[OMEGA2];
        if !self.method.predicts() {
            return omega2;
        }
        // T_ext at the coming step's start and its rate, extrapolated from what was received.
        let (t_now, (t_est, rate)) = (self.sim.time(), self.torque_extrapolation());
        let dt = self.torques.front().map_or(0.0, |&(t, _)| t_now - t);
        let t_ext = t_est + rate * dt;
        let model = self.sim.model();
        let mode = self.sim.mode();
        let inputs = Inputs { p_r: self.p_r, t_ext };
        let f = model.rhs(&mode, &inputs, &y);
        let eps = 1e-7;
        let shaft_rate = (model.rhs(&mode, &inputs, &(y + f * eps))[OMEGA2] - f[OMEGA2]) / eps;
        let jerk =
            shaft_rate + rate / model.params.derived().i2 * if mode.flywheel == Motion::Stuck { 0.0 } else { 1.0 };
        let mut out = omega2 + 0.5 * h * f[OMEGA2] + h * h / 6.0 * jerk;
        let theta2 = self.theta2();
        // The partner's angle: what it integrated from the values sent (from θ2 at the first).
        let partner = match self.last {
            Some((t_before, angle, sent)) if t_now > t_before => angle + (t_now - t_before) * sent,
            _ => theta2,
        };
        if self.method.residual() {
            out += (theta2 - partner) / h;
        }
        self.last = Some((t_now, partner, out));
        out
    }

    /// T_ext at the newest received point and its rate there, from the received values.
    fn torque_extrapolation(&self) -> (f64, f64) {
        let t = &self.torques;
        match (t.front(), t.get(1), t.get(2)) {
            (Some(&(t0, y0)), Some(&(t1, y1)), Some(&(t2, y2))) if self.method.quadratic() => {
                let (s1, s2) = ((y0 - y1) / (t0 - t1), (y1 - y2) / (t1 - t2));
                let curvature = (s1 - s2) / (0.5 * (t0 - t2));
                (y0, s1 + 0.5 * (t0 - t1) * curvature)
            }
            (Some(&(t0, y0)), Some(&(t1, y1)), _) => (y0, (y0 - y1) / (t0 - t1)),
            (Some(&(_, y0)), None, _) => (y0, 0.0),
            _ => (0.0, 0.0),
        }
    }

    /// The step [t, t + h] with the received torque.
    fn step(&mut self, t: f64, h: f64, torque: f64) -> Result<(), SimError> {
        self.torques.push_front((t, torque));
        self.torques.truncate(3);
        let held = match self.method {
            Method::GaussSeidel | Method::Hold => torque,
            Method::Mid | Method::BothMid | Method::Predict | Method::PredictResidual => {
                self.midpoint.held(Extrapolation::Midpoint, t, h, [torque])[0]
            }
            Method::Implicit => self.flange.held_torque(t, h, torque, None),
            Method::QuadResidual | Method::QuadResidualNepce => {
                let (value, rate) = self.torque_extrapolation();
                let curvature = match (self.torques.get(1), self.torques.get(2)) {
                    (Some(&(t1, y1)), Some(&(t2, y2))) => {
                        let (t0, y0) = self.torques[0];
                        ((y0 - y1) / (t0 - t1) - (y1 - y2) / (t1 - t2)) / (0.5 * (t0 - t2))
                    }
                    _ => 0.0,
                };
                value + 0.5 * h * rate + h * h / 6.0 * curvature
            }
            Method::Port => self.port_mean(h, torque),
        };
        let mut held = held;
        if self.method == Method::QuadResidualNepce {
            let omega = self.sim.state()[OMEGA2];
            if omega.abs() > 1.0 {
                held += self.energy_debt / (h * omega);
            }
        }
        let theta_before = self.theta2();
        self.sim.set_inputs(Inputs { p_r: self.p_r, t_ext: held })?;
        self.sim.advance_to(t + h)?;
        self.work_taken = held * (self.theta2() - theta_before);
        self.held = held;
        Ok(())
    }

    /// Port model: T's mean over the coming step from T_k, the backward difference and an
    /// identified K with Ṫ(t) ≈ Ṫ_k − K·(ω2(t) − ω2,k).
    fn port_mean(&mut self, h: f64, torque: f64) -> f64 {
        let omega2 = self.sim.state()[OMEGA2];
        self.omega_history.push_front(omega2);
        self.omega_history.truncate(3);
        let switches = self.sim.contact_switches();
        if switches != self.switches_seen {
            self.port_pairs.clear();
            self.switches_seen = switches;
        }
        let t = &self.torques;
        let w = &self.omega_history;
        if let (Some(&(_, y0)), Some(&(_, y1)), Some(&(_, y2)), Some(&w0), Some(&w1)) =
            (t.front(), t.get(1), t.get(2), w.front(), w.get(1))
        {
            // Δ of the backward difference of T against Δ of ω2 (both per step).
            self.port_pairs.push_front(((y0 - 2.0 * y1 + y2) / h, w0 - w1));
            self.port_pairs.truncate(8);
        }
        // K ≥ 0 by least squares, regularized toward 0 (λ on the scale of the ω changes).
        let (sxy, sxx) =
            self.port_pairs.iter().fold((0.0, 0.0), |(sxy, sxx), &(dy, dx)| (sxy + dx * dy, sxx + dx * dx));
        let lambda = 1e-6;
        let k = (-sxy / (sxx + lambda)).max(0.0);
        let rate = match t.get(1) {
            Some(&(t1, y1)) => (torque - y1) / (t.front().expect("pushed").0 - t1),
            None => 0.0,
        };
        // The backward difference is the rate half a step back: move it to t_k with K·Δω2/2.
        let dw = w.get(1).map_or(0.0, |&w1| omega2 - w1);
        let rate_now = rate - 0.5 * k * dw;
        // ω2 − ω2,k over the step ≈ ω̇2·s: its mean contribution is −K·ω̇2·h²/6.
        let y = self.sim.state();
        let accel = self.sim.model().rhs(&self.sim.mode(), &Inputs { p_r: self.p_r, t_ext: torque }, &y)[OMEGA2];
        torque + 0.5 * h * rate_now - k * accel * h * h / 6.0
    }
}

/// Samples of a run at the communication points.
#[derive(Default)]
struct Samples {
    time: Vec<f64>,
    t_norm: Vec<f64>,
    omega1: Vec<f64>,
    delta: Vec<f64>,
}

impl Samples {
    fn push(&mut self, sim: &Simulation) {
        let o = sim.outputs();
        self.time.push(o.time);
        self.t_norm.push(o.t_norm);
        self.omega1.push(o.omega1);
        self.delta.push(o.delta);
    }
}

fn couple<P: VehicleSpec>(method: Method, h: f64, vehicle_params: P) -> Result<(Samples, Option<String>), SimError> {
    let options = SolverOptions { max_steps_per_advance: 100_000, ..SolverOptions::default() };
    let params = corner_as_wheel(&Params::paper(), WHEEL_INERTIA)?;
    let p_r = params.p_nom;
    let sim = Simulation::with_inputs(params, Inputs { p_r, t_ext: 0.0 }, options)?;
    let mut corner = CornerSide {
        sim,
        method,
        p_r,
        torques: VecDeque::new(),
        midpoint: InputHistory::default(),
        last: None,
        held: 0.0,
        energy_debt: 0.0,
        work_taken: 0.0,
        port_pairs: VecDeque::new(),
        omega_history: VecDeque::new(),
        switches_seen: 0,
        flange: PredictiveFlange::default(),
    };
    let mut vehicle = VehicleSim::new(vehicle_params, options)?;
    let mut omega_midpoint = InputHistory::<1>::default();
    let mut samples = Samples::default();
    samples.push(&corner.sim);
    let mut k = 0u64;
    let mut stopped_at = None;
    loop {
        let t = k as f64 * h;
        if t > T_MAX || stopped_at.is_some_and(|s: f64| t > s + 2.0 * h) {
            return Ok((samples, None));
        }
        let omega_out = corner.omega_out(h);
        let torque = vehicle.outputs().t_wheel;
        if method == Method::QuadResidualNepce && k > 0 {
            // The vehicle's work over the last step (trapezoidal in T, at the ω_w it held)
            // against what the corner took.
            let before = corner.torques.front().map_or(torque, |&(_, y)| y);
            corner.energy_debt = 0.5 * (before + torque) * h * vehicle.omega_w() - corner.work_taken;
        }
        corner.step(t, h, torque)?;
        let omega_w = match method {
            Method::GaussSeidel => corner.sim.state()[OMEGA2],
            Method::BothMid => omega_midpoint.held(Extrapolation::Midpoint, t, h, [omega_out])[0],
            _ => omega_out,
        };
        vehicle.set_omega_w(omega_w)?;
        vehicle.advance_to(t + h)?;
        samples.push(&corner.sim);
        let o = corner.sim.outputs();
        if !(o.omega2.abs() < OMEGA_LIMIT && vehicle.outputs().t_wheel.is_finite()) {
            return Ok((samples, Some(format!("diverged at {:.3} s", t + h))));
        }
        if o.omega1 <= 0.0 && stopped_at.is_none() {
            stopped_at = Some(t + h);
        }
        k += 1;
    }
}

struct Score {
    standstill: Option<f64>,
    errors: Option<Vec<f64>>,
    kinds: String,
    failure: Option<String>,
}

fn score(samples: &Samples, failure: Option<String>, reference: &Reference) -> Score {
    let b = Params::paper().b;
    let standstill = samples.omega1.iter().position(|&w| w <= 0.0).map(|i| samples.time[i]);
    let Ok(table) = regime_table(&samples.time, &samples.t_norm, &samples.omega1, &samples.delta, b) else {
        return Score { standstill, errors: None, kinds: "-".into(), failure };
    };
    let rows: Vec<_> = table.rows.iter().filter(|r| !r.startup).collect();
    let kinds = rows.iter().map(|r| r.kind.label().split(' ').next().unwrap_or("").to_string()).collect::<Vec<_>>();
    let same = rows.len() == reference.regimes.len() && rows.iter().zip(&reference.regimes).all(|(r, q)| r.kind == q.0);
    let errors = same.then(|| rows.iter().zip(&reference.regimes).map(|(r, q)| r.t_norm_pp / q.1 - 1.0).collect());
    Score { standstill, errors, kinds: kinds.join(","), failure }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut methods = Vec::new();
    let mut steps = Vec::new();
    let mut vehicles = Vec::new();
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/coupling");
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or(format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--method" => {
                methods.push(*Method::ALL.iter().find(|m| m.key() == value).ok_or(format!("--method {value}"))?)
            }
            "--h" => steps.push(*STEPS.iter().find(|s| s.0 == value).ok_or(format!("--h {value}"))?),
            "--vehicle" => vehicles.push(value),
            "--references" => dir = PathBuf::from(value),
            _ => return Err(format!("unknown argument {flag}").into()),
        }
    }
    if methods.is_empty() {
        methods = Method::ALL.to_vec();
    }
    if steps.is_empty() {
        steps = vec![STEPS[2], STEPS[3], STEPS[4], STEPS[6]];
    }
    if vehicles.is_empty() {
        vehicles = vec!["magic-formula".into(), "brush".into()];
    }
    for vehicle in &vehicles {
        println!("\nvehicle: {vehicle}");
        println!("{:<15} {:<6} {:>22}  T̄pp error per regime [%]", "method", "h", "standstill [s] (Δ ms)");
        for &method in &methods {
            for &(label, h) in &steps {
                let rate = (1.0 / h).round();
                let reference = Reference::read(&dir.join(format!("ref_{vehicle}_{rate}.json")))?;
                let wall = std::time::Instant::now();
                let (samples, failure) = match vehicle.as_str() {
                    "brush" => couple(method, h, BrushVehicleParams::default())?,
                    _ => couple(method, h, VehicleParams::default())?,
                };
                let s = score(&samples, failure, &reference);
                let stop = s
                    .standstill
                    .map_or("none".into(), |t| format!("{t:9.4} ({:+7.1})", 1e3 * (t - reference.stop_time)));
                let pp = match &s.errors {
                    Some(e) => e.iter().map(|x| format!("{:+8.2}", 100.0 * x)).collect::<String>(),
                    None => format!("other regimes: {}", s.kinds),
                };
                let worst = s.errors.as_ref().map(|e| e.iter().fold(0.0f64, |m, x| m.max(x.abs())));
                println!(
                    "{:<15} {label:<6} {stop:>22} {pp}  worst {}  {}[{:.1} s]",
                    method.key(),
                    worst.map_or("-".into(), |w| format!("{:.2} %", 100.0 * w)),
                    s.failure.map_or(String::new(), |f| f + " "),
                    wall.elapsed().as_secs_f64()
                );
            }
        }
    }
    Ok(())
}
