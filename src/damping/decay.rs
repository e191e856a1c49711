//! The whole decay analysis: find the mode, isolate it, remove offset and drift, pick the
//! peaks, fit the log decrement (with its interval), the Hilbert envelope and the amplitude
//! dependence, and the half-power width of the record's own spectrum for comparison.
//!
//! Steps, in order:
//! 1. Spectrum of the record (one rectangular segment, linear trend removed, end tapered) and
//!    the modes seen in it. The analysed mode is the strongest (or the one nearest
//!    [`DecayConfig::mode_hz`]; with a band, the strongest inside the band).
//! 2. With `band_hz`, or when other modes are seen, a zero-phase Butterworth band-pass
//!    isolates the mode (automatic band: half-way, geometrically, to the neighbouring modes,
//!    at most an octave either side). The filter's ringing time is left out at both ends.
//! 3. Offset and linear drift: a least-squares fit of c0 + c1 t + e^(-alpha t)(a cos w_d t +
//!    b sin w_d t) over the decay (alpha, w_d from a first pass) gives the baseline, which is
//!    subtracted; its residual gives the noise level. Done twice.
//! 4. Peaks one per half period from the largest one on, each from a local sinusoid fit;
//!    those whose value is at least [`NOISE_FLOOR_FACTOR`] times their own noise standard
//!    deviation are usable, up to the first that is not.
//! 5. Weighted fit of ln|peak| (see [`super::logdec::fit_peaks`]) and the n-cycle form.
//! 6. The reported zeta: a least-squares fit of the decaying sinusoid (plus baseline) to the
//!    samples, started from the ln|peak| fit ([`super::timefit`]); the ln|peak| fit is
//!    reported instead when the two disagree or the fit fails.
//! 7. The envelope fit, the amplitude table, half-power, and the exponential-window
//!    correction.

use crate::Warning;
use crate::prep::{BandKind, Sos, butterworth, sosfiltfilt_padlen};
use crate::prep::{Detrend, detrend};

use super::amplitude::{AmplitudeDependence, amplitude_dependence};
use super::envelope::{EnvelopeFit, fit_envelope};
use super::half_power::{HalfPower, SpectrumKind, half_power};
use super::logdec::{LogDecrementFit, MIN_PEAKS, NPeakDecrement, fit_peaks, n_peak_decrement};
use super::peaks::{
    Peak, SpectralMode, decay_spectrum, detect_peaks, mode_search_spectrum, modes_in_spectrum,
};
use super::timefit::{DecaySineFit, DecayingPhasor, TimeFitConfig, fit_decaying_sinusoid};
use super::{DampingError, ExponentialWindowCorrection, remove_exponential_window};

/// A peak is usable while it is at least this many of its own noise standard deviations
/// above zero (the bias of ln|peak| is then below 0.5 %, and is corrected to first order).
pub const NOISE_FLOOR_FACTOR: f64 = 10.0;
/// Time-domain work wants at least 10 samples per cycle (project conventions, "Sampling").
pub const MIN_SAMPLES_PER_CYCLE: f64 = 10.0;
/// Default Butterworth order of the band-pass (applied forward and backward).
pub const DEFAULT_BAND_ORDER: usize = 4;
/// The band-pass rings for the time its impulse response takes to fall to this fraction.
const FILTER_RING_FRACTION: f64 = 1e-2;
/// The automatic band reaches at most this ratio below and above the mode (an octave).
const AUTO_BAND_MAX_RATIO: f64 = 2.0;
/// Hysteresis of the rest-level crossing count, relative to the largest excursion.
const CROSSING_HYSTERESIS: f64 = 0.05;
/// A decay must cross its rest level at least this often (one full cycle).
const MIN_CROSSINGS: usize = 2;
/// Crossings before the largest excursion that make a record a steady (not decaying)
/// oscillation rather than an overdamped one: five cycles.
const STEADY_MIN_CROSSINGS: usize = 10;
/// An R^2 of the ln|peak| fit below this earns a warning (a clean exponential gives > 0.99).
pub const LOW_R2: f64 = 0.98;
/// A band narrower than this many half-power bandwidths (2 zeta f_n) distorts the decay.
const MIN_BAND_OVER_MODE_WIDTH: f64 = 10.0;
/// Passes of the baseline / peak / fit refinement.
const REFINEMENT_PASSES: usize = 2;
/// The shortest record analysed.
const MIN_SAMPLES: usize = 16;
/// The time-domain fit and the ln|peak| fit estimate the same zeta from the same data; when
/// they differ by more than this many combined 95 % half-widths (about 4 standard errors) the
/// record is not the model both assume, and the more robust ln|peak| fit is reported.
const ESTIMATES_AGREE_HALF_WIDTHS: f64 = 2.0;
/// Below this relative difference the two estimates agree whatever their intervals say.
const AGREE_RELATIVE_FLOOR: f64 = 1e-9;
/// The time-domain fit uses at most this many samples after the last usable peak, beyond
/// TIME_FIT_TAIL_DECAY_TIMES decay times (only noise there; bounded cost on long records).
const TIME_FIT_MAX_TAIL_SAMPLES: usize = 1 << 20;
/// Decay times 1/alpha after the last usable peak the time-domain fit always includes.
const TIME_FIT_TAIL_DECAY_TIMES: f64 = 3.0;
/// Points per band width (and at least this many over 0..fs/2) in the noise-bandwidth integral.
const NOISE_BANDWIDTH_POINTS: usize = 4096;

/// What to analyse and how.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct DecayConfig {
    /// Band-pass (zero-phase) around one mode first, (low, high) Hz.
    pub band_hz: Option<(f64, f64)>,
    /// Analyse the mode nearest this frequency (Hz) instead of the strongest.
    pub mode_hz: Option<f64>,
    /// Fit window start, s from the first sample (default: the largest peak).
    pub start_s: Option<f64>,
    /// Fit window end, s (default: the last peak above the noise floor).
    pub end_s: Option<f64>,
    /// Fit at most this many cycles from the start.
    pub cycles: Option<f64>,
    /// Butterworth order of the band-pass.
    pub band_order: usize,
    /// The record was multiplied by exp(-t / tau) (impact-test exponential window): remove the
    /// damping it added.
    pub exponential_window_tau_s: Option<f64>,
}

impl Default for DecayConfig {
    fn default() -> Self {
        DecayConfig {
            band_hz: None,
            mode_hz: None,
            start_s: None,
            end_s: None,
            cycles: None,
            band_order: DEFAULT_BAND_ORDER,
            exponential_window_tau_s: None,
        }
    }
}

