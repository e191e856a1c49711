//! SVG plots (plotters, SVG backend), returned as strings so the caller decides where they go.
//!
//! [`render`] draws one or more [`Panel`]s stacked vertically (e.g. FRF magnitude, phase and
//! coherence), each with labelled axes (units in the label), optional log scales and a legend.
//! Specialized plots (heatmaps, bar charts) live in their own files beside this one.

pub mod alias;
pub mod damping;
pub mod frf;
pub mod heatmap;
pub mod modes;
pub mod stabilization;
pub mod structure;

use plotters::prelude::*;
use thiserror::Error;

/// A plot could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// No data to draw (the reason).
    #[error("nothing to plot: {0}")]
    Empty(String),
    /// The SVG backend failed (its message).
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// Joined by straight lines.
    Line,
    /// Separate markers.
    Points,
}

/// One named set of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Name in the legend.
    pub label: String,
    /// x values, in the x axis' unit.
    pub x: Vec<f64>,
    /// y values, one per x.
    pub y: Vec<f64>,
    /// Line or points.
    pub kind: SeriesKind,
}

impl Series {
    /// A line through the points of `x`, `y` that a log y axis can show: values that are zero,
    /// negative or not finite (the DC line after mean removal, a NaN) are left out.
    pub fn log_line(label: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        let (x, y) = x
            .iter()
            .zip(y)
            .filter(|(_, v)| **v > 0.0 && v.is_finite())
            .map(|(x, v)| (*x, *v))
            .unzip();
        Series::line(label, x, y)
    }
    /// A series drawn as a line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            kind: SeriesKind::Line,
        }
    }
    /// A series drawn as points.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            kind: SeriesKind::Points,
        }
    }
}

/// An axis: its label (with unit) and scale.
#[derive(Debug, Clone, Default)]
pub struct Axis {
    /// Label with the unit, e.g. `frequency [Hz]`.
    pub label: String,
    /// Logarithmic scale.
    pub log: bool,
    /// Fixed range; `None` fits the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis.
    pub fn linear(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            log: false,
            range: None,
        }
    }
    /// A logarithmic axis.
    pub fn log(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            log: true,
            range: None,
        }
    }
    /// The axis with a fixed range [lo, hi].
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// One chart: title, axes, series and labelled vertical markers (e.g. picked modes).
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The series drawn.
    pub series: Vec<Series>,
    /// Vertical markers: x position and label.
    pub markers: Vec<(f64, String)>,
    /// Legend in the upper right corner instead of plotters' default (middle right): for
    /// decays, whose upper right is empty once the record has rung down.
    pub legend_upper_right: bool,
}

impl Panel {
    /// An empty panel with a title and axes.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Panel {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            markers: Vec::new(),
            legend_upper_right: false,
        }
    }
    /// Puts the legend in the upper right corner (see [`Panel::legend_upper_right`]).
    pub fn legend_upper_right(mut self) -> Self {
        self.legend_upper_right = true;
        self
    }
    /// The panel with one more series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
}

/// Colours for successive series (colour-blind friendly, Okabe-Ito).
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

fn data_range(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return None;
    }
    if hi <= lo {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return Some(if log {
            (lo / 2.0, hi * 2.0)
        } else {
            (lo - pad, hi + pad)
        });
    }
    if log {
        Some((lo, hi))
    } else {
        let pad = 0.05 * (hi - lo);
        Some((lo - pad, hi + pad))
    }
}

fn axis_range(axis: &Axis, values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    axis.range.or_else(|| data_range(values, axis.log))
}

/// Renders panels stacked vertically into an SVG document of `width` x `height` pixels.
///
/// ```
/// use modalkit::plot::{render, Axis, Panel, Series};
/// let f: Vec<f64> = (1..100).map(f64::from).collect();
/// let p: Vec<f64> = f.iter().map(|f| 1.0 / f).collect();
/// let panel = Panel::new("PSD", Axis::linear("frequency [Hz]"), Axis::log("PSD [g^2/Hz]"))
///     .with(Series::line("acc1", f, p));
/// let svg = render(&[panel], 800, 400).unwrap();
/// assert!(svg.starts_with("<svg") && svg.contains("frequency [Hz]"));
/// ```
pub fn render(panels: &[Panel], width: u32, height: u32) -> Result<String, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty("no panels".into()));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let areas = root.split_evenly((panels.len(), 1));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// A short tick label: plain decimals for ordinary magnitudes, `1.5e-5` style otherwise
/// (log axes otherwise print float noise such as `9.99999999e-5`).
///
/// ```
/// use modalkit::plot::tick_label;
/// assert_eq!(tick_label(9.99999999e-5), "1e-4");
/// assert_eq!(tick_label(250.0), "250");
/// assert_eq!(tick_label(0.125), "0.125");
/// assert_eq!(tick_label(0.0), "0");
/// ```
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        // Four significant digits, trailing zeros dropped.
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.2e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((s.as_str(), "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{mantissa}e{exp}")
    }
}

