//! The corner's side of a vehicle co-simulation (docs/model.md §8): the parameter `coupling`,
//! the flange speed `omega2_pred` it sends, and T_ext's derivatives a master may send
//! (fmi2SetRealInputDerivatives). The prediction itself is the library's
//! (`brake_corner::vehicle::predictive`).
//!
//! - `coupling` = 0 (default): today's corner; `omega2_pred` is ω2.
//! - `coupling` = 1: T_ext is held over a step at the mean of its quadratic extrapolation from
//!   the last three values received (`input_extrapolation` then acts on p_r only), and
//!   `omega2_pred` is the mean of ω2 predicted over the coming step with the last step's angle
//!   residual: for a master that steps every FMU at once and a partner that holds its input.
//! - T_ext's derivatives (orders 1, 2) from fmi2SetRealInputDerivatives hold until the next
//!   fmi2DoStep, which then holds T_ext at the mean of their Taylor polynomial over the step:
//!   they override both `input_extrapolation` and `coupling`'s extrapolation for that step. An
//!   fmi2SetReal of T_ext clears them.

use brake_corner::sim::Simulation;
use brake_corner::vehicle::predictive::{PredictiveFlange, NUMBERS as FLANGE_NUMBERS};
use fmi_export::model::Rejection;

/// The parameter `coupling`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coupling {
    /// The corner as it always was.
    #[default]
    Off,
    /// The predictive flange (docs/model.md §8).
    Predictive,
}

impl Coupling {
    /// The parameter's value as an FMU sets it (an Integer widened to f64).
    pub fn from_number(value: f64) -> Result<Coupling, Rejection> {
        match value {
            0.0 => Ok(Coupling::Off),
            1.0 => Ok(Coupling::Predictive),
            _ => Err(format!("coupling = {value}: 0 (off) or 1 (the predictive flange)")),
        }
    }

    pub fn code(self) -> f64 {
        match self {
            Coupling::Off => 0.0,
            Coupling::Predictive => 1.0,
        }
    }
}

/// What the corner's side of the coupling keeps between steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerSide {
    pub coupling: Coupling,
    flange: PredictiveFlange,
    /// dT_ext/dt and d²T_ext/dt² for the next step, as a master set them (0 where it set one
    /// order only).
    torque_derivatives: Option<[f64; 2]>,
    /// `omega2_pred` since the last step (None: before the first, then it is ω2).
    flange_speed: Option<f64>,
}

/// How many numbers [`CornerSide::to_numbers`] gives.
pub const NUMBERS: usize = 1 + FLANGE_NUMBERS + 3 + 2;

impl CornerSide {
    pub fn new(coupling: Coupling) -> CornerSide {
        CornerSide { coupling, ..CornerSide::default() }
    }

    /// fmi2SetReal of T_ext: the derivatives set before are of another value.
    pub fn torque_set(&mut self) {
        self.torque_derivatives = None;
    }

    /// fmi2SetRealInputDerivatives of T_ext, order 1 or 2.
    pub fn set_torque_derivative(&mut self, order: u32, value: f64) -> Result<(), Rejection> {
        let slot = match order {
            1 | 2 => order as usize - 1,
            _ => return Err(format!("T_ext's derivatives of order 1 and 2 are taken, not {order}")),
        };
        self.torque_derivatives.get_or_insert([0.0; 2])[slot] = value;
        Ok(())
    }

    /// Whether the next step's held T_ext may differ from the value set (so it must be passed).
    pub fn moves_torque(&self) -> bool {
        self.coupling == Coupling::Predictive || self.torque_derivatives.is_some()
    }

