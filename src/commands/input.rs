//! Opening input files: the reader, the sha256 of each file (taken in the same read as the
//! samples), and the checks on the read options.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

use serde::Serialize;
use sha2::{Digest, Sha256};

use super::CommandError;
use crate::io::{self, FrameSource, IoError, ReadOptions};
use crate::{Recording, Warning};

/// One input file as it appears in JSON: its path and the sha256 of its bytes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct InputFile {
    /// The path as given.
    pub path: String,
    /// Lower-case hex sha256 of the whole file.
    pub sha256: String,
}

/// Bytes hashed per read when hashing a file on its own.
const HASH_BUFFER_BYTES: usize = 1 << 16;

/// Checks what can be checked in the read options before opening a file.
pub fn check_read_options(opts: &ReadOptions) -> Result<(), CommandError> {
    if let Some(fs) = opts.fs
        && !(fs.is_finite() && fs > 0.0)
    {
        return Err(CommandError::setting(
            "fs",
            format!("must be a positive number of Hz, got {fs}"),
            "give the sample rate of the acquisition, e.g. `fs` 51200",
        ));
    }
    if let Some(fs) = opts.fs
        && fs > io::MAX_SAMPLE_RATE_HZ
    {
        return Err(CommandError::setting(
            "fs",
            format!(
                "{fs:e} Hz is beyond any acquisition (at most {:e} S/s): spectra and times would \
                 not be finite numbers",
                io::MAX_SAMPLE_RATE_HZ
            ),
            "give the sample rate of the acquisition, e.g. `fs` 51200",
        ));
    }
    if let Some(bad) = opts
        .scale
        .iter()
        .flatten()
        .find(|s| !(s.is_finite() && s.abs() <= io::MAX_SCALE))
    {
        return Err(CommandError::setting(
            "scale",
            format!(
                "{bad:e} is too large (or not finite): the scaled samples' squares and sums would overflow (at \
                 most {:e})",
                io::MAX_SCALE
            ),
            "give the sensor's sensitivity in engineering units per full scale (WAV) or per \
             recorded unit (CSV), e.g. `scale` 9.81",
        ));
    }
    Ok(())
}

/// Path and sha256 of a file (read in blocks, so memory stays small).
///
/// ```
/// let f = modalkit::commands::input::describe(std::path::Path::new("data/decay_sdof.csv")).unwrap();
/// assert_eq!(f.sha256.len(), 64);
/// ```
pub fn describe(path: &Path) -> Result<InputFile, CommandError> {
    let mut file = std::fs::File::open(path).map_err(|source| IoError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let mut hasher = Sha256::new();
    hash_rest(&mut file, &mut hasher, path)?;
    Ok(InputFile {
        path: path.display().to_string(),
        sha256: hex(&hasher.finalize()),
    })
}

/// Feeds everything `reader` still holds to `hasher`.
fn hash_rest(reader: &mut impl Read, hasher: &mut Sha256, path: &Path) -> Result<(), CommandError> {
    let mut buf = vec![0u8; HASH_BUFFER_BYTES];
    loop {
        let n = match reader.read(&mut buf) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(source) => {
                return Err(CommandError::Hash {
                    path: path.display().to_string(),
                    source,
                });
            }
        };
        if n == 0 {
            return Ok(());
        }
        hasher.update(&buf[..n]);
    }
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// The running sha256 of the bytes a reader has taken from a file so far.
#[derive(Default)]
struct Tap {
    hasher: Sha256,
    bytes: u64,
}

/// Chunks of read bytes waiting for the hashing thread: enough to ride out a slow moment of
/// either side, few enough to keep a few MiB in flight.
const HASH_QUEUE_DEPTH: usize = 4;

/// What the reading side sends the hashing thread.
enum HashMsg {
    /// Bytes just read, in file order (the buffer comes back for reuse).
    Bytes(Vec<u8>),
    /// Reading is done: hand back the digest state.
    Done,
}

/// The sha256 taken on its own thread: the reader copies each chunk it reads into a recycled
/// buffer and queues it (a bounded queue), so hashing overlaps decoding and the FFTs on
/// another core instead of adding to the reading thread's time.
struct HashThread {
    queue: mpsc::SyncSender<HashMsg>,
    handle: Option<std::thread::JoinHandle<Tap>>,
}

impl HashThread {
    /// Starts the thread; the receiver gives back the buffers it is done with.
    fn start() -> (Self, mpsc::Receiver<Vec<u8>>) {
        let (queue, rx) = mpsc::sync_channel::<HashMsg>(HASH_QUEUE_DEPTH);
        let (back, spare) = mpsc::channel::<Vec<u8>>();
        let handle = std::thread::spawn(move || {
            let mut tap = Tap::default();
            for msg in rx {
                match msg {
                    HashMsg::Bytes(b) => {
                        tap.hasher.update(&b);
                        tap.bytes += b.len() as u64;
                        // The reader may be gone already; then the buffer is dropped.
                        let _ = back.send(b);
                    }
                    HashMsg::Done => break,
                }
            }
            tap
        });
        let thread = HashThread {
            queue,
            handle: Some(handle),
        };
        (thread, spare)
    }
}

/// A file that hashes its bytes as they are read (on a [`HashThread`]), so one pass over the
/// file both feeds the reader and gives the sha256 (no second read).
struct Hashing {
    file: Box<dyn Read>,
    queue: mpsc::SyncSender<HashMsg>,
    spare: mpsc::Receiver<Vec<u8>>,
}

impl Read for Hashing {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.file.read(buf)?;
        if n > 0 {
            let mut chunk = self.spare.try_recv().unwrap_or_default();
            chunk.clear();
            chunk.extend_from_slice(&buf[..n]);
            // A send fails only if the hashing thread is gone; `finish` then reports it.
            let _ = self.queue.send(HashMsg::Bytes(chunk));
        }
        Ok(n)
    }
}

