//! Analysis windows with their correction factors.
//!
//! The cosine-sum windows and Tukey follow scipy.signal.windows exactly, including the choice
//! between *periodic* (DFT-even, scipy's `fftbins=True`, the default for spectral analysis) and
//! *symmetric* (for filter design). A periodic window of length L is the symmetric window of
//! length L + 1 without its last point: Hann is then `w[n] = 0.5 - 0.5 cos(2 pi n / L)`.
//!
//! The impact-testing windows are defined on the sample index n = 0..L-1 and have no periodic
//! variant: the exponential window `w[n] = exp(-n / tau)` (tau in samples; it adds damping, see
//! [`Window::exponential_tau_samples`]) and the force window (1 over the pulse plus a margin,
//! 0 elsewhere).

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use thiserror::Error;

/// Hann: a0 = a1 = 0.5 (scipy.signal.windows.hann).
const HANN: [f64; 2] = [0.5, 0.5];
/// Hamming: 0.54, 1 - 0.54 (scipy.signal.windows.hamming, general_hamming with alpha 0.54).
const HAMMING_ALPHA: f64 = 0.54;
/// Blackman: 0.42, 0.50, 0.08 (scipy.signal.windows.blackman).
const BLACKMAN: [f64; 3] = [0.42, 0.50, 0.08];
/// Minimum 4-term Blackman-Harris (Harris 1978; scipy.signal.windows.blackmanharris).
const BLACKMAN_HARRIS: [f64; 4] = [0.35875, 0.48829, 0.14128, 0.01168];
/// Flat top coefficients as scipy.signal.windows.flattop (D'Antona and Ferrero, 2006, p. 70).
const FLATTOP: [f64; 5] = [
    0.21557895,
    0.41663158,
    0.277263158,
    0.083578947,
    0.006947368,
];

/// How an exponential window's decay is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decay {
    /// Time constant tau in samples: `w[n] = exp(-n / tau)`. With a sample rate fs, tau_s * fs.
    TauSamples(f64),
    /// The value of the last point w[L-1], in (0, 1): tau = (L - 1) / (-ln final).
    FinalValue(f64),
}

/// Which window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowKind {
    /// Rectangular (scipy `boxcar`): all ones.
    Rect,
    /// Hann (raised cosine).
    Hann,
    /// Hamming.
    Hamming,
    /// Blackman.
    Blackman,
    /// Blackman-Harris (4 terms).
    BlackmanHarris,
    /// scipy's flat top (amplitude-accurate: coherent gain 0.216, ENBW 3.77 bins).
    FlatTop,
    /// Tukey (tapered cosine); alpha = 0 is rectangular, alpha = 1 is Hann.
    Tukey {
        /// Share of the window that is tapered, 0..=1.
        alpha: f64,
    },
    /// Exponential decay for the response channel of an impact test.
    Exponential {
        /// How fast it decays.
        decay: Decay,
    },
    /// Force window for the hammer channel: 1 for start <= n < start + width, 0 elsewhere.
    /// `width` covers the pulse plus a margin.
    Force {
        /// First sample of the window.
        start: usize,
        /// Samples the window passes.
        width: usize,
    },
}

impl WindowKind {
    /// An exponential window with time constant `tau_s` seconds at sample rate `fs`.
    ///
    /// ```
    /// use modalkit::prep::{Decay, WindowKind};
    /// let k = WindowKind::exponential_tau_s(0.5, 1000.0);
    /// assert_eq!(k, WindowKind::Exponential { decay: Decay::TauSamples(500.0) });
    /// ```
    pub fn exponential_tau_s(tau_s: f64, fs: f64) -> WindowKind {
        WindowKind::Exponential {
            decay: Decay::TauSamples(tau_s * fs),
        }
    }

