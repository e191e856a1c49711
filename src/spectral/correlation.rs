//! Auto- and cross-correlation by zero-padded FFT (no circular wrap), matching numpy.correlate
//! / scipy.signal.correlate in `full` mode.
//!
//! Lag convention (numpy's): R_xy[k] = sum_n x[n + k] y[n], so R_xy peaks at k = +d when x is y
//! delayed by d samples. (The textbook's R_xy(tau) = E[x(t) y(t + tau)] is R_xy[-k] here.)

use std::fmt;
use std::str::FromStr;

use num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use super::{SpectralError, cross_unit};

/// How raw lag products are normalized.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Normalization {
    /// Divide by N (default): a positive semi-definite estimate whose transform is the
    /// periodogram.
    #[default]
    Biased,
    /// Divide by N - |k|: unbiased at each lag, but noisy at long lags.
    Unbiased,
    /// Divide by `sqrt(R_xx[0] R_yy[0])` (so an autocorrelation has `R[0] = 1`).
    Coeff,
}

impl Normalization {
    /// `biased`, `unbiased` or `coeff`.
    pub fn name(self) -> &'static str {
        match self {
            Normalization::Biased => "biased",
            Normalization::Unbiased => "unbiased",
            Normalization::Coeff => "coeff",
        }
    }
}

impl fmt::Display for Normalization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Normalization {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "biased" => Ok(Normalization::Biased),
            "unbiased" => Ok(Normalization::Unbiased),
            "coeff" => Ok(Normalization::Coeff),
            other => Err(format!(
                "unknown normalization '{other}'; use biased, unbiased or coeff"
            )),
        }
    }
}

/// Parameters of a correlation estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CorrelationConfig {
    /// How the lag products are normalized.
    pub normalization: Normalization,
    /// Largest lag in samples; `None` (or anything beyond N - 1) is N - 1.
    pub max_lag: Option<usize>,
    /// Keep the mean (the default removes it first, textbook eq 4.96).
    pub keep_mean: bool,
}

/// Settings a correlation was computed with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrelationSettings {
    /// How the lag products were normalized.
    pub normalization: Normalization,
    /// Largest lag in samples and in seconds.
    pub max_lag: usize,
    /// The same in seconds.
    pub max_lag_s: f64,
    /// Whether the mean was removed first.
    pub mean_removed: bool,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub samples: usize,
    /// The zero-padded FFT length used (>= 2N - 1, so there is no circular wrap).
    pub nfft: usize,
}

/// A correlation function on lags in samples (`lag`) and seconds (`lag_s`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    /// Lags, samples (-max_lag..=max_lag).
    pub lag: Vec<i64>,
    /// Lags, s.
    pub lag_s: Vec<f64>,
    /// The correlation at each lag, in `unit`.
    pub values: Vec<f64>,
    /// `g^2` for a channel in g (see [`Correlation::with_units`]); `1` for `coeff` or when the
    /// unit is unknown.
    pub unit: String,
    /// The settings it was computed with.
    pub settings: CorrelationSettings,
}

