//! The Welch engine's warning codes (stable: JSON consumers match on them). Each is listed,
//! with its constant's path, in docs/json.md's table of warning codes.

/// One segment or hit was averaged, so the coherence is identically 1 and carries no
/// information. The one code for this condition: the Welch coherence, the FRF estimate and
/// `modes` (which adds it only when the FRF it reads does not already carry it).
pub const COHERENCE_ONE_AVERAGE: &str = "coherence-one-average";
/// `nperseg` was longer than the record and was shortened to it (as scipy does); its one
/// text is [`crate::spectral::nperseg_reduced`].
pub const NPERSEG_REDUCED: &str = "nperseg-reduced";
/// Fewer than [`crate::commands::welch::FEW_AVERAGES`] averages: each spectral line carries
/// a large random error.
pub const FEW_AVERAGES: &str = "few-averages";
