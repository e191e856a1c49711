//! Preparation of samples before spectral analysis: detrending, windows and filters.
//!
//! - [`detrend()`]: remove nothing, the mean, or a least-squares line (scipy.signal.detrend).
//! - [`Window`]: the analysis windows (periodic by default, as scipy's), including the force
//!   and exponential windows of impact testing, each with its coherent gain and ENBW.

mod detrend;
mod filter;
mod window;

pub(crate) use detrend::detrend_window_into;
pub use detrend::{Detrend, detrend, detrend_in_place};
pub use filter::{
    BandKind, FilterError, Sos, band_pass_zero_phase, butterworth, sosfilt, sosfiltfilt,
    sosfiltfilt_padlen,
};
pub use window::{Decay, TUKEY_DEFAULT_ALPHA, Window, WindowError, WindowKind};
