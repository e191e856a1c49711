//! `modalkit._modalkit`: the native half of the Python package. Each function maps its Python
//! arguments to a request of the library's command layer (`modalkit::commands`), runs it with
//! the GIL released, and returns the command's JSON document as Python objects, numeric arrays
//! as numpy arrays. There is no numerical code here: the Python half (`modalkit/__init__.py`)
//! checks shapes and dtypes, wraps the documents in typed result objects and raises warnings.

use std::path::PathBuf;
use std::str::FromStr;

use modalkit::commands::welch::{Slices, WelchRequest};
use modalkit::commands::{self, CommandError};
use modalkit::damping::DampingError;
use modalkit::frf::FrfError;
use modalkit::io::{Format, ReadOptions};
use modalkit::prep::{Detrend, WindowKind};
use modalkit::spectral::{Average, Normalization, Scaling};
use modalkit::{Channel, Recording, Source};
use numpy::{
    Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

create_exception!(
    _modalkit,
    ModalkitError,
    PyException,
    "Base class of modalkit's errors; `.hint` says what to do (or is None)."
);
create_exception!(
    _modalkit,
    InputError,
    ModalkitError,
    "The input cannot be used: a file, an array (dtype, shape, NaN) or a channel."
);
create_exception!(
    _modalkit,
    SettingError,
    InputError,
    "A setting's value cannot be used (e.g. fs <= 0, noverlap >= nperseg)."
);
create_exception!(
    _modalkit,
    AnalysisError,
    ModalkitError,
    "The analysis could not identify what it looks for (e.g. no decay in the record)."
);

create_exception!(
    _modalkit,
    OutputError,
    ModalkitError,
    "An output cannot be written: the folder exists and is not a previous report, it holds an \
     input, ... Nothing that was there is changed."
);

/// The error as Python sees it: the message with its causes (as the CLI prints them) and the
/// hint in `.hint`.
fn py_err(py: Python<'_>, e: CommandError) -> PyErr {
    let hint = e.hint();
    let mut message = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        let m = s.to_string();
        if !message.contains(&m) {
            message.push_str(": ");
            message.push_str(&m);
        }
        source = s.source();
    }
    let message = python_names(&message);
    let hint = hint.map(|h| python_names(&h));
    let err = match &e {
        CommandError::Setting { .. } => SettingError::new_err(message),
        CommandError::Output(_) => OutputError::new_err(message),
        CommandError::Damping {
            source: DampingError::NonFinite { .. } | DampingError::BadInput(_),
            ..
        } => InputError::new_err(message),
        CommandError::Damping { .. } => AnalysisError::new_err(message),
        CommandError::Frf {
            source: FrfError::NoImpact { .. } | FrfError::NoUsableHit { .. },
            ..
        } => AnalysisError::new_err(message),
        CommandError::Frf {
            source: FrfError::BadSetting(_),
            ..
        } => SettingError::new_err(message),
        CommandError::Json(_) => ModalkitError::new_err(message),
        _ => InputError::new_err(message),
    };
    let _ = err.value(py).setattr("hint", hint);
    err
}

/// The request's setting names whose Python argument is named otherwise (`json`: the CLI's
/// JSON document is the result's `to_dict()`).
const PYTHON_NAMES: [(&str, &str); 6] = [
    ("json", "to_dict()"),
    ("max_freq_hz", "max_freq"),
    ("max_lag_s", "max_lag"),
    ("damping_band_hz", "band"),
    ("fmin_hz", "fmin"),
    ("fmax_hz", "fmax"),
];

