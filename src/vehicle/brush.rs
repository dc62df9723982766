//! The second quarter vehicle (docs/model.md §8): a lighter car on a brush tire, so that a
//! coupling measured with the corner does not hinge on one partner. Another tire curve, another
//! port stiffness (r_w²·C_x/σ ≈ 6.7e3 N·m/rad against ≈ 9.7e3), another mass and radius.
//!
//! ```text
//!     θ  = C_x·|κ| / (3·μ·Fz)
//!     Fx = sign(κ)·μ·Fz·(1 − (1 − θ)³)   θ < 1 (the brush model's adhesion range)
//!        = sign(κ)·μ·Fz                  θ ≥ 1 (full sliding)
//! ```
//! Its slope at κ = 0 is C_x, and at full sliding both the first and second derivative are 0:
//! smooth enough for the integrator. The transient slip, the mass and the low-speed damping are
//! the quarter vehicle's ([`super::VehicleModel`]).

use crate::model::params::{field, row, Access, FitRange, FromPaper, ParamKind, ParamSpec, Validity};
use crate::model::Params;

use super::{CommonParams, VehicleSpec};

/// The quarter vehicle with a brush tire.
#[derive(Clone, Debug, PartialEq)]
pub struct BrushVehicleParams {
    /// Rolling radius r_w [m].
    pub r_w: f64,
    /// Vehicle mass carried by the wheel m [kg] (Fz = m·g).
    pub m: f64,
    /// Longitudinal slip stiffness C_x = dFx/dκ at κ = 0 [N].
    pub c_x: f64,
    /// Friction coefficient μ of the tread on the road.
    pub mu: f64,
    /// Relaxation length σ [m].
    pub sigma: f64,
    /// Gravity g [m/s²].
    pub g: f64,
    /// Start speed v0 [m/s].
    pub v0: f64,
    /// Low-speed damping at v = 0 [N·s/m]; 0 turns it off (the default).
    pub c_low: f64,
    /// Speed below which the low-speed damping fades in [m/s].
    pub v_low: f64,
}

const HALF_TO_TWICE: Option<FitRange> = Some(FitRange::Relative(0.5, 2.0));

/// Every parameter of [`BrushVehicleParams`], one row each (as the Magic-Formula vehicle's
/// `VEHICLE_PARAMETERS`); the defaults are [`BrushVehicleParams::default`]'s.
#[rustfmt::skip]
pub const BRUSH_VEHICLE_PARAMETERS: [ParamSpec<BrushVehicleParams>; 9] = {
    use FromPaper::Computed;
    [
        row!("r_w", "m", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(r_w), "rolling radius"),
        row!("m", "kg", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(m), "vehicle mass carried by the wheel (Fz = m*g)"),
        row!("C_x", "N", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(c_x), "longitudinal slip stiffness dFx/dkappa at kappa = 0"),
        row!("mu", "", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(mu), "friction coefficient of the tread on the road"),
        row!("sigma", "m", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(sigma), "relaxation length of the transient slip"),
        row!("g", "m/s2", Continuous, POSITIVE, None, Computed, field!(g), "gravity"),
        row!("v0", "m/s", Continuous, ANY, HALF_TO_TWICE, Computed, field!(v0), "start speed; the default rolls freely at the corner's Omega0"),
        row!("c_low", "N.s/m", Continuous, NON_NEGATIVE, None, Computed, field!(c_low), "low-speed damping on the slip velocity at rest; 0 turns it off (the default)"),
        row!("v_low", "m/s", Continuous, POSITIVE, None, Computed, field!(v_low), "speed below which the low-speed damping fades in"),
    ]
};

impl Default for BrushVehicleParams {
    /// A 140 kg corner on a 0.32 m wheel, C_x = 12·Fz, μ = 0.9, σ = 0.25 m, rolling freely at
    /// the paper's start speed.
    fn default() -> Self {
        let (r_w, m, g) = (0.32, 140.0, 9.81);
        BrushVehicleParams {
            r_w,
            m,
            c_x: 12.0 * m * g,
            mu: 0.9,
            sigma: 0.25,
            g,
            v0: r_w * Params::paper().omega0,
            c_low: 0.0,
            v_low: 1.0,
        }
    }
}

impl VehicleSpec for BrushVehicleParams {
    const STATE_MAGIC: &'static [u8; 8] = b"BRUSHVEH";
    const PARAMETERS: &'static [ParamSpec<Self>] = &BRUSH_VEHICLE_PARAMETERS;

    fn common(&self) -> CommonParams {
        let BrushVehicleParams { r_w, m, sigma, v0, c_low, v_low, .. } = *self;
        CommonParams { r_w, m, sigma, v0, c_low, v_low }
    }
    fn tire_force(&self, kappa: f64) -> f64 {
        let limit = self.mu * self.m * self.g;
        let theta = self.c_x * kappa.abs() / (3.0 * limit);
        let magnitude = if theta < 1.0 { limit * (1.0 - (1.0 - theta).powi(3)) } else { limit };
        magnitude.copysign(kappa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_brush_curve_has_slope_c_x_and_saturates_smoothly() {
        let p = BrushVehicleParams::default();
        let eps = 1e-7;
        assert!(((p.tire_force(eps) - p.tire_force(-eps)) / (2.0 * eps) / p.c_x - 1.0).abs() < 1e-6);
        let limit = p.mu * p.m * p.g;
        let sliding = 3.0 * limit / p.c_x;
        assert!((p.tire_force(sliding * (1.0 - 1e-9)) - limit).abs() < 1e-9 * limit);
        assert_eq!(p.tire_force(2.0 * sliding), limit);
        assert_eq!(p.tire_force(-2.0 * sliding), -limit);
        assert_eq!(p.tire_force(0.0), 0.0);
    }

    #[test]
    fn names_round_trip_and_bad_values_are_refused() {
        let mut p = BrushVehicleParams::default();
        for name in BrushVehicleParams::names() {
            let v = p.get(name).unwrap();
            p.set(name, v).unwrap();
        }
        assert_eq!(p, BrushVehicleParams::default());
        assert_eq!(p.set("mu", 0.0).unwrap_err().name, "mu");
        assert!(p.set("B", 1.0).is_err(), "a brush tire has no Magic Formula factors");
        assert!(p.set("c_low", -1.0).is_err());
    }

    #[test]
    fn a_brush_vehicle_state_restores_as_one_and_not_as_the_other_vehicle() {
        use crate::sim::{SimError, SolverOptions, StateError};
        use crate::vehicle::{BrushVehicle, QuarterVehicle};
        let mut vehicle = BrushVehicle::new(BrushVehicleParams::default(), SolverOptions::default()).unwrap();
        vehicle.set_omega_w(100.0).unwrap();
        vehicle.advance_to(0.05).unwrap();
        // Braking: the slip and the force are negative, the road's torque on the wheel positive.
        let out = vehicle.outputs();
        assert!(out.kappa < 0.0 && out.fx < 0.0 && out.t_wheel > 0.0, "{out:?}");
        let bytes = vehicle.save_state();
        let mut restored = BrushVehicle::restore_state(&bytes).unwrap();
        for v in [&mut vehicle, &mut restored] {
            v.set_omega_w(99.0).unwrap();
            v.advance_to(0.2).unwrap();
        }
        assert_eq!(vehicle.outputs(), restored.outputs());
        assert_eq!(QuarterVehicle::restore_state(&bytes).unwrap_err(), SimError::BadState(StateError::NotAState));
    }
}