impl DecayConfig {
    /// Checks the settings that need no record: each refusal is a [`DampingError::Setting`]
    /// naming the field (`band_hz`, `start_s`, `end_s`, `cycles`, `band_order`). The band's
    /// upper edge is checked against the Nyquist frequency when the record is analysed.
    ///
    /// ```
    /// use modalkit::damping::decay::DecayConfig;
    /// assert!(DecayConfig::default().check().is_ok());
    /// let bad = DecayConfig { cycles: Some(0.0), ..DecayConfig::default() };
    /// assert_eq!(bad.check().unwrap_err().to_string(), "`cycles` must be at least 1");
    /// ```
    pub fn check(&self) -> Result<(), DampingError> {
        let refuse = |setting: &'static str, message: String| {
            Err(DampingError::Setting { setting, message })
        };
        if let Some((lo, hi)) = self.band_hz
            && !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo)
        {
            return refuse(
                "band_hz",
                format!("must be LO:HI in Hz with 0 < LO < HI, got {lo}:{hi}"),
            );
        }
        if self.band_order == 0 {
            return refuse("band_order", "must be at least 1".into());
        }
        for (name, v) in [
            ("start_s", self.start_s),
            ("end_s", self.end_s),
            ("cycles", self.cycles),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return refuse(name, format!("must be a non-negative number, got {v}"));
            }
        }
        if self.cycles == Some(0.0) {
            return refuse("cycles", "must be at least 1".into());
        }
        if let (Some(s), Some(e)) = (self.start_s, self.end_s)
            && e <= s
        {
            return refuse(
                "end_s",
                format!("{e} s must be after the window's start {s} s"),
            );
        }
        Ok(())
    }
}

/// Where the band-pass came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BandSource {
    /// `band_hz` was given.
    User,
    /// Other modes were seen; the band was chosen around the analysed one.
    Automatic,
}

/// The band-pass applied.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct AppliedBand {
    /// Lower band edge, Hz.
    pub low_hz: f64,
    /// Upper band edge, Hz.
    pub high_hz: f64,
    /// Butterworth order (applied forward and backward).
    pub order: usize,
    /// Who chose the band.
    pub source: BandSource,
    /// Time left out at each end for the filter's ringing, s.
    pub ring_time_s: f64,
}

/// Which estimate `zeta`, `zeta_ci95` and the frequencies come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Estimate {
    /// The least-squares fit of the decaying sinusoid to the samples ([`super::timefit`]).
    TimeDomainFit,
    /// The weighted ln|peak| fit ([`super::logdec::fit_peaks`]): the time-domain fit failed or
    /// disagreed with it.
    LogDecrementFit,
}

enum Primary {
    TimeFit(DecaySineFit),
    LogDecrement(Option<DecaySineFit>),
}

/// Window of the time-domain fit, s.
struct TimeFitWindow {
    start_s: f64,
    end_s: f64,
}

/// (fs/2) |H_ff(f)|^2 / integral_0^(fs/2) |H_ff|^2 df of the forward-backward filter
/// (H_ff = |H|^2), and that noise bandwidth in Hz: white noise through the band-pass has a
/// residual variance that is this factor smaller than the equivalent white noise at f.
fn band_noise(sos: &Sos, fs: f64, f: f64, low_hz: f64, high_hz: f64) -> (f64, f64) {
    let nyquist = fs / 2.0;
    let step = ((high_hz - low_hz) / NOISE_BANDWIDTH_POINTS as f64)
        .min(nyquist / NOISE_BANDWIDTH_POINTS as f64)
        .max(nyquist / (64 * NOISE_BANDWIDTH_POINTS) as f64);
    let points = (nyquist / step).ceil() as usize;
    let h4 = |v: f64| sos.magnitude_at(v).powi(4);
    // Trapezoid rule.
    let mut integral = 0.5 * (h4(0.0) + h4(nyquist));
    for k in 1..points {
        integral += h4(k as f64 * nyquist / points as f64);
    }
    integral *= nyquist / points as f64;
    let at = h4(f);
    if integral > 0.0 && at > 0.0 {
        (nyquist * at / integral, integral / at)
    } else {
        (1.0, nyquist)
    }
}

/// The refinement fit over the window, from the ln|peak| fit's decay rate and frequency.
fn time_domain_fit(
    y: &[f64],
    fs: f64,
    fit: &LogDecrementFit,
    used: &[Peak],
    window: TimeFitWindow,
    band: Option<(&Sos, &AppliedBand)>,
) -> Result<DecaySineFit, DampingError> {
    let n = y.len();
    let idx = |t: f64| ((t * fs).round().max(0.0) as usize).min(n);
    let i0 = idx(window.start_s);
    let last = used.last().map_or(window.start_s, |p| p.time_s);
    let informative = idx(last + TIME_FIT_TAIL_DECAY_TIMES / fit.decay_rate_per_s);
    let i1 = idx(window.end_s)
        .min(
            informative
                .max(idx(last))
                .saturating_add(TIME_FIT_MAX_TAIL_SAMPLES),
        )
        .min(n);
    let omega = 2.0 * std::f64::consts::PI * fit.damped_frequency_hz;
    let mut cfg = TimeFitConfig::default();
    if let Some((sos, b)) = band {
        let f = fit.damped_frequency_hz;
        let (factor, bandwidth) = band_noise(sos, fs, f, b.low_hz, b.high_hz);
        cfg.with_baseline = false;
        cfg.noise_variance_factor = factor;
        // Independent noise samples in the window: about 2 B T for a noise bandwidth B.
        let t = i1.saturating_sub(i0) as f64 / fs;
        cfg.dof = Some((2.0 * bandwidth * t - 4.0).max(1.0));
    }
    fit_decaying_sinusoid(y, fs, i0, i1, fit.decay_rate_per_s, omega, &cfg)
}

/// A peak as reported: time, signed value, and whether it is in the fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct ReportedPeak {
    /// Peak time, s.
    pub time_s: f64,
    /// Signed peak value, in the record's unit.
    pub value: f64,
}

