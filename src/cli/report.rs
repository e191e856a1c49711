//! `modalkit report`: the whole pipeline on a test's recordings, written to a folder.
//!
//! Reads every input first (so a bad file stops the run before anything is written), runs
//! `modalkit::report::build`, then writes `report.html`, `report.json`, `report.md`, the plots
//! and the FRF tables into a temporary folder beside DIR and renames it to DIR at the end: a
//! run that fails part-way leaves nothing behind.

use std::path::{Path, PathBuf};

use anyhow::Context;

use modalkit::io;
use modalkit::prep::WindowKind;
use modalkit::report::{self, Input, InputFile, Settings};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, describe_input, open_input, print_json, print_text,
    with_io_hint, with_output_hint,
};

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

/// Is `inner` inside (or equal to) `outer`? Both canonicalized where they exist.
fn is_within(inner: &Path, outer: &Path) -> bool {
    match (inner.canonicalize(), outer.canonicalize()) {
        (Ok(i), Ok(o)) => i.starts_with(o),
        _ => false,
    }
}

/// Refuses an output folder that must not be written or replaced.
fn check_out_dir(dir: &Path, force: bool, inputs: &[PathBuf]) -> anyhow::Result<()> {
    let is_folder = std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir());
    if !is_folder {
        // Absent (its parent must exist), or refused: a file, link or device.
        return modalkit::output::check_report_target(dir, force).map_err(with_output_hint);
    }
    if let Some(input) = inputs.iter().find(|i| is_within(i, dir)) {
        return Err(anyhow::anyhow!(
            "refusing to write into '{}': it holds the input '{}'",
            dir.display(),
            input.display()
        ))
        .hint("choose another output folder with -o DIR");
    }
    if let Ok(cwd) = std::env::current_dir()
        && is_within(&cwd, dir)
    {
        return Err(anyhow::anyhow!(
            "refusing to replace '{}': it is (or holds) the working folder",
            dir.display()
        ))
        .hint("choose a new output folder with -o DIR");
    }
    modalkit::output::check_report_target(dir, force).map_err(with_output_hint)
}

/// Writes everything into a temporary folder beside `dir`, then puts it in place
/// (`modalkit::output::ReportDir`: a folder that appeared meanwhile is never replaced).
fn write_report(
    out: modalkit::output::ReportDir,
    force: bool,
    built: &report::Built,
) -> anyhow::Result<()> {
    let file = |name: &str, bytes: &[u8]| {
        out.write_with(name, |w| w.write_all(bytes))
            .map_err(with_output_hint)
    };
    let html = report::html::render(&built.report, &built.plots, &built.data_files);
    file("report.html", html.as_bytes())?;
    // The text of a long record's report is megabytes: streamed, never held whole.
    out.write_with("report.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &built.report).map_err(std::io::Error::from)?;
        w.write_all(b"\n")
    })
    .map_err(with_output_hint)?;
    file(
        "report.md",
        report::markdown::render(&built.report).as_bytes(),
    )?;
    for p in &built.plots {
        file(&p.file_name, p.svg.as_bytes())?;
    }
    for d in &built.data_files {
        file(&d.file_name, d.contents.as_bytes())?;
    }
    out.commit(force).map_err(with_output_hint)
}

/// Standard input copied to a private temporary file, removed on drop.
struct Spool {
    path: PathBuf,
}

impl Spool {
    fn from_stdin() -> anyhow::Result<Spool> {
        let path = std::env::temp_dir().join(format!(".modalkit-stdin-{}", std::process::id()));
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .with_context(|| {
                format!(
                    "cannot make a temporary copy of standard input at {}",
                    path.display()
                )
            })?;
        let spool = Spool { path };
        std::io::copy(&mut std::io::stdin().lock(), &mut file)
            .context("cannot copy standard input to a temporary file")?;
        Ok(spool)
    }
}

