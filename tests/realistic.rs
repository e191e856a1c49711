//! Records with the properties of real laboratory records (issue 13): hammer pulses that rise
//! over a few samples after the anti-alias filter, the force sensor's own noise between hits,
//! mains hum beside a decaying mode, flat sensor noise floors, true aliasing, spurious peaks.
//! Each test builds the record from what was measured on the real one and checks that the
//! analysis gives the answer a careful engineer would.

use modalkit::frf::{self, FrfConfig, FrfError};
use modalkit::model::chain::spring_mass_chain;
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
        .map(|v| v + FORCE_NOISE_N * rng.normal())
        .collect();
    let acc = |x: &[f64], rng: &mut Rng| -> Vec<f64> {
        x.iter().map(|v| v + 1e-3 * rng.normal()).collect()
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
        let r = frf::estimate(&rec, &FrfConfig::new("force", "acc1,acc2")).unwrap();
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
        let r = frf::estimate(&rec, &FrfConfig::new("force", "acc1")).unwrap();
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
    let r = frf::estimate(&rec, &FrfConfig::new("force", "acc1")).unwrap();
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
    let r = frf::estimate(&rec, &FrfConfig::new("force", "acc1")).unwrap();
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
        let mut cfg = FrfConfig::new("force", "acc1");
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
    let mut cfg = FrfConfig::new("force", "acc1");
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
    match frf::estimate_hits(&recs, &FrfConfig::new("force", "acc1")) {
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
    let r = frf::estimate(&rec, &FrfConfig::new("chan1", "chan2")).unwrap();
    assert_eq!(r.hits.len(), 1);
    assert!(r.hits[0].accepted);
    assert_eq!(r.hits[0].start_s, 0.0);
}
