//! `modalkit synth`: write a synthesized recording (CSV or WAV) with known true parameters.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use serde_json::{Value, json};

use modalkit::Recording;
use modalkit::io::{WavEncoding, write_csv, write_wav_to};
use modalkit::model::chain::spring_mass_chain;
use modalkit::model::synth::{
    self, Acquisition, DoubleHit, HammerTest, RandomTest, ResponseKind, SignalSpec, Sweep,
    Synthesized, Tone,
};
use modalkit::model::{Mdof, Sdof};

use super::common::{
    Ctx, HintExt, Outcome, check_output, json_document, print_json, print_text, write_atomic,
};

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// A tone or a sum of tones a sin(2 pi f t + phase).
    #[command(after_long_help = "Examples:\n  \
        modalkit synth tone --freq 3 --fs 5 --duration 2 -o aliased.csv\n  \
        modalkit synth tone --freq 50,120 --amplitude 1,0.3 --fs 1000 --duration 4 --noise 0.05 -o tones.wav")]
    Tone(ToneArgs),
    /// A linear or logarithmic sweep a cos(phase(t)) from --f0 to --f1 over the record.
    #[command(after_long_help = "Example:\n  \
        modalkit synth chirp --f0 0 --f1 10 --fs 100 --duration 20 -o chirp.csv")]
    Chirp(ChirpArgs),
    /// White Gaussian noise, or band-limited noise with --band LO:HI.
    #[command(after_long_help = "Examples:\n  \
        modalkit synth noise --rms 1 --fs 1000 --duration 10 -o white.csv\n  \
        modalkit synth noise --rms 1 --band 20:200 --fs 1000 --duration 10 --seed 4 -o band.wav")]
    Noise(NoiseArgs),
    /// SDOF free decay from x0, v0 (closed form): for log decrement and envelope damping.
    #[command(after_long_help = "Example:\n  \
        modalkit synth decay --freq 12 --zeta 0.01 --x0 0.001 --fs 1000 --duration 5 -o decay.csv")]
    Decay(DecayArgs),
    /// Hammer test: half-sine force pulses on one DOF, responses at others, several hits in one
    /// continuous record, optional double hit, overload and sensor noise.
    #[command(
        after_long_help = "The structure is a spring-mass chain (--masses, --springs; n-1 \
        springs free-free, n fixed-free, n+1 fixed-fixed) or an SDOF (--freq, --mass). DOFs count \
        from 1.\n\nExamples:\n  \
        modalkit synth hammer --masses 1,1,1 --springs 1e4,1e4,1e4 --zeta 0.02 --hit 1 --response 1,2,3 -o hammer.csv\n  \
        modalkit synth hammer --freq 20 --zeta 0.01 --hits 5 --double-hit 3:0.004:0.5 --force-range 150 -o bad.csv --json"
    )]
    Hammer(HammerArgs),
    /// Random (shaker) test: band-limited Gaussian force on one DOF and the exact response.
    #[command(after_long_help = "Example:\n  \
        modalkit synth random --masses 1,1 --springs 2e4,2e4 --zeta 0.05 --band 2:200 --fs 512 --duration 60 -o random.csv")]
    Random(RandomArgs),
}

/// Output and acquisition flags every kind takes.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// Output file: .csv (time column + one column per channel) or .wav.
    #[arg(short = 'o', long = "out", value_name = "FILE.csv|FILE.wav")]
    pub out: PathBuf,
    /// Sample rate in Hz.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    pub fs: f64,
    /// Random seed (the same seed gives the same file).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Quantize every channel to N bits over its range (or its largest magnitude).
    #[arg(long, value_name = "N")]
    pub bits: Option<u32>,
    /// WAV encoding: int16, int24, int32 or float32. Each channel is scaled to full scale 1.0
    /// (its largest magnitude); the scale factors are printed (read back with --scale).
    #[arg(long, default_value = "int24")]
    pub encoding: String,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Print one JSON document (what was written and the true parameters) on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct ToneArgs {
    /// Frequencies in Hz, comma-separated.
    #[arg(long, value_name = "HZ,...", value_delimiter = ',', required = true)]
    pub freq: Vec<f64>,
    /// Amplitudes, one per tone (the last repeats). Default 1.
    #[arg(
        long,
        value_name = "A,...",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub amplitude: Vec<f64>,
    /// Phases in degrees, one per tone (the last repeats). Default 0.
    #[arg(
        long,
        value_name = "DEG,...",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub phase: Vec<f64>,
    /// Record length in seconds.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 1.0
    )]
    pub duration: f64,
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Channel name, unit and noise of a plain signal.
#[derive(Debug, Clone, clap::Args)]
pub struct SignalArgs {
    /// Channel name.
    #[arg(long, default_value = "signal")]
    pub name: String,
    /// Channel unit (e.g. V, g, m/s^2).
    #[arg(long, default_value = "")]
    pub unit: String,
    /// RMS of white Gaussian noise added (in the channel's unit).
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "RMS",
        default_value_t = 0.0
    )]
    pub noise: f64,
}

