//! The quarter vehicle as an `fmi_export` model: `QuarterVehicle` behind the model trait. The
//! layer checks phases, arguments and value references; this adapter binds the variables, and
//! `fmu_adapter::Held` (shared with the corner's FMU) decides when the vehicle is (re)built and
//! which wheel speed it holds over a step.
//!
//! - Parameters set before the end of initialization rebuild the vehicle on demand.
//! - ω_w set between steps takes effect at the next step (the outputs read before it already
//!   show its direct effect, through the low-speed damping); with `input_extrapolation` = 0 an
//!   unchanged ω_w does not restart the integrator, so results do not depend on the
//!   communication step. With 1, the step holds the midpoint of ω_w's linear extrapolation
//!   (`brake_corner::vehicle::coupling`), which depends on the step by definition.
//! - ω_w's derivatives from fmi2SetRealInputDerivatives (orders 1, 2) hold until the next step,
//!   which then holds ω_w at the mean of their Taylor polynomial over it (overriding
//!   `input_extrapolation`); an fmi2SetReal of ω_w clears them. fmi2GetRealOutputDerivatives
//!   gives every output's first two derivatives with ω_w held (`VehicleSim::output_rates`).
//! - The state bytes are the vehicle's own (versioned, checksummed) behind the adapter's input
//!   history and ω_w's derivatives; the layer keeps the input and the experiment around them.
//! - One adapter for every vehicle FMU: `crate::Spec` names the vehicle (QuarterVehicle's
//!   Magic-Formula tire here; brush-vehicle-fmu compiles this file with its brush tire).

use brake_corner::vehicle::{VehicleOutputs, VehicleSim, VehicleSpec};
use fmi_export::log::Logger;
use fmi_export::model::{Advance, Experiment, Instantiation, Model, Rejection, Stage, Stop, Until};
use fmi_export::variables::Description;
use fmu_adapter::{extrapolation_from_number, AdapterState, Held};

use crate::variables::{self, Binding, Output};

pub struct Vehicle {
    /// The parameters, ω_w as set by the importer (the vehicle takes it at the next step), the
    /// vehicle built from them, its extrapolation and input history.
    held: Held<VehicleSim<crate::Spec>, 1>,
    /// dω_w/dt and d²ω_w/dt² for the next step, as a master set them.
    omega_derivatives: Option<[f64; 2]>,
}

/// The adapter's part of a state: the extrapolation code, the input history, ω_w's derivatives.
const STATE: AdapterState = AdapterState { magic: b"QVEHFMU\0", version: 2, count: 7 };

impl Vehicle {
    fn new() -> Vehicle {
        let held = Held::new(crate::Spec::default(), [variables::start_of(Binding::WheelSpeed)]);
        Vehicle { held, omega_derivatives: None }
    }

    fn omega_w(&self) -> f64 {
        self.held.inputs()[0]
    }

    fn outputs(&mut self) -> Result<VehicleOutputs, Rejection> {
        let omega_w = self.omega_w();
        Ok(self.held.engine()?.outputs_with(omega_w))
    }