/// A library message with its settings named as the Python arguments are: `` `setting` ``
/// names (the command layer's convention) mapped through [`PYTHON_NAMES`], and the
/// command-line flags some library messages still name (`--nperseg`, `--force`) shown as
/// the argument (`` `nperseg` ``; `-o DIR` as `` `out_dir` ``). `--help` is left alone.
fn python_names(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("--") {
        let name_len = rest[at + 2..]
            .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
            .unwrap_or(rest.len() - at - 2);
        let name = &rest[at + 2..at + 2 + name_len];
        let starts_word = at == 0 || !rest[..at].ends_with(|c: char| c.is_alphanumeric());
        out.push_str(&rest[..at]);
        if starts_word && !name.is_empty() && name != "help" && !name.ends_with('-') {
            out.push('`');
            out.push_str(&name.replace('-', "_"));
            out.push('`');
        } else {
            out.push_str(&rest[at..at + 2 + name_len]);
        }
        rest = &rest[at + 2 + name_len..];
    }
    out.push_str(rest);
    // The report folder's flag in the output messages.
    out = out.replace("-o DIR", "`out_dir`");
    for (setting, arg) in PYTHON_NAMES {
        out = out.replace(&format!("`{setting}`"), &format!("`{arg}`"));
    }
    out
}

fn setting_err(name: &str, message: String) -> PyErr {
    setting_error(format!("`{name}` {message}"))
}

/// A `SettingError` with this text and no hint.
fn setting_error(text: String) -> PyErr {
    let err = SettingError::new_err(text);
    Python::attach(|py| {
        let _ = err.value(py).setattr("hint", None::<String>);
    });
    err
}

/// A setting's value by the library's `FromStr`, so the names Python accepts and the text
/// that lists them when one is wrong are the command line's: a wrong name is a
/// `SettingError` naming the keyword, e.g. `` `method`: 'ransac' is not peak or lscf ``.
fn parse<T: FromStr>(name: &str, text: &str) -> PyResult<T>
where
    T::Err: std::fmt::Display,
{
    text.parse::<T>()
        .map_err(|e| setting_error(format!("`{name}`: {e}")))
}

/// A JSON value as Python objects: arrays of numbers (null read as NaN) become 1-D numpy
/// arrays (int64 when every element is an integer), arrays of equal-length number arrays 2-D
/// float64 arrays; objects become dicts.
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => array_to_py(py, a)?,
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, v) in m {
                if modalkit::text::TEXT_KEYS.contains(&k.as_str()) {
                    d.set_item(k, to_py(py, &python_warnings(v))?)?;
                } else {
                    d.set_item(k, to_py(py, v)?)?;
                }
            }
            d.into_any()
        }
    })
}

/// A list of warnings, findings or plan decisions (under a [`modalkit::text::TEXT_KEYS`] key)
/// with their texts naming settings as Python names its arguments.
fn python_warnings(v: &Value) -> Value {
    let mut v = v.clone();
    modalkit::text::rewrite_entry_texts(&mut v, &python_names);
    v
}

fn numeric(a: &[Value]) -> bool {
    !a.is_empty()
        && a.iter().all(|x| x.is_number() || x.is_null())
        && a.iter().any(Value::is_number)
}

fn floats(a: &[Value]) -> Vec<f64> {
    a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()
}

fn array_to_py<'py>(py: Python<'py>, a: &[Value]) -> PyResult<Bound<'py, PyAny>> {
    if numeric(a) {
        if a.iter().all(|x| x.is_i64()) {
            let v: Vec<i64> = a.iter().filter_map(Value::as_i64).collect();
            return Ok(v.into_pyarray(py).into_any());
        }
        return Ok(floats(a).into_pyarray(py).into_any());
    }
    let rows: Option<Vec<&Vec<Value>>> = a.iter().map(Value::as_array).collect();
    if let Some(rows) = rows
        && let Some(first) = rows.first()
        && rows.iter().all(|r| r.len() == first.len() && numeric(r))
    {
        let flat: Vec<f64> = rows.iter().flat_map(|r| floats(r)).collect();
        return Ok(flat
            .into_pyarray(py)
            .reshape([rows.len(), first.len()])?
            .into_any());
    }
    let list = PyList::empty(py);
    for x in a {
        list.append(to_py(py, x)?)?;
    }
    Ok(list.into_any())
}

/// A C-contiguous (channels, samples) float64 array as one slice per channel.
fn rows<'a>(x: &'a PyReadonlyArray2<'_, f64>) -> PyResult<Vec<&'a [f64]>> {
    let shape = x.shape();
    let flat = x
        .as_slice()
        .map_err(|_| InputError::new_err("the array must be C-contiguous"))?;
    let n = shape[1];
    Ok((0..shape[0]).map(|i| &flat[i * n..(i + 1) * n]).collect())
}

