//! The textbook's worked examples (Downey, *Vibration Mechanics*) as named tests, against the
//! printed answers (tolerance = half a unit in the last printed digit) and the independently
//! verified values of `shared/reference/textbook-oracles.md`, with the errata corrected.
//! Tests marked DERIVED check values the textbook implies but does not print.

use std::f64::consts::PI;

use modalkit::model::synth::{DoubleHit, HammerTest, ResponseKind, forced_response, hammer};
use modalkit::model::{
    self, displacement_transmissibility, force_transmissibility, normalized_amplitude,
    zeta_from_log_decrement,
};
use modalkit::model::{DampingCase, Mdof, Sdof, ShapeNormalization};
use modalkit::model::{
    cantilever_tip_stiffness, fixed_fixed_column_stiffness, shear_building, spring_mass_chain,
    storey_stiffness,
};

/// |a - b| <= half a unit of the last printed decimal place.
fn printed(value: f64, stated: f64, decimals: i32) -> bool {
    (value - stated).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
}

fn assert_printed(what: &str, value: f64, stated: f64, decimals: i32) {
    assert!(
        printed(value, stated, decimals),
        "{what}: computed {value}, textbook prints {stated} ({decimals} decimals)"
    );
}

/// The textbook truncates some values: |a - b| below one unit of the last printed decimal.
fn assert_truncated(what: &str, value: f64, stated: f64, decimals: i32) {
    assert!(
        (value - stated).abs() < 10f64.powi(-decimals),
        "{what}: computed {value}, textbook prints (truncated) {stated}"
    );
}

fn assert_close(what: &str, value: f64, expected: f64, rel: f64) {
    assert!(
        (value - expected).abs() <= rel * expected.abs().max(1e-300),
        "{what}: computed {value}, expected {expected} (relative tolerance {rel})"
    );
}

fn assert_vec(what: &str, value: &[f64], stated: &[f64], decimals: i32) {
    assert_eq!(value.len(), stated.len(), "{what}");
    for (i, (v, s)) in value.iter().zip(stated).enumerate() {
        assert_printed(&format!("{what}[{i}]"), *v, *s, decimals);
    }
}

#[test]
fn textbook_example_2_1_suspension_stiffness() {
    // m = 300 kg, w_n = 10 rad/s: k = m w_n^2 = 30 kN/m.
    let s = Sdof::from_natural_frequency(10.0 / (2.0 * PI), 0.0, 300.0).unwrap();
    assert_close("k", s.stiffness_n_per_m, 30_000.0, 1e-12);
}

#[test]
fn textbook_example_2_2_natural_frequency_and_amplitude() {
    let s = Sdof::new(49.2e-3, 857.8, 0.0).unwrap();
    assert_printed("w_n", s.omega_n(), 132.0, 0);
    assert_printed("f_n", s.natural_frequency_hz(), 21.0, 0);
    assert_printed("T", s.period_s(), 0.0476, 4);
    assert_close("w_n verified", s.omega_n(), 132.0415, 1e-6);
    assert_close("f_n verified", s.natural_frequency_hz(), 21.0151, 1e-5);
    assert_close("T verified", s.period_s(), 0.047585, 1e-5);
    let (a, phi) = s.free_amplitude_phase(0.01, 0.0).unwrap();
    assert_close("A", a, 0.01, 1e-12);
    // v0 = 0: phi = +pi/2 by atan2 (erratum 4); the maximum is where sin = +-1 (erratum 3).
    assert_close("phi", phi, PI / 2.0, 1e-12);
    let peak = s.free_response(0.01, 0.0, s.period_s()).displacement;
    assert_close("x(T) = x0", peak, 0.01, 1e-9);
}

#[test]
fn textbook_example_2_5_percent_damping() {
    let s = Sdof::new(49.2e-3, 857.8, 7.8).unwrap();
    assert_printed("c_cr", s.critical_damping(), 12.993, 3);
    assert_printed("zeta", s.zeta(), 0.600, 3);
    assert_printed("w_d", s.omega_d(), 105.6, 1);
    assert_printed("f_d", s.damped_frequency_hz(), 16.81, 2);
    assert_close("c_cr verified", s.critical_damping(), 12.99288, 1e-6);
    assert_close("zeta verified", s.zeta(), 0.600329, 1e-6);
    assert_close("w_d verified", s.omega_d(), 105.6006, 1e-6);
}

#[test]
fn textbook_example_2_6_damping_case() {
    let s = Sdof::new(1.0, 10.0, 2.0).unwrap();
    assert_printed("w_n", s.omega_n(), 3.16, 2);
    assert_printed("zeta", s.zeta(), 0.316, 3);
    assert_close("w_d", s.omega_d(), 3.0, 1e-12);
    assert_eq!(s.damping_case(), DampingCase::Underdamped);
}

