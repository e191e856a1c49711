//! The warning codes the command layer raises itself (stable: JSON consumers match on them).
//! Each is listed, with its constant's path, in docs/json.md's table of warning codes.

/// `damping` with `all_modes`: one mode could not be analysed (the others were).
pub const MODE_NOT_ANALYSED: &str = "mode-not-analysed";
/// `damping`: the sampling checks could not run on the record.
pub const SAMPLING_CHECK_FAILED: &str = "sampling-check-failed";
/// `autocorr`: the largest lag asked for is at least the record length; N-1 is used.
pub const MAX_LAG_REDUCED: &str = "max-lag-reduced";
