//! The spectra the checks look at, computed while streaming.
//!
//! - The **fine** spectrum (lines, mains hum): a Welch PSD with lines about
//!   [`SPECTRAL_TARGET_DF_HZ`](super::thresholds::SPECTRAL_TARGET_DF_HZ) apart. Above [`DECIMATE_ABOVE_HZ`] it is computed on the record
//!   decimated by `D = floor(fs / MAINS_DECIMATED_FS_HZ)` through [`DECIMATION_STAGES`] cascaded
//!   length-`D` moving averages (their droop is divided out), which keeps the mains band
//!   (up to 600 Hz) and costs a fraction of a full-rate transform.
//! - The **band** spectrum (energy near fs/2): the fine one when there is no decimation, else a
//!   full-rate Welch PSD with at most [`BAND_NPERSEG_MAX`] samples per segment.
//! - The **short-window** spectra (is a line steady?): periodograms of
//!   [`STEADY_WINDOW_S`]-long windows at the fine spectrum's rate; at the bins where mains lines
//!   can be, the lobe power (5 bins) and the same at two control positions either side are
//!   accumulated (sums and sums of squares) so memory stays bounded.

use super::SamplingError;
use super::thresholds::{
    LINE_GUARD_BINS, LINE_POWER_HALF_WIDTH_BINS, MAINS_DEVIATION_FRACTION, MAINS_HZ,
    MAINS_MAX_FLUCTUATION, MAINS_MAX_HZ, MAINS_MIN_STEADY_SHARE, SPECTRAL_MIN_NPERSEG,
    SPECTRAL_MIN_SAMPLES, SPECTRAL_TARGET_DF_HZ, STRETCH_MIN_ABOVE_FLOOR,
};
use crate::spectral::{WelchAnalyzer, WelchConfig};

/// The decimated rate the fine spectrum is computed at (at least): the mains band (600 Hz and
/// its neighbourhood, up to 0.2 of this rate) is then attenuated by the moving averages' droop
/// by under 2.5 dB (divided out) and what folds onto it from above by 60 dB or more.
pub const MAINS_DECIMATED_FS_HZ: f64 = 3200.0;
/// Records sampled below twice [`MAINS_DECIMATED_FS_HZ`] are not decimated.
pub const DECIMATE_ABOVE_HZ: f64 = 2.0 * MAINS_DECIMATED_FS_HZ;
/// Cascaded moving averages of the decimator (a CIC filter of this order).
pub const DECIMATION_STAGES: usize = 5;
/// Longest segment of the full-rate band spectrum (energy near fs/2 needs no fine lines; a
/// short segment keeps the transform in cache).
pub const BAND_NPERSEG_MAX: usize = 1024;
/// The band spectrum's segments do not overlap: at full rate its transforms are most of the
/// checks' cost, and the near-Nyquist measures (shares and median levels over many segments)
/// do not need the overlap's extra averages.
const BAND_NOVERLAP: usize = 0;
/// Length of the short windows the steadiness of a line is judged on (rounded up to a power of
/// two of samples): short against the time between hammer hits, so a struck mode's decay shows.
pub const STEADY_WINDOW_S: f64 = 0.25;
/// Short windows analysed per analyser before its windows are folded into the sums (bounds
/// the memory, whatever the record length).
const STEADY_EPOCH_WINDOWS: usize = 64;
/// Fewest short windows to judge steadiness on; with fewer a line is taken as steady.
pub const STEADY_MIN_WINDOWS: usize = 8;
/// Steadiness is also judged stretch by stretch, over stretches this long (rounded to whole
/// short windows): long enough for a few dozen windows, short enough that the part of a
/// record after a single impact's decay has died away makes most of the stretches.
pub const STEADY_STRETCH_S: f64 = 5.0;
/// Control positions sit this many bins either side of a candidate bin: clear of its lobe and
/// guard bins.
const CONTROL_OFFSET_BINS: usize = LINE_GUARD_BINS + 2 * LINE_POWER_HALF_WIDTH_BINS + 1;