#[test]
fn textbook_example_2_9_log_decrement_and_c_from_zeta() {
    // Troughs x1 = -9.5 mm at t = 1 s and x4 = -1.8 mm at t = 6 s, n = 3 cycles.
    let delta = (-9.5f64 / -1.8).ln() / 3.0;
    assert_close("delta verified", delta, 0.554502, 1e-5);
    // The text prints 0.554 (truncated): within one unit of the third decimal.
    assert!((delta - 0.554).abs() < 1e-3);
    let zeta = zeta_from_log_decrement(delta);
    assert_printed("zeta", zeta, 0.0879, 4);
    assert_close("zeta verified", zeta, 0.0879100, 1e-5);
    // c from zeta (eq 2.149).
    let s = Sdof::with_zeta(3.0, 43.0, zeta).unwrap();
    assert_printed("c", s.damping_kg_per_s, 2.0, 1);
    assert_close("c verified", s.damping_kg_per_s, 1.99693, 1e-5);
    // Peak times give T_d = 5/3 s; the model's T_d agrees within 0.1 %.
    let wd_peaks = 2.0 * PI / (5.0 / 3.0);
    assert_close("w_d from peaks vs model", s.omega_d(), wd_peaks, 1e-3);
    assert_close("w_d model", s.omega_d(), 3.7713, 1e-4);
}

#[test]
fn textbook_example_2_10_torsional_damping() {
    let (j, k_theta) = (12.0, 800.0);
    let delta = (0.06f64 / 0.018).ln() / 4.0;
    assert_printed("delta", delta, 0.301, 3);
    let zeta = zeta_from_log_decrement(delta);
    // 0.0479 in the text comes from rounding delta first: 0.2 % tolerance (oracles §3).
    assert_close("zeta", zeta, 0.0479, 2e-3);
    assert_close("zeta verified", zeta, 0.0478497, 1e-5);
    let s = Sdof::with_zeta(j, k_theta, zeta).unwrap();
    assert_printed("w_n", s.omega_n(), 8.16, 2);
    // c_theta = 2 zeta J w_n (eq 2.156) is the damping coefficient of the J, k_theta oscillator.
    assert_close("c_theta", s.damping_kg_per_s, 9.38, 2e-3);
    assert_close("c_theta verified", s.damping_kg_per_s, 9.37658, 1e-5);
    assert_close(
        "c_theta formula",
        s.damping_kg_per_s,
        2.0 * zeta * j * s.omega_n(),
        1e-12,
    );
}

#[test]
fn textbook_example_3_2_beats() {
    let s = Sdof::new(10.0, 500.0, 0.0).unwrap();
    let w = 8.162;
    assert_printed("w_n", s.omega_n(), 7.07, 2);
    let x = |t: f64| {
        s.forced_harmonic_response(100.0, w, 0.0, 0.0, 0.0, t)
            .displacement
    };
    assert_close("x(1)", x(1.0), 0.60687, 2e-5);
    assert_close("x(3)", x(3.0), -0.90889, 2e-5);
    // x(t) = 0.60175 (cos w_n t - cos w t): amplitude of the particular part.
    assert_close("X", s.harmonic_response(100.0, w).amplitude, 0.601748, 1e-5);
    let beat = 2.0 * PI / (w - s.omega_n()).abs();
    assert_close("beat period", beat, 5.759, 2e-4);
    assert_printed("beat period ~ 6 s", beat, 6.0, 0);
}

#[test]
fn textbook_example_3_3_corrected_sine_forcing() {
    // F = 10 sin 10t = 10 cos(10t - pi/2); k = 2000, m = 100.
    let s = Sdof::new(100.0, 2000.0, 0.0).unwrap();
    assert_close("w_n", s.omega_n(), 20f64.sqrt(), 1e-14);
    let x = |x0: f64, t: f64| {
        s.forced_harmonic_response(10.0, 10.0, -PI / 2.0, x0, 0.0, t)
            .displacement
    };
    // a) from rest: 2.79508 sin(4.472t) - 1.25 sin(10t) mm.
    assert_close("a) x(1)", x(0.0, 1.0) * 1e3, -2.0348, 1e-4);
    let expected_a = |t: f64| 2.79508e-3 * (s.omega_n() * t).sin() - 1.25e-3 * (10.0 * t).sin();
    for t in [0.3, 1.7, 4.0] {
        assert!((x(0.0, t) - expected_a(t)).abs() < 1e-8);
    }
    // b) x0 = 0.005 m adds +5.0 cos(4.472t) mm (erratum 8: the text prints 0.05).
    assert_close("b) x(1)", x(0.005, 1.0) * 1e3, -3.2245, 1e-4);
    for t in [0.3, 1.7, 4.0] {
        let added = x(0.005, t) - x(0.0, t);
        assert!((added - 0.005 * (s.omega_n() * t).cos()).abs() < 1e-12);
    }
}

#[test]
fn textbook_section_3_4_amplitude_table_corrected() {
    let r = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0];
    let table: [(f64, [f64; 9]); 4] = [
        (0.1, [1.00, 1.07, 1.32, 2.16, 5.00, 1.62, 0.78, 0.48, 0.33]),
        // Erratum 9: r = 0.5 prints 1.27; the correct value is 1.2649 (1.26).
        (0.25, [1.00, 1.06, 1.26, 1.74, 2.00, 1.19, 0.69, 0.45, 0.32]),
        (0.5, [1.00, 1.03, 1.11, 1.15, 1.00, 0.73, 0.51, 0.37, 0.28]),
        (0.7, [1.00, 1.00, 0.97, 0.88, 0.71, 0.54, 0.41, 0.31, 0.24]),
    ];
    for (zeta, row) in table {
        for (ri, stated) in r.iter().zip(row) {
            assert_printed(
                &format!("zeta {zeta}, r {ri}"),
                normalized_amplitude(*ri, zeta),
                stated,
                2,
            );
        }
    }
    assert_close(
        "corrected entry",
        normalized_amplitude(0.5, 0.25),
        1.2649,
        1e-4,
    );
    // Resonance: phase 90 degrees, the peak below w_n at sqrt(1 - 2 zeta^2) (eq 3.94).
    assert_close(
        "phase at r = 1",
        model::normalized_phase(1.0, 0.1),
        PI / 2.0,
        1e-14,
    );
    let rp = model::normalized_peak_ratio(0.1);
    let peak = normalized_amplitude(rp, 0.1);
    assert!(peak > normalized_amplitude(rp - 1e-4, 0.1));
    assert!(peak > normalized_amplitude(rp + 1e-4, 0.1));
    assert_eq!(model::normalized_peak_ratio(0.7072), 0.0);
}

