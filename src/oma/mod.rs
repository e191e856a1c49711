//! Operational (output-only) modal analysis: modes from records without a measured force.
//!
//! - [`fdd`]: frequency domain decomposition. The cross-spectral density matrix G(f) of all
//!   channels (the streaming Welch engine, bounded memory), its singular values at every line
//!   (G is Hermitian, so they are its eigenvalues), peaks of the first singular value s1 picked
//!   with the FRF peak picking's gates, and the first singular vector as the mode shape.
//! - [`efdd`]: enhanced FDD. Around each FDD peak, the lines whose first singular vector has
//!   MAC above a threshold with the peak's form the SDOF bell; its inverse FFT is the modal
//!   correlation function, whose zero crossings give the damped frequency and whose extrema
//!   give the damping by the logarithmic decrement ([`crate::damping::logdec`]).
//! - [`ssi`]: covariance-driven stochastic subspace identification. Output correlations, a
//!   block Hankel matrix of them, its SVD, the system matrices (A, C) for every model order of
//!   a range, and the poles and observed shapes per order.
//! - [`correlation`]: the same correlations fed block by block, for records streamed in
//!   bounded memory.
//! - [`select`]: the reported list: accepted modes and the candidates left out, with reasons.
//! - [`harmonics`]: lines that look like modes but are harmonic excitation (rotating
//!   machinery, mains): very narrow, nearly undamped, with a near-perfectly real shape.
//!
//! Conventions: spectra are scipy.signal.csd's (`G_ij = <conj(X_i) X_j>`, one-sided, density);
//! correlations R_k = E[y(t + k) y_ref(t)^T]; poles lambda = fs ln(mu) from the discrete
//! eigenvalues mu, f = |lambda| / 2 pi, zeta = -Re(lambda) / |lambda|. Shapes are reported
//! real (rotated so the largest component is real, normalized to max |component| = 1) with
//! their modal phase collinearity (MPC, 1 for a real normal mode).

use num_complex::Complex64;
use serde::Serialize;
use thiserror::Error;

use crate::modal::ShapeComponent;
use crate::spectral::SpectralError;

pub mod codes;
pub mod correlation;
pub mod efdd;
pub mod fdd;
pub mod harmonics;
pub mod select;
pub mod ssi;

/// OMA could not run on this input.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OmaError {
    /// OMA needs responses.
    #[error("no channels to analyse")]
    NoChannels,
    /// Channels of one analysis must be equally long.
    #[error("channel '{name}' has {got} samples, the first has {expected}")]
    LengthMismatch {
        /// The channel.
        name: String,
        /// Its samples.
        got: usize,
        /// The first channel's samples.
        expected: usize,
    },
    /// A sample is NaN or infinite.
    #[error("channel '{name}': sample {index} is not finite")]
    NotFinite {
        /// The channel.
        name: String,
        /// The sample's index.
        index: usize,
    },
    /// A setting is out of its range.
    #[error("setting {name}: {reason}")]
    BadSetting {
        /// The setting.
        name: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// The record is too short for the settings.
    #[error("record too short: {0}")]
    TooShort(String),
    /// The spectral estimate failed.
    #[error(transparent)]
    Spectral(#[from] SpectralError),
    /// A decomposition failed (degenerate data, e.g. all channels zero).
    #[error("{0}")]
    Numerical(String),
}

/// A mode found by an OMA method, as reported (`modes` in JSON).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OmaMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio; `None` for plain FDD (a peak gives no damping).
    pub zeta: Option<f64>,
    /// Real shape, max |component| = 1, largest positive.
    pub shape: Vec<ShapeComponent>,
    /// Modal phase collinearity of the complex shape (1 = real normal mode).
    pub mpc: f64,
    /// `fdd`, `efdd` or `ssi`.
    pub method: String,
}

/// Checks that the channels are non-empty, equally long and finite.
pub(crate) fn check_channels<S: AsRef<[f64]>>(
    channels: &[S],
    names: &[String],
) -> Result<usize, OmaError> {
    let first = channels.first().ok_or(OmaError::NoChannels)?.as_ref().len();
    for (c, x) in channels.iter().enumerate() {
        let x = x.as_ref();
        let name = names
            .get(c)
            .cloned()
            .unwrap_or_else(|| format!("{}", c + 1));
        if x.len() != first {
            return Err(OmaError::LengthMismatch {
                name,
                got: x.len(),
                expected: first,
            });
        }
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(OmaError::NotFinite { name, index });
        }
    }
    Ok(first)
}

/// Modal phase collinearity of a complex shape (Pappa et al. 1993): 1 when every component
/// has the same phase (a real normal mode), 0 for a circular (travelling-wave) pattern.
/// Invariant to the shape's scaling and rotation.
///
/// ```
/// use modalkit::oma::mpc;
/// use num_complex::Complex64;
/// let rotated: Vec<Complex64> = [1.0, -0.5, 0.2].iter().map(|&v| Complex64::from_polar(v, 0.7)).collect();
/// assert!((mpc(&rotated) - 1.0).abs() < 1e-12);
/// assert!(mpc(&[Complex64::new(1.0, 0.0), Complex64::new(0.0, 1.0)]) < 1e-12);
/// ```
pub fn mpc(shape: &[Complex64]) -> f64 {
    let sxx: f64 = shape.iter().map(|v| v.re * v.re).sum();
    let syy: f64 = shape.iter().map(|v| v.im * v.im).sum();
    let sxy: f64 = shape.iter().map(|v| v.re * v.im).sum();
    let total = sxx + syy;
    if total <= 0.0 {
        return 0.0;
    }
    ((sxx - syy).powi(2) + 4.0 * sxy * sxy) / (total * total)
}

/// The real shape of a complex one: rotated so that the largest component is real and
/// positive, real parts taken, normalized to max |component| = 1.
///
/// ```
/// use modalkit::oma::real_shape;
/// use num_complex::Complex64;
/// let z: Vec<Complex64> = [2.0, -1.0].iter().map(|&v| Complex64::from_polar(v, 1.2)).collect();
/// let r = real_shape(&z);
/// assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] + 0.5).abs() < 1e-12);
/// ```
pub fn real_shape(shape: &[Complex64]) -> Vec<f64> {
    let Some(big) = shape.iter().max_by(|a, b| a.norm().total_cmp(&b.norm())) else {
        return Vec::new();
    };
    if big.norm() == 0.0 {
        return vec![0.0; shape.len()];
    }
    let rot = big.conj() / big.norm();
    let re: Vec<f64> = shape.iter().map(|v| (v * rot).re).collect();
    crate::modal::normalize_shape(&re)
}

/// Named shape components of a complex shape (see [`real_shape`]).
pub(crate) fn shape_components(shape: &[Complex64], names: &[String]) -> Vec<ShapeComponent> {
    real_shape(shape)
        .into_iter()
        .zip(names)
        .map(|(value, output)| ShapeComponent {
            output: output.clone(),
            value,
        })
        .collect()
}
