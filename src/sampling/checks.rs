//! Quality checks of a recording: sampling and aliasing, clipping, offsets, drift, dead
//! channels, mains hum. Every command runs them on its input ([`check_recording`]) and carries
//! [`CheckReport::warnings`] into its JSON `warnings`; `modalkit check` prints them in full.
//!
//! Each [`Finding`] has a stable `code` (see [`codes`]), a [`Severity`], the channel it is about
//! (or none for the whole recording), a message with the numbers, a `hint` saying what the user
//! can do, and the measured `values`. The thresholds are the named constants of [`thresholds`].
//!
//! The checks are tuned not to cry wolf: a well-sampled, low-pass random response, a decaying
//! impact response or a hammer pulse must pass with status `ok`.

use serde::Serialize;

use super::alias::{alias, num, percent, sig};
use super::codes;
use super::lines::{self, Line};
use super::spectra::{ChannelSpectra, CheckSpectrum, Steadiness};
use super::thresholds::{self, *};
use super::values::*;
use crate::Warning;
use crate::stats::median_in_place;

/// How serious a finding is: one scale for the sampling checks and the campaign checks.
pub use crate::warning::Severity;

/// Overall result: the most serious finding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Nothing at warning level or above.
    Ok,
    /// At least one warning, no error.
    Warning,
    /// At least one error.
    Error,
}

impl Status {
    /// `ok`, `warning` or `error`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Warning => "warning",
            Status::Error => "error",
        }
    }
}

/// One thing the checks found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Finding {
    /// One of [`codes`].
    pub code: String,
    /// Info, warning or error.
    pub severity: Severity,
    /// The channel's name, or `None` for the whole recording.
    pub channel: Option<String>,
    /// What was found, with the numbers.
    pub message: String,
    /// What the user can do about it.
    pub hint: String,
    /// The measured values, by the check (keys carry units, e.g. `share`, `lines_hz`).
    pub values: FindingValues,
    /// Passed on from the reader's warnings (so callers that already report those can skip it).
    #[serde(skip)]
    pub from_reader: bool,
}

impl Finding {
    fn new(
        code: &str,
        severity: Severity,
        channel: Option<&str>,
        message: String,
        hint: impl Into<String>,
        values: FindingValues,
    ) -> Self {
        Finding {
            code: code.to_string(),
            severity,
            channel: channel.map(str::to_string),
            message,
            hint: hint.into(),
            values,
            from_reader: false,
        }
    }

    /// The finding as a [`Warning`]: `channel: message (hint: ...)`.
    pub fn to_warning(&self) -> Warning {
        let who = self
            .channel
            .as_ref()
            .map_or(String::new(), |c| format!("channel '{c}': "));
        Warning::new(
            self.code.clone(),
            format!("{who}{} (hint: {})", self.message, self.hint),
        )
    }
}

/// What to check and against what.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CheckConfig {
    /// Highest frequency of interest (the analysis band), Hz: enables `fs-too-low` and
    /// `few-samples-per-cycle`.
    pub max_freq_hz: Option<f64>,
    /// Sensor (or input) range, +-value in the channels' unit: enables clipping at the range
    /// and the dead-channel test against it.
    pub sensor_range: Option<f64>,
    /// The record is for time-domain work (log decrement, peak picking): fewer than 10 samples
    /// per cycle is a warning (otherwise only `info`).
    pub time_domain: bool,
    /// Channel indices to check (0-based); `None` checks all.
    pub channels: Option<Vec<usize>>,
}

/// What the checks measured on one channel, whether or not it led to a finding (so a user can
/// see how far each channel is from a threshold). `None` where the check did not run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ChannelMeasures {
    /// Channel name.
    pub channel: String,
    /// |median| / standard deviation (compare [`thresholds::DC_OFFSET_RATIO`]).
    pub offset_ratio: Option<f64>,
    /// Drift over the record / standard deviation of the rest ([`thresholds::TREND_RATIO`]).
    pub trend_ratio: Option<f64>,
    /// Share of the power above `TOP_BAND_FRACTION` fs/2 ([`thresholds::TOP_BAND_SHARE_MAX`]).
    pub top_band_share: Option<f64>,
    /// Median level above `EDGE_BAND_FRACTION` fs/2 relative to the spectrum's peak, dB.
    pub edge_level_db: Option<f64>,
}