#[test]
fn textbook_example_3_5_steady_state_amplitude() {
    // w_n = 132 rad/s, zeta = 0.0085, f0 = F0/m = 10 N/kg (m = 1 kg).
    let s = Sdof::from_natural_frequency(132.0 / (2.0 * PI), 0.0085, 1.0).unwrap();
    let x132 = s.harmonic_response(10.0, 132.0).amplitude;
    let x125 = s.harmonic_response(10.0, 125.0).amplitude;
    assert_printed("X(132)", x132, 0.034, 3);
    assert_close("X(132) verified", x132, 0.0337601, 1e-5);
    // The text truncates 0.00549 to 0.005 (erratum 10).
    assert_printed("X(125)", x125, 0.0055, 4);
    assert_close("X(125) verified", x125, 0.00549228, 1e-5);
    assert_close("drop", 1.0 - x125 / x132, 0.837, 1e-3);
}

#[test]
fn textbook_example_3_6_damping_for_amplitude_limit() {
    let c = model::damping_for_amplitude(100.0, 2000.0, 20.0, 6.3, 0.01).unwrap();
    assert_printed("c", c, 55.7, 1);
    assert_close("c verified", c, 55.6776, 1e-5);
    let s = Sdof::new(100.0, 2000.0, c).unwrap();
    assert_close(
        "X with that c",
        s.harmonic_response(20.0, 6.3).amplitude,
        0.01,
        1e-9,
    );
}

#[test]
fn textbook_example_3_7_car_on_rough_road() {
    let s = Sdof::new(1600.0, 300_000.0, 15_000.0).unwrap();
    let v = 50.0 / 3.6;
    let wb = 2.0 * PI * v / 3.0;
    let r = wb / s.omega_n();
    let y = 0.005;
    assert_close("v", v, 13.8889, 1e-5);
    assert_printed("w_b", wb, 29.08, 1); // printed 29.08 from the truncated v
    assert_close("w_b verified", wb, 29.0888, 1e-5);
    assert_printed("w_n", s.omega_n(), 13.69, 2);
    assert_printed("r", r, 2.124, 3);
    assert_printed("zeta", s.zeta(), 0.342, 3);
    let x = y * displacement_transmissibility(r, s.zeta());
    assert_printed("X", x, 0.0023, 4);
    assert_close("X verified", x, 2.3212e-3, 1e-4);
    // DERIVED: F_T = k Y r^2 X/Y = 3142.6 N.
    let ft = s.stiffness_n_per_m * y * force_transmissibility(r, s.zeta());
    assert_close("F_T derived", ft, 3142.6, 1e-4);
}

#[test]
fn textbook_example_3_9_force_transmissibility_derived() {
    let r = [0.5, 1.0, 2f64.sqrt(), 2.0, 3.0];
    for (zeta, expected) in [
        (0.1, [0.332, 5.099, 2.000, 1.423, 1.308]),
        (2.0, [0.262, 1.031, 2.000, 3.774, 7.514]),
    ] {
        for (ri, e) in r.iter().zip(expected) {
            assert_printed(
                &format!("F_T/kY zeta {zeta} r {ri}"),
                force_transmissibility(*ri, zeta),
                e,
                3,
            );
        }
    }
}

