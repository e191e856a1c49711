//! The record of benches/scipy/frf_vs_scipy.py, shared by the frf and checks benchmarks: a
//! continuous hammer test, 1 force + 8 responses, 20 hits of 65536 samples at 51.2 kS/s,
//! half-sine hits of 1 ms, modes at 180, 730 and 2100 Hz in every response, seeded noise.
//! Included with `#[path]` (a file in a subfolder of benches/ is not a bench of its own).

use modalkit::{Channel, Recording, Source};

pub const FS: f64 = 51200.0;
pub const HITS: usize = 20;
pub const FRAME: usize = 65536;
pub const OUTPUTS: usize = 8;
/// 1 % pre-trigger, modalkit's default.
pub const PRE: usize = 655;
/// (natural frequency Hz, zeta) of the three modes in every response.
pub const MODES: [(f64, f64); 3] = [(180.0, 0.01), (730.0, 0.008), (2100.0, 0.005)];

/// Cheap deterministic noise in [-0.5, 0.5).
fn noise(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// The record of frf_vs_scipy.py: half-sine hits of 1 ms, three decaying modes per response.
pub fn record(response_unit: &str) -> Recording {
    let n = HITS * FRAME + 1000;
    let mut state = 1u64;
    let mut force: Vec<f64> = (0..n).map(|_| 0.003 * noise(&mut state)).collect();
    let mut resp: Vec<Vec<f64>> = (0..OUTPUTS)
        .map(|_| (0..n).map(|_| 0.0015 * noise(&mut state)).collect())
        .collect();
    let width = (0.001 * FS) as usize;
    for h in 0..HITS {
        let at = h * FRAME + PRE + 1;
        let amp = 100.0 * (1.0 + 0.1 * (h as f64).sin());
        for k in 0..width {
            force[at + k] += amp * (std::f64::consts::PI * (k as f64 + 0.5) / width as f64).sin();
        }
        for (o, x) in resp.iter_mut().enumerate() {
            for (i, v) in x.iter_mut().enumerate().take((h + 1) * FRAME).skip(at) {
                let t = (i - at) as f64 / FS;
                for (m, (f_n, zeta)) in MODES.iter().enumerate() {
                    let wn = 2.0 * std::f64::consts::PI * f_n;
                    let shape = ((o + 1) as f64 * (m + 1) as f64 * 0.3).cos();
                    *v += amp * 1e-2 * shape * (-zeta * wn * t).exp() * (wn * t).sin();
                }
            }
        }
    }
    let mut channels = vec![Channel::new("force", "N", force)];
    channels.extend(
        resp.into_iter()
            .enumerate()
            .map(|(o, x)| Channel::new(format!("acc{}", o + 1), response_unit, x)),
    );
    Recording::new(FS, channels, Source::default()).expect("equal channel lengths")
}