/// The settings a [`CheckReport`] applied: the options given and every threshold.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct AppliedCheckSettings {
    /// Highest frequency of interest, Hz, when given.
    pub max_freq_hz: Option<f64>,
    /// Sensor range (+- value in the channels' unit), when given.
    pub sensor_range: Option<f64>,
    /// Whether the record is for time-domain work.
    pub time_domain: bool,
    /// `None` when the record is too short for spectral checks.
    pub spectrum: Option<CheckSpectrum>,
    /// The thresholds the checks used.
    pub thresholds: thresholds::Thresholds,
}

/// The result of [`check_recording`](super::check_recording).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct CheckReport {
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// fs / 2, Hz.
    pub nyquist_hz: f64,
    /// `ok`, `warning` or `error`: the most serious finding (`info` does not count).
    pub status: Status,
    /// Everything found, in the order the checks ran.
    pub findings: Vec<Finding>,
    /// Names of the channels checked.
    pub channels: Vec<String>,
    /// Per channel, what was measured (also when nothing was found).
    pub measures: Vec<ChannelMeasures>,
    /// The settings used, thresholds included.
    pub settings: AppliedCheckSettings,
}

impl CheckReport {
    /// Findings of severity warning or error as [`Warning`]s, for a command's JSON `warnings`.
    pub fn warnings(&self) -> Vec<Warning> {
        self.findings
            .iter()
            .filter(|f| f.severity >= Severity::Warning)
            .map(Finding::to_warning)
            .collect()
    }

    /// Findings with one code.
    pub fn with_code<'a>(&'a self, code: &'a str) -> impl Iterator<Item = &'a Finding> + 'a {
        self.findings.iter().filter(move |f| f.code == code)
    }
}

/// The reader's warnings followed by the check's, without repeating what came from the reader:
/// what a command puts in its JSON `warnings`.
///
/// ```
/// use modalkit::sampling::{check_recording, combined_warnings, CheckConfig};
/// use modalkit::{Channel, Recording, Source, Warning};
/// let rec = Recording::new(100.0, vec![Channel::new("a", "", vec![1.0; 500])], Source::default()).unwrap();
/// let reader = vec![Warning::new("non-uniform-sampling", "time step jitter 3%")];
/// let report = check_recording(&rec, &CheckConfig::default(), &reader).unwrap();
/// let all = combined_warnings(&reader, &report);
/// assert_eq!(all.iter().filter(|w| w.code == "non-uniform-sampling").count(), 1);
/// assert!(all.iter().any(|w| w.code == "dead-channel"));
/// ```
pub fn combined_warnings(reader_warnings: &[Warning], report: &CheckReport) -> Vec<Warning> {
    let mut out = reader_warnings.to_vec();
    out.extend(
        report
            .findings
            .iter()
            .filter(|f| f.severity >= Severity::Warning && !f.from_reader)
            .map(Finding::to_warning),
    );
    out
}

/// The findings about one channel from its statistics and (when the record is long enough)
/// its check spectra, in the order the checks run; fills `measures`.
pub(crate) fn channel_findings(
    name: &str,
    stats: &ChannelStats,
    spectra: Option<&ChannelSpectra>,
    fs: f64,
    sensor_range: Option<f64>,
    measures: &mut ChannelMeasures,
) -> Vec<Finding> {
    if let Some(dead) = check_dead(name, stats, sensor_range) {
        return vec![dead];
    }
    let mut out = check_clipping(name, stats, sensor_range);
    out.extend(check_offset_and_trend(name, stats, fs, measures));
    if let Some(sp) = spectra {
        out.extend(check_near_nyquist(
            name, &sp.band, sp.band_df, fs, sp.total, measures,
        ));
        let steady = |f: f64| sp.steadiness(f);
        out.extend(check_mains(
            name,
            &sp.fine,
            sp.fine_df,
            sp.fine_nyquist,
            sp.total,
            &steady,
        ));
    }
    out
}

