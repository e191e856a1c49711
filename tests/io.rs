//! Readers, writers, `modalkit info` and bad input.
//!
//! The sample files in tests/data/wav/ are written once by `generate_sample_files` (run with
//! `cargo test --test io -- --ignored generate_sample_files`) with hound directly, so the reader
//! is checked against files it did not write. tests/data/csv/ holds hand-written CSV variants.

use std::path::{Path, PathBuf};
use std::process::Command;

use modalkit::io::{self, Format, IoError, ReadOptions, WavEncoding};
use modalkit::{Channel, Recording, Source};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn opts() -> ReadOptions {
    ReadOptions::default()
}

/// Sample k of channel c in the generated integer WAVs: the two full-scale codes first, then a
/// spread of codes that visits the whole range.
fn code(bits: u32, c: usize, k: usize) -> i32 {
    let full = 1i64 << (bits - 1);
    let v = match k {
        0 => -full,
        1 => full - 1,
        2 => 0,
        _ => (k as i64 * 7919 + c as i64 * 104_729) % (2 * full) - full,
    };
    v as i32
}

fn float_sample(c: usize, k: usize) -> f32 {
    ((k as f32) * 0.37 + c as f32).sin() * (1.0 + c as f32)
}

/// (file, bits or 0 for float32, channels, rate)
const WAV_SAMPLES: &[(&str, u32, usize, u32)] = &[
    ("pcm8-1ch-8000hz.wav", 8, 1, 8000),
    ("pcm16-2ch-44100hz.wav", 16, 2, 44_100),
    ("pcm24-3ch-51200hz.wav", 24, 3, 51_200),
    ("pcm32-2ch-48000hz.wav", 32, 2, 48_000),
    ("float32-2ch-1280hz.wav", 0, 2, 1280),
];

/// Frames in each generated sample file.
const SAMPLE_FRAMES: usize = 64;

#[test]
#[ignore = "writes the committed sample files; run once by hand"]
fn generate_sample_files() {
    let dir = data("wav");
    std::fs::create_dir_all(&dir).unwrap();
    for &(name, bits, nch, rate) in WAV_SAMPLES {
        let spec = hound::WavSpec {
            channels: nch as u16,
            sample_rate: rate,
            bits_per_sample: if bits == 0 { 32 } else { bits as u16 },
            sample_format: if bits == 0 {
                hound::SampleFormat::Float
            } else {
                hound::SampleFormat::Int
            },
        };
        let mut w = hound::WavWriter::create(dir.join(name), spec).unwrap();
        for k in 0..SAMPLE_FRAMES {
            for c in 0..nch {
                if bits == 0 {
                    w.write_sample(float_sample(c, k)).unwrap();
                } else {
                    w.write_sample(code(bits, c, k)).unwrap();
                }
            }
        }
        w.finalize().unwrap();
    }
    // A crashed acquisition: the header promises 100 frames, the file holds 60 and a half.
    let full = std::fs::read(dir.join("pcm16-2ch-44100hz.wav")).unwrap();
    let header = 44;
    let mut bytes = full[..header].to_vec();
    bytes[40..44].copy_from_slice(&(100u32 * 4).to_le_bytes());
    for k in 0..60 {
        for c in 0..2 {
            bytes.extend_from_slice(&(code(16, c, k) as i16).to_le_bytes());
        }
    }
    bytes.extend_from_slice(&[1, 2]);
    std::fs::write(dir.join("pcm16-2ch-truncated-60of100.wav"), bytes).unwrap();
    // Header only: promises 10 frames, holds none.
    let mut bytes = full[..header].to_vec();
    bytes[40..44].copy_from_slice(&(10u32 * 4).to_le_bytes());
    bytes.push(7);
    std::fs::write(dir.join("pcm16-2ch-truncated-0of10.wav"), bytes).unwrap();
    // 64-bit float, which hound (and modalkit) do not read: header written by hand.
    let mut bytes = Vec::new();
    let data_len = 8u32 * 16;
    bytes.extend_from_slice(b"RIFF");
    bytes.extend_from_slice(&(4 + 8 + 18 + 8 + data_len).to_le_bytes());
    bytes.extend_from_slice(b"WAVEfmt ");
    bytes.extend_from_slice(&18u32.to_le_bytes());
    for v in [3u16, 1] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes.extend_from_slice(&1000u32.to_le_bytes());
    bytes.extend_from_slice(&8000u32.to_le_bytes());
    for v in [8u16, 64, 0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes.extend_from_slice(b"data");
    bytes.extend_from_slice(&data_len.to_le_bytes());
    for k in 0..16 {
        bytes.extend_from_slice(&(k as f64 / 16.0).to_le_bytes());
    }
    std::fs::write(dir.join("float64-1ch-1000hz.wav"), bytes).unwrap();
    // Random bytes with a .wav name, and a binary file with a .csv name (fixed LCG seed).
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut random = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (x >> 33) as u8
    };
    let noise: Vec<u8> = (0..2048).map(|_| random()).collect();
    std::fs::write(dir.join("random-bytes.wav"), &noise).unwrap();
    let noise: Vec<u8> = (0..2048).map(|_| random()).collect();
    std::fs::write(data("csv").join("binary-really.csv"), &noise).unwrap();
}

