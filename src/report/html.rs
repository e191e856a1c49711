//! `report.html`: one self-contained page (inline CSS and SVG; no scripts, fonts or anything
//! else fetched), readable on a laptop and printable.
//!
//! Layout: the summary first (modes, damping, the warnings that matter, what was analysed and
//! why), then a section per recording and analysis with its plot, numbers and settings, then the
//! provenance (files with sha256, sample rates, channels, modalkit version, every parameter).
//! All text from users or files goes through [`super::escape::html`].

use std::fmt::Write as _;

use serde::Serialize;
use serde_json::{Map, Value};

use super::escape::html as esc;
use super::{DataFile, ExcerptNote, Plot, RecordingReport, Report, Section};
use crate::sampling::Severity;

/// Arrays longer than this are data for plots and CSV, not for a table of numbers.
const MAX_ARRAY_IN_TABLE: usize = 8;

pub(crate) const CSS: &str = r#"
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
  margin: 0 auto; max-width: 940px; padding: 1.5rem 1.25rem 3rem; color: #1b1f24; line-height: 1.45;
  background: #fff; }
h1 { font-size: 1.7rem; margin: 0 0 .2rem; }
h2 { font-size: 1.3rem; margin: 2.2rem 0 .6rem; padding-bottom: .25rem; border-bottom: 2px solid #d0d7de; }
h3 { font-size: 1.08rem; margin: 1.5rem 0 .5rem; }
p.sub { color: #57606a; margin: 0 0 1rem; }
table { border-collapse: collapse; margin: .4rem 0 1rem; font-size: .9rem; }
th, td { border: 1px solid #d0d7de; padding: .25rem .55rem; text-align: left; vertical-align: top; }
th { background: #f6f8fa; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code, pre, .mono { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, "Liberation Mono", monospace; font-size: .85em; }
.hash { font-family: ui-monospace, Menlo, Consolas, monospace; font-size: .78em; word-break: break-all; }
pre { background: #f6f8fa; padding: .7rem; overflow-x: auto; border-radius: 4px; }
.card { border: 1px solid #d0d7de; border-radius: 6px; padding: .8rem 1rem; margin: .8rem 0; background: #fbfcfd; }
.status { display: inline-block; padding: 0 .45rem; border-radius: 3px; font-size: .82rem; font-weight: 600; }
.ok { background: #dafbe1; color: #116329; }
.warning { background: #fff8c5; color: #7d4e00; }
.error { background: #ffebe9; color: #a40e26; }
.na { background: #eaeef2; color: #57606a; }
.muted { color: #57606a; }
.settings { color: #57606a; font-size: .85rem; line-height: 1.6; }
.settings span { white-space: nowrap; }
.note { background: #fff8c5; border-left: 3px solid #d4a72c; padding: 0.3rem 0.6rem; }
figure { margin: .6rem 0 1.2rem; }
figure .plot svg { max-width: 100%; height: auto; display: block; border: 1px solid #eaeef2; }
figcaption { font-size: .85rem; color: #57606a; margin-top: .25rem; }
ul.warnings li { margin: .2rem 0; }
nav.toc { font-size: .9rem; }
nav.toc a { color: #0969da; }
a { color: #0969da; }
@media print {
  body { max-width: none; padding: 0; font-size: 10.5pt; }
  h2 { break-after: avoid; }
  figure, table, .card { break-inside: avoid; }
  nav.toc { display: none; }
  a { color: inherit; text-decoration: none; }
}
"#;

/// Formats a number for a table: 6 significant digits, scientific when very small or large.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = 5 - a.log10().floor() as i32;
        let s = format!("{:.*}", digits.max(0) as usize, v);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.4e}")
    }
}

fn cell(v: &Value) -> String {
    match v {
        Value::Null => "—".into(),
        Value::Bool(b) => if *b { "yes" } else { "no" }.into(),
        Value::Number(n) => n.as_f64().map(fmt_num).unwrap_or_else(|| n.to_string()),
        Value::String(s) => esc(s),
        Value::Array(a) if a.is_empty() => "—".into(),
        Value::Array(a) if a.len() <= MAX_ARRAY_IN_TABLE && a.iter().all(|x| !x.is_object()) => {
            let parts: Vec<String> = a.iter().map(cell).collect();
            format!("[{}]", parts.join(", "))
        }
        Value::Array(a) if !a.is_empty() && a.iter().all(|x| x.get("code").is_some()) => {
            let codes: Vec<String> = a
                .iter()
                .filter_map(|x| x.get("code").and_then(Value::as_str))
                .map(esc)
                .collect();
            codes.join(", ")
        }
        Value::Array(a) => format!("<span class=\"muted\">{} values</span>", a.len()),
        Value::Object(m) => {
            let parts: Vec<String> = m
                .iter()
                .filter(|(_, v)| {
                    !v.is_array() || v.as_array().is_some_and(|a| a.len() <= MAX_ARRAY_IN_TABLE)
                })
                .map(|(k, v)| format!("{}: {}", esc(k), cell(v)))
                .collect();
            parts.join("; ")
        }
    }
}

fn td(v: &Value) -> String {
    if v.is_number() {
        format!("<td class=\"num\">{}</td>", cell(v))
    } else {
        format!("<td>{}</td>", cell(v))
    }
}

/// A two-column table of the scalar (and short array) fields of an object, skipping `skip`.
fn kv_table(out: &mut String, map: &Map<String, Value>, skip: &[&str]) {
    let rows: Vec<(&String, &Value)> = map
        .iter()
        .filter(|(k, v)| {
            !skip.contains(&k.as_str())
                && match v {
                    Value::Array(a) => {
                        a.len() <= MAX_ARRAY_IN_TABLE && a.iter().all(|x| !x.is_object())
                    }
                    Value::Object(_) => false,
                    _ => true,
                }
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    out.push_str("<table>");
    for (k, v) in rows {
        let _ = write!(out, "<tr><th>{}</th>{}</tr>", esc(k), td(v));
    }
    out.push_str("</table>");
}

/// A table of an array of objects with exactly these columns: (JSON key, header).
fn exact_table(out: &mut String, items: &[Value], cols: &[(&str, &str)]) {
    let cols: Vec<&(&str, &str)> = cols
        .iter()
        .filter(|(k, _)| items.iter().any(|i| i.get(k).is_some()))
        .collect();
    out.push_str("<table><tr>");
    for (_, h) in &cols {
        let _ = write!(out, "<th>{}</th>", esc(h));
    }
    out.push_str("</tr>");
    for item in items {
        out.push_str("<tr>");
        for (k, _) in &cols {
            out.push_str(&td(item.get(k).unwrap_or(&Value::Null)));
        }
        out.push_str("</tr>");
    }
    out.push_str("</table>");
}

/// Columns of the modes tables.
const MODE_COLUMNS: [(&str, &str); 11] = [
    ("frequency_hz", "f_n [Hz]"),
    ("zeta_summary", "zeta"),
    ("zeta_summary_method", "zeta from"),
    ("zeta_half_power", "zeta (half-power)"),
    ("zeta_fit", "zeta (SDOF fit)"),
    ("method", "f_n from"),
    ("coherence", "coherence at peak"),
    ("peak_to_noise", "peak / noise"),
    ("prominence_db", "prominence [dB]"),
    ("reference_output", "reference output"),
    ("warnings", "warnings"),
];

/// Columns of the per-channel statistics.
const STAT_COLUMNS: [(&str, &str); 10] = [
    ("name", "channel"),
    ("unit", "unit"),
    ("min", "min"),
    ("max", "max"),
    ("mean", "mean"),
    ("rms", "rms"),
    ("std", "std"),
    ("peak", "peak"),
    ("crest_factor", "crest factor"),
    ("clipped_samples", "clipped samples"),
];

/// A table of an array of objects, columns in `preferred` order first, then any others seen.
fn list_table(out: &mut String, items: &[Value], preferred: &[&str]) {
    let mut cols: Vec<String> = preferred.iter().map(|s| s.to_string()).collect();
    cols.retain(|c| items.iter().any(|i| i.get(c).is_some()));
    for item in items {
        if let Some(m) = item.as_object() {
            for (k, v) in m {
                let short = !matches!(v, Value::Array(a) if a.len() > MAX_ARRAY_IN_TABLE);
                if short && !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
    }
    out.push_str("<table><tr>");
    for c in &cols {
        let _ = write!(out, "<th>{}</th>", esc(c));
    }
    out.push_str("</tr>");
    for item in items {
        out.push_str("<tr>");
        for c in &cols {
            out.push_str(&td(item.get(c).unwrap_or(&Value::Null)));
        }
        out.push_str("</tr>");
    }
    out.push_str("</table>");
}

/// A section's settings as one compact line of `name = value` (a table of a dozen one-word
/// rows took a screen height per section).
fn settings_block(out: &mut String, v: &Value) {
    if let Some(m) = v.get("settings").and_then(Value::as_object) {
        let items: Vec<String> = m
            .iter()
            .filter(|(_, v)| match v {
                Value::Array(a) => {
                    a.len() <= MAX_ARRAY_IN_TABLE && a.iter().all(|x| !x.is_object())
                }
                Value::Object(_) => false,
                _ => true,
            })
            .map(|(k, v)| format!("<span><b>{}</b> = {}</span>", esc(k), cell(v)))
            .collect();
        if !items.is_empty() {
            let _ = write!(
                out,
                "<p class=\"settings\">Settings: {}</p>",
                items.join(" · ")
            );
        }
    }
}

/// An SVG from plotters is inlined only if it is what we expect: one `<svg>` element with no
/// script or foreign content (plotters escapes text; this guards against our own mistakes).
pub(crate) fn safe_svg(svg: &str) -> Option<&str> {
    let s = svg.trim_start();
    let lower = s.to_ascii_lowercase();
    let handler_in_a_tag = lower
        .split('<')
        .filter_map(|t| t.split('>').next())
        .any(|tag| tag.split_whitespace().skip(1).any(|a| a.starts_with("on")));
    let ok = s.starts_with("<svg")
        && !lower.contains("<script")
        && !lower.contains("<foreignobject")
        && !lower.contains("javascript:")
        && !handler_in_a_tag;
    ok.then_some(s)
}

fn figures(out: &mut String, plots: &[Plot], section: &str) {
    for p in plots.iter().filter(|p| p.section == section) {
        out.push_str("<figure><div class=\"plot\">");
        match safe_svg(&p.svg) {
            Some(svg) => out.push_str(svg),
            None => out.push_str("<p class=\"error\">plot withheld: unexpected SVG content</p>"),
        }
        let _ = write!(
            out,
            "</div><figcaption>{} — <a href=\"{}\">{}</a></figcaption></figure>",
            esc(&p.caption),
            esc(&p.file_name),
            esc(&p.file_name)
        );
    }
}

fn status_badge(status: &str) -> String {
    let class = match status {
        "ok" | "done" => "ok",
        "warning" => "warning",
        "error" | "failed" => "error",
        _ => "na",
    };
    format!(
        "<span class=\"status {class}\">{}</span>",
        esc(&status.replace('_', " "))
    )
}

/// The rows of a table of typed items, as the generic table helpers read them (by field
/// name, the names report.json gives them).
fn rows<T: Serialize>(items: &[T]) -> Vec<Value> {
    items
        .iter()
        .map(|i| serde_json::to_value(i).unwrap_or(Value::Null))
        .collect()
}

/// Renders a section: the body when done (given the typed section and its fields as
/// report.json writes them, for the generic tables), else its reason.
fn section<T: Serialize, F>(out: &mut String, title: &str, s: &Section<T>, body: F)
where
    F: FnOnce(&mut String, &T, &Value),
{
    let _ = write!(out, "<h3>{} {}</h3>", esc(title), status_badge(s.status()));
    match s {
        Section::Done(t) => match serde_json::to_value(t) {
            Ok(v) => body(out, t, &v),
            Err(e) => {
                let _ = write!(
                    out,
                    "<p class=\"muted\">this section cannot be shown: {}</p>",
                    esc(&e.to_string())
                );
            }
        },
        other => {
            let _ = write!(
                out,
                "<p class=\"muted\">{}</p>",
                esc(other.reason().unwrap_or_default())
            );
        }
    }
}

fn recording_anchor(i: usize) -> String {
    format!("rec{}", i + 1)
}

fn summary(out: &mut String, report: &Report) {
    out.push_str("<h2 id=\"summary\">Summary</h2>");
    // Modes.
    out.push_str("<h3>Modes</h3>");
    match &report.modes {
        Section::Done(m) => match m.modes.as_slice() {
            modes if !modes.is_empty() => {
                exact_table(out, &rows(modes), &MODE_COLUMNS[..8]);
                // Why the summary's zeta is the estimate it is, where it is not half-power.
                let notes: Vec<String> = modes
                    .iter()
                    .enumerate()
                    .filter_map(|(i, m)| {
                        let z = m.summary.as_ref().filter(|z| z.method != "half-power")?;
                        Some(format!("<li>mode {}: {}.</li>", i + 1, esc(&z.why)))
                    })
                    .collect();
                if !notes.is_empty() {
                    let _ = write!(
                        out,
                        "<p class=\"muted\">zeta is the better-founded of the two estimates \
                         (both are shown):</p><ul class=\"muted\">{}</ul>",
                        notes.concat()
                    );
                }
            }
            _ => out.push_str("<p>No modes were found.</p>"),
        },
        other => {
            let _ = write!(
                out,
                "<p class=\"muted\">{}</p>",
                esc(other.reason().unwrap_or_default())
            );
        }
    }
    // Damping.
    out.push_str("<h3>Damping from free decays</h3>");
    let mut any = false;
    for (i, r) in report.recordings.iter().enumerate() {
        match &r.damping {
            Section::Done(d) => {
                any = true;
                let _ = write!(
                    out,
                    "<p><a href=\"#{}\">{}</a>:</p>",
                    recording_anchor(i),
                    esc(&r.path)
                );
                if let Ok(Value::Object(m)) = serde_json::to_value(d) {
                    let keep = [
                        "natural_frequency_hz",
                        "damped_frequency_hz",
                        "zeta",
                        "zeta_ci95",
                        "log_decrement",
                        "fit_r2",
                        "peaks_used",
                        "method",
                    ];
                    let sub: Map<String, Value> = m
                        .iter()
                        .filter(|(k, _)| keep.contains(&k.as_str()))
                        .map(|(k, v)| (k.clone(), v.clone()))
                        .collect();
                    kv_table(out, &sub, &[]);
                }
            }
            Section::NotAvailable { reason } | Section::Failed { reason } => {
                any = true;
                let _ = write!(
                    out,
                    "<p class=\"muted\">{}: {}</p>",
                    esc(&r.path),
                    esc(reason)
                );
            }
            Section::NotApplicable { .. } => {}
        }
    }
    if !any {
        out.push_str("<p class=\"muted\">No free-decay record among the inputs.</p>");
    }
    // Warnings that matter: check findings of warning/error severity and all other warnings.
    out.push_str("<h3>Warnings</h3>");
    let mut items: Vec<(String, String, String)> = Vec::new();
    for r in &report.recordings {
        if let Some(c) = r.check.done() {
            for f in &c.findings {
                let sev = match f.severity {
                    Severity::Info => continue,
                    Severity::Warning => "warning",
                    Severity::Error => "error",
                };
                items.push((
                    sev.to_string(),
                    f.code.clone(),
                    format!("{}: {}", r.path, f.message),
                ));
            }
        }
    }
    // The checks' warnings are in `warnings` too (for programs); show them once, with their
    // severity, as the findings above.
    for w in &report.warnings {
        if !items.iter().any(|(_, c, _)| *c == w.code) {
            items.push(("warning".into(), w.code.clone(), w.message.clone()));
        }
    }
    if items.is_empty() {
        out.push_str("<p>None.</p>");
    } else {
        out.push_str("<ul class=\"warnings\">");
        for (sev, code, msg) in &items {
            let _ = write!(
                out,
                "<li>{} <code>{}</code> {}</li>",
                status_badge(sev),
                esc(code),
                esc(msg)
            );
        }
        out.push_str("</ul>");
    }
    // Notes: worth knowing, not a problem for these results.
    if !report.notes.is_empty() {
        out.push_str("<h3>Notes</h3><ul class=\"warnings\">");
        for n in &report.notes {
            let _ = write!(
                out,
                "<li>{} <code>{}</code> {}</li>",
                status_badge("info"),
                esc(&n.code),
                esc(&n.message)
            );
        }
        out.push_str("</ul>");
    }
    // The plan.
    out.push_str("<h3>What was analysed, and why</h3><table><tr><th>step</th><th>runs</th><th>why</th><th>to change it</th></tr>");
    for d in &report.plan {
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&d.step),
            if d.run { "yes" } else { "no" },
            esc(&d.reason),
            esc(&d.change)
        );
    }
    out.push_str("</table>");
}

/// The note of a section computed on a first excerpt of a streamed record.
fn excerpt_note(out: &mut String, excerpt: Option<&ExcerptNote>) {
    if let Some(e) = excerpt {
        let _ = write!(out, "<p class=\"note\">Excerpt: {}.</p>", esc(&e.note));
    }
}

fn recording_section(out: &mut String, i: usize, r: &RecordingReport, plots: &[Plot]) {
    let _ = write!(
        out,
        "<h2 id=\"{}\">Recording {}: {}</h2><p class=\"sub\">{} · {} Hz · {} samples · {} s</p>",
        recording_anchor(i),
        i + 1,
        esc(&r.path),
        esc(&r.format),
        fmt_num(r.sample_rate_hz),
        r.samples,
        fmt_num(r.duration_s)
    );
    if !r.roles.is_empty() {
        out.push_str("<p>Channels and their roles: ");
        let parts: Vec<String> = r
            .roles
            .iter()
            .map(|(name, role)| {
                let role = serde_json::to_value(role)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default();
                format!("<b>{}</b> ({})", esc(name), esc(&role))
            })
            .collect();
        out.push_str(&parts.join(", "));
        out.push_str("</p>");
    }
    if r.streamed {
        out.push_str(
            "<p class=\"muted\">Streamed: this record was not read into memory. One pass over \
             the file gave the statistics, checks, PSDs, spectrogram and time plot of the whole \
             record; a section computed on a first excerpt says so.</p>",
        );
    }
    figures(out, plots, &format!("recording:{i}:time"));
    section(out, "Per-channel statistics", &r.channels, |out, c, _| {
        exact_table(out, &rows(&c.channels), &STAT_COLUMNS);
    });
    section(out, "Sampling and quality checks", &r.check, |out, c, v| {
        let _ = write!(out, "<p>Overall: {}</p>", status_badge(c.status.name()));
        let skip = ["findings", "status", "settings", "channels", "excerpt"];
        if let Some(m) = v.as_object() {
            kv_table(out, m, &skip);
        }
        match c.findings.as_slice() {
            f if !f.is_empty() => exact_table(
                out,
                &rows(f),
                &[
                    ("channel", "channel"),
                    ("severity", "severity"),
                    ("code", "code"),
                    ("message", "finding"),
                    ("hint", "what to do"),
                ],
            ),
            _ => out.push_str("<p>No findings.</p>"),
        }
        settings_block(out, v);
    });
    let analysis =
        |out: &mut String, key: &str, excerpt: Option<&ExcerptNote>, v: &Value, skip: &[&str]| {
            excerpt_note(out, excerpt);
            figures(out, plots, &format!("recording:{i}:{key}"));
            if let Some(m) = v.as_object() {
                let mut skip = skip.to_vec();
                skip.push("excerpt");
                kv_table(out, m, &skip);
            }
            settings_block(out, v);
        };
    section(
        out,
        "Power spectral density (Welch)",
        &r.psd,
        |out, _, v| {
            analysis(
                out,
                "psd",
                None,
                v,
                &["frequency_hz", "channels", "psd", "settings"],
            )
        },
    );
    section(out, "Spectrogram", &r.spectrogram, |out, _, v| {
        analysis(
            out,
            "spectrogram",
            None,
            v,
            &["time_s", "frequency_hz", "power", "settings"],
        )
    });
    section(out, "Autocorrelation", &r.autocorr, |out, a, v| {
        analysis(
            out,
            "autocorr",
            a.excerpt.as_ref(),
            v,
            &["lag_s", "autocorrelation", "channels", "settings"],
        )
    });
    if !matches!(r.damping, Section::NotApplicable { .. }) {
        section(
            out,
            "Damping from the free decay",
            &r.damping,
            |out, _, v| {
                analysis(out, "damping", None, v, &["settings"]);
            },
        );
    }
    oma_section(out, i, r, plots);
}

/// Operational modal analysis of one recording: the plots, the modes FDD and SSI agree on,
/// and what each method found alone.
fn oma_section(out: &mut String, i: usize, r: &RecordingReport, plots: &[Plot]) {
    if matches!(r.oma, Section::NotApplicable { .. }) {
        return;
    }
    section(
        out,
        "Operational modal analysis (FDD, EFDD, SSI-cov)",
        &r.oma,
        |out, o, v| {
            figures(out, plots, &format!("recording:{i}:oma"));
            match rows(&o.modes) {
                m if !m.is_empty() => {
                    out.push_str("<p>Modes FDD and SSI agree on:</p>");
                    exact_table(
                        out,
                        &m,
                        &[
                            ("frequency_hz", "f_n SSI [Hz]"),
                            ("zeta", "zeta SSI"),
                            ("fdd_frequency_hz", "f_n FDD [Hz]"),
                            ("efdd_zeta", "zeta EFDD"),
                            ("mpc", "MPC"),
                            ("mac_fdd_ssi", "MAC FDD/SSI"),
                        ],
                    );
                    mode_shapes(out, &m);
                }
                _ => out.push_str("<p>FDD and SSI agree on no mode.</p>"),
            }
            for (only, what) in [(&o.fdd_only, "FDD alone"), (&o.ssi_only, "SSI alone")] {
                if !only.is_empty() {
                    let _ = write!(out, "<p>Found by {what} (not reported as modes):</p>");
                    exact_table(
                        out,
                        &rows(only),
                        &[
                            ("frequency_hz", "f [Hz]"),
                            ("zeta", "zeta"),
                            ("mpc", "MPC"),
                            ("note", "note"),
                        ],
                    );
                }
            }
            let ssi_candidates = o.ssi.done().map_or(&[][..], |s| &s.candidates[..]);
            let cands: Vec<Value> = [("FDD", &o.fdd.candidates[..]), ("SSI", ssi_candidates)]
                .into_iter()
                .flat_map(|(method, cs)| {
                    rows(cs).into_iter().map(move |mut c| {
                        if let Some(o) = c.as_object_mut() {
                            o.insert("method".into(), Value::String(method.into()));
                        }
                        c
                    })
                })
                .collect();
            if !cands.is_empty() {
                out.push_str("<p>Peaks and pole clusters left out:</p>");
                exact_table(
                    out,
                    &cands,
                    &[
                        ("method", "method"),
                        ("frequency_hz", "f [Hz]"),
                        ("reason", "reason"),
                    ],
                );
            }
            if let Section::Failed { reason } = &o.ssi {
                let _ = write!(
                    out,
                    "<p class=\"muted\">SSI did not run: {}</p>",
                    esc(reason)
                );
            }
            settings_block(out, v);
        },
    );
}

fn frf_section(out: &mut String, report: &Report, plots: &[Plot], data_files: &[DataFile]) {
    out.push_str("<h2 id=\"frf\">FRF and modes</h2>");
    section(
        out,
        "Frequency response functions",
        &report.frf,
        |out, f, v| {
            figures(out, plots, "frf");
            if let Some(m) = v.as_object() {
                kv_table(out, m, &["frequency_hz", "frf", "hits", "settings"]);
            }
            {
                out.push_str("<p>Hit log:</p>");
                exact_table(
                    out,
                    &rows(&f.result.hits),
                    &[
                        ("source", "file"),
                        ("start_s", "frame start [s]"),
                        ("peak_force", "peak force"),
                        ("pulse_width_s", "pulse width [s]"),
                        ("bandwidth_hz", "bandwidth (-10 dB) [Hz]"),
                        ("accepted", "accepted"),
                        ("reason", "reason"),
                        ("detail", "detail"),
                    ],
                );
            }
            settings_block(out, v);
            let csvs: Vec<&DataFile> = data_files
                .iter()
                .filter(|d| d.file_name.ends_with(".csv"))
                .collect();
            if !csvs.is_empty() {
                out.push_str("<p>FRF tables: ");
                let links: Vec<String> = csvs
                    .iter()
                    .map(|d| {
                        format!(
                            "<a href=\"{0}\">{0}</a> ({1})",
                            esc(&d.file_name),
                            esc(&d.caption)
                        )
                    })
                    .collect();
                out.push_str(&links.join(", "));
                out.push_str("</p>");
            }
        },
    );
    section(
        out,
        "Modal parameters (peak picking)",
        &report.modes,
        |out, m, v| {
            figures(out, plots, "modes");
            let modes = rows(&m.modes);
            exact_table(out, &modes, &MODE_COLUMNS);
            mode_shapes(out, &modes);
            if m.mac.len() > 1 {
                let mac = &m.mac;
                out.push_str("<p>Auto-MAC between the mode shapes (near 0 off the diagonal: distinct modes):</p><table><tr><th></th>");
                for j in 0..mac.len() {
                    let _ = write!(out, "<th>mode {}</th>", j + 1);
                }
                out.push_str("</tr>");
                for (i, row) in mac.iter().enumerate() {
                    let _ = write!(out, "<tr><th>mode {}</th>", i + 1);
                    for x in row {
                        out.push_str(&td(&serde_json::json!(x)));
                    }
                    out.push_str("</tr>");
                }
                out.push_str("</table>");
            }
            if !m.mains.is_empty() {
                out.push_str("<p>Peaks on mains lines (hum, not modes):</p>");
                exact_table(
                    out,
                    &rows(&m.mains),
                    &[
                        ("frequency_hz", "frequency [Hz]"),
                        ("base_hz", "mains [Hz]"),
                        ("harmonic", "harmonic"),
                        ("level_db", "level [dB]"),
                        ("source", "seen in"),
                        ("reported_as_mode", "reported as a mode"),
                    ],
                );
            }
            if !m.rejected.is_empty() {
                out.push_str("<p>Other peaks left out:</p>");
                list_table(
                    out,
                    &rows(&m.rejected),
                    &["frequency_hz", "prominence_db", "reason"],
                );
            }
            if let Some(m) = v.as_object() {
                kv_table(out, m, &["modes", "settings", "mac", "mains", "rejected"]);
            }
            settings_block(out, v);
        },
    );
}

/// The multi-mode fit: its plots, the comparison with peak picking, the fitted modes.
fn lscf_section(out: &mut String, report: &Report, plots: &[Plot]) {
    section(
        out,
        "Multi-mode fit (LSCF poles, LSFD shapes)",
        &report.lscf,
        |out, l, v| {
            figures(out, plots, "lscf");
            if !l.comparison.is_empty() {
                out.push_str("<p>LSCF against peak picking, mode by mode:</p>");
                exact_table(
                    out,
                    &rows(&l.comparison),
                    &[
                        ("lscf_frequency_hz", "f_n LSCF [Hz]"),
                        ("peak_frequency_hz", "f_n peak [Hz]"),
                        ("lscf_zeta", "zeta LSCF"),
                        ("peak_zeta", "zeta peak"),
                        ("agreement", "agreement"),
                        ("note", "what it means"),
                    ],
                );
            }
            {
                let modes = rows(&l.modes);
                if modes.is_empty() {
                    out.push_str("<p>No cluster of poles stayed stable over enough orders.</p>");
                } else {
                    out.push_str(
                        "<p>Fitted modes (median of each cluster, spread over the orders):</p>",
                    );
                    exact_table(
                        out,
                        &modes,
                        &[
                            ("frequency_hz", "f_n [Hz]"),
                            ("frequency_spread_hz", "spread [Hz]"),
                            ("zeta", "zeta"),
                            ("zeta_spread", "zeta spread"),
                            ("cluster_size", "poles"),
                            ("mpc", "MPC"),
                            ("mpd", "MPD [deg]"),
                        ],
                    );
                    mode_shapes(out, &modes);
                }
            }
            out.push_str("<p>Fit error per FRF:</p>");
            exact_table(
                out,
                &rows(&l.fit_error),
                &[("output", "output"), ("percent", "error [%]")],
            );
            if !l.candidates.is_empty() {
                out.push_str("<p>Pole clusters not taken as modes:</p>");
                exact_table(
                    out,
                    &rows(&l.candidates),
                    &[
                        ("frequency_hz", "f [Hz]"),
                        ("zeta", "zeta"),
                        ("cluster_size", "poles"),
                        ("reason", "reason"),
                    ],
                );
            }
            settings_block(out, v);
        },
    );
}

/// Mode shapes: one row per output, one column per mode.
fn mode_shapes(out: &mut String, modes: &[Value]) {
    let shapes: Vec<&Vec<Value>> = modes
        .iter()
        .filter_map(|m| m.get("shape").and_then(Value::as_array))
        .collect();
    let Some(first) = shapes.first().filter(|s| s.len() > 1) else {
        return;
    };
    out.push_str(
        "<p>Mode shapes (quadrature response, largest component +1):</p><table><tr><th>output</th>",
    );
    for j in 0..shapes.len() {
        let _ = write!(out, "<th>mode {}</th>", j + 1);
    }
    out.push_str("</tr>");
    for (k, comp) in first.iter().enumerate() {
        let name = comp.get("output").and_then(Value::as_str).unwrap_or("");
        let _ = write!(out, "<tr><td>{}</td>", esc(name));
        for s in &shapes {
            out.push_str(&td(s
                .get(k)
                .and_then(|c| c.get("value"))
                .unwrap_or(&Value::Null)));
        }
        out.push_str("</tr>");
    }
    out.push_str("</table>");
}

fn provenance(out: &mut String, report: &Report) {
    out.push_str("<h2 id=\"provenance\">Input provenance</h2><table><tr><th>file</th><th>sha256</th><th>format</th><th>sample rate [Hz]</th><th>samples</th><th>channels</th></tr>");
    for (f, r) in report.input.iter().zip(&report.recordings) {
        let chans: Vec<String> = r.roles.iter().map(|(n, _)| esc(n)).collect();
        let _ = write!(
            out,
            "<tr><td>{}</td><td class=\"hash\">{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            esc(&f.path),
            esc(&f.sha256),
            esc(&r.format),
            fmt_num(r.sample_rate_hz),
            r.samples,
            chans.join(", ")
        );
    }
    out.push_str("</table>");
    for r in &report.recordings {
        if !r.metadata.is_empty() {
            let _ = write!(out, "<p>Metadata of {}:</p><table>", esc(&r.path));
            for (k, v) in &r.metadata {
                let _ = write!(out, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
            }
            out.push_str("</table>");
        }
    }
    let _ = write!(
        out,
        "<p>modalkit {} · report schema_version {}</p><p>Every parameter (report.json <code>settings</code>; each section above lists the values it used):</p><pre>{}</pre>",
        esc(&report.modalkit_version),
        report.schema_version,
        esc(&serde_json::to_string_pretty(&report.settings).unwrap_or_default())
    );
}

/// Renders the report as one self-contained HTML page.
pub fn render(report: &Report, plots: &[Plot], data_files: &[DataFile]) -> String {
    let mut out =
        String::with_capacity(64 * 1024 + plots.iter().map(|p| p.svg.len()).sum::<usize>());
    let title = match report.input.as_slice() {
        [one] => format!("modalkit report: {}", one.path),
        many => format!("modalkit report: {} recordings", many.len()),
    };
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; img-src data:\">\
         <title>{}</title><style>{}</style></head><body>",
        esc(&title),
        CSS
    );
    let _ = write!(
        out,
        "<h1>modalkit report</h1><p class=\"sub\">{} · modalkit {}</p>",
        report
            .input
            .iter()
            .map(|f| esc(&f.path))
            .collect::<Vec<_>>()
            .join(", "),
        esc(&report.modalkit_version)
    );
    out.push_str("<nav class=\"toc\"><a href=\"#summary\">Summary</a>");
    for (i, r) in report.recordings.iter().enumerate() {
        let _ = write!(
            out,
            " · <a href=\"#{}\">{}</a>",
            recording_anchor(i),
            esc(&r.path)
        );
    }
    out.push_str(
        " · <a href=\"#frf\">FRF and modes</a> · <a href=\"#provenance\">Provenance</a></nav>",
    );
    summary(&mut out, report);
    for (i, r) in report.recordings.iter().enumerate() {
        recording_section(&mut out, i, r, plots);
    }
    frf_section(&mut out, report, plots, data_files);
    lscf_section(&mut out, report, plots);
    provenance(&mut out, report);
    out.push_str("</body></html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_enough() {
        assert_eq!(fmt_num(212.09123), "212.091");
        assert_eq!(fmt_num(0.0123456), "0.0123456");
        assert_eq!(fmt_num(1280.0), "1280");
        assert_eq!(fmt_num(1.5e-7), "1.5000e-7");
        assert_eq!(fmt_num(0.0), "0");
    }

    #[test]
    fn svg_with_handlers_or_scripts_is_withheld() {
        assert!(safe_svg("<svg><text>turn on the light</text></svg>").is_some());
        assert!(safe_svg("<svg><script>x</script></svg>").is_none());
        assert!(safe_svg("<svg onload=\"x\"></svg>").is_none());
        assert!(safe_svg("<p>not svg</p>").is_none());
    }
}
