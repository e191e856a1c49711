//! Damping identification from free-decay records and spectral peaks.
//!
//! Conventions (see `docs/damping.md` and the project's conventions):
//!
//! - Logarithmic decrement over n cycles: delta = (1/n) ln(x_1 / x_{n+1}) (textbook eq 2.146);
//!   zeta = delta / sqrt(4 pi^2 + delta^2) (eq 2.148, exact for viscous damping);
//!   c = 2 zeta sqrt(k m) (eq 2.149); torsional c_theta = 2 zeta sqrt(k_theta J) = 2 zeta J w_n.
//! - f_n = f_d / sqrt(1 - zeta^2).
//! - Envelope: ln A(t) = ln A0 - zeta w_n t, so zeta w_n is minus the slope.
//! - Half-power: f1, f2 where |H| = |H|peak / sqrt(2) (a power spectrum: half the peak);
//!   zeta = (f2 - f1) / (2 f_r), interpolated between lines.
//! - Exponential window w(t) = exp(-t / tau) adds damping: zeta_true = zeta_measured - 1/(tau w_n).

use thiserror::Error;

pub mod amplitude;
pub mod codes;
pub mod decay;
pub mod envelope;
pub mod half_power;
pub mod logdec;
pub mod peaks;
pub mod stats;
pub mod timefit;

pub use decay::{BandSource, DecayAnalysis, DecayConfig, analyse_all_modes, analyse_decay};
pub use half_power::{HalfPower, SpectrumKind, half_power, half_power_at};

/// Errors from damping identification.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DampingError {
    /// Frequency and value arrays of different lengths, or too few points.
    #[error("{0}")]
    BadInput(String),
    /// A setting of [`decay::DecayConfig`] that cannot be used, named by its field.
    #[error("`{setting}` {message}")]
    Setting {
        /// The field of the configuration.
        setting: &'static str,
        /// What is wrong with its value.
        message: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{what} contains a non-finite value (NaN or infinity) at index {index}")]
    NonFinite {
        /// What holds the value (e.g. `samples`).
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// A physical parameter out of its range (negative mass, zero time constant, ...).
    #[error("{name} must be {requirement}, got {value}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// What it must be (e.g. `positive`).
        requirement: &'static str,
        /// The value given.
        value: f64,
    },
    /// The spectrum peak is at the edge of the data or band, so its half-power points are not
    /// both inside.
    #[error(
        "the half-power point {side} of the peak at {peak_hz:.6} Hz is outside the data (the spectrum does not fall to half power before {edge_hz:.6} Hz)"
    )]
    HalfPowerOutside {
        /// `below` or `above` the peak.
        side: &'static str,
        /// The peak's frequency, Hz.
        peak_hz: f64,
        /// The data's (or band's) edge reached, Hz.
        edge_hz: f64,
    },
    /// The record does not oscillate (no spectral peak away from DC, or it barely crosses its
    /// rest level): overdamped, critically damped, or too heavily damped for log decrement.
    #[error(
        "the record does not oscillate: {reason}; it looks overdamped or critically damped (zeta >= 1), or too heavily damped for a logarithmic decrement"
    )]
    NotOscillating {
        /// What the record does instead.
        reason: String,
    },
    /// Fewer usable peaks than a fit needs.
    #[error(
        "only {usable} usable peak(s) above the noise floor, at least {needed} are needed{detail}"
    )]
    TooFewPeaks {
        /// Peaks usable.
        usable: usize,
        /// Peaks a fit needs.
        needed: usize,
        /// Where the peaks were searched and why they fell short.
        detail: String,
    },
    /// The peaks do not decrease.
    #[error(
        "the amplitude does not decay (decay rate {decay_rate_per_s:.4e} 1/s from its peaks): this is not a free decay (a steady or growing vibration has no positive damping to measure)"
    )]
    NotDecaying {
        /// Decay rate from the first and last quarters' largest peaks, 1/s (about 0: steady;
        /// negative: growing).
        decay_rate_per_s: f64,
    },
    /// No mode in the requested band.
    #[error("no mode found in the band {low_hz}..{high_hz} Hz{modes}")]
    NoModeInBand {
        /// Lower band edge, Hz.
        low_hz: f64,
        /// Upper band edge, Hz.
        high_hz: f64,
        /// The modes the spectrum does show, as text (empty when none).
        modes: String,
    },
    /// The damping an exponential window added is as large as the damping measured.
    #[error(
        "the exponential window (tau = {tau_s} s) adds zeta = {zeta_added:.6} at {natural_frequency_hz:.6} Hz, not less than the measured zeta = {zeta_measured:.6}: the structure's own damping cannot be recovered"
    )]
    WindowDominates {
        /// The window's time constant, s.
        tau_s: f64,
        /// The mode's natural frequency, Hz.
        natural_frequency_hz: f64,
        /// zeta the window adds, 1 / (tau w_n).
        zeta_added: f64,
        /// zeta measured on the windowed data.
        zeta_measured: f64,
    },
}