    fn read<T>(&mut self, vrs: &[u32], out: &mut [T], convert: fn(f64) -> T) -> Result<(), Rejection> {
        let needs_outputs = vrs.iter().any(|&vr| matches!(variables::by_vr(vr), Ok((_, Binding::Output(_)))));
        let outputs = if needs_outputs { Some(self.outputs()?) } else { None };
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let (_, binding) = variables::by_vr(vr)?;
            let value = match binding {
                Binding::WheelSpeed => self.omega_w(),
                Binding::Parameter(row) => {
                    crate::Spec::PARAMETERS[row].value_in(self.held.params()).expect("a row of the table is a field")
                }
                Binding::Extrapolation => self.held.extrapolation().code() as f64,
                Binding::Output(output) => {
                    let o = outputs.as_ref().expect("read above");
                    match output {
                        Output::WheelTorque => o.t_wheel,
                        Output::Speed => o.v,
                        Output::Slip => o.kappa,
                        Output::Force => o.fx,
                        Output::Distance => o.x,
                    }
                }
            };
            *slot = convert(value);
        }
        Ok(())
    }

    /// Sets the input and parameters, all or none.
    fn write(&mut self, vrs: &[u32], values: impl Iterator<Item = f64>, stage: Stage) -> Result<(), Rejection> {
        let (mut params, mut extrapolation, mut omega_w) =
            (self.held.params().clone(), self.held.extrapolation(), self.omega_w());
        let mut omega_derivatives = self.omega_derivatives;
        for (&vr, value) in vrs.iter().zip(values) {
            match variables::by_vr(vr)? {
                (_, Binding::WheelSpeed) => (omega_w, omega_derivatives) = (value, None),
                (_, Binding::Extrapolation) if stage == Stage::Setup => {
                    extrapolation = extrapolation_from_number(value)?
                }
                (_, Binding::Parameter(row)) if stage == Stage::Setup => {
                    crate::Spec::PARAMETERS[row].set_in(&mut params, value).map_err(|e| e.to_string())?
                }
                (v, _) => return Err(format!("{} cannot be set during the simulation", v.describe())),
            }
        }
        self.held.take(params, [omega_w], extrapolation, stage);
        self.omega_derivatives = omega_derivatives;
        Ok(())
    }
}

