//! What the FMI layer costs: the paper's stop to 21 s in communication steps of 2^-11 s,
//! through `Simulation::advance_to` in the same increments, then watched by the step outputs
//! as the FMU watches every step (`StepOutputs::advance`: T_norm sampled every 2^-14 s and at
//! each switch, so this is the engine's work a doStep does), then through fmi2DoStep
//! (in-process, the exported functions called directly). Prints the three and the ratios: the
//! step outputs' cost, and the FMI layer's against the watched engine (goal: under 5 %); a
//! further line adds reading every output per step, which an importer like fmpy does. A last pair drives T_ext with a value that changes every
//! step (a partner's torque) and compares the corner's `coupling` = 1 with
//! `input_extrapolation` = 1 in the same run (goal: under 10 % more per step).
//!
//! `cargo bench -p fmu --bench do_step`

use std::ffi::CString;

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions};
use fmi_export::variables::{Causality, Kind};
use BrakeCorner::fmi2::*;
use BrakeCorner::step_outputs::StepOutputs;
use BrakeCorner::variables::{GUID, VARIABLES};

const H: f64 = 0.00048828125;
const STEPS: u32 = 43008; // 21 s
const REPEATS: usize = 25;

/// CPU time of this thread: on a machine shared with other jobs, wall time mostly measures
/// them.
fn thread_cpu_seconds() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn seconds(run: &mut dyn FnMut()) -> f64 {
    let started = thread_cpu_seconds();
    run();
    thread_cpu_seconds() - started
}

/// The best time of each run, the runs interleaved so that a busy machine slows all alike.
fn best_of<const N: usize>(mut runs: [&mut dyn FnMut(); N]) -> [f64; N] {
    let mut best = [f64::INFINITY; N];
    for _ in 0..REPEATS {
        for (b, run) in best.iter_mut().zip(runs.iter_mut()) {
            *b = b.min(seconds(*run));
        }
    }
    best
}

fn engine_stop() {
    let params = Params::paper();
    let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
    let mut sim: Simulation = Simulation::with_inputs(params, inputs, SolverOptions::default()).expect("engine");
    for k in 0..STEPS {
        sim.advance_to(f64::from(k + 1) * H).expect("advance");
    }
    assert_eq!(sim.standstill_switches(), Some(225));
}

/// The engine as the FMU steps it: each communication step watched for its step outputs.
fn watched_engine_stop() {
    let params = Params::paper();
    let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
    let mut sim: Simulation = Simulation::with_inputs(params, inputs, SolverOptions::default()).expect("engine");
    let mut last = None;
    for k in 0..STEPS {
        let (step, advanced) = StepOutputs::advance(&mut sim, f64::from(k + 1) * H);
        advanced.expect("advance");
        last = Some(step);
    }
    assert_eq!(sim.standstill_switches(), Some(225));
    std::hint::black_box(last);
}

fn fmu_stop(read_outputs: bool) {
    let name = CString::new("bench").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions::default();
    let real_outputs: Vec<u32> =
        VARIABLES.iter().filter(|v| v.causality == Causality::Output && v.kind == Kind::Real).map(|v| v.vr).collect();
    let mut values = vec![0.0; real_outputs.len()];
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 21.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        for k in 0..STEPS {
            assert_eq!(fmi2DoStep(c, f64::from(k) * H, H, 1), 0);
            if read_outputs {
                assert_eq!(fmi2GetReal(c, real_outputs.as_ptr(), real_outputs.len(), values.as_mut_ptr()), 0);
            }
        }
        fmi2FreeInstance(c);
    }
    std::hint::black_box(&values);
}

/// The value reference of variable `name`.
fn vr_of(name: &str) -> u32 {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// A stop with T_ext changing every step (a tire's torque ringing at the wheel mode) and one
/// Integer parameter set; it reads omega2_pred and T_ext back as a master would.
fn fmu_driven_stop(parameter: &str) {
    let name = CString::new("bench").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions::default();
    let (t_ext, flange, setting) = ([vr_of("T_ext")], [vr_of("omega2_pred")], [vr_of(parameter)]);
    let mut speed = [0.0];
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 21.0), 0);
        assert_eq!(fmi2SetInteger(c, setting.as_ptr(), 1, [1].as_ptr()), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        for k in 0..STEPS {
            let t = f64::from(k) * H;
            let torque = [20.0 + 5.0 * (100.0 * t).sin()];
            assert_eq!(fmi2SetReal(c, t_ext.as_ptr(), 1, torque.as_ptr()), 0);
            assert_eq!(fmi2DoStep(c, t, H, 1), 0);
            assert_eq!(fmi2GetReal(c, flange.as_ptr(), 1, speed.as_mut_ptr()), 0);
        }
        fmi2FreeInstance(c);
    }
    std::hint::black_box(&speed);
}

fn main() {
    // Warm up caches and the allocator once.
    engine_stop();
    fmu_stop(true);
    let [engine, watched, fmu, fmu_read] =
        best_of([&mut engine_stop, &mut watched_engine_stop, &mut || fmu_stop(false), &mut || fmu_stop(true)]);
    println!("paper stop, {STEPS} communication steps of 2^-11 s, best thread CPU time of {REPEATS}:");
    println!("  Simulation::advance_to          {:8.2} ms", engine * 1e3);
    println!(
        "  + the step outputs' watch       {:8.2} ms   ratio {:.3} against advance_to",
        watched * 1e3,
        watched / engine
    );
    println!(
        "  fmi2DoStep                      {:8.2} ms   ratio {:.3} (FMI layer {:+.1} %; goal under +5 %)",
        fmu * 1e3,
        fmu / watched,
        (fmu / watched - 1.0) * 1e2
    );
    println!("  fmi2DoStep + fmi2GetReal(all)   {:8.2} ms   ratio {:.3}", fmu_read * 1e3, fmu_read / watched);
    let [extrapolated, coupled] =
        best_of([&mut || fmu_driven_stop("input_extrapolation"), &mut || fmu_driven_stop("coupling")]);
    println!("T_ext changing every step (SetReal T_ext, DoStep, GetReal omega2_pred):");
    println!("  input_extrapolation = 1         {:8.2} ms", extrapolated * 1e3);
    println!(
        "  coupling = 1                    {:8.2} ms   ratio {:.3} ({:+.1} % per step; goal under +10 %)",
        coupled * 1e3,
        coupled / extrapolated,
        (coupled / extrapolated - 1.0) * 1e2
    );
}