/// Channels in memory as a recording (the commands that take whole records copy them once).
fn recording(
    x: &PyReadonlyArray2<'_, f64>,
    fs: f64,
    names: &[String],
    units: &[String],
) -> Result<Recording, CommandError> {
    let r = rows(x).map_err(|e| CommandError::Data {
        message: e.to_string(),
        hint: None,
    })?;
    let data = Slices {
        channels: &r,
        names,
        units,
        sample_rate_hz: fs,
    };
    data.check()?;
    let channels = r
        .iter()
        .zip(names.iter().zip(units))
        .map(|(s, (n, u))| Channel::new(n.clone(), u.clone(), s.to_vec()))
        .collect();
    let source = Source {
        path: None,
        format: "array".into(),
        description: "numpy array".into(),
    };
    Recording::new(fs, channels, source).map_err(|e| CommandError::Data {
        message: e.to_string(),
        hint: None,
    })
}

/// The Welch settings from scipy's argument names.
fn welch(
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    detrend: &str,
    scaling: &str,
    average: &str,
) -> PyResult<WelchRequest> {
    Ok(WelchRequest {
        nperseg,
        noverlap,
        nfft,
        window: parse::<WindowKind>("window", window)?,
        symmetric: false,
        detrend: parse::<Detrend>("detrend", detrend)?,
        scaling: parse::<Scaling>("scaling", scaling)?,
        average: parse::<Average>("average", average)?,
    })
}

/// The file a text summary names: the path a Recording was read from, else the array.
fn source_name(source: Option<String>) -> PathBuf {
    PathBuf::from(source.unwrap_or_else(|| "(array)".into()))
}

/// A command's JSON document with its text summary (`modalkit.Result.summary()`) under
/// `_summary`, the settings it names shown as the Python arguments.
fn with_summary(mut doc: Value, text: &str) -> Value {
    if let Value::Object(map) = &mut doc {
        map.insert("_summary".into(), Value::String(python_names(text)));
    }
    doc
}

/// Runs `f` without the GIL and turns its JSON document into Python objects.
fn document<'py>(
    py: Python<'py>,
    f: impl FnOnce() -> Result<Value, CommandError> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let doc = py.detach(f).map_err(|e| py_err(py, e))?;
    to_py(py, &doc)
}

/// Reads a recording (CSV, WAV, UFF; LVM where the reader has it).
#[pyfunction]
#[pyo3(signature = (path, fs=None, names=None, units=None, scale=None, format=None))]
fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
    fs: Option<f64>,
    names: Option<Vec<String>>,
    units: Option<Vec<String>>,
    scale: Option<Vec<f64>>,
    format: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = ReadOptions {
        format: format
            .as_deref()
            .map(|f| parse::<Format>("format", f))
            .transpose()?,
        fs,
        scale,
        names,
        units,
        ..ReadOptions::default()
    };
    let (rec, warnings) = py
        .detach(|| -> Result<_, CommandError> {
            let (rec, warnings, _) = commands::input::load(&PathBuf::from(&path), &opts, false)?;
            Ok((rec, warnings))
        })
        .map_err(|e| py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("fs", rec.sample_rate_hz)?;
    d.set_item(
        "channels",
        rec.channels
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "units",
        rec.channels
            .iter()
            .map(|c| c.unit.clone())
            .collect::<Vec<_>>(),
    )?;
    d.set_item("metadata", rec.metadata.clone())?;
    d.set_item("format", rec.source.format.clone())?;
    d.set_item("path", path.display().to_string())?;
    let n = rec.len();
    let nch = rec.channels.len();
    // One channel moves into numpy without a copy; several are laid out row by row once.
    let data = if nch == 1 {
        let ch = rec.channels.into_iter().next().map(|c| c.samples);
        ch.unwrap_or_default().into_pyarray(py).reshape([1, n])?
    } else {
        let mut flat = Vec::with_capacity(nch * n);
        for c in rec.channels {
            flat.extend_from_slice(&c.samples);
        }
        flat.into_pyarray(py).reshape([nch, n])?
    };
    d.set_item("data", data)?;
    d.set_item(
        "warnings",
        to_py(
            py,
            &serde_json::to_value(&warnings).map_err(|e| ModalkitError::new_err(e.to_string()))?,
        )?,
    )?;
    Ok(d)
}

