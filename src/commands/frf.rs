//! `frf`: H1 (and H2) FRFs with coherence from hammer (impact) or shaker (random) tests, with
//! the hit log, the sampling checks on the channels used, and an optional change of FRF form.
//!
//! [`run`] reads files; [`analyse`] works on [`Recording`]s already in memory (the Python
//! bindings' entry point). Every decision (impact or random, which window, the default
//! segment length, which checks run, the hints) is made here; a front end only fills in an
//! [`FrfParams`] and prints the [`FrfOutput`].

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use serde::Serialize;

#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use super::welch::{WelchRequest, default_nperseg};
use super::{CommandError, Envelope, Inputs};
use crate::frf::{
    self, Estimator, Excitation, FrfConfig, FrfError, FrfForm, FrfResult, ImpactWindow,
    OutputSelection,
};
use crate::io::ReadOptions;
use crate::prep::{Detrend, WindowKind};
use crate::sampling::{CheckConfig, check_recording, combined_warnings};
use crate::spectral::{Average, Precision, Scaling};
use crate::{Recording, Warning};

/// How hits are found (the only way so far): a trigger on the force channel, and one hit per
/// file when several files are given.
pub const HITS_AUTO: &str = "auto";

/// The window of an FRF estimate.
///
/// ```
/// use modalkit::commands::frf::FrfWindow;
/// use modalkit::prep::WindowKind;
/// assert_eq!("none".parse::<FrfWindow>().unwrap(), FrfWindow::Data(WindowKind::Rect));
/// assert_eq!("force-exponential".parse::<FrfWindow>().unwrap(), FrfWindow::ForceExponential);
/// assert_eq!(FrfWindow::Data(WindowKind::Hann).to_string(), "hann");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrfWindow {
    /// Impact only: a force window on the hammer channel and an exponential window on every
    /// channel.
    ForceExponential,
    /// A data window. Impact frames take `Rect` (no window) or `Hann` (warned about: it
    /// destroys the pulse); random records take any Welch window.
    Data(WindowKind),
}

impl FromStr for FrfWindow {
    type Err = String;

    /// `force-exponential`, `none` (the rectangular window), or a window name
    /// ([`WindowKind`]'s names). An unknown name's message lists both kinds of name.
    ///
    /// ```
    /// use modalkit::commands::frf::FrfWindow;
    /// assert_eq!("force-exponential".parse::<FrfWindow>(), Ok(FrfWindow::ForceExponential));
    /// let e = "welch".parse::<FrfWindow>().unwrap_err();
    /// assert!(e.contains("force-exponential") && e.contains("hann"), "{e}");
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "force-exponential" => Ok(FrfWindow::ForceExponential),
            "none" => Ok(FrfWindow::Data(WindowKind::Rect)),
            _ => s.parse().map(FrfWindow::Data).map_err(|e| match e {
                crate::prep::WindowError::UnknownName(_) => {
                    format!("{e}, or force-exponential or none")
                }
                other => other.to_string(),
            }),
        }
    }
}

impl fmt::Display for FrfWindow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FrfWindow::ForceExponential => f.write_str("force-exponential"),
            FrfWindow::Data(k) => write!(f, "{k}"),
        }
    }
}

