//! Teaching example: sample a tone and a multi-tone signal above and below the Nyquist
//! frequency, then see what `check` and a PSD make of the samples.
//!
//! Run with `cargo run --example aliasing_tones`.
//!
//! Sampling a tone directly at the low rate (no anti-alias filter) is exactly what a converter
//! without a filter does: the samples are those of the analogue tone at those instants.

use modalkit::model::synth::{SignalSpec, Tone, tones};
use modalkit::sampling::{CheckConfig, check_recording};
use modalkit::sampling::{alias, num};
use modalkit::spectral::{WelchConfig, welch};

/// Record length, s.
const DURATION_S: f64 = 10.0;
/// Welch segment length for the PSD, in seconds: 1 s segments give 1 Hz lines.
const SEGMENT_S: f64 = 1.0;
/// PSD peaks listed per record.
const PEAKS_SHOWN: usize = 3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cases: [(&str, Vec<f64>); 2] = [
        ("tone", vec![30.0]),
        ("multi-tone", vec![100.0, 120.0, 150.0]),
    ];
    for (label, freqs) in &cases {
        for fs in [3200.0, 200.0, 50.0] {
            println!(
                "=== {label} {} Hz sampled at {} S/s (Nyquist {} Hz) ===",
                freqs.iter().map(|f| num(*f)).collect::<Vec<_>>().join(", "),
                num(fs),
                num(fs / 2.0)
            );
            // What theory says.
            for &f in freqs {
                let a = alias(f, fs)?;
                println!(
                    "  {} Hz -> appears at {} Hz{}",
                    num(f),
                    num(a.alias_hz),
                    if a.at_nyquist {
                        " (exactly at fs/2: amplitude depends on the phase)"
                    } else if a.aliased {
                        " (aliased)"
                    } else {
                        ""
                    }
                );
            }
            // What the samples show.
            let spec = SignalSpec {
                name: "acc".into(),
                unit: "g".into(),
                ..SignalSpec::new(fs, DURATION_S)
            };
            let list: Vec<Tone> = freqs
                .iter()
                .enumerate()
                .map(|(i, &f)| Tone {
                    frequency_hz: f,
                    amplitude: 1.0,
                    phase_rad: 0.7 + 0.6 * i as f64,
                })
                .collect();
            let rec = tones(&spec, &list)?.recording;
            let psd = welch(
                &rec.channels[0].samples,
                fs,
                &WelchConfig::new((SEGMENT_S * fs) as usize),
            )?;
            let p = &psd.values;
            let mut peaks: Vec<usize> = (1..p.len())
                .filter(|&k| p[k] >= p[k - 1] && (k + 1 == p.len() || p[k] > p[k + 1]))
                .collect();
            peaks.sort_by(|&a, &b| p[b].total_cmp(&p[a]));
            let shown: Vec<String> = peaks
                .iter()
                .take(PEAKS_SHOWN.min(freqs.len()))
                .map(|&k| format!("{} Hz", num(psd.frequency_hz[k])))
                .collect();
            println!("  PSD peaks: {}", shown.join(", "));
            // What the checks say, with the band we wanted.
            let f_max = freqs.iter().copied().fold(0.0, f64::max);
            let cfg = CheckConfig {
                max_freq_hz: Some(f_max),
                ..CheckConfig::default()
            };
            let report = check_recording(&rec, &cfg, &[])?;
            println!(
                "  check --max-freq {}: status {}",
                num(f_max),
                report.status.name()
            );
            for f in &report.findings {
                println!("    {:?} {}: {}", f.severity, f.code, f.message);
            }
            println!();
        }
    }
    println!(
        "Note: 100, 120 and 150 Hz are harmonics of 50 and 60 Hz mains, so `check` also calls \
         those pure tones likely hum: from a spectrum alone a steady tone and hum look the same.\n\
         Only an analogue anti-alias filter before the converter stops the folding; nothing \
         done to the samples afterwards can undo it."
    );
    Ok(())
}
