//! Plot of a peak-picking result: FRF magnitudes with the picked modes (and mains lines)
//! marked, then one panel per mode with its shape over the response points.

use super::{Axis, Panel, PlotError, Series, render};
use crate::modal::{ModalFrf, ModalResult};

/// Mode-shape panels drawn at most (the rest are in the JSON); textbook 5.1: analysis "rarely
/// exceeds the 10th mode".
pub const MAX_SHAPE_PANELS: usize = 10;
/// Pixel sizes: the width, and the height of each panel (`render` stacks them evenly).
const WIDTH: u32 = 900;
const PANEL_HEIGHT: u32 = 280;

/// Renders the result as SVG. `outputs` are the FRFs the result was picked from.
///
/// ```
/// use modalkit::modal::{pick_modes, FrfForm, ModalFrf, PickConfig};
/// use modalkit::plot::modes::render_modes;
/// use num_complex::Complex64;
/// let f: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
/// let h: Vec<Complex64> = f
///     .iter()
///     .map(|&f| {
///         let (w, wn) = (2.0 * std::f64::consts::PI * f, 2.0 * std::f64::consts::PI * 10.0);
///         Complex64::new(1.0, 0.0) / Complex64::new(wn * wn - w * w, 0.04 * wn * w)
///     })
///     .collect();
/// let outs = [ModalFrf::new("x1", FrfForm::Receptance, h)];
/// let res = pick_modes(&f, &outs, &PickConfig::default()).unwrap();
/// let svg = render_modes(&f, &outs, &res).unwrap();
/// assert!(svg.contains("mode 1"));
/// ```
pub fn render_modes(
    frequency_hz: &[f64],
    outputs: &[ModalFrf],
    result: &ModalResult,
) -> Result<String, PlotError> {
    if outputs.is_empty() {
        return Err(PlotError::Empty("no FRF to plot".into()));
    }
    let (lo, hi) = (
        result.settings.fmin_hz.unwrap_or(0.0),
        result.settings.fmax_hz.unwrap_or(f64::INFINITY),
    );
    let keep: Vec<usize> = (0..frequency_hz.len())
        .filter(|&k| frequency_hz[k] > 0.0 && frequency_hz[k] >= lo && frequency_hz[k] <= hi)
        .collect();
    let forms: Vec<&str> = outputs.iter().map(|o| o.form.name()).collect();
    let form = if forms.windows(2).all(|w| w[0] == w[1]) {
        forms[0]
    } else {
        "mixed forms"
    };
    let mut frf = Panel::new(
        format!("FRF magnitude ({form}) with picked modes"),
        Axis::linear("frequency [Hz]"),
        Axis::log("|H|"),
    );
    for o in outputs {
        let x: Vec<f64> = keep.iter().map(|&k| frequency_hz[k]).collect();
        let y: Vec<f64> = keep
            .iter()
            .map(|&k| o.values.get(k).map_or(f64::NAN, |v| v.norm()))
            .collect();
        frf = frf.with(Series::line(o.name.clone(), x, y));
    }
    for (i, m) in result.modes.iter().enumerate() {
        frf.markers.push((
            m.frequency_hz,
            format!("mode {}: {:.2} Hz", i + 1, m.frequency_hz),
        ));
    }
    for line in result.mains.iter().filter(|l| !l.reported_as_mode) {
        frf.markers.push((
            line.frequency_hz,
            format!("mains {:.0} Hz x{}", line.base_hz, line.harmonic),
        ));
    }
    let mut panels = vec![frf];
    for (i, m) in result.modes.iter().take(MAX_SHAPE_PANELS).enumerate() {
        let x: Vec<f64> = (1..=m.shape.len()).map(|p| p as f64).collect();
        let y: Vec<f64> = m.shape.iter().map(|c| c.value).collect();
        let names: Vec<&str> = m.shape.iter().map(|c| c.output.as_str()).collect();
        let zeta = m
            .zeta
            .map_or_else(|| "zeta n/a".to_string(), |z| format!("zeta {z:.4}"));
        panels.push(
            Panel::new(
                format!(
                    "mode {}: {:.3} Hz, {zeta}; points {}",
                    i + 1,
                    m.frequency_hz,
                    names.join(", ")
                ),
                Axis::linear("response point [index]")
                    .with_range(0.5, m.shape.len().max(1) as f64 + 0.5),
                Axis::linear("shape [normalized, max = 1]").with_range(-1.1, 1.1),
            )
            .with(Series::line("", x.clone(), y.clone()))
            .with(Series::points("", x, y)),
        );
    }
    let height = PANEL_HEIGHT * panels.len() as u32;
    render(&panels, WIDTH, height)
}
