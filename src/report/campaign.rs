//! The HTML page and Markdown summary of a test campaign (`modalkit campaign`): the modes with
//! their animated shapes on the structure, the AutoMAC, the checks, and the FRF matrix.
//!
//! Uses the report's escaping ([`super::escape`]), its style sheet and its SVG guard; the page is
//! self-contained (no script: the shapes animate with SMIL) and works from a file.

use std::fmt::Write as _;

use super::escape::{html as esc, markdown_cell};
use super::html::{CSS, fmt_num, safe_svg};
use crate::commands::campaign::CampaignOutput;

fn opt(v: Option<f64>) -> String {
    v.map_or("—".into(), fmt_num)
}

/// The campaign's HTML page.
pub fn render_html(out: &CampaignOutput) -> String {
    let c = &out.campaign;
    let drawings = out.shape_drawings();
    let mut s =
        String::with_capacity(32 * 1024 + drawings.iter().map(|d| d.1.len()).sum::<usize>());
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; img-src data:\">\
         <title>modalkit campaign: {}</title><style>{}</style></head><body>",
        esc(&out.description.name),
        CSS
    );
    let _ = write!(
        s,
        "<h1>modalkit campaign</h1><p class=\"sub\">{} · {} · modalkit {}</p>",
        esc(&out.description.name),
        esc(&out.description.path.display().to_string()),
        esc(crate::VERSION)
    );
    s.push_str(
        "<nav class=\"toc\"><a href=\"#modes\">Modes</a> · <a href=\"#shapes\">Shapes</a> · \
         <a href=\"#mac\">AutoMAC</a> · <a href=\"#checks\">Checks</a> · \
         <a href=\"#matrix\">FRF matrix</a></nav>",
    );
    let _ = write!(
        s,
        "<h2 id=\"modes\">Modes</h2><p>{} modes by {} over {}..{} Hz; rows of the fit are the \
         {} DOFs, columns {}; driving point {}.</p>",
        c.modes.modes.len(),
        esc(&c.modes.method),
        fmt_num(c.modes.band_hz[0]),
        fmt_num(c.modes.band_hz[1]),
        esc(&c.modes.rows_are),
        esc(&c.modes.columns.join(", ")),
        esc(c
            .modes
            .driving_point
            .as_deref()
            .unwrap_or("none (no modal mass)"))
    );
    s.push_str(
        "<table><tr><th>mode</th><th>frequency (Hz)</th><th>zeta</th><th>modal mass (kg)</th>\
         <th>MPC</th><th>method</th></tr>",
    );
    for (i, m) in c.modes.modes.iter().enumerate() {
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            i + 1,
            fmt_num(m.frequency_hz),
            opt(m.zeta),
            opt(m.modal_mass_kg),
            opt(m.mpc),
            m.method
        );
    }
    s.push_str("</table>");
    s.push_str("<h2 id=\"shapes\">Mode shapes on the structure</h2>");
    if drawings.is_empty() {
        s.push_str("<p>The description has no geometry: the shapes are listed, not drawn.</p>");
    }
    for (name, svg) in &drawings {
        s.push_str("<figure><div class=\"plot\">");
        match safe_svg(svg) {
            Some(svg) => s.push_str(svg),
            None => s.push_str("<p class=\"error\">plot withheld: unexpected SVG content</p>"),
        }
        let _ = write!(
            s,
            "</div><figcaption>animated: undeformed grey, deformed blue; hollow nodes are not \
             measured — <a href=\"{0}\">{0}</a></figcaption></figure>",
            esc(name)
        );
    }
    for (i, m) in c.modes.modes.iter().enumerate() {
        let _ = write!(
            s,
            "<details><summary>mode {} shape values ({} DOFs)</summary><table><tr><th>node</th>\
             <th>direction</th><th>value</th></tr>",
            i + 1,
            m.shape.len()
        );
        for v in &m.shape {
            let _ = write!(
                s,
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                v.node,
                esc(&v.direction),
                fmt_num(v.value)
            );
        }
        s.push_str("</table></details>");
    }
    s.push_str("<h2 id=\"mac\">AutoMAC</h2><table class=\"mac\"><tr><th></th>");
    for i in 0..c.modes.modes.len() {
        let _ = write!(s, "<th>{}</th>", i + 1);
    }
    s.push_str("</tr>");
    for (i, row) in c.modes.auto_mac.iter().enumerate() {
        let _ = write!(s, "<tr><th>{}</th>", i + 1);
        for v in row {
            let shade = (255.0 - 200.0 * v.clamp(0.0, 1.0)) as u8;
            let _ = write!(
                s,
                "<td style=\"background: rgb({shade},{shade},255)\">{:.3}</td>",
                v
            );
        }
        s.push_str("</tr>");
    }
    s.push_str("</table>");
    s.push_str(
        "<h2 id=\"checks\">Checks</h2><table><tr><th>severity</th><th>code</th><th>node</th>\
         <th>measurement</th><th>message</th></tr>",
    );
    for k in &c.checks {
        let sev = format!("{:?}", k.severity).to_lowercase();
        let _ = write!(
            s,
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&sev),
            esc(&k.code),
            k.node.map_or("—".into(), |n| n.to_string()),
            esc(k.measurement.as_deref().unwrap_or("—")),
            esc(&k.message)
        );
    }
    s.push_str("</table>");
    let reciprocity = out.reciprocity_plots();
    if !reciprocity.is_empty() {
        s.push_str(
            "<h3 id=\"reciprocity\">Reciprocity</h3><p>Every pair measured both ways, H_ij \
             against H_ji (accelerance along the positive axes): magnitude overlaid, phase \
             beneath. A sensor pointing the other way than described shows as phases 180° \
             apart on equal magnitudes.</p>",
        );
    }
    for (name, caption, svg) in &reciprocity {
        s.push_str("<figure class=\"reciprocity\"><div class=\"plot\">");
        match safe_svg(svg) {
            Some(svg) => s.push_str(svg),
            None => s.push_str("<p class=\"error\">plot withheld: unexpected SVG content</p>"),
        }
        let _ = write!(
            s,
            "</div><figcaption>{} — <a href=\"{1}\">{1}</a></figcaption></figure>",
            esc(caption),
            esc(name)
        );
    }
    s.push_str(
        "<h2 id=\"matrix\">FRF matrix</h2><table><tr><th>measurement</th><th>file</th>\
         <th>response</th><th>reference</th><th>averages</th><th>coherence</th></tr>",
    );
    for e in &c.matrix.entries {
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            e.measurement,
            esc(&e.file),
            esc(&e.response.label()),
            esc(&e.reference.label()),
            e.averages,
            e.coherence_kind
        );
    }
    s.push_str("</table>");
    let _ = writeln!(
        s,
        "<p>Files: report.json (every number), {}.</p></body></html>",
        out.file_names()
            .iter()
            .map(|f| format!("<a href=\"{0}\">{0}</a>", esc(f)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}

/// The campaign's Markdown summary.
pub fn render_markdown(out: &CampaignOutput) -> String {
    let c = &out.campaign;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# modalkit campaign: {}\n",
        markdown_cell(&out.description.name)
    );
    let _ = writeln!(
        s,
        "{} modes by {} over {}..{} Hz (driving point: {}).\n",
        c.modes.modes.len(),
        c.modes.method,
        fmt_num(c.modes.band_hz[0]),
        fmt_num(c.modes.band_hz[1]),
        markdown_cell(c.modes.driving_point.as_deref().unwrap_or("none"))
    );
    s.push_str(
        "| mode | frequency (Hz) | zeta | modal mass (kg) | shape |\n|---|---|---|---|---|\n",
    );
    for (i, m) in c.modes.modes.iter().enumerate() {
        let shape = if out.description.geometry.nodes.is_empty() {
            "—".to_string()
        } else {
            format!(
                "![mode {}]({})",
                i + 1,
                crate::commands::campaign::shape_file_name(i)
            )
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            i + 1,
            fmt_num(m.frequency_hz),
            opt(m.zeta),
            opt(m.modal_mass_kg),
            shape
        );
    }
    let pairs = crate::campaign::reciprocal_pairs(&c.matrix);
    if !pairs.is_empty() {
        s.push_str("\n## Reciprocity (H_ij against H_ji)\n\n");
        for (k, (i, j)) in pairs.into_iter().enumerate() {
            let (a, b) = (&c.matrix.entries[i], &c.matrix.entries[j]);
            let _ = writeln!(
                s,
                "- H({}, {}) against H({}, {}): ![reciprocity {}]({})",
                markdown_cell(&a.response.label()),
                markdown_cell(&a.reference.label()),
                markdown_cell(&b.response.label()),
                markdown_cell(&b.reference.label()),
                k + 1,
                crate::commands::campaign::reciprocity_file_name(k)
            );
        }
    }
    s.push_str("\n## Checks\n\n| severity | code | node | measurement | message |\n|---|---|---|---|---|\n");
    for k in &c.checks {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            format!("{:?}", k.severity).to_lowercase(),
            markdown_cell(&k.code),
            k.node.map_or("—".into(), |n| n.to_string()),
            markdown_cell(k.measurement.as_deref().unwrap_or("—")),
            markdown_cell(&k.message)
        );
    }
    s
}
