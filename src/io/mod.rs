//! Readers (and writers) for recordings: CSV, WAV, UFF and LVM, whole-file and streaming.
//!
//! - [`open`] returns a [`FrameSource`] that yields blocks of frames in memory independent of
//!   the file length; [`read`] builds a whole [`Recording`] on top of it (one implementation).
//! - [`ReadOptions`] carries the user's `--format`, `--fs`, `--scale`, `--names`, `--units`.
//! - [`write_csv`], [`write_wav`], [`write_lvm`] and [`uff::write`] write a [`Recording`] back
//!   out.
//! - [`summarize`] computes per-channel statistics and clipping in one streaming pass.
//!
//! Conventions (see `docs/io.md`):
//! - CSV: first non-comment line is the header, cells `name[unit]`, `name [unit]` or
//!   `name (unit)`; `#` lines are comments, `# key: value` before the header are metadata; a
//!   first column `time`/`t` (seconds, or `[ms]`/`[us]`) gives the sample rate; delimiter `,` `;`
//!   or tab is detected; decimal comma is accepted with `;` or tab.
//! - WAV: PCM 8/16/24/32-bit integer (scaled so digital full scale is 1.0) and 32-bit float,
//!   any channel count, WAVE_FORMAT_EXTENSIBLE included. Channels are `ch1`, `ch2`, ... unless
//!   `--names` says otherwise.
//! - UFF ([`uff`]) and LVM ([`lvm`]) are read whole into memory (their datasets or segments must
//!   be seen before the channels are known) and then handed out block by block.
//!
//! ```
//! use modalkit::{Channel, Recording, Source};
//! use modalkit::io::{self, ReadOptions};
//! let rec = Recording::new(
//!     100.0,
//!     vec![Channel::new("force", "N", vec![0.0, 1.5, -2.0])],
//!     Source::default(),
//! )
//! .unwrap();
//! let mut bytes = Vec::new();
//! io::write_csv(&rec, &mut bytes).unwrap();
//! let (back, warnings) = io::read_bytes(bytes, "x.csv", &ReadOptions::default()).unwrap();
//! assert!(warnings.is_empty());
//! assert_eq!(back.sample_rate_hz, 100.0);
//! assert_eq!(back.channels[0].label(), "force [N]");
//! assert_eq!(back.channels[0].samples, vec![0.0, 1.5, -2.0]);
//! ```

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use thiserror::Error;

use crate::{Channel, Recording, RecordingError, Source, Warning};

pub mod codes;
mod csv;
pub mod lvm;
mod memory;
mod sniff;
mod summary;
pub mod uff;
mod wav;
mod write;

pub use summary::{
    CLIP_MIN_RUN, ChannelSummary, Clipping, NEAR_FULL_SCALE, Summary, SummaryView, near_full_scale,
    summarize,
};
pub use write::{WavEncoding, WavWriteReport, write_csv, write_lvm, write_wav, write_wav_to};

/// Bytes read from the file at a time (and the block the WAV reader decodes).
const IO_BUFFER_BYTES: usize = 1 << 16;

/// Samples (all channels) [`drain`] reserves from a header's length before reading.
const PREALLOC_SAMPLES: usize = 1 << 26;

/// Frames per block for streaming passes over a file (the summary, the report): big enough to
/// amortize calls, small enough to stay in cache.
pub const DEFAULT_BLOCK_FRAMES: usize = 8192;

/// The [`codes::FS_OVERRIDE`] warning: the `fs` setting replaces the `stated_hz` that the
/// file's `source` (its "WAV header", "time column", ...) gives. One text for every reader.
///
/// ```
/// let w = modalkit::io::fs_override(1000.0, 1024.0, "WAV header");
/// assert_eq!(w.code, modalkit::io::codes::FS_OVERRIDE);
/// assert_eq!(w.message, "`fs` 1000 Hz overrides the sample rate 1024 Hz given by the WAV header");
/// ```
pub fn fs_override(fs: f64, stated_hz: f64, source: &str) -> Warning {
    Warning::new(
        codes::FS_OVERRIDE,
        format!("`fs` {fs} Hz overrides the sample rate {stated_hz} Hz given by the {source}"),
    )
}

/// Frames per call when [`drain`] appends a stream to a record (the WAV reader caps a call at
/// 1 MiB of file data anyway; larger calls only amortize the per-call work).
const DRAIN_BLOCK_FRAMES: usize = 1 << 16;