pub(crate) fn check_band(f_max: f64, fs: f64, time_domain: bool) -> Vec<Finding> {
    let mut out = Vec::new();
    let nyquist = fs / 2.0;
    let values = FindingValues::Band(BandValues {
        max_freq_hz: f_max,
        max_freq_over_fs: f_max / fs,
        nyquist_hz: nyquist,
        samples_per_cycle: fs / f_max,
    });
    let needed = format!(
        "record at more than {} S/s (2 x {} Hz), better {} S/s or more (2.56 x, the usual \
         analyser ratio, leaves room for the anti-alias filter)",
        num(2.0 * f_max),
        num(f_max),
        num(2.56 * f_max)
    );
    if f_max >= nyquist {
        let where_ = alias(f_max, fs)
            .map(|a| {
                format!(
                    "; a tone at {} Hz would appear at {} Hz",
                    num(f_max),
                    num(a.alias_hz)
                )
            })
            .unwrap_or_default();
        out.push(Finding::new(
            codes::FS_TOO_LOW,
            Severity::Error,
            None,
            format!(
                "the analysis band up to {} Hz reaches the Nyquist frequency fs/2 = {} Hz \
                 (fs = {} S/s): content at or above fs/2 cannot be recorded, it folds back to \
                 lower frequencies{where_}",
                num(f_max),
                num(nyquist),
                num(fs)
            ),
            format!(
                "{needed}, or analyse only below {} Hz",
                num(FS_WARN_FRACTION * fs)
            ),
            values.clone(),
        ));
    } else if f_max > FS_WARN_FRACTION * fs {
        out.push(Finding::new(
            codes::FS_TOO_LOW,
            Severity::Warning,
            None,
            format!(
                "the analysis band up to {} Hz is above {} fs = {} Hz: an analogue anti-alias \
                 filter ahead of the converter is already rolling off there (attenuation and \
                 phase shift), and anything it lets through above fs/2 = {} Hz folds back into \
                 the band",
                num(f_max),
                num(FS_WARN_FRACTION),
                num(FS_WARN_FRACTION * fs),
                num(nyquist)
            ),
            format!(
                "{needed}, or analyse only below {} Hz",
                num(FS_WARN_FRACTION * fs)
            ),
            values.clone(),
        ));
    }
    let spc = fs / f_max;
    if spc < SAMPLES_PER_CYCLE_MIN {
        let severity = if time_domain {
            Severity::Warning
        } else {
            Severity::Info
        };
        out.push(Finding::new(
            codes::FEW_SAMPLES_PER_CYCLE,
            severity,
            None,
            format!(
                "{} samples per cycle at {} Hz, fewer than the {} wanted for time-domain work \
                 such as log decrement or peak picking (textbook section 7.3.2): peaks fall \
                 between samples and come out low{}",
                num(spc),
                num(f_max),
                num(SAMPLES_PER_CYCLE_MIN),
                if time_domain {
                    ""
                } else {
                    "; spectra (PSD, FRF) are not affected"
                }
            ),
            format!(
                "for time-domain work record at {} S/s or more",
                num(SAMPLES_PER_CYCLE_MIN * f_max)
            ),
            values,
        ));
    }
    out
}

pub(crate) fn check_reader(reader_warnings: &[Warning]) -> Vec<Finding> {
    reader_warnings
        .iter()
        .filter(|w| NON_UNIFORM_READER_CODES.contains(&w.code.as_str()))
        .map(|w| {
            let mut f = Finding::new(
                codes::NON_UNIFORM_SAMPLING,
                Severity::Warning,
                None,
                format!("{} (reader: {})", w.message, w.code),
                "spectra and FRFs assume equally spaced samples: fix the acquisition's clock or \
                 export, or resample onto a uniform time base before analysing",
                FindingValues::Reader(ReaderValues {
                    reader_code: w.code.clone(),
                }),
            );
            f.from_reader = true;
            f
        })
        .collect()
}

/// One extreme of a channel as the clipping check sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ClipSide {
    pub level: f64,
    /// Samples at the extreme in runs of at least [`CLIP_MIN_RUN`].
    pub stuck: usize,
    /// Longest run at the extreme (of any length).
    pub longest_run: usize,
    /// Samples at the extreme when they pile up there (see the pile-up test).
    pub pile_up: Option<usize>,
}

/// What the checks need to know about one channel (from [`super::CheckStream`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChannelStats {
    pub n: usize,
    pub min: f64,
    pub max: f64,
    pub mean: f64,
    pub std: f64,
    pub median: f64,
    /// Least-squares slope per sample and the standard deviation about that line.
    pub slope: f64,
    pub resid_std: f64,
    pub high: ClipSide,
    pub low: ClipSide,
    /// Samples at or beyond `SENSOR_RANGE_CLIP_FRACTION` of the sensor range.
    pub over_range: usize,
    /// The encoding's digital full scale (low, high), when the reader knows it (integer WAV).
    pub full_scale: Option<(f64, f64)>,
}

impl ChannelStats {
    pub fn empty() -> Self {
        let side = ClipSide {
            level: 0.0,
            stuck: 0,
            longest_run: 0,
            pile_up: None,
        };
        ChannelStats {
            n: 0,
            min: 0.0,
            max: 0.0,
            mean: 0.0,
            std: 0.0,
            median: 0.0,
            slope: 0.0,
            resid_std: 0.0,
            high: side.clone(),
            low: side,
            over_range: 0,
            full_scale: None,
        }
    }
}

