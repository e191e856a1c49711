//! The Welch settings shared by `psd`, `spectrogram` and the Welch step of `frf`, their
//! defaults, and a file streamed once through a [`WelchAnalyzer`] (reading and FFTs on two
//! threads).

use std::path::Path;

use super::CommandError;
#[cfg(feature = "cli")]
use super::flags;
use super::input::{self, InputFile};
use crate::Warning;
use crate::io::{FrameSource, ReadOptions};
use crate::prep::{Detrend, WindowKind};
use crate::spectral::{Average, Precision, Scaling, SpectralError, WelchAnalyzer, WelchConfig};

/// Default segments aimed at when nperseg is not given: with 50% overlap, 16 averages keep the
/// random error of a PSD line near 1/sqrt(16) = 25% (Bendat and Piersol, normalized random
/// error of an auto spectrum 1/sqrt(n_d)), while the segment stays as long as possible for a
/// fine line spacing.
pub const TARGET_AVERAGES: u64 = 16;
/// Largest default nperseg (2^16): beyond this, finer lines rarely help vibration work and
/// the record is better spent on averages.
pub const MAX_DEFAULT_NPERSEG: u64 = 1 << 16;
/// Smallest default nperseg (scipy's own default), unless the record is shorter.
pub const MIN_DEFAULT_NPERSEG: u64 = 256;
/// Fewer averages than this earn a warning: the PSD's random error exceeds about 35%.
pub const FEW_AVERAGES: usize = 8;

/// Welch parameters, named and defaulted as scipy.signal.welch except nperseg (`None`: chosen
/// from the record length by [`default_nperseg`]). With the `cli` feature these are the Welch
/// flags of `modalkit psd`, `spectrogram` and `oma`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct WelchRequest {
    /// Segment length in samples. Default: the longest power of two that still gives at least
    /// 16 averages with 50% overlap (between 256 and 65536 samples; the whole record if it is
    /// shorter than 256). Line spacing df = fs / nfft.
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nperseg: Option<usize>,
    /// Overlap between segments in samples [default: nperseg/2].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub noverlap: Option<usize>,
    /// FFT length (>= nperseg; longer zero-pads each segment) [default: nperseg].
    #[cfg_attr(feature = "cli", arg(long, value_name = "N"))]
    pub nfft: Option<usize>,
    /// Window: hann, hamming, blackman, blackmanharris, flattop, tukey:ALPHA or rect.
    /// Periodic (DFT-even, as scipy) unless `symmetric`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "NAME",
        default_value_t = WelchRequest::default().window, value_parser = flags::parsed::<WindowKind>))]
    pub window: WindowKind,
    /// Use the symmetric form of the window instead of the periodic one.
    #[cfg_attr(feature = "cli", arg(long))]
    pub symmetric: bool,
    /// Per-segment detrend.
    #[cfg_attr(feature = "cli", arg(long, value_name = "KIND",
        default_value_t = WelchRequest::default().detrend,
        value_parser = flags::one_of::<Detrend>(&["constant", "linear", "none"])))]
    pub detrend: Detrend,
    /// density: unit^2/Hz (PSD); spectrum: unit^2 (a sine of amplitude A reads A^2/2).
    #[cfg_attr(feature = "cli", arg(long, value_name = "KIND",
        default_value_t = WelchRequest::default().scaling,
        value_parser = flags::one_of::<Scaling>(&["density", "spectrum"])))]
    pub scaling: Scaling,
    /// Segment average: mean (Welch) or median (robust to transients; scipy's bias correction).
    #[cfg_attr(feature = "cli", arg(long, value_name = "KIND",
        default_value_t = WelchRequest::default().average,
        value_parser = flags::one_of::<Average>(&["mean", "median"])))]
    pub average: Average,
}

impl Default for WelchRequest {
    /// scipy.signal.welch's defaults: Hann (periodic), half overlap, constant detrend,
    /// density, mean.
    fn default() -> Self {
        WelchRequest {
            nperseg: None,
            noverlap: None,
            nfft: None,
            window: WindowKind::Hann,
            symmetric: false,
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
            average: Average::Mean,
        }
    }
}