/// [`tick_label`] for a tick of a linear axis spanning `span`: the tick generator's float
/// noise (a zero tick at `-2.22e-16`, a tick at `0.30000000000000004`) is rounded away to a
/// millionth of the span first, so every label is a round number.
///
/// ```
/// use modalkit::plot::tick_label_on_span;
/// assert_eq!(tick_label_on_span(-2.220446049250313e-16, 2.3), "0");
/// assert_eq!(tick_label_on_span(0.30000000000000004, 2.3), "0.3");
/// assert_eq!(tick_label_on_span(1500.0000000002, 4000.0), "1500");
/// ```
pub fn tick_label_on_span(v: f64, span: f64) -> String {
    if !(span.is_finite() && span > 0.0 && v.is_finite()) {
        return tick_label(v);
    }
    let quantum = 10f64.powf((span.log10() - 6.0).floor());
    let snapped = (v / quantum).round() * quantum;
    // -0 prints as "-0".
    tick_label(if snapped == 0.0 { 0.0 } else { snapped })
}

/// A tick label on a linear (rounded to its span) or log axis.
fn label_on(v: f64, log: bool, span: f64) -> String {
    if log {
        tick_label(v)
    } else {
        tick_label_on_span(v, span)
    }
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

type Area<'a, 'b> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(panel: &Panel, area: &Area<'_, '_>) -> Result<(), PlotError> {
    let (x0, x1) = axis_range(
        &panel.x,
        panel.series.iter().flat_map(|s| s.x.iter().copied()),
    )
    .ok_or_else(|| PlotError::Empty(format!("no finite x values in '{}'", panel.title)))?;
    let (y0, y1) = axis_range(
        &panel.y,
        panel.series.iter().flat_map(|s| s.y.iter().copied()),
    )
    .ok_or_else(|| PlotError::Empty(format!("no finite y values in '{}'", panel.title)))?;
    // Four combinations of linear/log axes give four chart types in plotters.
    let spans = (x1 - x0, y1 - y0);
    match (panel.x.log, panel.y.log) {
        (false, false) => draw_in(panel, area, x0..x1, y0..y1, spans),
        (false, true) => draw_in(panel, area, x0..x1, (y0..y1).log_scale(), spans),
        (true, false) => draw_in(panel, area, (x0..x1).log_scale(), y0..y1, spans),
        (true, true) => draw_in(
            panel,
            area,
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
            spans,
        ),
    }
}

fn draw_in<X, Y>(
    panel: &Panel,
    area: &Area<'_, '_>,
    xr: X,
    yr: Y,
    (x_span, y_span): (f64, f64),
) -> Result<(), PlotError>
where
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x.label.as_str())
        .y_desc(panel.y.label.as_str())
        .label_style(("sans-serif", 12))
        .x_label_formatter(&|v| label_on(*v, panel.x.log, x_span))
        .y_label_formatter(&|v| label_on(*v, panel.y.log, y_span))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    let y_is_log = panel.y.log;
    let x_is_log = panel.x.log;
    let usable = move |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!x_is_log || x > 0.0) && (!y_is_log || y > 0.0)
    };
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (x, y))
                .filter(|&(x, y)| usable(x, y))
                .collect();
        let drawn = match s.kind {
            SeriesKind::Line => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))
                .map_err(draw_err)?,
            SeriesKind::Points => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                .map_err(draw_err)?,
        };
        if !s.label.is_empty() {
            drawn
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
        }
    }
    if !panel.markers.is_empty() {
        let (ylo, yhi) = (chart.y_range().start, chart.y_range().end);
        for (xm, text) in &panel.markers {
            if !usable(*xm, ylo.max(f64::MIN_POSITIVE)) {
                continue;
            }
            let c = RGBColor(120, 120, 120);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(*xm, ylo), (*xm, yhi)],
                    c.stroke_width(1),
                )))
                .map_err(draw_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    text.clone(),
                    (*xm, yhi),
                    ("sans-serif", 11).into_font().color(&c),
                )))
                .map_err(draw_err)?;
        }
    }
    if panel.series.iter().any(|s| !s.label.is_empty()) {
        let mut labels = chart.configure_series_labels();
        if panel.legend_upper_right {
            labels.position(SeriesLabelPosition::UpperRight);
        }
        labels
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}
