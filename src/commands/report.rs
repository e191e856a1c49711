//! `report`: the whole pipeline on a test's recordings, as one document (`report.json`) with
//! its plots and tables, and the folder they are written to.
//!
//! [`run`] reads every input first (so a bad file stops the run before anything is written;
//! each file is hashed, and a long record without a force channel is kept as an excerpt and
//! analysed in one streaming pass), then runs [`crate::report::build`]. [`ReportFolder`] writes
//! the result: [`ReportFolder::prepare`] refuses a target that must not be written (before any
//! work is done) and starts a hidden temporary folder with the marker file beside it;
//! [`ReportFolder::write`] fills it and renames it into place (`crate::output::ReportDir`: a
//! run that fails part-way leaves nothing behind, and `force` replaces only a previous
//! report). [`write_folder`] does both for a front end that has nothing to do in between.

use std::path::{Path, PathBuf};

use super::input;
use super::{CommandError, InputFile};
use crate::io::{self, ReadOptions};
use crate::output::ReportDir;
use crate::prep::WindowKind;
use crate::report::{self, Built, DataFile, Input, Plot, Report, Settings};
use crate::{Recording, Warning};

/// One input of a report: a file, or a recording already in memory.
#[derive(Debug, Clone)]
pub enum ReportInput {
    /// A recording file (CSV, WAV, UFF 58/58b or LVM), or `-` for standard input.
    File(PathBuf),
    /// A recording in memory, with the name the report gives it (in place of a path). It is not
    /// hashed: its `sha256` in `input` is empty.
    Recording {
        /// The name the report shows.
        name: String,
        /// The samples.
        recording: Recording,
    },
}

/// A report on the recordings of one test.
#[derive(Debug, Clone)]
pub struct ReportRequest {
    /// The recordings (several files of one test, e.g. one per hit).
    pub inputs: Vec<ReportInput>,
    /// How to read the files.
    pub read: ReadOptions,
    /// The settings; `None` fields are chosen from the data.
    pub settings: Settings,
}

/// The report: the document `report.json` serializes, and the files that go beside it.
#[derive(Debug, Clone)]
pub struct ReportOutput {
    /// The document (`schema_version`, `command`, `input`, `settings`, `warnings`, `notes`,
    /// `plan`, `recordings`, `frf`, `modes`, `lscf`).
    pub report: Report,
    /// The plots, as SVG text.
    pub plots: Vec<Plot>,
    /// The tables (a CSV per FRF).
    pub data_files: Vec<DataFile>,
}

impl ReportOutput {
    /// The JSON Schema of `report.json` (and `report --json`). A section that ran holds the
    /// fields of its command's document; the schema says only that it is an object.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Report>()
    }

    /// Every warning of every step; each message names the file, channel or mode.
    pub fn warnings(&self) -> &[Warning] {
        &self.report.warnings
    }

    /// Path and sha256 of each input.
    pub fn inputs(&self) -> &[InputFile] {
        &self.report.input
    }

    /// `report.json` as a JSON value.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        Ok(serde_json::to_value(&self.report)?)
    }

    /// Every section that was tried and failed, as (which section, why).
    pub fn failed_sections(&self) -> Vec<(String, String)> {
        let r = &self.report;
        let mut failed = Vec::new();
        let mut add = |what: String, section_status: &str, reason: Option<&str>| {
            if section_status == "failed" {
                failed.push((what, reason.unwrap_or("").to_string()));
            }
        };
        add("frf".into(), r.frf.status(), r.frf.reason());
        add("modes".into(), r.modes.status(), r.modes.reason());
        for rec in &r.recordings {
            for (name, status, reason) in [
                ("channels", rec.channels.status(), rec.channels.reason()),
                ("check", rec.check.status(), rec.check.reason()),
                ("psd", rec.psd.status(), rec.psd.reason()),
                (
                    "spectrogram",
                    rec.spectrogram.status(),
                    rec.spectrogram.reason(),
                ),
                ("autocorr", rec.autocorr.status(), rec.autocorr.reason()),
                ("damping", rec.damping.status(), rec.damping.reason()),
            ] {
                add(format!("{name} of {}", rec.path), status, reason);
            }
        }
        failed
    }

    /// Does the report count as failed under `strict`: a check ended in a warning or an
    /// error, or a section failed?
    pub fn quality_failed(&self) -> bool {
        self.checks_failed() || !self.failed_sections().is_empty()
    }

    /// Did the checks of some recording end in a warning or an error (status not `ok`)?
    pub fn checks_failed(&self) -> bool {
        self.report.recordings.iter().any(|r| {
            r.check
                .done()
                .is_some_and(|c| c.status != crate::sampling::Status::Ok)
        })
    }
}

/// Where the example data lives, relative to the working folder or to the source tree.
pub const EXAMPLE_DATA_DIR: &str = "data";

/// File name prefixes of the example recordings in `data/` (see data/README.md).
pub const EXAMPLE_PREFIXES: [&str; 2] = ["hammer_", "decay_"];

