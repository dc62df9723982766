//! How a subsystem of a co-simulation holds its inputs over a communication step
//! (docs/model.md §8). A master that steps every FMU at once (Jacobi) gives each the other's
//! output at the start of the step; held there, the input lags by half a step, and across the
//! wheel–tire loop (≈ 100 rad/s) that lag feeds energy in. Extrapolating its own input history
//! removes the lag to first order without knowing anything of the partner.

/// How an input is held over the next communication step [t_k, t_k + h].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Extrapolation {
    /// The value set at t_k (zero-order hold): the default, and what Gauss–Seidel wants.
    #[default]
    Hold,
    /// The midpoint of the linear extrapolation from the values at the last two communication
    /// points, u_k + h·(u_k − u_{k−1}) / (2·(t_k − t_{k−1})); the first step holds u_k.
    Midpoint,
}

impl Extrapolation {
    /// The FMU parameter `input_extrapolation`: 0 hold, 1 midpoint.
    pub fn from_code(code: i64) -> Option<Extrapolation> {
        match code {
            0 => Some(Extrapolation::Hold),
            1 => Some(Extrapolation::Midpoint),
            _ => None,
        }
    }

    pub fn code(self) -> i64 {
        match self {
            Extrapolation::Hold => 0,
            Extrapolation::Midpoint => 1,
        }
    }
}

/// The input values at the last communication point, which the next step extrapolates from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputHistory<const N: usize> {
    /// (t_k, u_k) of the last step taken.
    pub last: Option<(f64, [f64; N])>,
}

impl<const N: usize> InputHistory<N> {
    /// The values to hold over the step [t, t + h], given the values set for it at t; they
    /// become the history of the next step.
    pub fn held(&mut self, extrapolation: Extrapolation, t: f64, h: f64, now: [f64; N]) -> [f64; N] {
        let mut held = now;
        if let (Extrapolation::Midpoint, Some((t_before, before))) = (extrapolation, self.last) {
            // A step that does not continue the history (a state set back in time) holds.
            if t > t_before {
                let factor = 0.5 * h / (t - t_before);
                for (value, old) in held.iter_mut().zip(before) {
                    *value += factor * (*value - old);
                }
            }
        }
        self.last = Some((t, now));
        held
    }

    /// The history as numbers, for an FMU state: [present (0/1), t, u…].
    pub fn to_numbers(&self) -> Vec<f64> {
        let (present, (t, values)) = match self.last {
            Some(last) => (1.0, last),
            None => (0.0, (0.0, [0.0; N])),
        };
        [present, t].into_iter().chain(values).collect()
    }

    /// The history from [`InputHistory::to_numbers`] (`None`: not such a history).
    pub fn from_numbers(numbers: &[f64]) -> Option<InputHistory<N>> {
        let [present, t, values @ ..] = numbers else { return None };
        let values: [f64; N] = values.try_into().ok()?;
        let finite = t.is_finite() && values.iter().all(|v| v.is_finite());
        if *present == 0.0 {
            Some(InputHistory { last: None })
        } else if *present == 1.0 && finite {
            Some(InputHistory { last: Some((*t, values)) })
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn midpoint_extrapolation_is_exact_for_a_ramp_and_hold_holds() {
        let ramp = |t: f64| [3.0 + 2.0 * t, -t];
        let (mut midpoint, mut hold) = (InputHistory::<2>::default(), InputHistory::<2>::default());
        // Unequal steps: the extrapolation uses the real spacing of the history.
        let times = [0.0, 0.1, 0.15, 0.35, 0.4];
        for (k, pair) in times.windows(2).enumerate() {
            let (t, h) = (pair[0], pair[1] - pair[0]);
            let held = midpoint.held(Extrapolation::Midpoint, t, h, ramp(t));
            let expected = if k == 0 { ramp(t) } else { ramp(t + h / 2.0) };
            assert!(held.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12), "{held:?} vs {expected:?} at {t}");
            assert_eq!(hold.held(Extrapolation::Hold, t, h, ramp(t)), ramp(t));
        }
        // Back in time (a restored state): hold.
        assert_eq!(midpoint.held(Extrapolation::Midpoint, 0.2, 0.1, [1.0, 1.0]), [1.0, 1.0]);
    }

    #[test]
    fn history_round_trips_through_numbers() {
        let mut history = InputHistory::<1>::default();
        assert_eq!(InputHistory::from_numbers(&history.to_numbers()), Some(history));
        history.held(Extrapolation::Midpoint, 0.5, 0.1, [7.0]);
        assert_eq!(InputHistory::from_numbers(&history.to_numbers()), Some(history));
        assert_eq!(InputHistory::<1>::from_numbers(&[1.0, 0.5]), None, "too short");
        assert_eq!(InputHistory::<1>::from_numbers(&[2.0, 0.5, 7.0]), None, "bad flag");
        assert_eq!(InputHistory::<1>::from_numbers(&[1.0, f64::NAN, 7.0]), None);
        assert_eq!(Extrapolation::from_code(Extrapolation::Midpoint.code()), Some(Extrapolation::Midpoint));
        assert_eq!(Extrapolation::from_code(2), None);
    }
}
