//! `modalkit report`: the whole pipeline on a test's recordings, written to a folder.
//!
//! Builds a `commands::report` request from the arguments (the example data when no FILE is
//! given), runs it, has `commands::report::ReportFolder` write the folder, and prints the
//! summary or report.json.

use std::path::{Path, PathBuf};

use modalkit::commands::{
    self,
    report::{ReportFolder, ReportInput, ReportOutput, ReportRequest},
};
use modalkit::report::Settings;

use super::common::{Ctx, HintExt, Outcome, ReadArgs, command_error, print_json, print_text};

/// Folder written when `-o` is not given.
pub const DEFAULT_DIR: &str = "modalkit-report";

/// Where the example data lives, relative to the working folder or to the source tree.
pub const EXAMPLE_DATA_DIR: &str = "data";

/// File name prefixes of the example recordings in `data/` (see data/README.md).
pub const EXAMPLE_PREFIXES: [&str; 2] = ["hammer_", "decay_"];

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
    /// Force (input) channel for the FRF step: name or 1-based number. Default: recognized by
    /// unit, name or shape.
    #[arg(long, value_name = "C")]
    pub input: Option<String>,
    /// Response channels for the FRF step, comma-separated. Default: all other channels.
    #[arg(long, value_name = "C,...", value_delimiter = ',')]
    pub output: Option<Vec<String>>,
    /// Replace an existing output folder (only one that holds a previous report).
    #[arg(long)]
    pub force: bool,
    /// Exit with code 1 when a check finds a warning or an error.
    #[arg(long)]
    pub strict: bool,
    /// Also print report.json on stdout (and nothing else there).
    #[arg(long)]
    pub json: bool,
    /// Welch segment length in samples for the PSDs [default: chosen from the record length].
    #[arg(long, value_name = "N")]
    pub nperseg: Option<usize>,
    /// Welch overlap in samples [default: nperseg/2].
    #[arg(long, value_name = "N")]
    pub noverlap: Option<usize>,
    /// FFT length [default: nperseg].
    #[arg(long, value_name = "N")]
    pub nfft: Option<usize>,
    /// Window for PSDs and the spectrogram: hann, hamming, blackman, blackmanharris, flattop,
    /// tukey:ALPHA, rect.
    #[arg(long, value_name = "NAME", default_value = "hann")]
    pub window: String,
    /// Maximum autocorrelation lag in seconds [default: chosen from the record].
    #[arg(allow_negative_numbers = true, long = "max-lag", value_name = "S")]
    pub max_lag_s: Option<f64>,
    /// Band-pass LO:HI (Hz) around one mode before the damping analysis.
    #[arg(long, value_name = "LO:HI", value_parser = parse_band)]
    pub band: Option<(f64, f64)>,
    /// Lowest frequency for peak picking, Hz.
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
    pub fmin: Option<f64>,
    /// Highest frequency for peak picking, Hz.
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
    pub fmax: Option<f64>,
    /// Maximum number of modes to report.
    #[arg(long = "max-modes", value_name = "N")]
    pub max_modes: Option<usize>,
    #[command(flatten)]
    pub read: ReadArgs,
}

fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let (lo, hi): (f64, f64) = super::common::parse_range(s)?;
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
        return Err(format!("the band needs 0 <= LO < HI, got {lo}:{hi}"));
    }
    Ok((lo, hi))
}

/// The example recordings: `data/hammer_*.csv` and `data/decay_*.csv`, looked for in the
/// working folder, then in the source tree modalkit was built from.
fn example_files() -> anyhow::Result<Vec<PathBuf>> {
    let candidates = [
        PathBuf::from(EXAMPLE_DATA_DIR),
        Path::new(env!("CARGO_MANIFEST_DIR")).join(EXAMPLE_DATA_DIR),
    ];
    for dir in &candidates {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                name.ends_with(".csv") && EXAMPLE_PREFIXES.iter().any(|pre| name.starts_with(pre))
            })
            .collect();
        if !files.is_empty() {
            // Hammer test first, then the decay (the order of EXAMPLE_PREFIXES).
            files.sort_by_key(|p| {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().to_string())
                    .unwrap_or_default();
                (
                    EXAMPLE_PREFIXES
                        .iter()
                        .position(|pre| name.starts_with(pre)),
                    name,
                )
            });
            return Ok(files);
        }
    }
    Err(anyhow::anyhow!(
        "no FILE given and no example data found in ./data"
    ))
    .hint("give the recordings to report on, e.g. modalkit report test.csv -o my-report")
}

