//! `info`: the file, its sample rate and length, and a table of per-channel statistics (UFF:
//! also the datasets).

use std::path::Path;

use super::{cut_cell, table};
use crate::commands::info::InfoOutput;
use crate::io::Summary;
use crate::io::uff::Dataset;

impl InfoOutput {
    /// The text `modalkit info` prints: the recording's description and a table of
    /// per-channel statistics (or, for a UFF file without time responses, its datasets).
    /// `file` is the path as the user gave it.
    ///
    /// ```
    /// use modalkit::commands::info::{InfoRequest, run};
    /// let out = run(&InfoRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     channel: "all".into(),
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary("data/decay_sdof.csv".as_ref());
    /// assert!(text.starts_with("file         data/decay_sdof.csv\n"));
    /// assert!(text.contains("sample rate  1000 Hz"));
    /// ```
    pub fn summary(&self, file: &Path) -> String {
        let mut text = if self.summary.samples > 0 || self.datasets.is_none() {
            recording(file, &self.summary)
        } else {
            format!(
                "file         {}\nformat       uff (no time responses)\n",
                file.display()
            )
        };
        if let Some(ds) = &self.datasets {
            text.push_str(&datasets(ds));
        }
        text
    }
}

/// A number with about 6 significant digits, without trailing zeros.
fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exp = x.abs().log10().floor() as i32;
    if (-4..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.5e}")
    }
}

fn recording(path: &Path, s: &Summary) -> String {
    let mut o = String::new();
    outln!(o, "file         {}", path.display());
    outln!(
        o,
        "format       {} ({})",
        s.format.name(),
        s.source.description
    );
    outln!(o, "sample rate  {} Hz", short(s.sample_rate_hz));
    outln!(o, "samples      {} per channel", s.samples);
    outln!(o, "duration     {} s", short(s.duration_s));
    for (k, v) in &s.metadata {
        outln!(o, "metadata     {k}: {v}");
    }
    let header = [
        "channel", "unit", "min", "max", "mean", "rms", "peak", "crest", "clipped",
    ];
    let rows: Vec<[String; 9]> = s
        .channels
        .iter()
        .map(|c| {
            [
                cut_cell(&c.name),
                if c.unit.is_empty() {
                    "-".into()
                } else {
                    cut_cell(&c.unit)
                },
                short(c.min),
                short(c.max),
                short(c.mean),
                short(c.rms),
                short(c.peak),
                c.crest_factor.map_or("-".into(), short),
                c.clipped_samples.to_string(),
            ]
        })
        .collect();
    outln!(o);
    o.push_str(&table(&header, &rows, 2));
    o
}

fn datasets(datasets: &[Dataset]) -> String {
    let mut o = String::from("\ndataset  line      type                name\n");
    for d in datasets {
        outln!(
            o,
            "{:<8} {:<9} {:<19} {}",
            d.type_name(),
            d.line,
            d.kind(),
            d.name()
        );
    }
    o
}