#[derive(Debug, clap::Args)]
pub struct ChirpArgs {
    /// Start frequency, Hz.
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
    pub f0: f64,
    /// End frequency, Hz.
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
    pub f1: f64,
    /// Amplitude.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Sweep law.
    #[arg(long, value_parser = ["linear", "log"], default_value = "linear")]
    pub sweep: String,
    /// Record length in seconds.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 10.0
    )]
    pub duration: f64,
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct NoiseArgs {
    /// RMS of the noise.
    #[arg(allow_negative_numbers = true, long, default_value_t = 1.0)]
    pub rms: f64,
    /// Band-limit to LO:HI Hz (flat PSD inside, nothing outside). Default: white.
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// Record length in seconds.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 10.0
    )]
    pub duration: f64,
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct DecayArgs {
    /// Natural frequency f_n in Hz.
    #[arg(allow_negative_numbers = true, long, value_name = "HZ")]
    pub freq: f64,
    /// Damping ratio zeta.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.02)]
    pub zeta: f64,
    /// Mass in kg (sets k = m (2 pi f_n)^2 and c).
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "KG",
        default_value_t = 1.0
    )]
    pub mass: f64,
    /// Initial displacement, m.
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    pub x0: f64,
    /// Initial velocity, m/s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub v0: f64,
    /// What the sensor measures: displacement, velocity or acceleration.
    #[arg(long, default_value = "displacement")]
    pub kind: String,
    /// RMS of white noise added, in the response unit.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "RMS",
        default_value_t = 0.0
    )]
    pub noise: f64,
    /// Record length in seconds.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 5.0
    )]
    pub duration: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The structure for hammer and random tests.
#[derive(Debug, Clone, clap::Args)]
pub struct StructureArgs {
    /// Chain masses in kg, comma-separated.
    #[arg(
        long,
        value_name = "M1,M2,...",
        value_delimiter = ',',
        requires = "springs"
    )]
    pub masses: Option<Vec<f64>>,
    /// Chain springs in N/m: n-1 (free-free), n (fixed-free) or n+1 (fixed-fixed) for n masses.
    #[arg(long, value_name = "K1,K2,...", value_delimiter = ',')]
    pub springs: Option<Vec<f64>>,
    /// SDOF natural frequency in Hz instead of a chain.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "HZ",
        conflicts_with = "masses"
    )]
    pub freq: Option<f64>,
    /// SDOF mass in kg (with --freq).
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "KG",
        default_value_t = 1.0
    )]
    pub mass: f64,
    /// Modal damping ratios, one per mode (the last repeats).
    #[arg(
        long,
        value_name = "Z1,...",
        value_delimiter = ',',
        default_value = "0.02"
    )]
    pub zeta: Vec<f64>,
    /// DOF that is excited (1-based).
    #[arg(long, value_name = "DOF", default_value_t = 1)]
    pub hit: usize,
    /// Response DOFs (1-based, comma-separated). Default: all.
    #[arg(long, value_name = "DOF,...", value_delimiter = ',')]
    pub response: Option<Vec<usize>>,
    /// What the response sensors measure: displacement, velocity or acceleration.
    #[arg(long, default_value = "acceleration")]
    pub kind: String,
    /// RMS noise on the force channel, N.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "N",
        default_value_t = 0.0
    )]
    pub force_noise: f64,
    /// RMS noise on the response channels, in their unit.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "RMS",
        default_value_t = 0.0
    )]
    pub response_noise: f64,
    /// Force sensor range, N: the recorded force clips beyond it (overload).
    #[arg(allow_negative_numbers = true, long, value_name = "N")]
    pub force_range: Option<f64>,
    /// Response sensor range, in the response unit.
    #[arg(allow_negative_numbers = true, long, value_name = "R")]
    pub response_range: Option<f64>,
}

