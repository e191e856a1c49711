//! The readers' warning codes (stable: JSON consumers match on them). Each is listed, with
//! its constant's path, in docs/json.md's table of warning codes.

/// The `fs` setting overrides a different sample rate stated by the file.
pub const FS_OVERRIDE: &str = "fs-override";
/// The time column (or a dataset's abscissa) is unevenly spaced beyond the tolerance; the
/// samples are treated as equally spaced. The sampling checks report it as a finding.
pub const NON_UNIFORM_SAMPLING: &str = "non-uniform-sampling";
/// Several channels share a name, so selecting a channel by that name is an error.
pub const DUPLICATE_CHANNEL_NAMES: &str = "duplicate-channel-names";
/// CSV: free-text lines above the header row were skipped.
pub const CSV_PREAMBLE: &str = "csv-preamble";
/// CSV: gaps in the time column; the samples are treated as equally spaced.
pub const TIME_GAP: &str = "time-gap";
/// CSV: the time column drifts away from t0 + n/fs, so clock and sample rate disagree.
pub const TIME_DRIFT: &str = "time-drift";
/// CSV: the `# sample_rate:` line and the time column disagree; the column's rate is used.
pub const SAMPLE_RATE_MISMATCH: &str = "sample-rate-mismatch";
/// LVM: the header's channel count disagrees with the heading row; the row is used.
pub const LVM_CHANNEL_COUNT: &str = "lvm-channel-count";
/// LVM: a channel of a segment holds no values and is left out.
pub const LVM_EMPTY_CHANNEL: &str = "lvm-empty-channel";
/// LVM: a segment holds fewer samples than it declares.
pub const LVM_TRUNCATED: &str = "lvm-truncated";
/// LVM: a segment does not start where the one before ends; joined as if contiguous.
pub const LVM_SEGMENT_GAP: &str = "lvm-segment-gap";
/// LVM: Delta_X and the X_Value column give different rates; the column is used.
pub const LVM_RATE_DISAGREES: &str = "lvm-rate-disagrees";
/// LVM: Delta_X is printed too coarsely to give the sample rate precisely.
pub const LVM_RATE_IMPRECISE: &str = "lvm-rate-imprecise";
/// WAV: the data chunk is not a whole number of frames; the last bytes are ignored.
pub const WAV_PARTIAL_FRAME: &str = "wav-partial-frame";
/// WAV: the header does not give the data length; the file is read to its end.
pub const WAV_LENGTH_UNKNOWN: &str = "wav-length-unknown";
/// WAV: the file holds fewer frames than its header promises.
pub const TRUNCATED_WAV: &str = "truncated-wav";
/// UFF: a 58b header's byte count disagrees with its point count; the points were read.
pub const UFF_BYTE_COUNT: &str = "uff-byte-count";
/// UFF: a dataset that cannot be read was skipped (`skip_bad_datasets`).
pub const UFF_DATASET_SKIPPED: &str = "uff-dataset-skipped";
/// UFF: lines outside any dataset were ignored.
pub const UFF_STRAY_TEXT: &str = "uff-stray-text";
/// UFF: a dataset type modalkit does not read was skipped.
pub const UFF_UNKNOWN_DATASET: &str = "uff-unknown-dataset";
/// UFF: the time responses disagree on the sample rate; the first one's is used.
pub const UFF_RATE_DISAGREES: &str = "uff-rate-disagrees";
