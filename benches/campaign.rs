//! Campaign benchmark (issue 18): a roving-hammer test of 60 points x 5 hits, 1 force + 3
//! responses per file, 8192 S/s, 2 s per hit (hits 2.05 s apart, 10.3 s per file), one CSV per
//! point as a DAQ exports it (a time column and 7 significant digits: about 4.4 MB each). The structure is a free-free steel beam of 59 elements hung
//! on soft springs (src/model/beam.rs); the fixed accelerometers sit at nodes 1, 20 and 45.
//!
//! Stages, each its own benchmark:
//! - `read_and_frf`: read the 60 CSV files and estimate every H1 (hit detection, frames,
//!   averaging): `campaign::build_matrix`;
//! - `checks_and_fit`: the checks before the fit and the modes (LSCF over orders 2..60 on all
//!   180 FRFs, stabilization, LSFD shapes): `campaign::before_fit` + `campaign::fit_modes`;
//! - `whole_command`: what `modalkit campaign test.toml -o DIR` does: the above, the checks
//!   after the fit, hashing, the HTML/Markdown/JSON, shape drawings and UFF files written.
//!
//! Run: `cargo bench --bench campaign`. The files are written once into the target folder
//! (`bench-campaign60/`), so `modalkit campaign target/bench-campaign60/test.toml -o DIR` times
//! the release binary on the same input.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use modalkit::campaign::{self, CampaignError};
use modalkit::commands::campaign::{CampaignRequest, run};
use modalkit::model::Beam;
use modalkit::model::synth::{Acquisition, HammerTest, RovingHammerTest, roving_hammer};

const POINTS: usize = 60;
const SENSORS: [usize; 3] = [1, 20, 45];

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("../bench-campaign60")
}

/// Writes the campaign once (a few seconds); later runs reuse it.
fn ensure_campaign(dir: &Path) {
    if dir.join("test.toml").is_file() {
        return;
    }
    let t0 = Instant::now();
    std::fs::create_dir_all(dir).unwrap();
    // 3 m steel section with EI / m = 5750 m^4/s^2: bending modes near 30, 83, 162, 268, 400 and
    // 559 Hz; suspension modes near 1.3 and 2.3 Hz.
    let beam = Beam {
        length_m: 3.0,
        flexural_rigidity: 57_500.0,
        mass_per_length: 10.0,
        elements: POINTS - 1,
        suspension_n_per_m: 1000.0,
    };
    let sys = beam
        .model()
        .unwrap()
        .with_modal_damping(&[0.1, 0.1, 0.02, 0.015, 0.01])
        .unwrap();
    let dof = |node: usize| Beam::transverse_dof(node - 1);
    let test = RovingHammerTest {
        points: (1..=POINTS).map(dof).collect(),
        base: HammerTest {
            fs: 8192.0,
            response_dofs: SENSORS.iter().map(|&n| dof(n)).collect(),
            hits: 5,
            peak_force_n: 200.0,
            pulse_duration_s: 0.0015,
            spacing_s: Some(2.05),
            spacing_jitter: 0.0,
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
            seed: 60,
            ..HammerTest::default()
        },
    };
    let mut toml = String::from(
        "[test]\nname = \"60-point beam\"\n\n[frf]\nframe = 2.0\nband = [15.0, 650.0]\n\n[geometry]\nnodes = [",
    );
    let nodes: Vec<String> = (1..=POINTS)
        .map(|n| {
            format!(
                "[{n}, {:.4}, 0.0, 0.0]",
                (n - 1) as f64 * 3.0 / (POINTS - 1) as f64
            )
        })
        .collect();
    toml.push_str(&nodes.join(", "));
    let line: Vec<String> = (1..=POINTS).map(|n| n.to_string()).collect();
    toml.push_str(&format!("]\nlines = [[{}]]\n\n", line.join(", ")));
    for (i, s) in roving_hammer(&sys, &test).unwrap().into_iter().enumerate() {
        let p = i + 1;
        write_daq_csv(&s.recording, &dir.join(format!("p{p:02}.csv")));
        let responses: Vec<String> = SENSORS
            .iter()
            .map(|&n| {
                format!(
                    "{{ channel = \"acc{}\", node = {n}, direction = \"+Z\" }}",
                    dof(n) + 1
                )
            })
            .collect();
        toml.push_str(&format!(
            "[[measurement]]\nfile = \"p{p:02}.csv\"\n\
             reference = {{ channel = \"force\", node = {p}, direction = \"+Z\" }}\n\
             responses = [{}]\n\n",
            responses.join(", ")
        ));
    }
    std::fs::write(dir.join("test.toml"), toml).unwrap();
    eprintln!(
        "wrote the 60-point campaign in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}

/// A CSV as a DAQ exports it: `time [s]` then each channel with its unit, 7 significant digits.
fn write_daq_csv(rec: &modalkit::Recording, path: &Path) {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    write!(w, "time [s]").unwrap();
    for ch in &rec.channels {
        write!(w, ",{} [{}]", ch.name, ch.unit).unwrap();
    }
    writeln!(w).unwrap();
    let n = rec.channels[0].samples.len();
    for i in 0..n {
        write!(w, "{:.7}", i as f64 / rec.sample_rate_hz).unwrap();
        for ch in &rec.channels {
            write!(w, ",{:.6e}", ch.samples[i]).unwrap();
        }
        writeln!(w).unwrap();
    }
}

fn load(path: &Path) -> Result<modalkit::Recording, CampaignError> {
    modalkit::io::read(path, &Default::default())
        .map(|(rec, _)| rec)
        .map_err(|e| CampaignError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })
}

fn bench(c: &mut Criterion) {
    let dir = dir();
    ensure_campaign(&dir);
    let description = campaign::read_description(&dir.join("test.toml")).unwrap();
    let mut g = c.benchmark_group("campaign_60x5");
    g.sample_size(10);
    g.bench_function("read_and_frf", |b| {
        b.iter(|| {
            let mut checks = Vec::new();
            black_box(campaign::build_matrix(&description, &mut load, &mut checks).unwrap())
        })
    });
    let mut found = Vec::new();
    let m = campaign::build_matrix(&description, &mut load, &mut found).unwrap();
    g.bench_function("checks_and_fit", |b| {
        b.iter(|| {
            let mut cs = Vec::new();
            let excluded = campaign::before_fit(&description, &m, &mut cs);
            black_box(campaign::fit_modes(&description, &m, &excluded, &mut cs))
        })
    });
    let out_root = tempfile::tempdir().unwrap();
    let mut k = 0;
    g.bench_function("whole_command", |b| {
        b.iter(|| {
            let out = run(&CampaignRequest {
                description: dir.join("test.toml"),
                hash: true,
            })
            .unwrap();
            k += 1;
            let target = out_root.path().join(format!("out{k}"));
            out.write_folder(&target, false).unwrap();
            black_box(out.campaign.modes.modes.len())
        })
    });
    g.finish();
    let out = run(&CampaignRequest {
        description: dir.join("test.toml"),
        hash: true,
    })
    .unwrap();
    let f: Vec<String> = out
        .campaign
        .modes
        .modes
        .iter()
        .map(|m| format!("{:.2}", m.frequency_hz))
        .collect();
    eprintln!("modes found: {} Hz", f.join(", "));
}

criterion_group!(benches, bench);
criterion_main!(benches);
