//! `alias`: where each tone appears, why, and the converter's quantization.

use crate::commands::alias::AliasOutput;
use crate::sampling::num as short;

impl AliasOutput {
    /// The text `modalkit alias` prints: a table of where each tone appears and in which
    /// Nyquist zone, each tone's explanation, and with `bits` the quantization step and ideal
    /// SNR.
    ///
    /// ```
    /// use modalkit::commands::alias::{AliasRequest, run};
    /// let out = run(&AliasRequest {
    ///     freq_hz: vec![900.0],
    ///     fs_hz: 1000.0,
    ///     bits: None,
    ///     full_scale: 1.0,
    ///     plot: None,
    /// })
    /// .unwrap();
    /// let text = out.summary();
    /// assert!(text.starts_with("sample rate 1000 S/s, Nyquist frequency fs/2 = 500 Hz"));
    /// // 900 Hz sampled at 1000 S/s appears at 100 Hz.
    /// assert!(text.contains("           900              100       yes"));
    /// ```
    pub fn summary(&self) -> String {
        let tones = &self.tones;
        let mut out = String::new();
        let fs = tones[0].sample_rate_hz;
        outln!(
            out,
            "sample rate {} S/s, Nyquist frequency fs/2 = {} Hz\n",
            short(fs),
            short(fs / 2.0)
        );
        outln!(
            out,
            "{:>14}  {:>15}  {:>8}  {:>12}  {:>13}",
            "frequency [Hz]",
            "appears at [Hz]",
            "aliased",
            "Nyquist zone",
            "samples/cycle"
        );
        for a in tones {
            let zone = if a.inverted {
                format!("{} (mirror)", a.zone)
            } else {
                a.zone.to_string()
            };
            let aliased = match (a.aliased, a.at_nyquist) {
                (_, true) => "at fs/2",
                (true, false) => "yes",
                (false, false) => "no",
            };
            outln!(
                out,
                "{:>14}  {:>15}  {:>8}  {:>12}  {:>13}",
                short(a.frequency_hz),
                short(a.alias_hz),
                aliased,
                zone,
                if a.samples_per_cycle.is_finite() {
                    short(a.samples_per_cycle)
                } else {
                    "-".into()
                }
            );
        }
        for a in tones {
            outln!(out, "\n{}", a.explanation());
        }
        if let Some(q) = &self.quantization {
            outln!(
                out,
                "\n{}-bit converter, input range +-{} ({} codes):\n  step (1 LSB)        {}\n  \
                 max rounding error  {}\n  rms noise           {} (step / sqrt(12))\n  \
                 ideal SNR           {} dB for a full-scale sine (6.02 N + 1.76 dB)",
                q.bits,
                short(q.full_scale),
                short(q.levels),
                short(q.step),
                short(q.max_error),
                short(q.noise_rms),
                format_args!("{:.2}", q.snr_db)
            );
        }
        out
    }
}