#[derive(Debug, clap::Args)]
pub struct HammerArgs {
    #[command(flatten)]
    pub structure: StructureArgs,
    /// Number of hits in the record.
    #[arg(long, default_value_t = 5)]
    pub hits: usize,
    /// Nominal peak force, N.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "N",
        default_value_t = 100.0
    )]
    pub peak_force: f64,
    /// Random variation of each hit's peak, +- fraction.
    #[arg(allow_negative_numbers = true, long, default_value_t = 0.2)]
    pub variation: f64,
    /// Half-sine pulse duration, s (hard tip: short pulse, wide band).
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 0.002
    )]
    pub pulse: f64,
    /// Time between hits, s. Default: until the slowest mode has decayed 60 dB.
    #[arg(allow_negative_numbers = true, long, value_name = "S")]
    pub spacing: Option<f64>,
    /// A double hit HIT:DELAY_S:RATIO on hit number HIT (1-based), e.g. 3:0.004:0.5.
    #[arg(long, value_name = "HIT:DELAY:RATIO")]
    pub double_hit: Option<String>,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct RandomArgs {
    #[command(flatten)]
    pub structure: StructureArgs,
    /// RMS of the force, N.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "N",
        default_value_t = 10.0
    )]
    pub force_rms: f64,
    /// Excitation band LO:HI in Hz. Default: up to 0.4 fs.
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// Record length in seconds.
    #[arg(
        allow_negative_numbers = true,
        long,
        value_name = "S",
        default_value_t = 60.0
    )]
    pub duration: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// Default top of a random test's band as a fraction of fs: below Nyquist with room for an
/// anti-alias filter's transition band, as analysers do (0.4 fs ~ 2.56 samples per Hz).
const DEFAULT_BAND_FRACTION: f64 = 0.4;

