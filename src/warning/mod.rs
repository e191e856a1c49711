//! Warnings carried in results and in every JSON document's `warnings` list.

use serde::Serialize;

pub mod codes;

/// How serious a finding is (the sampling checks and the campaign checks): `info`, `warning`
/// or `error` in JSON, ordered from the least serious.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Worth knowing; does not change a check's status, and the results stand as they are.
    Info,
    /// The results are usable but may be misleading where the message says (also a document
    /// warning).
    Warning,
    /// The input cannot give a trustworthy result where the message says (also a document
    /// warning).
    Error,
}

/// A non-fatal finding about the input or a result: a stable machine-readable `code` and a
/// message a person can act on.
///
/// ```
/// let w = modalkit::Warning::new("non-uniform-sampling", "time step jitter 3% of the median step");
/// assert_eq!(w.code, "non-uniform-sampling");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Warning {
    /// Stable machine-readable code, kebab-case (`few-averages`, `clipping`).
    pub code: String,
    /// What was found, in words, with the numbers.
    pub message: String,
}

impl Warning {
    /// A warning with `code` and `message`.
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

/// A [`codes::NON_FINITE_RESULT`] warning when any of `values` is NaN or infinite: `what` names the
/// result (e.g. "channel 'acc': mean"). JSON prints such numbers as `null`, so the warning
/// is the only trace of them.
///
/// ```
/// use modalkit::warning::non_finite;
/// assert!(non_finite("psd of 'acc'", [1.0, 2.0]).is_none());
/// let w = non_finite("psd of 'acc'", [1.0, f64::NAN, f64::INFINITY]).unwrap();
/// assert_eq!(w.code, "non-finite-result");
/// assert!(w.message.contains("2 of 3 values"), "{}", w.message);
/// ```
pub fn non_finite(what: &str, values: impl IntoIterator<Item = f64>) -> Option<Warning> {
    let (mut bad, mut all) = (0usize, 0usize);
    for v in values {
        all += 1;
        if !v.is_finite() {
            bad += 1;
        }
    }
    (bad > 0).then(|| {
        Warning::new(
            codes::NON_FINITE_RESULT,
            format!(
                "{what}: {bad} of {all} values are not finite numbers (NaN or infinite; null in \
                 JSON): the data or the settings overflow double precision; rescale the data \
                 or choose settings in a physical range"
            ),
        )
    })
}
