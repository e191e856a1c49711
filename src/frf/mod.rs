//! Frequency response functions from hammer (impact) and shaker (random) tests.
//!
//! Entry points: [`estimate()`] on one [`Recording`] (a continuous hammer record with several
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
//! let cfg = FrfConfig::new("force", modalkit::frf::OutputSelection::channels(["acc"]));
//! let r = estimate(&rec, &cfg).unwrap();
//! assert_eq!(r.averages, 2);
//! assert_eq!(r.outputs[0].form, Some(modalkit::frf::FrfForm::Accelerance));
//! assert!((r.outputs[0].h1[10].norm() - 0.5).abs() < 1e-9);
//! ```

pub mod averaging;
pub mod codes;
pub mod form;
mod impact;
pub mod mimo;
pub mod parallel;
pub mod quality;
pub mod result;
pub mod segment;

use num_complex::Complex64;
use thiserror::Error;

pub use form::{FrfForm, convert, frf_unit, motion_unit};
pub use result::{
    Estimator, Excitation, ExponentialWindow, FrfJson, FrfResult, FrfSettings, HitRecord, OutputFrf,
};

use crate::spectral::{Precision, SpectralError, WelchAnalyzer, WelchConfig};
use crate::{Recording, RecordingError, Warning};
use averaging::{from_spectra, random_error};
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

/// The [`codes::MODE_ABOVE_BANDWIDTH`] warning for a mode at `mode_hz` above the `band_hz` the hits
/// excited: one text wherever the condition is found.
pub fn mode_above_bandwidth(mode_hz: f64, band_hz: f64) -> Warning {
    Warning::new(
        codes::MODE_ABOVE_BANDWIDTH,
        format!(
            "the mode at {mode_hz:.4} Hz lies above the {band_hz:.1} Hz the hits excited (force \
             spectrum -10 dB): little force went in there, so treat it with caution"
        ),
    )
}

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
    /// The window's name in settings: `none`, `hann` or `force-exponential`.
    pub fn name(self) -> &'static str {
        match self {
            ImpactWindow::None => "none",
            ImpactWindow::Hann => "hann",
            ImpactWindow::ForceExponential => "force-exponential",
        }
    }
}

/// Its [`name`](ImpactWindow::name), as settings show it.
impl std::fmt::Display for ImpactWindow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `none`, `hann` or `force-exponential`, in any case.
///
/// ```
/// use modalkit::frf::ImpactWindow;
/// assert_eq!("force-exponential".parse::<ImpactWindow>(), Ok(ImpactWindow::ForceExponential));
/// assert!("exponential".parse::<ImpactWindow>().is_err());
/// ```
impl std::str::FromStr for ImpactWindow {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" => Ok(ImpactWindow::None),
            "hann" => Ok(ImpactWindow::Hann),
            "force-exponential" => Ok(ImpactWindow::ForceExponential),
            _ => Err(format!("'{s}' is not none, force-exponential or hann")),
        }
    }
}

/// The response (output) channels of an FRF estimate.
///
/// ```
/// use modalkit::frf::OutputSelection;
/// assert_eq!(OutputSelection::channels(["acc1", "3"]).to_string(), "acc1,3");
/// assert_eq!(OutputSelection::All.to_string(), "all");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputSelection {
    /// Every channel but the input.
    All,
    /// These channels, each a name (case-insensitive, a unit suffix chooses among channels of
    /// one name) or a 1-based number.
    Channels(Vec<String>),
}

impl OutputSelection {
    /// The channels named by `selectors`.
    pub fn channels<S: Into<String>>(selectors: impl IntoIterator<Item = S>) -> Self {
        OutputSelection::Channels(selectors.into_iter().map(Into::into).collect())
    }

