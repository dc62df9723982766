//! How a subsystem of a co-simulation holds its inputs over a communication step
//! (docs/model.md §8). A master that steps every FMU at once (Jacobi) gives each the other's
//! output at the start of the step; held there, the input lags by half a step, and across the
//! wheel–tire loop (≈ 100 rad/s) that lag feeds energy in. Extrapolating its own input history
//! removes the lag to first order without knowing anything of the partner.

use crate::sim::SolverOptions;

/// An FMU's solver options for the tolerance fmi2SetupExperiment gave (none: the default);
/// the relative tolerance must lie in (0, 1e-2).
pub fn solver_options(tolerance: Option<f64>) -> Result<SolverOptions, String> {
    let default = SolverOptions::default();
    match tolerance {
        None => Ok(default),
        Some(rtol) if rtol > 0.0 && rtol < 1e-2 => Ok(SolverOptions { rtol, ..default }),
        Some(rtol) => Err(format!("tolerance {rtol} must lie in (0, 0.01)")),
    }
}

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

    /// The parameter's value as an FMU sets it (an Integer widened to f64).
    pub fn from_number(value: f64) -> Result<Extrapolation, String> {
        Extrapolation::from_code(value as i64)
            .filter(|e| e.code() as f64 == value)
            .ok_or_else(|| format!("input_extrapolation = {value}: 0 (hold) or 1 (midpoint)"))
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

/// The layout of an FMU adapter's own part of a state, ahead of the engine's bytes: its numbers
/// (the input history, …) behind a magic word and a version, in little-endian 8-byte words:
/// [magic, version, count, numbers…, engine bytes…].
#[derive(Clone, Copy, Debug)]
pub struct AdapterState {
    pub magic: &'static [u8; 8],
    /// Bump when the numbers change; older bytes are then refused, not misread.
    pub version: u64,
    pub count: usize,
}

impl AdapterState {
    pub fn encode(&self, numbers: &[f64], engine: &[u8]) -> Vec<u8> {
        debug_assert_eq!(numbers.len(), self.count);
        let mut bytes = Vec::with_capacity(8 * (numbers.len() + 3) + engine.len());
        bytes.extend_from_slice(self.magic);
        bytes.extend_from_slice(&self.version.to_le_bytes());
        bytes.extend_from_slice(&(numbers.len() as u64).to_le_bytes());
        numbers.iter().for_each(|v| bytes.extend_from_slice(&v.to_le_bytes()));
        bytes.extend_from_slice(engine);
        bytes
    }

    /// The numbers and the engine's bytes of [`AdapterState::encode`].
    pub fn decode<'a>(&self, bytes: &'a [u8]) -> Result<(Vec<f64>, &'a [u8]), String> {
        let word = |i: usize| -> Option<[u8; 8]> { bytes.get(8 * i..8 * i + 8).and_then(|w| w.try_into().ok()) };
        if word(0).as_ref() != Some(self.magic) {
            return Err("not a state of this FMU (bad magic or too short)".into());
        }
        let version = word(1).map(u64::from_le_bytes).ok_or("truncated state")?;
        if version != self.version {
            return Err(format!("adapter state version {version}, this build reads version {}", self.version));
        }
        let count = word(2).map(u64::from_le_bytes);
        if count != Some(self.count as u64) || bytes.len() < 8 * (self.count + 3) {
            return Err(format!("corrupt adapter state ({count:?} numbers, {} bytes)", bytes.len()));
        }
        let numbers = (3..3 + self.count).map(|i| f64::from_le_bytes(word(i).expect("length checked"))).collect();
        Ok((numbers, &bytes[8 * (self.count + 3)..]))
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
        assert_eq!(Extrapolation::from_number(1.0), Ok(Extrapolation::Midpoint));
        assert!(Extrapolation::from_number(0.5).is_err());
        assert_eq!(solver_options(None), Ok(SolverOptions::default()));
        assert_eq!(solver_options(Some(1e-6)).map(|o| o.rtol), Ok(1e-6));
        assert!(solver_options(Some(0.01)).is_err() && solver_options(Some(f64::NAN)).is_err());
    }

    #[test]
    fn adapter_numbers_precede_the_engine_bytes() {
        let layout = AdapterState { magic: b"TESTADPT", version: 3, count: 2 };
        let bytes = layout.encode(&[1.5, -2.0], b"engine");
        assert_eq!(layout.decode(&bytes), Ok((vec![1.5, -2.0], &b"engine"[..])));
        assert!(AdapterState { count: 3, ..layout }.decode(&bytes).is_err());
        assert!(AdapterState { version: 4, ..layout }.decode(&bytes).unwrap_err().contains("version 3"));
        assert!(AdapterState { magic: b"OTHERADP", ..layout }.decode(&bytes).unwrap_err().contains("magic"));
        assert!(layout.decode(&bytes[..30]).is_err());
        assert!(layout.decode(b"").is_err());
    }
}
