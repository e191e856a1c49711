//! `modalkit psd`: Welch power spectral density of one or more channels, read in one
//! streaming pass (optionally with every cross spectrum and coherence).

use std::fmt::Write as _;
use std::path::PathBuf;

use serde_json::{Value, json};

use modalkit::plot::{Axis, Panel, Series, render};
use modalkit::spectral::{CrossSpectra, SpectralSettings, WelchAnalyzer, auto_unit};

use super::common::{
    Ctx, Outcome, ReadArgs, check_output, cut_cell, json_document, print_json, print_text,
    print_warnings, write_atomic,
};
use super::spectral_args::{SpectralArgs, default_nperseg, few_averages_warning, stream_through};

/// Welch PSD, scipy.signal.welch conventions: one-sided, per Hz (density) or per line
/// (spectrum), periodic window, the FIRST channel conjugated in cross spectra.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recording (CSV or WAV).
    pub file: PathBuf,
    /// Channels: names or 1-based numbers, comma-separated, or `all`.
    #[arg(long, value_name = "C[,C...]", default_value = "all")]
    pub channel: String,
    #[command(flatten)]
    pub spectral: SpectralArgs,
    /// Also compute the cross spectrum and coherence of every channel pair (same pass).
    #[arg(long)]
    pub cross: bool,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one JSON document on stdout instead of the summary table.
    #[arg(long)]
    pub json: bool,
    /// Write the spectra as CSV (frequency_hz, then one column per channel).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write a plot (SVG, log PSD axis).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &Args, _ctx: &Ctx) -> anyhow::Result<Outcome> {
    let cross = args.cross;
    for out in args.out.iter().chain(&args.plot) {
        check_output(out, args.force, std::slice::from_ref(&args.file))?;
    }
    // The input's sha256 (for --json) is taken from the same read as the samples.
    let mut s = stream_through(
        &args.file,
        &args.read,
        args.json,
        &args.channel,
        &args.spectral,
        default_nperseg,
        |fs, n, cfg| {
            let a = WelchAnalyzer::new(fs, n, cfg)?;
            if cross { a.with_all_pairs() } else { Ok(a) }
        },
    )?;
    let cs = &s.analyzer.finish()?;
    s.warnings
        .extend(few_averages_warning(cs.settings.averages));
    s.warnings.extend(cs.warnings.iter().cloned());
    let inputs = [args.file.clone()];
    if let Some(out) = &args.out {
        write_atomic(out, args.force, &inputs, csv_table(cs, &s.names).as_bytes())?;
    }
    if let Some(plot) = &args.plot {
        let svg = plot_svg(cs, &s.names)?;
        write_atomic(plot, args.force, &inputs, svg.as_bytes())?;
    }
    if let Some(input) = &s.input {
        let mut settings = settings_json(&cs.settings);
        settings["channel"] = json!(args.channel);
        settings["cross"] = json!(args.cross);
        let doc = json_document(
            "psd",
            serde_json::to_value(input)?,
            settings,
            &s.warnings,
            body(cs, &s.names, s.samples),
        );
        print_json(&doc)?;
    } else {
        print_text(&summary(args, cs, &s.names, s.samples))?;
        print_warnings(&s.warnings);
    }
    Ok(Outcome::Done)
}

/// Every spectral setting as JSON (the fixed names of cli.md plus the window factors).
pub fn settings_json(st: &SpectralSettings) -> Value {
    serde_json::to_value(st).unwrap_or(Value::Null)
}

fn unit_of(cs: &CrossSpectra, i: usize) -> String {
    auto_unit(
        cs.units.get(i).map_or("", |u| u.as_str()),
        cs.settings.scaling,
    )
}

fn rms_of(psd: &[f64], st: &SpectralSettings) -> f64 {
    // sum(P) df is the mean square (exact for rect windows with full coverage; for other
    // windows the ENBW normalization makes it the broadband mean square on average).
    (psd.iter().sum::<f64>() * st.df_hz).sqrt()
}

fn peak_of(f: &[f64], p: &[f64]) -> (f64, f64) {
    f.iter()
        .zip(p)
        .skip(1)
        .fold((f64::NAN, f64::NEG_INFINITY), |best, (&fi, &pi)| {
            if pi > best.1 { (fi, pi) } else { best }
        })
}

