//! The operational path of a report in bounded memory: a recording without a force channel is
//! not read into memory. [`load`] reads a first excerpt (at most [`EXCERPT_S`] seconds), and
//! decides from it and the header whether the record must be read whole
//! (`choose::needs_whole_record`: a force channel, or a single ringing channel). If
//! not, [`analyse`] opens the file again and makes one streaming pass that feeds, block by
//! block, the per-channel statistics and clipping (`io::summarize`), the Welch PSDs, the
//! spectrogram (at most [`super::analyses::SPECTROGRAM_MAX_ROWS`] rows), the sampling checks
//! (`sampling::CheckStream`) and the min/max time-history plot. Only the autocorrelation uses
//! the excerpt, and says so.
//!
//! Memory is then one block, the analyzers' segments, the excerpt and the results, however
//! long the file. A file whose header does not give its length (CSV) is counted in a first
//! pass, because the spectral settings are chosen from the length.

use std::path::{Path, PathBuf};

use super::analyses::{self, PsdAnalyzer, SpectrogramRows};
use super::plots::{self, MinMaxDecimator, TIME_HISTORY_BUCKETS};
use super::{Plot, Settings};
use crate::io::{self, FrameSource, IoError, ReadOptions, StreamInfo, Summary};
use crate::{Recording, Warning};

pub use super::excerpt::{EXCERPT_MAX_SAMPLES, EXCERPT_S, excerpt_frames};

/// Where the whole of a streamed recording is read from.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamSource {
    /// The file.
    pub path: PathBuf,
    /// How to read it.
    pub options: ReadOptions,
}

/// A recording as [`load`] read it.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The whole record, or (when `stream` is set) its first excerpt.
    pub recording: Recording,
    /// Warnings from reading the file (complete for a whole record; those of a streamed one
    /// come from the streaming pass).
    pub read_warnings: Vec<Warning>,
    /// `Some`: analyse in one streaming pass from here.
    pub stream: Option<StreamSource>,
    /// Why the record was read whole although it is longer than the excerpt.
    pub whole_because: Option<String>,
}

/// Frames already read, handed out again, then (if any) the rest of the stream they came
/// from: so `io::drain` builds the recording (of the excerpt, or of the whole record).
struct Replay {
    info: StreamInfo,
    buffered: Vec<Vec<f64>>,
    pos: usize,
    rest: Option<Box<dyn FrameSource>>,
}

impl Replay {
    fn new(info: &StreamInfo, buffered: Vec<Vec<f64>>, rest: Option<Box<dyn FrameSource>>) -> Self {
        let mut info = info.clone();
        if rest.is_none() {
            // Only the buffer follows: drain reserves just that, not the file's length.
            info.frames_hint = Some(buffered.first().map_or(0, Vec::len) as u64);
        }
        Replay {
            info,
            buffered,
            pos: 0,
            rest,
        }
    }
}

impl FrameSource for Replay {
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        let have = self.buffered.first().map_or(0, Vec::len);
        if self.pos < have {
            let end = (self.pos + max_frames).min(have);
            for (o, b) in out.iter_mut().zip(&self.buffered) {
                o.clear();
                o.extend_from_slice(&b[self.pos..end]);
            }
            let n = end - self.pos;
            self.pos = end;
            return Ok(n);
        }
        match &mut self.rest {
            Some(src) => src.read_block(out, max_frames),
            None => Ok(0),
        }
    }
    fn warnings(&self) -> Vec<Warning> {
        self.rest.as_ref().map(|s| s.warnings()).unwrap_or_default()
    }
}

/// Reads blocks from `src` into `all` until it holds at least `frames` frames or the data
/// ends; returns false at the end of the data.
fn read_until(
    src: &mut dyn FrameSource,
    all: &mut [Vec<f64>],
    frames: usize,
) -> Result<bool, IoError> {
    let mut block = vec![Vec::with_capacity(io::DEFAULT_BLOCK_FRAMES); all.len()];
    while all.first().map_or(0, Vec::len) < frames {
        if src.read_block(&mut block, io::DEFAULT_BLOCK_FRAMES)? == 0 {
            return Ok(false);
        }
        for (a, b) in all.iter_mut().zip(&block) {
            a.extend_from_slice(b);
        }
    }
    Ok(true)
}

