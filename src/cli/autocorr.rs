//! `modalkit autocorr`: autocorrelation by zero-padded FFT (no circular wrap).

use std::path::PathBuf;

use modalkit::commands::autocorr::{AutocorrRequest, run as run_autocorr};
use modalkit::spectral::Normalization;

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, one_of, print_json, print_summary, print_warnings,
    write_atomic,
};

/// Autocorrelation R[k] of each channel for lags 0..max lag, mean removed first (textbook eq
/// 4.96) unless --keep-mean. Same numbers as numpy.correlate(x, x, 'full') normalized.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channel: String,
    /// biased: 1/N (its transform is the periodogram); unbiased: 1/(N-|k|); coeff: R[0] = 1.
    #[arg(long, value_name = "KIND", default_value_t = Normalization::default(), value_parser = one_of::<Normalization>(&["biased", "unbiased", "coeff"]))]
    pub normalization: Normalization,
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
    let req = AutocorrRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        channel: args.channel.clone(),
        normalization: args.normalization,
        max_lag_s: args.max_lag,
        keep_mean: args.keep_mean,
        hash: args.json,
    };
    let out = run_autocorr(&req).map_err(command_error)?;
    let inputs = [args.file.clone()];
    if let Some(path) = &args.out {
        write_atomic(path, args.force, &inputs, out.to_csv().as_bytes())?;
    }
    if let Some(plot) = &args.plot {
        write_atomic(plot, args.force, &inputs, out.plot_svg()?.as_bytes())?;
    }
    if args.json {
        print_json(&out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(&args.file))?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
