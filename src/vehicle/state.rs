//! The quarter vehicle's complete state as portable bytes (what the vehicle FMU's
//! fmi2GetFMUstate keeps): little-endian numbers behind a magic word and a version, closed by a
//! checksum. Restoring gives a vehicle that continues bit-identically: parameters, options,
//! input, integrator and the current step's dense output are all inside.

use crate::sim::{SimError, SolverOptions};
use crate::sim::StateError;
use crate::solver::dop853::Dop853;
use crate::solver::{Checkpoint, Control, Dense, Integrator, Stats, MAX_DEGREE};

use super::sim::{tolerances, QuarterVehicle};
use super::{VehicleModel, VehicleParams, VehicleState};

const MAGIC: &[u8; 8] = b"QVEHICLE";
/// Bump when the layout changes; older bytes are then rejected, not misread.
pub const VEHICLE_STATE_VERSION: u64 = 1;

/// FNV-1a, 64 bit, as the corner's state: catches truncation and corruption.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

#[derive(Default)]
struct Writer(Vec<u8>);

impl Writer {
    fn f64s(&mut self, values: impl IntoIterator<Item = f64>) {
        values.into_iter().for_each(|v| self.0.extend_from_slice(&v.to_le_bytes()));
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take8(&mut self) -> Result<[u8; 8], StateError> {
        let slice = self.bytes.get(self.at..self.at + 8).ok_or(StateError::Truncated)?;
        self.at += 8;
        Ok(slice.try_into().expect("8 bytes"))
    }
    fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_le_bytes(self.take8()?))
    }
    fn u64(&mut self) -> Result<u64, StateError> {
        Ok(u64::from_le_bytes(self.take8()?))
    }
    fn vector(&mut self) -> Result<VehicleState, StateError> {
        Ok(VehicleState::new(self.f64()?, self.f64()?, self.f64()?))
    }
    fn stats(&mut self) -> Result<Stats, StateError> {
        Ok(Stats { accepted: self.u64()?, rejected: self.u64()?, rhs_evals: self.u64()? })
    }
}

impl QuarterVehicle {
    /// The whole state as versioned, checksummed bytes.
    pub fn save_state(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.0.extend_from_slice(MAGIC);
        w.u64(VEHICLE_STATE_VERSION);
        let params = &self.model.params;
        w.f64s(VehicleParams::names().iter().map(|name| params.get(name).unwrap_or(f64::NAN)));
        w.f64s([self.options.rtol, self.options.max_step]);
        w.u64(self.options.max_steps_per_advance);
        let it = self.integrator.checkpoint();
        w.f64s([self.omega_w, self.time, it.t]);
        w.f64s(it.y.iter().chain(it.f.iter()).copied());
        w.f64s([it.h, it.last_error]);
        [it.stats.accepted, it.stats.rejected, it.stats.rhs_evals].into_iter().for_each(|n| w.u64(n));
        match &self.step {
            None => w.u64(0),
            Some(dense) => {
                w.u64(1);
                w.f64s([dense.t0, dense.h]);
                w.u64(dense.degree as u64);
                w.f64s(dense.coef.iter().flat_map(|c| c.iter().copied()));
            }
        }
        let sum = checksum(&w.0);
        w.u64(sum);
        w.0
    }

    /// A vehicle from bytes of [`QuarterVehicle::save_state`]; wrong magic, version, size or
    /// checksum, or values the model rejects, give an error and no vehicle.
    pub fn restore_state(bytes: &[u8]) -> Result<QuarterVehicle, SimError> {
        if bytes.len() < MAGIC.len() + 16 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(StateError::NotAState.into());
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if checksum(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err(StateError::Checksum.into());
        }
        let mut r = Reader { bytes: body, at: MAGIC.len() };
        if r.u64()? != VEHICLE_STATE_VERSION {
            return Err(StateError::Corrupt("vehicle state version").into());
        }
        let mut params = VehicleParams::default();
        for name in VehicleParams::names() {
            params.set(name, r.f64()?)?;
        }
        let options = SolverOptions { rtol: r.f64()?, max_step: r.f64()?, max_steps_per_advance: r.u64()? };
        let (omega_w, time, t) = (r.f64()?, r.f64()?, r.f64()?);
        let (y, f) = (r.vector()?, r.vector()?);
        let (h, last_error, stats) = (r.f64()?, r.f64()?, r.stats()?);
        let step = match r.u64()? {
            0 => None,
            1 => {
                let (t0, h) = (r.f64()?, r.f64()?);
                let degree = r.u64()? as usize;
                if degree > MAX_DEGREE {
                    return Err(StateError::Corrupt("dense output degree").into());
                }
                let mut coef = [VehicleState::zeros(); MAX_DEGREE + 1];
                for c in coef.iter_mut() {
                    *c = r.vector()?;
                }
                Some(Dense { t0, h, degree, coef })
            }
            _ => return Err(StateError::Corrupt("step flag").into()),
        };
        if r.at != body.len() {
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
        Ok(QuarterVehicle { model, options, omega_w, time, integrator, step })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
