//! Spectral engine tests: golden files from scipy 1.17.1 / numpy 2.3.5 (tests/golden/generate.py),
//! analytic properties (proptest), the textbook's SDOF white-noise relation and the real record.

mod common;

use modalkit::prep::{Decay, Detrend, Window, WindowKind};
use modalkit::spectral::{
    Average, CorrelationConfig, Normalization, Scaling, WelchConfig, autocorrelation, coherence,
    cross_correlation, csd, spectrogram, welch,
};
use num_complex::Complex64;
use serde_json::Value;

/// The acceptance tolerance: relative error below 1e-9 wherever the reference exceeds 1e-12
/// of its largest magnitude.
const REL_TOL: f64 = 1e-9;
const FLOOR: f64 = 1e-12;

fn golden(name: &str) -> Value {
    let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect()
}

/// Asserts the acceptance criterion and returns the worst relative error seen.
fn assert_close(what: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let max = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if w.abs() > FLOOR * max {
            let rel = (g - w).abs() / w.abs();
            worst = worst.max(rel);
            assert!(
                rel < REL_TOL,
                "{what}[{i}]: got {g}, scipy {w}, rel {rel:e}"
            );
        }
    }
    worst
}

fn assert_close_complex(what: &str, got: &[Complex64], re: &[f64], im: &[f64]) -> f64 {
    assert_eq!(got.len(), re.len(), "{what}: length");
    let want: Vec<Complex64> = re
        .iter()
        .zip(im)
        .map(|(&a, &b)| Complex64::new(a, b))
        .collect();
    let max = want.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let mut worst = 0.0f64;
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        if w.norm() > FLOOR * max {
            let rel = (g - w).norm() / w.norm();
            worst = worst.max(rel);
            assert!(
                rel < REL_TOL,
                "{what}[{i}]: got {g}, scipy {w}, rel {rel:e}"
            );
        }
    }
    worst
}

fn window_kind(name: &str) -> WindowKind {
    if let Some(t) = name.strip_prefix("exponential:tau_samples=") {
        return WindowKind::Exponential {
            decay: Decay::TauSamples(t.parse().unwrap()),
        };
    }
    if let Some(rest) = name.strip_prefix("force:") {
        let nums: Vec<usize> = rest
            .split(',')
            .map(|kv| kv.split('=').nth(1).unwrap().parse().unwrap())
            .collect();
        return WindowKind::Force {
            start: nums[0],
            width: nums[1],
        };
    }
    name.parse().unwrap()
}

fn config_of(c: &Value) -> WelchConfig {
    let opt = |k: &str| c[k].as_u64().map(|v| v as usize);
    WelchConfig {
        nperseg: c["nperseg"].as_u64().unwrap() as usize,
        noverlap: opt("noverlap"),
        nfft: opt("nfft"),
        window: window_kind(c["window"].as_str().unwrap()),
        symmetric: c["symmetric"].as_bool().unwrap(),
        detrend: c["detrend"].as_str().unwrap().parse::<Detrend>().unwrap(),
        scaling: c["scaling"].as_str().unwrap().parse::<Scaling>().unwrap(),
        onesided: c["onesided"].as_bool().unwrap(),
        average: c["average"].as_str().unwrap().parse::<Average>().unwrap(),
    }
}

#[test]
fn golden_welch_csd_coherence_match_scipy() {
    let g = golden("spectral.json");
    let (fs, x, y) = (g["fs"].as_f64().unwrap(), floats(&g["x"]), floats(&g["y"]));
    let cases = g["welch"].as_array().unwrap();
    assert!(cases.len() >= 30);
    let mut worst = 0.0f64;
    for c in cases {
        let id = c["id"].as_str().unwrap();
        let n = c["n"].as_u64().unwrap() as usize;
        let cfg = config_of(c);
        let p = welch(&x[..n], fs, &cfg).unwrap();
        let f = floats(&c["frequency_hz"]);
        assert_close(&format!("{id} frequency"), &p.frequency_hz, &f);
        worst = worst.max(assert_close(
            &format!("{id} welch"),
            &p.values,
            &floats(&c["pxx"]),
        ));
        let q = csd(&x[..n], &y[..n], fs, &cfg).unwrap();
        worst = worst.max(assert_close_complex(
            &format!("{id} csd"),
            &q.values,
            &floats(&c["pxy_re"]),
            &floats(&c["pxy_im"]),
        ));
        if !c["coherence"].is_null() {
            let coh = coherence(&x[..n], &y[..n], fs, &cfg).unwrap();
            worst = worst.max(assert_close(
                &format!("{id} coherence"),
                &coh.values,
                &floats(&c["coherence"]),
            ));
        }
        if id == "short-capped" {
            assert_eq!(p.settings.nperseg, n);
            assert!(p.warnings.iter().any(|w| w.code == "nperseg-reduced"));
        }
    }
    eprintln!("worst relative error against scipy over all Welch cases: {worst:e}");
}

