//! Records with the properties of real laboratory records (issue 13): hammer pulses that rise
//! over a few samples after the anti-alias filter, the force sensor's own noise between hits,
//! mains hum beside a decaying mode, flat sensor noise floors, true aliasing, spurious peaks.
//! Each test builds the record from what was measured on the real one and checks that the
//! analysis gives the answer a careful engineer would.

use modalkit::frf::{self, FrfConfig, FrfError};
use modalkit::model::spring_mass_chain;
use modalkit::model::synth::{ResponseKind, forced_response};
use modalkit::{Channel, Recording, Source};

/// Gaussian noise for the test records: a 64-bit LCG (Knuth's MMIX constants) and Box-Muller.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

const FS_HAMMER: f64 = 25_600.0;
/// The force sensor's noise between hits on the real record, N.
const FORCE_NOISE_N: f64 = 0.028;

/// A hammer pulse as the real record shows it at 25.6 kS/s: three small rising samples (the
/// anti-alias filter's response to the contact), 85 N at the peak, about 7 samples in all
/// (0.27 ms). The rising samples are the ones quoted from the real record; the fall is a
/// filtered half-sine's.
const REAL_PULSE_N: [f64; 7] = [0.36, 0.74, 1.38, 85.0, 56.0, 11.0, 1.2];

/// A half-sine contact of `width` samples seen through an anti-alias filter: the half-sine on a
/// grid 16 x finer, smoothed by a Gaussian of 0.7 samples (a steep low-pass near 0.4 fs), then
/// sampled. Rises over 2-4 samples. Peak normalised to 1.
fn filtered_pulse(width: f64) -> Vec<f64> {
    let fine = 16;
    let sigma = 0.7 * fine as f64;
    let len = (width.ceil() as usize + 8) * fine;
    let offset = 4 * fine;
    let contact: Vec<f64> = (0..len)
        .map(|k| {
            let t = (k as f64 - offset as f64) / fine as f64;
            if (0.0..width).contains(&t) {
                (std::f64::consts::PI * t / width).sin()
            } else {
                0.0
            }
        })
        .collect();
    let smoothed: Vec<f64> = (0..len)
        .map(|k| {
            contact
                .iter()
                .enumerate()
                .map(|(j, c)| c * (-((k as f64 - j as f64) / sigma).powi(2) / 2.0).exp())
                .sum::<f64>()
        })
        .collect();
    let out: Vec<f64> = smoothed.iter().step_by(fine).copied().collect();
    let peak = out.iter().copied().fold(0.0, f64::max);
    out.iter().map(|v| v / peak).collect()
}

/// A continuous hammer record at 25.6 kS/s: `pulses` (shape, sample where it starts, scale)
/// on the force channel with its noise, the accelerations of a 2-DOF structure (modes near
/// 139 and 364 Hz, 0.5 and 1 % damping: still ringing 0.3 s after a hit) with 1e-3 m/s^2 of
/// noise.
fn hammer_record(n: usize, pulses: &[(&[f64], usize, f64)], seed: u64) -> Recording {
    hammer_record_with(n, pulses, seed, FORCE_NOISE_N, 1e-3)
}

/// [`hammer_record`] with the force and acceleration noise (rms) given.
fn hammer_record_with(
    n: usize,
    pulses: &[(&[f64], usize, f64)],
    seed: u64,
    force_noise: f64,
    acc_noise: f64,
) -> Recording {
    let mut rng = Rng::new(seed);
    let mut clean = vec![0.0; n];
    for (shape, at, scale) in pulses {
        for (k, v) in shape.iter().enumerate() {
            if let Some(s) = clean.get_mut(at + k) {
                *s += scale * v;
            }
        }
    }
    let sys = spring_mass_chain(&[1.0, 1.0], &[2.0e6, 2.0e6], None)
        .unwrap()
        .with_modal_damping(&[0.005, 0.01])
        .unwrap();
    let x = forced_response(
        &sys,
        0,
        &clean,
        FS_HAMMER,
        &[0, 1],
        ResponseKind::Acceleration,
    )
    .unwrap();
    let force: Vec<f64> = clean
        .iter()
        .map(|v| v + force_noise * rng.normal())
        .collect();
    let acc = |x: &[f64], rng: &mut Rng| -> Vec<f64> {
        x.iter().map(|v| v + acc_noise * rng.normal()).collect()
    };
    let a1 = acc(&x[0], &mut rng);
    let a2 = acc(&x[1], &mut rng);
    Recording::new(
        FS_HAMMER,
        vec![
            Channel::new("force", "N", force),
            Channel::new("acc1", "m/s^2", a1),
            Channel::new("acc2", "m/s^2", a2),
        ],
        Source::default(),
    )
    .unwrap()
}

/// An FRF outcome in a few words (the whole result is too long for a panic message).
fn summary(r: &Result<frf::FrfResult, FrfError>) -> String {
    match r {
        Ok(r) => format!(
            "Ok: {} lines, frame {} samples, hits {:?}",
            r.frequency_hz.len(),
            r.settings.frame_len,
            r.hits
                .iter()
                .map(|h| (h.start_s, &h.reason))
                .collect::<Vec<_>>()
        ),
        Err(e) => format!("Err: {e}"),
    }
}

fn five_hits(shape: &[f64], first: usize, spacing: usize, scale: f64) -> Vec<(&[f64], usize, f64)> {
    (0..5)
        .map(|k| (shape, first + k * spacing, scale * (1.0 + 0.04 * k as f64)))
        .collect()
}

