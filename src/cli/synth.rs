//! `modalkit synth`: write a synthesized recording (CSV or WAV) with known true parameters.

use std::path::PathBuf;

use modalkit::commands::synth::{
    self as cmd, ChannelParams, ChirpParams, Common, DecayParams, FileFormat, FileKind,
    HammerParams, NoiseParams, RandomParams, Signal, StructureParams, SynthRequest, ToneParams,
};
use modalkit::io::WavEncoding;
use modalkit::model::synth::{DoubleHit, ResponseKind, Sweep};

use super::common::{
    Ctx, Outcome, check_output, command_error, one_of, parse_range, parsed, print_json,
    print_summary, write_atomic,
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
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    pub fs: f64,
    /// Random seed (the same seed gives the same file).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Quantize every channel to N bits over its range (or its largest magnitude).
    #[arg(long, value_name = "N")]
    pub bits: Option<u32>,
    /// WAV encoding: int8, int16, int24, int32 or float32. Each channel is scaled to full scale
    /// 1.0 (its largest magnitude); the scale factors are printed (read back with --scale).
    #[arg(long, value_name = "ENCODING", default_value = "int24", value_parser = parsed::<WavEncoding>)]
    pub encoding: WavEncoding,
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
    #[arg(long, value_name = "A,...", value_delimiter = ',')]
    pub amplitude: Vec<f64>,
    /// Phases in degrees, one per tone (the last repeats). Default 0.
    #[arg(long, value_name = "DEG,...", value_delimiter = ',')]
    pub phase: Vec<f64>,
    /// Record length in seconds.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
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
    #[arg(long, value_name = "RMS", default_value_t = 0.0)]
    pub noise: f64,
}

#[derive(Debug, clap::Args)]
pub struct ChirpArgs {
    /// Start frequency, Hz.
    #[arg(long, value_name = "HZ")]
    pub f0: f64,
    /// End frequency, Hz.
    #[arg(long, value_name = "HZ")]
    pub f1: f64,
    /// Amplitude.
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Sweep law.
    #[arg(long, default_value = "linear", value_parser = one_of::<Sweep>(&["linear", "log"]))]
    pub sweep: Sweep,
    /// Record length in seconds.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub duration: f64,
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct NoiseArgs {
    /// RMS of the noise.
    #[arg(long, default_value_t = 1.0)]
    pub rms: f64,
    /// Band-limit to LO:HI Hz (flat PSD inside, nothing outside; at most fs/2). Default: white.
    #[arg(long, value_name = "LO:HI", value_parser = parse_band)]
    pub band: Option<[f64; 2]>,
    /// Record length in seconds.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub duration: f64,
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct DecayArgs {
    /// Natural frequency f_n in Hz.
    #[arg(long, value_name = "HZ")]
    pub freq: f64,
    /// Damping ratio zeta.
    #[arg(long, default_value_t = 0.02)]
    pub zeta: f64,
    /// Mass in kg (sets k = m (2 pi f_n)^2 and c).
    #[arg(long, value_name = "KG", default_value_t = 1.0)]
    pub mass: f64,
    /// Initial displacement, m.
    #[arg(long, default_value_t = 0.001)]
    pub x0: f64,
    /// Initial velocity, m/s.
    #[arg(long, default_value_t = 0.0)]
    pub v0: f64,
    /// What the sensor measures: displacement, velocity or acceleration.
    #[arg(long, default_value = "displacement", value_parser = parsed::<ResponseKind>)]
    pub kind: ResponseKind,
    /// RMS of white noise added, in the response unit.
    #[arg(long, value_name = "RMS", default_value_t = 0.0)]
    pub noise: f64,
    /// Record length in seconds.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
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
    #[arg(long, value_name = "HZ", conflicts_with = "masses")]
    pub freq: Option<f64>,
    /// SDOF mass in kg (with --freq).
    #[arg(long, value_name = "KG", default_value_t = 1.0)]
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
    #[arg(long, default_value = "acceleration", value_parser = parsed::<ResponseKind>)]
    pub kind: ResponseKind,
    /// RMS noise on the force channel, N.
    #[arg(long, value_name = "N", default_value_t = 0.0)]
    pub force_noise: f64,
    /// RMS noise on the response channels, in their unit.
    #[arg(long, value_name = "RMS", default_value_t = 0.0)]
    pub response_noise: f64,
    /// Force sensor range, N: the recorded force clips beyond it (overload).
    #[arg(long, value_name = "N")]
    pub force_range: Option<f64>,
    /// Response sensor range, in the response unit.
    #[arg(long, value_name = "R")]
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
    #[arg(long, value_name = "N", default_value_t = 100.0)]
    pub peak_force: f64,
    /// Random variation of each hit's peak, +- fraction.
    #[arg(long, default_value_t = 0.2)]
    pub variation: f64,
    /// Half-sine pulse duration, s (hard tip: short pulse, wide band).
    #[arg(long, value_name = "S", default_value_t = 0.002)]
    pub pulse: f64,
    /// Time between hits, s. Default: until the slowest mode has decayed 60 dB.
    #[arg(long, value_name = "S")]
    pub spacing: Option<f64>,
    /// A double hit HIT:DELAY_S:RATIO on hit number HIT (1-based), e.g. 3:0.004:0.5.
    #[arg(long, value_name = "HIT:DELAY:RATIO", value_parser = parsed::<DoubleHit>)]
    pub double_hit: Option<DoubleHit>,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Debug, clap::Args)]
pub struct RandomArgs {
    #[command(flatten)]
    pub structure: StructureArgs,
    /// RMS of the force, N.
    #[arg(long, value_name = "N", default_value_t = 10.0)]
    pub force_rms: f64,
    /// Excitation band LO:HI in Hz (at most fs/2). Default: up to 0.4 fs.
    #[arg(long, value_name = "LO:HI", value_parser = parse_band)]
    pub band: Option<[f64; 2]>,
    /// Record length in seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub duration: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(command: &Command, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let out = match command {
        Command::Tone(a) => &a.output,
        Command::Chirp(a) => &a.output,
        Command::Noise(a) => &a.output,
        Command::Decay(a) => &a.output,
        Command::Hammer(a) => &a.output,
        Command::Random(a) => &a.output,
    };
    // Refuse a bad output name or encoding before spending time on synthesis.
    let format = match cmd::file_kind(&out.out).map_err(command_error)? {
        FileKind::Csv => FileFormat::Csv,
        FileKind::Wav => FileFormat::Wav(out.encoding),
    };
    check_output(&out.out, out.force, &[])?;
    let req = SynthRequest {
        signal: signal(command),
        common: Common {
            fs: out.fs,
            seed: out.seed,
            bits: out.bits,
        },
        path: out.out.display().to_string(),
        format,
    };
    let output = cmd::run(&req).map_err(command_error)?;
    write_atomic(&out.out, out.force, &[], &output.bytes)?;
    if out.json {
        return print_json(&output.to_json().map_err(command_error)?).map(|()| Outcome::Done);
    }
    print_summary(&output.summary())?;
    Ok(Outcome::Done)
}