fn spectral(e: impl std::fmt::Display) -> SamplingError {
    SamplingError::Spectral(e.to_string())
}

/// Decimation by `factor` through `DECIMATION_STAGES` cascaded moving averages, as one FIR
/// (the moving average convolved with itself), evaluated only at the kept samples.
struct Decimator {
    factor: usize,
    taps: Vec<f64>,
    /// Per channel: samples not yet consumed (from absolute index `start`).
    held: Vec<Vec<f64>>,
    out: Vec<Vec<f64>>,
}

impl Decimator {
    fn new(factor: usize, channels: usize) -> Self {
        let mut taps = vec![1.0];
        for _ in 0..DECIMATION_STAGES {
            let mut next = vec![0.0; taps.len() + factor - 1];
            for (i, t) in taps.iter().enumerate() {
                for v in next.iter_mut().skip(i).take(factor) {
                    *v += t / factor as f64;
                }
            }
            taps = next;
        }
        Decimator {
            factor,
            taps,
            held: vec![Vec::new(); channels],
            out: vec![Vec::new(); channels],
        }
    }

    /// Power gain |H(f)|^2 of the filter at `f` (input rate `fs`).
    fn power_gain(&self, f: f64, fs: f64) -> f64 {
        let x = std::f64::consts::PI * f / fs;
        let d = self.factor as f64;
        let one = if x.sin().abs() < 1e-12 {
            1.0
        } else {
            (d * x).sin() / (d * x.sin())
        };
        one.powi(2 * DECIMATION_STAGES as i32)
    }

    /// Decimates one block per channel into `self.out`.
    fn push<S: AsRef<[f64]>>(&mut self, blocks: &[S]) {
        let (l, d) = (self.taps.len(), self.factor);
        for ((held, out), b) in self.held.iter_mut().zip(&mut self.out).zip(blocks) {
            held.extend_from_slice(b.as_ref());
            out.clear();
            let mut start = 0;
            while start + l <= held.len() {
                out.push(dot(&held[start..start + l], &self.taps));
                start += d;
            }
            held.drain(..start.min(held.len()));
        }
    }
}

/// Dot product with independent partial sums (vectorizes).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    const LANES: usize = 8;
    let mut acc = [0.0; LANES];
    let ca = a.chunks_exact(LANES);
    let cb = b.chunks_exact(LANES);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    acc.iter().sum::<f64>() + ra.iter().zip(rb).map(|(x, y)| x * y).sum::<f64>()
}

/// Sums and sums of squares of the lobe power at one candidate bin and at its two controls,
/// over some short windows.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    windows: f64,
    line: (f64, f64),
    below: Option<(f64, f64)>,
    above: Option<(f64, f64)>,
}

impl Sums {
    fn add(&mut self, line: f64, below: Option<f64>, above: Option<f64>) {
        self.windows += 1.0;
        self.line.0 += line;
        self.line.1 += line * line;
        for (acc, v) in [(&mut self.below, below), (&mut self.above, above)] {
            if let Some(v) = v {
                let e = acc.get_or_insert((0.0, 0.0));
                e.0 += v;
                e.1 += v * v;
            }
        }
    }

    /// The fluctuation (see [`Steadiness::fluctuation`]) and the mean line lobe over the
    /// larger control mean; `None` with fewer than [`STEADY_MIN_WINDOWS`] windows or no
    /// control.
    fn judge(&self) -> Option<(f64, f64)> {
        let n = self.windows;
        if n < STEADY_MIN_WINDOWS as f64 {
            return None;
        }
        let var = |(sum, sq): (f64, f64)| (sq / n - (sum / n).powi(2)).max(0.0);
        let controls: Vec<(f64, f64)> = [self.below, self.above].into_iter().flatten().collect();
        if controls.is_empty() {
            return None;
        }
        let control_var = controls.iter().map(|&c| var(c)).fold(0.0, f64::max);
        let control_mean = controls.iter().map(|c| c.0 / n).fold(0.0, f64::max);
        let lobe_bins = (2 * LINE_POWER_HALF_WIDTH_BINS + 1) as f64;
        let line_mean = self.line.0 / n;
        let excess = (line_mean - control_mean).max(0.0);
        let expected = control_var + 2.0 * excess * control_mean / lobe_bins;
        let fluctuation = if expected > 0.0 {
            var(self.line) / expected
        } else if var(self.line) > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        let above_floor = if control_mean > 0.0 {
            line_mean / control_mean
        } else if line_mean > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        Some((fluctuation, above_floor))
    }
}

