//! Running independent jobs on a few threads (`std::thread::scope`), results in job order.
//!
//! The FRF work splits into jobs whose results do not depend on which thread ran them: the
//! per-hit force checks (hits split into contiguous runs) and the accumulation of spectra
//! (outputs split into contiguous groups, every group summing its hits in hit order). So the
//! result is bit-identical for any number of threads.

use std::num::NonZeroUsize;
use std::sync::OnceLock;

/// Threads to use: `requested`, or the available parallelism when `None`; never more than
/// `jobs` and at least 1.
pub fn thread_count(requested: Option<usize>, jobs: usize) -> usize {
    requested.unwrap_or_else(available).min(jobs).max(1)
}

/// The cores this process may use, asked once: on Linux the answer reads the cgroup files,
/// which costs more than a small call (a 1024-sample psd from Python) takes.
fn available() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, NonZeroUsize::get))
}

/// Runs `f` on every job, the first on this thread and each other one on its own scoped
/// thread; the results come back in the order of `jobs`. A panic in a job is passed on.
pub fn run<J: Send, R: Send>(jobs: Vec<J>, f: impl Fn(J) -> R + Sync) -> Vec<R> {
    let mut jobs = jobs.into_iter();
    let Some(first) = jobs.next() else {
        return Vec::new();
    };
    let f = &f;
    std::thread::scope(|s| {
        let handles: Vec<_> = jobs.map(|j| s.spawn(move || f(j))).collect();
        let mut out = Vec::with_capacity(handles.len() + 1);
        out.push(f(first));
        for h in handles {
            match h.join() {
                Ok(r) => out.push(r),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        out
    })
}

/// `0..n` cut into `parts` contiguous ranges of nearly equal length (the first ones one longer
/// when `n` does not divide evenly); no empty range unless `n` is 0.
pub fn split(n: usize, parts: usize) -> Vec<std::ops::Range<usize>> {
    let parts = parts.clamp(1, n.max(1));
    let (base, extra) = (n / parts, n % parts);
    let mut start = 0;
    (0..parts)
        .map(|p| {
            let len = base + usize::from(p < extra);
            let r = start..start + len;
            start += len;
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_covers_everything_in_order() {
        assert_eq!(split(8, 2), vec![0..4, 4..8]);
        assert_eq!(split(5, 2), vec![0..3, 3..5]);
        assert_eq!(split(1, 4), vec![0..1]);
        assert_eq!(split(0, 3), vec![0..0]);
    }

    #[test]
    fn results_come_back_in_job_order() {
        let out = run((0..5).collect(), |j: usize| j * j);
        assert_eq!(out, vec![0, 1, 4, 9, 16]);
        assert_eq!(thread_count(Some(8), 3), 3);
        assert_eq!(thread_count(Some(0), 3), 1);
    }
}
