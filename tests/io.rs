//! Readers, writers, `modalkit info` and bad input.
//!
//! The sample files in tests/data/wav/ are written once by `generate_sample_files` (run with
//! `cargo test --test io -- --ignored generate_sample_files`) with hound directly, so the reader
//! is checked against files it did not write. tests/data/csv/ holds hand-written CSV variants.

mod common;

use std::path::{Path, PathBuf};

use modalkit::io::{self, Format, IoError, ReadOptions, WavEncoding};
use modalkit::{Channel, Recording, Source};

/// Runs the binary in `dir`: exit code, stdout, stderr.
fn modalkit(args: &[&str], dir: &Path) -> (i32, String, String) {
    common::outcome(&common::modalkit_in(args, dir))
}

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

// ---------------------------------------------------------------- CSV variants

fn csv(name: &str) -> (Recording, Vec<modalkit::Warning>) {
    io::read(&data("csv").join(name), &opts()).unwrap()
}

#[test]
fn csv_header_unit_styles() {
    let (rec, w) = csv("units-4ch-1000hz.csv");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 1000.0);
    let labels: Vec<String> = rec.channels.iter().map(|c| c.label()).collect();
    assert_eq!(labels, ["force [N]", "acc1 [g]", "acc2 [m/s^2]", "raw"]);
    assert_eq!(rec.channels[3].samples, vec![4.0, 4.5, -4.0, 1e-3]);
    // Channel numbers count data columns only: the time column is not channel 1.
    assert_eq!(rec.channel("1").unwrap().name, "force");
}

#[test]
fn csv_without_time_column_needs_fs() {
    let path = data("csv/no-time-2ch.csv");
    let err = io::read(&path, &opts()).unwrap_err();
    assert!(matches!(err, IoError::NoSampleRate { .. }), "{err}");
    assert!(err.to_string().contains("no time column"));
    assert!(err.hint().unwrap().contains("`fs`"));
    let o = ReadOptions {
        fs: Some(250.0),
        ..opts()
    };
    let (rec, w) = io::read(&path, &o).unwrap();
    assert!(w.is_empty());
    assert_eq!(rec.sample_rate_hz, 250.0);
    assert_eq!(rec.channels[1].samples, vec![2.0, 4.0, 6.0]);
}

#[test]
fn csv_semicolons_with_decimal_comma() {
    let (rec, w) = csv("semicolon-decimal-comma-2000hz.csv");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 2000.0);
    assert_eq!(rec.channels[0].samples, vec![1.5, 2.5, -3.75, 4.0]);
    assert_eq!(rec.channels[1].samples, vec![-0.25, 0.125, 1.0, 2.5e-3]);
}

#[test]
fn csv_tab_decimal_comma_and_millisecond_time() {
    let (rec, w) = csv("tab-decimal-comma-ms-2000hz.csv");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 2000.0);
    assert_eq!(rec.channels[0].label(), "left [Pa]");
    assert_eq!(rec.channels[0].samples, vec![1.0, 3.0, 5.0]);
}

#[test]
fn csv_comments_and_metadata() {
    let (rec, w) = csv("comments-metadata-1000hz.csv");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 1000.0);
    assert_eq!(rec.len(), 3);
    let meta: Vec<(&str, &str)> = rec
        .metadata
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(
        meta,
        [
            ("exported by", "lab DAQ 3.1"),
            ("sample_rate", "1000"),
            ("unit.acc", "g"),
            ("operator", "J. Doe")
        ]
    );
    // `# unit.acc: g` gives the unit the header leaves out.
    assert_eq!(rec.channels[1].label(), "acc [g]");
    assert_eq!(rec.channels[1].samples, vec![10.0, 20.0, 30.0]);
}

#[test]
fn csv_crlf_line_endings() {
    let (rec, w) = csv("crlf-100hz.csv");
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 100.0);
    assert_eq!(rec.channels[1].unit, "V");
    assert_eq!(rec.channels[1].samples, vec![0.2, 0.4, 0.6]);
}