/// Subfolder of the report folder the example campaign is written to.
pub const EXAMPLE_CAMPAIGN_DIR: &str = "campaign";

/// `campaign/test.toml` beside the example recordings, when it is there.
fn example_campaign(example_files: &[PathBuf]) -> Option<PathBuf> {
    let toml = example_files
        .first()?
        .parent()?
        .join(EXAMPLE_CAMPAIGN_DIR)
        .join("test.toml");
    toml.is_file().then_some(toml)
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
        example_files()?
    } else {
        args.files.clone()
    };
    let folder = ReportFolder::prepare(&args.dir, args.force, &files).map_err(command_error)?;
    let progress = ctx.progress_enabled();
    let req = ReportRequest {
        inputs: files.iter().cloned().map(ReportInput::File).collect(),
        read: args.read.options()?,
        settings: Settings {
            input: args.input.clone(),
            output: args.output.clone(),
            nperseg: args.nperseg,
            noverlap: args.noverlap,
            nfft: args.nfft,
            window: args.window.clone(),
            max_lag_s: args.max_lag_s,
            damping_band_hz: args.band,
            fmin_hz: args.fmin,
            fmax_hz: args.fmax,
            max_modes: args.max_modes,
        },
    };
    let mut on_step = |step: &str| {
        if progress {
            eprintln!("modalkit report: {step}");
        }
    };
    let built = commands::report::run(&req, &mut on_step).map_err(command_error)?;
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
        print_json(&built.to_json().map_err(command_error)?)?;
    } else {
        print_text(&format!("{}\n", summary_text(&built, &args.dir)))?;
        if let Some(text) = campaign {
            print_text(&format!("\nthe example campaign (data/campaign):\n{text}"))?;
        }
    }
    let failed = built.checks_failed() || !built.failed_sections().is_empty();
    Ok(if args.strict && failed {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}

/// The short human-readable summary on stdout.
fn summary_text(built: &ReportOutput, dir: &Path) -> String {
    let r = &built.report;
    let mut lines = vec![format!(
        "wrote {}: report.html, report.json, report.md, {} plots, {} tables",
        dir.display(),
        built.plots.len(),
        built.data_files.len()
    )];
    for d in &r.plan {
        lines.push(format!(
            "  {:<8} {:<3} {}",
            d.step,
            if d.run { "yes" } else { "no" },
            d.reason
        ));
    }
    if let Some(modes) = r
        .modes
        .done()
        .and_then(|m| m.get("modes"))
        .and_then(|m| m.as_array())
    {
        lines.push(format!(
            "  {:>14} {:>10} {:<11} {:>17} {:>15}",
            "f_n [Hz]", "zeta", "zeta from", "zeta (half-power)", "zeta (SDOF fit)"
        ));
        for m in modes {
            let f = m
                .get("frequency_hz")
                .and_then(|v| v.as_f64())
                .unwrap_or(f64::NAN);
            let num = |k: &str| m.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            let from = m
                .get("zeta_summary_method")
                .and_then(|v| v.as_str())
                .unwrap_or("-");
            lines.push(format!(
                "  {f:>14.3} {:>10.5} {from:<11} {:>17.5} {:>15.5}",
                num("zeta_summary"),
                num("zeta_half_power"),
                num("zeta_fit")
            ));
        }
    }
    for rec in &r.recordings {
        if let Some(d) = rec.damping.done() {
            let f = d
                .get("natural_frequency_hz")
                .and_then(|v| v.as_f64())
                .unwrap_or(f64::NAN);
            let z = d.get("zeta").and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            lines.push(format!(
                "  damping of {}: f_n {f:.3} Hz, zeta {z:.5}",
                rec.path
            ));
        }
    }
    for (what, reason) in built.failed_sections() {
        lines.push(format!("  FAILED   {what}: {reason}"));
    }
    let n_warn = r.warnings.len();
    if n_warn > 0 {
        lines.push(format!("  {n_warn} warnings (see the report)"));
    }
    lines.join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_parse_and_bad_ones_explain() {
        assert_eq!(parse_band("10:30").unwrap(), (10.0, 30.0));
        assert!(parse_band("30:10").unwrap_err().contains("LO < HI"));
        assert!(parse_band("x").unwrap_err().contains("LO:HI"));
    }
}
