//! Writers: CSV with a time column and `name[unit]` header, WAV through hound.

use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use super::IoError;
use crate::Recording;

/// How [`write_wav`] stores samples. Integer encodings map full scale 1.0 to the largest code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WavEncoding {
    /// 8-bit unsigned integer PCM.
    Pcm8,
    /// 16-bit integer PCM.
    Pcm16,
    /// 24-bit integer PCM.
    Pcm24,
    /// 32-bit integer PCM.
    Pcm32,
    /// 32-bit IEEE float.
    Float32,
}

impl WavEncoding {
    /// Bits per sample.
    pub fn bits(self) -> u16 {
        match self {
            WavEncoding::Pcm8 => 8,
            WavEncoding::Pcm16 => 16,
            WavEncoding::Pcm24 => 24,
            WavEncoding::Pcm32 | WavEncoding::Float32 => 32,
        }
    }

    /// Every encoding, for tests and help texts.
    pub const ALL: [WavEncoding; 5] = [
        WavEncoding::Pcm8,
        WavEncoding::Pcm16,
        WavEncoding::Pcm24,
        WavEncoding::Pcm32,
        WavEncoding::Float32,
    ];
}

impl std::fmt::Display for WavEncoding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WavEncoding::Float32 => f.write_str("float32"),
            e => write!(f, "int{}", e.bits()),
        }
    }
}

impl std::str::FromStr for WavEncoding {
    type Err = IoError;

    /// `int8`/`pcm8`/`8`, `int16`, `int24`, `int32`, `float32`/`f32`/`float`.
    ///
    /// ```
    /// use modalkit::io::WavEncoding;
    /// assert_eq!("int24".parse::<WavEncoding>().unwrap(), WavEncoding::Pcm24);
    /// assert_eq!("float32".parse::<WavEncoding>().unwrap().to_string(), "float32");
    /// assert!("float64".parse::<WavEncoding>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, IoError> {
        let s = s.trim().to_ascii_lowercase();
        let digits = s
            .strip_prefix("int")
            .or_else(|| s.strip_prefix("pcm"))
            .unwrap_or(&s);
        Ok(match digits {
            "8" => WavEncoding::Pcm8,
            "16" => WavEncoding::Pcm16,
            "24" => WavEncoding::Pcm24,
            "32" => WavEncoding::Pcm32,
            "float32" | "f32" | "float" => WavEncoding::Float32,
            _ => {
                return Err(IoError::BadOption(format!(
                    "unknown WAV encoding '{s}'; use int8, int16, int24, int32 or float32"
                )));
            }
        })
    }
}

/// What [`write_wav`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WavWriteReport {
    /// The sample format written.
    pub encoding: WavEncoding,
    /// Frames written.
    pub frames: usize,
    /// Samples beyond full scale (|x| > 1.0) that were clipped to the largest code (integer
    /// encodings only; float32 stores them as they are).
    pub clipped_samples: usize,
}

/// The writers index every channel by frame; a hand-built recording could be ragged.
fn check_lengths(rec: &Recording, what: &str) -> Result<(), IoError> {
    let n = rec.len();
    match rec.channels.iter().find(|c| c.samples.len() != n) {
        Some(c) => Err(write_err(
            what,
            format!(
                "channel '{}' has {} samples but the first channel has {n}",
                c.name,
                c.samples.len()
            ),
        )),
        None => Ok(()),
    }
}

fn write_err(what: &str, problem: impl std::fmt::Display) -> IoError {
    IoError::Write {
        what: what.to_string(),
        problem: problem.to_string(),
    }
}

