//! Subcommands. Each file parses its flags, calls the library and prints; `common` holds what
//! they share (input loading, JSON envelope, atomic output, errors with hints).

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

pub mod common;
mod signals;

mod alias;
mod autocorr;
mod campaign;
mod check;
mod convert;
mod damping;
mod frf;
mod info;
mod model;
mod modes;
mod oma;
mod progress;
mod psd;
mod report;
mod spectrogram;
mod synth;

use common::Outcome;

/// Experimental vibration and modal analysis of lab recordings (CSV, WAV).
///
/// Exit codes: 0 done; 1 done but a quality check failed and --strict was given;
/// 2 usage, input or internal error.
#[derive(Debug, Parser)]
#[command(name = "modalkit", version, about, long_about = None, max_term_width = 100)]
struct Cli {
    /// Silence progress output on stderr.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Channels, sample rate, length and per-channel statistics (with clipping) of a recording.
    Info(info::Args),
    /// Welch power spectral density of one or more channels.
    Psd(psd::Args),
    /// Autocorrelation (FFT-based, no circular wrap) of one or more channels.
    Autocorr(autocorr::Args),
    /// Short-time power spectra (spectrogram).
    Spectrogram(spectrogram::Args),
    /// Sampling, aliasing and signal-quality checks of a recording.
    Check(check::Args),
    /// Apparent frequency of a tone after sampling (aliasing), with an explanation.
    Alias(alias::Args),
    /// FRF (H1/H2) with coherence from hammer or shaker tests.
    Frf(Box<frf::Args>),
    /// Convert time data between CSV, WAV and UFF 58/58b, and FRFs between FRF CSV and UFF 58.
    Convert(convert::Args),
    /// Damping from a free-decay record (log decrement, envelope).
    Damping(damping::Args),
    /// Modal parameters (frequencies, damping, shapes) by peak picking on FRFs.
    Modes(modes::Args),
    /// Operational modal analysis: modes from response-only records (FDD, EFDD, SSI-cov).
    Oma(Box<oma::Args>),
    /// Analytic SDOF/MDOF natural frequencies, damping and mode shapes.
    #[command(subcommand)]
    Model(model::Command),
    /// Write a synthesized recording (tone, chirp, noise, decay, hammer, random) to CSV or WAV.
    #[command(subcommand)]
    Synth(synth::Command),
    /// The whole pipeline on a test's recordings, written as HTML, JSON and Markdown.
    Report(Box<report::Args>),
    /// A modal test over many points (TOML test description): FRF matrix, checks, modes, shapes.
    Campaign(Box<campaign::Args>),
}

/// Runs the program and returns its exit code. Never panics outward: a panic is reported as
/// an internal error with exit code 2.
pub fn main() -> i32 {
    signals::install();
    std::panic::set_hook(Box::new(|info| {
        // A `println!` that slipped past `common::write_stdout`: say what it is, not a bug.
        let text = info.to_string();
        if text.contains("failed printing to stdout") {
            if !text.contains("Broken pipe") {
                eprintln!("error: cannot write to stdout");
            }
            return;
        }
        eprintln!("error: internal error (this is a bug in modalkit): {info}");
        eprintln!("hint: please report it with the command line and input that caused it");
    }));
    let tree = negative_numbers(Cli::command());
    common::learn_flags(&tree);
    let cli = match parse(tree) {
        Ok(cli) => cli,
        Err(e) => {
            // `--help` and usage errors come from the tree whose help shows settings as flags,
            // built only then (rewriting every help text costs a third of a millisecond).
            let e = parse(command()).err().unwrap_or(e);
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = std::panic::catch_unwind(|| dispatch(&cli));
    match result {
        Ok(Ok(Outcome::Done)) => 0,
        Ok(Ok(Outcome::QualityFailed)) => 1,
        Ok(Err(err)) if err.downcast_ref::<common::StdoutClosed>().is_some() => 0,
        Ok(Err(err)) => {
            common::print_error(&err);
            2
        }
        Err(payload) => {
            let text = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("");
            if text.contains("failed printing to stdout") && text.contains("Broken pipe") {
                0
            } else {
                2
            }
        }
    }
}

/// The command line, parsed by `tree`.
fn parse(tree: clap::Command) -> Result<Cli, clap::Error> {
    tree.try_get_matches().and_then(|mut m| {
        Cli::from_arg_matches_mut(&mut m).map_err(|e| e.format(&mut Cli::command()))
    })
}

/// The program's command tree: clap's, with the two passes below.
fn command() -> clap::Command {
    help_names_flags(negative_numbers(Cli::command()))
}

/// The settings' docs (the library's, whose derives make most flags) name other settings in
/// backticks (`` `fmin` ``); in `--help` they are shown as the command's flags (`--fmin`).
fn help_names_flags(cmd: clap::Command) -> clap::Command {
    let flags: Vec<(String, String)> = common::flags_of(&cmd).collect();
    // A flag's own name in its help is the JSON field it fills, not a flag.
    let rename = |text: &clap::builder::StyledStr, own: &str| {
        let text = text.to_string();
        let flag = |name: &str| {
            let found = flags.iter().find(|(id, _)| id == name && id != own);
            found.map(|(_, flag)| flag.clone())
        };
        text.contains('`')
            .then(|| modalkit::text::rename_settings(&text, flag))
    };
    let after = cmd.get_after_long_help().and_then(|t| rename(t, ""));
    let cmd = match after {
        Some(text) => cmd.after_long_help(text),
        None => cmd,
    };
    cmd.mut_args(|a| {
        let help = a.get_help().and_then(|t| rename(t, a.get_id().as_str()));
        let long = a
            .get_long_help()
            .and_then(|t| rename(t, a.get_id().as_str()));
        let a = match help {
            Some(h) => a.help(h),
            None => a,
        };
        match long {
            Some(h) => a.long_help(h),
            None => a,
        }
    })
    .mut_subcommands(help_names_flags)
}

/// Every flag that takes a value also takes a negative number as one (`--fmin -5`,
/// `--duration -1`), so that the library's check of the value answers, naming the setting,
/// rather than clap's "unexpected argument".
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        let takes_value = a.get_action().takes_values();
        a.allow_negative_numbers(takes_value)
    })
    .mut_subcommands(negative_numbers)
}

