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
    let cfg = FrfConfig::new(force.input.clone(), force.outputs.join(","));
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

/// Peak picking on the FRF result: the `modalkit modes` fields.
pub fn modes_step(
    r: &FrfResult,
    first: Option<&crate::Recording>,
    settings: &Settings,
) -> (Section<Value>, Option<ModalResult>, Vec<Warning>) {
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
    let cfg = PickConfig {
        fmin_hz: settings.fmin_hz,
        fmax_hz: settings.fmax_hz,
        max_modes: settings.max_modes,
        exponential_tau_s: r.settings.exponential.map(|e| e.tau_s),
        ..PickConfig::default()
    };
    // DC has no FRF worth the name (the force spectrum's mean); start at the first line.
    let (freq, outputs) = match r.frequency_hz.first() {
        Some(f0) if *f0 == 0.0 && r.frequency_hz.len() > 1 => (
            &r.frequency_hz[1..],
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
        _ => (&r.frequency_hz[..], outputs),
    };
    match modal::pick_modes(freq, &outputs, &cfg) {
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

/// The FRF plot with the picked modes marked.
pub fn frf_plot(r: &FrfResult, modes: Option<&ModalResult>) -> Option<Plot> {
    plots::frf(r, modes)
}