/// Damping ratio from the logarithmic decrement: zeta = delta / sqrt(4 pi^2 + delta^2)
/// (textbook eq 2.148; exact for viscous damping).
///
/// ```
/// // Textbook Example 2.9: delta = (1/3) ln(9.5 / 1.8).
/// let delta = modalkit::damping::log_decrement_n(9.5, 1.8, 3).unwrap();
/// let zeta = modalkit::damping::zeta_from_log_decrement(delta);
/// assert!((zeta - 0.0879100).abs() < 1e-6);
/// ```
pub fn zeta_from_log_decrement(delta: f64) -> f64 {
    delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt()
}

/// Logarithmic decrement from the damping ratio: delta = 2 pi zeta / sqrt(1 - zeta^2)
/// (textbook eq 2.147). Infinite for zeta >= 1 (no oscillation).
///
/// ```
/// let d = modalkit::damping::log_decrement_from_zeta(0.05);
/// assert!((modalkit::damping::zeta_from_log_decrement(d) - 0.05).abs() < 1e-15);
/// ```
pub fn log_decrement_from_zeta(zeta: f64) -> f64 {
    if zeta >= 1.0 {
        f64::INFINITY
    } else {
        2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()
    }
}

/// The textbook's n-cycle logarithmic decrement delta = (1/n) ln(x_1 / x_{n+1}) (eq 2.146)
/// from two peaks of the same sign, n cycles apart. Negative peaks (troughs) work: the ratio
/// of two same-sign values is positive.
///
/// ```
/// // Textbook Example 2.10: theta_1 = 0.06 rad, theta_5 = 0.018 rad, n = 4.
/// let delta = modalkit::damping::log_decrement_n(0.06, 0.018, 4).unwrap();
/// assert!((delta - 0.300993).abs() < 1e-6);
/// ```
pub fn log_decrement_n(x_1: f64, x_n_plus_1: f64, n: usize) -> Result<f64, DampingError> {
    if n == 0 {
        return Err(DampingError::BadInput(
            "the number of cycles n between the two peaks must be at least 1".into(),
        ));
    }
    let ratio = x_1 / x_n_plus_1;
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(DampingError::BadInput(format!(
            "the two peaks must be non-zero and of the same sign, got {x_1} and {x_n_plus_1}"
        )));
    }
    Ok(ratio.ln() / n as f64)
}

/// Undamped natural frequency from the damped one: f_n = f_d / sqrt(1 - zeta^2).
///
/// ```
/// let f_n = modalkit::damping::natural_from_damped(0.6, 0.0879100);
/// assert!((f_n - 0.6023).abs() < 1e-4);
/// ```
pub fn natural_from_damped(damped_frequency: f64, zeta: f64) -> f64 {
    damped_frequency / (1.0 - zeta * zeta).sqrt()
}

/// Viscous damping coefficient c = 2 zeta sqrt(k m) (textbook eq 2.149). For a torsional
/// system pass the moment of inertia J for `mass` and k_theta for `stiffness`: the result is
/// c_theta = 2 zeta sqrt(k_theta J) = 2 zeta J w_n (eq 2.156), in N m s/rad.
///
/// ```
/// // Textbook Example 2.10 (corrected zeta): c_theta = 9.3766 N m s/rad.
/// let c = modalkit::damping::damping_coefficient(0.0478497, 12.0, 800.0).unwrap();
/// assert!((c - 9.37658).abs() < 1e-4);
/// ```
pub fn damping_coefficient(zeta: f64, mass: f64, stiffness: f64) -> Result<f64, DampingError> {
    positive("mass", mass)?;
    positive("stiffness", stiffness)?;
    Ok(2.0 * zeta * (stiffness * mass).sqrt())
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), DampingError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DampingError::BadParameter {
            name,
            requirement: "a positive finite number",
            value,
        })
    }
}

/// Damping after removing what an exponential window w(t) = exp(-t / tau) added.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct ExponentialWindowCorrection {
    /// Damping ratio as measured on the windowed data.
    pub zeta_measured: f64,
    /// What the window added: 1 / (tau w_n).
    pub zeta_added: f64,
    /// The structure's damping: zeta_measured - zeta_added.
    pub zeta: f64,
    /// Window time constant in seconds.
    pub tau_s: f64,
    /// Natural frequency used for the correction, Hz.
    pub natural_frequency_hz: f64,
}

