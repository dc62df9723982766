//! The regime table (SPEC.md §6a).