#[test]
fn textbook_example_4_2_double_impact_derived() {
    let s = Sdof::new(1.0, 4.0, 0.5).unwrap();
    assert_close("zeta", s.zeta(), 0.125, 1e-14);
    assert_close("w_d", s.omega_d(), 1.984313, 1e-6);
    // Impulses of 0.2 N s at t = 0 and 0.1 N s at t = 0.1 s (erratum 16: N s, not N).
    let x = |t: f64| {
        0.2 * s.impulse_response(t).displacement + 0.1 * s.impulse_response(t - 0.1).displacement
    };
    for (t, e) in [
        (0.05, 9.8596e-3),
        (0.1, 1.93784e-2),
        (0.5, 0.106979),
        (1.0, 0.111194),
        (2.0, -0.0634175),
        (5.0, -0.0181146),
    ] {
        assert_close(&format!("x({t})"), x(t), e, 2e-5);
    }
    let (t_max, x_max) = (0..20_000)
        .map(|i| i as f64 * 1e-4)
        .map(|t| (t, x(t)))
        .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    assert_close("max x", x_max, 0.124468, 1e-5);
    assert!((t_max - 0.7623).abs() < 2e-4, "t_max {t_max}");

    // The synthesized double hit (short half-sine pulses of the same impulses) reproduces it.
    let sys = Mdof::from_sdof(&s);
    let tp = 0.002;
    let fs = 1000.0;
    // A half-sine of peak P and duration T has impulse 2 P T / pi.
    let peak = 0.2 * PI / (2.0 * tp);
    let test = HammerTest {
        fs,
        hits: 1,
        peak_force_n: peak,
        amplitude_variation: 0.0,
        pulse_duration_s: tp,
        spacing_s: Some(6.0),
        spacing_jitter: 0.0,
        pre_trigger_s: 0.0,
        double_hit: Some(DoubleHit {
            hit: 0,
            delay_s: 0.1,
            ratio: 0.5,
        }),
        response_kind: ResponseKind::Displacement,
        ..HammerTest::default()
    };
    let rec = hammer(&sys, &test).unwrap();
    assert_eq!(rec.truth.hits[0].double_hit_start_s, Some(0.1));
    let disp = &rec.recording.channels[1].samples;
    // Pulses of 2 ms instead of Dirac impulses: about 1 ms of delay, below 0.2 % of the peak.
    for (t, e) in [(0.5, 0.106979), (1.0, 0.111194), (2.0, -0.0634175)] {
        let got = disp[(t * fs) as usize];
        let expected = x(t - tp / 2.0);
        assert!(
            (got - expected).abs() < 2e-4 * 0.124468,
            "t {t}: {got} vs {expected} ({e})"
        );
    }
}