fn check_dead(name: &str, s: &ChannelStats, sensor_range: Option<f64>) -> Option<Finding> {
    let hint = "check the sensor's cable, power (IEPE supply), the channel's enable and gain, \
                and that the right channel is selected";
    if s.n == 0 {
        return Some(Finding::new(
            codes::DEAD_CHANNEL,
            Severity::Error,
            Some(name),
            "the channel has no samples".into(),
            hint,
            FindingValues::NoSamples(NoSamplesValues { samples: 0 }),
        ));
    }
    let span = s.max - s.min;
    let level = s.max.abs().max(s.min.abs());
    let flat = span <= DEAD_RELATIVE_SPAN * level || span == 0.0;
    let below_range = sensor_range.is_some_and(|r| span < DEAD_SPAN_OF_RANGE * r);
    if !(flat || below_range) {
        return None;
    }
    let message = if span == 0.0 {
        format!(
            "the channel is constant at {}: it carries no signal",
            num(s.min)
        )
    } else if flat {
        format!(
            "the channel is nearly constant at {} (it varies by {}, less than {} of its level): \
             it carries no signal",
            num(s.mean),
            num(span),
            num(DEAD_RELATIVE_SPAN)
        )
    } else {
        format!(
            "the channel varies by only {} ({} of the sensor range {}): it carries no usable \
             signal",
            num(span),
            num(span / sensor_range.unwrap_or(1.0)),
            num(sensor_range.unwrap_or(1.0))
        )
    };
    Some(Finding::new(
        codes::DEAD_CHANNEL,
        Severity::Error,
        Some(name),
        message,
        hint,
        FindingValues::Dead(DeadValues {
            max: s.max,
            mean: s.mean,
            min: s.min,
            span,
        }),
    ))
}

fn check_clipping(name: &str, s: &ChannelStats, sensor_range: Option<f64>) -> Vec<Finding> {
    let mut out = Vec::new();
    let hint = "re-record with a larger input range or lower gain (or a softer hammer tip); \
                clipped parts of a record, hits above all, should be rejected: clipping adds \
                harmonics and flattens peaks";
    let mut sides = Vec::new();
    let span = s.max - s.min;
    for (label, side) in [("maximum", &s.high), ("minimum", &s.low)] {
        let level = side.level;
        // A signal resting at its extreme (a hammer force between hits is exactly 0) is not
        // clipped there: a clipped extreme lies away from where the signal mostly is.
        if (level - s.median).abs() < CLIP_MIN_EXCURSION * span {
            continue;
        }
        // Where the converter's full scale is known, clipping is at or near it: a quiet sine
        // in an 8-bit file sits at its top code for many samples without being clipped.
        if let Some((lo, hi)) = s.full_scale {
            let limit = if label == "maximum" { hi } else { lo };
            if !crate::io::near_full_scale(level, limit) {
                continue;
            }
        }
        if side.stuck > 0 || side.pile_up.is_some() {
            sides.push((
                label,
                level,
                side.stuck.max(side.pile_up.unwrap_or(0)),
                side.longest_run,
            ));
        }
    }
    if !sides.is_empty() {
        let total: usize = sides.iter().map(|s| s.2).sum();
        let parts: Vec<String> = sides
            .iter()
            .map(|(label, level, count, run)| {
                format!(
                    "{count} samples sit exactly at the {label} {} (longest run {run})",
                    num(*level)
                )
            })
            .collect();
        out.push(Finding::new(
            codes::CLIPPING,
            Severity::Warning,
            Some(name),
            format!(
                "{} ({} of the record): the signal looks clipped (flat tops) by the sensor, \
                 amplifier or converter",
                parts.join("; "),
                percent(total as f64 / s.n as f64)
            ),
            hint,
            FindingValues::FlatTops(FlatTopsValues {
                clipped_samples: total,
                fraction: total as f64 / s.n as f64,
                levels: sides.iter().map(|s| s.1).collect(),
                // `sides` is not empty here.
                longest_run: sides.iter().map(|s| s.3).max().unwrap_or(0),
            }),
        ));
        return out;
    }
    if let Some(range) = sensor_range {
        let over = s.over_range;
        if over > 0 {
            out.push(Finding::new(
                codes::CLIPPING,
                Severity::Warning,
                Some(name),
                format!(
                    "{over} samples ({} of the record) reach {}% of the sensor range +-{} \
                     (largest |x| = {}): the sensor or its amplifier saturates there",
                    percent(over as f64 / s.n as f64),
                    num(100.0 * SENSOR_RANGE_CLIP_FRACTION),
                    num(range),
                    num(s.max.abs().max(s.min.abs()))
                ),
                hint,
                FindingValues::OverRange(OverRangeValues {
                    clipped_samples: over,
                    fraction: over as f64 / s.n as f64,
                    sensor_range: range,
                }),
            ));
        }
    }
    out
}