/// Everything a decay analysis found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct DecayAnalysis {
    /// f_n = f_d / sqrt(1 - zeta^2), Hz.
    pub natural_frequency_hz: f64,
    /// f_d, Hz (from the time-domain fit, or the peak spacing; see `estimate`).
    pub damped_frequency_hz: f64,
    /// Which fit `zeta`, its interval and the frequencies come from.
    pub estimate: Estimate,
    /// The time-domain least-squares fit (before any exponential-window correction).
    pub time_fit: Option<DecaySineFit>,
    /// delta = zeta w_n T_d from the least-squares fit.
    pub log_decrement: f64,
    /// zeta (exponential-window correction applied when one was declared).
    pub zeta: f64,
    /// 95 % confidence interval of `zeta` [low, high].
    pub zeta_ci95: [f64; 2],
    /// R^2 of the ln|peak| fit.
    pub fit_r2: f64,
    /// How the main numbers were obtained.
    pub method: String,
    /// The ln|peak| fit in full (before any exponential-window correction).
    pub fit: LogDecrementFit,
    /// The textbook's n-cycle form over the same peaks.
    pub n_peak: Option<NPeakDecrement>,
    /// The peaks in the fit.
    pub peaks_used: Vec<ReportedPeak>,
    /// Every peak found (for plots): the fit uses a consecutive run of them.
    pub peaks_found: Vec<ReportedPeak>,
    /// Fit window, s.
    pub window_s: [f64; 2],
    /// Standard deviation of the noise in the analysed signal (fit residual).
    pub noise_rms: f64,
    /// The Hilbert-envelope estimate (exp-window corrected like `zeta`).
    pub envelope: Option<EnvelopeFit>,
    /// zeta over successive windows.
    pub amplitude_dependence: Option<AmplitudeDependence>,
    /// Half-power width of the analysed signal's own power spectrum (exp-window corrected).
    pub half_power: Option<HalfPower>,
    /// Modes seen in the record's spectrum.
    pub modes_seen: Vec<SpectralMode>,
    /// The spectral frequency of the analysed mode, Hz.
    pub analysed_mode_hz: f64,
    /// The band-pass applied, if any.
    pub band: Option<AppliedBand>,
    /// The exponential-window correction, when a window time constant was given.
    pub exponential_window: Option<ExponentialWindowCorrection>,
    /// The signal analysed (band-passed, baseline removed), for plots.
    #[serde(skip)]
    pub signal: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The settings used.
    pub settings: DecayConfig,
    /// Warnings with stable codes.
    pub warnings: Vec<Warning>,
}

fn check_input(x: &[f64], fs: f64, cfg: &DecayConfig) -> Result<(), DampingError> {
    super::positive("sample rate", fs)?;
    if x.len() < MIN_SAMPLES {
        return Err(DampingError::BadInput(format!(
            "a decay record needs at least {MIN_SAMPLES} samples, got {}",
            x.len()
        )));
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(DampingError::NonFinite {
            what: "the record",
            index,
        });
    }
    cfg.check()?;
    if let Some((lo, hi)) = cfg.band_hz
        && hi >= fs / 2.0
    {
        return Err(DampingError::Setting {
            setting: "band_hz",
            message: format!(
                "{lo}:{hi} Hz must lie below the Nyquist frequency {} Hz",
                fs / 2.0
            ),
        });
    }
    Ok(())
}