pub fn run(command: &Command, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let out = match command {
        Command::Tone(a) => &a.output,
        Command::Chirp(a) => &a.output,
        Command::Noise(a) => &a.output,
        Command::Decay(a) => &a.output,
        Command::Hammer(a) => &a.output,
        Command::Random(a) => &a.output,
    };
    // Refuse a bad output name before spending time on synthesis.
    output_format(&out.out)?;
    check_output(&out.out, out.force, &[])?;
    let (kind, out, synth, settings) = match command {
        Command::Tone(a) => (
            "tone",
            &a.output,
            tone(a)?,
            json!({
                "freq_hz": a.freq, "amplitude": a.amplitude, "phase_deg": a.phase, "duration_s": a.duration,
                "name": a.signal.name, "unit": a.signal.unit, "noise_rms": a.signal.noise,
            }),
        ),
        Command::Chirp(a) => (
            "chirp",
            &a.output,
            chirp(a)?,
            json!({
                "f0_hz": a.f0, "f1_hz": a.f1, "amplitude": a.amplitude, "sweep": a.sweep,
                "duration_s": a.duration, "name": a.signal.name, "unit": a.signal.unit, "noise_rms": a.signal.noise,
            }),
        ),
        Command::Noise(a) => (
            "noise",
            &a.output,
            noise(a)?,
            json!({
                "rms": a.rms, "band_hz": a.band, "duration_s": a.duration,
                "name": a.signal.name, "unit": a.signal.unit, "noise_rms": a.signal.noise,
            }),
        ),
        Command::Decay(a) => (
            "decay",
            &a.output,
            decay(a)?,
            json!({
                "freq_hz": a.freq, "zeta": a.zeta, "mass_kg": a.mass, "x0_m": a.x0, "v0_m_s": a.v0,
                "kind": a.kind, "noise_rms": a.noise, "duration_s": a.duration,
            }),
        ),
        Command::Hammer(a) => (
            "hammer",
            &a.output,
            hammer(a)?,
            json!({
                "structure": structure_settings(&a.structure), "hits": a.hits, "peak_force_n": a.peak_force,
                "variation": a.variation, "pulse_s": a.pulse, "spacing_s": a.spacing, "double_hit": a.double_hit,
            }),
        ),
        Command::Random(a) => (
            "random",
            &a.output,
            random(a)?,
            json!({
                "structure": structure_settings(&a.structure), "force_rms_n": a.force_rms,
                "band_hz": a.band, "duration_s": a.duration,
            }),
        ),
    };
    let written = write(&synth.recording, out)?;
    let rec = &synth.recording;
    if out.json {
        let mut settings = settings;
        if let Value::Object(m) = &mut settings {
            m.insert("fs_hz".into(), json!(out.fs));
            m.insert("seed".into(), json!(out.seed));
            m.insert("bits".into(), json!(out.bits));
        }
        let body = json!({
            "kind": kind,
            "output": written,
            "sample_rate_hz": rec.sample_rate_hz,
            "samples": rec.len(),
            "duration_s": rec.duration_s(),
            "channels": rec.channels.iter().map(|c| json!({"name": c.name, "unit": c.unit})).collect::<Vec<_>>(),
            "description": rec.source.description,
            "truth": synth.truth,
        });
        print_json(&json_document(
            &format!("synth {kind}"),
            json!([]),
            settings,
            &[],
            body,
        ))?;
    } else {
        let mut text = format!(
            "wrote {} ({} channels, {} samples at {} Hz, {:.3} s): {}\n",
            out.out.display(),
            rec.channels.len(),
            rec.len(),
            rec.sample_rate_hz,
            rec.duration_s(),
            rec.source.description
        );
        if let Some(scales) = written.get("wav_scale").and_then(|v| v.as_array()) {
            let list: Vec<String> = scales.iter().map(|v| v.to_string()).collect();
            text.push_str(&format!(
                "WAV channels scaled to full scale; read back with --scale {}\n",
                list.join(",")
            ));
        }
        for (i, m) in synth.truth.modes.iter().enumerate() {
            let zeta = m.zeta.map_or("rigid".to_string(), |z| format!("{z:.5}"));
            text.push_str(&format!(
                "mode {}: f_n {:.6} Hz, zeta {zeta}\n",
                i + 1,
                m.natural_frequency_hz
            ));
        }
        print_text(&text)?;
    }
    Ok(Outcome::Done)
}

fn acquisition(out: &OutputArgs, noise: f64, range: Option<f64>) -> Acquisition {
    Acquisition {
        noise_rms: noise,
        range,
        quantization_bits: out.bits,
    }
}

fn spec(out: &OutputArgs, duration: f64, s: &SignalArgs) -> SignalSpec {
    SignalSpec {
        fs: out.fs,
        duration_s: duration,
        name: s.name.clone(),
        unit: s.unit.clone(),
        acquisition: acquisition(out, s.noise, None),
        seed: out.seed,
    }
}

const SIGNAL_HINT: &str = "check --fs (Hz, > 0), --duration (s, > 0) and the signal's parameters";

fn tone(a: &ToneArgs) -> anyhow::Result<Synthesized> {
    let pick =
        |v: &[f64], i: usize, default: f64| v.get(i).or(v.last()).copied().unwrap_or(default);
    let tones: Vec<Tone> = a
        .freq
        .iter()
        .enumerate()
        .map(|(i, &f)| Tone {
            frequency_hz: f,
            amplitude: pick(&a.amplitude, i, 1.0),
            phase_rad: pick(&a.phase, i, 0.0) * PI / 180.0,
        })
        .collect();
    synth::tones(&spec(&a.output, a.duration, &a.signal), &tones).hint(SIGNAL_HINT)
}

fn chirp(a: &ChirpArgs) -> anyhow::Result<Synthesized> {
    let sweep = if a.sweep == "log" {
        Sweep::Logarithmic
    } else {
        Sweep::Linear
    };
    synth::chirp(
        &spec(&a.output, a.duration, &a.signal),
        a.f0,
        a.f1,
        a.amplitude,
        sweep,
    )
    .hint(SIGNAL_HINT)
}

