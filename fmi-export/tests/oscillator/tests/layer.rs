//! The layer's C boundary with the oscillator in-process: panics, foreign pointers, the phase
//! table's transitions, FMU states, and the closed-form solution.

use std::ffi::CString;

use fmi_export::fmi2::{instance, types::*, with_instance};
use fmi_export::log::{LogSink, Logger};
use fmi_export::model::{Instantiation, Model as _, Stop, Until};
use fmi_export::phases::{Function, Phase};
use fmi_export::status::Status;
use Oscillator::description::GUID;
use Oscillator::fmi2::*;
use Oscillator::Oscillator as Model;

const OK: fmi2Status = 0;
const ERROR: fmi2Status = 3;
const X: u32 = 0;

fn instantiate() -> fmi2Component {
    let callbacks = fmi2CallbackFunctions::default();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(c"unit".as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0)
    };
    assert!(!c.is_null());
    c
}

fn phase(c: fmi2Component) -> Phase {
    unsafe { instance::<Model>(c) }.expect("an instance").phase()
}

fn initialized() -> fmi2Component {
    let c = instantiate();
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    c
}

fn x_at(c: fmi2Component) -> f64 {
    let mut x = 0.0;
    assert_eq!(unsafe { fmi2GetReal(c, &X, 1, &mut x) }, OK);
    x
}

/// The XML's start values of omega, zeta, x0 and v0.
const START: (f64, f64, f64, f64) = (std::f64::consts::TAU, 0.1, 1.0, 0.0);

/// The closed form of the underdamped oscillator at the XML's start values.
fn closed_form(t: f64) -> f64 {
    let (omega, zeta, x0, v0) = START;
    let damped = omega * (1.0 - zeta * zeta).sqrt();
    (-zeta * omega * t).exp() * (x0 * (damped * t).cos() + (v0 + zeta * omega * x0) / damped * (damped * t).sin())
}

#[test]
fn a_panic_is_caught_and_leaves_the_instance_in_the_error_phase() {
    let c = instantiate();
    unsafe {
        let status = with_instance::<Model>(c, Function::Fmi2SetDebugLogging, |_| panic!("deliberate"));
        assert_eq!(status, ERROR);
        assert_eq!(phase(c), Phase::Error);
        // Only what the error phase allows: no setup, but a reset.
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(fmi2Reset(c), OK);
        assert_eq!(phase(c), Phase::Instantiated);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn pointers_that_are_not_instances_are_refused() {
    let mut not_an_instance = [0u64; 64];
    let c = not_an_instance.as_mut_ptr() as fmi2Component;
    unsafe {
        assert_eq!(fmi2Reset(c), ERROR);
        fmi2FreeInstance(c);
    }
    assert_eq!(not_an_instance, [0; 64], "nothing was written");
}

#[test]
fn the_phases_follow_the_table_and_refusals_change_nothing() {
    let c = instantiate();
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), ERROR, "no step before initialization");
        assert_eq!(phase(c), Phase::Instantiated, "a refused call has no transition");
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(phase(c), Phase::InitializationMode);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        assert_eq!(phase(c), Phase::StepComplete);
        let omega = 3;
        assert_eq!(fmi2SetReal(c, &omega, 1, &1.0), ERROR, "a fixed parameter after initialization");
        assert_eq!(fmi2DoStep(c, 0.0, 0.5, 1), OK);
        assert_eq!(fmi2Terminate(c), OK);
        assert_eq!(phase(c), Phase::Terminated);
        fmi2FreeInstance(c);
    }
}

#[test]
fn steps_follow_the_closed_form_and_states_restore_bit_for_bit() {
    let c = initialized();
    let h = 0.01;
    unsafe {
        for k in 0..300 {
            assert_eq!(fmi2DoStep(c, f64::from(k) * h, h, 1), OK);
        }
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), size), OK);
        let run = |from: u32| -> Vec<u64> {
            (from..from + 200)
                .map(|k| {
                    assert_eq!(fmi2DoStep(c, f64::from(k) * h, h, 1), OK);
                    let x = x_at(c);
                    assert!((x - closed_form(f64::from(k + 1) * h)).abs() < 1e-9, "x at {}", f64::from(k + 1) * h);
                    x.to_bits()
                })
                .collect()
        };
        let first = run(300);
        let mut restored: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut restored), OK);
        assert_eq!(fmi2SetFMUstate(c, restored), OK);
        assert_eq!(run(300), first);
        bytes[size / 2] ^= 1;
        let mut damaged: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut damaged), ERROR);
        assert!(damaged.is_null());
        assert_eq!(fmi2FreeFMUstate(c, &mut state), OK);
        assert_eq!(fmi2FreeFMUstate(c, &mut restored), OK);
        fmi2FreeInstance(c);
    }
}

