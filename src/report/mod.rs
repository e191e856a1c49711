//! The whole-pipeline report: a JSON model rendered as HTML and Markdown.
//!
//! [`build`] takes the recordings of one test (already read, with the provenance of each
//! file), decides which analyses fit them (each choice a [`Decision`]), runs the library's analyses and returns
//! a [`Report`] (the data, serialized as `report.json`, with the same field names as the
//! individual commands' JSON) together with the plots as SVG text and a CSV per FRF.
//! [`render_html`] and [`render_markdown`] turn it into `report.html` (one self-contained
//! file) and `report.md`. Everything that came from a user or a file is escaped on the way
//! into HTML or Markdown ([`escape_html`], [`escape_markdown_cell`]).
//! [`render_campaign_html`] and [`render_campaign_markdown`] do the same for a campaign.
//!
//! A section whose analysis did not apply, or is not part of this build, says so with a
//! reason (`"section_status": "not_applicable"` / `"not_available"`; `"done"` when it ran;
//! not `status`, which the checks use for their own result) instead of carrying numbers.

use serde::Serialize;

use crate::{Recording, Warning};

mod analyses;
mod campaign;
mod choose;
pub mod codes;
mod escape;
mod excerpt;
mod html;
mod impact;
mod lscf;
mod markdown;
mod oma;
mod plots;
mod sections;
mod stream;

pub use analyses::{
    AUTOCORR_MAX_LAG_S, AUTOCORR_RECORD_FRACTION, BLOCK_FRAMES, PSD_MIN_NPERSEG,
    SPECTROGRAM_MAX_NPERSEG, SPECTROGRAM_MAX_ROWS, SPECTROGRAM_TARGET_SEGMENTS, default_nperseg,
    spectrogram_nperseg,
};
pub use campaign::{
    render_html as render_campaign_html, render_markdown as render_campaign_markdown,
};
pub use choose::{Decision, Role};
pub use escape::{html as escape_html, markdown_cell as escape_markdown_cell};
pub use html::render as render_html;
pub use markdown::render as render_markdown;
pub use oma::fdd_nperseg;
pub use sections::*;
pub use stream::{EXCERPT_MAX_SAMPLES, EXCERPT_S, Loaded, StreamSource, excerpt_frames, load};

pub use crate::commands::SCHEMA_VERSION;

/// One analysis section: its result, or why there is none.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
#[serde(tag = "section_status", rename_all = "snake_case")]
#[schemars(rename = "Section_for_{T}")]
pub enum Section<T> {
    /// The analysis ran; its fields follow.
    Done(T),
    /// The analysis does not fit this data (e.g. no force channel, so no FRF).
    NotApplicable {
        /// Why, in terms of the data.
        reason: String,
    },
    /// The analysis is not part of this build of modalkit.
    NotAvailable {
        /// Which feature is missing.
        reason: String,
    },
    /// The analysis was tried and failed; the report still shows everything else.
    Failed {
        /// The analysis' error.
        reason: String,
    },
}

impl<T> Section<T> {
    /// The result, when the analysis ran.
    pub fn done(&self) -> Option<&T> {
        match self {
            Section::Done(t) => Some(t),
            _ => None,
        }
    }
    /// The reason there is no result, when there is none.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Section::Done(_) => None,
            Section::NotApplicable { reason }
            | Section::NotAvailable { reason }
            | Section::Failed { reason } => Some(reason),
        }
    }
    /// `done`, `not_applicable`, `not_available` or `failed`, as in the JSON.
    pub fn status(&self) -> &'static str {
        match self {
            Section::Done(_) => "done",
            Section::NotApplicable { .. } => "not_applicable",
            Section::NotAvailable { .. } => "not_available",
            Section::Failed { .. } => "failed",
        }
    }
}

pub use crate::commands::InputFile;

