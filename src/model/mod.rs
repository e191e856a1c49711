//! Analytic SDOF/MDOF models and synthesis of recordings with known answers.
//!
//! - [`sdof`]: the single-degree-of-freedom oscillator m x'' + c x' + k x = F: natural and
//!   damped frequencies, damping ratio and case, free/impulse/step/harmonic responses, FRFs
//!   (receptance, mobility, accelerance), transmissibility, white-noise mean square.
//! - [`mdof`]: lumped M, C, K systems: the generalized symmetric eigenproblem (by Cholesky),
//!   normalizations, modal damping, poles, FRF matrix, impulse responses, free response by modal
//!   superposition.
//! - [`chain`]: builders for spring-mass chains and shear buildings.
//! - [`beam`]: a uniform Euler-Bernoulli beam by finite elements (free-free or hung on springs).
//! - [`synth`]: signals and test records (tones, chirps, noise, decays, hammer and shaker tests)
//!   as [`crate::Recording`]s, with the true modal parameters alongside.
//!
//! Units are SI throughout: kg, N/m, kg/s (N·s/m), s, rad/s (`omega`) or Hz (`f`).
//! The textbook (Downey, *Vibration Mechanics*) is the source of the formulas; equation numbers
//! are cited on the functions.

use thiserror::Error;

pub mod beam;
pub mod chain;
pub mod mdof;
pub mod sdof;
pub mod synth;

mod statespace;

pub use mdof::{Mdof, Modes, Normalization};
pub use sdof::{DampingCase, FrfForm, Sdof};

/// Errors from building or evaluating models and from synthesis settings.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A physical parameter out of its range (e.g. mass <= 0, zeta < 0, NaN).
    #[error("{name} must be {requirement}, got {value}")]
    BadParameter {
        name: &'static str,
        requirement: &'static str,
        value: f64,
    },
    /// A matrix that is not square.
    #[error("{name} matrix is not square: {rows} rows, but row {row} has {cols} entries")]
    NotSquare {
        name: &'static str,
        rows: usize,
        row: usize,
        cols: usize,
    },
    /// Matrices of different sizes.
    #[error("{name} matrix is {got}x{got} but the mass matrix is {expected}x{expected}")]
    SizeMismatch {
        name: &'static str,
        got: usize,
        expected: usize,
    },
    /// A matrix that must be symmetric is not.
    #[error("{name} matrix is not symmetric: entry ({row},{col}) is {a} but ({col},{row}) is {b}")]
    NotSymmetric {
        name: &'static str,
        row: usize,
        col: usize,
        a: f64,
        b: f64,
    },
    /// The mass matrix has no Cholesky factor.
    #[error("mass matrix is not positive definite (every mode needs mass)")]
    MassNotPositiveDefinite,
    /// The stiffness matrix has a clearly negative eigenvalue.
    #[error(
        "stiffness matrix is not positive semi-definite: eigenvalue {eigenvalue} (unstable system)"
    )]
    StiffnessNotPositiveSemiDefinite { eigenvalue: f64 },
    /// A non-finite entry.
    #[error("{name} matrix entry ({row},{col}) is not a finite number")]
    NotFinite {
        name: &'static str,
        row: usize,
        col: usize,
    },
    /// An empty matrix.
    #[error("{name} matrix is empty")]
    Empty { name: &'static str },
    /// A degree of freedom index outside the model.
    #[error("degree of freedom {dof} does not exist; the model has {count} (numbered 1..={count})")]
    DofOutOfRange { dof: usize, count: usize },
    /// A singular dynamic stiffness (excitation exactly at an undamped resonance).
    #[error("dynamic stiffness is singular at {omega_rad_s} rad/s (undamped resonance)")]
    Singular { omega_rad_s: f64 },
    /// Parsing a matrix from text failed.
    #[error("{name} matrix: row {row}, entry {col}: '{text}' is not a number")]
    Parse {
        name: &'static str,
        row: usize,
        col: usize,
        text: String,
    },
    /// Synthesis settings that cannot be honoured.
    #[error("{0}")]
    BadSettings(String),
}

/// Checks that `value` is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::BadParameter {
            name,
            requirement: "a positive finite number",
            value,
        })
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ModelError::BadParameter {
            name,
            requirement: "a finite number >= 0",
            value,
        })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::BadParameter {
            name,
            requirement: "a finite number",
            value,
        })
    }
}
