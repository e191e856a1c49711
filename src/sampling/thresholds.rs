//! The thresholds of the checks, with where each comes from: the named constants the
//! checks compare their measures with, and [`Thresholds`], their `settings.thresholds` object.

/// Analysis band above this fraction of fs warns: analysers put the anti-alias filter's
/// corner near fs / 2.56 = 0.39 fs, and the filter attenuates (and shifts phase) above it.
pub const FS_WARN_FRACTION: f64 = 0.4;
/// Fewer samples per cycle than this at the highest frequency of interest warns for
/// time-domain work (textbook section 7.3.2 rule of thumb).
pub const SAMPLES_PER_CYCLE_MIN: f64 = super::alias::SAMPLES_PER_CYCLE_TIME_DOMAIN;
/// A channel whose span (max - min) is below this fraction of its level is flat.
pub const DEAD_RELATIVE_SPAN: f64 = 1e-6;
/// With a sensor range, a span below this fraction of it (-80 dB) is dead.
pub const DEAD_SPAN_OF_RANGE: f64 = 1e-4;
/// A run of at least this many consecutive samples exactly at the record's maximum or
/// minimum is a flat top (clipped). The same rule as `modalkit info` (see
/// [`crate::io::CLIP_MIN_RUN`] for why three).
pub const CLIP_MIN_RUN: usize = crate::io::CLIP_MIN_RUN as usize;
/// Samples exactly at an extreme that make a pile-up (see [`CLIP_INSIDE_BAND`]) count as
/// clipping even without runs: at 2.56 samples per cycle a clipped peak is often one sample.
pub const CLIP_MIN_SAMPLES: usize = 5;
/// ... when they outnumber the samples in this fraction of the span just inside the
/// extreme (a clean signal thins out toward its extreme, a clipped one piles up there).
pub const CLIP_INSIDE_BAND: f64 = 0.01;
/// A flat run counts as clipping only at an extreme at least this fraction of the span away
/// from the median: a signal that rests at its minimum (a hammer force, exactly 0 between
/// hits) is not clipped there.
pub const CLIP_MIN_EXCURSION: f64 = 0.25;
/// With `--sensor-range`, samples at or beyond this fraction of it count as clipped
/// (sensors and amplifiers saturate softly just before their range).
pub const SENSOR_RANGE_CLIP_FRACTION: f64 = 0.98;
/// With the converter's full scale known (integer WAV), flat tops and pile-ups count as
/// clipping only at or beyond this fraction of it ([`crate::io::NEAR_FULL_SCALE`]).
pub const NEAR_FULL_SCALE: f64 = crate::io::NEAR_FULL_SCALE;
/// Offset (the median, robust to pulses) over the standard deviation that warns.
pub const DC_OFFSET_RATIO: f64 = 0.5;
/// Drift over the record (a straight line through block medians) over the standard
/// deviation of what remains that warns.
pub const TREND_RATIO: f64 = 0.5;
/// Blocks whose medians the trend line is fitted to (robust to pulses and decays).
pub const TREND_BLOCKS: usize = 8;
/// Shortest record for the offset and trend checks.
pub const TREND_MIN_SAMPLES: usize = 64;
/// Shortest record for the spectral checks (a few segments of at least 64 samples).
pub const SPECTRAL_MIN_SAMPLES: usize = 256;
/// Target line spacing of the check spectrum: fine enough to separate 50 and 60 Hz
/// harmonics; the segment is also kept to at most half the record so that at least three
/// 50%-overlapped segments are averaged (a single periodogram has too much scatter to
/// judge lines on).
pub const SPECTRAL_TARGET_DF_HZ: f64 = 0.25;
/// Fewest samples per check segment.
pub const SPECTRAL_MIN_NPERSEG: usize = 64;
/// The top of the band, from this fraction of fs/2 up to fs/2.
pub const TOP_BAND_FRACTION: f64 = 0.8;
/// Share of the power in the top band, counted above the mid-band floor (the median level
/// over [`REFERENCE_BAND`]), that warns. A flat sensor noise floor up to fs/2 adds nothing
/// (it is the floor); content above it, such as a tone folded from above fs/2, does.
pub const TOP_BAND_SHARE_MAX: f64 = 0.1;
/// "Not falling": the median level over the last part of the band (from this fraction of
/// fs/2) ...
pub const EDGE_BAND_FRACTION: f64 = 0.9;
/// ... against the median level over this middle part of the band (the floor) ...
pub const REFERENCE_BAND: (f64, f64) = (0.5, 0.75);
/// ... rises above it by this factor (1 dB: a flat floor's two medians agree within a few
/// per cent; differentiated white noise rises by 1.6 dB) within [`NOT_FALLING_WITHIN_DB`]
/// of the spectrum's highest level. A spectrum that stays flat to fs/2 is not flagged: a
/// flat sensor or converter noise floor is no sign of aliasing.
pub const EDGE_RISE: f64 = 1.25;
/// How far below the spectrum's highest level, dB, the edge band may lie and still count as not falling off (see [`EDGE_RISE`]).
pub const NOT_FALLING_WITHIN_DB: f64 = 30.0;
/// A narrow line in the top band with at least this share of the power warns.
pub const NYQUIST_LINE_MIN_SHARE: f64 = 0.01;
/// A line stands this many times above the median of its neighbourhood (10 dB). With at
/// least three averages a noise bin gets there with probability below 1e-6.
pub const LINE_PROMINENCE: f64 = 10.0;
/// A line is at most this many contiguous bins at or above half its peak (a Hann main
/// lobe gives 1 or 2; a damped resonance is wider).
pub const LINE_MAX_WIDTH_BINS: usize = 3;
/// Bins either side of a peak left out of its background.
pub const LINE_GUARD_BINS: usize = 3;
/// Bins either side (beyond the guard) whose median is the background.
pub const LINE_BACKGROUND_BINS: usize = 16;
/// Bins either side of a peak summed for its power (the Hann main lobe is +-2 bins).
pub const LINE_POWER_HALF_WIDTH_BINS: usize = 2;
/// Mains frequencies.
pub const MAINS_HZ: [f64; 2] = [50.0, 60.0];
/// Mains harmonics are searched up to this frequency (rectifiers and transformers make odd
/// and even ones; 600 Hz is the 12th of 50 Hz and the 10th of 60 Hz).
pub const MAINS_MAX_HZ: f64 = 600.0;
/// Mains frequency deviation allowed (grids hold +-0.2 Hz; 0.5% covers that and generators),
/// times the harmonic's frequency.
pub const MAINS_DEVIATION_FRACTION: f64 = 0.005;
/// The mains check needs lines this close: coarser, a damped mode near a mains harmonic
/// looks as narrow as a line.
pub const MAINS_MAX_DF_HZ: f64 = 1.0;
/// The interpolated line frequency may be this many bins (plus the mains deviation) from
/// the harmonic.
pub const MAINS_TOLERANCE_BINS: f64 = 0.5;
/// A mains line must be steady: its power over short windows (`STEADY_WINDOW_S`) may vary
/// at most this many times what the noise next to it and the line-noise cross term
/// explain. A steady sine in noise gives about 1 (2 or 3 with few windows); a mode struck
/// by hammer hits, loud after each hit and quiet before the next, gives hundreds.
pub const MAINS_MAX_FLUCTUATION: f64 = 5.0;
/// A line that is not steady over the whole record is still hum when it is steady, and
/// stands [`STRETCH_MIN_ABOVE_FLOOR`] times above its local floor, in at least this share
/// of the record's 5 s stretches (`STEADY_STRETCH_S`): hum beside a mode that rings after
/// one impact and dies away. A mode struck again and again (hits every 1.28 s) fluctuates
/// in every stretch; a single struck mode on a harmonic is gone from the later stretches.
pub const MAINS_MIN_STEADY_SHARE: f64 = 0.5;
/// In a stretch, the line's mean lobe power over the larger of its two controls' (3 dB):
/// the line is there, not just noise that happens to be steady.
pub const STRETCH_MIN_ABOVE_FLOOR: f64 = 2.0;
/// Reader warning codes that mean the time base is not uniform.
pub const NON_UNIFORM_READER_CODES: [&str; 2] = [
    crate::io::codes::NON_UNIFORM_SAMPLING,
    crate::io::codes::TIME_GAP,
];