/// One recording handed to [`build`]: the data, where it came from and what reading it found.
#[derive(Debug, Clone)]
pub struct Input {
    /// Path (as the report shows it) and sha256.
    pub file: InputFile,
    /// The samples (a first excerpt when `stream` is set).
    pub recording: Recording,
    /// Warnings from reading the file (non-uniform time, truncated WAV, ...).
    pub read_warnings: Vec<Warning>,
    /// The readers' one-pass summary of the file (statistics, clipping at digital full
    /// scale); `None`: computed from the samples in memory.
    pub summary: Option<crate::io::Summary>,
    /// `Some`: `recording` is only the first excerpt of the file; statistics, checks, PSDs,
    /// spectrogram and time plot come from one streaming pass over it ([`load`]).
    pub stream: Option<stream::StreamSource>,
}

/// Everything the user can set for a report; defaults are chosen from the data where `None`.
/// Serialized into `settings` together with the values actually used in each section. With the
/// `cli` feature these are the flags of `modalkit report`; their docs are its `--help`.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct Settings {
    /// Force (input) channel for the FRF step: name or 1-based number. Default: recognized by
    /// unit, name or shape.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C"))]
    pub input: Option<String>,
    /// Response channels for the FRF step, comma-separated. Default: all other channels.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "C,...", value_delimiter = ',')
    )]
    pub output: Option<Vec<String>>,
    /// Welch segment length in samples for the PSDs [default: chosen from the record length].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nperseg: Option<usize>,
    /// Welch overlap in samples [default: nperseg/2].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub noverlap: Option<usize>,
    /// FFT length [default: nperseg].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nfft: Option<usize>,
    /// Window for PSDs and the spectrogram: hann, hamming, blackman, blackmanharris, flattop,
    /// tukey:ALPHA, rect.
    #[cfg_attr(feature = "cli", arg(long, value_name = "NAME",
        default_value_t = Settings::default().window))]
    pub window: String,
    /// Maximum autocorrelation lag in seconds [default: chosen from the record].
    #[cfg_attr(feature = "cli", arg(long = "max-lag", value_name = "S"))]
    pub max_lag_s: Option<f64>,
    /// Band-pass LO:HI (Hz) around one mode before the damping analysis.
    #[cfg_attr(feature = "cli", arg(long = "band", value_name = "LO:HI",
        value_parser = crate::commands::flags::parse_range::<f64>))]
    pub damping_band_hz: Option<(f64, f64)>,
    /// Lowest frequency for peak picking, Hz.
    #[cfg_attr(feature = "cli", arg(long = "fmin", value_name = "HZ"))]
    pub fmin_hz: Option<f64>,
    /// Highest frequency for peak picking, Hz.
    #[cfg_attr(feature = "cli", arg(long = "fmax", value_name = "HZ"))]
    pub fmax_hz: Option<f64>,
    /// Maximum number of modes to report.
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub max_modes: Option<usize>,
}

/// The defaults: every choice left to the data, Hann window.
impl Default for Settings {
    fn default() -> Self {
        Settings {
            input: None,
            output: None,
            nperseg: None,
            noverlap: None,
            nfft: None,
            window: "hann".to_string(),
            max_lag_s: None,
            damping_band_hz: None,
            fmin_hz: None,
            fmax_hz: None,
            max_modes: None,
        }
    }
}

impl Settings {
    /// The defaults ([`Settings::default`]): every choice left to the data, Hann window.
    pub fn new() -> Self {
        Settings::default()
    }
}

/// `report.json`: the whole report as data.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct Report {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `report`.
    pub command: String,
    /// [`crate::VERSION`].
    pub modalkit_version: String,
    /// Path and sha256 of each input (sha256 empty for a recording given in memory).
    pub input: Vec<InputFile>,
    /// The settings as given; the values each section used are in its own `settings`.
    pub settings: Settings,
    /// Every warning of every step, each code prefixed by nothing: the message names the file
    /// and channel.
    pub warnings: Vec<Warning>,
    /// Things worth knowing that are not a problem for these results, e.g. a hammer
    /// bandwidth that every picked mode lies well inside.
    pub notes: Vec<Warning>,
    /// What the report chose to run on which data, why, and how to change it.
    pub plan: Vec<Decision>,
    /// One entry per input, in order.
    pub recordings: Vec<RecordingReport>,
    /// The FRF of the hammer test (the `frf` command's fields).
    pub frf: Section<FrfSection>,
    /// The peak-picked modes (the `modes` command's fields).
    pub modes: Section<ModesSection>,
    /// The multi-mode fit (LSCF, stabilization, LSFD) on the same FRFs, with `comparison`:
    /// each fitted mode beside the peak-picked one and a sentence on each disagreement.
    pub lscf: Section<LscfSection>,
}

