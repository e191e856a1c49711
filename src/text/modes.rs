//! `modes`: the modes found (peak picking or LSCF), the peaks that are not modes, shapes,
//! auto-MAC, mains lines and the comparison with a baseline.

use super::opt;
use crate::commands::modes::{ModalFrfs, ModesFound, ModesOutput};
use crate::modal::fit::FitResult;
use crate::modal::{FREQUENCY_SHIFT_FLAG_PERCENT, ModalResult, ModeComparison};

impl ModesOutput {
    /// The text `modalkit modes` prints. Peak picking: a table of the modes (f_n, the headline
    /// zeta and where it comes from, half-power and SDOF-fit zeta, the method, coherence and
    /// peak-to-noise), the peaks that failed the quality gates
    /// ([`crate::modal::ModeCandidate::failed_quality_gates`]), with several outputs the
    /// shapes and auto-MAC, the mains lines, and the comparison with a baseline. LSCF: the
    /// fitted modes with their spreads over model orders, MPC and MPD, and the rejected pole
    /// clusters.
    ///
    /// ```
    /// use modalkit::commands::modes::{ModesParams, ModesRequest, run};
    /// use modalkit::frf::OutputSelection;
    /// let out = run(&ModesRequest {
    ///     paths: vec!["data/hammer_3dof.csv".into()],
    ///     read: Default::default(),
    ///     params: ModesParams {
    ///         input: Some("force".into()),
    ///         outputs: Some(OutputSelection::All),
    ///         ..Default::default()
    ///     },
    ///     compare: None,
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary();
    /// assert!(text.starts_with("3 mode(s) from 3 output(s)"));
    /// assert!(text.contains("\nauto-MAC:\n"));
    /// ```
    pub fn summary(&self) -> String {
        match &self.found {
            ModesFound::Peak {
                result, comparison, ..
            } => peak_table(result, comparison.as_deref(), &self.frfs),
            ModesFound::Lscf { result, .. } => lscf_table(result),
        }
    }
}

/// The LSCF modes as a table.
fn lscf_table(result: &FitResult) -> String {
    let mut o = String::new();
    outln!(
        o,
        "{} mode(s) by LSCF, orders {}..{} (step {})",
        result.modes.len(),
        result.settings.orders.0,
        result.settings.orders.1,
        result.settings.order_step
    );
    outln!(
        o,
        "  #  f_n [Hz]     +-      zeta [%]   +-     poles   MPC    MPD [deg]"
    );
    for (i, m) in result.modes.iter().enumerate() {
        outln!(
            o,
            "{:>3}  {:>10.4} {:>8.4}  {:>8.4} {:>7.4}  {:>5}  {:>6.3}  {:>6.2}",
            i + 1,
            m.frequency_hz,
            m.frequency_spread_hz,
            100.0 * m.zeta,
            100.0 * m.zeta_spread,
            m.cluster_size,
            m.mpc,
            m.mpd_deg
        );
    }
    for r in &result.rejected {
        outln!(o, "  not a mode: {:.4} Hz ({})", r.frequency_hz, r.reason);
    }
    o
}

/// The peak-picking modes and what goes with them.
fn peak_table(
    result: &ModalResult,
    comparison: Option<&[ModeComparison]>,
    loaded: &ModalFrfs,
) -> String {
    let mut o = String::new();
    outln!(
        o,
        "{} mode(s) from {} output(s), df = {:.5} Hz, {} average(s), {}",
        result.modes.len(),
        result.outputs.len(),
        result.df_hz,
        loaded.averages,
        loaded.estimator.name()
    );
    if !result.modes.is_empty() {
        outln!(
            o,
            "{:>4}  {:>12}  {:>9}  {:>9}  {:>9}  {:<10}  {:<18}  {:>9}  {:>10}",
            "mode",
            "f_n [Hz]",
            "zeta",
            "zeta_hp",
            "zeta_fit",
            "zeta from",
            "method",
            "coherence",
            "peak/noise"
        );
    }
    for (i, m) in result.modes.iter().enumerate() {
        outln!(
            o,
            "{:>4}  {:>12.4}  {:>9}  {:>9}  {:>9}  {:<10}  {:<18}  {:>9}  {:>10.1}",
            i + 1,
            m.frequency_hz,
            opt(m.zeta, 5),
            opt(m.zeta_half_power, 5),
            opt(m.zeta_fit, 5),
            m.zeta_method.name(),
            m.method.name(),
            opt(m.coherence, 3),
            m.peak_to_noise
        );
    }
    let gated: Vec<_> = result
        .candidates
        .iter()
        .filter(|c| c.failed_quality_gates())
        .collect();
    if !gated.is_empty() {
        outln!(o, "\npeaks that are not modes (candidates):");
        for c in gated {
            outln!(o, "  {:>12.4} Hz  {}", c.frequency_hz, c.reason);
        }
    }
    if result.outputs.len() > 1 && !result.modes.is_empty() {
        outln!(
            o,
            "\nmode shapes (imaginary part of receptance at f_n, max = 1):"
        );
        out!(o, "{:>16}", "output");
        for i in 0..result.modes.len() {
            out!(o, "  {:>8}", format!("mode {}", i + 1));
        }
        outln!(o);
        for (j, name) in result.outputs.iter().enumerate() {
            out!(o, "{name:>16}");
            for m in &result.modes {
                out!(o, "  {:>8.4}", m.shape.get(j).map_or(f64::NAN, |c| c.value));
            }
            outln!(o);
        }
        outln!(o, "\nauto-MAC:");
        for row in &result.mac {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:6.3}")).collect();
            outln!(o, "  {}", cells.join(" "));
        }
    }
    if !result.mains.is_empty() {
        outln!(o, "\nmains lines:");
        for l in &result.mains {
            outln!(
                o,
                "  {:>10.3} Hz  {} x {} Hz  {:>8}  {}{}",
                l.frequency_hz,
                l.harmonic,
                l.base_hz,
                l.level_db.map_or("-".into(), |d| format!("{d:.1} dB")),
                l.source,
                if l.reported_as_mode {
                    "  (reported as a mode)"
                } else {
                    ""
                }
            );
        }
    }
    if let Some(cmp) = comparison {
        outln!(o, "\nagainst the baseline:");
        for c in cmp {
            let flag = if c.flagged {
                format!("FLAGGED (>{FREQUENCY_SHIFT_FLAG_PERCENT}%)")
            } else {
                String::new()
            };
            outln!(
                o,
                "  mode {:>2}  {:>10.4} Hz  baseline {:>10}  shift {:>8}  MAC {:>6}  {}",
                c.mode + 1,
                c.frequency_hz,
                opt(c.baseline_frequency_hz, 4),
                c.frequency_change_percent
                    .map_or("-".into(), |p| format!("{p:+.2}%")),
                opt(c.mac, 3),
                flag
            );
        }
    }
    o
}
