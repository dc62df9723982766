//! The status every FMI call returns, for both versions.

/// fmi2Status / fmi3Status with the standard's codes. fmi2Pending is not here: the layer's
/// steps are synchronous (see [`crate::phases::Internal::StepPending`] for the table's side of it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}
