//! `modalkit psd`: Welch power spectral density of one or more channels, read in one
//! streaming pass (optionally with every cross spectrum and coherence).

use std::path::PathBuf;

use modalkit::commands::psd::{PsdParams, PsdRequest, run as run_psd};

use super::common::{
    Ctx, Outcome, ReadArgs, check_output, command_error, flagify_warnings, print_json_with,
    print_summary, print_warnings, write_atomic,
};

/// Welch PSD, scipy.signal.welch conventions: one-sided, per Hz (density) or per line
/// (spectrum), periodic window, the FIRST channel conjugated in cross spectra.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    #[command(flatten)]
    pub params: PsdParams,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary table.
    #[arg(long)]
    pub json: bool,
    /// Write the spectra as CSV (frequency_hz, then one column per channel).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a plot (SVG, log PSD axis).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    for out in args.out.iter().chain(&args.plot) {
        check_output(out, args.force, std::slice::from_ref(&args.file))?;
    }
    let req = PsdRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        params: args.params.clone(),
        // The input's sha256 (for --json) is taken from the same read as the samples.
        hash: args.json,
    };
    let mut out = run_psd(&req).map_err(command_error)?;
    flagify_warnings(&mut out.warnings);
    let inputs = [args.file.clone()];
    if let Some(path) = &args.out {
        let bytes = out.file_bytes(path).map_err(command_error)?;
        write_atomic(path, args.force, &inputs, &bytes)?;
    }
    if let Some(plot) = &args.plot {
        let svg = out.plot_svg()?;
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
