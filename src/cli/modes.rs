//! `modalkit modes`: modal parameters by peak picking, from raw recordings (the FRF step runs
//! first) or from an FRF CSV written by `modalkit frf --out`.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde_json::{Value, json};

use modalkit::Warning;
use modalkit::frf::{self, Estimator, FrfConfig, FrfResult, ImpactWindow};
use modalkit::modal::{
    self, BaselineMode, FrfForm, Indicator, ModalResult, ModeComparison, OutputFrf, PickConfig,
};
use modalkit::sampling::{self, CheckConfig};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, describe_input, json_document, load, print_json, print_text,
    print_warnings, write_atomic,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recordings (CSV, WAV, UFF 58/58b or LVM: one continuous hammer record, or one file per
    /// hit), FRF CSVs written by `modalkit frf --out` (detected from their header), or UFF
    /// files of FRFs (58, function type 4).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Force (input) channel: name or 1-based number. Required for recordings.
    #[arg(long, value_name = "C")]
    pub input: Option<String>,
    /// Response channels, comma-separated (`all`: every channel but the input). Required for
    /// recordings; for an FRF CSV it selects outputs (default: all).
    #[arg(long, value_name = "C[,C...]")]
    pub output: Option<String>,
    /// Peak-picking and FRF options (boxed: the flag set is large).
    #[command(flatten)]
    pub opts: Box<Options>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (FRF with the modes marked, and the mode shapes) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Write the modes as UFF (`.uff`/`.unv`): 151, 164 and one dataset 55 (normal mode:
    /// frequency, damping ratio, shape) per mode; outputs named `... NODE+DIR` (read from UFF)
    /// keep their node and direction, others become nodes 1, 2, ... in +Z.
    #[arg(long, value_name = "FILE.uff")]
    pub out: Option<PathBuf>,
    /// Replace an existing plot or output file.
    #[arg(long)]
    pub force: bool,
}

/// `--out FILE.uff`: the modes as dataset 55 shapes.
pub(super) fn write_modes_uff(
    args: &Args,
    modes: &[modalkit::io::uff::write::OutputMode],
) -> anyhow::Result<()> {
    let Some(out) = &args.out else {
        return Ok(());
    };
    if !super::common::is_uff_path(out) {
        bail!(
            "--out writes UFF; name the file .uff or .unv, not '{}'",
            out.display()
        );
    }
    let set = modalkit::io::uff::write::mode_set_from_outputs(modes);
    let mut bytes = Vec::new();
    modalkit::io::uff::write::write_modes(&set, None, &mut bytes)
        .map_err(super::common::with_io_hint)?;
    write_atomic(out, args.force, &args.files, &bytes)
}

/// The options of `modalkit modes` beyond the inputs and outputs.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Lowest frequency searched, Hz (default: the first line above 0 Hz).
    #[arg(long, value_name = "HZ")]
    pub fmin: Option<f64>,
    /// Highest frequency searched, Hz (default: the last line).
    #[arg(long, value_name = "HZ")]
    pub fmax: Option<f64>,
    /// Report at most N modes (the most prominent peaks).
    #[arg(long, value_name = "N")]
    pub max_modes: Option<usize>,
    /// Report peaks on mains lines (50/60 Hz and harmonics) as modes, with a warning.
    #[arg(long)]
    pub include_mains: bool,
    /// Mains base frequencies whose harmonics are flagged, Hz.
    #[arg(long, value_name = "HZ[,HZ]", value_delimiter = ',', default_values_t = modal::peaks::DEFAULT_MAINS_HZ)]
    pub mains_hz: Vec<f64>,
    /// Baseline result (`modalkit modes --json` output) to compare with: MAC and frequency shift
    /// per mode; shifts beyond 10% are flagged.
    #[arg(long, value_name = "FILE.json")]
    pub compare: Option<PathBuf>,
    /// Minimum peak prominence, dB.
    #[arg(long, value_name = "DB", default_value_t = modal::DEFAULT_MIN_PROMINENCE_DB)]
    pub min_prominence: f64,
    /// A peak must stand this many times the local noise (dB rms line-to-line scatter) above
    /// its base.
    #[arg(long, value_name = "X", default_value_t = modal::DEFAULT_NOISE_FACTOR)]
    pub noise_factor: f64,
    /// Coherence required at a peak (ignored with a single average).
    #[arg(long, value_name = "G", default_value_t = modal::DEFAULT_MIN_COHERENCE)]
    pub min_coherence: f64,
    /// Minimum separation between peaks, Hz (default: 3 frequency lines).
    #[arg(long, value_name = "HZ")]
    pub min_separation: Option<f64>,
    /// Peak indicator over outputs: `svd` (first singular value; outputs share units) or `sum`
    /// (sum of each output's magnitude over its maximum).
    #[arg(long, value_parser = ["svd", "sum"], default_value = "svd")]
    pub indicator: String,
    /// FRF estimator for recordings.
    #[arg(long, value_parser = ["h1", "h2"], default_value = "h1")]
    pub estimator: String,
    /// Impact window for recordings: `none`, `force-exponential` (damping corrected) or `hann`.
    #[arg(long, value_parser = ["none", "force-exponential", "hann"], default_value = "none")]
    pub window: String,
    /// `peak` (peak picking, the textbook's method) or `lscf` (multi-mode fit over model
    /// orders with a stabilization diagram and automatic pole selection).
    #[arg(long, value_parser = ["peak", "lscf"], default_value = "peak")]
    pub method: String,
    /// LSCF: lowest and highest model order (every second order is analysed).
    #[arg(long, value_name = "LO:HI")]
    pub orders: Option<String>,
    /// LSCF: band fitted, Hz (default: --fmin/--fmax, else every line above 0 Hz).
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// LSCF: write the stabilization diagram as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub stabilization: Option<PathBuf>,
    /// LSCF: choose the stable poles nearest these frequencies instead of the automatic choice.
    #[arg(long, value_name = "HZ[,HZ]", value_delimiter = ',')]
    pub select: Option<Vec<f64>>,
    /// LSCF: list every pole of every order in the JSON (`poles`).
    #[arg(long)]
    pub poles: bool,
    /// LSCF stabilization: relative frequency tolerance between orders.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_FREQ_TOL)]
    pub freq_tol: f64,
    /// LSCF stabilization: relative damping tolerance between orders.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_ZETA_TOL)]
    pub zeta_tol: f64,
    /// LSCF stabilization: tolerance on 1 - MAC of the participation vectors.
    #[arg(long, value_name = "X", default_value_t = modal::stabilization::DEFAULT_MAC_TOL)]
    pub mac_tol: f64,
}

