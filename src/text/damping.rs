//! `damping`: per analysed mode, every damping estimate and the fit behind it.

use crate::commands::damping::{DampingOutput, ModeDamping};
use crate::damping::decay::Estimate;

impl DampingOutput {
    /// The text `modalkit damping` prints: for the primary mode (and with `all_modes` each
    /// other one, after a blank line) f_n, f_d, the log decrement and zeta with its 95 %
    /// interval, which estimate is the headline and why, every other estimate (time-domain
    /// fit, n-cycle form, Hilbert envelope, half-power), the band-pass, the damping
    /// coefficient, the exponential-window correction and zeta by amplitude.
    ///
    /// ```
    /// use modalkit::commands::damping::{DampingRequest, run};
    /// let out = run(&DampingRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     params: Default::default(),
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary();
    /// assert!(text.starts_with("damping of disp1 [m], mode at "));
    /// assert!(text.contains("  log decrement delta "));
    /// ```
    pub fn summary(&self) -> String {
        let mut text = mode(&self.primary, &self.label);
        for m in &self.others {
            text.push('\n');
            text.push_str(&mode(m, &self.label));
        }
        text
    }
}

/// One mode's block.
fn mode(m: &ModeDamping, label: &str) -> String {
    let a = &m.analysis;
    let mut s = String::new();
    outln!(
        s,
        "damping of {label}, mode at {:.4} Hz",
        a.analysed_mode_hz
    );
    let mut rows: Vec<(&str, String)> = vec![
        (
            "natural frequency f_n",
            format!("{:.6} Hz", a.natural_frequency_hz),
        ),
        (
            "damped frequency f_d",
            format!("{:.6} Hz", a.damped_frequency_hz),
        ),
        ("log decrement delta", format!("{:.6}", a.log_decrement)),
        (
            "zeta",
            format!(
                "{:.6}  (95 % CI {:.6} .. {:.6})",
                a.zeta, a.zeta_ci95[0], a.zeta_ci95[1]
            ),
        ),
        (
            "estimate",
            match a.estimate {
                Estimate::TimeDomainFit => "time-domain least-squares fit of the samples".into(),
                Estimate::LogDecrementFit => "ln|peak| fit (log decrement)".to_string(),
            },
        ),
        (
            "ln|peak| fit",
            format!(
                "zeta {:.6}  (95 % CI {:.6} .. {:.6}), R^2 {:.6}",
                a.fit.zeta, a.fit.zeta_ci95[0], a.fit.zeta_ci95[1], a.fit.fit_r2
            ),
        ),
        (
            "peaks used",
            format!(
                "{}  ({:.4} .. {:.4} s)",
                a.peaks_used.len(),
                a.window_s[0],
                a.window_s[1]
            ),
        ),
    ];
    if let Some(t) = &a.time_fit {
        rows.push((
            "time-domain fit",
            format!(
                "zeta {:.6}  (95 % CI {:.6} .. {:.6}), {} samples {:.4} .. {:.4} s, R^2 {:.6}",
                t.zeta, t.zeta_ci95[0], t.zeta_ci95[1], t.samples, t.start_s, t.end_s, t.fit_r2
            ),
        ));
    }
    if let Some(n) = &a.n_peak {
        rows.push((
            "n-cycle form",
            format!(
                "delta = (1/{}) ln({:.4e} / {:.4e}) = {:.6}, zeta {:.6}",
                n.n, n.x1, n.x_n_plus_1, n.log_decrement, n.zeta
            ),
        ));
    }
    if let Some(e) = &a.envelope {
        rows.push((
            "Hilbert envelope",
            format!("zeta {:.6}  (R^2 {:.4})", e.zeta, e.fit_r2),
        ));
    }
    if let Some(h) = &a.half_power {
        rows.push((
            "half-power (record PSD)",
            format!(
                "zeta {:.6}  (f1 {:.4}, f2 {:.4} Hz)",
                h.zeta, h.f1_hz, h.f2_hz
            ),
        ));
    }
    if let Some(b) = &a.band {
        rows.push((
            "band-pass",
            format!(
                "{:.4} .. {:.4} Hz (order {}, zero-phase)",
                b.low_hz, b.high_hz, b.order
            ),
        ));
    }
    if let Some(c) = &m.coefficient {
        rows.push((
            "damping coefficient c",
            format!("{:.6} {}", c.value, c.unit),
        ));
    }
    if let Some(x) = &a.exponential_window {
        rows.push((
            "exponential window",
            format!(
                "tau {} s: zeta {:.6} measured - {:.6} added (1/(tau w_n)) = {:.6}",
                x.tau_s, x.zeta_measured, x.zeta_added, x.zeta
            ),
        ));
    }
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    for (k, v) in rows {
        outln!(s, "  {k:<width$}  {v}");
    }
    if let Some(t) = &a.amplitude_dependence {
        outln!(s, "  zeta by amplitude:");
        outln!(
            s,
            "    {:>10} {:>10} {:>12} {:>10}  95 % CI",
            "start s",
            "end s",
            "amplitude",
            "zeta"
        );
        for w in &t.windows {
            outln!(
                s,
                "    {:>10.4} {:>10.4} {:>12.4e} {:>10.6}  {:.6} .. {:.6}",
                w.start_s,
                w.end_s,
                w.amplitude,
                w.zeta,
                w.zeta_ci95[0],
                w.zeta_ci95[1]
            );
        }
        outln!(s, "  {}", t.statement);
    }
    s
}
