//! The stepping engine.