/// The short-window sums of one candidate bin: over the whole record, and over the current
/// stretch of [`STEADY_STRETCH_S`] with the count of stretches so far and of those in which
/// the line was steady and stood above its local floor.
#[derive(Debug, Clone, Default)]
struct BinStats {
    bin: usize,
    whole: Sums,
    part: Sums,
    stretches: usize,
    steady_stretches: usize,
}

impl BinStats {
    /// Judges the current stretch (when it has enough windows) and starts the next.
    fn close_stretch(&mut self) {
        if let Some((fluctuation, above_floor)) = self.part.judge() {
            self.stretches += 1;
            if fluctuation <= MAINS_MAX_FLUCTUATION && above_floor >= STRETCH_MIN_ABOVE_FLOOR {
                self.steady_stretches += 1;
            }
        }
        self.part = Sums::default();
    }
}

/// How steady a line is: its lobe power's variance over the short windows against what noise
/// (measured at the control positions) and the line-noise cross term would give, over the
/// whole record and stretch by stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Steadiness {
    /// Var(line lobe power) / (largest control variance + 2 x line power x background per
    /// bin) over the whole record: about 1 (up to 2 or 3) for a steady line in noise, far
    /// above for a struck mode.
    pub fluctuation: f64,
    /// Short windows judged on.
    pub windows: usize,
    /// Stretches of [`STEADY_STRETCH_S`] judged (those with enough windows).
    pub stretches: usize,
    /// Stretches in which the line was steady (fluctuation at most
    /// [`MAINS_MAX_FLUCTUATION`]) and stood [`STRETCH_MIN_ABOVE_FLOOR`] times above its
    /// local floor: a steady hum beside a mode that rings and dies away after one impact is
    /// steady in most stretches though not over the whole record.
    pub steady_stretches: usize,
}

impl Steadiness {
    /// Steady over the whole record, or in at least [`MAINS_MIN_STEADY_SHARE`] of two or
    /// more stretches.
    pub fn is_steady(&self) -> bool {
        self.fluctuation <= MAINS_MAX_FLUCTUATION
            || (self.stretches >= 2
                && self.steady_stretches as f64 >= MAINS_MIN_STEADY_SHARE * self.stretches as f64)
    }
}

/// Short-window periodograms of one channel, folded into [`BinStats`] epoch by epoch.
struct SteadyTracker {
    fs: f64,
    cfg: WelchConfig,
    analyzer: Option<WelchAnalyzer>,
    /// Samples pushed into the current analyzer and its length in samples.
    pushed: usize,
    epoch_len: usize,
    /// The last `noverlap` samples pushed: the next epoch's first half window.
    recent: Vec<f64>,
    stats: Vec<BinStats>,
    /// Short windows folded so far, and per stretch.
    windows: usize,
    stretch_windows: usize,
    /// Per-bin power correction (the decimator's droop), indexed by bin.
    correction: Vec<f64>,
}