    /// The name used in settings and on the command line (`hann`, `tukey:0.25`, ...).
    pub fn name(&self) -> String {
        match self {
            WindowKind::Rect => "rect".into(),
            WindowKind::Hann => "hann".into(),
            WindowKind::Hamming => "hamming".into(),
            WindowKind::Blackman => "blackman".into(),
            WindowKind::BlackmanHarris => "blackmanharris".into(),
            WindowKind::FlatTop => "flattop".into(),
            WindowKind::Tukey { alpha } => format!("tukey:{alpha}"),
            WindowKind::Exponential {
                decay: Decay::TauSamples(t),
            } => format!("exponential:tau_samples={t}"),
            WindowKind::Exponential {
                decay: Decay::FinalValue(v),
            } => format!("exponential:final={v}"),
            WindowKind::Force { start, width } => format!("force:start={start},width={width}"),
        }
    }

    /// True for the windows whose periodic and symmetric forms differ (all but rect and the
    /// impact-testing windows).
    pub fn has_periodic_form(&self) -> bool {
        !matches!(
            self,
            WindowKind::Rect | WindowKind::Exponential { .. } | WindowKind::Force { .. }
        )
    }
}

impl fmt::Display for WindowKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for WindowKind {
    type Err = WindowError;
    /// Parses `rect` (`boxcar`, `rectangular`), `hann` (`hanning`), `hamming`, `blackman`,
    /// `blackmanharris`, `flattop`, `tukey:ALPHA` (`tukey` alone is alpha 0.5, scipy's default).
    ///
    /// ```
    /// use modalkit::prep::WindowKind;
    /// assert_eq!("tukey:0.25".parse::<WindowKind>().unwrap(), WindowKind::Tukey { alpha: 0.25 });
    /// assert!("kaiser".parse::<WindowKind>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        let (name, param) = match lower.split_once(':') {
            Some((n, p)) => (n.trim(), Some(p.trim())),
            None => (lower.as_str(), None),
        };
        let no_param = |k: WindowKind| match param {
            None => Ok(k),
            Some(_) => Err(WindowError::UnknownName(s.to_string())),
        };
        match name {
            "rect" | "rectangular" | "boxcar" => no_param(WindowKind::Rect),
            "hann" | "hanning" => no_param(WindowKind::Hann),
            "hamming" => no_param(WindowKind::Hamming),
            "blackman" => no_param(WindowKind::Blackman),
            "blackmanharris" => no_param(WindowKind::BlackmanHarris),
            "flattop" => no_param(WindowKind::FlatTop),
            "tukey" => {
                let alpha = match param {
                    None => TUKEY_DEFAULT_ALPHA,
                    Some(p) => p
                        .parse::<f64>()
                        .map_err(|_| WindowError::BadAlpha(f64::NAN))?,
                };
                if !(0.0..=1.0).contains(&alpha) {
                    return Err(WindowError::BadAlpha(alpha));
                }
                Ok(WindowKind::Tukey { alpha })
            }
            _ => Err(WindowError::UnknownName(s.to_string())),
        }
    }
}

/// scipy.signal.windows.tukey's default taper fraction.
pub const TUKEY_DEFAULT_ALPHA: f64 = 0.5;

/// A window could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WindowError {
    /// A window needs at least one point.
    #[error("a window needs at least one point")]
    ZeroLength,
    /// Tukey alpha outside [0, 1] or not a number.
    #[error("tukey alpha must be a number between 0 and 1, got {0}")]
    BadAlpha(f64),
    /// Exponential decay parameters out of range.
    #[error(
        "exponential window: tau must be a positive number of samples and the final value must lie in (0, 1), got {0}"
    )]
    BadDecay(f64),
    /// A force window that selects no sample.
    #[error(
        "force window of width {width} starting at sample {start} selects no sample of a {len}-point segment"
    )]
    EmptyForceWindow {
        /// First sample of the window.
        start: usize,
        /// Samples the window passes.
        width: usize,
        /// Length of the segment, samples.
        len: usize,
    },
    /// Not a window modalkit knows.
    #[error(
        "unknown window '{0}'; use hann, hamming, blackman, blackmanharris, flattop, tukey:ALPHA or rect"
    )]
    UnknownName(String),
}

/// A window of a given length with its values and correction factors.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    kind: WindowKind,
    symmetric: bool,
    values: Vec<f64>,
    sum: f64,
    sum_sq: f64,
}

