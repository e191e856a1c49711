//! Spectral estimation: Welch PSD/CSD/coherence, correlation and spectrogram, matching
//! scipy.signal for the same parameters.
//!
//! Conventions (see `docs/conventions.md`):
//! - Cross spectrum P_xy = c_m mean_k(conj(X_k) Y_k) / D: the FIRST argument is conjugated, as
//!   in scipy.signal.csd, so H1 = P_fx / P_ff has phase -2 pi f d / fs for a delay of d samples.
//! - D = fs sum(w^2) for [`Scaling::Density`] (unit^2/Hz), (sum w)^2 for
//!   [`Scaling::Spectrum`] (unit^2: a sine of amplitude A reads A^2/2 in its bin).
//! - One-sided: c_m = 2 except at DC and (for even nfft) at Nyquist.
//! - Segments K = floor((N - noverlap) / (nperseg - noverlap)); leftover samples are dropped.
//! - Windows are periodic by default ([`crate::prep::Window`]).
//!
//! [`WelchAnalyzer`] is the streaming engine (push blocks, then finish; memory proportional to
//! nperseg); [`welch`], [`csd`] and [`coherence`] are whole-slice conveniences built on it.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::prep::WindowError;

pub mod codes;
mod correlation;
mod hilbert;
mod plans;
pub use plans::FftPlan;
mod welch;

pub use correlation::{
    Correlation, CorrelationConfig, CorrelationSettings, Normalization, autocorrelation,
    cross_correlation,
};
pub use hilbert::{analytic_signal, envelope};
pub use welch::{
    Coherence, CrossSpectra, Csd, Psd, SpectralSettings, Spectrogram, WelchAnalyzer, WelchConfig,
    coherence, csd, spectrogram, spectrogram_config, welch,
};

/// The [`codes::COHERENCE_ONE_AVERAGE`] warning when only one `what` (segment, hit) was
/// averaged: one text for the Welch coherence, the FRF estimates and `modes`.
///
/// ```
/// let w = modalkit::spectral::coherence_one_average("hit");
/// assert_eq!(w.code, modalkit::spectral::codes::COHERENCE_ONE_AVERAGE);
/// assert!(w.message.starts_with("only one hit averaged: the coherence is identically 1"));
/// ```
pub fn coherence_one_average(what: &str) -> crate::Warning {
    crate::Warning::new(
        codes::COHERENCE_ONE_AVERAGE,
        format!(
            "only one {what} averaged: the coherence is identically 1 and carries no \
             information, and no random error can be given; average several"
        ),
    )
}

/// The [`codes::NPERSEG_REDUCED`] warning: a segment of `nperseg` samples was asked for a
/// record of only `record` samples, so nperseg is the record's length. One text wherever a
/// Welch spectrum is shortened (`psd`, `spectrogram`, `oma`, the report, the library).
///
/// ```
/// let w = modalkit::spectral::nperseg_reduced(4096, 1000);
/// assert_eq!(w.code, modalkit::spectral::codes::NPERSEG_REDUCED);
/// assert_eq!(
///     w.message,
///     "nperseg = 4096 is longer than the record (1000 samples); using nperseg = 1000"
/// );
/// ```
pub fn nperseg_reduced(nperseg: usize, record: usize) -> crate::Warning {
    crate::Warning::new(
        codes::NPERSEG_REDUCED,
        format!(
            "nperseg = {nperseg} is longer than the record ({record} samples); using nperseg = \
             {record}"
        ),
    )
}

/// Floating-point precision of the segment FFTs. The sums over segments are always formed in
/// double precision; only the transform (window, FFT) of each segment is single in `F32`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// Single-precision FFTs where the input holds no more than 24 significant bits (float32
    /// or 8/16/24-bit integer WAV), double otherwise: as scipy computes float32 input in single
    /// precision.
    #[default]
    Auto,
    /// Single-precision FFTs (24-bit mantissa).
    F32,
    /// Double-precision FFTs.
    F64,
}

/// Significant bits a single-precision float holds (23 stored + 1 implicit): inputs with no
/// more lose nothing in an `f32` FFT's input.
pub const F32_MANTISSA_BITS: u32 = 24;

