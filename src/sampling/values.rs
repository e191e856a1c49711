//! What a check measured, as the `values` of its [`Finding`](super::Finding): one struct per
//! kind of finding, the units in the field names (`_hz`, `_db`, `share` of the power).
//!
//! Fields are declared in the order of their names: a document is written with its keys
//! sorted, and a struct written on its own then has the same bytes.

use serde::Serialize;

/// The measured values of a finding, by the check that made it (written without a tag: the
/// finding's `code` says which).
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum FindingValues {
    /// `fs-too-low` and `few-samples-per-cycle`.
    Band(BandValues),
    /// `non-uniform-sampling`, passed on from the reader.
    Reader(ReaderValues),
    /// `dead-channel` of a channel without samples.
    NoSamples(NoSamplesValues),
    /// `dead-channel` of a constant or nearly constant channel.
    Dead(DeadValues),
    /// `clipping` seen as flat tops at the channel's extremes.
    FlatTops(FlatTopsValues),
    /// `clipping` at the sensor range given.
    OverRange(OverRangeValues),
    /// `trend`.
    Trend(TrendValues),
    /// `dc-offset`.
    Offset(OffsetValues),
    /// `energy-near-nyquist`.
    NearNyquist(NearNyquistValues),
    /// `mains-hum`.
    Mains(MainsValues),
}

/// The analysis band against the sample rate.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct BandValues {
    /// Highest frequency of interest, Hz.
    pub max_freq_hz: f64,
    /// `max_freq_hz` / fs (0.5 is the Nyquist frequency).
    pub max_freq_over_fs: f64,
    /// fs / 2, Hz.
    pub nyquist_hz: f64,
    /// fs / `max_freq_hz`: samples per cycle at the top of the band.
    pub samples_per_cycle: f64,
}

/// The reader's warning a finding passes on.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ReaderValues {
    /// The reader warning's code.
    pub reader_code: String,
}

/// A channel without samples.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct NoSamplesValues {
    /// Samples in the channel: 0.
    pub samples: usize,
}

/// The extremes of a dead channel, in the channel's unit.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct DeadValues {
    /// Largest sample.
    pub max: f64,
    /// Mean of the samples.
    pub mean: f64,
    /// Smallest sample.
    pub min: f64,
    /// `max` - `min`.
    pub span: f64,
}

/// Samples stuck at a channel's extremes.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FlatTopsValues {
    /// Samples at the clipped extremes, both sides together.
    pub clipped_samples: usize,
    /// `clipped_samples` / the record's samples.
    pub fraction: f64,
    /// The clipped levels (the maximum first when both are), in the channel's unit.
    pub levels: Vec<f64>,
    /// Longest run of samples at a clipped extreme.
    pub longest_run: usize,
}

/// Samples at or beyond the sensor range's clipping level.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OverRangeValues {
    /// Samples at or beyond `SENSOR_RANGE_CLIP_FRACTION` of the sensor range.
    pub clipped_samples: usize,
    /// `clipped_samples` / the record's samples.
    pub fraction: f64,
    /// The sensor range given, +- value in the channel's unit.
    pub sensor_range: f64,
}

/// A linear drift over the record.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct TrendValues {
    /// Change of the fitted line over the record, in the channel's unit.
    pub drift: f64,
    /// |`drift`| / `residual_std`; null (infinite) when nothing is left about the line.
    #[schemars(with = "Option<f64>")]
    pub ratio: f64,
    /// Standard deviation about the fitted line.
    pub residual_std: f64,
    /// Slope of the fitted line, channel unit per second.
    pub slope_per_s: f64,
}

/// An offset of the channel's level.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OffsetValues {
    /// Mean of the samples.
    pub mean: f64,
    /// Median of the samples: the offset.
    pub offset: f64,
    /// |`offset`| / `std`.
    pub ratio: f64,
    /// Standard deviation of the samples.
    pub std: f64,
}

