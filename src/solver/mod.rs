//! Embedded explicit Runge–Kutta pairs with dense output, step-size control, and the event
//! locator that works on the dense output polynomial.
//!
//! Nothing here knows of the brake: a method advances `y' = f(t, y)` one attempted step, the
//! [`Integrator`] accepts or rejects it, and [`events`] finds where a function of the state
//! first goes negative inside an accepted step.

pub mod dop853;
pub mod dopri5;
pub mod events;

use nalgebra::SVector;

/// Highest dense-output degree of any method here (DOP853's is 7).
pub const MAX_DEGREE: usize = 7;

/// The dense output of one accepted step in power form: y(t0 + θh) = Σj coef[j]·θ^j, θ ∈ [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dense<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub degree: usize,
    pub coef: [SVector<f64, N>; MAX_DEGREE + 1],
}

impl<const N: usize> Dense<N> {
    /// Builds the power form from the nested form Hairer's codes use,
    /// y(θ) = r0 + θ(r1 + (1−θ)(r2 + θ(r3 + (1−θ)(r4 + …)))), alternating θ and (1 − θ).
    pub fn from_nested(t0: f64, h: f64, nested: &[SVector<f64, N>]) -> Dense<N> {
        assert!(!nested.is_empty() && nested.len() <= MAX_DEGREE + 1);
        let mut poly = [SVector::<f64, N>::zeros(); MAX_DEGREE + 1];
        let mut degree = 0;
        poly[0] = nested[nested.len() - 1];
        // Innermost factor first, in place: the multiplier in front of r_k (k ≥ 1) is θ for
        // odd k (shift every coefficient up) and (1 − θ) for even k (then also subtract each
        // coefficient's lower neighbour, top down).
        for k in (0..nested.len() - 1).rev() {
            let multiplier_is_theta = (k + 1) % 2 == 1;
            for j in (0..=degree).rev() {
                poly[j + 1] = if multiplier_is_theta { poly[j] } else { poly[j + 1] - poly[j] };
            }
            if multiplier_is_theta {
                poly[0] = nested[k];
            } else {
                poly[0] += nested[k];
            }
            degree += 1;
        }
        Dense { t0, h, degree, coef: poly }
    }

    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    pub fn theta_of(&self, t: f64) -> f64 {
        (t - self.t0) / self.h
    }

    /// The state at θ ∈ [0, 1] (Horner).
    pub fn at_theta(&self, theta: f64) -> SVector<f64, N> {
        let mut y = self.coef[self.degree];
        for j in (0..self.degree).rev() {
            y = y * theta + self.coef[j];
        }
        y
    }

    pub fn at(&self, t: f64) -> SVector<f64, N> {
        self.at_theta(self.theta_of(t))
    }

    /// Power coefficients in θ of the scalar `coef·y(θ) + offset`.
    pub fn affine_poly(&self, coef: &SVector<f64, N>, offset: f64) -> ([f64; MAX_DEGREE + 1], usize) {
        let mut p = [0.0; MAX_DEGREE + 1];
        for (p_j, y_j) in p.iter_mut().zip(&self.coef).take(self.degree + 1) {
            *p_j = coef.dot(y_j);
        }
        p[0] += offset;
        (p, self.degree)
    }
}

/// Error tolerances: a component's allowed local error is atol[i] + rtol·max(|y0_i|, |y1_i|).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub rtol: f64,
    pub atol: SVector<f64, N>,
}

impl<const N: usize> Tolerances<N> {
    /// RMS norm of an error estimate, scaled by the tolerance (≤ 1 accepts the step).
    pub fn scaled_norm(&self, err: &SVector<f64, N>, y0: &SVector<f64, N>, y1: &SVector<f64, N>) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            let scale = self.atol[i] + self.rtol * y0[i].abs().max(y1[i].abs());
            let r = err[i] / scale;
            sum += r * r;
        }
        (sum / N as f64).sqrt()
    }
}

/// The outcome of one attempted step.
#[derive(Clone, Copy, Debug)]
pub struct Attempt<const N: usize> {
    pub y1: SVector<f64, N>,
    /// f(t0 + h, y1), reused as the next step's first stage (FSAL).
    pub f1: SVector<f64, N>,
    /// Scaled error norm; the step is accepted when it is ≤ 1.
    pub error: f64,
}

/// An embedded explicit Runge–Kutta pair with dense output.
pub trait Method<const N: usize>: Default + Clone {
    /// Exponent in the step-size law h_new = h·fac·error^(−1/q): q is the order of the local
    /// error estimate plus one.
    const ERROR_EXPONENT: f64;
    /// Name for reports.
    const NAME: &'static str;
    /// Right-hand side evaluations of one attempt (for counting work).
    const STAGES_PER_STEP: usize;
    /// Further evaluations that the dense output of an accepted step makes.
    const DENSE_STAGES: usize;

