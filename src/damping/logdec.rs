//! Logarithmic decrement: the textbook's n-cycle form and a weighted least-squares fit of
//! ln|peak| against time with R^2 and a 95 % confidence interval for zeta.

use super::peaks::Peak;
use super::stats::{fit_line, t_critical};
use super::{DampingError, natural_from_damped, zeta_from_log_decrement};

/// Fewest usable peaks a fit is made from (textbook Fig 2.29 marks three: two intervals).
pub const MIN_PEAKS: usize = 3;
/// Confidence level of the reported interval.
pub const CONFIDENCE: f64 = 0.95;
/// The lag-1 autocorrelation of the residuals is capped here when widening the interval for
/// correlated noise (beyond it the effective sample size is meaningless).
const MAX_RESIDUAL_CORRELATION: f64 = 0.9;

/// Least-squares fit of ln|peak| = ln A0 - alpha t over the peaks used.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct LogDecrementFit {
    /// alpha = zeta w_n, 1/s (minus the slope of ln|peak| against t).
    pub decay_rate_per_s: f64,
    /// Standard error of alpha, widened for correlated residuals, 1/s.
    pub decay_rate_se_per_s: f64,
    /// A0: the fitted envelope at t = 0.
    pub amplitude_at_zero: f64,
    /// f_d from the peak spacing (least squares of peak time against half-cycle count), Hz.
    pub damped_frequency_hz: f64,
    /// f_n = f_d / sqrt(1 - zeta^2), Hz.
    pub natural_frequency_hz: f64,
    /// delta = alpha T_d.
    pub log_decrement: f64,
    /// zeta = delta / sqrt(4 pi^2 + delta^2).
    pub zeta: f64,
    /// 95 % interval for zeta from the t-distribution of the slope (lower end clamped at 0).
    pub zeta_ci95: [f64; 2],
    /// Weighted R^2 of the ln|peak| fit.
    pub fit_r2: f64,
    /// Peaks in the fit.
    pub peaks: usize,
    /// Degrees of freedom of the t quantile (effective, after correlation).
    pub dof: f64,
    /// Lag-1 correlation of the standardized residuals.
    pub residual_lag1: f64,
}

/// The textbook's n-cycle decrement between the first used peak and the last one of the same
/// sign: delta = (1/n) ln(x_1 / x_{n+1}) (eq 2.146).
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct NPeakDecrement {
    /// Cycles n between the two peaks.
    pub n: usize,
    /// Time of the first peak, s.
    pub t1_s: f64,
    /// Its value x_1.
    pub x1: f64,
    /// Time of peak n + 1, s.
    pub t_n_plus_1_s: f64,
    /// Its value x_(n+1).
    pub x_n_plus_1: f64,
    /// delta = ln(x_1 / x_(n+1)) / n.
    pub log_decrement: f64,
    /// zeta from delta.
    pub zeta: f64,
}

/// Damped frequency from peak times: the peaks are half a period apart, so a straight-line fit
/// of time against the half-cycle count gives T_d / 2. Each time is weighted by (|peak| /
/// unit_sigma)^2: a peak's timing error is its amplitude error over |peak| w_d, so the small
/// peaks near the noise floor must not steer the frequency.
///
/// ```
/// use modalkit::damping::logdec::damped_frequency_from_peaks;
/// use modalkit::damping::peaks::Peak;
/// let p: Vec<Peak> = (0..5)
///     .map(|k| Peak { time_s: 0.1 + k as f64 * 0.25, value: if k % 2 == 0 { 1.0 } else { -1.0 }, unit_sigma: 1.0, index: 0, half_cycle: k })
///     .collect();
/// assert!((damped_frequency_from_peaks(&p).unwrap() - 2.0).abs() < 1e-12);
/// ```
pub fn damped_frequency_from_peaks(peaks: &[Peak]) -> Option<f64> {
    if peaks.len() < 2 {
        return None;
    }
    let k: Vec<f64> = peaks.iter().map(|p| p.half_cycle as f64).collect();
    let t: Vec<f64> = peaks.iter().map(|p| p.time_s).collect();
    let w: Vec<f64> = peaks
        .iter()
        .map(|p| (p.value / p.unit_sigma.max(f64::MIN_POSITIVE)).powi(2))
        .collect();
    let half_period = if peaks.len() == 2 {
        (t[1] - t[0]) / (k[1] - k[0]).max(1.0)
    } else {
        fit_line(&k, &t, &w)?.slope
    };
    (half_period > 0.0).then(|| 1.0 / (2.0 * half_period))
}

/// zeta from the decay rate alpha and the damped frequency: delta = alpha / f_d.
pub fn zeta_from_decay_rate(alpha: f64, damped_frequency_hz: f64) -> f64 {
    zeta_from_log_decrement(alpha / damped_frequency_hz)
}

