//! Physics only: the brake corner's equations of motion (docs/model.md §2, §3), its discrete modes
//! (clearance contact, stick/slip of rotor and flywheel) and the event functions that end them.
//! Nothing here knows of FMI, files or terminals.

pub mod clearance;
pub mod distortion;
pub mod modes;
pub mod params;

pub use params::{
    params_and_inputs, rad_s_to_rpm, rpm_to_rad_s, Bound, ClearanceModel, Derived, InputSlot, ParamError, ParamId,
    ParamKind, ParamProblem, ParamSpec, Params, SettingError, Settings, Validity, N_ORDERS, PARAMETERS,
};

use distortion::{Distortion, Harmonics};
use nalgebra::Vector4;

/// The integrated state [θ1, δ, ω1, ω2]; δ = θ1 − θ2 is integrated itself (docs/model.md §2).
pub type State = Vector4<f64>;
pub const THETA1: usize = 0;
pub const DELTA: usize = 1;
pub const OMEGA1: usize = 2;
pub const OMEGA2: usize = 3;

/// The inputs a co-simulation drives (held constant between changes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// Actuation pressure p_r [Pa].
    pub p_r: f64,
    /// External torque on the flywheel [N·m] (positive drives it forward).
    pub t_ext: f64,
}

/// An input a co-simulation may not drive.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InputError {
    #[error("{name} = {value} is not a finite number")]
    NotFinite { name: &'static str, value: f64 },
    #[error("p_r = {0} Pa is negative")]
    NegativePressure(f64),
}

/// Callers that still report in strings (the CLI, the FMU's log) keep using `?`.
impl From<InputError> for String {
    fn from(e: InputError) -> String {
        e.to_string()
    }
}

impl Inputs {
    /// Finite values and a pressure that does not pull; the error names the input.
    pub fn validate(&self) -> Result<(), InputError> {
        for (name, value) in [("p_r", self.p_r), ("T_ext", self.t_ext)] {
            if !value.is_finite() {
                return Err(InputError::NotFinite { name, value });
            }
        }
        if self.p_r < 0.0 {
            return Err(InputError::NegativePressure(self.p_r));
        }
        Ok(())
    }
}

/// How one body moves: sliding forward, sliding backward, or held at rest by friction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    Forward,
    Backward,
    Stuck,
}

impl Motion {
    /// +1 / −1 for sliding, 0 when stuck.
    pub fn sign(self) -> f64 {
        match self {
            Motion::Forward => 1.0,
            Motion::Backward => -1.0,
            Motion::Stuck => 0.0,
        }
    }
    pub fn code(self) -> i8 {
        self.sign() as i8
    }
    pub fn from_code(code: i64) -> Option<Motion> {
        match code {
            1 => Some(Motion::Forward),
            -1 => Some(Motion::Backward),
            0 => Some(Motion::Stuck),
            _ => None,
        }
    }
}

/// The discrete state: contact side and how each body moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mode {
    /// −1: δ < −b (I2 drives I1, normal braking), 0: free flight, +1: δ > b.
    pub contact: i8,
    pub rotor: Motion,
    pub flywheel: Motion,
}

/// What an event function guards. Every event function must stay ≥ 0 in its mode; the mode
/// ends where it goes strictly negative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Free flight ends on the −b side (δ + b < 0).
    EnterNegativeContact,
    /// Free flight ends on the +b side (b − δ < 0).
    EnterPositiveContact,
    /// Contact ends: δ re-enters the clearance.
    LeaveContact,
    /// A sliding rotor's speed reaches zero.
    RotorStops,
    /// A stuck rotor's holding torque is exceeded (forward if `true`).
    RotorBreaksAway(bool),
    FlywheelStops,
    FlywheelBreaksAway(bool),
}

impl EventKind {
    pub fn is_contact_switch(self) -> bool {
        matches!(self, EventKind::EnterNegativeContact | EventKind::EnterPositiveContact | EventKind::LeaveContact)
    }
}

/// An event function, with its affine form `coef·y + offset` where it is affine in the state
/// (then the event locator can bound it exactly on the dense output polynomial).
#[derive(Clone, Copy, Debug)]
pub struct EventFn {
    pub kind: EventKind,
    pub affine: Option<(State, f64)>,
}

/// The set of event functions active in one mode (at most six).
#[derive(Clone, Copy, Debug)]
pub struct EventSet {
    pub len: usize,
    pub fns: [EventFn; 6],
}

impl EventSet {
    fn push(&mut self, f: EventFn) {
        self.fns[self.len] = f;
        self.len += 1;
    }
    pub fn as_slice(&self) -> &[EventFn] {
        &self.fns[..self.len]
    }
}

/// x [m] and dx/dθ [m/rad] of both pad sides at one rotor angle.
#[derive(Clone, Copy, Debug)]
struct PadDistortions {
    finger: (f64, f64),
    piston: (f64, f64),
}