/// The sha256 of an input opened with [`open`], ready once reading is done.
pub struct HashedInput {
    path: PathBuf,
    /// None when the file was opened without hashing: [`HashedInput::finish`] then hashes it
    /// whole.
    tap: Option<HashThread>,
}

impl HashedInput {
    /// Path and sha256 of the whole file: the bytes the reader took, then any it left (data
    /// after a WAV's samples, or all of it if reading stopped early).
    pub fn finish(self) -> Result<InputFile, CommandError> {
        use std::io::{Seek, SeekFrom};
        let mut tap = match self.tap {
            Some(mut t) => {
                // Queued after every chunk the reader sent (same thread), so it is taken last.
                let _ = t.queue.send(HashMsg::Done);
                t.handle
                    .take()
                    .and_then(|h| h.join().ok())
                    .ok_or_else(|| CommandError::Data {
                        message: "internal error: the hashing thread stopped".into(),
                        hint: None,
                    })?
            }
            None => Tap::default(),
        };
        if io::is_stdin(&self.path) {
            // A pipe has no second reading: what is left in it follows what was read.
            hash_rest(&mut std::io::stdin(), &mut tap.hasher, &self.path)?;
        } else {
            let mut file = std::fs::File::open(&self.path).map_err(|source| IoError::Io {
                path: self.path.display().to_string(),
                source,
            })?;
            // A FIFO (or /dev/stdin) opened again continues where the reader stopped; only a
            // regular file needs the seek.
            let regular = file.metadata().map(|m| m.is_file()).unwrap_or(false);
            if regular {
                file.seek(SeekFrom::Start(tap.bytes))
                    .map_err(|source| CommandError::Hash {
                        path: self.path.display().to_string(),
                        source,
                    })?;
            }
            hash_rest(&mut file, &mut tap.hasher, &self.path)?;
        }
        Ok(InputFile {
            path: self.path.display().to_string(),
            sha256: hex(&tap.hasher.finalize()),
        })
    }

    /// [`HashedInput::finish`] when `hash`, else `None` (and nothing more is read).
    pub fn finish_if(self, hash: bool) -> Result<Option<InputFile>, CommandError> {
        if hash {
            self.finish().map(Some)
        } else {
            Ok(None)
        }
    }
}

/// Opens an input file for streaming (block by block, memory independent of its length). With
/// `hash` the file is also hashed as it is read, so the sha256 costs no second read; without
/// it nothing is hashed while reading (it costs CPU) and [`HashedInput::finish`], if called,
/// hashes the file then.
pub fn open(
    path: &Path,
    opts: &ReadOptions,
    hash: bool,
) -> Result<(Box<dyn FrameSource>, HashedInput), CommandError> {
    check_read_options(opts)?;
    if !hash {
        let src = io::open(path, opts)?;
        return Ok((
            src,
            HashedInput {
                path: path.to_path_buf(),
                tap: None,
            },
        ));
    }
    let file: Box<dyn Read> = if io::is_stdin(path) {
        Box::new(std::io::stdin())
    } else {
        Box::new(std::fs::File::open(path).map_err(|source| IoError::Io {
            path: path.display().to_string(),
            source,
        })?)
    };
    let (thread, spare) = HashThread::start();
    let hashing = Hashing {
        file,
        queue: thread.queue.clone(),
        spare,
    };
    let src = io::open_read(hashing, path, opts)?;
    Ok((
        src,
        HashedInput {
            path: path.to_path_buf(),
            tap: Some(thread),
        },
    ))
}

/// Reads a whole input file into memory; the reader's warnings come back beside it. With
/// `hash` the sha256 is taken in the same read.
pub fn load(
    path: &Path,
    opts: &ReadOptions,
    hash: bool,
) -> Result<(Recording, Vec<Warning>, HashedInput), CommandError> {
    let (src, input) = open(path, opts, hash)?;
    let (rec, warnings) = io::drain(src)?;
    Ok((rec, warnings, input))
}

/// The channel indices `selector` (`all`, or names / 1-based numbers, comma-separated)
/// chooses among the `(name, unit)` pairs of the channels (a unit in the selector chooses
/// among channels of one name; a name several channels carry is an error listing them).
pub fn select<'a>(
    channels: impl Iterator<Item = (&'a str, &'a str)> + Clone,
    selector: &str,
    path: &Path,
) -> Result<Vec<usize>, CommandError> {
    crate::recording::select_channels_with_units(channels, selector).map_err(|source| {
        CommandError::Channels {
            path: path.display().to_string(),
            source,
        }
    })
}

/// The read options as they appear in `settings` (the values given; `None` where the file
/// decides).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct ReadSettings {
    /// Sample rate override, Hz.
    pub fs: Option<f64>,
    /// Per-channel scale factors.
    pub scale: Option<Vec<f64>>,
    /// Channel names given for the file.
    pub names: Option<Vec<String>>,
    /// Channel units given for the file.
    pub units: Option<Vec<String>>,
}

impl From<&ReadOptions> for ReadSettings {
    fn from(o: &ReadOptions) -> Self {
        ReadSettings {
            fs: o.fs,
            scale: o.scale.clone(),
            names: o.names.clone(),
            units: o.units.clone(),
        }
    }
}
