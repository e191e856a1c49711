//! Safe output: every file and folder modalkit writes goes through here.
//!
//! - A regular file appears whole or not at all: it is written under a temporary name beside
//!   its place and then linked in with no-replace semantics, so a file that appeared at that
//!   path meanwhile is never clobbered. With `force` only a regular file is replaced.
//! - Nothing that is not a regular file is ever replaced: a FIFO or a character device named
//!   by the user is written into (its write errors reported, e.g. `/dev/full`), a symbolic
//!   link, folder, block device or socket is refused.
//! - A report folder is written as a hidden temporary folder carrying a marker file and renamed
//!   into place at the end; the rename fails when a non-empty folder appeared at that path during
//!   the run, and `force` replaces only a folder that carries the marker.
//!
//! Temporary paths in use are listed in a process-wide registry ([`pending_temp_paths`]) so that a
//! front end's signal handler can remove them; stale ones of dead processes are swept by the
//! next report written beside them.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The file in every report folder that marks it as modalkit's (and so replaceable by
/// `--force`).
pub const REPORT_MARKER: &str = ".modalkit-report";

/// Why an output could not be written. Every message names the path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("'{path}' already exists")]
    /// The output path exists and replacing it was not asked for.
    Exists {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    #[error("refusing to write '{path}': it is one of the input files")]
    /// The output path is one of the inputs.
    IsInput {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    #[error("refusing to replace '{path}': it is {kind}, not a regular file")]
    /// The path is something other than a regular file (a folder, a link).
    NotRegular {
        #[doc = "Path of the file, as given."]
        path: String,
        #[doc = "What is there (a folder, a link, ...)."]
        kind: &'static str,
    },
    #[error("cannot write '{path}': folder '{folder}' does not exist")]
    /// The folder to write into does not exist.
    NoFolder {
        #[doc = "Path of the file, as given."]
        path: String,
        #[doc = "The folder that is missing."]
        folder: String,
    },
    #[error("cannot write '{path}': {source}")]
    /// Writing failed.
    Write {
        /// Path of the file, as given.
        path: String,
        #[source]
        /// The operating system's error.
        source: std::io::Error,
    },
    #[error(
        "'{path}' appeared while modalkit was writing it (another run, or made meanwhile); it was left untouched and this output was not written"
    )]
    /// The path appeared while the output was being written.
    Appeared {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    #[error("output folder '{path}' already exists and is not empty")]
    /// An output folder exists and holds files.
    FolderNotEmpty {
        #[doc = "Path of the file, as given."]
        path: String,
    },
    #[error(
        "refusing to replace '{path}': it does not hold a previous modalkit report (no {REPORT_MARKER} marker), so `force` does not delete it"
    )]
    /// A folder to be replaced holds no modalkit report.
    NotAReport {
        #[doc = "Path of the file, as given."]
        path: String,
    },
}

impl OutputError {
    /// What the user can do about it.
    pub fn hint(&self) -> Option<&'static str> {
        Some(match self {
            OutputError::Exists { .. } => "choose another name, or pass `force` to replace it",
            OutputError::IsInput { .. } => "choose another output name",
            OutputError::NotRegular { .. } => {
                "choose another output name; modalkit writes into a FIFO or character device \
                 it is given, but never replaces links, folders or devices"
            }
            OutputError::NoFolder { .. } => "create the folder first, or choose another path",
            OutputError::Write { .. } => return None,
            OutputError::Appeared { .. } => "run again with another output name",
            OutputError::FolderNotEmpty { .. } => {
                "choose another folder with `out_dir` DIR, or pass `force` to replace a previous report"
            }
            OutputError::NotAReport { .. } => "choose another output folder with `out_dir` DIR",
        })
    }
}

fn disp(path: &Path) -> String {
    path.display().to_string()
}

fn write_err(path: &Path, source: std::io::Error) -> OutputError {
    OutputError::Write {
        path: disp(path),
        source,
    }
}

/// What is at an output path now (symbolic links not followed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Nothing.
    Absent,
    /// A regular file.
    Regular,
    /// A FIFO or character device: written into, never replaced.
    Stream,
    /// Anything else: never written, never replaced.
    Other(&'static str),
}