/// The FRF settings (everything but the inputs). `None` means the default; `precision` auto
/// takes f64 for recordings in memory, whose bits are unknown. With the `cli` feature these
/// are the flags of `modalkit frf`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct FrfParams {
    /// The force (input) channel: name or 1-based number.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C"))]
    pub input: String,
    /// The response (output) channels, comma-separated, or `all` (every channel but the input).
    #[cfg_attr(feature = "cli", arg(long = "output", value_name = "C[,C...]",
        value_parser = flags::parsed::<OutputSelection>))]
    pub outputs: OutputSelection,
    /// Primary estimator (both are always computed): h1 is unbiased by output noise, h2 by
    /// input noise.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = flag_defaults().estimator,
        value_parser = flags::one_of::<Estimator>(&["h1", "h2"])))]
    pub estimator: Estimator,
    /// impact (hammer hits), random (shaker, Welch segments) or auto (random when `nperseg` is
    /// given, impact otherwise).
    // `auto` is `None`, which has no `Display`; spelled `std::option::Option` so that clap
    // takes `auto` as a value, not the flag as optional.
    #[cfg_attr(feature = "cli", arg(long, default_value = "auto", value_parser = flags::choice(&[
        ("auto", None),
        ("impact", Some(Excitation::Impact)),
        ("random", Some(Excitation::Random)),
    ])))]
    pub excitation: std::option::Option<Excitation>,
    /// Window. Impact: none (default), force-exponential (force window on the hammer and an
    /// exponential window on every channel), or hann (warned about: it destroys the pulse).
    /// Random: a Welch window (hann by default, hamming, blackman, flattop, tukey:ALPHA, rect).
    #[cfg_attr(feature = "cli", arg(long, value_name = "NAME",
        value_parser = flags::parsed::<FrfWindow>))]
    pub window: Option<FrfWindow>,
    /// Exponential window value at the end of the frame (0 < R < 1) with
    /// `window` force-exponential [default: 0.01]. It adds damping 1/(tau w_n): recorded in
    /// the output so damping can be corrected.
    #[cfg_attr(feature = "cli", arg(long, value_name = "R"))]
    pub exponential: Option<f64>,
    /// Force window length after the pulse start, s [default: the pulse plus one pulse width].
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub force_window: Option<f64>,
    /// Frame length per hit, s [default: three times the measured decay time of the
    /// responses, up to the spacing of the hits; the whole file for one hit per file].
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub frame: Option<f64>,
    /// Pre-trigger before each pulse, s [default: 1 % of the frame].
    #[cfg_attr(feature = "cli", arg(long, value_name = "S"))]
    pub pretrigger: Option<f64>,
    /// Trigger level in noise standard deviations above the force baseline.
    #[cfg_attr(feature = "cli", arg(long, value_name = "SIGMAS",
        default_value_t = flag_defaults().trigger))]
    pub trigger: f64,
    /// Declared range of the force sensor (+-value in its unit): a hit reaching it is an
    /// overload.
    #[cfg_attr(feature = "cli", arg(long, value_name = "X"))]
    pub force_range: Option<f64>,
    /// Declared range of the response sensors (+-value in their unit).
    #[cfg_attr(feature = "cli", arg(long, value_name = "X"))]
    pub response_range: Option<f64>,
    /// Natural frequencies of interest, Hz: warns when they lie above the hits' bandwidth.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "F1,F2,...", value_delimiter = ',')
    )]
    pub modes_hz: Vec<f64>,
    /// Random: Welch segment length in samples (giving it selects random excitation)
    /// [default: the longest power of two with 16 averages].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nperseg: Option<usize>,
    /// Random: overlap between segments [default: nperseg/2].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub noverlap: Option<usize>,
    /// Random: FFT length (>= nperseg) [default: nperseg].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nfft: Option<usize>,
    /// Random: per-segment detrend.
    #[cfg_attr(feature = "cli", arg(long, value_name = "KIND",
        default_value_t = flag_defaults().detrend,
        value_parser = flags::one_of::<Detrend>(&["constant", "linear", "none"])))]
    pub detrend: Detrend,
    /// FRF form of the outputs: receptance (displacement/force), mobility (velocity/force) or
    /// accelerance (acceleration/force) [default: as measured, from each output's unit]. A
    /// different form is converted by (j w)^k and given in SI (m, m/s or m/s^2 per input unit);
    /// NaN at 0 Hz when dividing by j w.
    #[cfg_attr(feature = "cli", arg(long, value_name = "FORM",
        value_parser = flags::one_of::<FrfForm>(&["receptance", "mobility", "accelerance"])))]
    pub form: Option<FrfForm>,
    /// Precision of the FFTs: f32, f64, or auto (f32 for float32 and 8/16/24-bit WAV input,
    /// which hold at most 24 significant bits; f64 otherwise). Sums are always f64.
    #[cfg_attr(feature = "cli", arg(long, value_name = "P",
        default_value_t = flag_defaults().precision))]
    pub precision: Precision,
}

/// The settings' defaults beyond the channels, for the flags' `[default: ..]`.
#[cfg(feature = "cli")]
fn flag_defaults() -> FrfParams {
    FrfParams::new(String::new(), OutputSelection::All)
}

