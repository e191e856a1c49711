//! `modalkit campaign TEST.toml -o DIR` (and `modalkit report TEST.toml`): translates the
//! arguments into a `commands::campaign` request, renders the page and writes the folder.

use std::path::{Path, PathBuf};

use modalkit::commands::campaign::{CampaignOutput, CampaignRequest, run as run_campaign};

use super::common::{
    Ctx, Outcome, command_error, flagify, flagify_warnings, print_json, print_summary,
};

/// Folder written when `-o` is not given.
pub const DEFAULT_DIR: &str = "modalkit-campaign";

#[derive(Debug, clap::Args)]
#[command(
    about = "A modal test over many points: FRF matrix, checks, modes and shapes on the structure",
    long_about = "A modal test over many points, from its test description (TOML: geometry, \
                  sensors, which channel of which file is which node and direction; see \
                  docs/campaign.md) to the FRF matrix, the checks across the campaign (driving \
                  point, reciprocity, coherence, rejected hits, DOFs measured twice) and the \
                  modes of the structure (LSCF over all FRFs, peak picking as fallback).\n\n\
                  DIR gets report.html (animated shapes on the structure, AutoMAC, checks), \
                  report.json, report.md, one modeNN_shape.svg per mode, frf.uff (UFF 58 FRF \
                  matrix) and modes.uff (UFF 15/82 geometry and 55 shapes).\n\n\
                  Example: modalkit campaign data/campaign/test.toml -o my-test"
)]
pub struct Args {
    /// The test description (TOML).
    #[arg(value_name = "TEST.toml")]
    pub description: PathBuf,
    /// Output folder (refused if it exists and is not empty, unless --force).
    #[arg(short = 'o', long = "out-dir", value_name = "DIR", default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    /// Replace an existing output folder (only one that holds a previous report).
    #[arg(long)]
    pub force: bool,
    /// Exit with code 1 when a check finds a warning or an error.
    #[arg(long)]
    pub strict: bool,
    /// Also print report.json on stdout (and nothing else there).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    run_on(
        &args.description,
        &args.dir,
        args.force,
        args.json,
        args.strict,
    )
}

/// Runs the campaign and writes its folder, printing nothing: `modalkit report` with no FILE
/// writes the example campaign (data/campaign) this way beside the example report. Returns the
/// one-line summary.
pub fn write_quietly(description: &Path, dir: &Path, force: bool) -> anyhow::Result<String> {
    let out = run_and_write(description, dir, force)?;
    Ok(flagify(&out.summary(dir)))
}

fn run_and_write(description: &Path, dir: &Path, force: bool) -> anyhow::Result<CampaignOutput> {
    modalkit::output::check_report_target(dir, force).map_err(command_error)?;
    let mut out = run_campaign(&CampaignRequest {
        description: description.to_path_buf(),
        hash: true,
    })
    .map_err(command_error)?;
    // The settings the texts name, as flags, in the folder and on stdout alike.
    flagify_warnings(&mut out.warnings);
    for c in &mut out.campaign.checks {
        c.message = flagify(&c.message);
    }
    for log in &mut out.campaign.matrix.logs {
        flagify_warnings(&mut log.warnings);
    }
    out.write_folder(dir, force).map_err(command_error)?;
    Ok(out)
}

/// The whole command, shared with `modalkit report TEST.toml`.
pub fn run_on(
    description: &Path,
    dir: &Path,
    force: bool,
    json: bool,
    strict: bool,
) -> anyhow::Result<Outcome> {
    let out = run_and_write(description, dir, force)?;
    if json {
        print_json(out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(dir))?;
    }
    Ok(if strict && out.quality_failed() {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}