#[test]
fn csv_bom_quotes_trailing_delimiter_and_latin1() {
    let (rec, _) = csv("bom-quoted-trailing-delimiter-4hz.csv");
    assert_eq!(rec.sample_rate_hz, 4.0);
    assert_eq!(rec.channels.len(), 1);
    assert_eq!(rec.channels[0].label(), "x [mm]");
    let (rec, _) = csv("latin1-unit-1hz.csv");
    assert_eq!(rec.channels[0].unit, "°C");
    assert_eq!(rec.channels[0].samples, vec![20.5, 21.0, 21.5]);
}

// ---------------------------------------------------------------- non-uniform time, --fs

#[test]
fn csv_gap_is_reported_with_its_line() {
    let (rec, w) = csv("gap-1000hz.csv");
    assert_eq!(rec.sample_rate_hz, 1000.0);
    let gap = w.iter().find(|w| w.code == "time-gap").unwrap();
    assert!(gap.message.contains("1 gap(s)"), "{}", gap.message);
    assert!(gap.message.contains("line 5"), "{}", gap.message);
    assert!(gap.message.contains("2.0 times"), "{}", gap.message);
}

#[test]
fn csv_jitter_warning_quotes_the_measured_jitter() {
    // Steps of 1.0, 1.1, 0.8, 1.1, 1.2, 0.8 ms: up to 20% off the 1 ms step.
    let (rec, w) = csv("jitter-1000hz.csv");
    assert_eq!(rec.sample_rate_hz, 1000.0);
    let j = w.iter().find(|w| w.code == "non-uniform-sampling").unwrap();
    assert!(j.message.contains("up to 20.000%"), "{}", j.message);
    // rms of (0, .1, .2, .1, .2, .2) ms relative to 1 ms
    let rms = ((0.01 + 0.04 + 0.01 + 0.04 + 0.04) / 6.0f64).sqrt() * 100.0;
    assert!(
        j.message.contains(&format!("rms {rms:.3}%")),
        "{}",
        j.message
    );
}

