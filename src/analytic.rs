//! Quasi-linear closed-form response and envelope (SPEC.md §7).
