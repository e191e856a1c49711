//! `modalkit synth`: write a synthesized recording (CSV or WAV) with known true parameters.

use std::path::PathBuf;

use modalkit::commands::synth::{
    self as cmd, ChirpParams, Common, DecayParams, FileFormat, FileKind, HammerParams, NoiseParams,
    RandomParams, Signal, SynthRequest, ToneParams,
};
use modalkit::io::WavEncoding;

use super::common::{
    Ctx, Outcome, check_output, command_error, parsed, print_json, print_summary, write_atomic,
};

#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// A tone or a sum of tones a sin(2 pi f t + phase).
    #[command(after_long_help = "Examples:\n  \
        modalkit synth tone --freq 3 --fs 5 --duration 2 -o aliased.csv\n  \
        modalkit synth tone --freq 50,120 --amplitude 1,0.3 --fs 1000 --duration 4 --noise 0.05 -o tones.wav")]
    Tone(KindArgs<ToneParams>),
    /// A linear or logarithmic sweep a cos(phase(t)) from --f0 to --f1 over the record.
    #[command(after_long_help = "Example:\n  \
        modalkit synth chirp --f0 0 --f1 10 --fs 100 --duration 20 -o chirp.csv")]
    Chirp(KindArgs<ChirpParams>),
    /// White Gaussian noise, or band-limited noise with --band LO:HI.
    #[command(after_long_help = "Examples:\n  \
        modalkit synth noise --rms 1 --fs 1000 --duration 10 -o white.csv\n  \
        modalkit synth noise --rms 1 --band 20:200 --fs 1000 --duration 10 --seed 4 -o band.wav")]
    Noise(KindArgs<NoiseParams>),
    /// SDOF free decay from x0, v0 (closed form): for log decrement and envelope damping.
    #[command(after_long_help = "Example:\n  \
        modalkit synth decay --freq 12 --zeta 0.01 --x0 0.001 --fs 1000 --duration 5 -o decay.csv")]
    Decay(KindArgs<DecayParams>),
    /// Hammer test: half-sine force pulses on one DOF, responses at others, several hits in one
    /// continuous record, optional double hit, overload and sensor noise.
    #[command(
        after_long_help = "The structure is a spring-mass chain (--masses, --springs; n-1 \
        springs free-free, n fixed-free, n+1 fixed-fixed) or an SDOF (--freq, --mass). DOFs count \
        from 1.\n\nExamples:\n  \
        modalkit synth hammer --masses 1,1,1 --springs 1e4,1e4,1e4 --zeta 0.02 --hit 1 --response 1,2,3 -o hammer.csv\n  \
        modalkit synth hammer --freq 20 --zeta 0.01 --hits 5 --double-hit 3:0.004:0.5 --force-range 150 -o bad.csv --json"
    )]
    Hammer(KindArgs<HammerParams>),
    /// Random (shaker) test: band-limited Gaussian force on one DOF and the exact response.
    #[command(after_long_help = "Example:\n  \
        modalkit synth random --masses 1,1 --springs 2e4,2e4 --zeta 0.05 --band 2:200 --fs 512 --duration 60 -o random.csv")]
    Random(KindArgs<RandomParams>),
}

/// Output and acquisition flags every kind takes.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArgs {
    /// Output file: .csv (time column + one column per channel) or .wav.
    #[arg(short = 'o', long = "out", value_name = "FILE.csv|FILE.wav")]
    pub out: PathBuf,
    /// Sample rate, seed and quantization.
    #[command(flatten)]
    pub common: Common,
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

/// One kind's flags: its settings, then the output's.
#[derive(Debug, clap::Args)]
pub struct KindArgs<P: clap::Args> {
    #[command(flatten)]
    pub params: P,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(command: &Command, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let (signal, out) = match command {
        Command::Tone(a) => (Signal::Tone(a.params.clone()), &a.output),
        Command::Chirp(a) => (Signal::Chirp(a.params.clone()), &a.output),
        Command::Noise(a) => (Signal::Noise(a.params.clone()), &a.output),
        Command::Decay(a) => (Signal::Decay(a.params.clone()), &a.output),
        Command::Hammer(a) => (Signal::Hammer(a.params.clone()), &a.output),
        Command::Random(a) => (Signal::Random(a.params.clone()), &a.output),
    };
    // Refuse a bad output name or encoding before spending time on synthesis.
    let format = match cmd::file_kind(&out.out).map_err(command_error)? {
        FileKind::Csv => FileFormat::Csv,
        FileKind::Wav => FileFormat::Wav(out.encoding),
    };
    check_output(&out.out, out.force, &[])?;
    let req = SynthRequest {
        signal,
        common: out.common.clone(),
        path: out.out.display().to_string(),
        format,
    };
    let output = cmd::run(&req).map_err(command_error)?;
    write_atomic(&out.out, out.force, &[], &output.bytes)?;
    if out.json {
        return print_json(output.to_json().map_err(command_error)?).map(|()| Outcome::Done);
    }
    print_summary(&output.summary())?;
    Ok(Outcome::Done)
}