impl Model for Vehicle {
    fn description() -> &'static Description {
        &variables::DESCRIPTION
    }

    fn instantiate(_: &Instantiation) -> Result<Vehicle, Rejection> {
        Ok(Vehicle::new())
    }

    fn reset(&mut self) {
        *self = Vehicle::new();
    }

    fn setup_experiment(&mut self, experiment: &Experiment) -> Result<(), Rejection> {
        self.held.setup_experiment(experiment)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), Rejection> {
        self.held.engine().map(|_| ())
    }

    fn time(&mut self) -> Result<f64, Rejection> {
        self.held.time()
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Rejection> {
        self.read(vrs, values, |v| v)
    }

    fn get_integers(&mut self, vrs: &[u32], values: &mut [i64]) -> Result<(), Rejection> {
        self.read(vrs, values, |v| v as i64)
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Result<(), Rejection> {
        self.write(vrs, values.iter().copied(), stage)
    }

    fn set_integers(&mut self, vrs: &[u32], values: &[i64], stage: Stage) -> Result<(), Rejection> {
        self.write(vrs, values.iter().map(|&v| v as f64), stage)
    }

    /// No events: it always reaches the target, unless the integrator gives up.
    fn advance_to(&mut self, target: f64, _: Until, _: &Logger) -> Result<Advance, Rejection> {
        let start = self.held.experiment().start_time;
        let derivatives = self.omega_derivatives.take();
        let sim = self.held.engine_for_step_with(target, derivatives.is_some(), |_, h, [omega_w], extrapolated| {
            match derivatives {
                Some([rate, second]) => [omega_w + 0.5 * h * rate + h * h / 6.0 * second],
                None => extrapolated,
            }
        })?;
        let stop = match sim.advance_to(target - start) {
            Ok(()) => Stop::Reached,
            Err(e) => Stop::Failed(e.to_string()),
        };
        Ok(Advance { time: start + sim.time(), stop })
    }

    /// ω_w's derivatives (orders 1, 2) for the next step.
    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[u32], values: &[f64]) -> Result<(), Rejection> {
        let mut derivatives = self.omega_derivatives.unwrap_or([0.0; 2]);
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            match (variables::by_vr(vr)?, order) {
                ((_, Binding::WheelSpeed), 1 | 2) => derivatives[order as usize - 1] = value,
                ((v, _), _) => return Err(format!("{}: omega_w takes derivatives of order 1 and 2", v.describe())),
            }
        }
        self.omega_derivatives = Some(derivatives);
        Ok(())
    }

    /// Every output's first two derivatives now with ω_w held.
    fn get_output_derivatives(&mut self, vrs: &[u32], orders: &[u32], out: &mut [f64]) -> Result<(), Rejection> {
        if let Some(&order) = orders.iter().find(|&&k| k > 2) {
            return Err(format!("derivative order {order}: maxOutputDerivativeOrder is 2"));
        }
        let omega_w = self.omega_w();
        let rates = self.held.engine()?.output_rates(omega_w);
        for ((slot, &vr), &order) in out.iter_mut().zip(vrs).zip(orders) {
            let index = match variables::by_vr(vr)? {
                (_, Binding::Output(Output::WheelTorque)) => 0,
                (_, Binding::Output(Output::Speed)) => 1,
                (_, Binding::Output(Output::Slip)) => 2,
                (_, Binding::Output(Output::Force)) => 3,
                (_, Binding::Output(Output::Distance)) => 4,
                (v, _) => return Err(format!("{} is not an output", v.describe())),
            };
            *slot = rates[order as usize - 1][index];
        }
        Ok(())
    }

    fn save_state(&mut self) -> Result<Vec<u8>, Rejection> {
        let derivatives = match self.omega_derivatives {
            Some([d1, d2]) => [1.0, d1, d2],
            None => [0.0; 3],
        };
        self.held.save(&STATE, &derivatives)
    }

    fn restore_state(bytes: &[u8], experiment: &Experiment, inputs: &[f64]) -> Result<Vehicle, Rejection> {
        let (held, extra) = Held::restore(&STATE, bytes, experiment, inputs)?;
        let omega_derivatives = match extra[..] {
            [0.0, ..] => None,
            [1.0, d1, d2] if d1.is_finite() && d2.is_finite() => Some([d1, d2]),
            _ => return Err("corrupt input derivatives".into()),
        };
        Ok(Vehicle { held, omega_derivatives })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::log::LogSink;
    use fmi_export::status::Status;

    struct Silent;

    impl LogSink for Silent {
        fn log(&self, _: Status, _: &str, _: &str) {}
    }

    const OMEGA_W: u32 = 0;
    const EXTRAPOLATION: u32 = 20;

    fn started(extrapolation: i64) -> Vehicle {
        let mut vehicle = Vehicle::new();
        vehicle.setup_experiment(&Experiment { start_time: 0.0, stop_time: None, tolerance: None }).unwrap();
        vehicle.set_integers(&[EXTRAPOLATION], &[extrapolation], Stage::Setup).unwrap();
        vehicle.exit_initialization_mode().unwrap();
        vehicle
    }

    fn log() -> Logger {
        Logger::new(Box::new(Silent), Vehicle::description(), false)
    }

    /// Steps of size h from t0 with ω_w = ω(t) set before each; the outputs after each, as bits.
    fn drive(vehicle: &mut Vehicle, t0: f64, h: f64, steps: usize, omega: impl Fn(f64) -> f64) -> Vec<[u64; 5]> {
        (0..steps)
            .map(|k| {
                let t = t0 + k as f64 * h;
                vehicle.set_reals(&[OMEGA_W], &[omega(t)], Stage::Simulation).unwrap();
                assert_eq!(vehicle.advance_to(t + h, Until::Target, &log()).unwrap().stop, Stop::Reached);
                let mut out = [0.0; 5];
                vehicle.get_reals(&[100, 101, 102, 103, 104], &mut out).unwrap();
                out.map(f64::to_bits)
            })
            .collect()
    }

    #[test]
    fn held_input_results_do_not_depend_on_the_step_and_extrapolation_leads_them() {
        // Steps of 2^-7 and 2^-10 s: both grids meet exactly at the coarse points.
        let braking = |t: f64| if t < 0.03125 { 105.0 } else { 100.0 };
        let coarse = drive(&mut started(0), 0.0, 1.0 / 128.0, 10, braking);
        let fine = drive(&mut started(0), 0.0, 1.0 / 1024.0, 80, braking);
        for (k, c) in coarse.iter().enumerate() {
            assert_eq!(*c, fine[8 * k + 7], "step {k}");
        }
        // A ramp in ω_w: held, the vehicle lags it by half a step, extrapolated it does not.
        let ramp = |t: f64| 110.0 - 50.0 * t;
        let reference = drive(&mut started(0), 0.0, 1e-4, 1000, ramp);
        let held = drive(&mut started(0), 0.0, 0.01, 10, ramp);
        let extrapolated = drive(&mut started(1), 0.0, 0.01, 10, ramp);
        let torque = |bits: u64| f64::from_bits(bits);
        let error = |run: &[[u64; 5]]| (torque(run[9][0]) - torque(reference[999][0])).abs();
        assert!(error(&extrapolated) < 0.25 * error(&held), "{} vs {}", error(&extrapolated), error(&held));
    }

    #[test]
    fn a_restored_state_continues_bit_identically_with_its_history() {
        let ramp = |t: f64| 110.0 - 50.0 * t;
        let mut vehicle = started(1);
        drive(&mut vehicle, 0.0, 0.01, 5, ramp);
        let bytes = vehicle.save_state().unwrap();
        let mut restored = Vehicle::restore_state(&bytes, vehicle.held.experiment(), &[vehicle.omega_w()]).unwrap();
        let go_on = |v: &mut Vehicle| drive(v, 0.05, 0.01, 5, ramp);
        assert_eq!(go_on(&mut vehicle), go_on(&mut restored));
        assert!(Vehicle::restore_state(&bytes[..bytes.len() - 1], vehicle.held.experiment(), &[0.0]).is_err());
        assert!(Vehicle::restore_state(&bytes, vehicle.held.experiment(), &[]).is_err());
    }

    #[test]
    fn output_derivatives_follow_the_outputs_and_input_derivatives_hold_one_step() {
        let mut vehicle = started(0);
        drive(&mut vehicle, 0.0, 0.01, 3, |_| 100.0);
        let mut rates = [0.0; 2];
        vehicle.get_output_derivatives(&[100, 100], &[1, 2], &mut rates).unwrap();
        // T_wheel ahead with ω_w held, against forward differences of second order.
        let delta = 1e-4;
        let torque = |v: &mut Vehicle| {
            let mut out = [0.0];
            v.get_reals(&[100], &mut out).unwrap();
            out[0]
        };
        let mut g = vec![torque(&mut vehicle)];
        for j in 1..4 {
            vehicle.advance_to(0.03 + j as f64 * delta, Until::Target, &log()).unwrap();
            g.push(torque(&mut vehicle));
        }
        let first = (-3.0 * g[0] + 4.0 * g[1] - g[2]) / (2.0 * delta);
        let second = (2.0 * g[0] - 5.0 * g[1] + 4.0 * g[2] - g[3]) / (delta * delta);
        assert!((rates[0] - first).abs() < 1e-3 * first.abs(), "{rates:?} vs {first}");
        assert!((rates[1] - second).abs() < 1e-2 * second.abs(), "{rates:?} vs {second}");
        assert!(vehicle.get_output_derivatives(&[100], &[3], &mut rates[..1]).is_err());
        // Derivatives of ω_w: the next step holds their mean; a new value clears them.
        vehicle.set_input_derivatives(&[OMEGA_W, OMEGA_W], &[1, 2], &[-50.0, 0.0]).unwrap();
        let restored_bytes = vehicle.save_state().unwrap();
        let restored =
            Vehicle::restore_state(&restored_bytes, vehicle.held.experiment(), &[vehicle.omega_w()]).unwrap();
        assert_eq!(restored.omega_derivatives, Some([-50.0, 0.0]));
        vehicle.set_reals(&[OMEGA_W], &[99.0], Stage::Simulation).unwrap();
        assert_eq!(vehicle.omega_derivatives, None);
        assert!(vehicle.set_input_derivatives(&[10], &[1], &[1.0]).is_err(), "a parameter");
    }

    #[test]
    fn bad_values_are_refused_and_change_nothing() {
        let mut vehicle = Vehicle::new();
        assert!(vehicle.set_integers(&[EXTRAPOLATION], &[2], Stage::Setup).is_err());
        assert!(vehicle.set_reals(&[15, OMEGA_W], &[-1.0, 3.0], Stage::Setup).unwrap_err().contains("sigma"));
        assert_eq!(vehicle.omega_w(), variables::start_of(Binding::WheelSpeed), "all or none");
        let mut vehicle = started(0);
        assert!(vehicle.set_reals(&[10], &[0.4], Stage::Simulation).is_err(), "fixed after initialization");
        assert!(vehicle.set_integers(&[EXTRAPOLATION], &[1], Stage::Simulation).is_err());
    }
}
