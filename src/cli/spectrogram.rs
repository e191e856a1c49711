//! `modalkit spectrogram`: short-time power spectra of one channel (scipy.signal.spectrogram,
//! mode psd), read in one streaming pass.

use std::path::PathBuf;

use modalkit::commands::spectrogram::DEFAULT_RANGE_DB;
use modalkit::commands::spectrogram::{
    SpectrogramParams, SpectrogramRequest, run as run_spectrogram,
};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, flagify_warnings, print_json_with, print_summary,
    print_warnings, write_atomic,
};

/// Short-time spectra: one Welch periodogram per segment, no averaging; times are segment
/// centres (nperseg/2 + k (nperseg - noverlap)) / fs. The same flags as `psd` (defaults: Hann,
/// 50% overlap; pass --window tukey:0.25 --noverlap N/8 for scipy's own defaults).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    #[command(flatten)]
    pub params: SpectrogramParams,
    /// Dynamic range of the plot's colour scale in dB below the largest cell.
    #[arg(long, value_name = "DB", default_value_t = DEFAULT_RANGE_DB)]
    pub range_db: f64,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the power as CSV: one row per time, one column per frequency.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a heat map (SVG: time, frequency, power in dB with a scale bar).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let req = SpectrogramRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        params: args.params.clone(),
        hash: args.json,
    };
    let mut out = run_spectrogram(&req).map_err(command_error)?;
    flagify_warnings(&mut out.warnings);
    let inputs = [args.file.clone()];
    if let Some(path) = &args.out {
        write_atomic(path, args.force, &inputs, out.to_csv().as_bytes())?;
    }
    if let Some(plot) = &args.plot {
        let svg = out.plot_svg(args.range_db)?;
        write_atomic(plot, args.force, &inputs, svg.as_bytes())?;
    }
    if args.json {
        print_json_with(|w| out.write_json(w))?;
    } else {
        print_summary(&out.summary(&args.file))?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
