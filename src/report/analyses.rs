//! The per-recording analyses of a report, each calling the library's own function and
//! turning its result into the JSON fields of the matching command plus a plot.
//!
//! Spectra are computed with the streaming analyzers, fed block by block, so the same code runs
//! on a recording in memory and on a stream read from a file.

use super::plots;
use super::sections::{
    AutocorrChannel, AutocorrSection, AutocorrSectionSettings, ChannelsSection, CheckSection,
    DampingSection, PsdChannel, PsdSection, SpectrogramSection, SpectrogramSectionSettings,
};
use super::{Plot, Settings};
use crate::io::{self, ChannelInfo, Format, FrameSource, IoError, StreamInfo, Summary};
use crate::prep::WindowKind;
use crate::spectral::{
    CorrelationConfig, CrossSpectra, Normalization, WelchAnalyzer, WelchConfig, autocorrelation,
};
use crate::{Recording, Warning};

/// Frames per block when feeding a recording in memory to the streaming analyzers (the size a
/// file reader hands out; it changes nothing in the results, streaming is exact).
pub const BLOCK_FRAMES: usize = 1 << 14;

/// Shortest default nperseg of the report's spectrogram: below 64 lines the spectrum says
/// little.
pub const PSD_MIN_NPERSEG: usize = 64;

/// The default Welch segment length: the same rule as `modalkit psd`
/// ([`crate::commands::welch::default_nperseg`]), so the report's PSD of a record equals the
/// command's.
///
/// ```
/// use modalkit::report::default_nperseg;
/// assert_eq!(default_nperseg(4096), 256);
/// assert_eq!(default_nperseg(222_400), 16384);
/// assert_eq!(default_nperseg(100), 100);
/// ```
pub fn default_nperseg(samples: usize) -> usize {
    crate::commands::welch::default_nperseg(samples as u64)
}

/// The Welch configuration the report uses for a record of `samples` samples (a given
/// nperseg longer than the record is shortened to it, as scipy does, with a warning).
pub fn welch_config(
    settings: &Settings,
    samples: usize,
) -> Result<(WelchConfig, Option<Warning>), String> {
    let window: WindowKind = settings
        .window
        .parse()
        .map_err(|e| format!("`window`: {e}"))?;
    let wanted = settings.nperseg.unwrap_or_else(|| default_nperseg(samples));
    let nperseg = wanted.min(samples.max(1));
    let warning = (nperseg < wanted).then(|| crate::spectral::nperseg_reduced(wanted, nperseg));
    let mut cfg = WelchConfig::new(nperseg);
    cfg.window = window;
    cfg.noverlap = settings.noverlap.filter(|&o| o < nperseg);
    cfg.nfft = settings.nfft.filter(|&m| m >= nperseg);
    Ok((cfg, warning))
}

/// Feeds a recording in memory to `push` in blocks of [`BLOCK_FRAMES`] frames.
pub fn feed_blocks<E>(
    rec: &Recording,
    mut push: impl FnMut(&[&[f64]]) -> Result<(), E>,
) -> Result<(), E> {
    let n = rec.len();
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK_FRAMES).min(n);
        let blocks: Vec<&[f64]> = rec
            .channels
            .iter()
            .map(|c| &c.samples[start..end])
            .collect();
        push(&blocks)?;
        start = end;
    }
    Ok(())
}

/// The Welch PSD of every channel of a recording: the `modalkit psd` fields and a plot.
pub fn psd(
    index: usize,
    rec: &Recording,
    settings: &Settings,
) -> Result<(PsdSection, Option<Plot>), String> {
    let mut analyzer = psd_analyzer(rec, rec.len() as u64, settings)?;
    feed_blocks(rec, |b| analyzer.push_channels(b)).map_err(|e| e.to_string())?;
    psd_finish(index, rec, analyzer)
}

/// The PSD analyzer for a record of `frames` frames with `rec`'s channels (`rec` may be an
/// excerpt: only its sample rate, names and units are used), and the warning of a shortened
/// nperseg.
pub fn psd_analyzer(
    rec: &Recording,
    frames: u64,
    settings: &Settings,
) -> Result<PsdAnalyzer, String> {
    let (cfg, warning) = welch_config(settings, usize::try_from(frames).unwrap_or(usize::MAX))?;
    let units: Vec<String> = rec.channels.iter().map(|c| c.unit.clone()).collect();
    let analyzer = WelchAnalyzer::new(rec.sample_rate_hz, rec.channels.len(), &cfg)
        .map_err(|e| e.to_string())?
        .with_units(&units);
    Ok(PsdAnalyzer { analyzer, warning })
}

