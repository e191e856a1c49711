//! Frequency response functions from hammer (impact) and shaker (random) tests.
//!
//! Entry points: [`estimate`] on one [`Recording`] (a continuous hammer record with several
//! hits found automatically, or a shaker record averaged over Welch segments) and
//! [`estimate_hits`] on several recordings that each hold one hit. Both return an
//! [`FrfResult`]: the frequency lines, per output H1, H2, coherence and the random error of
//! |H1|, the number of averages, the FRF form (receptance, mobility or accelerance from the
//! output unit), the hit log with the reason each hit was accepted or rejected, and every
//! setting used.
//!
//! Conventions (see `docs/frf.md`): G_fx = <conj(F) X> (the force conjugated, as
//! scipy.signal.csd(f, x)), H1 = G_fx / G_ff, H2 = G_xx / conj(G_fx), coherence
//! |G_fx|^2 / (G_ff G_xx). A pure delay of d samples has phase -2 pi f d / fs. With one average
//! the coherence is identically 1 and says nothing; the result says so.
//!
//! ```
//! use modalkit::frf::{estimate, FrfConfig};
//! use modalkit::{Channel, Recording, Source};
//! // Two hits on a "structure" that delays and halves the force by 2 samples.
//! let fs = 1000.0;
//! let mut f = vec![0.0; 4000];
//! for at in [500, 2500] {
//!     f[at] = 1.0;
//!     f[at + 1] = 2.0;
//!     f[at + 2] = 1.0;
//! }
//! let x: Vec<f64> = (0..4000).map(|n| if n >= 2 { 0.5 * f[n - 2] } else { 0.0 }).collect();
//! let rec = Recording::new(
//!     fs,
//!     vec![Channel::new("force", "N", f), Channel::new("acc", "m/s^2", x)],
//!     Source::default(),
//! )
//! .unwrap();
//! let cfg = FrfConfig::new("force", "acc");
//! let r = estimate(&rec, &cfg).unwrap();
//! assert_eq!(r.averages, 2);
//! assert_eq!(r.outputs[0].form, Some(modalkit::frf::FrfForm::Accelerance));
//! assert!((r.outputs[0].h1[10].norm() - 0.5).abs() < 1e-9);
//! ```

pub mod estimate;
pub mod form;
pub mod quality;
pub mod result;
pub mod segment;

use num_complex::Complex64;
use thiserror::Error;

pub use form::{FrfForm, convert, frf_unit, motion_unit};
pub use result::{
    Estimator, Excitation, ExponentialWindow, FrfResult, FrfSettings, HitRecord, OutputFrf,
};

use crate::prep::{Decay, Window, WindowKind};
use crate::spectral::{SpectralError, WelchAnalyzer, WelchConfig};
use crate::{Recording, RecordingError, Warning};
use estimate::{FrameAccumulator, from_spectra, random_error};
use segment::{Framing, Pulse, TRIGGER_NOISE_MULTIPLE};

/// Force-window margin after the pulse, in pulse widths: the window stays 1 this long after the
/// force has fallen below 10 % of its peak, so the pulse's tail is kept whole.
pub const FORCE_WINDOW_MARGIN_WIDTHS: f64 = 1.0;

/// Smallest force-window margin in samples (pulses sampled by only 2 or 3 samples).
pub const FORCE_WINDOW_MIN_MARGIN: usize = 4;

/// Default exponential window end value with `force-exponential` (the window falls to 1 % at
/// the end of the frame, a common analyser default).
pub const DEFAULT_EXPONENTIAL_END: f64 = 0.01;

/// Default Welch segment length for random excitation when none is given.
pub const DEFAULT_NPERSEG: usize = 1024;

/// Lines of each hit's FRF compared by the outlier check (spread over the excited band).
pub const OUTLIER_PROBE_LINES: usize = 256;

/// The hits must excite this fraction of the Nyquist band, else a `hit-bandwidth` warning.
pub const BANDWIDTH_WARNING_FRACTION: f64 = 0.8;

/// Windows for impact frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImpactWindow {
    /// No window (the default; right when the response decays within the frame).
    None,
    /// Hann on force and responses: allowed but warned about (it destroys the pulse).
    Hann,
    /// Force window on the hammer channel and an exponential window on both channels.
    ForceExponential,
}

impl ImpactWindow {
    pub fn name(self) -> &'static str {
        match self {
            ImpactWindow::None => "none",
            ImpactWindow::Hann => "hann",
            ImpactWindow::ForceExponential => "force-exponential",
        }
    }
}