#[test]
fn uniform_csv_from_float32_time_stamps_has_no_warning() {
    // The real record's time column was accumulated in float32 (it ends at 3.19934201 s,
    // not 3.19921875): still 1280 Hz, no jitter, drift under half a sample.
    let (rec, w) = io::read(&data("real/vtb_analyzer_impact/case1_time.csv"), &opts()).unwrap();
    assert_eq!(rec.sample_rate_hz, 1280.0);
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn csv_drifting_clock_is_reported() {
    // A clock that slows down half-way: every step is within the jitter tolerance, but the
    // stamps stray by two samples from t0 + n/fs at the best single rate.
    let mut text = String::from("time,a\n");
    let mut t = 0.0f64;
    for k in 0..2000 {
        text.push_str(&format!("{t:.9},{k}\n"));
        t += if k < 1000 { 1e-3 } else { 1.004e-3 };
    }
    let (rec, w) = io::read_bytes(text.into_bytes(), "d.csv", &opts()).unwrap();
    assert_eq!(rec.sample_rate_hz, 998.0);
    assert!(!w.iter().any(|w| w.code == "non-uniform-sampling"), "{w:?}");
    let d = w.iter().find(|w| w.code == "time-drift").unwrap();
    assert!(d.message.contains("998 Hz"), "{}", d.message);
    assert!(d.message.contains("line 1002"), "{}", d.message);
}

#[test]
fn fs_overrides_the_file_with_a_warning_only_when_they_disagree() {
    let path = data("csv/crlf-100hz.csv");
    let o = ReadOptions {
        fs: Some(100.0),
        ..opts()
    };
    let (rec, w) = io::read(&path, &o).unwrap();
    assert_eq!(rec.sample_rate_hz, 100.0);
    assert!(w.is_empty());
    let o = ReadOptions {
        fs: Some(200.0),
        ..opts()
    };
    let (rec, w) = io::read(&path, &o).unwrap();
    assert_eq!(rec.sample_rate_hz, 200.0);
    assert_eq!(w[0].code, "fs-override");
    assert!(w[0].message.contains("200 Hz overrides") && w[0].message.contains("100 Hz"));
    let (rec, w) = io::read(&data("wav/pcm8-1ch-8000hz.wav"), &o).unwrap();
    assert_eq!(rec.sample_rate_hz, 200.0);
    assert!(w[0].message.contains("8000 Hz"));
}

// ---------------------------------------------------------------- bad input

/// Runs `modalkit <args>` in a temporary folder holding `files`; asserts exit code 2, an
/// `error:` line, no panic, nothing on stdout, and every expected piece in stderr.
fn assert_bad_input(files: &[(&str, &[u8])], args: &[&str], expected: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let (code, stdout, stderr) = modalkit(args, dir.path());
    assert_eq!(code, 2, "{args:?}: {stderr}");
    assert!(stdout.is_empty(), "{args:?}: stdout {stdout}");
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    for piece in expected {
        assert!(
            stderr.contains(piece),
            "{args:?}: expected {piece:?} in:\n{stderr}"
        );
    }
}

#[test]
fn bad_input_table() {
    let ok = b"time,force[N],acc[g]\n0,1,2\n0.5,3,4\n1,5,6\n".as_slice();
    let random = std::fs::read(data("wav/random-bytes.wav")).unwrap();
    let binary = std::fs::read(data("csv/binary-really.csv")).unwrap();
    let wav = std::fs::read(data("wav/pcm16-2ch-44100hz.wav")).unwrap();
    type Files<'a> = Vec<(&'a str, &'a [u8])>;
    let cases: Vec<(Files, Vec<&str>, Vec<&str>)> = vec![
        (
            vec![],
            vec!["info", "missing.csv"],
            vec!["cannot read 'missing.csv'", "hint: check the path"],
        ),
        (
            vec![("empty.csv", b"")],
            vec!["info", "empty.csv"],
            vec!["cannot read 'empty.csv': the file is empty"],
        ),
        (
            vec![("head.csv", b"time[s],force[N]\n")],
            vec!["info", "head.csv"],
            vec!["no data rows", "time[s], force[N]"],
        ),
        (
            vec![("ragged.csv", b"time,force[N],acc[g]\n0,1,2\n0.5,3\n1,5,6\n")],
            vec!["info", "ragged.csv"],
            vec![
                "'ragged.csv': line 3: the row has 2 cells but the header has 3",
                "hint:",
            ],
        ),
        (
            vec![("text.csv", b"time,force[N],acc[g]\n0,1,2\n0.5,abc,4\n")],
            vec!["info", "text.csv"],
            vec!["'text.csv': line 3, column 2 ('force[N]'): 'abc' is not a number"],
        ),
        (
            vec![("blank.csv", b"time,force[N],acc[g]\n0,1,\n")],
            vec!["info", "blank.csv"],
            vec!["line 2, column 3 ('acc[g]'): the cell is empty"],
        ),
        (
            vec![("nan.csv", b"time,force[N],acc[g]\n0,1,2\n0.5,NaN,4\n")],
            vec!["info", "nan.csv"],
            vec!["line 3, column 2 ('force[N]'): 'NaN' is not a finite number"],
        ),
        (
            vec![("inf.csv", b"time,force[N],acc[g]\n0,1,2\n0.5,3,-inf\n")],
            vec!["info", "inf.csv"],
            vec!["line 3, column 3 ('acc[g]'): '-inf' is not a finite number"],
        ),
        (
            vec![("back.csv", b"time,a\n0,1\n0.5,2\n0.25,3\n")],
            vec!["info", "back.csv"],
            vec![
                "line 4: time goes backwards: 0.25 s after 0.5 s on line 3",
                "hint: sort the rows by time",
            ],
        ),
        (
            vec![("repeat.csv", b"time,a\n0,1\n0.5,2\n0.5,3\n")],
            vec!["info", "repeat.csv"],
            vec!["line 4: time 0.5 s repeats the time on line 3"],
        ),
        (
            vec![("noise.wav", random.as_slice())],
            vec!["info", "noise.wav"],
            vec!["cannot read 'noise.wav': not a WAV file", "hint:"],
        ),
        (
            vec![("really.csv", binary.as_slice())],
            vec!["info", "really.csv"],
            vec!["cannot read 'really.csv': not a text CSV file", "hint:"],
        ),
        (
            vec![("x.csv", ok)],
            vec!["info", "x.csv", "--channel", "acc9"],
            vec!["unknown channel 'acc9'; the channels are: force, acc"],
        ),
        (
            vec![("x.csv", ok)],
            vec!["info", "x.csv", "--channel", "3"],
            vec!["channel number 3 is out of range; there are 2 channels"],
        ),
        (
            vec![("x.csv", ok)],
            vec!["info", "x.csv", "--fs", "0"],
            vec!["--fs must be a positive number of Hz, got 0"],
        ),
        (
            vec![("x.csv", ok)],
            vec!["info", "x.csv", "--fs", "-100"],
            vec!["--fs must be a positive number of Hz, got -100"],
        ),
        (
            vec![("x.wav", wav.as_slice())],
            vec!["info", "x.wav", "--scale", "1,2,3"],
            vec![
                "--scale has 3 values but 'x.wav' has 2 channels (ch1, ch2)",
                "hint: give --scale one value per channel",
            ],
        ),
        (
            vec![("notime.csv", b"force,acc\n1,2\n")],
            vec!["info", "notime.csv"],
            vec![
                "no sample rate",
                "hint: pass the acquisition's sample rate with --fs",
            ],
        ),
        (
            vec![("nohead.csv", b"1,2\n3,4\n")],
            vec!["info", "nohead.csv"],
            vec![
                "line 1: the first line holds numbers",
                "hint: add a header line",
            ],
        ),
        (
            vec![("x.wav", ok)],
            vec!["info", "x.wav"],
            vec!["not a WAV file: it starts with text", "--format csv"],
        ),
    ];
    for (files, args, expected) in &cases {
        assert_bad_input(files, args, expected);
    }
    // The committed files for the same cases, through the library.
    let err = io::read(&data("wav/float64-1ch-1000hz.wav"), &opts()).unwrap_err();
    assert!(
        err.to_string()
            .contains("unsupported WAV encoding: IEEE float 64-bit")
    );
}

#[test]
fn cli_reports_truncated_wav_on_stderr_and_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = data("wav/pcm16-2ch-truncated-60of100.wav");
    let (code, stdout, stderr) = modalkit(&["info", path.to_str().unwrap()], dir.path());
    assert_eq!(code, 0);
    assert!(stdout.contains("60 per channel"), "{stdout}");
    assert!(stderr.contains("warning: truncated-wav"), "{stderr}");
    let (_, stdout, _) = modalkit(&["info", path.to_str().unwrap(), "--json"], dir.path());
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["samples"], 60);
    assert_eq!(doc["warnings"][0]["code"], "truncated-wav");
    // A full-scale code is clipping for integer WAV.
    assert_eq!(doc["channels"][0]["clipping"]["at_full_scale"], 2);
}