/// The example recordings: `data/hammer_*.csv` and `data/decay_*.csv`, looked for in the
/// working folder, then in the source tree modalkit was built from.
pub fn example_recordings() -> Result<Vec<PathBuf>, CommandError> {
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
    Err(CommandError::Data {
        message: "no FILE given and no example data found in ./data".into(),
        hint: Some(
            "give the recordings to report on, e.g. modalkit report test.csv -o my-report".into(),
        ),
    })
}

/// Subfolder of the report folder the example campaign is written to.
pub const EXAMPLE_CAMPAIGN_DIR: &str = "campaign";

/// `campaign/test.toml` beside the example recordings, when it is there.
pub fn example_campaign(example_files: &[PathBuf]) -> Option<PathBuf> {
    let toml = example_files
        .first()?
        .parent()?
        .join(EXAMPLE_CAMPAIGN_DIR)
        .join("test.toml");
    toml.is_file().then_some(toml)
}

/// Reads the inputs and builds the report. `progress` is called with a short line before each
/// step (reading a file, how it is read, each analysis).
///
/// ```
/// use modalkit::commands::report::{ReportInput, ReportRequest, run};
/// use modalkit::report::Settings;
/// let out = run(
///     &ReportRequest {
///         inputs: vec![ReportInput::File("data/hammer_3dof.csv".into())],
///         read: Default::default(),
///         settings: Settings::new(),
///     },
///     &mut |_| {},
/// )
/// .unwrap();
/// assert_eq!(out.report.modes.status(), "done");
/// assert_eq!(out.inputs()[0].sha256.len(), 64);
/// ```
pub fn run(
    req: &ReportRequest,
    progress: &mut dyn FnMut(&str),
) -> Result<ReportOutput, CommandError> {
    check_settings(&req.settings)?;
    input::check_read_options(&req.read)?;
    let stdin_count = req
        .inputs
        .iter()
        .filter(|i| matches!(i, ReportInput::File(p) if io::is_stdin(p)))
        .count();
    // The report reads each file more than once (a first excerpt decides streaming): standard
    // input is copied to a temporary file of its own first, removed when the report is done.
    let spool = match stdin_count {
        0 => None,
        1 => Some(Spool::from_stdin()?),
        _ => {
            return Err(CommandError::Data {
                message: "`-` (standard input) is given more than once".into(),
                hint: None,
            });
        }
    };
    let mut inputs = Vec::with_capacity(req.inputs.len());
    for one in &req.inputs {
        inputs.push(match one {
            ReportInput::File(named) => {
                let path = match &spool {
                    Some(spool) if io::is_stdin(named) => spool.path.as_path(),
                    _ => named.as_path(),
                };
                load_file(named, path, &req.read, &req.settings, progress)?
            }
            ReportInput::Recording { name, recording } => Input {
                file: InputFile {
                    path: name.clone(),
                    sha256: String::new(),
                },
                recording: recording.clone(),
                read_warnings: Vec::new(),
                summary: None,
                stream: None,
            },
        });
    }
    let Built {
        report,
        plots,
        data_files,
    } = report::build(&inputs, &req.settings, progress).map_err(report_error)?;
    Ok(ReportOutput {
        report,
        plots,
        data_files,
    })
}

fn check_settings(s: &Settings) -> Result<(), CommandError> {
    if let Err(e) = s.window.parse::<WindowKind>() {
        return Err(CommandError::setting(
            "window",
            format!("cannot be used: {e}"),
            "use hann, hamming, blackman, blackmanharris, flattop, tukey:ALPHA or rect",
        ));
    }
    if let Some((lo, hi)) = s.damping_band_hz
        && !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi)
    {
        return Err(CommandError::setting(
            "band",
            format!("needs 0 <= LO < HI, got {lo}:{hi}"),
            "give the band around one mode, in Hz",
        ));
    }
    Ok(())
}

fn report_error(e: report::ReportError) -> CommandError {
    let hint = match &e {
        report::ReportError::TooManyChannels { .. } => format!(
            "run the single commands on the channels you need (e.g. `modalkit psd FILE --channel a,b`), or split the file into files of at most {} channels",
            report::MAX_REPORT_CHANNELS
        ),
        _ => "name the force channel with `input` and the responses with `output`, as the \
              file names them or by number from 1"
            .to_string(),
    };
    CommandError::Data {
        message: e.to_string(),
        hint: Some(hint),
    }
}

