//! The quarter vehicle's parameters under the names of docs/model.md §8 (and of its FMU).

use crate::model::params::NamedSlots;
use crate::model::{ParamError, ParamProblem, Params};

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

const NAMES: [&str; 10] = ["r_w", "m", "B", "C", "D", "sigma", "g", "v0", "c_low", "v_low"];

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

    /// Every name accepted by [`VehicleParams::set`] and [`VehicleParams::get`].
    pub fn names() -> &'static [&'static str] {
        &NAMES
    }

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "r_w" => &mut self.r_w,
            "m" => &mut self.m,
            "B" => &mut self.b,
            "C" => &mut self.c,
            "D" => &mut self.d,
            "sigma" => &mut self.sigma,
            "g" => &mut self.g,
            "v0" => &mut self.v0,
            "c_low" => &mut self.c_low,
            "v_low" => &mut self.v_low,
            _ => return None,
        })
    }

    pub fn get(&self, name: &str) -> Option<f64> {
        self.clone().slot(name).map(|v| *v)
    }

    /// Sets one named parameter; a rejected value leaves the parameters as they were.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.set_checked(name, value)
    }
}

impl NamedSlots for VehicleParams {
    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        VehicleParams::slot(self, name)
    }

    fn validate_one(&self, name: &str) -> Result<(), ParamError> {
        check_vehicle_value(name, self.get(name))
    }
}

impl VehicleParams {
    /// Checks every parameter; the first bad one is named.
    pub fn validate(&self) -> Result<(), ParamError> {
        NAMES.iter().try_for_each(|name| self.validate_one(name))
    }

    /// Fz = m·g [N].
    pub fn normal_force(&self) -> f64 {
        self.m * self.g
    }
}

impl VehicleSpec for VehicleParams {
    const STATE_MAGIC: &'static [u8; 8] = b"QVEHICLE";

    fn names() -> &'static [&'static str] {
        &NAMES
    }
    fn get(&self, name: &str) -> Option<f64> {
        VehicleParams::get(self, name)
    }
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        VehicleParams::set(self, name, value)
    }
    fn validate(&self) -> Result<(), ParamError> {
        VehicleParams::validate(self)
    }
    fn common(&self) -> CommonParams {
        let VehicleParams { r_w, m, sigma, v0, c_low, v_low, .. } = *self;
        CommonParams { r_w, m, sigma, v0, c_low, v_low }
    }
    /// The Magic Formula Fz·D·sin(C·atan(B·κ)).
    fn tire_force(&self, kappa: f64) -> f64 {
        self.normal_force() * self.d * (self.c * (self.b * kappa).atan()).sin()
    }
}

/// A vehicle parameter's value (`None`: no such name): finite, c_low ≥ 0, v0 of any sign, every
/// other one positive (a zero radius, mass, stiffness, σ or fade speed is no vehicle).
pub(super) fn check_vehicle_value(name: &str, value: Option<f64>) -> Result<(), ParamError> {
    let v = value.ok_or_else(|| ParamError::new(name, ParamProblem::UnknownName))?;
    let problem = if !v.is_finite() {
        Some(ParamProblem::NotFinite(v))
    } else if name == "c_low" && v < 0.0 {
        Some(ParamProblem::Negative(v))
    } else if !["v0", "c_low"].contains(&name) && v <= 0.0 {
        Some(ParamProblem::NotPositive(v))
    } else {
        None
    };
    problem.map_or(Ok(()), |problem| Err(ParamError::new(name, problem)))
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
