//! Spectrogram heat map: time across, frequency up, power in dB as colour (viridis), with a
//! labelled colour scale bar.

use plotters::prelude::*;

use super::PlotError;

/// Dynamic range shown below the largest value; quieter cells take the lowest colour.
pub const DEFAULT_RANGE_DB: f64 = 80.0;
/// Most cells drawn along each axis: larger grids are reduced by taking the maximum of each
/// block (so narrow peaks stay visible) to keep the SVG small.
pub const MAX_CELLS: usize = 200;
/// Colour levels of the map and of its scale bar; neighbouring cells of one level along
/// frequency are drawn as one rectangle, which keeps the SVG small.
pub const COLOUR_LEVELS: usize = 64;

/// What to draw: rows of `power` are times, columns are frequencies, in `unit`.
#[derive(Debug, Clone)]
pub struct Heatmap<'a> {
    /// Title above the map.
    pub title: String,
    /// Segment times (rows of `power`), s.
    pub time_s: &'a [f64],
    /// Frequency lines (columns of `power`), Hz.
    pub frequency_hz: &'a [f64],
    /// Power per time and frequency, in `unit`.
    pub power: &'a [Vec<f64>],
    /// Unit of `power`, e.g. `g^2/Hz`; the scale reads `dB re 1 <unit>`.
    pub unit: String,
    /// Dynamic range of the colour scale below the maximum, dB.
    pub range_db: f64,
}

/// Renders the heat map as an SVG document of `width` x `height` pixels.
///
/// ```
/// use modalkit::plot::heatmap::{Heatmap, render_heatmap, DEFAULT_RANGE_DB};
/// let t = [0.5, 1.5];
/// let f = [0.0, 10.0, 20.0];
/// let p = vec![vec![1.0, 0.1, 0.01], vec![0.5, 1.0, 0.2]];
/// let map = Heatmap { title: "spectrogram".into(), time_s: &t, frequency_hz: &f, power: &p,
///                     unit: "g^2/Hz".into(), range_db: DEFAULT_RANGE_DB };
/// let svg = render_heatmap(&map, 800, 400).unwrap();
/// assert!(svg.contains("time [s]") && svg.contains("dB re 1 g^2/Hz"));
/// ```
pub fn render_heatmap(map: &Heatmap<'_>, width: u32, height: u32) -> Result<String, PlotError> {
    let nt = map.power.len();
    let nf = map.frequency_hz.len();
    if nt == 0 || nf == 0 || map.time_s.len() != nt || map.power.iter().any(|r| r.len() != nf) {
        return Err(PlotError::Empty(
            "spectrogram has no cells (or rows and axes disagree)".into(),
        ));
    }
    let to_db = |p: f64| {
        if p > 0.0 {
            10.0 * p.log10()
        } else {
            f64::NEG_INFINITY
        }
    };
    let top = map
        .power
        .iter()
        .flatten()
        .map(|&p| to_db(p))
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return Err(PlotError::Empty(
            "spectrogram power is zero everywhere".into(),
        ));
    }
    let range = if map.range_db > 0.0 {
        map.range_db
    } else {
        DEFAULT_RANGE_DB
    };
    let bottom = top - range;

    // Cell edges: half-way between centres, extended by half a step at the ends.
    let edges = |c: &[f64]| -> Vec<f64> {
        let n = c.len();
        if n == 1 {
            return vec![c[0] - 0.5, c[0] + 0.5];
        }
        let mut e = Vec::with_capacity(n + 1);
        e.push(c[0] - (c[1] - c[0]) / 2.0);
        for w in c.windows(2) {
            e.push((w[0] + w[1]) / 2.0);
        }
        e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
        e
    };
    let te = edges(map.time_s);
    let fe = edges(map.frequency_hz);
    let t_step = nt.div_ceil(MAX_CELLS);
    let f_step = nf.div_ceil(MAX_CELLS);

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let bar_width = 110.min(width / 4);
        let (main, bar) = root.split_horizontally(width - bar_width);
        let mut chart = ChartBuilder::on(&main)
            .caption(&map.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(te[0]..te[nt], fe[0]..fe[nf])
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("time [s]")
            .y_desc("frequency [Hz]")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
        let level_of = |db: f64| {
            let l = ((db - bottom) / range * COLOUR_LEVELS as f64).floor();
            (l.max(0.0) as usize).min(COLOUR_LEVELS - 1)
        };
        let colour_of = |level: usize| {
            let centre = bottom + (level as f64 + 0.5) * range / COLOUR_LEVELS as f64;
            ViridisRGB::get_color_normalized(centre, bottom, top)
        };
        let mut cells = Vec::new();
        for t0 in (0..nt).step_by(t_step) {
            let t1 = (t0 + t_step).min(nt);
            // (first frequency index of the run, its level)
            let mut run: Option<(usize, usize)> = None;
            for f0 in (0..nf).step_by(f_step) {
                let f1 = (f0 + f_step).min(nf);
                let peak = map.power[t0..t1]
                    .iter()
                    .flat_map(|r| r[f0..f1].iter())
                    .fold(0.0f64, |m, &p| m.max(p));
                let level = level_of(to_db(peak));
                match run {
                    Some((_, l)) if l == level => {}
                    Some((start, l)) => {
                        cells.push(Rectangle::new(
                            [(te[t0], fe[start]), (te[t1], fe[f0])],
                            colour_of(l).filled(),
                        ));
                        run = Some((f0, level));
                    }
                    None => run = Some((f0, level)),
                }
            }
            if let Some((start, l)) = run {
                cells.push(Rectangle::new(
                    [(te[t0], fe[start]), (te[t1], fe[nf])],
                    colour_of(l).filled(),
                ));
            }
        }
        chart.draw_series(cells).map_err(draw_err)?;

        // Scale bar.
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(38)
            .margin_bottom(50)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, bottom..top)
            .map_err(draw_err)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(format!("dB re 1 {}", map.unit))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
        let step = range / COLOUR_LEVELS as f64;
        scale
            .draw_series((0..COLOUR_LEVELS).map(|i| {
                let lo = bottom + i as f64 * step;
                Rectangle::new([(0.0, lo), (1.0, lo + step)], colour_of(i).filled())
            }))
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}