impl Precision {
    /// `auto`, `f32` or `f64`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::Auto => "auto",
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }

    /// The precision used for an input of `input_bits` significant bits per sample (`None`:
    /// unknown, e.g. CSV text): `Auto` is `F32` for at most [`F32_MANTISSA_BITS`] bits.
    ///
    /// ```
    /// use modalkit::spectral::Precision;
    /// assert_eq!(Precision::Auto.resolve(Some(16)), Precision::F32);
    /// assert_eq!(Precision::Auto.resolve(Some(32)), Precision::F64);
    /// assert_eq!(Precision::Auto.resolve(None), Precision::F64);
    /// assert_eq!(Precision::F32.resolve(None), Precision::F32);
    /// ```
    pub fn resolve(self, input_bits: Option<u32>) -> Precision {
        match self {
            Precision::Auto => match input_bits {
                Some(b) if b <= F32_MANTISSA_BITS => Precision::F32,
                _ => Precision::F64,
            },
            other => other,
        }
    }
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Precision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Precision::Auto),
            "f32" | "single" => Ok(Precision::F32),
            "f64" | "double" => Ok(Precision::F64),
            other => Err(format!("unknown precision '{other}'; use f32, f64 or auto")),
        }
    }
}

/// Normalization of a spectrum.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Scaling {
    /// Power spectral density, unit^2/Hz: D = fs sum(w^2).
    #[default]
    Density,
    /// Power spectrum, unit^2: D = (sum w)^2; a sine of amplitude A reads A^2/2.
    Spectrum,
}

impl Scaling {
    /// `density` or `spectrum`, as in settings and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scaling::Density => "density",
            Scaling::Spectrum => "spectrum",
        }
    }
}

impl fmt::Display for Scaling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scaling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "density" => Ok(Scaling::Density),
            "spectrum" => Ok(Scaling::Spectrum),
            other => Err(format!(
                "unknown scaling '{other}'; use density or spectrum"
            )),
        }
    }
}

/// How segment spectra are averaged.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Average {
    /// Arithmetic mean (Welch).
    #[default]
    Mean,
    /// Median (robust to transients), divided by scipy's bias factor; real and imaginary parts
    /// of cross spectra are medianed separately, as scipy does. Keeps every segment spectrum,
    /// so memory grows with the record length.
    Median,
}

impl Average {
    /// `mean` or `median`, as in settings and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Average::Mean => "mean",
            Average::Median => "median",
        }
    }
}

impl fmt::Display for Average {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Average {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "mean" => Ok(Average::Mean),
            "median" => Ok(Average::Median),
            other => Err(format!("unknown average '{other}'; use mean or median")),
        }
    }
}