/// The FRFs peak picking runs on, and where they came from.
pub(super) struct Loaded {
    pub(super) frequency_hz: Vec<f64>,
    pub(super) outputs: Vec<OutputFrf>,
    /// `recordings` or `frf-csv`.
    pub(super) kind: &'static str,
    pub(super) averages: usize,
    estimator: Estimator,
    exponential_tau_s: Option<f64>,
    pub(super) frf_settings: Value,
    pub(super) warnings: Vec<Warning>,
    /// Mains lines found in the responses' own spectra (recordings only).
    spectrum_mains: Vec<modal::MainsLine>,
    /// The band the accepted hits excited (the lowest of their -10 dB force bandwidths), Hz.
    excited_band_hz: Option<f64>,
}

/// True when `path` is an FRF CSV written by `modalkit frf --out` (its first line says so).
fn is_frf_csv(path: &Path) -> bool {
    use std::io::BufRead;
    if super::common::is_uff_path(path) {
        return read_uff_frf(path).is_ok();
    }
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut first = String::new();
    if std::io::BufReader::new(f).read_line(&mut first).is_err() {
        return false;
    }
    first.trim_start().starts_with("# modalkit: frf")
}

/// The FRFs (58, function type 4) of a UFF file.
fn read_uff_frf(path: &Path) -> Result<FrfResult, modalkit::io::IoError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| modalkit::io::IoError::Io {
        path: name.clone(),
        source,
    })?;
    let file =
        modalkit::io::uff::parse(&bytes, &name, &modalkit::io::uff::ParseOptions::default())?;
    file.frf_result(&name)
}

fn estimator(name: &str) -> Estimator {
    if name == "h2" {
        Estimator::H2
    } else {
        Estimator::H1
    }
}