    /// Attempts a step of size h from (t0, y0) with f0 = f(t0, y0); keeps its stages.
    fn attempt<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        h: f64,
        tol: &Tolerances<N>,
    ) -> Attempt<N>;

    /// Dense output of the last attempt, after it was accepted (may evaluate f again).
    fn dense<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
        t0: f64,
        y0: &SVector<f64, N>,
        h: f64,
        attempt: &Attempt<N>,
    ) -> Dense<N>;
}

/// An accepted step: its dense output and the state at its end.
#[derive(Clone, Copy, Debug)]
pub struct Step<const N: usize> {
    pub dense: Dense<N>,
    pub y1: SVector<f64, N>,
    pub f1: SVector<f64, N>,
}

/// An accepted step before its dense output is built ([`Integrator::dense_output`] builds it
/// while the integrator has made no further attempt): what a caller needs to decide whether it
/// wants the dense output at all.
#[derive(Clone, Copy, Debug)]
pub struct Accepted<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: SVector<f64, N>,
    /// f(t0, y0).
    pub f0: SVector<f64, N>,
    pub attempt: Attempt<N>,
}

impl<const N: usize> Accepted<N> {
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }
}

/// Step-size control settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Control {
    pub safety: f64,
    pub min_factor: f64,
    pub max_factor: f64,
    /// Largest step [s]: also what bounds how long a step may be on the event locator's side.
    pub max_step: f64,
    /// Weight of the previous error in the PI controller (0: plain I control).
    pub pi_beta: f64,
}

impl Default for Control {
    fn default() -> Self {
        Control { safety: 0.9, min_factor: 0.2, max_factor: 6.0, max_step: f64::INFINITY, pi_beta: 0.02 }
    }
}

/// Why the integrator could not go on.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolverError {
    #[error("step size {h:e} s too small at t = {t} s")]
    StepTooSmall { t: f64, h: f64 },
    #[error("state became non-finite at t = {t} s")]
    NonFinite { t: f64 },
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, other: Stats) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.rhs_evals += other.rhs_evals;
    }
}

/// Where an integration stands: with the tolerances and the control settings, everything an
/// integrator needs to go on bit-identically (a saved simulation restores one from it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checkpoint<const N: usize> {
    pub t: f64,
    pub y: SVector<f64, N>,
    /// f(t, y), the next step's first stage.
    pub f: SVector<f64, N>,
    /// Step size to try next.
    pub h: f64,
    pub stats: Stats,
    /// Error norm of the last accepted step (the PI controller's memory).
    pub last_error: f64,
}

/// One integration from a start point: proposes step sizes, retries rejected steps, and
/// returns accepted steps with their dense output. A restart (after an event or an input
/// change) is a new `Integrator` at the located point, seeded with the last step size.
#[derive(Clone, Debug)]
pub struct Integrator<M, const N: usize> {
    method: M,
    tol: Tolerances<N>,
    control: Control,
    t: f64,
    y: SVector<f64, N>,
    f: SVector<f64, N>,
    /// Step size to try next.
    h: f64,
    stats: Stats,
    /// Error norm of the last accepted step (the PI controller's memory).
    last_error: f64,
}

