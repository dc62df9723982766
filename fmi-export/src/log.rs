//! Logging: where messages go (the importer's callback, behind the C layer) and which debug
//! categories are switched on. Errors, discards and warnings always reach the importer; debug
//! messages (status OK) only in the categories switched on.

use crate::model::Rejection;
use crate::status::Status;
use crate::variables::Description;

/// Where log messages go.
pub trait LogSink: Send {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// An instance's logger: its sink and the categories switched on.
pub struct Logger {
    sink: Box<dyn LogSink>,
    description: &'static Description,
    /// One bit per category of the model description.
    enabled: u64,
}

impl Logger {
    pub fn new(sink: Box<dyn LogSink>, description: &'static Description, logging_on: bool) -> Logger {
        let enabled = if logging_on { description.all_categories() } else { 0 };
        Logger { sink, description, enabled }
    }

    /// Is the debug category `category` switched on? (One test on the hot path of every
    /// call while all are off.)
    pub fn logs(&self, category: &str) -> bool {
        self.enabled != 0 && self.description.category_bit(category).is_some_and(|bit| self.enabled & bit != 0)
    }

    pub fn log(&self, status: Status, category: &str, message: &str) {
        if status > Status::Ok || self.logs(category) {
            self.sink.log(status, category, message);
        }
    }

    /// Switches the listed categories (all when none are listed) on or off, all or none.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), Rejection> {
        let all = self.description.all_categories();
        let mut enabled = if categories.is_empty() {
            if on {
                all
            } else {
                0
            }
        } else {
            self.enabled
        };
        for name in categories {
            let bit = self.description.category_bit(name).ok_or_else(|| {
                format!("unknown log category \"{name}\" (known: {})", self.description.log_categories.join(", "))
            })?;
            enabled = if on { enabled | bit } else { enabled & !bit };
        }
        self.enabled = enabled;
        Ok(())
    }
}