// ---------------------------------------------------------------- WAV reader on sample files

#[test]
fn reads_every_committed_wav_sample_exactly() {
    for &(name, bits, nch, rate) in WAV_SAMPLES {
        let (rec, warnings) = io::read(&data("wav").join(name), &opts()).unwrap();
        assert!(warnings.is_empty(), "{name}: {warnings:?}");
        assert_eq!(rec.sample_rate_hz, f64::from(rate), "{name}");
        assert_eq!(rec.channels.len(), nch, "{name}");
        assert_eq!(rec.len(), SAMPLE_FRAMES, "{name}");
        assert_eq!(rec.source.format, "wav");
        for (c, ch) in rec.channels.iter().enumerate() {
            assert_eq!(ch.name, format!("ch{}", c + 1));
            for (k, &v) in ch.samples.iter().enumerate() {
                let want = if bits == 0 {
                    f64::from(float_sample(c, k))
                } else {
                    f64::from(code(bits, c, k)) / 2f64.powi(bits as i32 - 1)
                };
                assert_eq!(v, want, "{name} ch{} sample {k}", c + 1);
            }
        }
        if bits > 0 {
            // Full scale is 1.0: the most negative code reads as exactly -1.
            assert_eq!(rec.channels[0].samples[0], -1.0);
        }
    }
}

#[test]
fn extensible_header_is_read() {
    // hound writes WAVE_FORMAT_EXTENSIBLE for more than 2 channels or more than 16 bits.
    let bytes = std::fs::read(data("wav/pcm24-3ch-51200hz.wav")).unwrap();
    assert_eq!(u16::from_le_bytes([bytes[20], bytes[21]]), 0xFFFE);
    let src = io::open(&data("wav/pcm24-3ch-51200hz.wav"), &opts()).unwrap();
    assert!(src.info().source.description.contains("extensible"));
    assert_eq!(src.info().frames_hint, Some(SAMPLE_FRAMES as u64));
}

#[test]
fn wav_scale_names_and_units_apply_per_channel() {
    let o = ReadOptions {
        scale: Some(vec![10.0, -2.0]),
        names: Some(vec!["force".into(), "acc".into()]),
        units: Some(vec!["N".into(), "g".into()]),
        ..opts()
    };
    let (rec, _) = io::read(&data("wav/pcm16-2ch-44100hz.wav"), &o).unwrap();
    assert_eq!(rec.channels[0].label(), "force [N]");
    assert_eq!(rec.channels[1].label(), "acc [g]");
    assert_eq!(rec.channels[0].samples[0], -10.0);
    assert_eq!(rec.channels[1].samples[0], 2.0);
    assert_eq!(
        rec.channel("ACC").unwrap().samples[1],
        -2.0 * 32767.0 / 32768.0
    );
}

#[test]
fn truncated_wav_keeps_complete_frames_and_warns_with_both_counts() {
    let (rec, warnings) = io::read(&data("wav/pcm16-2ch-truncated-60of100.wav"), &opts()).unwrap();
    assert_eq!(rec.len(), 60);
    assert_eq!(
        rec.channels[1].samples[59],
        f64::from(code(16, 1, 59)) / 32768.0
    );
    let w = warnings.iter().find(|w| w.code == "truncated-wav").unwrap();
    assert!(w.message.contains("promises 100 frames"), "{}", w.message);
    assert!(
        w.message.contains("only 60 complete frames"),
        "{}",
        w.message
    );
}