/// Looks at `path` without following a symbolic link at its end, except that a link to a FIFO
/// or character device (`/dev/stdout`, `/dev/stderr`) counts as that stream.
pub fn existing(path: &Path) -> Result<Existing, OutputError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Existing::Absent),
        Err(e) => return Err(write_err(path, e)),
    };
    let ft = meta.file_type();
    if ft.is_file() {
        return Ok(Existing::Regular);
    }
    if ft.is_dir() {
        return Ok(Existing::Other("a folder"));
    }
    if ft.is_symlink() {
        return Ok(match std::fs::metadata(path) {
            Ok(target) if is_stream(&target.file_type()) => Existing::Stream,
            _ => Existing::Other("a symbolic link"),
        });
    }
    if is_stream(&ft) {
        return Ok(Existing::Stream);
    }
    Ok(Existing::Other(special_kind(&ft)))
}

#[cfg(unix)]
fn is_stream(ft: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    ft.is_fifo() || ft.is_char_device()
}

#[cfg(not(unix))]
fn is_stream(_ft: &std::fs::FileType) -> bool {
    false
}

#[cfg(unix)]
fn special_kind(ft: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_block_device() {
        "a block device"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn special_kind(_ft: &std::fs::FileType) -> &'static str {
    "a special file"
}

// ---------------------------------------------------------------------------------------------
// The registry of temporary paths in use.

static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn register(path: &Path) {
    PENDING
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .push(path.to_path_buf());
}

fn unregister(path: &Path) {
    let mut pending = PENDING.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = pending.iter().position(|p| p == path) {
        pending.swap_remove(i);
    }
}

/// Temporary files and folders this process is writing right now. A signal handler removes
/// them (files with `remove_file`, folders with `remove_dir_all`) before the process ends.
pub fn pending_temp_paths() -> Vec<PathBuf> {
    PENDING.lock().unwrap_or_else(|p| p.into_inner()).clone()
}

/// Removes every pending temporary path (for a front end's signal handler).
pub fn remove_pending_temp_paths() {
    for p in pending_temp_paths() {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => {
                let _ = std::fs::remove_dir_all(&p);
            }
            Ok(_) => {
                let _ = std::fs::remove_file(&p);
            }
            Err(_) => {}
        }
    }
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn file_name_of(path: &Path, default: &str) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| default.to_string())
}

/// `.NAME.TAG-PID-N` beside `path`.
fn temp_beside(path: &Path, tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent_of(path).join(format!(
        ".{}.{tag}-{}-{n}",
        file_name_of(path, "out"),
        std::process::id()
    ))
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

// ---------------------------------------------------------------------------------------------
// Files.

/// Checks, before any work is done, that `path` can be written: refuses an input file, an
/// existing file without `force`, and anything that is neither a regular file nor a stream.
pub fn check_file_target(path: &Path, force: bool, inputs: &[PathBuf]) -> Result<(), OutputError> {
    let what = existing(path)?;
    if what != Existing::Absent && inputs.iter().any(|i| same_file(i, path)) {
        return Err(OutputError::IsInput { path: disp(path) });
    }
    match what {
        Existing::Absent => {
            let folder = parent_of(path);
            if !folder.is_dir() {
                return Err(OutputError::NoFolder {
                    path: disp(path),
                    folder: disp(&folder),
                });
            }
            Ok(())
        }
        Existing::Stream => Ok(()),
        Existing::Regular if force => Ok(()),
        Existing::Regular => Err(OutputError::Exists { path: disp(path) }),
        Existing::Other(kind) => Err(OutputError::NotRegular {
            path: disp(path),
            kind,
        }),
    }
}

/// Writes `bytes` to `path` (see [`write_file_with`]).
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("out.csv");
/// modalkit::output::write_file(&p, false, &[], b"a,b\n").unwrap();
/// assert!(modalkit::output::write_file(&p, false, &[], b"c\n").is_err()); // exists
/// modalkit::output::write_file(&p, true, &[], b"c\n").unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"c\n");
/// ```
pub fn write_file(
    path: &Path,
    force: bool,
    inputs: &[PathBuf],
    bytes: &[u8],
) -> Result<(), OutputError> {
    write_file_with(path, force, inputs, |w| w.write_all(bytes))
}

/// Writes an output file through `fill`, which gets a buffered writer.
///
/// A new or replaced regular file is written under a temporary name beside `path` and linked
/// in at the end without replacing anything that appeared there meanwhile; an existing regular
/// file is replaced only with `force`. A FIFO or character device at `path` (also through a
/// link, e.g. `/dev/stdout`) is written into directly. Anything else is refused. An input file
/// is never written.
pub fn write_file_with(
    path: &Path,
    force: bool,
    inputs: &[PathBuf],
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    check_file_target(path, force, inputs)?;
    let what = existing(path)?;
    if what == Existing::Stream {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| write_err(path, e))?;
        let mut out = std::io::BufWriter::new(file);
        return fill(&mut out)
            .and_then(|()| out.flush())
            .map_err(|e| write_err(path, e));
    }
    let tmp = temp_beside(path, "tmp");
    register(&tmp);
    let result = write_temp_then_place(&tmp, path, what, fill);
    let _ = std::fs::remove_file(&tmp);
    unregister(&tmp);
    result
}

