//! Times modalkit's UFF reader on a file (best of 5 parses into a Recording), for
//! benches/uff_vs_pyuff.py; `--write PATH N` first writes an ASCII 58 file of 4 x N single
//! precision samples there.
//!
//! ```text
//! cargo run --release --example uff_read_time -- --write /tmp/uff_bench.uff 262144
//! cargo run --release --example uff_read_time -- /tmp/uff_bench.uff
//! ```

use std::time::Instant;

use modalkit::io::uff::{self, ParseOptions, write};
use modalkit::{Channel, Recording, Source};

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
    let mut best = f64::INFINITY;
    let mut samples = 0;
    for _ in 0..5 {
        let t = Instant::now();
        let bytes = std::fs::read(path).unwrap();
        let f = uff::parse(&bytes, path, &ParseOptions::default()).unwrap();
        let (rec, _) = f.into_recording(path).unwrap();
        samples = rec.len() * rec.channels.len();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{{\"seconds\": {best}, \"samples\": {samples}}}");
}