/// Writes a recording as WAV to any seekable writer (hound finalizes the header at the end).
/// Samples are taken as fractions of full scale: 1.0 is the largest integer code; values beyond
/// ±1.0 are clipped and counted. The sample rate must be whole hertz (WAV stores an integer).
///
/// ```
/// use modalkit::{Channel, Recording, Source};
/// use modalkit::io::{self, ReadOptions, WavEncoding};
/// let rec = Recording::new(
///     48000.0,
///     vec![Channel::new("a", "", vec![0.0, 0.5, -0.25, 1.5])],
///     Source::default(),
/// )
/// .unwrap();
/// let mut buf = std::io::Cursor::new(Vec::new());
/// let report = io::write_wav_to(&rec, &mut buf, WavEncoding::Pcm16).unwrap();
/// assert_eq!(report.clipped_samples, 1);
/// let (back, _) = io::read_bytes(buf.into_inner(), "a.wav", &ReadOptions::default()).unwrap();
/// assert_eq!(back.channels[0].samples[..3], [0.0, 0.5, -0.25]);
/// ```
pub fn write_wav_to<W: Write + Seek>(
    rec: &Recording,
    writer: W,
    encoding: WavEncoding,
) -> Result<WavWriteReport, IoError> {
    let what = "WAV";
    check_lengths(rec, what)?;
    let fs = rec.sample_rate_hz;
    let rate = fs.round();
    if !(rate >= 1.0 && rate <= f64::from(u32::MAX)) || (fs - rate).abs() > 1e-9 * fs {
        return Err(write_err(
            what,
            format!("WAV stores whole-hertz sample rates; {fs} Hz is not one"),
        ));
    }
    let channels = u16::try_from(rec.channels.len())
        .ok()
        .filter(|&c| c > 0)
        .ok_or_else(|| {
            write_err(
                what,
                format!(
                    "a WAV file holds 1 to 65535 channels, not {}",
                    rec.channels.len()
                ),
            )
        })?;
    for ch in &rec.channels {
        if let Some(i) = ch.samples.iter().position(|v| !v.is_finite()) {
            return Err(write_err(
                what,
                format!("channel '{}' sample {i} is not a finite number", ch.name),
            ));
        }
    }
    let spec = hound::WavSpec {
        channels,
        sample_rate: rate as u32,
        bits_per_sample: encoding.bits(),
        sample_format: if encoding == WavEncoding::Float32 {
            hound::SampleFormat::Float
        } else {
            hound::SampleFormat::Int
        },
    };
    let mut w =
        hound::WavWriter::new(BufWriter::new(writer), spec).map_err(|e| write_err(what, e))?;
    let mut clipped = 0usize;
    let full = 2f64.powi(i32::from(encoding.bits()) - 1);
    let (lo, hi) = (-full, full - 1.0);
    for i in 0..rec.len() {
        for ch in &rec.channels {
            let x = ch.samples[i];
            let r = if encoding == WavEncoding::Float32 {
                w.write_sample(x as f32)
            } else {
                if x.abs() > 1.0 {
                    clipped += 1;
                }
                w.write_sample((x * full).round().clamp(lo, hi) as i32)
            };
            r.map_err(|e| write_err(what, e))?;
        }
    }
    w.finalize().map_err(|e| write_err(what, e))?;
    Ok(WavWriteReport {
        encoding,
        frames: rec.len(),
        clipped_samples: clipped,
    })
}

/// Writes a recording as a WAV file (see [`write_wav_to`]). The file appears whole or not at
/// all: it is written under a temporary name beside `path` and then renamed.
pub fn write_wav(
    rec: &Recording,
    path: &Path,
    encoding: WavEncoding,
) -> Result<WavWriteReport, IoError> {
    let what = format!("'{}'", path.display());
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| write_err(&what, e))?;
        let report = write_wav_to(rec, file, encoding).map_err(|e| match e {
            IoError::Write { problem, .. } => write_err(&what, problem),
            other => other,
        })?;
        std::fs::rename(&tmp, path).map_err(|e| write_err(&what, e))?;
        Ok(report)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes a recording as CSV: `# sample_rate: <Hz>` and the recording's metadata as comments,
/// a header `time[s],name[unit],...`, then one row per frame with time = n / fs. Numbers are
/// written in Rust's shortest form that reads back to the same f64.
///
/// ```
/// use modalkit::{Channel, Recording, Source};
/// let rec = Recording::new(4.0, vec![Channel::new("acc", "g", vec![0.5, -1.0])], Source::default())
///     .unwrap();
/// let mut out = Vec::new();
/// modalkit::io::write_csv(&rec, &mut out).unwrap();
/// assert_eq!(String::from_utf8(out).unwrap(), "# sample_rate: 4\ntime[s],acc[g]\n0,0.5\n0.25,-1\n");
/// ```
pub fn write_csv(rec: &Recording, out: &mut impl Write) -> Result<(), IoError> {
    let what = "CSV";
    check_lengths(rec, what)?;
    let bad = |s: &str| s.contains([',', '\n', '\r', '"']);
    for ch in &rec.channels {
        if bad(&ch.name) || bad(&ch.unit) {
            return Err(write_err(
                what,
                format!(
                    "channel name or unit '{}' contains a comma, quote or line break",
                    ch.label()
                ),
            ));
        }
    }
    let mut w = BufWriter::new(out);
    let io = |e: std::io::Error| write_err(what, e);
    writeln!(w, "# sample_rate: {}", rec.sample_rate_hz).map_err(io)?;
    for (k, v) in &rec.metadata {
        if !matches!(k.as_str(), "sample_rate" | "sample_rate_hz" | "fs") {
            let v = v.replace(['\n', '\r'], " ");
            writeln!(w, "# {k}: {v}").map_err(io)?;
        }
    }
    write!(w, "time[s]").map_err(io)?;
    for ch in &rec.channels {
        if ch.unit.is_empty() {
            write!(w, ",{}", ch.name).map_err(io)?;
        } else {
            write!(w, ",{}[{}]", ch.name, ch.unit).map_err(io)?;
        }
    }
    writeln!(w).map_err(io)?;
    for i in 0..rec.len() {
        write!(w, "{}", i as f64 / rec.sample_rate_hz).map_err(io)?;
        for ch in &rec.channels {
            write!(w, ",{}", ch.samples[i]).map_err(io)?;
        }
        writeln!(w).map_err(io)?;
    }
    w.flush().map_err(io)?;
    Ok(())
}

