//! Enhanced FDD: damping (and a refined frequency) from the SDOF bell of each FDD peak.
//!
//! Around a peak at line p, the lines k whose first singular vector satisfies
//! MAC(u1(k), u1(p)) >= `mac_threshold` (contiguously on both sides) form the bell; s1 there,
//! zero elsewhere, is the spectrum of one mode. Its inverse FFT is that mode's correlation
//! function r(tau), a free decay: the damped frequency comes from its zero crossings and the
//! damping from the logarithmic decrement of its extrema between `fit_range` of r(0) (the
//! least-squares fit of [`crate::damping::logdec::fit_peaks`]).
//!
//! The Welch window multiplies the correlation seen through its spectrum by the window's own
//! (circular, zero-padded) autocorrelation a(tau) / a(0), which would add damping; r(tau) is
//! divided by it before fitting, up to the lag where a(tau) / a(0) falls to
//! [`MIN_LAG_WEIGHT`].

use num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::Serialize;

use super::OmaError;
use super::fdd::{FddMode, FddResult};
use crate::Warning;
use crate::damping::logdec::fit_peaks;
use crate::damping::peaks::{Peak, detect_peaks};
use crate::modal::mac_complex;
use crate::prep::Window;
use crate::spectral::SpectralSettings;

/// Default MAC a line's first singular vector needs with the peak's to belong to the bell
/// (pyOMA2 and ARTeMIS use 0.8-0.9; lower admits the neighbours' tails).
pub const DEFAULT_MAC_THRESHOLD: f64 = 0.8;
/// Default fit range: extrema of the normalized correlation between 0.3 and 0.9 of r(0).
/// Above 0.9 the first cycle is shaped by the bell's truncation; below about 0.3 the
/// correlation is dominated by the estimate's noise and the neighbours' leakage.
pub const DEFAULT_FIT_RANGE: [f64; 2] = [0.3, 0.9];
/// The window's lag weight a(tau) / a(0) below which the correction is not trusted.
pub const MIN_LAG_WEIGHT: f64 = 0.2;

/// EFDD settings.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct EfddConfig {
    /// Lines around the peak whose first singular vector has at least this MAC with the peak's belong to the mode's SDOF bell.
    pub mac_threshold: f64,
    /// [low, high] fractions of r(0): the extrema used for the decrement.
    pub fit_range: [f64; 2],
}

impl Default for EfddConfig {
    fn default() -> Self {
        EfddConfig {
            mac_threshold: DEFAULT_MAC_THRESHOLD,
            fit_range: DEFAULT_FIT_RANGE,
        }
    }
}

/// One mode from EFDD, with what the fit rested on.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct EfddMode {
    /// Natural frequency from the zero crossings and zeta, Hz.
    pub frequency_hz: f64,
    /// Damped frequency from the zero crossings, Hz.
    pub damped_frequency_hz: f64,
    /// Damping ratio from the logarithmic decrement of the bell's correlation function.
    pub zeta: f64,
    /// Its 95 % confidence interval [low, high].
    pub zeta_ci95: [f64; 2],
    /// The FDD peak this came from.
    pub fdd: FddMode,
    /// Bell edges, Hz, and the number of lines in it.
    pub bell_hz: [f64; 2],
    /// Lines in the bell.
    pub bell_lines: usize,
    /// Lag range of the extrema used, s.
    pub fit_range_s: [f64; 2],
    /// Extrema in the decrement fit.
    pub peaks_used: usize,
    /// R^2 of the ln|extremum| line.
    pub fit_r2: f64,
    /// Zero crossings the damped frequency is taken from.
    pub zero_crossings: usize,
}

/// An FDD peak EFDD could not fit, with the reason.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct EfddRejected {
    /// The peak's frequency, Hz.
    pub frequency_hz: f64,
    /// Why it was not fitted.
    pub reason: String,
}

/// What EFDD found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct EfddResult {
    /// The fitted modes.
    pub modes: Vec<EfddMode>,
    /// The FDD peaks that could not be fitted.
    pub rejected: Vec<EfddRejected>,
    /// The settings used.
    pub settings: EfddConfig,
    /// Warnings with stable codes.
    pub warnings: Vec<Warning>,
}

