//! `psd`: the record, the Welch settings used, and per channel its rms and spectral peak.

use std::path::Path;

use super::{cut_cell, table};
use crate::commands::psd::PsdOutput;

impl PsdOutput {
    /// The text `modalkit psd` prints: the record, the settings actually used (defaults
    /// resolved), and a table of each channel's rms and highest line. `file` is the path as
    /// the user gave it. Cross spectra are only counted (they are in the JSON document).
    ///
    /// ```
    /// use modalkit::commands::psd::{PsdRequest, run};
    /// let out = run(&PsdRequest {
    ///     path: "data/decay_sdof.csv".into(),
    ///     read: Default::default(),
    ///     params: Default::default(),
    ///     hash: false,
    /// })
    /// .unwrap();
    /// let text = out.summary("data/decay_sdof.csv".as_ref());
    /// assert!(text.contains("record     6000 samples at 1000 Hz (6.000 s)"));
    /// assert!(text.contains("channel  unit"));
    /// ```
    pub fn summary(&self, file: &Path) -> String {
        let mut o = String::new();
        let (cs, names, samples) = (&self.spectra, &self.names, self.samples);
        let st = &cs.settings;
        outln!(o, "file       {}", file.display());
        outln!(
            o,
            "record     {samples} samples at {} Hz ({:.3} s)",
            st.sample_rate_hz,
            samples as f64 / st.sample_rate_hz
        );
        outln!(
            o,
            "settings   window {}{}, nperseg {}, noverlap {}, nfft {}, detrend {}, scaling {}, average {}",
            st.window,
            if st.symmetric { " (symmetric)" } else { "" },
            st.nperseg,
            st.noverlap,
            st.nfft,
            st.detrend,
            st.scaling,
            st.average
        );
        outln!(
            o,
            "           {} averages, df {:.6} Hz, ENBW {:.6} Hz ({:.3} bins)",
            st.averages,
            st.df_hz,
            st.enbw_hz,
            st.enbw_bins
        );
        let rows: Vec<[String; 5]> = names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let (fp, pp) = self.peak(i);
                [
                    cut_cell(n),
                    cut_cell(&self.unit(i)),
                    format!("{:.6e}", self.rms(i)),
                    format!("{fp:.4}"),
                    format!("{pp:.6e}"),
                ]
            })
            .collect();
        let header = ["channel", "unit", "rms", "peak_hz", "peak_value"];
        o.push_str(&table(&header, &rows, header.len()));
        if !cs.pairs.is_empty() {
            outln!(
                o,
                "cross spectra and coherence of {} pairs: see `json`",
                cs.pairs.len()
            );
        }
        o
    }
}