/// What to estimate and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfConfig {
    /// The force channel (name or 1-based number).
    pub input: String,
    /// The response channels, comma-separated (or `all` for every channel but the input).
    pub outputs: String,
    /// Which FRF is primary (both are always computed).
    pub estimator: Estimator,
    /// `None`: random when `welch` is given, impact otherwise.
    pub excitation: Option<Excitation>,
    /// Impact frames' window.
    pub window: ImpactWindow,
    /// Exponential window value at the end of the frame (with `ForceExponential`).
    pub exponential_end: Option<f64>,
    /// Force window length after the pulse start in s; `None` chooses it from the pulse.
    pub force_window_s: Option<f64>,
    /// Frame length in s; `None` measures it from the responses' decay (continuous record) or
    /// uses the whole file (one hit per file).
    pub frame_s: Option<f64>,
    /// Pre-trigger in s; `None` is 1 % of the frame.
    pub pretrigger_s: Option<f64>,
    /// Trigger level in noise standard deviations above the force baseline.
    pub trigger_level_sigmas: f64,
    /// Declared measurement range of the force channel (absolute, its unit): overload check.
    pub force_range: Option<f64>,
    /// Declared measurement range of the response channels.
    pub response_range: Option<f64>,
    /// Natural frequencies of interest in Hz, checked against the hits' bandwidth.
    pub modes_hz: Vec<f64>,
    /// Welch settings for random excitation.
    pub welch: Option<WelchConfig>,
}

impl FrfConfig {
    /// Defaults: H1, impact, no window, automatic frame, trigger at 10 noise sigmas.
    pub fn new(input: impl Into<String>, outputs: impl Into<String>) -> FrfConfig {
        FrfConfig {
            input: input.into(),
            outputs: outputs.into(),
            estimator: Estimator::H1,
            excitation: None,
            window: ImpactWindow::None,
            exponential_end: None,
            force_window_s: None,
            frame_s: None,
            pretrigger_s: None,
            trigger_level_sigmas: TRIGGER_NOISE_MULTIPLE,
            force_range: None,
            response_range: None,
            modes_hz: Vec::new(),
            welch: None,
        }
    }

    /// The excitation this config will use.
    pub fn resolved_excitation(&self) -> Excitation {
        self.excitation.unwrap_or(if self.welch.is_some() {
            Excitation::Random
        } else {
            Excitation::Impact
        })
    }
}

/// Why no FRF could be estimated.
#[derive(Debug, Error)]
pub enum FrfError {
    /// A channel selector did not match.
    #[error(transparent)]
    Channel(#[from] RecordingError),
    /// The force channel was also listed as an output.
    #[error("channel '{0}' is both the input and an output")]
    InputIsOutput(String),
    /// No outputs besides the input.
    #[error("no output channel given besides the input")]
    NoOutputs,
    /// The force channel shows no hammer pulse.
    #[error(
        "no impact found on force channel '{channel}' in {source_name}: the largest excursion from the baseline is {excursion_sigmas:.1} times the noise floor, a hit must exceed {threshold_sigmas} times"
    )]
    NoImpact {
        channel: String,
        source_name: String,
        excursion_sigmas: f64,
        threshold_sigmas: f64,
    },
    /// Hits were found but every one was rejected.
    #[error("no usable hit: {summary}")]
    NoUsableHit {
        summary: String,
        hits: Vec<HitRecord>,
    },
    /// Files of one test at different rates.
    #[error("{source_name} is sampled at {found} Hz but the first file at {expected} Hz")]
    SampleRateMismatch {
        source_name: String,
        found: f64,
        expected: f64,
    },
    /// A setting that cannot work.
    #[error("bad setting: {0}")]
    BadSetting(String),
    /// No recording given.
    #[error("no recording given")]
    NoInput,
    /// The record is empty.
    #[error("{0} has no samples")]
    Empty(String),
    /// From the Welch estimator (random excitation).
    #[error(transparent)]
    Spectral(#[from] SpectralError),
    /// From building a window.
    #[error(transparent)]
    Window(#[from] crate::prep::WindowError),
    /// A `modalkit frf --out` CSV that cannot be read back.
    #[error("bad FRF CSV at line {line}: {message}")]
    BadCsv { line: usize, message: String },
    /// A file that cannot be read.
    #[error("cannot read '{path}': {message}")]
    Read { path: String, message: String },
}

/// FRFs of one recording: a continuous hammer record (hits found on the force channel) or a
/// shaker record (Welch segments), as `cfg` says.
pub fn estimate(rec: &Recording, cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    match cfg.resolved_excitation() {
        Excitation::Random => estimate_random(rec, cfg),
        Excitation::Impact => estimate_continuous(rec, cfg),
    }
}

/// FRFs of a hammer test recorded as one file per hit (each recording one hit; a file without a
/// pulse is logged as `no-impact`). With random excitation only one recording is allowed.
pub fn estimate_hits(recs: &[Recording], cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    match recs {
        [] => Err(FrfError::NoInput),
        [one] if cfg.resolved_excitation() == Excitation::Random => estimate_random(one, cfg),
        _ if cfg.resolved_excitation() == Excitation::Random => Err(FrfError::BadSetting(
            "random excitation is averaged over Welch segments of one record; give one file".into(),
        )),
        _ => estimate_per_file(recs, cfg),
    }
}

/// A readable name for a recording in messages and the hit log.
pub fn source_name(rec: &Recording) -> String {
    match (&rec.source.path, rec.source.description.is_empty()) {
        (Some(p), _) => p.display().to_string(),
        (None, false) => rec.source.description.clone(),
        (None, true) => "the recording".to_string(),
    }
}

/// Input and output channel indices.
fn channels(rec: &Recording, cfg: &FrfConfig) -> Result<(usize, Vec<usize>), FrfError> {
    let input = rec.channel_index(&cfg.input)?;
    let outputs: Vec<usize> = if cfg.outputs.trim().eq_ignore_ascii_case("all") {
        (0..rec.channels.len()).filter(|i| *i != input).collect()
    } else {
        rec.select(&cfg.outputs)?
    };
    if let Some(i) = outputs.iter().find(|i| **i == input) {
        let name = rec.channels.get(*i).map_or("", |c| c.name.as_str());
        return Err(FrfError::InputIsOutput(name.to_string()));
    }
    if outputs.is_empty() {
        return Err(FrfError::NoOutputs);
    }
    Ok((input, outputs))
}

fn samples(rec: &Recording, i: usize) -> &[f64] {
    rec.channels.get(i).map_or(&[], |c| c.samples.as_slice())
}

fn seconds_to_samples(s: f64, fs: f64, what: &str) -> Result<usize, FrfError> {
    if !(s.is_finite() && s >= 0.0) {
        return Err(FrfError::BadSetting(format!(
            "{what} must be a non-negative number of seconds, got {s}"
        )));
    }
    Ok((s * fs).round() as usize)
}

/// One candidate hit before the checks.
struct Candidate<'a> {
    rec: &'a Recording,
    input: usize,
    outputs: Vec<usize>,
    source: String,
    /// Frame start in the recording.
    start: usize,
    /// `None`: no pulse in this file.
    pulse: Option<Pulse>,
    extra: Vec<Pulse>,
    largest_excursion: f64,
    response_noise: Vec<f64>,
}

