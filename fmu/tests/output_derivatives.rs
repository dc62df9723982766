//! fmi2GetRealOutputDerivatives of ω2 (orders 1 and 2) over the paper's stop in steps of
//! 2⁻¹¹ s, through the library's own symbols: against the engine's derivative (its right-hand
//! side) and against finite differences of the engine's dense output around each
//! communication point, within 1e-6 of the derivative's largest magnitude over the stop, at the
//! points at least 1 ms from any event (the derivatives jump at a switch). Both run at a
//! tolerance of 1e-12: at the default 1e-9 the dense output's second derivative is itself off
//! by up to 2.5e-5 of its largest value (it jumps where one integrator step meets the next).

use std::ffi::CString;

use brake_corner::model::{Params, OMEGA2};
use brake_corner::sim::{Simulation, SolverOptions};
use BrakeCorner::fmi2::*;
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
    let largest = |order: usize| rows.iter().map(|r| r.1[order].abs()).fold(0.0, f64::max);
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
