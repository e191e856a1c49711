//! Plot of a free-decay damping analysis: the analysed record with the peaks used and the
//! fitted envelope, then ln|peak| against time on a log axis (a straight line for viscous
//! damping). Shared by `modalkit damping --plot` and the report's damping section.

use super::{Axis, Panel, PlotError, Series, render};
use crate::damping::DecayAnalysis;
use crate::damping::decay::Estimate;

/// Most points of the record drawn (the SVG stays small; the peaks are drawn exactly).
pub const MAX_RECORD_POINTS: usize = 4000;
/// Points on the drawn envelope: it is a smooth exponential, 200 straight pieces are enough.
const ENVELOPE_POINTS: usize = 200;

/// Renders the decay analysis `a` of the channel `label` as SVG, `width` x `height` pixels.
///
/// ```
/// use modalkit::damping::{DecayConfig, analyse_decay};
/// use modalkit::plot::damping::render_decay;
/// let fs = 1000.0;
/// let x: Vec<f64> = (0..4000)
///     .map(|n| {
///         let t = n as f64 / fs;
///         (-0.02 * 2.0 * std::f64::consts::PI * 10.0 * t).exp()
///             * (2.0 * std::f64::consts::PI * 10.0 * t).cos()
///     })
///     .collect();
/// let a = analyse_decay(&x, fs, &DecayConfig::default()).unwrap();
/// let svg = render_decay(&a, "acc [g]", 900, 700).unwrap();
/// assert!(svg.contains("peaks used") && svg.contains("fitted envelope (time-domain fit)"));
/// ```
pub fn render_decay(
    a: &DecayAnalysis,
    label: &str,
    width: u32,
    height: u32,
) -> Result<String, PlotError> {
    let fs = a.sample_rate_hz;
    let step = a.signal.len().div_ceil(MAX_RECORD_POINTS).max(1);
    let (t, y): (Vec<f64>, Vec<f64>) = a
        .signal
        .iter()
        .enumerate()
        .step_by(step)
        .map(|(i, v)| (i as f64 / fs, *v))
        .unzip();
    let pt: Vec<f64> = a.peaks_used.iter().map(|p| p.time_s).collect();
    let pv: Vec<f64> = a.peaks_used.iter().map(|p| p.value).collect();
    let (t0, t1) = (a.window_s[0], a.window_s[1]);
    let grid = |t0: f64, t1: f64| -> Vec<f64> {
        (0..=ENVELOPE_POINTS)
            .map(|i| t0 + (t1 - t0) * i as f64 / ENVELOPE_POINTS as f64)
            .collect()
    };
    let env_t = grid(t0, t1);
    let ln_fit: Vec<f64> = env_t
        .iter()
        .map(|ti| a.fit.amplitude_at_zero * (-a.fit.decay_rate_per_s * ti).exp())
        .collect();
    // The envelope drawn over the record is the one the reported zeta comes from: the
    // time-domain fit (about its own baseline) when it is the estimate, else the ln|peak| fit.
    let (fit_t, upper, lower, fit_name) = match (&a.estimate, &a.time_fit) {
        (Estimate::TimeDomainFit, Some(f)) => {
            let ft = grid(f.start_s, f.end_s);
            let (up, lo) = ft
                .iter()
                .map(|ti| {
                    let dt = ti - f.start_s;
                    let base = f.offset + f.drift_per_s * dt;
                    let e = f.amplitude.abs() * (-f.decay_rate_per_s * dt).exp();
                    (base + e, base - e)
                })
                .unzip::<f64, f64, Vec<f64>, Vec<f64>>();
            (ft, up, lo, "fitted envelope (time-domain fit)")
        }
        _ => {
            let neg = ln_fit.iter().map(|v| -v).collect();
            (
                env_t.clone(),
                ln_fit.clone(),
                neg,
                "fitted envelope (ln|peak| fit)",
            )
        }
    };
    let record = Panel::new(
        format!(
            "{label}: zeta = {:.5} [{:.5}, {:.5}], f_n = {:.4} Hz",
            a.zeta, a.zeta_ci95[0], a.zeta_ci95[1], a.natural_frequency_hz
        ),
        Axis::linear("time [s]"),
        Axis::linear("analysed signal"),
    )
    .with(Series::line("record (analysed)", t, y))
    .with(Series::points("peaks used", pt.clone(), pv.clone()))
    .with(Series::line(fit_name, fit_t.clone(), upper))
    .with(Series::line("-envelope", fit_t, lower))
    .legend_upper_right();
    let abs: Vec<f64> = pv.iter().map(|v| v.abs()).collect();
    let log_panel = Panel::new(
        format!("ln|peak| fit, R^2 = {:.5}", a.fit.fit_r2),
        Axis::linear("time [s]"),
        Axis::log("|peak|"),
    )
    .with(Series::points("|peaks used|", pt, abs))
    .with(Series::line(
        "A0 exp(-alpha t), ln|peak| fit",
        env_t,
        ln_fit,
    ))
    .legend_upper_right();
    render(&[record, log_panel], width, height)
}