impl SteadyTracker {
    fn new(fs: f64, correction: impl Fn(f64) -> f64) -> Result<Self, SamplingError> {
        let nperseg = ((fs * STEADY_WINDOW_S).ceil() as usize)
            .next_power_of_two()
            .max(16);
        let cfg = WelchConfig::new(nperseg);
        let df = fs / nperseg as f64;
        let nbins = nperseg / 2 + 1;
        let step = nperseg - cfg.resolved_noverlap();
        let mut bins = Vec::new();
        for base in MAINS_HZ {
            let mut h = 1.0;
            while base * h <= MAINS_MAX_HZ + 0.5 * base {
                let f = base * h;
                let tol = MAINS_DEVIATION_FRACTION * f + df;
                let lo = ((f - tol) / df).floor().max(1.0) as usize;
                let hi = ((f + tol) / df).ceil() as usize;
                bins.extend(lo..=hi);
                h += 1.0;
            }
        }
        bins.sort_unstable();
        bins.dedup();
        let w = LINE_POWER_HALF_WIDTH_BINS;
        let stats = bins
            .into_iter()
            .filter(|&k| k > w && k + w < nbins)
            .map(|k| BinStats {
                bin: k,
                ..BinStats::default()
            })
            .collect();
        Ok(SteadyTracker {
            fs,
            analyzer: None,
            pushed: 0,
            epoch_len: nperseg + (STEADY_EPOCH_WINDOWS - 1) * step,
            recent: Vec::new(),
            stats,
            correction: (0..nbins).map(|k| correction(k as f64 * df)).collect(),
            windows: 0,
            stretch_windows: ((STEADY_STRETCH_S * fs / step as f64).round() as usize).max(1),
            cfg,
        })
    }

    fn push(&mut self, mut x: &[f64]) -> Result<(), SamplingError> {
        let noverlap = self.cfg.resolved_noverlap();
        while !x.is_empty() {
            if self.analyzer.is_none() {
                let mut a = WelchAnalyzer::spectrogram(self.fs, &self.cfg).map_err(spectral)?;
                if !self.recent.is_empty() {
                    a.push(&self.recent).map_err(spectral)?;
                }
                self.pushed = self.recent.len();
                self.analyzer = Some(a);
            }
            let take = (self.epoch_len - self.pushed).min(x.len());
            let (now, rest) = x.split_at(take);
            if let Some(a) = &mut self.analyzer {
                a.push(now).map_err(spectral)?;
            }
            self.pushed += take;
            self.recent.extend_from_slice(now);
            let extra = self.recent.len().saturating_sub(noverlap);
            self.recent.drain(..extra);
            x = rest;
            if self.pushed == self.epoch_len {
                self.fold()?;
            }
        }
        Ok(())
    }