/// A Welch analyzer of every channel being fed, and the warning its settings came with.
pub struct PsdAnalyzer {
    analyzer: WelchAnalyzer,
    warning: Option<Warning>,
}

impl PsdAnalyzer {
    /// Pushes one block per channel.
    pub fn push_channels<S: AsRef<[f64]>>(
        &mut self,
        blocks: &[S],
    ) -> Result<(), crate::spectral::SpectralError> {
        self.analyzer.push_channels(blocks)
    }
}

/// The `modalkit psd` fields and plot of a fed analyzer.
pub fn psd_finish(
    index: usize,
    rec: &Recording,
    a: PsdAnalyzer,
) -> Result<(PsdSection, Option<Plot>), String> {
    let mut spectra = a.analyzer.finish().map_err(|e| e.to_string())?;
    spectra.warnings.extend(a.warning);
    Ok(psd_fields(index, rec, &spectra))
}

fn psd_fields(index: usize, rec: &Recording, spectra: &CrossSpectra) -> (PsdSection, Option<Plot>) {
    let mut channels = Vec::new();
    let mut series = Vec::new();
    for (i, ch) in rec.channels.iter().enumerate() {
        let Some(p) = spectra.psd(i) else { continue };
        series.push((ch.label(), p.unit.clone(), p.values.clone()));
        channels.push(PsdChannel {
            name: ch.name.clone(),
            unit: p.unit,
            psd: p.values,
        });
    }
    let first_unit = channels.first().map_or("", |c| c.unit.as_str());
    let unit = if channels.iter().all(|c| c.unit == first_unit) {
        first_unit.to_string()
    } else {
        "per channel".to_string()
    };
    let plot = plots::psd(index, &spectra.frequency_hz, &series, &spectra.settings);
    let section = PsdSection {
        frequency_hz: spectra.frequency_hz.clone(),
        channels,
        unit,
        settings: spectra.settings.clone(),
        warnings: spectra.warnings.clone(),
    };
    (section, plot)
}

/// The sampling and quality checks (`modalkit check` fields: `nyquist_hz`, `status`,
/// `findings`), and the warnings they add (reader warnings included once).
pub fn check(
    rec: &Recording,
    reader_warnings: &[Warning],
    time_domain: bool,
) -> Result<(CheckSection, Vec<Warning>), String> {
    let report = crate::sampling::check_recording(rec, &check_config(time_domain), reader_warnings)
        .map_err(|e| e.to_string())?;
    Ok(check_fields(&report, reader_warnings))
}

/// The checks' settings in a report: every check, on every channel; `time_domain` for a
/// free decay (log decrement needs more samples per cycle).
pub fn check_config(time_domain: bool) -> crate::sampling::CheckConfig {
    crate::sampling::CheckConfig {
        time_domain,
        ..Default::default()
    }
}

/// The `modalkit check` fields of a check report, and the warnings it adds.
pub fn check_fields(
    report: &crate::sampling::CheckReport,
    reader_warnings: &[Warning],
) -> (CheckSection, Vec<Warning>) {
    let warnings = crate::sampling::combined_warnings(reader_warnings, report);
    (
        CheckSection {
            sample_rate_hz: report.sample_rate_hz,
            nyquist_hz: report.nyquist_hz,
            status: report.status,
            channels: report.channels.clone(),
            findings: report.findings.clone(),
            settings: report.settings.clone(),
        },
        warnings,
    )
}

/// Free-decay damping of one channel (`damping::analyse_decay`): the `modalkit damping`
/// fields (natural and damped frequency, log decrement, zeta with its 95% interval, the fit)
/// and the plot of the record, the peaks used and the fitted envelope.
pub fn damping(
    index: usize,
    rec: &Recording,
    channel: usize,
    settings: &Settings,
) -> (super::Section<DampingSection>, Option<Plot>) {
    let Some(ch) = rec.channels.get(channel) else {
        return (
            super::Section::Failed {
                reason: "no such channel".into(),
            },
            None,
        );
    };
    let cfg = crate::damping::DecayConfig {
        band_hz: settings.damping_band_hz,
        ..Default::default()
    };
    match crate::damping::analyse_decay(&ch.samples, rec.sample_rate_hz, &cfg) {
        Ok(a) => {
            let plot = plots::damping(index, &a, &ch.label());
            (
                super::Section::Done(DampingSection {
                    analysis: a,
                    channel: ch.name.clone(),
                    unit: ch.unit.clone(),
                }),
                plot,
            )
        }
        Err(e) => (
            super::Section::Failed {
                reason: e.to_string(),
            },
            None,
        ),
    }
}

