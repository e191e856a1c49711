//! `modalkit check`: sampling, aliasing and signal-quality checks of a recording.

use std::path::PathBuf;

use modalkit::commands::check::{CheckParams, CheckRequest, run as run_check};
use modalkit::sampling::thresholds;

use super::common::{Ctx, Outcome, ReadArgs, command_error, print_json, print_summary};

/// The thresholds, for `--help`.
fn thresholds_help() -> String {
    use thresholds::*;
    format!(
        "Checks and their thresholds (named constants in modalkit::sampling::thresholds):\n  \
         fs-too-low             --max-freq >= fs/2: error; > {fsw} fs: warning (anti-alias filter roll-off)\n  \
         few-samples-per-cycle  fs / --max-freq < {spc}: warning with --time-domain, else info\n  \
         non-uniform-sampling   the reader found jitter or gaps in the time column\n  \
         dead-channel           span below {dead:e} of the level (or {dsr:e} of --sensor-range): error\n  \
         clipping               at an extreme far from the median: runs of {run}+ samples stuck\n                         \
         there, or {cms}+ samples exactly there outnumbering those just inside;\n                         \
         or samples at {src}% of --sensor-range\n  \
         dc-offset              |median| > {dc} x standard deviation\n  \
         trend                  drift over the record > {tr} x standard deviation of the rest\n  \
         energy-near-nyquist    > {tbs}% of the power above {tbf} fs/2; or the level above {ebf} fs/2 is\n                         \
         no lower than at {rb0}-{rb1} fs/2 and within {nfd} dB of the peak; or a narrow\n                         \
         line above {tbf} fs/2 with >= {nls}% of the power\n  \
         mains-hum              narrow lines (>= {lp} x the local median, <= {lw} bins wide) at\n                         \
         50/60 Hz and harmonics up to {mh} Hz (needs a line spacing <= {mdf} Hz) that\n                         \
         are steady: power over short windows fluctuating <= {mfl} x what noise explains\n                         \
         (a mode struck by hammer hits rings and decays: not hum)\n\n\
         Status: error if any finding is an error, warning if any is a warning, else ok. With\n\
         --strict a warning or error exits with code 1.\n\n\
         Examples:\n  modalkit check rec.csv\n  modalkit check rec.wav --max-freq 500 --strict\n  \
         modalkit check decay.csv --channel acc1 --max-freq 40 --time-domain --json",
        fsw = FS_WARN_FRACTION,
        spc = SAMPLES_PER_CYCLE_MIN,
        dead = DEAD_RELATIVE_SPAN,
        dsr = DEAD_SPAN_OF_RANGE,
        run = CLIP_MIN_RUN,
        cms = CLIP_MIN_SAMPLES,
        mdf = MAINS_MAX_DF_HZ,
        src = 100.0 * SENSOR_RANGE_CLIP_FRACTION,
        dc = DC_OFFSET_RATIO,
        tr = TREND_RATIO,
        tbs = 100.0 * TOP_BAND_SHARE_MAX,
        tbf = TOP_BAND_FRACTION,
        ebf = EDGE_BAND_FRACTION,
        rb0 = REFERENCE_BAND.0,
        rb1 = REFERENCE_BAND.1,
        nfd = NOT_FALLING_WITHIN_DB,
        nls = 100.0 * NYQUIST_LINE_MIN_SHARE,
        lp = LINE_PROMINENCE,
        lw = LINE_MAX_WIDTH_BINS,
        mh = MAINS_MAX_HZ,
        mfl = MAINS_MAX_FLUCTUATION,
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
        print_json(&out.to_json().map_err(command_error)?)?;
    } else {
        print_summary(&out.summary(&args.file))?;
        super::common::print_warnings(&out.unshown_reader_warnings());
    }
    if out.quality_failed() {
        return Ok(Outcome::QualityFailed);
    }
    Ok(Outcome::Done)
}
