//! [`FrfResult`]: the FRFs of one test with their coherence, averages, hit log and settings,
//! and its CSV form (written by `modalkit frf --out`, read back by `modalkit modes`).
//!
//! CSV layout: `# key: value` comment lines with the settings, then a header
//! `frequency_hz,<out>.h1_re,<out>.h1_im,<out>.h2_re,<out>.h2_im,<out>.coherence,<out>.random_error,...`
//! (one group of six columns per output channel), then one row per frequency line. Numbers are
//! written in shortest round-trip form, so reading gives back the same values.

use std::fmt::Write as _;

use num_complex::Complex64;
use serde::Serialize;
use serde_json::Value;

use super::FrfError;
use super::form::{
    FrfForm, UNKNOWN_FORM, convert, frf_unit, motion_unit, parse_form, si_motion_unit,
};
use crate::Warning;

/// Which estimator a result's primary FRF is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// H1 = G_fx / G_ff: unbiased by noise on the output (the default).
    H1,
    /// H2 = G_xx / conj(G_fx): unbiased by noise on the input.
    H2,
}

impl Estimator {
    /// The estimator's name in settings and JSON: `h1` or `h2`.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::H1 => "h1",
            Estimator::H2 => "h2",
        }
    }
    /// The estimator named `s` (case-insensitive), if any.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "h1" => Some(Estimator::H1),
            "h2" => Some(Estimator::H2),
            _ => None,
        }
    }
}

impl std::str::FromStr for Estimator {
    type Err = String;

    /// [`Estimator::parse`], with a message naming the accepted values.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Estimator::parse(s).ok_or_else(|| format!("'{s}' is not h1 or h2"))
    }
}

impl std::fmt::Display for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How the structure was excited, which decides how spectra are averaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Excitation {
    /// Hammer hits: one frame per hit, averaged over accepted hits.
    Impact,
    /// Shaker with random excitation: Welch segments of a long record.
    Random,
}

impl Excitation {
    /// The excitation's name in settings and JSON: `impact` or `random`.
    pub fn name(self) -> &'static str {
        match self {
            Excitation::Impact => "impact",
            Excitation::Random => "random",
        }
    }
    /// The excitation named `s` (case-insensitive), if any.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "impact" => Some(Excitation::Impact),
            "random" => Some(Excitation::Random),
            _ => None,
        }
    }
}

impl std::str::FromStr for Excitation {
    type Err = String;

    /// [`Excitation::parse`], with a message naming the accepted values.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Excitation::parse(s).ok_or_else(|| format!("'{s}' is not impact or random"))
    }
}

impl std::fmt::Display for Excitation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The exponential window applied to an impact test, kept so damping can be corrected:
/// every pole moves left by 1/tau, so `zeta_true = zeta_measured - 1 / (tau_s * w_n)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ExponentialWindow {
    /// Window value at the last sample of the frame.
    pub end_value: f64,
    /// Time constant of w(t) = exp(-t / tau), t from the frame start, in s.
    pub tau_s: f64,
}

impl ExponentialWindow {
    /// Decay rate the window adds to every mode, 1/tau in 1/s (zeta * w_n grows by this).
    pub fn added_decay_rate_per_s(&self) -> f64 {
        1.0 / self.tau_s
    }

    /// The true damping of a mode at `natural_frequency_hz` whose damping ratio was measured
    /// on this windowed data (see [`crate::damping::remove_exponential_window`]).
    ///
    /// ```
    /// let w = modalkit::frf::ExponentialWindow { end_value: 0.01, tau_s: 0.5 };
    /// let added = 1.0 / (0.5 * 2.0 * std::f64::consts::PI * 10.0);
    /// let c = w.correct(0.02 + added, 10.0).unwrap();
    /// assert!((c.zeta - 0.02).abs() < 1e-12);
    /// ```
    pub fn correct(
        &self,
        zeta_measured: f64,
        natural_frequency_hz: f64,
    ) -> Result<crate::damping::ExponentialWindowCorrection, crate::damping::DampingError> {
        crate::damping::remove_exponential_window(zeta_measured, natural_frequency_hz, self.tau_s)
    }
}