/// Reads a recording for a report: whole when it is no longer than the excerpt or must be
/// analysed whole (`choose::needs_whole_record`), else only its first excerpt, with
/// the file to stream the rest from.
pub fn load(path: &Path, opts: &ReadOptions, settings: &Settings) -> Result<Loaded, IoError> {
    let mut src = io::open(path, opts)?;
    let info = src.info().clone();
    let frames = excerpt_frames(info.sample_rate_hz, info.channels.len());
    let mut samples = vec![Vec::new(); info.channels.len()];
    // One frame more than the excerpt tells whether there is more.
    let more = read_until(src.as_mut(), &mut samples, frames + 1)?;
    let whole_because = if more {
        let head: Vec<Vec<f64>> = samples.iter().map(|s| s[..frames].to_vec()).collect();
        let (excerpt, _) = io::drain(Box::new(Replay::new(&info, head, None)))?;
        match super::choose::needs_whole_record(&excerpt, settings) {
            Some(why) => Some(why),
            None => {
                return Ok(Loaded {
                    recording: excerpt,
                    read_warnings: Vec::new(),
                    stream: Some(StreamSource {
                        path: path.to_path_buf(),
                        options: opts.clone(),
                    }),
                    whole_because: None,
                });
            }
        }
    } else {
        None
    };
    let (recording, read_warnings) = io::drain(Box::new(Replay::new(&info, samples, Some(src))))?;
    Ok(Loaded {
        recording,
        read_warnings,
        stream: None,
        whole_because,
    })
}

/// What the streaming pass found about one recording.
pub struct StreamedSections {
    /// Statistics of the whole record (the readers' one-pass summary).
    pub summary: Summary,
    /// The sampling checks of the whole record (`sampling::CheckStream`).
    pub check: Result<crate::sampling::CheckReport, String>,
    /// The PSD section's fields and plot, or why it failed.
    pub psd: Result<(super::sections::PsdSection, Option<Plot>), String>,
    /// The spectrogram section's fields and plot, or why it failed.
    pub spectrogram: Result<(super::sections::SpectrogramSection, Option<Plot>), String>,
    /// The time history, min/max per bucket over the whole record.
    pub time_plot: Option<Plot>,
    /// Operational modal analysis (FDD/EFDD and SSI-cov, the report's `oma` step), its plots and
    /// warnings.
    pub oma: Result<super::sections::OmaSection, String>,
    /// The OMA plots.
    pub oma_plots: Vec<Plot>,
    /// The OMA warnings (the report names the file in each).
    pub oma_warnings: Vec<Warning>,
}

/// Everything fed from the stream, block by block.
struct Sinks {
    psd: PsdAnalyzer,
    check: crate::sampling::CheckStream,
    spectrogram: Option<(usize, SpectrogramRows)>,
    time: Vec<MinMaxDecimator>,
    oma: Result<super::oma::OmaSinks, String>,
    /// The first error of each analysis (the others carry on).
    psd_error: Option<String>,
    spectrogram_error: Option<String>,
    check_error: Option<String>,
}

impl Sinks {
    fn push(&mut self, blocks: &[Vec<f64>]) {
        if self.psd_error.is_none()
            && let Err(e) = self.psd.push_channels(blocks)
        {
            self.psd_error = Some(e.to_string());
        }
        if self.check_error.is_none()
            && let Err(e) = self.check.push(blocks)
        {
            self.check_error = Some(e.to_string());
        }
        if self.spectrogram_error.is_none()
            && let Some((c, rows)) = &mut self.spectrogram
            && let Some(b) = blocks.get(*c)
            && let Err(e) = rows.push(b)
        {
            self.spectrogram_error = Some(e);
        }
        for (d, b) in self.time.iter_mut().zip(blocks) {
            d.push(b);
        }
        if let Ok(o) = &mut self.oma
            && let Err(e) = o.push(blocks)
        {
            self.oma = Err(e);
        }
    }
}

/// A frame source that hands every block it reads to the analyses as well, so
/// `io::summarize` drives the one pass over the file.
struct Tee<'a> {
    inner: &'a mut dyn FrameSource,
    sinks: &'a mut Sinks,
}

impl FrameSource for Tee<'_> {
    fn info(&self) -> &StreamInfo {
        self.inner.info()
    }
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        let n = self.inner.read_block(out, max_frames)?;
        if n > 0 {
            self.sinks.push(out);
        }
        Ok(n)
    }
    fn warnings(&self) -> Vec<Warning> {
        self.inner.warnings()
    }
}

