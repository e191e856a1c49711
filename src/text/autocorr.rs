//! `autocorr`: the record, the settings, and per channel R[0] and the first zero crossing.

use std::path::Path;

use super::cut_cell;
use crate::commands::autocorr::AutocorrOutput;

impl AutocorrOutput {
    /// The text `modalkit autocorr` prints: the record, the settings used, and per channel
    /// `R[0]` (the mean square, or 1 for `coeff`) and the lag of the first zero crossing
    /// ([`crate::spectral::Correlation::first_zero_crossing_s`]). `file` is the path as the
    /// user gave it.
    ///
    /// ```
    /// use modalkit::commands::autocorr::{AutocorrParams, AutocorrRequest, run};
    /// let out = run(&AutocorrRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     params: AutocorrParams { max_lag_s: Some(0.5), ..Default::default() },
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary("data/decay_sdof.csv".as_ref());
    /// assert!(text.contains("record         6000 samples at 1000 Hz"));
    /// assert!(text.contains("channel        R[0]"));
    /// ```
    pub fn summary(&self, file: &Path) -> String {
        let st = &self.first().settings;
        let (n, fs) = (self.samples, self.settings.sample_rate_hz);
        let mut o = String::new();
        outln!(o, "file           {}", file.display());
        outln!(o, "record         {n} samples at {fs} Hz");
        outln!(
            o,
            "settings       normalization {}, max lag {} s ({} samples), mean {}",
            st.normalization,
            st.max_lag_s,
            st.max_lag,
            if st.mean_removed { "removed" } else { "kept" }
        );
        outln!(o, "channel        R[0]            first zero crossing [s]");
        for (name, r) in &self.channels {
            let zero = r
                .first_zero_crossing_s()
                .map_or("-".to_string(), |t| format!("{t}"));
            outln!(
                o,
                "{:<14} {:<15} {zero}",
                cut_cell(name),
                format!("{:.6e} {}", r.values[0], r.unit)
            );
        }
        o
    }
}