// ---------------------------------------------------------------- never a panic

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    fn seeds() -> Vec<Vec<u8>> {
        let mut v: Vec<Vec<u8>> = [
            "wav/pcm24-3ch-51200hz.wav",
            "wav/pcm8-1ch-8000hz.wav",
            "wav/float32-2ch-1280hz.wav",
        ]
        .iter()
        .map(|f| std::fs::read(data(f)).unwrap())
        .collect();
        for f in [
            "csv/comments-metadata-1000hz.csv",
            "csv/semicolon-decimal-comma-2000hz.csv",
        ] {
            v.push(std::fs::read(data(f)).unwrap());
        }
        v
    }

    fn try_all(bytes: Vec<u8>) {
        for name in ["x.wav", "x.csv", "x.bin"] {
            if let Ok(src) = io::open_bytes(bytes.clone(), name, &opts()) {
                let _ = io::drain(src);
            }
            if let Ok(mut src) = io::open_bytes(bytes.clone(), name, &opts()) {
                let _ = io::summarize(src.as_mut());
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
            try_all(bytes);
        }

        #[test]
        fn mutated_files_never_panic(
            which in 0usize..5,
            edits in proptest::collection::vec((any::<u16>(), any::<u8>()), 1..8),
            cut in any::<u16>(),
        ) {
            let mut bytes = seeds().swap_remove(which);
            for (pos, b) in edits {
                let i = usize::from(pos) % bytes.len();
                bytes[i] = b;
            }
            let keep = usize::from(cut) % (bytes.len() + 1);
            try_all(bytes[..keep.max(bytes.len() / 2)].to_vec());
            try_all(bytes);
        }
    }
}