/// The thresholds of `settings.thresholds` in a `check` document, named as there.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct Thresholds {
    /// [`FS_WARN_FRACTION`].
    pub fs_warn_fraction: f64,
    /// [`SAMPLES_PER_CYCLE_MIN`].
    pub samples_per_cycle_min: f64,
    /// [`DEAD_RELATIVE_SPAN`].
    pub dead_relative_span: f64,
    /// [`DEAD_SPAN_OF_RANGE`].
    pub dead_span_of_range: f64,
    /// [`CLIP_MIN_RUN`].
    pub clip_min_run: usize,
    /// [`CLIP_MIN_EXCURSION`].
    pub clip_min_excursion: f64,
    /// [`CLIP_MIN_SAMPLES`].
    pub clip_min_samples: usize,
    /// [`CLIP_INSIDE_BAND`].
    pub clip_inside_band: f64,
    /// [`SENSOR_RANGE_CLIP_FRACTION`].
    pub sensor_range_clip_fraction: f64,
    /// [`NEAR_FULL_SCALE`].
    pub near_full_scale: f64,
    /// [`DC_OFFSET_RATIO`].
    pub dc_offset_ratio: f64,
    /// [`TREND_RATIO`].
    pub trend_ratio: f64,
    /// [`TOP_BAND_FRACTION`].
    pub top_band_fraction: f64,
    /// [`TOP_BAND_SHARE_MAX`].
    pub top_band_share_max: f64,
    /// [`EDGE_BAND_FRACTION`].
    pub edge_band_fraction: f64,
    /// [`NOT_FALLING_WITHIN_DB`].
    pub not_falling_within_db: f64,
    /// [`EDGE_RISE`].
    pub edge_rise: f64,
    /// [`NYQUIST_LINE_MIN_SHARE`].
    pub nyquist_line_min_share: f64,
    /// [`LINE_PROMINENCE`].
    pub line_prominence: f64,
    /// [`LINE_MAX_WIDTH_BINS`].
    pub line_max_width_bins: usize,
    /// [`MAINS_HZ`].
    pub mains_hz: [f64; 2],
    /// [`MAINS_MAX_HZ`].
    pub mains_max_hz: f64,
    /// [`MAINS_DEVIATION_FRACTION`].
    pub mains_deviation_fraction: f64,
    /// [`MAINS_MAX_DF_HZ`].
    pub mains_max_df_hz: f64,
    /// [`MAINS_TOLERANCE_BINS`].
    pub mains_tolerance_bins: f64,
    /// [`MAINS_MAX_FLUCTUATION`].
    pub mains_max_fluctuation: f64,
    /// [`MAINS_MIN_STEADY_SHARE`].
    pub mains_min_steady_share: f64,
    /// [`STRETCH_MIN_ABOVE_FLOOR`].
    pub stretch_min_above_floor: f64,
}