/// File formats modalkit reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Comma (or otherwise) delimited text.
    Csv,
    /// RIFF WAVE audio.
    Wav,
    /// Universal File Format (58/58b time responses).
    Uff,
    /// LabVIEW Measurement file (`.lvm`).
    Lvm,
}

impl Format {
    /// `csv`, `wav`, `uff` or `lvm`, as in `Source::format` and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Wav => "wav",
            Format::Uff => "uff",
            Format::Lvm => "lvm",
        }
    }

    /// The format a [`Format::name`] stands for (any case), e.g. a `Source::format`.
    ///
    /// ```
    /// use modalkit::io::Format;
    /// assert_eq!(Format::from_name("LVM"), Some(Format::Lvm));
    /// assert_eq!(Format::from_name("xlsx"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Format> {
        [Format::Csv, Format::Wav, Format::Uff, Format::Lvm]
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(name))
    }
}

/// Its [`name`](Format::name).
impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// [`Format::from_name`], with a message naming the formats.
///
/// ```
/// use modalkit::io::Format;
/// assert_eq!("wav".parse::<Format>(), Ok(Format::Wav));
/// assert!("xlsx".parse::<Format>().is_err());
/// ```
impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::from_name(s.trim()).ok_or_else(|| format!("'{s}' is not csv, wav, uff or lvm"))
    }
}

/// What the user said about how to read a file. With the `cli` feature these are the reader
/// flags of every file-reading command.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ReadOptions {
    /// Input format instead of choosing by extension.
    #[cfg_attr(feature = "cli", arg(long,
        value_parser = crate::commands::flags::one_of::<Format>(&["csv", "wav", "uff", "lvm"])))]
    pub format: Option<Format>,
    /// How UFF files are read.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub uff: uff::ParseOptions,
    /// Sample rate in Hz, for files without a time column (overrides the file's, with a warning
    /// when they disagree).
    #[cfg_attr(feature = "cli", arg(long, value_name = "HZ"))]
    pub fs: Option<f64>,
    /// Per-channel scale factors, comma-separated (WAV: engineering units per full scale; CSV:
    /// a plain multiplier).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "S1,S2,...", value_delimiter = ',')
    )]
    pub scale: Option<Vec<f64>>,
    /// Channel names, comma-separated (WAV; default ch1, ch2, ...; CSV: replace the header's).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "N1,N2,...", value_delimiter = ',')
    )]
    pub names: Option<Vec<String>>,
    /// Channel units, comma-separated (WAV; CSV: replace the file's).
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "U1,U2,...", value_delimiter = ',')
    )]
    pub units: Option<Vec<String>>,
}

/// Name and unit of one channel of a stream.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// Channel name.
    pub name: String,
    /// Engineering unit (empty where the file does not say).
    pub unit: String,
    /// The smallest and largest values the encoding can hold, in the channel's units after
    /// scaling (integer WAV only): samples there are at digital full scale.
    pub full_scale: Option<(f64, f64)>,
}

/// What is known about a stream before its samples are read.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamInfo {
    /// The format being read.
    pub format: Format,
    /// Sample rate, Hz (0 until known).
    pub sample_rate_hz: f64,
    /// Name and unit of each channel.
    pub channels: Vec<ChannelInfo>,
    /// Frames the header promises (WAV) or `None` where only reading tells (CSV).
    pub frames_hint: Option<u64>,
    /// Where the stream comes from.
    pub source: Source,
    /// `key: value` metadata from the file.
    pub metadata: Vec<(String, String)>,
}

