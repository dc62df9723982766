//! The quarter vehicle the corner brakes in a vehicle co-simulation (docs/model.md §8): a mass
//! on one wheel, a Magic-Formula tire with transient slip, a straight flat road.
//!
//! ```text
//!     σ·κ̇ = (r_w·ω_w − v) − |v|·κ          transient slip, relaxation length σ
//!     Fx   = F_tire(κ) + F_low               Fz = m·g; the Magic Formula Fz·D·sin(C·atan(B·κ))
//!                                            ([`VehicleParams`]) or a brush tire ([`brush`])
//!     F_low = c_low(v)·(r_w·ω_w − v)         optional low-speed damping, off by default
//!     m·v̇  = Fx,  ẋ = v
//!     T_wheel = −r_w·Fx                      the road's torque on the wheel (→ the corner's T_ext)
//! ```
//!
//! The wheel's inertia lives in the corner (its flywheel); the vehicle only takes the wheel
//! speed ω_w as input. Physics only, like [`crate::model`]; [`sim::QuarterVehicle`] steps it.
//! The tire is the parameter set's ([`VehicleSpec`]): the Magic Formula of docs/model.md §8, or
//! the brush tire of the second partner ([`brush::BrushVehicleParams`]).

pub mod brush;
pub mod coupling;
pub mod params;
pub mod predictive;
pub mod sim;
pub mod state;

pub use brush::BrushVehicleParams;
pub use params::{corner_as_wheel, VehicleParams, WHEEL_INERTIA};
pub use sim::{BrushVehicle, QuarterVehicle, VehicleOutputs, VehicleSim};

use nalgebra::Vector3;

use crate::model::params::{row_of, set_field, validate_fields, ParamSpec};

/// The integrated state [κ, v, x].
pub type VehicleState = Vector3<f64>;
pub const KAPPA: usize = 0;
pub const SPEED: usize = 1;
pub const DISTANCE: usize = 2;

/// What a quarter vehicle's parameter set gives its equations: the tire's steady-state force
/// curve and the parameters every vehicle has, under the names of its FMU.
pub trait VehicleSpec: Clone + PartialEq + std::fmt::Debug + Default + 'static {
    /// The first word of a saved state: a state of one vehicle is not read as another's.
    const STATE_MAGIC: &'static [u8; 8];
    /// Every parameter, one row each, in the order of a saved state (the FMUs bind their
    /// variables to these rows while compiling).
    const PARAMETERS: &'static [ParamSpec<Self>];

    /// Every parameter name, in the order of a saved state.
    fn names() -> impl Iterator<Item = &'static str> {
        Self::PARAMETERS.iter().map(|row| row.name)
    }
    fn get(&self, name: &str) -> Option<f64> {
        row_of(Self::PARAMETERS, name).and_then(|row| row.value_in(self))
    }
    /// Sets one named parameter; a rejected value leaves the parameters as they were.
    fn set(&mut self, name: &str, value: f64) -> Result<(), crate::model::ParamError> {
        set_field(Self::PARAMETERS, self, name, value)
    }
    /// Checks every parameter; the first bad one is named.
    fn validate(&self) -> Result<(), crate::model::ParamError> {
        validate_fields(Self::PARAMETERS, self)
    }
    /// The parameters every vehicle has.
    fn common(&self) -> CommonParams;
    /// The tire's steady-state longitudinal force at slip κ [N] (at Fz = m·g).
    fn tire_force(&self, kappa: f64) -> f64;
}

/// The parameters of every quarter vehicle (docs/model.md §8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommonParams {
    pub r_w: f64,
    pub m: f64,
    pub sigma: f64,
    pub v0: f64,
    pub c_low: f64,
    pub v_low: f64,
}

/// The vehicle's equations, built once from the parameters.
#[derive(Clone, Debug)]
pub struct VehicleModel<P: VehicleSpec = VehicleParams> {
    pub params: P,
    common: CommonParams,
}

impl<P: VehicleSpec> VehicleModel<P> {
    pub fn new(params: P) -> Result<VehicleModel<P>, crate::model::ParamError> {
        params.validate()?;
        Ok(VehicleModel { common: params.common(), params })
    }

    /// The tire's steady-state longitudinal force at slip κ [N].
    pub fn tire_force(&self, kappa: f64) -> f64 {
        self.params.tire_force(kappa)
    }

    /// The damping coefficient of the low-speed term at speed v [N·s/m]: c_low at rest,
    /// fading out as ½(1 + cos(π|v|/v_low)) to 0 at v_low (smooth at both ends), 0 above.
    pub fn low_speed_damping(&self, v: f64) -> f64 {
        let p = &self.common;
        if p.c_low == 0.0 || v.abs() >= p.v_low {
            return 0.0;
        }
        0.5 * p.c_low * (1.0 + (std::f64::consts::PI * v.abs() / p.v_low).cos())
    }

    /// The tire's longitudinal force [N] at state y with wheel speed ω_w. The low-speed term
    /// acts on the slip velocity r_w·ω_w − v: the transient-slip equation alone has no damping
    /// at v = 0, where a braked vehicle would otherwise rock on its tire after the stop.
    pub fn longitudinal_force(&self, omega_w: f64, y: &VehicleState) -> f64 {
        let v = y[SPEED];
        let slip_velocity = self.common.r_w * omega_w - v;
        self.tire_force(y[KAPPA]) + self.low_speed_damping(v) * slip_velocity
    }

    /// dy/dt at wheel speed ω_w.
    pub fn rhs(&self, omega_w: f64, y: &VehicleState) -> VehicleState {
        let p = &self.common;
        let (kappa, v) = (y[KAPPA], y[SPEED]);
        let kappa_rate = ((p.r_w * omega_w - v) - v.abs() * kappa) / p.sigma;
        VehicleState::new(kappa_rate, self.longitudinal_force(omega_w, y) / p.m, v)
    }

    /// The road's torque on the wheel, positive along the rotation [N·m].
    pub fn wheel_torque(&self, fx: f64) -> f64 {
        -self.common.r_w * fx
    }

    /// The start: κ0 = 0, v0, x = 0.
    pub fn initial_state(&self) -> VehicleState {
        VehicleState::new(0.0, self.common.v0, 0.0)
    }

    /// The wheel speed of free rolling at the start, v0/r_w [rad/s].
    pub fn free_rolling_omega(&self) -> f64 {
        self.common.v0 / self.common.r_w
    }
}
