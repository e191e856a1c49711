//! The report's own warning codes (stable: JSON consumers match on them). Each is listed,
//! with its constant's path, in docs/json.md's table of warning codes.

/// The FRF step failed; the message says why.
pub const FRF_FAILED: &str = "frf-failed";
/// The LSCF step failed; the message says why.
pub const LSCF_FAILED: &str = "lscf-failed";
/// LSCF found no stable pole cluster, so the peak-picked modes are not confirmed.
pub const LSCF_NO_MODES: &str = "lscf-no-modes";
/// FDD and SSI agree on no mode.
pub const OMA_NO_AGREEMENT: &str = "oma-no-agreement";
