//! From a method's raw output to the reported list: accepted modes (ordered by frequency) and
//! candidates with the reason each was left out (a gate failed, a mains line, a harmonic).

use serde::Serialize;

use super::efdd::EfddResult;
use super::fdd::FddResult;
use super::harmonics::{peak_is_harmonic, pole_is_harmonic};
use super::ssi::SsiResult;
use super::{OmaMode, shape_components};
use crate::Warning;
use crate::damping::{SpectrumKind, half_power_at};
use crate::modal::{
    ClusterConfig, Selection, Stabilization, StabilizationConfig, select_modes, stabilize,
};

/// A peak or pole that is not reported as a mode, and why.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct OmaCandidate {
    /// Its frequency, Hz.
    pub frequency_hz: f64,
    /// Why it is not a mode.
    pub reason: String,
}

/// Modes and candidates of one OMA run.
#[derive(Debug, Clone, PartialEq, Serialize, Default, schemars::JsonSchema)]
pub struct OmaModes {
    /// The accepted modes, by frequency.
    pub modes: Vec<OmaMode>,
    /// Peaks and poles not accepted, with the reason.
    pub candidates: Vec<OmaCandidate>,
    /// Warnings with stable codes.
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
                super::codes::OMA_HARMONIC,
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

/// SSI after stabilization and automatic selection.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SsiSelection {
    /// The classified poles of every order.
    pub stabilization: Stabilization,
    /// The clusters of stable poles, selected and rejected.
    pub selection: Selection,
    /// The modes and candidates from the selection.
    #[serde(flatten)]
    pub modes: OmaModes,
}

/// Classifies the poles of every order (the stabilization shared with LSCF), clusters them
/// into modes, and flags harmonic lines: a selected mode with damping below
/// [`super::harmonics::HARMONIC_MAX_ZETA`] and a real shape, or a line of nearly undamped poles
/// recurring over the orders (a steady sinusoid can come out with a slightly negative damping,
/// which the stabilization drops as unstable without a word).
pub fn from_ssi(
    ssi: &SsiResult,
    outputs: &[String],
    stabilization: &StabilizationConfig,
    cluster: &ClusterConfig,
) -> SsiSelection {
    let stab = stabilize(&ssi.orders, stabilization);
    let selection = select_modes(&stab, cluster);
    let mut out = OmaModes::default();
    for r in &selection.rejected {
        out.candidates.push(OmaCandidate {
            frequency_hz: r.frequency_hz,
            reason: format!("SSI: {}", r.reason),
        });
    }
    for m in &selection.modes {
        let shape = m.pole.vector.clone().unwrap_or_default();
        let mpc = super::mpc(&shape);
        if let Some(flag) = pole_is_harmonic(m.frequency_hz, m.zeta, mpc) {
            out.candidates.push(OmaCandidate {
                frequency_hz: flag.frequency_hz,
                reason: flag.reason,
            });
            continue;
        }
        out.modes.push(OmaMode {
            frequency_hz: m.frequency_hz,
            zeta: Some(m.zeta),
            shape: shape_components(&shape, outputs),
            mpc,
            method: "ssi".into(),
        });
    }
    let needed = ((cluster.min_share * ssi.orders.len() as f64).ceil() as usize).max(1);
    for line in undamped_lines(ssi, stabilization.band_hz, needed) {
        let known = out.candidates.iter().any(|c| {
            c.reason.starts_with("harmonic") && (c.frequency_hz / line - 1.0).abs() < 0.002
        });
        if !known {
            out.candidates.push(OmaCandidate {
                frequency_hz: line,
                reason: format!(
                    "harmonic: poles with |damping| below {:.1} % and a real shape at {line:.4} Hz \
                     in at least {needed} orders: a steady line, not a mode",
                    100.0 * super::harmonics::HARMONIC_MAX_ZETA
                ),
            });
        }
    }
    SsiSelection {
        stabilization: stab,
        selection,
        modes: out.finish(),
    }
}

/// Frequencies where poles with |zeta| below the harmonic bound and a real shape recur in at
/// least `needed` orders (grouped within 0.2 %).
fn undamped_lines(ssi: &SsiResult, band: Option<(f64, f64)>, needed: usize) -> Vec<f64> {
    let mut f: Vec<f64> = ssi
        .orders
        .iter()
        .flat_map(|o| o.poles.iter())
        .filter(|p| {
            p.zeta.abs() < super::harmonics::HARMONIC_MAX_ZETA
                && p.vector
                    .as_ref()
                    .is_some_and(|v| super::mpc(v) >= super::harmonics::HARMONIC_MIN_MPC)
                && band.is_none_or(|(lo, hi)| p.frequency_hz >= lo && p.frequency_hz <= hi)
        })
        .map(|p| p.frequency_hz)
        .collect();
    f.sort_by(f64::total_cmp);
    let mut lines = Vec::new();
    let mut start = 0;
    for k in 1..=f.len() {
        if k == f.len() || f[k] / f[k - 1] - 1.0 > 0.002 {
            if k - start >= needed {
                lines.push(f[start + (k - start) / 2]);
            }
            start = k;
        }
    }
    lines
}