#[test]
fn golden_windows_match_scipy() {
    let g = golden("spectral.json");
    for w in g["windows"].as_array().unwrap() {
        let name = w["window"].as_str().unwrap();
        let n = w["n"].as_u64().unwrap() as usize;
        let sym = w["symmetric"].as_bool().unwrap();
        let win = Window::new(window_kind(name), n, sym).unwrap();
        let what = format!("{name} n={n} sym={sym}");
        let want = floats(&w["values"]);
        for (i, (a, b)) in win.values().iter().zip(&want).enumerate() {
            assert!((a - b).abs() <= 1e-15, "{what}[{i}]: {a} vs {b}");
        }
        assert_eq!(win.len(), want.len(), "{what}");
        assert_close(
            &what,
            &[win.coherent_gain()],
            &[w["coherent_gain"].as_f64().unwrap()],
        );
        assert_close(
            &what,
            &[win.enbw_bins()],
            &[w["enbw_bins"].as_f64().unwrap()],
        );
    }
}

#[test]
fn real_record_psd_matches_scipy_on_every_channel_with_peak_near_181_6_hz() {
    let g = golden("operational_4ch_psd.json");
    let path = format!(
        "{}/tests/data/real/pyuff_operational_4ch/operational_4ch.wav",
        env!("CARGO_MANIFEST_DIR")
    );
    // Read with hound directly so this test does not depend on the io module's progress.
    let mut reader = hound::WavReader::open(&path).unwrap();
    let spec = reader.spec();
    assert_eq!(spec.channels, 4);
    let fs = spec.sample_rate as f64;
    assert_eq!(fs, g["sample_rate_hz"].as_f64().unwrap());
    let mut chans = vec![Vec::new(); 4];
    for (i, s) in reader.samples::<f32>().enumerate() {
        chans[i % 4].push(s.unwrap() as f64);
    }
    for case in g["cases"].as_array().unwrap() {
        let cfg = WelchConfig::new(case["nperseg"].as_u64().unwrap() as usize);
        for (c, want) in case["psd"].as_array().unwrap().iter().enumerate() {
            let p = welch(&chans[c], fs, &cfg).unwrap();
            assert_close(&format!("real ch{c}"), &p.values, &floats(want));
            // The known structural peak: the largest line between 150 and 250 Hz.
            let (i_max, _) = p
                .frequency_hz
                .iter()
                .zip(&p.values)
                .enumerate()
                .filter(|(_, (f, _))| (150.0..250.0).contains(*f))
                .max_by(|a, b| a.1.1.total_cmp(b.1.1))
                .unwrap();
            let f_peak = p.frequency_hz[i_max];
            assert!(
                (f_peak - 181.6).abs() <= p.settings.df_hz,
                "ch{c} peak at {f_peak} Hz"
            );
        }
    }
}

#[test]
fn golden_correlation_matches_numpy_in_each_normalization() {
    let g = golden("spectral.json");
    let (fs, x, y) = (g["fs"].as_f64().unwrap(), floats(&g["x"]), floats(&g["y"]));
    let cases = g["correlation"].as_array().unwrap();
    assert_eq!(cases.len(), 12);
    for c in cases {
        let n = c["n"].as_u64().unwrap() as usize;
        let norm: Normalization = c["normalization"].as_str().unwrap().parse().unwrap();
        let demean = c["demean"].as_bool().unwrap();
        let what = format!("n={n} {norm} demean={demean}");
        let cfg = CorrelationConfig {
            normalization: norm,
            max_lag: None,
            keep_mean: !demean,
        };
        let lags: Vec<i64> = c["lags"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap())
            .collect();
        let auto_full = floats(&c["auto"]);
        let r = autocorrelation(&x[..n], fs, &cfg).unwrap();
        // The autocorrelation is returned for lags 0..=N-1; numpy's full output is symmetric.
        assert_eq!(r.lag, lags[n - 1..].to_vec());
        assert_close(&format!("auto {what}"), &r.values, &auto_full[n - 1..]);
        assert_close(&format!("auto {what} lag_s"), &r.lag_s[1..2], &[1.0 / fs]);
        let xc = cross_correlation(&x[..n], &y[..n], fs, &cfg).unwrap();
        assert_eq!(xc.lag, lags);
        assert_close(&format!("cross {what}"), &xc.values, &floats(&c["cross"]));
        // A max lag keeps the centre of the same result.
        let short = autocorrelation(
            &x[..n],
            fs,
            &CorrelationConfig {
                max_lag: Some(10),
                ..cfg
            },
        )
        .unwrap();
        assert_eq!(short.values, r.values[..11].to_vec());
    }
}