/// Most time rows of a report's spectrogram: more cannot be seen in a plot, and the rows
/// (which the spectrogram keeps) would otherwise grow with the record.
pub const SPECTROGRAM_MAX_ROWS: usize = 400;
/// Segment length of the spectrogram: the largest power of two giving this many segments
/// over the record, clamped to [`PSD_MIN_NPERSEG`]..=`SPECTROGRAM_MAX_NPERSEG`, trades time
/// resolution for frequency resolution evenly on records from seconds to minutes.
pub const SPECTROGRAM_TARGET_SEGMENTS: usize = 64;
/// Longest spectrogram segment, samples.
pub const SPECTROGRAM_MAX_NPERSEG: usize = 1024;

/// The spectrogram's segment length for a record of `samples` samples.
pub fn spectrogram_nperseg(samples: usize) -> usize {
    let target = (samples / SPECTROGRAM_TARGET_SEGMENTS).max(1);
    let pow2 = 1usize << (usize::BITS - 1 - target.leading_zeros());
    pow2.clamp(PSD_MIN_NPERSEG, SPECTROGRAM_MAX_NPERSEG)
        .min(samples.max(1))
}

/// The channel a recording's spectrogram shows: the first response (or decay) channel, else
/// the first channel.
pub fn spectrogram_channel(roles: &[super::Role]) -> usize {
    roles
        .iter()
        .position(|r| matches!(r, super::Role::Response | super::Role::Decay))
        .unwrap_or(0)
}

/// The spectrogram of one channel (`modalkit spectrogram` fields: `time_s`, `frequency_hz`,
/// `power` with one row per time). When the record has more segments than
/// [`SPECTROGRAM_MAX_ROWS`], each row is the Welch average of the segments in its stretch of
/// time (said in `settings.rows_averaged`), so memory stays bounded.
pub fn spectrogram(
    rec: &Recording,
    channel: usize,
    settings: &Settings,
) -> Result<(SpectrogramSection, crate::spectral::Spectrogram), String> {
    let ch = rec
        .channels
        .get(channel)
        .ok_or_else(|| "no channel to show".to_string())?;
    let mut rows = SpectrogramRows::new(
        rec.sample_rate_hz,
        &ch.unit,
        ch.samples.len() as u64,
        settings,
    )?;
    for block in ch.samples.chunks(BLOCK_FRAMES) {
        rows.push(block)?;
    }
    let (spec, rows_averaged) = rows.finish()?;
    Ok((spectrogram_fields(&ch.name, &spec, rows_averaged), spec))
}

/// The `modalkit spectrogram` fields of a report's spectrogram.
pub fn spectrogram_fields(
    channel: &str,
    spec: &crate::spectral::Spectrogram,
    rows_averaged: usize,
) -> SpectrogramSection {
    let st = &spec.settings;
    SpectrogramSection {
        channel: channel.to_string(),
        time_s: spec.time_s.clone(),
        frequency_hz: spec.frequency_hz.clone(),
        power: spec.power.clone(),
        unit: spec.unit.clone(),
        settings: SpectrogramSectionSettings {
            window: st.window.clone(),
            nperseg: st.nperseg,
            noverlap: st.noverlap,
            nfft: st.nfft,
            detrend: st.detrend,
            scaling: st.scaling,
            df_hz: st.df_hz,
            enbw_hz: st.enbw_hz,
            rows: spec.time_s.len(),
            rows_averaged,
        },
        warnings: spec.warnings.clone(),
    }
}

