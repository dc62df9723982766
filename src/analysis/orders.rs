//! Order tracks from the STFT and the known rotor speed (SPEC.md §6).
