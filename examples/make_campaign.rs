//! Writes the example campaign in `data/campaign/`: a synthesized roving-hammer test of a
//! free-free steel beam (`model::beam`, hung on soft springs), 11 points along it, one CSV per
//! hammer point with three hits each, a test description `test.toml` and the truth
//! `truth.json`. Fixed seeds: running it again writes the same files.
//!
//! Two accelerometers stay put: `acc1` at node 1 (one free end; the hammer at node 1 makes the
//! driving point) and `acc11` at node 11 (the other free end), which is **mounted upside down**
//! but described as `+Z`: the campaign's checks must find it (the driving point at node 11 has
//! the wrong phase, H(1, 11) and H(11, 1) disagree) and leave its FRFs out. The second hit on
//! point 6 is a **double hit** that the FRF step rejects.
//!
//! Run: `cargo run --example make_campaign [DIR]` (default `data/campaign`).

use std::io::Write as _;
use std::path::PathBuf;

use modalkit::model::Beam;
use modalkit::model::synth::{Acquisition, DoubleHit, HammerTest, RovingHammerTest, roving_hammer};
use modalkit::model::{Mdof, ShapeNormalization};

/// A steel flat bar 1.5 m x 40 mm x 6 mm bending about its weak axis (E = 210 GPa,
/// 7850 kg/m^3: EI = 151.2 N m^2, 1.884 kg/m), 10 elements (a node every 0.15 m = the 11
/// measurement points), hung on 500 N/m springs at its ends (bounce and pitch near 3 and 5 Hz).
pub const BEAM: Beam = Beam {
    length_m: 1.5,
    flexural_rigidity: 151.2,
    mass_per_length: 1.884,
    elements: 10,
    suspension_n_per_m: 500.0,
};
/// Modal damping: the two suspension modes, then the bending modes (the last value repeats).
pub const ZETAS: [f64; 7] = [0.1, 0.1, 0.025, 0.015, 0.012, 0.01, 0.01];
/// Measurement points = beam nodes 1..=11 (node n at x = 0.15 (n - 1) m).
pub const POINTS: usize = 11;
/// The fixed accelerometers: `GOOD` as described, `REVERSED` mounted upside down.
pub const GOOD: usize = 1;
pub const REVERSED: usize = 11;
/// The point whose second hit bounces.
pub const DOUBLE_HIT_POINT: usize = 6;
/// The band fitted, Hz: the first four bending modes (the fifth is near 190 Hz), inside the
/// band the hits excite (about 145 Hz at -10 dB).
pub const BAND_HZ: [f64; 2] = [8.0, 140.0];

