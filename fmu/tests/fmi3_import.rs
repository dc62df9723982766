//! The FMI 3.0 archive through an independent importer, the `fmi` crate: its schema parser
//! accepts the generated modelDescription.xml, its loader finds every fmi3 symbol, and the
//! stop stepped through it is the engine's, bit for bit, with and without early return (its
//! instantiate passes no intermediate-update callback, nor has it FMU states yet:
//! tests/fmi3_symbols.rs drives both over the C symbols).

use std::path::PathBuf;

use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::traits::FmiImport as _;
use fmi::EventFlags;

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions};
use BrakeCorner::FMU3;

mod common;

const H: f64 = 1.0 / 2048.0;

fn library() -> PathBuf {
    common::fresh_library(&FMU3)
}

fn import() -> (tempfile::TempDir, Fmi3Import) {
    let dir = tempfile::tempdir().expect("scratch directory");
    let fmu = dir.path().join("BrakeCorner.fmu");
    // The archive as built: its units go through declared types, which the crate's schema
    // (fmi-schema 0.8, no `unit` on a Float64) reads.
    FMU3.write(&library(), &fmu).expect("package the FMU");
    let import: Fmi3Import = fmi::import::from_path(&fmu).expect("the fmi crate imports the FMI 3.0 BrakeCorner.fmu");
    (dir, import)
}

fn vr(import: &Fmi3Import, name: &str) -> u32 {
    let variables = &import.model_description().model_variables;
    variables.find_by_name(name).unwrap_or_else(|| panic!("`{name}` is declared")).value_reference()
}

fn engine() -> Simulation {
    let params = Params::paper();
    let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
    Simulation::with_inputs(params, inputs, SolverOptions::default()).expect("engine")
}

#[test]
fn the_model_description_parses_strictly_and_declares_the_capabilities() {
    let (_dir, import) = import();
    let md = import.model_description();
    assert_eq!(md.fmi_version, "3.0");
    assert_eq!(md.instantiation_token, BrakeCorner::variables::GUID);
    let cs = md.co_simulation.as_ref().expect("Co-Simulation");
    assert_eq!(cs.model_identifier, "BrakeCorner");
    assert_eq!(cs.might_return_early_from_do_step, Some(true));
    assert_eq!(cs.has_event_mode, Some(true));
    assert_eq!(cs.provides_intermediate_update, Some(true));
    assert_eq!(cs.can_return_early_after_intermediate_update, Some(true));
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    // FMI 2.0's order (fmi3GetOutputDerivatives serves it); T_ext's intermediate values held.
    assert_eq!(cs.max_output_derivative_order, Some(2));
    assert_eq!(cs.recommended_intermediate_input_smoothness, Some(0));
    let me = md.model_exchange.as_ref().expect("Model Exchange (docs/model-exchange.md)");
    assert_eq!(me.model_identifier, "BrakeCorner");
    assert!(md.scheduled_execution.is_none());
    for name in ["time", "p_r", "T_ext", "b", "clearance_model", "K12", "T", "contact", "events", "stuck"] {
        vr(&import, name);
    }
    assert_eq!(vr(&import, "time"), fmi_export::fmi3::TIME_VR);
    // Every symbol of the standard header is there: the importer's loader binds them all.
    let fmu = import.instantiate_cs("symbols", false, true, false, false, &[]).expect("instantiate");
    drop(fmu);
}

/// Steps over [0, until] on the 2^-11 s grid, continuing from every early return; checks every
/// grid row against the engine bit for bit and returns the early returns' times.
fn run_against_the_engine(early_return_allowed: bool, event_mode_used: bool, until: f64) -> Vec<f64> {
    let (_dir, import) = import();
    let outputs = ["T", "omega1", "omega2", "delta"].map(|n| vr(&import, n));
    let time = vr(&import, "time");
    let mut fmu =
        import.instantiate_cs("stop", false, false, event_mode_used, early_return_allowed, &[]).expect("instantiate");
    fmu.enter_initialization_mode(None, 0.0, Some(21.0)).expect("enter initialization");
    fmu.exit_initialization_mode().expect("exit initialization");
    let mut flags = EventFlags::default();
    if event_mode_used {
        fmu.update_discrete_states(&mut flags).expect("update");
        fmu.enter_step_mode().expect("step mode");
    }
    let mut engine = engine();
    let (mut t, mut k, mut returns) = (0.0, 0u32, Vec::new());
    while f64::from(k) * H < until {
        let (mut needed, mut terminate, mut early) = (false, false, false);
        let target = f64::from(k + 1) * H;
        fmu.do_step(t, target - t, true, &mut needed, &mut terminate, &mut early, &mut t).expect("doStep");
        assert!(!terminate);
        assert_eq!(needed, early && event_mode_used, "Event Mode is asked for exactly at early returns");
        if needed {
            fmu.enter_event_mode().expect("event mode");
            fmu.update_discrete_states(&mut flags).expect("update");
            fmu.enter_step_mode().expect("step mode");
        }
        if early {
            returns.push(t);
            continue;
        }
        assert_eq!(t, target);
        k += 1;
        engine.advance_to(t).expect("engine step");
        let mut values = [0.0; 5];
        fmu.get_float64(&[outputs[0], outputs[1], outputs[2], outputs[3], time], &mut values).expect("outputs");
        let o = engine.outputs();
        assert_eq!(values.map(f64::to_bits), [o.t, o.omega1, o.omega2, o.delta, t].map(f64::to_bits), "at {t} s");
    }
    fmu.terminate().expect("terminate");
    returns
}

#[test]
fn plain_steps_are_the_engine_bit_for_bit() {
    assert!(run_against_the_engine(false, false, 3.0).is_empty());
}

#[test]
fn early_returns_leave_the_grid_rows_as_they_were() {
    let returns = run_against_the_engine(true, false, 3.0);
    assert!(returns.len() > 5, "{} returns", returns.len());
    assert!(returns.windows(2).all(|w| w[0] < w[1]), "no return at the same instant twice");
    assert_eq!(run_against_the_engine(true, true, 3.0), returns, "with Event Mode the same returns");
}