fn check_offset_and_trend(
    name: &str,
    s: &ChannelStats,
    fs: f64,
    measures: &mut ChannelMeasures,
) -> Vec<Finding> {
    let mut out = Vec::new();
    if s.n < TREND_MIN_SAMPLES || s.std == 0.0 {
        return out;
    }
    let median = s.median;
    // Trend: a straight line through the medians of equal blocks (pulses and decays move a
    // block's mean but hardly its median).
    let slope = s.slope;
    let drift = slope * (s.n - 1) as f64;
    let resid_std = s.resid_std;
    let trend_ratio = if resid_std > 0.0 {
        drift.abs() / resid_std
    } else {
        f64::INFINITY
    };
    let trended = trend_ratio > TREND_RATIO;
    measures.trend_ratio = Some(trend_ratio);
    if trended {
        out.push(Finding::new(
            codes::TREND,
            Severity::Warning,
            Some(name),
            format!(
                "the level drifts by {} over the record ({} per s, {} times the standard \
                 deviation {} of what remains): a linear trend (thermal drift, a sensor settling \
                 after power-on, or a component far below the record's lowest resolvable \
                 frequency)",
                sig(drift, 3),
                sig(slope * fs, 3),
                sig(trend_ratio, 3),
                sig(resid_std, 3)
            ),
            "remove it with linear detrending (`detrend` linear) before time-domain work; let \
             IEPE sensors settle before recording; use a longer record if the drift is a slow \
             oscillation",
            FindingValues::Trend(TrendValues {
                drift,
                ratio: trend_ratio,
                residual_std: resid_std,
                slope_per_s: slope * fs,
            }),
        ));
    }
    let offset_ratio = median.abs() / s.std;
    measures.offset_ratio = Some(offset_ratio);
    // A strong trend also moves the median; report the offset only when it stands on its own.
    if offset_ratio > DC_OFFSET_RATIO && !trended {
        out.push(Finding::new(
            codes::DC_OFFSET,
            Severity::Warning,
            Some(name),
            format!(
                "the channel sits at an offset of {} (median; mean {}), {} times its standard \
                 deviation {}: a sensor or amplifier offset, or a DC-coupled input",
                sig(median, 4),
                sig(s.mean, 4),
                sig(offset_ratio, 3),
                sig(s.std, 3)
            ),
            "spectra remove it per segment (`detrend` constant, the default), but remove it \
             before integrating or time-domain work; AC-couple the input or zero the amplifier",
            FindingValues::Offset(OffsetValues {
                mean: s.mean,
                offset: median,
                ratio: offset_ratio,
                std: s.std,
            }),
        ));
    }
    out
}

/// The lowest true frequencies that appear at `f_a` when sampled at `fs` (above fs/2, first
/// zones), as prose: "120, 280 or 320".
fn source_candidates(f_a: f64, fs: f64) -> String {
    let mut v: Vec<f64> = vec![fs - f_a, fs + f_a, 2.0 * fs - f_a];
    v.retain(|&f| f >= fs / 2.0);
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-9 * fs);
    let mut words: Vec<String> = v.iter().map(|f| sig(*f, 4)).collect();
    match words.len() {
        0 => String::new(),
        1 => words.remove(0),
        _ => {
            let last = words.pop().unwrap_or_default();
            format!("{} or {last}", words.join(", "))
        }
    }
}