fn body(cs: &CrossSpectra, names: &[String], samples: u64) -> Value {
    let st = &cs.settings;
    let channels: Vec<Value> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (fp, pp) = peak_of(&cs.frequency_hz, &cs.auto[i]);
            let mut c = json!({
                "name": name,
                "channel_unit": cs.units[i],
                "unit": unit_of(cs, i),
                "psd": cs.auto[i],
                "peak_frequency_hz": fp,
                "peak_value": pp,
            });
            if st.scaling == modalkit::spectral::Scaling::Density {
                c["rms"] = json!(rms_of(&cs.auto[i], st));
            }
            c
        })
        .collect();
    let mut doc = json!({
        "frequency_hz": cs.frequency_hz,
        "unit": unit_of(cs, 0),
        "sample_rate_hz": st.sample_rate_hz,
        "samples": samples,
        "duration_s": samples as f64 / st.sample_rate_hz,
        "averages": st.averages,
        "df_hz": st.df_hz,
        "enbw_hz": st.enbw_hz,
        "channels": channels,
    });
    if names.len() == 1 {
        doc["psd"] = json!(cs.auto[0]);
    }
    if !cs.pairs.is_empty() {
        let cross: Vec<Value> = cs
            .pairs
            .iter()
            .filter_map(|&(i, j)| {
                let p = cs.csd(i, j)?;
                let g = cs.coherence(i, j)?;
                Some(json!({
                    "x": names[i],
                    "y": names[j],
                    "convention": "conj(X) * Y",
                    "unit": p.unit,
                    "re": p.values.iter().map(|v| v.re).collect::<Vec<_>>(),
                    "im": p.values.iter().map(|v| v.im).collect::<Vec<_>>(),
                    "coherence": g.values,
                }))
            })
            .collect();
        doc["cross"] = json!(cross);
    }
    doc
}

fn csv_table(cs: &CrossSpectra, names: &[String]) -> String {
    let st = &cs.settings;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# modalkit psd: window={} nperseg={} noverlap={} nfft={} detrend={} scaling={} average={} averages={} df_hz={} enbw_hz={}",
        st.window,
        st.nperseg,
        st.noverlap,
        st.nfft,
        st.detrend,
        st.scaling,
        st.average,
        st.averages,
        st.df_hz,
        st.enbw_hz
    );
    let mut header = vec!["frequency_hz".to_string()];
    header.extend(
        names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{n}[{}]", unit_of(cs, i))),
    );
    let _ = writeln!(out, "{}", header.join(","));
    for (m, f) in cs.frequency_hz.iter().enumerate() {
        let _ = write!(out, "{f}");
        for a in &cs.auto {
            let _ = write!(out, ",{}", a[m]);
        }
        out.push('\n');
    }
    out
}

fn plot_svg(cs: &CrossSpectra, names: &[String]) -> anyhow::Result<String> {
    let st = &cs.settings;
    let what = match st.scaling {
        modalkit::spectral::Scaling::Density => "PSD",
        modalkit::spectral::Scaling::Spectrum => "power spectrum",
    };
    let mut panel = Panel::new(
        format!(
            "{what} ({} window, nperseg {}, {} averages, df {:.4} Hz)",
            st.window, st.nperseg, st.averages, st.df_hz
        ),
        Axis::linear("frequency [Hz]"),
        Axis::log(format!("{what} [{}]", unit_of(cs, 0))),
    );
    for (i, name) in names.iter().enumerate() {
        // A log axis cannot show zero (e.g. the DC line after mean removal): leave such lines out.
        let (f, p): (Vec<f64>, Vec<f64>) = cs
            .frequency_hz
            .iter()
            .zip(&cs.auto[i])
            .filter(|(_, p)| **p > 0.0 && p.is_finite())
            .map(|(f, p)| (*f, *p))
            .unzip();
        panel = panel.with(Series::line(format!("{name} [{}]", unit_of(cs, i)), f, p));
    }
    Ok(render(&[panel], 1000, 500)?)
}

fn summary(args: &Args, cs: &CrossSpectra, names: &[String], samples: u64) -> String {
    let mut o = String::new();
    let st = &cs.settings;
    outln!(o, "file       {}", args.file.display());
    outln!(
        o,
        "record     {samples} samples at {} Hz ({:.3} s)",
        st.sample_rate_hz,
        samples as f64 / st.sample_rate_hz
    );
    outln!(
        o,
        "settings   window {}{}, nperseg {}, noverlap {}, nfft {}, detrend {}, scaling {}, average {}",
        st.window,
        if st.symmetric { " (symmetric)" } else { "" },
        st.nperseg,
        st.noverlap,
        st.nfft,
        st.detrend,
        st.scaling,
        st.average
    );
    outln!(
        o,
        "           {} averages, df {:.6} Hz, ENBW {:.6} Hz ({:.3} bins)",
        st.averages,
        st.df_hz,
        st.enbw_hz,
        st.enbw_bins
    );
    let rows: Vec<[String; 5]> = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let (fp, pp) = peak_of(&cs.frequency_hz, &cs.auto[i]);
            [
                cut_cell(n),
                cut_cell(&unit_of(cs, i)),
                format!("{:.6e}", rms_of(&cs.auto[i], st)),
                format!("{fp:.4}"),
                format!("{pp:.6e}"),
            ]
        })
        .collect();
    let header = ["channel", "unit", "rms", "peak_hz", "peak_value"];
    let widths: Vec<usize> = (0..5)
        .map(|c| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([header[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: Vec<&str>| {
        let parts: Vec<String> = cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect();
        parts.join("  ").trim_end().to_string()
    };
    outln!(o, "{}", line(header.to_vec()));
    for r in &rows {
        outln!(o, "{}", line(r.iter().map(|s| s.as_str()).collect()));
    }
    if !cs.pairs.is_empty() {
        outln!(
            o,
            "cross spectra and coherence of {} pairs: see --json",
            cs.pairs.len()
        );
    }
    o
}
