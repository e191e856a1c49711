//! The report's plots, drawn with [`crate::plot`] (plotters escapes the text it writes into the
//! SVG, so channel names in legends and titles cannot inject markup; a test checks it).

use super::Plot;
use crate::Recording;
use crate::plot::{Axis, Panel, Series, render};

/// Plot size in pixels: fits a laptop screen and an A4 page at the report's column width.
pub const PLOT_WIDTH: u32 = 860;
/// Height of one panel.
pub const PANEL_HEIGHT: u32 = 260;

/// Points drawn per time-history trace: a min/max pair per bucket keeps every peak visible
/// while the SVG stays small however long the record is.
pub const TIME_HISTORY_BUCKETS: usize = 1000;

/// Min/max decimation of `samples` into at most `buckets` pairs of (time, value) points.
pub fn min_max_decimate(samples: &[f64], fs: f64, buckets: usize) -> (Vec<f64>, Vec<f64>) {
    let mut d = MinMaxDecimator::new(samples.len() as u64, fs, buckets);
    d.push(samples);
    d.finish()
}

/// [`min_max_decimate`] fed block by block: the record's length is known up front, memory is
/// the `2 buckets` points kept, whatever the length.
#[derive(Debug, Clone)]
pub struct MinMaxDecimator {
    fs: f64,
    total: u64,
    buckets: u64,
    /// Short records are drawn sample by sample.
    keep_all: bool,
    /// Index of the next sample, the current bucket and its end (exclusive).
    next: u64,
    bucket: u64,
    end: u64,
    /// First minimum and first maximum of the current bucket: (index, value).
    low: Option<(u64, f64)>,
    high: Option<(u64, f64)>,
    t: Vec<f64>,
    y: Vec<f64>,
}

impl MinMaxDecimator {
    /// A decimator for `total` samples at `fs` into at most `buckets` min/max pairs.
    pub fn new(total: u64, fs: f64, buckets: usize) -> Self {
        let buckets = buckets as u64;
        let mut d = MinMaxDecimator {
            fs,
            total,
            buckets,
            keep_all: total <= 2 * buckets,
            next: 0,
            bucket: 0,
            end: 0,
            low: None,
            high: None,
            t: Vec::new(),
            y: Vec::new(),
        };
        d.end = d.bucket_end(0);
        d
    }

    fn bucket_end(&self, b: u64) -> u64 {
        if b + 1 >= self.buckets {
            // The last bucket takes whatever comes (a stream longer than it promised).
            u64::MAX
        } else {
            ((b + 1) as u128 * self.total as u128 / self.buckets as u128) as u64
        }
    }

    fn flush(&mut self) {
        if let (Some(lo), Some(hi)) = (self.low.take(), self.high.take()) {
            // Keep the pair in time order so the line does not zig-zag backwards.
            let (a, c) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            for (i, v) in [a, c] {
                self.t.push(i as f64 / self.fs);
                self.y.push(v);
            }
        }
    }

    /// Pushes the next samples.
    pub fn push(&mut self, samples: &[f64]) {
        if self.buckets == 0 {
            return;
        }
        for &v in samples {
            let i = self.next;
            self.next += 1;
            if self.keep_all {
                if self.t.len() < 2 * self.buckets as usize {
                    self.t.push(i as f64 / self.fs);
                    self.y.push(v);
                }
                continue;
            }
            if i >= self.end {
                self.flush();
                self.bucket += 1;
                self.end = self.bucket_end(self.bucket);
            }
            if self.low.is_none_or(|(_, m)| v < m) {
                self.low = Some((i, v));
            }
            if self.high.is_none_or(|(_, m)| v > m) {
                self.high = Some((i, v));
            }
        }
    }

    /// The (time, value) points.
    pub fn finish(mut self) -> (Vec<f64>, Vec<f64>) {
        self.flush();
        (self.t, self.y)
    }
}

