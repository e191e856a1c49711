//! `modalkit info`: what is in a recording, computed in one streaming pass.

use std::path::PathBuf;

use modalkit::commands::info::{InfoRequest, run as run_info};
use modalkit::io::Summary;

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, cut_cell, print_json, print_text, print_warnings, table,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording to describe (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    /// Channels to show: names (case-insensitive) or 1-based numbers, comma-separated, or
    /// `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channel: String,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let req = InfoRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        channel: args.channel.clone(),
        hash: args.json,
    };
    let out = run_info(&req).map_err(command_error)?;
    if args.json {
        print_json(&out.to_json().map_err(command_error)?)?;
    } else {
        let mut text = if out.summary.samples > 0 || out.datasets.is_none() {
            summary(&args.file, &out.summary)
        } else {
            format!(
                "file         {}\nformat       uff (no time responses)\n",
                args.file.display()
            )
        };
        if let Some(ds) = &out.datasets {
            text.push_str(&datasets(ds));
        }
        print_text(&text)?;
        print_warnings(&out.summary.warnings);
    }
    Ok(Outcome::Done)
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

fn summary(path: &std::path::Path, s: &Summary) -> String {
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

fn datasets(datasets: &[modalkit::io::uff::Dataset]) -> String {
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