#[test]
fn golden_spectrogram_matches_scipy() {
    let g = golden("spectral.json");
    let (fs, x) = (g["fs"].as_f64().unwrap(), floats(&g["x"]));
    for c in g["spectrogram"].as_array().unwrap() {
        let nperseg = c["nperseg"].as_u64().unwrap() as usize;
        let cfg = WelchConfig {
            nperseg,
            // scipy.signal.spectrogram's default overlap is nperseg // 8.
            noverlap: Some(c["noverlap"].as_u64().map_or(nperseg / 8, |v| v as usize)),
            nfft: c["nfft"].as_u64().map(|v| v as usize),
            window: window_kind(c["window"].as_str().unwrap()),
            detrend: c["detrend"].as_str().unwrap().parse().unwrap(),
            scaling: c["scaling"].as_str().unwrap().parse().unwrap(),
            ..WelchConfig::new(nperseg)
        };
        let what = format!("spectrogram {} nperseg={nperseg}", cfg.window);
        let s = spectrogram(&x, fs, &cfg).unwrap();
        assert_close(&what, &s.time_s, &floats(&c["time_s"]));
        assert_close(&what, &s.frequency_hz, &floats(&c["frequency_hz"]));
        let rows = c["power"].as_array().unwrap();
        assert_eq!(s.power.len(), rows.len(), "{what}");
        for (k, (got, want)) in s.power.iter().zip(rows).enumerate() {
            assert_close(&format!("{what} row {k}"), got, &floats(want));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Properties
// ---------------------------------------------------------------------------------------------

mod properties {
    use super::*;
    use modalkit::spectral::{Precision, WelchAnalyzer};
    use proptest::prelude::*;

    const WINDOWS: [WindowKind; 7] = [
        WindowKind::Rect,
        WindowKind::Hann,
        WindowKind::Hamming,
        WindowKind::Blackman,
        WindowKind::BlackmanHarris,
        WindowKind::FlatTop,
        WindowKind::Tukey { alpha: 0.3 },
    ];

    fn signal(len: usize) -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-10.0f64..10.0, len)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Parseval. Exact condition: rectangular window, noverlap = 0 and N a multiple of
        /// nperseg (every sample in exactly one segment), any nfft >= nperseg, density scaling,
        /// one-sided. Then sum_m P[m] df = (1/N) sum_n x_d[n]^2, with x_d the signal detrended
        /// segment by segment (for `none`, the signal itself; for `constant`, the mean of the
        /// segment variances).
        #[test]
        fn parseval_rect_full_coverage(
            nperseg in 2usize..40, k in 1usize..6, pad in 0usize..9,
            detrend_i in 0usize..3, seed_signal in signal(240),
        ) {
            let n = nperseg * k;
            let x = &seed_signal[..n.min(seed_signal.len())];
            prop_assume!(x.len() == n);
            let detrend = [Detrend::None, Detrend::Constant, Detrend::Linear][detrend_i];
            let cfg = WelchConfig {
                noverlap: Some(0),
                nfft: Some(nperseg + pad),
                window: WindowKind::Rect,
                detrend,
                ..WelchConfig::new(nperseg)
            };
            let fs = 37.5;
            let p = welch(x, fs, &cfg).unwrap();
            let power: f64 = p.values.iter().sum::<f64>() * p.settings.df_hz;
            let mean_square: f64 = x
                .chunks(nperseg)
                .map(|seg| modalkit::prep::detrend(seg, detrend).iter().map(|v| v * v).sum::<f64>())
                .sum::<f64>() / n as f64;
            prop_assert!((power - mean_square).abs() <= 1e-10 * mean_square.max(1e-300),
                "sum P df = {power}, mean square = {mean_square}");
        }

        /// A sine of amplitude A centred on a line reads A^2/2 in `spectrum` scaling, for every
        /// periodic cosine-sum window (rect to flat top: their DFT vanishes beyond the main lobe,
        /// so the negative-frequency image leaks nothing into the line). Tukey is not a cosine
        /// sum; its far sidelobes leak about 1e-3 here, so it is left out.
        #[test]
        fn sine_reads_half_amplitude_squared(
            amp in 0.01f64..100.0, phase in 0.0f64..6.3, line in 6usize..26,
            w in 0usize..6, segments in 1usize..4,
        ) {
            let nperseg = 64;
            let x: Vec<f64> = (0..nperseg * segments)
                .map(|n| amp * (2.0 * std::f64::consts::PI * line as f64 * n as f64 / nperseg as f64 + phase).sin())
                .collect();
            let cfg = WelchConfig {
                window: WINDOWS[w],
                scaling: Scaling::Spectrum,
                ..WelchConfig::new(nperseg)
            };
            let p = welch(&x, 1000.0, &cfg).unwrap();
            let want = amp * amp / 2.0;
            prop_assert!((p.values[line] - want).abs() <= 1e-9 * want,
                "{}: line {line} reads {} for A^2/2 = {want}", WINDOWS[w], p.values[line]);
        }

        /// The cross spectrum is linear in its second argument and conjugate-linear in its
        /// first (every detrend is a linear map).
        #[test]
        fn csd_is_linear(
            x in signal(300), y in signal(300), z in signal(300),
            a in -3.0f64..3.0, b in -3.0f64..3.0, detrend_i in 0usize..3, w in 0usize..7,
        ) {
            let cfg = WelchConfig {
                window: WINDOWS[w],
                detrend: [Detrend::None, Detrend::Constant, Detrend::Linear][detrend_i],
                ..WelchConfig::new(50)
            };
            let comb: Vec<f64> = y.iter().zip(&z).map(|(p, q)| a * p + b * q).collect();
            let lhs = csd(&x, &comb, 1.0, &cfg).unwrap().values;
            let pxy = csd(&x, &y, 1.0, &cfg).unwrap().values;
            let pxz = csd(&x, &z, 1.0, &cfg).unwrap().values;
            let lhs2 = csd(&comb, &x, 1.0, &cfg).unwrap().values;
            let pyx = csd(&y, &x, 1.0, &cfg).unwrap().values;
            let pzx = csd(&z, &x, 1.0, &cfg).unwrap().values;
            let scale = pxy.iter().chain(&pxz).fold(0.0f64, |m, v| m.max(v.norm())) * (a.abs() + b.abs());
            for m in 0..lhs.len() {
                let rhs = pxy[m] * a + pxz[m] * b;
                prop_assert!((lhs[m] - rhs).norm() <= 1e-11 * scale.max(1e-300));
                let rhs2 = pyx[m] * a + pzx[m] * b;
                prop_assert!((lhs2[m] - rhs2).norm() <= 1e-11 * scale.max(1e-300));
            }
        }

        /// Streaming: any cut of the record into blocks, on any number of threads, gives
        /// bit-identical auto and cross spectra to one whole-record push on one thread, for
        /// mean and median averaging.
        #[test]
        fn streaming_any_blocks_is_bit_identical(
            x in signal(700), y in signal(700), cuts in prop::collection::vec(0usize..700, 0..12),
            nperseg in 8usize..120, overlap_frac in 0.0f64..0.95, median in any::<bool>(),
            pad in 0usize..7, threads in 1usize..4, batch in 1usize..9,
        ) {
            let cfg = WelchConfig {
                noverlap: Some(((nperseg as f64 * overlap_frac) as usize).min(nperseg - 1)),
                nfft: Some(nperseg + pad),
                average: if median { Average::Median } else { Average::Mean },
                detrend: Detrend::Linear,
                ..WelchConfig::new(nperseg)
            };
            let whole = {
                let mut a = WelchAnalyzer::new(512.0, 2, &cfg).unwrap().with_all_pairs().unwrap();
                a.push_channels(&[&x[..], &y[..]]).unwrap();
                a.finish().unwrap()
            };
            let mut cuts = cuts;
            cuts.push(0);
            cuts.push(x.len());
            cuts.sort_unstable();
            // Streamed on 1-3 threads in batches of 1-8 segments: still the same bits.
            let mut a = WelchAnalyzer::new(512.0, 2, &cfg)
                .unwrap()
                .with_all_pairs()
                .unwrap()
                .with_threads(threads)
                .with_batch(batch);
            for pair in cuts.windows(2) {
                a.push_channels(&[&x[pair[0]..pair[1]], &y[pair[0]..pair[1]]]).unwrap();
            }
            let streamed = a.finish().unwrap();
            prop_assert_eq!(&streamed, &whole);
            // Auto spectra only (the threads then pass |X|^2, not the spectra), pushed as
            // already checked: the same bits.
            let mut auto = WelchAnalyzer::new(512.0, 2, &cfg)
                .unwrap()
                .with_threads(threads)
                .with_batch(batch);
            for pair in cuts.windows(2) {
                auto.push_finite_channels(&[&x[pair[0]..pair[1]], &y[pair[0]..pair[1]]]).unwrap();
            }
            prop_assert_eq!(&auto.finish().unwrap().auto, &whole.auto);
            // And the whole-slice functions agree with the analyzer.
            prop_assert_eq!(&welch(&x, 512.0, &cfg).unwrap().values, &whole.auto[0]);
            prop_assert_eq!(&csd(&x, &y, 512.0, &cfg).unwrap().values, &whole.cross[0]);
        }

        /// The single-precision auto spectra (two segments per complex FFT, an odd one carried
        /// from push to push): any cut into blocks, on any number of threads, gives the bits of
        /// one whole-record push; and they are the double-precision spectra to 1e-5 relative
        /// on every line above 1e-2 of the largest, and within 1e-6 of the largest on all.
        #[test]
        fn streaming_f32_any_blocks_is_bit_identical(
            x in signal(700), y in signal(700), cuts in prop::collection::vec(0usize..700, 0..12),
            nperseg in 8usize..120, overlap_frac in 0.0f64..0.95, pad in 0usize..7,
            threads in 1usize..4, batch in 1usize..9, detrend in 0usize..3,
        ) {
            let cfg = WelchConfig {
                noverlap: Some(((nperseg as f64 * overlap_frac) as usize).min(nperseg - 1)),
                nfft: Some(nperseg + pad),
                detrend: [Detrend::None, Detrend::Constant, Detrend::Linear][detrend],
                ..WelchConfig::new(nperseg)
            };
            let run = |precision: Precision, threads: usize, cuts: &[usize]| {
                let mut a = WelchAnalyzer::new(512.0, 2, &cfg)
                    .unwrap()
                    .with_precision(precision)
                    .with_threads(threads)
                    .with_batch(batch);
                for pair in cuts.windows(2) {
                    a.push_channels(&[&x[pair[0]..pair[1]], &y[pair[0]..pair[1]]]).unwrap();
                }
                a.finish().unwrap()
            };
            let mut cuts = cuts;
            cuts.push(0);
            cuts.push(x.len());
            cuts.sort_unstable();
            let whole = run(Precision::F32, 1, &[0, x.len()]);
            prop_assert_eq!(&run(Precision::F32, threads, &cuts), &whole);
            let double = run(Precision::F64, 1, &[0, x.len()]);
            for (s, d) in whole.auto.iter().zip(&double.auto) {
                let max = d.iter().cloned().fold(0.0, f64::max);
                for (a, b) in s.iter().zip(d) {
                    prop_assert!((a - b).abs() <= 1e-6 * max, "{} vs {} (max {})", a, b, max);
                    if *b > 1e-2 * max {
                        prop_assert!((a - b).abs() <= 1e-5 * b, "{} vs {}", a, b);
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Textbook: white noise through an SDOF (eq 4.103, Example 4.6)
// ---------------------------------------------------------------------------------------------

/// Gaussian white noise of unit variance from a fixed seed (Box-Muller on PCG64).
fn white_noise(n: usize, seed: u64) -> Vec<f64> {
    use rand_core::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut uniform = || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    (0..n)
        .map(|_| {
            let (u1, u2) = (uniform(), uniform());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

/// Response x of m x'' + c x' + k x = f to a force held constant over each sample step (exact
/// zero-order-hold discretization of the state equation; underdamped).
fn sdof_response(m: f64, c: f64, k: f64, fs: f64, force: &[f64]) -> Vec<f64> {
    let dt = 1.0 / fs;
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let sigma = zeta * wn;
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let (s, co, e) = ((wd * dt).sin(), (wd * dt).cos(), (-sigma * dt).exp());
    // Ad = exp(A dt) for A = [[0, 1], [-k/m, -c/m]].
    let a00 = e * (co + sigma / wd * s);
    let a01 = e * s / wd;
    let a10 = -e * wn * wn / wd * s;
    let a11 = e * (co - sigma / wd * s);
    // Bd = A^-1 (Ad - I) B with B = [0, 1/m] and A^-1 = [[-c/k, -m/k], [1, 0]].
    let b0 = -c / k * (a01 / m) - (a11 - 1.0) / k;
    let b1 = a01 / m;
    let (mut x, mut v) = (0.0, 0.0);
    force
        .iter()
        .map(|&f| {
            let out = x;
            let xn = a00 * x + a01 * v + b0 * f;
            v = a10 * x + a11 * v + b1 * f;
            x = xn;
            out
        })
        .collect()
}

#[test]
fn textbook_eq_4_103_and_example_4_6_white_noise_through_sdof() {
    // Example 4.6 (oracle values): m = 1, k = 4, c = 0.5, so w_n = 2 rad/s, zeta = 0.125.
    let (m, k, c) = (1.0, 4.0, 0.5);
    let fs = 20.0; // 63 samples per natural period: the hold distorts |H| by < 0.1 %
    let sigma_f = 3.0;
    let n = 1 << 18;
    let force: Vec<f64> = white_noise(n, 46).iter().map(|v| sigma_f * v).collect();
    let x = sdof_response(m, c, k, fs, &force);

    // Sampled white noise of variance sigma^2 spreads over 0..fs/2: one-sided per Hz
    // G_ff = 2 sigma^2 / fs. The textbook's two-sided per rad/s S0 follows from G = 4 pi S:
    // S0 = G_ff / (4 pi) = sigma^2 / (2 pi fs).
    let g_ff_true = 2.0 * sigma_f * sigma_f / fs;
    let s0 = g_ff_true / (4.0 * std::f64::consts::PI);
    // Example 4.6: E[x^2] = pi S0 / (k c).
    let ex2 = std::f64::consts::PI * s0 / (k * c);
    let var_x = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
    assert!(
        (var_x / ex2 - 1.0).abs() < 0.06,
        "E[x^2] {var_x} vs pi S0/(kc) {ex2}"
    );

    let cfg = WelchConfig::new(2048);
    let gff = welch(&force, fs, &cfg).unwrap();
    let gxx = welch(&x, fs, &cfg).unwrap();
    // The force PSD is flat at 2 sigma^2 / fs (mean over all lines but DC).
    let mean_gff = gff.values[1..].iter().sum::<f64>() / (gff.values.len() - 1) as f64;
    assert!(
        (mean_gff / g_ff_true - 1.0).abs() < 0.02,
        "G_ff {mean_gff} vs {g_ff_true}"
    );
    // The PSD integrates to the mean square (Hann, many averages: to within a few %).
    let integral = gxx.values.iter().sum::<f64>() * gxx.settings.df_hz;
    assert!(
        (integral / ex2 - 1.0).abs() < 0.06,
        "int G_xx df {integral} vs {ex2}"
    );

    // Eq 4.103: S_xx = |H|^2 S_ff (the same relation holds for one-sided per-Hz G), checked
    // line by line across the resonance (f_n = 0.318 Hz) where the response dominates.
    let h2 = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        1.0 / ((k - m * w * w).powi(2) + (c * w).powi(2))
    };
    let mut ratios = Vec::new();
    for (i, &f) in gxx.frequency_hz.iter().enumerate() {
        if (0.1..0.6).contains(&f) {
            ratios.push(gxx.values[i] / (h2(f) * gff.values[i]));
        }
    }
    assert!(ratios.len() > 40);
    let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        (mean_ratio - 1.0).abs() < 0.03,
        "mean G_xx / (|H|^2 G_ff) = {mean_ratio}"
    );
    assert!(
        ratios.iter().all(|r| (r - 1.0).abs() < 0.15),
        "line ratios {ratios:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Commands (the real binary in a temporary directory)
// ---------------------------------------------------------------------------------------------

mod commands {
    use super::*;
    use crate::common::{json_ok, modalkit_in};
    use std::path::Path;

    fn real_wav() -> String {
        format!(
            "{}/tests/data/real/pyuff_operational_4ch/operational_4ch.wav",
            env!("CARGO_MANIFEST_DIR")
        )
    }

    /// A CSV with a time column: 2 channels in g and N, 2000 samples at 500 Hz.
    fn write_csv(dir: &Path) -> std::path::PathBuf {
        let mut text = String::from("# sample_rate: 500\ntime[s],acc[g],force[N]\n");
        for n in 0..2000 {
            let t = n as f64 / 500.0;
            let a = (2.0 * std::f64::consts::PI * 40.0 * t).sin() + 0.1 * ((n * 7) % 13) as f64;
            let f = 3.0 * (2.0 * std::f64::consts::PI * 90.0 * t).cos();
            text.push_str(&format!("{t},{a},{f}\n"));
        }
        let p = dir.join("two.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn psd_json_matches_scipy_on_the_real_record_and_states_its_settings() {
        let dir = tempfile::tempdir().unwrap();
        let wav = real_wav();
        let doc = json_ok(&modalkit_in(
            &[
                "psd",
                &wav,
                "--channel",
                "2",
                "--nperseg",
                "4096",
                "--units",
                "m/s^2,m/s^2,m/s^2,m/s^2",
                "--json",
                // scipy's golden is double precision; the float32 WAV would get f32 FFTs by
                // default (see `f32_ffts_match_f64_on_the_real_record`).
                "--precision",
                "f64",
            ],
            dir.path(),
        ));
        assert_eq!(doc["settings"]["precision"], "f64");
        assert_eq!(doc["schema_version"], 1);
        assert_eq!(doc["command"], "psd");
        assert_eq!(doc["input"]["sha256"].as_str().unwrap().len(), 64);
        let st = &doc["settings"];
        for key in [
            "window", "nperseg", "noverlap", "nfft", "detrend", "scaling", "averages", "df_hz",
            "enbw_hz",
        ] {
            assert!(!st[key].is_null(), "settings.{key} missing");
        }
        assert_eq!(st["window"], "hann");
        assert_eq!(st["nperseg"], 4096);
        assert_eq!(st["noverlap"], 2048);
        assert_eq!(st["averages"], (222_400 - 2048) / 2048);
        assert_eq!(doc["unit"], "(m/s^2)^2/Hz");
        assert!(doc["warnings"].is_array());
        let g = golden("operational_4ch_psd.json");
        let case = &g["cases"][0];
        assert_eq!(case["nperseg"], 4096);
        assert_close(
            "cli psd ch2",
            &floats(&doc["psd"]),
            &floats(&case["psd"][1]),
        );
        assert_close(
            "cli frequency",
            &floats(&doc["frequency_hz"]),
            &floats(&case["frequency_hz"]),
        );
    }

    /// `--precision auto` on a float32 WAV transforms in single precision (and says so); the
    /// result is the double-precision one to 1e-5 relative: on every PSD line above 1e-8 of the
    /// largest, and on every spectrogram cell above 1e-3 of its row's largest (a single
    /// periodogram has no averaging, so its weakest cells sit nearer the f32 rounding floor);
    /// every cell is within 1e-6 of its row's largest (2.8e-7 seen: a few f32 ulps). A CSV
    /// (text: its precision is not known) stays in double precision.
    #[test]
    fn f32_ffts_match_f64_on_the_real_record() {
        let dir = tempfile::tempdir().unwrap();
        let wav = real_wav();
        let psd = |p: &str| {
            json_ok(&modalkit_in(
                &["psd", &wav, "--json", "--precision", p],
                dir.path(),
            ))
        };
        let (single, double) = (psd("auto"), psd("f64"));
        assert_eq!(single["settings"]["precision"], "f32");
        assert_eq!(double["settings"]["precision"], "f64");
        let chans = |d: &Value| d["channels"].as_array().unwrap().clone();
        let mut worst = 0.0f64;
        for (a, b) in chans(&single).iter().zip(&chans(&double)) {
            let (a, b) = (floats(&a["psd"]), floats(&b["psd"]));
            let max = b.iter().cloned().fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                if *y > 1e-8 * max {
                    worst = worst.max((x - y).abs() / y);
                }
            }
        }
        assert!(worst < 1e-5, "psd: f32 vs f64 max relative {worst:e}");
        assert!(worst > 0.0, "the f32 path must really be single precision");

        let sg = |p: &str| {
            json_ok(&modalkit_in(
                &[
                    "spectrogram",
                    &wav,
                    "--channel",
                    "2",
                    "--nperseg",
                    "4096",
                    "--json",
                    "--precision",
                    p,
                ],
                dir.path(),
            ))
        };
        let (single, double) = (sg("auto"), sg("f64"));
        assert_eq!(single["settings"]["precision"], "f32");
        let rows = |d: &Value| d["power"].as_array().unwrap().clone();
        let (mut rel, mut abs) = (0.0f64, 0.0f64);
        for (a, b) in rows(&single).iter().zip(&rows(&double)) {
            let (a, b) = (floats(a), floats(b));
            let max = b.iter().cloned().fold(0.0, f64::max);
            for (x, y) in a.iter().zip(&b) {
                abs = abs.max((x - y).abs() / max);
                if *y > 1e-3 * max {
                    rel = rel.max((x - y).abs() / y);
                }
            }
        }
        assert!(rel < 1e-5, "spectrogram: f32 vs f64 max relative {rel:e}");
        assert!(
            abs < 1e-6,
            "spectrogram: f32 vs f64 max error / row max {abs:e}"
        );

        let csv = format!(
            "{}/tests/data/real/vtb_analyzer_impact/case1_time.csv",
            env!("CARGO_MANIFEST_DIR")
        );
        let doc = json_ok(&modalkit_in(&["psd", &csv, "--json"], dir.path()));
        assert_eq!(doc["settings"]["precision"], "f64");
    }

    /// The JSON envelope's sha256 is taken from the same read as the samples: it must still be
    /// the digest of the whole file, including a chunk after the WAV's data.
    #[test]
    fn json_sha256_is_of_the_whole_file_with_bytes_after_the_data() {
        use sha2::{Digest, Sha256};
        let dir = tempfile::tempdir().unwrap();
        let mut bytes = std::fs::read(real_wav()).unwrap();
        bytes.extend_from_slice(b"LIST\x04\x00\x00\x00abcd");
        let path = dir.path().join("tail.wav");
        std::fs::write(&path, &bytes).unwrap();
        let want: String = Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let path = path.to_str().unwrap();
        for args in [
            vec!["psd", path, "--json", "--nperseg", "1024"],
            vec!["spectrogram", path, "--channel", "1", "--json"],
        ] {
            let doc = json_ok(&modalkit_in(&args, dir.path()));
            assert_eq!(doc["input"]["sha256"], want.as_str(), "{}", args[0]);
            assert_eq!(doc["input"]["path"], path);
        }
    }

    #[test]
    fn psd_all_channels_csv_and_plot_outputs() {
        let dir = tempfile::tempdir().unwrap();
        let csv = write_csv(dir.path());
        let csv = csv.to_str().unwrap();
        let doc = json_ok(&modalkit_in(
            &[
                "psd",
                csv,
                "--json",
                "--out",
                "p.csv",
                "--plot",
                "p.svg",
                "--cross",
                "--scaling",
                "spectrum",
                "--window",
                "flattop",
                "--nperseg",
                "500",
            ],
            dir.path(),
        ));
        let chans = doc["channels"].as_array().unwrap();
        assert_eq!(chans.len(), 2);
        assert_eq!(chans[0]["unit"], "g^2");
        assert_eq!(chans[1]["unit"], "N^2");
        assert!(doc["psd"].is_null(), "several channels: psd per channel");
        // Flat top, spectrum scaling: the 90 Hz cosine of amplitude 3 reads 3^2/2 = 4.5 N^2.
        let f = floats(&doc["frequency_hz"]);
        let p = floats(&chans[1]["psd"]);
        let i90 = f.iter().position(|&v| (v - 90.0).abs() < 1e-9).unwrap();
        assert!((p[i90] - 4.5).abs() < 1e-9 * 4.5, "{}", p[i90]);
        assert_eq!(doc["cross"][0]["x"], "acc");
        assert_eq!(doc["cross"][0]["unit"], "g*N");
        let table = std::fs::read_to_string(dir.path().join("p.csv")).unwrap();
        assert!(table.starts_with("# modalkit psd: window=flattop nperseg=500"));
        assert!(table.lines().nth(1).unwrap() == "frequency_hz,acc[g^2],force[N^2]");
        assert_eq!(table.lines().count(), 2 + f.len());
        let svg = std::fs::read_to_string(dir.path().join("p.svg")).unwrap();
        assert!(svg.contains("frequency [Hz]") && svg.contains("power spectrum [g^2]"));
        // Outputs are not overwritten without --force.
        let again = modalkit_in(&["psd", csv, "--out", "p.csv"], dir.path());
        assert_eq!(again.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
    }

    #[test]
    fn psd_errors_name_the_problem_with_a_hint() {
        let dir = tempfile::tempdir().unwrap();
        let csv = write_csv(dir.path());
        let csv = csv.to_str().unwrap();
        let out = modalkit_in(&["psd", csv, "--channel", "accel"], dir.path());
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains("acc, force"),
            "{err}"
        );
        let out = modalkit_in(
            &["psd", csv, "--nperseg", "256", "--noverlap", "256"],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--noverlap 256 must be smaller") && err.contains("hint:"),
            "{err}"
        );
        let out = modalkit_in(&["psd", csv, "--window", "kaiser"], dir.path());
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        // A segment longer than the record is shortened, as scipy does, and said so.
        let doc = json_ok(&modalkit_in(
            &["psd", csv, "--nperseg", "5000", "--json"],
            dir.path(),
        ));
        assert_eq!(doc["settings"]["nperseg"], 2000);
        let codes: Vec<&str> = doc["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap())
            .collect();
        assert!(
            codes.contains(&"nperseg-reduced") && codes.contains(&"few-averages"),
            "{codes:?}"
        );
    }

    #[test]
    fn psd_reports_a_non_finite_sample_instead_of_a_nan_spectrum() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("nan.wav");
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: 1000,
            bits_per_sample: 32,
            sample_format: hound::SampleFormat::Float,
        };
        let mut w = hound::WavWriter::create(&path, spec).unwrap();
        for n in 0..200_000 {
            // past the first streaming block, so the error comes from the analysing thread
            w.write_sample(if n == 150_000 {
                f32::NAN
            } else {
                (n as f32 * 0.01).sin()
            })
            .unwrap();
        }
        w.finalize().unwrap();
        let out = modalkit_in(&["psd", path.to_str().unwrap(), "--json"], dir.path());
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.starts_with("error: ") && err.contains("150000") && err.contains("ch1"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }

    #[test]
    fn autocorr_json_fields_and_values() {
        let dir = tempfile::tempdir().unwrap();
        let csv = write_csv(dir.path());
        let csv = csv.to_str().unwrap();
        let doc = json_ok(&modalkit_in(
            &[
                "autocorr",
                csv,
                "--channel",
                "force",
                "--normalization",
                "coeff",
                "--max-lag",
                "0.1",
                "--json",
                "--plot",
                "a.svg",
                "--out",
                "a.csv",
            ],
            dir.path(),
        ));
        assert_eq!(doc["command"], "autocorr");
        assert_eq!(doc["settings"]["normalization"], "coeff");
        assert_eq!(doc["settings"]["max_lag_s"], 0.1);
        let lag = floats(&doc["lag_s"]);
        let r = floats(&doc["autocorrelation"]);
        assert_eq!(lag.len(), 51);
        assert_eq!(r.len(), 51);
        assert!((r[0] - 1.0).abs() < 1e-12);
        // A 90 Hz cosine: R[k] = cos(2 pi 90 k / fs) (N - k)/N for coeff normalization of a
        // zero-mean whole-cycle record; at one period (k = 50/9 is not whole) check lag 25.
        let k = 25usize;
        let want = (2.0 * std::f64::consts::PI * 90.0 * k as f64 / 500.0).cos() * (2000 - k) as f64
            / 2000.0;
        assert!((r[k] - want).abs() < 1e-3, "{} vs {want}", r[k]);
        assert!(dir.path().join("a.svg").exists() && dir.path().join("a.csv").exists());
    }

    #[test]
    fn spectrogram_json_centre_times_and_heat_map() {
        let dir = tempfile::tempdir().unwrap();
        let csv = write_csv(dir.path());
        let csv = csv.to_str().unwrap();
        let doc = json_ok(&modalkit_in(
            &[
                "spectrogram",
                csv,
                "--channel",
                "acc",
                "--nperseg",
                "200",
                "--noverlap",
                "50",
                "--json",
                "--plot",
                "s.svg",
            ],
            dir.path(),
        ));
        assert_eq!(doc["command"], "spectrogram");
        let t = floats(&doc["time_s"]);
        // centres (100 + 150 k) / 500 s
        assert_eq!(t.len(), (2000 - 50) / 150);
        assert!((t[0] - 0.2).abs() < 1e-12 && (t[1] - 0.5).abs() < 1e-12);
        let power = doc["power"].as_array().unwrap();
        assert_eq!(power.len(), t.len());
        assert_eq!(floats(&doc["frequency_hz"]).len(), 101);
        assert_eq!(doc["unit"], "g^2/Hz");
        let svg = std::fs::read_to_string(dir.path().join("s.svg")).unwrap();
        assert!(svg.contains("time [s]") && svg.contains("dB re 1 g^2/Hz"));
        let several = modalkit_in(&["spectrogram", csv, "--channel", "1,2"], dir.path());
        assert_eq!(several.status.code(), Some(2));
    }
}