fn describe_modes(modes: &[SpectralMode]) -> String {
    modes
        .iter()
        .map(|m| format!("{:.4} Hz ({:.1} dB)", m.frequency_hz, m.level_db))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Modes seen in a decay record's spectrum (see [`super::peaks::modes_in_spectrum`]).
pub fn modes_of_record(x: &[f64], fs: f64) -> Result<Vec<SpectralMode>, DampingError> {
    Ok(modes_in_spectrum(&mode_search_spectrum(x, fs)?))
}

/// The modes seen and one analysis (or the reason there is none) per mode.
pub type AllModes = (Vec<SpectralMode>, Vec<Result<DecayAnalysis, DampingError>>);

/// Analyses every mode seen in the record, each in its own automatic band (unless
/// `cfg.band_hz` is set, which then limits the modes to that band). Returns the modes and one
/// result per mode.
pub fn analyse_all_modes(x: &[f64], fs: f64, cfg: &DecayConfig) -> Result<AllModes, DampingError> {
    check_input(x, fs, cfg)?;
    let modes = modes_of_record(x, fs)?;
    if modes.is_empty() {
        return Err(DampingError::NotOscillating {
            reason: "its spectrum has no peak away from DC".into(),
        });
    }
    let results = modes
        .iter()
        .filter(|m| {
            cfg.band_hz
                .is_none_or(|(lo, hi)| m.frequency_hz >= lo && m.frequency_hz <= hi)
        })
        .map(|m| {
            let mut c = cfg.clone();
            c.mode_hz = Some(m.frequency_hz);
            c.band_hz = None;
            analyse_decay(x, fs, &c)
        })
        .collect();
    Ok((modes, results))
}

/// Crossings of zero with hysteresis +-h, from index `from`.
/// Decay rate (1/s) between the largest |x| of the first and of the last quarter of `x`:
/// about 0 for a steady vibration, negative for a growing one.
fn quarter_decay_rate(x: &[f64], fs: f64) -> f64 {
    let q = (x.len() / 4).max(1);
    let peak = |s: &[f64]| s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (first, last) = (
        peak(&x[..q.min(x.len())]),
        peak(&x[x.len().saturating_sub(q)..]),
    );
    let dt = (x.len() - q) as f64 / fs;
    if first > 0.0 && last > 0.0 && dt > 0.0 {
        (first / last).ln() / dt
    } else {
        0.0
    }
}

fn crossings(x: &[f64], from: usize, h: f64) -> usize {
    let mut state = 0i8;
    let mut count = 0;
    for &v in x.iter().skip(from) {
        let s = if v > h {
            1
        } else if v < -h {
            -1
        } else {
            0
        };
        if s != 0 {
            if state != 0 && s != state {
                count += 1;
            }
            state = s;
        }
    }
    count
}

/// The model the baseline is fitted with: a decaying sinusoid e^(-alpha t) (a cos w t +
/// b sin w t), plus a line c0 + c1 t when `with_baseline`.
#[derive(Debug, Clone, Copy)]
struct Sinusoid {
    /// Decay rate, 1/s.
    alpha: f64,
    /// Angular frequency, rad/s.
    omega: f64,
    /// Fit the offset and drift too (no band-pass was applied).
    with_baseline: bool,
}

/// Least squares of y over `range` (every `stride`-th sample) on [1, tau, e^(-alpha t)
/// cos(w t), e^(-alpha t) sin(w t)] (t from the range's start, tau = t / duration); returns
/// the baseline coefficients (c0, c1 per second) and the residual sum of squares per sample.
fn baseline_fit(
    y: &[f64],
    fs: f64,
    range: std::ops::Range<usize>,
    stride: usize,
    model: Sinusoid,
) -> Option<(f64, f64, f64)> {
    use nalgebra::{Matrix4, Vector4};
    let (i0, i1) = (range.start, range.end);
    let (alpha, omega, with_baseline) = (model.alpha, model.omega, model.with_baseline);
    if i1 <= i0 + 8 || i1 > y.len() {
        return None;
    }
    let dur = (i1 - i0) as f64 / fs;
    let mut ata = Matrix4::<f64>::zeros();
    let mut aty = Vector4::<f64>::zeros();
    let mut yy = 0.0;
    let mut count = 0usize;
    let stride = stride.max(1);
    let phasor = DecayingPhasor::new(alpha, omega, stride as f64 / fs);
    for (i, (ec, es)) in (i0..i1).step_by(stride).zip(phasor) {
        let t = (i - i0) as f64 / fs;
        let b = if with_baseline {
            Vector4::new(1.0, t / dur, ec, es)
        } else {
            Vector4::new(0.0, 0.0, ec, es)
        };
        ata += b * b.transpose();
        aty += b * y[i];
        yy += y[i] * y[i];
        count += 1;
    }
    if !with_baseline {
        ata[(0, 0)] = 1.0;
        ata[(1, 1)] = 1.0;
    }
    let coef = ata.lu().solve(&aty)?;
    // Residual sum of squares of a least-squares fit: y'y - coef' A'y.
    let ss = (yy - coef.dot(&aty)).max(0.0);
    Some((coef[0], coef[1] / dur, ss / count as f64))
}

/// The baseline (offset and drift) and the noise level from [`refine_baseline`].
struct Baseline {
    /// Offset at the range's start.
    c0: f64,
    /// Drift, per second.
    c1: f64,
    /// Residual RMS: the noise level.
    noise_rms: f64,
    /// The refined decay rate, 1/s.
    alpha: f64,
    /// The refined angular frequency, rad/s.
    omega: f64,
}

/// The baseline (offset and drift) and the noise level from a least-squares fit of the
/// decaying sinusoid plus a line over `range`, with the decay rate refined by a golden-section
/// search around `model.alpha` and then omega (variable projection: the other four parameters
/// are linear). Fixing alpha at the peak fit's value instead lets the model error leak into
/// the baseline, which then biases the next peaks in alternating directions.
fn refine_baseline(
    y: &[f64],
    fs: f64,
    range: std::ops::Range<usize>,
    model: Sinusoid,
) -> Option<Baseline> {
    let (i0, i1) = (range.start, range.end);
    let (alpha, omega) = (model.alpha, model.omega);
    // The search evaluates the cost about 120 times: on every stride-th sample, keeping at
    // least this many samples per cycle (the sinusoid stays well resolved, the noise white).
    const SEARCH_SAMPLES_PER_CYCLE: f64 = 16.0;
    const SEARCH_FACTOR: f64 = 2.0;
    const ITERATIONS: usize = 40;
    if !(alpha > 0.0 && omega > 0.0) {
        return None;
    }
    let per_cycle = fs * 2.0 * std::f64::consts::PI / omega;
    let stride = ((per_cycle / SEARCH_SAMPLES_PER_CYCLE) as usize).max(1);
    let cost = |a: f64, w: f64| {
        let m = Sinusoid {
            alpha: a,
            omega: w,
            ..model
        };
        baseline_fit(y, fs, i0..i1, stride, m).map_or(f64::INFINITY, |r| r.2)
    };
    // The phase stays within a quarter cycle over the effective decay length for omega within
    // this range, where the cost is unimodal.
    let t_eff = ((i1 - i0) as f64 / fs).min(3.0 / alpha);
    let dw = 0.25 * std::f64::consts::PI / t_eff;
    let mut a = alpha;
    let mut w = omega;
    for step in 0..3 {
        if step == 1 {
            w = golden(|v| cost(a, v), w - dw, w + dw, ITERATIONS);
        } else {
            let la = golden(
                |v| cost(v.exp(), w),
                (a / SEARCH_FACTOR).ln(),
                (a * SEARCH_FACTOR).ln(),
                ITERATIONS,
            );
            a = la.exp();
        }
    }
    let best = Sinusoid {
        alpha: a,
        omega: w,
        ..model
    };
    let (c0, c1, ms) = baseline_fit(y, fs, i0..i1, 1, best)?;
    Some(Baseline {
        c0,
        c1,
        noise_rms: ms.sqrt(),
        alpha: a,
        omega: w,
    })
}

/// Golden-section minimum of `f` on [lo, hi].
fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, iterations: usize) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iterations {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    0.5 * (lo + hi)
}

