//! User story: "I want a shaker (random excitation) record to check H1 and coherence."
//! Band-limited random force on a 2-DOF system with output noise, and the true FRF to compare.
//!
//! Run: `cargo run --example random_shaker_test -- random.csv`

use std::f64::consts::PI;

use modalkit::model::FrfForm;
use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{Acquisition, RandomTest, ResponseKind, random};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "random_2dof.csv".into());
    let system = spring_mass_chain(&[1.0, 1.0], &[2e4, 2e4], None)?.with_modal_damping(&[0.05])?;
    let test = RandomTest {
        fs: 512.0,
        duration_s: 60.0,
        response_dofs: vec![0, 1],
        response_kind: ResponseKind::Acceleration,
        force_rms_n: 5.0,
        band_hz: [2.0, 200.0],
        response: Acquisition {
            noise_rms: 0.05,
            ..Acquisition::default()
        },
        seed: 2,
        ..RandomTest::default()
    };
    let synth = random(&system, &test)?;
    let mut file = std::fs::File::create(&out)?;
    modalkit::io::write_csv(&synth.recording, &mut file)?;
    println!(
        "wrote {out}; force PSD {:.4} N^2/Hz in {:?} Hz",
        synth.truth.force_psd_n2_per_hz.unwrap_or(0.0),
        synth.truth.band_hz
    );
    for m in &synth.truth.modes {
        let w = 2.0 * PI * m.natural_frequency_hz;
        let h = system.frf(w, 0, 0, FrfForm::Accelerance)?;
        println!(
            "mode at {:.3} Hz: true accelerance |H11| = {:.4} (m/s^2)/N",
            m.natural_frequency_hz,
            h.norm()
        );
    }
    Ok(())
}
