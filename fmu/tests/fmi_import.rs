//! The packaged FMU through an independent importer, the `fmi` crate: its schema parser
//! accepts modelDescription.xml (it rejects unknown attributes), it loads every symbol, and the
//! paper's stop stepped through it matches the engine stepped directly, bit for bit.

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::traits::FmiImport as _;

use brake_corner::model::{Inputs, Params};
use brake_corner::sim::{Simulation, SolverOptions};
use fmi_export::package::build_cdylib;
use BrakeCorner::FMU;

/// The cdylib, freshly built: `cargo test` links the tests against the rlib and leaves an
/// older cdylib in place, which would then be compared with the current engine. Cargo's lock is
/// free while tests run, so building it here is safe.
fn library() -> PathBuf {
    use std::sync::OnceLock;
    static LIBRARY: OnceLock<PathBuf> = OnceLock::new();
    LIBRARY
        .get_or_init(|| {
            let exe = std::env::current_exe().expect("test executable");
            let profile_dir = exe.parent().and_then(|deps| deps.parent()).expect("target/<profile>/deps");
            build_cdylib("fmu", profile_dir, true).expect("build the FMU library");
            FMU.library_in(profile_dir)
        })
        .clone()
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