    /// Folds the current analyzer's windows into the sums.
    fn fold(&mut self) -> Result<(), SamplingError> {
        let Some(a) = self.analyzer.take() else {
            return Ok(());
        };
        if a.segments() == 0 {
            return Ok(());
        }
        let sg = a.finish_spectrogram().map_err(spectral)?;
        let w = LINE_POWER_HALF_WIDTH_BINS;
        for row in &sg.power {
            let lobe = |k: usize| -> Option<f64> {
                let lo = k.checked_sub(w).filter(|&lo| lo >= 1)?;
                let c = self.correction.get(k).copied().unwrap_or(1.0);
                row.get(lo..=k + w).map(|p| p.iter().sum::<f64>() / c)
            };
            for s in &mut self.stats {
                let Some(line) = lobe(s.bin) else {
                    continue;
                };
                let below = s.bin.checked_sub(CONTROL_OFFSET_BINS).and_then(lobe);
                let above = lobe(s.bin + CONTROL_OFFSET_BINS);
                s.whole.add(line, below, above);
                s.part.add(line, below, above);
            }
            self.windows += 1;
            if self.windows.is_multiple_of(self.stretch_windows) {
                for s in &mut self.stats {
                    s.close_stretch();
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SamplingError> {
        self.fold()?;
        // The last, partial stretch counts when it has enough windows (see `Sums::judge`).
        for s in &mut self.stats {
            s.close_stretch();
        }
        Ok(())
    }

    /// The steadiness of a line at `f` Hz (its nearest candidate bin).
    fn steadiness(&self, f: f64) -> Option<Steadiness> {
        let df = self.fs / self.cfg.nperseg as f64;
        let k = (f / df).round() as usize;
        let s = self.stats.iter().find(|s| s.bin == k)?;
        let (fluctuation, _) = s.whole.judge()?;
        Some(Steadiness {
            fluctuation,
            windows: s.whole.windows as usize,
            stretches: s.stretches,
            steady_stretches: s.steady_stretches,
        })
    }
}

/// One channel's spectra, finished.
pub(crate) struct ChannelSpectra {
    /// Fine PSD (droop corrected), its line spacing and its Nyquist frequency.
    pub fine: Vec<f64>,
    pub fine_df: f64,
    pub fine_nyquist: f64,
    /// Band PSD and its line spacing (the fine one when not decimated).
    pub band: Vec<f64>,
    pub band_df: f64,
    /// Total power: the fine spectrum up to where the band spectrum takes over.
    pub total: f64,
    steady: SteadyTracker,
}

impl ChannelSpectra {
    /// How steady a line at `f` is, when there were enough short windows to tell.
    pub fn steadiness(&self, f: f64) -> Option<Steadiness> {
        self.steady.steadiness(f)
    }
}

/// The check spectra of all checked channels.
pub(crate) struct CheckSpectra {
    fs: f64,
    decimator: Option<Decimator>,
    fine: WelchAnalyzer,
    fine_nperseg: usize,
    band: Option<(WelchAnalyzer, usize)>,
    steady: Vec<SteadyTracker>,
}

impl CheckSpectra {
    /// The decimation factor at `fs` and the decimator's filter length.
    fn decimation(fs: f64) -> (usize, usize) {
        let factor = if fs >= DECIMATE_ABOVE_HZ {
            (fs / MAINS_DECIMATED_FS_HZ).floor() as usize
        } else {
            1
        };
        (factor, DECIMATION_STAGES * (factor - 1) + 1)
    }

    /// Samples the fine spectrum gets from `n` at `fs` (the decimator needs a whole filter
    /// length of input for its first output).
    fn fine_len(n: usize, fs: f64) -> usize {
        let (factor, taps) = Self::decimation(fs);
        (n + 1).saturating_sub(taps) / factor
    }

    /// The record length from which the settings no longer depend on it: a stream of unknown
    /// length can start the spectra once it has this many samples.
    pub fn settled_len(fs: f64) -> usize {
        let (factor, taps) = Self::decimation(fs);
        let fine = 2 * wanted_nperseg(fs / factor as f64) * factor + taps - 1;
        fine.max(2 * BAND_NPERSEG_MAX)
    }

    /// Spectra for `channels` channels of a record of `n` samples at `fs`; `None` when too
    /// short for spectral checks.
    pub fn new(fs: f64, channels: usize, n: usize) -> Result<Option<Self>, SamplingError> {
        let (factor, _) = Self::decimation(fs);
        let fs_fine = fs / factor as f64;
        let Some(fine_nperseg) = check_nperseg(Self::fine_len(n, fs), fs_fine) else {
            return Ok(None);
        };
        let decimator = (factor > 1).then(|| Decimator::new(factor, channels));
        let band = match decimator {
            Some(_) => {
                let nperseg = check_nperseg(n, fs)
                    .unwrap_or(BAND_NPERSEG_MAX)
                    .min(BAND_NPERSEG_MAX);
                let cfg = WelchConfig {
                    noverlap: Some(BAND_NOVERLAP),
                    ..WelchConfig::new(nperseg)
                };
                let a = WelchAnalyzer::new(fs, channels, &cfg).map_err(spectral)?;
                Some((a, nperseg))
            }
            None => None,
        };
        let correction = |f: f64| {
            decimator
                .as_ref()
                .map_or(1.0, |d| d.power_gain(f, fs).max(f64::MIN_POSITIVE))
        };
        let steady = (0..channels)
            .map(|_| SteadyTracker::new(fs_fine, correction))
            .collect::<Result<Vec<_>, _>>()?;
        let fine = WelchAnalyzer::new(fs_fine, channels, &WelchConfig::new(fine_nperseg))
            .map_err(spectral)?;
        Ok(Some(CheckSpectra {
            fs,
            decimator,
            fine,
            fine_nperseg,
            band,
            steady,
        }))
    }

    pub fn push<S: AsRef<[f64]>>(&mut self, blocks: &[S]) -> Result<(), SamplingError> {
        if let Some((band, _)) = &mut self.band {
            band.push_channels(blocks).map_err(spectral)?;
        }
        match &mut self.decimator {
            Some(d) => {
                d.push(blocks);
                self.fine.push_channels(&d.out).map_err(spectral)?;
                for (t, x) in self.steady.iter_mut().zip(&d.out) {
                    t.push(x)?;
                }
            }
            None => {
                self.fine.push_channels(blocks).map_err(spectral)?;
                for (t, x) in self.steady.iter_mut().zip(blocks) {
                    t.push(x.as_ref())?;
                }
            }
        }
        Ok(())
    }

    /// The finished spectra per channel and their settings; `None` when not even one segment
    /// was complete.
    pub fn finish(self) -> Result<Option<(Vec<ChannelSpectra>, CheckSpectrum)>, SamplingError> {
        if self.fine.segments() == 0 {
            return Ok(None);
        }
        let fs = self.fs;
        let fine = self.fine.finish().map_err(spectral)?;
        let fine_df = fine.settings.df_hz;
        let fs_fine = fine.settings.sample_rate_hz;
        let factor = self.decimator.as_ref().map_or(1, |d| d.factor);
        let band = match self.band {
            Some((a, nperseg)) if a.segments() > 0 => {
                Some((a.finish().map_err(spectral)?, nperseg))
            }
            _ => None,
        };
        let settings = CheckSpectrum {
            window: fine.settings.window.clone(),
            nperseg: self.fine_nperseg,
            averages: fine.settings.averages,
            df_hz: fine_df,
            decimation: factor,
            band_nperseg: band.as_ref().map_or(self.fine_nperseg, |b| b.1),
            band_averages: band
                .as_ref()
                .map_or(fine.settings.averages, |b| b.0.settings.averages),
            steady_nperseg: self.steady.first().map_or(0, |t| t.cfg.nperseg),
        };
        // The fine spectrum is trusted up to where the decimator's droop is small; above, the
        // band spectrum gives the power.
        let split_hz = 0.2 * fs_fine;
        let mut out = Vec::with_capacity(fine.auto.len());
        for (c, (mut p, mut steady)) in fine.auto.into_iter().zip(self.steady).enumerate() {
            steady.finish()?;
            if let Some(d) = &self.decimator {
                for (k, v) in p.iter_mut().enumerate() {
                    *v /= d.power_gain(k as f64 * fine_df, fs).max(f64::MIN_POSITIVE);
                }
            }
            let (band_p, band_df) = match &band {
                Some((cs, _)) => (
                    cs.auto.get(c).cloned().unwrap_or_default(),
                    cs.settings.df_hz,
                ),
                None => (p.clone(), fine_df),
            };
            let total = if band.is_some() {
                let below: f64 = p
                    .iter()
                    .enumerate()
                    .take_while(|(k, _)| (*k as f64) * fine_df < split_hz)
                    .map(|(_, v)| v)
                    .sum::<f64>()
                    * fine_df;
                let above: f64 = band_p
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| (*k as f64) * band_df >= split_hz)
                    .map(|(_, v)| v)
                    .sum::<f64>()
                    * band_df;
                below + above
            } else {
                p.iter().sum::<f64>() * fine_df
            };
            out.push(ChannelSpectra {
                fine: p,
                fine_df,
                fine_nyquist: fs_fine / 2.0,
                band: band_p,
                band_df,
                total,
                steady,
            });
        }
        Ok(Some((out, settings)))
    }
}

/// The spectrum the spectral checks used (one per channel, same settings for all).
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct CheckSpectrum {
    /// The fine spectrum (lines, mains hum): window, segment length, segments averaged and
    /// line spacing, at the record's rate divided by `decimation`.
    pub window: String,
    /// Segment length of the fine spectrum, samples.
    pub nperseg: usize,
    /// Segments averaged in the fine spectrum.
    pub averages: usize,
    /// Line spacing of the fine spectrum, Hz.
    pub df_hz: f64,
    /// 1, or the factor the record was decimated by for the fine spectrum (above 6.4 kS/s).
    pub decimation: usize,
    /// The full-rate spectrum the near-Nyquist check uses (the fine one when not decimated).
    pub band_nperseg: usize,
    /// Segments averaged in the full-rate spectrum.
    pub band_averages: usize,
    /// Segment length of the short windows a mains line's steadiness is judged on.
    pub steady_nperseg: usize,
}

/// The segment length the check spectrum wants at `fs`: line spacing near
/// [`SPECTRAL_TARGET_DF_HZ`], rounded up to a power of two.
pub(crate) fn wanted_nperseg(fs: f64) -> usize {
    let wanted = (fs / SPECTRAL_TARGET_DF_HZ).ceil();
    if wanted >= (1u64 << 40) as f64 {
        1 << 40
    } else {
        (wanted as usize).next_power_of_two()
    }
}

/// Segment length of the check spectrum: a power of two with line spacing near
/// [`SPECTRAL_TARGET_DF_HZ`], at most half the record (three or more averages).
pub(crate) fn check_nperseg(n: usize, fs: f64) -> Option<usize> {
    if n < SPECTRAL_MIN_SAMPLES {
        return None;
    }
    let longest = prev_power_of_two(n / 2);
    Some(longest.min(wanted_nperseg(fs)).max(SPECTRAL_MIN_NPERSEG))
}

fn prev_power_of_two(n: usize) -> usize {
    if n == 0 {
        0
    } else {
        1 << (usize::BITS - 1 - n.leading_zeros())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimator_passes_dc_and_its_droop_matches_a_tone() {
        let (fs, factor) = (51200.0, 16);
        let mut d = Decimator::new(factor, 1);
        assert!((d.taps.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((d.power_gain(0.0, fs) - 1.0).abs() < 1e-12);
        // A 600 Hz tone through the decimator: its power is scaled by the predicted gain.
        let f = 600.0;
        let x: Vec<f64> = (0..200_000)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin())
            .collect();
        d.push(&[&x]);
        let y = &d.out[0][100..];
        let power = y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64;
        let gain = d.power_gain(f, fs);
        assert!(
            (power / 0.5 - gain).abs() < 1e-3 * gain,
            "{power} vs {gain}"
        );
        assert!(gain > 0.5, "the mains band is kept: {gain}");
    }

    #[test]
    fn a_struck_mode_fluctuates_and_a_steady_line_does_not() {
        let fs = 3200.0;
        let n = (20.0 * fs) as usize;
        let wn = 2.0 * std::f64::consts::PI * 180.0;
        let mut s = 1u64;
        let mut noise = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            1e-3 * ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        let struck: Vec<f64> = (0..n)
            .map(|i| {
                let t = (i as f64 / fs) % 1.28;
                (-0.01 * wn * t).exp() * (wn * t).sin() + noise()
            })
            .collect();
        let steady: Vec<f64> = (0..n)
            .map(|i| 0.01 * (wn * i as f64 / fs).sin() + noise())
            .collect();
        for (x, loud) in [(struck, true), (steady, false)] {
            let mut sp = CheckSpectra::new(fs, 1, n).unwrap().unwrap();
            sp.push(&[&x]).unwrap();
            let (spectra, _) = sp.finish().unwrap().unwrap();
            let st = spectra[0].steadiness(180.0).unwrap();
            assert!(st.windows >= STEADY_MIN_WINDOWS);
            if loud {
                assert!(st.fluctuation > 50.0, "{st:?}");
            } else {
                assert!(st.fluctuation < 3.0, "{st:?}");
            }
        }
    }
    #[test]
    fn nperseg_keeps_three_averages_and_fine_lines() {
        assert_eq!(check_nperseg(4096, 1280.0), Some(2048));
        assert_eq!(check_nperseg(1_000_000, 1000.0), Some(4096));
        assert_eq!(check_nperseg(100, 1000.0), None);
        assert_eq!(check_nperseg(300, 1e6), Some(128));
    }
}