fn assert_five_clean_hits(r: &frf::FrfResult, spacing: usize, first: usize, what: &str) {
    assert_eq!(r.hits.len(), 5, "{what}: {:?}", r.hits);
    for (k, h) in r.hits.iter().enumerate() {
        assert!(
            h.accepted,
            "{what}: hit {k} rejected: {} {}",
            h.reason, h.detail
        );
        // The frame starts before the pulse (the pre-trigger), never inside another pulse.
        let pulse_s = (first + k * spacing) as f64 / FS_HAMMER;
        assert!(h.start_s <= pulse_s, "{what}: hit {k} at {} s", h.start_s);
        assert!(
            h.start_s > pulse_s - 0.05 * spacing as f64 / FS_HAMMER - 1e-9,
            "{what}: hit {k} at {} s",
            h.start_s
        );
    }
    // A frame of at least 10 ms and 64 lines, never more than the hit spacing.
    assert!(
        r.frequency_hz.len() >= 64,
        "{what}: {} lines",
        r.frequency_hz.len()
    );
    assert!(r.settings.frame_len as f64 / FS_HAMMER >= 0.01);
    assert!(r.settings.frame_len <= spacing);
    assert_eq!(r.averages, 5);
}

#[test]
fn real_hammer_pulses_with_sensor_noise_between_them_are_five_hits() {
    // 0.3 s of the force sensor's noise between hits (the responses are still ringing).
    let spacing = (0.3 * FS_HAMMER) as usize;
    let filtered = filtered_pulse(5.0);
    for (shape, scale, what) in [
        (&REAL_PULSE_N[..], 1.0, "quoted pulse"),
        (&filtered[..], 85.0, "filtered half-sine"),
    ] {
        let first = 2000;
        let rec = hammer_record(
            5 * spacing + first,
            &five_hits(shape, first, spacing, scale),
            3,
        );
        let r = frf::estimate(
            &rec,
            &FrfConfig::new("force", frf::OutputSelection::channels(["acc1", "acc2"])),
        )
        .unwrap();
        assert_five_clean_hits(&r, spacing, first, what);
    }
}

#[test]
fn back_to_back_hits_are_not_their_own_double_hits() {
    // Five 1 s stretches, each hit 0.86 ms (22 samples) after the start of its stretch.
    let spacing = FS_HAMMER as usize;
    let filtered = filtered_pulse(5.0);
    for (shape, scale, what) in [
        (&REAL_PULSE_N[..], 1.0, "quoted pulse"),
        (&filtered[..], 85.0, "filtered half-sine"),
    ] {
        let rec = hammer_record(5 * spacing, &five_hits(shape, 22, spacing, scale), 4);
        let r = frf::estimate(
            &rec,
            &FrfConfig::new("force", frf::OutputSelection::channels(["acc1"])),
        )
        .unwrap();
        assert_five_clean_hits(&r, spacing, 22, what);
    }
}

#[test]
fn a_true_double_hit_4_ms_later_at_60_percent_is_still_rejected() {
    let spacing = (0.3 * FS_HAMMER) as usize;
    let first = 2000;
    let mut pulses = five_hits(&REAL_PULSE_N, first, spacing, 1.0);
    let bounce = first + 2 * spacing + (0.004 * FS_HAMMER) as usize;
    pulses.push((&REAL_PULSE_N, bounce, 0.6 * 1.08));
    let rec = hammer_record(5 * spacing + first, &pulses, 5);
    let r = frf::estimate(
        &rec,
        &FrfConfig::new("force", frf::OutputSelection::channels(["acc1"])),
    )
    .unwrap();
    assert_eq!(r.hits.len(), 5, "{:?}", r.hits);
    let bad: Vec<usize> = (0..5).filter(|k| !r.hits[*k].accepted).collect();
    assert_eq!(bad, vec![2], "{:?}", r.hits);
    assert_eq!(r.hits[2].reason, "double-hit");
    assert!(r.hits[2].detail.contains("60 %"), "{}", r.hits[2].detail);
    assert!(
        r.hits[2].detail.contains("0.0040 s"),
        "{}",
        r.hits[2].detail
    );
}

#[test]
fn a_small_bounce_below_the_double_hit_threshold_is_accepted() {
    // 3 % of the first pulse: below the 5 % double-hit threshold.
    let spacing = (0.3 * FS_HAMMER) as usize;
    let first = 2000;
    let mut pulses = five_hits(&REAL_PULSE_N, first, spacing, 1.0);
    pulses.push((&REAL_PULSE_N, first + spacing + 100, 0.03));
    let rec = hammer_record(5 * spacing + first, &pulses, 6);
    let r = frf::estimate(
        &rec,
        &FrfConfig::new("force", frf::OutputSelection::channels(["acc1"])),
    )
    .unwrap();
    assert_five_clean_hits(&r, spacing, first, "small bounce");
}

#[test]
fn frames_too_short_or_longer_than_the_record_are_errors() {
    let spacing = (0.3 * FS_HAMMER) as usize;
    let first = 2000;
    let rec = hammer_record(
        5 * spacing + first,
        &five_hits(&REAL_PULSE_N, first, spacing, 1.0),
        7,
    );
    for frame_s in [0.002, 0.004] {
        let mut cfg = FrfConfig::new("force", frf::OutputSelection::channels(["acc1"]));
        cfg.frame_s = Some(frame_s);
        match frf::estimate(&rec, &cfg) {
            Err(FrfError::BadSetting(msg)) => {
                assert!(msg.contains("frame"), "{msg}");
                assert!(msg.contains("lines") || msg.contains("ms"), "{msg}");
            }
            other => panic!(
                "a {frame_s} s frame must be refused, got {:?}",
                summary(&other)
            ),
        }
    }
    let mut cfg = FrfConfig::new("force", frf::OutputSelection::channels(["acc1"]));
    cfg.frame_s = Some(100.0);
    match frf::estimate(&rec, &cfg) {
        Err(FrfError::BadSetting(msg)) => assert!(msg.contains("longer than the record"), "{msg}"),
        other => panic!(
            "a frame longer than the record must be refused, got {:?}",
            summary(&other)
        ),
    }
}