impl WelchRequest {
    /// The Welch configuration with `default` as nperseg when none was asked for (e.g.
    /// `default_nperseg(record_len)`; `None` falls back to 256).
    pub fn config_with(&self, default: Option<usize>) -> Result<WelchConfig, CommandError> {
        let nperseg = self
            .nperseg
            .or(default)
            .unwrap_or(MIN_DEFAULT_NPERSEG as usize);
        // One sample per segment: the Hann window is a single zero, its energy is zero and
        // the PSD would be 0/0; two samples give the DC and fs/2 lines.
        if nperseg < 2 {
            return Err(CommandError::setting(
                "nperseg",
                format!("must be at least 2, got {nperseg}"),
                "segments of 1024-16384 samples suit most vibration records",
            ));
        }
        let noverlap = self.noverlap.unwrap_or(nperseg / 2);
        if noverlap >= nperseg {
            return Err(CommandError::setting(
                "noverlap",
                format!("{noverlap} must be smaller than nperseg {nperseg}"),
                "50% overlap (nperseg/2) is the usual choice for Hann",
            ));
        }
        if let Some(nfft) = self.nfft
            && nfft < nperseg
        {
            return Err(CommandError::setting(
                "nfft",
                format!("{nfft} must be at least nperseg {nperseg}"),
                "leave `nfft` out to use nperseg, or give a larger value to zero-pad",
            ));
        }
        Ok(WelchConfig {
            nperseg,
            noverlap: Some(noverlap),
            nfft: self.nfft,
            window: self.window,
            symmetric: self.symmetric,
            detrend: self.detrend,
            scaling: self.scaling,
            onesided: true,
            average: self.average,
        })
    }
}

/// The default segment length for a record of `samples` frames: the largest power of two L
/// with at least [`TARGET_AVERAGES`] half-overlapping segments (K = 2N/L - 1), clamped to
/// [`MIN_DEFAULT_NPERSEG`]..=[`MAX_DEFAULT_NPERSEG`], and never longer than the record.
///
/// ```
/// use modalkit::commands::welch::default_nperseg;
/// assert_eq!(default_nperseg(222_400), 16384);
/// assert_eq!(default_nperseg(100), 100);
/// ```
pub fn default_nperseg(samples: u64) -> usize {
    let fit = 2 * samples / (TARGET_AVERAGES + 1);
    let mut l = MIN_DEFAULT_NPERSEG;
    while l * 2 <= fit && l * 2 <= MAX_DEFAULT_NPERSEG {
        l *= 2;
    }
    l.min(samples.max(1)) as usize
}