fn write_temp_then_place(
    tmp: &Path,
    path: &Path,
    what: Existing,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)
        .map_err(|e| write_err(path, e))?;
    let mut out = std::io::BufWriter::new(file);
    fill(&mut out)
        .and_then(|()| out.flush())
        .map_err(|e| write_err(path, e))?;
    let file = out
        .into_inner()
        .map_err(|e| write_err(path, e.into_error()))?;
    file.sync_all().map_err(|e| write_err(path, e))?;
    drop(file);
    match what {
        Existing::Regular => {
            // Replacing (with force): only if it is still a regular file.
            match existing(path)? {
                Existing::Regular | Existing::Absent => {}
                Existing::Stream => return Err(OutputError::Appeared { path: disp(path) }),
                Existing::Other(kind) => {
                    return Err(OutputError::NotRegular {
                        path: disp(path),
                        kind,
                    });
                }
            }
            std::fs::rename(tmp, path).map_err(|e| write_err(path, e))
        }
        _ => place_new(tmp, path),
    }
}

/// Puts `tmp` at `path`, failing if anything is at `path` by then. A hard link is atomic and
/// never replaces; where the file system has no hard links, the file is copied into a file
/// created with `create_new` (also never replacing, but visible while it is copied).
fn place_new(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    match std::fs::hard_link(tmp, path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            Err(OutputError::Appeared { path: disp(path) })
        }
        Err(_) => {
            let mut dst = match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
            {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    return Err(OutputError::Appeared { path: disp(path) });
                }
                Err(e) => return Err(write_err(path, e)),
            };
            let copied = std::fs::File::open(tmp)
                .and_then(|mut src| std::io::copy(&mut src, &mut dst))
                .and_then(|_| dst.sync_all());
            if let Err(e) = copied {
                drop(dst);
                let _ = std::fs::remove_file(path);
                return Err(write_err(path, e));
            }
            Ok(())
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Report folders.

/// Does `dir` hold a previous modalkit report? It carries [`REPORT_MARKER`]; a report written
/// before the marker existed is recognized by a `report.json` that says it is modalkit's.
pub fn is_report_folder(dir: &Path) -> bool {
    if std::fs::symlink_metadata(dir.join(REPORT_MARKER)).is_ok_and(|m| m.is_file()) {
        return true;
    }
    let Ok(file) = std::fs::File::open(dir.join("report.json")) else {
        return false;
    };
    let mut head = Vec::with_capacity(512);
    use std::io::Read;
    if file.take(512).read_to_end(&mut head).is_err() {
        return false;
    }
    let head = String::from_utf8_lossy(&head);
    head.contains("\"command\": \"report\"") && head.contains("\"modalkit_version\"")
}

/// Checks, before any work is done, that a report can be written to `dir`: absent, an empty
/// folder, or (with `force`) a previous report. A symbolic link is never followed or replaced.
pub fn check_report_target(dir: &Path, force: bool) -> Result<(), OutputError> {
    match existing(dir)? {
        Existing::Absent => {
            let folder = parent_of(dir);
            if !folder.is_dir() {
                return Err(OutputError::NoFolder {
                    path: disp(dir),
                    folder: disp(&folder),
                });
            }
            Ok(())
        }
        Existing::Other("a folder") => {
            let empty = std::fs::read_dir(dir)
                .map_err(|e| write_err(dir, e))?
                .next()
                .is_none();
            if empty {
                Ok(())
            } else if !force {
                Err(OutputError::FolderNotEmpty { path: disp(dir) })
            } else if !is_report_folder(dir) {
                Err(OutputError::NotAReport { path: disp(dir) })
            } else {
                Ok(())
            }
        }
        Existing::Regular | Existing::Stream => Err(OutputError::NotRegular {
            path: disp(dir),
            kind: "a file",
        }),
        Existing::Other(kind) => Err(OutputError::NotRegular {
            path: disp(dir),
            kind,
        }),
    }
}

/// A report being written: a hidden folder beside the final one, removed on drop unless
/// committed.
#[derive(Debug)]
pub struct ReportDir {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl ReportDir {
    /// Sweeps stale temporary folders of dead processes beside `target`, then creates this
    /// run's temporary folder with the marker in it.
    pub fn begin(target: &Path) -> Result<ReportDir, OutputError> {
        sweep_stale(target);
        let tmp = temp_beside(target, "tmp");
        std::fs::create_dir(&tmp).map_err(|e| write_err(&tmp, e))?;
        register(&tmp);
        let dir = ReportDir {
            target: target.to_path_buf(),
            tmp,
            committed: false,
        };
        std::fs::write(
            dir.tmp.join(REPORT_MARKER),
            format!(
                "This folder is a modalkit {} report; `modalkit report --force` may replace it.\n",
                crate::VERSION
            ),
        )
        .map_err(|e| write_err(&dir.tmp, e))?;
        Ok(dir)
    }

    /// The folder to write the report's files into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Writes one file of the report into the temporary folder. `name` must be a plain file
    /// name (no separators, no leading dot).
    pub fn write_with(
        &self,
        name: &str,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        let path = self.tmp.join(name);
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err(write_err(
                &path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "bad file name"),
            ));
        }
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| write_err(&path, e))?;
        let mut out = std::io::BufWriter::new(file);
        fill(&mut out)
            .and_then(|()| out.flush())
            .map_err(|e| write_err(&path, e))
    }

    /// Puts the report in place. The target must still be absent or an empty folder, or (with
    /// `force`) a previous report; a folder that appeared with content during the run makes
    /// this fail and is left untouched (two runs into one folder: exactly one succeeds).
    pub fn commit(mut self, force: bool) -> Result<(), OutputError> {
        let target = self.target.clone();
        match existing(&target)? {
            Existing::Absent => self.rename_in()?,
            Existing::Other("a folder") => {
                // rename(2) replaces an empty folder atomically and fails on a non-empty one,
                // so a folder filled meanwhile is never lost.
                match self.rename_in() {
                    Ok(()) => {}
                    Err(_) if force && is_report_folder(&target) => self.replace_report()?,
                    Err(e) => return Err(e),
                }
            }
            Existing::Other(kind) => {
                return Err(OutputError::NotRegular {
                    path: disp(&target),
                    kind,
                });
            }
            Existing::Regular | Existing::Stream => {
                return Err(OutputError::NotRegular {
                    path: disp(&target),
                    kind: "a file",
                });
            }
        }
        self.committed = true;
        unregister(&self.tmp);
        Ok(())
    }

    fn rename_in(&self) -> Result<(), OutputError> {
        match std::fs::rename(&self.tmp, &self.target) {
            Ok(()) => Ok(()),
            Err(e) if is_occupied(&e) => Err(OutputError::Appeared {
                path: disp(&self.target),
            }),
            Err(e) => Err(write_err(&self.target, e)),
        }
    }

    /// `--force` over a previous report: move it aside (atomic), check that what was moved is
    /// still a report, put the new one in place, then delete the old one.
    fn replace_report(&self) -> Result<(), OutputError> {
        let old = temp_beside(&self.target, "old");
        std::fs::rename(&self.target, &old).map_err(|e| write_err(&self.target, e))?;
        register(&old);
        let restore = |err: OutputError| {
            // Put the old folder back; if that fails too, it stays beside, named in the error.
            if std::fs::rename(&old, &self.target).is_ok() {
                unregister(&old);
                err
            } else {
                unregister(&old);
                write_err(
                    &self.target,
                    std::io::Error::other(format!(
                        "{err}; the previous folder is kept as '{}'",
                        old.display()
                    )),
                )
            }
        };
        if !is_report_folder(&old) {
            return Err(restore(OutputError::NotAReport {
                path: disp(&self.target),
            }));
        }
        if let Err(e) = self.rename_in() {
            return Err(restore(e));
        }
        let _ = std::fs::remove_dir_all(&old);
        unregister(&old);
        Ok(())
    }
}

