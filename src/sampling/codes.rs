//! The sampling checks' finding codes (stable: JSON consumers match on them). Each is listed,
//! with its constant's path, in docs/json.md's table of warning codes.

/// The analysis band (`max_freq_hz`) reaches fs/2 (error) or the anti-alias roll-off (warning).
pub const FS_TOO_LOW: &str = "fs-too-low";
/// Much power near fs/2 above the mid-band floor, a spectrum rising toward fs/2, or strong
/// lines near fs/2.
pub const ENERGY_NEAR_NYQUIST: &str = "energy-near-nyquist";
/// Fewer than 10 samples per cycle at the highest frequency of interest.
pub const FEW_SAMPLES_PER_CYCLE: &str = "few-samples-per-cycle";
/// Flat tops at the extremes, or samples at the sensor range.
pub const CLIPPING: &str = "clipping";
/// A constant offset large against the signal's variation.
pub const DC_OFFSET: &str = "dc-offset";
/// A linear drift large against the signal's variation.
pub const TREND: &str = "trend";
/// The reader found jitter or gaps in the time column.
pub use crate::io::codes::NON_UNIFORM_SAMPLING;
/// A flat (or nearly constant) channel.
pub const DEAD_CHANNEL: &str = "dead-channel";
/// Narrow lines at 50 or 60 Hz or their harmonics.
pub const MAINS_HUM: &str = "mains-hum";
/// Every code, in the order the checks run.
pub const ALL: [&str; 9] = [
    FS_TOO_LOW,
    FEW_SAMPLES_PER_CYCLE,
    NON_UNIFORM_SAMPLING,
    DEAD_CHANNEL,
    CLIPPING,
    DC_OFFSET,
    TREND,
    ENERGY_NEAR_NYQUIST,
    MAINS_HUM,
];
