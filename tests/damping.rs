//! Damping identification, zero-phase filters and the Hilbert transform: scipy golden files,
//! textbook examples, synthesized decays with known damping, and the `damping` command.

use modalkit::prep::filter::{BandKind, butterworth, sosfilt, sosfiltfilt};
use modalkit::spectral::hilbert::analytic_signal;
use serde_json::Value;

fn golden() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/damping_filters.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn butterworth_filters_match_scipy_sosfilt_and_sosfiltfilt() {
    let g = golden();
    let fs = g["fs_hz"].as_f64().unwrap();
    let x = floats(&g["x"]);
    let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for case in g["filters"].as_array().unwrap() {
        let order = case["order"].as_u64().unwrap() as usize;
        let kind = match case["btype"].as_str().unwrap() {
            "bandpass" => {
                let w = floats(&case["wn_hz"]);
                BandKind::Bandpass {
                    low_hz: w[0],
                    high_hz: w[1],
                }
            }
            "lowpass" => BandKind::Lowpass {
                cutoff_hz: case["wn_hz"].as_f64().unwrap(),
            },
            _ => BandKind::Highpass {
                cutoff_hz: case["wn_hz"].as_f64().unwrap(),
            },
        };
        let sos = butterworth(order, kind, fs).unwrap();
        // Same transfer function, possibly grouped into sections differently: agreement to
        // rounding, relative to the signal's size.
        let d1 = max_abs_diff(&sosfilt(&sos, &x), &floats(&case["sosfilt"]));
        let d2 = max_abs_diff(
            &sosfiltfilt(&sos, &x).unwrap(),
            &floats(&case["sosfiltfilt"]),
        );
        assert!(
            d1 < 1e-10 * peak,
            "{kind:?} order {order}: sosfilt differs by {d1}"
        );
        assert!(
            d2 < 1e-10 * peak,
            "{kind:?} order {order}: sosfiltfilt differs by {d2}"
        );
    }
}

#[test]
fn hilbert_matches_scipy_for_even_and_odd_lengths() {
    let g = golden();
    let x = floats(&g["x"]);
    for case in g["hilbert"].as_array().unwrap() {
        let n = case["n"].as_u64().unwrap() as usize;
        let z = analytic_signal(&x[..n]);
        let re: Vec<f64> = z.iter().map(|c| c.re).collect();
        let im: Vec<f64> = z.iter().map(|c| c.im).collect();
        assert!(max_abs_diff(&re, &floats(&case["re"])) < 1e-12, "n = {n}");
        assert!(max_abs_diff(&im, &floats(&case["im"])) < 1e-12, "n = {n}");
    }
}
