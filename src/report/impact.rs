//! The hammer-test part of a report: the FRF step (`frf::estimate`, with its hit log) and
//! peak picking on its result (`modal::pick_modes`), as the `modalkit frf` / `modalkit modes`
//! JSON fields, plots and one CSV per FRF.

use serde_json::{Value, json};

use super::choose::ForceChoice;
use super::{DataFile, Input, Plot, Section, Settings, plots};
use crate::Warning;
use crate::frf::{self, FrfConfig, FrfResult};
use crate::modal::{self, FrfForm, ModalResult, OutputFrf, PickConfig};

/// What the FRF step produced.
pub struct FrfStep {
    pub section: Section<Value>,
    pub result: Option<FrfResult>,
    pub plots: Vec<Plot>,
    pub data_files: Vec<DataFile>,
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
            let mut value = r.to_json();
            if let Some(m) = value.as_object_mut() {
                m.insert(
                    "settings".into(),
                    serde_json::to_value(&r.settings).unwrap_or(Value::Null),
                );
                m.insert(
                    "warnings".into(),
                    serde_json::to_value(&r.warnings).unwrap_or(Value::Null),
                );
            }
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
                section: Section::Done(value),
                warnings: r.warnings.clone(),
                result: Some(r),
                plots: Vec::new(),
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
                plots: Vec::new(),
                data_files: Vec::new(),
                warnings: vec![Warning::new("frf-failed", e.to_string())],
            }
        }
    }
}

/// The FRF form peak picking assumes for a measured output, and a warning when the unit did
/// not say.
fn pick_form(
    form: Option<crate::model::FrfForm>,
    output: &str,
    unit: &str,
) -> (FrfForm, Option<Warning>) {
    use crate::model::FrfForm as Measured;
    match form {
        Some(Measured::Receptance) => (FrfForm::Receptance, None),
        Some(Measured::Mobility) => (FrfForm::Mobility, None),
        Some(Measured::Accelerance) => (FrfForm::Accelerance, None),
        None => (
            FrfForm::Accelerance,
            Some(Warning::new(
                "frf-form-assumed",
                format!(
                    "the unit of '{output}' ('{unit}') is not a motion unit: peak picking assumes \
                     an accelerometer (accelerance); frequencies hardly depend on it, mode-shape \
                     signs and damping corrections do. Give the unit (CSV header or --units)"
                ),
            )),
        ),
    }
}

/// The FRFs as the modal steps take them: one [`OutputFrf`] per response in its measured form
/// (coherence attached when it carries information), DC left out (the force spectrum's mean
/// is no FRF worth the name), and the warnings of assumed forms.
pub fn modal_inputs(r: &FrfResult) -> (Vec<f64>, Vec<OutputFrf>, Vec<Warning>) {
    let mut warnings = Vec::new();
    let outputs: Vec<OutputFrf> = r
        .outputs
        .iter()
        .map(|o| {
            let (form, w) = pick_form(o.form, &o.name, &o.unit);
            warnings.extend(w);
            let out = OutputFrf::new(o.name.clone(), form, o.h1.clone());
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
            warnings,
        ),
        _ => (r.frequency_hz.clone(), outputs, warnings),
    }
}

/// Peak picking on the FRF result: the `modalkit modes` fields.
pub fn modes_step(
    r: &FrfResult,
    first: Option<&crate::Recording>,
    settings: &Settings,
) -> (Section<Value>, Option<ModalResult>, Vec<Warning>) {
    let (freq, outputs, mut warnings) = modal_inputs(r);
    let cfg = PickConfig {
        fmin_hz: settings.fmin_hz,
        fmax_hz: settings.fmax_hz,
        max_modes: settings.max_modes,
        exponential_tau_s: r.settings.exponential.map(|e| e.tau_s),
        ..PickConfig::default()
    };
    match modal::pick_modes(&freq, &outputs, &cfg) {
        Ok(mut m) => {
            if let Some(rec) = first {
                m.add_spectrum_mains(spectrum_mains(r, rec, &cfg.mains_hz));
            }
            let mut value = serde_json::to_value(&m).unwrap_or(Value::Null);
            if let Some(obj) = value.as_object_mut() {
                let modes: Vec<Value> = m
                    .modes
                    .iter()
                    .map(|mode| {
                        let mut v = serde_json::to_value(mode).unwrap_or(Value::Null);
                        if let Some(o) = v.as_object_mut() {
                            // `method` as cli.md names it: how f_n was found.
                            o.insert("method".into(), json!(mode.method.name()));
                            if let Some(z) = summary_zeta(mode) {
                                o.insert("zeta_summary".into(), json!(z.value));
                                o.insert("zeta_summary_method".into(), json!(z.method));
                                o.insert("zeta_summary_why".into(), json!(z.why));
                            }
                        }
                        v
                    })
                    .collect();
                obj.insert("modes".into(), Value::Array(modes));
                let mut all = m.warnings.clone();
                all.extend(warnings.iter().cloned());
                obj.insert(
                    "warnings".into(),
                    serde_json::to_value(&all).unwrap_or(Value::Null),
                );
            }
            warnings.extend(m.warnings.iter().cloned());
            // Each mode's own warnings (few lines in the half-power band, disagreeing
            // estimates, ...) belong in the report's list too, saying which mode.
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
            (Section::Done(value), Some(m), warnings)
        }
        Err(e) => (
            Section::Failed {
                reason: e.to_string(),
            },
            None,
            warnings,
        ),
    }
}

/// The damping a report's summary shows for a mode, which estimate it is, and why.
pub struct SummaryZeta {
    pub value: f64,
    /// `half-power` or `sdof-fit`, as in the modes table's column names.
    pub method: &'static str,
    pub why: String,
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

/// Mains lines the sampling checks find in each response's own spectrum (`mains-hum`): hum is
/// a steady sinusoid and shows there even where the FRF hides it under the structure's
/// response (what `modalkit modes` does).
fn spectrum_mains(
    r: &FrfResult,
    rec: &crate::Recording,
    mains_hz: &[f64],
) -> Vec<modal::MainsLine> {
    use crate::sampling::{CheckConfig, check_recording};
    let channels: Vec<usize> = r
        .outputs
        .iter()
        .filter_map(|o| rec.channel_index(&o.name).ok())
        .collect();
    let cfg = CheckConfig {
        channels: Some(channels),
        ..CheckConfig::default()
    };
    let Ok(report) = check_recording(rec, &cfg, &[]) else {
        return Vec::new();
    };
    modal::peaks::mains_lines_from_findings(&report.findings, mains_hz)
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
        warnings.push(Warning::new(
            "mode-above-bandwidth",
            format!(
                "the mode at {f:.3} Hz lies above the hits' -10 dB bandwidth of {band:.1} Hz: it \
                 is poorly excited and its FRF rests on little force; use a harder tip"
            ),
        ));
    }
    let highest = modes
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .fold(0.0, f64::max);
    if !above.is_empty() || highest <= 0.0 {
        return None;
    }
    let at = warnings.iter().position(|w| w.code == "hit-bandwidth")?;
    warnings.remove(at);
    Some(Warning::new(
        "hit-bandwidth",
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
