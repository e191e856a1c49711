//! What the subcommands share: loading inputs, the JSON envelope, atomic output files and
//! errors with hints.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::bail;
use serde_json::Value;

use modalkit::Warning;
use modalkit::commands::CommandError;
use modalkit::commands::input;
use modalkit::io::ReadOptions;

/// Process-wide settings from global flags.
#[derive(Debug, Clone, Copy)]
pub struct Ctx {
    pub quiet: bool,
}

impl Ctx {
    /// Progress goes to stderr only when it is a terminal and --quiet was not given.
    pub fn progress_enabled(&self) -> bool {
        use std::io::IsTerminal;
        !self.quiet && std::io::stderr().is_terminal()
    }
}

/// How a command ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Exit code 0.
    Done,
    /// Exit code 1: a quality check failed and --strict was given.
    QualityFailed,
}

/// A `hint:` line attached to an error.
#[derive(Debug)]
pub struct Hint(pub String);

impl fmt::Display for Hint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Prints `error: <what>`, the causes, and any hints, on stderr; the settings library messages
/// name (`` `fs` ``) are shown as flags (`--fs`).
pub fn print_error(err: &anyhow::Error) {
    let hint = err
        .downcast_ref::<Hint>()
        .map(|h| h.0.clone())
        .or_else(|| err.chain().find_map(CommandError::hint_of));
    let hint = hint.map(|h| flagify(&h));
    let mut messages: Vec<String> = Vec::new();
    for cause in err.chain() {
        let m = flagify(&cause.to_string());
        // Library errors often repeat their source in their own message: print each cause once.
        let repeated = messages.iter().any(|earlier| earlier.contains(m.as_str()));
        if Some(&m) != hint.as_ref() && !repeated {
            messages.push(m);
        }
    }
    let mut lines = messages.into_iter();
    eprintln!("error: {}", lines.next().unwrap_or_default());
    for m in lines {
        eprintln!("  caused by: {m}");
    }
    if let Some(h) = hint {
        eprintln!("hint: {h}");
    }
}

pub use modalkit::io::uff::is_uff_path;

pub use modalkit::commands::flags::parsed;

/// The reader flags every file-reading command takes (the library's [`ReadOptions`]).
#[derive(Debug, Clone, clap::Args)]
pub struct ReadArgs {
    #[command(flatten)]
    read: ReadOptions,
}

impl ReadArgs {
    /// The library's read options, after checking what can be checked without the file.
    pub fn options(&self) -> anyhow::Result<ReadOptions> {
        input::check_read_options(&self.read).map_err(command_error)?;
        Ok(self.read.clone())
    }
}

/// `err` with a `hint:` line when there is one.
fn with_hint(err: anyhow::Error, hint: Option<String>) -> anyhow::Error {
    match hint {
        Some(h) => err.context(Hint(h)),
        None => err,
    }
}

/// Every setting's flag, by the setting's name (`damping_band_hz` is `--band`, `f0` is
/// `--f0`), read once from the command tree: the settings' derives name their flags.
static FLAGS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();

/// The `(setting, --flag)` of every argument of `cmd` that has a long flag (not its
/// subcommands').
pub fn flags_of(cmd: &clap::Command) -> impl Iterator<Item = (String, String)> + '_ {
    cmd.get_arguments()
        .filter_map(|a| Some((a.get_id().to_string(), format!("--{}", a.get_long()?))))
}

/// Records the flags of `tree` for [`flagify`] (once, at start-up).
pub fn learn_flags(tree: &clap::Command) {
    fn walk(cmd: &clap::Command, out: &mut Vec<(String, String)>) {
        out.extend(flags_of(cmd));
        cmd.get_subcommands().for_each(|c| walk(c, out));
    }
    let mut flags = Vec::new();
    walk(tree, &mut flags);
    flags.sort();
    flags.dedup();
    let _ = FLAGS.set(flags);
}

/// The flag of a setting: its derive's, else `--` plus the name with `-` for `_`.
fn flag_for(setting: &str) -> Option<String> {
    let known = FLAGS.get().into_iter().flatten();
    let flag = known
        .into_iter()
        .find(|(id, _)| id == setting)
        .map(|(_, f)| f.clone());
    let plain = !setting.is_empty() && setting.chars().all(|c| c.is_ascii_lowercase() || c == '_');
    flag.or_else(|| plain.then(|| format!("--{}", setting.replace('_', "-"))))
}

/// A library message with its `setting` names replaced by the CLI's flags.
pub fn flagify(text: &str) -> String {
    modalkit::text::rename_settings(text, flag_for)
}

/// A library error (a command's, a reader's, an output's) with its hint attached; the settings
/// both name are shown as flags when [`print_error`] prints them.
pub fn command_error(err: impl Into<CommandError>) -> anyhow::Error {
    let err = err.into();
    let hint = err.hint();
    with_hint(anyhow::Error::new(err), hint)
}