/// A `psd` command's output kept on the native side. The arrays a caller needs first are
/// handed to numpy at once (one copy each); the whole JSON document (settings, per-channel
/// peaks, the envelope) is built only when Python asks for it: for a short record building it
/// costs several times the spectrum itself.
#[pyclass(frozen, module = "modalkit._modalkit")]
struct PsdDocument {
    out: commands::psd::PsdOutput,
}

#[pymethods]
impl PsdDocument {
    /// The `psd` JSON document as Python objects (numeric arrays as numpy arrays).
    fn document<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        document(py, || self.out.to_json())
    }

    /// The text `modalkit psd` prints, naming `source` as the file (the array when `None`).
    #[pyo3(signature = (source=None))]
    fn summary(&self, source: Option<String>) -> String {
        python_names(&self.out.summary(&source_name(source)))
    }
}

/// What `psd` hands back at once: the native output (for the document), the frequencies, the
/// auto spectra (one row per channel), the warnings as (code, message), and for two channels
/// with `cross` the cross spectrum (conj(X) Y) and coherence of the first pair.
type PsdReturn<'py> = (
    PsdDocument,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<(String, String)>,
    Option<Bound<'py, PyArray1<Complex64>>>,
    Option<Bound<'py, PyArray1<f64>>>,
);

/// Welch PSD of each row (and every cross spectrum and coherence with `cross`).
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, nperseg=None, noverlap=None, nfft=None, window="hann", detrend="constant", scaling="density", average="mean", cross=false))]
#[allow(clippy::too_many_arguments)]
fn psd<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    detrend: &str,
    scaling: &str,
    average: &str,
    cross: bool,
) -> PyResult<PsdReturn<'py>> {
    let req = welch(nperseg, noverlap, nfft, window, detrend, scaling, average)?;
    let r = rows(&x)?;
    let out = py
        .detach(|| {
            let data = Slices {
                channels: &r,
                names: &names,
                units: &units,
                sample_rate_hz: fs,
            };
            commands::psd::run_slices(&data, &req, cross)
        })
        .map_err(|e| py_err(py, e))?;
    let cs = &out.spectra;
    let frequency = PyArray1::from_slice(py, &cs.frequency_hz);
    let auto = PyArray2::zeros(py, [cs.auto.len(), cs.frequency_hz.len()], false);
    {
        let mut rw = auto.readwrite();
        let flat = rw.as_slice_mut()?;
        for (row, a) in flat
            .chunks_exact_mut(cs.frequency_hz.len().max(1))
            .zip(&cs.auto)
        {
            row.copy_from_slice(a);
        }
    }
    let warnings = out
        .warnings
        .iter()
        .map(|w| (w.code.clone(), python_names(&w.message)))
        .collect();
    let csd = cs.csd(0, 1).map(|c| PyArray1::from_vec(py, c.values));
    let coherence = cs.coherence(0, 1).map(|g| PyArray1::from_vec(py, g.values));
    Ok((
        PsdDocument { out },
        frequency,
        auto,
        warnings,
        csd,
        coherence,
    ))
}

/// Spectrogram of one row.
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, nperseg=None, noverlap=None, nfft=None, window="hann", detrend="constant", scaling="density", source=None))]
#[allow(clippy::too_many_arguments)]
fn spectrogram<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    detrend: &str,
    scaling: &str,
    source: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let req = welch(nperseg, noverlap, nfft, window, detrend, scaling, "mean")?;
    let r = rows(&x)?;
    document(py, || {
        let data = Slices {
            channels: &r,
            names: &names,
            units: &units,
            sample_rate_hz: fs,
        };
        let out = commands::spectrogram::run_slices(&data, &req)?;
        Ok(with_summary(
            out.to_json()?,
            &out.summary(&source_name(source)),
        ))
    })
}

