//! WAV reader: the RIFF chunks are walked here (so an unsupported file can be described
//! exactly), hound validates the format chunk, and the data chunk is decoded in blocks by a
//! fast path that never allocates per sample.

use std::io::{BufRead, Read};

use super::{
    ChannelInfo, Format, FrameSource, IoError, OpenCtx, ReadOptions, StreamInfo,
    apply_channel_options, read_full,
};
use crate::Warning;

/// `wFormatTag` values (mmreg.h).
const WAVE_FORMAT_PCM: u16 = 0x0001;
const WAVE_FORMAT_IEEE_FLOAT: u16 = 0x0003;
const WAVE_FORMAT_EXTENSIBLE: u16 = 0xFFFE;

/// A data chunk length of 0xFFFFFFFF marks a stream whose length was never written (and 0 is
/// what a writer that crashed before finalizing leaves): read to the end of the file.
const DATA_LEN_UNKNOWN: u32 = u32::MAX;

/// Most bytes of the data chunk decoded per call, whatever the caller asks (bounds the raw
/// buffer, also for headers that claim absurd frame sizes).
const MAX_BLOCK_BYTES: usize = 1 << 20;

/// A format chunk larger than this is not a WAV format chunk (WAVEFORMATEXTENSIBLE is 40).
const MAX_FMT_BYTES: u32 = 1024;

/// The format chunk's fields.
#[derive(Debug, Clone, Copy)]
struct Fmt {
    /// Format tag, with EXTENSIBLE resolved to its sub-format.
    tag: u16,
    extensible: bool,
    channels: u16,
    sample_rate: u32,
    block_align: u16,
    bits: u16,
    valid_bits: u16,
}

impl Fmt {
    fn parse(b: &[u8]) -> Option<Fmt> {
        let u16_at = |i: usize| b.get(i..i + 2).map(|s| u16::from_le_bytes([s[0], s[1]]));
        let u32_at = |i: usize| {
            b.get(i..i + 4)
                .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        };
        let tag = u16_at(0)?;
        let bits = u16_at(14)?;
        let mut fmt = Fmt {
            tag,
            extensible: false,
            channels: u16_at(2)?,
            sample_rate: u32_at(4)?,
            block_align: u16_at(12)?,
            bits,
            valid_bits: bits,
        };
        if tag == WAVE_FORMAT_EXTENSIBLE {
            fmt.extensible = true;
            let valid = u16_at(18)?;
            if valid > 0 {
                fmt.valid_bits = valid;
            }
            // The sub-format GUID starts with the classic format tag.
            fmt.tag = u16_at(24)?;
        }
        Some(fmt)
    }

    fn describe(&self) -> String {
        let kind = match self.tag {
            WAVE_FORMAT_PCM => "PCM integer".to_string(),
            WAVE_FORMAT_IEEE_FLOAT => "IEEE float".to_string(),
            0x0002 => "Microsoft ADPCM".to_string(),
            0x0006 => "A-law".to_string(),
            0x0007 => "mu-law".to_string(),
            0x0011 => "IMA ADPCM".to_string(),
            0x0055 => "MPEG layer 3".to_string(),
            t => format!("format tag 0x{t:04X}"),
        };
        let bits = if self.valid_bits != self.bits {
            format!("{}-bit in {}-bit containers", self.valid_bits, self.bits)
        } else {
            format!("{}-bit", self.bits)
        };
        format!(
            "{kind} {bits}{}, {} channel(s), {} Hz",
            if self.extensible { " (extensible)" } else { "" },
            self.channels,
            self.sample_rate
        )
    }
}

/// How the data chunk's samples are stored.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    /// Unsigned 8-bit (offset 128).
    U8,
    I16,
    I24,
    I32,
    F32,
}

pub(crate) struct WavSource<R> {
    reader: R,
    ctx: OpenCtx,
    info: StreamInfo,
    encoding: Encoding,
    /// Significant bits per sample (valid bits; 24 for float32).
    sample_bits: u32,
    block_align: usize,
    /// Per-channel factor from the stored value to engineering units.
    factor: Vec<f64>,
    /// Frames the header promises (`None`: read to the end of the file).
    promised: Option<u64>,
    frames_read: u64,
    raw: Vec<u8>,
    /// Bytes after the last complete frame when the data ended early.
    partial_bytes: usize,
    ended_early: bool,
    fixed_warnings: Vec<Warning>,
}