/// The n-cycle decrement from the first peak to the last same-sign peak (n >= 1 cycles).
/// The peaks must be consecutive half cycles (as [`super::decay::analyse_decay`] uses them).
///
/// ```
/// use modalkit::damping::logdec::n_peak_decrement;
/// use modalkit::damping::peaks::Peak;
/// // Textbook Example 2.9: troughs -9.5 mm at 1 s and -1.8 mm at 6 s, n = 3.
/// let mk = |t: f64, v: f64| Peak { time_s: t, value: v, unit_sigma: 1.0, index: 0, half_cycle: 0 };
/// let peaks = [mk(1.0, -9.5), mk(1.8, 6.0), mk(2.7, -4.0), mk(3.5, 3.0), mk(4.3, -2.5), mk(5.2, 2.0), mk(6.0, -1.8)];
/// let d = n_peak_decrement(&peaks).unwrap();
/// assert_eq!(d.n, 3);
/// assert!((d.log_decrement - 0.554502).abs() < 1e-6);
/// ```
pub fn n_peak_decrement(peaks: &[Peak]) -> Option<NPeakDecrement> {
    let first = peaks.first()?;
    let n = (peaks.len() - 1) / 2;
    if n == 0 {
        return None;
    }
    let last = peaks.get(2 * n)?;
    let delta = super::log_decrement_n(first.value, last.value, n).ok()?;
    Some(NPeakDecrement {
        n,
        t1_s: first.time_s,
        x1: first.value,
        t_n_plus_1_s: last.time_s,
        x_n_plus_1: last.value,
        log_decrement: delta,
        zeta: zeta_from_log_decrement(delta),
    })
}

/// Weighted least-squares fit of ln|peak| against time. `noise_sigma` is the noise standard
/// deviation of the samples (0 if unknown or noise-free); peak i's uncertainty is
/// `noise_sigma * unit_sigma`. Each ln|peak| gets weight (|peak| / sigma_i)^2 (its inverse
/// variance under additive noise, from the fitted envelope after a first pass) and the
/// first-order bias of the logarithm, -sigma_i^2 / (2 peak^2), is removed. The 95 % interval
/// uses the t-distribution with n - 2 degrees of freedom, reduced to an effective count when
/// the residuals are positively correlated (band-passed noise).
///
/// ```
/// use modalkit::damping::logdec::fit_peaks;
/// use modalkit::damping::peaks::Peak;
/// // Exact peaks of a decay with zeta = 0.02 at f_d = 2 Hz.
/// let zeta: f64 = 0.02;
/// let f_d = 2.0;
/// let alpha = 2.0 * std::f64::consts::PI * f_d * zeta / (1.0 - zeta * zeta).sqrt();
/// let peaks: Vec<Peak> = (0..20)
///     .map(|k| {
///         let t = k as f64 / (2.0 * f_d);
///         let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
///         Peak { time_s: t, value: sign * (-alpha * t).exp(), unit_sigma: 1.0, index: 0, half_cycle: k }
///     })
///     .collect();
/// let fit = fit_peaks(&peaks, 0.0).unwrap();
/// assert!((fit.zeta - zeta).abs() < 1e-12);
/// assert!((fit.damped_frequency_hz - f_d).abs() < 1e-12);
/// ```
pub fn fit_peaks(peaks: &[Peak], noise_sigma: f64) -> Result<LogDecrementFit, DampingError> {
    if peaks.len() < MIN_PEAKS {
        return Err(DampingError::TooFewPeaks {
            usable: peaks.len(),
            needed: MIN_PEAKS,
            detail: String::new(),
        });
    }
    let t: Vec<f64> = peaks.iter().map(|p| p.time_s).collect();
    let sigma: Vec<f64> = peaks
        .iter()
        .map(|p| (noise_sigma * p.unit_sigma).max(0.0))
        .collect();
    let y: Vec<f64> = peaks
        .iter()
        .zip(&sigma)
        .map(|(p, s)| p.value.abs().ln() + s * s / (2.0 * p.value * p.value))
        .collect();
    // Relative weights: unit_sigma carries the per-peak design; noise_sigma cancels.
    let weight = |amp: f64, p: &Peak| (amp / p.unit_sigma.max(f64::MIN_POSITIVE)).powi(2);
    let w0: Vec<f64> = peaks.iter().map(|p| weight(p.value.abs(), p)).collect();
    let first = fit_line(&t, &y, &w0)
        .ok_or_else(|| DampingError::BadInput("peak times do not vary".into()))?;
    let w1: Vec<f64> = peaks
        .iter()
        .zip(&t)
        .map(|(p, ti)| weight((first.intercept + first.slope * ti).exp(), p))
        .collect();
    let fit = fit_line(&t, &y, &w1).unwrap_or(first);
    let alpha = -fit.slope;
    let f_d = damped_frequency_from_peaks(peaks)
        .ok_or_else(|| DampingError::BadInput("peak times do not increase".into()))?;
    if alpha.is_nan() || alpha <= 0.0 {
        return Err(DampingError::NotDecaying {
            decay_rate_per_s: alpha,
        });
    }
    let rho = fit.residual_lag1.clamp(0.0, MAX_RESIDUAL_CORRELATION);
    let inflation = (1.0 + rho) / (1.0 - rho);
    let dof = ((peaks.len() as f64 - 2.0) / inflation).max(1.0);
    let se = fit.slope_se * inflation.sqrt();
    let tc = t_critical(CONFIDENCE, dof);
    let zeta = zeta_from_decay_rate(alpha, f_d);
    let lo = zeta_from_decay_rate((alpha - tc * se).max(0.0), f_d);
    let hi = zeta_from_decay_rate(alpha + tc * se, f_d);
    Ok(LogDecrementFit {
        decay_rate_per_s: alpha,
        decay_rate_se_per_s: se,
        amplitude_at_zero: fit.intercept.exp(),
        damped_frequency_hz: f_d,
        natural_frequency_hz: natural_from_damped(f_d, zeta),
        log_decrement: alpha / f_d,
        zeta,
        zeta_ci95: [lo, hi],
        fit_r2: fit.r2,
        peaks: peaks.len(),
        dof,
        residual_lag1: fit.residual_lag1,
    })
}