/// Errors from spectral estimation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SpectralError {
    /// No samples at all.
    #[error("no samples to analyse")]
    EmptyInput,
    /// nperseg must be at least 1.
    #[error("nperseg must be at least 1")]
    ZeroNperseg,
    /// noverlap must be smaller than nperseg.
    #[error("noverlap ({noverlap}) must be smaller than nperseg ({nperseg})")]
    NoverlapTooLarge {
        #[doc = "Overlap, samples."]
        noverlap: usize,
        #[doc = "Segment length, samples."]
        nperseg: usize,
    },
    /// nfft must be at least nperseg.
    #[error("nfft ({nfft}) must be at least nperseg ({nperseg})")]
    NfftTooSmall {
        #[doc = "FFT length, samples."]
        nfft: usize,
        #[doc = "Segment length, samples."]
        nperseg: usize,
    },
    /// The sample rate must be positive and finite.
    #[error("sample rate must be a positive finite number of Hz, got {0}")]
    BadSampleRate(f64),
    /// Channels of one analysis must be equally long.
    #[error("channels differ in length: {0} and {1} samples")]
    LengthMismatch(usize, usize),
    /// A block had the wrong number of channels.
    #[error("expected {expected} channels in the block, got {got}")]
    ChannelCount {
        #[doc = "Channels the analyzer was made for."]
        expected: usize,
        #[doc = "Channels in the block."]
        got: usize,
    },
    /// A requested channel pair is out of range.
    #[error("channel pair ({0}, {1}) is out of range for {2} channels")]
    BadPair(usize, usize, usize),
    /// The stream ended before one full segment.
    #[error("only {samples} samples, fewer than one segment of nperseg = {nperseg}")]
    TooShort {
        #[doc = "Samples in the stream."]
        samples: u64,
        #[doc = "Segment length, samples."]
        nperseg: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} of channel {channel} is not finite ({value})")]
    NotFinite {
        /// 0-based channel index.
        channel: usize,
        /// 0-based sample index.
        index: u64,
        /// The sample.
        value: f64,
    },
    /// The window could not be built.
    #[error(transparent)]
    Window(#[from] WindowError),
    /// A size beyond the record or the memory budget (see [`crate::limits`]).
    #[error(transparent)]
    TooLarge(#[from] crate::limits::TooLarge),
    /// An internal FFT length mismatch (a bug).
    #[error("FFT failed: {0}")]
    Fft(String),
}

/// scipy's bias of the median of n periodograms relative to their mean (scipy.signal
/// `_median_bias`, from Allen et al., "FINDCHIRP", Phys. Rev. D 85, 2012, appendix B):
/// 1 + sum over i = 1..(n-1)/2 of (1/(2i+1) - 1/(2i)).
///
/// ```
/// use modalkit::spectral::median_bias;
/// assert_eq!(median_bias(1), 1.0);
/// assert!((median_bias(3) - (1.0 + 1.0 / 3.0 - 0.5)).abs() < 1e-15);
/// ```
pub fn median_bias(n: usize) -> f64 {
    let mut sum = 0.0;
    for i in 1..=(n.saturating_sub(1) / 2) {
        let ii2 = 2.0 * i as f64;
        sum += 1.0 / (ii2 + 1.0) - 1.0 / ii2;
    }
    1.0 + sum
}

/// The unit of an auto spectrum of a channel in `unit` under `scaling`: `g` gives `g^2/Hz`
/// (density) or `g^2` (spectrum); compound units are bracketed (`(m/s^2)^2/Hz`); an unknown
/// (empty) unit is treated as dimensionless (`1/Hz`, `1`).
///
/// ```
/// use modalkit::spectral::{Scaling, auto_unit};
/// assert_eq!(auto_unit("g", Scaling::Density), "g^2/Hz");
/// assert_eq!(auto_unit("m/s^2", Scaling::Spectrum), "(m/s^2)^2");
/// assert_eq!(auto_unit("", Scaling::Density), "1/Hz");
/// ```
pub fn auto_unit(unit: &str, scaling: Scaling) -> String {
    with_per_hz(squared(unit), scaling)
}

/// The unit of a cross spectrum between channels in `ux` and `uy`: `N*g/Hz`, `g^2/Hz`, ...
///
/// ```
/// use modalkit::spectral::{Scaling, cross_unit};
/// assert_eq!(cross_unit("N", "g", Scaling::Density), "N*g/Hz");
/// assert_eq!(cross_unit("g", "g", Scaling::Spectrum), "g^2");
/// ```
pub fn cross_unit(ux: &str, uy: &str, scaling: Scaling) -> String {
    if ux == uy {
        return auto_unit(ux, scaling);
    }
    let product = match (ux.is_empty(), uy.is_empty()) {
        (true, true) => String::new(),
        (true, false) => bracket(uy),
        (false, true) => bracket(ux),
        (false, false) => format!("{}*{}", bracket(ux), bracket(uy)),
    };
    with_per_hz(product, scaling)
}

fn bracket(u: &str) -> String {
    if u.chars().all(|c| c.is_alphanumeric() || c == '_') {
        u.to_string()
    } else {
        format!("({u})")
    }
}

fn squared(u: &str) -> String {
    if u.is_empty() {
        String::new()
    } else {
        format!("{}^2", bracket(u))
    }
}

fn with_per_hz(u: String, scaling: Scaling) -> String {
    match (scaling, u.is_empty()) {
        (Scaling::Density, true) => "1/Hz".into(),
        (Scaling::Density, false) => format!("{u}/Hz"),
        (Scaling::Spectrum, true) => "1".into(),
        (Scaling::Spectrum, false) => u,
    }
}
