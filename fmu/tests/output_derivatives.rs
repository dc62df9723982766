//! fmi2GetRealOutputDerivatives of ω2 (orders 1 and 2) over the paper's stop in steps of
//! 2⁻¹¹ s, through the library's own symbols: against the engine's derivative (its right-hand
//! side) and against finite differences of the engine's dense output around each
//! communication point, within 1e-6 of the derivative's largest magnitude over the stop, at the
//! points at least 1 ms from any event (the derivatives jump at a switch). Both run at a
//! tolerance of 1e-12: at the default 1e-9 the dense output's second derivative is itself off
//! by up to 2.5e-5 of its largest value (it jumps where one integrator step meets the next).
//!
//! FMI 3.0's fmi3GetOutputDerivatives computes them through the same model method: at every
//! communication point it gives FMI 2.0's numbers bit for bit (plain, and with the
//! intermediate-update callback, in which it serves the listed outputs); its bad calls are
//! fmi3Error with the reason logged, as FMI 2.0's are fmi2Error.

use std::cell::{Cell, RefCell};
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::rc::Rc;

use brake_corner::model::{Params, OMEGA2};
use brake_corner::sim::{Simulation, SolverOptions};
use fmi_export::phases::Phase;
use BrakeCorner::fmi2::*;
use BrakeCorner::fmi3 as f3;

#[path = "common/fmi3_importer.rs"]
mod fmi3_importer;
use fmi3_importer::{do_step, instantiate_with, phase, Importer};
use BrakeCorner::variables::{GUID, VARIABLES};

const H: f64 = 1.0 / 2048.0;
const STOP: f64 = 21.0;
/// The finite differences' spacing [s]: five points, O(δ⁴) ≈ (160 rad/s · δ)⁴ ≈ 1e-9.
const DELTA: f64 = 1e-4;
const EVENT_MARGIN: f64 = 1e-3;
const TOLERANCE: f64 = 1e-12;

