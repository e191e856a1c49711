//! Readers (and writers) for recordings: CSV and WAV, whole-file and streaming.
//!
//! The contract other modules rely on (owned by the io work; keep these signatures):
//! - [`open`] returns a [`FrameSource`] that yields blocks of frames in memory independent of
//!   the file length; [`read`] builds a whole [`Recording`] on top of it.
//! - [`ReadOptions`] carries the user's `--format`, `--fs`, `--scale`, `--names`, `--units`.

use std::path::Path;

use thiserror::Error;

use crate::{Recording, Source, Warning};

/// File formats modalkit reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Wav,
}

/// What the user said about how to read a file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// Force a format instead of choosing by extension.
    pub format: Option<Format>,
    /// Sample rate in Hz for files without one (or to override the file's).
    pub fs: Option<f64>,
    /// Per-channel scale factors (engineering units per full scale for WAV).
    pub scale: Option<Vec<f64>>,
    /// Channel names (WAV).
    pub names: Option<Vec<String>>,
    /// Channel units (WAV).
    pub units: Option<Vec<String>>,
}

/// Name and unit of one channel of a stream.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    pub name: String,
    pub unit: String,
}

/// What is known about a stream before its samples are read.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamInfo {
    pub format: Format,
    pub sample_rate_hz: f64,
    pub channels: Vec<ChannelInfo>,
    /// Frames the header promises (WAV) or `None` where only reading tells (CSV).
    pub frames_hint: Option<u64>,
    pub source: Source,
    pub metadata: Vec<(String, String)>,
}

/// Errors from reading or writing recordings.
#[derive(Debug, Error)]
pub enum IoError {
    #[error("not implemented yet: {0}")]
    NotImplemented(&'static str),
}

/// A source of frames, read block by block.
pub trait FrameSource {
    /// Sample rate, channels and provenance.
    fn info(&self) -> &StreamInfo;
    /// Reads up to `max_frames` frames, one `Vec` per channel (cleared first); returns the
    /// number of frames read, 0 at the end of the data.
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError>;
    /// Warnings found so far (non-uniform time, truncated data, ...); complete after the end.
    fn warnings(&self) -> Vec<Warning>;
}

/// Opens a file for streaming.
pub fn open(_path: &Path, _opts: &ReadOptions) -> Result<Box<dyn FrameSource>, IoError> {
    Err(IoError::NotImplemented("io::open"))
}

/// Reads a whole file into a [`Recording`], with the warnings found while reading.
pub fn read(_path: &Path, _opts: &ReadOptions) -> Result<(Recording, Vec<Warning>), IoError> {
    Err(IoError::NotImplemented("io::read"))
}
