//! CPU time of the sampling checks alone on one recording (Linux: the thread's CPU time from
//! /proc/thread-self/schedstat), best of 5 runs of `check_recording` on the record in memory.
//!
//!     cargo run --release --example check_cost -- /tmp/frf_bench_2.wav
//!
//! (the frf benchmark record: `/work/venv/bin/python benches/scipy/frf_vs_scipy.py --wav FILE`).

use std::error::Error;
use std::path::PathBuf;

use modalkit::io::{self, ReadOptions};
use modalkit::sampling::{CheckConfig, check_recording};

/// CPU time of this thread so far, ns.
fn cpu_ns() -> Result<u64, Box<dyn Error>> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat")?;
    Ok(s.split_whitespace()
        .next()
        .ok_or("empty schedstat")?
        .parse()?)
}

fn main() -> Result<(), Box<dyn Error>> {
    let path = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/frf_bench_2.wav".into()),
    );
    let (rec, warnings) = io::read(&path, &ReadOptions::default())?;
    let mut best = u64::MAX;
    let mut report = None;
    for _ in 0..5 {
        let t = cpu_ns()?;
        report = Some(check_recording(&rec, &CheckConfig::default(), &warnings)?);
        best = best.min(cpu_ns()? - t);
    }
    let report = report.ok_or("no run")?;
    println!(
        "{}: {} channels x {} samples at {} S/s: checks {:.1} ms CPU (best of 5)",
        path.display(),
        rec.channels.len(),
        rec.len(),
        rec.sample_rate_hz,
        best as f64 / 1e6
    );
    println!(
        "settings.spectrum: {}",
        serde_json::to_string(&report.settings.spectrum)?
    );
    for f in &report.findings {
        println!(
            "{} {}: {}",
            f.code,
            f.channel.as_deref().unwrap_or("-"),
            f.message
        );
    }
    Ok(())
}