/// The record length from which `default` no longer grows (it is capped): holding this many
/// samples is enough to choose the default for a record of any length.
fn saturation_len(default: fn(u64) -> usize) -> u64 {
    let cap = default(u64::MAX / 4) as u64;
    // The smallest length whose default is the cap (the default grows with the length).
    let (mut lo, mut hi) = (1u64, u64::MAX / 4);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if default(mid) as u64 >= cap {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// How far past the saturation length a record's estimated length must be for the default
/// nperseg to be chosen from the estimate (the estimate assumes rows of even width; a factor 2
/// covers any export whose later rows are not much shorter than its first ones).
const ESTIMATE_MARGIN: u64 = 2;

/// Frames read per block when streaming a file through the analyzer (64 Ki frames: large
/// enough to amortize the reader's per-call cost, small next to any memory budget).
pub const STREAM_BLOCK_FRAMES: usize = 1 << 16;

/// A file streamed through a Welch analyzer: the analyzer (ready to finish), the selected
/// channels' names, and the reader's (and segmenting) warnings.
pub struct Streamed {
    /// The analyzer, every block pushed.
    pub analyzer: WelchAnalyzer,
    /// Names of the selected channels, in order.
    pub names: Vec<String>,
    /// The record's sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples per channel read.
    pub samples: u64,
    /// The reader's warnings and [`crate::spectral::codes::NPERSEG_REDUCED`].
    pub warnings: Vec<Warning>,
    /// Path and sha256 of the file (when asked for), hashed in the same read.
    pub input: Option<InputFile>,
    /// The precision the segments were transformed in (`F32` or `F64`).
    pub precision: Precision,
}

/// What to stream: the file, how to read it, which channels (`all` or a list), and whether to
/// hash it.
pub struct StreamSpec<'a> {
    /// The recording.
    pub path: &'a Path,
    /// Reader options.
    pub read: &'a ReadOptions,
    /// Take the file's sha256 in the same read.
    pub hash: bool,
    /// Channel selector: `all`, or names / 1-based numbers, comma-separated.
    pub channels: &'a str,
}

/// Reads the file once, block by block, through a Welch analyzer over the selected channels.
/// `default_nperseg` gives nperseg from the record length when the request has none; `make`
/// finishes building the analyzer (pairs, spectrogram mode). Memory is proportional to
/// nperseg, not to the file (a CSV without nperseg: at most the rows that settle the default).
pub fn stream_through(
    spec: &StreamSpec<'_>,
    welch: &WelchRequest,
    default_nperseg: fn(u64) -> usize,
    make: impl FnOnce(f64, usize, &WelchConfig) -> Result<WelchAnalyzer, SpectralError>,
) -> Result<Streamed, CommandError> {
    stream_through_at(spec, welch, Precision::F64, default_nperseg, make)
}

/// [`stream_through`] with the segment FFTs in `precision` (`Auto`: single precision when the
/// reader says the samples hold at most 24 significant bits, see
/// [`crate::io::FrameSource::sample_bits`]).
pub fn stream_through_at(
    spec: &StreamSpec<'_>,
    welch: &WelchRequest,
    precision: Precision,
    default_nperseg: fn(u64) -> usize,
    make: impl FnOnce(f64, usize, &WelchConfig) -> Result<WelchAnalyzer, SpectralError>,
) -> Result<Streamed, CommandError> {
    let (mut src, hashed) = input::open(spec.path, spec.read, spec.hash)?;
    let info = src.info().clone();
    let selected = input::select(
        info.channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str())),
        spec.channels,
        spec.path,
    )?;
    let fs = info.sample_rate_hz;
    let all = info.channels.len();
    let mut block: Vec<Vec<f64>> = vec![Vec::new(); all];

    // The default nperseg needs the record length: WAV headers give it. Otherwise the first
    // rows are held until either the record ends (its length is then known) or they are so
    // many that the default no longer depends on the length (it saturates): then the rest is
    // streamed, and memory stays bounded however long the file is.
    let mut held: Option<Vec<Vec<f64>>> = None;
    let mut default_len = info.frames_hint;
    let frames = match info.frames_hint {
        Some(n) => Some(n),
        None if welch.nperseg.is_none() => {
            let saturated = saturation_len(default_nperseg);
            let mut data = vec![Vec::new(); all];
            let mut ended = false;
            let mut estimated = None;
            while data.first().map_or(0, |d| d.len() as u64) < saturated {
                let got = src.read_block(&mut block, STREAM_BLOCK_FRAMES)?;
                if got == 0 {
                    ended = true;
                    break;
                }
                for (d, b) in data.iter_mut().zip(&block) {
                    d.extend_from_slice(b);
                }
                // A file estimated (from its size and its rows' width) at well over the
                // saturation length gets the capped default now: only this block is held.
                if let Some(e) = src.estimated_frames()
                    && e >= ESTIMATE_MARGIN * saturated
                {
                    estimated = Some(e);
                    break;
                }
            }
            let n = data.first().map_or(0, |d| d.len() as u64);
            held = Some(data);
            default_len = Some(estimated.unwrap_or(n));
            ended.then_some(n)
        }
        None => None,
    };
    let mut cfg = welch.config_with(default_len.map(default_nperseg))?;
    let mut warnings = Vec::new();
    if let Some(n) = frames {
        fit_to_record(&mut cfg, welch, n, &mut warnings);
    }
    if let Some(n) = frames {
        crate::limits::padding_within_record(cfg.resolved_nfft() as u64, n)
            .map_err(SpectralError::from)?;
    }
    let units: Vec<String> = selected
        .iter()
        .map(|&i| info.channels[i].unit.clone())
        .collect();
    let mut analyzer = make(fs, selected.len(), &cfg)?
        .with_units(&units)
        .with_threads(stream_fft_threads(spec.hash))
        .with_precision(precision.resolve(src.sample_bits()));
    let mut samples = 0;
    if let Some(data) = held {
        let picked: Vec<&[f64]> = selected.iter().map(|&i| data[i].as_slice()).collect();
        analyzer.push_channels(&picked)?;
        samples = data.first().map_or(0, |d| d.len() as u64);
    }
    if frames.is_none_or(|n| samples < n) {
        let (a, n) = pipeline(src.as_mut(), block, analyzer, &selected)?;
        analyzer = a;
        samples += n;
    }
    warnings.extend(src.warnings());
    if analyzer.segments() == 0 {
        return Err(CommandError::Data {
            message: format!(
                "the record has {samples} samples, fewer than one segment of nperseg = {}",
                cfg.nperseg
            ),
            hint: Some(
                "give a smaller `nperseg` (or leave it out to choose one from the length)".into(),
            ),
        });
    }
    let precision = analyzer.precision();
    Ok(Streamed {
        analyzer,
        names: selected
            .iter()
            .map(|&i| info.channels[i].name.clone())
            .collect(),
        sample_rate_hz: fs,
        samples,
        warnings,
        input: hashed.finish_if(spec.hash)?,
        precision,
    })
}

