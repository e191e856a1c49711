//! `modalkit psd`: Welch power spectral density of one or more channels, read in one
//! streaming pass (optionally with every cross spectrum and coherence).

use std::path::PathBuf;

use modalkit::commands::psd::{PsdRequest, run as run_psd};

use super::common::{
    Ctx, Outcome, ReadArgs, check_output, command_error, flagify_warnings, print_json_with,
    print_summary, print_warnings, write_atomic,
};
use super::spectral_args::SpectralArgs;

/// Welch PSD, scipy.signal.welch conventions: one-sided, per Hz (density) or per line
/// (spectrum), periodic window, the FIRST channel conjugated in cross spectra.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channel: String,
    #[command(flatten)]
    pub spectral: SpectralArgs,
    /// Also compute the cross spectrum and coherence of every channel pair (same pass).
    #[arg(long)]
    pub cross: bool,
    /// Precision of the segment FFTs: f32, f64, or auto (f32 for float32 and 8/16/24-bit WAV
    /// input, which hold at most 24 significant bits; f64 otherwise). Sums are always f64.
    #[arg(long, value_name = "P", default_value_t = modalkit::spectral::Precision::default())]
    pub precision: modalkit::spectral::Precision,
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
        channel: args.channel.clone(),
        welch: args.spectral.request(),
        cross: args.cross,
        // The input's sha256 (for --json) is taken from the same read as the samples.
        hash: args.json,
        precision: args.precision,
    };
    let mut out = run_psd(&req).map_err(command_error)?;
    flagify_warnings(&mut out.warnings);
    let inputs = [args.file.clone()];
    if let Some(path) = &args.out {
        let bytes = if super::common::is_uff_path(path) {
            out.to_uff().map_err(command_error)?
        } else {
            out.to_csv().into_bytes()
        };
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