impl Report {
    /// Rewrites every text of the report that may name a setting (`` `nperseg` ``): the
    /// warnings and notes, the plan's reasons and changes, and the warnings and findings inside
    /// the sections. A front end passes its own naming (the CLI shows `--nperseg`).
    pub fn rewrite_texts(&mut self, f: &mut dyn FnMut(&str) -> String) {
        let warnings = |ws: &mut [Warning], f: &mut dyn FnMut(&str) -> String| {
            for w in ws {
                w.message = f(&w.message);
            }
        };
        warnings(&mut self.warnings, f);
        warnings(&mut self.notes, f);
        for d in &mut self.plan {
            d.reason = f(&d.reason);
            d.change = f(&d.change);
        }
        for rec in &mut self.recordings {
            if let Section::Done(c) = &mut rec.check {
                for finding in &mut c.findings {
                    finding.message = f(&finding.message);
                    finding.hint = f(&finding.hint);
                }
            }
            if let Section::Done(p) = &mut rec.psd {
                warnings(&mut p.warnings, f);
            }
            if let Section::Done(s) = &mut rec.spectrogram {
                warnings(&mut s.warnings, f);
            }
            if let Section::Done(d) = &mut rec.damping {
                warnings(&mut d.analysis.warnings, f);
                if let Some(h) = &mut d.analysis.half_power {
                    warnings(&mut h.warnings, f);
                }
            }
        }
        if let Section::Done(r) = &mut self.frf {
            warnings(&mut r.result.warnings, f);
        }
        if let Section::Done(m) = &mut self.modes {
            warnings(&mut m.warnings, f);
            let picked = m.modes.iter_mut().map(|p| &mut p.mode);
            for mode in picked.chain(m.gated.iter_mut()) {
                warnings(&mut mode.warnings, f);
                if let Some(h) = &mut mode.half_power {
                    warnings(&mut h.warnings, f);
                }
            }
        }
    }
}

/// What the report found about one recording: the `info` fields, then each analysis.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct RecordingReport {
    /// The input's path as given (or its name, in memory).
    pub path: String,
    /// The file format (`csv`, `wav`, `uff`, `lvm`).
    pub format: String,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per channel in the whole record.
    pub samples: usize,
    /// Length of the whole record, s.
    pub duration_s: f64,
    /// `# key: value` metadata of the file.
    pub metadata: Vec<(String, String)>,
    /// The role the report gave each channel (force, response, ...), by channel name.
    pub roles: Vec<(String, Role)>,
    /// Analysed in one streaming pass over the file, in bounded memory (a long record
    /// without a force channel); the autocorrelation then uses a first excerpt.
    pub streamed: bool,
    /// Per-channel statistics (the `info` command's fields).
    pub channels: Section<ChannelsSection>,
    /// The sampling checks (the `check` command's fields).
    pub check: Section<CheckSection>,
    /// Welch PSD of every channel (the `psd` command's fields).
    pub psd: Section<PsdSection>,
    /// Spectrogram of one channel (the `spectrogram` command's fields).
    pub spectrogram: Section<SpectrogramSection>,
    /// Autocorrelation (the `autocorr` command's fields).
    pub autocorr: Section<AutocorrSection>,
    /// Free-decay damping (single ringing channel only).
    pub damping: Section<DampingSection>,
    /// Operational modal analysis (long records without a force channel, streamed): FDD/EFDD
    /// and SSI-cov, `modes` being those the two agree on.
    pub oma: Section<OmaSection>,
}

/// One plot: its file name in the report folder, a caption and the SVG text.
#[derive(Debug, Clone)]
pub struct Plot {
    /// File name such as `psd_1.svg` (no folders).
    pub file_name: String,
    /// Which section it belongs to: `recording:N:psd`, `frf`, `damping`, ...
    pub section: String,
    /// One sentence shown under the plot.
    pub caption: String,
    /// The drawing, SVG text.
    pub svg: String,
}