/// Errors from reading or writing recordings. Every reading error names the file, and where
/// there is one, the line and column.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused to open or read the file.
    #[error("cannot read '{path}': {source}")]
    Io {
        /// Path of the file, as given.
        path: String,
        #[source]
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file has no bytes at all.
    #[error("cannot read '{path}': the file is empty")]
    Empty {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    /// The file as a whole is not what its format needs (not text, not RIFF, no data rows...).
    #[error("cannot read '{path}': {problem}")]
    Invalid {
        /// Path of the file, as given.
        path: String,
        /// What is wrong, in words.
        problem: String,
        /// What the user can do about it.
        hint: Option<String>,
    },
    /// A problem with one line of a text file.
    #[error("cannot read '{path}': line {line}: {problem}")]
    Line {
        /// Path of the file, as given.
        path: String,
        /// 1-based line number.
        line: u64,
        /// What is wrong, in words.
        problem: String,
        /// What the user can do about it.
        hint: Option<String>,
    },
    /// A problem with one cell of a CSV file (1-based line and column, with its header name).
    #[error("cannot read '{path}': line {line}, column {column} ('{name}'): {problem}")]
    Cell {
        /// Path of the file, as given.
        path: String,
        /// 1-based line number.
        line: u64,
        /// 1-based column number.
        column: usize,
        /// The column's header name.
        name: String,
        /// What is wrong, in words.
        problem: String,
    },
    /// A WAV encoding modalkit does not read.
    #[error(
        "cannot read '{path}': unsupported WAV encoding: {found}; modalkit reads PCM 8/16/24/32-bit integer and 32-bit IEEE float WAV"
    )]
    UnsupportedWav {
        #[doc = "Path of the file, as given."]
        path: String,
        #[doc = "The encoding the header declares."]
        found: String,
    },
    /// A WAV whose data stops before the first complete frame.
    #[error(
        "cannot read '{path}': the WAV data is truncated: the header promises {promised} frames but not one complete frame is in the file"
    )]
    Truncated {
        #[doc = "Path of the file, as given."]
        path: String,
        #[doc = "Frames the header promises."]
        promised: u64,
    },
    /// Nothing gives the sample rate.
    #[error(
        "cannot read '{path}': no sample rate: the file has no time column and no `# sample_rate:` line"
    )]
    NoSampleRate {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    /// A per-channel option has the wrong number of values.
    #[error("{option} has {given} values but '{path}' has {count} channels ({names})")]
    OptionCount {
        /// Path of the file, as given.
        path: String,
        /// The option, as the request names it.
        option: &'static str,
        /// Values given.
        given: usize,
        /// Channels in the file.
        count: usize,
        /// Their names, comma-separated.
        names: String,
    },
    /// An option value that cannot be right whatever the file holds.
    #[error("{0}")]
    BadOption(String),
    /// Writing failed.
    #[error("cannot write {what}: {problem}")]
    Write {
        #[doc = "What was being written."]
        what: String,
        #[doc = "What is wrong, in words."]
        problem: String,
    },
    /// The frames do not form a valid recording.
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

impl IoError {
    /// A suggestion for the user, where one helps.
    pub fn hint(&self) -> Option<String> {
        match self {
            IoError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                Some("check the path; the file does not exist".into())
            }
            IoError::Invalid { hint, .. } | IoError::Line { hint, .. } => hint.clone(),
            IoError::Cell { .. } => Some(
                "every cell below the header must be a finite number; remove or fix that row".into(),
            ),
            IoError::UnsupportedWav { .. } => Some(
                "convert the file, e.g. `sox in.wav -e floating-point -b 32 out.wav`, or export it as CSV"
                    .into(),
            ),
            IoError::NoSampleRate { .. } => Some(
                "pass the acquisition's sample rate with `fs` HZ, or add a time column".into(),
            ),
            IoError::OptionCount { option, .. } => {
                Some(format!("give {option} one value per channel, comma-separated"))
            }
            IoError::Empty { .. } => {
                Some("the acquisition may not have saved; check the export".into())
            }
            _ => None,
        }
    }
}

/// Highest sample rate a `--fs` override may give (1 TS/s, beyond any vibration
/// acquisition): spectra and times computed from larger rates overflow or underflow.
pub const MAX_SAMPLE_RATE_HZ: f64 = 1e12;
/// Largest scale factor (`--scale`): scaled samples of order 1 must still square and sum
/// without overflowing (1e150 squared is 1e300, below the double-precision maximum 1.8e308).
pub const MAX_SCALE: f64 = 1e150;

