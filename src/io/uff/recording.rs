//! From datasets to the library's types: time responses to a [`Recording`], FRFs to a
//! [`FrfResult`], nodes/systems/lines/elements to a [`Geometry`], dataset 55 to a [`ModeSet`].

use num_complex::Complex64;

use super::{AxisInfo, DatasetData, Function, Ordinate, UffFile, Units};
use crate::frf::{Estimator, Excitation, FrfResult, FrfSettings, OutputFrf};
use crate::geometry::{Geometry, ModeSet, NodalMode, NodeShape};
use crate::io::IoError;
use crate::{Channel, Recording, Source, Warning};

/// Two datasets' sample rates that differ by more than this (relative), beyond what their
/// printed increments allow, are reported.
const RATE_AGREEMENT: f64 = 1e-6;

/// A recording from time responses, short of its samples.
struct TimePlan {
    fs: f64,
    /// Dataset index, channel name, unit, factor to that unit.
    channels: Vec<(usize, String, String, f64)>,
    source: Source,
    metadata: Vec<(String, String)>,
    warnings: Vec<Warning>,
}

impl TimePlan {
    /// The recording, with each channel's samples from `samples(dataset index, factor)`.
    fn build(
        self,
        mut samples: impl FnMut(usize, f64) -> Vec<f64>,
    ) -> Result<(Recording, Vec<Warning>), IoError> {
        let channels = self
            .channels
            .into_iter()
            .map(|(i, name, unit, factor)| Channel::new(name, unit, samples(i, factor)))
            .collect();
        let mut rec = Recording::new(self.fs, channels, self.source)?;
        rec.metadata.extend(self.metadata);
        Ok((rec, self.warnings))
    }
}

/// `+X`, `-RZ`, ... for a UFF direction code (0: scalar, empty).
///
/// ```
/// use modalkit::io::uff::direction_label;
/// assert_eq!(direction_label(3), "+Z");
/// assert_eq!(direction_label(-4), "-RX");
/// assert_eq!(direction_label(0), "");
/// ```
pub fn direction_label(d: i64) -> String {
    let axis = match d.abs() {
        1 => "X",
        2 => "Y",
        3 => "Z",
        4 => "RX",
        5 => "RY",
        6 => "RZ",
        0 => return String::new(),
        _ => return format!("dir{d}"),
    };
    format!("{}{axis}", if d < 0 { '-' } else { '+' })
}

/// The sample rate an abscissa increment printed with limited precision stands for: the
/// whole-hertz rate (or, failing that, a rate that makes the record's duration a whole number of
/// milliseconds) whose step prints as the same digits, else `1 / dt`.
///
/// `resolution` is half a unit in the last printed digit; `n` the record's length.
///
/// ```
/// use modalkit::io::uff::rate_from_increment;
/// // pyuff's sample file: 1.52588E-05 s is 65536 S/s, not 65536.07.
/// assert_eq!(rate_from_increment(1.52588e-5, 5e-11, 79292), 65536.0);
/// assert_eq!(rate_from_increment(3.125e-4, 5e-10, 222400), 3200.0);
/// ```
pub fn rate_from_increment(dt: f64, resolution: f64, n: usize) -> f64 {
    let raw = 1.0 / dt;
    let fits = |fs: f64| fs > 0.0 && (1.0 / fs - dt).abs() <= resolution * (1.0 + 1e-9);
    let whole = raw.round();
    if fits(whole) {
        return whole;
    }
    if n > 1 {
        let duration_ms = (n as f64 * dt * 1e3).round();
        if duration_ms > 0.0 {
            let fs = n as f64 / (duration_ms * 1e-3);
            if fits(fs) {
                return fs;
            }
        }
    }
    raw
}

/// The SI unit of a specific data type (records 8-11), when it has one.
fn si_unit_of(data_type: i64) -> Option<&'static str> {
    Some(match data_type {
        2 => "Pa",
        5 => "K",
        8 => "m",
        9 | 13 => "N",
        11 => "m/s",
        12 => "m/s^2",
        15 | 21 => "Pa",
        16 => "kg",
        17 => "s",
        18 => "Hz",
        19 => "rpm",
        _ => return None,
    })
}