/// An extra data file for the report folder, e.g. the CSV of an FRF.
#[derive(Debug, Clone)]
pub struct DataFile {
    /// File name such as `frf_1.csv` (no folders).
    pub file_name: String,
    /// One sentence saying what it holds.
    pub caption: String,
    /// The file's text.
    pub contents: String,
}

/// What [`build`] returns: the report and the files that go beside it.
#[derive(Debug, Clone)]
pub struct Built {
    /// The document.
    pub report: Report,
    /// The plots, SVG text.
    pub plots: Vec<Plot>,
    /// The tables.
    pub data_files: Vec<DataFile>,
}

/// Errors that stop a report altogether (a single analysis failing only marks its section).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// No recordings were given.
    #[error("no recordings to report on")]
    NoInput,
    /// A channel named by the user does not exist in any recording.
    #[error("{0}")]
    Channel(#[from] crate::RecordingError),
    /// More channels than a report plots and tabulates.
    #[error(
        "'{path}' has {count} channels; a report plots and tabulates at most {MAX_REPORT_CHANNELS} channels per recording"
    )]
    TooManyChannels {
        /// The input's path.
        path: String,
        /// Its channel count.
        count: usize,
    },
}

/// Channels of one recording a report analyses: each gets statistics, checks, a PSD and plots,
/// so the report's size and memory grow with the count (300,000 channels once gave an 11 GB
/// folder). Wider files are refused with a hint, not cut silently.
pub const MAX_REPORT_CHANNELS: usize = 64;