impl<M: Method<N>, const N: usize> Integrator<M, N> {
    /// Starts at (t, y). `h_guess` (> 0) seeds the first step; `None` estimates it
    /// (Hairer, Nørsett & Wanner, Solving ODEs I, II.4).
    pub fn new<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        f: &mut F,
        t: f64,
        y: SVector<f64, N>,
        h_guess: Option<f64>,
        tol: Tolerances<N>,
        control: Control,
    ) -> Self {
        let f0 = f(t, &y);
        let mut stats = Stats { rhs_evals: 1, ..Stats::default() };
        let h = match h_guess {
            Some(h) if h > 0.0 && h.is_finite() => h,
            _ => {
                stats.rhs_evals += 1;
                initial_step::<M, F, N>(f, t, &y, &f0, &tol)
            }
        };
        Integrator {
            method: M::default(),
            tol,
            control,
            t,
            y,
            f: f0,
            h: h.min(control.max_step),
            stats,
            last_error: 1e-4,
        }
    }

    /// Goes on from a [`Checkpoint`] of an integrator with the same method and settings.
    pub fn resume(checkpoint: Checkpoint<N>, tol: Tolerances<N>, control: Control) -> Self {
        let Checkpoint { t, y, f, h, stats, last_error } = checkpoint;
        Integrator { method: M::default(), tol, control, t, y, f, h, stats, last_error }
    }

    pub fn checkpoint(&self) -> Checkpoint<N> {
        let Integrator { t, y, f, h, stats, last_error, .. } = *self;
        Checkpoint { t, y, f, h, stats, last_error }
    }

    /// The time integrated to.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The state at [`Integrator::t`].
    pub fn y(&self) -> SVector<f64, N> {
        self.y
    }

    /// The step size the next step tries first.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// Shortens the next step to at most `h_max` (to land on an end time).
    pub fn limit_next_step(&mut self, h_max: f64) {
        self.h = self.h.min(h_max);
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Takes one accepted step (retrying with smaller steps as needed) with its dense output.
    pub fn step<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
    ) -> Result<Step<N>, SolverError> {
        let accepted = self.accept(f)?;
        let dense = self.dense_output(f, &accepted);
        Ok(Step { dense, y1: accepted.attempt.y1, f1: accepted.attempt.f1 })
    }

    /// The dense output of `accepted`, the step [`Integrator::accept`] returned last (the
    /// method still holds its stages until the next attempt). Costs `M::DENSE_STAGES`
    /// evaluations of f.
    pub fn dense_output<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
        accepted: &Accepted<N>,
    ) -> Dense<N> {
        self.stats.rhs_evals += M::DENSE_STAGES as u64;
        self.method.dense(f, accepted.t0, &accepted.y0, accepted.h, &accepted.attempt)
    }

    /// Takes one accepted step (retrying with smaller steps as needed) without building its
    /// dense output.
    pub fn accept<F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>>(
        &mut self,
        f: &mut F,
    ) -> Result<Accepted<N>, SolverError> {
        let min_step = 1e-14 * self.t.abs().max(1.0);
        // After a rejection the next step may not grow (Hairer's DOP853 rule): the error
        // estimate just showed the step size is at its limit.
        let mut rejected_here = false;
        // PI step-size control (Gustafsson; Hairer's β): the memory of the last accepted
        // error damps the growth-rejection cycles a pure I controller falls into.
        let beta = self.control.pi_beta;
        let memory = self.last_error.powf(beta);
        loop {
            let h = self.h.min(self.control.max_step);
            if h < min_step {
                return Err(SolverError::StepTooSmall { t: self.t, h });
            }
            let attempt = self.method.attempt(f, self.t, &self.y, &self.f, h, &self.tol);
            self.stats.rhs_evals += M::STAGES_PER_STEP as u64;
            let error = attempt.error;
            if !error.is_finite() || !attempt.y1.iter().all(|v| v.is_finite()) {
                // A non-finite trial (overflow far outside the step's validity) is a rejection.
                self.stats.rejected += 1;
                self.h = h * self.control.min_factor;
                if self.h < min_step {
                    return Err(SolverError::NonFinite { t: self.t });
                }
                continue;
            }
            let factor = if error == 0.0 {
                self.control.max_factor
            } else {
                (self.control.safety * error.powf(-(M::ERROR_EXPONENT - 0.75 * beta)) * memory)
                    .clamp(self.control.min_factor, self.control.max_factor)
            };
            if error <= 1.0 {
                let factor = if rejected_here { factor.min(1.0) } else { factor };
                let accepted = Accepted { t0: self.t, h, y0: self.y, f0: self.f, attempt };
                self.stats.accepted += 1;
                self.t += h;
                self.y = attempt.y1;
                self.f = attempt.f1;
                self.h = h * factor;
                self.last_error = error.max(1e-4);
                return Ok(accepted);
            }
            self.stats.rejected += 1;
            rejected_here = true;
            self.h = h * factor.min(1.0);
        }
    }
}

/// Hairer's starting step: a first guess from the sizes of y and f, refined by one Euler
/// probe of the second derivative.
fn initial_step<M: Method<N>, F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>, const N: usize>(
    f: &mut F,
    t: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    tol: &Tolerances<N>,
) -> f64 {
    let zero = SVector::<f64, N>::zeros();
    let d0 = tol.scaled_norm(y, &zero, y);
    let d1 = tol.scaled_norm(f0, y, y);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    let y1 = y + f0 * h0;
    let f1 = f(t + h0, &y1);
    let d2 = tol.scaled_norm(&(f1 - f0), y, y) / h0;
    let order = 1.0 / M::ERROR_EXPONENT;
    let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(1.0 / order) };
    (100.0 * h0).min(h1)
}
