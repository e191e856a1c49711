//! `modalkit check`: sampling, aliasing and signal-quality checks of a recording.

use std::path::PathBuf;

use modalkit::commands::check::{CheckParams, CheckRequest, run as run_check};

use super::common::{Ctx, Outcome, ReadArgs, command_error, print_json, print_summary};

/// The thresholds (the library's table) and how the status is set, for `--help`.
fn thresholds_help() -> String {
    format!(
        "{}\n\n\
         Status: error if any finding is an error, warning if any is a warning, else ok. With\n\
         --strict a warning or error exits with code 1.\n\n\
         Examples:\n  modalkit check rec.csv\n  modalkit check rec.wav --max-freq 500 --strict\n  \
         modalkit check decay.csv --channel acc1 --max-freq 40 --time-domain --json",
        modalkit::text::check_thresholds()
    )
}

/// Sampling, aliasing and signal-quality checks: for each channel, findings with a code,
/// severity, message and what to do about it.
#[derive(Debug, clap::Args)]
#[command(after_long_help = thresholds_help())]
pub struct Args {
    /// Recording to check (CSV, WAV, UFF 58/58b or LVM).
    pub file: PathBuf,
    #[command(flatten)]
    pub read: ReadArgs,
    #[command(flatten)]
    pub params: CheckParams,
    /// Exit with code 1 when the status is warning or error.
    #[arg(long)]
    pub strict: bool,
    /// Print one JSON document on stdout instead of the text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let req = CheckRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        params: CheckParams {
            strict: args.strict,
            ..args.params.clone()
        },
        hash: args.json,
    };
    // One streaming pass: memory does not grow with the record.
    let out = run_check(&req).map_err(command_error)?;
    if args.json {
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(&args.file))?;
        super::common::print_warnings(&out.unshown_reader_warnings());
    }
    if out.quality_failed() {
        return Ok(Outcome::QualityFailed);
    }
    Ok(Outcome::Done)
}
