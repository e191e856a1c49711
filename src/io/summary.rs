//! Per-channel statistics and clipping of a stream, in one pass with memory independent of the
//! record length (what `modalkit info` shows).

use super::{DEFAULT_BLOCK_FRAMES, Format, FrameSource, IoError};
use crate::{Source, Warning};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// Samples stuck at the record's extreme value for at least this many consecutive samples are
/// counted as clipped. Two equal extremes in a row happen in clean, heavily oversampled
/// integer data (the peak of a slow sine spans several codes' worth of samples), three in a
/// row much less often; a clipped acquisition shows long runs.
pub const CLIP_MIN_RUN: u64 = 3;

/// Where the encoding's full scale is known (integer WAV), a flat run counts as clipping only
/// at or beyond this fraction of it: clipping is at or near full scale. A sine at half scale
/// in an 8-bit file sits at its top code for many samples in a row without being clipped.
pub const NEAR_FULL_SCALE: f64 = 0.9;

/// True when `level` is at or beyond [`NEAR_FULL_SCALE`] of `limit` (a full-scale value,
/// on the same side of zero).
///
/// ```
/// use modalkit::io::near_full_scale;
/// assert!(near_full_scale(0.99, 1.0) && near_full_scale(-1.0, -1.0));
/// assert!(!near_full_scale(0.5, 0.992) && !near_full_scale(-0.5, -1.0));
/// ```
pub fn near_full_scale(level: f64, limit: f64) -> bool {
    if limit >= 0.0 {
        level >= NEAR_FULL_SCALE * limit
    } else {
        level <= NEAR_FULL_SCALE * limit
    }
}

/// How a channel is clipped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Clipping {
    /// Samples at digital full scale (integer WAV only).
    pub at_full_scale: u64,
    /// Runs of at least [`CLIP_MIN_RUN`] samples stuck at the record's maximum or minimum.
    pub stuck_runs: u64,
    /// Samples in those runs.
    pub stuck_samples: u64,
    /// Longest run of samples at the maximum or minimum.
    pub longest_run: u64,
}

/// Statistics of one channel; in JSON a value that is not finite is null.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ChannelSummary {
    /// Channel name.
    pub name: String,
    /// Channel unit (empty where unknown).
    pub unit: String,
    /// Smallest sample.
    #[schemars(with = "Option<f64>")]
    pub min: f64,
    /// Largest sample.
    #[schemars(with = "Option<f64>")]
    pub max: f64,
    /// Mean.
    #[schemars(with = "Option<f64>")]
    pub mean: f64,
    /// Root mean square (DC included).
    #[schemars(with = "Option<f64>")]
    pub rms: f64,
    /// Standard deviation (population, i.e. the AC rms).
    #[schemars(with = "Option<f64>")]
    pub std: f64,
    /// Largest absolute value.
    #[schemars(with = "Option<f64>")]
    pub peak: f64,
    /// peak / rms; `None` for an all-zero channel.
    pub crest_factor: Option<f64>,
    /// Clipped samples: at digital full scale, or in runs stuck at the record's extremes
    /// (counted once).
    pub clipped_samples: u64,
    /// How the clipped samples are clipped.
    pub clipping: Clipping,
}

/// What `info` reports about a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The format read.
    pub format: Format,
    /// Sample rate, Hz (NaN for a UFF file without time data).
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub samples: u64,
    /// Record length, s.
    pub duration_s: f64,
    /// Statistics of each channel.
    pub channels: Vec<ChannelSummary>,
    /// Where the recording came from.
    pub source: Source,
    /// `key: value` metadata from the file.
    pub metadata: Vec<(String, String)>,
    /// The reader's warnings.
    pub warnings: Vec<Warning>,
}

