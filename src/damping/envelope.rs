//! Second estimate: the Hilbert envelope A(t) = |x + j H{x}| and a fit of ln A(t) = ln A0 -
//! zeta w_n t over the same window as the peaks, away from the record's edges (the FFT-based
//! transform is distorted there).

use crate::spectral::envelope;

use super::DampingError;
use super::logdec::zeta_from_decay_rate;
use super::stats::fit_line;

/// Periods at each end of the record left out of the envelope fit (FFT wrap-around and the
/// abrupt start of a decay ring there).
pub const EDGE_PERIODS: f64 = 2.0;

/// The envelope estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct EnvelopeFit {
    /// alpha = zeta w_n from the slope of ln A(t), 1/s.
    pub decay_rate_per_s: f64,
    /// delta from the envelope's decay rate.
    pub log_decrement: f64,
    /// zeta from the envelope's decay rate.
    pub zeta: f64,
    /// Weighted R^2 of the ln A(t) fit.
    pub fit_r2: f64,
    /// Start of the fitted stretch, s.
    pub start_s: f64,
    /// End of the fitted stretch, s.
    pub end_s: f64,
    /// Samples in the fit.
    pub samples: usize,
}

/// Fits ln A(t) over `start_s..end_s` (clipped to [`EDGE_PERIODS`] periods from the record
/// ends), each sample weighted by A^2 (the inverse variance of ln A under additive noise).
///
/// ```
/// use modalkit::damping::envelope::fit_envelope;
/// let fs = 1000.0;
/// let (zeta, f_n) = (0.01_f64, 10.0_f64);
/// let w_n = 2.0 * std::f64::consts::PI * f_n;
/// let w_d = w_n * (1.0 - zeta * zeta).sqrt();
/// let x: Vec<f64> = (0..20000)
///     .map(|i| { let t = i as f64 / fs; (-zeta * w_n * t).exp() * (w_d * t).sin() })
///     .collect();
/// // Fit while the decay is well above the transform's leakage floor (about 1e-4 here).
/// let e = fit_envelope(&x, fs, 0.0, 8.0, w_d / (2.0 * std::f64::consts::PI)).unwrap();
/// assert!((e.zeta - zeta).abs() / zeta < 0.001);
/// ```
pub fn fit_envelope(
    x: &[f64],
    fs: f64,
    start_s: f64,
    end_s: f64,
    damped_frequency_hz: f64,
) -> Result<EnvelopeFit, DampingError> {
    let a = envelope(x);
    let duration = x.len() as f64 / fs;
    let edge = EDGE_PERIODS / damped_frequency_hz;
    let t0 = start_s.max(edge);
    let t1 = end_s.min(duration - edge);
    let i0 = (t0 * fs).ceil().max(0.0) as usize;
    let i1 = ((t1 * fs).floor().max(0.0) as usize).min(a.len());
    let min_samples = (fs / damped_frequency_hz).ceil() as usize;
    if i1 <= i0 || i1 - i0 < min_samples.max(3) {
        return Err(DampingError::TooFewPeaks {
            usable: 0,
            needed: 1,
            detail: format!(
                "the envelope fit window {t0:.4}..{t1:.4} s (after leaving {EDGE_PERIODS} periods \
                 at the record's ends) is shorter than one period"
            ),
        });
    }
    let mut tt = Vec::with_capacity(i1 - i0);
    let mut y = Vec::with_capacity(i1 - i0);
    let mut w = Vec::with_capacity(i1 - i0);
    for (i, &ai) in a.iter().enumerate().take(i1).skip(i0) {
        if ai > 0.0 {
            tt.push(i as f64 / fs);
            y.push(ai.ln());
            w.push(ai * ai);
        }
    }
    let fit = fit_line(&tt, &y, &w)
        .ok_or_else(|| DampingError::BadInput("the envelope is zero in the fit window".into()))?;
    let alpha = -fit.slope;
    if alpha.is_nan() || alpha <= 0.0 {
        return Err(DampingError::NotDecaying {
            decay_rate_per_s: alpha,
        });
    }
    Ok(EnvelopeFit {
        decay_rate_per_s: alpha,
        log_decrement: alpha / damped_frequency_hz,
        zeta: zeta_from_decay_rate(alpha, damped_frequency_hz),
        fit_r2: fit.r2,
        start_s: t0,
        end_s: t1,
        samples: tt.len(),
    })
}
