//! The first excerpt a report reads of each file: read before anything is decided (whether a
//! record is read whole or streamed, [`super::choose`]) and kept for the autocorrelation of a
//! streamed record ([`super::stream`]). Its own file, so that the choice and the streaming
//! pass both use it without importing each other.

/// Length of the excerpt read first (to choose the analysis) and kept for the
/// autocorrelation: at a default longest lag of 2 s, ten times the lag, which is plenty for a
/// biased estimate; and enough hits of a hammer test to see its pulses.
pub const EXCERPT_S: f64 = 20.0;
/// Most samples (all channels) in the excerpt, so a record with many channels at a high rate
/// keeps a bounded excerpt too (8 MB of f64).
pub const EXCERPT_MAX_SAMPLES: usize = 1 << 20;

/// Frames in the excerpt of a record with `channels` channels at `fs`.
///
/// ```
/// use modalkit::report::excerpt_frames;
/// assert_eq!(excerpt_frames(3200.0, 4), 64_000);
/// assert_eq!(excerpt_frames(51_200.0, 8), (1 << 20) / 8);
/// ```
pub fn excerpt_frames(fs: f64, channels: usize) -> usize {
    let by_time = (EXCERPT_S * fs).ceil();
    let by_size = EXCERPT_MAX_SAMPLES / channels.max(1);
    if by_time.is_finite() && by_time >= 1.0 && by_time < by_size as f64 {
        by_time as usize
    } else {
        by_size.max(1)
    }
}