fn vr_of(name: &str) -> u32 {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

/// ω2 at t + offsets, from a copy of the engine advanced there (outputs at a time do not
/// depend on how the way there was sliced).
fn omega2_around(sim: &Simulation, behind: &[f64; 2], offsets: [f64; 2]) -> [f64; 5] {
    let mut ahead = sim.clone();
    let mut at = |dt: f64| {
        ahead.advance_to(sim.time() + dt).expect("advance");
        ahead.state()[OMEGA2]
    };
    let (a, b) = (at(offsets[0]), at(offsets[1]));
    [behind[0], behind[1], sim.state()[OMEGA2], a, b]
}

#[test]
fn omega2_derivatives_agree_with_the_engine_and_its_dense_output() {
    let omega2 = vr_of("omega2");
    let name = CString::new("derivatives").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions::default();
    // A tight tolerance for both: the dense output's derivatives are as accurate as the steps.
    let options = SolverOptions { rtol: TOLERANCE, ..SolverOptions::default() };
    let mut engine: Simulation = Simulation::new(Params::paper(), options).unwrap();
    // (t, FMU order 1, FMU order 2, engine's order 1, differences' orders 1 and 2)
    let mut rows = Vec::new();
    let mut events = Vec::new();
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 1, TOLERANCE, 0.0, 1, STOP), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let steps = (STOP / H) as u32;
        for k in 0..steps {
            assert_eq!(fmi2DoStep(c, f64::from(k) * H, H, 1), 0);
            let t = f64::from(k + 1) * H;
            let before = engine.all_events();
            let mut behind = [0.0; 2];
            for (slot, dt) in behind.iter_mut().zip([2.0 * DELTA, DELTA]) {
                engine.advance_to(t - dt).unwrap();
                *slot = engine.state()[OMEGA2];
            }
            engine.advance_to(t).unwrap();
            let log = engine.event_log();
            let new = ((engine.all_events() - before) as usize).min(log.len());
            events.extend(log.iter().skip(log.len() - new).map(|e| e.time));
            if k % 8 != 0 || t + 2.0 * DELTA > STOP {
                continue;
            }
            let mut fmu = [0.0; 2];
            assert_eq!(fmi2GetRealOutputDerivatives(c, [omega2; 2].as_ptr(), 2, [1, 2].as_ptr(), fmu.as_mut_ptr()), 0);
            let w = omega2_around(&engine, &behind, [DELTA, 2.0 * DELTA]);
            let first = (w[0] - 8.0 * w[1] + 8.0 * w[3] - w[4]) / (12.0 * DELTA);
            let second = (-w[0] + 16.0 * w[1] - 30.0 * w[2] + 16.0 * w[3] - w[4]) / (12.0 * DELTA * DELTA);
            let rate = engine.model().rhs(&engine.mode(), &engine.inputs(), &engine.state())[OMEGA2];
            rows.push((t, fmu, rate, [first, second]));
        }
        // An order outside 1..=2 and a variable that is no output are refused.
        let mut out = [0.0];
        assert_ne!(fmi2GetRealOutputDerivatives(c, [omega2].as_ptr(), 1, [3].as_ptr(), out.as_mut_ptr()), 0);
        assert_ne!(fmi2GetRealOutputDerivatives(c, [omega2].as_ptr(), 1, [0].as_ptr(), out.as_mut_ptr()), 0);
        assert_ne!(fmi2GetRealOutputDerivatives(c, [vr_of("T_ext")].as_ptr(), 1, [1].as_ptr(), out.as_mut_ptr()), 0);
        fmi2FreeInstance(c);
    }
    let clear = |t: f64| events.iter().all(|&e: &f64| (e - t).abs() >= EVENT_MARGIN);
    let largest = |order: usize| brake_corner::numeric::max_or_nan(rows.iter().map(|r| r.1[order].abs()));
    let (scale1, scale2) = (largest(0), largest(1));
    let mut checked = 0;
    for (t, fmu, rate, differences) in rows.iter().filter(|r| clear(r.0)) {
        assert!((fmu[0] - rate).abs() <= 1e-6 * scale1, "t = {t}: order 1 {} vs the engine's {rate}", fmu[0]);
        assert!((fmu[0] - differences[0]).abs() <= 1e-6 * scale1, "t = {t}: order 1 {} vs {}", fmu[0], differences[0]);
        assert!((fmu[1] - differences[1]).abs() <= 1e-6 * scale2, "t = {t}: order 2 {} vs {}", fmu[1], differences[1]);
        checked += 1;
    }
    assert!(checked > 1000 && scale1 > 0.0 && scale2 > 0.0, "{checked} points, scales {scale1} {scale2}");
}

/// What the intermediate-update callback saw: ω2's orders 1 and 2 at each event, and how often
/// a call for an output not in requiredIntermediateVariables (T) was refused.
#[derive(Default)]
struct InCallback {
    rates: RefCell<Vec<[f64; 2]>>,
    unlisted_refused: Cell<usize>,
}

/// An FMI 3.0 Co-Simulation instance in Step Mode at t = 0 (no early return, no Event Mode);
/// with `seen`, ω2 listed in requiredIntermediateVariables and a callback that reads its
/// derivatives (served) and T's (refused) at each event into it.
fn fmi3_instance(importer: &Importer, seen: Option<Rc<InCallback>>) -> f3::fmi3Instance {
    let omega2 = vr_of("omega2");
    let listed = [omega2];
    let required: &[u32] = if seen.is_some() { &listed } else { &[] };
    let i = instantiate_with(importer, false, false, seen.is_some(), required);
    assert!(!i.is_null());
    if let Some(seen) = seen {
        *importer.on_event.borrow_mut() = Some(Box::new(move |instance, _, _, get_allowed| {
            assert!(get_allowed);
            let mut rates = [f64::NAN; 2];
            let status = unsafe {
                f3::fmi3GetOutputDerivatives(instance, [omega2; 2].as_ptr(), 2, [1, 2].as_ptr(), rates.as_mut_ptr(), 2)
            };
            assert_eq!(status, f3::fmi3OK, "ω2 is listed");
            seen.rates.borrow_mut().push(rates);
            let mut out = [0.0];
            let status = unsafe {
                f3::fmi3GetOutputDerivatives(instance, [vr_of("T")].as_ptr(), 1, [1].as_ptr(), out.as_mut_ptr(), 1)
            };
            if status == f3::fmi3Error {
                seen.unlisted_refused.set(seen.unlisted_refused.get() + 1);
            }
            None
        }));
    }
    unsafe {
        assert_eq!(f3::fmi3EnterInitializationMode(i, false, 0.0, 0.0, true, STOP), f3::fmi3OK);
        assert_eq!(f3::fmi3ExitInitializationMode(i), f3::fmi3OK);
    }
    i
}

