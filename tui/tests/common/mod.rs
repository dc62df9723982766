//! Test doubles: a plant that plays a script and a tracker that reports fixed amplitudes.
#![allow(dead_code)]

use brake_corner::model::ClearanceModel;
use brake_tui::app::App;
use brake_tui::plant::{Plant, PlantError, PlantInfo, RunSetup};
use brake_tui::tracker::{AnalysisError, OrderFrame, OrderTracker};

pub const STEP: f64 = 1.0 / 2048.0;
/// The scripted rotor slows from this speed to rest in `STOP_SECONDS`.
pub const START_RPM: f64 = 1050.0;
pub const STOP_SECONDS: f64 = 20.0;

/// A plant whose outputs are simple functions of time; `contact(t)` is the script.
pub struct ScriptedPlant {
    info: PlantInfo,
    time: f64,
    p_r: f64,
    contact: fn(f64) -> i32,
    /// T_norm as a function of time [s] and rotor angle [rad].
    t_norm: fn(f64, f64) -> f64,
    events: u64,
    last_contact: i32,
    pub restarts: Vec<RunSetup>,
}

impl ScriptedPlant {
    pub fn new(contact: fn(f64) -> i32) -> ScriptedPlant {
        let defaults = RunSetup { p_r: 0.17e6, b: 6.98e-3, clearance_model: ClearanceModel::Exact };
        ScriptedPlant {
            info: PlantInfo {
                source: "script".into(),
                output_names: ["T_norm", "omega1", "contact", "events", "Tf", "stuck"].map(String::from).to_vec(),
                defaults,
                omega_n: 146.56,
                step_size: STEP,
            },
            time: 0.0,
            p_r: defaults.p_r,
            contact,
            t_norm: |t, _| 2.0 + 0.5 * (40.0 * t).sin(),
            events: 0,
            last_contact: contact(0.0),
            restarts: Vec::new(),
        }
    }

    /// The same plant with T_norm given as a function of time and rotor angle.
    pub fn with_torque(self, t_norm: fn(f64, f64) -> f64) -> ScriptedPlant {
        ScriptedPlant { t_norm, ..self }
    }

    fn rpm(&self) -> f64 {
        (START_RPM * (1.0 - self.time / STOP_SECONDS)).max(0.0)
    }
}

/// The scripted rotor's angle at time t [rad]: the integral of its linear run-down.
pub fn rotor_angle(t: f64) -> f64 {
    let t = t.min(STOP_SECONDS);
    START_RPM * std::f64::consts::PI / 30.0 * (t - t * t / (2.0 * STOP_SECONDS))
}

impl Plant for ScriptedPlant {
    fn info(&self) -> &PlantInfo {
        &self.info
    }
    fn restart(&mut self, setup: &RunSetup) -> Result<(), PlantError> {
        self.restarts.push(*setup);
        self.time = 0.0;
        self.p_r = setup.p_r;
        self.events = 0;
        self.last_contact = (self.contact)(0.0);
        Ok(())
    }
    fn set_pressure(&mut self, p_r: f64) -> Result<(), PlantError> {
        self.p_r = p_r;
        Ok(())
    }
    fn read_pressure(&mut self) -> Result<f64, PlantError> {
        Ok(self.p_r)
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), PlantError> {
        if (t - self.time).abs() > 1e-12 {
            return Err(PlantError(format!("stepped from {t}, but the plant is at {}", self.time)));
        }
        self.time = t + h;
        let contact = (self.contact)(self.time);
        if contact != self.last_contact {
            self.events += 1;
            self.last_contact = contact;
        }
        Ok(())
    }
    fn read_outputs(&mut self, values: &mut [f64]) -> Result<(), PlantError> {
        let omega1 = self.rpm() * std::f64::consts::PI / 30.0;
        let t_norm = (self.t_norm)(self.time, rotor_angle(self.time));
        let stuck = if self.rpm() == 0.0 { 1.0 } else { 0.0 };
        values.copy_from_slice(&[t_norm, omega1, self.last_contact as f64, self.events as f64, self.p_r * 5e-4, stuck]);
        Ok(())
    }
}

/// Reports a frame with fixed amplitudes every `every` samples.
pub struct FixedTracker {
    pub amplitudes: Vec<f64>,
    pub every: u64,
    pushed: u64,
}

impl FixedTracker {
    pub fn new(amplitudes: Vec<f64>, every: u64) -> FixedTracker {
        FixedTracker { amplitudes, every, pushed: 0 }
    }
}

impl OrderTracker for FixedTracker {
    fn push(&mut self, time: f64, _signal: f64, speed: f64) -> Result<Option<OrderFrame>, AnalysisError> {
        self.pushed += 1;
        Ok(self.pushed.is_multiple_of(self.every).then(|| OrderFrame {
            time,
            rpm: speed * 30.0 / std::f64::consts::PI,
            amplitude: self.amplitudes.clone(),
            phase: vec![0.0; self.amplitudes.len()],
        }))
    }
    fn lag_seconds(&self) -> f64 {
        0.25
    }
}

pub const PAPER_LIKE_AMPLITUDES: [f64; 5] = [0.31, 3.659, 0.229, 0.085, 0.104];

pub fn fixed_tracker() -> Box<dyn OrderTracker> {
    Box::new(FixedTracker::new(PAPER_LIKE_AMPLITUDES.to_vec(), 64))
}

pub fn scripted_app(contact: fn(f64) -> i32) -> App {
    App::new(Box::new(ScriptedPlant::new(contact)), Box::new(fixed_tracker)).expect("scripted app")
}

pub fn always_in_contact(_t: f64) -> i32 {
    -1
}