impl Thresholds {
    /// The thresholds the checks use.
    pub fn used() -> Self {
        Thresholds {
            fs_warn_fraction: FS_WARN_FRACTION,
            samples_per_cycle_min: SAMPLES_PER_CYCLE_MIN,
            dead_relative_span: DEAD_RELATIVE_SPAN,
            dead_span_of_range: DEAD_SPAN_OF_RANGE,
            clip_min_run: CLIP_MIN_RUN,
            clip_min_excursion: CLIP_MIN_EXCURSION,
            clip_min_samples: CLIP_MIN_SAMPLES,
            clip_inside_band: CLIP_INSIDE_BAND,
            sensor_range_clip_fraction: SENSOR_RANGE_CLIP_FRACTION,
            near_full_scale: NEAR_FULL_SCALE,
            dc_offset_ratio: DC_OFFSET_RATIO,
            trend_ratio: TREND_RATIO,
            top_band_fraction: TOP_BAND_FRACTION,
            top_band_share_max: TOP_BAND_SHARE_MAX,
            edge_band_fraction: EDGE_BAND_FRACTION,
            not_falling_within_db: NOT_FALLING_WITHIN_DB,
            edge_rise: EDGE_RISE,
            nyquist_line_min_share: NYQUIST_LINE_MIN_SHARE,
            line_prominence: LINE_PROMINENCE,
            line_max_width_bins: LINE_MAX_WIDTH_BINS,
            mains_hz: MAINS_HZ,
            mains_max_hz: MAINS_MAX_HZ,
            mains_deviation_fraction: MAINS_DEVIATION_FRACTION,
            mains_max_df_hz: MAINS_MAX_DF_HZ,
            mains_tolerance_bins: MAINS_TOLERANCE_BINS,
            mains_max_fluctuation: MAINS_MAX_FLUCTUATION,
            mains_min_steady_share: MAINS_MIN_STEADY_SHARE,
            stretch_min_above_floor: STRETCH_MIN_ABOVE_FLOOR,
        }
    }
}
