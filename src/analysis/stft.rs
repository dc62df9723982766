//! Short-time Fourier transform (SPEC.md §6, Eq 1).
