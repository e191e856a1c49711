//! The codes of warnings that any module can raise (stable: JSON consumers match on them).
//! Listed, with the constant's path, in docs/json.md's table of warning codes.

/// A result holds values that are not finite numbers (written as `null` in JSON).
pub const NON_FINITE_RESULT: &str = "non-finite-result";
