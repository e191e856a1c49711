//! `modalkit damping`: damping from a free-decay record (log decrement with a 95 % interval,
//! Hilbert envelope, amplitude dependence, half-power on the record's spectrum).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use serde_json::{Value, json};

use modalkit::Warning;
use modalkit::damping::decay::{DecayAnalysis, Estimate};
use modalkit::damping::{
    DampingError, DecayConfig, analyse_all_modes, analyse_decay, damping_coefficient,
};
use modalkit::sampling::{CheckConfig, check_recording};

use super::common::{
    Ctx, HintExt, Outcome, ReadArgs, json_document, load, print_json, print_text, print_warnings,
    write_atomic,
};

/// Metadata keys (CSV `# key: value`) that declare an exponential window on the record.
/// `exponential.tau_s` is the key `modalkit frf` writes for its exponential window.
const EXP_WINDOW_KEYS: [&str; 3] = [
    "exponential_window_tau_s",
    "exp_window_tau_s",
    "exponential.tau_s",
];

/// Damping of a free decay: logarithmic decrement (least-squares fit of ln|peak| over all
/// usable peaks, with R^2 and a 95 % interval for zeta), the textbook's n-cycle form, the
/// Hilbert envelope as a second estimate, zeta over successive windows (amplitude
/// dependence) and the half-power width of the record's own spectrum.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV or WAV) of a free decay.
    pub file: PathBuf,
    /// Channel: name or 1-based number (default: the first channel).
    #[arg(long, value_name = "C")]
    pub channel: Option<String>,
    /// Band-pass LO:HI Hz (zero-phase Butterworth) around one mode before the analysis.
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// Analyse every mode seen in the spectrum, each in its own band.
    #[arg(long)]
    pub all_modes: bool,
    /// Fit window start, s (default: the largest peak).
    #[arg(long, value_name = "S")]
    pub start: Option<f64>,
    /// Fit window end, s (default: the last peak above the noise floor).
    #[arg(long, value_name = "S")]
    pub end: Option<f64>,
    /// Fit at most N cycles from the start.
    #[arg(long, value_name = "N")]
    pub cycles: Option<f64>,
    /// Mass m, kg (with --stiffness: report c = 2 zeta sqrt(k m)).
    #[arg(long, value_name = "KG")]
    pub mass: Option<f64>,
    /// Stiffness k, N/m (with --mass).
    #[arg(long, value_name = "N_PER_M")]
    pub stiffness: Option<f64>,
    /// Torsional: moment of inertia J, kg m^2 (with --torsional-stiffness: c_theta = 2 zeta J w_n).
    #[arg(long, value_name = "KG_M2")]
    pub inertia: Option<f64>,
    /// Torsional stiffness k_theta, N m/rad (with --inertia).
    #[arg(long, value_name = "NM_PER_RAD")]
    pub torsional_stiffness: Option<f64>,
    /// The record was multiplied by exp(-t/tau) (impact-test exponential window): remove the
    /// damping it added (zeta_w = 1/(tau w_n)); the JSON's `exponential_window` states the
    /// measured, added and corrected zeta. Default: the record's metadata key
    /// `exponential_window_tau_s` (CSV `# exponential_window_tau_s: 0.5`), if present.
    #[arg(long, value_name = "S", visible_alias = "exponential-tau")]
    pub exp_window_tau: Option<f64>,
    /// Butterworth order of the band-pass (applied forward and backward).
    #[arg(long, value_name = "N", default_value_t = modalkit::damping::decay::DEFAULT_BAND_ORDER)]
    pub band_order: usize,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write a plot (SVG): the record, the peaks used and the fitted envelope.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace an existing plot file.
    #[arg(long)]
    pub force: bool,
}

fn parse_band(text: &str) -> anyhow::Result<(f64, f64)> {
    let parsed = text
        .split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?)));
    match parsed {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo => Ok((lo, hi)),
        _ => Err(anyhow::anyhow!(
            "--band must be LO:HI in Hz with 0 < LO < HI, got '{text}'"
        ))
        .hint("e.g. --band 8:12 around a mode near 10 Hz"),
    }
}

