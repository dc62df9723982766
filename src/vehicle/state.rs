//! The quarter vehicle's complete state as portable bytes (what the vehicle FMU's
//! fmi2GetFMUstate keeps): little-endian numbers behind a magic word and a version, closed by a
//! checksum. Restoring gives a vehicle that continues bit-identically: parameters, options,
//! input, integrator and the current step's dense output are all inside.

use crate::sim::StateError;
use crate::sim::{SimError, SolverOptions};
use crate::solver::dop853::Dop853;
use crate::solver::{Checkpoint, Control, Dense, Integrator, Stats, MAX_DEGREE};

use super::sim::{tolerances, VehicleSim};
use super::{VehicleModel, VehicleSpec, VehicleState};
use state_bytes::{checked_fnv1a, Reader, Writer};

/// Bump when the layout changes; older bytes are then rejected, not misread.
pub const VEHICLE_STATE_VERSION: u64 = 1;

impl<P: VehicleSpec> VehicleSim<P> {
    /// The whole state as versioned, checksummed bytes: the magic word, then every number as
    /// a little-endian f64 (the counters too: exact below 2⁵³), then the checksum.
    pub fn save_state(&self) -> Vec<u8> {
        let it = self.integrator.checkpoint();
        let params = &self.model.params;
        let mut numbers = vec![VEHICLE_STATE_VERSION as f64];
        numbers.extend(P::PARAMETERS.iter().map(|row| row.value_in(params).unwrap_or(f64::NAN)));
        numbers.extend([self.options.rtol, self.options.max_step, self.options.max_steps_per_advance as f64]);
        numbers.extend([self.omega_w, self.time, it.t]);
        numbers.extend(it.y.iter().chain(it.f.iter()));
        numbers.extend([
            it.h,
            it.last_error,
            it.stats.accepted as f64,
            it.stats.rejected as f64,
            it.stats.rhs_evals as f64,
        ]);
        match &self.step {
            None => numbers.push(0.0),
            Some(dense) => {
                numbers.extend([1.0, dense.t0, dense.h, dense.degree as f64]);
                numbers.extend(dense.coef.iter().flat_map(|c| c.iter().copied()));
            }
        }
        let mut bytes = Writer::starting_with(P::STATE_MAGIC);
        numbers.iter().for_each(|&v| bytes.f64(v));
        bytes.finish_with_fnv1a()
    }

    /// A vehicle from bytes of [`VehicleSim::save_state`]; wrong magic, version, size or
    /// checksum, or values the model rejects, give an error and no vehicle.
    pub fn restore_state(bytes: &[u8]) -> Result<VehicleSim<P>, SimError> {
        let magic = P::STATE_MAGIC;
        if bytes.len() < magic.len() + 16 || &bytes[..magic.len()] != magic || !bytes.len().is_multiple_of(8) {
            return Err(StateError::NotAState.into());
        }
        let body = checked_fnv1a(bytes).ok_or(StateError::Checksum)?;
        let mut numbers = Reader::new(&body[magic.len()..]);
        let mut next = || numbers.f64().map_err(StateError::from);
        // A counter: a whole, non-negative number.
        let whole =
            |v: f64, what| if v >= 0.0 && v.fract() == 0.0 { Ok(v as u64) } else { Err(StateError::Corrupt(what)) };
        if whole(next()?, "vehicle state version")? != VEHICLE_STATE_VERSION {
            return Err(StateError::Corrupt("vehicle state version").into());
        }
        let mut params = P::default();
        for row in P::PARAMETERS {
            row.set_in(&mut params, next()?)?;
        }
        let (rtol, max_step) = (next()?, next()?);
        let options = SolverOptions { rtol, max_step, max_steps_per_advance: whole(next()?, "work limit")? };
        let (omega_w, time, t) = (next()?, next()?, next()?);
        let y = VehicleState::new(next()?, next()?, next()?);
        let f = VehicleState::new(next()?, next()?, next()?);
        let (h, last_error) = (next()?, next()?);
        let stats = Stats {
            accepted: whole(next()?, "counter")?,
            rejected: whole(next()?, "counter")?,
            rhs_evals: whole(next()?, "counter")?,
        };
        let step = match next()? {
            0.0 => None,
            1.0 => {
                let (t0, h) = (next()?, next()?);
                let degree = whole(next()?, "dense output degree")? as usize;
                if degree > MAX_DEGREE {
                    return Err(StateError::Corrupt("dense output degree").into());
                }
                let mut coef = [VehicleState::zeros(); MAX_DEGREE + 1];
                for c in coef.iter_mut() {
                    *c = VehicleState::new(next()?, next()?, next()?);
                }
                Some(Dense { t0, h, degree, coef })
            }
            _ => return Err(StateError::Corrupt("step flag").into()),
        };
        if next().is_ok() {
            return Err(StateError::Size.into());
        }
        let finite = [omega_w, time, t, h, last_error].iter().chain(y.iter()).chain(f.iter()).all(|v| v.is_finite());
        // finite covers NaN, so h <= 0 is the only bad step left.
        if !finite || h <= 0.0 {
            return Err(StateError::NonPhysical.into());
        }
        options.validate()?;
        let model = VehicleModel::new(params)?;
        let control = Control { max_step: options.max_step, ..Control::default() };
        let integrator: Integrator<Dop853<3>, 3> =
            Integrator::resume(Checkpoint { t, y, f, h, stats, last_error }, tolerances(&options), control);
        Ok(VehicleSim { model, options, omega_w, time, integrator, step })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{QuarterVehicle, VehicleParams};

    #[test]
    fn a_restored_vehicle_continues_bit_identically_and_bad_bytes_are_refused() {
        let mut vehicle = QuarterVehicle::new(VehicleParams::default(), SolverOptions::default()).unwrap();
        vehicle.set_omega_w(100.0).unwrap();
        vehicle.advance_to(0.0371).unwrap();
        let bytes = vehicle.save_state();
        let mut restored = QuarterVehicle::restore_state(&bytes).unwrap();
        for v in [&mut vehicle, &mut restored] {
            v.set_omega_w(99.0).unwrap();
            v.advance_to(0.5).unwrap();
        }
        assert_eq!(vehicle.outputs(), restored.outputs());
        assert_eq!(restored.save_state(), vehicle.save_state());

        assert!(QuarterVehicle::restore_state(&bytes[..bytes.len() - 8]).is_err(), "truncated");
        let mut flipped = bytes.clone();
        flipped[40] ^= 1;
        assert_eq!(QuarterVehicle::restore_state(&flipped).unwrap_err(), SimError::BadState(StateError::Checksum));
        let mut corner = bytes.clone();
        corner[..8].copy_from_slice(b"BRKCORN\0");
        assert_eq!(QuarterVehicle::restore_state(&corner).unwrap_err(), SimError::BadState(StateError::NotAState));
    }
}