/// A unit label as modalkit writes units (`m/s2` and `m/s**2` are `m/s^2`); `NONE` is none.
pub(crate) fn normalize_unit(label: &str) -> String {
    let u = label.trim();
    if u.is_empty() || u.eq_ignore_ascii_case("none") {
        return String::new();
    }
    let u = u.replace("**", "^");
    // `s2` -> `s^2` (a digit right after a letter is an exponent in UFF labels).
    let mut out = String::with_capacity(u.len() + 2);
    let mut prev_alpha = false;
    for c in u.chars() {
        if c.is_ascii_digit() && prev_alpha {
            out.push('^');
        }
        prev_alpha = c.is_ascii_alphabetic();
        out.push(c);
    }
    out
}

/// Unit of an axis and the factor that takes its values to that unit: the label where the file
/// gives one; else the SI unit of its data type, converted with the file's 164 factors.
fn axis_unit(axis: &AxisInfo, units: &Units) -> (String, f64) {
    let label = normalize_unit(&axis.unit);
    if !label.is_empty() {
        return (label, 1.0);
    }
    match si_unit_of(axis.data_type) {
        Some(u) => (u.to_string(), units.to_si(axis.length_exp, axis.force_exp)),
        None => (String::new(), 1.0),
    }
}

/// Names made unique by `#2`, `#3`, ... in file order.
fn unique(names: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for n in names {
        let mut name = n.clone();
        let mut k = 2;
        while out.iter().any(|o| o.eq_ignore_ascii_case(&name)) {
            name = format!("{n} #{k}");
            k += 1;
        }
        out.push(name);
    }
    out
}

fn is_time(f: &Function) -> bool {
    f.function_type == 1 || (f.function_type == 0 && f.abscissa.data_type == 17)
}

impl UffFile {
    /// The 58 functions, with their dataset's line.
    pub fn functions(&self) -> impl Iterator<Item = (&Function, u64)> {
        self.datasets.iter().filter_map(|d| match &d.data {
            DatasetData::Function(f) => Some((f.as_ref(), d.line)),
            _ => None,
        })
    }

    /// The unit system (dataset 164; SI when there is none).
    pub fn units(&self) -> Units {
        self.datasets
            .iter()
            .find_map(|d| match &d.data {
                DatasetData::Units(u) => Some(u.clone()),
                _ => None,
            })
            .unwrap_or_else(Units::si)
    }

    /// The time responses (function type 1, or type 0 over time) as one recording: a channel
    /// per dataset named `ID line 1` + response node and direction (made unique), unit from the
    /// ordinate's data characteristics, sample rate from the abscissa increment (see
    /// [`rate_from_increment`]). Datasets whose rates disagree are reported; different lengths
    /// are an error.
    pub fn recording(&self, name: &str) -> Result<(Recording, Vec<Warning>), IoError> {
        let plan = self.time_plan(name)?;
        plan.build(|i, factor| {
            let DatasetData::Function(f) = &self.datasets[i].data else {
                unreachable!("the plan names function datasets")
            };
            let Ordinate::Real(v) = &f.values else {
                unreachable!("complex time data is rejected by the plan")
            };
            if factor == 1.0 {
                v.clone()
            } else {
                v.iter().map(|x| x * factor).collect()
            }
        })
    }

    /// [`UffFile::recording`] that moves the samples out of the datasets instead of copying
    /// them (what the commands use: a large file's values are held once).
    pub fn into_recording(mut self, name: &str) -> Result<(Recording, Vec<Warning>), IoError> {
        let plan = self.time_plan(name)?;
        plan.build(|i, factor| {
            let DatasetData::Function(f) = &mut self.datasets[i].data else {
                unreachable!("the plan names function datasets")
            };
            let Ordinate::Real(v) = &mut f.values else {
                unreachable!("complex time data is rejected by the plan")
            };
            let mut v = std::mem::take(v);
            if factor != 1.0 {
                v.iter_mut().for_each(|x| *x *= factor);
            }
            v
        })
    }