    /// The channel indices chosen in `rec`, given the input channel's index.
    pub fn indices(&self, rec: &Recording, input: usize) -> Result<Vec<usize>, RecordingError> {
        match self {
            OutputSelection::All => Ok((0..rec.channels.len()).filter(|i| *i != input).collect()),
            OutputSelection::Channels(list) => {
                let out = list
                    .iter()
                    .filter(|s| !s.trim().is_empty())
                    .map(|s| rec.channel_index(s))
                    .collect::<Result<Vec<_>, _>>()?;
                if out.is_empty() {
                    return Err(RecordingError::EmptySelection);
                }
                Ok(out)
            }
        }
    }
}

/// `all`, or the selectors joined by commas (as the settings of a JSON document show them).
impl std::fmt::Display for OutputSelection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputSelection::All => f.write_str("all"),
            OutputSelection::Channels(list) => f.write_str(&list.join(",")),
        }
    }
}

/// `all` (in any case) or comma-separated selectors: what [`Display`](std::fmt::Display) writes.
///
/// ```
/// use modalkit::frf::OutputSelection;
/// assert_eq!("ALL".parse(), Ok(OutputSelection::All));
/// assert_eq!("acc1,3".parse(), Ok(OutputSelection::channels(["acc1", "3"])));
/// ```
impl std::str::FromStr for OutputSelection {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(if s.trim().eq_ignore_ascii_case("all") {
            OutputSelection::All
        } else {
            OutputSelection::channels(s.split(','))
        })
    }
}

impl serde::Serialize for OutputSelection {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// What the `Serialize` above writes: one string, `all` or the selectors joined by commas.
impl schemars::JsonSchema for OutputSelection {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "OutputSelection".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "`all`, or the output channel selectors joined by commas.",
            "type": "string"
        })
    }
}

/// What to estimate and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfConfig {
    /// The force channel (name or 1-based number).
    pub input: String,
    /// The response channels.
    pub outputs: OutputSelection,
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
    /// Threads for the impact path; `None` uses the available parallelism (and at least two
    /// outputs per thread). The result is the same for any number (see [`parallel`]).
    pub threads: Option<usize>,
    /// Precision of the impact frames' FFTs ([`Precision::F32`] or [`Precision::F64`]; `Auto`
    /// is taken as f64 here, since a recording in memory does not say how many bits its
    /// samples held: the command resolves it against the reader). Sums are always f64.
    pub precision: Precision,
}

