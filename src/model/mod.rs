//! Analytic SDOF/MDOF models and synthesis of recordings with known answers.
//!
//! - [`Sdof`]: the single-degree-of-freedom oscillator m x'' + c x' + k x = F: natural and
//!   damped frequencies, damping ratio and case, free/impulse/step/harmonic responses, FRFs
//!   (receptance, mobility, accelerance), transmissibility, white-noise mean square.
//! - [`Mdof`]: lumped M, C, K systems: the generalized symmetric eigenproblem (by Cholesky),
//!   normalizations, modal damping, poles, FRF matrix, impulse responses, free response by modal
//!   superposition.
//! - [`spring_mass_chain`], [`shear_building`]: builders for spring-mass chains and shear
//!   buildings.
//! - [`Beam`]: a uniform Euler-Bernoulli beam by finite elements (free-free or hung on springs).
//! - [`synth`]: signals and test records (tones, chirps, noise, decays, hammer and shaker tests)
//!   as [`crate::Recording`]s, with the true modal parameters alongside.
//!
//! Units are SI throughout: kg, N/m, kg/s (N·s/m), s, rad/s (`omega`) or Hz (`f`).
//! The textbook (Downey, *Vibration Mechanics*) is the source of the formulas; equation numbers
//! are cited on the functions.

use thiserror::Error;

mod beam;
mod chain;
mod mdof;
mod sdof;
pub mod synth;

mod statespace;

pub use beam::{Beam, FREE_FREE_BETA_L, MAX_ELEMENTS};
pub use chain::{
    Ends, axial_stiffness, cantilever_tip_stiffness, fixed_fixed_column_stiffness, parallel,
    series, shear_building, spring_mass_chain, storey_stiffness,
};
pub use mdof::{DampingModel, Mdof, Modes, ShapeNormalization, normalize, parse_rows};
pub use sdof::{
    DampingCase, FrfForm, Harmonic, Motion, Sdof, damping_for_amplitude,
    displacement_transmissibility, force_transmissibility, log_decrement_from_zeta,
    normalized_amplitude, normalized_peak_ratio, normalized_phase, zeta_from_log_decrement,
};

/// Errors from building or evaluating models and from synthesis settings.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A physical parameter out of its range (e.g. mass <= 0, zeta < 0, NaN).
    #[error("{name} must be {requirement}, got {value}")]
    BadParameter {
        /// Which matrix or parameter.
        name: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// A matrix that is not square.
    #[error("{name} matrix is not square: {rows} rows, but row {row} has {cols} entries")]
    NotSquare {
        /// Which matrix or parameter.
        name: &'static str,
        /// Rows of the matrix.
        rows: usize,
        /// Row of the entry.
        row: usize,
        /// Entries in that row.
        cols: usize,
    },
    /// Matrices of different sizes.
    #[error("{name} matrix is {got}x{got} but the mass matrix is {expected}x{expected}")]
    SizeMismatch {
        /// Which matrix or parameter.
        name: &'static str,
        /// Its size.
        got: usize,
        /// The mass matrix's size.
        expected: usize,
    },
    /// A matrix that must be symmetric is not.
    #[error("{name} matrix is not symmetric: entry ({row},{col}) is {a} but ({col},{row}) is {b}")]
    NotSymmetric {
        /// Which matrix or parameter.
        name: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The entry at (row, col).
        a: f64,
        /// The entry at (col, row).
        b: f64,
    },
    /// The mass matrix has no Cholesky factor.
    #[error("mass matrix is not positive definite (every mode needs mass)")]
    MassNotPositiveDefinite,
    /// The stiffness matrix has a clearly negative eigenvalue.
    #[error(
        "stiffness matrix is not positive semi-definite: eigenvalue {eigenvalue} (unstable system)"
    )]
    StiffnessNotPositiveSemiDefinite {
        #[doc = "The negative eigenvalue."]
        eigenvalue: f64,
    },
    /// A non-finite entry.
    #[error("{name} matrix entry ({row},{col}) is not a finite number")]
    NotFinite {
        /// Which matrix or parameter.
        name: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
    },
    /// An empty matrix.
    #[error("{name} matrix is empty")]
    Empty {
        #[doc = "Which matrix or parameter."]
        name: &'static str,
    },
    /// A degree of freedom index outside the model.
    #[error("degree of freedom {dof} does not exist; the model has {count} (numbered 1..={count})")]
    DofOutOfRange {
        #[doc = "The DOF asked for (1-based)."]
        dof: usize,
        #[doc = "DOFs in the model."]
        count: usize,
    },
    /// A singular dynamic stiffness (excitation exactly at an undamped resonance).
    #[error("dynamic stiffness is singular at {omega_rad_s} rad/s (undamped resonance)")]
    Singular {
        #[doc = "Angular frequency of the excitation, rad/s."]
        omega_rad_s: f64,
    },
    /// Parsing a matrix from text failed.
    #[error("{name} matrix: row {row}, entry {col}: '{text}' is not a number")]
    Parse {
        /// Which matrix or parameter.
        name: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The text that is not a number.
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
