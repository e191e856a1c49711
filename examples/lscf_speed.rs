//! One timed run of LSCF poles + stabilization at orders 2, 4, .., 100 on 8 FRFs x 4000 lines
//! (the FRFs of benches/support/lscf_frfs.rs), for benches/lscf_vs_sdypy.py: one warm-up call,
//! then `--reps N` (default 40) timed calls; prints `RESULT wall_ms=<median> cpu_ms=<mean>`
//! (CPU time of the process, all its threads, per call). `--threads N` (default: what the
//! machine offers, as `lscf` does) sets the threads of `lscf_with_threads`.
//!
//! Run: `cargo run --release --example lscf_speed -- --reps 40 [--threads 1]`

use std::hint::black_box;
use std::time::Instant;

use modalkit::modal::lscf::{FrfRows, LscfConfig, lscf_with_threads};
use modalkit::modal::{StabilizationConfig, stabilize};

#[path = "../benches/support/lscf_frfs.rs"]
mod lscf_frfs;

/// CPU time of this process (every thread, user + system), ns.
fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(40);
    let threads: usize = args
        .iter()
        .position(|a| a == "--threads")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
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
        let res = lscf_with_threads(&frf, &config, threads).expect("lscf");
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
         {threads} thread(s), {kept} classified poles"
    );
    println!("RESULT wall_ms={:.4} cpu_ms={:.4}", walls[reps / 2], cpu_ms);
}