/// As scipy: a segment longer than a record of `n` (> 0) samples is shortened to the record
/// ([`crate::spectral::codes::NPERSEG_REDUCED`]), the overlap and FFT length with it.
fn fit_to_record(cfg: &mut WelchConfig, welch: &WelchRequest, n: u64, warnings: &mut Vec<Warning>) {
    if n > 0 && (n as usize) < cfg.nperseg {
        warnings.push(crate::spectral::nperseg_reduced(cfg.nperseg, n as usize));
        cfg.nperseg = n as usize;
        cfg.noverlap = Some(
            welch
                .noverlap
                .unwrap_or(cfg.nperseg / 2)
                .min(cfg.nperseg - 1),
        );
        if cfg.nfft.is_some_and(|m| m < cfg.nperseg) {
            cfg.nfft = None;
        }
    }
}

/// Channels already in memory (e.g. numpy arrays from the Python bindings): equal-length
/// sample slices, their names and units, and the sample rate.
#[derive(Debug, Clone, Copy)]
pub struct Slices<'a> {
    /// One slice per channel, all of one length.
    pub channels: &'a [&'a [f64]],
    /// One name per channel.
    pub names: &'a [String],
    /// One unit per channel (`""` when unknown).
    pub units: &'a [String],
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl Slices<'_> {
    /// Checks the sample rate and the shape: at least one channel, all of one non-zero length,
    /// one name and unit each. Returns the length.
    pub fn check(&self) -> Result<usize, CommandError> {
        let fs = self.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(CommandError::setting(
                "fs",
                format!("must be a positive number of Hz, got {fs}"),
                "give the sample rate of the acquisition, e.g. `fs` 51200",
            ));
        }
        let n = self.channels.first().map_or(0, |c| c.len());
        if self.channels.is_empty() || n == 0 {
            return Err(CommandError::Data {
                message: "no samples: give at least one channel with samples".into(),
                hint: None,
            });
        }
        if let Some(bad) = self.channels.iter().position(|c| c.len() != n) {
            return Err(CommandError::Data {
                message: format!(
                    "channel {} has {} samples, channel 1 has {n}: channels must be of one length",
                    bad + 1,
                    self.channels[bad].len()
                ),
                hint: None,
            });
        }
        if self.names.len() != self.channels.len() || self.units.len() != self.channels.len() {
            return Err(CommandError::Data {
                message: format!(
                    "{} channels but {} names and {} units",
                    self.channels.len(),
                    self.names.len(),
                    self.units.len()
                ),
                hint: None,
            });
        }
        Ok(n)
    }
}

