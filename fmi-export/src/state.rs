//! The FMU state envelope: what the layer adds to a model's own state bytes (the instance's
//! phase, the experiment, the input values as last set, the last successful time),
//! little-endian behind a magic word (the model's, from its GUID) and a format version, closed
//! by a CRC-32. The model's bytes inside carry whatever the model needs, with its own checks.
//!
//! Layout: magic 8, version 4, phase 1, flags 1, start, stop and tolerance time f64, one f64
//! per input variable, last successful time f64, model length u64, model bytes, CRC-32.

use crate::crc32::crc32;
use crate::model::{Experiment, Rejection};
use crate::phases::Phase;
use crate::variables::Description;
use state_bytes::{Reader, Writer};

/// Bump when the layout changes; older bytes are then rejected, not misread.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC_LEN: usize = 8;
const HEADER_LEN: usize = MAGIC_LEN + 4;

/// The phases an FMU state can be taken in (and is restored to), with their codes in the bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SavedPhase {
    Instantiated = 1,
    InitializationMode = 2,
    /// FMI 2.0 Co-Simulation.
    StepComplete = 3,
    Terminated = 4,
    /// FMI 3.0 Co-Simulation.
    StepMode = 5,
    /// FMI 3.0.
    EventMode = 6,
}

const SAVED_PHASES: [SavedPhase; 6] = [
    SavedPhase::Instantiated,
    SavedPhase::InitializationMode,
    SavedPhase::StepComplete,
    SavedPhase::Terminated,
    SavedPhase::StepMode,
    SavedPhase::EventMode,
];

impl From<SavedPhase> for Phase {
    fn from(saved: SavedPhase) -> Phase {
        match saved {
            SavedPhase::Instantiated => Phase::Instantiated,
            SavedPhase::InitializationMode => Phase::InitializationMode,
            SavedPhase::StepComplete => Phase::StepComplete,
            SavedPhase::Terminated => Phase::Terminated,
            SavedPhase::StepMode => Phase::StepMode,
            SavedPhase::EventMode => Phase::EventMode,
        }
    }
}

impl TryFrom<Phase> for SavedPhase {
    type Error = Rejection;

    fn try_from(phase: Phase) -> Result<SavedPhase, Rejection> {
        SAVED_PHASES
            .into_iter()
            .find(|saved| Phase::from(*saved) == phase)
            .ok_or_else(|| format!("no FMU state can be taken in phase {phase:?}"))
    }
}

/// The layer's part of a state.
#[derive(Clone, Debug, PartialEq)]
pub struct Meta {
    pub phase: SavedPhase,
    pub experiment: Experiment,
    /// The input variables' values in table order, as last set by the importer.
    pub inputs: Vec<f64>,
    pub last_successful_time: f64,
}

/// The model's magic word: states of another model are refused before anything is read.
fn magic(description: &Description) -> [u8; MAGIC_LEN] {
    let mut magic = *b"FMUS\0\0\0\0";
    magic[4..].copy_from_slice(&crc32(description.guid.as_bytes()).to_le_bytes());
    magic
}

/// Flags and numbers between the header and the model's length.
fn meta_len(inputs: usize) -> usize {
    1 + 1 + (4 + inputs) * 8
}

pub fn encode(description: &Description, meta: &Meta, model: &[u8]) -> Vec<u8> {
    let mut out = Writer::starting_with(&magic(description));
    out.u32(FORMAT_VERSION);
    let e = &meta.experiment;
    out.bytes(&[meta.phase as u8, e.stop_time.is_some() as u8 | (e.tolerance.is_some() as u8) << 1]);
    let numbers = [e.start_time, e.stop_time.unwrap_or(0.0), e.tolerance.unwrap_or(0.0)]
        .into_iter()
        .chain(meta.inputs.iter().copied())
        .chain([meta.last_successful_time]);
    numbers.for_each(|v| out.f64(v));
    out.u64(model.len() as u64);
    out.bytes(model);
    let sum = crc32(out.written());
    out.u32(sum);
    out.into_bytes()
}