/// A report's spectrogram of one channel, fed block by block, holding at most
/// [`SPECTROGRAM_MAX_ROWS`] rows whatever the record length: with more segments than that,
/// each row is the Welch average of `rows_averaged` consecutive segments (a stretch of
/// `rows_averaged (nperseg - noverlap) + noverlap` samples; consecutive stretches share
/// `noverlap` samples, as consecutive segments do).
pub struct SpectrogramRows {
    fs: f64,
    cfg: WelchConfig,
    unit: String,
    rows: RowsKind,
}

enum RowsKind {
    /// Few enough segments: one row per segment.
    Segments(WelchAnalyzer),
    /// One row per stretch of `per_row` segments.
    Stretches {
        per_row: usize,
        /// Samples a stretch spans, and how far the next one starts after it.
        stretch: usize,
        advance: usize,
        current: WelchAnalyzer,
        /// First sample of the current stretch, and samples pushed into it.
        start: u64,
        filled: usize,
        /// The current stretch's last `noverlap` samples: the next stretch starts with them.
        carry: Vec<f64>,
        time_s: Vec<f64>,
        power: Vec<Vec<f64>>,
        last: Option<Box<crate::spectral::CrossSpectra>>,
    },
}

impl SpectrogramRows {
    /// Rows for a record of `frames` samples at `fs` of a channel in `unit`.
    pub fn new(fs: f64, unit: &str, frames: u64, settings: &Settings) -> Result<Self, String> {
        let window: WindowKind = settings
            .window
            .parse()
            .map_err(|e| format!("`window`: {e}"))?;
        let n = usize::try_from(frames).unwrap_or(usize::MAX);
        let nperseg = spectrogram_nperseg(n);
        let mut cfg = WelchConfig::new(nperseg);
        cfg.window = window;
        let noverlap = cfg.resolved_noverlap();
        let step = nperseg - noverlap;
        let segments = if n >= nperseg {
            (n - noverlap) / step
        } else {
            0
        };
        let units = [unit.to_string()];
        let rows = if segments <= SPECTROGRAM_MAX_ROWS {
            RowsKind::Segments(
                WelchAnalyzer::spectrogram(fs, &cfg)
                    .map_err(|e| e.to_string())?
                    .with_units(&units),
            )
        } else {
            let per_row = segments.div_ceil(SPECTROGRAM_MAX_ROWS);
            RowsKind::Stretches {
                per_row,
                stretch: per_row * step + noverlap,
                advance: per_row * step,
                current: Self::stretch_analyzer(fs, &cfg, unit)?,
                start: 0,
                filled: 0,
                carry: Vec::with_capacity(noverlap),
                time_s: Vec::new(),
                power: Vec::new(),
                last: None,
            }
        };
        Ok(SpectrogramRows {
            fs,
            cfg,
            unit: unit.to_string(),
            rows,
        })
    }

    fn stretch_analyzer(fs: f64, cfg: &WelchConfig, unit: &str) -> Result<WelchAnalyzer, String> {
        Ok(WelchAnalyzer::new(fs, 1, cfg)
            .map_err(|e| e.to_string())?
            .with_units(&[unit.to_string()]))
    }

    /// Pushes the next samples of the channel.
    pub fn push(&mut self, block: &[f64]) -> Result<(), String> {
        let (fs, cfg, unit) = (self.fs, &self.cfg, &self.unit);
        match &mut self.rows {
            RowsKind::Segments(a) => a.push(block).map_err(|e| e.to_string()),
            RowsKind::Stretches {
                stretch,
                advance,
                current,
                start,
                filled,
                carry,
                time_s,
                power,
                last,
                ..
            } => {
                let mut pos = 0;
                while pos < block.len() {
                    let take = (*stretch - *filled).min(block.len() - pos);
                    let piece = &block[pos..pos + take];
                    current.push(piece).map_err(|e| e.to_string())?;
                    if *filled + take > *advance {
                        carry.extend_from_slice(&piece[advance.saturating_sub(*filled)..]);
                    }
                    *filled += take;
                    pos += take;
                    if *filled == *stretch {
                        let next = Self::stretch_analyzer(fs, cfg, unit)?;
                        let done = std::mem::replace(current, next);
                        let cs = done.finish().map_err(|e| e.to_string())?;
                        time_s.push((2 * *start + *stretch as u64) as f64 / 2.0 / fs);
                        power.push(cs.auto.first().cloned().unwrap_or_default());
                        *last = Some(Box::new(cs));
                        *start += *advance as u64;
                        current.push(carry).map_err(|e| e.to_string())?;
                        *filled = carry.len();
                        carry.clear();
                    }
                }
                Ok(())
            }
        }
    }