/// Prints one JSON document on stdout (and nothing else there), its warnings naming flags.
pub fn print_json(mut doc: Value) -> anyhow::Result<()> {
    modalkit::text::rewrite_document_texts(&mut doc, &flagify);
    print_json_with(|out| {
        serde_json::to_writer_pretty(&mut *out, &doc).map_err(std::io::Error::from)?;
        writeln!(out)
    })
}

/// Warnings with the settings they name shown as flags (for documents written as they are
/// serialized, which [`print_json`] cannot rewrite).
pub fn flagify_warnings(warnings: &mut [Warning]) {
    for w in warnings {
        w.message = flagify(&w.message);
    }
}

/// Prints one JSON document on stdout, written by `write` (for documents too large to build
/// as a `Value` first).
pub fn print_json_with(
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    if stdout_holds_data() {
        return Err(with_hint(
            anyhow::anyhow!("--json and an output '-' both write to stdout"),
            Some("give the output a file name, or leave out --json".into()),
        ));
    }
    write_stdout(write)
}

/// Prints a command's text summary (`modalkit::text`) on stdout, the settings it names shown
/// as flags.
pub fn print_summary(text: &str) -> anyhow::Result<()> {
    print_text(&flagify(text))
}

/// Prints human-readable text on stdout (see [`write_stdout`]); unlike `println!` this never
/// panics.
pub fn print_text(text: &str) -> anyhow::Result<()> {
    if stdout_holds_data() {
        eprint!("{text}");
        return Ok(());
    }
    write_stdout(|out| out.write_all(text.as_bytes()))
}

/// Prints warnings on stderr for the human-readable mode, the settings they name shown as
/// flags.
pub fn print_warnings(warnings: &[Warning]) {
    for w in warnings {
        eprintln!("warning: {}: {}", w.code, flagify(&w.message));
    }
}

/// Is this output path `-` (standard output)?
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Writes an output file through `modalkit::output` (whole or not at all, never in place of a
/// device, FIFO or link, never over an input); `-` writes to stdout.
pub fn write_atomic(
    path: &Path,
    force: bool,
    inputs: &[PathBuf],
    bytes: &[u8],
) -> anyhow::Result<()> {
    if is_stdout(path) {
        if STDOUT_HOLDS_DATA.swap(true, std::sync::atomic::Ordering::Relaxed) {
            bail!("two outputs are '-': only one can go to stdout");
        }
        return write_stdout(|w| w.write_all(bytes));
    }
    modalkit::output::write_file(path, force, inputs, bytes).map_err(command_error)
}

/// Set once an output file went to stdout (`--out -`): the text summary then goes to stderr,
/// and `--json` is refused, so stdout holds the data alone.
static STDOUT_HOLDS_DATA: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn stdout_holds_data() -> bool {
    STDOUT_HOLDS_DATA.load(std::sync::atomic::Ordering::Relaxed)
}

/// Refuses, before any work, an output path that [`write_atomic`] would refuse.
pub fn check_output(path: &Path, force: bool, inputs: &[PathBuf]) -> anyhow::Result<()> {
    if is_stdout(path) {
        return Ok(());
    }
    modalkit::output::check_file_target(path, force, inputs).map_err(command_error)
}

/// A closed pipe on stdout: the reader has what it wanted, the program ends quietly.
#[derive(Debug)]
pub struct StdoutClosed;

impl fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("stdout was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// The one way to stdout: everything a command prints goes through here. A closed pipe
/// (`| head`) ends the program quietly ([`StdoutClosed`]); any other write error (a full disk)
/// is `cannot write to stdout`.
pub fn write_stdout(
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    // Stdout is line-buffered: without a buffer of our own, long output costs one write
    // system call per line.
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    match fill(&mut out).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::Error::new(StdoutClosed))
        }
        Err(e) => Err(anyhow::Error::new(e).context("cannot write to stdout")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Settings in messages are shown as the flags the derives give them.
    #[test]
    fn messages_name_flags() {
        learn_flags(&super::super::command());
        let text = "`damping_band_hz` and `max_freq_hz`, `f0` and `x0`, `nperseg`; \
                    `f32`, `acc1` and `modalkit frf --out` are not settings";
        assert_eq!(
            flagify(text),
            "--band and --max-freq, --f0 and --x0, --nperseg; \
             `f32`, `acc1` and `modalkit frf --out` are not settings"
        );
    }

    #[test]
    fn atomic_write_refuses_existing_and_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        write_atomic(&p, false, &[], b"a").unwrap();
        assert!(write_atomic(&p, false, &[], b"b").is_err());
        write_atomic(&p, true, &[], b"c").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"c");
        assert!(write_atomic(&p, true, std::slice::from_ref(&p), b"d").is_err());
    }
}
