//! The hammer-test part of a report: the FRF step (`frf::estimate`, with its hit log) and
//! peak picking on its result (`modal::pick_modes`), as the `modalkit frf` / `modalkit modes`
//! JSON fields, plots and one CSV per FRF.

use super::choose::ForceChoice;
use super::sections::{FrfSection, ModesSection, PickedMode, SummaryZeta};
use super::{DataFile, Input, Plot, Section, Settings, plots};
use crate::Warning;
use crate::commands::{self, modes::ModesFound, modes::ModesParams};
use crate::frf::{self, FrfConfig, FrfResult};
use crate::modal::{self, FrfForm, ModalFrf, ModalResult};

/// What the FRF step produced.
pub struct FrfStep {
    /// The `frf` section of report.json.
    pub section: Section<FrfSection>,
    /// The FRF, when the step ran.
    pub result: Option<FrfResult>,
    /// A CSV per FRF.
    pub data_files: Vec<DataFile>,
    /// What the step found doubtful.
    pub warnings: Vec<Warning>,
}

/// A file name part from a channel name: ASCII letters, digits, `-` and `_` only (names come
/// from files and must not make paths).
pub fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    if s.trim_matches('_').is_empty() {
        "channel".into()
    } else {
        s
    }
}

/// Runs the FRF step on the recordings the plan chose.
pub fn frf_step(inputs: &[Input], force: &ForceChoice) -> FrfStep {
    let cfg = FrfConfig::new(
        force.input.clone(),
        frf::OutputSelection::channels(force.outputs.iter().cloned()),
    );
    let recs: Vec<crate::Recording> = force
        .recordings
        .iter()
        .filter_map(|&i| inputs.get(i).map(|inp| inp.recording.clone()))
        .collect();
    let result = match recs.as_slice() {
        [one] => frf::estimate(one, &cfg),
        many => frf::estimate_hits(many, &cfg),
    };
    match result {
        Ok(r) => {
            let mut data_files = Vec::new();
            for (k, o) in r.outputs.iter().enumerate() {
                let mut one = r.clone();
                one.outputs = vec![o.clone()];
                data_files.push(DataFile {
                    file_name: format!("frf_{}_{}.csv", k + 1, file_stem(&o.name)),
                    caption: format!("{} / {}", o.name, r.input_name),
                    contents: one.to_csv(),
                });
            }
            FrfStep {
                section: Section::Done(FrfSection { result: r.clone() }),
                warnings: r.warnings.clone(),
                result: Some(r),
                data_files,
            }
        }
        Err(e) => {
            // A hit log without a usable hit still says why each was rejected.
            let section = match &e {
                frf::FrfError::NoUsableHit { hits, .. } => Section::Failed {
                    reason: format!(
                        "{e}; hit log: {}",
                        hits.iter()
                            .map(|h| format!("{} at {:.3} s: {}", h.source, h.start_s, h.reason))
                            .collect::<Vec<_>>()
                            .join("; ")
                    ),
                },
                _ => Section::Failed {
                    reason: e.to_string(),
                },
            };
            FrfStep {
                section,
                result: None,
                data_files: Vec::new(),
                warnings: vec![Warning::new(super::codes::FRF_FAILED, e.to_string())],
            }
        }
    }
}

/// The FRFs as the LSCF step takes them: one [`ModalFrf`] per response in its measured form
/// (accelerance where the unit does not say; the modes step warns about that), coherence
/// attached when it carries information, DC left out (the force spectrum's mean is no FRF
/// worth the name; peak picking, which keeps it, searches from the first line above 0 Hz).
pub fn modal_inputs(r: &FrfResult) -> (Vec<f64>, Vec<ModalFrf>) {
    let outputs: Vec<ModalFrf> = r
        .outputs
        .iter()
        .map(|o| {
            let out = ModalFrf::new(
                o.name.clone(),
                o.form.unwrap_or(FrfForm::Accelerance),
                o.h1.clone(),
            );
            if r.coherence_informative() {
                out.with_coherence(o.coherence.clone())
            } else {
                out
            }
        })
        .collect();
    match r.frequency_hz.first() {
        Some(f0) if *f0 == 0.0 && r.frequency_hz.len() > 1 => (
            r.frequency_hz[1..].to_vec(),
            outputs
                .into_iter()
                .map(|mut o| {
                    o.values.remove(0);
                    if let Some(c) = &mut o.coherence {
                        c.remove(0);
                    }
                    o
                })
                .collect(),
        ),
        _ => (r.frequency_hz.clone(), outputs),
    }
}

