//! Bounds on the sizes a user can ask for (`nperseg`, `nfft`, FRF frames, lags...).
//!
//! Every size is bounded twice: by the record (a segment longer than the record is cut to it,
//! a zero-padded FFT may not exceed [`MAX_ZERO_PADDING`] times the record) and by a stated
//! working-memory budget, [`MEMORY_BUDGET_BYTES`], checked before anything is allocated. A
//! request beyond either is refused with [`TooLarge`], which says which size, what it would need
//! and what is allowed.

/// Working memory one analysis may ask for, in bytes (2 GiB): well within a laptop's memory, and
/// above what any sensible setting on a lab record needs (a 2^24-point FFT of 8 channels with
/// cross spectra needs about 1 GiB).
pub const MEMORY_BUDGET_BYTES: u64 = 2 << 30;

/// Largest FFT length, as a multiple of the record length (zero padding beyond this only
/// interpolates a spectrum that has no more detail to show).
pub const MAX_ZERO_PADDING: u64 = 64;

/// A size beyond the record or the memory budget.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} = {value} is too large: {why}")]
pub struct TooLarge {
    /// The setting, as the user names it (`nfft`, `nperseg`, `frame`).
    pub what: String,
    /// The value asked for.
    pub value: u64,
    /// What it exceeds (the record length, the memory budget).
    pub why: String,
}

impl TooLarge {
    /// What the user can do about it.
    pub fn hint(&self) -> String {
        format!(
            "choose a smaller {}: modalkit works within {} MiB of memory per analysis and \
             zero-pads at most {MAX_ZERO_PADDING} times the record",
            self.what,
            MEMORY_BUDGET_BYTES >> 20
        )
    }
}

/// Refuses `bytes` of working memory for `what = value` beyond [`MEMORY_BUDGET_BYTES`].
///
/// ```
/// use modalkit::limits::within_budget;
/// assert!(within_budget("nfft", 1024, 1024 * 8).is_ok());
/// let e = within_budget("nfft", 1 << 40, 1 << 44).unwrap_err();
/// assert!(e.to_string().contains("nfft = 1099511627776 is too large"));
/// ```
pub fn within_budget(what: &str, value: u64, bytes: u64) -> Result<(), TooLarge> {
    if bytes <= MEMORY_BUDGET_BYTES {
        return Ok(());
    }
    Err(TooLarge {
        what: what.to_string(),
        value,
        why: format!(
            "it needs about {} MiB of memory, more than the budget of {} MiB",
            bytes >> 20,
            MEMORY_BUDGET_BYTES >> 20
        ),
    })
}

/// Refuses an FFT length `nfft` over [`MAX_ZERO_PADDING`] times a record of `record` samples.
pub fn padding_within_record(nfft: u64, record: u64) -> Result<(), TooLarge> {
    let limit = record.max(1).saturating_mul(MAX_ZERO_PADDING);
    if nfft <= limit {
        return Ok(());
    }
    Err(TooLarge {
        what: "nfft".to_string(),
        value: nfft,
        why: format!(
            "the record has {record} samples and modalkit zero-pads at most {MAX_ZERO_PADDING} \
             times that ({limit})"
        ),
    })
}

/// `Vec::with_capacity` that reports a failed allocation instead of aborting the process.
pub fn try_vec<T: Clone>(what: &str, len: usize, fill: T) -> Result<Vec<T>, TooLarge> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| TooLarge {
        what: what.to_string(),
        value: len as u64,
        why: format!(
            "{} MiB could not be allocated",
            (len as u64).saturating_mul(std::mem::size_of::<T>() as u64) >> 20
        ),
    })?;
    v.resize(len, fill);
    Ok(v)
}
