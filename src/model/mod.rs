//! Physics only.