// ---------------------------------------------------------------- info statistics, clipping

fn summary_of_csv(values: &[f64]) -> io::Summary {
    let mut text = String::from("# sample_rate: 1000\na\n");
    for v in values {
        text.push_str(&format!("{v}\n"));
    }
    let mut src = io::open_bytes(text.into_bytes(), "s.csv", &opts()).unwrap();
    io::summarize(src.as_mut()).unwrap()
}

#[test]
fn summary_statistics_match_their_definitions() {
    let x: Vec<f64> = (0..20_000).map(|k| 3.0 + (k as f64 * 0.01).sin()).collect();
    let s = summary_of_csv(&x);
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let std = (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt();
    let c = &s.channels[0];
    assert!((c.mean - mean).abs() < 1e-12);
    assert!((c.rms - rms).abs() < 1e-12);
    assert!((c.std - std).abs() < 1e-12);
    assert_eq!(c.max, x.iter().copied().fold(f64::MIN, f64::max));
    assert_eq!(c.peak, c.max);
    assert!((c.crest_factor.unwrap() - c.max / rms).abs() < 1e-12);
    assert_eq!(s.samples, 20_000);
    assert_eq!(s.duration_s, 20.0);
}

#[test]
fn stuck_runs_are_counted_across_blocks_and_reset_by_a_new_extreme() {
    // A run of 6 samples at the maximum straddling the 8192-frame block boundary.
    let mut x: Vec<f64> = (0..20_000).map(|k| ((k % 7) as f64) - 3.0).collect();
    for v in &mut x[8189..8195] {
        *v = 5.0;
    }
    // Two samples at the minimum: shorter than a stuck run.
    x[100] = -9.0;
    x[101] = -9.0;
    let s = summary_of_csv(&x);
    assert_eq!(s.channels[0].clipped_samples, 6);
    assert_eq!(s.channels[0].clipping.stuck_runs, 1);
    assert_eq!(s.channels[0].clipping.longest_run, 6);
    // A single later sample above it: the earlier run was not at the record's extreme.
    x[15_000] = 5.5;
    let s = summary_of_csv(&x);
    assert_eq!(s.channels[0].clipped_samples, 0);
}

#[test]
fn clipped_sine_is_found_in_float_and_integer_wav() {
    let fs = 51_200.0;
    let sine: Vec<f64> = (0..20_000)
        .map(|k| 1.3 * (2.0 * std::f64::consts::PI * 50.0 * k as f64 / fs).sin())
        .collect();
    // Float WAV, clipped by the "amplifier" at ±0.8: runs stuck at the record's extremes.
    let clamped: Vec<f64> = sine.iter().map(|v| v.clamp(-0.8, 0.8)).collect();
    let expected = clamped.iter().filter(|v| v.abs() == 0.8).count() as u64;
    assert!(expected > 1000);
    let rec = Recording::new(fs, vec![Channel::new("a", "", clamped)], Source::default()).unwrap();
    let mut buf = std::io::Cursor::new(Vec::new());
    io::write_wav_to(&rec, &mut buf, WavEncoding::Float32).unwrap();
    let mut src = io::open_bytes(buf.into_inner(), "f.wav", &opts()).unwrap();
    let s = io::summarize(src.as_mut()).unwrap();
    assert_eq!(s.channels[0].clipped_samples, expected);
    assert_eq!(s.channels[0].clipping.at_full_scale, 0);
    // 16-bit WAV of the unclamped sine: the writer clips at full scale, info counts the codes.
    let rec = Recording::new(
        fs,
        vec![Channel::new("a", "", sine.clone())],
        Source::default(),
    )
    .unwrap();
    let mut buf = std::io::Cursor::new(Vec::new());
    io::write_wav_to(&rec, &mut buf, WavEncoding::Pcm16).unwrap();
    let at_codes = sine
        .iter()
        .map(|v| (v * 32768.0).round().clamp(-32768.0, 32767.0))
        .filter(|&c| c == -32768.0 || c == 32767.0)
        .count() as u64;
    let mut src = io::open_bytes(buf.into_inner(), "i.wav", &opts()).unwrap();
    let s = io::summarize(src.as_mut()).unwrap();
    assert_eq!(s.channels[0].clipping.at_full_scale, at_codes);
    assert_eq!(s.channels[0].clipped_samples, at_codes);
}

#[test]
fn float_wav_with_nan_is_refused_naming_the_frame() {
    let rec = Recording::new(
        100.0,
        vec![
            Channel::new("a", "", vec![0.0, 0.5]),
            Channel::new("b", "", vec![0.0, 0.5]),
        ],
        Source::default(),
    )
    .unwrap();
    let mut buf = std::io::Cursor::new(Vec::new());
    io::write_wav_to(&rec, &mut buf, WavEncoding::Float32).unwrap();
    let mut bytes = buf.into_inner();
    let n = bytes.len();
    bytes[n - 4..].copy_from_slice(&f32::NAN.to_le_bytes());
    let err = io::read_bytes(bytes, "n.wav", &opts()).unwrap_err();
    assert!(
        err.to_string()
            .contains("frame 1 of channel 2 ('ch2') is NaN"),
        "{err}"
    );
}

#[test]
fn wav_with_unfinalized_length_reads_to_the_end() {
    let mut bytes = std::fs::read(data("wav/pcm16-2ch-44100hz.wav")).unwrap();
    bytes[40..44].copy_from_slice(&0u32.to_le_bytes());
    let (rec, w) = io::read_bytes(bytes, "u.wav", &opts()).unwrap();
    assert_eq!(rec.len(), SAMPLE_FRAMES);
    assert_eq!(w[0].code, "wav-length-unknown");
}

/// A whole-file read appends block after block into the record: the frame named in the error
/// counts from the start of the file, not of the block.
#[test]
fn float_wav_nan_past_the_first_block_is_named_by_its_file_frame() {
    let frames = 70_001;
    let rec = Recording::new(
        100.0,
        vec![Channel::new("a", "", vec![0.25; frames])],
        Source::default(),
    )
    .unwrap();
    let mut buf = std::io::Cursor::new(Vec::new());
    io::write_wav_to(&rec, &mut buf, WavEncoding::Float32).unwrap();
    let mut bytes = buf.into_inner();
    let n = bytes.len();
    bytes[n - 4..].copy_from_slice(&f32::INFINITY.to_le_bytes());
    let err = io::read_bytes(bytes.clone(), "n.wav", &opts()).unwrap_err();
    assert!(
        err.to_string()
            .contains("frame 70000 of channel 1 ('ch1') is inf"),
        "{err}"
    );
    // Without the damaged frame every sample is read, across the blocks.
    bytes[n - 4..].copy_from_slice(&0.5f32.to_le_bytes());
    let (back, _) = io::read_bytes(bytes, "n.wav", &opts()).unwrap();
    assert_eq!(back.channels[0].samples.len(), frames);
    assert_eq!(back.channels[0].samples[frames - 2], 0.25);
    assert_eq!(back.channels[0].samples[frames - 1], 0.5);
}

// ------------------------------------------------ messy DAQ exports (issue 14, items 6 and 7)

fn csv_bytes(text: &[u8]) -> Result<(Recording, Vec<modalkit::Warning>), IoError> {
    io::read_bytes(text.to_vec(), "daq.csv", &opts())
}

#[test]
fn csv_cr_only_line_endings_of_old_mac_exports() {
    let (rec, w) = csv_bytes(b"time[s],acc[g]\r0,1\r0.01,2\r0.02,3\r").unwrap();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 100.0);
    assert_eq!(rec.channels[0].samples, vec![1.0, 2.0, 3.0]);
    // Mixed endings in one file, a `\r\n` split across the reader's buffer included.
    let mut text = b"time,a\r\n".to_vec();
    for k in 0..200_000 {
        text.extend_from_slice(format!("{},{}", k as f64 / 1000.0, k % 7).as_bytes());
        text.extend_from_slice([&b"\r\n"[..], b"\n", b"\r"][k % 3]);
    }
    let (rec, _) = csv_bytes(&text).unwrap();
    assert_eq!(rec.sample_rate_hz, 1000.0);
    assert_eq!(rec.channels[0].samples.len(), 200_000);
    assert_eq!(rec.channels[0].samples[199_999], (199_999 % 7) as f64);
}