/// The modal view of an FRF result's outputs.
fn modal_outputs(res: &FrfResult, est: Estimator, warnings: &mut Vec<Warning>) -> Vec<OutputFrf> {
    let informative = res.coherence_informative();
    if !informative {
        warnings.push(Warning::new(
            "coherence-uninformative",
            format!(
                "the FRF has {} average(s): its coherence is identically 1 and carries no \
                 information, so no coherence check is applied at the peaks",
                res.averages
            ),
        ));
    }
    res.outputs
        .iter()
        .map(|o| {
            let form = o.form.unwrap_or(FrfForm::Accelerance);
            if o.form.is_none() {
                warnings.push(Warning::new(
                    "frf-form-unknown",
                    format!(
                        "output '{}' has unit '{}', not a motion unit: peak picking assumes an \
                         accelerometer (accelerance); frequencies hardly depend on it, shape \
                         signs and damping slightly do. Give the unit (CSV header or --units)",
                        o.name, o.unit
                    ),
                ));
            }
            let frf = OutputFrf::new(o.name.clone(), form, o.h(est).to_vec());
            if informative {
                frf.with_coherence(o.coherence.clone())
            } else {
                frf
            }
        })
        .collect()
}

fn load_frf_csvs(args: &Args) -> anyhow::Result<Loaded> {
    let mut loaded: Option<Loaded> = None;
    for path in &args.files {
        let res = if super::common::is_uff_path(path) {
            read_uff_frf(path).map_err(super::common::with_io_hint)?
        } else {
            FrfResult::read_csv(path)
                .with_context(|| format!("cannot read the FRF CSV '{}'", path.display()))?
        };
        if let Some(input) = &args.input
            && !res.input_name.eq_ignore_ascii_case(input)
        {
            return Err(anyhow::anyhow!(
                "'{}' holds FRFs for input '{}', not '{input}'",
                path.display(),
                res.input_name
            ))
            .hint("leave out --input for FRF CSVs, or give the input they were measured with");
        }
        let est = res.settings.estimator;
        let mut warnings = res.warnings.clone();
        let mut outputs = modal_outputs(&res, est, &mut warnings);
        if let Some(sel) = &args.output
            && !sel.trim().eq_ignore_ascii_case("all")
        {
            let mut picked = Vec::new();
            for name in sel.split(',').map(str::trim) {
                let by_number = name
                    .parse::<usize>()
                    .ok()
                    .and_then(|n| n.checked_sub(1))
                    .and_then(|i| outputs.get(i));
                let found = by_number
                    .or_else(|| outputs.iter().find(|o| o.name.eq_ignore_ascii_case(name)));
                match found {
                    Some(o) => picked.push(o.clone()),
                    None => {
                        return Err(anyhow::anyhow!(
                            "output '{name}' is not in '{}'",
                            path.display()
                        ))
                        .hint(format!(
                            "the file holds: {}",
                            outputs
                                .iter()
                                .map(|o| o.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ));
                    }
                }
            }
            outputs = picked;
        }
        match &mut loaded {
            None => {
                loaded = Some(Loaded {
                    frequency_hz: res.frequency_hz.clone(),
                    outputs,
                    kind: "frf-csv",
                    averages: res.averages,
                    estimator: est,
                    exponential_tau_s: res.settings.exponential.map(|e| e.tau_s),
                    frf_settings: frf_settings_json(&res),
                    warnings,
                    spectrum_mains: Vec::new(),
                    excited_band_hz: None,
                });
            }
            Some(l) => {
                // Several FRF CSVs (e.g. a roving hammer, one file per point) are combined
                // when they share the frequency grid and the window.
                if l.frequency_hz != res.frequency_hz {
                    bail!(
                        "'{}' has a different frequency grid from '{}': FRFs can only be \
                         combined on one grid",
                        path.display(),
                        args.files[0].display()
                    );
                }
                if l.exponential_tau_s != res.settings.exponential.map(|e| e.tau_s) {
                    bail!(
                        "'{}' was windowed differently (exponential window) from '{}': their \
                         damping cannot be corrected together",
                        path.display(),
                        args.files[0].display()
                    );
                }
                for mut o in outputs {
                    if l.outputs
                        .iter()
                        .any(|p| p.name.eq_ignore_ascii_case(&o.name))
                    {
                        let stem = path
                            .file_stem()
                            .map(|s| s.to_string_lossy().to_string())
                            .unwrap_or_default();
                        o.name = format!("{stem}:{}", o.name);
                    }
                    l.outputs.push(o);
                }
                l.averages = l.averages.min(res.averages);
                l.warnings.extend(warnings);
            }
        }
    }
    loaded.context("no FRF CSV given")
}

fn frf_settings_json(res: &FrfResult) -> Value {
    json!({
        "estimator": res.settings.estimator.name(),
        "excitation": res.settings.excitation.name(),
        "window": res.settings.window,
        "frame_len": res.settings.frame_len,
        "nfft": res.settings.nfft,
        "averages": res.averages,
        "df_hz": res.df_hz(),
        "exponential_tau_s": res.settings.exponential.map(|e| e.tau_s),
        "forms": res.outputs.iter().map(|o| json!({"output": o.name, "form": o.form.map(modal::form_name), "unit": o.frf_unit})).collect::<Vec<_>>(),
    })
}

fn load_recordings(args: &Args) -> anyhow::Result<Loaded> {
    let (Some(input), Some(output)) = (&args.input, &args.output) else {
        return Err(anyhow::anyhow!(
            "modes on recordings needs --input (the force channel) and --output (the responses)"
        ))
        .hint("e.g. modalkit modes test.csv --input force --output acc1,acc2");
    };
    let mut warnings = Vec::new();
    let mut recs = Vec::with_capacity(args.files.len());
    for path in &args.files {
        let (rec, w, _) = load(path, &args.read, false)?;
        warnings.extend(w);
        recs.push(rec);
    }
    let mut cfg = FrfConfig::new(input.clone(), output.clone());
    cfg.estimator = estimator(&args.opts.estimator);
    cfg.window = match args.opts.window.as_str() {
        "force-exponential" => ImpactWindow::ForceExponential,
        "hann" => ImpactWindow::Hann,
        _ => ImpactWindow::None,
    };
    let res = match recs.as_slice() {
        [one] => frf::estimate(one, &cfg),
        _ => frf::estimate_hits(&recs, &cfg),
    }
    .context("the FRF step failed")?;
    warnings.extend(res.warnings.iter().cloned());
    let est = res.settings.estimator;
    let outputs = modal_outputs(&res, est, &mut warnings);
    // Hum is a steady sinusoid: the sampling checks look for it in each response's own
    // spectrum, where the FRF can hide it under the structure's response.
    let mut spectrum_mains = Vec::new();
    if let Some(rec) = recs.first() {
        let channels: Vec<usize> = res
            .outputs
            .iter()
            .filter_map(|o| rec.channel_index(&o.name).ok())
            .collect();
        let check = CheckConfig {
            channels: Some(channels),
            ..CheckConfig::default()
        };
        if let Ok(report) = sampling::check_recording(rec, &check, &[]) {
            spectrum_mains =
                modal::peaks::mains_lines_from_findings(&report.findings, &args.opts.mains_hz);
        }
    }
    Ok(Loaded {
        frequency_hz: res.frequency_hz.clone(),
        outputs,
        kind: "recordings",
        averages: res.averages,
        estimator: est,
        exponential_tau_s: res.settings.exponential.map(|e| e.tau_s),
        frf_settings: frf_settings_json(&res),
        warnings,
        spectrum_mains,
        excited_band_hz: res
            .hits
            .iter()
            .filter(|h| h.accepted && h.bandwidth_hz.is_finite() && h.bandwidth_hz > 0.0)
            .map(|h| h.bandwidth_hz)
            .reduce(f64::min),
    })
}

fn check_settings(args: &Args) -> anyhow::Result<()> {
    for (name, v) in [("--fmin", args.opts.fmin), ("--fmax", args.opts.fmax)] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(anyhow::anyhow!(
                "{name} must be a frequency >= 0 Hz, got {v}"
            ))
            .hint("give frequencies in Hz, e.g. --fmin 10 --fmax 500");
        }
    }
    if let (Some(lo), Some(hi)) = (args.opts.fmin, args.opts.fmax)
        && lo >= hi
    {
        return Err(anyhow::anyhow!(
            "--fmin {lo} Hz is not below --fmax {hi} Hz"
        ))
        .hint("swap them, or widen the range");
    }
    if args.opts.max_modes == Some(0) {
        return Err(anyhow::anyhow!("--max-modes must be at least 1"))
            .hint("leave it out for no limit");
    }
    if !(0.0..=1.0).contains(&args.opts.min_coherence) {
        bail!(
            "--min-coherence must lie between 0 and 1, got {}",
            args.opts.min_coherence
        );
    }
    Ok(())
}

