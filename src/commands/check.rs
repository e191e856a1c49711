//! `check`: sampling, aliasing and signal-quality checks of a recording, streamed in memory
//! independent of the file's length.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Serialize;

use super::input::{self, InputFile};
use super::{CommandError, Envelope, Inputs};
use crate::io::{self, ReadOptions};
use crate::sampling::{ChannelMeasures, CheckSpectrum};
use crate::sampling::{CheckConfig, CheckReport, CheckStream};
use crate::{Recording, Warning};

/// What to check.
#[derive(Debug, Clone)]
pub struct CheckRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// The settings.
    pub params: CheckParams,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
}

/// `settings` of the `check` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct CheckSettings {
    /// The format read.
    pub format: String,
    /// Sample rate override, Hz.
    pub fs: Option<f64>,
    /// The channel selector.
    pub channel: String,
    /// Highest frequency of interest, Hz.
    pub max_freq_hz: Option<f64>,
    /// Sensor range.
    pub sensor_range: Option<f64>,
    /// Time-domain work.
    pub time_domain: bool,
    /// Strict mode.
    pub strict: bool,
    /// The check spectrum's settings (`None` when the record is too short for it).
    pub spectrum: Option<CheckSpectrum>,
    /// The thresholds, as the checks used them.
    pub thresholds: crate::sampling::thresholds::Thresholds,
}

/// What the checks found.
#[derive(Debug, Clone)]
pub struct CheckOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: CheckSettings,
    /// Status, findings and per-channel measures.
    pub report: CheckReport,
    /// The reader's warnings (some are also findings).
    pub reader_warnings: Vec<Warning>,
    /// The reader's warnings plus every warning/error finding (the reader's own once).
    pub warnings: Vec<Warning>,
}

/// The command's own fields.
#[derive(Serialize, JsonSchema)]
struct Body<'a> {
    sample_rate_hz: f64,
    nyquist_hz: f64,
    status: &'a crate::sampling::Status,
    channels: &'a [String],
    findings: &'a [crate::sampling::Finding],
    measures: &'a [ChannelMeasures],
}

/// The settings of the checks, without the input. With the `cli` feature these are the flags
/// of `modalkit check`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct CheckParams {
    /// Highest frequency of interest (the analysis band) in Hz: checks fs against it.
    #[cfg_attr(feature = "cli", arg(long = "max-freq", value_name = "HZ"))]
    pub max_freq_hz: Option<f64>,
    /// Sensor or input range, +-VALUE in the channels' unit: samples near it count as clipped.
    #[cfg_attr(feature = "cli", arg(long, value_name = "VALUE"))]
    pub sensor_range: Option<f64>,
    /// Channels to check: names or 1-based numbers, comma-separated, or `all`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "C[,C...]",
        default_value_t = CheckParams::default().channel))]
    pub channel: String,
    /// The record is for time-domain work (log decrement, peak picking): fewer than 10 samples
    /// per cycle at `max_freq_hz` is a warning instead of info.
    #[cfg_attr(feature = "cli", arg(long))]
    pub time_domain: bool,
    /// The caller treats a warning or error status as a failure (recorded in `settings`; the
    /// program's exit code).
    #[cfg_attr(feature = "cli", arg(skip))]
    pub strict: bool,
}

impl Default for CheckParams {
    /// Every channel, no band or sensor range, frequency-domain work, not strict.
    fn default() -> Self {
        CheckParams {
            max_freq_hz: None,
            sensor_range: None,
            channel: "all".into(),
            time_domain: false,
            strict: false,
        }
    }
}