impl ExponentialWindowCorrection {
    /// One sentence for warnings and reports stating the correction.
    pub fn statement(&self) -> String {
        format!(
            "exponential window exp(-t/tau), tau = {} s, added zeta = 1/(tau w_n) = {:.6} at {:.4} Hz; \
             removed: zeta {:.6} measured -> {:.6}",
            self.tau_s, self.zeta_added, self.natural_frequency_hz, self.zeta_measured, self.zeta
        )
    }
}

/// Removes the damping an exponential window w(t) = exp(-t / tau) adds to a decay:
/// the window multiplies the envelope by exp(-t / tau), so the decay rate zeta w_n grows by
/// 1 / tau and zeta_true = zeta_measured - 1 / (tau w_n).
///
/// Errors when the window's share is not smaller than what was measured (the result would be
/// zero or negative damping: the window was too short for this mode).
///
/// ```
/// use modalkit::damping::remove_exponential_window;
/// // A 10 Hz mode with zeta = 0.01, windowed with tau = 0.5 s, reads 0.01 + 1/(0.5 * 2 pi 10).
/// let added = 1.0 / (0.5 * 2.0 * std::f64::consts::PI * 10.0);
/// let c = remove_exponential_window(0.01 + added, 10.0, 0.5).unwrap();
/// assert!((c.zeta - 0.01).abs() < 1e-12);
/// ```
pub fn remove_exponential_window(
    zeta_measured: f64,
    natural_frequency_hz: f64,
    tau_s: f64,
) -> Result<ExponentialWindowCorrection, DampingError> {
    positive("exponential window time constant tau", tau_s)?;
    positive("natural frequency", natural_frequency_hz)?;
    if !zeta_measured.is_finite() {
        return Err(DampingError::BadParameter {
            name: "measured zeta",
            requirement: "finite",
            value: zeta_measured,
        });
    }
    let w_n = 2.0 * std::f64::consts::PI * natural_frequency_hz;
    let zeta_added = 1.0 / (tau_s * w_n);
    let zeta = zeta_measured - zeta_added;
    if zeta <= 0.0 {
        return Err(DampingError::WindowDominates {
            tau_s,
            natural_frequency_hz,
            zeta_added,
            zeta_measured,
        });
    }
    Ok(ExponentialWindowCorrection {
        zeta_measured,
        zeta_added,
        zeta,
        tau_s,
        natural_frequency_hz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_example_2_9_relations() {
        // Oracle (errata-corrected): delta = 0.554502, zeta = 0.0879100, c = 1.99693 kg/s.
        let delta = log_decrement_n(-9.5, -1.8, 3).unwrap();
        assert!((delta - 0.554502).abs() < 1e-6);
        let zeta = zeta_from_log_decrement(delta);
        assert!((zeta - 0.0879100).abs() < 1e-7);
        let c = damping_coefficient(zeta, 3.0, 43.0).unwrap();
        assert!((c - 1.99693).abs() < 1e-5);
    }

    #[test]
    fn textbook_example_2_10_relations() {
        // Oracle: delta = 0.300993, zeta = 0.0478497, c_theta = 9.37658 N m s/rad.
        let delta = log_decrement_n(0.06, 0.018, 4).unwrap();
        assert!((delta - 0.300993).abs() < 1e-6);
        let zeta = zeta_from_log_decrement(delta);
        assert!((zeta - 0.0478497).abs() < 1e-7);
        let c = damping_coefficient(zeta, 12.0, 800.0).unwrap();
        assert!((c - 9.37658).abs() < 1e-5);
        assert!((log_decrement_from_zeta(zeta) - delta).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(log_decrement_n(1.0, -1.0, 2).is_err());
        assert!(log_decrement_n(1.0, 0.5, 0).is_err());
        assert!(damping_coefficient(0.1, -1.0, 1.0).is_err());
        assert!(damping_coefficient(0.1, 1.0, f64::NAN).is_err());
        assert!(remove_exponential_window(0.01, 10.0, 0.0).is_err());
        // tau = 0.01 s at 10 Hz adds zeta = 1.59: more than measured.
        assert!(matches!(
            remove_exponential_window(0.5, 10.0, 0.01),
            Err(DampingError::WindowDominates { .. })
        ));
        let c = remove_exponential_window(0.05, 10.0, 1.0).unwrap();
        assert!(c.statement().contains("tau = 1 s"));
    }
}
