//! `report`: what was written, the plan (what ran on which data and why), the modes, the
//! damping of each decay record and the sections that failed.

use std::path::Path;

use crate::commands::report::ReportOutput;

impl ReportOutput {
    /// The text `modalkit report` prints: the files written into `dir`, each step of the plan
    /// with whether it ran and why, the modes (f_n, zeta and where it comes from, half-power
    /// and SDOF-fit zeta), the damping of each decay record, the failed sections and the
    /// number of warnings. No trailing newline.
    pub fn summary(&self, dir: &Path) -> String {
        let r = &self.report;
        let mut lines = vec![format!(
            "wrote {}: report.html, report.json, report.md, {} plots, {} tables",
            dir.display(),
            self.plots.len(),
            self.data_files.len()
        )];
        for d in &r.plan {
            lines.push(format!(
                "  {:<8} {:<3} {}",
                d.step,
                if d.run { "yes" } else { "no" },
                d.reason
            ));
        }
        if let Some(modes) = r.modes.done().map(|m| &m.modes) {
            lines.push(format!(
                "  {:>14} {:>10} {:<11} {:>17} {:>15}",
                "f_n [Hz]", "zeta", "zeta from", "zeta (half-power)", "zeta (SDOF fit)"
            ));
            for m in modes {
                let from = m.summary.as_ref().map_or("-", |z| z.method);
                let num = |v: Option<f64>| v.unwrap_or(f64::NAN);
                lines.push(format!(
                    "  {:>14.3} {:>10.5} {from:<11} {:>17.5} {:>15.5}",
                    m.mode.frequency_hz,
                    num(m.summary.as_ref().map(|z| z.value)),
                    num(m.mode.zeta_half_power),
                    num(m.mode.zeta_fit)
                ));
            }
        }
        for rec in &r.recordings {
            if let Some(d) = rec.damping.done() {
                lines.push(format!(
                    "  damping of {}: f_n {:.3} Hz, zeta {:.5}",
                    rec.path, d.analysis.natural_frequency_hz, d.analysis.zeta
                ));
            }
        }
        for (what, reason) in self.failed_sections() {
            lines.push(format!("  FAILED   {what}: {reason}"));
        }
        let n_warn = r.warnings.len();
        if n_warn > 0 {
            lines.push(format!("  {n_warn} warnings (see the report)"));
        }
        lines.join("\n")
    }
}