#[test]
fn the_same_file_given_twice_is_said_to_be_the_same_file() {
    let spacing = (0.3 * FS_HAMMER) as usize;
    let rec = hammer_record(spacing, &[(&REAL_PULSE_N, 500, 1.0)], 8);
    let recs = vec![rec.clone(), rec];
    match frf::estimate_hits(
        &recs,
        &FrfConfig::new("force", frf::OutputSelection::channels(["acc1"])),
    ) {
        Err(FrfError::BadSetting(msg)) => assert!(msg.contains("same"), "{msg}"),
        other => panic!(
            "the same record twice must be refused, got {:?}",
            summary(&other)
        ),
    }
}

#[test]
fn the_real_analyser_pulse_is_still_one_hit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real/vtb_analyzer_impact/case1_time.csv");
    let rec = modalkit::io::read(&path, &modalkit::io::ReadOptions::default())
        .unwrap()
        .0;
    let r = frf::estimate(
        &rec,
        &FrfConfig::new("chan1", frf::OutputSelection::channels(["chan2"])),
    )
    .unwrap();
    assert_eq!(r.hits.len(), 1);
    assert!(r.hits[0].accepted);
    assert_eq!(r.hits[0].start_s, 0.0);
}

// ---- Mode candidates and the headline damping ----------------------------------------------

use modalkit::modal::{self, FrfForm, ModalFrf, PickConfig, ZetaMethod};
use modalkit::model::synth::{Acquisition, HammerTest, hammer};

fn frf_outputs(r: &frf::FrfResult) -> Vec<ModalFrf> {
    r.outputs
        .iter()
        .map(|o| {
            ModalFrf::new(
                o.name.clone(),
                o.form.unwrap_or(FrfForm::Accelerance),
                o.h1.clone(),
            )
            .with_coherence(o.coherence.clone())
        })
        .collect()
}

/// The example data's 3-DOF chain (masses 2, 1.5, 1 kg; springs 1.2e5, 8e4, 5e4 N/m, fixed-free:
/// modes near 19.2, 43.3 and 61.2 Hz) hit 5 times with 0.2 % noise (0.2 N on 100 N hits; 0.1
/// m/s^2, 0.2 % of the responses' peak), and a loose fixture that rattles near one
/// accelerometer after every hit, at a slightly different frequency (8.0-8.3 Hz) and delay each
/// time: an 8.15 Hz peak in the FRF that is not a mode of the structure.
const BURST_AMPLITUDE: f64 = 1.0;

fn disturbed_hammer_test() -> (modalkit::model::synth::Synthesized, Recording) {
    let sys = spring_mass_chain(&[2.0, 1.5, 1.0], &[1.2e5, 8e4, 5e4], None)
        .unwrap()
        .with_modal_damping(&[0.02, 0.015, 0.01])
        .unwrap();
    let test = HammerTest {
        fs: 1024.0,
        response_dofs: vec![0, 1, 2],
        hits: 5,
        pulse_duration_s: 0.006,
        force: Acquisition {
            noise_rms: 0.2,
            ..Acquisition::default()
        },
        response: Acquisition {
            noise_rms: 0.1,
            ..Acquisition::default()
        },
        seed: 11,
        ..HammerTest::default()
    };
    let s = hammer(&sys, &test).unwrap();
    let mut rec = s.recording.clone();
    let fs = rec.sample_rate_hz;
    // After each hit a loose fixture near the third accelerometer rattles: 8.0-8.3 Hz, from a
    // delay that differs from hit to hit (so only partly coherent with the force).
    let rattles = [
        (7.95, 0.0),
        (8.4, 0.05),
        (8.1, 0.02),
        (8.3, 0.06),
        (8.0, 0.03),
    ];
    for (hit, (f, delay)) in s.truth.hits.iter().zip(rattles) {
        let t0 = hit.start_s + delay;
        for (n, v) in rec.channels[3].samples.iter_mut().enumerate() {
            let t = n as f64 / fs - t0;
            if t >= 0.0 {
                *v +=
                    BURST_AMPLITUDE * (-t / 0.8).exp() * (2.0 * std::f64::consts::PI * f * t).sin();
            }
        }
    }
    (s, rec)
}

#[test]
fn a_disturbance_peak_is_a_rejected_candidate_not_a_mode() {
    let (s, rec) = disturbed_hammer_test();
    let r = frf::estimate(&rec, &FrfConfig::new("force", frf::OutputSelection::All)).unwrap();
    let picked =
        modal::pick_modes(&r.frequency_hz, &frf_outputs(&r), &PickConfig::default()).unwrap();
    // Before the quality gates it was a fourth mode (coherence 0.62, above the detection's
    // 0.6; single-mode misfit 19 %).
    let found: Vec<f64> = picked.modes.iter().map(|m| m.frequency_hz).collect();
    let truth: Vec<f64> = s
        .truth
        .modes
        .iter()
        .map(|m| m.natural_frequency_hz)
        .collect();
    assert_eq!(
        found.len(),
        3,
        "modes {found:?}, truth {truth:?}, candidates {:?}",
        picked.candidates
    );
    for (f, t) in found.iter().zip(&truth) {
        assert!((f - t).abs() < 0.01 * t, "{f} vs {t}");
    }
    let spurious: Vec<_> = picked
        .candidates
        .iter()
        .filter(|c| (c.frequency_hz - 8.15).abs() < 0.3)
        .collect();
    assert_eq!(spurious.len(), 1, "{:?}", picked.candidates);
    assert_eq!(spurious[0].code, "quality-gates", "{:?}", spurious[0]);
    assert!(
        spurious[0].reason.contains("misfit"),
        "{}",
        spurious[0].reason
    );
    assert!(picked.warnings.iter().any(|w| w.code == "peaks-not-modes"));
}

