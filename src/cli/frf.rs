//! Frequency response functions from hammer (impact) and shaker (random) tests.
//! `modalkit frf`.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use serde_json::{Value, json};

use modalkit::frf::{self, Estimator, Excitation, FrfConfig, FrfError, FrfResult, ImpactWindow};
use modalkit::plot::{Axis, Panel, Series, render};
use modalkit::prep::WindowKind;
use modalkit::sampling::{CheckConfig, check_recording, combined_warnings};
use modalkit::{Recording, Warning};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, json_document, open_input_hashed, print_text, print_warnings,
    with_io_hint, write_atomic, write_stdout,
};
use super::spectral_args::{SpectralArgs, default_nperseg};

/// H1 (and H2) FRFs with coherence: G_fx = <conj(F) X> (scipy.signal.csd(f, x)),
/// H1 = G_fx / G_ff, H2 = G_xx / conj(G_fx), averaged over hammer hits or Welch segments.
///
/// Impact (the default): hits are found on the force channel (trigger at --trigger noise
/// sigmas above the baseline), one frame per hit; with several files each file is one hit.
/// Every hit is checked (double-hit, overload, weak-hit, outlier, response-not-decayed) and
/// logged with the reason it was accepted or rejected. Random (shaker): give --nperseg or
/// --excitation random; the record is averaged over Welch segments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording(s): one continuous record with several hits, several files of one hit each,
    /// or one shaker record.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// The force (input) channel: name or 1-based number.
    #[arg(long, value_name = "C")]
    pub input: String,
    /// The response (output) channels, comma-separated, or `all` (every channel but the input).
    #[arg(long, value_name = "C[,C...]")]
    pub output: String,
    /// Primary estimator (both are always computed): h1 is unbiased by output noise, h2 by
    /// input noise.
    #[arg(long, default_value = "h1", value_parser = ["h1", "h2"])]
    pub estimator: String,
    /// impact (hammer hits), random (shaker, Welch segments) or auto (random when --nperseg is
    /// given, impact otherwise).
    #[arg(long, default_value = "auto", value_parser = ["auto", "impact", "random"])]
    pub excitation: String,
    /// Window. Impact: none (default), force-exponential (force window on the hammer and an
    /// exponential window on every channel), or hann (warned about: it destroys the pulse).
    /// Random: a Welch window (hann by default, hamming, blackman, flattop, tukey:ALPHA, rect).
    #[arg(long, value_name = "NAME")]
    pub window: Option<String>,
    /// Exponential window value at the end of the frame (0 < R < 1) with
    /// --window force-exponential [default: 0.01]. It adds damping 1/(tau w_n): recorded in
    /// the output so damping can be corrected.
    #[arg(long, value_name = "R")]
    pub exponential: Option<f64>,
    /// Force window length after the pulse start, s [default: the pulse plus one pulse width].
    #[arg(long, value_name = "S")]
    pub force_window: Option<f64>,
    /// How hits are found: auto (trigger on the force channel; one hit per file when several
    /// files are given).
    #[arg(long, default_value = "auto", value_parser = ["auto"])]
    pub hits: String,
    /// Frame length per hit, s [default: three times the measured decay time of the
    /// responses, up to the spacing of the hits; the whole file for one hit per file].
    #[arg(long, value_name = "S")]
    pub frame: Option<f64>,
    /// Pre-trigger before each pulse, s [default: 1 % of the frame].
    #[arg(long, value_name = "S")]
    pub pretrigger: Option<f64>,
    /// Trigger level in noise standard deviations above the force baseline.
    #[arg(long, value_name = "SIGMAS", default_value_t = frf::segment::TRIGGER_NOISE_MULTIPLE)]
    pub trigger: f64,
    /// Declared range of the force sensor (+-value in its unit): a hit reaching it is an
    /// overload.
    #[arg(long, value_name = "X")]
    pub force_range: Option<f64>,
    /// Declared range of the response sensors (+-value in their unit).
    #[arg(long, value_name = "X")]
    pub response_range: Option<f64>,
    /// Natural frequencies of interest, Hz: warns when they lie above the hits' bandwidth.
    #[arg(long, value_name = "F1,F2,...", value_delimiter = ',')]
    pub modes_hz: Vec<f64>,
    /// Random: Welch segment length in samples (giving it selects random excitation)
    /// [default: the longest power of two with 16 averages].
    #[arg(long, value_name = "N")]
    pub nperseg: Option<usize>,
    /// Random: overlap between segments [default: nperseg/2].
    #[arg(long, value_name = "N")]
    pub noverlap: Option<usize>,
    /// Random: FFT length (>= nperseg) [default: nperseg].
    #[arg(long, value_name = "N")]
    pub nfft: Option<usize>,
    /// Random: per-segment detrend.
    #[arg(long, value_name = "KIND", default_value = "constant", value_parser = ["constant", "linear", "none"])]
    pub detrend: String,
    /// FRF form of the outputs: receptance (displacement/force), mobility (velocity/force) or
    /// accelerance (acceleration/force) [default: as measured, from each output's unit]. A
    /// different form is converted by (j w)^k and given in SI (m, m/s or m/s^2 per input unit);
    /// NaN at 0 Hz when dividing by j w.
    #[arg(long, value_name = "FORM", value_parser = ["receptance", "mobility", "accelerance"])]
    pub form: Option<String>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the FRFs as CSV (readable by `modalkit modes`).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a plot (SVG): |H| (log), phase, and coherence beneath.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// Exit with code 1 when a hit was rejected or a response had not decayed.
    #[arg(long)]
    pub strict: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let mut recs: Vec<Recording> = Vec::with_capacity(args.files.len());
    let mut reader_warnings: Vec<Vec<Warning>> = Vec::with_capacity(args.files.len());
    // For --json the sha256 of each input is taken in the same read as its samples.
    let mut hashed = Vec::new();
    for path in &args.files {
        let (src, h) = open_input_hashed(path, &args.read, args.json)?;
        hashed.push(h);
        let (rec, w) = modalkit::io::drain(src)
            .map_err(with_io_hint)
            .with_context(|| format!("cannot read '{}'", path.display()))?;
        recs.push(rec);
        reader_warnings.push(w);
    }
    let cfg = config(args, &recs)?;
    // The sampling checks and the FRFs only read the records: run them side by side.
    let (checks, result) = std::thread::scope(|s| {
        let checks = s.spawn(|| -> anyhow::Result<Vec<Warning>> {
            let mut out = Vec::new();
            for (rec, w) in recs.iter().zip(&reader_warnings) {
                out.extend(input_checks(rec, w, args)?);
            }
            Ok(out)
        });
        let result = match recs.as_slice() {
            [one] => frf::estimate(one, &cfg),
            many => frf::estimate_hits(many, &cfg),
        };
        let checks = checks
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (checks, result)
    });
    let mut warnings = checks?;
    let mut result = result.map_err(explain)?;
    // The records are not needed any more: free them before the outputs are formatted.
    drop(recs);
    if let Some(form) = args.form.as_deref().and_then(frf::form::parse_form) {
        result = result
            .to_form(form)
            .map_err(anyhow::Error::new)
            .hint("give the response channels' units with --units (e.g. m/s^2, g, mm/s, um)")?;
    }
    for w in &result.warnings {
        if !warnings.contains(w) {
            warnings.push(w.clone());
        }
    }
    if let Some(out) = &args.out {
        write_atomic(out, args.force, &args.files, result.to_csv().as_bytes())?;
    }
    if let Some(plot) = &args.plot {
        let svg = plot_svg(&result)?;
        write_atomic(plot, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        let inputs = hashed
            .into_iter()
            .map(|h| -> anyhow::Result<Value> { Ok(serde_json::to_value(h.finish()?)?) })
            .collect::<anyhow::Result<Vec<Value>>>()?;
        let input = match inputs.as_slice() {
            [one] => one.clone(),
            _ => Value::Array(inputs),
        };
        let head = json_document(
            "frf",
            input,
            settings_json(args, &cfg, &result),
            &warnings,
            Value::Object(serde_json::Map::new()),
        );
        print_json_streamed(&head, &result.json_fields())?;
    } else {
        print_text(&summary(&result))?;
        print_warnings(&warnings);
    }
    let quality_failed = result.hits.iter().any(|h| !h.accepted || h.reason != "ok");
    Ok(if args.strict && quality_failed {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}

/// Prints the envelope `head` with the FRF fields `body` as one JSON document. The arrays hold
/// millions of numbers, so they are streamed through a buffer (no `Value` tree, and not one
/// write to stdout per line of the pretty-printed document).
fn print_json_streamed(head: &Value, body: &impl serde::Serialize) -> anyhow::Result<()> {
    #[derive(serde::Serialize)]
    struct Document<'a, B> {
        #[serde(flatten)]
        head: &'a Value,
        #[serde(flatten)]
        body: &'a B,
    }
    write_stdout(|out| {
        serde_json::to_writer_pretty(&mut *out, &Document { head, body })
            .map_err(std::io::Error::from)?;
        writeln!(out)
    })
}

/// The sampling engineer's checks on the channels used, as warnings (prefixed by the file
/// when there are several).
fn input_checks(
    rec: &Recording,
    reader_warnings: &[Warning],
    args: &Args,
) -> anyhow::Result<Vec<Warning>> {
    let mut channels = vec![rec.channel_index(&args.input)?];
    if args.output.trim().eq_ignore_ascii_case("all") {
        channels = (0..rec.channels.len()).collect();
    } else {
        channels.extend(rec.select(&args.output)?);
    }
    // The checks look at each channel on its own (the record-level findings come from the
    // reader's warnings, kept once below), so groups of channels are checked side by side
    // and their findings put back in channel order: the same warnings as one call.
    let groups = frf::parallel::split(
        channels.len(),
        frf::parallel::thread_count(None, channels.len()),
    );
    let reports = frf::parallel::run(groups, |r| {
        let cfg = CheckConfig {
            channels: Some(channels.get(r).unwrap_or(&[]).to_vec()),
            ..CheckConfig::default()
        };
        check_recording(rec, &cfg, reader_warnings)
    });
    let mut out = reader_warnings.to_vec();
    for report in reports {
        let report =
            report.with_context(|| format!("sampling checks of {}", frf::source_name(rec)))?;
        for w in combined_warnings(&[], &report) {
            if !out.contains(&w) {
                out.push(w);
            }
        }
    }
    if args.files.len() > 1 {
        for w in &mut out {
            w.message = format!("{}: {}", frf::source_name(rec), w.message);
        }
    }
    Ok(out)
}

fn config(args: &Args, recs: &[Recording]) -> anyhow::Result<FrfConfig> {
    let mut cfg = FrfConfig::new(args.input.clone(), args.output.clone());
    cfg.estimator = Estimator::parse(&args.estimator).unwrap_or(Estimator::H1);
    let random = match args.excitation.as_str() {
        "random" => true,
        "impact" => false,
        _ => args.nperseg.is_some(),
    };
    cfg.excitation = Some(if random {
        Excitation::Random
    } else {
        Excitation::Impact
    });
    let window = args
        .window
        .clone()
        .unwrap_or_else(|| if random { "hann" } else { "none" }.to_string());
    if random {
        if window == "force-exponential" {
            return Err(anyhow::anyhow!(
                "--window force-exponential is for impact tests"
            ))
            .hint("shaker (random) records use a Welch window: --window hann");
        }
        let kind: WindowKind = if window == "none" {
            WindowKind::Rect
        } else {
            window
                .parse()
                .map_err(anyhow::Error::msg)
                .context("--window")?
        };
        let spectral = SpectralArgs {
            nperseg: args.nperseg,
            noverlap: args.noverlap,
            nfft: args.nfft,
            window: kind,
            symmetric: false,
            detrend: args
                .detrend
                .parse()
                .map_err(anyhow::Error::msg)
                .context("--detrend")?,
            scaling: modalkit::spectral::Scaling::Density,
            average: modalkit::spectral::Average::Mean,
        };
        let samples = recs.first().map_or(0, |r| r.len() as u64);
        cfg.welch = Some(spectral.config_with(Some(default_nperseg(samples)))?);
    } else {
        cfg.window = match window.as_str() {
            "none" | "rect" => ImpactWindow::None,
            "hann" => ImpactWindow::Hann,
            "force-exponential" => ImpactWindow::ForceExponential,
            other => {
                return Err(anyhow::anyhow!(
                    "--window {other} is not an impact-test window"
                ))
                .hint("impact frames take none, force-exponential or hann; for a shaker record pass --nperseg N");
            }
        };
        if args.nperseg.is_some() || args.noverlap.is_some() || args.nfft.is_some() {
            return Err(anyhow::anyhow!(
                "--nperseg/--noverlap/--nfft are Welch settings for random excitation"
            ))
            .hint("drop them for a hammer test, or pass --excitation random");
        }
    }
    if args.exponential.is_some() && cfg.window != ImpactWindow::ForceExponential {
        return Err(anyhow::anyhow!(
            "--exponential needs --window force-exponential"
        ))
        .hint("add --window force-exponential");
    }
    cfg.exponential_end = args.exponential;
    cfg.force_window_s = args.force_window;
    cfg.frame_s = args.frame;
    cfg.pretrigger_s = args.pretrigger;
    if !(args.trigger.is_finite() && args.trigger > 0.0) {
        return Err(anyhow::anyhow!(
            "--trigger must be a positive number of noise sigmas, got {}",
            args.trigger
        ))
        .hint("the default 10 suits most hammer tests");
    }
    cfg.trigger_level_sigmas = args.trigger;
    cfg.force_range = args.force_range;
    cfg.response_range = args.response_range;
    cfg.modes_hz = args.modes_hz.clone();
    Ok(cfg)
}

/// Adds the hint a user needs to the library's errors.
fn explain(e: FrfError) -> anyhow::Error {
    let hint = match &e {
        FrfError::NoImpact { .. } => Some(
            "check that --input names the hammer channel; lower --trigger for very light \
             hits; for a shaker (random excitation) record pass --excitation random"
                .to_string(),
        ),
        FrfError::NoUsableHit { hits, .. } => {
            let mut log = String::from("the hit log:");
            for (i, h) in hits.iter().enumerate() {
                let _ = write!(
                    log,
                    "\n  hit {} ({} at {:.4} s): {} {}",
                    i + 1,
                    h.source,
                    h.start_s,
                    h.reason,
                    h.detail
                );
            }
            log.push_str("\nrepeat the hits, or relax the check (--force-range, --frame)");
            Some(log)
        }
        FrfError::Channel(_) => {
            Some("channel names are case-insensitive; numbers count from 1".into())
        }
        _ => None,
    };
    let err = anyhow::Error::new(e);
    match hint {
        Some(h) => Err::<(), _>(err).hint(h).unwrap_err(),
        None => err,
    }
}

fn settings_json(args: &Args, cfg: &FrfConfig, r: &FrfResult) -> Value {
    let s = &r.settings;
    json!({
        "input": args.input,
        "output": args.output,
        "estimator": s.estimator.name(),
        "excitation": s.excitation.name(),
        "window": s.window,
        "hits": args.hits,
        "frame_len": s.frame_len,
        "frame_s": s.frame_len as f64 / r.sample_rate_hz,
        "nfft": s.nfft,
        "noverlap": s.noverlap,
        "nperseg": if s.excitation == Excitation::Random { json!(s.frame_len) } else { Value::Null },
        "detrend": s.detrend,
        "pretrigger": s.pretrigger,
        "pretrigger_s": s.pretrigger as f64 / r.sample_rate_hz,
        "trigger_level_sigmas": s.trigger_level_sigmas,
        "force_window_s": s.force_window_s,
        "exponential_end_value": s.exponential.map(|e| e.end_value),
        "exponential_tau_s": s.exponential.map(|e| e.tau_s),
        "force_range": cfg.force_range,
        "response_range": cfg.response_range,
        "modes_hz": cfg.modes_hz,
        "sample_rate_hz": r.sample_rate_hz,
        "df_hz": r.df_hz(),
        "form": args.form.as_deref().unwrap_or("measured"),
    })
}

/// The human-readable summary: what was measured, the hit log, and each output's peak.
fn summary(r: &FrfResult) -> String {
    let s = &r.settings;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "FRF {} ({}), input {} [{}], {} averages, {} lines of {:.4} Hz, window {}",
        s.estimator.name().to_uppercase(),
        s.excitation.name(),
        r.input_name,
        r.input_unit,
        r.averages,
        r.frequency_hz.len(),
        r.df_hz(),
        s.window
    );
    if let Some(e) = s.exponential {
        let _ = writeln!(
            out,
            "exponential window: tau = {:.6} s (end value {}); zeta_true = zeta_measured - 1/(tau w_n)",
            e.tau_s, e.end_value
        );
    }
    if !r.hits.is_empty() {
        let _ = writeln!(
            out,
            "\n{:>4}  {:>10}  {:>12}  {:>12}  {:>12}  {:<8}  reason",
            "hit", "start [s]", "peak force", "width [ms]", "band [Hz]", "accepted"
        );
        for (i, h) in r.hits.iter().enumerate() {
            let _ = writeln!(
                out,
                "{:>4}  {:>10.4}  {:>12.4}  {:>12.3}  {:>12.1}  {:<8}  {}{}",
                i + 1,
                h.start_s,
                h.peak_force,
                1e3 * h.pulse_width_s,
                h.bandwidth_hz,
                if h.accepted { "yes" } else { "no" },
                h.reason,
                if h.detail.is_empty() {
                    String::new()
                } else {
                    format!(": {}", h.detail)
                }
            );
        }
    }
    let _ = writeln!(
        out,
        "\n{:<16}  {:<12}  {:<14}  {:>14}  {:>12}  {:>10}",
        "output", "form", "unit", "peak [Hz]", "|H| at peak", "coherence"
    );
    // Peaks only within the band every accepted hit excited (above it |H| is mostly noise).
    let band = r.excited_band_hz();
    for o in &r.outputs {
        let h = o.h(s.estimator);
        let peak = (1..h.len())
            .filter(|&i| h[i].norm().is_finite() && r.frequency_hz[i] <= band)
            .max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm()));
        let (fp, hp, cp) = peak.map_or((f64::NAN, f64::NAN, f64::NAN), |i| {
            (
                r.frequency_hz[i],
                h[i].norm(),
                o.coherence.get(i).copied().unwrap_or(f64::NAN),
            )
        });
        let coh = if r.coherence_informative() {
            format!("{cp:.4}")
        } else {
            "n/a (1 avg)".into()
        };
        let _ = writeln!(
            out,
            "{:<16}  {:<12}  {:<14}  {:>14.4}  {:>12.5e}  {:>10}",
            o.name,
            frf::form::form_name(o.form),
            o.frf_unit,
            fp,
            hp,
            coh
        );
    }
    out
}

