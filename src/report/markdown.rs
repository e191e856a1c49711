//! `report.md`: the summary and tables in Markdown, for a lab notebook or an issue.
//! Text from users or files goes through [`super::escape::markdown_cell`].

use std::fmt::Write as _;

use serde::Serialize;
use serde_json::Value;

use super::escape::markdown_cell as md;
use super::html::fmt_num;
use super::{Report, Section};
use crate::sampling::Severity;

fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => "—".into(),
        Some(Value::Number(n)) => n.as_f64().map(fmt_num).unwrap_or_default(),
        Some(Value::String(s)) => md(s),
        Some(Value::Bool(b)) => if *b { "yes" } else { "no" }.into(),
        Some(Value::Array(a)) if a.len() <= 4 => {
            let parts: Vec<String> = a.iter().map(|x| cell(Some(x))).collect();
            format!("\\[{}\\]", parts.join(", "))
        }
        Some(other) => md(&other.to_string()),
    }
}

fn table(out: &mut String, items: &[Value], cols: &[&str]) {
    let cols: Vec<&str> = cols
        .iter()
        .copied()
        .filter(|c| items.iter().any(|i| i.get(c).is_some()))
        .collect();
    if cols.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "| {} |",
        cols.iter().map(|c| md(c)).collect::<Vec<_>>().join(" | ")
    );
    let _ = writeln!(out, "|{}|", vec!["---"; cols.len()].join("|"));
    for item in items {
        let row: Vec<String> = cols.iter().map(|c| cell(item.get(c))).collect();
        let _ = writeln!(out, "| {} |", row.join(" | "));
    }
    out.push('\n');
}

/// The rows of a table of typed items, by field name as report.json writes them.
fn rows<T: Serialize>(items: &[T]) -> Vec<Value> {
    items
        .iter()
        .map(|i| serde_json::to_value(i).unwrap_or(Value::Null))
        .collect()
}

fn reason<T>(s: &Section<T>) -> String {
    format!("*{}*\n\n", md(s.reason().unwrap_or_default()))
}