fn check_near_nyquist(
    name: &str,
    p: &[f64],
    df: f64,
    fs: f64,
    total: f64,
    measures: &mut ChannelMeasures,
) -> Vec<Finding> {
    let nyquist = fs / 2.0;
    if total.is_nan() || total <= 0.0 || p.len() < 8 {
        return Vec::new();
    }
    let bin = |frac: f64| ((frac * nyquist / df).ceil() as usize).min(p.len() - 1);
    let top = bin(TOP_BAND_FRACTION);
    let share = p[top..].iter().sum::<f64>() * df / total;
    let median_of = |lo: usize, hi: usize| {
        let mut v = p[lo..=hi.max(lo)].to_vec();
        median_in_place(&mut v).unwrap_or(0.0)
    };
    let edge = median_of(bin(EDGE_BAND_FRACTION), p.len() - 1);
    let reference = median_of(bin(REFERENCE_BAND.0), bin(REFERENCE_BAND.1));
    // What the top band holds above the floor of the middle of the band: a flat noise floor
    // (sensor, converter) contributes nothing, content standing above it does.
    let excess_share = p[top..]
        .iter()
        .map(|v| (v - reference).max(0.0))
        .sum::<f64>()
        * df
        / total;
    let peak = p.iter().skip(1).copied().fold(0.0, f64::max);
    let edge_db = 10.0 * (edge / peak).log10();
    let not_falling = edge >= EDGE_RISE * reference && edge_db >= -NOT_FALLING_WITHIN_DB;
    measures.top_band_share = Some(share);
    measures.edge_level_db = Some(edge_db);
    let mut found: Vec<Line> = lines::local_maxima(p, top, p.len() - 1)
        .into_iter()
        .filter_map(|k| lines::measure(p, df, k))
        .filter(|l| l.is_line() && l.power / total >= NYQUIST_LINE_MIN_SHARE)
        .collect();
    found.sort_by(|a, b| b.power.total_cmp(&a.power));
    found.truncate(5);
    let big_share = excess_share > TOP_BAND_SHARE_MAX;
    if !(big_share || not_falling || !found.is_empty()) {
        return Vec::new();
    }
    let mut why = Vec::new();
    if big_share {
        why.push(format!(
            "{} of the power lies in the top of the band, {}-{} Hz, above the floor of the \
             middle of the band",
            percent(excess_share),
            sig(TOP_BAND_FRACTION * nyquist, 4),
            sig(nyquist, 4)
        ));
    }
    if not_falling {
        why.push(format!(
            "the spectrum rises toward fs/2 (the level above {} Hz is {} dB from the peak and \
             {} dB above the level at {}-{} Hz)",
            num(EDGE_BAND_FRACTION * nyquist),
            num(edge_db.round()),
            num((10.0 * (edge / reference).log10() * 10.0).round() / 10.0),
            num(REFERENCE_BAND.0 * nyquist),
            num(REFERENCE_BAND.1 * nyquist)
        ));
    }
    if !found.is_empty() {
        let parts: Vec<String> = found
            .iter()
            .map(|l| {
                let f = l.frequency_hz;
                format!(
                    "{} Hz ({} of the power; if aliased, it came from {} Hz or higher folds)",
                    sig(f, 4),
                    percent(l.power / total),
                    source_candidates(f, fs)
                )
            })
            .collect();
        why.push(format!("narrow lines near fs/2: {}", parts.join("; ")));
    }
    let lines_hz: Vec<f64> = found.iter().map(|l| l.frequency_hz).collect();
    let line_share: Vec<f64> = found.iter().map(|l| l.power / total).collect();
    vec![Finding::new(
        codes::ENERGY_NEAR_NYQUIST,
        Severity::Warning,
        Some(name),
        format!(
            "possible aliasing: {}. Content above fs/2 = {} Hz before sampling would show up \
             exactly like this",
            why.join("; "),
            num(nyquist)
        ),
        "only an analogue anti-alias (low-pass) filter ahead of the converter prevents \
         aliasing; no processing after sampling can undo it. Re-record with the filter on, or \
         at a higher sample rate, and compare",
        FindingValues::NearNyquist(NearNyquistValues {
            edge_level_db: edge_db,
            line_share,
            lines_hz,
            not_falling,
            top_band_excess_share: excess_share,
            top_band_hz: [TOP_BAND_FRACTION * nyquist, nyquist],
            top_band_share: share,
        }),
    )]
}

/// A mains line found: harmonic number, nominal and measured frequency, power, and how much
/// its power fluctuates over short windows (see [`Steadiness`]).
#[derive(Debug, Clone, Copy)]
struct MainsLine {
    harmonic: usize,
    nominal_hz: f64,
    frequency_hz: f64,
    power: f64,
    fluctuation: Option<f64>,
    /// Stretches judged and those in which the line was steady (see [`Steadiness`]).
    stretches: Option<(usize, usize)>,
}

/// How steady the line at a frequency is, when known.
pub(crate) type SteadinessAt<'a> = &'a dyn Fn(f64) -> Option<Steadiness>;