    /// The spectrogram and how many segments each row averages.
    pub fn finish(self) -> Result<(crate::spectral::Spectrogram, usize), String> {
        match self.rows {
            RowsKind::Segments(a) => Ok((a.finish_spectrogram().map_err(|e| e.to_string())?, 1)),
            RowsKind::Stretches {
                per_row,
                current,
                start,
                filled,
                mut time_s,
                mut power,
                mut last,
                ..
            } => {
                // The last, shorter stretch holds whole segments too (or none).
                if current.segments() > 0 {
                    let cs = current.finish().map_err(|e| e.to_string())?;
                    time_s.push((2 * start + filled as u64) as f64 / 2.0 / self.fs);
                    power.push(cs.auto.first().cloned().unwrap_or_default());
                    last = Some(Box::new(cs));
                }
                let cs = *last.ok_or_else(|| "record shorter than one segment".to_string())?;
                let mut settings = cs.settings;
                settings.averages = power.len();
                Ok((
                    crate::spectral::Spectrogram {
                        time_s,
                        frequency_hz: cs.frequency_hz,
                        power,
                        unit: crate::spectral::auto_unit(&self.unit, self.cfg.scaling),
                        settings,
                        warnings: cs.warnings,
                    },
                    per_row,
                ))
            }
        }
    }
}

/// Default longest autocorrelation lag: a quarter of the record (beyond that fewer than 3/4 of
/// the samples overlap and the biased estimate fades), at most this many seconds.
pub const AUTOCORR_MAX_LAG_S: f64 = 2.0;
/// Default longest autocorrelation lag as a fraction of the record.
pub const AUTOCORR_RECORD_FRACTION: f64 = 0.25;

/// The autocorrelation of every channel, normalized to `R[0] = 1` (`coeff`) so channels of
/// different units share a plot (`modalkit autocorr` fields per channel).
pub fn autocorr(
    index: usize,
    rec: &Recording,
    settings: &Settings,
) -> Result<(AutocorrSection, Option<Plot>), String> {
    let fs = rec.sample_rate_hz;
    let max_lag_s = settings
        .max_lag_s
        .unwrap_or_else(|| (AUTOCORR_RECORD_FRACTION * rec.duration_s()).min(AUTOCORR_MAX_LAG_S));
    let max_lag = (max_lag_s * fs).round().max(1.0) as usize;
    let cfg = CorrelationConfig {
        normalization: Normalization::Coeff,
        max_lag: Some(max_lag),
        keep_mean: false,
    };
    let mut channels = Vec::new();
    let mut series = Vec::new();
    let mut lag_s = Vec::new();
    let mut used = None;
    for ch in &rec.channels {
        let r = autocorrelation(&ch.samples, fs, &cfg).map_err(|e| e.to_string())?;
        series.push((ch.label(), r.values.clone()));
        channels.push(AutocorrChannel {
            name: ch.name.clone(),
            autocorrelation: r.values,
        });
        lag_s = r.lag_s;
        used = Some(r.settings);
    }
    let used = used.ok_or_else(|| "no channels".to_string())?;
    let plot = plots::autocorr(index, &lag_s, &series);
    Ok((
        AutocorrSection {
            lag_s,
            channels,
            unit: "1",
            settings: AutocorrSectionSettings {
                normalization: used.normalization.name(),
                max_lag_s: used.max_lag_s,
                max_lag: used.max_lag,
                mean_removed: used.mean_removed,
                nfft: used.nfft,
            },
            excerpt: None,
        },
        plot,
    ))
}

/// A recording in memory as a [`FrameSource`], so the readers' one-pass summary (statistics
/// and clipping) runs on data that did not come from a file.
struct MemorySource<'a> {
    rec: &'a Recording,
    info: StreamInfo,
    pos: usize,
}

impl<'a> MemorySource<'a> {
    fn new(rec: &'a Recording) -> Self {
        // A recording made in memory (synthesized, joined) has no file format: CSV, as before.
        let format = Format::from_name(&rec.source.format).unwrap_or(Format::Csv);
        MemorySource {
            rec,
            info: StreamInfo {
                format,
                sample_rate_hz: rec.sample_rate_hz,
                channels: rec
                    .channels
                    .iter()
                    .map(|c| ChannelInfo {
                        name: c.name.clone(),
                        unit: c.unit.clone(),
                        full_scale: None,
                    })
                    .collect(),
                frames_hint: Some(rec.len() as u64),
                source: rec.source.clone(),
                metadata: rec.metadata.clone(),
            },
            pos: 0,
        }
    }
}