/// A source of frames, read block by block.
pub trait FrameSource {
    /// Sample rate, channels and provenance.
    fn info(&self) -> &StreamInfo;
    /// Reads up to `max_frames` frames, one `Vec` per channel (cleared first); returns the
    /// number of frames read, 0 at the end of the data (and only there: a call may return fewer
    /// than `max_frames` before the end).
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError>;
    /// [`read_block`](Self::read_block) that appends to `out` instead of clearing it first, so
    /// a whole-file read can decode straight into the record's vectors (the WAV reader does;
    /// the default reads a block and copies it).
    fn append_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        let mut block = vec![Vec::new(); out.len()];
        let got = self.read_block(&mut block, max_frames)?;
        for (all, part) in out.iter_mut().zip(&block) {
            all.extend_from_slice(part);
        }
        Ok(got)
    }
    /// Warnings found so far (non-uniform time, truncated data, ...); complete after the end.
    fn warnings(&self) -> Vec<Warning>;
    /// Significant bits of every stored sample where the encoding fixes them (integer WAV: the
    /// valid bits; float32 WAV: 24, the mantissa), `None` where it does not (text, doubles).
    /// Chooses the FFT precision of `--precision auto`.
    fn sample_bits(&self) -> Option<u32> {
        None
    }
    /// The record length in frames estimated cheaply where the header does not give it (CSV:
    /// the file size over the mean width of the rows read so far); `None` where it cannot be
    /// (a pipe, too few rows read). Good to a few percent on a uniform export, not exact.
    fn estimated_frames(&self) -> Option<u64> {
        None
    }
    /// Whether every sample [`read_block`](Self::read_block) gives is finite because the
    /// reader refuses NaN and infinity itself (after any scaling), so a consumer need not scan
    /// the samples again. `false` unless the reader guarantees it.
    fn finite(&self) -> bool {
        false
    }
}

/// Whether `path` is `-`, which names standard input (a pipe), as in most command-line tools.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Opens a file for streaming. The format comes from `opts.format`, else the extension
/// (`.csv`, `.txt`, `.tsv`, `.wav`, `.wave`, `.uff`, `.unv`, `.uf`, `.lvm`), else the first bytes
/// (a `.txt` or `.csv` that starts `LabVIEW Measurement` is LVM). The path `-` reads standard
/// input.
///
/// ```
/// use modalkit::io::{self, ReadOptions};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("x.csv");
/// std::fs::write(&path, "t,a[g]\n0,1\n0.5,2\n1,3\n").unwrap();
/// let mut src = io::open(&path, &ReadOptions::default()).unwrap();
/// assert_eq!(src.info().sample_rate_hz, 2.0);
/// let mut block = vec![Vec::new()];
/// assert_eq!(src.read_block(&mut block, 2).unwrap(), 2);
/// assert_eq!(block[0], vec![1.0, 2.0]);
/// ```
pub fn open(path: &Path, opts: &ReadOptions) -> Result<Box<dyn FrameSource>, IoError> {
    if is_stdin(path) {
        return open_read(std::io::stdin(), path, opts);
    }
    let name = path.display().to_string();
    let file = File::open(path).map_err(|source| IoError::Io {
        path: name.clone(),
        source,
    })?;
    open_read(file, path, opts)
}

/// [`open`] on a byte stream already opened from `path` (e.g. wrapped to hash or count the
/// bytes as they are read): buffered here, the format chosen and messages named as in
/// [`open`].
///
/// ```
/// use modalkit::io::{self, ReadOptions};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("x.csv");
/// std::fs::write(&path, "t,a\n0,1\n0.5,2\n").unwrap();
/// let file = std::fs::File::open(&path).unwrap();
/// let src = io::open_read(file, &path, &ReadOptions::default()).unwrap();
/// assert_eq!(src.info().sample_rate_hz, 2.0);
/// ```
pub fn open_read<R: Read + 'static>(
    inner: R,
    path: &Path,
    opts: &ReadOptions,
) -> Result<Box<dyn FrameSource>, IoError> {
    let name = path.display().to_string();
    // The pass is reported to a progress hook if the front end installed one.
    let total = std::fs::metadata(path)
        .ok()
        .filter(|m| m.is_file() && !is_stdin(path))
        .map(|m| m.len());
    let inner = crate::progress::counted(inner, &name, total);
    let reader = BufReader::with_capacity(IO_BUFFER_BYTES, inner);
    open_reader(reader, &name, Some(path), opts)
}

/// Opens bytes held in memory as if they were a file called `name` (the name chooses the
/// format as in [`open`] and appears in messages).
pub fn open_bytes(
    bytes: Vec<u8>,
    name: &str,
    opts: &ReadOptions,
) -> Result<Box<dyn FrameSource>, IoError> {
    open_reader(std::io::Cursor::new(bytes), name, None, opts)
}