fn not_wav(ctx: &OpenCtx, head: &[u8]) -> IoError {
    let looks_text = !head.is_empty()
        && head
            .iter()
            .take(512)
            .all(|&b| b == b'\n' || b == b'\r' || b == b'\t' || (0x20..0x7f).contains(&b));
    if let Some(other) = super::sniff::other_format(head) {
        return ctx.invalid(
            format!("not a WAV file: this is {}", other.what),
            Some(other.hint),
        );
    }
    let (problem, hint) = if head.starts_with(b"RIFX") {
        (
            "big-endian RIFX WAV files are not supported".to_string(),
            "convert it to a little-endian WAV (e.g. with sox)",
        )
    } else if head.starts_with(b"RF64") {
        (
            "RF64 (64-bit RIFF) WAV files are not supported".to_string(),
            "split the recording into WAV files under 4 GiB, or export CSV",
        )
    } else if looks_text {
        (
            "not a WAV file: it starts with text, not a 'RIFF....WAVE' header".to_string(),
            "if it is a CSV file, pass `format` csv or give it a .csv extension",
        )
    } else {
        (
            "not a WAV file: it does not start with a 'RIFF....WAVE' header".to_string(),
            "modalkit reads WAV (RIFF) and CSV text files; check that this is the recording",
        )
    };
    ctx.invalid(problem, Some(hint))
}