/// One entry of the hit log.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct HitRecord {
    /// The file the hit came from.
    pub source: String,
    /// Frame start (pre-trigger included) in s from the start of that file.
    pub start_s: f64,
    /// Largest force excursion from the baseline, in the force channel's unit.
    pub peak_force: f64,
    /// Time the force stays above 10 % of its peak, in s.
    pub pulse_width_s: f64,
    /// Frequency where the pulse's force spectrum has fallen 10 dB below its low-frequency
    /// level: the band the hit actually excited (the hammer tip's reach). NaN (null in JSON)
    /// for a frame without a pulse.
    #[schemars(with = "Option<f64>")]
    pub bandwidth_hz: f64,
    /// Whether the hit went into the average.
    pub accepted: bool,
    /// `ok`, or the check that rejected it (`double-hit`, `overload`, `no-impact`, `weak-hit`,
    /// `outlier`), or for an accepted hit a caution (`response-not-decayed`).
    pub reason: String,
    /// A sentence explaining the reason.
    pub detail: String,
}

/// The band every accepted hit excited: the smallest -10 dB force bandwidth among them, in Hz
/// (infinite when no hit was accepted, or for random excitation, which has no hit log).
///
/// ```
/// let r = modalkit::frf::FrfResult::example();
/// assert_eq!(r.excited_band_hz(), f64::INFINITY);
/// ```
pub fn accepted_bandwidth_hz(hits: &[HitRecord]) -> f64 {
    hits.iter()
        .filter(|h| h.accepted)
        .map(|h| h.bandwidth_hz)
        .fold(f64::INFINITY, f64::min)
}

/// Every parameter the estimate actually used.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FrfSettings {
    /// Which FRF is primary.
    pub estimator: Estimator,
    /// Impact or random.
    pub excitation: Excitation,
    /// `none`, `hann` or `force-exponential` for impact; the Welch window name for random.
    pub window: String,
    /// Samples per frame (impact) or per segment (random, nperseg).
    pub frame_len: usize,
    /// Overlap between Welch segments (random); 0 for impact.
    pub noverlap: usize,
    /// FFT length.
    pub nfft: usize,
    /// Pre-trigger samples before each pulse (impact).
    pub pretrigger: usize,
    /// Trigger level in noise standard deviations above the baseline (impact).
    pub trigger_level_sigmas: f64,
    /// Force window length in s from the frame start, when a force window was used.
    pub force_window_s: Option<f64>,
    /// The exponential window, when one was applied.
    pub exponential: Option<ExponentialWindow>,
    /// Detrending of Welch segments (random).
    pub detrend: String,
}

/// The FRF between the input and one output channel.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFrf {
    /// The output channel's name.
    pub name: String,
    /// The output channel's unit.
    pub unit: String,
    /// Receptance, mobility or accelerance, from the output unit.
    /// `None` when the output unit is not a motion unit (e.g. `V`).
    pub form: Option<FrfForm>,
    /// The FRF's unit, e.g. `(m/s^2)/N`.
    pub frf_unit: String,
    /// H1 = G_fx / G_ff.
    pub h1: Vec<Complex64>,
    /// H2 = G_xx / conj(G_fx).
    pub h2: Vec<Complex64>,
    /// Ordinary coherence |G_fx|^2 / (G_ff G_xx), 0..1. Identically 1 for a single average,
    /// where it carries no information.
    pub coherence: Vec<f64>,
    /// Normalized random error of |H1| (Bendat and Piersol), sqrt(1 - g2) / (|g| sqrt(2 n_d));
    /// `None` with a single average, where it cannot be estimated.
    pub random_error: Option<Vec<f64>>,
}

impl OutputFrf {
    /// The FRF of the chosen estimator.
    pub fn h(&self, estimator: Estimator) -> &[Complex64] {
        match estimator {
            Estimator::H1 => &self.h1,
            Estimator::H2 => &self.h2,
        }
    }
}