fn open_reader<R: std::io::BufRead + 'static>(
    mut reader: R,
    name: &str,
    path: Option<&Path>,
    opts: &ReadOptions,
) -> Result<Box<dyn FrameSource>, IoError> {
    if let Some(fs) = opts.fs
        && !(fs.is_finite() && fs > 0.0 && fs <= MAX_SAMPLE_RATE_HZ)
    {
        return Err(IoError::BadOption(format!(
            "`fs` must be a positive number of Hz up to {MAX_SAMPLE_RATE_HZ:e}, got {fs:e}"
        )));
    }
    if let Some(bad) = opts
        .scale
        .iter()
        .flatten()
        .find(|s| !(s.is_finite() && s.abs() <= MAX_SCALE))
    {
        return Err(IoError::BadOption(format!(
            "`scale` must be a finite factor of at most {MAX_SCALE:e} in size, got {bad:e}"
        )));
    }
    let head = reader
        .fill_buf()
        .map_err(|source| IoError::Io {
            path: name.to_string(),
            source,
        })?
        .to_vec();
    if head.is_empty() {
        return Err(IoError::Empty {
            path: name.to_string(),
        });
    }
    let format = opts.format.unwrap_or_else(|| guess_format(name, &head));
    let ctx = OpenCtx {
        name: name.to_string(),
        path: path.map(Path::to_path_buf),
    };
    let src: Box<dyn FrameSource> = match format {
        Format::Csv => Box::new(csv::CsvSource::open(reader, ctx, opts)?),
        Format::Wav => Box::new(wav::WavSource::open(reader, ctx, opts)?),
        Format::Uff => Box::new(memory::open_uff(reader, ctx, opts)?),
        Format::Lvm => Box::new(memory::open_lvm(reader, ctx, opts)?),
    };
    Ok(NamesChecked::wrap(src))
}

/// A source whose channel names were checked for duplicates: the warning (code
/// `duplicate-channel-names`) joins the reader's own.
struct NamesChecked {
    inner: Box<dyn FrameSource>,
    warning: Warning,
}

impl NamesChecked {
    fn wrap(inner: Box<dyn FrameSource>) -> Box<dyn FrameSource> {
        let names = inner.info().channels.iter().map(|c| c.name.as_str());
        let dups = crate::recording::duplicate_names(names);
        if dups.is_empty() {
            return inner;
        }
        let list = dups
            .iter()
            .map(|d| format!("'{d}'"))
            .collect::<Vec<_>>()
            .join(", ");
        let warning = Warning::new(
            codes::DUPLICATE_CHANNEL_NAMES,
            format!(
                "several channels are called {list}: choosing one of them by name is an error \
                 (a unit, as in 'acc [g]', chooses among channels of different units); choose \
                 by number (1 = first channel) or rename them with `names`"
            ),
        );
        Box::new(NamesChecked { inner, warning })
    }
}

impl FrameSource for NamesChecked {
    fn info(&self) -> &StreamInfo {
        self.inner.info()
    }
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        self.inner.read_block(out, max_frames)
    }
    fn append_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        self.inner.append_block(out, max_frames)
    }
    fn warnings(&self) -> Vec<Warning> {
        let mut w = self.inner.warnings();
        w.push(self.warning.clone());
        w
    }
    fn sample_bits(&self) -> Option<u32> {
        self.inner.sample_bits()
    }
    fn estimated_frames(&self) -> Option<u64> {
        self.inner.estimated_frames()
    }
    fn finite(&self) -> bool {
        self.inner.finite()
    }
}

/// The name and path of what is being read, passed to the format readers.
pub(crate) struct OpenCtx {
    /// The name used in messages (the path as given).
    pub name: String,
    /// The path, when reading a file.
    pub path: Option<std::path::PathBuf>,
}

impl OpenCtx {
    pub(crate) fn source(&self, format: Format, description: String) -> Source {
        Source {
            path: self.path.clone(),
            format: format.name().to_string(),
            description,
        }
    }

    pub(crate) fn io_err(&self, source: std::io::Error) -> IoError {
        IoError::Io {
            path: self.name.clone(),
            source,
        }
    }

    pub(crate) fn invalid(&self, problem: impl Into<String>, hint: Option<&str>) -> IoError {
        IoError::Invalid {
            path: self.name.clone(),
            problem: problem.into(),
            hint: hint.map(str::to_string),
        }
    }
}