/// Analyses one mode of a free-decay record sampled at `fs` Hz.
///
/// ```
/// use modalkit::damping::{DecayConfig, analyse_decay};
/// let fs = 1000.0;
/// let (f_n, zeta) = (12.0_f64, 0.01_f64);
/// let w_n = 2.0 * std::f64::consts::PI * f_n;
/// let w_d = w_n * (1.0 - zeta * zeta).sqrt();
/// // A decay with a DC offset and a slow drift.
/// let x: Vec<f64> = (0..8000)
///     .map(|i| {
///         let t = i as f64 / fs;
///         0.3 + 0.02 * t + (-zeta * w_n * t).exp() * (w_d * t + 0.5).sin()
///     })
///     .collect();
/// let r = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
/// assert!((r.zeta - zeta).abs() / zeta < 0.01);
/// assert!((r.natural_frequency_hz - f_n).abs() < 1e-3);
/// assert!(r.zeta_ci95[0] <= r.zeta && r.zeta <= r.zeta_ci95[1]);
/// ```
pub fn analyse_decay(x: &[f64], fs: f64, cfg: &DecayConfig) -> Result<DecayAnalysis, DampingError> {
    check_input(x, fs, cfg)?;
    let rec = Record {
        fs,
        n: x.len(),
        duration: x.len() as f64 / fs,
        cfg,
    };
    let mut warnings = Vec::new();

    // 1. Modes.
    let (modes_seen, target) = choose_mode(x, fs, cfg)?;
    let f0 = target.frequency_hz;

    // 2. Band.
    let band = choose_band(&modes_seen, f0, &rec, &mut warnings);
    let Isolated {
        signal: mut y,
        applied,
        sos: band_sos,
    } = isolate(x, band, &rec)?;
    let ring = applied.as_ref().map_or(0.0, |b| b.ring_time_s);
    let window = fit_window(&y, f0, ring, applied.is_some(), &rec, &mut warnings)?;

    // 3-4. Refinement passes.
    let refined = refine(&mut y, f0, &window, applied.is_none(), &rec)?;
    let Refined {
        fit,
        used,
        found,
        noise,
        f_d,
        fit_end,
        fit_limit,
    } = refined;
    let window_s = [
        used.first().map_or(window.fit_start, |p| p.time_s),
        used.last().map_or(fit_end, |p| p.time_s),
    ];
    fit_quality_warnings(&fit, applied.as_ref(), &mut warnings);

    // 5. The refinement: the decaying sinusoid (and baseline) fitted to the samples.
    let time_fit = time_domain_fit(
        &y,
        fs,
        &fit,
        &used,
        TimeFitWindow {
            start_s: window.fit_start,
            end_s: if cfg.end_s.is_some() || cfg.cycles.is_some() {
                // The user's window: up to a quarter period after the last peak used.
                used.last()
                    .map_or(fit_limit, |p| p.time_s + 0.25 / f_d)
                    .min(fit_limit)
            } else {
                window.end_limit
            },
        },
        band_sos.as_ref().zip(applied.as_ref()),
    );
    let primary = choose_primary(time_fit, &fit, &mut warnings);

    // 6. Second estimates.
    let n_peak = n_peak_decrement(&used);
    let env_start = window_s[0].max(ring);
    let env_end = window_s[1].min(rec.duration - ring);
    let mut envelope = match fit_envelope(&y, fs, env_start, env_end, f_d) {
        Ok(e) => Some(e),
        Err(e) => {
            warnings.push(Warning::new(
                super::codes::NO_ENVELOPE_ESTIMATE,
                format!("no Hilbert-envelope estimate: {e}"),
            ));
            None
        }
    };
    let amplitude = amplitude_dependence(&used, noise);
    if let Some(a) = &amplitude
        && a.changes
    {
        warnings.push(Warning::new(
            super::codes::AMPLITUDE_DEPENDENT_DAMPING,
            a.statement.clone(),
        ));
    }
    let mut hp = half_power_of_signal(&y, fs, f_d, &mut warnings);

    // Exponential window correction.
    let (mut zeta, mut ci, f_d_primary, f_n_measured) = match &primary {
        Primary::TimeFit(t) => (
            t.zeta,
            t.zeta_ci95,
            t.damped_frequency_hz,
            t.natural_frequency_hz,
        ),
        Primary::LogDecrement(_) => (
            fit.zeta,
            fit.zeta_ci95,
            fit.damped_frequency_hz,
            fit.natural_frequency_hz,
        ),
    };
    let mut correction = None;
    if let Some(tau) = cfg.exponential_window_tau_s {
        let c = remove_exponential_window(zeta, f_n_measured, tau)?;
        zeta = c.zeta;
        ci = [
            (ci[0] - c.zeta_added).max(0.0),
            (ci[1] - c.zeta_added).max(0.0),
        ];
        if let Some(e) = envelope.as_mut() {
            e.zeta -= c.zeta_added;
        }
        if let Some(h) = hp.as_mut() {
            h.zeta -= c.zeta_added;
        }
        warnings.push(Warning::new(
            super::codes::EXPONENTIAL_WINDOW_CORRECTED,
            c.statement(),
        ));
        correction = Some(c);
    }
    let natural_frequency_hz = super::natural_from_damped(f_d_primary, zeta);
    let log_decrement = super::log_decrement_from_zeta(zeta);
    let method = method_text(
        &primary,
        used.len(),
        applied.as_ref(),
        band_sos.is_some(),
        correction.is_some(),
    );
    let report = |p: &Peak| ReportedPeak {
        time_s: p.time_s,
        value: p.value,
    };
    let (estimate, time_fit) = match primary {
        Primary::TimeFit(t) => (Estimate::TimeDomainFit, Some(t)),
        Primary::LogDecrement(t) => (Estimate::LogDecrementFit, t),
    };
    Ok(DecayAnalysis {
        natural_frequency_hz,
        damped_frequency_hz: f_d_primary,
        estimate,
        time_fit,
        log_decrement,
        zeta,
        zeta_ci95: ci,
        fit_r2: fit.fit_r2,
        method,
        n_peak,
        peaks_used: used.iter().map(report).collect(),
        peaks_found: found.iter().map(report).collect(),
        window_s,
        noise_rms: noise,
        envelope,
        amplitude_dependence: amplitude,
        half_power: hp,
        modes_seen,
        analysed_mode_hz: f0,
        band: applied,
        exponential_window: correction,
        signal: y,
        sample_rate_hz: fs,
        settings: cfg.clone(),
        warnings,
        fit,
    })
}

/// The record's length and rate and the settings, shared by the steps of [`analyse_decay`].
struct Record<'a> {
    /// Sample rate, Hz.
    fs: f64,
    /// Samples.
    n: usize,
    /// n / fs, s.
    duration: f64,
    cfg: &'a DecayConfig,
}

impl Record<'_> {
    /// The sample nearest time `t` (s), clamped to the record.
    fn index(&self, t: f64) -> usize {
        ((t * self.fs).round().max(0.0) as usize).min(self.n - 1)
    }
}

/// Step 1: the modes the spectrum shows and the one analysed (the strongest, the one nearest
/// `mode_hz`, or the strongest inside `band_hz`).
fn choose_mode(
    x: &[f64],
    fs: f64,
    cfg: &DecayConfig,
) -> Result<(Vec<SpectralMode>, SpectralMode), DampingError> {
    let modes_seen = modes_of_record(x, fs)?;
    let candidates: Vec<SpectralMode> = match cfg.band_hz {
        Some((lo, hi)) => modes_seen
            .iter()
            .copied()
            .filter(|m| m.frequency_hz >= lo && m.frequency_hz <= hi)
            .collect(),
        None => modes_seen.clone(),
    };
    let target = match cfg.mode_hz {
        Some(f) => candidates.iter().min_by(|a, b| {
            (a.frequency_hz - f)
                .abs()
                .total_cmp(&(b.frequency_hz - f).abs())
        }),
        None => candidates
            .iter()
            .max_by(|a, b| a.level_db.total_cmp(&b.level_db)),
    }
    .copied();
    let Some(target) = target else {
        return Err(match cfg.band_hz {
            Some((lo, hi)) => DampingError::NoModeInBand {
                low_hz: lo,
                high_hz: hi,
                modes: if modes_seen.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; the spectrum shows modes at {}",
                        describe_modes(&modes_seen)
                    )
                },
            },
            None => DampingError::NotOscillating {
                reason: format!(
                    "its spectrum has no peak away from DC at least {} dB above its median level",
                    super::peaks::MODE_MIN_ABOVE_FLOOR_DB
                ),
            },
        });
    };
    Ok((modes_seen, target))
}

