//! `modalkit report`: the whole pipeline on a test's recordings, written to a folder.
//!
//! Builds a `commands::report` request from the arguments (the example data when no FILE is
//! given), runs it, has `commands::report::ReportFolder` write the folder, and prints the
//! summary or report.json.

use std::path::PathBuf;

use modalkit::commands::{
    self,
    report::{
        EXAMPLE_CAMPAIGN_DIR, ReportFolder, ReportInput, ReportRequest, example_campaign,
        example_recordings,
    },
};
use modalkit::report::Settings;

use super::common::{
    Ctx, Outcome, ReadArgs, command_error, flagify, print_json, print_summary, print_text,
};

/// Folder written when `-o` is not given.
pub const DEFAULT_DIR: &str = "modalkit-report";

#[derive(Debug, clap::Args)]
#[command(
    about = "The whole pipeline on a test's recordings, written as HTML, JSON and Markdown",
    long_about = "The whole pipeline on a test's recordings, written to a folder: report.html \
                  (one self-contained page), report.json (the same content as data), report.md \
                  (summary and tables), a .svg per plot and a .csv per FRF.\n\n\
                  It runs the checks, statistics, PSDs, a spectrogram and the autocorrelation on \
                  every recording; with a force channel (--input, or a channel with unit \
                  N/kN/lbf, a name like force/hammer, or hammer-like pulses) the FRF with its \
                  hit log and the modal parameters; with a single ringing channel a damping \
                  analysis. The report says what it chose and why.\n\n\
                  With no FILE it runs on the example data in data/ (hammer_*.csv and \
                  decay_*.csv) and writes the example campaign (data/campaign/test.toml) into \
                  DIR/campaign.\n\nExample: modalkit report data/hammer_3dof.csv -o my-test"
)]
pub struct Args {
    /// Recordings (CSV, WAV, UFF 58/58b or LVM); several files of one test, e.g. one per hit. Default: the
    /// example data in data/.
    #[arg(value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Output folder (refused if it exists and is not empty, unless --force).
    #[arg(short = 'o', long = "out-dir", value_name = "DIR", default_value = DEFAULT_DIR)]
    pub dir: PathBuf,
    /// The report's settings.
    #[command(flatten)]
    pub settings: Settings,
    /// Replace an existing output folder (only one that holds a previous report).
    #[arg(long)]
    pub force: bool,
    /// Exit with code 1 when a check finds a warning or an error.
    #[arg(long)]
    pub strict: bool,
    /// Also print report.json on stdout (and nothing else there).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub read: ReadArgs,
}

pub fn run(args: &Args, ctx: &Ctx) -> anyhow::Result<Outcome> {
    // A test description (TOML) is a campaign: `report TEST.toml` is `campaign TEST.toml`.
    if let [one] = args.files.as_slice()
        && one
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
    {
        return super::campaign::run_on(one, &args.dir, args.force, args.json, args.strict);
    }
    let files = if args.files.is_empty() {
        example_recordings().map_err(command_error)?
    } else {
        args.files.clone()
    };
    let folder = ReportFolder::prepare(&args.dir, args.force, &files).map_err(command_error)?;
    let progress = ctx.progress_enabled();
    let req = ReportRequest {
        inputs: files.iter().cloned().map(ReportInput::File).collect(),
        read: args.read.options()?,
        settings: args.settings.clone(),
    };
    let mut on_step = |step: &str| {
        if progress {
            eprintln!("modalkit report: {step}");
        }
    };
    let mut built = commands::report::run(&req, &mut on_step).map_err(command_error)?;
    // The texts that name settings show them as flags, in the folder and on stdout alike.
    built.report.rewrite_texts(&mut |t| flagify(t));
    folder.write(&built).map_err(command_error)?;
    // The example data also hold a campaign (data/campaign): written into DIR/campaign, so that
    // the README's one command shows mode shapes on a structure too.
    let campaign = match args.files.is_empty().then(|| example_campaign(&files)) {
        Some(Some(toml)) => Some(super::campaign::write_quietly(
            &toml,
            &args.dir.join(EXAMPLE_CAMPAIGN_DIR),
            false,
        )?),
        _ => None,
    };
    if args.json {
        print_json(built.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&format!("{}\n", built.summary(&args.dir)))?;
        if let Some(text) = campaign {
            print_text(&format!("\nthe example campaign (data/campaign):\n{text}"))?;
        }
    }
    Ok(if args.strict && built.quality_failed() {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}
