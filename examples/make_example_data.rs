//! Writes the example recordings in `data/` that `modalkit report` (with no FILE) runs on:
//!
//! - `data/hammer_3dof.csv`: a hammer test on a 3-DOF spring-mass chain (fixed-free), force in N
//!   at mass 1 and accelerations in m/s^2 at all three masses, five hits in one continuous
//!   record, the third of them a double hit, with sensor noise and 16-bit quantization;
//! - `data/decay_sdof.csv`: the free decay of an SDOF system (displacement in m) with noise;
//! - `data/example_truth.json`: their true parameters (also tabulated in data/README.md).
//!
//! Deterministic (fixed seeds). Run from the repository root:
//!
//! ```text
//! cargo run --release --example make_example_data
//! ```

use std::io::Write as _;

use modalkit::model::Sdof;
use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{
    Acquisition, DecayRecord, DoubleHit, HammerTest, ResponseKind, Synthesized, hammer, sdof_decay,
};
use modalkit::{Channel, Recording};

/// Masses (kg) and springs (N/m, the first one to ground) of the chain.
const MASSES_KG: [f64; 3] = [2.0, 1.5, 1.0];
const SPRINGS_N_PER_M: [f64; 3] = [1.2e5, 8.0e4, 5.0e4];
/// Modal damping ratios, mode by mode (light damping, typical of a bolted steel structure).
const MODAL_ZETA: [f64; 3] = [0.02, 0.015, 0.01];
const HAMMER_FS_HZ: f64 = 1024.0;

const DECAY_FN_HZ: f64 = 12.5;
const DECAY_ZETA: f64 = 0.012;
const DECAY_FS_HZ: f64 = 1000.0;
const DECAY_DURATION_S: f64 = 6.0;

/// Values are written with this many significant digits: below the 16-bit quantization step and the
/// noise, and less than half the file size of full double precision.
const SIGNIFICANT_DIGITS: i32 = 6;

fn round_sig(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0; // no "-0" in the file
    }
    if !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(SIGNIFICANT_DIGITS - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

fn rounded(rec: &Recording) -> Recording {
    let mut out = rec.clone();
    out.channels = rec
        .channels
        .iter()
        .map(|c| {
            Channel::new(
                c.name.clone(),
                c.unit.clone(),
                c.samples.iter().map(|&v| round_sig(v)).collect(),
            )
        })
        .collect();
    out
}

fn write(path: &str, s: &Synthesized) -> Result<(), Box<dyn std::error::Error>> {
    let mut bytes = Vec::new();
    modalkit::io::write_csv(&rounded(&s.recording), &mut bytes)?;
    std::fs::write(path, bytes)?;
    eprintln!(
        "wrote {path}: {} samples x {} channels",
        s.recording.len(),
        s.recording.channels.len()
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let chain =
        spring_mass_chain(&MASSES_KG, &SPRINGS_N_PER_M, None)?.with_modal_damping(&MODAL_ZETA)?;
    let test = HammerTest {
        fs: HAMMER_FS_HZ,
        excitation_dof: 0,
        response_dofs: vec![0, 1, 2],
        response_kind: ResponseKind::Acceleration,
        hits: 5,
        peak_force_n: 120.0,
        amplitude_variation: 0.2,
        pulse_duration_s: 0.006,
        spacing_s: Some(2.5),
        spacing_jitter: 0.2,
        pre_trigger_s: 0.2,
        // The third hit bounces: a second impact 8 ms after the first, 60% as strong.
        double_hit: Some(DoubleHit {
            hit: 2,
            delay_s: 0.008,
            ratio: 0.6,
        }),
        force: Acquisition {
            noise_rms: 0.02,
            range: Some(500.0),
            quantization_bits: Some(16),
        },
        response: Acquisition {
            noise_rms: 0.005,
            range: Some(200.0),
            quantization_bits: Some(16),
        },
        seed: 20261213,
        ..HammerTest::default()
    };
    let hammer_test = hammer(&chain, &test)?;
    write("data/hammer_3dof.csv", &hammer_test)?;

    let sdof = Sdof::from_natural_frequency(DECAY_FN_HZ, DECAY_ZETA, 1.0)?;
    let decay = sdof_decay(
        &sdof,
        0.002,
        0.0,
        &DecayRecord {
            kind: ResponseKind::Displacement,
            fs: DECAY_FS_HZ,
            duration_s: DECAY_DURATION_S,
        },
        &Acquisition {
            noise_rms: 2e-6,
            range: None,
            quantization_bits: None,
        },
        7,
    )?;
    write("data/decay_sdof.csv", &decay)?;

    let truth = serde_json::json!({
        "hammer_3dof.csv": {
            "system": {
                "masses_kg": MASSES_KG,
                "springs_n_per_m": SPRINGS_N_PER_M,
                "modal_zeta": MODAL_ZETA,
                "ends": "fixed-free (first spring to ground)",
            },
            "test": test,
            "truth": hammer_test.truth,
        },
        "decay_sdof.csv": {
            "system": {
                "natural_frequency_hz": sdof.natural_frequency_hz(),
                "damped_frequency_hz": sdof.damped_frequency_hz(),
                "zeta": sdof.zeta(),
                "mass_kg": 1.0,
                "stiffness_n_per_m": sdof.stiffness_n_per_m,
                "x0_m": 0.002,
                "sample_rate_hz": DECAY_FS_HZ,
                "duration_s": DECAY_DURATION_S,
                "noise_rms_m": 2e-6,
            },
            "truth": decay.truth,
        },
    });
    let mut f = std::fs::File::create("data/example_truth.json")?;
    writeln!(f, "{}", serde_json::to_string_pretty(&truth)?)?;
    eprintln!("wrote data/example_truth.json");
    // The table for data/README.md.
    println!("| mode | f_n [Hz] | zeta |\n|---|---|---|");
    for (i, m) in hammer_test.truth.modes.iter().enumerate() {
        println!(
            "| {} | {:.4} | {} |",
            i + 1,
            m.natural_frequency_hz,
            m.zeta.unwrap_or(f64::NAN)
        );
    }
    for h in &hammer_test.truth.hits {
        println!(
            "hit at {:.4} s, peak {:.2} N, double {:?}",
            h.start_s, h.peak_force_n, h.double_hit_start_s
        );
    }
    println!(
        "decay: f_n {:.4} Hz, f_d {:.4} Hz, zeta {}",
        sdof.natural_frequency_hz(),
        sdof.damped_frequency_hz(),
        sdof.zeta()
    );
    Ok(())
}