#[test]
fn truncated_wav_without_a_complete_frame_is_an_error() {
    let err = io::read(&data("wav/pcm16-2ch-truncated-0of10.wav"), &opts()).unwrap_err();
    assert!(
        matches!(err, IoError::Truncated { promised: 10, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("not one complete frame"));
}

#[test]
fn float64_wav_is_named_in_the_error() {
    let err = io::read(&data("wav/float64-1ch-1000hz.wav"), &opts()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("IEEE float 64-bit"), "{msg}");
    assert!(msg.contains("32-bit IEEE float"), "{msg}");
    assert!(err.hint().unwrap().contains("sox"));
}

#[test]
fn random_bytes_named_wav_is_not_a_wav() {
    let err = io::read(&data("wav/random-bytes.wav"), &opts()).unwrap_err();
    assert!(err.to_string().contains("not a WAV file"), "{err}");
}

// ---------------------------------------------------------------- the real record

#[test]
fn real_record_csv_and_wav_agree() {
    let dir = data("real/vtb_analyzer_impact");
    let mut csv = io::open(&dir.join("case1_time.csv"), &opts()).unwrap();
    let mut wav = io::open(&dir.join("case1_time.wav"), &opts()).unwrap();
    let a = io::summarize(csv.as_mut()).unwrap();
    let b = io::summarize(wav.as_mut()).unwrap();
    for s in [&a, &b] {
        assert_eq!(s.sample_rate_hz, 1280.0);
        assert_eq!(s.samples, 4096);
        assert_eq!(s.duration_s, 3.2);
        assert_eq!(s.channels.len(), 2);
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    }
    assert_eq!(a.format, Format::Csv);
    assert_eq!(a.channels[0].name, "chan1");
    assert_eq!(a.channels[1].unit, "V");
    // The CSV prints the float32 samples with 9 significant digits: agreement to float32
    // precision.
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs().max(y.abs()).max(1e-3);
    for (x, y) in a.channels.iter().zip(&b.channels) {
        for (p, q) in [
            (x.min, y.min),
            (x.max, y.max),
            (x.mean, y.mean),
            (x.rms, y.rms),
            (x.peak, y.peak),
        ] {
            assert!(close(p, q), "{} {p} vs {q}", x.name);
        }
        assert_eq!(x.clipped_samples, y.clipped_samples);
    }
    // The hammer pulse is at the very start (data README): the force peak is sample 1.
    let (rec, _) = io::read(&dir.join("case1_time.csv"), &opts()).unwrap();
    let f = &rec.channels[0].samples;
    let imax = (0..f.len()).max_by(|&i, &j| f[i].total_cmp(&f[j])).unwrap();
    assert!(imax < 4);
}

#[test]
fn data_folder_holds_the_readme_example() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (a, _) = io::read(&root.join("data/vtb_impact_case1.csv"), &opts()).unwrap();
    let (b, _) = io::read(&data("real/vtb_analyzer_impact/case1_time.csv"), &opts()).unwrap();
    assert_eq!(a.channels, b.channels);
}

// ---------------------------------------------------------------- writers: round trips

fn test_recording(fs: f64, n: usize) -> Recording {
    let a: Vec<f64> = (0..n).map(|k| (k as f64 * 0.1).sin() * 0.9).collect();
    let b: Vec<f64> = (0..n)
        .map(|k| ((k * 37 % 101) as f64 / 50.5) - 1.0)
        .collect();
    Recording::new(
        fs,
        vec![Channel::new("force", "N", a), Channel::new("acc1", "g", b)],
        Source::default(),
    )
    .unwrap()
}

#[test]
fn wav_round_trip_at_every_encoding_within_quantization() {
    let rec = test_recording(51_200.0, 500);
    for enc in WavEncoding::ALL {
        let mut buf = std::io::Cursor::new(Vec::new());
        let report = io::write_wav_to(&rec, &mut buf, enc).unwrap();
        assert_eq!(report.frames, 500);
        assert_eq!(report.clipped_samples, 0);
        let (back, warnings) = io::read_bytes(buf.into_inner(), "x.wav", &opts()).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(back.sample_rate_hz, 51_200.0);
        assert_eq!(back.len(), 500);
        // Rounding to the nearest code: half a step of 2 / 2^bits; float32: its epsilon.
        let tol = match enc {
            WavEncoding::Float32 => f64::from(f32::EPSILON),
            e => 0.5 / 2f64.powi(i32::from(e.bits()) - 1),
        };
        for (x, y) in rec.channels.iter().zip(&back.channels) {
            for (p, q) in x.samples.iter().zip(&y.samples) {
                assert!((p - q).abs() <= tol * 1.000_001, "{enc}: {p} vs {q}");
            }
        }
    }
}

#[test]
fn wav_writer_clips_beyond_full_scale_and_counts() {
    let rec = Recording::new(
        1000.0,
        vec![Channel::new("a", "", vec![1.5, -2.0, 1.0, -1.0, 0.25])],
        Source::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("clip.wav");
    let report = io::write_wav(&rec, &path, WavEncoding::Pcm16).unwrap();
    assert_eq!(report.clipped_samples, 2);
    let (back, _) = io::read(&path, &opts()).unwrap();
    let top = 32767.0 / 32768.0;
    assert_eq!(back.channels[0].samples, vec![top, -1.0, top, -1.0, 0.25]);
    // Clipped samples sit at digital full scale, which `info` counts.
    let s = io::summarize(io::open(&path, &opts()).unwrap().as_mut()).unwrap();
    assert_eq!(s.channels[0].clipping.at_full_scale, 4);
    // Float32 stores values beyond 1.0 unchanged.
    let report = io::write_wav(&rec, &dir.path().join("f.wav"), WavEncoding::Float32).unwrap();
    assert_eq!(report.clipped_samples, 0);
}

#[test]
fn wav_writer_refuses_fractional_rates() {
    let rec = test_recording(1000.5, 4);
    let err =
        io::write_wav_to(&rec, std::io::Cursor::new(Vec::new()), WavEncoding::Pcm16).unwrap_err();
    assert!(err.to_string().contains("whole-hertz"));
}

#[test]
fn csv_round_trip_is_exact() {
    for fs in [1280.0, 51_200.0, 1000.0 / 3.0] {
        let mut rec = test_recording(fs, 3000);
        rec.metadata.push(("test".into(), "round trip".into()));
        let mut bytes = Vec::new();
        io::write_csv(&rec, &mut bytes).unwrap();
        let (back, warnings) = io::read_bytes(bytes, "x.csv", &opts()).unwrap();
        assert!(warnings.is_empty(), "{fs}: {warnings:?}");
        assert_eq!(back.sample_rate_hz, fs);
        assert_eq!(back.channels, rec.channels);
        assert!(
            back.metadata
                .contains(&("test".into(), "round trip".into()))
        );
    }
}

// ---------------------------------------------------------------- the real binary

fn modalkit(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_modalkit"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_info_json_on_the_real_record() {
    let dir = tempfile::tempdir().unwrap();
    let csv = data("real/vtb_analyzer_impact/case1_time.csv");
    let (code, stdout, stderr) = modalkit(&["info", csv.to_str().unwrap(), "--json"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["schema_version"], 1);
    assert_eq!(doc["command"], "info");
    assert_eq!(doc["sample_rate_hz"], 1280.0);
    assert_eq!(doc["samples"], 4096);
    assert_eq!(doc["duration_s"], 3.2);
    assert_eq!(doc["input"]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(doc["warnings"], serde_json::json!([]));
    let ch = &doc["channels"][1];
    for field in [
        "name",
        "unit",
        "min",
        "max",
        "mean",
        "rms",
        "peak",
        "crest_factor",
    ] {
        assert!(!ch[field].is_null(), "{field}");
    }
    assert_eq!(ch["name"], "chan2");
    assert_eq!(ch["clipped_samples"], 0);
    // The human table names the channels with their units.
    let (code, stdout, _) = modalkit(&["info", csv.to_str().unwrap()], dir.path());
    assert_eq!(code, 0);
    assert!(stdout.contains("1280 Hz"), "{stdout}");
    assert!(
        stdout.contains("chan2") && stdout.contains(" V "),
        "{stdout}"
    );
}