impl Window {
    /// Builds a window of `len` points; `symmetric = false` gives the periodic (DFT-even) form
    /// used for spectral analysis.
    ///
    /// ```
    /// use modalkit::prep::{Window, WindowKind};
    /// let w = Window::new(WindowKind::Hann, 4, false).unwrap();
    /// let expect = [0.0, 0.5, 1.0, 0.5];
    /// assert!(w.values().iter().zip(expect).all(|(a, b)| (a - b).abs() < 1e-15));
    /// assert!((w.coherent_gain() - 0.5).abs() < 1e-15);
    /// assert!((w.enbw_bins() - 1.5).abs() < 1e-12);
    /// ```
    pub fn new(kind: WindowKind, len: usize, symmetric: bool) -> Result<Window, WindowError> {
        if len == 0 {
            return Err(WindowError::ZeroLength);
        }
        // scipy builds a periodic window as the symmetric one of length L + 1, truncated; a
        // one-point window is [1] in both forms (scipy's length guard comes first).
        let m = if symmetric || len == 1 { len } else { len + 1 };
        let mut values = match kind {
            WindowKind::Rect => vec![1.0; len],
            WindowKind::Hann => general_cosine(m, &HANN),
            WindowKind::Hamming => general_cosine(m, &[HAMMING_ALPHA, 1.0 - HAMMING_ALPHA]),
            WindowKind::Blackman => general_cosine(m, &BLACKMAN),
            WindowKind::BlackmanHarris => general_cosine(m, &BLACKMAN_HARRIS),
            WindowKind::FlatTop => general_cosine(m, &FLATTOP),
            WindowKind::Tukey { alpha } => {
                if !(0.0..=1.0).contains(&alpha) {
                    return Err(WindowError::BadAlpha(alpha));
                }
                tukey(m, alpha)
            }
            WindowKind::Exponential { decay } => {
                let tau = exponential_tau(decay, len)?;
                (0..len).map(|n| (-(n as f64) / tau).exp()).collect()
            }
            WindowKind::Force { start, width } => {
                let end = start.saturating_add(width).min(len);
                if start >= end {
                    return Err(WindowError::EmptyForceWindow { start, width, len });
                }
                (0..len)
                    .map(|n| if (start..end).contains(&n) { 1.0 } else { 0.0 })
                    .collect()
            }
        };
        values.truncate(len);
        let sum = values.iter().sum();
        let sum_sq = values.iter().map(|v| v * v).sum();
        Ok(Window {
            kind,
            symmetric,
            values,
            sum,
            sum_sq,
        })
    }

    /// The periodic (DFT-even) form, scipy's default for spectral analysis.
    pub fn periodic(kind: WindowKind, len: usize) -> Result<Window, WindowError> {
        Window::new(kind, len, false)
    }

    /// The window's kind.
    pub fn kind(&self) -> WindowKind {
        self.kind
    }

    /// Whether the symmetric form was asked for.
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// The window's samples.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Length, samples.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it has no samples.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// sum(w)
    pub fn sum(&self) -> f64 {
        self.sum
    }

    /// sum(w^2)
    pub fn sum_sq(&self) -> f64 {
        self.sum_sq
    }

    /// Coherent gain sum(w) / L (Hann 0.5, Hamming 0.54, flat top 0.216).
    pub fn coherent_gain(&self) -> f64 {
        self.sum / self.len() as f64
    }

    /// Equivalent noise bandwidth in bins: L sum(w^2) / (sum w)^2 (Hann 1.5, flat top 3.77).
    pub fn enbw_bins(&self) -> f64 {
        self.len() as f64 * self.sum_sq / (self.sum * self.sum)
    }

    /// Equivalent noise bandwidth in Hz for segments of L samples at `fs`: fs sum(w^2)/(sum w)^2.
    /// (For a segment zero-padded to nfft this is still the ENBW; the line spacing is fs/nfft.)
    pub fn enbw_hz(&self, fs: f64) -> f64 {
        fs * self.sum_sq / (self.sum * self.sum)
    }

    /// Amplitude correction factor 1 / coherent gain: multiplies a windowed linear spectrum so
    /// a tone on a line reads its true amplitude.
    pub fn amplitude_correction(&self) -> f64 {
        1.0 / self.coherent_gain()
    }

