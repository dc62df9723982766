//! The packaged FMU through an independent importer, the `fmi` crate: its schema parser
//! accepts modelDescription.xml (it rejects unknown attributes), it loads every symbol, and the
//! paper's stop stepped through it matches the engine stepped directly, bit for bit; through its
//! Model Exchange importer, integrated here, it matches the engine to 1e-6 of each output.

use brake_corner::numeric::max_or_nan;
use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _, ModelExchange as _};
use fmi::traits::FmiImport as _;

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions};
use BrakeCorner::FMU;

mod common;

fn library() -> PathBuf {
    common::fresh_library(&FMU)
}

/// The FMU packaged into a directory of its own (tests run in parallel) and imported; the
/// directory goes when the returned guard is dropped.
fn import() -> (tempfile::TempDir, Fmi2Import) {
    let dir = tempfile::tempdir().expect("scratch directory");
    let fmu = dir.path().join("BrakeCorner.fmu");
    FMU.write(&library(), &fmu).expect("package the FMU");
    let import: Fmi2Import = fmi::import::from_path(&fmu).expect("the fmi crate imports BrakeCorner.fmu");
    (dir, import)
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import.model_description().model_variable_by_name(name).expect("declared variable").value_reference
}

#[test]
fn model_description_parses_strictly_and_declares_the_contract() {
    let (_dir, import) = import();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    let cs = md.co_simulation.as_ref().expect("Co-Simulation");
    assert_eq!(cs.model_identifier, "BrakeCorner");
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    let experiment = md.default_experiment.as_ref().expect("DefaultExperiment");
    assert_eq!(
        (experiment.start_time, experiment.stop_time, experiment.step_size),
        (Some(0.0), Some(21.0), Some(2f64.powi(-11)))
    );
    for name in
        ["p_r", "T_ext", "b", "Omega0", "clearance_model", "X[5]", "phi[1]", "K12", "Tr", "T_norm", "events", "stuck"]
    {
        vr(&import, name);
    }
}

#[test]
fn the_paper_stop_through_the_fmi_crate_is_the_engine_stop() {
    let (_dir, import) = import();
    let h = 2f64.powi(-11);
    let outputs = ["T", "T_norm", "omega1", "delta"].map(|n| vr(&import, n));
    let (events, stuck) = (vr(&import, "events"), vr(&import, "stuck"));

    let mut fmu = import.instantiate_cs("stop", false, true).expect("instantiate");
    fmu.setup_experiment(None, 0.0, Some(21.0)).expect("setup");
    fmu.enter_initialization_mode().expect("enter initialization");
    fmu.exit_initialization_mode().expect("exit initialization");

    let params = Params::paper();
    let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
    let mut engine: Simulation = Simulation::with_inputs(params, inputs, SolverOptions::default()).expect("engine");

    let mut standstill = None;
    for k in 0..43008u32 {
        let t = f64::from(k) * h;
        fmu.do_step(t, h, true).expect("doStep");
        engine.advance_to(t + h).expect("engine step");
        let mut real = [0.0; 4];
        fmu.get_real(&outputs, &mut real).expect("outputs");
        let o = engine.outputs();
        let expected = [o.t, o.t_norm, o.omega1, o.delta];
        assert_eq!(real.map(f64::to_bits), expected.map(f64::to_bits), "outputs at t = {}", t + h);
        if standstill.is_none() && real[2] <= 0.0 {
            let (mut count, mut held) = ([0], [0]);
            fmu.get_integer(&[events], &mut count).expect("events");
            fmu.get_boolean(&[stuck], &mut held).expect("stuck");
            standstill = Some((t + h, count[0], held[0]));
        }
    }
    let (t, count, held) = standstill.expect("the rotor stops within 21 s");
    assert!((t - 20.197).abs() < 2e-3, "standstill at {t} s");
    assert_eq!(count, 225, "contact switches up to standstill");
    assert_eq!(held, 1, "the rotor is held");
    assert_eq!(fmu.last_successful_time().expect("status"), 21.0);
    assert!(!fmu.terminated().expect("status"));
    // The stop ends at stopTime.
    assert!(fmu.do_step(21.0, h, true).is_err(), "a step past stopTime is refused");
    fmu.terminate().expect("terminate");
}

