//! Harmonic excitation that looks like a mode: a rotating machine's running speed and its
//! orders, or mains hum. In output-only data nothing tells a forced line from a resonance
//! except its character: a steady sinusoid has (almost) no damping, its spectral peak is as
//! narrow as the analysis window allows, and its operating shape is a real, in-phase pattern
//! (MPC near 1). Lightly damped real modes can share the last property, so a line is flagged
//! only when it is also nearly undamped or as narrow as the window.

use serde::Serialize;

/// A pole or peak with damping below this is taken as a steady line: 0.1 % is below what
/// civil and mechanical structures show (welded steel is about 0.2-0.5 %), while an
/// identified sinusoid comes out at 0 +- the estimate's scatter (about 1e-4).
pub const HARMONIC_MAX_ZETA: f64 = 0.001;
/// ... and whose shape has at least this MPC. A forced line's operating shape is real up to
/// the few degrees of phase the neighbouring modes' damping adds (MPC about 0.98 for a line
/// between two 1.5 %-damped modes), so the bound is looser than a perfect 1.
pub const HARMONIC_MIN_MPC: f64 = 0.95;
/// An FDD peak narrower than this many times the window's own half-power width is a line
/// (a resolved mode is broader than the window by its own bandwidth).
pub const HARMONIC_MAX_WIDTH_RATIO: f64 = 1.25;

/// Why a peak or pole was taken for a harmonic.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct HarmonicFlag {
    /// The peak's or pole's frequency, Hz.
    pub frequency_hz: f64,
    /// Why it looks like a harmonic.
    pub reason: String,
}

/// A pole (SSI) or EFDD fit with damping `zeta` and shape MPC `mpc`: a harmonic?
///
/// ```
/// use modalkit::oma::harmonics::pole_is_harmonic;
/// assert!(pole_is_harmonic(25.0, 0.0002, 0.999).is_some());
/// assert!(pole_is_harmonic(25.0, 0.01, 0.999).is_none());
/// ```
pub fn pole_is_harmonic(frequency_hz: f64, zeta: f64, mpc: f64) -> Option<HarmonicFlag> {
    (zeta.abs() < HARMONIC_MAX_ZETA && mpc >= HARMONIC_MIN_MPC).then(|| HarmonicFlag {
        frequency_hz,
        reason: format!(
            "harmonic: damping {:.3} % (below {:.1} %) and MPC {:.3}: a steady line \
             (rotating machinery or mains), not a mode",
            100.0 * zeta,
            100.0 * HARMONIC_MAX_ZETA,
            mpc
        ),
    })
}

/// An FDD peak whose half-power width is `width_hz` with a window of own half-power width
/// `window_width_hz` (for the spectral settings used) and shape MPC `mpc`: a harmonic?
///
/// ```
/// use modalkit::oma::harmonics::peak_is_harmonic;
/// assert!(peak_is_harmonic(50.0, 0.036, 0.035, 0.999).is_some());
/// assert!(peak_is_harmonic(3.0, 0.08, 0.035, 0.999).is_none());
/// ```
pub fn peak_is_harmonic(
    frequency_hz: f64,
    width_hz: f64,
    window_width_hz: f64,
    mpc: f64,
) -> Option<HarmonicFlag> {
    let ratio = width_hz / window_width_hz;
    (ratio < HARMONIC_MAX_WIDTH_RATIO && mpc >= HARMONIC_MIN_MPC).then(|| HarmonicFlag {
        frequency_hz,
        reason: format!(
            "harmonic: the peak is {ratio:.2} times as wide as the window's own response \
             (a line, not a resonance) and its MPC is {mpc:.3}: rotating machinery or mains, \
             not a mode"
        ),
    })
}

/// Half-power width (Hz) of a steady sinusoid's peak in a spectrum made with `window` at
/// sample rate `fs`: where |W(f)|^2 falls to half its value at 0 (Hann: 1.44 fs / nperseg).
///
/// ```
/// use modalkit::oma::harmonics::window_half_power_width_hz;
/// use modalkit::prep::{Window, WindowKind};
/// let w = Window::periodic(WindowKind::Hann, 1024).unwrap();
/// let width = window_half_power_width_hz(&w, 1024.0);
/// assert!((width - 1.44).abs() < 0.01, "{width}");
/// ```
pub fn window_half_power_width_hz(window: &crate::prep::Window, fs: f64) -> f64 {
    let w = window.values();
    let l = w.len() as f64;
    let power = |bins: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (n, v) in w.iter().enumerate() {
            let ph = -2.0 * std::f64::consts::PI * bins * n as f64 / l;
            re += v * ph.cos();
            im += v * ph.sin();
        }
        re * re + im * im
    };
    let p0 = power(0.0);
    // Bisection for the half-power offset within the main lobe (< 4 bins for every window).
    let (mut lo, mut hi) = (0.0, 4.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if power(mid) > 0.5 * p0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    2.0 * lo * fs / l
}