/// FRFs of one test: one input (force), one or more outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfResult {
    /// Frequency lines f_m = m fs / nfft, m = 0..=nfft/2, in Hz.
    pub frequency_hz: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
    /// The input (force) channel's name and unit.
    pub input_name: String,
    /// The input channel's unit.
    pub input_unit: String,
    /// One FRF per output channel.
    pub outputs: Vec<OutputFrf>,
    /// Hits (impact) or Welch segments (random) averaged.
    pub averages: usize,
    /// The hit log (impact; empty for random excitation and for results read from CSV).
    pub hits: Vec<HitRecord>,
    /// The settings used.
    pub settings: FrfSettings,
    /// Warnings with stable codes.
    pub warnings: Vec<Warning>,
}

impl FrfResult {
    /// Frequency resolution in Hz.
    pub fn df_hz(&self) -> f64 {
        self.sample_rate_hz / self.settings.nfft.max(1) as f64
    }

    /// The band every accepted hit excited ([`accepted_bandwidth_hz`] of the hit log).
    pub fn excited_band_hz(&self) -> f64 {
        accepted_bandwidth_hz(&self.hits)
    }

    /// Whether the coherence can say anything (more than one average).
    pub fn coherence_informative(&self) -> bool {
        self.averages > 1
    }

    /// The FRFs in another form: every output's H1 and H2 multiplied by (j w)^k (see
    /// [`super::form::convert`]) and by its unit's factor to SI, so the result is in `m`, `m/s`
    /// or `m/s^2` per input unit, and each output's `unit`, `form` and `frf_unit` say so.
    /// Coherence and random error do not change (a known factor cancels in them). Outputs
    /// already in that form are left as they are (in their own unit). At 0 Hz a division by
    /// j w has no finite answer: NaN there. An output whose unit is not a motion unit is an
    /// error (its form is unknown).
    ///
    /// ```
    /// use modalkit::frf::{FrfForm, FrfResult};
    /// let r = FrfResult::example(); // accelerance, (m/s^2)/N, lines 0 and 0.5 Hz
    /// let x = r.to_form(FrfForm::Receptance).unwrap();
    /// let w = 2.0 * std::f64::consts::PI * 0.5;
    /// assert_eq!(x.outputs[0].frf_unit, "m/N");
    /// assert!((x.outputs[0].h1[1] - r.outputs[0].h1[1] / -(w * w)).norm() < 1e-15);
    /// ```
    pub fn to_form(&self, to: FrfForm) -> Result<FrfResult, FrfError> {
        let mut out = self.clone();
        for o in &mut out.outputs {
            let unit = motion_unit(&o.unit);
            let Some(from) = o.form.or(unit.form) else {
                return Err(FrfError::BadSetting(format!(
                    "cannot convert output '{}' to {}: its unit '{}' is not a motion unit \
                     (m, mm, m/s, mm/s, m/s^2, g, ...), so its form is unknown",
                    o.name,
                    to.name(),
                    o.unit
                )));
            };
            if from == to {
                continue;
            }
            let scale = |h: &[Complex64]| -> Vec<Complex64> {
                convert(h, &self.frequency_hz, from, to)
                    .into_iter()
                    .map(|v| v * unit.to_si)
                    .collect()
            };
            o.h1 = scale(&o.h1);
            o.h2 = scale(&o.h2);
            o.form = Some(to);
            o.unit = si_motion_unit(to).to_string();
            o.frf_unit = frf_unit(&o.unit, &self.input_unit);
        }
        Ok(out)
    }

    /// The output named `name` (case-insensitive).
    pub fn output(&self, name: &str) -> Option<&OutputFrf> {
        self.outputs
            .iter()
            .find(|o| o.name.eq_ignore_ascii_case(name))
    }