    /// Everything about the recording but the samples: checks, rate, names, units.
    fn time_plan(&self, name: &str) -> Result<TimePlan, IoError> {
        let mut warnings = self.warnings.clone();
        let units = self.units();
        let time: Vec<(&Function, u64)> = self.functions().filter(|(f, _)| is_time(f)).collect();
        let index: Vec<usize> = self
            .datasets
            .iter()
            .enumerate()
            .filter(|(_, d)| matches!(&d.data, DatasetData::Function(f) if is_time(f)))
            .map(|(i, _)| i)
            .collect();
        let invalid = |problem: String, hint: &str| IoError::Invalid {
            path: name.to_string(),
            problem,
            hint: Some(hint.to_string()),
        };
        if time.is_empty() {
            let other: Vec<String> = self
                .datasets
                .iter()
                .map(|d| format!("{} at line {}", d.type_name(), d.line))
                .collect();
            let frfs = self.functions().any(|(f, _)| f.function_type == 4);
            return Err(invalid(
                format!(
                    "no time response (dataset 58, function type 1) in the file; it holds: {}",
                    if other.is_empty() {
                        "no dataset modalkit reads".to_string()
                    } else {
                        other.join(", ")
                    }
                ),
                if frfs {
                    "the file holds FRFs: use `modalkit modes FILE.uff`"
                } else {
                    "this command needs time data"
                },
            ));
        }
        let (first, first_line) = time[0];
        let n = first.len();
        let mut rates = Vec::with_capacity(time.len());
        for &(f, line) in &time {
            if f.len() != n {
                return Err(invalid(
                    format!(
                        "dataset 58 at line {line} has {} points but the first time response (line {first_line}) has {n}; one recording needs equally long channels",
                        f.len()
                    ),
                    "split the file, or convert the datasets one by one",
                ));
            }
            if let Ordinate::Complex(_) = f.values {
                return Err(invalid(
                    format!(
                        "dataset 58 at line {line} is a complex time response; modalkit's recordings are real"
                    ),
                    "export the time data as real values",
                ));
            }
            rates.push(match &f.x {
                None => (
                    rate_from_increment(f.abscissa_inc, f.abscissa_inc_resolution, n),
                    f.abscissa_inc_resolution / f.abscissa_inc,
                ),
                Some(x) => {
                    let (fs, jitter) = uneven_rate(x).ok_or_else(|| {
                        invalid(
                            format!(
                                "dataset 58 at line {line}: its abscissa values do not increase, so they give no sample rate"
                            ),
                            "time stamps must increase from point to point",
                        )
                    })?;
                    if jitter > crate::io::csv::JITTER_TOLERANCE {
                        warnings.push(Warning::new(
                            crate::io::codes::NON_UNIFORM_SAMPLING,
                            format!(
                                "dataset 58 at line {line}: uneven abscissa steps differ from the mean step by up to {:.3}%; samples are treated as equally spaced",
                                100.0 * jitter
                            ),
                        ));
                    }
                    (fs, 1e-6)
                }
            });
        }
        let fs = rates[0].0;
        for (k, &(r, rel)) in rates.iter().enumerate().skip(1) {
            if ((r - fs) / fs).abs() > RATE_AGREEMENT.max(2.0 * rel.max(rates[0].1)) {
                warnings.push(Warning::new(
                    crate::io::codes::UFF_RATE_DISAGREES,
                    format!(
                        "dataset 58 at line {} has a sample rate of {r} Hz but the first time response (line {first_line}) has {fs} Hz; {fs} Hz is used for every channel",
                        time[k].1
                    ),
                ));
            }
        }
        let names = unique(time.iter().map(|(f, _)| f.channel_stem()).collect());
        let mut channels = Vec::with_capacity(time.len());
        for (((f, _), name), &i) in time.iter().zip(names).zip(&index) {
            let (unit, factor) = axis_unit(&f.ordinate, &units);
            channels.push((i, name, unit, factor));
        }
        let binary = self.datasets.iter().any(|d| d.binary);
        let source = Source {
            path: None,
            format: "uff".into(),
            description: format!(
                "UFF 58{}: {} time response(s) of {n} points, {}",
                if binary { "b" } else { "" },
                channels.len(),
                if first.single_precision() {
                    "single precision"
                } else {
                    "double precision"
                }
            ),
        };
        let mut metadata = Vec::new();
        if let Some(date) = Some(&first.id[2]).filter(|d| !d.is_empty() && *d != "NONE") {
            metadata.push(("date".into(), date.clone()));
        }
        for (f, _) in &time {
            metadata.push((
                format!("dof.{}", f.channel_stem()),
                format!(
                    "node {} {}",
                    f.response.node,
                    direction_label(f.response.direction)
                ),
            ));
        }
        Ok(TimePlan {
            fs,
            channels,
            source,
            metadata,
            warnings,
        })
    }