/// Autocorrelation of each row.
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, normalization="biased", max_lag=None, keep_mean=false, source=None))]
#[allow(clippy::too_many_arguments)]
fn autocorr<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    normalization: &str,
    max_lag: Option<f64>,
    keep_mean: bool,
    source: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let normalization = parse::<Normalization>("normalization", normalization)?;
    let rec = recording(&x, fs, &names, &units).map_err(|e| py_err(py, e))?;
    document(py, move || {
        let p = commands::autocorr::AutocorrParams {
            channel: "all".into(),
            normalization,
            max_lag_s: max_lag,
            keep_mean,
        };
        let out = commands::autocorr::analyse(&rec, &p, Vec::new())?;
        Ok(with_summary(
            out.to_json()?,
            &out.summary(&source_name(source)),
        ))
    })
}

/// Sampling and signal-quality checks of the rows.
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, max_freq=None, sensor_range=None, time_domain=false, source=None))]
#[allow(clippy::too_many_arguments)]
fn check<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    max_freq: Option<f64>,
    sensor_range: Option<f64>,
    time_domain: bool,
    source: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let rec = recording(&x, fs, &names, &units).map_err(|e| py_err(py, e))?;
    document(py, move || {
        let p = commands::check::CheckParams {
            channel: "all".into(),
            max_freq_hz: max_freq,
            sensor_range,
            time_domain,
            strict: false,
        };
        let out = commands::check::analyse(&rec, &p)?;
        Ok(with_summary(
            out.to_json()?,
            &out.summary(&source_name(source)),
        ))
    })
}

/// Where tones appear after sampling at `fs`.
#[pyfunction]
#[pyo3(signature = (freq, fs, bits=None, full_scale=1.0))]
fn alias<'py>(
    py: Python<'py>,
    freq: Vec<f64>,
    fs: f64,
    bits: Option<u32>,
    full_scale: f64,
) -> PyResult<Bound<'py, PyAny>> {
    document(py, move || {
        let out = commands::alias::run(&commands::alias::AliasRequest {
            freq_hz: freq,
            fs_hz: fs,
            bits,
            full_scale,
            plot: None,
        })?;
        Ok(with_summary(out.to_json()?, &out.summary()))
    })
}

/// Damping of a free decay in one row.
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, channel=None, band=None, all_modes=false, start=None, end=None, cycles=None, mass=None, stiffness=None, inertia=None, torsional_stiffness=None, exp_window_tau=None, band_order=4))]
#[allow(clippy::too_many_arguments)]
fn damping<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    channel: Option<String>,
    band: Option<(f64, f64)>,
    all_modes: bool,
    start: Option<f64>,
    end: Option<f64>,
    cycles: Option<f64>,
    mass: Option<f64>,
    stiffness: Option<f64>,
    inertia: Option<f64>,
    torsional_stiffness: Option<f64>,
    exp_window_tau: Option<f64>,
    band_order: usize,
) -> PyResult<Bound<'py, PyAny>> {
    use commands::damping::{DampingParams, Physical};
    let physical = match (mass, stiffness, inertia, torsional_stiffness) {
        (None, None, None, None) => Physical::None,
        (Some(mass), Some(stiffness), None, None) => Physical::Linear { mass, stiffness },
        (None, None, Some(inertia), Some(stiffness)) => Physical::Torsional { inertia, stiffness },
        _ => {
            return Err(setting_err(
                "mass",
                "goes with `stiffness` (translational), or give `inertia` with \
                 `torsional_stiffness` (torsional)"
                    .into(),
            ));
        }
    };
    let rec = recording(&x, fs, &names, &units).map_err(|e| py_err(py, e))?;
    document(py, move || {
        let p = DampingParams {
            channel,
            band,
            all_modes,
            start,
            end,
            cycles,
            physical,
            exp_window_tau,
            band_order,
        };
        let out = commands::damping::analyse(&rec, &p, Vec::new())?;
        Ok(with_summary(out.to_json()?, &out.summary()))
    })
}

