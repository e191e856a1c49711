//! Process-wide cache of FFT plans and analysis windows for the Welch engine.
//!
//! Planning a 1024-point real FFT (twiddle factors) and building its Hann window (1025
//! cosines) cost more than transforming a short record, and Python callers (one call per
//! recording, many recordings) ask for the same few lengths over and over. Plans and windows
//! are pure functions of their parameters, so a cached copy gives bit-identical results.
//! The cache is small and bounded: a few entries, and only lengths up to [`MAX_CACHED_LEN`].

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use realfft::{RealFftPlanner, RealToComplex};

use super::Precision;
use crate::prep::{Window, WindowError, WindowKind};

/// Longest FFT or window kept (512 KiB of window values); longer ones are built each time,
/// where the transform itself dominates anyway.
const MAX_CACHED_LEN: usize = 1 << 16;

/// Entries kept per cache; the cache is emptied when it is full (callers use few lengths).
const MAX_ENTRIES: usize = 16;

type PlanCache = Mutex<HashMap<usize, Arc<dyn RealToComplex<f64>>>>;
type WindowCache = Mutex<HashMap<(u8, u64, usize, bool), Window>>;

static PLANS: std::sync::LazyLock<PlanCache> = std::sync::LazyLock::new(Default::default);
static WINDOWS: std::sync::LazyLock<WindowCache> = std::sync::LazyLock::new(Default::default);

/// The forward real FFT of length `n` (cached when `n` <= [`MAX_CACHED_LEN`]).
pub(crate) fn fft_forward(n: usize) -> Arc<dyn RealToComplex<f64>> {
    if n > MAX_CACHED_LEN {
        return RealFftPlanner::<f64>::new().plan_fft_forward(n);
    }
    // A poisoned lock only means another thread panicked while holding it; the map itself is
    // always in a valid state (inserts are single calls).
    let mut plans = PLANS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(p) = plans.get(&n) {
        return Arc::clone(p);
    }
    let p = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    if plans.len() >= MAX_ENTRIES {
        plans.clear();
    }
    plans.insert(n, Arc::clone(&p));
    p
}

/// The forward complex FFT of length `n` in single precision, for the Welch engine's packed
/// pairs of real segments (not cached: only long single-precision records take that path, and
/// for them planning is a small part of the work).
pub(crate) fn complex_forward_f32(n: usize) -> Arc<dyn rustfft::Fft<f32>> {
    rustfft::FftPlanner::<f32>::new().plan_fft_forward(n)
}

/// A forward real FFT plan in one precision, shared by the threads or accumulators that
/// transform segments or frames of one length (building a plan computes its twiddle factors).
#[derive(Clone)]
pub enum FftPlan {
    /// Double-precision FFTs.
    F64(Arc<dyn RealToComplex<f64>>),
    /// Single-precision FFTs: the caller rounds each prepared segment to f32 and widens the
    /// spectrum back to f64 where it is summed.
    F32(Arc<dyn RealToComplex<f32>>),
}

impl FftPlan {
    /// The plan for `nfft` samples (at least 1): single precision for [`Precision::F32`],
    /// double otherwise (resolve [`Precision::Auto`] against the input first). Double plans
    /// come from the cache.
    ///
    /// ```
    /// use modalkit::spectral::{FftPlan, Precision};
    /// assert_eq!(FftPlan::new(1024, Precision::F32).precision(), Precision::F32);
    /// assert_eq!(FftPlan::new(1024, Precision::Auto).precision(), Precision::F64);
    /// assert_eq!(FftPlan::new(1024, Precision::F64).nfft(), 1024);
    /// ```
    pub fn new(nfft: usize, precision: Precision) -> FftPlan {
        let nfft = nfft.max(1);
        match precision {
            Precision::F32 => FftPlan::F32(RealFftPlanner::<f32>::new().plan_fft_forward(nfft)),
            Precision::F64 | Precision::Auto => FftPlan::F64(fft_forward(nfft)),
        }
    }

    /// The precision of the transforms.
    pub fn precision(&self) -> Precision {
        match self {
            FftPlan::F64(_) => Precision::F64,
            FftPlan::F32(_) => Precision::F32,
        }
    }

    /// The transform length.
    pub fn nfft(&self) -> usize {
        match self {
            FftPlan::F64(p) => p.len(),
            FftPlan::F32(p) => p.len(),
        }
    }
}

/// The window `kind` of `len` points, as [`Window::new`] (cached for the parameter-free
/// kinds and Tukey when `len` <= [`MAX_CACHED_LEN`]).
pub(crate) fn window(kind: WindowKind, len: usize, symmetric: bool) -> Result<Window, WindowError> {
    let Some((tag, param)) = key(kind).filter(|_| len <= MAX_CACHED_LEN) else {
        return Window::new(kind, len, symmetric);
    };
    let k = (tag, param, len, symmetric);
    if let Some(w) = WINDOWS
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .get(&k)
    {
        return Ok(w.clone());
    }
    // Built outside the lock: another thread asking for another length need not wait.
    let w = Window::new(kind, len, symmetric)?;
    let mut windows = WINDOWS.lock().unwrap_or_else(PoisonError::into_inner);
    if windows.len() >= MAX_ENTRIES {
        windows.clear();
    }
    windows.insert(k, w.clone());
    Ok(w)
}

/// A hashable key of the window kinds worth caching: the exponential and force windows
/// depend on each record (decay, pulse position) and are built each time.
fn key(kind: WindowKind) -> Option<(u8, u64)> {
    Some(match kind {
        WindowKind::Rect => (0, 0),
        WindowKind::Hann => (1, 0),
        WindowKind::Hamming => (2, 0),
        WindowKind::Blackman => (3, 0),
        WindowKind::BlackmanHarris => (4, 0),
        WindowKind::FlatTop => (5, 0),
        WindowKind::Tukey { alpha } => (6, alpha.to_bits()),
        WindowKind::Exponential { .. } | WindowKind::Force { .. } => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_windows_equal_fresh_ones_and_keep_their_kind() {
        for kind in [
            WindowKind::Hann,
            WindowKind::FlatTop,
            WindowKind::Tukey { alpha: 0.25 },
            WindowKind::Tukey { alpha: 0.5 },
        ] {
            for _ in 0..2 {
                assert_eq!(
                    window(kind, 100, false).unwrap(),
                    Window::new(kind, 100, false).unwrap()
                );
            }
        }
        // Periodic and symmetric forms of one length are different entries.
        assert_ne!(
            window(WindowKind::Hann, 64, true).unwrap(),
            window(WindowKind::Hann, 64, false).unwrap()
        );
        assert!(window(WindowKind::Tukey { alpha: 2.0 }, 64, false).is_err());
        assert!(window(WindowKind::Hann, 0, false).is_err());
    }

    #[test]
    fn the_cache_stays_bounded() {
        for n in 1..(3 * MAX_ENTRIES) {
            assert_eq!(fft_forward(2 * n).len(), 2 * n);
            window(WindowKind::Hamming, n, false).unwrap();
        }
        assert!(PLANS.lock().unwrap().len() <= MAX_ENTRIES);
        assert!(WINDOWS.lock().unwrap().len() <= MAX_ENTRIES);
        // Longer than the cached lengths: planned each time, still correct.
        assert_eq!(fft_forward(MAX_CACHED_LEN * 2).len(), MAX_CACHED_LEN * 2);
    }
}
