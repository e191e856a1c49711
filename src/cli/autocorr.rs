//! `modalkit autocorr`: autocorrelation by zero-padded FFT (no circular wrap).

use std::path::PathBuf;

use modalkit::commands::autocorr::{AutocorrParams, AutocorrRequest, run as run_autocorr};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, print_json, print_summary, print_warnings, write_atomic,
};

/// Autocorrelation R[k] of each channel for lags 0..max lag, mean removed first (textbook eq
/// 4.96) unless --keep-mean. Same numbers as numpy.correlate(x, x, 'full') normalized.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    #[command(flatten)]
    pub params: AutocorrParams,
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
        params: args.params.clone(),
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
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(&args.file))?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
