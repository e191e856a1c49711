//! Peak picking's and `modes`' warning codes, and the codes of the candidates (peaks that are
//! not modes), stable: JSON consumers match on them. Each is listed, with its constant's path,
//! in docs/json.md's table of warning codes.

/// An output's unit is not a motion unit, so peak picking assumes an accelerometer
/// (accelerance). The one code for this condition: `modes` and the report use it.
pub const FRF_FORM_ASSUMED: &str = "frf-form-assumed";
/// No mode was found (no peak passed the tests, or no stable LSCF pole cluster).
pub const NO_MODES: &str = "no-modes";
/// Two modes lie so close that their half-power bands overlap; both carry it.
pub const CLOSELY_SPACED_MODES: &str = "closely-spaced-modes";
/// The magnitude does not fall to peak/sqrt(2) on both sides: no half-power zeta.
pub const HALF_POWER_NOT_FOUND: &str = "half-power-not-found";
/// A mode sits on a mains harmonic (reported: its peak is wider than a mains line).
pub const MODE_AT_MAINS_FREQUENCY: &str = "mode-at-mains-frequency";
/// The exponential window's damping exceeds the measured one, so that zeta is not reported.
pub const WINDOW_DAMPING_EXCEEDS_MEASURED: &str = "window-damping-exceeds-measured";
/// The half-power and SDOF-fit zeta of a mode differ beyond the tolerance.
pub const DAMPING_ESTIMATES_DISAGREE: &str = "damping-estimates-disagree";
/// A peak is explained much better by two modes than by one.
pub const POSSIBLE_MERGED_MODES: &str = "possible-merged-modes";
/// A single-mode fit of the peak leaves a large misfit.
pub const SDOF_FIT_POOR: &str = "sdof-fit-poor";
/// The shape differs between the half-power points: more than one mode under the peak.
pub const SHAPE_CHANGES_ACROSS_PEAK: &str = "shape-changes-across-peak";
/// The searched frequency range holds fewer than three lines.
pub const EMPTY_RANGE: &str = "empty-range";
/// A peak within the minimum separation of a stronger one was dropped.
pub const PEAK_DROPPED_CLOSE: &str = "peak-dropped-close";
/// More peaks passed the tests than the maximum number of modes.
pub const MAX_MODES_REACHED: &str = "max-modes-reached";
/// A mode coincides with a mains line in the response spectrum.
pub const MODE_NEAR_MAINS_LINE: &str = "mode-near-mains-line";
/// Peaks failed the quality gates and are listed as candidates, not modes.
pub const PEAKS_NOT_MODES: &str = "peaks-not-modes";
/// One output: every shape is 1, so the auto-MAC cannot tell modes apart.
pub const MAC_UNINFORMATIVE: &str = "mac-uninformative";
/// A peak on a mains line, not reported as a mode (a warning and a candidate's code).
pub const MAINS_LINE: &str = "mains-line";
/// A mode's frequency moved beyond the flag limit
/// ([`crate::modal::FREQUENCY_SHIFT_FLAG_PERCENT`]) from the baseline's (`modes --compare`),
/// or from the other points' (a campaign finding).
pub const FREQUENCY_SHIFT: &str = "frequency-shift";
/// Candidate: the peak failed the quality gates (the reason lists them with values).
pub const QUALITY_GATES: &str = "quality-gates";
/// Candidate: the coherence at the peak is too low; campaign finding: an FRF's mean coherence
/// over the fitted band is too low, so it is left out of the fit.
pub const LOW_COHERENCE: &str = "low-coherence";
/// Candidate: the peak lies within the minimum separation of a stronger one.
pub const TOO_CLOSE: &str = "too-close";
/// Candidate: the peak came after the maximum number of modes was reached.
pub const BEYOND_MAX_MODES: &str = "beyond-max-modes";
/// Candidate: the detection rejected the peak for another reason (the reason says which).
pub const REJECTED: &str = "rejected";