/// One panel per channel with its time history.
pub fn time_history(index: usize, rec: &Recording) -> Option<Plot> {
    if rec.is_empty() {
        return None;
    }
    let traces = rec
        .channels
        .iter()
        .map(|ch| min_max_decimate(&ch.samples, rec.sample_rate_hz, TIME_HISTORY_BUCKETS))
        .collect();
    time_history_of(index, rec, traces)
}

/// The time-history plot of decimated `traces` (one per channel of `rec`, which gives the
/// names and units and may be an excerpt of the record the traces cover).
pub fn time_history_of(
    index: usize,
    rec: &Recording,
    traces: Vec<(Vec<f64>, Vec<f64>)>,
) -> Option<Plot> {
    let panels: Vec<Panel> = rec
        .channels
        .iter()
        .zip(traces)
        .filter(|(_, (t, _))| !t.is_empty())
        .map(|(ch, (t, y))| {
            let unit = if ch.unit.is_empty() {
                "as recorded"
            } else {
                &ch.unit
            };
            Panel::new(
                ch.label(),
                Axis::linear("time [s]"),
                Axis::linear(format!("{} [{unit}]", ch.name)),
            )
            .with(Series::line("", t, y))
        })
        .collect();
    if panels.is_empty() {
        return None;
    }
    let height = PANEL_HEIGHT * panels.len().clamp(1, 4) as u32;
    let svg = render(&panels, PLOT_WIDTH, height).ok()?;
    Some(Plot {
        file_name: format!("time_{}.svg", index + 1),
        section: format!("recording:{index}:time"),
        caption: "Time history of each channel (min/max per pixel column)".to_string(),
        svg,
    })
}

/// Welch PSDs, one panel per unit (a force in N^2/Hz and accelerations in (m/s^2)^2/Hz do not
/// share an axis), log power over linear frequency.
pub fn psd(
    index: usize,
    frequency_hz: &[f64],
    series: &[(String, String, Vec<f64>)],
    settings: &crate::spectral::SpectralSettings,
) -> Option<Plot> {
    let mut units: Vec<&str> = Vec::new();
    for (_, u, _) in series {
        if !units.contains(&u.as_str()) {
            units.push(u);
        }
    }
    let panels: Vec<Panel> = units
        .iter()
        .map(|unit| {
            let mut panel = Panel::new(
                format!("PSD [{unit}]"),
                Axis::linear("frequency [Hz]"),
                Axis::log(format!("PSD [{unit}]")),
            );
            for (label, u, values) in series {
                if u == unit {
                    // DC carries the detrend's residue only; leave it out of a log plot.
                    panel = panel.with(Series::line(
                        label.clone(),
                        frequency_hz.iter().skip(1).copied().collect(),
                        values.iter().skip(1).copied().collect(),
                    ));
                }
            }
            panel
        })
        .collect();
    if panels.is_empty() {
        return None;
    }
    let svg = render(
        &panels,
        PLOT_WIDTH,
        PANEL_HEIGHT * panels.len().clamp(1, 3) as u32,
    )
    .ok()?;
    Some(Plot {
        file_name: format!("psd_{}.svg", index + 1),
        section: format!("recording:{index}:psd"),
        caption: format!(
            "Welch PSD: {} window, nperseg {}, {} averages, df {:.4} Hz",
            settings.window, settings.nperseg, settings.averages, settings.df_hz
        ),
        svg,
    })
}

/// The spectrogram as a heat map (time across, frequency up, dB colour scale).
pub fn spectrogram(index: usize, spec: &crate::spectral::Spectrogram, label: &str) -> Option<Plot> {
    use crate::plot::heatmap::{DEFAULT_RANGE_DB, Heatmap, render_heatmap};
    let map = Heatmap {
        title: format!("Spectrogram of {label}"),
        time_s: &spec.time_s,
        frequency_hz: &spec.frequency_hz,
        power: &spec.power,
        unit: spec.unit.clone(),
        range_db: DEFAULT_RANGE_DB,
    };
    let svg = render_heatmap(&map, PLOT_WIDTH, 2 * PANEL_HEIGHT).ok()?;
    Some(Plot {
        file_name: format!("spectrogram_{}.svg", index + 1),
        section: format!("recording:{index}:spectrogram"),
        caption: format!(
            "Spectrogram: {} window, nperseg {}, noverlap {}, df {:.3} Hz; colour in dB, {} dB range",
            spec.settings.window,
            spec.settings.nperseg,
            spec.settings.noverlap,
            spec.settings.df_hz,
            DEFAULT_RANGE_DB
        ),
        svg,
    })
}

