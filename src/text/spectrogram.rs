//! `spectrogram`: the channel, the record, the settings and the time-frequency grid.

use std::path::Path;

use super::cut_cell;
use crate::commands::spectrogram::SpectrogramOutput;

impl SpectrogramOutput {
    /// The text `modalkit spectrogram` prints: the channel, the record, the settings used and
    /// the grid of times and frequencies (the power itself is in the JSON document and the
    /// CSV). `file` is the path as the user gave it.
    pub fn summary(&self, file: &Path) -> String {
        let sg = &self.spectrogram;
        let st = &sg.settings;
        let mut o = String::new();
        outln!(o, "file       {}", file.display());
        outln!(
            o,
            "channel    {} ({})",
            cut_cell(&self.name),
            cut_cell(&sg.unit)
        );
        outln!(
            o,
            "record     {} samples at {} Hz",
            self.samples,
            self.sample_rate_hz
        );
        outln!(
            o,
            "settings   window {}, nperseg {}, noverlap {}, nfft {}, detrend {}, scaling {}",
            st.window,
            st.nperseg,
            st.noverlap,
            st.nfft,
            st.detrend,
            st.scaling
        );
        outln!(
            o,
            "grid       {} times ({} to {} s, step {} s) x {} frequencies (df {} Hz)",
            sg.time_s.len(),
            sg.time_s.first().copied().unwrap_or(0.0),
            sg.time_s.last().copied().unwrap_or(0.0),
            (st.nperseg - st.noverlap) as f64 / st.sample_rate_hz,
            sg.frequency_hz.len(),
            st.df_hz
        );
        o
    }
}