/// Torques and pad quantities at one state, for outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observables {
    /// Shaft torque T = −(K12·h + C12·g·δ̇) [N·m], positive while braking.
    pub shaft_torque: f64,
    /// Friction torque on the rotor [N·m], positive opposing forward motion (the holding
    /// torque while stuck).
    pub friction_torque: f64,
    /// Combined distortion at the pads xf + xp [m].
    pub distortion: f64,
    /// Equivalent pad pressure (pr·A + kp·x + cp·ẋ)/A with x the combined distortion [Pa].
    pub pad_pressure: f64,
}

/// The brake corner's equations, built once from the parameters.
#[derive(Clone, Debug)]
pub struct Model {
    pub params: Params,
    pub derived: Derived,
    finger: Distortion,
    piston: Distortion,
    /// μ·R, the friction lever on every pad force.
    mu_r: f64,
    /// 1/I1 and 1/I2: the right-hand side multiplies instead of dividing.
    inv_i1: f64,
    inv_i2: f64,
}

impl Model {
    pub fn new(params: Params) -> Result<Model, ParamError> {
        params.validate()?;
        let derived = params.derived();
        Ok(Model {
            finger: Distortion::new(&params.x, &params.phi),
            piston: Distortion::new(&params.xp, &params.phip),
            mu_r: params.mu * params.r_eff,
            inv_i1: 1.0 / derived.i1,
            inv_i2: 1.0 / derived.i2,
            derived,
            params,
        })
    }

    /// Contact side of a twist δ: −1, 0 or +1 (docs/model.md §9).
    pub fn contact_of(&self, delta: f64) -> i8 {
        clearance::contact_side(delta, self.params.b)
    }

    /// The torque the shaft passes from rotor to flywheel, C12·g·δ̇ + K12·h (the rotor feels
    /// its negative).
    #[inline]
    fn shaft_torque_on_flywheel(&self, contact: i8, delta: f64, delta_rate: f64) -> f64 {
        let (g, h) = match self.params.clearance {
            ClearanceModel::Exact => clearance::exact_gh(contact, delta, self.params.b),
            ClearanceModel::Tanh => clearance::tanh_gh(delta, self.params.b, self.params.s),
            ClearanceModel::None => (1.0, delta),
        };
        self.derived.c12 * g * delta_rate + self.derived.k12 * h
    }

    /// Distortion x and slope dx/dθ of the finger and the piston side at θ1: the harmonics of
    /// θ1 once for both series.
    #[inline]
    fn pad_distortions(&self, theta1: f64) -> PadDistortions {
        if self.finger.is_empty() && self.piston.is_empty() {
            return PadDistortions { finger: (0.0, 0.0), piston: (0.0, 0.0) };
        }
        let harmonics = Harmonics::of(theta1);
        PadDistortions {
            finger: self.finger.from_harmonics(&harmonics),
            piston: self.piston.from_harmonics(&harmonics),
        }
    }

    /// Sum of both pads' normal forces, each clipped at zero (a pad never pulls). With the
    /// brake released (p_r = 0) the pads are retracted and touch nothing: no force at all.
    #[inline]
    fn pad_normal_force(&self, inputs: &Inputs, theta1: f64, omega1: f64) -> f64 {
        if inputs.p_r <= 0.0 {
            return 0.0;
        }
        self.pad_force_with(inputs, &self.pad_distortions(theta1), omega1)
    }

    /// [`Model::pad_normal_force`] with the distortions at θ1 already known.
    #[inline]
    fn pad_force_with(&self, inputs: &Inputs, distortions: &PadDistortions, omega1: f64) -> f64 {
        if inputs.p_r <= 0.0 {
            return 0.0;
        }
        let base = inputs.p_r * self.derived.area;
        let PadDistortions { finger: (xf, dxf), piston: (xq, dxq) } = *distortions;
        let finger = base + self.derived.kp * xf + self.derived.cp * omega1 * dxf;
        let piston = base + self.derived.kp * xq + self.derived.cp * omega1 * dxq;
        finger.max(0.0) + piston.max(0.0)
    }

    /// The friction torque the pads can hold the rotor with at rest.
    pub fn holding_torque(&self, inputs: &Inputs, theta1: f64) -> f64 {
        self.mu_r * self.pad_normal_force(inputs, theta1, 0.0)
    }

