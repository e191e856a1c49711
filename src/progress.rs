//! A hook for progress reports on passes over input files. The library knows how many bytes a
//! pass has read and how many the file holds; a front end that wants to show it installs a
//! [`Progress`] once (the CLI's draws an indicatif bar on a terminal), and every file opened
//! through [`crate::io::open`] or [`crate::io::open_read`] then reports to it. Without one,
//! nothing is counted.
//!
//! ```
//! use std::sync::atomic::{AtomicU64, Ordering};
//! use std::sync::Arc;
//! use modalkit::progress::{self, PassProgress, Progress};
//!
//! struct Count(Arc<AtomicU64>);
//! struct CountPass(Arc<AtomicU64>);
//! impl Progress for Count {
//!     fn begin(&self, _what: &str, _total: Option<u64>) -> Box<dyn PassProgress> {
//!         Box::new(CountPass(Arc::clone(&self.0)))
//!     }
//! }
//! impl PassProgress for CountPass {
//!     fn advance(&mut self, bytes: u64) {
//!         self.0.fetch_add(bytes, Ordering::Relaxed);
//!     }
//! }
//! let seen = Arc::new(AtomicU64::new(0));
//! assert!(progress::set_reporter(Box::new(Count(Arc::clone(&seen)))));
//! let (rec, _) = modalkit::io::read("data/decay_sdof.csv".as_ref(), &Default::default()).unwrap();
//! assert!(rec.len() > 0);
//! let size = std::fs::metadata("data/decay_sdof.csv").unwrap().len();
//! assert_eq!(seen.load(Ordering::Relaxed), size);
//! ```

use std::io::Read;
use std::sync::OnceLock;

/// Receives the passes over input files (installed once with [`set_reporter`]).
pub trait Progress: Send + Sync {
    /// A pass over `what` (the path as given) begins; `total` is its size in bytes where known
    /// (a regular file), `None` for a pipe. The tracker returned gets the bytes as they are
    /// read and is dropped when the pass ends (the reader is dropped).
    fn begin(&self, what: &str, total: Option<u64>) -> Box<dyn PassProgress>;
}

/// One pass in progress.
pub trait PassProgress: Send {
    /// `bytes` more were read.
    fn advance(&mut self, bytes: u64);
}

static REPORTER: OnceLock<Box<dyn Progress>> = OnceLock::new();

/// Installs the process's progress reporter; false (and nothing changes) if one was installed
/// already.
pub fn set_reporter(reporter: Box<dyn Progress>) -> bool {
    REPORTER.set(reporter).is_ok()
}

/// A reader that reports the bytes read to the installed reporter's pass.
pub(crate) struct Counted<R> {
    inner: R,
    pass: Option<Box<dyn PassProgress>>,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if let Some(p) = &mut self.pass {
            p.advance(n as u64);
        }
        Ok(n)
    }
}

/// `inner` counted as a pass over `what` of `total` bytes when a reporter is installed.
pub(crate) fn counted<R: Read>(inner: R, what: &str, total: Option<u64>) -> Counted<R> {
    Counted {
        inner,
        pass: REPORTER.get().map(|r| r.begin(what, total)),
    }
}