/// Step 2a: the band that isolates the mode at `f0`: the user's, or with other modes in the
/// spectrum an automatic one half-way (geometrically) to its neighbours, at most an octave
/// either side (with a `several-modes` warning). `None`: no band-pass.
fn choose_band(
    modes_seen: &[SpectralMode],
    f0: f64,
    rec: &Record,
    warnings: &mut Vec<Warning>,
) -> Option<(f64, f64, BandSource)> {
    let (fs, cfg) = (rec.fs, rec.cfg);
    match cfg.band_hz {
        Some((lo, hi)) => Some((lo, hi, BandSource::User)),
        None if modes_seen.len() > 1 => {
            let below = modes_seen
                .iter()
                .filter(|m| m.frequency_hz < f0 * (1.0 - 1e-9))
                .map(|m| m.frequency_hz)
                .fold(None, |acc: Option<f64>, f| {
                    Some(acc.map_or(f, |a| a.max(f)))
                });
            let above = modes_seen
                .iter()
                .filter(|m| m.frequency_hz > f0 * (1.0 + 1e-9))
                .map(|m| m.frequency_hz)
                .fold(None, |acc: Option<f64>, f| {
                    Some(acc.map_or(f, |a| a.min(f)))
                });
            let lo = below.map_or(f0 / AUTO_BAND_MAX_RATIO, |b| {
                (b * f0).sqrt().max(f0 / AUTO_BAND_MAX_RATIO)
            });
            let hi = above
                .map_or(f0 * AUTO_BAND_MAX_RATIO, |a| {
                    (a * f0).sqrt().min(f0 * AUTO_BAND_MAX_RATIO)
                })
                .min(0.95 * fs / 2.0);
            let others: Vec<SpectralMode> = modes_seen
                .iter()
                .copied()
                .filter(|m| m.frequency_hz != f0)
                .collect();
            warnings.push(Warning::new(
                super::codes::SEVERAL_MODES,
                format!(
                    "the spectrum shows {} modes: {}; analysing the {} one at {f0:.4} Hz in an \
                     automatic zero-phase band {lo:.4}..{hi:.4} Hz (others: {}); choose with \
                     `band` LO:HI or analyse each with `all_modes`",
                    modes_seen.len(),
                    describe_modes(modes_seen),
                    if cfg.mode_hz.is_some() {
                        "chosen"
                    } else {
                        "strongest"
                    },
                    describe_modes(&others)
                ),
            ));
            (lo < hi).then_some((lo, hi, BandSource::Automatic))
        }
        None => None,
    }
}

/// The signal analysed: band-passed (zero phase) or with its linear trend removed.
struct Isolated {
    signal: Vec<f64>,
    /// The band-pass applied, if any.
    applied: Option<AppliedBand>,
    /// Its sections.
    sos: Option<Sos>,
}

/// Step 2b: the zero-phase Butterworth band-pass over `band`, or without one the record
/// linearly detrended.
fn isolate(
    x: &[f64],
    band: Option<(f64, f64, BandSource)>,
    rec: &Record,
) -> Result<Isolated, DampingError> {
    let Some((lo, hi, source)) = band else {
        return Ok(Isolated {
            signal: detrend(x, Detrend::Linear),
            applied: None,
            sos: None,
        });
    };
    let order = rec.cfg.band_order;
    let sos = butterworth(
        order,
        BandKind::Bandpass {
            low_hz: lo,
            high_hz: hi,
        },
        rec.fs,
    )
    .map_err(|e| DampingError::BadInput(e.to_string()))?;
    let padlen = sos.default_padlen().min(rec.n - 1);
    let signal =
        sosfiltfilt_padlen(&sos, x, padlen).map_err(|e| DampingError::BadInput(e.to_string()))?;
    let ring = sos.settling_time_s(FILTER_RING_FRACTION);
    Ok(Isolated {
        signal,
        applied: Some(AppliedBand {
            low_hz: lo,
            high_hz: hi,
            order,
            source,
            ring_time_s: ring,
        }),
        sos: Some(sos),
    })
}

/// Where the peaks are searched and fitted.
struct FitWindow {
    /// The window's end: the user's `end_s` (or the record's), less the filter's ringing, s.
    end_limit: f64,
    /// End of the search for the first peak (exclusive), samples.
    i_to: usize,
    /// Where the fit starts, s: the user's `start_s`, or the largest excursion (after the
    /// ringing with a band-pass).
    fit_start: f64,
}

/// Steps 2c-3: the fit window inside the ringing-free part of the record, and the checks
/// that the decay oscillates (it crosses its rest level) and decays.
fn fit_window(
    y: &[f64],
    f0: f64,
    ring: f64,
    banded: bool,
    rec: &Record,
    warnings: &mut Vec<Warning>,
) -> Result<FitWindow, DampingError> {
    let (fs, duration, cfg) = (rec.fs, rec.duration, rec.cfg);
    if 2.0 * ring >= duration {
        return Err(DampingError::TooFewPeaks {
            usable: 0,
            needed: MIN_PEAKS,
            detail: format!(
                ": the band-pass rings for {ring:.3} s at each end of a {duration:.3} s record"
            ),
        });
    }
    let samples_per_cycle = fs / f0;
    if samples_per_cycle < MIN_SAMPLES_PER_CYCLE {
        warnings.push(Warning::new(
            crate::sampling::codes::FEW_SAMPLES_PER_CYCLE,
            format!(
                "{samples_per_cycle:.1} samples per cycle at {f0:.4} Hz (fs = {fs} Hz): time-domain \
                 peak picking wants at least {MIN_SAMPLES_PER_CYCLE}; the peaks come from local \
                 sinusoid fits, which tolerate this, but a higher sample rate is safer"
            ),
        ));
    }

    // Search range for the first peak.
    let start_limit = cfg.start_s.unwrap_or(0.0).max(ring);
    let end_limit = cfg.end_s.unwrap_or(duration).min(duration - ring);
    if end_limit <= start_limit {
        return Err(DampingError::BadInput(format!(
            "the fit window {start_limit:.4}..{end_limit:.4} s is empty"
        )));
    }
    let i_from = rec.index(start_limit);
    let i_to = rec.index(end_limit).max(i_from + 1);

    // Oscillation check: the decay must cross its rest level.
    let largest = y[i_from..i_to].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let i_max = (i_from..i_to)
        .max_by(|&a, &b| y[a].abs().total_cmp(&y[b].abs()))
        .unwrap_or(i_from);
    let c = crossings(&y[..i_to], i_max, CROSSING_HYSTERESIS * largest);
    if c < MIN_CROSSINGS {
        // Many cycles before the largest excursion: the record oscillates, its amplitude just
        // does not decay (a steady or growing vibration), which is not overdamping.
        let before = crossings(&y[..=i_max], i_from, CROSSING_HYSTERESIS * largest);
        if before >= STEADY_MIN_CROSSINGS {
            return Err(DampingError::NotDecaying {
                decay_rate_per_s: quarter_decay_rate(&y[i_from..i_to], fs),
            });
        }
        return Err(DampingError::NotOscillating {
            reason: format!(
                "after its largest excursion it crosses its rest level {c} time(s) by more than \
                 {:.0} % of that excursion",
                100.0 * CROSSING_HYSTERESIS
            ),
        });
    }
    // With a band-pass, the first peaks after the largest still carry the filter's ringing.
    let auto_start = if banded && cfg.start_s.is_none() {
        i_max as f64 / fs + ring
    } else {
        i_max as f64 / fs
    };
    let fit_start = if cfg.start_s.is_some() {
        start_limit
    } else {
        auto_start
    };
    Ok(FitWindow {
        end_limit,
        i_to,
        fit_start,
    })
}

