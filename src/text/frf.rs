//! `frf`: what was measured, the hit log, and each output's peak.

use crate::commands::frf::FrfOutput;
use crate::frf::form::{FrfForm, UNKNOWN_FORM};

impl FrfOutput {
    /// The text `modalkit frf` prints: the estimator, excitation, input, averages and lines;
    /// the exponential window's tau (to correct damping); the hit log with the reason each
    /// hit was accepted or rejected; and per output its form, unit and highest peak with the
    /// coherence there (`n/a (1 avg)` when one average makes coherence 1 everywhere).
    ///
    /// ```
    /// use modalkit::commands::frf::{FrfParams, FrfRequest, run};
    /// use modalkit::frf::OutputSelection;
    /// let out = run(&FrfRequest {
    ///     paths: vec!["data/hammer_3dof.csv".into()],
    ///     read: Default::default(),
    ///     params: FrfParams::new("force", OutputSelection::All),
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary();
    /// assert!(text.starts_with("FRF H1 (impact), input force [N]"));
    /// assert!(text.contains("accepted  reason"));
    /// ```
    pub fn summary(&self) -> String {
        let r = &self.result;
        let s = &r.settings;
        let mut text = String::new();
        outln!(
            text,
            "FRF {} ({}), input {} [{}], {} averages, {} lines of {:.4} Hz, window {}",
            s.estimator.name().to_uppercase(),
            s.excitation.name(),
            r.input_name,
            r.input_unit,
            r.averages,
            r.frequency_hz.len(),
            r.df_hz(),
            s.window
        );
        if let Some(e) = s.exponential {
            outln!(
                text,
                "exponential window: tau = {:.6} s (end value {}); zeta_true = zeta_measured - 1/(tau w_n)",
                e.tau_s,
                e.end_value
            );
        }
        if !r.hits.is_empty() {
            outln!(
                text,
                "\n{:>4}  {:>10}  {:>12}  {:>12}  {:>12}  {:<8}  reason",
                "hit",
                "start [s]",
                "peak force",
                "width [ms]",
                "band [Hz]",
                "accepted"
            );
            for (i, h) in r.hits.iter().enumerate() {
                outln!(
                    text,
                    "{:>4}  {:>10.4}  {:>12.4}  {:>12.3}  {:>12.1}  {:<8}  {}{}",
                    i + 1,
                    h.start_s,
                    h.peak_force,
                    1e3 * h.pulse_width_s,
                    h.bandwidth_hz,
                    if h.accepted { "yes" } else { "no" },
                    h.reason,
                    if h.detail.is_empty() {
                        String::new()
                    } else {
                        format!(": {}", h.detail)
                    }
                );
            }
        }
        outln!(
            text,
            "\n{:<16}  {:<12}  {:<14}  {:>14}  {:>12}  {:>10}",
            "output",
            "form",
            "unit",
            "peak [Hz]",
            "|H| at peak",
            "coherence"
        );
        for (o, p) in r.outputs.iter().zip(self.peaks()) {
            let coh = p
                .coherence
                .map_or_else(|| "n/a (1 avg)".to_string(), |c| format!("{c:.4}"));
            outln!(
                text,
                "{:<16}  {:<12}  {:<14}  {:>14.4}  {:>12.5e}  {:>10}",
                o.name,
                o.form.map_or(UNKNOWN_FORM, FrfForm::name),
                o.frf_unit,
                p.frequency_hz,
                p.magnitude,
                coh
            );
        }
        text
    }
}