/// Runs EFDD on every mode of an FDD result computed with `spectral` settings.
pub fn efdd(
    fdd: &FddResult,
    spectral: &SpectralSettings,
    cfg: &EfddConfig,
) -> Result<EfddResult, OmaError> {
    if !(0.0..1.0).contains(&cfg.mac_threshold) {
        return Err(OmaError::BadSetting {
            name: "mac_threshold",
            reason: format!("must be in [0, 1), got {}", cfg.mac_threshold),
        });
    }
    let [lo, hi] = cfg.fit_range;
    if !(0.0 < lo && lo < hi && hi <= 1.0) {
        return Err(OmaError::BadSetting {
            name: "fit_range",
            reason: format!("need 0 < low < high <= 1, got {lo}:{hi}"),
        });
    }
    if !spectral.onesided {
        return Err(OmaError::BadSetting {
            name: "spectra",
            reason: "EFDD needs one-sided spectra".into(),
        });
    }
    let nfft = spectral.nfft;
    let fs = spectral.sample_rate_hz;
    let weight = lag_weight(spectral)?;
    let mut planner = RealFftPlanner::<f64>::new();
    let inverse = planner.plan_fft_inverse(nfft);
    let s1 = &fdd.singular.values[0];
    let f = &fdd.singular.frequency_hz;
    let mut out = EfddResult {
        modes: Vec::new(),
        rejected: Vec::new(),
        settings: cfg.clone(),
        warnings: Vec::new(),
    };
    for m in &fdd.modes {
        let (a, b) = bell(&fdd.singular.first_vectors, m.index, cfg.mac_threshold);
        let mut spectrum = vec![Complex64::new(0.0, 0.0); nfft / 2 + 1];
        for k in a..=b {
            spectrum[k] = Complex64::new(s1[k], 0.0);
        }
        let mut r = inverse.make_output_vec();
        inverse
            .process(&mut spectrum, &mut r)
            .map_err(|e| OmaError::Numerical(format!("inverse FFT failed: {e}")))?;
        // Even, real correlation: lags 0..nfft/2, corrected for the window, normalized.
        let usable = weight
            .iter()
            .position(|&w| w < MIN_LAG_WEIGHT)
            .unwrap_or(weight.len());
        let r0 = r[0];
        if r0.is_nan() || r0 <= 0.0 {
            out.rejected.push(EfddRejected {
                frequency_hz: m.frequency_hz,
                reason: "the bell holds no power".into(),
            });
            continue;
        }
        let corr: Vec<f64> = (0..usable).map(|t| r[t] / r0 / weight[t]).collect();
        match fit_correlation(&corr, fs, m.frequency_hz, cfg.fit_range) {
            Ok(fit) => out.modes.push(EfddMode {
                frequency_hz: fit.natural_hz,
                damped_frequency_hz: fit.damped_hz,
                zeta: fit.zeta,
                zeta_ci95: fit.zeta_ci95,
                fdd: m.clone(),
                bell_hz: [f[a], f[b]],
                bell_lines: b - a + 1,
                fit_range_s: fit.range_s,
                peaks_used: fit.peaks,
                fit_r2: fit.r2,
                zero_crossings: fit.crossings,
            }),
            Err(reason) => out.rejected.push(EfddRejected {
                frequency_hz: m.frequency_hz,
                reason,
            }),
        }
    }
    for m in &out.modes {
        if m.bell_lines < 5 {
            out.warnings.push(Warning::new(
                super::codes::EFDD_NARROW_BELL,
                format!(
                    "the bell of the mode at {:.4} Hz spans only {} lines: its damping rests on \
                     few lines; use a longer nperseg (finer resolution) if the record allows",
                    m.frequency_hz, m.bell_lines
                ),
            ));
        }
    }
    Ok(out)
}

/// Lines a..=b around `peak` whose first singular vector has MAC >= threshold with the peak's.
fn bell(vectors: &[Vec<Complex64>], peak: usize, threshold: f64) -> (usize, usize) {
    let reference = &vectors[peak];
    let belongs = |k: usize| mac_complex(&vectors[k], reference).is_some_and(|m| m >= threshold);
    let mut a = peak;
    while a > 1 && belongs(a - 1) {
        a -= 1;
    }
    let mut b = peak;
    while b + 1 < vectors.len() && belongs(b + 1) {
        b += 1;
    }
    (a, b)
}

/// a(tau) / a(0) for tau = 0..=nfft/2: the circular autocorrelation of the window zero-padded
/// to nfft, by which a Welch spectrum's inverse FFT weights the correlation at lag tau.
fn lag_weight(spectral: &SpectralSettings) -> Result<Vec<f64>, OmaError> {
    let bad = |reason: String| OmaError::BadSetting {
        name: "window",
        reason,
    };
    let kind: crate::prep::WindowKind = spectral
        .window
        .parse()
        .map_err(|e: crate::prep::WindowError| bad(e.to_string()))?;
    let w =
        Window::new(kind, spectral.nperseg, spectral.symmetric).map_err(|e| bad(e.to_string()))?;
    let nfft = spectral.nfft;
    // The circular autocorrelation is the inverse FFT of |W|^2.
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(nfft);
    let inverse = planner.plan_fft_inverse(nfft);
    let mut padded = forward.make_input_vec();
    padded[..w.len()].copy_from_slice(w.values());
    let mut spectrum = forward.make_output_vec();
    forward
        .process(&mut padded, &mut spectrum)
        .map_err(|e| OmaError::Numerical(format!("FFT failed: {e}")))?;
    for v in spectrum.iter_mut() {
        *v = Complex64::new(v.norm_sqr(), 0.0);
    }
    let mut a = inverse.make_output_vec();
    inverse
        .process(&mut spectrum, &mut a)
        .map_err(|e| OmaError::Numerical(format!("inverse FFT failed: {e}")))?;
    let a0 = a[0];
    if a0.is_nan() || a0 <= 0.0 {
        return Err(bad("the window is all zeros".into()));
    }
    Ok(a[..=nfft / 2].iter().map(|v| v / a0).collect())
}