#[test]
fn the_clean_3dof_test_keeps_all_three_modes_and_no_gated_peak() {
    let sys = spring_mass_chain(&[1.0, 1.0, 1.0], &[1e4, 1e4, 1e4], None)
        .unwrap()
        .with_modal_damping(&[0.02])
        .unwrap();
    for seed in 0..4 {
        let test = HammerTest {
            fs: 1000.0,
            response_dofs: vec![0, 1, 2],
            force: Acquisition {
                noise_rms: 0.2,
                ..Acquisition::default()
            },
            response: Acquisition {
                noise_rms: 0.2,
                ..Acquisition::default()
            },
            seed,
            ..HammerTest::default()
        };
        let s = hammer(&sys, &test).unwrap();
        let r = frf::estimate(
            &s.recording,
            &FrfConfig::new("force", frf::OutputSelection::All),
        )
        .unwrap();
        let picked =
            modal::pick_modes(&r.frequency_hz, &frf_outputs(&r), &PickConfig::default()).unwrap();
        assert_eq!(
            picked.modes.len(),
            3,
            "seed {seed}: {:?}",
            picked.candidates
        );
        assert!(
            picked.gated.is_empty(),
            "seed {seed}: {:?}",
            picked.candidates
        );
        // The headline damping is the fit here, within 8 % of the truth (the frame cuts the
        // 7 Hz mode's decay); half-power is beside it.
        for (m, t) in picked.modes.iter().zip(&s.truth.modes) {
            let z = m.zeta.unwrap();
            let zt = t.zeta.unwrap();
            assert_eq!(
                m.zeta_method,
                ZetaMethod::SdofFit,
                "seed {seed}: {}",
                m.zeta_why
            );
            assert!((z - zt).abs() < 0.08 * zt, "seed {seed}: zeta {z} vs {zt}");
            assert!(m.zeta_half_power.is_some());
        }
    }
}

#[test]
fn the_headline_damping_of_the_example_data_is_the_fit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/hammer_3dof.csv");
    let rec = modalkit::io::read(&path, &modalkit::io::ReadOptions::default())
        .unwrap()
        .0;
    let r = frf::estimate(
        &rec,
        &FrfConfig::new(
            "force",
            frf::OutputSelection::channels(["acc1", "acc2", "acc3"]),
        ),
    )
    .unwrap();
    let picked =
        modal::pick_modes(&r.frequency_hz, &frf_outputs(&r), &PickConfig::default()).unwrap();
    // Truth: data/example_truth.json (0.020, 0.015, 0.010).
    let truth = [0.020, 0.015, 0.010];
    assert_eq!(picked.modes.len(), 3);
    for (m, zt) in picked.modes.iter().zip(truth) {
        let z = m.zeta.unwrap();
        assert_eq!(m.zeta_method, ZetaMethod::SdofFit, "{}", m.zeta_why);
        assert!((z - zt).abs() < 0.01 * zt, "headline zeta {z} vs {zt}");
        // The half-power value is still there, beside it (and further off).
        let hp = m.zeta_half_power.unwrap();
        assert!(
            (hp - zt).abs() > (z - zt).abs(),
            "half-power {hp}, fit {z}, truth {zt}"
        );
    }
}

// --- the checks on realistic records: hum beside a decaying mode, flat noise floors, aliasing ---

use modalkit::sampling::{CheckConfig, CheckReport, FindingValues, check_recording, codes};
use modalkit::spectral::{WelchConfig, welch};

/// The steel cantilever's free decay: 50 s at 1651.6 S/s, struck once at 0.5 s. Bending modes
/// at 18.75, 117.5 and 329 Hz (the cantilever's 1 : 6.27 : 17.5 ratios; 0.4, 0.2 and 0.15 %
/// damping), accelerometer noise 0.01 m/s^2 rms, and `hum` m/s^2 of a steady 120 Hz line
/// (2 x 60 Hz). With `mode_hz` the second mode sits there instead of at 117.5 Hz.
fn cantilever(hum: f64, mode_hz: f64, seed: u64) -> Recording {
    use std::f64::consts::PI;
    let fs = 1651.6;
    let n = (50.0 * fs) as usize;
    let mut rng = Rng::new(seed);
    let modes = [
        (18.75, 0.5, 0.004),
        (mode_hz, 2.0, 0.002),
        (329.0, 1.0, 0.0015),
    ];
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            let mut v = 0.01 * rng.normal() + hum * (2.0 * PI * 120.0 * t + 0.3).sin();
            if t >= 0.5 {
                let tt = t - 0.5;
                for (f, a, zeta) in modes {
                    let wn = 2.0 * PI * f;
                    v += a * (-zeta * wn * tt).exp() * (wn * (1.0 - zeta * zeta).sqrt() * tt).sin();
                }
            }
            v
        })
        .collect();
    Recording::new(fs, vec![Channel::new("acc", "m/s^2", x)], Source::default()).unwrap()
}

