//! Formats read whole into memory and then handed out block by block (UFF, LVM): their
//! datasets or segments must be seen in full before the channels are known.

use std::io::BufRead;

use super::{
    ChannelInfo, Format, FrameSource, IoError, OpenCtx, ReadOptions, StreamInfo,
    apply_channel_options,
};
use crate::{Recording, Warning};

/// A recording already in memory, as a [`FrameSource`].
pub(crate) struct MemorySource {
    info: StreamInfo,
    channels: Vec<Vec<f64>>,
    pos: usize,
    warnings: Vec<Warning>,
}

impl MemorySource {
    /// Wraps a recording read from `ctx` in `format`, applying `--fs`, `--names`, `--units` and
    /// `--scale`.
    pub(crate) fn new(
        rec: Recording,
        mut warnings: Vec<Warning>,
        format: Format,
        ctx: &OpenCtx,
        opts: &ReadOptions,
    ) -> Result<Self, IoError> {
        let mut infos: Vec<ChannelInfo> = rec
            .channels
            .iter()
            .map(|c| ChannelInfo {
                name: c.name.clone(),
                unit: c.unit.clone(),
                full_scale: None,
            })
            .collect();
        let scale = apply_channel_options(ctx, &mut infos, opts)?;
        let mut sample_rate_hz = rec.sample_rate_hz;
        if let Some(fs) = opts.fs {
            if ((fs - sample_rate_hz) / sample_rate_hz).abs() > 1e-9 {
                warnings.push(crate::io::fs_override(fs, sample_rate_hz, "file"));
            }
            sample_rate_hz = fs;
        }
        let frames = rec.len();
        let channels: Vec<Vec<f64>> = rec
            .channels
            .into_iter()
            .zip(&scale)
            .map(|(c, &k)| {
                if k == 1.0 {
                    c.samples
                } else {
                    c.samples.into_iter().map(|x| x * k).collect()
                }
            })
            .collect();
        Ok(MemorySource {
            info: StreamInfo {
                format,
                sample_rate_hz,
                channels: infos,
                frames_hint: Some(frames as u64),
                source: ctx.source(format, rec.source.description),
                metadata: rec.metadata,
            },
            channels,
            pos: 0,
            warnings,
        })
    }
}

impl FrameSource for MemorySource {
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
        let len = self.channels.first().map_or(0, Vec::len);
        let end = self.pos.saturating_add(max_frames).min(len);
        for (o, c) in out.iter_mut().zip(&self.channels) {
            o.extend_from_slice(&c[self.pos..end]);
        }
        let got = end - self.pos;
        self.pos = end;
        Ok(got)
    }

    fn warnings(&self) -> Vec<Warning> {
        self.warnings.clone()
    }
}

/// Reads all of `reader` (bounded by what the reader holds; a file is read once).
pub(crate) fn read_all(mut reader: impl BufRead, ctx: &OpenCtx) -> Result<Vec<u8>, IoError> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).map_err(|e| ctx.io_err(e))?;
    Ok(bytes)
}

/// A UFF file's time responses as a stream.
pub(crate) fn open_uff(
    reader: impl BufRead,
    ctx: OpenCtx,
    opts: &ReadOptions,
) -> Result<MemorySource, IoError> {
    let bytes = read_all(reader, &ctx)?;
    let file = super::uff::parse(&bytes, &ctx.name, &opts.uff)?;
    let (rec, warnings) = file.into_recording(&ctx.name)?;
    MemorySource::new(rec, warnings, Format::Uff, &ctx, opts)
}

/// An LVM file as a stream.
pub(crate) fn open_lvm(
    reader: impl BufRead,
    ctx: OpenCtx,
    opts: &ReadOptions,
) -> Result<MemorySource, IoError> {
    let bytes = read_all(reader, &ctx)?;
    let (rec, warnings) = super::lvm::parse(&bytes, &ctx.name, opts.fs)?;
    MemorySource::new(rec, warnings, Format::Lvm, &ctx, opts)
}