struct CorrelationFit {
    natural_hz: f64,
    damped_hz: f64,
    zeta: f64,
    zeta_ci95: [f64; 2],
    range_s: [f64; 2],
    peaks: usize,
    r2: f64,
    crossings: usize,
}

/// Frequency (zero crossings) and damping (log decrement of the extrema in `range`) of a
/// normalized correlation function sampled at `fs`.
fn fit_correlation(
    corr: &[f64],
    fs: f64,
    f_guess: f64,
    range: [f64; 2],
) -> Result<CorrelationFit, String> {
    let peaks = detect_peaks(corr, fs, f_guess, 0.0, 0, corr.len());
    let used: Vec<Peak> = peaks
        .iter()
        .skip_while(|p| p.value.abs() > range[1])
        .take_while(|p| p.value.abs() >= range[0])
        .copied()
        .collect();
    if used.len() < crate::damping::logdec::MIN_PEAKS {
        return Err(format!(
            "only {} extrema of the correlation function between {} and {} of r(0) \
             (need {}): the bell is too short or too noisy for a decrement",
            used.len(),
            range[0],
            range[1],
            crate::damping::logdec::MIN_PEAKS
        ));
    }
    let fit = fit_peaks(&used, 0.0).map_err(|e| e.to_string())?;
    let (t0, t1) = (used[0].time_s, used[used.len() - 1].time_s);
    let crossings = zero_crossings(corr, fs, t0, t1);
    let damped_hz = if crossings.len() >= 2 {
        // Least squares of crossing time against count: the slope is half a period.
        let n = crossings.len() as f64;
        let mean_i = (n - 1.0) / 2.0;
        let mean_t = crossings.iter().sum::<f64>() / n;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, t) in crossings.iter().enumerate() {
            let di = i as f64 - mean_i;
            sxy += di * (t - mean_t);
            sxx += di * di;
        }
        1.0 / (2.0 * sxy / sxx)
    } else {
        fit.damped_frequency_hz
    };
    let zeta = crate::damping::logdec::zeta_from_decay_rate(fit.decay_rate_per_s, damped_hz);
    Ok(CorrelationFit {
        natural_hz: crate::damping::natural_from_damped(damped_hz, zeta),
        damped_hz,
        zeta,
        zeta_ci95: fit.zeta_ci95,
        range_s: [t0, t1],
        peaks: used.len(),
        r2: fit.fit_r2,
        crossings: crossings.len(),
    })
}

/// Times of the sign changes of `x` between t0 and t1 (s), linearly interpolated.
fn zero_crossings(x: &[f64], fs: f64, t0: f64, t1: f64) -> Vec<f64> {
    let a = (t0 * fs).floor().max(0.0) as usize;
    let b = ((t1 * fs).ceil() as usize).min(x.len().saturating_sub(1));
    let mut out = Vec::new();
    for i in a..b {
        let (u, v) = (x[i], x[i + 1]);
        if (u < 0.0 && v >= 0.0) || (u > 0.0 && v <= 0.0) {
            let frac = u / (u - v);
            out.push((i as f64 + frac) / fs);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decrement_of_an_exact_decay() {
        let (fs, fd, zeta) = (200.0, 3.0, 0.02_f64);
        let wd = 2.0 * std::f64::consts::PI * fd;
        let alpha = zeta * wd / (1.0 - zeta * zeta).sqrt();
        let x: Vec<f64> = (0..4000)
            .map(|i| {
                let t = i as f64 / fs;
                (-alpha * t).exp() * (wd * t).cos()
            })
            .collect();
        let fit = fit_correlation(&x, fs, fd, DEFAULT_FIT_RANGE).unwrap();
        assert!(
            (fit.zeta - zeta).abs() < 1e-4 * zeta * 100.0,
            "{}",
            fit.zeta
        );
        assert!((fit.damped_hz - fd).abs() < 1e-3);
        assert!(fit.crossings >= 4);
    }
}