impl FrfParams {
    /// The defaults for these channels: H1, impact (unless `nperseg` is set later), no
    /// window, automatic frame, trigger at [`frf::segment::TRIGGER_NOISE_MULTIPLE`] sigmas.
    pub fn new(input: impl Into<String>, outputs: OutputSelection) -> Self {
        FrfParams {
            input: input.into(),
            outputs,
            estimator: Estimator::H1,
            excitation: None,
            window: None,
            exponential: None,
            force_window: None,
            frame: None,
            pretrigger: None,
            trigger: frf::segment::TRIGGER_NOISE_MULTIPLE,
            force_range: None,
            response_range: None,
            modes_hz: Vec::new(),
            nperseg: None,
            noverlap: None,
            nfft: None,
            detrend: Detrend::Constant,
            form: None,
            precision: Precision::Auto,
        }
    }

    /// The excitation these settings choose.
    pub fn resolved_excitation(&self) -> Excitation {
        self.excitation.unwrap_or(if self.nperseg.is_some() {
            Excitation::Random
        } else {
            Excitation::Impact
        })
    }
}

/// An FRF estimate from files: one continuous record with several hits, several files of one
/// hit each, or one shaker record.
#[derive(Debug, Clone)]
pub struct FrfRequest {
    /// The recordings.
    pub paths: Vec<PathBuf>,
    /// How to read them.
    pub read: ReadOptions,
    /// The settings.
    pub params: FrfParams,
    /// Take each file's sha256 in the same read.
    pub hash: bool,
}

/// `settings` of the `frf` document: every setting used, defaults resolved.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FrfCommandSettings {
    /// The force channel selector.
    pub input: String,
    /// The response channels (`all`, or the selectors joined by commas).
    pub output: OutputSelection,
    /// The primary estimator.
    pub estimator: Estimator,
    /// Impact or random.
    pub excitation: Excitation,
    /// `none`, `hann` or `force-exponential` (impact); the Welch window (random).
    pub window: String,
    /// How hits were found ([`HITS_AUTO`]).
    pub hits: &'static str,
    /// Samples per frame (impact) or segment (random).
    pub frame_len: usize,
    /// The frame (or segment) in s.
    pub frame_s: f64,
    /// FFT length.
    pub nfft: usize,
    /// Overlap (random; 0 for impact).
    pub noverlap: usize,
    /// Segment length (random; null for impact).
    pub nperseg: Option<usize>,
    /// Per-segment detrend (random).
    pub detrend: String,
    /// Pre-trigger samples (impact).
    pub pretrigger: usize,
    /// Pre-trigger in s.
    pub pretrigger_s: f64,
    /// Trigger level, noise sigmas.
    pub trigger_level_sigmas: f64,
    /// Force window length, s (with a force window).
    pub force_window_s: Option<f64>,
    /// Exponential window end value (with `force-exponential`).
    pub exponential_end_value: Option<f64>,
    /// Exponential window time constant, s.
    pub exponential_tau_s: Option<f64>,
    /// Declared force sensor range.
    pub force_range: Option<f64>,
    /// Declared response sensor range.
    pub response_range: Option<f64>,
    /// Natural frequencies of interest, Hz.
    pub modes_hz: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Line spacing, Hz.
    pub df_hz: f64,
    /// `measured`, or the form converted to.
    pub form: &'static str,
    /// The precision the FFTs ran in: `f32` or `f64` (`auto` resolved).
    pub precision: Precision,
}

/// The FRF estimate.
#[derive(Debug, Clone)]
pub struct FrfOutput {
    /// Path and sha256 of each input file (when hashed; empty otherwise).
    pub inputs: Vec<InputFile>,
    /// The settings used.
    pub settings: FrfCommandSettings,
    /// The FRFs, the hit log and the estimate's own settings.
    pub result: FrfResult,
    /// Reader, sampling-check and estimate warnings, each once.
    pub warnings: Vec<Warning>,
}

/// The largest |H| of one output within the excited band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputPeak {
    /// Its line, Hz (NaN when there is no finite line).
    pub frequency_hz: f64,
    /// |H| there, in the FRF's unit.
    pub magnitude: f64,
    /// The coherence there (`None` with one average: it says nothing).
    pub coherence: Option<f64>,
}

