//! `modalkit autocorr`: autocorrelation by zero-padded FFT (no circular wrap).

use std::fmt::Write as _;
use std::path::PathBuf;

use serde_json::json;

use modalkit::spectral::{Correlation, CorrelationConfig, Normalization, autocorrelation};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, cut_cell, json_document, load, print_json, print_text,
    print_warnings, write_atomic,
};

/// Share of the record used as the default largest lag: long lags rest on few products.
pub const DEFAULT_MAX_LAG_FRACTION: f64 = 0.1;

/// Autocorrelation R[k] of each channel for lags 0..max lag, mean removed first (textbook eq
/// 4.96) unless --keep-mean. Same numbers as numpy.correlate(x, x, 'full') normalized.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV or WAV).
    pub file: PathBuf,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channel: String,
    /// biased: 1/N (its transform is the periodogram); unbiased: 1/(N-|k|); coeff: R[0] = 1.
    #[arg(long, value_name = "KIND", default_value = "biased", value_parser = ["biased", "unbiased", "coeff"])]
    pub normalization: String,
    /// Largest lag in seconds [default: 10% of the record length].
    #[arg(long, value_name = "S")]
    pub max_lag: Option<f64>,
    /// Do not remove the mean first.
    #[arg(long)]
    pub keep_mean: bool,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the autocorrelation as CSV (lag_s, then one column per channel).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a plot (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let normalization: Normalization = args.normalization.parse().map_err(anyhow::Error::msg)?;
    if let Some(s) = args.max_lag
        && !(s.is_finite() && s >= 0.0)
    {
        return Err(anyhow::anyhow!(
            "--max-lag must be a non-negative number of seconds, got {s}"
        ))
        .hint("e.g. --max-lag 0.5");
    }
    let (rec, mut warnings, hashed) = load(&args.file, &args.read, args.json)?;
    let selected = rec
        .select(&args.channel)
        .map_err(anyhow::Error::new)
        .map_err(|e| e.context(format!("--channel {}", args.channel)))?;
    let n = rec.len();
    let fs = rec.sample_rate_hz;
    let max_lag = match args.max_lag {
        Some(s) => (s * fs).round() as usize,
        None => ((n as f64 * DEFAULT_MAX_LAG_FRACTION) as usize).max(1),
    };
    if max_lag >= n {
        warnings.push(modalkit::Warning::new(
            "max-lag-reduced",
            format!(
                "the largest lag is N-1 = {} samples ({} s)",
                n.saturating_sub(1),
                n.saturating_sub(1) as f64 / fs
            ),
        ));
    }
    let cfg = CorrelationConfig {
        normalization,
        max_lag: Some(max_lag),
        keep_mean: args.keep_mean,
    };
    let mut results: Vec<(String, Correlation)> = Vec::new();
    for &i in &selected {
        let ch = &rec.channels[i];
        let r = autocorrelation(&ch.samples, fs, &cfg)
            .map_err(anyhow::Error::new)
            .map_err(|e| e.context(format!("channel '{}'", ch.name)))?;
        results.push((ch.name.clone(), r.with_units(&ch.unit, &ch.unit)));
    }
    let first = &results
        .first()
        .ok_or_else(|| anyhow::anyhow!("no channel selected"))?
        .1;
    let inputs = [args.file.clone()];
    if let Some(out) = &args.out {
        write_atomic(out, args.force, &inputs, csv_table(&results).as_bytes())?;
    }
    if let Some(plot) = &args.plot {
        use modalkit::plot::{Axis, Panel, Series, render};
        let mut panel = Panel::new(
            format!("autocorrelation ({normalization})"),
            Axis::linear("lag [s]"),
            Axis::linear(format!("R [{}]", first.unit)),
        );
        for (name, r) in &results {
            panel = panel.with(Series::line(
                name.clone(),
                r.lag_s.clone(),
                r.values.clone(),
            ));
        }
        write_atomic(
            plot,
            args.force,
            &inputs,
            render(&[panel], 1000, 450)?.as_bytes(),
        )?;
    }
    if args.json {
        let input = hashed.finish()?;
        let st = &first.settings;
        let settings = json!({
            "channel": args.channel,
            "normalization": st.normalization,
            "max_lag_s": st.max_lag_s,
            "max_lag": st.max_lag,
            "mean_removed": st.mean_removed,
            "nfft": st.nfft,
            "sample_rate_hz": st.sample_rate_hz,
            "method": "FFT, zero-padded to at least 2N-1 (no circular wrap)",
        });
        let channels: Vec<_> = results
            .iter()
            .map(|(name, r)| json!({"name": name, "unit": r.unit, "autocorrelation": r.values}))
            .collect();
        let mut body = json!({
            "lag_s": first.lag_s,
            "unit": first.unit,
            "samples": n,
            "channels": channels,
        });
        if results.len() == 1 {
            body["autocorrelation"] = json!(first.values);
        }
        let doc = json_document(
            "autocorr",
            serde_json::to_value(&input)?,
            settings,
            &warnings,
            body,
        );
        print_json(&doc)?;
    } else {
        let mut o = String::new();
        let st = &first.settings;
        outln!(o, "file           {}", args.file.display());
        outln!(o, "record         {n} samples at {fs} Hz");
        outln!(
            o,
            "settings       normalization {}, max lag {} s ({} samples), mean {}",
            st.normalization,
            st.max_lag_s,
            st.max_lag,
            if st.mean_removed { "removed" } else { "kept" }
        );
        outln!(o, "channel        R[0]            first zero crossing [s]");
        for (name, r) in &results {
            let zero = r
                .values
                .windows(2)
                .position(|w| w[0] > 0.0 && w[1] <= 0.0)
                .map_or("-".to_string(), |k| format!("{}", r.lag_s[k + 1]));
            outln!(
                o,
                "{:<14} {:<15} {zero}",
                cut_cell(name),
                format!("{:.6e} {}", r.values[0], r.unit)
            );
        }
        print_text(&o)?;
        print_warnings(&warnings);
    }
    Ok(Outcome::Done)
}

fn csv_table(results: &[(String, Correlation)]) -> String {
    let mut out = String::new();
    if let Some((_, first)) = results.first() {
        let st = &first.settings;
        let _ = writeln!(
            out,
            "# modalkit autocorr: normalization={} max_lag_s={} mean_removed={}",
            st.normalization, st.max_lag_s, st.mean_removed
        );
        out.push_str("lag_s");
        for (name, r) in results {
            let _ = write!(out, ",{name}[{}]", r.unit);
        }
        out.push('\n');
        for (k, lag) in first.lag_s.iter().enumerate() {
            let _ = write!(out, "{lag}");
            for (_, r) in results {
                let _ = write!(out, ",{}", r.values[k]);
            }
            out.push('\n');
        }
    }
    out
}