/// What the refinement passes settled on.
struct Refined {
    /// The last pass's ln|peak| fit.
    fit: LogDecrementFit,
    /// The peaks in it.
    used: Vec<Peak>,
    /// Every peak found in the last pass.
    found: Vec<Peak>,
    /// Noise standard deviation (baseline fit residual; 0 before the first baseline fit).
    noise: f64,
    /// Damped frequency of the last fit, Hz.
    f_d: f64,
    /// Time of the last peak used, s.
    fit_end: f64,
    /// End of the peaks considered (the window, or `cycles` after the first peak), s.
    fit_limit: f64,
}

/// Steps 3-4, [`REFINEMENT_PASSES`] times after a first pass: the baseline (offset and drift,
/// removed from `y` without a band-pass) and the noise from a least-squares fit over the
/// window, the peaks, and the ln|peak| fit over the run of peaks above the noise floor.
fn refine(
    y: &mut [f64],
    f0: f64,
    window: &FitWindow,
    detrended: bool,
    rec: &Record,
) -> Result<Refined, DampingError> {
    let (fs, n, cfg) = (rec.fs, rec.n, rec.cfg);
    let (fit_start, end_limit) = (window.fit_start, window.end_limit);
    let mut f_d = f0;
    let mut alpha: Option<f64> = None;
    // Decay rate and frequency the local peak fits use: from the whole-record least squares
    // once there is one (unbiased by the peak fits themselves).
    let mut local_alpha = 0.0;
    let mut local_f_d = f0;
    let mut noise = 0.0;
    let mut used: Vec<Peak> = Vec::new();
    let mut found: Vec<Peak> = Vec::new();
    let mut fit: Option<LogDecrementFit> = None;
    let mut fit_end = end_limit;
    let mut fit_limit = end_limit;
    for pass in 0..=REFINEMENT_PASSES {
        if let Some(a) = alpha {
            // Baseline and noise from a global fit over the window.
            // Over the whole rest of the record: the quiet tail pins the baseline down.
            let i0 = rec.index(fit_start);
            let i1 = rec.index(end_limit).max(i0 + 1) + 1;
            let omega = 2.0 * std::f64::consts::PI * f_d;
            let model = Sinusoid {
                alpha: a,
                omega,
                with_baseline: detrended,
            };
            if let Some(b) = refine_baseline(y, fs, i0..i1.min(n), model) {
                local_alpha = b.alpha;
                local_f_d = b.omega / (2.0 * std::f64::consts::PI);
                if detrended {
                    for (i, v) in y.iter_mut().enumerate() {
                        *v -= b.c0 + b.c1 * ((i as f64 - i0 as f64) / fs);
                    }
                }
                noise = b.noise_rms;
            }
        }
        let i0 = rec.index(fit_start);
        let first_to = if cfg.start_s.is_some() || !detrended {
            // From the given start (or after the ringing), the first half period.
            (i0 + (fs / (2.0 * f_d)).ceil() as usize + 1).min(n)
        } else {
            window.i_to
        };
        found = detect_peaks(y, fs, local_f_d, local_alpha, i0, first_to);
        let cycles_end = cfg
            .cycles
            .zip(found.first())
            .map(|(c, p)| p.time_s + c / f_d + 0.25 / f_d);
        let limit = cycles_end.map_or(end_limit, |c| c.min(end_limit));
        fit_limit = limit;
        let threshold = |p: &Peak| {
            if pass == 0 {
                // First pass: no noise level yet; use the peaks down to 5 % of the first.
                0.05 * found.first().map_or(0.0, |q| q.value.abs())
            } else {
                NOISE_FLOOR_FACTOR * noise * p.unit_sigma
            }
        };
        // A consecutive run of half cycles from the first peak, down to the noise floor.
        used = found
            .iter()
            .copied()
            .enumerate()
            .take_while(|(i, p)| {
                p.time_s <= limit
                    && p.value.abs() >= threshold(p)
                    && found
                        .first()
                        .is_some_and(|q| p.half_cycle == q.half_cycle + i)
            })
            .map(|(_, p)| p)
            .collect();
        if used.len() < MIN_PEAKS {
            let in_window = found.iter().take_while(|p| p.time_s <= limit).count();
            let below = in_window.saturating_sub(used.len());
            return Err(DampingError::TooFewPeaks {
                usable: used.len(),
                needed: MIN_PEAKS,
                detail: format!(
                    " ({in_window} peak(s) found in {fit_start:.4}..{limit:.4} s, {below} of them \
                     below {NOISE_FLOOR_FACTOR} x their noise level or after a missing one{})",
                    if noise > 0.0 {
                        format!(", noise RMS {noise:.3e}")
                    } else {
                        String::new()
                    }
                ),
            });
        }
        let f = fit_peaks(&used, if pass == 0 { 0.0 } else { noise })?;
        f_d = f.damped_frequency_hz;
        alpha = Some(f.decay_rate_per_s);
        fit_end = used.last().map_or(end_limit, |p| p.time_s);
        fit = Some(f);
    }
    let Some(fit) = fit else {
        return Err(DampingError::BadInput("no fit was made".into()));
    };
    Ok(Refined {
        fit,
        used,
        found,
        noise,
        f_d,
        fit_end,
        fit_limit,
    })
}