/// Peak picking on the FRF result, by the `modes` command's own code
/// ([`commands::modes::analyse_estimated`]), shown as the library's [`ModalResult`] fields
/// plus each mode's summary damping.
///
/// The warnings are the modes step's (assumed forms, the result's, each mode's own naming the
/// mode and its frequency) except `coherence-one-average`: the FRF step has already warned
/// it, and the report lists every step's warnings in one list. `mains-line` is not repeated either: the report shows the mains lines in a table
/// of their own. The hits' bandwidth is placed against the modes by [`place_hit_bandwidth`].
pub fn modes_step(
    r: &FrfResult,
    first: Option<&crate::Recording>,
    settings: &Settings,
) -> (Section<ModesSection>, Option<ModalResult>, Vec<Warning>) {
    let params = ModesParams {
        fmin: settings.fmin_hz,
        fmax: settings.fmax_hz,
        max_modes: settings.max_modes,
        ..ModesParams::default()
    };
    let out = match commands::modes::analyse_estimated(r, first, &params) {
        Ok(out) => out,
        Err(e) => {
            let reason = match e {
                commands::CommandError::Modal { source, .. } => source.to_string(),
                other => other.to_string(),
            };
            return (Section::Failed { reason }, None, Vec::new());
        }
    };
    let ModesFound::Peak { result, .. } = out.found else {
        unreachable!("ModesParams::default() is peak picking")
    };
    let m = *result;
    let mut warnings: Vec<Warning> = out
        .frfs
        .warnings
        .into_iter()
        .filter(|w| w.code != crate::spectral::codes::COHERENCE_ONE_AVERAGE)
        .collect();
    let mut all = m.warnings.clone();
    all.extend(warnings.iter().cloned());
    let section = ModesSection {
        modes: m
            .modes
            .iter()
            .map(|mode| PickedMode {
                mode: mode.clone(),
                summary: summary_zeta(mode),
            })
            .collect(),
        mac: m.mac.clone(),
        mains: m.mains.clone(),
        rejected: m.rejected.clone(),
        candidates: m.candidates.clone(),
        gated: m.gated.clone(),
        outputs: m.outputs.clone(),
        df_hz: m.df_hz,
        warnings: all,
        settings: m.settings.clone(),
    };
    warnings.extend(m.warnings.iter().cloned());
    // Each mode's own warnings (few lines in the half-power band, disagreeing estimates, ...)
    // belong in the report's list too, saying which mode.
    for (i, mode) in m.modes.iter().enumerate() {
        warnings.extend(mode.warnings.iter().map(|w| {
            Warning::new(
                w.code.clone(),
                format!(
                    "mode {} ({:.3} Hz): {}",
                    i + 1,
                    mode.frequency_hz,
                    w.message
                ),
            )
        }));
    }
    (Section::Done(section), Some(m), warnings)
}

/// A mode's headline damping as the library chose it ([`modal::Mode::zeta`]: the single-mode
/// fit where it describes the peak, else half-power), for the report's summary columns.
pub fn summary_zeta(mode: &modal::Mode) -> Option<SummaryZeta> {
    mode.zeta.map(|value| SummaryZeta {
        value,
        method: mode.zeta_method.name(),
        why: mode.zeta_why.clone(),
    })
}

/// The FRF step warns `hit-bandwidth` whenever the hits excite less than most of the Nyquist
/// band, before any mode is known. Once the modes are picked the report can say whether that
/// matters: when every mode lies below the excited band, the warning becomes a note (returned)
/// saying so; when a mode lies above it, a `mode-above-bandwidth` warning names it.
pub fn place_hit_bandwidth(
    r: &FrfResult,
    modes: &ModalResult,
    warnings: &mut Vec<Warning>,
) -> Option<Warning> {
    let band = r.excited_band_hz();
    if !band.is_finite() {
        return None;
    }
    let above: Vec<f64> = modes
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .filter(|&f| f > band)
        .collect();
    for f in &above {
        warnings.push(frf::mode_above_bandwidth(*f, band));
    }
    let highest = modes
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    if !above.is_empty() || highest <= 0.0 {
        return None;
    }
    let at = warnings
        .iter()
        .position(|w| w.code == frf::codes::HIT_BANDWIDTH)?;
    warnings.remove(at);
    Some(Warning::new(
        frf::codes::HIT_BANDWIDTH,
        format!(
            "the hits excite up to {band:.1} Hz (force spectrum -10 dB), and every picked mode \
             lies below that (the highest at {highest:.3} Hz), so the modes are well excited; \
             only the FRF above {band:.1} Hz rests on little force"
        ),
    ))
}

/// The FRF plot with the picked modes marked.
pub fn frf_plot(r: &FrfResult, modes: Option<&ModalResult>) -> Option<Plot> {
    plots::frf(r, modes)
}