/// Which physical parameters were given for c.
enum Physical {
    None,
    Linear { mass: f64, stiffness: f64 },
    Torsional { inertia: f64, stiffness: f64 },
}

fn physical(args: &Args) -> anyhow::Result<Physical> {
    let check = |name: &str, v: f64| -> anyhow::Result<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(anyhow::anyhow!(
                "--{name} must be a positive number, got {v}"
            ))
            .hint("e.g. --mass 3 --stiffness 43 (textbook Example 2.9)")
        }
    };
    match (
        args.mass,
        args.stiffness,
        args.inertia,
        args.torsional_stiffness,
    ) {
        (None, None, None, None) => Ok(Physical::None),
        (Some(m), Some(k), None, None) => Ok(Physical::Linear {
            mass: check("mass", m)?,
            stiffness: check("stiffness", k)?,
        }),
        (None, None, Some(j), Some(k)) => Ok(Physical::Torsional {
            inertia: check("inertia", j)?,
            stiffness: check("torsional-stiffness", k)?,
        }),
        _ => Err(anyhow::anyhow!(
            "give --mass with --stiffness (translational), or --inertia with \
             --torsional-stiffness (torsional)"
        ))
        .hint("c = 2 zeta sqrt(k m) needs both the mass and the stiffness"),
    }
}

