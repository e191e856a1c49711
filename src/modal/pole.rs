//! The pole type shared by every parametric estimator (LSCF here, SSI in `oma`): a
//! continuous-time eigenvalue with its natural frequency, damping ratio and an optional vector
//! (LSCF: modal participation factors over the references; SSI: the observed mode shape).
//!
//! Conventions: lambda = -zeta w_n + i w_n sqrt(1 - zeta^2), so w_n = |lambda| and
//! zeta = -Re(lambda) / |lambda|. Only the member of a conjugate pair with Im(lambda) > 0 is kept.

use num_complex::Complex64;
use serde::Serialize;

/// One pole of one model order.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Pole {
    /// Continuous-time eigenvalue, rad/s.
    #[serde(skip)]
    pub lambda: Complex64,
    /// Natural frequency |lambda| / (2 pi), Hz.
    pub frequency_hz: f64,
    /// Damping ratio -Re(lambda) / |lambda| (negative: an unstable, non-physical pole).
    pub zeta: f64,
    /// Participation vector (LSCF, one entry per reference) or mode shape (SSI, one entry per
    /// output); compared between orders by MAC. `None` when the estimator gives none.
    #[serde(skip)]
    pub vector: Option<Vec<Complex64>>,
}

impl Pole {
    /// The pole of eigenvalue `lambda` (rad/s) with its optional vector.
    ///
    /// ```
    /// use modalkit::modal::Pole;
    /// use num_complex::Complex64;
    /// let (wn, zeta) = (2.0 * std::f64::consts::PI * 10.0, 0.02);
    /// let lambda = Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
    /// let p = Pole::from_lambda(lambda, None);
    /// assert!((p.frequency_hz - 10.0).abs() < 1e-12 && (p.zeta - 0.02).abs() < 1e-12);
    /// ```
    pub fn from_lambda(lambda: Complex64, vector: Option<Vec<Complex64>>) -> Pole {
        let wn = lambda.norm();
        let zeta = if wn > 0.0 { -lambda.re / wn } else { 0.0 };
        Pole {
            lambda,
            frequency_hz: wn / (2.0 * std::f64::consts::PI),
            zeta,
            vector,
        }
    }

    /// The pole of natural frequency `frequency_hz` and damping ratio `zeta` (0 <= zeta < 1).
    pub fn from_frequency(frequency_hz: f64, zeta: f64, vector: Option<Vec<Complex64>>) -> Pole {
        let wn = 2.0 * std::f64::consts::PI * frequency_hz;
        let lambda = Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).max(0.0).sqrt());
        Pole {
            lambda,
            frequency_hz,
            zeta,
            vector,
        }
    }
}

/// The poles an estimator found at one model order.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OrderPoles {
    /// Model order (LSCF: denominator polynomial order; SSI: system order).
    pub order: usize,
    /// The poles of this order.
    pub poles: Vec<Pole>,
}