/// [`stream_through`] for channels in memory: the same defaults, checks and warnings, the
/// slices pushed without a copy.
pub fn analyse_slices(
    data: &Slices<'_>,
    welch: &WelchRequest,
    default_nperseg: fn(u64) -> usize,
    make: impl FnOnce(f64, usize, &WelchConfig) -> Result<WelchAnalyzer, SpectralError>,
) -> Result<(WelchAnalyzer, Vec<Warning>), CommandError> {
    let n = data.check()?;
    let mut cfg = welch.config_with(Some(default_nperseg(n as u64)))?;
    let mut warnings = Vec::new();
    fit_to_record(&mut cfg, welch, n as u64, &mut warnings);
    crate::limits::padding_within_record(cfg.resolved_nfft() as u64, n as u64)
        .map_err(SpectralError::from)?;
    // A few segments are transformed faster than helper threads start (small arrays from
    // Python are called many times over).
    let step = (cfg.nperseg - cfg.resolved_noverlap()).max(1);
    let segments = (n - cfg.nperseg) / step + 1;
    let threads = if segments < MIN_THREADED_SEGMENTS {
        1
    } else {
        fft_threads()
    };
    let mut analyzer = make(data.sample_rate_hz, data.channels.len(), &cfg)?
        .with_units(data.units)
        .with_threads(threads);
    analyzer.push_channels(data.channels).map_err(|e| match e {
        SpectralError::NotFinite {
            channel,
            index,
            value,
        } => CommandError::Data {
            message: format!(
                "sample {index} (t = {:.6} s) of channel '{}' is not finite ({value})",
                index as f64 / data.sample_rate_hz,
                data.names.get(channel).map_or("?", |c| c.as_str())
            ),
            hint: Some("remove or interpolate the NaN/inf samples first".into()),
        },
        other => CommandError::Spectral(other),
    })?;
    if analyzer.segments() == 0 {
        return Err(CommandError::Data {
            message: format!(
                "the record has {n} samples, fewer than one segment of nperseg = {}",
                cfg.nperseg
            ),
            hint: Some(
                "give a smaller `nperseg` (or leave it out to choose one from the length)".into(),
            ),
        });
    }
    Ok((analyzer, warnings))
}

/// Fewer segments than this (per channel) are transformed on the calling thread alone.
const MIN_THREADED_SEGMENTS: usize = 64;

/// Most threads that transform segments: more rarely pays on the machines this runs on, as
/// reading (and the input's sha256) takes a core too.
const MAX_FFT_THREADS: usize = 2;

/// Threads for the segment FFTs: the cores there are, up to [`MAX_FFT_THREADS`].
fn fft_threads() -> usize {
    crate::frf::parallel::thread_count(None, MAX_FFT_THREADS)
}

/// Threads for the segment FFTs of a streamed file: [`fft_threads`], less one when the file
/// is hashed as it is read, as the hashing thread then keeps a core busy itself (on two cores
/// the reader and the hash share one and the FFTs take the other, and no helper thread is
/// started and joined for every block).
fn stream_fft_threads(hash: bool) -> usize {
    let cores = crate::frf::parallel::thread_count(None, usize::MAX);
    cores
        .saturating_sub(usize::from(hash))
        .clamp(1, MAX_FFT_THREADS)
}

/// Blocks in flight between the reading thread and the analysing thread: enough to keep both
/// busy, few enough to keep memory at a few blocks.
const PIPELINE_DEPTH: usize = 2;