/// |H| (log), phase (deg) and coherence, stacked.
fn plot_svg(r: &FrfResult) -> anyhow::Result<String> {
    let est = r.settings.estimator;
    let name = est.name().to_uppercase();
    let unit = r
        .outputs
        .first()
        .map_or(String::new(), |o| o.frf_unit.clone());
    let f = &r.frequency_hz;
    // Skip DC (log axis, and often undefined) and lines without a finite value.
    let series = |values: &dyn Fn(usize) -> f64| -> (Vec<f64>, Vec<f64>) {
        (1..f.len())
            .filter_map(|i| {
                let v = values(i);
                v.is_finite().then_some((f[i], v))
            })
            .unzip()
    };
    let mut mag = Panel::new(
        format!("{name} magnitude"),
        Axis::linear("frequency [Hz]"),
        Axis::log(format!("|{name}| [{unit}]")),
    );
    let mut phase = Panel::new(
        format!("{name} phase"),
        Axis::linear("frequency [Hz]"),
        Axis::linear("phase [deg]").with_range(-180.0, 180.0),
    );
    let coherence_title = if r.coherence_informative() {
        "coherence".to_string()
    } else {
        "coherence (1 average: identically 1, no information)".to_string()
    };
    let mut coh = Panel::new(
        coherence_title,
        Axis::linear("frequency [Hz]"),
        Axis::linear("coherence [1]").with_range(0.0, 1.05),
    );
    for o in &r.outputs {
        let h = o.h(est);
        let (x, y) = series(&|i| h[i].norm().max(f64::MIN_POSITIVE));
        mag = mag.with(Series::line(o.name.clone(), x, y));
        let (x, y) = series(&|i| h[i].arg().to_degrees());
        phase = phase.with(Series::line(o.name.clone(), x, y));
        let (x, y) = series(&|i| o.coherence.get(i).copied().unwrap_or(f64::NAN));
        coh = coh.with(Series::line(o.name.clone(), x, y));
    }
    Ok(render(&[mag, phase, coh], 900, 900)?)
}