fn estimate_continuous(rec: &Recording, cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    let (input, outputs) = channels(rec, cfg)?;
    let fs = rec.sample_rate_hz;
    if rec.is_empty() {
        return Err(FrfError::Empty(source_name(rec)));
    }
    let force = samples(rec, input);
    let search = segment::find_pulses(force, cfg.trigger_level_sigmas);
    if search.pulses.is_empty() {
        return Err(no_impact(rec, input, &search, cfg));
    }
    let responses: Vec<&[f64]> = outputs.iter().map(|&o| samples(rec, o)).collect();
    let first_hit = search.pulses.first().map_or(0, |p| p.start);
    let noise: Vec<f64> = responses
        .iter()
        .map(|x| segment::response_noise_rms(x, first_hit))
        .collect();
    let framing = Framing {
        frame_len: cfg
            .frame_s
            .map(|s| seconds_to_samples(s, fs, "--frame"))
            .transpose()?,
        pretrigger: cfg
            .pretrigger_s
            .map(|s| seconds_to_samples(s, fs, "--pretrigger"))
            .transpose()?,
    };
    let layout = segment::layout_hits(&search.pulses, &responses, &noise, rec.len(), framing);
    let source = source_name(rec);
    let candidates = layout
        .hits
        .iter()
        .map(|h| Candidate {
            rec,
            input,
            outputs: outputs.clone(),
            source: source.clone(),
            start: h.start,
            pulse: Some(h.pulse),
            extra: h.extra_pulses.clone(),
            largest_excursion: h.pulse.peak,
            response_noise: noise.clone(),
        })
        .collect();
    impact(candidates, layout.frame_len, layout.pretrigger, fs, cfg)
}