impl Drop for Spool {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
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
    check_out_dir(&args.dir, args.force, &files)?;
    // The temporary folder exists from the start: a signal or an error removes it, and the
    // next run beside it sweeps one left by a killed process.
    let out = modalkit::output::ReportDir::begin(&args.dir).map_err(with_output_hint)?;
    args.read.options()?;
    args.window
        .parse::<WindowKind>()
        .hint("use hann, hamming, blackman, blackmanharris, flattop, tukey:ALPHA or rect")?;
    let progress = ctx.progress_enabled();
    let settings = Settings {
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
    };
    let opts = args.read.options()?;
    // The report reads each file more than once (a first excerpt decides streaming): standard
    // input is copied to a temporary file of its own first, removed when the report is done.
    let spool = match files.iter().filter(|p| io::is_stdin(p)).count() {
        0 => None,
        1 => Some(Spool::from_stdin()?),
        _ => anyhow::bail!("`-` (standard input) is given more than once"),
    };
    let mut inputs = Vec::with_capacity(files.len());
    for named in &files {
        let path = match &spool {
            Some(spool) if io::is_stdin(named) => spool.path.as_path(),
            _ => named.as_path(),
        };
        if progress {
            eprintln!("modalkit report: reading {}", path.display());
        }
        let described = describe_input(path)?;
        // A first excerpt decides whether the record is read whole (a hammer test, a free
        // decay, or short) or streamed in bounded memory.
        let loaded = report::stream::load(path, &opts, &settings).map_err(with_io_hint)?;
        if progress {
            match (&loaded.stream, &loaded.whole_because) {
                (Some(_), _) => eprintln!(
                    "modalkit report: no force channel in the first {:.1} s: streaming the rest",
                    loaded.recording.duration_s()
                ),
                (None, Some(why)) => eprintln!("modalkit report: read whole: {why}"),
                (None, None) => {}
            }
        }
        // A record in memory still gets the readers' own summary pass: clipping at digital
        // full scale needs the file's encoding.
        let summary = match loaded.stream {
            None => {
                Some(io::summarize(open_input(path, &args.read)?.as_mut()).map_err(with_io_hint)?)
            }
            Some(_) => None,
        };
        inputs.push(Input {
            file: InputFile {
                path: named.display().to_string(),
                sha256: described.sha256,
            },
            recording: loaded.recording,
            read_warnings: loaded.read_warnings,
            summary,
            stream: loaded.stream,
        });
    }
    let mut on_step = |step: &str| {
        if progress {
            eprintln!("modalkit report: {step}");
        }
    };
    let built = match report::build(&inputs, &settings, &mut on_step) {
        Err(e @ report::ReportError::TooManyChannels { .. }) => {
            Err(anyhow::Error::from(e)).hint(format!(
                "run the single commands on the channels you need (e.g. `modalkit psd FILE --channel a,b`), or split the file into files of at most {} channels",
                report::MAX_REPORT_CHANNELS
            ))?
        }
        other => other.hint("see modalkit report --help for how channels are chosen")?,
    };
    write_report(out, args.force, &built)?;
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
        print_json(&serde_json::to_value(&built.report).context("cannot encode the report")?)?;
    } else {
        print_text(&format!("{}\n", summary_text(&built, &args.dir)))?;
        if let Some(text) = campaign {
            print_text(&format!("\nthe example campaign (data/campaign):\n{text}"))?;
        }
    }
    let quality_failed = built.report.recordings.iter().any(|r| {
        r.check
            .done()
            .and_then(|c| c.get("status"))
            .and_then(|s| s.as_str())
            .is_some_and(|s| s != "ok")
    });
    let section_failed = !failed_sections(&built.report).is_empty();
    Ok(if args.strict && (quality_failed || section_failed) {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}

/// Every section of the report that was tried and failed, with its reason (the summary lists
/// them and `--strict` exits 1 for them).
fn failed_sections(r: &report::Report) -> Vec<(String, String)> {
    let mut failed = Vec::new();
    let mut add = |what: String, section_status: &str, reason: Option<&str>| {
        if section_status == "failed" {
            failed.push((what, reason.unwrap_or("").to_string()));
        }
    };
    add("frf".into(), r.frf.status(), r.frf.reason());
    add("modes".into(), r.modes.status(), r.modes.reason());
    for rec in &r.recordings {
        for (name, sec) in [
            ("channels", &rec.channels),
            ("check", &rec.check),
            ("psd", &rec.psd),
            ("spectrogram", &rec.spectrogram),
            ("autocorr", &rec.autocorr),
            ("damping", &rec.damping),
        ] {
            add(
                format!("{name} of {}", rec.path),
                sec.status(),
                sec.reason(),
            );
        }
    }
    failed
}

/// The short human-readable summary on stdout.
fn summary_text(built: &report::Built, dir: &Path) -> String {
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
    for (what, reason) in failed_sections(r) {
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