fn dof(node: usize) -> usize {
    Beam::transverse_dof(node - 1)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or("data/campaign".into()));
    std::fs::create_dir_all(&dir)?;
    let sys: Mdof = BEAM.model()?.with_modal_damping(&ZETAS)?;
    // A plastic tip: 7 ms pulses (7 samples at 1024 S/s), exciting to about 150 Hz; hits 2.3 s
    // apart so that each 2 s frame holds one decay.
    let test = RovingHammerTest {
        points: (1..=POINTS).map(dof).collect(),
        base: HammerTest {
            fs: 1024.0,
            response_dofs: vec![dof(GOOD), dof(REVERSED)],
            hits: 3,
            peak_force_n: 100.0,
            pulse_duration_s: 0.007,
            spacing_s: Some(2.3),
            spacing_jitter: 0.1,
            force: Acquisition {
                noise_rms: 0.05,
                range: None,
                quantization_bits: Some(16),
            },
            response: Acquisition {
                noise_rms: 0.02,
                range: None,
                quantization_bits: Some(16),
            },
            seed: 2018,
            ..HammerTest::default()
        },
    };
    let mut records = roving_hammer(&sys, &test)?;
    // The double hit: point 6 re-synthesized (same seed) with its second hit bouncing.
    let k = DOUBLE_HIT_POINT - 1;
    let mut bounce = test.base.clone();
    bounce.excitation_dof = test.points[k];
    bounce.seed = test.base.seed + k as u64;
    bounce.double_hit = Some(DoubleHit {
        hit: 1,
        delay_s: 0.02,
        ratio: 0.5,
    });
    records[k] = modalkit::model::synth::hammer(&sys, &bounce)?;
    let names = [
        "force".to_string(),
        format!("acc{GOOD}"),
        format!("acc{REVERSED}"),
    ];
    for (i, s) in records.iter_mut().enumerate() {
        let rec = &mut s.recording;
        // acc11 is mounted upside down: it reads -Z.
        for v in &mut rec.channels[2].samples {
            *v = -*v;
        }
        // No time column (`# sample_rate:` gives the rate) and five significant digits (far
        // below the 16-bit quantization step) keep the files small.
        let mut csv = format!("# sample_rate: {}\n", rec.sample_rate_hz);
        for (j, c) in rec.channels.iter().enumerate() {
            let sep = if j == 0 { "" } else { "," };
            csv.push_str(&format!("{sep}{}[{}]", names[j], c.unit));
        }
        csv.push('\n');
        for k in 0..rec.len() {
            for (j, c) in rec.channels.iter().enumerate() {
                let sep = if j == 0 { "" } else { "," };
                csv.push_str(&format!("{sep}{:.4e}", c.samples[k]));
            }
            csv.push('\n');
        }
        std::fs::write(dir.join(format!("point{:02}.csv", i + 1)), csv)?;
    }
    std::fs::write(dir.join("test.toml"), description())?;
    let modes = sys.modes()?;
    let truth: Vec<serde_json::Value> = (0..modes.len())
        .filter(|&r| {
            let f = modes.natural_frequency_hz[r];
            BAND_HZ[0] < f && f < BAND_HZ[1]
        })
        .map(|r| {
            let p = modes.shape(r, ShapeNormalization::Mass);
            let w: Vec<f64> = (1..=POINTS).map(|n| p[dof(n)]).collect();
            let wmax = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // Sign: +1 at node 1, as the campaign scales its shapes.
            let sign = w[0].signum();
            serde_json::json!({
                "frequency_hz": modes.natural_frequency_hz[r],
                "zeta": modes.zeta[r],
                "shape_at_nodes": w.iter().map(|v| sign * v / wmax).collect::<Vec<_>>(),
                "modal_mass_kg": 1.0 / (wmax * wmax),
            })
        })
        .collect();
    let mut f = std::fs::File::create(dir.join("truth.json"))?;
    serde_json::to_writer_pretty(
        &mut f,
        &serde_json::json!({
            "model": {"beam": {
                "length_m": BEAM.length_m, "flexural_rigidity_n_m2": BEAM.flexural_rigidity,
                "mass_per_length_kg_per_m": BEAM.mass_per_length, "elements": BEAM.elements,
                "suspension_n_per_m": BEAM.suspension_n_per_m},
                "zeta": ZETAS,
                "nodes": "node n at x = 0.15 (n - 1) m, transverse DOF 2 (n - 1) of the model"},
            "test": test,
            "double_hit": {"point": DOUBLE_HIT_POINT, "hit": 2, "delay_s": 0.02, "ratio": 0.5},
            "reversed_sensor": {"channel": names[2], "node": REVERSED, "described": "+Z",
                                "actual": "-Z"},
            "modes": truth,
            "modal_mass_note": "for the shape scaled to max |value| = 1 over the 11 nodes",
        }),
    )?;
    writeln!(f)?;
    println!(
        "wrote {} ({POINTS} points, truth in truth.json)",
        dir.display()
    );
    Ok(())
}

/// The test description: geometry (the beam's nodes and one trace line), the FRF settings and
/// one measurement per point.
fn description() -> String {
    let nodes: Vec<String> = (1..=POINTS)
        .map(|n| format!("[{n}, {:.2}, 0.0, 0.0]", (n - 1) as f64 * 0.15))
        .collect();
    let line: Vec<String> = (1..=POINTS).map(|n| n.to_string()).collect();
    let mut t = format!(
        "# A synthesized roving-hammer test of a free-free beam (see truth.json and data/README.md).\n\
         # Written by `cargo run --example make_campaign`.\n\n\
         [test]\nname = \"free-free beam, roving hammer\"\n\n\
         [geometry]\nnodes = [{}]\nlines = [[{}]]\n\n\
         [frf]\nwindow = \"none\"\nframe = 2.0\nband = [{:.1}, {:.1}]\n\n",
        nodes.join(", "),
        line.join(", "),
        BAND_HZ[0],
        BAND_HZ[1]
    );
    for p in 1..=POINTS {
        t.push_str(&format!(
            "[[measurement]]\nfile = \"point{p:02}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{{ channel = \"acc{GOOD}\", node = {GOOD}, direction = \"+Z\" }}, \
             {{ channel = \"acc{REVERSED}\", node = {REVERSED}, direction = \"+Z\" }}]\n\n"
        ));
    }
    t
}