/// Writes a recording as a LabVIEW Measurement file (LVM 2.0): the file header (tab separator,
/// decimal point, `X_Columns One`, `Time_Pref Relative`), one segment header (`Channels`,
/// `Samples`, `Date`, `Time`, `Y_Unit_Label`, `X_Dimension`, `X0`, `Delta_X` per channel),
/// the heading row `X_Value`, names, `Comment`, then one row per frame: time n / fs and the
/// values in the shortest form that reads back to the same f64. `date`, `time`, `operator`,
/// `description` and `project` metadata go to the file header (date and time default to now,
/// UTC).
///
/// ```
/// use modalkit::{Channel, Recording, Source};
/// use modalkit::io::{self, ReadOptions};
/// let rec = Recording::new(1000.0, vec![Channel::new("acc", "g", vec![0.5, -1.0])], Source::default())
///     .unwrap();
/// let mut out = Vec::new();
/// io::write_lvm(&rec, &mut out).unwrap();
/// let (back, _) = io::read_bytes(out, "x.lvm", &ReadOptions::default()).unwrap();
/// assert_eq!(back.sample_rate_hz, 1000.0);
/// assert_eq!(back.channels[0].label(), "acc [g]");
/// assert_eq!(back.channels[0].samples, vec![0.5, -1.0]);
/// ```
pub fn write_lvm(rec: &Recording, out: &mut impl Write) -> Result<(), IoError> {
    let what = "LVM";
    check_lengths(rec, what)?;
    let bad = |s: &str| s.contains(['\t', '\n', '\r']);
    for ch in &rec.channels {
        if bad(&ch.name) || bad(&ch.unit) {
            return Err(write_err(
                what,
                format!(
                    "channel name or unit '{}' contains a tab or line break",
                    ch.label()
                ),
            ));
        }
    }
    let meta = |k: &str| {
        rec.metadata
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.replace(['\t', '\n', '\r'], " "))
    };
    let (today, now) = utc_date_time();
    let date = meta("date").unwrap_or(today);
    let time = meta("time").unwrap_or(now);
    let mut w = BufWriter::new(out);
    let io = |e: std::io::Error| write_err(what, e);
    let n = rec.channels.len();
    let per_channel = |w: &mut BufWriter<_>, tag: &str, value: &dyn Fn(usize) -> String| {
        write!(w, "{tag}")?;
        for k in 0..n {
            write!(w, "\t{}", value(k))?;
        }
        writeln!(w, "\t")
    };
    (|| -> std::io::Result<()> {
        writeln!(w, "LabVIEW Measurement\t")?;
        writeln!(w, "Writer_Version\t2")?;
        writeln!(w, "Reader_Version\t2")?;
        writeln!(w, "Separator\tTab")?;
        writeln!(w, "Decimal_Separator\t.")?;
        writeln!(w, "Multi_Headings\tNo")?;
        writeln!(w, "X_Columns\tOne")?;
        writeln!(w, "Time_Pref\tRelative")?;
        writeln!(
            w,
            "Operator\t{}",
            meta("operator").unwrap_or_else(|| "modalkit".into())
        )?;
        for key in ["description", "project"] {
            if let Some(v) = meta(key) {
                let mut tag = key.to_string();
                tag[..1].make_ascii_uppercase();
                writeln!(w, "{tag}\t{v}")?;
            }
        }
        writeln!(w, "Date\t{date}")?;
        writeln!(w, "Time\t{time}")?;
        writeln!(w, "***End_of_Header***\t")?;
        writeln!(w, "\t")?;
        writeln!(w, "Channels\t{n}\t")?;
        let len = rec.len().to_string();
        per_channel(&mut w, "Samples", &|_| len.clone())?;
        per_channel(&mut w, "Date", &|_| date.clone())?;
        per_channel(&mut w, "Time", &|_| time.clone())?;
        per_channel(&mut w, "Y_Unit_Label", &|k| rec.channels[k].unit.clone())?;
        per_channel(&mut w, "X_Dimension", &|_| "Time".into())?;
        per_channel(&mut w, "X0", &|_| "0.0000000000000000E+0".into())?;
        let dx = format!("{:E}", 1.0 / rec.sample_rate_hz);
        per_channel(&mut w, "Delta_X", &|_| dx.clone())?;
        write!(w, "***End_of_Header***")?;
        for _ in 0..=n {
            write!(w, "\t")?;
        }
        writeln!(w)?;
        write!(w, "X_Value")?;
        for ch in &rec.channels {
            write!(w, "\t{}", ch.name)?;
        }
        writeln!(w, "\tComment")?;
        let mut buf = ryu::Buffer::new();
        for i in 0..rec.len() {
            w.write_all(buf.format(i as f64 / rec.sample_rate_hz).as_bytes())?;
            for ch in &rec.channels {
                w.write_all(b"\t")?;
                w.write_all(buf.format(ch.samples[i]).as_bytes())?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    })()
    .map_err(io)
}

/// Today's date (`YYYY/MM/DD`, as LabVIEW writes it) and the time of day, UTC.
fn utc_date_time() -> (String, String) {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (proleptic Gregorian calendar).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (
        format!("{year:04}/{month:02}/{day:02}"),
        format!("{:02}:{:02}:{:02}", rem / 3600, rem % 3600 / 60, rem % 60),
    )
}
