//! User story: "Show my students a tone sampled too slowly." A 3 Hz tone sampled at 5 S/s
//! (textbook §7.3.2) looks like 2 Hz: the samples equal those of a 2 Hz tone (sign flipped).
//!
//! Run: `cargo run --example aliasing_tone`

use modalkit::model::synth::{SignalSpec, Tone, tones};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = SignalSpec::new(5.0, 2.0);
    let at = |f: f64| {
        tones(
            &spec,
            &[Tone {
                frequency_hz: f,
                amplitude: 1.0,
                phase_rad: 0.0,
            }],
        )
    };
    let three = at(3.0)?;
    let two = at(2.0)?;
    for (i, (a, b)) in three.recording.channels[0]
        .samples
        .iter()
        .zip(&two.recording.channels[0].samples)
        .enumerate()
    {
        println!(
            "t = {:.1} s: 3 Hz sample {a:+.4}, 2 Hz sample {b:+.4}",
            i as f64 / 5.0
        );
    }
    Ok(())
}