/// The smallest 2^a 3^b 5^c >= n (FFT lengths that rustfft handles fastest).
fn fast_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// Raw correlation sum_n x[n + k] y[n] for k = -max_lag..=max_lag (y = None: autocorrelation).
fn raw(x: &[f64], y: Option<&[f64]>, max_lag: usize) -> Result<(Vec<f64>, usize), SpectralError> {
    let n = x.len();
    let nfft = fast_len(2 * n - 1);
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(nfft);
    let inv = planner.plan_fft_inverse(nfft);
    let fft_err = |e: realfft::FftError| SpectralError::Fft(e.to_string());
    let transform = |v: &[f64]| -> Result<Vec<Complex64>, SpectralError> {
        let mut input = vec![0.0; nfft];
        input[..n].copy_from_slice(v);
        let mut out = fwd.make_output_vec();
        fwd.process(&mut input, &mut out).map_err(fft_err)?;
        Ok(out)
    };
    let fx = transform(x)?;
    let mut prod: Vec<Complex64> = match y {
        None => fx
            .iter()
            .map(|a| Complex64::new(a.norm_sqr(), 0.0))
            .collect(),
        Some(y) => {
            let fy = transform(y)?;
            fx.iter().zip(&fy).map(|(a, b)| a * b.conj()).collect()
        }
    };
    // A real sequence's DC (and even-length Nyquist) bins are real; drop rounding residue.
    if let Some(first) = prod.first_mut() {
        first.im = 0.0;
    }
    if nfft.is_multiple_of(2)
        && let Some(last) = prod.last_mut()
    {
        last.im = 0.0;
    }
    let mut circ = inv.make_output_vec();
    inv.process(&mut prod, &mut circ).map_err(fft_err)?;
    let scale = 1.0 / nfft as f64;
    // Negative lag k sits at nfft + k of the circular result.
    let values = (-(max_lag as i64)..=max_lag as i64)
        .map(|k| circ[k.rem_euclid(nfft as i64) as usize] * scale)
        .collect();
    Ok((values, nfft))
}

fn prepare(x: &[f64], keep_mean: bool) -> Vec<f64> {
    let mut v = x.to_vec();
    if !keep_mean {
        crate::prep::detrend_in_place(&mut v, crate::prep::Detrend::Constant);
    }
    v
}

fn check(n: usize, fs: f64) -> Result<(), SpectralError> {
    if n == 0 {
        return Err(SpectralError::EmptyInput);
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SpectralError::BadSampleRate(fs));
    }
    Ok(())
}

fn normalize(
    raw: Vec<f64>,
    n: usize,
    max_lag: usize,
    norm: Normalization,
    zero_lag_energy: f64,
) -> Vec<f64> {
    raw.into_iter()
        .enumerate()
        .map(|(i, r)| {
            let k = i.abs_diff(max_lag);
            match norm {
                Normalization::Biased => r / n as f64,
                Normalization::Unbiased => r / (n - k) as f64,
                Normalization::Coeff => r / zero_lag_energy,
            }
        })
        .collect()
}

/// Autocorrelation `R_xx[k]`, k = 0..=max_lag, of `x` sampled at `fs`.
///
/// ```
/// use modalkit::spectral::{CorrelationConfig, Normalization, autocorrelation};
/// let x = [1.0, 2.0, 3.0, 4.0];
/// let cfg = CorrelationConfig { normalization: Normalization::Coeff, ..Default::default() };
/// let r = autocorrelation(&x, 10.0, &cfg).unwrap();
/// assert_eq!(r.lag, vec![0, 1, 2, 3]);
/// assert!((r.values[0] - 1.0).abs() < 1e-12);
/// // mean removed: [-1.5, -0.5, 0.5, 1.5]; lag 1: 0.75 - 0.25 + 0.75 = 1.25 of 5
/// assert!((r.values[1] - 0.25).abs() < 1e-12);
/// ```
pub fn autocorrelation(
    x: &[f64],
    fs: f64,
    cfg: &CorrelationConfig,
) -> Result<Correlation, SpectralError> {
    check(x.len(), fs)?;
    let n = x.len();
    let max_lag = cfg.max_lag.unwrap_or(n - 1).min(n - 1);
    let v = prepare(x, cfg.keep_mean);
    let (r, nfft) = raw(&v, None, max_lag)?;
    let energy = r.get(max_lag).copied().unwrap_or(0.0);
    let all = normalize(r, n, max_lag, cfg.normalization, energy);
    let values = all[max_lag..].to_vec();
    let lag: Vec<i64> = (0..=max_lag as i64).collect();
    Ok(finished(lag, values, fs, n, max_lag, nfft, cfg))
}