struct Silent;

impl LogSink for Silent {
    fn log(&self, _: Status, _: &str, _: &str) {}
}

#[test]
fn early_return_stops_at_each_zero_crossing_of_the_closed_form() {
    let mut model =
        Model::instantiate(&Instantiation { instance_name: "early", resource_location: None, model_exchange: false })
            .unwrap();
    let log = Logger::new(Box::new(Silent), Model::description(), false);
    // x0 = 1, v0 = 0: x = 0 where the damped phase is pi/2 + atan(zeta / sqrt(1 - zeta^2)), then every half period.
    let (omega, zeta, _, _) = START;
    let damped = omega * (1.0 - zeta * zeta).sqrt();
    let first = (std::f64::consts::FRAC_PI_2 + (zeta / (1.0 - zeta * zeta).sqrt()).atan()) / damped;
    for n in 0..3 {
        let advance = model.advance_to(10.0, Until::FirstEvent, &log).unwrap();
        assert_eq!(advance.stop, Stop::Event, "crossing {n}");
        let expected = first + f64::from(n) * std::f64::consts::PI / damped;
        assert!((advance.time - expected).abs() < 1e-9, "crossing {n} at {} s, closed form {expected} s", advance.time);
        assert_eq!(model.time().unwrap(), advance.time);
    }
    let through = model.advance_to(10.0, Until::Target, &log).unwrap();
    assert_eq!((through.time, through.stop), (10.0, Stop::Reached), "without early return it passes every crossing");
}

#[test]
fn model_exchange_integrated_by_the_importer_follows_the_closed_form() {
    use Oscillator::fmi2_me::*;
    let callbacks = fmi2CallbackFunctions::default();
    let guid = CString::new(GUID).unwrap();
    let c = unsafe {
        fmi2Instantiate(c"me".as_ptr(), FMI2_MODEL_EXCHANGE, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0)
    };
    assert!(!c.is_null());
    let derivatives = |t: f64, x: [f64; 2]| unsafe {
        let mut dx = [0.0; 2];
        assert_eq!(fmi2SetTime(c, t), OK);
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 2), OK);
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), 2), OK);
        dx
    };
    let mut x = [0.0; 2];
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
        let mut info = fmi2EventInfo::default();
        assert_eq!(fmi2NewDiscreteStates(c, &mut info), OK);
        assert_eq!(info.newDiscreteStatesNeeded, FMI2_FALSE);
        assert_eq!(fmi2EnterContinuousTimeMode(c), OK);
        assert_eq!(fmi2GetContinuousStates(c, x.as_mut_ptr(), 2), OK);
        assert_eq!(phase(c), Phase::ContinuousTimeMode);
        // A Co-Simulation call on a Model Exchange instance is refused.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), ERROR);
    }
    // Classical Runge-Kutta by the importer, 1 ms steps for 10 s.
    let h = 1e-3;
    for k in 0..10_000 {
        let t = f64::from(k) * h;
        let along = |k: [f64; 2], a: f64| [x[0] + a * h * k[0], x[1] + a * h * k[1]];
        let k1 = derivatives(t, x);
        let k2 = derivatives(t + h / 2.0, along(k1, 0.5));
        let k3 = derivatives(t + h / 2.0, along(k2, 0.5));
        let k4 = derivatives(t + h, along(k3, 1.0));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if (k + 1) % 1000 == 0 {
            assert!((x[0] - closed_form(t + h)).abs() < 1e-6, "x at {} s", t + h);
        }
    }
    unsafe {
        assert_eq!(fmi2SetContinuousStates(c, x.as_ptr(), 2), OK);
        assert!((x_at(c) - closed_form(10.0)).abs() < 1e-6, "the output is the state the importer set");
        fmi2FreeInstance(c);
    }
}