impl Drop for ReportDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
            unregister(&self.tmp);
        }
    }
}

fn is_occupied(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::AlreadyExists
            | std::io::ErrorKind::DirectoryNotEmpty
            | std::io::ErrorKind::NotADirectory
            | std::io::ErrorKind::IsADirectory
    )
}

/// Removes `.NAME.tmp-PID-N` and `.NAME.old-PID-N` folders beside `target` whose process is gone
/// and that carry the report marker (so no folder of the user's is ever touched).
fn sweep_stale(target: &Path) {
    let name = file_name_of(target, "out");
    let Ok(entries) = std::fs::read_dir(parent_of(target)) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().to_string();
        let Some(pid) = [".tmp-", ".old-"].iter().find_map(|tag| {
            let rest = file_name.strip_prefix(&format!(".{name}{tag}"))?;
            rest.split('-').next()?.parse::<u32>().ok()
        }) else {
            continue;
        };
        let path = entry.path();
        let is_dir = std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir());
        if pid != std::process::id()
            && !process_alive(pid)
            && is_dir
            && std::fs::symlink_metadata(path.join(REPORT_MARKER)).is_ok_and(|m| m.is_file())
        {
            let _ = std::fs::remove_dir_all(&path);
        }
    }
}

/// Is a process with this id running? Where that cannot be told (no /proc), it is taken as
/// running, so nothing is swept.
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_file_never_replaces_what_appeared() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        let r = write_file_with(&p, false, &[], |w| {
            std::fs::write(&p, b"user")?; // appears during the write
            w.write_all(b"ours")
        });
        assert!(matches!(r, Err(OutputError::Appeared { .. })), "{r:?}");
        assert_eq!(std::fs::read(&p).unwrap(), b"user");
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn links_and_folders_are_refused_even_with_force() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("t.csv");
        std::fs::write(&target, b"keep").unwrap();
        let link = dir.path().join("l.csv");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = write_file(&link, true, &[], b"x").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"keep");
        let e = write_file(dir.path(), true, &[], b"x").unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_device_reports_no_space() {
        let e = write_file(Path::new("/dev/full"), true, &[], &[0u8; 100_000]).unwrap_err();
        assert!(e.to_string().contains("No space left on device"), "{e}");
        assert!(
            std::fs::symlink_metadata("/dev/full")
                .map(|m| !m.is_file())
                .unwrap_or(true)
        );
    }

    #[test]
    fn report_commit_fails_when_the_folder_filled_meanwhile() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("rep");
        check_report_target(&target, false).unwrap();
        let rd = ReportDir::begin(&target).unwrap();
        rd.write_with("report.json", |w| w.write_all(b"{}"))
            .unwrap();
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("mine.txt"), b"user").unwrap();
        let e = rd.commit(true).unwrap_err();
        assert!(matches!(e, OutputError::Appeared { .. }), "{e}");
        assert_eq!(std::fs::read(target.join("mine.txt")).unwrap(), b"user");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn force_replaces_only_a_marked_report() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("rep");
        let rd = ReportDir::begin(&target).unwrap();
        rd.write_with("report.md", |w| w.write_all(b"one")).unwrap();
        rd.commit(false).unwrap();
        assert!(is_report_folder(&target));
        assert!(matches!(
            check_report_target(&target, false),
            Err(OutputError::FolderNotEmpty { .. })
        ));
        check_report_target(&target, true).unwrap();
        let rd = ReportDir::begin(&target).unwrap();
        rd.write_with("report.md", |w| w.write_all(b"two")).unwrap();
        rd.commit(true).unwrap();
        assert_eq!(std::fs::read(target.join("report.md")).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        std::fs::remove_file(target.join(REPORT_MARKER)).unwrap();
        assert!(matches!(
            check_report_target(&target, true),
            Err(OutputError::NotAReport { .. })
        ));
    }

    #[test]
    fn stale_temp_folders_of_dead_processes_are_swept() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("rep");
        // pid 4194304 is above Linux's pid_max: never a running process.
        let stale = dir.path().join(".rep.tmp-4194304-0");
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join(REPORT_MARKER), b"").unwrap();
        let unmarked = dir.path().join(".rep.tmp-4194305-0");
        std::fs::create_dir(&unmarked).unwrap();
        let rd = ReportDir::begin(&target).unwrap();
        if Path::new("/proc/self").exists() {
            assert!(!stale.exists());
        }
        assert!(unmarked.exists());
        drop(rd);
    }
}