/// The streaming pass over a recording: statistics, PSDs, the spectrogram of channel
/// `spectrogram_channel` and the time-history plot, for recording number `index` of the
/// report. `excerpt` gives the channels' names and units.
pub fn analyse(
    index: usize,
    spec: &StreamSource,
    excerpt: &Recording,
    spectrogram_channel: usize,
    settings: &Settings,
) -> Result<StreamedSections, String> {
    let open = || io::open(&spec.path, &spec.options).map_err(|e| e.to_string());
    let mut src = open()?;
    let frames = match src.info().frames_hint {
        Some(f) => f,
        // The spectral settings depend on the length: count first (a CSV says it nowhere).
        None => {
            let counted = io::summarize(src.as_mut()).map_err(|e| e.to_string())?;
            src = open()?;
            counted.samples
        }
    };
    let fs = excerpt.sample_rate_hz;
    let spectrogram = match excerpt.channels.get(spectrogram_channel) {
        Some(ch) => Some((
            spectrogram_channel,
            SpectrogramRows::new(fs, &ch.unit, frames, settings)?,
        )),
        None => None,
    };
    let names: Vec<&str> = excerpt.channels.iter().map(|c| c.name.as_str()).collect();
    let check = crate::sampling::CheckStream::new(
        fs,
        &names,
        &analyses::check_config(false),
        usize::try_from(frames).ok(),
    )
    .map_err(|e| e.to_string())?;
    // FDD wants more averages than a PSD (see `oma::fdd_nperseg`), unless --nperseg says.
    let oma_settings = Settings {
        nperseg: Some(
            settings
                .nperseg
                .unwrap_or_else(|| super::oma::fdd_nperseg(frames)),
        ),
        ..settings.clone()
    };
    let oma = analyses::welch_config(&oma_settings, usize::try_from(frames).unwrap_or(usize::MAX))
        .and_then(|(cfg, _)| super::oma::OmaSinks::new(fs, excerpt.channels.len(), frames, &cfg));
    let mut sinks = Sinks {
        oma,
        psd: analyses::psd_analyzer(excerpt, frames, settings)?,
        check,
        spectrogram,
        time: excerpt
            .channels
            .iter()
            .map(|_| MinMaxDecimator::new(frames, fs, TIME_HISTORY_BUCKETS))
            .collect(),
        psd_error: None,
        spectrogram_error: None,
        check_error: None,
    };
    let summary = io::summarize(&mut Tee {
        inner: src.as_mut(),
        sinks: &mut sinks,
    })
    .map_err(|e| e.to_string())?;
    let Sinks {
        psd,
        check,
        spectrogram,
        time,
        oma,
        psd_error,
        spectrogram_error,
        check_error,
    } = sinks;
    let check = match check_error {
        Some(e) => Err(e),
        None => check.finish(&summary.warnings).map_err(|e| e.to_string()),
    };
    let psd = match psd_error {
        Some(e) => Err(e),
        None => analyses::psd_finish(index, excerpt, psd),
    };
    let spectrogram = match (spectrogram_error, spectrogram) {
        (Some(e), _) => Err(e),
        (None, None) => Err("no channel to show".to_string()),
        (None, Some((c, rows))) => rows.finish().map(|(spec, rows_averaged)| {
            let ch = &excerpt.channels[c];
            (
                analyses::spectrogram_fields(&ch.name, &spec, rows_averaged),
                plots::spectrogram(index, &spec, &ch.label()),
            )
        }),
    };
    let time_plot = plots::time_history_of(
        index,
        excerpt,
        time.into_iter().map(MinMaxDecimator::finish).collect(),
    );
    let names: Vec<String> = excerpt.channels.iter().map(|c| c.name.clone()).collect();
    let (oma, oma_plots, oma_warnings) = match oma {
        Ok(sinks) => super::oma::finish(index, sinks, &names, fs, summary.samples, settings),
        Err(e) => (Err(e), Vec::new(), Vec::new()),
    };
    Ok(StreamedSections {
        summary,
        check,
        psd,
        spectrogram,
        time_plot,
        oma,
        oma_plots,
        oma_warnings,
    })
}

/// The note a section carries when it used the excerpt of a longer record.
pub fn excerpt_note(excerpt: &Recording, record_s: f64) -> super::sections::ExcerptNote {
    super::sections::ExcerptNote {
        excerpt_s: excerpt.duration_s(),
        record_duration_s: record_s,
        note: format!(
            "computed on the first {:.1} s of the {:.1} s record (the record is streamed in \
             bounded memory; this analysis needs its samples at once)",
            excerpt.duration_s(),
            record_s
        ),
    }
}