#[test]
fn csv_messages_quote_at_most_about_100_characters() {
    // A 28 MB file whose line ends were not recognised used to be quoted whole.
    let long_name = "x".repeat(5_000_000);
    let err = csv_bytes(format!("time,{long_name}\n0,1,2\n").as_bytes()).unwrap_err();
    let msg = format!("{err}");
    assert!(msg.len() < 600, "{} bytes", msg.len());
    assert!(msg.contains("(5000006 characters)"), "{}", &msg[..300]);
    let big_cell = "7".repeat(1_000_000);
    let err = csv_bytes(format!("time,a\n0,1\n1,{big_cell}x\n").as_bytes()).unwrap_err();
    assert!(format!("{err}").len() < 600);
    assert!(format!("{err}").contains("line 3, column 2"), "{err}");
}

#[test]
fn csv_delimiter_is_found_outside_quotes_and_quoted_cells_are_honoured() {
    let with_fs = ReadOptions {
        fs: Some(1.0),
        ..Default::default()
    };
    let (rec, _) = io::read_bytes(
        b"\"acc x;y [g]\",b\n0,1\n1,2\n2,3\n".to_vec(),
        "q.csv",
        &with_fs,
    )
    .unwrap();
    assert_eq!(rec.channels.len(), 2);
    assert_eq!(rec.channels[0].name, "acc x;y");
    assert_eq!(rec.channels[0].unit, "g");
    assert_eq!(rec.channels[1].samples, vec![1.0, 2.0, 3.0]);
    // Quoted decimal-comma cells in a comma-separated file, and a quoted delimiter.
    let (rec, _) = csv_bytes(b"time,a,b\n0,\"0,5\",1\n1,\"1,25\",\"2\"\n").unwrap();
    assert_eq!(rec.channels[0].samples, vec![0.5, 1.25]);
    assert_eq!(rec.channels[1].samples, vec![1.0, 2.0]);
}

