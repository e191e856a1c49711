//! Amplitude dependence: zeta over successive windows of the decay. Real joints and materials
//! damp differently at large and small amplitude; a viscous model has one zeta throughout.

use super::logdec::{LogDecrementFit, fit_peaks};
use super::peaks::Peak;

/// Fewest peaks in one window (four cycles).
pub const MIN_PEAKS_PER_WINDOW: usize = 8;
/// At most this many windows.
pub const MAX_WINDOWS: usize = 5;
/// A change smaller than this (relative to the mean) is not called a change even when the
/// intervals separate (at very high SNR tiny model errors are "significant").
pub const MIN_RELATIVE_CHANGE: f64 = 0.10;

/// A change is significant beyond this many combined standard errors (few false alarms
/// across a table of windows).
pub const CHANGE_SIGMAS: f64 = 3.0;
/// Two-sided 95 % point of the normal distribution.
const Z_95: f64 = 1.959_964;

/// zeta over one window of the decay.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct AmplitudeWindow {
    /// Window start, s.
    pub start_s: f64,
    /// Window end, s.
    pub end_s: f64,
    /// Peaks in the window.
    pub peaks: usize,
    /// Geometric mean of |peak| in the window.
    pub amplitude: f64,
    /// zeta from the peaks in this window.
    pub zeta: f64,
    /// Its 95 % confidence interval [low, high].
    pub zeta_ci95: [f64; 2],
}

/// The table and its verdict.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct AmplitudeDependence {
    /// The windows along the decay.
    pub windows: Vec<AmplitudeWindow>,
    /// True when the first and last windows differ by more than [`CHANGE_SIGMAS`] combined
    /// standard errors and by at least [`MIN_RELATIVE_CHANGE`].
    pub changes: bool,
    /// One sentence on what the windows show.
    pub statement: String,
}

/// zeta in up to [`MAX_WINDOWS`] consecutive windows of at least [`MIN_PEAKS_PER_WINDOW`]
/// peaks each; `None` when there are too few peaks for two windows.
pub fn amplitude_dependence(peaks: &[Peak], noise_sigma: f64) -> Option<AmplitudeDependence> {
    let count = (peaks.len() / MIN_PEAKS_PER_WINDOW).min(MAX_WINDOWS);
    if count < 2 {
        return None;
    }
    let per = peaks.len() / count;
    let mut windows = Vec::with_capacity(count);
    for k in 0..count {
        let lo = k * per;
        let hi = if k + 1 == count {
            peaks.len()
        } else {
            lo + per
        };
        let chunk = &peaks[lo..hi];
        let Ok(fit): Result<LogDecrementFit, _> = fit_peaks(chunk, noise_sigma) else {
            continue;
        };
        let mean_ln = chunk.iter().map(|p| p.value.abs().ln()).sum::<f64>() / chunk.len() as f64;
        windows.push(AmplitudeWindow {
            start_s: chunk.first().map_or(0.0, |p| p.time_s),
            end_s: chunk.last().map_or(0.0, |p| p.time_s),
            peaks: chunk.len(),
            amplitude: mean_ln.exp(),
            zeta: fit.zeta,
            zeta_ci95: fit.zeta_ci95,
        });
    }
    let (first, last) = (windows.first()?, windows.last()?);
    if windows.len() < 2 {
        return None;
    }
    // Standard errors back from the 95 % half-widths (normal approximation).
    let se = |w: &AmplitudeWindow| (w.zeta_ci95[1] - w.zeta_ci95[0]) / (2.0 * Z_95);
    let combined = (se(first).powi(2) + se(last).powi(2)).sqrt();
    let significant = (last.zeta - first.zeta).abs() > CHANGE_SIGMAS * combined;
    let mean = 0.5 * (first.zeta + last.zeta);
    let relative = (last.zeta - first.zeta) / mean;
    let changes = significant && relative.abs() >= MIN_RELATIVE_CHANGE;
    let statement = if changes {
        format!(
            "damping changes with amplitude: zeta {:.5} at amplitude {:.4e} ({:.3}..{:.3} s) but \
             {:.5} at amplitude {:.4e} ({:.3}..{:.3} s), {:+.0} %; a single viscous zeta does not \
             describe this decay",
            first.zeta,
            first.amplitude,
            first.start_s,
            first.end_s,
            last.zeta,
            last.amplitude,
            last.start_s,
            last.end_s,
            100.0 * relative
        )
    } else {
        format!(
            "no significant change of zeta with amplitude over {} windows ({:.4e} down to {:.4e})",
            windows.len(),
            first.amplitude,
            last.amplitude
        )
    };
    Some(AmplitudeDependence {
        windows,
        changes,
        statement,
    })
}
