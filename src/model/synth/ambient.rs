//! Ambient (operational) records: independent white-noise forces at every DOF, responses only,
//! optionally with harmonic forces (rotating machinery) on top. The truth for operational modal
//! analysis: no force channel is written.

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::Serialize;

use super::signals::{NOISE_STREAM, band_lines, inverse_real};
use super::{ResponseKind, Rng, Synthesized, Truth, check_dofs, check_rate, recording, true_modes};
use crate::Channel;
use crate::model::{Mdof, Modes};
use crate::model::{ModelError, finite, non_negative, positive};

/// A steady harmonic force F cos(2 pi f t + phase) at one DOF: what an unbalanced rotor puts
/// into a structure. Its response is a line in every spectrum, with a shape but no damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HarmonicForce {
    /// 0-based DOF.
    pub dof: usize,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude, N.
    pub amplitude_n: f64,
    /// Phase at t = 0, rad.
    pub phase_rad: f64,
}

/// An ambient test: every DOF driven by its own band-limited Gaussian white force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AmbientTest {
    /// Sample rate, Hz.
    pub fs: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// 0-based response DOFs (one channel each).
    pub response_dofs: Vec<usize>,
    /// Displacement, velocity or acceleration.
    pub response_kind: ResponseKind,
    /// RMS of each DOF's force, N.
    pub force_rms_n: f64,
    /// Band of the forces [f_lo, f_hi], Hz.
    pub band_hz: [f64; 2],
    /// Sensor noise RMS as a fraction of each channel's own RMS (0.01 = 1 %).
    pub sensor_noise_ratio: f64,
    /// Harmonic forces added to the random ones.
    pub harmonics: Vec<HarmonicForce>,
    /// Seed of the forces and the noise.
    pub seed: u64,
}

impl Default for AmbientTest {
    fn default() -> Self {
        AmbientTest {
            fs: 100.0,
            duration_s: 600.0,
            response_dofs: vec![0],
            response_kind: ResponseKind::Acceleration,
            force_rms_n: 1.0,
            band_hz: [0.0, 50.0],
            sensor_noise_ratio: 0.0,
            harmonics: Vec::new(),
            seed: 0,
        }
    }
}