#[test]
fn csv_units_row_under_the_header_gives_the_units() {
    let (rec, w) = csv_bytes(b"time,acc1,acc2\ns,g,m/s^2\n0,1,2\n0.5,3,4\n").unwrap();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(rec.sample_rate_hz, 2.0);
    assert_eq!(rec.channels[0].unit, "g");
    assert_eq!(rec.channels[1].unit, "m/s^2");
    // A time unit in the units row scales the time column.
    let (rec, _) = csv_bytes(b"time;force\nms;N\n0;1,5\n0,5;2\n").unwrap();
    assert_eq!(rec.sample_rate_hz, 2000.0);
    assert_eq!(rec.channels[0].samples, vec![1.5, 2.0]);
}

#[test]
fn csv_free_text_preamble_is_skipped_with_a_warning_or_named() {
    let (rec, w) =
        csv_bytes(b"Test rig 3 export\nOperator: JS\ntime[s],acc[g]\n0,1\n0.25,2\n").unwrap();
    assert_eq!(rec.sample_rate_hz, 4.0);
    assert_eq!(rec.channels[0].name, "acc");
    assert!(
        w.iter()
            .any(|w| w.code == "csv-preamble" && w.message.contains("line(s) 1 to 2")),
        "{w:?}"
    );
    // When the line above the data does not fit it, the reader does not guess.
    let err = csv_bytes(b"Test rig 3\ntime,a,b\nnote: gain 10\n0,1,2\n").unwrap_err();
    let msg = format!("{err}");
    assert!(msg.contains("line 3") && msg.contains("not clear"), "{msg}");
    assert!(err.hint().unwrap().contains('#'));
    // A bad first data row is still a cell error, not taken for a header.
    let err = csv_bytes(b"time,a\n0,abc\n1,2\n").unwrap_err();
    assert!(format!("{err}").contains("line 2, column 2"), "{err}");
}