    /// The JSON fields `modalkit frf --json` prints (cli.md): `frequency_hz`, `frf`,
    /// `averages`, `hits`, plus `input_channel` (name and unit of the force channel), `estimator`, `excitation`, `df_hz`,
    /// `coherence_informative`, `exponential_window`. NaN becomes null.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self.json_fields()).unwrap_or(Value::Null)
    }

    /// The fields of [`FrfResult::to_json`] as a borrowed, serializable view: written with
    /// `serde_json::to_writer` it streams the arrays without building a `Value` tree first.
    pub fn json_fields(&self) -> FrfJson<'_> {
        FrfJson {
            frequency_hz: &self.frequency_hz,
            df_hz: self.df_hz(),
            input_channel: JsonInput {
                name: &self.input_name,
                unit: &self.input_unit,
            },
            estimator: self.settings.estimator.name(),
            excitation: self.settings.excitation.name(),
            frf: self
                .outputs
                .iter()
                .map(|o| JsonOutput {
                    output: &o.name,
                    unit: &o.frf_unit,
                    output_unit: &o.unit,
                    form: o.form.map_or(UNKNOWN_FORM, FrfForm::name),
                    h1: ComplexJson(&o.h1),
                    h2: ComplexJson(&o.h2),
                    coherence: &o.coherence,
                    random_error: o.random_error.as_deref(),
                })
                .collect(),
            averages: self.averages,
            coherence_informative: self.coherence_informative(),
            hits: &self.hits,
            hits_accepted: self.hits.iter().filter(|h| h.accepted).count(),
            exponential_window: self.settings.exponential.map(|e| JsonExponential {
                end_value: e.end_value,
                tau_s: e.tau_s,
                added_decay_rate_per_s: e.added_decay_rate_per_s(),
                damping_correction: "zeta_true = zeta_measured - 1 / (tau_s * 2 pi f_n)",
            }),
        }
    }

    /// The CSV text `modalkit frf --out` writes; see the module docs for the layout.
    ///
    /// ```
    /// # use modalkit::frf::*;
    /// # let r = FrfResult::example();
    /// let text = r.to_csv();
    /// let back = FrfResult::from_csv(&text).unwrap();
    /// assert_eq!(back.outputs[0].h1, r.outputs[0].h1);
    /// assert_eq!(back.frequency_hz, r.frequency_hz);
    /// ```
    pub fn to_csv(&self) -> String {
        let s = &self.settings;
        let mut out = String::new();
        let mut meta = |k: &str, v: String| {
            let _ = writeln!(out, "# {k}: {v}");
        };
        meta("modalkit", format!("frf {}", crate::VERSION));
        meta("sample_rate", format!("{:e}", self.sample_rate_hz));
        meta("input", self.input_name.clone());
        meta("unit.input", self.input_unit.clone());
        meta("averages", self.averages.to_string());
        meta("estimator", s.estimator.name().to_string());
        meta("excitation", s.excitation.name().to_string());
        meta("window", s.window.clone());
        meta("frame_len", s.frame_len.to_string());
        meta("noverlap", s.noverlap.to_string());
        meta("nfft", s.nfft.to_string());
        meta("pretrigger", s.pretrigger.to_string());
        meta(
            "trigger_level_sigmas",
            format!("{:e}", s.trigger_level_sigmas),
        );
        meta("detrend", s.detrend.clone());
        if let Some(w) = s.force_window_s {
            meta("force_window_s", format!("{w:e}"));
        }
        if let Some(e) = s.exponential {
            meta("exponential.end_value", format!("{:e}", e.end_value));
            meta("exponential.tau_s", format!("{:e}", e.tau_s));
        }
        for o in &self.outputs {
            meta(&format!("unit.{}", o.name), o.unit.clone());
            meta(
                &format!("form.{}", o.name),
                o.form.map_or(UNKNOWN_FORM, FrfForm::name).to_string(),
            );
        }
        let mut header = vec!["frequency_hz".to_string()];
        for o in &self.outputs {
            for col in COLUMNS {
                header.push(format!("{}.{col}", o.name));
            }
        }
        out.push_str(&header.join(","));
        out.push('\n');
        // The rows, formatted on a few threads (each a contiguous block of lines).
        let rows = self.frequency_hz.len();
        let threads = super::parallel::thread_count(None, rows.div_ceil(CSV_ROWS_PER_THREAD));
        let blocks =
            super::parallel::run(super::parallel::split(rows, threads), |r| self.csv_rows(r));
        let mut bytes = out.into_bytes();
        bytes.reserve(blocks.iter().map(Vec::len).sum());
        for b in blocks {
            bytes.extend_from_slice(&b);
        }
        // Only ASCII was written.
        String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into())
    }

    /// CSV lines `rows` of the table.
    fn csv_rows(&self, rows: std::ops::Range<usize>) -> Vec<u8> {
        let per_row = 1 + self.outputs.len() * COLUMNS.len();
        let mut out = Vec::with_capacity(rows.len() * per_row * CSV_BYTES_PER_NUMBER);
        let mut fmt = ryu::Buffer::new();
        for i in rows {
            let f = self.frequency_hz.get(i).copied().unwrap_or(f64::NAN);
            push_number(&mut out, &mut fmt, f);
            for o in &self.outputs {
                let h1 = o.h1.get(i).copied().unwrap_or_default();
                let h2 = o.h2.get(i).copied().unwrap_or_default();
                let g = o.coherence.get(i).copied().unwrap_or(f64::NAN);
                let e = o
                    .random_error
                    .as_ref()
                    .and_then(|v| v.get(i).copied())
                    .unwrap_or(f64::NAN);
                for v in [h1.re, h1.im, h2.re, h2.im, g, e] {
                    out.push(b',');
                    push_number(&mut out, &mut fmt, v);
                }
            }
            out.push(b'\n');
        }
        out
    }

    /// Reads the CSV text [`FrfResult::to_csv`] writes. The hit log is not part of the CSV
    /// (it is in the JSON), so `hits` is empty; `averages` and the settings come back.
    pub fn from_csv(text: &str) -> Result<FrfResult, FrfError> {
        let bad = |line: usize, msg: String| FrfError::BadCsv { line, message: msg };
        let mut meta: Vec<(String, String)> = Vec::new();
        let mut lines = text.lines().enumerate().peekable();
        while let Some((_, l)) = lines.peek() {
            let t = l.trim();
            if let Some(c) = t.strip_prefix('#') {
                if let Some((k, v)) = c.split_once(':') {
                    meta.push((k.trim().to_string(), v.trim().to_string()));
                }
                lines.next();
            } else if t.is_empty() {
                lines.next();
            } else {
                break;
            }
        }
        let get = |k: &str| meta.iter().find(|(m, _)| m == k).map(|(_, v)| v.as_str());
        let (hline, header) = lines
            .next()
            .ok_or_else(|| bad(0, "no header line".into()))?;
        let cells: Vec<&str> = header.split(',').map(str::trim).collect();
        if cells.first() != Some(&"frequency_hz") {
            return Err(bad(
                hline + 1,
                "the first column must be frequency_hz (is this a `modalkit frf --out` file?)"
                    .into(),
            ));
        }
        let rest = cells.get(1..).unwrap_or(&[]);
        if rest.len() % COLUMNS.len() != 0 || rest.is_empty() {
            return Err(bad(
                hline + 1,
                format!(
                    "expected groups of {} columns per output ({}), got {} columns",
                    COLUMNS.len(),
                    COLUMNS.join(", "),
                    rest.len()
                ),
            ));
        }
        let mut names = Vec::new();
        for (g, group) in rest.chunks(COLUMNS.len()).enumerate() {
            let name = group
                .first()
                .and_then(|c| c.rsplit_once('.'))
                .map(|(n, _)| n.to_string())
                .unwrap_or_default();
            for (cell, col) in group.iter().zip(COLUMNS) {
                if *cell != format!("{name}.{col}") {
                    return Err(bad(
                        hline + 1,
                        format!(
                            "column {} should be '{name}.{col}', found '{cell}'",
                            2 + g * COLUMNS.len()
                        ),
                    ));
                }
            }
            names.push(name);
        }
        let n_out = names.len();
        let mut frequency_hz = Vec::new();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); n_out * COLUMNS.len()];
        for (ln, l) in lines {
            if l.trim().is_empty() || l.trim_start().starts_with('#') {
                continue;
            }
            let vals: Vec<&str> = l.split(',').collect();
            if vals.len() != cells.len() {
                return Err(bad(
                    ln + 1,
                    format!("{} cells, the header has {}", vals.len(), cells.len()),
                ));
            }
            for (c, v) in vals.iter().enumerate() {
                let x: f64 = v.trim().parse().map_err(|_| {
                    bad(ln + 1, format!("column {}: '{}' is not a number", c + 1, v))
                })?;
                if c == 0 {
                    frequency_hz.push(x);
                } else if let Some(col) = cols.get_mut(c - 1) {
                    col.push(x);
                }
            }
        }
        let num = |k: &str| get(k).and_then(|v| v.parse::<f64>().ok());
        let int = |k: &str| get(k).and_then(|v| v.parse::<usize>().ok());
        let averages = int("averages").unwrap_or(1);
        let nfft = int("nfft").unwrap_or_else(|| 2 * frequency_hz.len().saturating_sub(1));
        let sample_rate_hz = num("sample_rate").unwrap_or_else(|| {
            frequency_hz
                .get(1)
                .map_or(f64::NAN, |df| df * nfft.max(1) as f64)
        });
        let input_unit = get("unit.input").unwrap_or("").to_string();
        let mut outputs = Vec::new();
        let mut cols = cols.into_iter();
        for name in names {
            let mut take = || cols.next().unwrap_or_default();
            let (h1r, h1i, h2r, h2i, coh, err) = (take(), take(), take(), take(), take(), take());
            let zip = |r: Vec<f64>, i: Vec<f64>| {
                r.into_iter()
                    .zip(i)
                    .map(|(a, b)| Complex64::new(a, b))
                    .collect::<Vec<_>>()
            };
            let unit = get(&format!("unit.{name}")).unwrap_or("").to_string();
            let form = get(&format!("form.{name}")).and_then(parse_form);
            let random_error = if err.iter().all(|e| e.is_nan()) {
                None
            } else {
                Some(err)
            };
            outputs.push(OutputFrf {
                frf_unit: frf_unit(&unit, &input_unit),
                name,
                unit,
                form,
                h1: zip(h1r, h1i),
                h2: zip(h2r, h2i),
                coherence: coh,
                random_error,
            });
        }
        let exponential = match (num("exponential.end_value"), num("exponential.tau_s")) {
            (Some(end_value), Some(tau_s)) => Some(ExponentialWindow { end_value, tau_s }),
            _ => None,
        };
        Ok(FrfResult {
            frequency_hz,
            sample_rate_hz,
            input_name: get("input").unwrap_or("input").to_string(),
            input_unit,
            outputs,
            averages,
            hits: Vec::new(),
            settings: FrfSettings {
                estimator: get("estimator")
                    .and_then(Estimator::parse)
                    .unwrap_or(Estimator::H1),
                excitation: get("excitation")
                    .and_then(Excitation::parse)
                    .unwrap_or(Excitation::Impact),
                window: get("window").unwrap_or("none").to_string(),
                frame_len: int("frame_len").unwrap_or(nfft),
                noverlap: int("noverlap").unwrap_or(0),
                nfft,
                pretrigger: int("pretrigger").unwrap_or(0),
                trigger_level_sigmas: num("trigger_level_sigmas")
                    .unwrap_or(super::segment::TRIGGER_NOISE_MULTIPLE),
                force_window_s: num("force_window_s"),
                exponential,
                detrend: get("detrend").unwrap_or("none").to_string(),
            },
            warnings: Vec::new(),
        })
    }

    /// Reads a `modalkit frf --out` CSV file.
    pub fn read_csv(path: &std::path::Path) -> Result<FrfResult, FrfError> {
        let text = std::fs::read_to_string(path).map_err(|e| FrfError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        FrfResult::from_csv(&text)
    }

    /// A small two-line result for documentation examples.
    #[doc(hidden)]
    pub fn example() -> FrfResult {
        FrfResult {
            frequency_hz: vec![0.0, 0.5],
            sample_rate_hz: 1.0,
            input_name: "force".into(),
            input_unit: "N".into(),
            outputs: vec![OutputFrf {
                name: "acc1".into(),
                unit: "m/s^2".into(),
                form: Some(FrfForm::Accelerance),
                frf_unit: frf_unit("m/s^2", "N"),
                h1: vec![Complex64::new(0.1, -0.2), Complex64::new(1.0 / 3.0, 1e-300)],
                h2: vec![Complex64::new(0.1, -0.2), Complex64::new(0.5, 0.0)],
                coherence: vec![1.0, 0.25],
                random_error: Some(vec![0.0, 0.3]),
            }],
            averages: 2,
            hits: Vec::new(),
            settings: FrfSettings {
                estimator: Estimator::H1,
                excitation: Excitation::Impact,
                window: "none".into(),
                frame_len: 2,
                noverlap: 0,
                nfft: 2,
                pretrigger: 0,
                trigger_level_sigmas: super::segment::TRIGGER_NOISE_MULTIPLE,
                force_window_s: None,
                exponential: None,
                detrend: "none".into(),
            },
            warnings: Vec::new(),
        }
    }
}