impl<R: BufRead> WavSource<R> {
    pub(crate) fn open(mut reader: R, ctx: OpenCtx, opts: &ReadOptions) -> Result<Self, IoError> {
        let head = reader.fill_buf().map_err(|e| ctx.io_err(e))?.to_vec();
        let mut riff = [0u8; 12];
        if read_full(&mut reader, &mut riff).map_err(|e| ctx.io_err(e))? < 12
            || &riff[0..4] != b"RIFF"
            || &riff[8..12] != b"WAVE"
        {
            return Err(not_wav(&ctx, &head));
        }
        let mut fmt_bytes: Option<Vec<u8>> = None;
        let data_len = loop {
            let mut hdr = [0u8; 8];
            if read_full(&mut reader, &mut hdr).map_err(|e| ctx.io_err(e))? < 8 {
                return Err(ctx.invalid(
                    "the WAV file has no data chunk (it ends in the header)",
                    Some("the file is cut short or not a recording"),
                ));
            }
            let len = u32::from_le_bytes([hdr[4], hdr[5], hdr[6], hdr[7]]);
            match &hdr[0..4] {
                b"fmt " => {
                    if !(16..=MAX_FMT_BYTES).contains(&len) {
                        return Err(ctx.invalid(
                            format!("the WAV format chunk has an impossible size ({len} bytes)"),
                            None,
                        ));
                    }
                    let mut b = vec![0u8; len as usize + (len as usize & 1)];
                    let got = read_full(&mut reader, &mut b).map_err(|e| ctx.io_err(e))?;
                    if got < len as usize {
                        return Err(ctx.invalid("the WAV format chunk is cut short", None));
                    }
                    b.truncate(len as usize);
                    fmt_bytes = Some(b);
                }
                b"data" => break len,
                _ => {
                    let skip = u64::from(len) + u64::from(len & 1);
                    let skipped =
                        std::io::copy(&mut (&mut reader).take(skip), &mut std::io::sink())
                            .map_err(|e| ctx.io_err(e))?;
                    if skipped < skip {
                        return Err(ctx.invalid(
                            "the WAV file has no data chunk (it ends in the header)",
                            Some("the file is cut short or not a recording"),
                        ));
                    }
                }
            }
        };
        let fmt_bytes = fmt_bytes
            .ok_or_else(|| ctx.invalid("the WAV file has no format chunk before its data", None))?;
        let fmt = Fmt::parse(&fmt_bytes)
            .ok_or_else(|| ctx.invalid("the WAV format chunk is too short", None))?;
        let encoding = match (fmt.tag, fmt.bits) {
            (WAVE_FORMAT_PCM, 8) => Encoding::U8,
            (WAVE_FORMAT_PCM, 16) => Encoding::I16,
            (WAVE_FORMAT_PCM, 24) => Encoding::I24,
            (WAVE_FORMAT_PCM, 32) => Encoding::I32,
            (WAVE_FORMAT_IEEE_FLOAT, 32) => Encoding::F32,
            _ => {
                return Err(IoError::UnsupportedWav {
                    path: ctx.name.clone(),
                    found: fmt.describe(),
                });
            }
        };
        validate_with_hound(&ctx, &fmt_bytes, &fmt)?;
        let block_align = usize::from(fmt.block_align);
        let nch = usize::from(fmt.channels);
        if nch == 0 || block_align != nch * usize::from(fmt.bits / 8) {
            return Err(ctx.invalid(
                format!(
                    "inconsistent WAV format chunk: {} bytes per frame for {}",
                    fmt.block_align,
                    fmt.describe()
                ),
                None,
            ));
        }
        let promised = match data_len {
            DATA_LEN_UNKNOWN | 0 => None,
            n => Some(u64::from(n) / block_align as u64),
        };
        if promised == Some(0) {
            return Err(ctx.invalid(
                format!("the WAV file holds no samples ({})", fmt.describe()),
                None,
            ));
        }
        let mut fixed_warnings = Vec::new();
        if let Some(p) = promised
            && u64::from(data_len) != p * block_align as u64
        {
            fixed_warnings.push(Warning::new(
                super::codes::WAV_PARTIAL_FRAME,
                format!(
                    "the data chunk length ({data_len} bytes) is not a whole number of {block_align}-byte frames; the last {} bytes are ignored",
                    u64::from(data_len) - p * block_align as u64
                ),
            ));
        }

        let mut channels: Vec<ChannelInfo> = (1..=nch)
            .map(|i| ChannelInfo {
                name: format!("ch{i}"),
                unit: String::new(),
                full_scale: None,
            })
            .collect();
        let scale = apply_channel_options(&ctx, &mut channels, opts)?;
        // Integer codes map to [-1, 1): divide by 2^(container bits - 1). Samples with fewer
        // valid bits are left-justified in their container (WAVEFORMATEXTENSIBLE), so the same
        // divisor holds and the largest code is 1 - 2^-(valid bits - 1).
        let code_full_scale = match encoding {
            Encoding::U8 => Some(128.0),
            Encoding::I16 => Some(32_768.0),
            Encoding::I24 => Some(8_388_608.0),
            Encoding::I32 => Some(2_147_483_648.0),
            Encoding::F32 => None,
        };
        let factor: Vec<f64> = scale
            .iter()
            .map(|s| code_full_scale.map_or(*s, |fs| s / fs))
            .collect();
        // Largest and smallest codes as container integers (valid bits left-justified),
        // multiplied exactly as `decode` does so that full-scale samples compare equal.
        let shift = i32::from(fmt.bits) - i32::from(fmt.valid_bits);
        let code_range = match encoding {
            Encoding::U8 => Some((-128.0, 127.0)),
            Encoding::F32 => None,
            _ => {
                let top = 2f64.powi(i32::from(fmt.valid_bits) - 1);
                let step = 2f64.powi(shift);
                Some((-top * step, (top - 1.0) * step))
            }
        };
        if let Some((lo_code, hi_code)) = code_range {
            for (c, k) in channels.iter_mut().zip(&factor) {
                let (a, b) = (lo_code * k, hi_code * k);
                c.full_scale = Some((a.min(b), a.max(b)));
            }
        }
        let sample_rate_hz = match opts.fs {
            Some(fs) => {
                if fs != f64::from(fmt.sample_rate) {
                    let stated = f64::from(fmt.sample_rate);
                    fixed_warnings.push(crate::io::fs_override(fs, stated, "WAV header"));
                }
                fs
            }
            None if fmt.sample_rate == 0 => {
                return Err(ctx.invalid(
                    "the WAV header gives a sample rate of 0 Hz",
                    Some("pass the acquisition's sample rate with `fs` HZ"),
                ));
            }
            None => f64::from(fmt.sample_rate),
        };
        if promised.is_none() {
            fixed_warnings.push(Warning::new(
                super::codes::WAV_LENGTH_UNKNOWN,
                format!(
                    "the WAV header does not give the data length (0x{data_len:08X}); reading to the end of the file"
                ),
            ));
        }
        let info = StreamInfo {
            format: Format::Wav,
            sample_rate_hz,
            channels,
            frames_hint: promised,
            source: ctx.source(Format::Wav, format!("WAV, {}", fmt.describe())),
            metadata: Vec::new(),
        };
        Ok(WavSource {
            reader,
            ctx,
            info,
            encoding,
            sample_bits: match encoding {
                Encoding::F32 => crate::spectral::F32_MANTISSA_BITS,
                _ => u32::from(fmt.valid_bits.min(fmt.bits)),
            },
            block_align,
            factor,
            promised,
            frames_read: 0,
            raw: Vec::new(),
            partial_bytes: 0,
            ended_early: false,
            fixed_warnings,
        })
    }
}