/// Power near the Nyquist frequency.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct NearNyquistValues {
    /// Median level at the top edge of the band relative to the spectrum's peak, dB; null
    /// (minus infinity) when the edge holds no power.
    #[schemars(with = "Option<f64>")]
    pub edge_level_db: f64,
    /// Each line's share of the power, as `lines_hz`.
    pub line_share: Vec<f64>,
    /// Narrow lines found in the top band, strongest first (at most 5), Hz.
    pub lines_hz: Vec<f64>,
    /// Whether the spectrum fails to fall toward fs/2.
    pub not_falling: bool,
    /// Share of the power in the top band above the floor of the middle of the band.
    pub top_band_excess_share: f64,
    /// The top band: from `TOP_BAND_FRACTION` fs/2 to fs/2, Hz.
    pub top_band_hz: [f64; 2],
    /// Share of the power in the top band.
    pub top_band_share: f64,
}

/// Steady lines at mains harmonics; the lists are per line, as `lines_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct MainsValues {
    /// The mains frequencies the lines may belong to (both when only shared harmonics were
    /// found), Hz.
    pub candidates_hz: Vec<f64>,
    /// How much each line's power fluctuates over short windows, relative to what noise
    /// explains; null where not measured.
    pub fluctuation: Vec<Option<f64>>,
    /// Each line's harmonic number of the first of `candidates_hz`.
    pub harmonics: Vec<usize>,
    /// The lines' measured frequencies, Hz.
    pub lines_hz: Vec<f64>,
    /// The mains frequency, Hz; null when it could be either of `candidates_hz`.
    pub mains_hz: Option<f64>,
    /// Share of the power in the lines together.
    pub share: f64,
    /// Stretches of the record in which each line was steady; null where not judged.
    pub steady_stretches: Vec<Option<usize>>,
    /// Stretches judged for each line; null where not judged.
    pub stretches: Vec<Option<usize>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Written on its own, each kind has the bytes it has inside a document (keys sorted).
    #[test]
    fn fields_are_in_the_order_of_their_names() {
        let all = [
            FindingValues::Band(BandValues {
                max_freq_hz: 1.0,
                max_freq_over_fs: 2.0,
                nyquist_hz: 3.0,
                samples_per_cycle: 4.0,
            }),
            FindingValues::Reader(ReaderValues {
                reader_code: crate::sampling::codes::NON_UNIFORM_SAMPLING.into(),
            }),
            FindingValues::NoSamples(NoSamplesValues { samples: 0 }),
            FindingValues::Dead(DeadValues {
                max: 1.0,
                mean: 2.0,
                min: 3.0,
                span: 4.0,
            }),
            FindingValues::FlatTops(FlatTopsValues {
                clipped_samples: 1,
                fraction: 2.0,
                levels: vec![3.0],
                longest_run: 4,
            }),
            FindingValues::OverRange(OverRangeValues {
                clipped_samples: 1,
                fraction: 2.0,
                sensor_range: 3.0,
            }),
            FindingValues::Trend(TrendValues {
                drift: 1.0,
                ratio: f64::INFINITY,
                residual_std: 3.0,
                slope_per_s: 4.0,
            }),
            FindingValues::Offset(OffsetValues {
                mean: 1.0,
                offset: 2.0,
                ratio: 3.0,
                std: 4.0,
            }),
            FindingValues::NearNyquist(NearNyquistValues {
                edge_level_db: f64::NEG_INFINITY,
                line_share: vec![0.5],
                lines_hz: vec![90.0],
                not_falling: true,
                top_band_excess_share: 0.25,
                top_band_hz: [80.0, 100.0],
                top_band_share: 0.5,
            }),
            FindingValues::Mains(MainsValues {
                candidates_hz: vec![50.0, 60.0],
                fluctuation: vec![None],
                harmonics: vec![6],
                lines_hz: vec![300.0],
                mains_hz: None,
                share: 0.5,
                steady_stretches: vec![Some(3)],
                stretches: vec![None],
            }),
        ];
        for v in &all {
            let tree = serde_json::to_value(v).unwrap();
            let direct = serde_json::to_string(v).unwrap();
            assert_eq!(direct, serde_json::to_string(&tree).unwrap());
        }
        // Non-finite numbers and missing measurements are written as null, not left out.
        let trend = serde_json::to_string(&all[6]).unwrap();
        assert!(trend.contains("\"ratio\":null"), "{trend}");
        let mains = serde_json::to_string(&all[9]).unwrap();
        assert!(mains.contains("\"mains_hz\":null,"), "{mains}");
        assert!(mains.contains("\"stretches\":[null]"), "{mains}");
    }
}