/// `--band LO:HI` in Hz.
fn parse_band(text: &str) -> anyhow::Result<[f64; 2]> {
    let (lo, hi) = super::common::parse_range(text).map_err(anyhow::Error::msg)?;
    Ok([lo, hi])
}

fn noise(a: &NoiseArgs) -> anyhow::Result<Synthesized> {
    let s = spec(&a.output, a.duration, &a.signal);
    match &a.band {
        Some(b) => {
            let [lo, hi] = parse_band(b)?;
            synth::band_noise(&s, lo, hi, a.rms).hint("the band must lie inside 0..fs/2")
        }
        None => synth::white_noise(&s, a.rms).hint(SIGNAL_HINT),
    }
}

fn kind(text: &str) -> anyhow::Result<ResponseKind> {
    ResponseKind::parse(text)
        .ok_or_else(|| anyhow!("unknown response kind '{text}'"))
        .hint("use displacement, velocity or acceleration")
}

fn decay(a: &DecayArgs) -> anyhow::Result<Synthesized> {
    let s = Sdof::from_natural_frequency(a.freq, a.zeta, a.mass)
        .hint("--freq (Hz) and --mass (kg) must be > 0, --zeta >= 0")?;
    synth::sdof_decay(
        &s,
        a.x0,
        a.v0,
        kind(&a.kind)?,
        a.output.fs,
        a.duration,
        &acquisition(&a.output, a.noise, None),
        a.output.seed,
    )
    .hint(SIGNAL_HINT)
}

fn structure(s: &StructureArgs) -> anyhow::Result<Mdof> {
    let sys = match (&s.masses, &s.springs, s.freq) {
        (Some(m), Some(k), None) => spring_mass_chain(m, k, None).hint(
            "for n masses give n-1 springs (free-free), n (fixed-free) or n+1 (fixed-fixed), all > 0",
        )?,
        (None, None, Some(f)) => Mdof::from_sdof(
            &Sdof::from_natural_frequency(f, 0.0, s.mass)
                .hint("--freq (Hz) and --mass (kg) must be > 0")?,
        ),
        _ => bail!("no structure given: pass --masses and --springs (a chain) or --freq (an SDOF)"),
    };
    sys.with_modal_damping(&s.zeta)
        .hint("--zeta takes damping ratios >= 0, e.g. 0.02 or 0.01,0.02")
}

/// 1-based DOF numbers to 0-based indices, with a clear error for 0.
fn dofs(list: &[usize], count: usize, flag: &str) -> anyhow::Result<Vec<usize>> {
    list.iter()
        .map(|&d| {
            if d == 0 || d > count {
                Err(anyhow!("{flag} {d}: the model has DOFs 1..={count}"))
                    .hint("DOFs count from 1 along the chain")
            } else {
                Ok(d - 1)
            }
        })
        .collect()
}

fn structure_settings(s: &StructureArgs) -> Value {
    json!({
        "masses_kg": s.masses, "springs_n_per_m": s.springs, "freq_hz": s.freq, "mass_kg": s.mass,
        "zeta": s.zeta, "hit_dof": s.hit, "response_dofs": s.response, "kind": s.kind,
        "force_noise_n": s.force_noise, "response_noise": s.response_noise,
        "force_range_n": s.force_range, "response_range": s.response_range,
    })
}

/// System, excitation DOF, response DOFs, kind, force and response acquisition.
type Setup = (
    Mdof,
    usize,
    Vec<usize>,
    ResponseKind,
    Acquisition,
    Acquisition,
);

fn setup(s: &StructureArgs, out: &OutputArgs) -> anyhow::Result<Setup> {
    let sys = structure(s)?;
    let n = sys.dofs();
    let hit = dofs(&[s.hit], n, "--hit")?[0];
    let response = match &s.response {
        Some(r) => dofs(r, n, "--response")?,
        None => (0..n).collect(),
    };
    Ok((
        sys,
        hit,
        response,
        kind(&s.kind)?,
        acquisition(out, s.force_noise, s.force_range),
        acquisition(out, s.response_noise, s.response_range),
    ))
}