fn dispatch(cli: &Cli) -> anyhow::Result<Outcome> {
    let ctx = common::Ctx { quiet: cli.quiet };
    progress::install(&ctx);
    match &cli.command {
        Command::Info(a) => info::run(a, &ctx),
        Command::Psd(a) => psd::run(a, &ctx),
        Command::Oma(a) => oma::run(a, &ctx),
        Command::Autocorr(a) => autocorr::run(a, &ctx),
        Command::Spectrogram(a) => spectrogram::run(a, &ctx),
        Command::Check(a) => check::run(a, &ctx),
        Command::Alias(a) => alias::run(a, &ctx),
        Command::Frf(a) => frf::run(a, &ctx),
        Command::Damping(a) => damping::run(a, &ctx),
        Command::Modes(a) => modes::run(a, &ctx),
        Command::Convert(a) => convert::run(a, &ctx),
        Command::Model(c) => model::run(c, &ctx),
        Command::Synth(c) => synth::run(c, &ctx),
        Command::Report(a) => report::run(a, &ctx),
        Command::Campaign(a) => campaign::run(a, &ctx),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A setting has one flag wherever it appears, so a message naming it shows that flag.
    #[test]
    fn one_flag_per_setting() {
        fn walk(cmd: &clap::Command, seen: &mut std::collections::BTreeMap<String, String>) {
            for (id, flag) in common::flags_of(cmd) {
                let earlier = seen.entry(id.clone()).or_insert_with(|| flag.clone());
                assert_eq!(*earlier, flag, "`{id}` is {earlier} and {flag}");
            }
            cmd.get_subcommands().for_each(|c| walk(c, seen));
        }
        walk(&command(), &mut Default::default());
    }

    #[test]
    fn the_command_tree_is_valid() {
        command().debug_assert();
    }

    /// Every word `--help` lists for a flag (`one_of`, `choice` and clap's own lists) is
    /// accepted by that flag's parser: the lists repeat the library's names, this keeps them
    /// in step with its `FromStr`.
    #[test]
    fn every_listed_value_parses() {
        use clap::error::ErrorKind;
        fn check(root: &clap::Command, cmd: &clap::Command, path: &[&str], seen: &mut usize) {
            for arg in cmd.get_arguments() {
                let Some(long) = arg.get_long() else { continue };
                for value in arg.get_possible_values() {
                    let flag = format!("--{long}");
                    let mut line = path.to_vec();
                    line.extend([flag.as_str(), value.get_name()]);
                    if let Err(e) = root.clone().try_get_matches_from(&line) {
                        let refused = [ErrorKind::InvalidValue, ErrorKind::ValueValidation];
                        assert!(!refused.contains(&e.kind()), "{}: {e}", line.join(" "));
                    }
                    *seen += 1;
                }
            }
            for sub in cmd.get_subcommands() {
                let mut sub_path = path.to_vec();
                sub_path.push(sub.get_name());
                check(root, sub, &sub_path, seen);
            }
        }
        let root = command();
        let mut seen = 0;
        check(&root, &root, &["modalkit"], &mut seen);
        assert!(seen > 50, "only {seen} listed values");
    }

    /// A negative number reaches the library's check of the value on a flag that did not
    /// say so itself.
    #[test]
    fn negative_numbers_are_values() {
        let cmd = command();
        let m = cmd
            .try_get_matches_from(["modalkit", "psd", "x.csv", "--nperseg", "-4"])
            .unwrap_err();
        assert_eq!(m.kind(), clap::error::ErrorKind::ValueValidation);
        let m = command()
            .try_get_matches_from(["modalkit", "alias", "--freq", "-3", "--fs", "5"])
            .unwrap();
        let cli = Cli::from_arg_matches(&m).unwrap();
        assert!(matches!(cli.command, Command::Alias(a) if a.freq == [-3.0]));
    }
}