#[test]
fn other_formats_are_named_not_called_binary() {
    let utf16: Vec<u8> = [0xFF, 0xFE]
        .into_iter()
        .chain("time,a\n0,1\n".encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    let err = csv_bytes(&utf16).unwrap_err();
    assert!(format!("{err}").contains("UTF-16"), "{err}");
    assert!(err.hint().unwrap().contains("UTF-8"));
    for (head, what) in [
        (&b"fLaC\0\0\0\x22\x10\x00"[..], "FLAC"),
        (b"ID3\x04\0\0\0\0\0\x21", "MP3"),
        (
            &[
                b'r', b'i', b'f', b'f', 0x2E, 0x91, 0xCF, 0x11, 0xA5, 0xD6, 0x28, 0xDB,
            ][..],
            "W64",
        ),
    ] {
        let err = io::read_bytes(head.to_vec(), "renamed.wav", &opts()).unwrap_err();
        assert!(format!("{err}").contains(what), "{err}");
        assert!(err.hint().unwrap().contains("WAV"), "{err}");
    }
}

/// The fuzzers' committed corpus and the inputs of fixed findings (fuzz/corpus/<target>/,
/// fuzz/regressions/<target>/) go through the same readers as in the fuzz targets: a value or
/// a short error, never a panic. CI runs these, not the fuzzer (fuzz/README.md).
#[test]
fn fuzz_corpus_and_regressions_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut seen = 0;
    for kind in ["corpus", "regressions"] {
        for (target, name) in [
            ("csv", "fuzz.csv"),
            ("wav", "fuzz.wav"),
            ("uff", "fuzz.uff"),
            ("lvm", "fuzz.lvm"),
        ] {
            let Ok(entries) = std::fs::read_dir(root.join(kind).join(target)) else {
                continue;
            };
            for entry in entries {
                let bytes = std::fs::read(entry.unwrap().path()).unwrap();
                if target == "uff" {
                    for skip_bad_datasets in [false, true] {
                        let opts = io::uff::ParseOptions { skip_bad_datasets };
                        if let Err(e) = io::uff::parse(&bytes, name, &opts) {
                            assert!(e.to_string().len() < 2000);
                        }
                    }
                }
                if target == "lvm" {
                    for fs in [None, Some(1000.0)] {
                        match io::lvm::parse(&bytes, name, fs) {
                            Ok((rec, _)) => {
                                assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0)
                            }
                            Err(e) => assert!(e.to_string().len() < 2000),
                        }
                    }
                }
                match io::read_bytes(bytes, name, &opts()) {
                    Ok((rec, _)) => {
                        assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0)
                    }
                    Err(e) => assert!(e.to_string().len() < 2000, "{} bytes", e.to_string().len()),
                }
                seen += 1;
            }
        }
    }
    assert!(seen >= 40, "only {seen} corpus files");
}
