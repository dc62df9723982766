//! The quarter vehicle (docs/model.md §8) on its own: its physics and its stepping.

use brake_corner::numeric::max_or_nan;
use brake_corner::sim::{SimError, SolverOptions};
use brake_corner::vehicle::{QuarterVehicle, VehicleOutputs, VehicleParams};

fn vehicle(params: VehicleParams) -> QuarterVehicle {
    QuarterVehicle::new(params, SolverOptions::default()).expect("valid parameters")
}

/// Outputs at t = k·dt, k = 1..=n, with ω_w held.
fn run(v: &mut QuarterVehicle, dt: f64, n: usize) -> Vec<VehicleOutputs> {
    (1..=n)
        .map(|k| {
            v.advance_to(k as f64 * dt).unwrap();
            v.outputs()
        })
        .collect()
}

#[test]
fn free_rolling_stays_put() {
    let p = VehicleParams::default();
    let mut v = vehicle(p.clone());
    assert_eq!(v.omega_w(), p.v0 / p.r_w, "starts rolling freely");
    for out in run(&mut v, 0.5, 20) {
        assert_eq!(out.kappa, 0.0);
        assert_eq!(out.fx, 0.0);
        assert_eq!(out.t_wheel, 0.0);
        assert_eq!(out.v, p.v0);
        assert!((out.x - p.v0 * out.time).abs() < 1e-9 * out.x, "x = {} at {} s", out.x, out.time);
    }
}

#[test]
fn slip_relaxes_over_the_relaxation_length() {
    // A tire that carries (almost) no force leaves v constant; then σκ̇ = (r_w ω − v) − vκ is
    // linear: κ = κ_ss·(1 − exp(−v t/σ)), κ_ss = (r_w ω − v)/v.
    let p = VehicleParams { d: 1e-12, ..VehicleParams::default() };
    let mut v = vehicle(p.clone());
    let omega = 0.98 * p.v0 / p.r_w;
    v.set_omega_w(omega).unwrap();
    let kappa_ss = (p.r_w * omega - p.v0) / p.v0;
    for out in run(&mut v, 1e-3, 100) {
        let exact = kappa_ss * (1.0 - (-p.v0 * out.time / p.sigma).exp());
        assert!((out.kappa - exact).abs() < 1e-10, "κ = {} vs {exact} at {} s", out.kappa, out.time);
    }
}

#[test]
fn a_slower_wheel_brakes_the_vehicle_by_its_tire_force() {
    let p = VehicleParams::default();
    let mut v = vehicle(p.clone());
    let omega = 0.97 * p.v0 / p.r_w;
    v.set_omega_w(omega).unwrap();
    let dt = 1e-4;
    let outs = run(&mut v, dt, 20_000);
    for w in outs.windows(3) {
        let (a, mid, b) = (&w[0], &w[1], &w[2]);
        assert!(mid.kappa < 0.0 && mid.fx < 0.0, "braking slip and force at {} s", mid.time);
        // The road's torque on the wheel drives it forward (the corner's T_ext).
        assert_eq!(mid.t_wheel, -p.r_w * mid.fx);
        // m·v̇ = Fx and ẋ = v (central differences: O((dt/τ)²) with the slip's τ = σ/v ≈ 9 ms,
        // read past the first few τ where Fx rises from 0).
        if mid.time < 0.05 {
            continue;
        }
        let accel = (b.v - a.v) / (2.0 * dt);
        assert!((p.m * accel - mid.fx).abs() < 1e-4 * mid.fx.abs(), "m v̇ = {} vs Fx = {}", p.m * accel, mid.fx);
        let speed = (b.x - a.x) / (2.0 * dt);
        assert!((speed - mid.v).abs() < 1e-6 * mid.v);
    }
    // Fx on the Magic Formula at the slip (no low-speed term at 30 m/s).
    let braking = &outs[999];
    let mf = p.m * p.g * p.d * (p.c * (p.b * braking.kappa).atan()).sin();
    assert_eq!(braking.fx, mf);
    assert!(braking.kappa < -1e-3);
    // The loop is overdamped (v/σ against √(B·C·D·g/σ)): the vehicle slows monotonically to
    // the wheel's speed and rolls on freely.
    assert!(outs.windows(2).all(|w| w[1].v < w[0].v));
    let last = outs.last().unwrap();
    assert!((last.v - p.r_w * omega).abs() < 1e-3, "v = {} vs r_w ω = {}", last.v, p.r_w * omega);
    assert!(last.kappa.abs() < 1e-4);
}