impl Summary {
    /// The `modalkit info` JSON fields: format, description, sample_rate_hz, samples,
    /// duration_s, channels `[{name, unit, min, max, mean, rms, std, peak, crest_factor,
    /// clipped_samples, clipping}]` and metadata.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self.json_view()).expect("numbers and strings serialize")
    }

    /// The borrowed view [`Summary::to_json`] serializes.
    pub fn json_view(&self) -> SummaryView<'_> {
        SummaryView {
            format: self.format.name(),
            description: &self.source.description,
            sample_rate_hz: self.sample_rate_hz,
            samples: self.samples,
            duration_s: self.duration_s,
            channels: &self.channels,
            metadata: self
                .metadata
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect(),
        }
    }
}

/// The JSON fields of a [`Summary`] (the body of an `info` document). A value that is not
/// finite (the sample rate of a UFF file without time data) is written as null.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SummaryView<'a> {
    /// The format read: `csv`, `wav`, `uff`, ...
    pub format: &'static str,
    /// What the source is, in words.
    pub description: &'a str,
    /// Sample rate, Hz (null when the file has no time data).
    #[schemars(with = "Option<f64>")]
    pub sample_rate_hz: f64,
    /// Samples per channel.
    pub samples: u64,
    /// Record length, s (null when the file has no time data).
    #[schemars(with = "Option<f64>")]
    pub duration_s: f64,
    /// Statistics and clipping of each channel.
    pub channels: &'a [ChannelSummary],
    /// The file's key-value metadata (the last value of a repeated key).
    pub metadata: BTreeMap<&'a str, &'a str>,
}

/// Tracks runs at the largest value seen so far (the minimum is tracked on negated values).
#[derive(Debug, Clone)]
struct Extreme {
    value: f64,
    run: u64,
    stuck_samples: u64,
    stuck_runs: u64,
    longest: u64,
}

impl Extreme {
    fn new() -> Self {
        Extreme {
            value: f64::NEG_INFINITY,
            run: 0,
            stuck_samples: 0,
            stuck_runs: 0,
            longest: 0,
        }
    }

    #[inline]
    fn push(&mut self, x: f64) {
        if x > self.value {
            // A new extreme: earlier runs were not at the record's extreme after all.
            *self = Extreme {
                value: x,
                run: 1,
                stuck_samples: 0,
                stuck_runs: 0,
                longest: 1,
            };
        } else if x == self.value {
            self.run += 1;
            if self.run == CLIP_MIN_RUN {
                self.stuck_samples += CLIP_MIN_RUN;
                self.stuck_runs += 1;
            } else if self.run > CLIP_MIN_RUN {
                self.stuck_samples += 1;
            }
            self.longest = self.longest.max(self.run);
        } else {
            self.run = 0;
        }
    }
}

/// Running statistics of one channel.
#[derive(Debug, Clone)]
struct Accumulator {
    n: u64,
    mean: f64,
    /// Sum of squared deviations from the mean (merged block by block, Chan et al.).
    m2: f64,
    high: Extreme,
    low: Extreme,
    full_scale: Option<(f64, f64)>,
    at_full_scale: u64,
}

impl Accumulator {
    fn new(full_scale: Option<(f64, f64)>) -> Self {
        Accumulator {
            n: 0,
            mean: 0.0,
            m2: 0.0,
            high: Extreme::new(),
            low: Extreme::new(),
            full_scale,
            at_full_scale: 0,
        }
    }

    fn push_block(&mut self, x: &[f64]) {
        if x.is_empty() {
            return;
        }
        let nb = x.len() as f64;
        let mean_b = x.iter().sum::<f64>() / nb;
        let m2_b: f64 = x.iter().map(|v| (v - mean_b) * (v - mean_b)).sum();
        let n = self.n as f64 + nb;
        let delta = mean_b - self.mean;
        self.mean += delta * nb / n;
        self.m2 += m2_b + delta * delta * self.n as f64 * nb / n;
        self.n += x.len() as u64;
        // Most blocks hold no sample at or beyond the extremes so far: skip the run tracking
        // there (a block below the maximum only ends any run at it).
        let (bmin, bmax) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        if bmax < self.high.value {
            self.high.run = 0;
        } else {
            x.iter().for_each(|&v| self.high.push(v));
        }
        if -bmin < self.low.value {
            self.low.run = 0;
        } else {
            x.iter().for_each(|&v| self.low.push(-v));
        }
        if let Some((lo, hi)) = self.full_scale {
            self.at_full_scale += x.iter().filter(|&&v| v <= lo || v >= hi).count() as u64;
        }
    }

