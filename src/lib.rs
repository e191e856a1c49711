//! # modalkit
//!
//! Experimental vibration and modal analysis for lab recordings: read force and response
//! channels (CSV, WAV), check sampling and aliasing, compute PSDs, correlations and
//! spectrograms, estimate FRFs from hammer or shaker tests, identify damping from decay records
//! and pick modal parameters.
//!
//! The module tree follows the data flow:
//!
//! ```text
//! io (CSV, WAV readers -> Recording)          recording: Recording, Channel
//!   -> prep (detrend, filter, windows)         sampling: Nyquist/alias checks, quality checks
//!   -> spectral (Welch PSD/CSD, correlation, spectrogram) -> frf (impact/shaker, H1/H2)
//!   -> damping (log decrement, envelope, half-power)      -> modal (peak picking, shapes, MAC)
//!   -> report (JSON model, HTML/Markdown) and plot (SVG)
//! model: analytic SDOF/MDOF systems and signal synthesis (tests, examples, teaching)
//! commands: one typed request -> typed output per command, under every front end
//!   (the `modalkit` program in src/cli, the report, the Python bindings); text: their tables
//! ```
//!
//! Feature `cli` (default): the command layer's settings structs also derive `clap::Args`, so
//! each setting's flag, `--help` text (its doc comment) and default are written once, beside
//! the setting. Without it (the Python bindings) clap is not compiled.
//!
//! The numerical conventions (scaling, sidedness, window factors, FRF phase sign) are those of
//! scipy.signal and are stated in `docs/conventions.md` and on each result type.
//!
//! The library never prints, exits or reads the environment: it takes slices and config structs
//! and returns owned result structs that carry their settings and units.

// Every public item is documented (CI's clippy runs with -D warnings, so a gap fails it).
#![warn(missing_docs)]

pub mod campaign;
pub mod commands;
pub mod damping;
pub mod frf;
pub mod geometry;
pub mod io;
pub mod limits;
pub mod modal;
pub mod model;
pub mod oma;
pub mod output;
pub mod plot;
pub mod prep;
pub mod progress;
pub mod recording;
pub mod report;
pub mod sampling;
pub mod spectral;
mod stats;
pub mod text;
pub mod warning;

pub use recording::{Channel, Recording, RecordingError, Source};
pub use warning::Warning;

/// The modalkit version, as written into every JSON document and report.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