/// Rows of the CSV a thread formats at least (fewer are not worth a thread).
const CSV_ROWS_PER_THREAD: usize = 4096;

/// Typical length of a number in the CSV with its comma (shortest round-trip digits, e.g.
/// `-1.2345678901234567e-5,`), for reserving the output.
const CSV_BYTES_PER_NUMBER: usize = 24;

/// Appends `v` with the fewest significant digits that read back to the same value (ryu:
/// `0.5`, `1234.5`, `0.00012`, `1e-7`, `-2.5e-300`, `0.0`, `NaN`, `inf`, `-inf`).
fn push_number(out: &mut Vec<u8>, fmt: &mut ryu::Buffer, v: f64) {
    out.extend_from_slice(fmt.format(v).as_bytes());
}

/// Per-output CSV columns, in order.
const COLUMNS: [&str; 6] = [
    "h1_re",
    "h1_im",
    "h2_re",
    "h2_im",
    "coherence",
    "random_error",
];

/// The `frf` document's own fields, as [`FrfResult::json_fields`] writes them: a borrowed view,
/// so the arrays stream from the result. Numbers that are NaN or infinite (a 0 Hz line after a
/// form conversion, a coherence of 0/0) are written as null.
#[derive(Serialize, schemars::JsonSchema)]
pub struct FrfJson<'a> {
    /// Frequency lines, Hz.
    frequency_hz: &'a [f64],
    /// Line spacing fs / nfft, Hz.
    df_hz: f64,
    /// The force channel (`input` is the envelope's: the files read).
    input_channel: JsonInput<'a>,
    /// `h1` or `h2`: the primary estimator.
    estimator: &'static str,
    /// `impact` or `random`.
    excitation: &'static str,
    /// One FRF per output channel.
    frf: Vec<JsonOutput<'a>>,
    /// Hits (impact) or Welch segments (random) averaged.
    averages: usize,
    /// Whether the coherence says anything (more than one average).
    coherence_informative: bool,
    /// The hit log (impact; empty for random excitation).
    hits: &'a [HitRecord],
    /// Hits that went into the average.
    hits_accepted: usize,
    /// The exponential window applied, when one was.
    exponential_window: Option<JsonExponential>,
}

