//! `info`: what is in a recording (format, sample rate, length, per-channel statistics and
//! clipping), computed in one streaming pass.

use std::path::PathBuf;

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
#[derive(Debug, Clone, Serialize)]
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
    let (mut src, hashed) = input::open(&req.path, &req.read, req.hash)?;
    let chosen = input::select(
        src.info().channels.iter().map(|c| c.name.as_str()),
        &req.channel,
        &req.path,
    )?;
    let mut summary = io::summarize(src.as_mut())?;
    summary.channels = chosen
        .iter()
        .filter_map(|&i| summary.channels.get(i).cloned())
        .collect();
    Ok(InfoOutput {
        input: hashed.finish_if(req.hash)?,
        settings: InfoSettings {
            format: summary.format.name(),
            read: ReadSettings::from(&req.read),
            channel: req.channel.clone(),
            clip_min_run: CLIP_MIN_RUN,
        },
        summary,
    })
}

impl InfoOutput {
    /// The `info` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let inputs = Inputs::One(self.input.clone().unwrap_or_else(|| InputFile {
            path: String::new(),
            sha256: String::new(),
        }));
        let body = self.summary.to_json();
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