impl FrameSource for MemorySource<'_> {
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        let end = (self.pos + max_frames).min(self.rec.len());
        for (o, c) in out.iter_mut().zip(&self.rec.channels) {
            o.clear();
            o.extend_from_slice(&c.samples[self.pos..end]);
        }
        let n = end - self.pos;
        self.pos = end;
        Ok(n)
    }
    fn warnings(&self) -> Vec<Warning> {
        Vec::new()
    }
}

/// The readers' summary of a recording in memory (clipping at digital full scale is only
/// known when the summary comes from the file itself).
pub fn summarize_recording(rec: &Recording) -> Result<Summary, String> {
    io::summarize(&mut MemorySource::new(rec)).map_err(|e| e.to_string())
}

/// The `modalkit info` fields of a summary (`channels: [{name, unit, min, max, mean, rms, ...}]`
/// and the rest, see [`io::Summary::to_json`]), with the clipping rule's setting.
pub fn info_fields(s: &Summary) -> ChannelsSection {
    ChannelsSection::new(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::welch;

    #[test]
    fn spectrogram_rows_streamed_in_odd_blocks_are_welch_averages_of_their_stretches() {
        let fs = 1000.0;
        let n = 300_000;
        let x: Vec<f64> = (0..n)
            .map(|i| (0.013 * i as f64).sin() + (((i * 7919) % 97) as f64 - 48.0) / 50.0)
            .collect();
        let settings = Settings::new();
        let mut rows = SpectrogramRows::new(fs, "g", n as u64, &settings).unwrap();
        for block in x.chunks(12_345) {
            rows.push(block).unwrap();
        }
        let (spec, per_row) = rows.finish().unwrap();
        let nperseg = spectrogram_nperseg(n);
        let step = nperseg / 2;
        assert!(per_row > 1 && spec.power.len() <= SPECTROGRAM_MAX_ROWS);
        let stretch = per_row * step + nperseg / 2;
        let cfg = WelchConfig::new(nperseg);
        for (k, row) in spec.power.iter().enumerate() {
            let start = k * per_row * step;
            let end = (start + stretch).min(n);
            let want = welch(&x[start..end], fs, &cfg).unwrap();
            assert_eq!(row, &want.values, "row {k}");
            assert_eq!(spec.time_s[k], (start + end) as f64 / 2.0 / fs);
        }
        // Every whole segment is in some row: the last stretch reaches the last segment.
        let last_start = (spec.power.len() - 1) * per_row * step;
        assert!(n - last_start < stretch + per_row * step);
        assert!(n - last_start >= nperseg);
    }

    #[test]
    fn min_max_decimation_fed_in_blocks_equals_the_whole() {
        let x: Vec<f64> = (0..100_003)
            .map(|i| ((i * 7919) % 1013) as f64 - 500.0)
            .collect();
        // Reference: per bucket [b n / B, (b + 1) n / B), the first minimum and first
        // maximum in time order.
        let (n, buckets) = (x.len(), 1000);
        let mut whole = (Vec::new(), Vec::new());
        for b in 0..buckets {
            let (lo, hi) = (b * n / buckets, (b + 1) * n / buckets);
            let chunk = &x[lo..hi];
            let imin = (0..chunk.len()).fold(0, |m, i| if chunk[i] < chunk[m] { i } else { m });
            let imax = (0..chunk.len()).fold(0, |m, i| if chunk[i] > chunk[m] { i } else { m });
            for i in [imin.min(imax), imin.max(imax)] {
                whole.0.push((lo + i) as f64 / 100.0);
                whole.1.push(chunk[i]);
            }
        }
        assert_eq!(plots::min_max_decimate(&x, 100.0, buckets), whole);
        let mut d = plots::MinMaxDecimator::new(x.len() as u64, 100.0, 1000);
        for b in x.chunks(777) {
            d.push(b);
        }
        assert_eq!(d.finish(), whole);
        assert_eq!(whole.0.len(), 2000);
    }
}