fn with_damping_hint(err: DampingError) -> anyhow::Error {
    let hint = match &err {
        DampingError::NotOscillating { .. } => Some(
            "log decrement needs an underdamped record (zeta < 1) that rings for at least a few \
             cycles; check the channel, and that the record contains the decay",
        ),
        DampingError::TooFewPeaks { .. } => Some(
            "use a longer or less noisy record, set the window with --start/--end, or isolate \
             the mode with --band LO:HI",
        ),
        DampingError::NoModeInBand { .. } => {
            Some("widen --band, or leave it out to see the modes the record has")
        }
        DampingError::NotDecaying { .. } => Some(
            "give a free-decay record (after the excitation stopped); --start S skips the \
             forced part",
        ),
        DampingError::WindowDominates { .. } => {
            Some("check --exp-window-tau: the window must decay much more slowly than the mode")
        }
        _ => None,
    };
    let e = anyhow::Error::new(err);
    match hint {
        Some(h) => e.context(super::common::Hint(h.to_string())),
        None => e,
    }
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let band = args.band.as_deref().map(parse_band).transpose()?;
    let phys = physical(args)?;
    for (name, v) in [
        ("start", args.start),
        ("end", args.end),
        ("cycles", args.cycles),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(anyhow::anyhow!(
                "--{name} must be a non-negative number, got {v}"
            ))
            .hint("times are in seconds from the first sample");
        }
    }
    if args.cycles == Some(0.0) {
        return Err(anyhow::anyhow!("--cycles must be at least 1")).hint("e.g. --cycles 10");
    }
    let (rec, mut warnings, hashed) = load(&args.file, &args.read, args.json)?;
    let selector = args.channel.clone().unwrap_or_else(|| "1".into());
    let index = rec
        .channel_index(&selector)
        .hint("choose the decay channel by name or 1-based number, e.g. --channel acc1")?;
    let channel = &rec.channels[index];
    let fs = rec.sample_rate_hz;
    let (tau, tau_source) = match args.exp_window_tau {
        Some(t) => (Some(t), Some("--exp-window-tau".to_string())),
        None => match rec
            .metadata
            .iter()
            .find(|(k, _)| EXP_WINDOW_KEYS.contains(&k.trim().to_ascii_lowercase().as_str()))
        {
            Some((k, v)) => {
                let t = v
                    .trim()
                    .trim_end_matches('s')
                    .trim()
                    .parse::<f64>()
                    .with_context(|| {
                        format!(
                            "metadata '{k}: {v}' in '{}' is not a number of seconds",
                            args.file.display()
                        )
                    })
                    .hint("write it as `# exponential_window_tau_s: 0.5`")?;
                (Some(t), Some(format!("metadata '{k}'")))
            }
            None => (None, None),
        },
    };
    if let Some(t) = tau
        && !(t.is_finite() && t > 0.0)
    {
        return Err(anyhow::anyhow!(
            "the exponential window time constant tau must be a positive number of seconds, got {t}{}",
            tau_source
                .as_deref()
                .map_or(String::new(), |s| format!(" (from {s})"))
        ))
        .hint("w(t) = exp(-t/tau): e.g. --exp-window-tau 0.5");
    }
    let cfg = DecayConfig {
        band_hz: band,
        start_s: args.start,
        end_s: args.end,
        cycles: args.cycles,
        band_order: args.band_order,
        exponential_window_tau_s: tau,
        ..DecayConfig::default()
    };
    let context = || {
        format!(
            "cannot identify damping in channel '{}' of '{}'",
            channel.name,
            args.file.display()
        )
    };
    let (primary, others) = if args.all_modes {
        let (_, results) = analyse_all_modes(&channel.samples, fs, &cfg)
            .map_err(|e| with_damping_hint(e).context(context()))?;
        let mut ok: Vec<DecayAnalysis> = Vec::new();
        let mut failed: Vec<(f64, String)> = Vec::new();
        for (i, r) in results.into_iter().enumerate() {
            match r {
                Ok(a) => ok.push(a),
                Err(e) => failed.push((i as f64, e.to_string())),
            }
        }
        if ok.is_empty() {
            let why = failed.first().map(|f| f.1.clone()).unwrap_or_default();
            return Err(anyhow::anyhow!("no mode could be analysed: {why}"))
                .context(context())
                .hint("isolate one mode with --band LO:HI, or set the window with --start/--end");
        }
        for (_, why) in &failed {
            warnings.push(Warning::new("mode-not-analysed", why.clone()));
        }
        // The strongest analysed mode carries the top-level fields.
        let strongest = ok
            .iter()
            .enumerate()
            .max_by(|a, b| {
                let level = |x: &DecayAnalysis| {
                    x.modes_seen
                        .iter()
                        .find(|m| m.frequency_hz == x.analysed_mode_hz)
                        .map_or(f64::NEG_INFINITY, |m| m.level_db)
                };
                level(a.1).total_cmp(&level(b.1))
            })
            .map_or(0, |(i, _)| i);
        let primary = ok.remove(strongest);
        (primary, ok)
    } else {
        let a = analyse_decay(&channel.samples, fs, &cfg)
            .map_err(|e| with_damping_hint(e).context(context()))?;
        (a, Vec::new())
    };
    // The sampling checks, for time-domain work, up to the analysed frequency.
    let highest = std::iter::once(&primary)
        .chain(others.iter())
        .map(|a| a.natural_frequency_hz)
        .fold(0.0f64, f64::max);
    let check = check_recording(
        &rec,
        &CheckConfig {
            max_freq_hz: (highest > 0.0).then_some(highest),
            time_domain: true,
            channels: Some(vec![index]),
            ..CheckConfig::default()
        },
        &[],
    );
    let check_warnings = match check {
        Ok(r) => r.warnings(),
        Err(e) => vec![Warning::new("sampling-check-failed", e.to_string())],
    };
    let mut own: Vec<Warning> = primary.warnings.clone();
    own.retain(|w| !check_warnings.iter().any(|c| c.code == w.code));
    warnings.extend(check_warnings);
    warnings.extend(own);

    let coefficient = |a: &DecayAnalysis| -> anyhow::Result<Option<Value>> {
        Ok(match phys {
            Physical::None => None,
            Physical::Linear { mass, stiffness } => {
                let c = damping_coefficient(a.zeta, mass, stiffness)?;
                Some(
                    json!({ "value": c, "unit": "kg/s", "critical_damping": 2.0 * (mass * stiffness).sqrt(), "mass_kg": mass, "stiffness_n_per_m": stiffness }),
                )
            }
            Physical::Torsional { inertia, stiffness } => {
                let c = damping_coefficient(a.zeta, inertia, stiffness)?;
                Some(
                    json!({ "value": c, "unit": "N m s/rad", "critical_damping": 2.0 * (inertia * stiffness).sqrt(), "inertia_kg_m2": inertia, "torsional_stiffness_n_m_per_rad": stiffness }),
                )
            }
        })
    };
    let inputs = [args.file.clone()];
    if let Some(path) = &args.plot {
        let svg = plot_svg(&primary, &channel.label())?;
        write_atomic(path, args.force, &inputs, svg.as_bytes())?;
    }
    let c_primary = coefficient(&primary)?;
    if args.json {
        let mut body = analysis_json(&primary, c_primary.as_ref());
        if let Value::Object(m) = &mut body {
            m.insert("channel".into(), json!(channel.name));
            m.insert("unit".into(), json!(channel.unit));
            if args.all_modes {
                let mut all = vec![analysis_json(&primary, c_primary.as_ref())];
                for a in &others {
                    all.push(analysis_json(a, coefficient(a)?.as_ref()));
                }
                all.sort_by(|a, b| {
                    a["natural_frequency_hz"]
                        .as_f64()
                        .unwrap_or(0.0)
                        .total_cmp(&b["natural_frequency_hz"].as_f64().unwrap_or(0.0))
                });
                m.insert("modes".into(), Value::Array(all));
            }
        }
        let settings = json!({
            "format": rec.source.format,
            "fs": args.read.fs,
            "sample_rate_hz": fs,
            "channel": selector,
            "band_hz": band.map(|(l, h)| [l, h]),
            "band_order": args.band_order,
            "start_s": args.start,
            "end_s": args.end,
            "cycles": args.cycles,
            "all_modes": args.all_modes,
            "exp_window_tau_s": tau,
            "exp_window_tau_source": tau_source,
            "mass_kg": args.mass,
            "stiffness_n_per_m": args.stiffness,
            "inertia_kg_m2": args.inertia,
            "torsional_stiffness_n_m_per_rad": args.torsional_stiffness,
            "noise_floor_factor": modalkit::damping::decay::NOISE_FLOOR_FACTOR,
            "confidence": modalkit::damping::logdec::CONFIDENCE,
        });
        let input = hashed.finish()?;
        let doc = json_document("damping", json!([input]), settings, &warnings, body);
        print_json(&doc)?;
    } else {
        print_warnings(&warnings);
        let mut text = summary(&primary, c_primary.as_ref(), &channel.label());
        for a in &others {
            text.push('\n');
            text.push_str(&summary(a, coefficient(a)?.as_ref(), &channel.label()));
        }
        print_text(&text)?;
    }
    Ok(Outcome::Done)
}

