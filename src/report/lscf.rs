//! The multi-mode fit in a report: LSCF poles over a range of orders, stabilization,
//! automatic selection and LSFD shapes (`modal::fit`) on the FRFs of the FRF step, when they
//! hold enough lines; the stabilization diagram, the synthesized FRFs over the measured ones,
//! and a table that sets each fitted mode beside the peak-picked one, with a sentence on each
//! disagreement. Peak picking stays the report's teaching path; the fit says where it can be
//! trusted.

use super::sections::{ComparisonRow, LscfMode, LscfSection, OutputFitError, StabilizationSummary};
use super::{Plot, Section, Settings};
use crate::Warning;
use crate::frf::FrfResult;
use crate::modal::fit::{DEFAULT_ORDERS, FitConfig, FitResult, fit_outputs};
use crate::modal::{ModalFrf, ModalResult};
use crate::plot::stabilization::{Background, render_stabilization};
use crate::plot::{Axis, Panel, Series, render};

/// Fewest FRF lines in the band for the fit: the highest order's denominator needs many more
/// equations than unknowns, and a short FRF is better read peak by peak.
pub const MIN_LINES: usize = 64;
/// A fitted and a picked mode closer than this (relative) are taken as the same mode.
pub const MATCH_REL: f64 = 0.02;
/// Frequencies of one mode that differ by more than this (relative) are called a disagreement.
pub const FREQ_AGREE_REL: f64 = 0.005;
/// Damping ratios of one mode that differ by more than this (relative) are a disagreement.
pub const ZETA_AGREE_REL: f64 = 0.3;

/// What the fit step produced.
pub struct LscfStep {
    /// The `lscf` section of report.json.
    pub section: Section<LscfSection>,
    /// The stabilization diagram and the fitted FRFs.
    pub plots: Vec<Plot>,
    /// What the fit found doubtful.
    pub warnings: Vec<Warning>,
}

/// The settings of the report's fit: the band of the peak picking (`--fmin`/`--fmax`) or every
/// line above 0 Hz, the default orders.
pub fn fit_config(settings: &Settings) -> FitConfig {
    let band = match (settings.fmin_hz, settings.fmax_hz) {
        (None, None) => None,
        (lo, hi) => Some((lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY))),
    };
    FitConfig {
        band_hz: band,
        orders: DEFAULT_ORDERS,
        ..FitConfig::default()
    }
}

/// Runs the fit on the FRF result and compares it with peak picking's modes.
pub fn lscf_step(r: &FrfResult, picked: Option<&ModalResult>, settings: &Settings) -> LscfStep {
    let (freq, outputs) = super::impact::modal_inputs(r);
    let config = fit_config(settings);
    let (lo, hi) = config.band_hz.unwrap_or((f64::MIN_POSITIVE, f64::INFINITY));
    let lines = freq.iter().filter(|&&f| f >= lo && f <= hi).count();
    if lines < MIN_LINES {
        return LscfStep {
            section: Section::NotApplicable {
                reason: format!(
                    "the FRFs hold {lines} lines in the band, fewer than the {MIN_LINES} a \
                     multi-mode fit needs; peak picking alone"
                ),
            },
            plots: Vec::new(),
            warnings: Vec::new(),
        };
    }
    let fit = match fit_outputs(&freq, &outputs, &config) {
        Ok(f) => f,
        Err(e) => {
            return LscfStep {
                section: Section::Failed {
                    reason: format!("LSCF: {e}"),
                },
                plots: Vec::new(),
                warnings: vec![Warning::new(super::codes::LSCF_FAILED, e.to_string())],
            };
        }
    };
    let mut warnings = Vec::new();
    if fit.modes.is_empty() {
        warnings.push(Warning::new(
            super::codes::LSCF_NO_MODES,
            "LSCF: no cluster of poles stayed stable over enough orders; the peak-picked modes \
             are not confirmed by a multi-mode fit",
        ));
    }
    let df = picked.map_or_else(
        || freq.windows(2).next().map_or(0.0, |w| w[1] - w[0]),
        |m| m.df_hz,
    );
    let comparison = compare(&fit, picked, df);
    let mut plots = Vec::new();
    plots.extend(stabilization_plot(&freq, &outputs, &fit));
    plots.extend(synthesis_plot(&freq, &outputs, &fit));
    LscfStep {
        section: Section::Done(fields(&fit, &outputs, comparison)),
        plots,
        warnings,
    }
}

