//! FMI 3.0: the C types now; the Co-Simulation and Model Exchange faces over
//! [`crate::model::Model`] come with their issues (their phase tables are in
//! [`crate::phases`] already).

pub mod types;