fn analysis_json(a: &DecayAnalysis, coefficient: Option<&Value>) -> Value {
    let mut v = json!({
        "natural_frequency_hz": a.natural_frequency_hz,
        "damped_frequency_hz": a.damped_frequency_hz,
        "log_decrement": a.log_decrement,
        "zeta": a.zeta,
        "zeta_ci95": a.zeta_ci95,
        "fit_r2": a.fit.fit_r2,
        "method": a.method,
        "estimate": a.estimate,
        "time_fit": a.time_fit,
        "peaks_used": a.peaks_used,
        "window_s": a.window_s,
        "decay_rate_per_s": a.fit.decay_rate_per_s,
        "noise_rms": a.noise_rms,
        "log_decrement_n_peak": a.n_peak,
        "envelope": a.envelope,
        "half_power": a.half_power,
        "amplitude_dependence": a.amplitude_dependence,
        "band": a.band,
        "modes_seen": a.modes_seen,
        "analysed_mode_hz": a.analysed_mode_hz,
        "exponential_window": a.exponential_window,
        "fit": a.fit,
    });
    if let (Some(c), Value::Object(m)) = (coefficient, &mut v) {
        m.insert("damping_coefficient".into(), c["value"].clone());
        m.insert("damping_coefficient_detail".into(), c.clone());
    }
    v
}