/// Lets hound check the format chunk (channel count, block align, bits, sub-format) on a
/// minimal header built from it; its verdict is reported with what the file is.
fn validate_with_hound(ctx: &OpenCtx, fmt_bytes: &[u8], fmt: &Fmt) -> Result<(), IoError> {
    let mut hdr = Vec::with_capacity(64);
    hdr.extend_from_slice(b"RIFF");
    hdr.extend_from_slice(&(4 + 8 + fmt_bytes.len() as u32 + 8).to_le_bytes());
    hdr.extend_from_slice(b"WAVE");
    hdr.extend_from_slice(b"fmt ");
    hdr.extend_from_slice(&(fmt_bytes.len() as u32).to_le_bytes());
    hdr.extend_from_slice(fmt_bytes);
    if fmt_bytes.len() % 2 == 1 {
        hdr.push(0);
    }
    hdr.extend_from_slice(b"data");
    hdr.extend_from_slice(&0u32.to_le_bytes());
    match hound::WavReader::new(std::io::Cursor::new(hdr)) {
        Ok(r) => {
            let spec = r.spec();
            let float = spec.sample_format == hound::SampleFormat::Float;
            if spec.channels != fmt.channels || float != (fmt.tag == WAVE_FORMAT_IEEE_FLOAT) {
                return Err(ctx.invalid(
                    format!("inconsistent WAV format chunk ({})", fmt.describe()),
                    None,
                ));
            }
            Ok(())
        }
        Err(hound::Error::Unsupported) => Err(IoError::UnsupportedWav {
            path: ctx.name.clone(),
            found: fmt.describe(),
        }),
        Err(e) => Err(ctx.invalid(
            format!("malformed WAV format chunk ({}): {e}", fmt.describe()),
            None,
        )),
    }
}

/// Decodes whole frames of `raw` into per-channel vectors (appended). The encoding is chosen
/// once per block, so each channel is one tight loop over its samples (no per-sample branch;
/// the single-channel float case compiles to vector conversions).
fn decode(
    raw: &[u8],
    encoding: Encoding,
    block_align: usize,
    factor: &[f64],
    out: &mut [Vec<f64>],
) {
    match encoding {
        Encoding::U8 => decode_as::<1>(raw, block_align, factor, out, |s| f64::from(s[0]) - 128.0),
        Encoding::I16 => decode_as::<2>(raw, block_align, factor, out, |s| {
            f64::from(i16::from_le_bytes(s))
        }),
        // Place the 3 bytes in the top of an i32 and shift back to sign-extend.
        Encoding::I24 => decode_as::<3>(raw, block_align, factor, out, |s| {
            f64::from(i32::from_le_bytes([0, s[0], s[1], s[2]]) >> 8)
        }),
        Encoding::I32 => decode_as::<4>(raw, block_align, factor, out, |s| {
            f64::from(i32::from_le_bytes(s))
        }),
        Encoding::F32 => decode_as::<4>(raw, block_align, factor, out, |s| {
            f64::from(f32::from_le_bytes(s))
        }),
    }
}

