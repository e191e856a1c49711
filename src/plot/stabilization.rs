//! The stabilization diagram (shared by LSCF and SSI): one symbol per pole at its frequency
//! and model order, by class, over an indicator curve (sum of |FRF|, CMIF or a PSD) drawn on a
//! log scale mapped onto the order axis, with the selected modes as vertical lines.

use plotters::prelude::*;

use super::{PlotError, draw_err, tick_label};
use crate::modal::{Stability, Stabilization};

/// The indicator curve drawn behind the poles.
#[derive(Debug, Clone, Copy)]
pub struct Background<'a> {
    /// Its name in the legend, e.g. "sum |H|".
    pub label: &'a str,
    /// Frequency lines of `values`, Hz.
    pub frequency_hz: &'a [f64],
    /// Positive values (drawn on a log scale).
    pub values: &'a [f64],
}

/// Renders the diagram as SVG, `width` x `height` pixels. `selected_hz` are marked by lines.
///
/// ```
/// use modalkit::modal::{stabilize, OrderPoles, Pole, StabilizationConfig};
/// use modalkit::plot::stabilization::render_stabilization;
/// let orders: Vec<OrderPoles> = (2..10)
///     .map(|n| OrderPoles { order: n, poles: vec![Pole::from_frequency(10.0, 0.02, None)] })
///     .collect();
/// let s = stabilize(&orders, &StabilizationConfig::default());
/// let svg = render_stabilization(&s, None, &[10.0], 800, 500).unwrap();
/// assert!(svg.contains("model order"));
/// ```
pub fn render_stabilization(
    stabilization: &Stabilization,
    background: Option<Background<'_>>,
    selected_hz: &[f64],
    width: u32,
    height: u32,
) -> Result<String, PlotError> {
    let freqs = stabilization.poles.iter().map(|p| p.pole.frequency_hz);
    let bg_freqs = background
        .iter()
        .flat_map(|b| b.frequency_hz.iter().copied());
    let (mut f0, mut f1) = (f64::INFINITY, f64::NEG_INFINITY);
    for f in freqs.chain(bg_freqs).chain(selected_hz.iter().copied()) {
        if f.is_finite() {
            f0 = f0.min(f);
            f1 = f1.max(f);
        }
    }
    if let Some((lo, hi)) = stabilization.settings.band_hz {
        (f0, f1) = (lo, hi);
    }
    if !f0.is_finite() {
        return Err(PlotError::Empty("no poles or frequencies to plot".into()));
    }
    let pad = if f1 > f0 {
        0.02 * (f1 - f0)
    } else {
        0.05 * f0.abs().max(1.0)
    };
    (f0, f1) = (f0 - pad, f1 + pad);
    let o_max = stabilization.orders.iter().copied().max().unwrap_or(1) as f64;
    let (y0, y1) = (0.0, o_max * 1.05 + 1.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Stabilization diagram", ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(f0..f1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc("model order")
            .label_style(("sans-serif", 12))
            .x_label_formatter(&|v| tick_label(*v))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_err)?;
        if let Some(bg) = background {
            // log10 of the indicator, mapped linearly onto the order axis.
            let logs: Vec<(f64, f64)> = bg
                .frequency_hz
                .iter()
                .zip(bg.values)
                .filter(|&(&f, &v)| f >= f0 && f <= f1 && v > 0.0 && v.is_finite())
                .map(|(&f, &v)| (f, v.log10()))
                .collect();
            let (lo, hi) = logs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
                    (a.0.min(p.1), a.1.max(p.1))
                });
            if hi > lo {
                let color = RGBColor(150, 150, 150);
                chart
                    .draw_series(LineSeries::new(
                        logs.into_iter()
                            .map(|(f, l)| (f, y0 + (l - lo) / (hi - lo) * (y1 - y0))),
                        color.stroke_width(1),
                    ))
                    .map_err(draw_err)?
                    .label(format!("{} (log scale)", bg.label))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
            }
        }
        let c = RGBColor(200, 60, 60);
        for &f in selected_hz {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(f, y0), (f, y1)],
                    c.mix(0.5).stroke_width(1),
                )))
                .map_err(draw_err)?;
        }
        for (class, label, color) in [
            (Stability::New, "new", RGBColor(170, 170, 170)),
            (Stability::Frequency, "stable f", RGBColor(230, 159, 0)),
            (
                Stability::FrequencyDamping,
                "stable f, zeta",
                RGBColor(0, 114, 178),
            ),
            (
                Stability::Stable,
                "stable f, zeta, vector",
                RGBColor(0, 158, 115),
            ),
        ] {
            let pts: Vec<(f64, f64)> = stabilization
                .poles
                .iter()
                .filter(|p| p.stability == class && p.pole.frequency_hz >= f0)
                .filter(|p| p.pole.frequency_hz <= f1)
                .map(|p| (p.pole.frequency_hz, p.order as f64))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let filled = class >= Stability::FrequencyDamping;
            chart
                .draw_series(pts.into_iter().map(move |p| {
                    if filled {
                        Circle::new(p, 3, color.filled())
                    } else {
                        Circle::new(p, 2, color.stroke_width(1))
                    }
                }))
                .map_err(draw_err)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 8, y), 3, color.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}