/// Reads the files and estimates the FRFs.
///
/// ```
/// use modalkit::commands::frf::{FrfParams, FrfRequest, run};
/// use modalkit::frf::OutputSelection;
/// let out = run(&FrfRequest {
///     paths: vec!["data/hammer_3dof.csv".into()],
///     read: Default::default(),
///     params: FrfParams::new("force", OutputSelection::channels(["acc1"])),
///     hash: false,
/// })
/// .unwrap();
/// assert_eq!(out.result.outputs[0].name, "acc1");
/// assert!(out.result.averages >= 1);
/// ```
pub fn run(req: &FrfRequest) -> Result<FrfOutput, CommandError> {
    let mut recs = Vec::with_capacity(req.paths.len());
    let mut reader_warnings = Vec::with_capacity(req.paths.len());
    let mut hashed = Vec::with_capacity(req.paths.len());
    // The fewest significant bits every file's samples are known to hold (`None`: unknown).
    let mut bits: Option<u32> = Some(0);
    for path in &req.paths {
        let (src, h) = input::open(path, &req.read, req.hash)?;
        bits = bits.zip(src.sample_bits()).map(|(a, b)| a.max(b));
        let (rec, w) = crate::io::drain(src)?;
        recs.push(rec);
        reader_warnings.push(w);
        hashed.push(h);
    }
    let mut out = analyse_with_bits(&recs, &reader_warnings, &req.params, bits)?;
    // The records are not needed any more. Returning their pages to the system (munmap of
    // about 8 bytes per sample) is left to a thread of its own, so the outputs are formatted
    // meanwhile; a process that exits first lets the system take them back anyway.
    let _ = std::thread::Builder::new()
        .name("frf-free".into())
        .spawn(move || drop(recs));
    for h in hashed {
        out.inputs.extend(h.finish_if(req.hash)?);
    }
    Ok(out)
}

/// [`run`] on recordings in memory: one continuous record, or one recording per hit.
/// `reader_warnings[i]` are the warnings of reading `recs[i]` (may be empty, or shorter than
/// `recs`); they are checked against the sampling checks' findings and kept once.
///
/// ```
/// use modalkit::commands::frf::{FrfParams, analyse};
/// use modalkit::frf::OutputSelection;
/// use modalkit::{Channel, Recording, Source};
/// let mut f = vec![0.0; 4000];
/// for at in [500, 2500] {
///     f[at] = 1.0;
///     f[at + 1] = 2.0;
///     f[at + 2] = 1.0;
/// }
/// let x: Vec<f64> = (0..4000).map(|n| if n >= 2 { 0.5 * f[n - 2] } else { 0.0 }).collect();
/// let rec = Recording::new(
///     1000.0,
///     vec![Channel::new("force", "N", f), Channel::new("acc", "m/s^2", x)],
///     Source::default(),
/// )
/// .unwrap();
/// let out = analyse(&[rec], &[], &FrfParams::new("force", OutputSelection::All)).unwrap();
/// assert_eq!(out.result.averages, 2);
/// assert!((out.result.outputs[0].h1[10].norm() - 0.5).abs() < 1e-9);
/// ```
pub fn analyse(
    recs: &[Recording],
    reader_warnings: &[Vec<Warning>],
    params: &FrfParams,
) -> Result<FrfOutput, CommandError> {
    analyse_with_bits(recs, reader_warnings, params, None)
}

