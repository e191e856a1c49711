//! `oma`: the modes found from response-only records, with MPC and shapes.

use crate::commands::oma::OmaOutput;

impl OmaOutput {
    /// The text `modalkit oma` prints: the method and record, a table of the modes (f, zeta
    /// in %, MPC and the shape per channel) and the candidates that are not modes, with the
    /// reason.
    pub fn summary(&self) -> String {
        let mut text = String::new();
        outln!(
            text,
            "{} on {} channel(s), {} samples at {} Hz ({:.1} s)",
            self.settings.method.name(),
            self.names.len(),
            self.samples,
            self.sample_rate_hz,
            self.samples as f64 / self.sample_rate_hz
        );
        outln!(
            text,
            "{:>4}  {:>12}  {:>9}  {:>6}  shape",
            "mode",
            "f [Hz]",
            "zeta [%]",
            "MPC"
        );
        for (i, m) in self.modes.modes.iter().enumerate() {
            let zeta = m
                .zeta
                .map_or("-".to_string(), |z| format!("{:.3}", 100.0 * z));
            let shape: Vec<String> = m
                .shape
                .iter()
                .map(|c| format!("{}={:+.3}", c.output, c.value))
                .collect();
            outln!(
                text,
                "{:>4}  {:>12.4}  {:>9}  {:>6.3}  {}",
                i + 1,
                m.frequency_hz,
                zeta,
                m.mpc,
                shape.join(" ")
            );
        }
        for c in &self.modes.candidates {
            outln!(text, "  not a mode: {:.4} Hz: {}", c.frequency_hz, c.reason);
        }
        text
    }
}