/// The `modalkit modes --method lscf` fields (docs/modal.md), plus the comparison.
fn fields(fit: &FitResult, outputs: &[ModalFrf], comparison: Vec<ComparisonRow>) -> LscfSection {
    LscfSection {
        modes: fit
            .modes
            .iter()
            .map(|m| LscfMode {
                frequency_hz: m.frequency_hz,
                zeta: m.zeta,
                frequency_spread_hz: m.frequency_spread_hz,
                zeta_spread: m.zeta_spread,
                method: "lscf",
                shape: m.shape.clone(),
                mpc: m.mpc,
                mpd: m.mpd_deg,
                cluster_size: m.cluster_size,
            })
            .collect(),
        candidates: fit.rejected.clone(),
        fit_error: outputs
            .iter()
            .zip(&fit.fit_error_percent)
            .map(|(o, e)| OutputFitError {
                output: o.name.clone(),
                percent: *e,
            })
            .collect(),
        comparison,
        stabilization: StabilizationSummary {
            orders: fit.stabilization.orders.clone(),
            poles: fit.stabilization.poles.len(),
            dropped: fit.stabilization.dropped,
        },
        settings: fit.settings.clone(),
    }
}

/// One row of the comparison: a fitted mode, a picked one, or both, with what to make of it.
fn row(
    fitted: Option<&crate::modal::fit::FittedMode>,
    peak: Option<&crate::modal::Mode>,
    agreement: &'static str,
    note: String,
) -> ComparisonRow {
    ComparisonRow {
        lscf_frequency_hz: fitted.map(|m| m.frequency_hz),
        lscf_zeta: fitted.map(|m| m.zeta),
        peak_frequency_hz: peak.map(|m| m.frequency_hz),
        peak_zeta: peak.and_then(|m| m.zeta),
        agreement,
        note,
    }
}

