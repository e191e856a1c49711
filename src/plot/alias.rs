//! The aliasing picture (after the textbook's figure 7.10): for each tone, the continuous wave,
//! its samples and the slower wave that fits the same samples; under them the folding diagram
//! (apparent frequency against true frequency, a zig-zag between 0 and fs/2).

use std::f64::consts::PI;

use super::{Axis, Panel, PlotError, Series, render};
use crate::sampling::{Alias, folding_curve, num};

/// Tones drawn in the time domain (the folding diagram shows them all).
pub const MAX_TIME_PANELS: usize = 4;
/// Samples shown in a time panel: enough for two cycles of the alias, within these bounds.
const MIN_SAMPLES_SHOWN: f64 = 10.0;
const MAX_SAMPLES_SHOWN: f64 = 40.0;
/// Points per cycle of the continuous tone (a smooth curve), and at most this many in total.
const POINTS_PER_CYCLE: f64 = 40.0;
const MAX_CURVE_POINTS: f64 = 4000.0;
/// Points of the folding curve (its corners are added exactly).
const FOLDING_POINTS: usize = 400;
/// Top of the amplitude axis: the waves reach 1, the legend (three entries) sits above them
/// in the upper right corner.
const LEGEND_ROOM_TOP: f64 = 2.3;
/// Pixel height of one panel.
const PANEL_HEIGHT: u32 = 300;

/// One time panel: `sin(2 pi f t)`, its samples, and the alias `sin(2 pi (f - m fs) t)` (m the
/// nearest multiple of fs), which passes through every sample.
fn time_panel(a: &Alias) -> Panel {
    let fs = a.sample_rate_hz;
    let f = a.frequency_hz;
    let shown = if a.alias_hz > 0.0 {
        (2.0 * fs / a.alias_hz).clamp(MIN_SAMPLES_SHOWN, MAX_SAMPLES_SHOWN)
    } else {
        MIN_SAMPLES_SHOWN
    };
    let duration = shown / fs;
    let points = (duration * f * POINTS_PER_CYCLE)
        .clamp(200.0, MAX_CURVE_POINTS)
        .round() as usize;
    let fine: Vec<f64> = (0..=points)
        .map(|i| duration * i as f64 / points as f64)
        .collect();
    let wave = |freq: f64, t: &[f64]| -> Vec<f64> {
        t.iter().map(|&t| (2.0 * PI * freq * t).sin()).collect()
    };
    let signed_alias = f - a.nearest_multiple as f64 * fs;
    let sample_t: Vec<f64> = (0..=shown as usize).map(|n| n as f64 / fs).collect();
    let title = if a.aliased {
        format!(
            "{} Hz sampled at {} S/s appears at {} Hz",
            num(f),
            num(fs),
            num(a.alias_hz)
        )
    } else {
        format!("{} Hz sampled at {} S/s: not aliased", num(f), num(fs))
    };
    let mut panel = Panel::new(
        title,
        Axis::linear("time [s]"),
        // Room above the waves for the legend, which must not cover them.
        Axis::linear("amplitude").with_range(-1.15, LEGEND_ROOM_TOP),
    )
    .legend_upper_right()
    .with(Series::line(
        format!("{} Hz tone", num(f)),
        fine.clone(),
        wave(f, &fine),
    ))
    .with(Series::points(
        format!("samples at {} S/s", num(fs)),
        sample_t.clone(),
        wave(f, &sample_t),
    ));
    if a.aliased {
        panel = panel.with(Series::line(
            format!("{} Hz alias through the samples", num(a.alias_hz)),
            fine.clone(),
            wave(signed_alias, &fine),
        ));
    }
    panel
}

/// The folding diagram for `fs`, with the tones marked.
fn folding_panel(tones: &[Alias]) -> Panel {
    let fs = tones.first().map_or(1.0, |a| a.sample_rate_hz);
    let f_top = tones
        .iter()
        .map(|a| a.frequency_hz)
        .fold(1.5 * fs, f64::max)
        * 1.1;
    let (f, fa) = folding_curve(fs, f_top, FOLDING_POINTS);
    let mut panel = Panel::new(
        format!(
            "Folding at {} S/s: every frequency appears between 0 and fs/2 = {} Hz",
            num(fs),
            num(fs / 2.0)
        ),
        Axis::linear("true frequency [Hz]").with_range(0.0, f_top),
        Axis::linear("apparent frequency [Hz]").with_range(0.0, fs / 2.0 * 1.15),
    )
    .with(Series::line("apparent frequency", f, fa))
    .with(Series::points(
        "tones",
        tones.iter().map(|a| a.frequency_hz).collect(),
        tones.iter().map(|a| a.alias_hz).collect(),
    ));
    let mut k = 1;
    while k as f64 * fs / 2.0 <= f_top {
        let label = match k {
            1 => "fs/2".to_string(),
            2 => "fs".to_string(),
            k if k % 2 == 0 => format!("{}fs", k / 2),
            k => format!("{k}fs/2"),
        };
        panel.markers.push((k as f64 * fs / 2.0, label));
        k += 1;
    }
    panel
}

/// The whole picture as SVG: up to [`MAX_TIME_PANELS`] time panels, then the folding diagram.
/// All tones must share one sample rate.
///
/// ```
/// use modalkit::sampling::alias;
/// let svg = modalkit::plot::alias::alias_svg(&[alias(3.0, 5.0).unwrap()], 800).unwrap();
/// assert!(svg.contains("3 Hz sampled at 5 S/s appears at 2 Hz"));
/// assert!(svg.contains("Folding at 5 S/s"));
/// ```
pub fn alias_svg(tones: &[Alias], width: u32) -> Result<String, PlotError> {
    if tones.is_empty() {
        return Err(PlotError::Empty("no tones".into()));
    }
    let mut panels: Vec<Panel> = tones.iter().take(MAX_TIME_PANELS).map(time_panel).collect();
    panels.push(folding_panel(tones));
    let height = PANEL_HEIGHT * panels.len() as u32;
    render(&panels, width, height)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::alias;

    #[test]
    fn alias_curve_passes_through_every_sample() {
        for (f, fs) in [(3.0, 5.0), (7.0, 5.0), (8.0, 5.0), (2.5, 5.0), (10.0, 5.0)] {
            let a = alias(f, fs).unwrap();
            let p = time_panel(&a);
            let samples = &p.series[1];
            let m = a.nearest_multiple as f64;
            for (t, y) in samples.x.iter().zip(&samples.y) {
                let through = (2.0 * PI * (f - m * fs) * t).sin();
                assert!((through - y).abs() < 1e-9, "{f} Hz at {t} s");
            }
        }
    }

    #[test]
    fn folding_panel_marks_nyquist_multiples() {
        let p = folding_panel(&[alias(3.0, 5.0).unwrap(), alias(12.0, 5.0).unwrap()]);
        let labels: Vec<&str> = p.markers.iter().map(|m| m.1.as_str()).collect();
        assert_eq!(&labels[..4], &["fs/2", "fs", "3fs/2", "2fs"]);
    }
}