/// FRFs (H1 and H2, coherence, the hit log) of the rows: `input` is the force row, `outputs`
/// the responses (`None`: every other row).
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, input, outputs=None, estimator="h1", excitation=None, window=None, exponential=None, force_window=None, frame=None, pretrigger=None, trigger=None, force_range=None, response_range=None, modes_hz=None, nperseg=None, noverlap=None, nfft=None, detrend="constant", form=None, precision="auto"))]
#[allow(clippy::too_many_arguments)]
fn frf<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    input: String,
    outputs: Option<Vec<String>>,
    estimator: &str,
    excitation: Option<&str>,
    window: Option<&str>,
    exponential: Option<f64>,
    force_window: Option<f64>,
    frame: Option<f64>,
    pretrigger: Option<f64>,
    trigger: Option<f64>,
    force_range: Option<f64>,
    response_range: Option<f64>,
    modes_hz: Option<Vec<f64>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    detrend: &str,
    form: Option<&str>,
    precision: &str,
) -> PyResult<(Bound<'py, PyAny>, FrfNative)> {
    use commands::frf::{FrfParams, FrfWindow};
    use modalkit::frf::{Estimator, Excitation, OutputSelection};
    let mut p = FrfParams::new(
        input,
        outputs.map_or(OutputSelection::All, OutputSelection::Channels),
    );
    p.estimator = parse::<Estimator>("estimator", estimator)?;
    p.excitation = excitation
        .map(|e| parse::<Excitation>("excitation", e))
        .transpose()?;
    p.window = window
        .map(|w| parse::<FrfWindow>("window", w))
        .transpose()?;
    p.exponential = exponential;
    p.force_window = force_window;
    p.frame = frame;
    p.pretrigger = pretrigger;
    if let Some(t) = trigger {
        p.trigger = t;
    }
    p.force_range = force_range;
    p.response_range = response_range;
    p.modes_hz = modes_hz.unwrap_or_default();
    p.nperseg = nperseg;
    p.noverlap = noverlap;
    p.nfft = nfft;
    p.detrend = parse::<Detrend>("detrend", detrend)?;
    p.precision = parse::<modalkit::spectral::Precision>("precision", precision)?;
    p.form = form
        .map(|f| parse::<modalkit::frf::FrfForm>("form", f))
        .transpose()?;
    let rec = recording(&x, fs, &names, &units).map_err(|e| py_err(py, e))?;
    let (doc, result) = py
        .detach(move || -> Result<_, CommandError> {
            let out = commands::frf::analyse(std::slice::from_ref(&rec), &[], &p)?;
            Ok((with_summary(out.to_json()?, &out.summary()), out.result))
        })
        .map_err(|e| py_err(py, e))?;
    Ok((to_py(py, &doc)?, FrfNative { result }))
}

/// An FRF result kept on the native side, so that `modes` can run on it as `modes` runs on
/// an FRF file.
#[pyclass(frozen, module = "modalkit._modalkit")]
struct FrfNative {
    result: modalkit::frf::FrfResult,
}