fn guess_format(name: &str, head: &[u8]) -> Format {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".wav") || lower.ends_with(".wave") {
        Format::Wav
    } else if lower.ends_with(".uff") || lower.ends_with(".unv") || lower.ends_with(".uf") {
        Format::Uff
    } else if lower.ends_with(".lvm") || lvm::looks_like_lvm(head) {
        Format::Lvm
    } else if lower.ends_with(".csv") || lower.ends_with(".txt") || lower.ends_with(".tsv") {
        Format::Csv
    } else if head.starts_with(b"RIFF") {
        Format::Wav
    } else if uff::looks_like_uff(&head[..head.len().min(4096)]) {
        Format::Uff
    } else {
        Format::Csv
    }
}

/// Reads a whole file into a [`Recording`], with the warnings found while reading. Built on
/// [`open`]: the same reader, drained block by block.
///
/// ```
/// use modalkit::io::{self, ReadOptions};
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("x.csv");
/// std::fs::write(&path, "# sample_rate: 100\nforce [N];acc (g)\n1,5;2\n3;4\n").unwrap();
/// let (rec, _warnings) = io::read(&path, &ReadOptions::default()).unwrap();
/// assert_eq!(rec.sample_rate_hz, 100.0);
/// assert_eq!(rec.channels[1].unit, "g");
/// assert_eq!(rec.channels[0].samples, vec![1.5, 3.0]);
/// ```
pub fn read(path: &Path, opts: &ReadOptions) -> Result<(Recording, Vec<Warning>), IoError> {
    drain(open(path, opts)?)
}

/// [`read`] for bytes held in memory (see [`open_bytes`]).
pub fn read_bytes(
    bytes: Vec<u8>,
    name: &str,
    opts: &ReadOptions,
) -> Result<(Recording, Vec<Warning>), IoError> {
    drain(open_bytes(bytes, name, opts)?)
}

/// Reads every remaining frame of a stream into a [`Recording`].
pub fn drain(mut src: Box<dyn FrameSource>) -> Result<(Recording, Vec<Warning>), IoError> {
    let info = src.info().clone();
    let n = info.channels.len();
    // The header's promise may be a lie (truncated or damaged files): reserve no more than
    // PREALLOC_SAMPLES up front and let the vectors grow past it if the data is really there.
    let capacity = info
        .frames_hint
        .and_then(|f| usize::try_from(f).ok())
        .unwrap_or(0)
        .min(PREALLOC_SAMPLES / n.max(1));
    let mut samples: Vec<Vec<f64>> = (0..n).map(|_| Vec::with_capacity(capacity)).collect();
    while src.append_block(&mut samples, DRAIN_BLOCK_FRAMES)? > 0 {}
    let channels = info
        .channels
        .iter()
        .zip(samples)
        .map(|(c, s)| Channel::new(c.name.clone(), c.unit.clone(), s))
        .collect();
    let mut rec = Recording::new(info.sample_rate_hz, channels, info.source)?;
    rec.metadata = info.metadata;
    Ok((rec, src.warnings()))
}

/// Applies `--names`, `--units` and checks `--scale` against the channel count; returns the
/// per-channel scale factors (1.0 where none was given).
pub(crate) fn apply_channel_options(
    ctx: &OpenCtx,
    channels: &mut [ChannelInfo],
    opts: &ReadOptions,
) -> Result<Vec<f64>, IoError> {
    let count = channels.len();
    let names = || {
        channels
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let check = |option: &'static str, given: usize| {
        if given == count {
            Ok(())
        } else {
            Err(IoError::OptionCount {
                path: ctx.name.clone(),
                option,
                given,
                count,
                names: names(),
            })
        }
    };
    if let Some(v) = &opts.scale {
        check("`scale`", v.len())?;
        if let Some(bad) = v.iter().find(|s| !s.is_finite() || **s == 0.0) {
            return Err(IoError::BadOption(format!(
                "`scale` values must be finite and non-zero, got {bad}"
            )));
        }
    }
    if let Some(v) = &opts.names {
        check("`names`", v.len())?;
    }
    if let Some(v) = &opts.units {
        check("`units`", v.len())?;
    }
    if let Some(v) = &opts.names {
        for (c, n) in channels.iter_mut().zip(v) {
            c.name = n.trim().to_string();
        }
    }
    if let Some(v) = &opts.units {
        for (c, u) in channels.iter_mut().zip(v) {
            c.unit = u.trim().to_string();
        }
    }
    Ok(opts.scale.clone().unwrap_or_else(|| vec![1.0; count]))
}

/// Reads into `buf` until it is full or the reader ends; returns the bytes read.
pub(crate) fn read_full(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match reader.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}
