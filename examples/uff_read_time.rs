//! Times modalkit's UFF reader on a file, for benches/uff_vs_pyuff.py: reads the file, parses
//! it and moves it into a Recording (what `modalkit info FILE.uff` does before its
//! statistics), once untimed and then `--runs N` times (default 1), and prints the median wall
//! and CPU seconds of the timed runs as JSON. `--write PATH N` instead writes an ASCII 58 file
//! of 4 x N single-precision samples there.
//!
//! ```text
//! cargo run --release --example uff_read_time -- --write /tmp/uff_bench.uff 262144
//! cargo run --release --example uff_read_time -- /tmp/uff_bench.uff --runs 5
//! ```

use std::time::Instant;

use modalkit::io::uff::{self, ParseOptions, write};
use modalkit::{Channel, Recording, Source};

/// CPU time of this process (user + system), in seconds.
fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn read(path: &str) -> usize {
    let bytes = std::fs::read(path).unwrap();
    let f = uff::parse(&bytes, path, &ParseOptions::default()).unwrap();
    let (rec, _) = f.into_recording(path).unwrap();
    rec.len() * rec.channels.len()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--write") {
        let n: usize = args[2].parse().expect("N");
        let channels = (0..4)
            .map(|c| {
                let s = (0..n)
                    .map(|i| ((i as f64) * 0.001 * (c + 1) as f64).sin() * 3.0)
                    .collect();
                Channel::new(format!("acc{c}"), "m/s^2", s)
            })
            .collect();
        let rec = Recording::new(51_200.0, channels, Source::default()).unwrap();
        let mut b = Vec::new();
        let opts = write::WriteOptions {
            binary: false,
            double: false,
        };
        write::write_recording(&rec, &opts, &mut b).unwrap();
        std::fs::write(&args[1], b).unwrap();
        return;
    }
    let path = &args[0];
    let runs: usize = match args.get(1).map(String::as_str) {
        Some("--runs") => args[2].parse().expect("--runs N"),
        _ => 1,
    };
    let samples = read(path);
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..runs.max(1) {
        let (t, c) = (Instant::now(), cpu_seconds());
        assert_eq!(read(path), samples);
        cpu.push(cpu_seconds() - c);
        wall.push(t.elapsed().as_secs_f64());
    }
    println!(
        "{{\"seconds\": {}, \"cpu_seconds\": {}, \"samples\": {samples}}}",
        median(wall),
        median(cpu)
    );
}
