//! `check`: the status and every finding with what to do about it.

use std::path::Path;

use crate::commands::check::CheckOutput;
use crate::sampling::{Severity, num};

impl CheckOutput {
    /// The text `modalkit check` prints: the record's sampling, the status, and each finding
    /// (severity, code, channel, message, what to do). `file` is the path as the user gave
    /// it; the findings name settings in backticks (`` `max_freq_hz` ``).
    ///
    /// ```
    /// use modalkit::commands::check::{CheckParams, CheckRequest, run};
    /// let out = run(&CheckRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     params: CheckParams { time_domain: true, ..Default::default() },
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary("data/decay_sdof.csv".as_ref());
    /// assert!(text.starts_with("data/decay_sdof.csv: 1 channel at 1000 S/s"));
    /// assert!(text.contains("status: "));
    /// ```
    pub fn summary(&self, file: &Path) -> String {
        let report = &self.report;
        let mut out = String::new();
        outln!(
            out,
            "{}: {} channel{} at {} S/s, Nyquist frequency {} Hz",
            file.display(),
            report.channels.len(),
            if report.channels.len() == 1 { "" } else { "s" },
            num(report.sample_rate_hz),
            num(report.nyquist_hz)
        );
        outln!(out, "status: {}", report.status.name());
        if report.findings.is_empty() {
            outln!(
                out,
                "no findings: sampling, clipping, offsets, drift and mains hum look fine"
            );
            return out;
        }
        for f in &report.findings {
            let severity = match f.severity {
                Severity::Info => "info",
                Severity::Warning => "warning",
                Severity::Error => "error",
            };
            let channel = f.channel.as_deref().unwrap_or("(all)");
            outln!(out, "\n{severity:<8} {:<22} {channel}", f.code);
            outln!(out, "  {}", f.message);
            outln!(out, "  what to do: {}", f.hint);
        }
        out
    }
}