#[test]
fn states_round_trip_through_the_fmi_crate() {
    let (_dir, import) = import();
    let h = 1.0 / 256.0;
    let omega1 = vr(&import, "omega1");
    let mut fmu = import.instantiate_cs("states", false, false).expect("instantiate");
    fmu.setup_experiment(None, 0.0, None).expect("setup");
    fmu.enter_initialization_mode().expect("enter initialization");
    fmu.exit_initialization_mode().expect("exit initialization");
    let run = |fmu: &mut fmi::fmi2::instance::InstanceCS, from: u32, steps: u32| -> Vec<u64> {
        (from..from + steps)
            .map(|k| {
                fmu.do_step(f64::from(k) * h, h, true).expect("doStep");
                let mut w = [0.0];
                fmu.get_real(&[omega1], &mut w).expect("omega1");
                w[0].to_bits()
            })
            .collect()
    };
    run(&mut fmu, 0, 1500);
    let state = fmu.get_fmu_state().expect("get state");
    let bytes = fmu.serialize_fmu_state(&state).expect("serialize");
    let first = run(&mut fmu, 1500, 300);
    let restored = fmu.deserialize_fmu_state(&bytes).expect("deserialize");
    let set: Result<fmi::fmi2::Fmi2Res, fmi::fmi2::Fmi2Error> = fmu.set_fmu_state(&restored).into();
    set.expect("set state");
    assert_eq!(run(&mut fmu, 1500, 300), first);
    let mut garbage = bytes.clone();
    garbage.truncate(bytes.len() - 3);
    assert!(fmu.deserialize_fmu_state(&garbage).is_err(), "truncated bytes are refused");
}

/// An explicit importer of Model Exchange: classical Runge–Kutta at a fixed step, the event
/// indicators checked after every step, an event located by bisection to the last bit of time
/// (at its far side, where the indicator has changed sign), then the event iteration.
struct Integrator {
    fmu: fmi::fmi2::instance::InstanceME,
    time: f64,
    x: [f64; 4],
    z: [f64; 6],
}

impl Integrator {
    fn derivatives(&mut self, t: f64, x: &[f64; 4]) -> [f64; 4] {
        self.fmu.set_time(t).expect("fmi2SetTime");
        self.fmu.set_continuous_states(x).expect("fmi2SetContinuousStates");
        let mut dx = [0.0; 4];
        self.fmu.get_derivatives(&mut dx).expect("fmi2GetDerivatives");
        dx
    }

    /// The state after one Runge–Kutta step of `h` from the current one (the FMU is left there).
    fn runge_kutta(&mut self, h: f64) -> [f64; 4] {
        let (t, x) = (self.time, self.x);
        let along = |k: &[f64; 4], a: f64| std::array::from_fn::<f64, 4, _>(|i| x[i] + a * h * k[i]);
        let k1 = self.derivatives(t, &x);
        let k2 = self.derivatives(t + h / 2.0, &along(&k1, 0.5));
        let k3 = self.derivatives(t + h / 2.0, &along(&k2, 0.5));
        let k4 = self.derivatives(t + h, &along(&k3, 1.0));
        let end = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        self.fmu.set_time(t + h).expect("fmi2SetTime");
        self.fmu.set_continuous_states(&end).expect("fmi2SetContinuousStates");
        end
    }

    fn indicators(&mut self) -> [f64; 6] {
        let mut z = [0.0; 6];
        assert!(self.fmu.get_event_indicators(&mut z).expect("fmi2GetEventIndicators"));
        z
    }

    /// A step of `h` that ends early at the first sign change of an indicator, then handles
    /// the event there. Returns whether there was one.
    fn step(&mut self, h: f64) -> bool {
        let end = self.runge_kutta(h);
        let crossed =
            |before: &[f64; 6], after: &[f64; 6]| before.iter().zip(after).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        let z = self.indicators();
        if !crossed(&self.z, &z) {
            (self.time, self.x, self.z) = (self.time + h, end, z);
            return false;
        }
        let (mut short, mut far) = (0.0, h);
        while far - short > f64::EPSILON * self.time.max(h) {
            let middle = 0.5 * (short + far);
            self.runge_kutta(middle);
            let z = self.indicators();
            if crossed(&self.z, &z) {
                far = middle;
            } else {
                short = middle;
            }
        }
        self.x = self.runge_kutta(far);
        self.time += far;
        self.fmu.enter_event_mode().expect("fmi2EnterEventMode");
        let mut flags = fmi::EventFlags::default();
        let mut iterations = 0;
        loop {
            self.fmu.new_discrete_states(&mut flags).expect("fmi2NewDiscreteStates");
            iterations += 1;
            if !flags.discrete_states_need_update {
                break;
            }
            assert!(iterations < 10, "the event iteration converges");
        }
        self.fmu.enter_continuous_time_mode().expect("fmi2EnterContinuousTimeMode");
        if flags.values_of_continuous_states_changed {
            self.fmu.get_continuous_states(&mut self.x).expect("fmi2GetContinuousStates");
        }
        self.z = self.indicators();
        true
    }
}

