//! The damping estimators' warning codes (stable: JSON consumers match on them). Each is
//! listed, with its constant's path, in docs/json.md's table of warning codes.

/// Fewer than [`crate::damping::half_power::MIN_LINES_IN_BAND`] lines inside the half-power
/// band: the estimate is biased.
pub const HALF_POWER_FEW_LINES: &str = "half-power-few-lines";
/// ln peak is not a straight line: not one clean exponential decay.
pub const POOR_EXPONENTIAL_FIT: &str = "poor-exponential-fit";
/// The band-pass is too narrow against the mode's half-power width: the filter's own decay
/// mixes in.
pub const BAND_TOO_NARROW: &str = "band-too-narrow";
/// The time-domain fit and the ln peak fit disagree beyond their intervals.
pub const ESTIMATES_DISAGREE: &str = "estimates-disagree";
/// The time-domain refinement failed; the ln peak fit is reported.
pub const NO_TIME_DOMAIN_FIT: &str = "no-time-domain-fit";
/// No half-power estimate on the record's spectrum (the message says why).
pub const NO_HALF_POWER_ESTIMATE: &str = "no-half-power-estimate";
/// No Hilbert-envelope estimate (the message says why).
pub const NO_ENVELOPE_ESTIMATE: &str = "no-envelope-estimate";
/// zeta changes with amplitude over the decay's successive windows.
pub const AMPLITUDE_DEPENDENT_DAMPING: &str = "amplitude-dependent-damping";
/// The damping an exponential window added was removed (the statement gives the numbers).
pub const EXPONENTIAL_WINDOW_CORRECTED: &str = "exponential-window-corrected";
/// The spectrum shows several modes; one is analysed, in an automatic band.
pub const SEVERAL_MODES: &str = "several-modes";