/// Checks the envelope (size, magic, version, checksum, finite numbers) and returns the
/// layer's part and the model's bytes, which the model checks itself.
pub fn decode<'a>(description: &Description, inputs: usize, bytes: &'a [u8]) -> Result<(Meta, &'a [u8]), Rejection> {
    let fixed = HEADER_LEN + meta_len(inputs) + 8;
    if bytes.len() < fixed + 4 || bytes[..MAGIC_LEN] != magic(description) {
        return Err(format!(
            "not a {} FMU state ({} bytes, bad magic or too short)",
            description.model_identifier,
            bytes.len()
        ));
    }
    let mut header = Reader::new(&bytes[MAGIC_LEN..]);
    let version = header.u32().expect("length checked");
    if version != FORMAT_VERSION {
        return Err(format!("FMU state format version {version}; this FMU reads version {FORMAT_VERSION}"));
    }
    let (body, tail) = bytes.split_at(bytes.len() - 4);
    if crc32(body) != Reader::new(tail).u32().expect("4 bytes") {
        return Err("FMU state checksum mismatch (truncated or corrupted bytes)".into());
    }
    let mut r = Reader::new(&body[HEADER_LEN..]);
    let [phase, flags] = r.take().expect("length checked");
    let phase = SAVED_PHASES.into_iter().find(|p| *p as u8 == phase).ok_or("FMU state with an unknown phase")?;
    let mut number = || r.f64().expect("length checked");
    let (start_time, stop_time, tolerance) = (number(), number(), number());
    let inputs: Vec<f64> = (0..inputs).map(|_| number()).collect();
    let last_successful_time = number();
    let model_len = r.u64().expect("length checked");
    if model_len != (body.len() - fixed) as u64 {
        return Err(format!("FMU state size {} does not match its model part of {model_len} bytes", bytes.len()));
    }
    let meta = Meta {
        phase,
        experiment: Experiment {
            start_time,
            stop_time: (flags & 1 != 0).then_some(stop_time),
            tolerance: (flags & 2 != 0).then_some(tolerance),
        },
        inputs,
        last_successful_time,
    };
    let e = &meta.experiment;
    let finite = [e.start_time, meta.last_successful_time]
        .into_iter()
        .chain(meta.inputs.iter().copied())
        .chain(e.stop_time)
        .chain(e.tolerance)
        .all(f64::is_finite);
    if !finite {
        return Err("FMU state with non-finite times or inputs".into());
    }
    Ok((meta, &body[fixed..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    static DESCRIPTION: Description = Description {
        guid: "{test}",
        model_identifier: "Test",
        log_categories: &[],
        default_stop_time: None,
        default_step_size: None,
        default_tolerance: None,
        variables: &[],
        row_of_vr: &[],
        model_exchange: false,
        continuous_states: 0,
        event_indicators: 0,
    };

    fn sample() -> Meta {
        Meta {
            phase: SavedPhase::StepComplete,
            experiment: Experiment { start_time: 0.5, stop_time: Some(21.0), tolerance: None },
            inputs: vec![1.5e5, -2.0],
            last_successful_time: 0.87,
        }
    }

    #[test]
    fn round_trip_gives_back_meta_and_model_bytes() {
        let bytes = encode(&DESCRIPTION, &sample(), b"model bytes");
        let (meta, model) = decode(&DESCRIPTION, 2, &bytes).unwrap();
        assert_eq!((meta, model), (sample(), &b"model bytes"[..]));
    }

    #[test]
    fn damaged_bytes_are_rejected() {
        let bytes = encode(&DESCRIPTION, &sample(), b"model bytes");
        assert!(decode(&DESCRIPTION, 2, &bytes[..bytes.len() - 1]).is_err(), "truncated");
        assert!(decode(&DESCRIPTION, 2, &bytes[..20]).is_err(), "short");
        assert!(decode(&DESCRIPTION, 2, b"").is_err(), "empty");
        assert!(decode(&DESCRIPTION, 3, &bytes).is_err(), "another number of inputs");
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 0x40;
        assert!(decode(&DESCRIPTION, 2, &flipped).unwrap_err().contains("checksum"));
        let mut version = bytes.clone();
        version[MAGIC_LEN] = 9;
        assert!(decode(&DESCRIPTION, 2, &version).unwrap_err().contains("version"));
        let other = Description { guid: "{other}", ..DESCRIPTION };
        assert!(decode(&other, 2, &bytes).unwrap_err().contains("magic"), "another model's state");
    }

    #[test]
    fn only_the_savable_phases_convert() {
        for saved in SAVED_PHASES {
            assert_eq!(SavedPhase::try_from(Phase::from(saved)), Ok(saved));
        }
        assert!(SavedPhase::try_from(Phase::StepFailed).is_err());
        assert!(SavedPhase::try_from(Phase::Error).is_err());
    }
}