    /// dy/dt in a mode (docs/model.md §2 Eqs 2, 3 with the co-simulation extras of §3).
    #[inline]
    pub fn rhs(&self, mode: &Mode, inputs: &Inputs, y: &State) -> State {
        let (omega1, omega2) = (y[OMEGA1], y[OMEGA2]);
        let shaft = self.shaft_torque_on_flywheel(mode.contact, y[DELTA], omega1 - omega2);
        let rotor_accel = match mode.rotor {
            Motion::Stuck => 0.0,
            slide => {
                let friction = slide.sign() * self.mu_r * self.pad_normal_force(inputs, y[THETA1], omega1);
                (-shaft - friction) * self.inv_i1
            }
        };
        let flywheel_accel = match mode.flywheel {
            Motion::Stuck => 0.0,
            slide => (shaft + inputs.t_ext - slide.sign() * self.params.td) * self.inv_i2,
        };
        State::new(omega1, omega1 - omega2, rotor_accel, flywheel_accel)
    }

    pub fn observables(&self, mode: &Mode, inputs: &Inputs, y: &State) -> Observables {
        let omega1 = y[OMEGA1];
        let shaft_torque = self.shaft_torque(mode, y);
        let distortions = self.pad_distortions(y[THETA1]);
        let friction_torque = match mode.rotor {
            // At rest the friction carries whatever the shaft applies.
            Motion::Stuck => shaft_torque,
            slide => slide.sign() * self.mu_r * self.pad_force_with(inputs, &distortions, omega1),
        };
        let PadDistortions { finger: (xf, dxf), piston: (xq, dxq) } = distortions;
        let distortion = xf + xq;
        let rate = omega1 * (dxf + dxq);
        let area = self.derived.area;
        Observables {
            shaft_torque,
            friction_torque,
            distortion,
            pad_pressure: (inputs.p_r * area + self.derived.kp * distortion + self.derived.cp * rate) / area,
        }
    }

    /// The shaft torque [N·m] (positive while braking) in `mode` at `y`: `Observables::shaft_torque`
    /// alone, without the pads' series.
    pub fn shaft_torque(&self, mode: &Mode, y: &State) -> f64 {
        -self.shaft_torque_on_flywheel(mode.contact, y[DELTA], y[OMEGA1] - y[OMEGA2])
    }

    /// Affine form of the shaft torque on the flywheel in a contact mode, where it is affine
    /// (exact switching and no clearance); `None` for tanh smoothing.
    fn shaft_torque_affine(&self, contact: i8) -> Option<(State, f64)> {
        let (k12, c12, b) = (self.derived.k12, self.derived.c12, self.params.b);
        let (g, offset) = match self.params.clearance {
            ClearanceModel::Tanh => return None,
            ClearanceModel::None => (1.0, 0.0),
            ClearanceModel::Exact => match contact {
                -1 => (1.0, k12 * b),
                1 => (1.0, -k12 * b),
                _ => (0.0, 0.0),
            },
        };
        let k_delta = if g == 0.0 { 0.0 } else { k12 };
        Some((State::new(0.0, k_delta, c12 * g, -c12 * g), offset))
    }

    /// The event functions that can end `mode` (each ≥ 0 while the mode holds).
    pub fn event_set(&self, mode: &Mode, inputs: &Inputs, y: &State) -> EventSet {
        let none = EventFn { kind: EventKind::RotorStops, affine: None };
        let mut set = EventSet { len: 0, fns: [none; 6] };
        let b = self.params.b;
        let affine = |kind, coef: State, offset: f64| EventFn { kind, affine: Some((coef, offset)) };
        let e_delta = State::new(0.0, 1.0, 0.0, 0.0);
        match mode.contact {
            0 => {
                set.push(affine(EventKind::EnterNegativeContact, e_delta, b));
                set.push(affine(EventKind::EnterPositiveContact, -e_delta, b));
            }
            -1 => set.push(affine(EventKind::LeaveContact, -e_delta, -b)),
            _ => set.push(affine(EventKind::LeaveContact, e_delta, -b)),
        }
        let shaft = self.shaft_torque_affine(mode.contact);
        match mode.rotor {
            Motion::Stuck => {
                // Torque on the rotor from the shaft is −shaft; hold while |−shaft| ≤ holding.
                let hold = self.holding_torque(inputs, y[THETA1]);
                for forward in [true, false] {
                    // forward: hold − (−shaft) ≥ 0; backward: hold + (−shaft) ≥ 0.
                    let sign = if forward { 1.0 } else { -1.0 };
                    let form = shaft.map(|(c, o)| (c * sign, hold + sign * o));
                    set.push(EventFn { kind: EventKind::RotorBreaksAway(forward), affine: form });
                }
            }
            slide => set.push(affine(EventKind::RotorStops, State::new(0.0, 0.0, slide.sign(), 0.0), 0.0)),
        }
        match mode.flywheel {
            Motion::Stuck => {
                let td = self.params.td;
                for forward in [true, false] {
                    // Torque on the flywheel is shaft + T_ext; hold while |…| ≤ Td.
                    let sign = if forward { -1.0 } else { 1.0 };
                    let form = shaft.map(|(c, o)| (c * sign, td + sign * (o + inputs.t_ext)));
                    set.push(EventFn { kind: EventKind::FlywheelBreaksAway(forward), affine: form });
                }
            }
            slide => set.push(affine(EventKind::FlywheelStops, State::new(0.0, 0.0, 0.0, slide.sign()), 0.0)),
        }
        set
    }