/// Steady lines at the harmonics of `base` up to [`MAINS_MAX_HZ`] (and below fs/2). A line
/// whose power fluctuates over short windows more than [`MAINS_MAX_FLUCTUATION`] times what
/// noise explains is not hum (a struck mode rings and decays) and is left out.
fn mains_lines(
    p: &[f64],
    df: f64,
    nyquist: f64,
    base: f64,
    steady: SteadinessAt,
) -> Vec<MainsLine> {
    let mut out = Vec::new();
    for h in 1.. {
        let f = base * h as f64;
        let tol = MAINS_DEVIATION_FRACTION * f + df;
        if f > MAINS_MAX_HZ + 0.5 * base || f + tol >= nyquist {
            break;
        }
        let lo = ((f - tol) / df).floor().max(1.0) as usize;
        let hi = ((f + tol) / df).ceil() as usize;
        let Some(line) = lines::strongest(p, lo, hi).and_then(|k| lines::measure(p, df, k)) else {
            continue;
        };
        let near = (line.frequency_hz - f).abs()
            <= MAINS_DEVIATION_FRACTION * f + MAINS_TOLERANCE_BINS * df;
        if !(line.is_line() && near) {
            continue;
        }
        let st = steady(line.frequency_hz);
        if st.is_some_and(|s| !s.is_steady()) {
            continue;
        }
        out.push(MainsLine {
            harmonic: h,
            nominal_hz: f,
            frequency_hz: line.frequency_hz,
            power: line.power,
            fluctuation: st.map(|s| s.fluctuation),
            stretches: st.map(|s| (s.stretches, s.steady_stretches)),
        });
    }
    out
}

