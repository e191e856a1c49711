//! Sampling and aliasing: apparent frequencies, quantization, and the quality checks every
//! command runs on its input.
//!
//! - [`alias()`]: where a tone at `f` appears after sampling at `fs`
//!   (`f_a = |f - fs round(f / fs)|`), with a plain-words explanation.
//! - [`quantization()`]: step and ideal SNR of an N-bit converter.
//! - [`check_recording`]: the checks (`fs-too-low`, `energy-near-nyquist`,
//!   `few-samples-per-cycle`, `clipping`, `dc-offset`, `trend`, `non-uniform-sampling`,
//!   `dead-channel`, `mains-hum`) as a [`CheckReport`] whose [`CheckReport::warnings`] go into
//!   every command's JSON `warnings`.
//!
//! ```
//! use modalkit::sampling::{check_recording, CheckConfig, Status};
//! use modalkit::{Channel, Recording, Source};
//! // A 5 Hz tone sampled at 1 kS/s for 4 s: nothing to report.
//! let fs = 1000.0;
//! let x: Vec<f64> = (0..4000).map(|n| (2.0 * std::f64::consts::PI * 5.0 * n as f64 / fs).sin()).collect();
//! let rec = Recording::new(fs, vec![Channel::new("acc", "g", x)], Source::default()).unwrap();
//! let report = check_recording(&rec, &CheckConfig::default(), &[]).unwrap();
//! assert_eq!(report.nyquist_hz, 500.0);
//! assert_eq!(report.status, Status::Ok, "{:?}", report.findings);
//! assert!(report.warnings().is_empty());
//! ```

mod alias;
mod checks;
pub mod codes;
mod lines;
mod quantization;
mod spectra;
mod stream;
pub mod thresholds;
mod values;

pub use alias::{
    Alias, EXACT_RELATIVE_TOLERANCE, SAMPLES_PER_CYCLE_TIME_DOMAIN, alias, folding_curve, num, sig,
};
pub use quantization::{MAX_BITS, Quantization, quantization};
pub use spectra::{
    BAND_NPERSEG_MAX, DECIMATE_ABOVE_HZ, DECIMATION_STAGES, MAINS_DECIMATED_FS_HZ,
    STEADY_MIN_WINDOWS, STEADY_STRETCH_S, STEADY_WINDOW_S,
};
pub use stream::{MEDIAN_EXACT_SAMPLES, MEDIAN_HISTOGRAM_BINS, PILE_UP_KEEP};

/// The settings a [`CheckReport`] was made with (named here for the report's typed sections).
pub use checks::AppliedCheckSettings;
pub use checks::{
    ChannelMeasures, CheckConfig, CheckReport, Finding, Severity, Status, combined_warnings,
};
pub use spectra::CheckSpectrum;
pub use stream::{CheckStream, check_recording};
pub use values::{
    BandValues, DeadValues, FindingValues, FlatTopsValues, MainsValues, NearNyquistValues,
    NoSamplesValues, OffsetValues, OverRangeValues, ReaderValues, TrendValues,
};

use thiserror::Error;

/// Errors from the sampling functions: settings that cannot describe a real acquisition.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SamplingError {
    /// The sample rate must be a positive finite number.
    #[error("sample rate must be a positive finite number of S/s, got {0}")]
    BadSampleRate(f64),
    /// A tone frequency must be finite and not negative.
    #[error("frequency must be a finite number of Hz, 0 or more, got {0}")]
    BadFrequency(f64),
    /// Converter word length out of range.
    #[error("bits must be between 1 and {max}, got {0}", max = quantization::MAX_BITS)]
    BadBits(u32),
    /// Converter full scale must be positive.
    #[error("full scale must be a positive finite number, got {0}")]
    BadFullScale(f64),
    /// `max_freq_hz` must be positive.
    #[error("the highest frequency of interest must be a positive finite number of Hz, got {0}")]
    BadMaxFreq(f64),
    /// `sensor_range` must be positive.
    #[error("the sensor range must be a positive finite number, got {0}")]
    BadSensorRange(f64),
    /// A channel index out of range in [`CheckConfig::channels`].
    #[error("channel index {index} is out of range; the recording has {count} channels")]
    BadChannel {
        #[doc = "0-based channel index."]
        index: usize,
        #[doc = "Channels there are."]
        count: usize,
    },
    /// A sample that is not a finite number (the checks need numbers).
    #[error("channel '{channel}': sample {index} is not a finite number")]
    NotFinite {
        #[doc = "The channel name."]
        channel: String,
        #[doc = "Index of the sample in the channel."]
        index: u64,
    },
    /// A pushed block does not match the stream (wrong channel count or unequal lengths).
    #[error("block does not match the stream: {0}")]
    BlockShape(String),
    /// The check spectrum could not be computed (a bug: its settings are chosen to be valid).
    #[error("check spectrum failed: {0}")]
    Spectral(String),
}