/// Reads one file for a report: hashed, then either read whole (a hammer test, a free decay,
/// or short; with the readers' one-pass summary, since clipping at digital full scale needs
/// the file's encoding) or kept as a first excerpt to be streamed. `named` is the path as the
/// user gave it (the report shows it), `path` the one to read (a spooled standard input).
fn load_file(
    named: &Path,
    path: &Path,
    read: &ReadOptions,
    settings: &Settings,
    progress: &mut dyn FnMut(&str),
) -> Result<Input, CommandError> {
    progress(&format!("reading {}", path.display()));
    let described = input::describe(path)?;
    let loaded = report::load(path, read, settings)?;
    match (&loaded.stream, &loaded.whole_because) {
        (Some(_), _) => progress(&format!(
            "no force channel in the first {:.1} s: streaming the rest",
            loaded.recording.duration_s()
        )),
        (None, Some(why)) => progress(&format!("read whole: {why}")),
        (None, None) => {}
    }
    let summary = match loaded.stream {
        None => Some(io::summarize(io::open(path, read)?.as_mut())?),
        Some(_) => None,
    };
    Ok(Input {
        file: InputFile {
            path: named.display().to_string(),
            sha256: described.sha256,
        },
        recording: loaded.recording,
        read_warnings: loaded.read_warnings,
        summary,
        stream: loaded.stream,
    })
}

/// Standard input copied to a private temporary file, removed on drop.
struct Spool {
    path: PathBuf,
}

impl Spool {
    fn from_stdin() -> Result<Spool, CommandError> {
        let path = std::env::temp_dir().join(format!(".modalkit-stdin-{}", std::process::id()));
        let failed = |source: std::io::Error| {
            CommandError::Io(io::IoError::Io {
                path: format!("standard input (copied to {})", path.display()),
                source,
            })
        };
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(failed)?;
        let spool = Spool { path: path.clone() };
        std::io::copy(&mut std::io::stdin().lock(), &mut file).map_err(failed)?;
        Ok(spool)
    }
}

impl Drop for Spool {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A report folder being written (see the module docs).
#[derive(Debug)]
pub struct ReportFolder {
    out: ReportDir,
    force: bool,
}

impl ReportFolder {
    /// Refuses a target that must not be written: a file, link or device; a non-empty folder
    /// (with `force`, one that does not hold a previous report); a folder holding one of
    /// `inputs` or the working folder. Then starts the hidden temporary folder beside it (it
    /// exists from the start: an error removes it, and the next run beside it sweeps one left
    /// by a killed process).
    pub fn prepare(dir: &Path, force: bool, inputs: &[PathBuf]) -> Result<Self, CommandError> {
        check_out_dir(dir, force, inputs)?;
        Ok(ReportFolder {
            out: ReportDir::begin(dir)?,
            force,
        })
    }

    /// Writes `report.html`, `report.json`, `report.md`, the plots and the tables, and puts
    /// the folder in place (a folder that appeared meanwhile is never replaced).
    pub fn write(self, built: &ReportOutput) -> Result<(), CommandError> {
        let out = self.out;
        let file = |name: &str, bytes: &[u8]| out.write_with(name, |w| w.write_all(bytes));
        let html = report::render_html(&built.report, &built.plots, &built.data_files);
        file("report.html", html.as_bytes())?;
        // The text of a long record's report is megabytes: streamed, never held whole.
        out.write_with("report.json", |w| {
            serde_json::to_writer_pretty(&mut *w, &built.report).map_err(std::io::Error::from)?;
            w.write_all(b"\n")
        })?;
        file(
            "report.md",
            report::render_markdown(&built.report).as_bytes(),
        )?;
        for p in &built.plots {
            file(&p.file_name, p.svg.as_bytes())?;
        }
        for d in &built.data_files {
            file(&d.file_name, d.contents.as_bytes())?;
        }
        out.commit(self.force)?;
        Ok(())
    }
}

/// [`ReportFolder::prepare`] then [`ReportFolder::write`]: the report written to `dir`.
/// `inputs` are the input files (a folder holding one is refused).
pub fn write_folder(
    built: &ReportOutput,
    dir: &Path,
    force: bool,
    inputs: &[PathBuf],
) -> Result<(), CommandError> {
    ReportFolder::prepare(dir, force, inputs)?.write(built)
}

/// Is `inner` inside (or equal to) `outer`? Both canonicalized where they exist.
fn is_within(inner: &Path, outer: &Path) -> bool {
    match (inner.canonicalize(), outer.canonicalize()) {
        (Ok(i), Ok(o)) => i.starts_with(o),
        _ => false,
    }
}

fn check_out_dir(dir: &Path, force: bool, inputs: &[PathBuf]) -> Result<(), CommandError> {
    let is_folder = std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir());
    if !is_folder {
        // Absent (its parent must exist), or refused: a file, link or device.
        return Ok(crate::output::check_report_target(dir, force)?);
    }
    if let Some(input) = inputs.iter().find(|i| is_within(i, dir)) {
        return Err(CommandError::Data {
            message: format!(
                "refusing to write into '{}': it holds the input '{}'",
                dir.display(),
                input.display()
            ),
            hint: Some("choose another output folder (`out_dir`)".into()),
        });
    }
    if let Ok(cwd) = std::env::current_dir()
        && is_within(&cwd, dir)
    {
        return Err(CommandError::Data {
            message: format!(
                "refusing to replace '{}': it is (or holds) the working folder",
                dir.display()
            ),
            hint: Some("choose a new output folder (`out_dir`)".into()),
        });
    }
    Ok(crate::output::check_report_target(dir, force)?)
}