fn estimate_per_file(recs: &[Recording], cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    let first = recs.first().ok_or(FrfError::NoInput)?;
    let fs = first.sample_rate_hz;
    let mut candidates = Vec::new();
    let mut searches = Vec::new();
    for rec in recs {
        if rec.sample_rate_hz != fs {
            return Err(FrfError::SampleRateMismatch {
                source_name: source_name(rec),
                found: rec.sample_rate_hz,
                expected: fs,
            });
        }
        let (input, outputs) = channels(rec, cfg)?;
        let search = segment::find_pulses(samples(rec, input), cfg.trigger_level_sigmas);
        // The largest pulse is the hit; any other is a second hit in the same frame.
        let main = search
            .pulses
            .iter()
            .copied()
            .max_by(|a, b| a.peak.total_cmp(&b.peak));
        let extra = search
            .pulses
            .iter()
            .copied()
            .filter(|p| Some(*p) != main)
            .collect();
        let first_hit = search.pulses.first().map_or(0, |p| p.start);
        let noise = outputs
            .iter()
            .map(|&o| segment::response_noise_rms(samples(rec, o), first_hit))
            .collect();
        candidates.push(Candidate {
            rec,
            input,
            outputs,
            source: source_name(rec),
            start: 0,
            pulse: main,
            extra,
            largest_excursion: search.largest_excursion,
            response_noise: noise,
        });
        searches.push(search);
    }
    if candidates.iter().all(|c| c.pulse.is_none()) {
        let (rec, search) = (first, &searches[0]);
        let input = rec.channel_index(&cfg.input)?;
        return Err(no_impact(rec, input, search, cfg));
    }
    let frame_len = match cfg.frame_s {
        Some(s) => seconds_to_samples(s, fs, "--frame")?,
        None => recs.iter().map(Recording::len).max().unwrap_or(0),
    };
    impact(candidates, frame_len, 0, fs, cfg)
}

fn no_impact(
    rec: &Recording,
    input: usize,
    search: &segment::PulseSearch,
    cfg: &FrfConfig,
) -> FrfError {
    FrfError::NoImpact {
        channel: rec
            .channels
            .get(input)
            .map_or_else(String::new, |c| c.name.clone()),
        source_name: source_name(rec),
        excursion_sigmas: search.excursion_in_sigmas(),
        threshold_sigmas: cfg.trigger_level_sigmas,
    }
}

/// The force baseline of a frame: the median of the pre-trigger when there are enough samples,
/// else of the frame outside the pulse and its margin.
fn force_baseline(force: &[f64], pulse_start: usize, pulse_end: usize, margin: usize) -> f64 {
    if pulse_start >= segment::MIN_BASELINE_SAMPLES {
        return segment::median_in_place(&mut force[..pulse_start.min(force.len())].to_vec());
    }
    let skip_end = (pulse_end + margin).min(force.len());
    let mut rest: Vec<f64> = force[..pulse_start.min(skip_end)]
        .iter()
        .chain(&force[skip_end..])
        .copied()
        .collect();
    segment::median_in_place(&mut rest)
}

/// Where a hit sits in its frame: samples relative to the frame start.
struct FrameGeometry {
    /// One past the frame's last sample in the recording (cut at the recording's end).
    end: usize,
    pulse_start: usize,
    /// The force window covers samples 0..force_window_end of the frame.
    force_window_end: usize,
    force_baseline: f64,
}

impl FrameGeometry {
    fn new(
        c: &Candidate<'_>,
        pulse: &Pulse,
        frame_len: usize,
        fs: f64,
        cfg: &FrfConfig,
    ) -> Result<FrameGeometry, FrfError> {
        let force = samples(c.rec, c.input);
        let end = (c.start + frame_len).min(force.len());
        let frame = &force[c.start.min(end)..end];
        let pulse_start = pulse.start.saturating_sub(c.start);
        let pulse_end = pulse.end.saturating_sub(c.start);
        let margin = ((FORCE_WINDOW_MARGIN_WIDTHS * pulse.width_samples() as f64).ceil() as usize)
            .max(FORCE_WINDOW_MIN_MARGIN);
        let force_window_end = match cfg.force_window_s {
            Some(s) => pulse_start + seconds_to_samples(s, fs, "--force-window")?.max(1),
            None => pulse_end + margin,
        }
        .min(frame_len);
        Ok(FrameGeometry {
            end,
            pulse_start,
            force_window_end,
            force_baseline: force_baseline(frame, pulse_start, pulse_end, margin),
        })
    }
}

/// Tail level of a windowed response relative to its loudest block: (decayed, ratio).
fn tail_decay(x: &[f64], noise: f64) -> (bool, f64) {
    let block = segment::DECAY_BLOCK;
    let rms = |s: &[f64]| (s.iter().map(|v| v * v).sum::<f64>() / s.len().max(1) as f64).sqrt();
    let peak = x.chunks(block).map(rms).fold(0.0f64, f64::max);
    let tail_len = block.max(x.len() / 50).min(x.len());
    let tail = rms(&x[x.len() - tail_len..]);
    let level = (segment::DECAY_FRACTION * peak).max(segment::DECAY_NOISE_MULTIPLE * noise);
    let ratio = if peak > 0.0 { tail / peak } else { 0.0 };
    (tail <= level, ratio)
}

