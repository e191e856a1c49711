//! Frequency response functions from hammer (impact) and shaker (random) tests.
//! `modalkit frf`: flags -> [`FrfRequest`], then the summary, the JSON document and files.

use std::path::PathBuf;

use modalkit::commands::frf::{FrfParams, FrfRequest, FrfWindow, run as run_frf};
use modalkit::frf::{self, Estimator, Excitation, FrfForm, OutputSelection};
use modalkit::prep::Detrend;

use super::common::{
    Ctx, Outcome, ReadArgs, check_output, choice, command_error, flagify_warnings, one_of, parsed,
    print_json_with, print_summary, print_warnings, write_atomic,
};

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
    #[arg(long, value_name = "C[,C...]", value_parser = parsed::<OutputSelection>)]
    pub output: OutputSelection,
    /// Primary estimator (both are always computed): h1 is unbiased by output noise, h2 by
    /// input noise.
    #[arg(long, default_value = "h1", value_parser = one_of::<Estimator>(&["h1", "h2"]))]
    pub estimator: Estimator,
    /// impact (hammer hits), random (shaker, Welch segments) or auto (random when --nperseg is
    /// given, impact otherwise).
    #[arg(long, default_value = "auto", value_parser = choice(&[
        ("auto", None),
        ("impact", Some(Excitation::Impact)),
        ("random", Some(Excitation::Random)),
    ]))]
    // Spelled out so that clap takes `auto` (None) as a value, not the flag as optional.
    pub excitation: std::option::Option<Excitation>,
    /// Window. Impact: none (default), force-exponential (force window on the hammer and an
    /// exponential window on every channel), or hann (warned about: it destroys the pulse).
    /// Random: a Welch window (hann by default, hamming, blackman, flattop, tukey:ALPHA, rect).
    #[arg(long, value_name = "NAME", value_parser = parsed::<FrfWindow>)]
    pub window: Option<FrfWindow>,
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
    #[arg(long, value_name = "KIND", default_value = "constant", value_parser = one_of::<Detrend>(&["constant", "linear", "none"]))]
    pub detrend: Detrend,
    /// FRF form of the outputs: receptance (displacement/force), mobility (velocity/force) or
    /// accelerance (acceleration/force) [default: as measured, from each output's unit]. A
    /// different form is converted by (j w)^k and given in SI (m, m/s or m/s^2 per input unit);
    /// NaN at 0 Hz when dividing by j w.
    #[arg(long, value_name = "FORM", value_parser = one_of::<FrfForm>(&["receptance", "mobility", "accelerance"]))]
    pub form: Option<FrfForm>,
    /// Precision of the FFTs: f32, f64, or auto (f32 for float32 and 8/16/24-bit WAV input,
    /// which hold at most 24 significant bits; f64 otherwise). Sums are always f64.
    #[arg(long, value_name = "P", default_value_t = modalkit::spectral::Precision::default())]
    pub precision: modalkit::spectral::Precision,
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
    for out in args.out.iter().chain(&args.plot) {
        check_output(out, args.force, &args.files)?;
    }
    let req = FrfRequest {
        paths: args.files.clone(),
        read: args.read.options()?,
        params: params(args),
        // For --json the sha256 of each input is taken in the same read as its samples.
        hash: args.json,
    };
    let mut out = run_frf(&req).map_err(command_error)?;
    flagify_warnings(&mut out.warnings);
    let result = &out.result;
    if let Some(path) = &args.out {
        let bytes = if super::common::is_uff_path(path) {
            out.to_uff().map_err(command_error)?
        } else {
            result.to_csv().into_bytes()
        };
        write_atomic(path, args.force, &args.files, &bytes)?;
    }
    if let Some(plot) = &args.plot {
        let svg = modalkit::plot::frf::render_frf(result, &[], 900, 900)?;
        write_atomic(plot, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        print_json_with(|w| out.write_json(w))?;
    } else {
        print_summary(&out.summary())?;
        print_warnings(&out.warnings);
    }
    Ok(if args.strict && out.quality_failed() {
        Outcome::QualityFailed
    } else {
        Outcome::Done
    })
}

/// The request's settings from the flags.
fn params(args: &Args) -> FrfParams {
    let mut p = FrfParams::new(args.input.clone(), args.output.clone());
    p.estimator = args.estimator;
    p.excitation = args.excitation;
    p.window = args.window;
    p.exponential = args.exponential;
    p.force_window = args.force_window;
    p.frame = args.frame;
    p.pretrigger = args.pretrigger;
    p.trigger = args.trigger;
    p.force_range = args.force_range;
    p.response_range = args.response_range;
    p.modes_hz = args.modes_hz.clone();
    p.nperseg = args.nperseg;
    p.noverlap = args.noverlap;
    p.nfft = args.nfft;
    p.detrend = args.detrend;
    p.form = args.form;
    p.precision = args.precision;
    p
}
