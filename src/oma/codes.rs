//! Operational modal analysis' warning codes (stable: JSON consumers match on them). Each is
//! listed, with its constant's path, in docs/json.md's table of warning codes.

/// EFDD: a mode's SDOF bell spans few lines, so its damping rests on few lines.
pub const EFDD_NARROW_BELL: &str = "efdd-narrow-bell";
/// FDD: the second singular value is close to the first: two modes share the peak.
pub const OMA_CLOSE_MODES: &str = "oma-close-modes";
/// Lines that look like harmonic excitation are not reported as modes.
pub const OMA_HARMONIC: &str = "oma-harmonic";