/// dB by which the PSD at `f` stands above the noise floor (the median level over 150-300 Hz,
/// clear of the modes) in every 5 s stretch of `x` (Welch, 4096 samples per segment).
fn stands_above_floor_db(x: &[f64], fs: f64, f: f64) -> Vec<f64> {
    let stretch = (5.0 * fs) as usize;
    x.chunks_exact(stretch)
        .map(|part| {
            let p = welch(part, fs, &WelchConfig::new(4096)).unwrap();
            let df = p.frequency_hz[1];
            let k = (f / df).round() as usize;
            let peak = p.values[k - 1..=k + 1].iter().copied().fold(0.0, f64::max);
            let mut floor: Vec<f64> = p
                .frequency_hz
                .iter()
                .zip(&p.values)
                .filter(|(fr, _)| (150.0..300.0).contains(*fr))
                .map(|(_, v)| *v)
                .collect();
            floor.sort_by(f64::total_cmp);
            10.0 * (peak / floor[floor.len() / 2]).log10()
        })
        .collect()
}

fn check(rec: &Recording) -> CheckReport {
    check_recording(rec, &CheckConfig::default(), &[]).unwrap()
}

fn codes_of(r: &CheckReport) -> Vec<String> {
    r.findings.iter().map(|f| f.code.clone()).collect()
}

#[test]
fn steady_120_hz_hum_beside_a_decaying_117_5_hz_mode_is_found() {
    let rec = cantilever(0.009, 117.5, 11);
    let fs = rec.sample_rate_hz;
    // The record has the stated properties: 120 Hz stands about 27 dB above the floor in every
    // 5 s stretch (more in the first, where the mode's skirt adds to it), and the 117.5 Hz mode
    // rings far above the line for the first seconds.
    let above = stands_above_floor_db(&rec.channels[0].samples, fs, 120.0);
    assert_eq!(above.len(), 10);
    assert!(above.iter().all(|d| *d >= 25.0), "{above:?}");
    assert!(
        above[1..].iter().all(|d| (25.0..29.0).contains(d)),
        "{above:?}"
    );
    let mode = stands_above_floor_db(&rec.channels[0].samples, fs, 117.5);
    assert!(mode[0] > above[0] + 20.0, "{mode:?}");
    let report = check(&rec);
    let hum: Vec<_> = report.with_code(codes::MAINS_HUM).collect();
    assert_eq!(hum.len(), 1, "{:?}", report.findings);
    let FindingValues::Mains(v) = &hum[0].values else {
        panic!("{:?}", hum[0].values)
    };
    assert_eq!(v.mains_hz, Some(60.0));
    assert_eq!(v.harmonics, [2]);
    let line = v.lines_hz[0];
    assert!((line - 120.0).abs() < 0.2, "{line}");
    // Not steady over the whole record (the mode's decay), steady in most stretches after it.
    let stretches = v.stretches[0].unwrap();
    let steady = v.steady_stretches[0].unwrap();
    assert_eq!(stretches, 10);
    assert!(steady >= 8, "{steady} of {stretches}");
    // Nothing else: the record is clean otherwise.
    assert_eq!(
        codes_of(&report),
        vec![codes::MAINS_HUM],
        "{:?}",
        report.findings
    );
}

#[test]
fn a_lightly_damped_mode_struck_once_on_a_mains_harmonic_is_not_hum() {
    // The same cantilever with its second mode at 120 Hz and no hum: the mode rings after the
    // impact and is gone from the later stretches.
    let rec = cantilever(0.0, 120.0, 12);
    let report = check(&rec);
    assert!(
        report.with_code(codes::MAINS_HUM).next().is_none(),
        "{:?}",
        report.findings
    );
}

/// Median PSD level (Welch, 4096 samples) over `lo..hi` Hz relative to the PSD's highest
/// level, dB.
fn band_level_db(x: &[f64], fs: f64, lo: f64, hi: f64) -> f64 {
    let p = welch(x, fs, &WelchConfig::new(4096)).unwrap();
    let peak = p.values.iter().skip(1).copied().fold(0.0, f64::max);
    let mut v: Vec<f64> = p
        .frequency_hz
        .iter()
        .zip(&p.values)
        .filter(|(f, _)| (lo..hi).contains(*f))
        .map(|(_, v)| *v)
        .collect();
    v.sort_by(f64::total_cmp);
    10.0 * (v[v.len() / 2] / peak).log10()
}

#[test]
fn a_flat_sensor_noise_floor_up_to_nyquist_is_not_aliasing() {
    // Five hits 1 s apart at 25.6 kS/s with a 1.2 ms contact (its spectrum falls to the floor
    // by 1 kHz), the force sensor's noise making a floor flat from 1 kHz to fs/2 about 31 dB
    // below the force spectrum's peak; accelerometers whose noise floor holds most of their
    // power (the old rule's "12 % of the power in the top of the band").
    let pulse = filtered_pulse(0.0012 * FS_HAMMER);
    let spacing = FS_HAMMER as usize;
    let rec = hammer_record_with(
        5 * spacing,
        &five_hits(&pulse, 2000, spacing, 85.0),
        21,
        0.32,
        15.0,
    );
    let fs = rec.sample_rate_hz;
    let force = &rec.channels[0].samples;
    let floor = band_level_db(force, fs, 1000.0, 12800.0);
    let top = band_level_db(force, fs, 10240.0, 12800.0);
    let mid = band_level_db(force, fs, 3000.0, 6000.0);
    assert!((-34.0..-28.0).contains(&floor), "force floor {floor} dB");
    assert!(
        (top - mid).abs() < 1.0,
        "flat: top {top} dB, middle {mid} dB"
    );
    let report = check(&rec);
    assert!(
        report
            .with_code(codes::ENERGY_NEAR_NYQUIST)
            .next()
            .is_none(),
        "{:?}",
        report.findings
    );
    // The raw share of the top band is large on the accelerometers (their floor is most of
    // their power): that alone used to be taken for aliasing.
    let raw = report
        .measures
        .iter()
        .map(|m| m.top_band_share.unwrap())
        .fold(0.0, f64::max);
    assert!(raw > 0.1, "largest raw top-band share {raw}");
    assert!(report.findings.is_empty(), "{:?}", codes_of(&report));
}