fn summary(a: &DecayAnalysis, coefficient: Option<&Value>, label: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "damping of {label}, mode at {:.4} Hz",
        a.analysed_mode_hz
    );
    let rows: Vec<(&str, String)> = vec![
        (
            "natural frequency f_n",
            format!("{:.6} Hz", a.natural_frequency_hz),
        ),
        (
            "damped frequency f_d",
            format!("{:.6} Hz", a.damped_frequency_hz),
        ),
        ("log decrement delta", format!("{:.6}", a.log_decrement)),
        (
            "zeta",
            format!(
                "{:.6}  (95 % CI {:.6} .. {:.6})",
                a.zeta, a.zeta_ci95[0], a.zeta_ci95[1]
            ),
        ),
        (
            "estimate",
            match a.estimate {
                Estimate::TimeDomainFit => "time-domain least-squares fit of the samples".into(),
                Estimate::LogDecrementFit => "ln|peak| fit (log decrement)".to_string(),
            },
        ),
        (
            "ln|peak| fit",
            format!(
                "zeta {:.6}  (95 % CI {:.6} .. {:.6}), R^2 {:.6}",
                a.fit.zeta, a.fit.zeta_ci95[0], a.fit.zeta_ci95[1], a.fit.fit_r2
            ),
        ),
        (
            "peaks used",
            format!(
                "{}  ({:.4} .. {:.4} s)",
                a.peaks_used.len(),
                a.window_s[0],
                a.window_s[1]
            ),
        ),
    ];
    let mut rows = rows;
    if let Some(t) = &a.time_fit {
        rows.push((
            "time-domain fit",
            format!(
                "zeta {:.6}  (95 % CI {:.6} .. {:.6}), {} samples {:.4} .. {:.4} s, R^2 {:.6}",
                t.zeta, t.zeta_ci95[0], t.zeta_ci95[1], t.samples, t.start_s, t.end_s, t.fit_r2
            ),
        ));
    }
    if let Some(n) = &a.n_peak {
        rows.push((
            "n-cycle form",
            format!(
                "delta = (1/{}) ln({:.4e} / {:.4e}) = {:.6}, zeta {:.6}",
                n.n, n.x1, n.x_n_plus_1, n.log_decrement, n.zeta
            ),
        ));
    }
    if let Some(e) = &a.envelope {
        rows.push((
            "Hilbert envelope",
            format!("zeta {:.6}  (R^2 {:.4})", e.zeta, e.fit_r2),
        ));
    }
    if let Some(h) = &a.half_power {
        rows.push((
            "half-power (record PSD)",
            format!(
                "zeta {:.6}  (f1 {:.4}, f2 {:.4} Hz)",
                h.zeta, h.f1_hz, h.f2_hz
            ),
        ));
    }
    if let Some(b) = &a.band {
        rows.push((
            "band-pass",
            format!(
                "{:.4} .. {:.4} Hz (order {}, zero-phase)",
                b.low_hz, b.high_hz, b.order
            ),
        ));
    }
    if let Some(c) = coefficient {
        rows.push((
            "damping coefficient c",
            format!(
                "{:.6} {}",
                c["value"].as_f64().unwrap_or(f64::NAN),
                c["unit"].as_str().unwrap_or("")
            ),
        ));
    }
    if let Some(x) = &a.exponential_window {
        rows.push((
            "exponential window",
            format!(
                "tau {} s: zeta {:.6} measured - {:.6} added (1/(tau w_n)) = {:.6}",
                x.tau_s, x.zeta_measured, x.zeta_added, x.zeta
            ),
        ));
    }
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    for (k, v) in rows {
        let _ = writeln!(s, "  {k:<width$}  {v}");
    }
    if let Some(t) = &a.amplitude_dependence {
        let _ = writeln!(s, "  zeta by amplitude:");
        let _ = writeln!(
            s,
            "    {:>10} {:>10} {:>12} {:>10}  95 % CI",
            "start s", "end s", "amplitude", "zeta"
        );
        for w in &t.windows {
            let _ = writeln!(
                s,
                "    {:>10.4} {:>10.4} {:>12.4e} {:>10.6}  {:.6} .. {:.6}",
                w.start_s, w.end_s, w.amplitude, w.zeta, w.zeta_ci95[0], w.zeta_ci95[1]
            );
        }
        let _ = writeln!(s, "  {}", t.statement);
    }
    s
}

fn plot_svg(a: &DecayAnalysis, label: &str) -> anyhow::Result<String> {
    Ok(modalkit::plot::damping::render_decay(a, label, 900, 700)?)
}
