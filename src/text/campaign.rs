//! `campaign`: the FRF matrix's size, the modes with modal mass, and the checks that failed.

use std::path::Path;

use crate::campaign::Severity;
use crate::commands::campaign::CampaignOutput;

impl CampaignOutput {
    /// The text `modalkit campaign` prints: how many FRFs and modes, the folder written
    /// (`dir`), a table of the modes (f, zeta, modal mass) and every check of severity warning
    /// or error with its code.
    pub fn summary(&self, dir: &Path) -> String {
        let c = &self.campaign;
        let mut s = String::new();
        outln!(
            s,
            "{}: {} FRFs, {} modes ({}), written to {}",
            self.description.name,
            c.matrix.entries.len(),
            c.modes.modes.len(),
            c.modes.method,
            dir.display()
        );
        outln!(
            s,
            "{:>4}  {:>12}  {:>9}  {:>14}",
            "mode",
            "f (Hz)",
            "zeta",
            "modal mass kg"
        );
        for (i, m) in c.modes.modes.iter().enumerate() {
            outln!(
                s,
                "{:>4}  {:>12.4}  {:>9}  {:>14}",
                i + 1,
                m.frequency_hz,
                m.zeta.map_or("-".into(), |z| format!("{z:.5}")),
                m.modal_mass_kg.map_or("-".into(), |v| format!("{v:.4}"))
            );
        }
        for k in c.checks.iter().filter(|k| k.severity != Severity::Info) {
            outln!(s, "{:?} [{}]: {}", k.severity, k.code, k.message);
        }
        s
    }
}