fn check_mains(
    name: &str,
    p: &[f64],
    df: f64,
    nyquist: f64,
    total: f64,
    steady: SteadinessAt,
) -> Vec<Finding> {
    if df > MAINS_MAX_DF_HZ || p.len() < 8 {
        return Vec::new();
    }
    let [b50, b60] = MAINS_HZ;
    let found = [
        mains_lines(p, df, nyquist, b50, steady),
        mains_lines(p, df, nyquist, b60, steady),
    ];
    // 300 Hz, 600 Hz, ... are harmonics of both: give them to the base that has more lines of
    // its own; with none of either, say it could be both.
    let shared = |l: &MainsLine| (l.nominal_hz / (b50 * b60 / 10.0)).fract() == 0.0;
    let own = |i: usize| found[i].iter().filter(|l| !shared(l)).count();
    let (own50, own60) = (own(0), own(1));
    let mut out = Vec::new();
    let mut push = |bases: &[f64], lines: Vec<MainsLine>| {
        if lines.is_empty() {
            return;
        }
        let power: f64 = lines.iter().map(|l| l.power).sum();
        let share = if total > 0.0 { power / total } else { 0.0 };
        let which: Vec<String> = lines
            .iter()
            .map(|l| {
                let parts: Vec<String> = bases
                    .iter()
                    .map(|b| {
                        let h = (l.nominal_hz / b).round() as usize;
                        if h == 1 {
                            "the fundamental".to_string()
                        } else {
                            format!("{h} x {}", num(*b))
                        }
                    })
                    .collect();
                format!("{} Hz ({})", sig(l.frequency_hz, 4), parts.join(" or "))
            })
            .collect();
        let of = bases
            .iter()
            .map(|b| num(*b))
            .collect::<Vec<_>>()
            .join(" or ");
        out.push(Finding::new(
            codes::MAINS_HUM,
            Severity::Warning,
            Some(name),
            format!(
                "narrow, steady line{} at {}: likely {of} Hz mains hum ({} of the power), \
                 not a structural mode",
                if lines.len() == 1 { "" } else { "s" },
                which.join(", "),
                percent(share)
            ),
            "do not pick these lines as modes; look for ground loops (one ground point, \
             shielded cables, battery-powered or isolated amplifiers) and keep sensor cables \
             away from power cables. A mode that truly sits on a mains harmonic can be told \
             apart by moving the excitation or changing the structure's mass",
            FindingValues::Mains(MainsValues {
                candidates_hz: bases.to_vec(),
                fluctuation: lines.iter().map(|l| l.fluctuation).collect(),
                harmonics: lines.iter().map(|l| l.harmonic).collect(),
                lines_hz: lines.iter().map(|l| l.frequency_hz).collect(),
                mains_hz: if bases.len() == 1 {
                    Some(bases[0])
                } else {
                    None
                },
                share,
                steady_stretches: lines
                    .iter()
                    .map(|l| l.stretches.map(|(_, steady)| steady))
                    .collect(),
                stretches: lines
                    .iter()
                    .map(|l| l.stretches.map(|(all, _)| all))
                    .collect(),
            }),
        ));
    };
    if own50 == 0 && own60 == 0 {
        push(&[b50, b60], found[0].clone());
        return out;
    }
    for (i, base) in [b50, b60].into_iter().enumerate() {
        let (mine, theirs) = if i == 0 {
            (own50, own60)
        } else {
            (own60, own50)
        };
        let keep_shared = mine >= theirs;
        let lines: Vec<MainsLine> = found[i]
            .iter()
            .filter(|l| mine > 0 && (keep_shared || !shared(l)))
            .copied()
            .collect();
        push(&[base], lines);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Recording;
    use crate::sampling::check_recording;
    use crate::{Channel, Source};

    fn rec(fs: f64, x: Vec<f64>) -> Recording {
        Recording::new(fs, vec![Channel::new("x", "V", x)], Source::default()).unwrap()
    }

    #[test]
    fn band_findings_and_severities() {
        let f = check_band(150.0, 200.0, false);
        assert_eq!(f[0].code, codes::FS_TOO_LOW);
        assert_eq!(f[0].severity, Severity::Error);
        assert_eq!(f[1].code, codes::FEW_SAMPLES_PER_CYCLE);
        assert_eq!(f[1].severity, Severity::Info);
        let f = check_band(90.0, 200.0, true);
        assert_eq!(f[0].severity, Severity::Warning);
        assert_eq!(f[1].severity, Severity::Warning);
        assert!(check_band(20.0, 200.0, true).is_empty());
        // Exactly fs/2 is too low (erratum 30).
        assert_eq!(check_band(100.0, 200.0, false)[0].severity, Severity::Error);
    }

    /// A flat PSD at 0.5 Hz spacing with Hann-shaped lines at `lines_hz`.
    fn psd_with_lines(lines_hz: &[f64]) -> Vec<f64> {
        let mut p = vec![1.0; 2001];
        for f in lines_hz {
            let k = (f / 0.5) as usize;
            p[k - 1] += 250.0;
            p[k] += 1000.0;
            p[k + 1] += 250.0;
        }
        p
    }

    fn mains(lines_hz: &[f64]) -> Vec<Finding> {
        let p = psd_with_lines(lines_hz);
        let total = p.iter().sum::<f64>() * 0.5;
        check_mains("x", &p, 0.5, 500.0, total, &|_| None)
    }

    #[test]
    fn shared_mains_harmonics_go_to_the_better_supported_base() {
        let only_300 = mains(&[300.0]);
        assert_eq!(only_300.len(), 1);
        let FindingValues::Mains(v) = &only_300[0].values else {
            panic!("{:?}", only_300[0].values)
        };
        assert_eq!(
            (v.mains_hz, &v.candidates_hz[..]),
            (None, &[50.0, 60.0][..])
        );
        assert!(only_300[0].message.contains("300 Hz (6 x 50 or 5 x 60)"));
        let sixty = mains(&[120.0, 300.0]);
        assert_eq!(sixty.len(), 1);
        let FindingValues::Mains(v) = &sixty[0].values else {
            panic!("{:?}", sixty[0].values)
        };
        assert_eq!(v.mains_hz, Some(60.0));
        assert_eq!(v.harmonics, [2, 5]);
        assert!(mains(&[]).is_empty());
    }

    #[test]
    fn alias_sources_are_listed_once() {
        assert_eq!(source_candidates(80.0, 200.0), "120, 280 or 320");
        assert_eq!(source_candidates(100.0, 200.0), "100 or 300");
    }

    #[test]
    fn bad_config_is_an_error() {
        let r = rec(100.0, vec![0.0; 10]);
        let cfg = CheckConfig {
            max_freq_hz: Some(-1.0),
            ..CheckConfig::default()
        };
        assert!(check_recording(&r, &cfg, &[]).is_err());
        let cfg = CheckConfig {
            channels: Some(vec![3]),
            ..CheckConfig::default()
        };
        assert!(check_recording(&r, &cfg, &[]).is_err());
    }

    #[test]
    fn warnings_carry_channel_and_hint() {
        let r = rec(100.0, vec![2.0; 300]);
        let report = check_recording(&r, &CheckConfig::default(), &[]).unwrap();
        assert_eq!(report.status, Status::Error);
        let w = report.warnings();
        assert_eq!(w.len(), 1);
        assert!(
            w[0].message
                .starts_with("channel 'x': the channel is constant at 2")
        );
        assert!(w[0].message.contains("hint:"));
    }
}