impl FrfConfig {
    /// Defaults: H1, impact, no window, automatic frame, trigger at 10 noise sigmas.
    pub fn new(input: impl Into<String>, outputs: OutputSelection) -> FrfConfig {
        FrfConfig {
            input: input.into(),
            outputs,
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
            threads: None,
            precision: Precision::F64,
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
        /// The force channel.
        channel: String,
        /// The file searched.
        source_name: String,
        /// Largest excursion from the baseline, in noise standard deviations.
        excursion_sigmas: f64,
        /// Excursion a hit must exceed, in noise standard deviations.
        threshold_sigmas: f64,
    },
    /// Hits were found but every one was rejected.
    #[error("no usable hit: {summary}")]
    NoUsableHit {
        /// Why the hits were rejected.
        summary: String,
        /// The hit log.
        hits: Vec<HitRecord>,
    },
    /// Files of one test at different rates.
    #[error("{source_name} is sampled at {found} Hz but the first file at {expected} Hz")]
    SampleRateMismatch {
        /// The file with the other rate.
        source_name: String,
        /// Its sample rate, Hz.
        found: f64,
        /// The first file's sample rate, Hz.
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
    BadCsv {
        /// Line number (1-based; 0 when there is no header line).
        line: usize,
        /// What is wrong there.
        message: String,
    },
    /// A file that cannot be read.
    #[error("cannot read '{path}': {message}")]
    Read {
        /// The file.
        path: String,
        /// The reader's message.
        message: String,
    },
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
    let outputs = cfg.outputs.indices(rec, input)?;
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
    let frame_len = cfg
        .frame_s
        .map(|s| seconds_to_samples(s, fs, "`frame`"))
        .transpose()?;
    // (A frame far beyond the record is refused by the size limits, with their hint.)
    if let Some(len) = frame_len.filter(|len| *len > rec.len() && within_padding(*len, rec.len())) {
        return Err(frame_longer_than_record(
            len,
            rec.len(),
            fs,
            &source_name(rec),
        ));
    }
    let framing = Framing {
        min_frame_len: segment::min_frame_len(fs),
        frame_len,
        pretrigger: cfg
            .pretrigger_s
            .map(|s| seconds_to_samples(s, fs, "`pretrigger`"))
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
    impact::impact(candidates, layout.frame_len, layout.pretrigger, fs, cfg)
}

fn estimate_per_file(recs: &[Recording], cfg: &FrfConfig) -> Result<FrfResult, FrfError> {
    let first = recs.first().ok_or(FrfError::NoInput)?;
    let fs = first.sample_rate_hz;
    let mut candidates = Vec::new();
    let mut searches = Vec::new();
    for (k, rec) in recs.iter().enumerate() {
        if let Some(j) = recs[..k].iter().position(|r| same_recording(r, rec)) {
            return Err(FrfError::BadSetting(format!(
                "files {} and {} ({}) are the same recording (same samples): each file must \
                 hold a hit of its own; a continuous record with several hits is given alone",
                j + 1,
                k + 1,
                source_name(rec)
            )));
        }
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
    let longest = recs.iter().map(Recording::len).max().unwrap_or(0);
    let frame_len = match cfg.frame_s {
        Some(s) => seconds_to_samples(s, fs, "`frame`")?,
        None => longest,
    };
    if frame_len > longest && within_padding(frame_len, longest) {
        return Err(frame_longer_than_record(
            frame_len,
            longest,
            fs,
            "the longest file",
        ));
    }
    impact::impact(candidates, frame_len, 0, fs, cfg)
}

/// The same recording twice: the same file, or the same samples on every channel.
fn same_recording(a: &Recording, b: &Recording) -> bool {
    if let (Some(pa), Some(pb)) = (&a.source.path, &b.source.path)
        && pa == pb
    {
        return true;
    }
    a.sample_rate_hz == b.sample_rate_hz
        && a.channels.len() == b.channels.len()
        && a.channels
            .iter()
            .zip(&b.channels)
            .all(|(x, y)| x.samples == y.samples)
}

fn within_padding(frame: usize, record: usize) -> bool {
    crate::limits::padding_within_record(frame as u64, record as u64).is_ok()
}

fn frame_longer_than_record(frame: usize, record: usize, fs: f64, what: &str) -> FrfError {
    FrfError::BadSetting(format!(
        "the frame ({frame} samples, {:.4} s) is too large: longer than the record ({what}: \
         {record} samples, {:.4} s); give a `frame` of at most {:.4} s",
        frame as f64 / fs,
        record as f64 / fs,
        record as f64 / fs
    ))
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
    let mut analyzer = WelchAnalyzer::new(rec.sample_rate_hz, chans.len(), &welch)?
        .with_pairs(&pairs)?
        .with_precision(cfg.precision);
    let blocks: Vec<&[f64]> = chans.iter().map(|&c| samples(rec, c)).collect();
    analyzer.push_channels(&blocks)?;
    let spectra = analyzer.finish()?;
    let averages = spectra.settings.averages;
    let gff = spectra.auto.first().cloned().unwrap_or_default();
    let gxx: Vec<Vec<f64>> = spectra.auto.iter().skip(1).cloned().collect();
    let gfx = spectra.cross.clone();
    let mut warnings = spectra.warnings.clone();
    if averages == 1 {
        warnings.push(crate::spectral::coherence_one_average("segment"));
    }
    if cfg.window != ImpactWindow::None && cfg.window != ImpactWindow::Hann {
        return Err(FrfError::BadSetting(format!(
            "`window` {} is for impact tests; random excitation uses a Welch window (e.g. hann)",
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