/// Name and unit of the force channel.
#[derive(Serialize, schemars::JsonSchema)]
struct JsonInput<'a> {
    /// The channel's name.
    name: &'a str,
    /// Its unit, e.g. `N`.
    unit: &'a str,
}

/// One output's FRF.
#[derive(Serialize, schemars::JsonSchema)]
struct JsonOutput<'a> {
    /// The output channel's name.
    output: &'a str,
    /// The FRF's unit, e.g. `(m/s^2)/N`.
    unit: &'a str,
    /// The output channel's unit.
    output_unit: &'a str,
    /// `receptance`, `mobility`, `accelerance` or `unknown`.
    form: &'static str,
    /// H1 = G_fx / G_ff per line.
    h1: ComplexJson<'a>,
    /// H2 = G_xx / conj(G_fx) per line.
    h2: ComplexJson<'a>,
    /// Ordinary coherence per line, 0..1 (null where 0/0).
    #[schemars(with = "Vec<Option<f64>>")]
    coherence: &'a [f64],
    /// Normalized random error of |H1| per line; null with one average.
    #[schemars(with = "Option<Vec<Option<f64>>>")]
    random_error: Option<&'a [f64]>,
}

/// The exponential window and how it biases damping.
#[derive(Serialize, schemars::JsonSchema)]
struct JsonExponential {
    /// Window value at the frame's last sample.
    end_value: f64,
    /// Time constant, s.
    tau_s: f64,
    /// 1 / tau, 1/s: the decay rate the window adds to every mode.
    added_decay_rate_per_s: f64,
    /// The correction, as a formula.
    damping_correction: &'static str,
}

