//! Writes the example campaign in `data/campaign/`: a synthesized roving-hammer test of a 5-DOF
//! spring-mass chain (fixed to the ground at node 6, x = 0), one CSV per hammer point with three
//! hits each, a test description `test.toml` and the truth `truth.json`. Fixed seeds: running it
//! again writes the same files.
//!
//! The accelerometer `acc5` at node 5 (+Z) is the fixed reference sensor. A second accelerometer
//! `acc3` at node 3 is **mounted upside down** but described as `+Z`: the campaign's checks must
//! find it (the driving point at node 3 has the wrong phase) and leave it out. The second hit on
//! point 2 is a **double hit** that the FRF step rejects.
//!
//! Run: `cargo run --example make_campaign [DIR]` (default `data/campaign`).

use std::io::Write as _;
use std::path::PathBuf;

use modalkit::model::Normalization;
use modalkit::model::chain::spring_mass_chain;
use modalkit::model::synth::{Acquisition, DoubleHit, HammerTest, RovingHammerTest, roving_hammer};

/// Masses (kg) from the grounded end, springs (N/m) from the ground, modal damping per mode.
pub const MASSES: [f64; 5] = [1.2, 1.0, 1.0, 0.8, 0.6];
pub const SPRINGS: [f64; 5] = [6.0e4, 5.0e4, 4.0e4, 3.0e4, 2.0e4];
pub const ZETAS: [f64; 5] = [0.04, 0.03, 0.03, 0.025, 0.025];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or("data/campaign".into()));
    std::fs::create_dir_all(&dir)?;
    let sys = spring_mass_chain(&MASSES, &SPRINGS, None)?.with_modal_damping(&ZETAS)?;
    let test = RovingHammerTest {
        points: (0..5).collect(),
        base: HammerTest {
            fs: 512.0,
            response_dofs: vec![4, 2],
            hits: 3,
            peak_force_n: 80.0,
            pulse_duration_s: 0.008,
            force: Acquisition {
                noise_rms: 0.02,
                range: None,
                quantization_bits: Some(16),
            },
            response: Acquisition {
                noise_rms: 0.01,
                range: None,
                quantization_bits: Some(16),
            },
            seed: 2018,
            ..HammerTest::default()
        },
    };
    let mut records = roving_hammer(&sys, &test)?;
    // The double hit: the second hit on point 2 (re-synthesized with a bounce).
    let mut bounce = test.base.clone();
    bounce.excitation_dof = 1;
    bounce.seed = test.base.seed + 1;
    bounce.double_hit = Some(DoubleHit {
        hit: 1,
        delay_s: 0.02,
        ratio: 0.5,
    });
    records[1] = modalkit::model::synth::hammer(&sys, &bounce)?;
    for (i, s) in records.iter_mut().enumerate() {
        // acc3 is mounted upside down: it reads -z.
        for v in &mut s.recording.channels[2].samples {
            *v = -*v;
        }
        // Six significant digits (far below the 16-bit quantization step) keep the files small.
        let rec = &s.recording;
        let mut csv = format!("# sample_rate: {}\ntime[s]", rec.sample_rate_hz);
        for c in &rec.channels {
            csv.push_str(&format!(",{}[{}]", c.name, c.unit));
        }
        csv.push('\n');
        for k in 0..rec.len() {
            csv.push_str(&format!("{}", k as f64 / rec.sample_rate_hz));
            for c in &rec.channels {
                csv.push_str(&format!(",{:.5e}", c.samples[k]));
            }
            csv.push('\n');
        }
        std::fs::write(dir.join(format!("point{:02}.csv", i + 1)), csv)?;
    }
    let mut toml = String::from(
        "# A synthesized roving-hammer test of a 5-DOF chain (see truth.json and data/README.md).\n\
         # Written by `cargo run --example make_campaign`.\n\n\
         [test]\nname = \"5-DOF chain, roving hammer\"\n\n\
         [geometry]\n\
         nodes = [[6, 0.0, 0.0, 0.0], [1, 0.2, 0.0, 0.0], [2, 0.4, 0.0, 0.0], [3, 0.6, 0.0, 0.0], \
         [4, 0.8, 0.0, 0.0], [5, 1.0, 0.0, 0.0]]\n\
         lines = [[6, 1, 2, 3, 4, 5]]\n\n\
         [frf]\nwindow = \"none\"\nframe = 2.0\n\n",
    );
    for p in 1..=5 {
        toml.push_str(&format!(
            "[[measurement]]\nfile = \"point{p:02}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{{ channel = \"acc5\", node = 5, direction = \"+Z\" }}, \
             {{ channel = \"acc3\", node = 3, direction = \"+Z\" }}]\n\n"
        ));
    }
    std::fs::write(dir.join("test.toml"), toml)?;
    let modes = sys.modes()?;
    let truth: Vec<serde_json::Value> = (0..modes.len())
        .map(|r| {
            let shape = modes.shape(r, Normalization::MaxAbs);
            let p = modes.shape(r, Normalization::Mass);
            let pmax = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            serde_json::json!({
                "frequency_hz": modes.natural_frequency_hz[r],
                "zeta": modes.zeta[r],
                "shape_nodes_1_to_5": shape,
                "modal_mass_kg": 1.0 / (pmax * pmax),
            })
        })
        .collect();
    let mut f = std::fs::File::create(dir.join("truth.json"))?;
    serde_json::to_writer_pretty(
        &mut f,
        &serde_json::json!({
            "model": {"masses_kg": MASSES, "springs_n_per_m": SPRINGS, "zeta": ZETAS,
                      "ends": "node 6 (x = 0) grounded, node 5 free"},
            "test": test,
            "double_hit": {"point": 2, "hit": 2, "delay_s": 0.02, "ratio": 0.5},
            "reversed_sensor": {"channel": "acc3", "node": 3, "described": "+Z", "actual": "-Z"},
            "modes": truth,
        }),
    )?;
    writeln!(f)?;
    println!("wrote {} (5 points, truth in truth.json)", dir.display());
    Ok(())
}
