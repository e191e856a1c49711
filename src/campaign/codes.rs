//! The campaign checks' finding codes (report.json's `checks[].code`; stable: JSON consumers
//! match on them). Each is listed, with its constant's path, in docs/json.md's table of
//! warning codes. Two are shared with `modes`: [`LOW_COHERENCE`] and [`FREQUENCY_SHIFT`], and one
//! with `frf`: [`HITS_REJECTED`], which the campaign check replaces by a finding that lists the
//! measurement's reasons and times.

pub use crate::frf::codes::HITS_REJECTED;
pub use crate::modal::codes::{FREQUENCY_SHIFT, LOW_COHERENCE};

/// The description has no geometry: shapes are listed by node number but not drawn.
pub const DOF_WITHOUT_NODE: &str = "dof-without-node";
/// A DOF pair was measured again: the later measurement is left out.
pub const MEASURED_TWICE: &str = "measured-twice";
/// H_ij against H_ji wherever both were measured: the rms difference over the band (info
/// below the tolerance, warning above).
pub const RECIPROCITY: &str = "reciprocity";
/// No FRF has its response and reference at one DOF, so the shapes are not scaled to modal
/// mass.
pub const NO_DRIVING_POINT: &str = "no-driving-point";
/// The driving point's receptance has a negative imaginary part at every mode, as it must.
pub const DRIVING_POINT: &str = "driving-point";
/// The driving point's receptance has the wrong sign at a mode: a sensor or the hammer points
/// the other way than the description says; its FRFs are left out.
pub const DRIVING_POINT_PHASE: &str = "driving-point-phase";
/// A channel has no unit, so one is assumed (once per measurement and channel).
pub const UNIT_ASSUMED: &str = "unit-assumed";
/// A measurement has no usable hit and is left out.
pub const NO_USABLE_HIT: &str = "no-usable-hit";
/// FRFs whose driving-point check failed are left out and the modes fitted again.
pub const LEFT_OUT: &str = "left-out";
/// A DOF is not measured against every column, so its row is left out of the modal fit.
pub const INCOMPLETE_ROW: &str = "incomplete-row";
/// No modes could be fitted (no complete set of FRFs, too few lines, or non-finite FRFs).
pub const NO_MODAL_FIT: &str = "no-modal-fit";
/// A pole's shape has a low modal phase collinearity: a computational mode, left out.
pub const LOW_MPC: &str = "low-mpc";
/// The LSCF fit found no modes, so peak picking on the first column gives them.
pub const MODAL_FIT_FALLBACK: &str = "modal-fit-fallback";