/// The impact path shared by continuous records and one-hit-per-file tests.
fn impact(
    candidates: Vec<Candidate<'_>>,
    frame_len: usize,
    pretrigger: usize,
    fs: f64,
    cfg: &FrfConfig,
) -> Result<FrfResult, FrfError> {
    let first = candidates.first().ok_or(FrfError::NoInput)?;
    if frame_len < 2 {
        return Err(FrfError::BadSetting(format!(
            "the frame must hold at least 2 samples, got {frame_len}"
        )));
    }
    let n_out = first.outputs.len();
    let nfft = frame_len;
    let mut acc = FrameAccumulator::new(nfft, n_out);
    let nbins = acc.nbins();
    let df = fs / nfft as f64;
    let frequency_hz: Vec<f64> = (0..nbins).map(|m| m as f64 * df).collect();
    let mut warnings = Vec::new();

    let exp_window = match cfg.window {
        ImpactWindow::ForceExponential => {
            let end = cfg.exponential_end.unwrap_or(DEFAULT_EXPONENTIAL_END);
            if !(end > 0.0 && end < 1.0) {
                return Err(FrfError::BadSetting(format!(
                    "the exponential window's end value must be between 0 and 1, got {end}"
                )));
            }
            Some((
                Window::new(
                    WindowKind::Exponential {
                        decay: Decay::FinalValue(end),
                    },
                    frame_len,
                    false,
                )?,
                end,
            ))
        }
        _ => None,
    };
    let exponential = exp_window.as_ref().and_then(|(w, end)| {
        w.exponential_tau_samples().map(|tau| ExponentialWindow {
            end_value: *end,
            tau_s: tau / fs,
        })
    });
    let hann = match cfg.window {
        ImpactWindow::Hann => {
            warnings.push(Warning::new(
                "hann-on-impact",
                "a Hann window on impact frames attenuates the force pulse near the frame start \
                 and the early response, distorting the FRF; prefer --window none (responses that \
                 decay in the frame) or --window force-exponential",
            ));
            Some(Window::periodic(WindowKind::Hann, frame_len)?)
        }
        _ => None,
    };
    let end_gain = exp_window
        .as_ref()
        .and_then(|(w, _)| w.values().last().copied())
        .unwrap_or(1.0);

    // Pass 1: checks that need no FFT of the responses.
    let mut records: Vec<Option<HitRecord>> = Vec::with_capacity(candidates.len());
    let mut force_window_widths = Vec::new();
    for c in &candidates {
        let force = samples(c.rec, c.input);
        let start_s = c.start as f64 / fs;
        let Some(pulse) = c.pulse else {
            records.push(Some(HitRecord {
                source: c.source.clone(),
                start_s,
                peak_force: c.largest_excursion,
                pulse_width_s: 0.0,
                bandwidth_hz: f64::NAN,
                accepted: false,
                reason: "no-impact".into(),
                detail: format!(
                    "no pulse above {} noise sigmas on the force channel",
                    cfg.trigger_level_sigmas
                ),
            }));
            continue;
        };
        let g = FrameGeometry::new(c, &pulse, frame_len, fs, cfg)?;
        let frame = &force[c.start.min(g.end)..g.end];
        force_window_widths.push(g.force_window_end as f64 / fs);
        let pulse_only: Vec<f64> = frame
            .iter()
            .take(g.force_window_end)
            .map(|v| v - g.force_baseline)
            .collect();
        let power = acc.power_spectrum(&pulse_only);
        let mut rec = HitRecord {
            source: c.source.clone(),
            start_s,
            peak_force: pulse.peak,
            pulse_width_s: pulse.width_samples() as f64 / fs,
            bandwidth_hz: quality::bandwidth_hz(&power, df),
            accepted: true,
            reason: "ok".into(),
            detail: String::new(),
        };
        let responses: Vec<&[f64]> = c
            .outputs
            .iter()
            .map(|&o| {
                let x = samples(c.rec, o);
                &x[c.start.min(x.len())..g.end.min(x.len())]
            })
            .collect();
        if let Some(msg) = quality::double_hit(&pulse, &c.extra, fs) {
            rec.accepted = false;
            rec.reason = "double-hit".into();
            rec.detail = msg;
        } else if let Some(msg) = quality::clipping(frame, cfg.force_range) {
            rec.accepted = false;
            rec.reason = "overload".into();
            rec.detail = format!("force channel: {msg}");
        } else if let Some((j, msg)) = responses
            .iter()
            .enumerate()
            .find_map(|(j, x)| quality::clipping(x, cfg.response_range).map(|m| (j, m)))
        {
            rec.accepted = false;
            rec.reason = "overload".into();
            let name = c
                .outputs
                .get(j)
                .and_then(|o| c.rec.channels.get(*o))
                .map_or("", |ch| ch.name.as_str());
            rec.detail = format!("response '{name}': {msg}");
        }
        records.push(Some(rec));
    }
    // Weak hits among those still accepted.
    let live: Vec<usize> = (0..records.len())
        .filter(|i| records[*i].as_ref().is_some_and(|r| r.accepted))
        .collect();
    let peaks: Vec<f64> = live
        .iter()
        .filter_map(|i| records[*i].as_ref().map(|r| r.peak_force))
        .collect();
    let median_peak = segment::median_in_place(&mut peaks.clone());
    for w in quality::weak_hits(&peaks) {
        if let Some(Some(r)) = live.get(w).map(|i| records[*i].as_mut()) {
            r.accepted = false;
            r.reason = "weak-hit".into();
            r.detail = format!(
                "peak force {:.4} is below {:.0} % of the median hit ({:.4})",
                r.peak_force,
                100.0 * quality::WEAK_HIT_FRACTION,
                median_peak
            );
        }
    }
    // Probe lines for the outlier check: spread over the band every accepted hit excited.
    let band = records
        .iter()
        .flatten()
        .filter(|r| r.accepted)
        .map(|r| r.bandwidth_hz)
        .fold(f64::INFINITY, f64::min);
    let top = ((band / df).floor() as usize).clamp(1, nbins.saturating_sub(1).max(1));
    let step = (top / OUTLIER_PROBE_LINES).max(1);
    let probe_bins: Vec<usize> = (1..=top).step_by(step).collect();

    // Pass 2: window, transform and accumulate the accepted hits.
    let mut force_buf = vec![0.0; frame_len];
    let mut resp_bufs = vec![vec![0.0; frame_len]; n_out];
    let mut probes: Vec<(usize, Vec<Complex64>)> = Vec::new();
    let mut not_decayed = 0usize;
    let mut worst_tail = 0.0f64;
    let prepare = |c: &Candidate<'_>,
                   force_buf: &mut Vec<f64>,
                   resp_bufs: &mut Vec<Vec<f64>>|
     -> Result<(bool, f64), FrfError> {
        let Some(pulse) = c.pulse else {
            return Ok((true, 0.0));
        };
        let force = samples(c.rec, c.input);
        let g = FrameGeometry::new(c, &pulse, frame_len, fs, cfg)?;
        let (end, p_start) = (g.end, g.pulse_start);
        let avail = end.saturating_sub(c.start);
        let frame = &force[c.start.min(end)..end];
        force_buf.fill(0.0);
        for (b, v) in force_buf.iter_mut().zip(frame) {
            *b = v - g.force_baseline;
        }
        let mut all_decayed = true;
        let mut tail_worst = 0.0f64;
        for ((buf, &o), noise) in resp_bufs.iter_mut().zip(&c.outputs).zip(&c.response_noise) {
            let x = samples(c.rec, o);
            let xf = &x[c.start.min(x.len())..end.min(x.len())];
            let offset = if p_start >= segment::MIN_BASELINE_SAMPLES {
                xf.iter().take(p_start).sum::<f64>() / p_start as f64
            } else {
                0.0
            };
            buf.fill(0.0);
            for (b, v) in buf.iter_mut().zip(xf) {
                *b = v - offset;
            }
            if let Some((w, _)) = &exp_window {
                for (b, g) in buf.iter_mut().zip(w.values()) {
                    *b *= g;
                }
            }
            if let Some(h) = &hann {
                for (b, g) in buf.iter_mut().zip(h.values()) {
                    *b *= g;
                }
            }
            let (decayed, ratio) = tail_decay(&buf[..avail.min(buf.len())], noise * end_gain);
            all_decayed &= decayed;
            tail_worst = tail_worst.max(ratio);
        }
        if let Some((w, _)) = &exp_window {
            let force_window = Window::new(
                WindowKind::Force {
                    start: 0,
                    width: g.force_window_end.max(1),
                },
                frame_len,
                false,
            )?;
            for ((b, e), fw) in force_buf
                .iter_mut()
                .zip(w.values())
                .zip(force_window.values())
            {
                *b *= e * fw;
            }
        }
        if let Some(h) = &hann {
            for (b, g) in force_buf.iter_mut().zip(h.values()) {
                *b *= g;
            }
        }
        Ok((all_decayed, tail_worst))
    };
    for (i, c) in candidates.iter().enumerate() {
        let Some(Some(rec)) = records.get_mut(i) else {
            continue;
        };
        if !rec.accepted {
            continue;
        }
        let (decayed, tail) = prepare(c, &mut force_buf, &mut resp_bufs)?;
        if !decayed {
            not_decayed += 1;
            worst_tail = worst_tail.max(tail);
            rec.reason = "response-not-decayed".into();
            rec.detail = format!(
                "the response is still at {:.1} dB of its peak at the end of the frame (leakage)",
                20.0 * tail.max(f64::MIN_POSITIVE).log10()
            );
        }
        let views: Vec<&[f64]> = resp_bufs.iter().map(Vec::as_slice).collect();
        let p = acc.add_frame(&force_buf, &views, 1.0, &probe_bins);
        probes.push((i, p));
    }
    // Outliers: remove them from the sums again.
    let outliers =
        quality::outlier_hits(&probes.iter().map(|(_, p)| p.clone()).collect::<Vec<_>>());
    for (k, dev) in outliers {
        let Some((i, _)) = probes.get(k) else {
            continue;
        };
        let Some(c) = candidates.get(*i) else {
            continue;
        };
        prepare(c, &mut force_buf, &mut resp_bufs)?;
        let views: Vec<&[f64]> = resp_bufs.iter().map(Vec::as_slice).collect();
        acc.add_frame(&force_buf, &views, -1.0, &[]);
        if let Some(Some(r)) = records.get_mut(*i) {
            r.accepted = false;
            r.reason = "outlier".into();
            r.detail = format!(
                "its FRF differs from the other hits' by {:.0} % (median over the excited band)",
                100.0 * dev
            );
        }
    }
    let hits: Vec<HitRecord> = records.into_iter().flatten().collect();
    let accepted = hits.iter().filter(|h| h.accepted).count();
    if accepted == 0 {
        return Err(FrfError::NoUsableHit {
            summary: rejection_summary(&hits),
            hits,
        });
    }
    // Warnings about the test as a whole.
    let rejected = hits.len() - accepted;
    if rejected > 0 {
        warnings.push(Warning::new(
            "hits-rejected",
            format!(
                "{rejected} of {} hits rejected ({}); the FRF averages the other {accepted}",
                hits.len(),
                rejection_summary(&hits)
            ),
        ));
    }
    if not_decayed > 0 {
        warnings.push(Warning::new(
            "response-not-decayed",
            format!(
                "in {not_decayed} of {accepted} accepted hits the response has not decayed by the \
                 end of the frame (still {:.1} dB of its peak): leakage widens the peaks and \
                 overstates damping; use a longer --frame or --window force-exponential",
                20.0 * worst_tail.max(f64::MIN_POSITIVE).log10()
            ),
        ));
    }
    if accepted == 1 {
        warnings.push(single_average_warning("hit"));
    }
    let min_band = hits
        .iter()
        .filter(|h| h.accepted)
        .map(|h| h.bandwidth_hz)
        .fold(f64::INFINITY, f64::min);
    let nyquist = fs / 2.0;
    if min_band < BANDWIDTH_WARNING_FRACTION * nyquist {
        warnings.push(Warning::new(
            "hit-bandwidth",
            format!(
                "the hits excite up to {min_band:.1} Hz (force spectrum -10 dB); above that the \
                 FRF rests on little force and is less reliable: use a harder hammer tip for \
                 modes higher up"
            ),
        ));
    }
    for f in cfg.modes_hz.iter().filter(|f| **f > min_band) {
        warnings.push(Warning::new(
            "mode-above-bandwidth",
            format!(
                "the mode of interest at {f} Hz lies above the hits' -10 dB bandwidth of \
                 {min_band:.1} Hz: it is poorly excited; use a harder tip"
            ),
        ));
    }
    if let Some(e) = exponential {
        warnings.push(Warning::new(
            "exponential-window-damping",
            format!(
                "the exponential window (tau = {:.6} s, end value {}) adds damping to every \
                 mode: zeta_true = zeta_measured - 1 / (tau * 2 pi f_n)",
                e.tau_s, e.end_value
            ),
        ));
    }
    let outputs = outputs_from(
        first.rec,
        first.input,
        &first.outputs,
        &acc.gff,
        &acc.gxx,
        &acc.gfx,
        acc.frames,
    );
    let force_window_s = match cfg.window {
        ImpactWindow::ForceExponential => force_window_widths.iter().copied().reduce(f64::max),
        _ => None,
    };
    let input_ch = first.rec.channels.get(first.input);
    Ok(FrfResult {
        frequency_hz,
        sample_rate_hz: fs,
        input_name: input_ch.map_or_else(String::new, |c| c.name.clone()),
        input_unit: input_ch.map_or_else(String::new, |c| c.unit.clone()),
        outputs,
        averages: acc.frames,
        hits,
        settings: FrfSettings {
            estimator: cfg.estimator,
            excitation: Excitation::Impact,
            window: cfg.window.name().to_string(),
            frame_len,
            noverlap: 0,
            nfft,
            pretrigger,
            trigger_level_sigmas: cfg.trigger_level_sigmas,
            force_window_s,
            exponential,
            detrend: "baseline".into(),
        },
        warnings,
    })
}

