//! Preparation of samples before spectral analysis: detrending, windows and filters.
//!
//! - [`detrend()`]: remove nothing, the mean, or a least-squares line (scipy.signal.detrend).
//! - [`window`]: the analysis windows (periodic by default, as scipy's), including the force
//!   and exponential windows of impact testing, each with its coherent gain and ENBW.

pub mod detrend;
pub mod filter;
pub mod window;

pub use detrend::{Detrend, detrend, detrend_in_place};
pub use window::{Decay, Window, WindowError, WindowKind};
