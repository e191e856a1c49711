//! User story: "I want a hammer-test record of a structure whose answer I know."
//! Synthesizes five hits on mass 1 of a 3-DOF spring-mass chain with accelerometers on all
//! masses, writes it as CSV and prints the true modes to compare with `modalkit frf`/`modes`.
//!
//! Run: `cargo run --example hammer_test_3dof -- hammer.csv`

use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{Acquisition, HammerTest, ResponseKind, hammer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "hammer_3dof.csv".into());
    // 3 masses of 2 kg, springs 50 kN/m (fixed-free), 2 % modal damping in every mode.
    let system =
        spring_mass_chain(&[2.0, 2.0, 2.0], &[5e4, 5e4, 5e4], None)?.with_modal_damping(&[0.02])?;
    let test = HammerTest {
        fs: 2048.0,
        excitation_dof: 0,
        response_dofs: vec![0, 1, 2],
        response_kind: ResponseKind::Acceleration,
        hits: 5,
        peak_force_n: 200.0,
        pulse_duration_s: 0.002,
        response: Acquisition {
            noise_rms: 0.01,
            ..Acquisition::default()
        },
        seed: 1,
        ..HammerTest::default()
    };
    let synth = hammer(&system, &test)?;
    let mut file = std::fs::File::create(&out)?;
    modalkit::io::write_csv(&synth.recording, &mut file)?;
    println!("wrote {out}: {}", synth.recording.source.description);
    for (i, m) in synth.truth.modes.iter().enumerate() {
        println!(
            "mode {}: f_n = {:.4} Hz, zeta = {:.4}, shape = {:?}",
            i + 1,
            m.natural_frequency_hz,
            m.zeta.unwrap_or(0.0),
            m.shape
                .iter()
                .map(|v| (v * 1e4).round() / 1e4)
                .collect::<Vec<_>>()
        );
    }
    for h in &synth.truth.hits {
        println!("hit at {:.3} s, peak {:.1} N", h.start_s, h.peak_force_n);
    }
    Ok(())
}