/// Runs the pipeline on the recordings of one test and returns the report, its plots and its
/// data files. `progress` is called with a short description before each step.
///
/// ```
/// use modalkit::report::{build, Input, InputFile, Settings};
/// use modalkit::{Channel, Recording, Source};
/// let samples: Vec<f64> = (0..2000).map(|n| (0.05 * n as f64).sin()).collect();
/// let rec = Recording::new(100.0, vec![Channel::new("acc", "g", samples)], Source::default())
///     .unwrap();
/// let input = Input {
///     file: InputFile { path: "x.csv".into(), sha256: "00".into() },
///     recording: rec,
///     read_warnings: vec![],
///     summary: None,
///     stream: None,
/// };
/// let built = build(&[input], &Settings::new(), &mut |_| {}).unwrap();
/// assert_eq!(built.report.recordings[0].samples, 2000);
/// assert_eq!(built.report.frf.status(), "not_applicable");
/// ```
pub fn build(
    inputs: &[Input],
    settings: &Settings,
    progress: &mut dyn FnMut(&str),
) -> Result<Built, ReportError> {
    if inputs.is_empty() {
        return Err(ReportError::NoInput);
    }
    if let Some(wide) = inputs
        .iter()
        .find(|i| i.recording.channels.len() > MAX_REPORT_CHANNELS)
    {
        return Err(ReportError::TooManyChannels {
            path: wide.file.path.clone(),
            count: wide.recording.channels.len(),
        });
    }
    let plan = choose::plan(inputs, settings)?;
    let mut warnings: Vec<Warning> = Vec::new();
    let mut notes: Vec<Warning> = Vec::new();
    let mut plots = Vec::new();
    let data_files = Vec::new();
    let mut recordings = Vec::new();
    for (index, input) in inputs.iter().enumerate() {
        progress(&format!("analysing {}", input.file.path));
        let rec = &input.recording;
        let roles = plan.roles_of(index);
        let spectrogram_channel = analyses::spectrogram_channel(&roles);
        let mut part = match &input.stream {
            None => in_memory(index, input, spectrogram_channel, settings),
            Some(spec) => {
                progress("one streaming pass: statistics, checks, PSDs, spectrogram");
                streamed(index, input, spec, spectrogram_channel, settings)
            }
        };
        plots.append(&mut part.plots);
        warnings.extend(
            part.oma_warnings
                .drain(..)
                .map(|w| Warning::new(w.code, format!("{}: {}", input.file.path, w.message))),
        );
        let checked = match part.check.take() {
            Some(report) => report.map(|r| analyses::check_fields(&r, &part.read_warnings)),
            None => analyses::check(rec, &part.read_warnings, roles.contains(&Role::Decay)),
        };
        let check =
            match checked {
                Ok((value, w)) => {
                    warnings.extend(w.into_iter().map(|w| {
                        Warning::new(w.code, format!("{}: {}", input.file.path, w.message))
                    }));
                    Section::Done(value)
                }
                Err(reason) => {
                    warnings.extend(part.read_warnings.iter().map(|w| {
                        Warning::new(
                            w.code.clone(),
                            format!("{}: {}", input.file.path, w.message),
                        )
                    }));
                    Section::Failed { reason }
                }
            };
        let autocorr = match analyses::autocorr(index, rec, settings) {
            Ok((mut value, plot)) => {
                if input.stream.is_some() {
                    value.excerpt = Some(stream::excerpt_note(rec, part.duration_s));
                }
                plots.extend(plot.map(|mut p| {
                    if input.stream.is_some() {
                        p.caption = format!(
                            "{} (first {:.1} s of the {:.1} s record)",
                            p.caption,
                            rec.duration_s(),
                            part.duration_s
                        );
                    }
                    p
                }));
                Section::Done(value)
            }
            Err(reason) => Section::Failed { reason },
        };
        let damping = if let Some(d) = plan.decays.iter().find(|d| d.recording == index) {
            progress("damping from the free decay");
            let (section, plot) = analyses::damping(index, rec, d.channel, settings);
            plots.extend(plot);
            section
        } else {
            Section::NotApplicable {
                reason: "not a single ringing channel".to_string(),
            }
        };
        recordings.push(RecordingReport {
            path: input.file.path.clone(),
            format: rec.source.format.clone(),
            sample_rate_hz: rec.sample_rate_hz,
            samples: part.samples,
            duration_s: part.duration_s,
            metadata: rec.metadata.clone(),
            roles: rec
                .channels
                .iter()
                .zip(roles.iter().copied())
                .map(|(c, r)| (c.name.clone(), r))
                .collect(),
            streamed: input.stream.is_some(),
            channels: part.channels,
            check,
            psd: part.psd,
            spectrogram: part.spectrogram,
            autocorr,
            damping,
            oma: part.oma,
        });
    }
    let mut data_files = data_files;
    let (frf, modes, lscf) = match &plan.force {
        Some(force) => {
            progress("FRF (hits, H1, coherence)");
            let step = impact::frf_step(inputs, force);
            warnings.extend(step.warnings);
            data_files.extend(step.data_files);
            match step.result {
                Some(r) => {
                    progress("modal peak picking");
                    let (modes, picked, w) = impact::modes_step(
                        &r,
                        force
                            .recordings
                            .first()
                            .and_then(|&i| inputs.get(i))
                            .map(|i| &i.recording),
                        settings,
                    );
                    warnings.extend(w);
                    if let Some(m) = &picked {
                        notes.extend(impact::place_hit_bandwidth(&r, m, &mut warnings));
                    }
                    plots.extend(impact::frf_plot(&r, picked.as_ref()));
                    progress("multi-mode fit (LSCF, stabilization, LSFD)");
                    let fit = lscf::lscf_step(&r, picked.as_ref(), settings);
                    warnings.extend(fit.warnings);
                    plots.extend(fit.plots);
                    (step.section, modes, fit.section)
                }
                None => (
                    step.section,
                    Section::NotApplicable {
                        reason: "the FRF step failed, so no modal parameters".to_string(),
                    },
                    Section::NotApplicable {
                        reason: "the FRF step failed, so no multi-mode fit".to_string(),
                    },
                ),
            }
        }
        None => (
            Section::NotApplicable {
                reason: "no force channel, so no FRF".to_string(),
            },
            Section::NotApplicable {
                reason: "no FRF, so no modal parameters".to_string(),
            },
            Section::NotApplicable {
                reason: "no FRF, so no multi-mode fit".to_string(),
            },
        ),
    };
    Ok(Built {
        report: Report {
            schema_version: SCHEMA_VERSION,
            command: "report".to_string(),
            modalkit_version: crate::VERSION.to_string(),
            input: inputs.iter().map(|i| i.file.clone()).collect(),
            settings: settings.clone(),
            warnings,
            notes,
            plan: plan.decisions,
            recordings,
            frf,
            modes,
            lscf,
        },
        plots,
        data_files,
    })
}

