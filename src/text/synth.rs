//! `synth`: what was written, how to read a WAV back, and the true modes.

use crate::commands::synth::SynthOutput;

impl SynthOutput {
    /// The text `modalkit synth` prints after writing the file: its name, channels, samples
    /// and description; for WAV the per-channel full scale to read it back with (`` `scale` ``);
    /// the true modes of a synthesized structure.
    pub fn summary(&self) -> String {
        let rec = &self.synthesized.recording;
        let mut text = String::new();
        outln!(
            text,
            "wrote {} ({} channels, {} samples at {} Hz, {:.3} s): {}",
            self.file.path,
            rec.channels.len(),
            rec.len(),
            rec.sample_rate_hz,
            rec.duration_s(),
            rec.source.description
        );
        if let Some(scales) = &self.file.wav_scale {
            // As JSON writes them: the shortest text that reads back as the same number.
            let list: Vec<String> = scales
                .iter()
                .map(|v| serde_json::json!(v).to_string())
                .collect();
            outln!(
                text,
                "WAV channels scaled to full scale; read back with `scale` {}",
                list.join(",")
            );
        }
        for (i, m) in self.synthesized.truth.modes.iter().enumerate() {
            let zeta = m.zeta.map_or("rigid".to_string(), |z| format!("{z:.5}"));
            outln!(
                text,
                "mode {}: f_n {:.6} Hz, zeta {zeta}",
                i + 1,
                m.natural_frequency_hz
            );
        }
        text
    }
}
