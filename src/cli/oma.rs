//! `modalkit oma`: output-only modal analysis (FDD, EFDD, SSI-cov).

use std::path::PathBuf;

use modalkit::commands::oma::{OmaAnalysis, OmaRequest, run as run_oma};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, print_json, print_summary, print_warnings, write_atomic,
};

/// Operational modal analysis: modes from response-only records (ambient or operating
/// vibration, no force channel).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV, WAV, ...): the response channels.
    pub file: Vec<PathBuf>,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channels: String,
    /// Method and settings.
    #[command(flatten)]
    pub analysis: OmaAnalysis,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary table.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (SVG): the singular values with the modes (fdd, efdd) or the
    /// stabilization diagram over s1 (ssi).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let file = match args.file.as_slice() {
        [one] => one.clone(),
        [] => anyhow::bail!("no recording given\nhint: modalkit oma FILE"),
        _ => anyhow::bail!(
            "oma analyses one recording at a time ({} given)\nhint: put the channels of one \
             test into one file (modalkit convert), or run oma once per file",
            args.file.len()
        ),
    };
    let req = OmaRequest {
        path: file.clone(),
        read: args.read.options()?,
        channels: args.channels.clone(),
        hash: args.json,
        analysis: args.analysis.clone(),
    };
    let out = run_oma(&req).map_err(command_error)?;
    if let Some(plot) = &args.plot {
        let svg = out.plot_svg()?;
        write_atomic(
            plot,
            args.force,
            std::slice::from_ref(&file),
            svg.as_bytes(),
        )?;
    }
    if args.json {
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(Outcome::Done)
}