/// The sections of one recording that come from a pass over all of its samples.
struct Part {
    samples: usize,
    duration_s: f64,
    read_warnings: Vec<Warning>,
    /// The checks, when the pass made them (streamed); else they run on the recording.
    check: Option<Result<crate::sampling::CheckReport, String>>,
    channels: Section<ChannelsSection>,
    psd: Section<PsdSection>,
    spectrogram: Section<SpectrogramSection>,
    oma: Section<OmaSection>,
    /// Warnings of the OMA step (named by file in the report's list).
    oma_warnings: Vec<Warning>,
    plots: Vec<Plot>,
}

fn section_of<T>(r: Result<(T, Option<Plot>), String>, plots: &mut Vec<Plot>) -> Section<T> {
    match r {
        Ok((value, plot)) => {
            plots.extend(plot);
            Section::Done(value)
        }
        Err(reason) => Section::Failed { reason },
    }
}

/// Statistics, PSDs, spectrogram and time plot of a recording in memory.
fn in_memory(index: usize, input: &Input, spectrogram_channel: usize, settings: &Settings) -> Part {
    let rec = &input.recording;
    let mut plots: Vec<Plot> = plots::time_history(index, rec).into_iter().collect();
    let channels = match input
        .summary
        .clone()
        .map_or_else(|| analyses::summarize_recording(rec), Ok)
    {
        Ok(summary) => Section::Done(analyses::info_fields(&summary)),
        Err(reason) => Section::Failed { reason },
    };
    let psd = section_of(analyses::psd(index, rec, settings), &mut plots);
    let spectrogram = section_of(
        analyses::spectrogram(rec, spectrogram_channel, settings).map(|(value, spec)| {
            let label = rec
                .channels
                .get(spectrogram_channel)
                .map(crate::Channel::label)
                .unwrap_or_default();
            (value, plots::spectrogram(index, &spec, &label))
        }),
        &mut plots,
    );
    Part {
        samples: rec.len(),
        duration_s: rec.duration_s(),
        read_warnings: input.read_warnings.clone(),
        check: None,
        channels,
        psd,
        spectrogram,
        oma: Section::NotApplicable {
            reason: "operational modal analysis runs on long records without a force channel \
                     (streamed); this record is read whole"
                .to_string(),
        },
        oma_warnings: Vec::new(),
        plots,
    }
}

/// The same from one streaming pass over the file (`input.recording` is an excerpt).
fn streamed(
    index: usize,
    input: &Input,
    spec: &stream::StreamSource,
    spectrogram_channel: usize,
    settings: &Settings,
) -> Part {
    let rec = &input.recording;
    match stream::analyse(index, spec, rec, spectrogram_channel, settings) {
        Ok(s) => {
            let mut plots: Vec<Plot> = s.time_plot.into_iter().collect();
            let psd = section_of(s.psd, &mut plots);
            let spectrogram = section_of(s.spectrogram, &mut plots);
            plots.extend(s.oma_plots);
            let oma = match s.oma {
                Ok(v) => Section::Done(v),
                Err(reason) => Section::Failed { reason },
            };
            Part {
                oma,
                samples: usize::try_from(s.summary.samples).unwrap_or(usize::MAX),
                duration_s: s.summary.duration_s,
                read_warnings: s.summary.warnings.clone(),
                oma_warnings: s.oma_warnings,
                check: Some(s.check),
                channels: Section::Done(analyses::info_fields(&s.summary)),
                psd,
                spectrogram,
                plots,
            }
        }
        Err(reason) => {
            fn failed<T>(reason: &str) -> Section<T> {
                Section::Failed {
                    reason: format!("the streaming pass failed: {reason}"),
                }
            }
            Part {
                samples: rec.len(),
                duration_s: rec.duration_s(),
                read_warnings: input.read_warnings.clone(),
                check: Some(Err(format!("the streaming pass failed: {reason}"))),
                channels: failed(&reason),
                psd: failed(&reason),
                spectrogram: failed(&reason),
                oma: failed(&reason),
                oma_warnings: Vec::new(),
                plots: plots::time_history(index, rec).into_iter().collect(),
            }
        }
    }
}