    fn finish(&self, name: String, unit: String) -> ChannelSummary {
        let (min, max) = (-self.low.value, self.high.value);
        let var = if self.n > 0 {
            self.m2 / self.n as f64
        } else {
            0.0
        };
        let rms = (self.mean * self.mean + var).sqrt();
        let peak = min.abs().max(max.abs());
        let mut clipping = Clipping {
            at_full_scale: self.at_full_scale,
            ..Clipping::default()
        };
        // A constant channel has no extremes to be stuck at.
        if min < max {
            let (fs_lo, fs_hi) = self
                .full_scale
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            // Runs at a full-scale value are already counted in `at_full_scale`; with the full
            // scale known, runs well inside it are a quiet signal's top code, not clipping.
            let known = self.full_scale.is_some();
            if max < fs_hi && (!known || near_full_scale(max, fs_hi)) {
                clipping.stuck_runs += self.high.stuck_runs;
                clipping.stuck_samples += self.high.stuck_samples;
            }
            if min > fs_lo && (!known || near_full_scale(min, fs_lo)) {
                clipping.stuck_runs += self.low.stuck_runs;
                clipping.stuck_samples += self.low.stuck_samples;
            }
            clipping.longest_run = self.high.longest.max(self.low.longest);
        }
        ChannelSummary {
            name,
            unit,
            min,
            max,
            mean: self.mean,
            rms,
            std: var.sqrt(),
            peak,
            crest_factor: (rms > 0.0).then(|| peak / rms),
            clipped_samples: clipping.at_full_scale + clipping.stuck_samples,
            clipping,
        }
    }
}

/// Reads a stream to its end and summarizes every channel: min, max, mean, rms, std, peak,
/// crest factor and clipping. Memory is one block, whatever the record length.
///
/// ```
/// use modalkit::io::{self, ReadOptions};
/// let csv = "# sample_rate: 10\na,b\n1,0\n3,0\n3,0\n3,0\n-1,0\n".as_bytes().to_vec();
/// let mut src = io::open_bytes(csv, "x.csv", &ReadOptions::default()).unwrap();
/// let s = io::summarize(src.as_mut()).unwrap();
/// assert_eq!(s.samples, 5);
/// assert_eq!(s.channels[0].max, 3.0);
/// assert_eq!(s.channels[0].mean, 1.8);
/// assert_eq!(s.channels[0].clipped_samples, 3); // three samples stuck at the maximum
/// assert_eq!(s.channels[1].clipped_samples, 0); // a constant channel is not clipped
/// ```
pub fn summarize(src: &mut dyn FrameSource) -> Result<Summary, IoError> {
    let info = src.info().clone();
    let mut acc: Vec<Accumulator> = info
        .channels
        .iter()
        .map(|c| Accumulator::new(c.full_scale))
        .collect();
    let mut block = vec![Vec::with_capacity(DEFAULT_BLOCK_FRAMES); info.channels.len()];
    let mut samples = 0u64;
    loop {
        let n = src.read_block(&mut block, DEFAULT_BLOCK_FRAMES)?;
        if n == 0 {
            break;
        }
        samples += n as u64;
        for (a, b) in acc.iter_mut().zip(&block) {
            a.push_block(b);
        }
    }
    let channels = acc
        .iter()
        .zip(&info.channels)
        .map(|(a, c)| a.finish(c.name.clone(), c.unit.clone()))
        .collect();
    Ok(Summary {
        format: info.format,
        sample_rate_hz: info.sample_rate_hz,
        samples,
        duration_s: samples as f64 / info.sample_rate_hz,
        channels,
        source: info.source,
        metadata: info.metadata,
        warnings: src.warnings(),
    })
}
