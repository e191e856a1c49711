//! `modalkit info`: what is in a recording, computed in one streaming pass.

use std::path::PathBuf;

use modalkit::commands::info::{InfoRequest, run as run_info};

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, print_json, print_summary, print_warnings,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording to describe (CSV, WAV, UFF 58/58b or LVM).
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
    let req = InfoRequest {
        path: args.file.clone(),
        read: args.read.options()?,
        channel: args.channel.clone(),
        hash: args.json,
    };
    let out = run_info(&req).map_err(command_error)?;
    if args.json {
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(&args.file))?;
        print_warnings(&out.summary.warnings);
    }
    Ok(Outcome::Done)
}