#[test]
fn a_locked_wheel_stops_the_vehicle() {
    let p = VehicleParams::default();
    let mut v = vehicle(p.clone());
    v.set_omega_w(0.0).unwrap();
    let outs = run(&mut v, 0.01, 1200);
    // Full slide: κ → −1, Fx → Fz·D·sin(C·atan(−B)), a constant deceleration to rest.
    let sliding = outs.iter().find(|o| o.time >= 1.0).unwrap();
    assert!((sliding.kappa + 1.0).abs() < 1e-3, "κ = {}", sliding.kappa);
    let decel = p.g * p.d * (p.c * (-p.b).atan()).sin();
    let t_stop = p.v0 / -decel;
    let stopped = outs.iter().find(|o| o.v <= 0.0).expect("the vehicle stops");
    assert!((stopped.time - t_stop).abs() < 0.05, "stops at {} s, not {t_stop}", stopped.time);
}

/// Largest |v| over the last seconds of a rest with the wheel locked, from a slow start.
fn rocking(c_low: f64) -> f64 {
    let mut v = vehicle(VehicleParams { v0: 0.5, c_low, ..VehicleParams::default() });
    v.set_omega_w(0.0).unwrap();
    max_or_nan(run(&mut v, 1e-3, 10_000).iter().filter(|o| o.time > 8.0).map(|o| o.v.abs()))
}

#[test]
fn low_speed_damping_stops_the_rocking_and_is_off_by_default() {
    // The transient-slip equation has no damping at v = 0: the vehicle rocks on its tire.
    let undamped = rocking(0.0);
    assert!(undamped > 1e-3, "rocks at {undamped} m/s");
    assert_eq!(VehicleParams::default().c_low, 0.0);
    let damped = rocking(1000.0);
    assert!(damped < 1e-6 * undamped.max(1.0), "damped: {damped} m/s");
}

#[test]
fn outputs_do_not_depend_on_how_the_way_is_sliced() {
    // The same input history (changes at 0.1 s steps), read on two grids: the coarse grid's
    // points are on the fine one and the outputs there are bit for bit the same.
    let p = VehicleParams::default();
    let omega_at = |t: f64| p.v0 / p.r_w * (1.0 - 0.02 * (t * 10.0).floor());
    let drive = |dt: f64, n: usize| {
        let mut v = vehicle(p.clone());
        let mut outs = Vec::new();
        for k in 1..=n {
            let t = k as f64 * dt;
            let t_prev = (k - 1) as f64 * dt;
            v.set_omega_w(omega_at(t_prev)).unwrap();
            v.advance_to(t).unwrap();
            outs.push(v.outputs());
        }
        outs
    };
    // Inputs change only at multiples of 0.1 s on both grids (set_omega_w of an unchanged value
    // does nothing).
    let coarse = drive(0.1, 10);
    let fine = drive(0.1 / 64.0, 640);
    for (k, c) in coarse.iter().enumerate() {
        assert_eq!(*c, fine[64 * k + 63], "at {} s", c.time);
    }
}

#[test]
fn bad_calls_are_errors() {
    let mut v = vehicle(VehicleParams::default());
    assert!(matches!(v.set_omega_w(f64::NAN), Err(SimError::Input(_))));
    v.advance_to(1.0).unwrap();
    assert!(matches!(v.advance_to(0.5), Err(SimError::BackInTime { .. })));
    assert!(matches!(v.advance_to(f64::INFINITY), Err(SimError::NonFiniteTime(_))));
    let p = VehicleParams { sigma: -1.0, ..VehicleParams::default() };
    assert!(matches!(QuarterVehicle::new(p, SolverOptions::default()), Err(SimError::Param(e)) if e.name == "sigma"));
    let options = SolverOptions { rtol: f64::NAN, ..SolverOptions::default() };
    assert!(QuarterVehicle::new(VehicleParams::default(), options).is_err());
}
