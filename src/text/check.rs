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

/// The checks and their thresholds, one paragraph per finding code, for a help text: the
/// values are the constants of [`crate::sampling::thresholds`]; settings are in backticks.
///
/// ```
/// let text = modalkit::text::check_thresholds();
/// assert!(text.contains("fs-too-low             `max_freq_hz` >= fs/2: error"));
/// ```
pub fn check_thresholds() -> String {
    use crate::sampling::thresholds::*;
    format!(
        "Checks and their thresholds (named constants in modalkit::sampling::thresholds):\n  \
         fs-too-low             `max_freq_hz` >= fs/2: error; > {fsw} fs: warning (anti-alias filter roll-off)\n  \
         few-samples-per-cycle  fs / `max_freq_hz` < {spc}: warning with `time_domain`, else info\n  \
         non-uniform-sampling   the reader found jitter or gaps in the time column\n  \
         dead-channel           span below {dead:e} of the level (or {dsr:e} of `sensor_range`): error\n  \
         clipping               at an extreme far from the median: runs of {run}+ samples stuck\n                         \
         there, or {cms}+ samples exactly there outnumbering those just inside;\n                         \
         or samples at {src}% of `sensor_range`\n  \
         dc-offset              |median| > {dc} x standard deviation\n  \
         trend                  drift over the record > {tr} x standard deviation of the rest\n  \
         energy-near-nyquist    > {tbs}% of the power above {tbf} fs/2; or the level above {ebf} fs/2 is\n                         \
         no lower than at {rb0}-{rb1} fs/2 and within {nfd} dB of the peak; or a narrow\n                         \
         line above {tbf} fs/2 with >= {nls}% of the power\n  \
         mains-hum              narrow lines (>= {lp} x the local median, <= {lw} bins wide) at\n                         \
         50/60 Hz and harmonics up to {mh} Hz (needs a line spacing <= {mdf} Hz) that\n                         \
         are steady: power over short windows fluctuating <= {mfl} x what noise explains\n                         \
         (a mode struck by hammer hits rings and decays: not hum)",
        fsw = FS_WARN_FRACTION,
        spc = SAMPLES_PER_CYCLE_MIN,
        dead = DEAD_RELATIVE_SPAN,
        dsr = DEAD_SPAN_OF_RANGE,
        run = CLIP_MIN_RUN,
        cms = CLIP_MIN_SAMPLES,
        mdf = MAINS_MAX_DF_HZ,
        src = 100.0 * SENSOR_RANGE_CLIP_FRACTION,
        dc = DC_OFFSET_RATIO,
        tr = TREND_RATIO,
        tbs = 100.0 * TOP_BAND_SHARE_MAX,
        tbf = TOP_BAND_FRACTION,
        ebf = EDGE_BAND_FRACTION,
        rb0 = REFERENCE_BAND.0,
        rb1 = REFERENCE_BAND.1,
        nfd = NOT_FALLING_WITHIN_DB,
        nls = 100.0 * NYQUIST_LINE_MIN_SHARE,
        lp = LINE_PROMINENCE,
        lw = LINE_MAX_WIDTH_BINS,
        mh = MAINS_MAX_HZ,
        mfl = MAINS_MAX_FLUCTUATION,
    )
}
