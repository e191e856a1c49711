//! Frequency response functions from hammer (impact) and shaker (random) tests.
//! `modalkit frf`: flags -> [`FrfRequest`], then the summary, the JSON document and files.

use std::path::PathBuf;

use modalkit::commands::frf::{FrfParams, FrfRequest, HITS_AUTO, run as run_frf};

use super::common::{
    Ctx, Outcome, ReadArgs, check_output, command_error, flagify_warnings, print_json_with,
    print_summary, print_warnings, write_atomic,
};

/// H1 (and H2) FRFs with coherence: G_fx = <conj(F) X> (scipy.signal.csd(f, x)),
/// H1 = G_fx / G_ff, H2 = G_xx / conj(G_fx), averaged over hammer hits or Welch segments.
///
/// Impact (the default): hits are found on the force channel (trigger at --trigger noise
/// sigmas above the baseline), one frame per hit; with several files each file is one hit.
/// Every hit is checked (double-hit, overload, weak-hit, outlier, response-not-decayed) and
/// logged with the reason it was accepted or rejected. Random (shaker): give --nperseg or
/// --excitation random; the record is averaged over Welch segments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording(s): one continuous record with several hits, several files of one hit each,
    /// or one shaker record.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// The channels, the estimator, the windows, the hit and segment settings.
    #[command(flatten)]
    pub params: FrfParams,
    /// How hits are found: auto (trigger on the force channel; one hit per file when several
    /// files are given).
    // The only way so far (`commands::frf::HITS_AUTO`, the settings' `hits`): a flag for
    // scripts that spell it out, not a setting.
    #[arg(long, default_value = HITS_AUTO, value_parser = [HITS_AUTO])]
    pub hits: String,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the FRFs as CSV (readable by `modalkit modes`).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a plot (SVG): |H| (log), phase, and coherence beneath.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// Exit with code 1 when a hit was rejected or a response had not decayed.
    #[arg(long)]
    pub strict: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    for out in args.out.iter().chain(&args.plot) {
        check_output(out, args.force, &args.files)?;
    }
    let req = FrfRequest {
        paths: args.files.clone(),
        read: args.read.options()?,
        params: args.params.clone(),
        // For --json the sha256 of each input is taken in the same read as its samples.
        hash: args.json,
    };
    let mut out = run_frf(&req).map_err(command_error)?;
    flagify_warnings(&mut out.warnings);
    if let Some(path) = &args.out {
        let bytes = out.file_bytes(path).map_err(command_error)?;
        write_atomic(path, args.force, &args.files, &bytes)?;
    }
    if let Some(plot) = &args.plot {
        let svg = out.plot_svg()?;
        write_atomic(plot, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        print_json_with(|w| out.write_json(w))?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(if args.strict && out.quality_failed() {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}
