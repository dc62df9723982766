//! The guard of every C call of both faces: logCalls, the phase check, the model's rejection
//! logged as fmiError without a transition, a caught panic leading to the error phase.

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::log::Logger;
use crate::model::Rejection;
use crate::phases::Function;
use crate::status::Status;

/// An instance of either face as the C layer guards its calls.
pub trait Guarded {
    fn logger(&self) -> &Logger;

    fn log(&self, status: Status, category: &str, message: &str) {
        self.logger().log(status, category, message);
    }

    fn logs(&self, category: &str) -> bool {
        self.logger().logs(category)
    }

    /// Is `function` allowed in the current phase?
    fn check_phase(&self, function: Function) -> Result<(), Rejection>;
    /// The phase table's transition of `function` having returned `status`.
    fn transition(&mut self, function: Function, status: Status);
}

/// Runs `body` on `instance` (after logCalls and the phase check for `function`, where
/// `checked`), catching panics: a rejection is logged and gives `Err(Status::Error)` without a
/// transition, a panic leads to the error phase.
pub fn guarded<I: Guarded, T>(
    instance: &mut I,
    function: Function,
    checked: bool,
    body: impl FnOnce(&mut I) -> Result<T, Rejection>,
) -> Result<T, Status> {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if checked {
            if instance.logs("logCalls") {
                instance.log(Status::Ok, "logCalls", function.name());
            }
            instance.check_phase(function)?;
        }
        body(instance)
    }));
    let message = match outcome {
        Ok(Ok(value)) => return Ok(value),
        Ok(Err(reason)) => format!("{function}: {reason}"),
        Err(payload) => {
            instance.transition(function, Status::Error);
            let why = panic_message(&*payload);
            format!("{function}: internal error ({why}); the instance is in the error phase")
        }
    };
    instance.log(Status::Error, "logStatusError", &message);
    Err(Status::Error)
}

/// The message of a caught panic.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without message".into())
}

// ---- FMU states: the handles and bytes of the six state functions of both faces -------------
