//! The quarter vehicle's parameters under the names of docs/model.md §8 (and of its FMU).

use crate::model::params::{field, row, Access, FromPaper, ParamKind, ParamSpec, Validity};
use crate::model::{ParamError, Params};

use super::{CommonParams, VehicleSpec};

/// Inertia of the wheel and hub [kg·m²]: the corner's I2 in the coupled run (docs/model.md §8).
pub const WHEEL_INERTIA: f64 = 1.0;

/// The quarter vehicle: a mass on a wheel with a Magic-Formula tire with transient slip.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// Rolling radius r_w [m].
    pub r_w: f64,
    /// Vehicle mass carried by the wheel m [kg] (Fz = m·g).
    pub m: f64,
    /// Magic Formula stiffness, shape and peak factors B, C, D.
    pub b: f64,
    pub c: f64,
    pub d: f64,
    /// Relaxation length σ [m].
    pub sigma: f64,
    /// Gravity g [m/s²].
    pub g: f64,
    /// Start speed v0 [m/s] (the slip starts at κ0 = 0, the distance at 0).
    pub v0: f64,
    /// Low-speed damping at v = 0 [N·s/m]; 0 turns it off (the default).
    pub c_low: f64,
    /// Speed below which the low-speed damping fades in [m/s].
    pub v_low: f64,
}

const HALF_TO_TWICE: Option<crate::model::params::FitRange> = Some(crate::model::params::FitRange::Relative(0.5, 2.0));

/// Every parameter of [`VehicleParams`], one row each (as [`crate::model::params::PARAMETERS`]
/// for the corner); the defaults are [`VehicleParams::for_corner`]'s.
#[rustfmt::skip]
pub const VEHICLE_PARAMETERS: [ParamSpec<VehicleParams>; 10] = {
    use FromPaper::Computed;
    [
        row!("r_w", "m", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(r_w), "rolling radius"),
        row!("m", "kg", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(m), "vehicle mass carried by the wheel (Fz = m*g); the default makes I_w + m*r_w^2 the rig's flywheel"),
        row!("B", "", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(b), "Magic Formula stiffness factor"),
        row!("C", "", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(c), "Magic Formula shape factor"),
        // D may be any positive peak factor; a zero radius, mass, σ or fade speed is no vehicle.
        row!("D", "", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(d), "Magic Formula peak factor (peak friction coefficient)"),
        row!("sigma", "m", Continuous, POSITIVE, HALF_TO_TWICE, Computed, field!(sigma), "relaxation length of the transient slip"),
        row!("g", "m/s2", Continuous, POSITIVE, None, Computed, field!(g), "gravity"),
        row!("v0", "m/s", Continuous, ANY, HALF_TO_TWICE, Computed, field!(v0), "start speed (the slip starts at 0, the distance at 0); the default rolls freely at the corner's Omega0"),
        row!("c_low", "N.s/m", Continuous, NON_NEGATIVE, None, Computed, field!(c_low), "low-speed damping on the slip velocity at rest, fading out to 0 at v_low; 0 turns it off (the default)"),
        row!("v_low", "m/s", Continuous, POSITIVE, None, Computed, field!(v_low), "speed below which the low-speed damping fades in"),
    ]
};

impl Default for VehicleParams {
    /// docs/model.md §8: the vehicle that makes up the rig's flywheel with a 1 kg·m² wheel.
    fn default() -> Self {
        VehicleParams::for_corner(&Params::paper(), WHEEL_INERTIA)
    }
}

impl VehicleParams {
    /// The vehicle whose mass, with a wheel of inertia `i_w`, adds up to the rig's flywheel of
    /// `rig` (I_w + m·r_w² = I2), rolling freely at the rig's start speed (v0 = r_w·Ω0).
    pub fn for_corner(rig: &Params, i_w: f64) -> VehicleParams {
        let r_w = 0.30;
        VehicleParams {
            r_w,
            m: (rig.derived().i2 - i_w) / (r_w * r_w),
            b: 10.0,
            c: 1.9,
            d: 1.0,
            sigma: 0.3,
            g: 9.81,
            v0: r_w * rig.omega0,
            c_low: 0.0,
            v_low: 1.0,
        }
    }

    /// Fz = m·g [N].
    pub fn normal_force(&self) -> f64 {
        self.m * self.g
    }
}

impl VehicleSpec for VehicleParams {
    const STATE_MAGIC: &'static [u8; 8] = b"QVEHICLE";
    const PARAMETERS: &'static [ParamSpec<Self>] = &VEHICLE_PARAMETERS;

    fn common(&self) -> CommonParams {
        let VehicleParams { r_w, m, sigma, v0, c_low, v_low, .. } = *self;
        CommonParams { r_w, m, sigma, v0, c_low, v_low }
    }
    /// The Magic Formula Fz·D·sin(C·atan(B·κ)).
    fn tire_force(&self, kappa: f64) -> f64 {
        self.normal_force() * self.d * (self.c * (self.b * kappa).atan()).sin()
    }
}

/// The corner's parameters with its flywheel made the wheel: inertia_ratio = I_w/I1, the rest
/// (Td included) as in `rig` (docs/model.md §8).
pub fn corner_as_wheel(rig: &Params, i_w: f64) -> Result<Params, ParamError> {
    let mut corner = rig.clone();
    corner.set("inertia_ratio", i_w / rig.derived().i1)?;
    Ok(corner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_section_8s() {
        let p = VehicleParams::default();
        assert!((p.m - 172.6).abs() < 0.05, "m = {}", p.m);
        let rig = Params::paper();
        assert!((p.v0 - 0.3 * rig.omega0).abs() < 1e-12);
        let corner = corner_as_wheel(&rig, WHEEL_INERTIA).unwrap();
        assert!((corner.inertia_ratio - 6.0485).abs() < 5e-4);
        assert!((corner.derived().i2 - WHEEL_INERTIA).abs() < 1e-12);
        assert_eq!(corner.td, rig.td);
        assert_eq!(p.c_low, 0.0, "low-speed damping is off by default");
    }

    #[test]
    fn set_get_round_trip_and_bad_values() {
        let mut p = VehicleParams::default();
        for name in VehicleParams::names() {
            let v = p.get(name).unwrap();
            p.set(name, v).unwrap();
        }
        assert_eq!(p, VehicleParams::default());
        assert_eq!(p.set("m", -1.0).unwrap_err().name, "m");
        assert!(p.set("sigma", 0.0).is_err());
        assert!(p.set("c_low", -1.0).is_err());
        assert!(p.set("v0", f64::NAN).is_err());
        assert!(p.set("I_w", 1.0).is_err(), "the wheel's inertia lives in the corner");
        p.set("v0", -3.0).unwrap(); // reversing is allowed
        assert_eq!(p.m, VehicleParams::default().m);
    }
}
