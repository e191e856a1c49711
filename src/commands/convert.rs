//! `convert`: time data between CSV, WAV, UFF 58/58b and LVM, and FRFs between the FRF CSV of
//! `frf` and UFF 58. The output format comes from the output's extension; names, units,
//! node/direction and the sample rate are kept. The converted file comes back as bytes, for
//! the front end to place.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use super::CommandError;
use super::input;
use crate::frf::FrfResult;
use crate::io::uff::{self, write::WriteOptions};
use crate::io::{self, IoError, ReadOptions, WavEncoding};
use crate::{Recording, Warning};

/// The formats `convert` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConvertFormat {
    /// CSV: a time column and one column per channel, or an FRF CSV.
    Csv,
    /// WAV, float32.
    Wav,
    /// LabVIEW Measurement file.
    Lvm,
    /// UFF 58 (ASCII) or 58b (binary), time responses or FRFs.
    Uff,
}

impl ConvertFormat {
    /// The format named by a file's extension (`.csv`, `.wav`, `.lvm`, `.uff`/`.unv`/`.uf`).
    pub fn from_path(path: &Path) -> Result<Self, CommandError> {
        match extension(path).as_str() {
            "csv" => Ok(ConvertFormat::Csv),
            "wav" => Ok(ConvertFormat::Wav),
            "lvm" => Ok(ConvertFormat::Lvm),
            "uff" | "unv" | "uf" => Ok(ConvertFormat::Uff),
            _ => Err(CommandError::Data {
                message: format!(
                    "cannot tell the output format of '{}' from its extension",
                    path.display()
                ),
                hint: Some("name the output .csv, .wav, .lvm or .uff".into()),
            }),
        }
    }
}

fn extension(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// What to convert into what.
#[derive(Debug, Clone)]
pub struct ConvertRequest {
    /// The input file.
    pub input: PathBuf,
    /// The format to write.
    pub format: ConvertFormat,
    /// How to read the input (time data).
    pub read: ReadOptions,
    /// How to write UFF (binary 58b or ASCII 58, double or single precision).
    pub uff: WriteOptions,
}

/// What was converted.
#[derive(Debug, Clone, PartialEq)]
pub enum Converted {
    /// FRFs (an FRF CSV, or a UFF file with FRFs and no time responses).
    Frf {
        /// Number of FRFs (outputs).
        outputs: usize,
        /// Frequency lines per FRF.
        lines: usize,
    },
    /// A time recording.
    Time {
        /// Channels written.
        channels: usize,
        /// Samples per channel.
        samples: usize,
        /// Sample rate, Hz.
        sample_rate_hz: f64,
    },
}

/// The converted file.
#[derive(Debug, Clone)]
pub struct ConvertOutput {
    /// What the file holds.
    pub converted: Converted,
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// The reader's warnings (time data).
    pub warnings: Vec<Warning>,
}

/// Reads the input and encodes it in the requested format.
pub fn run(req: &ConvertRequest) -> Result<ConvertOutput, CommandError> {
    if let Some(frf) = frf_input(&req.input, &req.read)? {
        let bytes = match req.format {
            ConvertFormat::Uff => {
                let mut b = Vec::new();
                uff::write::write_frf(&frf, frf.settings.estimator, None, &req.uff, &mut b)?;
                b
            }
            ConvertFormat::Csv => frf.to_csv().into_bytes(),
            ConvertFormat::Wav | ConvertFormat::Lvm => {
                return Err(CommandError::Data {
                    message: "FRFs cannot be written as WAV or LVM".into(),
                    hint: Some("name the output .csv or .uff".into()),
                });
            }
        };
        return Ok(ConvertOutput {
            converted: Converted::Frf {
                outputs: frf.outputs.len(),
                lines: frf.frequency_hz.len(),
            },
            bytes,
            warnings: Vec::new(),
        });
    }
    let (rec, warnings, _) = input::load(&req.input, &req.read, false)?;
    let bytes = encode(&rec, req.format, &req.uff)?;
    Ok(ConvertOutput {
        converted: Converted::Time {
            channels: rec.channels.len(),
            samples: rec.len(),
            sample_rate_hz: rec.sample_rate_hz,
        },
        bytes,
        warnings,
    })
}

fn encode(rec: &Recording, format: ConvertFormat, opts: &WriteOptions) -> Result<Vec<u8>, IoError> {
    let mut b = Vec::new();
    match format {
        ConvertFormat::Wav => {
            let mut cursor = std::io::Cursor::new(Vec::new());
            io::write_wav_to(rec, &mut cursor, WavEncoding::Float32)?;
            b = cursor.into_inner();
        }
        ConvertFormat::Csv => io::write_csv(rec, &mut b)?,
        ConvertFormat::Lvm => io::write_lvm(rec, &mut b)?,
        ConvertFormat::Uff => uff::write::write_recording(rec, opts, &mut b)?,
    }
    Ok(b)
}

/// The FRFs of the input, when it is an FRF CSV or a UFF file with FRFs and no time data.
fn frf_input(path: &Path, read: &ReadOptions) -> Result<Option<FrfResult>, CommandError> {
    let name = path.display().to_string();
    let read_err = |source| IoError::Io {
        path: name.clone(),
        source,
    };
    if uff::is_uff_path(path) {
        let bytes = std::fs::read(path).map_err(read_err)?;
        let file = uff::parse(&bytes, &name, &read.uff)?;
        let time = file.functions().any(|(f, _)| f.function_type == 1);
        let frf = file.functions().any(|(f, _)| f.function_type == 4);
        if frf && !time {
            return Ok(Some(file.frf_result(&name)?));
        }
        return Ok(None);
    }
    if extension(path) == "csv" {
        let f = std::fs::File::open(path).map_err(read_err)?;
        let mut first = String::new();
        std::io::BufReader::new(f)
            .read_line(&mut first)
            .map_err(read_err)?;
        if first.trim_start().starts_with("# modalkit: frf") {
            return FrfResult::read_csv(path)
                .map(Some)
                .map_err(|source| CommandError::Frf { source, hint: None });
        }
    }
    Ok(None)
}