/// Runs the checks on a recording in memory (the same checks as [`run`]'s stream).
pub fn analyse(rec: &Recording, p: &CheckParams) -> Result<CheckOutput, CommandError> {
    check_limits(p.max_freq_hz, p.sensor_range)?;
    let path = rec.source.path.clone().unwrap_or_default();
    let channels = input::select(
        rec.channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        &p.channel,
        &path,
    )?;
    let cfg = CheckConfig {
        max_freq_hz: p.max_freq_hz,
        sensor_range: p.sensor_range,
        time_domain: p.time_domain,
        channels: Some(channels),
    };
    let report = crate::sampling::check_recording(rec, &cfg, &[])?;
    let warnings = crate::sampling::combined_warnings(&[], &report);
    Ok(CheckOutput {
        input: None,
        settings: CheckSettings {
            format: rec.source.format.clone(),
            fs: None,
            channel: p.channel.clone(),
            max_freq_hz: p.max_freq_hz,
            sensor_range: p.sensor_range,
            time_domain: p.time_domain,
            strict: p.strict,
            spectrum: report.settings.spectrum.clone(),
            thresholds: report.settings.thresholds.clone(),
        },
        report,
        reader_warnings: Vec::new(),
        warnings,
    })
}

fn check_limits(max_freq_hz: Option<f64>, sensor_range: Option<f64>) -> Result<(), CommandError> {
    if let Some(f) = max_freq_hz
        && !(f.is_finite() && f > 0.0)
    {
        return Err(CommandError::setting(
            "max_freq_hz",
            format!("must be a positive number of Hz, got {f}"),
            "give the highest frequency you want to analyse, e.g. `max_freq_hz` 500",
        ));
    }
    if let Some(r) = sensor_range
        && !(r.is_finite() && r > 0.0)
    {
        return Err(CommandError::setting(
            "sensor_range",
            format!("must be a positive number, got {r}"),
            "give the range in the channels' unit, e.g. `sensor_range` 50 for a +-50 g sensor",
        ));
    }
    Ok(())
}

/// Runs the checks in one streaming pass.
pub fn run(req: &CheckRequest) -> Result<CheckOutput, CommandError> {
    let p = &req.params;
    check_limits(p.max_freq_hz, p.sensor_range)?;
    let (mut src, hashed) = input::open(&req.path, &req.read, req.hash)?;
    let info = src.info().clone();
    let channels = input::select(
        info.channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        &p.channel,
        &req.path,
    )?;
    let cfg = CheckConfig {
        max_freq_hz: p.max_freq_hz,
        sensor_range: p.sensor_range,
        time_domain: p.time_domain,
        channels: Some(channels),
    };
    let mut checks = CheckStream::for_stream(&info, &cfg)?;
    let mut block = vec![Vec::new(); info.channels.len()];
    while src.read_block(&mut block, io::DEFAULT_BLOCK_FRAMES)? > 0 {
        checks.push(&block)?;
    }
    let reader_warnings = src.warnings();
    let report = checks.finish(&reader_warnings)?;
    let warnings = crate::sampling::combined_warnings(&reader_warnings, &report);
    Ok(CheckOutput {
        input: hashed.finish_if(req.hash)?,
        settings: CheckSettings {
            format: info.source.format.clone(),
            fs: req.read.fs,
            channel: p.channel.clone(),
            max_freq_hz: p.max_freq_hz,
            sensor_range: p.sensor_range,
            time_domain: p.time_domain,
            strict: p.strict,
            spectrum: report.settings.spectrum.clone(),
            thresholds: report.settings.thresholds.clone(),
        },
        report,
        reader_warnings,
        warnings,
    })
}

impl CheckOutput {
    /// The reader's warnings that are not also findings (the text report shows the findings
    /// and then these).
    pub fn unshown_reader_warnings(&self) -> Vec<Warning> {
        self.reader_warnings
            .iter()
            .filter(|w| {
                !crate::sampling::thresholds::NON_UNIFORM_READER_CODES.contains(&w.code.as_str())
            })
            .cloned()
            .collect()
    }

    /// The status counts as a failure under `strict` (a warning or an error).
    pub fn quality_failed(&self) -> bool {
        self.settings.strict && self.report.status != crate::sampling::Status::Ok
    }

    /// The JSON Schema of the `check` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, CheckSettings, Body<'static>>>()
    }

    /// The `check` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        let r = &self.report;
        let body = Body {
            sample_rate_hz: r.sample_rate_hz,
            nyquist_hz: r.nyquist_hz,
            status: &r.status,
            channels: &r.channels,
            findings: &r.findings,
            measures: &r.measures,
        };
        Envelope::new("check", &inputs, &self.settings, &self.warnings, &body).to_value()
    }
}