/// Modal parameters by peak picking or the LSCF fit, as `modalkit modes`: on the rows `x`
/// (recording path: the FRF step runs first), on an FRF result `frf` of `frf`, or on files
/// `paths` (recordings, or FRF files: `frf --out` CSV or UFF 58). `None` settings take the
/// command's defaults.
#[pyfunction]
#[pyo3(signature = (x=None, fs=None, names=None, units=None, frf=None, paths=None, input=None, outputs=None, method="peak", fmin=None, fmax=None, max_modes=None, include_mains=false, mains_hz=None, min_prominence=None, noise_factor=None, min_coherence=None, min_separation=None, indicator="svd", estimator="h1", window="none", orders=None, band=None, select=None, poles=false, freq_tol=None, zeta_tol=None, mac_tol=None, compare=None))]
#[allow(clippy::too_many_arguments)]
fn modes<'py>(
    py: Python<'py>,
    x: Option<PyReadonlyArray2<'py, f64>>,
    fs: Option<f64>,
    names: Option<Vec<String>>,
    units: Option<Vec<String>>,
    frf: Option<PyRef<'py, FrfNative>>,
    paths: Option<Vec<PathBuf>>,
    input: Option<String>,
    outputs: Option<Vec<String>>,
    method: &str,
    fmin: Option<f64>,
    fmax: Option<f64>,
    max_modes: Option<usize>,
    include_mains: bool,
    mains_hz: Option<Vec<f64>>,
    min_prominence: Option<f64>,
    noise_factor: Option<f64>,
    min_coherence: Option<f64>,
    min_separation: Option<f64>,
    indicator: &str,
    estimator: &str,
    window: &str,
    orders: Option<(usize, usize)>,
    band: Option<(f64, f64)>,
    select: Option<Vec<f64>>,
    poles: bool,
    freq_tol: Option<f64>,
    zeta_tol: Option<f64>,
    mac_tol: Option<f64>,
    compare: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    use commands::modes::{ModesMethod, ModesParams, ModesRequest};
    use modalkit::frf::{Estimator, ImpactWindow, OutputSelection};
    use modalkit::modal::Indicator;
    let d = ModesParams::default();
    let p = ModesParams {
        input,
        outputs: outputs.map(|o| {
            if o.len() == 1 && o[0].eq_ignore_ascii_case("all") {
                OutputSelection::All
            } else {
                OutputSelection::Channels(o)
            }
        }),
        estimator: parse::<Estimator>("estimator", estimator)?,
        window: parse::<ImpactWindow>("window", window)?,
        method: parse::<ModesMethod>("method", method)?,
        fmin,
        fmax,
        max_modes,
        include_mains,
        mains_hz: mains_hz.unwrap_or(d.mains_hz),
        min_prominence: min_prominence.unwrap_or(d.min_prominence),
        noise_factor: noise_factor.unwrap_or(d.noise_factor),
        min_coherence: min_coherence.unwrap_or(d.min_coherence),
        min_separation,
        indicator: parse::<Indicator>("indicator", indicator)?,
        compare: None,
        orders,
        band,
        select,
        poles,
        freq_tol: freq_tol.unwrap_or(d.freq_tol),
        zeta_tol: zeta_tol.unwrap_or(d.zeta_tol),
        mac_tol: mac_tol.unwrap_or(d.mac_tol),
    };
    let doc = match (x, frf, paths) {
        (Some(x), None, None) => {
            let fs = fs.ok_or_else(|| setting_err("fs", "is missing".into()))?;
            let names = names.unwrap_or_default();
            let units = units.unwrap_or_default();
            let rec = recording(&x, fs, &names, &units).map_err(|e| py_err(py, e))?;
            py.detach(move || -> Result<_, CommandError> {
                let mut p = p;
                if let Some(path) = &compare {
                    p.compare = Some(commands::modes::read_baseline(path)?);
                }
                let out = commands::modes::analyse(std::slice::from_ref(&rec), &[], &p)?;
                Ok(with_summary(out.to_json()?, &out.summary()))
            })
        }
        (None, Some(frf), None) => {
            let res = &frf.result;
            py.detach(move || -> Result<_, CommandError> {
                let mut p = p;
                if let Some(path) = &compare {
                    p.compare = Some(commands::modes::read_baseline(path)?);
                }
                let out = commands::modes::analyse_frfs(&[("frf".to_string(), res.clone())], &p)?;
                Ok(with_summary(out.to_json()?, &out.summary()))
            })
        }
        (None, None, Some(paths)) => py.detach(move || -> Result<_, CommandError> {
            let out = commands::modes::run(&ModesRequest {
                paths,
                read: ReadOptions::default(),
                params: p,
                compare,
                hash: true,
            })?;
            Ok(with_summary(out.to_json()?, &out.summary()))
        }),
        _ => {
            return Err(InputError::new_err(
                "give one of `x` (samples), `frf` (an FRF result) or `paths`",
            ));
        }
    }
    .map_err(|e| py_err(py, e))?;
    to_py(py, &doc)
}