fn fmi3_step(i: f3::fmi3Instance, point: f64) {
    let (status, _, early, last) = do_step(i, point, H);
    assert_eq!((status, early, last), (f3::fmi3OK, false, point + H));
}

/// The first 0.25 s (nine contact switches) step by step: FMI 3.0's derivatives of ω2 (orders 1,
/// 2), T's (order 2) and a step output's (0) are FMI 2.0's bit for bit at every communication
/// point, from a plain instance and from one whose steps stop at each event for the callback.
#[test]
fn fmi3_output_derivatives_are_fmi2s_bit_for_bit() {
    let (omega2, t, t_norm_max) = (vr_of("omega2"), vr_of("T"), vr_of("T_norm_max"));
    let vrs = [omega2, omega2, t, t_norm_max];
    let orders = [1, 2, 2, 1];
    let name = CString::new("derivatives").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions::default();
    let (plain, calling) = (Importer::default(), Importer::default());
    let seen = Rc::new(InCallback::default());
    let steps = 512;
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), &callbacks, 0, 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, STOP), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let instances = [fmi3_instance(&plain, None), fmi3_instance(&calling, Some(seen.clone()))];
        let mut nonzero = 0;
        for k in 0..steps {
            let point = f64::from(k) * H;
            assert_eq!(fmi2DoStep(c, point, H, 1), 0);
            let mut expected = [0.0; 4];
            assert_eq!(fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), 4, orders.as_ptr(), expected.as_mut_ptr()), 0);
            for &i in &instances {
                fmi3_step(i, point);
                let mut got = [f64::NAN; 4];
                assert_eq!(
                    f3::fmi3GetOutputDerivatives(i, vrs.as_ptr(), 4, orders.as_ptr(), got.as_mut_ptr(), 4),
                    f3::fmi3OK
                );
                assert_eq!(
                    got.map(f64::to_bits),
                    expected.map(f64::to_bits),
                    "t = {}: {got:?} vs {expected:?}",
                    point + H
                );
            }
            assert_eq!(expected[3], 0.0, "a step output is constant over the step");
            nonzero += usize::from(expected[0] != 0.0 && expected[1] != 0.0 && expected[2] != 0.0);
        }
        let mut events = [0];
        assert_eq!(fmi2GetInteger(c, [vr_of("events")].as_ptr(), 1, events.as_mut_ptr()), 0);
        let rates = seen.rates.borrow();
        assert!(events[0] >= 9 && rates.len() >= 9, "{} events, {} callbacks", events[0], rates.len());
        assert!(rates.iter().flatten().all(|r| r.is_finite()));
        assert_eq!(seen.unlisted_refused.get(), rates.len(), "T is not listed: refused in every callback");
        assert!(nonzero > steps as usize / 2, "{nonzero} points with nonzero derivatives");
        // In Terminated (FMI 3.0.2 §2.3) the last step's values are still served.
        let i = instances[0];
        assert_eq!(f3::fmi3Terminate(i), f3::fmi3OK);
        let mut got = [f64::NAN; 4];
        assert_eq!(f3::fmi3GetOutputDerivatives(i, vrs.as_ptr(), 4, orders.as_ptr(), got.as_mut_ptr(), 4), f3::fmi3OK);
        let mut expected = [0.0; 4];
        assert_eq!(fmi2GetRealOutputDerivatives(c, vrs.as_ptr(), 4, orders.as_ptr(), expected.as_mut_ptr()), 0);
        assert_eq!(got.map(f64::to_bits), expected.map(f64::to_bits));
        for i in instances {
            f3::fmi3FreeInstance(i);
        }
        fmi2FreeInstance(c);
    }
}

