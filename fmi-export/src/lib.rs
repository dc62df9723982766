//! The FMI layer shared by every FMU of the workspace.

pub mod phases;