/// The whole-pipeline report on recording files, as `modalkit report`: returns report.json
/// as Python objects, and writes the report folder when `out_dir` is given.
#[pyfunction]
#[pyo3(signature = (paths, out_dir=None, force=false, input=None, outputs=None, nperseg=None, noverlap=None, nfft=None, window="hann", max_lag=None, band=None, fmin=None, fmax=None, max_modes=None))]
#[allow(clippy::too_many_arguments)]
fn report<'py>(
    py: Python<'py>,
    paths: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    force: bool,
    input: Option<String>,
    outputs: Option<Vec<String>>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    max_lag: Option<f64>,
    band: Option<(f64, f64)>,
    fmin: Option<f64>,
    fmax: Option<f64>,
    max_modes: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use commands::report::{ReportFolder, ReportInput, ReportRequest};
    let req = ReportRequest {
        inputs: paths.iter().cloned().map(ReportInput::File).collect(),
        read: ReadOptions::default(),
        settings: modalkit::report::Settings {
            input,
            output: outputs,
            nperseg,
            noverlap,
            nfft,
            window: window.to_string(),
            max_lag_s: max_lag,
            damping_band_hz: band,
            fmin_hz: fmin,
            fmax_hz: fmax,
            max_modes,
        },
    };
    let doc = py
        .detach(move || -> Result<_, CommandError> {
            // The folder is checked before any work is done, as the command line does.
            let folder = out_dir
                .as_deref()
                .map(|dir| ReportFolder::prepare(dir, force, &paths))
                .transpose()?;
            let mut out = commands::report::run(&req, &mut |_| {})?;
            // The folder's texts name the Python arguments, as the CLI's name its flags.
            out.report.rewrite_texts(&mut |t| python_names(t));
            if let Some(folder) = folder {
                folder.write(&out)?;
            }
            out.to_json()
        })
        .map_err(|e| py_err(py, e))?;
    to_py(py, &doc)
}

/// Operational modal analysis of the rows (outputs only).
#[pyfunction]
#[pyo3(signature = (x, fs, names, units, method="efdd", band=None, fmax=None, nperseg=None, noverlap=None, nfft=None, window="hann", detrend="constant", block_rows=None, orders=None, references=None))]
#[allow(clippy::too_many_arguments)]
fn oma<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    names: Vec<String>,
    units: Vec<String>,
    method: &str,
    band: Option<(f64, f64)>,
    fmax: Option<f64>,
    nperseg: Option<usize>,
    noverlap: Option<usize>,
    nfft: Option<usize>,
    window: &str,
    detrend: &str,
    block_rows: Option<usize>,
    orders: Option<(usize, usize)>,
    references: Option<Vec<usize>>,
) -> PyResult<Bound<'py, PyAny>> {
    use commands::oma::{OmaAnalysis, OmaMethod};
    let analysis = OmaAnalysis {
        method: parse::<OmaMethod>("method", method)?,
        band_hz: band,
        fmax_hz: fmax,
        welch: welch(nperseg, noverlap, nfft, window, detrend, "density", "mean")?,
        block_rows,
        orders,
        references,
    };
    let r = rows(&x)?;
    document(py, || {
        let data = Slices {
            channels: &r,
            names: &names,
            units: &units,
            sample_rate_hz: fs,
        };
        let out = commands::oma::run_slices(&data, &analysis)?;
        Ok(with_summary(out.to_json()?, &out.summary()))
    })
}

/// The native module.
#[pymodule]
fn _modalkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModalkitError", py.get_type::<ModalkitError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SettingError", py.get_type::<SettingError>())?;
    m.add("AnalysisError", py.get_type::<AnalysisError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("__version__", modalkit::VERSION)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_class::<PsdDocument>()?;
    m.add_function(wrap_pyfunction!(psd, m)?)?;
    m.add_function(wrap_pyfunction!(spectrogram, m)?)?;
    m.add_function(wrap_pyfunction!(autocorr, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(alias, m)?)?;
    m.add_function(wrap_pyfunction!(damping, m)?)?;
    m.add_function(wrap_pyfunction!(oma, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_class::<FrfNative>()?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    Ok(())
}
