//! The FRF estimators' warning codes (stable: JSON consumers match on them). Each is listed,
//! with its constant's path, in docs/json.md's table of warning codes.

/// A mode (of interest, or found later) lies above the band the accepted hits excited (their
/// smallest -10 dB force bandwidth). One code and one text
/// ([`crate::frf::mode_above_bandwidth`]) for `frf`, `modes` and the report.
pub const MODE_ABOVE_BANDWIDTH: &str = "mode-above-bandwidth";
/// The accepted hits excite less than [`crate::frf::BANDWIDTH_WARNING_FRACTION`] of the
/// Nyquist band (the report rewords it against the modes it found).
pub const HIT_BANDWIDTH: &str = "hit-bandwidth";
/// Multiple-input FRF: strongly correlated inputs, so the input spectral matrix is
/// ill-conditioned and its inverse amplifies noise.
pub const MIMO_CORRELATED_INPUTS: &str = "mimo-correlated-inputs";
/// A Hann window on impact frames distorts the pulse and the early response.
pub const HANN_ON_IMPACT: &str = "hann-on-impact";
/// Some hits were rejected (double hit, overload, ...); the FRF averages the others.
pub const HITS_REJECTED: &str = "hits-rejected";
/// The response has not decayed by the end of the frame: leakage (a warning, and an accepted
/// hit's caution in the hit log).
pub const RESPONSE_NOT_DECAYED: &str = "response-not-decayed";
/// Hit log (`hits[].reason`): the hit passed every check and went into the average.
pub const HIT_OK: &str = "ok";
/// Hit log: a second impact inside the frame; the hit is rejected.
pub const DOUBLE_HIT: &str = "double-hit";
/// Hit log: the force or a response reached its range (clipped); the hit is rejected.
pub const OVERLOAD: &str = "overload";
/// Hit log: the frame holds no impact pulse.
pub const NO_IMPACT: &str = "no-impact";
/// Hit log: the peak force is far below the median hit's; the hit is rejected.
pub const WEAK_HIT: &str = "weak-hit";
/// Hit log: the hit's FRF differs from the other hits' beyond the limit; it is rejected.
pub const OUTLIER: &str = "outlier";
/// The exponential window adds damping to every mode (the message gives the correction).
pub const EXPONENTIAL_WINDOW_DAMPING: &str = "exponential-window-damping";