    /// Energy correction factor 1 / sqrt(mean(w^2)): multiplies a windowed linear spectrum so
    /// broadband energy (rms) is preserved.
    pub fn energy_correction(&self) -> f64 {
        1.0 / (self.sum_sq / self.len() as f64).sqrt()
    }

    /// The time constant in samples of an exponential window, `None` for other windows. It adds
    /// apparent damping: zeta_true = zeta_measured - 1 / (tau_s * w_n), with tau_s = tau / fs.
    pub fn exponential_tau_samples(&self) -> Option<f64> {
        match self.kind {
            WindowKind::Exponential { decay } => exponential_tau(decay, self.len()).ok(),
            _ => None,
        }
    }
}

fn exponential_tau(decay: Decay, len: usize) -> Result<f64, WindowError> {
    match decay {
        Decay::TauSamples(t) if t.is_finite() && t > 0.0 => Ok(t),
        Decay::FinalValue(v) if v > 0.0 && v < 1.0 => {
            if len < 2 {
                Ok(f64::INFINITY)
            } else {
                Ok((len - 1) as f64 / -v.ln())
            }
        }
        Decay::TauSamples(t) => Err(WindowError::BadDecay(t)),
        Decay::FinalValue(v) => Err(WindowError::BadDecay(v)),
    }
}

/// sum_k a_k cos(k theta_n), theta_n = numpy.linspace(-pi, pi, m) (scipy general_cosine).
fn general_cosine(m: usize, a: &[f64]) -> Vec<f64> {
    if m <= 1 {
        return vec![1.0; m];
    }
    let step = (PI - -PI) / (m - 1) as f64;
    (0..m)
        .map(|n| {
            let theta = if n == m - 1 {
                PI
            } else {
                n as f64 * step + -PI
            };
            let mut w = 0.0;
            for (k, &ak) in a.iter().enumerate() {
                w += ak * (k as f64 * theta).cos();
            }
            w
        })
        .collect()
}

/// scipy.signal.windows.tukey(m, alpha, sym=True).
fn tukey(m: usize, alpha: f64) -> Vec<f64> {
    if m <= 1 || alpha <= 0.0 {
        return vec![1.0; m];
    }
    if alpha >= 1.0 {
        return general_cosine(m, &HANN);
    }
    let mm1 = (m - 1) as f64;
    let width = (alpha * mm1 / 2.0).floor() as usize;
    (0..m)
        .map(|n| {
            let nf = n as f64;
            if n <= width {
                0.5 * (1.0 + (PI * (-1.0 + 2.0 * nf / alpha / mm1)).cos())
            } else if n < m - width - 1 {
                1.0
            } else {
                0.5 * (1.0 + (PI * (-2.0 / alpha + 1.0 + 2.0 * nf / alpha / mm1)).cos())
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_window_factors() {
        let n = 4096;
        let cases = [
            (WindowKind::Hann, 0.5, 1.5),
            (WindowKind::Hamming, 0.54, 1.363),
            (WindowKind::FlatTop, 0.216, 3.77),
            (WindowKind::Rect, 1.0, 1.0),
        ];
        for (kind, cg, enbw) in cases {
            let w = Window::periodic(kind, n).unwrap();
            assert!((w.coherent_gain() - cg).abs() < 1e-3, "{kind}");
            assert!((w.enbw_bins() - enbw).abs() < 1e-2, "{kind}");
        }
    }

    #[test]
    fn impact_windows() {
        let e = Window::new(
            WindowKind::Exponential {
                decay: Decay::FinalValue(0.01),
            },
            101,
            false,
        )
        .unwrap();
        assert!((e.values()[100] - 0.01).abs() < 1e-12);
        assert!((e.exponential_tau_samples().unwrap() - 100.0 / 100f64.ln()).abs() < 1e-9);
        let f = Window::new(WindowKind::Force { start: 2, width: 3 }, 8, false).unwrap();
        assert_eq!(f.values(), &[0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        assert!(Window::new(WindowKind::Force { start: 9, width: 3 }, 8, false).is_err());
        assert!(Window::new(WindowKind::Tukey { alpha: 1.5 }, 8, false).is_err());
        assert!(Window::new(WindowKind::Hann, 0, false).is_err());
    }
}