/// A refused call: what it is, valueReferences, orders, nValues, whether values is given, and
/// what the log says.
type BadCall<'a> = (&'a str, &'a [u32], &'a [i32], usize, bool, &'a str);

/// fmi3GetOutputDerivatives refuses what fmi2GetRealOutputDerivatives refuses, and its own
/// argument errors: fmi3Error, the reason logged, nothing written, the instance in Step Mode
/// and served on.
#[test]
fn bad_fmi3_output_derivative_calls_are_fmi3_error_with_the_reason() {
    let importer = Importer::default();
    let i = fmi3_instance(&importer, None);
    fmi3_step(i, 0.0);
    let omega2 = vr_of("omega2");
    let cases: [BadCall; 11] = [
        ("order 0", &[omega2], &[0], 1, true, "derivative order 0 must be ≥ 1"),
        ("order −1", &[omega2], &[-1], 1, true, "derivative order -1 must be ≥ 1"),
        ("order 3", &[omega2], &[3], 1, true, "maxOutputDerivativeOrder is 2"),
        ("an input", &[vr_of("T_ext")], &[1], 1, true, "is not an output"),
        ("a parameter", &[vr_of("f_pad")], &[1], 1, true, "is not an output"),
        ("an Int32 output", &[vr_of("contact")], &[1], 1, true, "not Float64"),
        ("`time`", &[fmi_export::fmi3::TIME_VR], &[1], 1, true, "is not an output"),
        ("an unknown value reference", &[4000], &[1], 1, true, "unknown value reference 4000"),
        ("nValues ≠ nValueReferences", &[omega2], &[1], 2, true, "nValues = 2"),
        ("values NULL", &[omega2], &[1], 1, false, "values[] is NULL"),
        ("a bad one among good ones", &[omega2, vr_of("T_ext")], &[1, 1], 2, true, "is not an output"),
    ];
    for (what, vrs, orders, n_values, with_values, reason) in cases {
        let mut out = [f64::NAN; 2];
        let values = if with_values { out.as_mut_ptr() } else { null_mut() };
        let status =
            unsafe { f3::fmi3GetOutputDerivatives(i, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values, n_values) };
        assert_eq!(status, f3::fmi3Error, "{what}");
        let logged = importer.take_error();
        assert!(logged.contains(reason), "{what}: logged {logged:?}");
        assert!(out.iter().all(|v| v.is_nan()), "{what}: nothing written");
        assert_eq!(phase(i), Phase::StepMode, "{what}");
    }
    let mut out = [f64::NAN];
    for (what, vrs, orders, reason) in [
        ("valueReferences NULL", null(), [1].as_ptr(), "valueReferences[] is NULL"),
        ("orders NULL", [omega2].as_ptr(), null(), "orders[] is NULL"),
    ] {
        let status = unsafe { f3::fmi3GetOutputDerivatives(i, vrs, 1, orders, out.as_mut_ptr(), 1) };
        assert_eq!(status, f3::fmi3Error, "{what}");
        let logged = importer.take_error();
        assert!(logged.contains(reason), "{what}: logged {logged:?}");
    }
    let status = unsafe { f3::fmi3GetOutputDerivatives(i, [omega2].as_ptr(), 1, [1].as_ptr(), out.as_mut_ptr(), 1) };
    assert_eq!(status, f3::fmi3OK, "served on after the refusals");
    assert!(out[0].is_finite() && out[0] != 0.0, "ω̇2 = {}", out[0]);
    unsafe { f3::fmi3FreeInstance(i) };
}