/// A complex array as `{"re": [...], "im": [...]}`.
struct ComplexJson<'a>(&'a [Complex64]);

impl Serialize for ComplexJson<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        struct Part<'a>(&'a [Complex64], fn(&Complex64) -> f64);
        impl Serialize for Part<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_seq(self.0.iter().map(self.1))
            }
        }
        let mut st = s.serialize_struct("Complex", 2)?;
        st.serialize_field("re", &Part(self.0, |c| c.re))?;
        st.serialize_field("im", &Part(self.0, |c| c.im))?;
        st.end()
    }
}

/// What [`ComplexJson`]'s `Serialize` writes: two arrays of equal length, real and imaginary
/// parts, each number-or-null (NaN at 0 Hz after a division by j w).
impl schemars::JsonSchema for ComplexJson<'_> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "ComplexArray".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let part = generator.subschema_for::<Vec<Option<f64>>>();
        schemars::json_schema!({
            "description": "A complex array: real parts in `re`, imaginary parts in `im`.",
            "type": "object",
            "properties": { "re": part, "im": part },
            "required": ["re", "im"],
            "additionalProperties": false
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_keeps_everything_but_hits() {
        let mut r = FrfResult::example();
        r.settings.exponential = Some(ExponentialWindow {
            end_value: 0.01,
            tau_s: 0.25,
        });
        r.outputs[0].name = "acc 1".into();
        let back = FrfResult::from_csv(&r.to_csv()).unwrap();
        assert_eq!(back, r);
        let mut one = FrfResult::example();
        one.outputs[0].random_error = None;
        one.averages = 1;
        assert_eq!(FrfResult::from_csv(&one.to_csv()).unwrap(), one);
    }

    #[test]
    fn csv_numbers_read_back_exactly() {
        let mut fmt = ryu::Buffer::new();
        let text = |fmt: &mut ryu::Buffer, v: f64| {
            let mut out = Vec::new();
            push_number(&mut out, fmt, v);
            String::from_utf8(out).unwrap()
        };
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            0.5,
            1e16,
            1e-7,
            5e-324,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Arbitrary bit patterns: all exponents, all digit counts.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..5000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            values.push(f64::from_bits(state));
        }
        for v in values {
            let t = text(&mut fmt, v);
            let back: f64 = t.parse().unwrap();
            assert!(
                back.to_bits() == v.to_bits() || (v.is_nan() && back.is_nan()),
                "{v:?} -> {t}"
            );
        }
        assert_eq!(text(&mut fmt, 0.5), "0.5");
        assert_eq!(text(&mut fmt, f64::NAN), "NaN");
    }

    #[test]
    fn csv_errors_name_the_line() {
        let mut text = FrfResult::example().to_csv();
        text.push_str("1e0,0.5x,1,1,1,1,1\n");
        let err = FrfResult::from_csv(&text).unwrap_err().to_string();
        assert!(err.contains("line"), "{err}");
        assert!(FrfResult::from_csv("time,a\n0,1\n").is_err());
    }

    #[test]
    fn json_has_the_cli_fields() {
        let j = FrfResult::example().to_json();
        for k in ["frequency_hz", "frf", "averages", "hits"] {
            assert!(j.get(k).is_some(), "{k}");
        }
        assert_eq!(j["frf"][0]["output"], "acc1");
        assert!(j["frf"][0]["h1"]["re"].is_array());
        assert!(j["frf"][0]["coherence"].is_array());
    }
}