/// Synthesizes an ambient record: one channel per response DOF (`acc1`, ...), no force
/// channel. Computed line by line in the frequency domain (X = H F with an independent force
/// spectrum per DOF), so the response is the exact periodic steady state of the model.
///
/// ```
/// use modalkit::model::shear_building;
/// use modalkit::model::synth::{ambient, AmbientTest};
/// let sys = shear_building(&[1.0, 1.0], &[1e3, 1e3], Some(&[0.5, 0.5])).unwrap();
/// let test = AmbientTest { duration_s: 10.0, response_dofs: vec![0, 1], ..AmbientTest::default() };
/// let s = ambient(&sys, &test).unwrap();
/// assert_eq!(s.recording.channels.len(), 2);
/// assert_eq!(s.recording.len(), 1000);
/// ```
pub fn ambient(system: &Mdof, test: &AmbientTest) -> Result<Synthesized, ModelError> {
    let n = check_rate(test.fs, test.duration_s)?;
    check_dofs(system, &test.response_dofs)?;
    non_negative("sensor noise ratio", test.sensor_noise_ratio)?;
    for h in &test.harmonics {
        system.check_dof(h.dof)?;
        positive("harmonic frequency", h.frequency_hz)?;
        finite("harmonic amplitude", h.amplitude_n)?;
        finite("harmonic phase", h.phase_rad)?;
        if h.frequency_hz >= test.fs / 2.0 {
            return Err(ModelError::BadSettings(format!(
                "harmonic at {} Hz is not below the Nyquist frequency {} Hz",
                h.frequency_hz,
                test.fs / 2.0
            )));
        }
    }
    let modes = system.modes()?;
    let dofs = system.dofs();
    let mut rng = Rng::new(test.seed);
    // One independent force spectrum per DOF.
    let mut forces = Vec::with_capacity(dofs);
    let mut band = (0, 0);
    for _ in 0..dofs {
        let (lines, lo, hi) = band_lines(
            n,
            test.fs,
            test.band_hz[0],
            test.band_hz[1],
            test.force_rms_n,
            &mut rng,
        )?;
        band = (lo, hi);
        forces.push(lines);
    }
    let (k_lo, k_hi) = band;
    let df = test.fs / n as f64;
    let form = test.response_kind.frf_form();
    let nlines = forces[0].len();
    let mut spectra = vec![vec![Complex64::new(0.0, 0.0); nlines]; test.response_dofs.len()];
    for k in k_lo..=k_hi {
        let w = 2.0 * PI * k as f64 * df;
        let h = receptance_matrix(system, &modes, w)?;
        for (spec, &o) in spectra.iter_mut().zip(&test.response_dofs) {
            let x: Complex64 = (0..dofs).map(|j| h[o * dofs + j] * forces[j][k]).sum();
            spec[k] = form.from_receptance(x, w);
        }
    }
    let mut data = Vec::with_capacity(spectra.len());
    for spec in &spectra {
        data.push(inverse_real(n, spec)?);
    }
    for hf in &test.harmonics {
        let w = 2.0 * PI * hf.frequency_hz;
        let h = receptance_matrix(system, &modes, w)?;
        for (x, &o) in data.iter_mut().zip(&test.response_dofs) {
            let g = form.from_receptance(h[o * dofs + hf.dof], w) * hf.amplitude_n;
            let (amp, phase) = (g.norm(), g.arg() + hf.phase_rad);
            for (i, v) in x.iter_mut().enumerate() {
                *v += amp * (w * i as f64 / test.fs + phase).cos();
            }
        }
    }
    let mut noise = Rng::new(test.seed ^ NOISE_STREAM);
    if test.sensor_noise_ratio > 0.0 {
        for x in &mut data {
            let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
            let sigma = test.sensor_noise_ratio * rms;
            for v in x.iter_mut() {
                *v += sigma * noise.normal();
            }
        }
    }
    let channels: Vec<Channel> = test
        .response_dofs
        .iter()
        .zip(data)
        .map(|(&d, x)| {
            Channel::new(
                format!("{}{}", test.response_kind.prefix(), d + 1),
                test.response_kind.unit(),
                x,
            )
        })
        .collect();
    let count = (k_hi - k_lo + 1) as f64;
    let truth = Truth {
        modes: true_modes(&modes),
        response_dofs: test.response_dofs.iter().map(|d| d + 1).collect(),
        response_kind: Some(test.response_kind),
        force_psd_n2_per_hz: Some(test.force_rms_n.powi(2) / (count * df)),
        band_hz: Some([k_lo as f64 * df, k_hi as f64 * df]),
        frequencies_hz: test.harmonics.iter().map(|h| h.frequency_hz).collect(),
        method: "frequency domain: independent periodic random forces at every DOF, each line \
                 times the receptance matrix (exact periodic steady state); harmonic forces \
                 added as exact steady-state sinusoids"
            .into(),
        ..Truth::default()
    };
    let rec = recording(
        test.fs,
        channels,
        format!(
            "ambient test on a {}-DOF model: {} N rms white force at every DOF in {}..{} Hz, \
             {} harmonic force(s), sensor noise {} % of rms",
            dofs,
            test.force_rms_n,
            test.band_hz[0],
            test.band_hz[1],
            test.harmonics.len(),
            100.0 * test.sensor_noise_ratio
        ),
        vec![("seed".into(), test.seed.to_string())],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

/// The receptance matrix H(j w), row-major (output * dofs + input): modal sum for undamped or
/// proportionally damped systems, the full dynamic stiffness otherwise.
fn receptance_matrix(system: &Mdof, modes: &Modes, w: f64) -> Result<Vec<Complex64>, ModelError> {
    let n = system.dofs();
    if !super::structural::is_modal(modes) {
        let h = system.frf_matrix(w)?;
        return Ok((0..n * n).map(|i| h[(i / n, i % n)]).collect());
    }
    let p = &modes.mass_normalized;
    let mut h = vec![Complex64::new(0.0, 0.0); n * n];
    for r in 0..modes.len() {
        let den = Complex64::new(modes.eigenvalues[r] - w * w, modes.modal_c(r) * w);
        if den.norm() == 0.0 {
            return Err(ModelError::Singular { omega_rad_s: w });
        }
        let g = den.inv();
        for o in 0..n {
            let po = p[(o, r)] * g;
            for j in 0..n {
                h[o * n + j] += po * p[(j, r)];
            }
        }
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::shear_building;

    #[test]
    fn harmonic_force_gives_a_line_at_its_frequency() {
        let sys = shear_building(&[1.0, 1.0], &[1e3, 1e3], Some(&[0.5, 0.5])).unwrap();
        let test = AmbientTest {
            duration_s: 20.0,
            response_dofs: vec![1],
            force_rms_n: 0.0,
            band_hz: [1.0, 40.0],
            harmonics: vec![HarmonicForce {
                dof: 0,
                frequency_hz: 10.0,
                amplitude_n: 1.0,
                phase_rad: 0.0,
            }],
            ..AmbientTest::default()
        };
        let s = ambient(&sys, &test).unwrap();
        let x = &s.recording.channels[0].samples;
        // Exact steady-state amplitude |w^2 H_21(10 Hz)|.
        let w = 2.0 * PI * 10.0;
        let h = sys
            .frf(w, 1, 0, crate::model::FrfForm::Accelerance)
            .unwrap();
        // 200 whole cycles: the rms of a sinusoid is its amplitude / sqrt(2).
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        assert!((rms * 2f64.sqrt() - h.norm()).abs() < 1e-9 * h.norm());
    }
}