/// FRF magnitude (log) and phase of H1 for every output, coherence beneath, with the picked
/// modes marked.
pub fn frf(r: &crate::frf::FrfResult, modes: Option<&crate::modal::ModalResult>) -> Option<Plot> {
    let marks: Vec<(f64, String)> = modes.map_or_else(Vec::new, |m| {
        m.modes
            .iter()
            .enumerate()
            .map(|(i, mode)| {
                (
                    mode.frequency_hz,
                    format!("mode {} {:.2} Hz", i + 1, mode.frequency_hz),
                )
            })
            .collect()
    });
    let svg = crate::plot::frf::render_frf(r, &marks, PLOT_WIDTH, 3 * PANEL_HEIGHT).ok()?;
    Some(Plot {
        file_name: "frf.svg".into(),
        section: "frf".into(),
        caption: format!(
            "H1 = G_fx / G_ff of each output over '{}', averaged over {} hit(s); picked modes marked",
            r.input_name, r.averages
        ),
        svg,
    })
}

/// The free decay: the analysed record, the peaks used and the fitted envelope, and the
/// ln|peak| fit (the drawing `modalkit damping --plot` makes).
pub fn damping(index: usize, a: &crate::damping::DecayAnalysis, label: &str) -> Option<Plot> {
    let svg =
        crate::plot::damping::render_decay(a, label, PLOT_WIDTH, 2 * PANEL_HEIGHT + 80).ok()?;
    Some(Plot {
        file_name: format!("damping_{}.svg", index + 1),
        section: format!("recording:{index}:damping"),
        caption: format!(
            "Free decay: {} peaks used in the log-decrement fit ({:.3} s to {:.3} s) and the \
             fitted envelope A0 exp(-zeta w_n t); below, |peak| on a log axis",
            a.peaks_used.len(),
            a.window_s[0],
            a.window_s[1]
        ),
        svg,
    })
}

/// Autocorrelations (coeff-normalized) over lag.
pub fn autocorr(index: usize, lag_s: &[f64], series: &[(String, Vec<f64>)]) -> Option<Plot> {
    let mut panel = Panel::new(
        "Autocorrelation (R[0] = 1)",
        Axis::linear("lag [s]"),
        Axis::linear("R / R[0]").with_range(-1.05, 1.05),
    );
    for (label, values) in series {
        panel = panel.with(Series::line(label.clone(), lag_s.to_vec(), values.clone()));
    }
    let svg = render(&[panel], PLOT_WIDTH, PANEL_HEIGHT + 40).ok()?;
    Some(Plot {
        file_name: format!("autocorr_{}.svg", index + 1),
        section: format!("recording:{index}:autocorr"),
        caption: "Autocorrelation of each channel, mean removed, normalized to 1 at lag 0".into(),
        svg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_extremes() {
        let mut x = vec![0.0; 100_000];
        x[12_345] = 7.0;
        x[99_999] = -3.0;
        let (t, y) = min_max_decimate(&x, 1000.0, 100);
        assert_eq!(y.len(), 200);
        assert!(y.contains(&7.0) && y.contains(&-3.0));
        assert!(t.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn plot_text_from_files_is_escaped_by_plotters() {
        let rec = Recording::new(
            10.0,
            vec![crate::Channel::new(
                "<script>alert(1)</script>",
                "\"><b>",
                (0..50).map(f64::from).collect(),
            )],
            crate::Source::default(),
        )
        .unwrap();
        let svg = time_history(0, &rec).unwrap().svg;
        assert!(
            !svg.contains("<script"),
            "plotters wrote the name unescaped"
        );
        assert!(!svg.contains("<b>"));
        assert!(svg.contains("&lt;script&gt;"));
    }
}
