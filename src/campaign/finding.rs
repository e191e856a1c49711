//! One finding of a campaign's checks ([`Check`], with its [`Severity`]): its own file, since
//! the matrix, the modal fit and the checks all report findings.

use serde::Serialize;

/// How serious a finding is: one scale for the campaign checks and the sampling checks.
pub use crate::warning::Severity;

/// One finding: `{code, severity, message, node, measurement}` in report.json.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Check {
    /// Stable code of the finding (`reciprocity`, `driving-point-phase`, ...).
    pub code: String,
    /// How serious it is.
    pub severity: Severity,
    /// A sentence naming the node, measurement or mode it is about.
    pub message: String,
    /// The node it is about, when it is about one.
    pub node: Option<i64>,
    /// The measurement's `file` as written, when it is about one.
    pub measurement: Option<String>,
}

impl Check {
    /// A finding about `node` and/or `measurement` (its file as written), when it is about one.
    pub fn new(
        code: &str,
        severity: Severity,
        message: String,
        node: Option<i64>,
        measurement: Option<&str>,
    ) -> Check {
        Check {
            code: code.to_string(),
            severity,
            message,
            node,
            measurement: measurement.map(str::to_string),
        }
    }
}
