//! FMU state bytes: what the FMI layer adds to the engine's own versioned state (the
//! instance's phase, experiment setup, inputs not yet applied, status flags), little-endian
//! behind a magic word and a version, closed by a CRC-32. The engine's bytes inside carry
//! parameters, inputs, integrator and segment with their own version and checksum.

use brake_corner::model::Inputs;
use brake_corner::sim::Simulation;

use crate::crc32::crc32;

const MAGIC: &[u8; 8] = b"BCFMU2S\0";
/// Bump when the layout changes; older bytes are then rejected, not misread.
pub const FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = MAGIC.len() + 4;
/// Phase, flags and six numbers.
const META_LEN: usize = 1 + 1 + 6 * 8;

/// The phases an FMU state can be taken in (and is restored to).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SavedPhase {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 3,
    Terminated = 4,
}

impl SavedPhase {
    fn from_code(code: u8) -> Option<Self> {
        [Self::Instantiated, Self::InitializationMode, Self::StepComplete, Self::Terminated]
            .into_iter()
            .find(|p| *p as u8 == code)
    }
}

/// The FMI layer's part of a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Meta {
    pub phase: SavedPhase,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    /// Inputs as last set by the importer (applied at the next doStep).
    pub inputs: Inputs,
    pub last_successful_time: f64,
}

pub fn encode(meta: &Meta, sim: &Simulation) -> Vec<u8> {
    let engine = sim.save_state();
    let mut out = Vec::with_capacity(HEADER_LEN + META_LEN + 8 + engine.len() + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.push(meta.phase as u8);
    out.push(meta.stop_time.is_some() as u8 | (meta.tolerance.is_some() as u8) << 1);
    for v in [
        meta.start_time,
        meta.stop_time.unwrap_or(0.0),
        meta.tolerance.unwrap_or(0.0),
        meta.inputs.p_r,
        meta.inputs.t_ext,
        meta.last_successful_time,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&(engine.len() as u64).to_le_bytes());
    out.extend_from_slice(&engine);
    let sum = crc32(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

fn f64_at(bytes: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"))
}

/// Checks everything (size, magic, version, checksum, the engine's own checks) before
/// returning a simulation.
pub fn decode(bytes: &[u8]) -> Result<(Meta, Simulation), String> {
    let fixed = HEADER_LEN + META_LEN + 8;
    if bytes.len() < fixed + 4 || &bytes[..MAGIC.len()] != MAGIC {
        return Err(format!("not a BrakeCorner FMU state ({} bytes, bad magic or too short)", bytes.len()));
    }
    let version = u32::from_le_bytes(bytes[MAGIC.len()..HEADER_LEN].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(format!("FMU state format version {version}; this FMU reads version {FORMAT_VERSION}"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    if crc32(body) != u32::from_le_bytes(tail.try_into().expect("4 bytes")) {
        return Err("FMU state checksum mismatch (truncated or corrupted bytes)".into());
    }
    let phase = SavedPhase::from_code(body[HEADER_LEN]).ok_or("FMU state with an unknown phase")?;
    let flags = body[HEADER_LEN + 1];
    let number = |i: usize| f64_at(body, HEADER_LEN + 2 + 8 * i);
    let engine_len = u64::from_le_bytes(body[fixed - 8..fixed].try_into().expect("8 bytes"));
    if engine_len != (body.len() - fixed) as u64 {
        return Err(format!("FMU state size {} does not match its engine part of {engine_len} bytes", bytes.len()));
    }
    let meta = Meta {
        phase,
        start_time: number(0),
        stop_time: (flags & 1 != 0).then(|| number(1)),
        tolerance: (flags & 2 != 0).then(|| number(2)),
        inputs: Inputs { p_r: number(3), t_ext: number(4) },
        last_successful_time: number(5),
    };
    let finite = [meta.start_time, meta.last_successful_time, meta.inputs.p_r, meta.inputs.t_ext]
        .into_iter()
        .chain(meta.stop_time)
        .chain(meta.tolerance)
        .all(f64::is_finite);
    if !finite {
        return Err("FMU state with non-finite times or inputs".into());
    }
    let sim = Simulation::restore_state(&body[fixed..]).map_err(|e| format!("engine {e}"))?;
    Ok((meta, sim))
}

#[cfg(test)]
mod tests {
    use super::*;
    use brake_corner::model::Params;
    use brake_corner::sim::SolverOptions;

    fn sample() -> (Meta, Simulation) {
        let mut sim = Simulation::new(Params::paper(), SolverOptions::default()).unwrap();
        sim.advance_to(0.37).unwrap();
        let meta = Meta {
            phase: SavedPhase::StepComplete,
            start_time: 0.0,
            stop_time: Some(21.0),
            tolerance: None,
            inputs: Inputs { p_r: 1.5e5, t_ext: -2.0 },
            last_successful_time: 0.37,
        };
        (meta, sim)
    }

    #[test]
    fn round_trip_continues_bit_identically() {
        let (meta, mut sim) = sample();
        let bytes = encode(&meta, &sim);
        let (back, mut restored) = decode(&bytes).unwrap();
        assert_eq!(back, meta);
        sim.advance_to(1.0).unwrap();
        restored.advance_to(1.0).unwrap();
        assert_eq!(sim.outputs().values().map(f64::to_bits), restored.outputs().values().map(f64::to_bits));
    }

    #[test]
    fn damaged_bytes_are_rejected() {
        let (meta, sim) = sample();
        let bytes = encode(&meta, &sim);
        assert!(decode(&bytes[..bytes.len() - 1]).is_err(), "truncated");
        assert!(decode(&bytes[..20]).is_err(), "short");
        assert!(decode(b"").is_err(), "empty");
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 0x40;
        assert!(decode(&flipped).unwrap_err().contains("checksum"));
        let mut version = bytes.clone();
        version[MAGIC.len()] = 9;
        assert!(decode(&version).unwrap_err().contains("version"));
    }
}