fn hammer(a: &HammerArgs) -> anyhow::Result<Synthesized> {
    let (sys, hit, response, kind, force, resp) = setup(&a.structure, &a.output)?;
    let double_hit = match &a.double_hit {
        Some(text) => {
            let p: Vec<f64> = text
                .split(':')
                .filter_map(|v| v.trim().parse().ok())
                .collect();
            match p.as_slice() {
                [h, d, r] if *h >= 1.0 && h.fract() == 0.0 && text.split(':').count() == 3 => {
                    Some(DoubleHit {
                        hit: *h as usize - 1,
                        delay_s: *d,
                        ratio: *r,
                    })
                }
                _ => {
                    return Err(anyhow!("--double-hit '{text}' is not HIT:DELAY_S:RATIO")).hint(
                        "e.g. --double-hit 3:0.004:0.5 (hit 3 bounces after 4 ms at half force)",
                    );
                }
            }
        }
        None => None,
    };
    let test = HammerTest {
        fs: a.output.fs,
        excitation_dof: hit,
        response_dofs: response,
        response_kind: kind,
        hits: a.hits,
        peak_force_n: a.peak_force,
        amplitude_variation: a.variation,
        pulse_duration_s: a.pulse,
        spacing_s: a.spacing,
        double_hit,
        force,
        response: resp,
        seed: a.output.seed,
        ..HammerTest::default()
    };
    synth::hammer(&sys, &test).hint("check --fs, --pulse, --spacing, --hits and --double-hit")
}

fn random(a: &RandomArgs) -> anyhow::Result<Synthesized> {
    let (sys, hit, response, kind, force, resp) = setup(&a.structure, &a.output)?;
    let band = match &a.band {
        Some(b) => parse_band(b)?,
        None => [0.0, DEFAULT_BAND_FRACTION * a.output.fs],
    };
    let test = RandomTest {
        fs: a.output.fs,
        duration_s: a.duration,
        excitation_dof: hit,
        response_dofs: response,
        response_kind: kind,
        force_rms_n: a.force_rms,
        band_hz: band,
        force,
        response: resp,
        seed: a.output.seed,
    };
    synth::random(&sys, &test).hint("the band must lie inside 0..fs/2 and hold frequency lines")
}

/// Writes the recording as CSV or WAV (by extension), whole or not at all; describes the file.
fn write(rec: &Recording, out: &OutputArgs) -> anyhow::Result<Value> {
    match output_format(&out.out)? {
        "csv" => {
            let mut bytes = Vec::new();
            write_csv(rec, &mut bytes).context("cannot format the CSV")?;
            write_atomic(&out.out, out.force, &[], &bytes)?;
            Ok(json!({"path": path_text(&out.out), "format": "csv"}))
        }
        "wav" => {
            let encoding: WavEncoding = out
                .encoding
                .parse()
                .hint("use --encoding int16, int24, int32 or float32")?;
            // Each channel to full scale 1.0; the factors convert back to engineering units.
            let mut scaled = rec.clone();
            let mut scales = Vec::new();
            for ch in &mut scaled.channels {
                let peak = ch.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let scale = if peak > 0.0 { peak } else { 1.0 };
                for v in &mut ch.samples {
                    *v /= scale;
                }
                scales.push(scale);
            }
            let mut cursor = std::io::Cursor::new(Vec::new());
            write_wav_to(&scaled, &mut cursor, encoding).context("cannot encode the WAV")?;
            write_atomic(&out.out, out.force, &[], cursor.get_ref())?;
            Ok(json!({
                "path": path_text(&out.out),
                "format": "wav",
                "encoding": encoding.to_string(),
                "wav_scale": scales,
                "names": rec.channels.iter().map(|c| c.name.clone()).collect::<Vec<_>>().join(","),
                "units": rec.channels.iter().map(|c| c.unit.clone()).collect::<Vec<_>>().join(","),
            }))
        }
        _ => bail!("unreachable output format"),
    }
}

/// `csv` or `wav` from the output file's extension.
fn output_format(path: &Path) -> anyhow::Result<&'static str> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "csv" => Ok("csv"),
        "wav" => Ok("wav"),
        _ => Err(anyhow!(
            "cannot tell the output format of '{}'",
            path.display()
        ))
        .hint("name the output FILE.csv or FILE.wav"),
    }
}

fn path_text(p: &Path) -> String {
    p.display().to_string()
}