/// A 120 Hz and a 150 Hz tone (with a little noise) sampled at 3200 S/s and decimated to
/// 200 S/s by keeping every 16th sample, without a filter: they fold to 80 and 50 Hz.
fn aliased_two_tones(seconds: f64, seed: u64) -> Recording {
    use std::f64::consts::PI;
    let mut rng = Rng::new(seed);
    let fine = 3200.0;
    let x: Vec<f64> = (0..(seconds * fine) as usize)
        .step_by(16)
        .map(|i| {
            let t = i as f64 / fine;
            (2.0 * PI * 120.0 * t + 0.4).sin()
                + 0.8 * (2.0 * PI * 150.0 * t + 1.1).sin()
                + 1e-3 * rng.normal()
        })
        .collect();
    Recording::new(200.0, vec![Channel::new("acc", "g", x)], Source::default()).unwrap()
}

#[test]
fn a_truly_aliased_record_is_still_flagged() {
    let report = check(&aliased_two_tones(20.0, 22));
    let f = report
        .with_code(codes::ENERGY_NEAR_NYQUIST)
        .next()
        .unwrap_or_else(|| panic!("{:?}", report.findings));
    // The 80 Hz alias (of 120 Hz) stands far above the floor in the top of the band.
    let FindingValues::NearNyquist(v) = &f.values else {
        panic!("{:?}", f.values)
    };
    let lines = &v.lines_hz;
    assert!(lines.iter().any(|l| (l - 80.0).abs() < 0.5), "{lines:?}");
    assert!(v.top_band_excess_share > 0.1, "{v:?}");
    assert!(f.message.contains("120"), "{}", f.message);
}

// --- wrong or useless diagnoses, refused settings, plots (issue 13 items 5 and 7) ------------

#[path = "common/mod.rs"]
mod common;

fn write_csv(dir: &std::path::Path, name: &str, rec: &Recording) -> std::path::PathBuf {
    let path = dir.join(name);
    let mut file = std::fs::File::create(&path).unwrap();
    modalkit::io::write_csv(rec, &mut file).unwrap();
    path
}