/// [`analyse`] knowing that every sample holds at most `input_bits` significant bits (from
/// the readers), which [`Precision::Auto`] is resolved against.
fn analyse_with_bits(
    recs: &[Recording],
    reader_warnings: &[Vec<Warning>],
    params: &FrfParams,
    input_bits: Option<u32>,
) -> Result<FrfOutput, CommandError> {
    let mut cfg = config(params, recs)?;
    cfg.precision = params.precision.resolve(input_bits);
    // Which channels are checked: resolved first, so a selector that matches nothing is one
    // error with its hint, whichever thread would have met it first.
    let checked = recs
        .iter()
        .map(|rec| checked_channels(rec, params))
        .collect::<Result<Vec<_>, _>>()?;
    let several = recs.len() > 1;
    // The sampling checks and the FRFs only read the records: run them side by side.
    let (checks, result) = std::thread::scope(|s| {
        let checks = s.spawn(|| -> Result<Vec<Warning>, CommandError> {
            let mut out = Vec::new();
            for (k, (rec, channels)) in recs.iter().zip(&checked).enumerate() {
                let w = reader_warnings.get(k).map_or(&[][..], Vec::as_slice);
                out.extend(input_checks(rec, channels, w, several)?);
            }
            Ok(out)
        });
        let result = match recs {
            [one] => frf::estimate(one, &cfg),
            many => frf::estimate_hits(many, &cfg),
        };
        let checks = checks
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (checks, result)
    });
    let mut warnings = checks?;
    let mut result = result.map_err(explain)?;
    if let Some(form) = params.form {
        result = result.to_form(form).map_err(|source| CommandError::Frf {
            source,
            hint: Some(
                "give the response channels' units with `units` (e.g. m/s^2, g, mm/s, um)".into(),
            ),
        })?;
    }
    for w in &result.warnings {
        if !warnings.contains(w) {
            warnings.push(w.clone());
        }
    }
    Ok(FrfOutput {
        inputs: Vec::new(),
        settings: settings(params, &cfg, &result),
        result,
        warnings,
    })
}

/// Channels the sampling checks look at: every channel for `all`, else the input and the
/// outputs.
fn checked_channels(rec: &Recording, params: &FrfParams) -> Result<Vec<usize>, CommandError> {
    let input = rec.channel_index(&params.input).map_err(channel_error)?;
    if params.outputs == OutputSelection::All {
        return Ok((0..rec.channels.len()).collect());
    }
    let mut channels = vec![input];
    channels.extend(params.outputs.indices(rec, input).map_err(channel_error)?);
    Ok(channels)
}

fn channel_error(e: crate::RecordingError) -> CommandError {
    explain(FrfError::Channel(e))
}

/// The sampling checks on the channels used, as warnings after the reader's (prefixed by the
/// file when there are several).
fn input_checks(
    rec: &Recording,
    channels: &[usize],
    reader_warnings: &[Warning],
    several: bool,
) -> Result<Vec<Warning>, CommandError> {
    // The checks look at each channel on its own (the record-level findings come from the
    // reader's warnings, kept once below), so groups of channels are checked side by side
    // and their findings put back in channel order: the same warnings as one call.
    let groups = frf::parallel::split(
        channels.len(),
        frf::parallel::thread_count(None, channels.len()),
    );
    let reports = frf::parallel::run(groups, |r| {
        let cfg = CheckConfig {
            channels: Some(channels.get(r).unwrap_or(&[]).to_vec()),
            ..CheckConfig::default()
        };
        check_recording(rec, &cfg, reader_warnings)
    });
    let mut out = reader_warnings.to_vec();
    for report in reports {
        let report = report.map_err(|e| CommandError::Data {
            message: format!("sampling checks of {}: {e}", frf::source_name(rec)),
            hint: None,
        })?;
        for w in combined_warnings(&[], &report) {
            if !out.contains(&w) {
                out.push(w);
            }
        }
    }
    if several {
        for w in &mut out {
            w.message = format!("{}: {}", frf::source_name(rec), w.message);
        }
    }
    Ok(out)
}

