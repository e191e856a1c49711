//! One timed run of LSCF poles + stabilization at orders 2, 4, .., 100 on 8 FRFs x 4000 lines
//! (the FRFs of benches/support/lscf_frfs.rs), for benches/lscf_vs_sdypy.py: one warm-up call,
//! then `--reps N` (default 40) timed calls; prints `RESULT wall_ms=<median> cpu_ms=<mean>`
//! (CPU time of this thread from /proc/thread-self/schedstat).
//!
//! Run: `cargo run --release --example lscf_speed -- --reps 40`

use std::hint::black_box;
use std::time::Instant;

use modalkit::modal::lscf::{FrfRows, LscfConfig, lscf};
use modalkit::modal::{StabilizationConfig, stabilize};

#[path = "../benches/support/lscf_frfs.rs"]
mod lscf_frfs;

/// CPU time of the calling thread, ns.
fn cpu_ns() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(40);
    let (f, rows) = lscf_frfs::frfs();
    let frf = FrfRows {
        frequency_hz: &f,
        rows: &rows,
        references: 1,
        weights: None,
    };
    let config = LscfConfig {
        band_hz: None,
        orders: (2..=100).step_by(2).collect(),
    };
    let run = || {
        let res = lscf(&frf, &config).expect("lscf");
        black_box(stabilize(&res.orders, &StabilizationConfig::default()))
    };
    let warm = run();
    let mut walls = Vec::with_capacity(reps);
    let cpu0 = cpu_ns();
    for _ in 0..reps {
        let t = Instant::now();
        run();
        walls.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let cpu_ms = (cpu_ns() - cpu0) * 1e-6 / reps as f64;
    walls.sort_by(f64::total_cmp);
    let kept = warm.poles.len();
    println!(
        "modalkit lscf + stabilize, 8 FRFs x 4000 lines, orders 2..100 step 2: {reps} calls, \
         {kept} classified poles"
    );
    println!("RESULT wall_ms={:.4} cpu_ms={:.4}", walls[reps / 2], cpu_ms);
}
