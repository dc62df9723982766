//! `QuarterVehicle`: the vehicle in time, stepped like the corner's [`crate::sim::Simulation`].
//!
//! The integrator keeps its own step sequence; `advance_to(t)` takes steps until one reaches
//! past t and reads the outputs at t from that step's dense output, so the outputs at a time do
//! not depend on how the caller sliced the way there. Only a changed input ω_w restarts the
//! integrator (at the current time), since the right-hand side changes there.

use crate::model::InputError;
use crate::sim::{check_advance_time, SimError, SolverOptions};
use crate::solver::dop853::Dop853;
use crate::solver::{Dense, Integrator, Tolerances};

use super::{VehicleModel, VehicleParams, VehicleSpec, VehicleState, DISTANCE, KAPPA, SPEED};

/// The outputs at the current time (the vehicle FMU's output variables).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleOutputs {
    pub time: f64,
    /// The road's torque on the wheel, positive along the rotation [N·m] (→ the corner's T_ext).
    pub t_wheel: f64,
    /// Vehicle speed [m/s].
    pub v: f64,
    /// Longitudinal slip κ.
    pub kappa: f64,
    /// Tire force on the vehicle [N], negative while braking.
    pub fx: f64,
    /// Distance travelled [m].
    pub x: f64,
}

/// A quarter vehicle with its input ω_w held between changes; its tire is its parameter set's.
#[derive(Clone, Debug)]
pub struct VehicleSim<P: VehicleSpec> {
    pub(super) model: VehicleModel<P>,
    pub(super) options: SolverOptions,
    pub(super) omega_w: f64,
    pub(super) time: f64,
    pub(super) integrator: Integrator<Dop853<3>, 3>,
    /// The last accepted step, which the outputs are read from (None right after a restart).
    pub(super) step: Option<Dense<3>>,
}

pub(super) fn tolerances(options: &SolverOptions) -> Tolerances<3> {
    // Absolute floors [κ, v m/s, x m]: the slip lives on the scale of 1e-2, the others of one unit.
    Tolerances { rtol: options.rtol, atol: VehicleState::new(1e-3, 1.0, 1.0) * options.rtol }
}

fn check_omega(omega_w: f64) -> Result<(), SimError> {
    if omega_w.is_finite() {
        Ok(())
    } else {
        Err(SimError::Input(InputError::NotFinite { name: "omega_w", value: omega_w }))
    }
}

/// The quarter vehicle of docs/model.md §8 (Magic-Formula tire).
pub type QuarterVehicle = VehicleSim<VehicleParams>;
/// The second partner: the brush-tire vehicle ([`super::BrushVehicleParams`]).
pub type BrushVehicle = VehicleSim<super::BrushVehicleParams>;

impl<P: VehicleSpec> VehicleSim<P> {
    /// The vehicle from its start (κ0 = 0, v0, x = 0) at t = 0, rolling freely: ω_w = v0/r_w
    /// until [`QuarterVehicle::set_omega_w`] says otherwise.
    pub fn new(params: P, options: SolverOptions) -> Result<Self, SimError> {
        options.validate()?;
        let model = VehicleModel::new(params)?;
        let omega_w = model.free_rolling_omega();
        let y0 = model.initial_state();
        let integrator = Self::start_integrator(&model, &options, omega_w, 0.0, y0, None);
        Ok(VehicleSim { model, options, omega_w, time: 0.0, integrator, step: None })
    }

    fn start_integrator(
        model: &VehicleModel<P>,
        options: &SolverOptions,
        omega_w: f64,
        t: f64,
        y: VehicleState,
        h_guess: Option<f64>,
    ) -> Integrator<Dop853<3>, 3> {
        let mut rhs = |_t: f64, y: &VehicleState| model.rhs(omega_w, y);
        Integrator::new(&mut rhs, t, y, h_guess, tolerances(options), options.control())
    }

    pub fn model(&self) -> &VehicleModel<P> {
        &self.model
    }
    pub fn params(&self) -> &P {
        &self.model.params
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn omega_w(&self) -> f64 {
        self.omega_w
    }

    /// The state [κ, v, x] at the current time.
    pub fn state(&self) -> VehicleState {
        match &self.step {
            Some(dense) => dense.at(self.time),
            None => self.integrator.y(),
        }
    }

    pub fn outputs(&self) -> VehicleOutputs {
        self.outputs_with(self.omega_w)
    }

    /// The outputs at the current time had the wheel speed just become `omega_w` (the tire
    /// force feeds the wheel speed through only by the low-speed damping).
    pub fn outputs_with(&self, omega_w: f64) -> VehicleOutputs {
        let y = self.state();
        let fx = self.model.longitudinal_force(omega_w, &y);
        VehicleOutputs {
            time: self.time,
            t_wheel: self.model.wheel_torque(fx),
            v: y[SPEED],
            kappa: y[KAPPA],
            fx,
            x: y[DISTANCE],
        }
    }

    /// The first and second time derivatives of the outputs now with the wheel speed held at
    /// `omega_w` from now on, as [T_wheel, v, κ, Fx, x] (`crate::numeric`).
    pub fn output_rates(&self, omega_w: f64) -> [[f64; 5]; 2] {
        let model = &self.model;
        let y = self.state();
        let (f, f2) = crate::numeric::flow_rates(|y| model.rhs(omega_w, y), &y);
        let values = |y: &VehicleState| {
            let fx = model.longitudinal_force(omega_w, y);
            [model.wheel_torque(fx), y[SPEED], y[KAPPA], fx, y[DISTANCE]]
        };
        let mut rates = crate::numeric::output_rates(values, &y, &f, &f2);
        for (rates, flow) in rates.iter_mut().zip([f, f2]) {
            // The states' own rates, exact (x grows too large for differences of its values).
            (rates[1], rates[2], rates[4]) = (flow[SPEED], flow[KAPPA], flow[DISTANCE]);
        }
        rates
    }

    /// Sets the wheel speed ω_w [rad/s], held until the next change; a change restarts the
    /// integrator at the current time (an unchanged value keeps the step sequence).
    pub fn set_omega_w(&mut self, omega_w: f64) -> Result<(), SimError> {
        check_omega(omega_w)?;
        if omega_w == self.omega_w {
            return Ok(());
        }
        let y = self.state();
        // Seed with the size of the last step taken rather than the (up to 6× larger) proposal.
        let next_step = self.integrator.next_step_size();
        let h_guess = Some(self.step.map_or(next_step, |dense| dense.h.min(next_step)));
        self.omega_w = omega_w;
        self.integrator = Self::start_integrator(&self.model, &self.options, omega_w, self.time, y, h_guess);
        self.step = None;
        Ok(())
    }

    /// Advances to time `t` (≥ the current time) with ω_w held.
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimError> {
        check_advance_time(self.time, t)?;
        let mut steps = 0u64;
        while self.step.map_or(t > self.integrator.t(), |dense| t > dense.t1()) {
            steps += 1;
            if steps > self.options.max_steps_per_advance {
                return Err(SimError::TooMuchWork { t: self.integrator.t(), steps: steps - 1 });
            }
            let VehicleSim { model, integrator, omega_w, .. } = self;
            let mut rhs = |_t: f64, y: &VehicleState| model.rhs(*omega_w, y);
            self.step = Some(integrator.step(&mut rhs)?.dense);
        }
        self.time = t;
        Ok(())
    }
}