/// Warnings on the ln|peak| fit: not a straight line, or a band too narrow for the mode.
fn fit_quality_warnings(
    fit: &LogDecrementFit,
    applied: Option<&AppliedBand>,
    warnings: &mut Vec<Warning>,
) {
    if fit.fit_r2 < LOW_R2 {
        warnings.push(Warning::new(
            super::codes::POOR_EXPONENTIAL_FIT,
            format!(
                "ln|peak| is not a straight line (R^2 = {:.4}): the decay is not a single clean \
                 exponential (close modes beating, damping that changes with amplitude, or \
                 noise); look at the plot, narrow the window with `start`/`end` or isolate the \
                 mode with `band`",
                fit.fit_r2
            ),
        ));
    }
    if let Some(b) = applied {
        let width = 2.0 * fit.zeta * fit.natural_frequency_hz;
        if b.high_hz - b.low_hz < MIN_BAND_OVER_MODE_WIDTH * width {
            warnings.push(Warning::new(
                super::codes::BAND_TOO_NARROW,
                format!(
                    "the band {:.4}..{:.4} Hz is less than {MIN_BAND_OVER_MODE_WIDTH} times the \
                     mode's half-power width {width:.4} Hz: the filter's own decay mixes into the \
                     record's; widen the band",
                    b.low_hz, b.high_hz
                ),
            ));
        }
    }
}

/// Step 6's choice: the time-domain fit when it agrees with the ln|peak| fit, else the
/// ln|peak| fit (with the time-domain fit kept when there is one).
fn choose_primary(
    time_fit: Result<DecaySineFit, DampingError>,
    fit: &LogDecrementFit,
    warnings: &mut Vec<Warning>,
) -> Primary {
    match time_fit {
        Ok(t) => {
            let half = |c: [f64; 2]| 0.5 * (c[1] - c[0]);
            // (Floored at rounding level: noise-free records have near-zero intervals.)
            let spread = half(t.zeta_ci95)
                .hypot(half(fit.zeta_ci95))
                .max(AGREE_RELATIVE_FLOOR * fit.zeta);
            if (t.zeta - fit.zeta).abs() > ESTIMATES_AGREE_HALF_WIDTHS * spread {
                warnings.push(Warning::new(
                    super::codes::ESTIMATES_DISAGREE,
                    format!(
                        "the time-domain fit (zeta {:.6}, 95 % CI {:.6}..{:.6}) and the ln|peak|                          fit (zeta {:.6}, 95 % CI {:.6}..{:.6}) disagree by more than                          {ESTIMATES_AGREE_HALF_WIDTHS} combined half-widths: the record is not one                          clean exponentially decaying sinusoid (frequency that drifts, damping                          that changes with amplitude, another mode); the ln|peak| fit is                          reported, look at the plot",
                        t.zeta, t.zeta_ci95[0], t.zeta_ci95[1], fit.zeta, fit.zeta_ci95[0],
                        fit.zeta_ci95[1]
                    ),
                ));
                Primary::LogDecrement(Some(t))
            } else {
                Primary::TimeFit(t)
            }
        }
        Err(e) => {
            warnings.push(Warning::new(
                super::codes::NO_TIME_DOMAIN_FIT,
                format!("the time-domain least-squares refinement failed ({e}); the ln|peak| fit is reported"),
            ));
            Primary::LogDecrement(None)
        }
    }
}

/// The `method` sentence: which estimate, over what, and the preprocessing.
fn method_text(
    primary: &Primary,
    peaks: usize,
    applied: Option<&AppliedBand>,
    banded: bool,
    corrected: bool,
) -> String {
    let log_dec_text = format!(
        "log decrement: weighted least-squares fit of ln|peak| against time over {peaks} peaks \
         (positive and negative, one per half cycle, each from a local sinusoid fit)"
    );
    let estimate_text = match primary {
        Primary::TimeFit(t) => format!(
            "time-domain least squares: A exp(-sigma t) cos(w_d t + phi){} fitted by \
             Levenberg-Marquardt to the {} samples of {:.4}..{:.4} s, started from the {log_dec_text}; \
             zeta = sigma / sqrt(sigma^2 + w_d^2), 95 % interval from the fit's covariance \
             (t quantile, {:.0} degrees of freedom{})",
            if t.parameters == 6 { " + a + b t" } else { "" },
            t.samples,
            t.start_s,
            t.end_s,
            t.dof,
            if banded {
                ", noise level at the mode through the band-pass's noise bandwidth"
            } else {
                ""
            }
        ),
        Primary::LogDecrement(_) => format!(
            "{log_dec_text}, 95 % interval from the t-distribution of the slope; f_d from the \
             peak spacing"
        ),
    };
    format!(
        "{estimate_text}{}{}",
        match applied {
            Some(b) => format!(
                "; zero-phase Butterworth band-pass {:.4}..{:.4} Hz (order {}, forward-backward)",
                b.low_hz, b.high_hz, b.order
            ),
            None => "; offset and linear drift removed by a least-squares baseline".into(),
        },
        if corrected {
            "; exponential-window damping removed"
        } else {
            ""
        }
    )
}

/// Half-power width of the analysed signal's power spectrum (one rectangular segment) around
/// f_d. Line counts are judged against the true resolution, not the zero-padded lines.
fn half_power_of_signal(
    y: &[f64],
    fs: f64,
    f_d: f64,
    warnings: &mut Vec<Warning>,
) -> Option<HalfPower> {
    // Search +-30 % around the mode for its peak.
    const SEARCH: f64 = 0.3;
    let spec = decay_spectrum(y, fs).ok()?;
    match half_power(
        &spec.frequency_hz,
        &spec.values,
        SpectrumKind::Power,
        Some((f_d * (1.0 - SEARCH), f_d * (1.0 + SEARCH))),
    ) {
        Ok(mut h) => {
            h.warnings
                .retain(|w| w.code != super::codes::HALF_POWER_FEW_LINES);
            let cells = h.bandwidth_hz / spec.resolution_hz;
            h.lines_in_band = cells.floor() as usize;
            h.df_hz = spec.resolution_hz;
            if cells < super::half_power::MIN_LINES_IN_BAND as f64 {
                h.warnings.push(Warning::new(
                    super::codes::HALF_POWER_FEW_LINES,
                    format!(
                        "the half-power band {:.5} Hz holds {cells:.1} resolution cells of \
                         {:.5} Hz: the half-power zeta is biased; a longer record helps",
                        h.bandwidth_hz, spec.resolution_hz
                    ),
                ));
            }
            Some(h)
        }
        Err(e) => {
            warnings.push(Warning::new(
                super::codes::NO_HALF_POWER_ESTIMATE,
                format!("no half-power estimate on the record's spectrum: {e}"),
            ));
            None
        }
    }
}