    /// The value of an event function at a state (exactly what `affine` encodes, where given).
    pub fn event_value(&self, f: &EventFn, mode: &Mode, inputs: &Inputs, y: &State) -> f64 {
        if let Some((coef, offset)) = f.affine {
            return coef.dot(y) + offset;
        }
        let shaft = self.shaft_torque_on_flywheel(mode.contact, y[DELTA], y[OMEGA1] - y[OMEGA2]);
        match f.kind {
            EventKind::RotorBreaksAway(forward) => {
                let hold = self.holding_torque(inputs, y[THETA1]);
                if forward {
                    hold + shaft
                } else {
                    hold - shaft
                }
            }
            EventKind::FlywheelBreaksAway(forward) => {
                let drive = shaft + inputs.t_ext;
                if forward {
                    self.params.td - drive
                } else {
                    self.params.td + drive
                }
            }
            _ => unreachable!("contact and stop events are affine"),
        }
    }

    /// The mode after event `kind` at state `y` (already on the boundary); also pins the
    /// boundary coordinate exactly so the next mode starts on its own boundary.
    pub fn switch(&self, mode: &Mode, kind: EventKind, inputs: &Inputs, y: &mut State) -> Mode {
        let mut next = *mode;
        let b = self.params.b;
        match kind {
            EventKind::EnterNegativeContact => {
                y[DELTA] = -b;
                next.contact = -1;
            }
            EventKind::EnterPositiveContact => {
                y[DELTA] = b;
                next.contact = 1;
            }
            EventKind::LeaveContact => {
                y[DELTA] = if mode.contact < 0 { -b } else { b };
                next.contact = 0;
            }
            EventKind::RotorStops => {
                y[OMEGA1] = 0.0;
                next.rotor = self.rotor_motion_at_rest(&next, inputs, y);
            }
            EventKind::RotorBreaksAway(forward) => {
                next.rotor = if forward { Motion::Forward } else { Motion::Backward };
            }
            EventKind::FlywheelStops => {
                y[OMEGA2] = 0.0;
                next.flywheel = self.flywheel_motion_at_rest(&next, inputs, y);
            }
            EventKind::FlywheelBreaksAway(forward) => {
                next.flywheel = if forward { Motion::Forward } else { Motion::Backward };
            }
        }
        next
    }

    /// A rotor at rest sticks if the pads can hold the shaft's torque, else slides its way.
    fn rotor_motion_at_rest(&self, mode: &Mode, inputs: &Inputs, y: &State) -> Motion {
        let on_rotor = -self.shaft_torque_on_flywheel(mode.contact, y[DELTA], y[OMEGA1] - y[OMEGA2]);
        let hold = self.holding_torque(inputs, y[THETA1]);
        if on_rotor.abs() <= hold {
            Motion::Stuck
        } else if on_rotor > 0.0 {
            Motion::Forward
        } else {
            Motion::Backward
        }
    }

    fn flywheel_motion_at_rest(&self, mode: &Mode, inputs: &Inputs, y: &State) -> Motion {
        let drive = self.shaft_torque_on_flywheel(mode.contact, y[DELTA], y[OMEGA1] - y[OMEGA2]) + inputs.t_ext;
        if drive.abs() <= self.params.td {
            Motion::Stuck
        } else if drive > 0.0 {
            Motion::Forward
        } else {
            Motion::Backward
        }
    }

    fn motion_of_speed(speed: f64) -> Option<Motion> {
        if speed > 0.0 {
            Some(Motion::Forward)
        } else if speed < 0.0 {
            Some(Motion::Backward)
        } else {
            None
        }
    }

    /// The mode a state starts in: contact side from δ, motion from the speeds (and the
    /// holding test for a body at rest).
    pub fn initial_mode(&self, inputs: &Inputs, y: &State) -> Mode {
        let mut mode = Mode { contact: self.contact_of(y[DELTA]), rotor: Motion::Forward, flywheel: Motion::Forward };
        mode.rotor = Self::motion_of_speed(y[OMEGA1]).unwrap_or_else(|| self.rotor_motion_at_rest(&mode, inputs, y));
        mode.flywheel =
            Self::motion_of_speed(y[OMEGA2]).unwrap_or_else(|| self.flywheel_motion_at_rest(&mode, inputs, y));
        mode
    }

    /// The paper's start: mid-clearance, both bodies at Ω0.
    pub fn initial_state(&self) -> State {
        State::new(0.0, 0.0, self.params.omega0, self.params.omega0)
    }
}