/// Reads blocks on this thread while another pushes them through the analyzer, so reading
/// and FFTs overlap on two cores. Blocks are recycled; the pushes happen in file order, so
/// the result is bit-identical to a single-threaded pass.
fn pipeline(
    src: &mut dyn FrameSource,
    first_block: Vec<Vec<f64>>,
    mut analyzer: WelchAnalyzer,
    selected: &[usize],
) -> Result<(WelchAnalyzer, u64), CommandError> {
    use std::sync::mpsc;

    let all = first_block.len();
    // The reader has refused NaN and infinity already: the samples are not scanned again.
    let finite = src.finite();
    std::thread::scope(|scope| {
        let (full_tx, full_rx) = mpsc::sync_channel::<Vec<Vec<f64>>>(PIPELINE_DEPTH);
        let (empty_tx, empty_rx) = mpsc::channel::<Vec<Vec<f64>>>();
        let worker = scope.spawn(move || {
            for block in full_rx {
                let picked: Vec<&[f64]> = selected.iter().map(|&i| block[i].as_slice()).collect();
                if finite {
                    analyzer.push_finite_channels(&picked)?;
                } else {
                    analyzer.push_channels(&picked)?;
                }
                // The reader may have finished already; then the block is simply dropped.
                let _ = empty_tx.send(block);
            }
            Ok::<_, SpectralError>(analyzer)
        });
        let mut samples = 0u64;
        let mut spare = Some(first_block);
        let read_result = loop {
            let mut block = spare
                .take()
                .or_else(|| empty_rx.try_recv().ok())
                .unwrap_or_else(|| vec![Vec::new(); all]);
            match src.read_block(&mut block, STREAM_BLOCK_FRAMES) {
                Ok(0) => break Ok(()),
                Ok(got) => {
                    samples += got as u64;
                    // A send fails only when the worker stopped on an error: report that.
                    if full_tx.send(block).is_err() {
                        break Ok(());
                    }
                }
                Err(e) => break Err(e),
            }
        };
        drop(full_tx);
        let analyzer = worker
            .join()
            .map_err(|_| CommandError::Data {
                message: "internal error: the analysing thread panicked".into(),
                hint: None,
            })?
            .map_err(|e| match e {
                SpectralError::NotFinite {
                    channel,
                    index,
                    value,
                } => CommandError::Data {
                    message: format!(
                        "sample {index} (t = {:.6} s) of channel '{}' is not finite ({value})",
                        index as f64 / src.info().sample_rate_hz,
                        selected
                            .get(channel)
                            .and_then(|&i| src.info().channels.get(i))
                            .map_or("?", |c| c.name.as_str())
                    ),
                    hint: None,
                },
                other => CommandError::Spectral(other),
            })?;
        read_result?;
        Ok((analyzer, samples))
    })
}

/// A warning when the average count leaves a large random error (1/sqrt(n) per line).
pub fn few_averages_warning(averages: usize) -> Option<Warning> {
    (averages < FEW_AVERAGES).then(|| {
        Warning::new(
            crate::spectral::codes::FEW_AVERAGES,
            format!(
                "only {averages} averages: each PSD line has a random error of about {:.0}% (1/sqrt(n)); a longer record or a shorter `nperseg` gives more",
                100.0 / (averages as f64).sqrt()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_nperseg_gives_enough_averages() {
        // The real 4-channel record: 222400 samples -> 16384 (26 averages, df 0.195 Hz at 3200 Hz).
        assert_eq!(default_nperseg(222_400), 16384);
        assert_eq!(default_nperseg(4096), 256);
        assert_eq!(default_nperseg(100), 100);
        assert_eq!(default_nperseg(1 << 30), 1 << 16);
        let sat = saturation_len(default_nperseg);
        assert_eq!(default_nperseg(sat), 1 << 16);
        assert!(default_nperseg(sat - 1) < 1 << 16);
        assert!(sat < 1 << 20, "{sat}");
        for n in [300u64, 5000, 70_000, 1_000_000] {
            let l = default_nperseg(n) as u64;
            let k = (n - l / 2) / (l - l / 2);
            assert!(
                k >= TARGET_AVERAGES || l == MIN_DEFAULT_NPERSEG,
                "n {n}: L {l}, K {k}"
            );
        }
    }
}