    /// The T_ext to hold over [now, now + h]: `torque` as set, `extrapolated` as
    /// `input_extrapolation` made it; the derivatives are used up.
    pub fn held_torque(&mut self, now: f64, h: f64, torque: f64, extrapolated: f64) -> f64 {
        let derivatives = self.torque_derivatives.take();
        match (self.coupling, derivatives) {
            (Coupling::Predictive, _) => self.flange.held_torque(now, h, torque, derivatives),
            (Coupling::Off, Some([rate, second])) => torque + 0.5 * h * rate + h * h / 6.0 * second,
            (Coupling::Off, None) => extrapolated,
        }
    }

    /// After a step of size `h`: the flange speed for the coming one.
    pub fn after_step(&mut self, sim: &Simulation, h: f64) {
        if self.coupling == Coupling::Predictive {
            self.flange_speed = Some(self.flange.flange_speed(sim, h));
        }
    }

    /// `omega2_pred` now.
    pub fn flange_speed(&self, sim: &Simulation) -> f64 {
        self.flange_speed.unwrap_or_else(|| sim.outputs().omega2)
    }

    /// As numbers, for an FMU state: [coupling, flange…, derivatives (present, d1, d2),
    /// flange speed (present, value)].
    pub fn to_numbers(&self) -> [f64; NUMBERS] {
        let mut numbers = [0.0; NUMBERS];
        numbers[0] = self.coupling.code();
        numbers[1..1 + FLANGE_NUMBERS].copy_from_slice(&self.flange.to_numbers());
        let rest = &mut numbers[1 + FLANGE_NUMBERS..];
        if let Some([d1, d2]) = self.torque_derivatives {
            rest[..3].copy_from_slice(&[1.0, d1, d2]);
        }
        if let Some(speed) = self.flange_speed {
            rest[3..].copy_from_slice(&[1.0, speed]);
        }
        numbers
    }

    pub fn from_numbers(numbers: &[f64]) -> Result<CornerSide, Rejection> {
        let corrupt = || "corrupt coupling state".to_string();
        let numbers: &[f64; NUMBERS] = numbers.try_into().map_err(|_| corrupt())?;
        let flange = PredictiveFlange::from_numbers(&numbers[1..1 + FLANGE_NUMBERS]).ok_or_else(corrupt)?;
        let rest = &numbers[1 + FLANGE_NUMBERS..];
        let present = |flag: f64| match flag {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(corrupt()),
        };
        if !rest.iter().all(|v| v.is_finite()) {
            return Err(corrupt());
        }
        Ok(CornerSide {
            coupling: Coupling::from_number(numbers[0])?,
            flange,
            torque_derivatives: present(rest[0])?.then_some([rest[1], rest[2]]),
            flange_speed: present(rest[3])?.then_some(rest[4]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_hold_one_step_and_override_the_extrapolation() {
        let mut side = CornerSide::new(Coupling::Off);
        assert!(!side.moves_torque());
        assert_eq!(side.held_torque(0.0, 0.1, 5.0, 6.0), 6.0, "input_extrapolation's value");
        side.set_torque_derivative(1, 10.0).unwrap();
        side.set_torque_derivative(2, 60.0).unwrap();
        assert!(side.moves_torque());
        assert_eq!(CornerSide::from_numbers(&side.to_numbers()), Ok(side));
        // The Taylor polynomial's mean over the step: 5 + ½·0.1·10 + 0.01/6·60.
        assert!((side.held_torque(0.1, 0.1, 5.0, 6.0) - 5.6).abs() < 1e-12);
        assert_eq!(side.held_torque(0.2, 0.1, 5.0, 6.0), 6.0, "used up by the step");
        side.set_torque_derivative(1, 10.0).unwrap();
        side.torque_set();
        assert_eq!(side.held_torque(0.3, 0.1, 5.0, 6.0), 6.0, "cleared by a new value");
        assert!(side.set_torque_derivative(3, 1.0).is_err());
        assert!(Coupling::from_number(2.0).is_err() && Coupling::from_number(0.5).is_err());
        assert!(CornerSide::from_numbers(&[0.0; NUMBERS - 1]).is_err());
    }
}