#[test]
fn textbook_example_4_6_mean_square_white_noise() {
    let s = Sdof::new(1.0, 4.0, 0.5).unwrap();
    assert_close(
        "pi S0/(k c)",
        s.white_noise_mean_square(1.0),
        PI / 2.0,
        1e-14,
    );
    // Independent check: integrate |H(jw)|^2 over all w (two-sided, eq 4.111) numerically.
    // Substitute w = tan(u) to map 0..inf onto 0..pi/2 (composite Simpson).
    let n = 200_000;
    let du = (PI / 2.0) / n as f64;
    let f = |u: f64| {
        if u >= PI / 2.0 {
            return 0.0;
        }
        let w = u.tan();
        s.receptance(w).norm_sqr() / u.cos().powi(2)
    };
    let mut sum = f(0.0) + f(PI / 2.0);
    for i in 1..n {
        sum += f(i as f64 * du) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let integral = 2.0 * sum * du / 3.0;
    assert_close("integral |H|^2", integral, PI / 2.0, 1e-6);
    // One-sided per-Hz convention: G0 = 4 pi S0 gives the same mean square.
    assert_close(
        "one-sided",
        s.white_noise_mean_square_one_sided_hz(4.0 * PI),
        PI / 2.0,
        1e-14,
    );
}

#[test]
fn textbook_example_5_1_two_dof_free_response() {
    // m1 = 9, m2 = 1, k1 = 24, k2 = 3 (fixed-free), x1(0) = 1 mm.
    let sys = spring_mass_chain(&[9.0, 1.0], &[24.0, 3.0], None).unwrap();
    let modes = sys.modes().unwrap();
    assert_close("w1", modes.natural_frequency_rad_s[0], 2f64.sqrt(), 1e-12);
    assert_close("w2", modes.natural_frequency_rad_s[1], 2.0, 1e-12);
    let u1 = modes.shape(0, ShapeNormalization::MaxAbs);
    let u2 = modes.shape(1, ShapeNormalization::MaxAbs);
    assert!((u1[0] - 1.0 / 3.0).abs() < 1e-12 && (u1[1] - 1.0).abs() < 1e-12);
    assert!((u2[0] + 1.0 / 3.0).abs() < 1e-12 && (u2[1] - 1.0).abs() < 1e-12);
    let x = sys.free_response(&[1.0, 0.0], &[0.0, 0.0], 1.0).unwrap();
    assert_close("x1(1)", x[0], -0.130102, 1e-5);
    assert_close("x2(1)", x[1], 0.858136, 1e-5);
    // The closed form x1 = (cos sqrt2 t + cos 2t)/2, x2 = 3/2 (cos sqrt2 t - cos 2t).
    for t in [0.4, 2.5, 7.0] {
        let x = sys.free_response(&[1.0, 0.0], &[0.0, 0.0], t).unwrap();
        let r2 = 2f64.sqrt();
        assert!((x[0] - 0.5 * ((r2 * t).cos() + (2.0 * t).cos())).abs() < 1e-12);
        assert!((x[1] - 1.5 * ((r2 * t).cos() - (2.0 * t).cos())).abs() < 1e-12);
    }
}

#[test]
fn textbook_example_5_2_mode_shapes_and_node() {
    let sys = Mdof::parse("1,0;0,1", "2,-1;-1,2", None).unwrap();
    let modes = sys.modes().unwrap();
    assert_close("w1", modes.natural_frequency_rad_s[0], 1.0, 1e-12);
    assert_close("w2", modes.natural_frequency_rad_s[1], 3f64.sqrt(), 1e-12);
    let u1 = modes.shape(0, ShapeNormalization::MaxAbs);
    assert!((u1[0] - 1.0).abs() < 1e-12 && (u1[1] - 1.0).abs() < 1e-12);
    // [1, -1] up to sign; the convention makes the later of two equal magnitudes +1.
    let u2 = modes.shape(1, ShapeNormalization::MaxAbs);
    assert!((u2[0] + 1.0).abs() < 1e-12 && (u2[1] - 1.0).abs() < 1e-12);
    // The node sits at the middle of the centre spring: the two masses move oppositely equal.
    assert!((u2[0] + u2[1]).abs() < 1e-12);
}

#[test]
fn textbook_example_5_4_mass_normalized_stiffness_eigen() {
    let sys = Mdof::parse("9,0;0,1", "27,-3;-3,3", None).unwrap();
    let kt = sys.mass_normalized_stiffness().unwrap();
    for (i, j, e) in [(0, 0, 3.0), (0, 1, -1.0), (1, 0, -1.0), (1, 1, 3.0)] {
        assert_close("K~", kt[(i, j)], e, 1e-12);
    }
    let modes = sys.modes().unwrap();
    assert_close("lambda1", modes.eigenvalues[0], 2.0, 1e-12);
    assert_close("lambda2", modes.eigenvalues[1], 4.0, 1e-12);
    // u = M^-1/2 v: [0.24, 0.71], [-0.24, 0.71] (mass-normalized).
    assert_vec(
        "u1",
        &modes.shape(0, ShapeNormalization::Mass),
        &[0.24, 0.71],
        2,
    );
    assert_vec(
        "u2",
        &modes.shape(1, ShapeNormalization::Mass),
        &[-0.24, 0.71],
        2,
    );
    // v = M^1/2 u is the unit eigenvector of K~: [0.71, 0.71], [-0.71, 0.71].
    let v1: Vec<f64> = modes
        .shape(0, ShapeNormalization::Mass)
        .iter()
        .zip([3.0, 1.0])
        .map(|(u, s)| u * s)
        .collect();
    assert_vec("v1", &v1, &[0.71, 0.71], 2);
    assert_vec(
        "u1 max",
        &modes.shape(0, ShapeNormalization::MaxAbs),
        &[1.0 / 3.0, 1.0],
        9,
    );
    assert_vec(
        "u2 max",
        &modes.shape(1, ShapeNormalization::MaxAbs),
        &[-1.0 / 3.0, 1.0],
        9,
    );
}

#[test]
fn textbook_example_5_5_same_system_normalized_like_matlab() {
    let modes = Mdof::parse("9,0;0,1", "27,-3;-3,3", None)
        .unwrap()
        .modes()
        .unwrap();
    assert_printed("w1", modes.natural_frequency_rad_s[0], 1.41, 2);
    assert_printed("w2", modes.natural_frequency_rad_s[1], 2.0, 1);
    assert_vec(
        "u1",
        &modes.shape(0, ShapeNormalization::MaxAbs),
        &[0.333, 1.0],
        3,
    );
    assert_vec(
        "u2",
        &modes.shape(1, ShapeNormalization::MaxAbs),
        &[-0.333, 1.0],
        3,
    );
    // Erratum 26: the listing as written returns the mass-normalized u = [0.2357, 0.7071].
    assert_vec(
        "listing u1",
        &modes.shape(0, ShapeNormalization::Mass),
        &[0.2357, std::f64::consts::FRAC_1_SQRT_2], // printed 0.7071
        4,
    );
}

#[test]
fn textbook_example_5_7_free_free_aircraft_corrected_eigenvalues() {
    // M = m diag(1, 3, 1), K = (EI/l) [[3, -3, 0], [-3, 6, -3], [0, -3, 3]] with m = EI/l = 1.
    let sys = Mdof::parse("1,0,0;0,3,0;0,0,1", "3,-3,0;-3,6,-3;0,-3,3", None).unwrap();
    let kt = sys.mass_normalized_stiffness().unwrap();
    // K~ with the corrected prefactor EI/l (erratum 22).
    let s3 = 3f64.sqrt();
    let expected = [[3.0, -s3, 0.0], [-s3, 2.0, -s3], [0.0, -s3, 3.0]];
    for i in 0..3 {
        for j in 0..3 {
            assert!((kt[(i, j)] - expected[i][j]).abs() < 1e-12);
        }
    }
    let modes = sys.modes().unwrap();
    // Corrected: lambda = 0, 3, 5; w = 0, 1.7321, 2.2361 (the text prints sqrt 3, sqrt 5 as lambda).
    assert!(modes.rigid_body[0] && !modes.rigid_body[1]);
    assert_eq!(modes.eigenvalues[0], 0.0);
    assert_eq!(modes.natural_frequency_rad_s[0], 0.0);
    assert_eq!(modes.zeta[0], None);
    assert_close("lambda2", modes.eigenvalues[1], 3.0, 1e-12);
    assert_close("lambda3", modes.eigenvalues[2], 5.0, 1e-12);
    assert_printed("w2", modes.natural_frequency_rad_s[1], 1.7321, 4);
    assert_printed("w3", modes.natural_frequency_rad_s[2], 2.2361, 4);
    assert!(modes.mass_normalized.iter().all(|v| v.is_finite()));
    // Mode shapes as printed.
    assert_vec(
        "max 1",
        &modes.shape(0, ShapeNormalization::MaxAbs),
        &[1.0, 1.0, 1.0],
        3,
    );
    assert_vec(
        "max 2",
        &modes.shape(1, ShapeNormalization::MaxAbs),
        &[-1.0, 0.0, 1.0],
        3,
    );
    assert_vec(
        "max 3",
        &modes.shape(2, ShapeNormalization::MaxAbs),
        &[1.0, -0.667, 1.0],
        3,
    );
    assert_vec(
        "u1",
        &modes.shape(0, ShapeNormalization::Mass),
        &[0.447, 0.447, 0.447],
        3,
    );
    assert_vec(
        "u3",
        &modes.shape(2, ShapeNormalization::Mass),
        &[0.548, -0.365, 0.548],
        3,
    );
    // v = M^1/2 u (unit eigenvectors of K~).
    let sq = [1.0, s3, 1.0];
    let v = |i: usize| -> Vec<f64> {
        modes
            .shape(i, ShapeNormalization::Mass)
            .iter()
            .zip(sq)
            .map(|(u, s)| u * s)
            .collect()
    };
    assert_vec("v1", &v(0), &[0.447, 0.775, 0.447], 3);
    assert_vec("v2", &v(1), &[-0.707, 0.0, 0.707], 3);
    assert_vec("v3", &v(2), &[0.548, -0.632, 0.548], 3);
    // Generalized solver, unit 2-norm (sign fixed, so mode 1 is +0.577 and mode 2 flips sign).
    assert_vec(
        "2-norm 1",
        &modes.shape(0, ShapeNormalization::UnitNorm),
        &[0.577, 0.577, 0.577],
        3,
    );
    let n3 = modes.shape(2, ShapeNormalization::UnitNorm);
    for (v, s) in n3.iter().zip([0.639, -0.426, 0.639]) {
        assert_truncated("2-norm 3", *v, s, 3); // 0.6396 is printed 0.639
    }
}

#[test]
fn textbook_example_5_8_wing_chain_9_dof() {
    let k = cantilever_tip_stiffness(70e9, 8.0e-5, 1.8).unwrap();
    assert_close("k", k, 2.880658e6, 1e-6);
    let masses = [45.0, 60.0, 120.0, 60.0, 420.0, 60.0, 120.0, 60.0, 45.0];
    let sys = spring_mass_chain(&masses, &[k; 8], None).unwrap();
    let modes = sys.modes().unwrap();
    assert!(modes.rigid_body[0]);
    assert_eq!(modes.natural_frequency_hz[0], 0.0);
    for (i, f) in [(1, 11.5764), (2, 16.8479), (3, 32.3369), (4, 33.3422)] {
        assert_printed(&format!("f{}", i + 1), modes.natural_frequency_hz[i], f, 4);
    }
    // Mode 2 antisymmetric, mode 3 symmetric about the fuselage.
    let u2 = modes.shape(1, ShapeNormalization::MaxAbs);
    let u3 = modes.shape(2, ShapeNormalization::MaxAbs);
    for i in 0..9 {
        assert!((u2[i] + u2[8 - i]).abs() < 1e-9);
        assert!((u3[i] - u3[8 - i]).abs() < 1e-9);
    }
    // Mass normalization v^T M v = 1.
    for r in 0..5 {
        let u = modes.shape(r, ShapeNormalization::Mass);
        let vmv: f64 = u.iter().zip(&masses).map(|(x, m)| m * x * x).sum();
        assert_close("v^T M v", vmv, 1.0, 1e-12);
    }
}

#[test]
fn textbook_example_5_9_modal_superposition() {
    let sys = spring_mass_chain(&[10.0, 1.0], &[30.0, 5.0, 1.0], None).unwrap();
    let modes = sys.modes().unwrap();
    assert_printed("lambda1", modes.eigenvalues[0], 2.73, 2);
    assert_truncated("lambda2", modes.eigenvalues[1], 6.76, 2); // 6.76555 printed 6.76
    // Exact roots of 10 l^2 - 95 l + 185 = 0 are 2.734436, 6.765564 (the oracle rounds to 2.73445).
    assert_close("lambda1 verified", modes.eigenvalues[0], 2.73445, 1e-5);
    assert_close("lambda2 verified", modes.eigenvalues[1], 6.76555, 1e-5);
    assert_printed("w1", modes.natural_frequency_rad_s[0], 1.65, 2);
    assert_printed("w2", modes.natural_frequency_rad_s[1], 2.60, 2);
    assert_vec(
        "v1",
        &modes.shape(0, ShapeNormalization::UnitNorm),
        &[0.5468, 0.8373],
        4,
    );
    assert_vec(
        "v2",
        &modes.shape(1, ShapeNormalization::UnitNorm),
        &[-0.1513, 0.9885],
        4,
    );
    // alpha = 2-norm of each mass-normalized column; P as printed (P11 = 0.28461, erratum 25).
    let p = &modes.mass_normalized;
    let alpha = |r: usize| p.column(r).norm();
    assert_printed("alpha1", alpha(0), 0.52, 2);
    // scipy.linalg.eigh gives 0.520502 and 0.910537; the oracle file lists 0.52049, 0.91049.
    assert_close("alpha1 verified", alpha(0), 0.520502, 1e-5);
    assert_printed("alpha2", alpha(1), 0.91, 2);
    assert_close("alpha2 verified", alpha(1), 0.910537, 1e-5);
    assert_vec("P col 1", &[p[(0, 0)], p[(1, 0)]], &[0.28461, 0.43579], 4);
    assert_vec("P col 2", &[p[(0, 1)], p[(1, 1)]], &[-0.13778, 0.90000], 4);
    let ptmp = p.transpose() * sys.mass() * p;
    assert!((ptmp - nalgebra::DMatrix::<f64>::identity(2, 2)).norm() < 1e-12);
    // q0 = P^T M x0 with x0 = [1, 0] mm: [2.84610, -1.37780] (the text also prints -1.34).
    let (q0, qd0) = modes
        .modal_initial_conditions(&sys, &[1.0, 0.0], &[0.0, 0.0])
        .unwrap();
    assert_vec("q0", &q0, &[2.846, -1.378], 3);
    assert_eq!(qd0, vec![0.0, 0.0]);
    // x1 = 0.81003 cos w1 t + 0.18997 cos w2 t, x2 = 1.24031 (cos w1 t - cos w2 t) mm
    // (scipy: 0.810087, 0.189913, 1.240347; the text prints 0.81, 0.19, 1.24).
    let (w1, w2) = (
        modes.natural_frequency_rad_s[0],
        modes.natural_frequency_rad_s[1],
    );
    for t in [0.5, 3.0, 10.0] {
        let x = sys.free_response(&[1.0, 0.0], &[0.0, 0.0], t).unwrap();
        let e1 = 0.81003 * (w1 * t).cos() + 0.18997 * (w2 * t).cos();
        let e2 = 1.24031 * (w1 * t).cos() - 1.24031 * (w2 * t).cos();
        assert!(
            (x[0] - e1).abs() < 2e-4 && (x[1] - e2).abs() < 2e-4,
            "t {t}"
        );
        // Truncated to mode 1: x = P[:,0] q1(t).
        let trunc1 = p[(0, 0)] * q0[0] * (w1 * t).cos();
        let trunc2 = p[(1, 0)] * q0[0] * (w1 * t).cos();
        assert!((trunc1 - 0.81003 * (w1 * t).cos()).abs() < 1e-4);
        assert!((trunc2 - 1.24031 * (w1 * t).cos()).abs() < 1e-4);
    }
}

#[test]
fn textbook_example_5_10_damped_ramp_response_derived() {
    // m = [2, 1], k = [20, 10], c = [0.5, 1] (fixed-free), F1 = ramp 0 -> 1 N over 1 s, held.
    let sys = spring_mass_chain(&[2.0, 1.0], &[20.0, 10.0], Some(&[0.5, 1.0])).unwrap();
    let modes = sys.modes().unwrap();
    assert_close(
        "w1 undamped",
        modes.natural_frequency_rad_s[0],
        5f64.sqrt(),
        1e-12,
    );
    assert_close(
        "w2 undamped",
        modes.natural_frequency_rad_s[1],
        20f64.sqrt(),
        1e-12,
    );
    let mut poles: Vec<_> = sys
        .poles()
        .unwrap()
        .into_iter()
        .filter(|p| p.im > 0.0)
        .collect();
    poles.sort_by(|a, b| a.im.total_cmp(&b.im));
    assert!((poles[0].re + 0.12429).abs() < 1e-5 && (poles[0].im - 2.24189).abs() < 1e-5);
    assert!((poles[1].re + 0.75071).abs() < 1e-5 && (poles[1].im - 4.38995).abs() < 1e-5);
    assert_close("zeta1", modes.zeta[0].unwrap(), 0.05535, 1e-3);
    assert_close("zeta2", modes.zeta[1].unwrap(), 0.16856, 1e-3);
    // The ramp is piecewise linear, so the first-order-hold response is exact at any fs.
    let fs = 1000.0;
    let force: Vec<f64> = (0..=10_000).map(|i| (i as f64 / fs).min(1.0)).collect();
    let x = forced_response(&sys, 0, &force, fs, &[0, 1], ResponseKind::Displacement).unwrap();
    for (t, e1, e2) in [
        (1.0, 0.039682, 0.025212),
        (2.0, 0.070004, 0.096591),
        (10.0, 0.056849, 0.062295),
    ] {
        let i = (t * fs) as usize;
        assert!((x[0][i] - e1).abs() < 1e-6, "x1({t}) = {}", x[0][i]);
        assert!((x[1][i] - e2).abs() < 1e-6, "x2({t}) = {}", x[1][i]);
    }
    let argmax = |v: &[f64]| {
        v.iter()
            .enumerate()
            .fold((0, f64::MIN), |a, (i, &x)| if x > a.1 { (i, x) } else { a })
    };
    let (i1, m1) = argmax(&x[0]);
    let (i2, m2) = argmax(&x[1]);
    assert!((m1 - 0.072631).abs() < 1e-6 && (i1 as f64 / fs - 1.752).abs() <= 1e-3);
    assert!((m2 - 0.097529).abs() < 1e-6 && (i2 as f64 / fs - 1.917).abs() <= 1e-3);
    // Static limit x = [0.05, 0.05] m.
    let k_inv = sys.frf_matrix(0.0).unwrap();
    assert!((k_inv[(0, 0)].re - 0.05).abs() < 1e-12 && (k_inv[(1, 0)].re - 0.05).abs() < 1e-12);
}

#[test]
fn textbook_example_8_1_single_story_frame() {
    // m = 0.15 kip s^2/ft, EI = 1800 kip ft^2, H = 12 ft (erratum 31: the factor 24 = 2 x 12).
    let k = storey_stiffness(2, 1800.0, 1.0, 12.0).unwrap();
    let s = Sdof::new(0.15, k, 0.0).unwrap();
    assert_printed("w_n", s.omega_n(), 12.91, 2);
    assert_close("w_n verified", s.omega_n(), 12.9099, 1e-5);
    assert_close("T_n verified", s.period_s(), 0.48669, 1e-5);
    assert_printed("T_n (printed 0.48, rounds to 0.49)", s.period_s(), 0.49, 2);
    // b) DERIVED: the right column with 2I: k = 36 EI/H^3.
    let kb = fixed_fixed_column_stiffness(1800.0, 1.0, 12.0).unwrap()
        + fixed_fixed_column_stiffness(1800.0, 2.0, 12.0).unwrap();
    let sb = Sdof::new(0.15, kb, 0.0).unwrap();
    assert_close("b) w_n", sb.omega_n(), 15.8114, 1e-5);
    assert_close("b) T_n", sb.period_s(), 0.39738, 1e-5);
}

#[test]
fn textbook_example_8_3_two_story_frame() {
    // k = 24 EI/h^3 per storey pair of columns; k1 = 2k, M = diag(2m, m). Take m = 1, EI/h^3 = 1.
    let k = storey_stiffness(2, 1.0, 1.0, 1.0).unwrap();
    assert_eq!(k, 24.0);
    let m = 1.0;
    let sys = shear_building(&[2.0 * m, m], &[2.0 * k, k], None).unwrap();
    let modes = sys.modes().unwrap();
    assert_close(
        "w1",
        modes.natural_frequency_rad_s[0],
        (k / (2.0 * m)).sqrt(),
        1e-12,
    );
    assert_close(
        "w2",
        modes.natural_frequency_rad_s[1],
        (2.0 * k / m).sqrt(),
        1e-12,
    );
    // 2 m^2 w^4 - 5 k m w^2 + 2 k^2 = 0 at both roots.
    for w in &modes.natural_frequency_rad_s {
        let w2 = w * w;
        assert!((2.0 * m * m * w2 * w2 - 5.0 * k * m * w2 + 2.0 * k * k).abs() < 1e-9 * k * k);
    }
    assert_vec(
        "u1",
        &modes.shape(0, ShapeNormalization::MaxAbs),
        &[0.5, 1.0],
        9,
    );
    assert_vec(
        "u2",
        &modes.shape(1, ShapeNormalization::MaxAbs),
        &[-1.0, 1.0],
        9,
    );
}

#[test]
fn textbook_section_6_3_1_undamped_absorber() {
    let (m1, m2, k1, f0): (f64, f64, f64, f64) = (20.0, 1.0, 20_000.0, 1000.0);
    let w1 = (k1 / m1).sqrt();
    assert_close("w1", w1, 31.6228, 1e-5);
    let k2 = m2 * w1 * w1; // tuning (eq 6.17)
    assert_close("k2", k2, 1000.0, 1e-12);
    assert_close("delta_st", f0 / k1, 0.05, 1e-12);
    let sys = spring_mass_chain(&[m1, m2], &[k1, k2], None).unwrap();
    let h = sys.frf_matrix(w1).unwrap();
    let (x1, x2) = (h[(0, 0)] * f0, h[(1, 0)] * f0);
    assert!(x1.norm() < 1e-12, "X1 = {x1}");
    // X2 = -F0/k2 = -1 m (the text says "1 m").
    assert!((x2.re + 1.0).abs() < 1e-12 && x2.im == 0.0);
    // DERIVED: new resonances 0.89443 w1 and 1.11803 w1.
    let modes = sys.modes().unwrap();
    assert_close("Omega1", modes.natural_frequency_rad_s[0], 28.2843, 1e-5);
    assert_close("Omega2", modes.natural_frequency_rad_s[1], 35.3553, 1e-5);
    // DERIVED: at w = 0.5 w1, X1 = 0.068182 m and X2 = 0.090909 m.
    let h = sys.frf_matrix(0.5 * w1).unwrap();
    assert_close("X1(w1/2)", h[(0, 0)].re * f0, 0.068182, 1e-5);
    assert_close("X2(w1/2)", h[(1, 0)].re * f0, 0.090909, 1e-5);
}

#[test]
fn textbook_example_8_2_step_via_duhamel() {
    // Closed form (8.30) against the numerical Duhamel of a step: m = 2, c = 0.6, k = 50.
    let s = Sdof::new(2.0, 50.0, 0.6).unwrap();
    assert_close("x(0.7)", s.step_response(0.7).displacement, 0.0370610, 1e-5);
    let sys = Mdof::from_sdof(&s);
    let fs = 1000.0;
    let mut force = vec![1.0; 701];
    force[0] = 0.0; // 0 -> 1 N within the first millisecond
    let x = forced_response(&sys, 0, &force, fs, &[0], ResponseKind::Displacement).unwrap();
    // The ramp over the first sample delays the step by half a sample.
    let expected = s.step_response(0.7 - 0.5 / fs).displacement;
    assert!((x[0][700] - expected).abs() < 1e-7);
}
