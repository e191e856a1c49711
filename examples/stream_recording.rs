//! Reading a recording that may be larger than memory: block by block with `io::open`, then
//! the same file whole with `io::read`, and its one-pass summary.
//!
//!     cargo run --example stream_recording -- data/vtb_impact_case1.csv

use modalkit::io::{self, ReadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/vtb_impact_case1.csv".to_string());
    let path = std::path::Path::new(&path);
    let opts = ReadOptions::default();

    // Streaming: memory is one block, whatever the file length.
    let mut src = io::open(path, &opts)?;
    let info = src.info().clone();
    println!(
        "{}: {} channel(s) at {} Hz",
        path.display(),
        info.channels.len(),
        info.sample_rate_hz
    );
    let mut block = vec![Vec::new(); info.channels.len()];
    let mut sum_sq = vec![0.0; info.channels.len()];
    let mut frames = 0usize;
    loop {
        let n = src.read_block(&mut block, 4096)?;
        if n == 0 {
            break;
        }
        frames += n;
        for (acc, samples) in sum_sq.iter_mut().zip(&block) {
            *acc += samples.iter().map(|x| x * x).sum::<f64>();
        }
    }
    for (ch, s) in info.channels.iter().zip(&sum_sq) {
        println!(
            "  {} [{}]: rms {:.6}",
            ch.name,
            ch.unit,
            (s / frames as f64).sqrt()
        );
    }
    for w in src.warnings() {
        println!("  warning: {w}");
    }

    // Whole file: the same reader, drained into a Recording.
    let (rec, _warnings) = io::read(path, &opts)?;
    println!("read whole: {} samples, {} s", rec.len(), rec.duration_s());

    // What `modalkit info` computes, in one pass.
    let summary = io::summarize(io::open(path, &opts)?.as_mut())?;
    for c in &summary.channels {
        println!(
            "  {}: min {:.4} max {:.4} crest {:.2} clipped {}",
            c.name,
            c.min,
            c.max,
            c.crest_factor.unwrap_or(f64::NAN),
            c.clipped_samples
        );
    }
    Ok(())
}