fn read_baseline(path: &Path) -> anyhow::Result<Vec<BaselineMode>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the baseline '{}'", path.display()))?;
    let doc: Value = serde_json::from_str(&text)
        .with_context(|| format!("'{}' is not JSON", path.display()))
        .hint("--compare takes the output of `modalkit modes --json`")?;
    let modes = doc
        .get("modes")
        .cloned()
        .context(format!("'{}' has no \"modes\" list", path.display()))
        .hint("--compare takes the output of `modalkit modes --json`")?;
    serde_json::from_value(modes)
        .with_context(|| {
            format!(
                "the \"modes\" of '{}' are not a list of {{frequency_hz, shape}}",
                path.display()
            )
        })
        .hint("--compare takes the output of `modalkit modes --json`")
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    check_settings(args)?;
    let csv_count = args.files.iter().filter(|p| is_frf_csv(p)).count();
    let mut loaded = match csv_count {
        0 => load_recordings(args)?,
        n if n == args.files.len() => load_frf_csvs(args)?,
        _ => {
            return Err(anyhow::anyhow!(
                "some inputs are FRF CSVs from `modalkit frf --out` and some are recordings"
            ))
            .hint("give either recordings or FRF CSVs, not both");
        }
    };
    if args.opts.method == "lscf" {
        return super::modes_lscf::run(args, _ctx, loaded);
    }
    let config = PickConfig {
        fmin_hz: args.opts.fmin,
        fmax_hz: args.opts.fmax,
        max_modes: args.opts.max_modes,
        min_prominence_db: args.opts.min_prominence,
        noise_factor: args.opts.noise_factor,
        min_separation_hz: args.opts.min_separation,
        min_coherence: args.opts.min_coherence,
        indicator: if args.opts.indicator == "sum" {
            Indicator::Sum
        } else {
            Indicator::FirstSingularValue
        },
        mains_hz: args.opts.mains_hz.clone(),
        include_mains: args.opts.include_mains,
        exponential_tau_s: loaded.exponential_tau_s,
        ..PickConfig::default()
    };
    let mut result = modal::pick_modes(&loaded.frequency_hz, &loaded.outputs, &config)
        .context("peak picking failed")?;
    result.add_spectrum_mains(std::mem::take(&mut loaded.spectrum_mains));
    if let Some(band) = loaded.excited_band_hz {
        for m in result.modes.iter_mut().filter(|m| m.frequency_hz > band) {
            m.warnings.push(Warning::new(
                "mode-above-excited-band",
                format!(
                    "the mode at {:.4} Hz lies above the {band:.1} Hz the hits excited (force \
                     spectrum -10 dB): little force went in there, so treat it with caution",
                    m.frequency_hz
                ),
            ));
        }
    }
    let comparison = match &args.opts.compare {
        Some(path) => {
            let base = read_baseline(path)?;
            let freqs: Vec<f64> = result.modes.iter().map(|m| m.frequency_hz).collect();
            let shapes: Vec<_> = result.modes.iter().map(|m| m.shape.clone()).collect();
            Some(modal::compare_with_baseline(&freqs, &shapes, &base))
        }
        None => None,
    };
    let mut warnings = loaded.warnings.clone();
    warnings.extend(result.warnings.iter().cloned());
    for (i, m) in result.modes.iter().enumerate() {
        for w in &m.warnings {
            warnings.push(Warning::new(
                w.code.clone(),
                format!("mode {}: {}", i + 1, w.message),
            ));
        }
    }
    for line in &result.mains {
        if !line.reported_as_mode {
            warnings.push(Warning::new(
                "mains-line",
                format!(
                    "{:.3} Hz is mains hum ({} x {} Hz, seen in {}), not reported as a mode \
                     (--include-mains reports it)",
                    line.frequency_hz, line.harmonic, line.base_hz, line.source
                ),
            ));
        }
    }
    if let Some(cmp) = &comparison {
        for c in cmp.iter().filter(|c| c.flagged) {
            warnings.push(Warning::new(
                "frequency-shift",
                format!(
                    "mode {} at {:.4} Hz differs by {:+.1}% from the baseline's {:.4} Hz (more \
                     than {}%): in the textbook's Ponte Morandi case such a shift marked damage",
                    c.mode + 1,
                    c.frequency_hz,
                    c.frequency_change_percent.unwrap_or(f64::NAN),
                    c.baseline_frequency_hz.unwrap_or(f64::NAN),
                    modal::FREQUENCY_SHIFT_FLAG_PERCENT
                ),
            ));
        }
    }
    write_modes_uff(
        args,
        &result
            .modes
            .iter()
            .map(|m| modalkit::io::uff::write::OutputMode {
                frequency_hz: m.frequency_hz,
                zeta: m.zeta.unwrap_or(f64::NAN),
                shape: m
                    .shape
                    .iter()
                    .map(|c| (c.output.clone(), c.value))
                    .collect(),
                complex_shape: None,
            })
            .collect::<Vec<_>>(),
    )?;
    if let Some(plot) = &args.plot {
        let svg =
            modalkit::plot::modes::render_modes(&loaded.frequency_hz, &loaded.outputs, &result)
                .context("cannot draw the modes plot")?;
        write_atomic(plot, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        let inputs: Vec<Value> = args
            .files
            .iter()
            .map(|p| describe_input(p).and_then(|d| Ok(serde_json::to_value(d)?)))
            .collect::<anyhow::Result<_>>()?;
        let mut settings = serde_json::to_value(&config)?;
        if let Value::Object(s) = &mut settings {
            s.insert("source".into(), json!(loaded.kind));
            s.insert("frf".into(), loaded.frf_settings.clone());
            s.insert("input".into(), json!(args.input));
            s.insert("output".into(), json!(args.output));
            s.insert(
                "mains_max_harmonic".into(),
                json!(config.mains_max_harmonic),
            );
        }
        let doc = json_document(
            "modes",
            Value::Array(inputs),
            settings,
            &warnings,
            body(&result, comparison.as_deref(), &loaded),
        );
        print_json(&doc)?;
    } else {
        print_text(&table(&result, comparison.as_deref(), &loaded))?;
        print_warnings(&warnings);
    }
    Ok(Outcome::Done)
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn body(result: &ModalResult, comparison: Option<&[ModeComparison]>, loaded: &Loaded) -> Value {
    let modes: Vec<Value> = result
        .modes
        .iter()
        .map(|m| {
            json!({
                "frequency_hz": m.frequency_hz,
                "zeta": m.zeta,
                "method": m.method.name(),
                "magnitude": finite(m.magnitude),
                "coherence": m.coherence,
                "shape": m.shape,
                "peak_frequency_hz": m.peak_frequency_hz,
                "zeta_fit": m.zeta_fit,
                "zeta_half_power": m.zeta_half_power,
                "zeta_method": m.zeta_method.name(),
                "zeta_why": m.zeta_why,
                "fit_misfit": m.fit_misfit,
                "damping_method": m.damping_method,
                "half_power": m.half_power.as_ref().map(|h| json!({
                    "f1_hz": h.f1_hz,
                    "f2_hz": h.f2_hz,
                    "peak_frequency_hz": h.peak_frequency_hz,
                    "bandwidth_hz": h.bandwidth_hz,
                    "lines_in_band": h.lines_in_band,
                    "zeta_uncorrected": h.zeta,
                })),
                "reference_output": m.reference_output,
                "prominence_db": m.prominence_db,
                "noise_db": m.noise_db,
                "peak_to_noise": finite(m.peak_to_noise),
                "warnings": m.warnings,
            })
        })
        .collect();
    let mac: Vec<Vec<Value>> = result
        .mac
        .iter()
        .map(|row| row.iter().map(|&v| finite(v)).collect())
        .collect();
    json!({
        "modes": modes,
        "mac": mac,
        "mains": result.mains,
        "rejected": result.rejected,
        "candidates": result.candidates,
        "outputs": result.outputs,
        "df_hz": result.df_hz,
        "averages": loaded.averages,
        "estimator": loaded.estimator.name(),
        "comparison": comparison,
    })
}

fn table(result: &ModalResult, comparison: Option<&[ModeComparison]>, loaded: &Loaded) -> String {
    let mut o = String::new();
    outln!(
        o,
        "{} mode(s) from {} output(s), df = {:.5} Hz, {} average(s), {}",
        result.modes.len(),
        result.outputs.len(),
        result.df_hz,
        loaded.averages,
        loaded.estimator.name()
    );
    if !result.modes.is_empty() {
        outln!(
            o,
            "{:>4}  {:>12}  {:>9}  {:>9}  {:>9}  {:<10}  {:<18}  {:>9}  {:>10}",
            "mode",
            "f_n [Hz]",
            "zeta",
            "zeta_hp",
            "zeta_fit",
            "zeta from",
            "method",
            "coherence",
            "peak/noise"
        );
    }
    let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |x| format!("{x:.p$}"));
    for (i, m) in result.modes.iter().enumerate() {
        outln!(
            o,
            "{:>4}  {:>12.4}  {:>9}  {:>9}  {:>9}  {:<10}  {:<18}  {:>9}  {:>10.1}",
            i + 1,
            m.frequency_hz,
            opt(m.zeta, 5),
            opt(m.zeta_half_power, 5),
            opt(m.zeta_fit, 5),
            m.zeta_method.name(),
            m.method.name(),
            opt(m.coherence, 3),
            m.peak_to_noise
        );
    }
    let gated: Vec<_> = result
        .candidates
        .iter()
        .filter(|c| c.code == "quality-gates")
        .collect();
    if !gated.is_empty() {
        outln!(o, "\npeaks that are not modes (candidates):");
        for c in gated {
            outln!(o, "  {:>12.4} Hz  {}", c.frequency_hz, c.reason);
        }
    }
    if result.outputs.len() > 1 && !result.modes.is_empty() {
        outln!(
            o,
            "\nmode shapes (imaginary part of receptance at f_n, max = 1):"
        );
        out!(o, "{:>16}", "output");
        for i in 0..result.modes.len() {
            out!(o, "  {:>8}", format!("mode {}", i + 1));
        }
        outln!(o);
        for (j, name) in result.outputs.iter().enumerate() {
            out!(o, "{name:>16}");
            for m in &result.modes {
                out!(o, "  {:>8.4}", m.shape.get(j).map_or(f64::NAN, |c| c.value));
            }
            outln!(o);
        }
        outln!(o, "\nauto-MAC:");
        for row in &result.mac {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:6.3}")).collect();
            outln!(o, "  {}", cells.join(" "));
        }
    }
    if !result.mains.is_empty() {
        outln!(o, "\nmains lines:");
        for l in &result.mains {
            outln!(
                o,
                "  {:>10.3} Hz  {} x {} Hz  {:>8}  {}{}",
                l.frequency_hz,
                l.harmonic,
                l.base_hz,
                l.level_db.map_or("-".into(), |d| format!("{d:.1} dB")),
                l.source,
                if l.reported_as_mode {
                    "  (reported as a mode)"
                } else {
                    ""
                }
            );
        }
    }
    if let Some(cmp) = comparison {
        outln!(o, "\nagainst the baseline:");
        for c in cmp {
            outln!(
                o,
                "  mode {:>2}  {:>10.4} Hz  baseline {:>10}  shift {:>8}  MAC {:>6}  {}",
                c.mode + 1,
                c.frequency_hz,
                opt(c.baseline_frequency_hz, 4),
                c.frequency_change_percent
                    .map_or("-".into(), |p| format!("{p:+.2}%")),
                opt(c.mac, 3),
                if c.flagged { "FLAGGED (>10%)" } else { "" }
            );
        }
    }
    o
}
