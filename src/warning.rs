//! Warnings carried in results and in every JSON document's `warnings` list.

use serde::Serialize;

/// A non-fatal finding about the input or a result: a stable machine-readable `code` and a
/// message a person can act on.
///
/// ```
/// let w = modalkit::Warning::new("non-uniform-sampling", "time step jitter 3% of the median step");
/// assert_eq!(w.code, "non-uniform-sampling");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Warning {
    pub code: String,
    pub message: String,
}

impl Warning {
    pub fn new(code: impl Into<String>, message: impl Into<String>) -> Self {
        Warning {
            code: code.into(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.code, self.message)
    }
}
