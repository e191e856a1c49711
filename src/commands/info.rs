//! `info`: what is in a recording (format, sample rate, length, per-channel statistics and
//! clipping), computed in one streaming pass.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Serialize;

use super::input::{self, InputFile, ReadSettings};
use super::{CommandError, Envelope, Inputs};
use crate::io::{self, CLIP_MIN_RUN, ReadOptions, Summary};

/// What to describe.
#[derive(Debug, Clone)]
pub struct InfoRequest {
    /// The recording.
    pub path: PathBuf,
    /// How to read it.
    pub read: ReadOptions,
    /// Channels to show: `all`, or names / 1-based numbers, comma-separated.
    pub channel: String,
    /// Take the file's sha256 (for the JSON document) in the same read.
    pub hash: bool,
}

/// `settings` of the `info` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct InfoSettings {
    /// The format read (`csv`, `wav`).
    pub format: &'static str,
    /// The read options given.
    #[serde(flatten)]
    pub read: ReadSettings,
    /// The channel selector.
    pub channel: String,
    /// Shortest run of equal samples at an extreme counted as clipping.
    pub clip_min_run: u64,
}

/// What `info` found.
#[derive(Debug, Clone)]
pub struct InfoOutput {
    /// Path and sha256 (when hashed).
    pub input: Option<InputFile>,
    /// The settings used.
    pub settings: InfoSettings,
    /// The one-pass summary, restricted to the selected channels; its `warnings` are the
    /// reader's.
    pub summary: Summary,
    /// A UFF file's datasets, in file order (`None` for other formats).
    pub datasets: Option<Vec<crate::io::uff::Dataset>>,
}

/// Describes a recording in one pass over the file.
///
/// ```
/// use modalkit::commands::info::{InfoRequest, run};
/// let out = run(&InfoRequest {
///     path: "data/decay_sdof.csv".into(),
///     read: Default::default(),
///     channel: "all".into(),
///     hash: false,
/// }).unwrap();
/// assert!(out.summary.sample_rate_hz > 0.0);
/// ```
pub fn run(req: &InfoRequest) -> Result<InfoOutput, CommandError> {
    let uff = uff_file(req)?;
    if let Some(file) = uff.as_ref().filter(|f| !has_time_data(f)) {
        // Geometry, FRFs or modes only: the datasets, no samples.
        return Ok(InfoOutput {
            input: if req.hash {
                Some(input::describe(&req.path)?)
            } else {
                None
            },
            settings: InfoSettings {
                format: io::Format::Uff.name(),
                read: ReadSettings::from(&req.read),
                channel: req.channel.clone(),
                clip_min_run: CLIP_MIN_RUN,
            },
            summary: Summary {
                format: io::Format::Uff,
                sample_rate_hz: f64::NAN,
                samples: 0,
                duration_s: f64::NAN,
                channels: Vec::new(),
                source: crate::Source {
                    path: Some(req.path.clone()),
                    format: "uff".into(),
                    description: "UFF without time responses".into(),
                },
                metadata: Vec::new(),
                warnings: file.warnings.clone(),
            },
            datasets: Some(file.datasets.clone()),
        });
    }
    let (mut src, hashed) = input::open(&req.path, &req.read, req.hash)?;
    let chosen = input::select(
        src.info()
            .channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        &req.channel,
        &req.path,
    )?;
    let mut summary = io::summarize(src.as_mut())?;
    summary.channels = chosen
        .iter()
        .filter_map(|&i| summary.channels.get(i).cloned())
        .collect();
    for c in &summary.channels {
        let values = [c.min, c.max, c.mean, c.rms, c.std, c.peak];
        summary.warnings.extend(crate::warning::non_finite(
            &format!("channel '{}': min, max, mean, rms, std or peak", c.name),
            values.into_iter().chain(c.crest_factor),
        ));
    }
    Ok(InfoOutput {
        input: hashed.finish_if(req.hash)?,
        settings: InfoSettings {
            format: summary.format.name(),
            read: ReadSettings::from(&req.read),
            channel: req.channel.clone(),
            clip_min_run: CLIP_MIN_RUN,
        },
        summary,
        datasets: uff.map(|f| f.datasets),
    })
}

/// The datasets of a UFF input (chosen as the reader chooses); `None` for other formats.
fn uff_file(req: &InfoRequest) -> Result<Option<crate::io::uff::UffFile>, CommandError> {
    let lower = req.path.display().to_string().to_ascii_lowercase();
    let is_uff = match req.read.format {
        Some(f) => f == io::Format::Uff,
        None => [".uff", ".unv", ".uf"].iter().any(|e| lower.ends_with(e)),
    };
    if !is_uff {
        return Ok(None);
    }
    let name = req.path.display().to_string();
    let bytes = std::fs::read(&req.path).map_err(|source| io::IoError::Io {
        path: name.clone(),
        source,
    })?;
    Ok(Some(crate::io::uff::parse(&bytes, &name, &req.read.uff)?))
}

fn has_time_data(f: &crate::io::uff::UffFile) -> bool {
    f.functions()
        .any(|(f, _)| f.function_type == 1 || (f.function_type == 0 && f.abscissa.data_type == 17))
}

/// The command's own fields: the summary, and a UFF file's datasets.
#[derive(Serialize, JsonSchema)]
struct Body<'a> {
    #[serde(flatten)]
    summary: crate::io::SummaryView<'a>,
    /// A UFF file's datasets, in file order (absent for other formats).
    #[serde(skip_serializing_if = "Option::is_none")]
    datasets: Option<Vec<DatasetView>>,
}

/// One dataset of a UFF file, as `info` lists it.
#[derive(Serialize, JsonSchema)]
struct DatasetView {
    /// Dataset number (58 for 58 and 58b).
    number: u32,
    /// What it holds: `time response`, `FRF`, `header`, `nodes`, `mode shape`, ...
    #[serde(rename = "type")]
    kind: &'static str,
    /// A short name for listings.
    name: String,
    /// Line of its opening `-1`.
    line: u64,
    /// Whether it is the binary variant (58b).
    binary: bool,
}

impl InfoOutput {
    /// The JSON Schema of the `info` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, InfoSettings, Body<'static>>>()
    }

    /// The `info` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        let body = Body {
            summary: self.summary.json_view(),
            datasets: self.datasets.as_ref().map(|ds| {
                ds.iter()
                    .map(|d| DatasetView {
                        number: d.number,
                        kind: d.kind(),
                        name: d.name(),
                        line: d.line,
                        binary: d.binary,
                    })
                    .collect()
            }),
        };
        Envelope::new(
            "info",
            &inputs,
            &self.settings,
            &self.summary.warnings,
            &body,
        )
        .to_value()
    }
}