/// One channel at a time: sample `W` bytes wide at byte `c * W` of every `block_align`-byte
/// frame, converted by `code` and multiplied by the channel's factor.
#[inline(always)]
fn decode_as<const W: usize>(
    raw: &[u8],
    block_align: usize,
    factor: &[f64],
    out: &mut [Vec<f64>],
    code: impl Fn([u8; W]) -> f64 + Copy,
) {
    if block_align == W {
        // Single channel: the samples are contiguous.
        if let (Some(o), Some(&k)) = (out.first_mut(), factor.first()) {
            // Whole arrays, not slices: no length check per sample, so the loop vectorizes.
            o.extend(raw.as_chunks::<W>().0.iter().map(|&s| code(s) * k));
        }
        return;
    }
    for (c, (o, &k)) in out.iter_mut().zip(factor).enumerate() {
        let at = c * W;
        // `open` checked block_align == channels * W, so every frame holds the sample.
        o.extend(raw.chunks_exact(block_align).map(|f| {
            let s = f
                .get(at..at + W)
                .and_then(|s| <[u8; W]>::try_from(s).ok())
                .unwrap_or([0; W]);
            code(s) * k
        }));
    }
}

impl<R: BufRead> FrameSource for WavSource<R> {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn read_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        for o in out.iter_mut() {
            o.clear();
        }
        self.append_block(out, max_frames)
    }

    fn append_block(&mut self, out: &mut [Vec<f64>], max_frames: usize) -> Result<usize, IoError> {
        if self.ended_early {
            return Ok(0);
        }
        let remaining = self
            .promised
            .map_or(u64::MAX, |p| p.saturating_sub(self.frames_read));
        let cap = (MAX_BLOCK_BYTES / self.block_align).max(1);
        let want = (max_frames.min(cap) as u64).min(remaining) as usize;
        if want == 0 {
            return Ok(0);
        }
        self.raw.resize(want * self.block_align, 0);
        let got = read_full(&mut self.reader, &mut self.raw).map_err(|e| self.ctx.io_err(e))?;
        let frames = got / self.block_align;
        if frames < want {
            self.ended_early = true;
            self.partial_bytes = got % self.block_align;
            if self.frames_read + frames as u64 == 0 {
                if let Some(promised) = self.promised {
                    return Err(IoError::Truncated {
                        path: self.ctx.name.clone(),
                        promised,
                    });
                }
                return Err(self.ctx.invalid("the WAV file holds no samples", None));
            }
        }
        let start: Vec<usize> = out.iter().map(Vec::len).collect();
        decode(
            &self.raw[..frames * self.block_align],
            self.encoding,
            self.block_align,
            &self.factor,
            out,
        );
        if self.encoding == Encoding::F32 {
            // NaN or infinity in a float WAV is damaged data, refused as in CSV cells.
            for (c, (o, &from)) in out.iter().zip(&start).enumerate() {
                let o = o.get(from..).unwrap_or(&[]);
                // A branch-free scan first (vectorizes); the position only on failure.
                if o.iter().fold(true, |ok, v| ok & v.is_finite()) {
                    continue;
                }
                if let Some(k) = o.iter().position(|v| !v.is_finite()) {
                    return Err(self.ctx.invalid(
                        format!(
                            "frame {} of channel {} ('{}') is {}, not a finite number",
                            self.frames_read + k as u64,
                            c + 1,
                            self.info.channels.get(c).map_or("", |ch| ch.name.as_str()),
                            o[k]
                        ),
                        Some("the recording is damaged there; export it again or cut it out"),
                    ));
                }
            }
        }
        self.frames_read += frames as u64;
        Ok(frames)
    }

    fn sample_bits(&self) -> Option<u32> {
        Some(self.sample_bits)
    }

    /// Integer samples times a finite factor are finite, and float samples are checked as
    /// they are decoded.
    fn finite(&self) -> bool {
        true
    }

    fn warnings(&self) -> Vec<Warning> {
        let mut w = self.fixed_warnings.clone();
        if self.ended_early
            && let Some(promised) = self.promised
        {
            w.push(Warning::new(
                super::codes::TRUNCATED_WAV,
                format!(
                    "the WAV header promises {promised} frames but the file holds only {} complete frames{}; the acquisition probably stopped early. Read the {} frames there are",
                    self.frames_read,
                    if self.partial_bytes > 0 {
                        format!(" (and {} bytes of an incomplete frame, ignored)", self.partial_bytes)
                    } else {
                        String::new()
                    },
                    self.frames_read
                ),
            ));
        }
        w
    }
}