/// Cross-correlation `R_xy[k] = sum_n x[n + k] y[n]` (normalized), k = -max_lag..=max_lag.
///
/// ```
/// use modalkit::spectral::{CorrelationConfig, cross_correlation};
/// // x is y delayed by 2 samples: the peak is at lag +2.
/// let y = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
/// let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
/// let cfg = CorrelationConfig { keep_mean: true, ..Default::default() };
/// let r = cross_correlation(&x, &y, 1.0, &cfg).unwrap();
/// let (i, _) = r.values.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
/// assert_eq!(r.lag[i], 2);
/// ```
pub fn cross_correlation(
    x: &[f64],
    y: &[f64],
    fs: f64,
    cfg: &CorrelationConfig,
) -> Result<Correlation, SpectralError> {
    check(x.len(), fs)?;
    if x.len() != y.len() {
        return Err(SpectralError::LengthMismatch(x.len(), y.len()));
    }
    let n = x.len();
    let max_lag = cfg.max_lag.unwrap_or(n - 1).min(n - 1);
    let (xv, yv) = (prepare(x, cfg.keep_mean), prepare(y, cfg.keep_mean));
    let (r, nfft) = raw(&xv, Some(&yv), max_lag)?;
    let energy =
        (xv.iter().map(|v| v * v).sum::<f64>() * yv.iter().map(|v| v * v).sum::<f64>()).sqrt();
    let values = normalize(r, n, max_lag, cfg.normalization, energy);
    let lag: Vec<i64> = (-(max_lag as i64)..=max_lag as i64).collect();
    Ok(finished(lag, values, fs, n, max_lag, nfft, cfg))
}

/// A correlation result with its lags in seconds, unit `1` until [`Correlation::with_units`],
/// and the settings actually used.
fn finished(
    lag: Vec<i64>,
    values: Vec<f64>,
    fs: f64,
    n: usize,
    max_lag: usize,
    nfft: usize,
    cfg: &CorrelationConfig,
) -> Correlation {
    Correlation {
        lag_s: lag.iter().map(|&k| k as f64 / fs).collect(),
        lag,
        values,
        unit: "1".into(),
        settings: CorrelationSettings {
            normalization: cfg.normalization,
            max_lag,
            max_lag_s: max_lag as f64 / fs,
            mean_removed: !cfg.keep_mean,
            sample_rate_hz: fs,
            samples: n,
            nfft,
        },
    }
}

impl Correlation {
    /// Sets the unit from the channel units (`g`, `g` gives `g^2`); `coeff` stays `1`.
    pub fn with_units(mut self, ux: &str, uy: &str) -> Self {
        if self.settings.normalization != Normalization::Coeff {
            self.unit = cross_unit(ux, uy, super::Scaling::Spectrum);
        }
        self
    }

    /// The first lag, s, at which the correlation falls from above zero to zero or below,
    /// searched from the first lag held (lag 0 for an autocorrelation): a quarter period for a
    /// single tone, the decorrelation time for noise. `None` when it never crosses.
    ///
    /// ```
    /// use modalkit::spectral::{CorrelationConfig, autocorrelation};
    /// // 10 Hz at 1000 S/s: R falls through zero at a quarter period, 0.025 s.
    /// let x: Vec<f64> = (0..2000)
    ///     .map(|k| (2.0 * std::f64::consts::PI * 10.0 * k as f64 / 1000.0).cos())
    ///     .collect();
    /// let r = autocorrelation(&x, 1000.0, &CorrelationConfig::default()).unwrap();
    /// let t = r.first_zero_crossing_s().unwrap();
    /// assert!((t - 0.025).abs() <= 0.001, "{t}");
    /// ```
    pub fn first_zero_crossing_s(&self) -> Option<f64> {
        self.values
            .windows(2)
            .position(|w| w[0] > 0.0 && w[1] <= 0.0)
            .map(|k| self.lag_s[k + 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_lengths() {
        assert_eq!(fast_len(1), 1);
        assert_eq!(fast_len(7), 8);
        assert_eq!(fast_len(11), 12);
        assert_eq!(fast_len(97), 100);
    }
}