#[test]
fn model_exchange_through_the_fmi_crate_with_runge_kutta_and_event_iteration_is_the_engine() {
    let (_dir, import) = import();
    let md = import.model_description();
    let me = md.model_exchange.as_ref().expect("Model Exchange");
    assert_eq!(me.model_identifier, "BrakeCorner");
    assert_eq!(md.num_event_indicators(), 6);
    let names = brake_corner::sim::OUTPUT_NAMES;
    let (reals, integers): (Vec<&str>, Vec<&str>) =
        names.iter().partition(|n| !matches!(**n, "contact" | "events" | "stuck"));
    let real_vrs: Vec<u32> = reals.iter().map(|n| vr(&import, n)).collect();
    let integer_vrs: Vec<u32> = integers.iter().filter(|n| **n != "stuck").map(|n| vr(&import, n)).collect();

    let mut fmu = import.instantiate_me("me", false, true).expect("instantiate Model Exchange");
    fmu.setup_experiment(None, 0.0, Some(1.0)).expect("setup");
    fmu.enter_initialization_mode().expect("enter initialization");
    fmu.exit_initialization_mode().expect("exit initialization");
    let mut flags = fmi::EventFlags::default();
    fmu.new_discrete_states(&mut flags).expect("the initial event iteration");
    assert!(!flags.discrete_states_need_update);
    fmu.enter_continuous_time_mode().expect("enter continuous time");
    let mut x = [0.0; 4];
    fmu.get_continuous_states(&mut x).expect("states");
    let mut importer = Integrator { fmu, time: 0.0, x, z: [0.0; 6] };
    importer.z = importer.indicators();

    let params = Params::paper();
    let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
    let mut engine: Simulation = Simulation::with_inputs(params, inputs, SolverOptions::default()).expect("engine");

    // 2^-16 s: the Runge–Kutta error stays far below 1e-6 of every output over a second.
    let (h, sample, samples) = (2f64.powi(-16), 32, 2048u32);
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let mut events = 0;
    for k in 1..=samples * sample {
        let target = f64::from(k) * h;
        while importer.time < target {
            events += u32::from(importer.step(target - importer.time));
        }
        if k % sample == 0 {
            let mut real = vec![0.0; real_vrs.len()];
            importer.fmu.get_real(&real_vrs, &mut real).expect("outputs");
            let mut integer = vec![0; integer_vrs.len()];
            importer.fmu.get_integer(&integer_vrs, &mut integer).expect("contact, events");
            engine.advance_to(target).expect("engine");
            let o = engine.outputs().values();
            let pick = |list: &[&str]| {
                list.iter().map(|n| o[names.iter().position(|m| m == n).unwrap()]).collect::<Vec<f64>>()
            };
            ours.push([real, integer.iter().map(|&i| f64::from(i)).collect()].concat());
            theirs.push([pick(&reals), pick(&integers[..2])].concat());
        }
    }
    let columns: Vec<&str> = reals.iter().chain(&integers[..2]).copied().collect();
    for (j, name) in columns.iter().enumerate() {
        let scale = max_or_nan(theirs.iter().map(|row| row[j].abs()));
        let worst = max_or_nan(ours.iter().zip(&theirs).map(|(a, b)| (a[j] - b[j]).abs()));
        assert!(worst <= 1e-6 * scale, "{name}: off by {worst:e}, its scale {scale:e}");
    }
    assert_eq!(ours.last().unwrap()[columns.len() - 1], 9.0, "contact switches in the first second");
    assert!(events >= 9, "every switch an event of the importer's ({events})");
}