/// Renders the summary and tables as Markdown.
pub fn render(report: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# modalkit report\n");
    let _ = writeln!(
        out,
        "modalkit {} · inputs: {}\n",
        md(&report.modalkit_version),
        report
            .input
            .iter()
            .map(|f| md(&f.path))
            .collect::<Vec<_>>()
            .join(", ")
    );
    out.push_str("## Modes\n\n");
    match &report.modes {
        Section::Done(modes) => match modes.modes.as_slice() {
            m if !m.is_empty() => {
                table(
                    &mut out,
                    &rows(m),
                    &[
                        "frequency_hz",
                        "zeta_summary",
                        "zeta_summary_method",
                        "zeta_half_power",
                        "zeta_fit",
                        "method",
                        "coherence",
                        "magnitude",
                    ],
                );
                for (i, mode) in m.iter().enumerate() {
                    if let Some(z) = &mode.summary
                        && z.method != "half-power"
                    {
                        let _ = writeln!(
                            out,
                            "- mode {}: zeta from the SDOF fit: {}",
                            i + 1,
                            md(&z.why)
                        );
                    }
                }
                out.push('\n');
            }
            _ => out.push_str("No modes were found.\n\n"),
        },
        other => out.push_str(&reason(other)),
    }
    if let Section::Done(l) = &report.lscf {
        out.push_str("## Multi-mode fit (LSCF) against peak picking\n\n");
        match l.comparison.as_slice() {
            comparison if !comparison.is_empty() => {
                table(
                    &mut out,
                    &rows(comparison),
                    &[
                        "lscf_frequency_hz",
                        "peak_frequency_hz",
                        "lscf_zeta",
                        "peak_zeta",
                        "agreement",
                    ],
                );
                for r in comparison {
                    let _ = writeln!(out, "- {}", md(&r.note));
                }
                out.push('\n');
            }
            _ => out.push_str("No modes by either method.\n\n"),
        }
    }
    for r in &report.recordings {
        if let Section::Done(o) = &r.oma {
            let _ = writeln!(out, "## Operational modal analysis: {}\n", md(&r.path));
            match o.modes.as_slice() {
                m if !m.is_empty() => {
                    out.push_str("Modes FDD and SSI agree on:\n\n");
                    table(
                        &mut out,
                        &rows(m),
                        &[
                            "frequency_hz",
                            "zeta",
                            "fdd_frequency_hz",
                            "efdd_zeta",
                            "mpc",
                            "mac_fdd_ssi",
                        ],
                    );
                    out.push('\n');
                }
                _ => out.push_str("FDD and SSI agree on no mode.\n\n"),
            }
            for m in o.fdd_only.iter().chain(&o.ssi_only) {
                let _ = writeln!(out, "- {}", md(&m.note));
            }
            out.push('\n');
        }
    }
    out.push_str("## Damping from free decays\n\n");
    let mut damping_rows = Vec::new();
    for r in &report.recordings {
        match &r.damping {
            Section::Done(d) => {
                let mut row = serde_json::to_value(d).unwrap_or(Value::Null);
                if let Some(m) = row.as_object_mut() {
                    m.insert("file".into(), Value::String(r.path.clone()));
                }
                damping_rows.push(row);
            }
            Section::NotApplicable { .. } => {}
            other => {
                let _ = write!(out, "{}: {}", md(&r.path), reason(other));
            }
        }
    }
    if damping_rows.is_empty() {
        out.push_str("No free-decay analysis.\n\n");
    } else {
        table(
            &mut out,
            &damping_rows,
            &[
                "file",
                "natural_frequency_hz",
                "damped_frequency_hz",
                "zeta",
                "zeta_ci95",
                "log_decrement",
                "peaks_used",
            ],
        );
    }
    if let Some(f) = report.frf.done() {
        out.push_str("## Hits\n\n");
        table(
            &mut out,
            &rows(&f.result.hits),
            &["source", "start_s", "peak_force", "accepted", "reason"],
        );
    }
    out.push_str("## Checks and warnings\n\n");
    let mut n = 0;
    for r in &report.recordings {
        if let Some(c) = r.check.done() {
            for f in &c.findings {
                n += 1;
                let severity = match f.severity {
                    Severity::Info => "info",
                    Severity::Warning => "warning",
                    Severity::Error => "error",
                };
                let _ = writeln!(
                    out,
                    "- **{}** `{}` {}: {}",
                    md(severity),
                    f.code.replace('`', "'"),
                    md(&r.path),
                    md(&f.message)
                );
            }
        }
    }
    for w in &report.warnings {
        n += 1;
        let _ = writeln!(out, "- `{}` {}", w.code.replace('`', "'"), md(&w.message));
    }
    if n == 0 {
        out.push_str("None.\n");
    }
    for w in &report.notes {
        let _ = writeln!(
            out,
            "- note: `{}` {}",
            w.code.replace('`', "'"),
            md(&w.message)
        );
    }
    out.push_str("\n## What was analysed, and why\n\n| step | runs | why | to change it |\n|---|---|---|---|\n");
    for d in &report.plan {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            md(&d.step),
            if d.run { "yes" } else { "no" },
            md(&d.reason),
            md(&d.change)
        );
    }
    out.push_str("\n## Inputs\n\n| file | sha256 | sample rate [Hz] | samples | channels |\n|---|---|---|---|---|\n");
    for (f, r) in report.input.iter().zip(&report.recordings) {
        let chans: Vec<String> = r.roles.iter().map(|(c, _)| md(c)).collect();
        let _ = writeln!(
            out,
            "| {} | `{}` | {} | {} | {} |",
            md(&f.path),
            f.sha256.replace('`', ""),
            fmt_num(r.sample_rate_hz),
            r.samples,
            chans.join(", ")
        );
    }
    out.push_str("\nThe full results, with every setting, are in `report.json`; plots in the `.svg` files; the page in `report.html`.\n");
    out
}