fn single_average_warning(what: &str) -> Warning {
    Warning::new(
        "coherence-one-average",
        format!(
            "only one {what} averaged: the coherence is identically 1 and carries no \
             information, and no random error can be given; average several"
        ),
    )
}

/// `2 double-hit, 1 overload`.
fn rejection_summary(hits: &[HitRecord]) -> String {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for h in hits.iter().filter(|h| !h.accepted) {
        match counts.iter_mut().find(|(r, _)| *r == h.reason) {
            Some((_, n)) => *n += 1,
            None => counts.push((h.reason.clone(), 1)),
        }
    }
    if counts.is_empty() {
        return "none rejected".into();
    }
    counts
        .iter()
        .map(|(r, n)| format!("{n} {r}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Per-output FRFs from averaged spectra.
fn outputs_from(
    rec: &Recording,
    input: usize,
    outputs: &[usize],
    gff: &[f64],
    gxx: &[Vec<f64>],
    gfx: &[Vec<Complex64>],
    averages: usize,
) -> Vec<OutputFrf> {
    let input_unit = rec.channels.get(input).map_or("", |c| c.unit.as_str());
    outputs
        .iter()
        .zip(gxx.iter().zip(gfx))
        .map(|(&o, (xx, fx))| {
            let ch = rec.channels.get(o);
            let unit = ch.map_or_else(String::new, |c| c.unit.clone());
            let e = from_spectra(gff, xx, fx);
            OutputFrf {
                name: ch.map_or_else(String::new, |c| c.name.clone()),
                form: motion_unit(&unit).form,
                frf_unit: frf_unit(&unit, input_unit),
                unit,
                random_error: random_error(&e.coherence, averages),
                h1: e.h1,
                h2: e.h2,
                coherence: e.coherence,
            }
        })
        .collect()
}

fn estimate_random(rec: &Recording, cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    let (input, outputs) = channels(rec, cfg)?;
    if rec.is_empty() {
        return Err(FrfError::Empty(source_name(rec)));
    }
    let welch = cfg
        .welch
        .clone()
        .unwrap_or_else(|| WelchConfig::new(DEFAULT_NPERSEG.min(rec.len())));
    let mut chans = vec![input];
    chans.extend(&outputs);
    let pairs: Vec<(usize, usize)> = (1..chans.len()).map(|j| (0, j)).collect();
    let mut analyzer =
        WelchAnalyzer::new(rec.sample_rate_hz, chans.len(), &welch)?.with_pairs(&pairs)?;
    let blocks: Vec<&[f64]> = chans.iter().map(|&c| samples(rec, c)).collect();
    analyzer.push_channels(&blocks)?;
    let spectra = analyzer.finish()?;
    let averages = spectra.settings.averages;
    let gff = spectra.auto.first().cloned().unwrap_or_default();
    let gxx: Vec<Vec<f64>> = spectra.auto.iter().skip(1).cloned().collect();
    let gfx = spectra.cross.clone();
    let mut warnings = spectra.warnings.clone();
    if averages == 1 {
        warnings.push(single_average_warning("segment"));
    }
    if cfg.window != ImpactWindow::None && cfg.window != ImpactWindow::Hann {
        return Err(FrfError::BadSetting(format!(
            "--window {} is for impact tests; random excitation uses a Welch window (e.g. hann)",
            cfg.window.name()
        )));
    }
    let input_ch = rec.channels.get(input);
    Ok(FrfResult {
        frequency_hz: spectra.frequency_hz.clone(),
        sample_rate_hz: rec.sample_rate_hz,
        input_name: input_ch.map_or_else(String::new, |c| c.name.clone()),
        input_unit: input_ch.map_or_else(String::new, |c| c.unit.clone()),
        outputs: outputs_from(rec, input, &outputs, &gff, &gxx, &gfx, averages),
        averages,
        hits: Vec::new(),
        settings: FrfSettings {
            estimator: cfg.estimator,
            excitation: Excitation::Random,
            window: spectra.settings.window.clone(),
            frame_len: spectra.settings.nperseg,
            noverlap: spectra.settings.noverlap,
            nfft: spectra.settings.nfft,
            pretrigger: 0,
            trigger_level_sigmas: cfg.trigger_level_sigmas,
            force_window_s: None,
            exponential: None,
            detrend: spectra.settings.detrend.name().to_string(),
        },
        warnings,
    })
}