/// The library's estimate configuration: impact or random, the window, the Welch segment
/// (defaulted from the first record's length), and the checks on combinations.
fn config(p: &FrfParams, recs: &[Recording]) -> Result<FrfConfig, CommandError> {
    let mut cfg = FrfConfig::new(p.input.clone(), p.outputs.clone());
    cfg.estimator = p.estimator;
    let random = p.resolved_excitation() == Excitation::Random;
    cfg.excitation = Some(p.resolved_excitation());
    if random {
        let kind = match p.window {
            None => WindowKind::Hann,
            Some(FrfWindow::Data(k)) => k,
            Some(FrfWindow::ForceExponential) => {
                return Err(CommandError::setting(
                    "window",
                    "force-exponential is for impact tests",
                    "shaker (random) records use a Welch window: `window` hann",
                ));
            }
        };
        let welch = WelchRequest {
            nperseg: p.nperseg,
            noverlap: p.noverlap,
            nfft: p.nfft,
            window: kind,
            symmetric: false,
            detrend: p.detrend,
            scaling: Scaling::Density,
            average: Average::Mean,
        };
        let samples = recs.first().map_or(0, |r| r.len() as u64);
        cfg.welch = Some(welch.config_with(Some(default_nperseg(samples)))?);
    } else {
        cfg.window = match p.window {
            None | Some(FrfWindow::Data(WindowKind::Rect)) => ImpactWindow::None,
            Some(FrfWindow::Data(WindowKind::Hann)) => ImpactWindow::Hann,
            Some(FrfWindow::ForceExponential) => ImpactWindow::ForceExponential,
            Some(other @ FrfWindow::Data(_)) => {
                return Err(CommandError::setting(
                    "window",
                    format!("{other} is not an impact-test window"),
                    "impact frames take none, force-exponential or hann; for a shaker record \
                     pass `nperseg` N",
                ));
            }
        };
        if p.nperseg.is_some() || p.noverlap.is_some() || p.nfft.is_some() {
            return Err(CommandError::Data {
                message: "`nperseg`/`noverlap`/`nfft` are Welch settings for random excitation"
                    .into(),
                hint: Some("drop them for a hammer test, or pass `excitation` random".into()),
            });
        }
    }
    if p.exponential.is_some() && cfg.window != ImpactWindow::ForceExponential {
        return Err(CommandError::setting(
            "exponential",
            "needs `window` force-exponential",
            "add `window` force-exponential",
        ));
    }
    if !(p.trigger.is_finite() && p.trigger > 0.0) {
        return Err(CommandError::setting(
            "trigger",
            format!(
                "must be a positive number of noise sigmas, got {}",
                p.trigger
            ),
            "the default 10 suits most hammer tests",
        ));
    }
    cfg.exponential_end = p.exponential;
    cfg.force_window_s = p.force_window;
    cfg.frame_s = p.frame;
    cfg.pretrigger_s = p.pretrigger;
    cfg.trigger_level_sigmas = p.trigger;
    cfg.force_range = p.force_range;
    cfg.response_range = p.response_range;
    cfg.modes_hz = p.modes_hz.clone();
    Ok(cfg)
}

/// The library's error with the hint a user needs (settings named in backticks).
fn explain(e: FrfError) -> CommandError {
    use std::fmt::Write as _;
    let hint = match &e {
        FrfError::NoImpact { .. } => Some(
            "check that `input` names the hammer channel; lower `trigger` for very light \
             hits; for a shaker (random excitation) record pass `excitation` random"
                .to_string(),
        ),
        FrfError::NoUsableHit { hits, .. } => {
            let mut log = String::from("the hit log:");
            for (i, h) in hits.iter().enumerate() {
                let _ = write!(
                    log,
                    "\n  hit {} ({} at {:.4} s): {} {}",
                    i + 1,
                    h.source,
                    h.start_s,
                    h.reason,
                    h.detail
                );
            }
            log.push_str("\nrepeat the hits, or relax the check (`force_range`, `frame`)");
            Some(log)
        }
        FrfError::Channel(_) => {
            Some("channel names are case-insensitive; numbers count from 1".into())
        }
        _ => None,
    };
    CommandError::Frf { source: e, hint }
}

fn settings(p: &FrfParams, cfg: &FrfConfig, r: &FrfResult) -> FrfCommandSettings {
    let s = &r.settings;
    FrfCommandSettings {
        input: p.input.clone(),
        output: p.outputs.clone(),
        estimator: s.estimator,
        excitation: s.excitation,
        window: s.window.clone(),
        hits: HITS_AUTO,
        frame_len: s.frame_len,
        frame_s: s.frame_len as f64 / r.sample_rate_hz,
        nfft: s.nfft,
        noverlap: s.noverlap,
        nperseg: (s.excitation == Excitation::Random).then_some(s.frame_len),
        detrend: s.detrend.clone(),
        pretrigger: s.pretrigger,
        pretrigger_s: s.pretrigger as f64 / r.sample_rate_hz,
        trigger_level_sigmas: s.trigger_level_sigmas,
        force_window_s: s.force_window_s,
        exponential_end_value: s.exponential.map(|e| e.end_value),
        exponential_tau_s: s.exponential.map(|e| e.tau_s),
        precision: cfg.precision,
        force_range: cfg.force_range,
        response_range: cfg.response_range,
        modes_hz: cfg.modes_hz.clone(),
        sample_rate_hz: r.sample_rate_hz,
        df_hz: r.df_hz(),
        form: p.form.map_or("measured", |f| f.name()),
    }
}

