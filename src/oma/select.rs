//! From a method's raw output to the reported list: accepted modes (ordered by frequency) and
//! candidates with the reason each was left out (a gate failed, a mains line, a harmonic).

use serde::Serialize;

use super::efdd::EfddResult;
use super::fdd::FddResult;
use super::harmonics::{peak_is_harmonic, pole_is_harmonic};
use super::OmaMode;
use crate::Warning;
use crate::damping::{SpectrumKind, half_power_at};

/// A peak or pole that is not reported as a mode, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OmaCandidate {
    pub frequency_hz: f64,
    pub reason: String,
}

/// Modes and candidates of one OMA run.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct OmaModes {
    pub modes: Vec<OmaMode>,
    pub candidates: Vec<OmaCandidate>,
    pub warnings: Vec<Warning>,
}

impl OmaModes {
    fn finish(mut self) -> OmaModes {
        self.modes
            .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        self.candidates
            .sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        let harmonics: Vec<f64> = self
            .candidates
            .iter()
            .filter(|c| c.reason.starts_with("harmonic"))
            .map(|c| c.frequency_hz)
            .collect();
        if !harmonics.is_empty() {
            self.warnings.push(Warning::new(
                "oma-harmonic",
                format!(
                    "{} line(s) at {} Hz look like harmonic excitation (nearly undamped, real \
                     shape) and are not reported as modes; in output-only data a forced line \
                     and a lightly damped mode can look alike, so check them against the \
                     machine's running speeds",
                    harmonics.len(),
                    harmonics
                        .iter()
                        .map(|f| format!("{f:.3}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        self
    }
}

/// The half-power width (Hz) of the s1 peak at line k, when it can be measured.
fn s1_width_hz(fdd: &FddResult, k: usize) -> Option<f64> {
    let f = &fdd.singular.frequency_hz;
    let s1 = &fdd.singular.values[0];
    half_power_at(f, s1, k, SpectrumKind::Power)
        .ok()
        .map(|h| h.bandwidth_hz)
}

/// Common candidates of FDD-based results: the peak gates' rejections and mains lines.
fn fdd_candidates(fdd: &FddResult, out: &mut OmaModes) {
    for r in &fdd.rejected {
        out.candidates.push(OmaCandidate {
            frequency_hz: r.frequency_hz,
            reason: r.reason.clone(),
        });
    }
    for m in &fdd.mains {
        out.candidates.push(OmaCandidate {
            frequency_hz: m.frequency_hz,
            reason: format!(
                "mains line: harmonic {} of {} Hz (seen in {})",
                m.harmonic, m.base_hz, m.source
            ),
        });
    }
    out.warnings.extend(fdd.warnings.iter().cloned());
}

/// The modes of plain FDD (no damping). `window_width_hz` is the analysis window's own
/// half-power width ([`super::harmonics::window_half_power_width_hz`]), against which a peak's
/// width tells a line from a resonance.
pub fn from_fdd(fdd: &FddResult, window_width_hz: f64) -> OmaModes {
    let mut out = OmaModes::default();
    fdd_candidates(fdd, &mut out);
    for m in &fdd.modes {
        let flag = s1_width_hz(fdd, m.index)
            .and_then(|w| peak_is_harmonic(m.frequency_hz, w, window_width_hz, m.mpc));
        if let Some(flag) = flag {
            out.candidates.push(OmaCandidate {
                frequency_hz: flag.frequency_hz,
                reason: flag.reason,
            });
            continue;
        }
        out.modes.push(OmaMode {
            frequency_hz: m.frequency_hz,
            zeta: None,
            shape: m.shape.clone(),
            mpc: m.mpc,
            method: "fdd".into(),
        });
    }
    out.finish()
}

/// The modes of EFDD: frequency and damping from each bell's correlation function. A peak
/// as narrow as the window is a harmonic whatever its fit (a line's correlation does not
/// decay, so EFDD itself would only say it could not fit it).
pub fn from_efdd(fdd: &FddResult, efdd: &EfddResult, window_width_hz: f64) -> OmaModes {
    let mut out = OmaModes::default();
    fdd_candidates(fdd, &mut out);
    out.warnings.extend(efdd.warnings.iter().cloned());
    for m in &fdd.modes {
        let narrow = s1_width_hz(fdd, m.index)
            .and_then(|w| peak_is_harmonic(m.frequency_hz, w, window_width_hz, m.mpc));
        if let Some(flag) = narrow {
            out.candidates.push(OmaCandidate {
                frequency_hz: flag.frequency_hz,
                reason: flag.reason,
            });
            continue;
        }
        if let Some(r) = efdd
            .rejected
            .iter()
            .find(|r| r.frequency_hz == m.frequency_hz)
        {
            out.candidates.push(OmaCandidate {
                frequency_hz: r.frequency_hz,
                reason: format!("EFDD: {}", r.reason),
            });
            continue;
        }
        let Some(e) = efdd.modes.iter().find(|e| e.fdd.index == m.index) else {
            continue;
        };
        if let Some(flag) = pole_is_harmonic(e.frequency_hz, e.zeta, m.mpc) {
            out.candidates.push(OmaCandidate {
                frequency_hz: flag.frequency_hz,
                reason: flag.reason,
            });
            continue;
        }
        out.modes.push(OmaMode {
            frequency_hz: e.frequency_hz,
            zeta: Some(e.zeta),
            shape: m.shape.clone(),
            mpc: m.mpc,
            method: "efdd".into(),
        });
    }
    out.finish()
}
