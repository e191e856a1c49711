//! `modalkit info`: what is in a recording, computed in one streaming pass.

use std::path::PathBuf;

use serde_json::json;

use modalkit::recording::select_channels;

use modalkit::io::{self, CLIP_MIN_RUN, Summary};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, json_document, open_input_hashed, print_json, print_warnings,
    with_io_hint,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording to describe (CSV or WAV).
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
    let datasets = uff_datasets(args)?;
    if let Some((file, false)) = &datasets {
        return geometry_only(args, file);
    }
    let (mut src, hashed) = open_input_hashed(&args.file, &args.read, args.json)?;
    let names: Vec<&str> = src
        .info()
        .channels
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let chosen = select_channels(names.iter().copied(), &args.channel)
        .map_err(|e| anyhow::anyhow!("{e} (in '{}')", args.file.display()))
        .hint("name channels as the file does (a unit suffix is ignored) or by number, from 1")?;
    let mut summary = io::summarize(src.as_mut()).map_err(with_io_hint)?;
    summary.channels = chosen
        .iter()
        .filter_map(|&i| summary.channels.get(i).cloned())
        .collect();
    if args.json {
        let input = hashed.finish()?;
        let settings = json!({
            "format": summary.format.name(),
            "fs": args.read.fs,
            "scale": args.read.scale,
            "names": args.read.names,
            "units": args.read.units,
            "channel": args.channel,
            "clip_min_run": CLIP_MIN_RUN,
        });
        let doc = json_document(
            "info",
            serde_json::to_value(&input)?,
            settings,
            &summary.warnings,
            with_datasets(summary.to_json(), &datasets),
        );
        print_json(&doc)?;
    } else {
        print_table(&args.file, &summary);
        if let Some((file, _)) = &datasets {
            print_datasets(file);
        }
        print_warnings(&summary.warnings);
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

fn print_table(path: &std::path::Path, s: &Summary) {
    println!("file         {}", path.display());
    println!(
        "format       {} ({})",
        s.format.name(),
        s.source.description
    );
    println!("sample rate  {} Hz", short(s.sample_rate_hz));
    println!("samples      {} per channel", s.samples);
    println!("duration     {} s", short(s.duration_s));
    for (k, v) in &s.metadata {
        println!("metadata     {k}: {v}");
    }
    let header = [
        "channel", "unit", "min", "max", "mean", "rms", "peak", "crest", "clipped",
    ];
    let rows: Vec<[String; 9]> = s
        .channels
        .iter()
        .map(|c| {
            [
                c.name.clone(),
                if c.unit.is_empty() {
                    "-".into()
                } else {
                    c.unit.clone()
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
    let mut widths = header.map(str::len);
    for r in &rows {
        for (w, cell) in widths.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let parts: Vec<String> = cells
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(i, (c, w))| {
                if i < 2 {
                    format!("{c:<w$}")
                } else {
                    format!("{c:>w$}")
                }
            })
            .collect();
        println!("{}", parts.join("  ").trim_end());
    };
    println!();
    line(&header.map(String::from));
    for r in &rows {
        line(r);
    }
}

/// A UFF input's datasets (and whether it holds time responses); `None` for other formats.
fn uff_datasets(args: &Args) -> anyhow::Result<Option<(io::uff::UffFile, bool)>> {
    let opts = args.read.options()?;
    let lower = args.file.display().to_string().to_ascii_lowercase();
    let is_uff = match opts.format {
        Some(f) => f == io::Format::Uff,
        None => [".uff", ".unv", ".uf"].iter().any(|e| lower.ends_with(e)),
    };
    if !is_uff {
        return Ok(None);
    }
    let bytes = std::fs::read(&args.file)
        .map_err(|source| io::IoError::Io {
            path: args.file.display().to_string(),
            source,
        })
        .map_err(with_io_hint)?;
    let file = io::uff::parse(&bytes, &args.file.display().to_string(), &opts.uff)
        .map_err(with_io_hint)?;
    let has_time = file
        .functions()
        .any(|(f, _)| f.function_type == 1 || f.function_type == 0);
    Ok(Some((file, has_time)))
}

fn with_datasets(
    mut result: serde_json::Value,
    datasets: &Option<(io::uff::UffFile, bool)>,
) -> serde_json::Value {
    if let (Some((file, _)), Some(obj)) = (datasets, result.as_object_mut()) {
        let list: Vec<serde_json::Value> = file.datasets.iter().map(|d| d.to_json()).collect();
        obj.insert("datasets".into(), serde_json::Value::Array(list));
    }
    result
}

fn print_datasets(file: &io::uff::UffFile) {
    println!();
    println!("dataset  line      type                name");
    for d in &file.datasets {
        println!(
            "{:<8} {:<9} {:<19} {}",
            d.type_name(),
            d.line,
            d.kind(),
            d.name()
        );
    }
}

/// `info` on a UFF file without time responses (geometry, FRFs, modes): its datasets.
fn geometry_only(args: &Args, file: &io::uff::UffFile) -> anyhow::Result<Outcome> {
    if args.json {
        let input = serde_json::to_value(super::common::describe_input(&args.file)?)?;
        let result = json!({
            "format": "uff",
            "sample_rate_hz": null,
            "samples": 0,
            "duration_s": null,
            "channels": [],
            "datasets": file.datasets.iter().map(|d| d.to_json()).collect::<Vec<_>>(),
        });
        let doc = json_document(
            "info",
            input,
            json!({"format": "uff", "channel": args.channel}),
            &file.warnings,
            result,
        );
        print_json(&doc)?;
    } else {
        println!("file         {}", args.file.display());
        println!("format       uff (no time responses: nothing to sample)");
        print_datasets(file);
        print_warnings(&file.warnings);
    }
    Ok(Outcome::Done)
}