impl FrfOutput {
    /// The `--plot` SVG: |H| (log), phase, and coherence beneath.
    pub fn plot_svg(&self) -> Result<String, crate::plot::PlotError> {
        crate::plot::frf::render_frf(&self.result, &[], 900, 900)
    }

    /// Whether a quality check failed: a hit was rejected, or an accepted one carries a
    /// caution (its response had not decayed).
    pub fn quality_failed(&self) -> bool {
        self.result
            .hits
            .iter()
            .any(|h| !h.accepted || h.reason != crate::frf::codes::HIT_OK)
    }

    /// Each output's largest |H| (primary estimator) above 0 Hz and within the band every
    /// accepted hit excited: above it |H| is mostly noise.
    pub fn peaks(&self) -> Vec<OutputPeak> {
        let r = &self.result;
        let band = r.excited_band_hz();
        r.outputs
            .iter()
            .map(|o| {
                let h = o.h(r.settings.estimator);
                let peak = (1..h.len())
                    .filter(|&i| h[i].norm().is_finite() && r.frequency_hz[i] <= band)
                    .max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm()));
                match peak {
                    Some(i) => OutputPeak {
                        frequency_hz: r.frequency_hz[i],
                        magnitude: h[i].norm(),
                        coherence: r
                            .coherence_informative()
                            .then(|| o.coherence.get(i).copied().unwrap_or(f64::NAN)),
                    },
                    None => OutputPeak {
                        frequency_hz: f64::NAN,
                        magnitude: f64::NAN,
                        coherence: r.coherence_informative().then_some(f64::NAN),
                    },
                }
            })
            .collect()
    }

    fn inputs(&self) -> Inputs {
        match self.inputs.as_slice() {
            [one] => Inputs::One(one.clone()),
            many => Inputs::Many(many.to_vec()),
        }
    }

    /// The JSON Schema of the `frf` document (what [`FrfOutput::write_json`] writes).
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, FrfCommandSettings, frf::FrfJson<'static>>>()
    }

    /// Writes the `frf` JSON document (pretty-printed, with a final newline). The arrays hold
    /// millions of numbers, so they are streamed from the result (no `Value` tree).
    pub fn write_json(&self, mut out: impl std::io::Write) -> std::io::Result<()> {
        let inputs = self.inputs();
        let body = self.result.json_fields();
        let doc = Envelope::new("frf", &inputs, &self.settings, &self.warnings, &body);
        serde_json::to_writer_pretty(&mut out, &doc)?;
        writeln!(out)
    }

    /// The `frf` JSON document as a value (see [`FrfOutput::write_json`] for large results).
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let inputs = self.inputs();
        let body = self.result.json_fields();
        Envelope::new("frf", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}

impl FrfOutput {
    /// The `--out` file: UFF 58 when `path` ends in `.uff`/`.unv`, the FRF CSV (readable by
    /// `modes`) otherwise.
    pub fn file_bytes(&self, path: &std::path::Path) -> Result<Vec<u8>, CommandError> {
        if crate::io::uff::is_uff_path(path) {
            self.to_uff()
        } else {
            Ok(self.result.to_csv().into_bytes())
        }
    }

    /// The FRFs as UFF 58 datasets (the primary estimator's), the bytes of a `.uff` file.
    pub fn to_uff(&self) -> Result<Vec<u8>, CommandError> {
        let r = &self.result;
        let mut bytes = Vec::new();
        let opts = crate::io::uff::write::WriteOptions::default();
        crate::io::uff::write::write_frf(r, r.settings.estimator, None, &opts, &mut bytes)
            .map_err(CommandError::Io)?;
        Ok(bytes)
    }
}