#[test]
fn damping_on_a_steady_sine_says_it_does_not_decay_not_overdamped() {
    use std::f64::consts::PI;
    let fs = 1000.0;
    let mut rng = Rng::new(31);
    // A 20 Hz sine at constant amplitude with 1 % noise, 8 s (the largest excursion falls
    // anywhere in it).
    let x: Vec<f64> = (0..8000)
        .map(|i| (2.0 * PI * 20.0 * i as f64 / fs).sin() + 0.01 * rng.normal())
        .collect();
    let rec = Recording::new(fs, vec![Channel::new("acc", "g", x)], Source::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = write_csv(dir.path(), "sine.csv", &rec);
    let out = common::modalkit(&["damping", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("the amplitude does not decay"), "{err}");
    assert!(err.contains("not a free decay"), "{err}");
    assert!(!err.contains("overdamped"), "{err}");
    assert!(err.contains("hint:"), "{err}");
}

/// An 8-bit PCM WAV of `x` (values in -1..1 of full scale).
fn wav8(path: &std::path::Path, fs: u32, x: &[f64]) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: fs,
        bits_per_sample: 8,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    for v in x {
        w.write_sample((v * 128.0).round().clamp(-128.0, 127.0) as i8)
            .unwrap();
    }
    w.finalize().unwrap();
}

#[test]
fn an_8_bit_sine_at_half_scale_is_not_clipped_but_one_at_full_scale_is() {
    use std::f64::consts::PI;
    let dir = tempfile::tempdir().unwrap();
    let fs = 8000;
    for (f, amplitude, clipped) in [(5.0, 0.5, false), (100.0, 0.5, false), (5.0, 1.3, true)] {
        let x: Vec<f64> = (0..16000)
            .map(|i| amplitude * (2.0 * PI * f * i as f64 / fs as f64).sin())
            .collect();
        let path = dir.path().join(format!("sine_{f}_{amplitude}.wav"));
        wav8(&path, fs, &x);
        let p = path.to_str().unwrap();
        let check = common::modalkit(&["check", p, "--json"]);
        let doc: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
        let found = doc["findings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f["code"] == "clipping");
        assert_eq!(found, clipped, "{f} Hz at {amplitude}: {}", doc["findings"]);
        let info = common::modalkit(&["info", p, "--json"]);
        let doc: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
        let n = doc["channels"][0]["clipped_samples"].as_u64().unwrap();
        assert_eq!(n > 0, clipped, "{f} Hz at {amplitude}: {n} clipped");
    }
}

#[test]
fn a_name_several_channels_carry_is_an_error_listing_them_and_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dup.csv");
    let mut text = String::from("time[s],acc[g],acc[m/s^2],acc[g]\n");
    for i in 0..2000 {
        let t = i as f64 / 1000.0;
        let v = (2.0 * std::f64::consts::PI * 30.0 * t).sin();
        text.push_str(&format!("{t},{v},{},{}\n", 9.81 * v, 0.5 * v));
    }
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    // A unit that tells them apart chooses; the one in m/s^2 is the second channel.
    let out = common::modalkit(&["psd", p, "--channel", "acc[m/s^2]", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["channels"][0]["channel_unit"], "m/s^2");
    let warnings: Vec<&str> = doc["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(
        warnings.contains(&"duplicate-channel-names"),
        "{warnings:?}"
    );
    // A name alone, or a unit two of them share, is ambiguous: an error naming both.
    for sel in ["acc", "acc [g]"] {
        let out = common::modalkit(&["psd", p, "--channel", sel]);
        assert_eq!(out.status.code(), Some(2), "{sel}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains("ambiguous"),
            "{err}"
        );
        assert!(err.contains("channel 1 (acc [g])") && err.contains("channel 3 (acc [g])"));
        assert!(err.contains("hint:"), "{err}");
    }
    // By number it is not ambiguous.
    assert!(
        common::modalkit(&["psd", p, "--channel", "3"])
            .status
            .success()
    );
}

#[test]
fn settings_that_cannot_give_a_finite_result_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rec = cantilever(0.0, 117.5, 41);
    let short = Recording::new(
        rec.sample_rate_hz,
        vec![Channel::new(
            "acc",
            "m/s^2",
            rec.channels[0].samples[..8000].to_vec(),
        )],
        Source::default(),
    )
    .unwrap();
    let path = write_csv(dir.path(), "acc.csv", &short);
    let p = path.to_str().unwrap();
    for (args, flag) in [
        (vec!["info", p, "--scale", "1e308"], "--scale"),
        (vec!["psd", p, "--nperseg", "1"], "--nperseg"),
        (vec!["psd", p, "--fs", "1e300"], "--fs"),
        (vec!["info", p, "--fs", "1e300"], "--fs"),
    ] {
        let out = common::modalkit(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with(&format!("error: {flag}")),
            "{args:?}: {err}"
        );
        assert!(err.contains("hint:"), "{err}");
    }
    // Large but finite settings still work, and their results are finite.
    let out = common::modalkit(&["info", p, "--scale", "1e100", "--json"]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["channels"][0]["rms"].as_f64().unwrap().is_finite());
    assert!(
        doc["warnings"].as_array().unwrap().is_empty(),
        "{}",
        doc["warnings"]
    );
}

#[test]
fn non_finite_values_in_a_result_get_a_warning() {
    // Samples near the double-precision maximum: their mean and rms overflow.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.csv");
    let mut text = String::from("time[s],x\n");
    for i in 0..100 {
        text.push_str(&format!(
            "{},{}\n",
            i as f64 / 100.0,
            if i % 2 == 0 { 1.7e308 } else { 1.6e308 }
        ));
    }
    std::fs::write(&path, text).unwrap();
    let out = common::modalkit(&["info", path.to_str().unwrap(), "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let codes: Vec<&str> = doc["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"non-finite-result"), "{}", doc["warnings"]);
}

/// The `<text>` contents of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// `(x, y, width, height)` of every `<rect>` with the given opacity.
fn svg_rects(svg: &str, opacity: &str) -> Vec<(f64, f64, f64, f64)> {
    let attr = |tag: &str, name: &str| -> Option<f64> {
        let key = format!(" {name}=\"");
        let start = tag.find(&key)? + key.len();
        tag[start..start + tag[start..].find('"')?].parse().ok()
    };
    svg.split("<rect")
        .skip(1)
        .filter_map(|t| {
            let tag = &t[..t.find('>')?];
            if !tag.contains(&format!("opacity=\"{opacity}\"")) {
                return None;
            }
            Some((
                attr(tag, "x")?,
                attr(tag, "y")?,
                attr(tag, "width")?,
                attr(tag, "height")?,
            ))
        })
        .collect()
}

/// The points of every `<polyline>` and the centres of every `<circle>`.
fn svg_points(svg: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for t in svg.split("<polyline").skip(1) {
        if let Some(start) = t.find("points=\"") {
            let rest = &t[start + 8..];
            for pair in rest[..rest.find('"').unwrap()].split_whitespace() {
                if let Some((x, y)) = pair.split_once(',') {
                    out.push((x.parse().unwrap(), y.parse().unwrap()));
                }
            }
        }
    }
    for t in svg.split("<circle").skip(1) {
        let num = |k: &str| -> f64 {
            let s = t.find(k).unwrap() + k.len();
            t[s..s + t[s..].find('"').unwrap()].parse().unwrap()
        };
        out.push((num("cx=\""), num("cy=\"")));
    }
    out
}

#[test]
fn alias_plot_ticks_are_round_and_its_legends_cover_no_data() {
    let dir = tempfile::tempdir().unwrap();
    for (f, fs) in [("3", "5"), ("120", "200"), ("7", "5")] {
        let svg = dir.path().join(format!("alias_{f}_{fs}.svg"));
        let out = common::modalkit(&[
            "alias",
            "--freq",
            f,
            "--fs",
            fs,
            "--plot",
            svg.to_str().unwrap(),
        ]);
        assert!(out.status.success());
        let text = std::fs::read_to_string(&svg).unwrap();
        // Every numeric label is a round number: no float noise such as -2.22e-16.
        for label in svg_texts(&text) {
            if let Ok(v) = label.parse::<f64>() {
                assert!(!label.contains("e-1"), "{f} Hz at {fs}: tick '{label}'");
                let digits = label.trim_start_matches('-').replace(['.', '-'], "");
                assert!(
                    digits.trim_start_matches('0').len() <= 4 || v.abs() >= 1e4,
                    "{f} Hz at {fs}: tick '{label}'"
                );
            }
        }
        // The legend boxes (white, 85 % opaque) hold no point of any curve or sample.
        let legends = svg_rects(&text, "0.85");
        assert!(!legends.is_empty());
        let points = svg_points(&text);
        for (x, y, w, h) in legends {
            let inside: Vec<_> = points
                .iter()
                .filter(|(px, py)| *px > x && *px < x + w && *py > y && *py < y + h)
                .collect();
            // The legend's own sample line and marker are inside it: at most 2 points each
            // for three entries.
            assert!(
                inside.len() <= 6,
                "{f} Hz at {fs}: {} points under the legend {:?}",
                inside.len(),
                (x, y, w, h)
            );
        }
    }
}

// --- false alarms and misses over the realistic and real records ------------------------------

/// A record, the finding codes it must give (per channel name, or `*` for any channel) and
/// whether any other finding counts as a false alarm (clean records) or is only reported
/// (real records, whose content nobody here controls).
struct Case {
    name: String,
    rec: Recording,
    must: Vec<(&'static str, &'static str)>,
    clean: bool,
}

fn real_record(path: &str) -> Recording {
    let p = common::root().join("tests/data/real").join(path);
    modalkit::io::read(&p, &modalkit::io::ReadOptions::default())
        .unwrap()
        .0
}

fn cases() -> Vec<Case> {
    let spacing = (0.3 * FS_HAMMER) as usize;
    let pulse = filtered_pulse(0.0012 * FS_HAMMER);
    let mut clipped = cantilever(0.0, 117.5, 52);
    for v in &mut clipped.channels[0].samples {
        *v = v.clamp(-1.2, 1.2);
    }
    let case = |name: &str, rec, must, clean| Case {
        name: name.to_string(),
        rec,
        must,
        clean,
    };
    vec![
        case(
            "hammer, quoted real pulses, 0.3 s apart",
            hammer_record(
                6 * spacing,
                &five_hits(&REAL_PULSE_N, 2000, spacing, 1.0),
                51,
            ),
            vec![],
            true,
        ),
        case(
            "hammer, filtered half-sines, 1 s apart",
            hammer_record(
                5 * FS_HAMMER as usize,
                &five_hits(&filtered_pulse(5.0), 22, FS_HAMMER as usize, 85.0),
                53,
            ),
            vec![],
            true,
        ),
        case(
            "hammer, flat force floor at -31 dB and noisy accelerometers",
            hammer_record_with(
                5 * FS_HAMMER as usize,
                &five_hits(&pulse, 2000, FS_HAMMER as usize, 85.0),
                21,
                0.32,
                15.0,
            ),
            vec![],
            true,
        ),
        case(
            "cantilever free decay, no hum",
            cantilever(0.0, 117.5, 54),
            vec![],
            true,
        ),
        case(
            "cantilever, second mode struck once on 120 Hz",
            cantilever(0.0, 120.0, 55),
            vec![],
            true,
        ),
        case(
            "cantilever with 120 Hz hum",
            cantilever(0.009, 117.5, 56),
            vec![(codes::MAINS_HUM, "acc")],
            false,
        ),
        case(
            "cantilever clipped at 1.2 m/s^2",
            clipped,
            vec![(codes::CLIPPING, "acc")],
            false,
        ),
        case(
            "120 + 150 Hz decimated to 200 S/s without a filter",
            aliased_two_tones(20.0, 57),
            // 150 Hz folds onto 50 Hz exactly: a steady line there is hum as far as any
            // record can tell (the aliasing finding names 150 Hz as a source).
            vec![
                (codes::ENERGY_NEAR_NYQUIST, "acc"),
                (codes::MAINS_HUM, "acc"),
            ],
            false,
        ),
        case(
            "real: vtb case1 (analyser impact record)",
            real_record("vtb_analyzer_impact/case1_time.csv"),
            vec![(codes::MAINS_HUM, "chan2")],
            false,
        ),
        case(
            "real: vtb case2 (no pulse)",
            real_record("vtb_analyzer_impact/case2_time.csv"),
            vec![(codes::MAINS_HUM, "chan2")],
            false,
        ),
        case(
            "real: pyuff operational 4 channels",
            real_record("pyuff_operational_4ch/operational_4ch.wav"),
            vec![
                (codes::DC_OFFSET, "ch2"),
                (codes::DC_OFFSET, "ch4"),
                (codes::MAINS_HUM, "*"),
            ],
            false,
        ),
    ]
}

/// The false-alarm count: every clean record gives no finding at all, every record
/// with a known fault (hum, clipping, aliasing; the real records' known hum and offsets) gives
/// it. The counts are printed (`cargo test -- --nocapture`) for the issue note.
#[test]
fn realistic_and_real_records_false_alarms_and_misses() {
    let (mut false_alarms, mut misses, mut clean, mut faulty) = (Vec::new(), Vec::new(), 0, 0);
    for c in cases() {
        let report = check(&c.rec);
        let got: Vec<(String, String)> = report
            .findings
            .iter()
            .map(|f| (f.code.clone(), f.channel.clone().unwrap_or_default()))
            .collect();
        if c.clean {
            clean += 1;
            false_alarms.extend(got.iter().map(|g| format!("{}: {g:?}", c.name)));
        } else {
            faulty += 1;
            for (code, ch) in &c.must {
                if !got
                    .iter()
                    .any(|(g, gc)| g == code && (*ch == "*" || gc == ch))
                {
                    misses.push(format!("{}: no {code} on {ch} (got {got:?})", c.name));
                }
            }
            if !c.name.starts_with("real") {
                // Synthesized faulty records: nothing but the fault.
                false_alarms.extend(
                    got.iter()
                        .filter(|(g, _)| !c.must.iter().any(|(m, _)| m == g))
                        .map(|g| format!("{}: {g:?}", c.name)),
                );
            } else {
                eprintln!("{}: {got:?}", c.name);
            }
        }
    }
    eprintln!(
        "false alarms: {} ({clean} clean and 3 faulty synthesized records); misses: {} \
         ({faulty} records with known faults)",
        false_alarms.len(),
        misses.len()
    );
    assert!(
        false_alarms.is_empty(),
        "false alarms:\n{}",
        false_alarms.join("\n")
    );
    assert!(misses.is_empty(), "misses:\n{}", misses.join("\n"));
}