/// Pairs each fitted mode with the nearest picked one within [`MATCH_REL`] (closest pairs
/// first) and says, in a sentence, where they disagree and why that can be.
pub fn compare(fit: &FitResult, picked: Option<&ModalResult>, df_hz: f64) -> Vec<ComparisonRow> {
    let peaks: &[crate::modal::Mode] = picked.map_or(&[], |m| &m.modes);
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, m) in fit.modes.iter().enumerate() {
        for (j, p) in peaks.iter().enumerate() {
            let d = (m.frequency_hz / p.frequency_hz - 1.0).abs();
            if d <= MATCH_REL {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut fit_of_peak: Vec<Option<usize>> = vec![None; peaks.len()];
    let mut peak_of_fit: Vec<Option<usize>> = vec![None; fit.modes.len()];
    for (_, i, j) in pairs {
        if peak_of_fit[i].is_none() && fit_of_peak[j].is_none() {
            peak_of_fit[i] = Some(j);
            fit_of_peak[j] = Some(i);
        }
    }
    let mut rows: Vec<(f64, ComparisonRow)> = Vec::new();
    for (i, m) in fit.modes.iter().enumerate() {
        let Some(j) = peak_of_fit[i] else {
            rows.push((
                m.frequency_hz,
                row(Some(m), None, "lscf-only", lscf_only(m, peaks, picked)),
            ));
            continue;
        };
        let p = &peaks[j];
        let df_rel = m.frequency_hz / p.frequency_hz - 1.0;
        let mut notes = Vec::new();
        let mut agreement = "agree";
        if df_rel.abs() > FREQ_AGREE_REL {
            agreement = "frequency";
            notes.push(format!(
                "The fit puts this mode {:.2} % {} than peak picking ({:.3} Hz against {:.3} Hz, \
                 line spacing {:.3} Hz): peak picking reads one peak, the fit uses every line of \
                 every FRF, so where the peak is flat, skewed by a neighbour or smeared by \
                 leakage the fit is the better estimate.",
                100.0 * df_rel.abs(),
                if df_rel > 0.0 { "higher" } else { "lower" },
                m.frequency_hz,
                p.frequency_hz,
                df_hz
            ));
        }
        if let Some(zp) = p.zeta
            && zp > 0.0
        {
            let dz = m.zeta / zp - 1.0;
            if dz.abs() > ZETA_AGREE_REL {
                if agreement == "agree" {
                    agreement = "damping";
                } else {
                    agreement = "frequency-damping";
                }
                notes.push(format!(
                    "Damping differs by {:.0} % ({:.3} % by the fit, spread {:.3} %; {:.3} % by \
                     peak picking, {}): a peak spanned by few lines, a neighbouring mode or a \
                     window bias the single-peak estimate; a large spread over the orders says \
                     the fit's damping is uncertain too.",
                    100.0 * dz.abs(),
                    100.0 * m.zeta,
                    100.0 * m.zeta_spread,
                    100.0 * zp,
                    p.zeta_method.name()
                ));
            }
        }
        if notes.is_empty() {
            notes.push(format!(
                "Both methods agree: frequencies within {:.2} %{}.",
                100.0 * df_rel.abs(),
                p.zeta.map_or(String::new(), |zp| format!(
                    ", damping {:.3} % against {:.3} %",
                    100.0 * m.zeta,
                    100.0 * zp
                ))
            ));
        }
        rows.push((
            m.frequency_hz,
            row(Some(m), Some(p), agreement, notes.join(" ")),
        ));
    }
    for (j, p) in peaks.iter().enumerate() {
        if fit_of_peak[j].is_some() {
            continue;
        }
        let near = fit
            .rejected
            .iter()
            .filter(|c| (c.frequency_hz / p.frequency_hz - 1.0).abs() <= MATCH_REL)
            .min_by(|a, b| {
                (a.frequency_hz - p.frequency_hz)
                    .abs()
                    .total_cmp(&(b.frequency_hz - p.frequency_hz).abs())
            });
        let why = match near {
            Some(c) => format!(
                " (the nearest cluster, {} pole(s) at {:.3} Hz, was left out: {})",
                c.cluster_size, c.frequency_hz, c.reason
            ),
            None => String::new(),
        };
        let note = format!(
            "Peak picking reports a mode at {:.3} Hz that no cluster of LSCF poles supports \
             over enough orders{why}: the peak may be noise, a leakage side lobe or a forced \
             line rather than a mode; check the stabilization diagram before using it.",
            p.frequency_hz
        );
        rows.push((p.frequency_hz, row(None, Some(p), "peak-only", note)));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    rows.into_iter().map(|(_, v)| v).collect()
}

fn lscf_only(
    m: &crate::modal::fit::FittedMode,
    peaks: &[crate::modal::Mode],
    picked: Option<&ModalResult>,
) -> String {
    let head = format!(
        "The fit finds a mode at {:.3} Hz ({} poles over the orders, zeta {:.3} %) that peak \
         picking does not report",
        m.frequency_hz,
        m.cluster_size,
        100.0 * m.zeta
    );
    let nearest = peaks.iter().min_by(|a, b| {
        (a.frequency_hz - m.frequency_hz)
            .abs()
            .total_cmp(&(b.frequency_hz - m.frequency_hz).abs())
    });
    if let Some(p) = nearest
        && (p.frequency_hz / m.frequency_hz - 1.0).abs() <= 4.0 * MATCH_REL
    {
        return format!(
            "{head}: it lies {:.2} % from the picked mode at {:.3} Hz, so the two probably \
             share one peak, which peak picking cannot split into two modes.",
            100.0 * (m.frequency_hz / p.frequency_hz - 1.0).abs(),
            p.frequency_hz
        );
    }
    let rejected = picked.and_then(|r| {
        r.candidates
            .iter()
            .filter(|c| (c.frequency_hz / m.frequency_hz - 1.0).abs() <= MATCH_REL)
            .min_by(|a, b| {
                (a.frequency_hz - m.frequency_hz)
                    .abs()
                    .total_cmp(&(b.frequency_hz - m.frequency_hz).abs())
            })
    });
    match rejected {
        Some(c) => format!(
            "{head}: peak picking saw a peak at {:.3} Hz and left it out ({}).",
            c.frequency_hz, c.reason
        ),
        None => format!(
            "{head}: no peak stands out there (a weak or heavily damped mode, or one hidden by \
             a stronger neighbour); the fit error and the synthesized FRF show whether it is \
             needed."
        ),
    }
}

/// The sum of |H| over the outputs at every line (the diagram's background).
fn sum_magnitude(freq: &[f64], outputs: &[ModalFrf]) -> Vec<f64> {
    (0..freq.len())
        .map(|k| outputs.iter().map(|o| o.values[k].norm()).sum())
        .collect()
}

fn stabilization_plot(freq: &[f64], outputs: &[ModalFrf], fit: &FitResult) -> Option<Plot> {
    let sum = sum_magnitude(freq, outputs);
    let selected: Vec<f64> = fit.modes.iter().map(|m| m.frequency_hz).collect();
    let svg = render_stabilization(
        &fit.stabilization,
        Some(Background {
            label: "sum |H|",
            frequency_hz: freq,
            values: &sum,
        }),
        &selected,
        super::plots::PLOT_WIDTH,
        2 * super::plots::PANEL_HEIGHT,
    )
    .ok()?;
    Some(Plot {
        file_name: "stabilization_lscf.svg".into(),
        section: "lscf".into(),
        caption: format!(
            "LSCF stabilization diagram, orders {}..{}: poles by class over sum |H|, the \
             selected modes marked",
            fit.settings.orders.0, fit.settings.orders.1
        ),
        svg,
    })
}

/// Measured and synthesized |H| of every output over the fitted band.
fn synthesis_plot(freq: &[f64], outputs: &[ModalFrf], fit: &FitResult) -> Option<Plot> {
    let form = outputs.first()?.form;
    let lines = &fit.synthesis_lines;
    let f: Vec<f64> = lines.iter().filter_map(|&k| freq.get(k).copied()).collect();
    if f.len() < 2 {
        return None;
    }
    let mut panel = Panel::new(
        format!(
            "Measured and synthesized FRFs ({}, LSFD with {} mode(s) and residual terms)",
            form.name(),
            fit.modes.len()
        ),
        Axis::linear("frequency [Hz]"),
        Axis::log("|H|"),
    );
    for (o, (syn, err)) in outputs
        .iter()
        .zip(fit.synthesized.iter().zip(&fit.fit_error_percent))
    {
        let measured = crate::modal::in_form(&o.values, freq, o.form, form);
        let keep = |v: f64| v.is_finite() && v > 0.0;
        let (mf, mv): (Vec<f64>, Vec<f64>) = lines
            .iter()
            .filter_map(|&k| Some((*freq.get(k)?, measured.get(k)?.norm())))
            .filter(|(_, v)| keep(*v))
            .unzip();
        let (sf, sv): (Vec<f64>, Vec<f64>) = f
            .iter()
            .zip(syn)
            .map(|(&fk, h)| (fk, h.norm()))
            .filter(|(_, v)| keep(*v))
            .unzip();
        panel = panel.with(Series::line(format!("{} measured", o.name), mf, mv));
        panel = panel.with(Series::line(
            format!("{} synthesized (error {:.1} %)", o.name, err),
            sf,
            sv,
        ));
    }
    for m in &fit.modes {
        panel
            .markers
            .push((m.frequency_hz, format!("{:.2}", m.frequency_hz)));
    }
    let svg = render(
        &[panel],
        super::plots::PLOT_WIDTH,
        super::plots::PANEL_HEIGHT + 80,
    )
    .ok()?;
    Some(Plot {
        file_name: "frf_synthesized.svg".into(),
        section: "lscf".into(),
        caption: "Measured FRFs and the FRFs synthesized from the LSCF poles and LSFD residues"
            .into(),
        svg,
    })
}