/// The request's signal from the kind's flags.
fn signal(command: &Command) -> Signal {
    match command {
        Command::Tone(a) => Signal::Tone(ToneParams {
            freq: a.freq.clone(),
            amplitude: a.amplitude.clone(),
            phase: a.phase.clone(),
            duration: a.duration,
            channel: channel(&a.signal),
        }),
        Command::Chirp(a) => Signal::Chirp(ChirpParams {
            f0: a.f0,
            f1: a.f1,
            amplitude: a.amplitude,
            sweep: a.sweep,
            duration: a.duration,
            channel: channel(&a.signal),
        }),
        Command::Noise(a) => Signal::Noise(NoiseParams {
            rms: a.rms,
            band: a.band,
            duration: a.duration,
            channel: channel(&a.signal),
        }),
        Command::Decay(a) => Signal::Decay(DecayParams {
            freq: a.freq,
            zeta: a.zeta,
            mass: a.mass,
            x0: a.x0,
            v0: a.v0,
            kind: a.kind,
            noise: a.noise,
            duration: a.duration,
        }),
        Command::Hammer(a) => Signal::Hammer(HammerParams {
            structure: structure(&a.structure),
            hits: a.hits,
            peak_force: a.peak_force,
            variation: a.variation,
            pulse: a.pulse,
            spacing: a.spacing,
            double_hit: a.double_hit,
        }),
        Command::Random(a) => Signal::Random(RandomParams {
            structure: structure(&a.structure),
            force_rms: a.force_rms,
            band: a.band,
            duration: a.duration,
        }),
    }
}

fn channel(s: &SignalArgs) -> ChannelParams {
    ChannelParams {
        name: s.name.clone(),
        unit: s.unit.clone(),
        noise: s.noise,
    }
}

fn structure(s: &StructureArgs) -> StructureParams {
    StructureParams {
        masses: s.masses.clone(),
        springs: s.springs.clone(),
        freq: s.freq,
        mass: s.mass,
        zeta: s.zeta.clone(),
        hit: s.hit,
        response: s.response.clone(),
        kind: s.kind,
        force_noise: s.force_noise,
        response_noise: s.response_noise,
        force_range: s.force_range,
        response_range: s.response_range,
    }
}

/// `--band LO:HI` in Hz.
fn parse_band(text: &str) -> Result<[f64; 2], String> {
    let (lo, hi) = parse_range(text)?;
    Ok([lo, hi])
}
