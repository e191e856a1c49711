//! User story: "I teach the logarithmic decrement and want a decay record with a known zeta."
//! Synthesizes an SDOF free decay, finds successive peaks and recovers zeta from
//! delta = (1/n) ln(x_1 / x_(n+1)) and zeta = delta / sqrt(4 pi^2 + delta^2).
//!
//! Run: `cargo run --example decay_log_decrement`

use modalkit::model::Sdof;
use modalkit::model::synth::{Acquisition, DecayRecord, ResponseKind, sdof_decay};
use modalkit::model::zeta_from_log_decrement;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let system = Sdof::from_natural_frequency(8.0, 0.03, 1.5)?;
    let fs = 1000.0;
    let rec = sdof_decay(
        &system,
        0.005,
        0.0,
        &DecayRecord {
            kind: ResponseKind::Displacement,
            fs,
            duration_s: 3.0,
        },
        &Acquisition::default(),
        0,
    )?;
    let x = &rec.recording.channels[0].samples;
    let peaks: Vec<f64> = (1..x.len() - 1)
        .filter(|&i| x[i] > x[i - 1] && x[i] >= x[i + 1])
        .map(|i| x[i])
        .collect();
    let n = 5;
    let delta = (peaks[0] / peaks[n]).ln() / n as f64;
    println!(
        "true zeta {:.5}; from {n} cycles of sampled peaks: delta {delta:.5}, zeta {:.5}",
        system.zeta(),
        zeta_from_log_decrement(delta)
    );
    println!(
        "(sampled peaks sit up to half a sample off the true ones: use `modalkit damping` for the fitted estimate)"
    );
    Ok(())
}