    /// The FRFs (function type 4) as one FRF set: outputs named from `ID line 1` + response DOF,
    /// the input from the reference DOF (or modalkit's `reference: NAME` ID line 2), coherence
    /// from function-6 datasets of the same response and reference. The frequency lines of every
    /// FRF must be the same.
    pub fn frf_result(&self, name: &str) -> Result<FrfResult, IoError> {
        let invalid = |problem: String| IoError::Invalid {
            path: name.to_string(),
            problem,
            hint: Some(
                "write the FRFs with `modalkit frf --out FILE.uff`, or check the export".into(),
            ),
        };
        let frfs: Vec<(&Function, u64)> = self
            .functions()
            .filter(|(f, _)| f.function_type == 4)
            .collect();
        let Some(&(first, first_line)) = frfs.first() else {
            return Err(invalid(
                "no FRF (dataset 58, function type 4) in the file".into(),
            ));
        };
        let n = first.len();
        let freq: Vec<f64> = (0..n).map(|i| first.abscissa_at(i)).collect();
        let units = self.units();
        let names = unique(frfs.iter().map(|(f, _)| f.channel_stem()).collect());
        let input_name = reference_name(first);
        let (input_unit, _) = axis_unit(&first.denominator, &units);
        let averages = averages_of(first);
        let mut outputs = Vec::new();
        for ((f, line), name) in frfs.iter().zip(names) {
            if f.len() != n
                || (0..n).any(|i| (f.abscissa_at(i) - freq[i]).abs() > 1e-6 * freq[n - 1].abs())
            {
                return Err(invalid(format!(
                    "the FRF at line {line} has other frequency lines than the first FRF (line {first_line}); one FRF set needs the same lines"
                )));
            }
            let h: Vec<Complex64> = match &f.values {
                Ordinate::Complex(v) => v.clone(),
                Ordinate::Real(v) => v.iter().map(|&x| Complex64::new(x, 0.0)).collect(),
            };
            let (unit, _) = axis_unit(&f.ordinate, &units);
            let coherence = self
                .functions()
                .find(|(c, _)| {
                    c.function_type == 6
                        && c.response == f.response
                        && c.reference.node == f.reference.node
                        && c.reference.direction == f.reference.direction
                        && c.len() == n
                })
                .map(|(c, _)| match &c.values {
                    Ordinate::Real(v) => v.clone(),
                    Ordinate::Complex(v) => v.iter().map(|z| z.re).collect(),
                })
                .unwrap_or_else(|| vec![1.0; n]);
            let form = crate::frf::motion_unit(&unit).form;
            outputs.push(OutputFrf {
                frf_unit: crate::frf::frf_unit(&unit, &input_unit),
                name,
                unit,
                form,
                h2: h.clone(),
                h1: h,
                coherence,
                random_error: None,
            });
        }
        let df = if n > 1 { freq[1] - freq[0] } else { 1.0 };
        let nfft = 2 * n.saturating_sub(1).max(1);
        Ok(FrfResult {
            sample_rate_hz: df * nfft as f64,
            frequency_hz: freq,
            input_name,
            input_unit,
            outputs,
            averages,
            hits: Vec::new(),
            settings: FrfSettings {
                estimator: if first.id[4] == "modalkit H2" {
                    Estimator::H2
                } else {
                    Estimator::H1
                },
                excitation: Excitation::Impact,
                window: "unknown".into(),
                frame_len: nfft,
                noverlap: 0,
                nfft,
                pretrigger: 0,
                trigger_level_sigmas: 0.0,
                force_window_s: None,
                exponential: None,
                detrend: "unknown".into(),
            },
            warnings: self.warnings.clone(),
        })
    }

    /// Nodes, coordinate systems, trace lines and elements of every geometry dataset, node
    /// coordinates in m where dataset 164 gives the length unit.
    pub fn geometry(&self) -> Geometry {
        let mut g = Geometry::default();
        let to_m = self.units().to_si(1, 0);
        for d in &self.datasets {
            match &d.data {
                DatasetData::Nodes(n) => g.nodes.extend(n.iter().cloned().map(|mut n| {
                    n.xyz = n.xyz.map(|c| c * to_m);
                    n
                })),
                DatasetData::CoordinateSystems(c) => {
                    g.coordinate_systems.extend(c.iter().cloned().map(|mut c| {
                        c.origin = c.origin.map(|v| v * to_m);
                        c
                    }))
                }
                DatasetData::TraceLine(t) => g.lines.push(t.clone()),
                DatasetData::Elements(e) => g.elements.extend(e.iter().cloned()),
                _ => {}
            }
        }
        g
    }

    /// The modes of every dataset 55 with a normal or complex mode (analysis types 2, 3, 7).
    pub fn mode_set(&self) -> ModeSet {
        let mut set = ModeSet::default();
        for d in &self.datasets {
            let DatasetData::NodalData(m) = &d.data else {
                continue;
            };
            if !matches!(m.analysis_type, 2 | 3 | 7) {
                continue;
            }
            let per = m.values_per_node;
            set.modes.push(NodalMode {
                number: m.mode_number(),
                frequency_hz: m.frequency_hz(),
                zeta: m.zeta(),
                modal_mass: m.modal_mass(),
                shape: m
                    .nodes
                    .iter()
                    .zip(m.values.chunks(per))
                    .map(|(&node, v)| NodeShape {
                        node,
                        values: v.to_vec(),
                    })
                    .collect(),
                complex: m.data_type == 5,
                label: m.id[0].clone(),
            });
        }
        set
    }
}

/// The input's name: modalkit writes `reference: NAME` into ID line 2; other writers give the
/// reference node and direction.
fn reference_name(f: &Function) -> String {
    if let Some(n) = f.id[1].strip_prefix("reference: ") {
        return n.trim().to_string();
    }
    format!(
        "{}{}",
        f.reference.node,
        direction_label(f.reference.direction)
    )
}

/// Averages, from modalkit's `averages N` in ID line 4; 1 when not stated.
fn averages_of(f: &Function) -> usize {
    f.id[3]
        .split_whitespace()
        .skip_while(|w| *w != "averages")
        .nth(1)
        .and_then(|w| w.parse().ok())
        .unwrap_or(1)
}

/// Mean rate and largest relative step deviation of uneven abscissa values.
fn uneven_rate(x: &[f64]) -> Option<(f64, f64)> {
    if x.len() < 2 {
        return None;
    }
    let mean = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
    if mean.is_nan() || mean <= 0.0 || x.windows(2).any(|w| w[1] <= w[0]) {
        return None;
    }
    let dev = x
        .windows(2)
        .map(|w| ((w[1] - w[0]) - mean).abs() / mean)
        .fold(0.0, f64::max);
    Some((1.0 / mean, dev))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_and_names() {
        assert_eq!(normalize_unit("m/s2"), "m/s^2");
        assert_eq!(normalize_unit("m/s**2"), "m/s^2");
        assert_eq!(normalize_unit("NONE"), "");
        assert_eq!(normalize_unit("Pa"), "Pa");
        assert_eq!(
            unique(vec!["a".into(), "b".into(), "a".into(), "a".into()]),
            vec!["a", "b", "a #2", "a #3"]
        );
    }

    #[test]
    fn rates_from_printed_steps() {
        // NI's 51200/31 S/s prints as 6.05469E-04: a whole-Hz rate does not fit, the 1 s record does.
        // 31 s of it make a whole number of milliseconds.
        let fs = 51200.0 / 31.0;
        let got = rate_from_increment(6.05469e-4, 5e-10, 51200);
        assert!((got - fs).abs() / fs < 1e-12, "{got}");
        // Without that, 1 / dt.
        let got = rate_from_increment(6.05469e-4, 5e-10, 1000);
        assert!((got - 1.0 / 6.05469e-4).abs() < 1e-9, "{got}");
        assert_eq!(rate_from_increment(1e-3, 5e-9, 10), 1000.0);
    }
}
