//! The single-degree-of-freedom oscillator m x'' + c x' + k x = F(t).
//!
//! Conventions: SI units (kg, N/m, kg/s), `omega` in rad/s, `f` in Hz. Phases come from
//! `atan2`, so they are in the right quadrant for every sign of the initial velocity and for
//! frequency ratios above one (textbook erratum 4). The FRF is receptance X/F unless another
//! [`FrfForm`] is asked for, with the phase sign of H(jw) = 1/(k - m w^2 + j c w) (eq 4.74).
//!
//! ```
//! use modalkit::model::Sdof;
//! // Textbook example 2.5: k = 857.8 N/m, c = 7.8 kg/s, m = 49.2 g.
//! let s = Sdof::new(49.2e-3, 857.8, 7.8).unwrap();
//! assert!((s.critical_damping() - 12.993).abs() < 1e-3);
//! assert!((s.zeta() - 0.600).abs() < 1e-3);
//! assert!((s.omega_d() - 105.6).abs() < 0.05);
//! ```

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::Serialize;

use super::{ModelError, non_negative, positive};

/// Relative distance from zeta = 1 treated as critical damping: closer than this the
/// under/overdamped closed forms lose accuracy (they divide by omega_d or sqrt(zeta^2 - 1)).
const CRITICAL_ZETA_TOLERANCE: f64 = 1e-9;

/// Which closed form the free response takes (textbook Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingCase {
    /// zeta = 0: harmonic motion forever.
    Undamped,
    /// 0 < zeta < 1: decaying oscillation at omega_d.
    Underdamped,
    /// zeta = 1: fastest return without oscillation.
    CriticallyDamped,
    /// zeta > 1: slow return without oscillation.
    Overdamped,
}

impl DampingCase {
    /// Lower-case name as used in JSON (`underdamped`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            DampingCase::Undamped => "undamped",
            DampingCase::Underdamped => "underdamped",
            DampingCase::CriticallyDamped => "critically_damped",
            DampingCase::Overdamped => "overdamped",
        }
    }
}

/// Which ratio of response to force an FRF is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrfForm {
    /// Displacement / force, m/N.
    Receptance,
    /// Velocity / force, (m/s)/N: j w times receptance.
    Mobility,
    /// Acceleration / force, (m/s^2)/N: -w^2 times receptance.
    Accelerance,
}

impl FrfForm {
    /// The form's name in JSON and CSV (an unknown form is `frf::form::UNKNOWN_FORM`).
    ///
    /// ```
    /// use modalkit::model::FrfForm;
    /// assert_eq!(FrfForm::Accelerance.name(), "accelerance");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            FrfForm::Receptance => "receptance",
            FrfForm::Mobility => "mobility",
            FrfForm::Accelerance => "accelerance",
        }
    }

    /// Multiplies a receptance value at `omega` into this form.
    pub fn from_receptance(self, receptance: Complex64, omega: f64) -> Complex64 {
        match self {
            FrfForm::Receptance => receptance,
            FrfForm::Mobility => Complex64::new(0.0, omega) * receptance,
            FrfForm::Accelerance => -omega * omega * receptance,
        }
    }
}

/// Displacement, velocity and acceleration at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Motion {
    /// m
    pub displacement: f64,
    /// m/s
    pub velocity: f64,
    /// m/s^2
    pub acceleration: f64,
}

/// Amplitude and phase of a steady-state harmonic response x = X cos(w t - phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Harmonic {
    /// X in m (per the force amplitude given).
    pub amplitude: f64,
    /// Phase lag of the displacement behind the force, 0..pi rad (eq 3.73 with atan2).
    pub phase_rad: f64,
}

/// A viscously damped SDOF oscillator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sdof {
    /// m, kg
    pub mass_kg: f64,
    /// k, N/m
    pub stiffness_n_per_m: f64,
    /// c, kg/s (N s/m)
    pub damping_kg_per_s: f64,
}

impl Sdof {
    /// From mass, stiffness and damping coefficient (m > 0, k > 0, c >= 0).
    pub fn new(
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_kg_per_s: f64,
    ) -> Result<Self, ModelError> {
        Ok(Sdof {
            mass_kg: positive("mass", mass_kg)?,
            stiffness_n_per_m: positive("stiffness", stiffness_n_per_m)?,
            damping_kg_per_s: non_negative("damping coefficient", damping_kg_per_s)?,
        })
    }

    /// From mass, stiffness and damping ratio: c = 2 zeta sqrt(k m) (eq 2.149).
    ///
    /// ```
    /// // Textbook example 2.9: m = 3 kg, k = 43 N/m, zeta = 0.0879 gives c = 2.0 kg/s.
    /// let s = modalkit::model::Sdof::with_zeta(3.0, 43.0, 0.0879100).unwrap();
    /// assert!((s.damping_kg_per_s - 1.99693).abs() < 1e-4);
    /// ```
    pub fn with_zeta(mass_kg: f64, stiffness_n_per_m: f64, zeta: f64) -> Result<Self, ModelError> {
        let zeta = non_negative("zeta", zeta)?;
        let m = positive("mass", mass_kg)?;
        let k = positive("stiffness", stiffness_n_per_m)?;
        Sdof::new(m, k, 2.0 * zeta * (k * m).sqrt())
    }

    /// From natural frequency in Hz, damping ratio and mass: k = m (2 pi f_n)^2.
    ///
    /// ```
    /// let s = modalkit::model::Sdof::from_natural_frequency(10.0, 0.02, 1.0).unwrap();
    /// assert!((s.natural_frequency_hz() - 10.0).abs() < 1e-12);
    /// assert!((s.zeta() - 0.02).abs() < 1e-12);
    /// ```
    pub fn from_natural_frequency(
        f_n_hz: f64,
        zeta: f64,
        mass_kg: f64,
    ) -> Result<Self, ModelError> {
        let omega_n = 2.0 * PI * positive("natural frequency", f_n_hz)?;
        let m = positive("mass", mass_kg)?;
        Sdof::with_zeta(m, m * omega_n * omega_n, zeta)
    }

    /// Natural frequency omega_n = sqrt(k/m), rad/s (eq 2.7).
    pub fn omega_n(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt()
    }

    /// Natural frequency f_n = omega_n / 2 pi, Hz (eq 2.9).
    pub fn natural_frequency_hz(&self) -> f64 {
        self.omega_n() / (2.0 * PI)
    }

    /// Undamped natural period T = 2 pi / omega_n, s (eq 2.8).
    pub fn period_s(&self) -> f64 {
        2.0 * PI / self.omega_n()
    }

    /// Critical damping c_cr = 2 sqrt(k m) = 2 m omega_n, kg/s (eq 2.88).
    pub fn critical_damping(&self) -> f64 {
        2.0 * (self.stiffness_n_per_m * self.mass_kg).sqrt()
    }

    /// Damping ratio zeta = c / c_cr (eq 2.89).
    pub fn zeta(&self) -> f64 {
        self.damping_kg_per_s / self.critical_damping()
    }

    /// Damped natural frequency omega_d = omega_n sqrt(1 - zeta^2), rad/s (eq 2.94); 0 when
    /// zeta >= 1 (no oscillation).
    pub fn omega_d(&self) -> f64 {
        let z = self.zeta();
        if z >= 1.0 {
            0.0
        } else {
            self.omega_n() * (1.0 - z * z).sqrt()
        }
    }

    /// Damped natural frequency in Hz.
    pub fn damped_frequency_hz(&self) -> f64 {
        self.omega_d() / (2.0 * PI)
    }

    /// Under/critically/over damped, or undamped (Table 1).
    ///
    /// ```
    /// use modalkit::model::{DampingCase, Sdof};
    /// // Textbook example 2.6: m = 1, c = 2, k = 10 is underdamped.
    /// assert_eq!(Sdof::new(1.0, 10.0, 2.0).unwrap().damping_case(), DampingCase::Underdamped);
    /// ```
    pub fn damping_case(&self) -> DampingCase {
        let z = self.zeta();
        if z == 0.0 {
            DampingCase::Undamped
        } else if (z - 1.0).abs() <= CRITICAL_ZETA_TOLERANCE {
            DampingCase::CriticallyDamped
        } else if z < 1.0 {
            DampingCase::Underdamped
        } else {
            DampingCase::Overdamped
        }
    }

    /// The characteristic roots (poles) lambda = -zeta w_n +- w_n sqrt(zeta^2 - 1) (eq 2.90).
    pub fn poles(&self) -> [Complex64; 2] {
        let wn = self.omega_n();
        let z = self.zeta();
        let disc = Complex64::new(z * z - 1.0, 0.0).sqrt() * wn;
        let re = Complex64::new(-z * wn, 0.0);
        [re + disc, re - disc]
    }

    /// The state at time `t` of the free response from
    /// displacement `x0` (m) and velocity `v0` (m/s) at t = 0, in every damping case
    /// (eqs 2.103, 2.122, 2.128; eq 8.17 corrected per erratum 2).
    ///
    /// ```
    /// let s = modalkit::model::Sdof::new(1.0, 4.0, 0.0).unwrap();
    /// let m = s.free_response(0.01, 0.0, std::f64::consts::PI / 2.0);
    /// assert!((m.displacement + 0.01).abs() < 1e-12); // half a period later
    /// ```
    pub fn free_response(&self, x0: f64, v0: f64, t: f64) -> Motion {
        let wn = self.omega_n();
        let z = self.zeta();
        let (x, v) = match self.damping_case() {
            DampingCase::Undamped | DampingCase::Underdamped => {
                let wd = wn * (1.0 - z * z).sqrt();
                let decay = (-z * wn * t).exp();
                let b = (v0 + z * wn * x0) / wd;
                let (s, c) = (wd * t).sin_cos();
                let x = decay * (x0 * c + b * s);
                // d/dt of the above.
                let v = decay * ((-z * wn) * (x0 * c + b * s) + wd * (-x0 * s + b * c));
                (x, v)
            }
            DampingCase::CriticallyDamped => {
                let a2 = v0 + wn * x0;
                let decay = (-wn * t).exp();
                let x = (x0 + a2 * t) * decay;
                let v = (a2 - wn * (x0 + a2 * t)) * decay;
                (x, v)
            }
            DampingCase::Overdamped => {
                let root = wn * (z * z - 1.0).sqrt();
                let s1 = -z * wn + root;
                let s2 = -z * wn - root;
                let a1 = (v0 - s2 * x0) / (s1 - s2);
                let a2 = (s1 * x0 - v0) / (s1 - s2);
                let (e1, e2) = ((s1 * t).exp(), (s2 * t).exp());
                (a1 * e1 + a2 * e2, a1 * s1 * e1 + a2 * s2 * e2)
            }
        };
        self.motion(x, v, 0.0)
    }

    /// Amplitude A and phase phi of the free response written x = A e^(-zeta w_n t)
    /// sin(w_d t + phi) (eqs 2.25, 2.18, 2.112, 2.110, with atan2); `None` unless the system
    /// oscillates (zeta < 1).
    ///
    /// ```
    /// // Textbook example 2.2: x0 = 10 mm, v0 = 0 gives A = 0.01 m, phi = pi/2.
    /// let s = modalkit::model::Sdof::new(49.2e-3, 857.8, 0.0).unwrap();
    /// let (a, phi) = s.free_amplitude_phase(0.01, 0.0).unwrap();
    /// assert!((a - 0.01).abs() < 1e-15);
    /// assert!((phi - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    pub fn free_amplitude_phase(&self, x0: f64, v0: f64) -> Option<(f64, f64)> {
        let z = self.zeta();
        if z >= 1.0 {
            return None;
        }
        let wn = self.omega_n();
        let wd = self.omega_d();
        let b = v0 + z * wn * x0;
        Some((b.hypot(x0 * wd) / wd, (x0 * wd).atan2(b)))
    }

    /// Unit impulse response h(t), m per N s: e^(-zeta w_n t) sin(w_d t) / (m w_d) for the
    /// underdamped case (eq 4.26); the other cases from the free response with v0 = 1/m
    /// (a unit impulse gives velocity 1/m, eq 8.22). Zero for t < 0.
    pub fn impulse_response(&self, t: f64) -> Motion {
        if t < 0.0 {
            return self.motion(0.0, 0.0, 0.0);
        }
        self.free_response(0.0, 1.0 / self.mass_kg, t)
    }

    /// Response to a unit step force applied at t = 0 (eq 4.38 / 8.30), m per N. Zero for t < 0.
    pub fn step_response(&self, t: f64) -> Motion {
        if t < 0.0 {
            return self.motion(0.0, 0.0, 0.0);
        }
        let static_x = 1.0 / self.stiffness_n_per_m;
        let h = self.free_response(-static_x, 0.0, t);
        self.motion(static_x + h.displacement, h.velocity, 1.0)
    }

    /// Steady-state response to F0 cos(w t): X = F0 / sqrt((k - m w^2)^2 + (c w)^2) and the
    /// phase lag atan2(c w, k - m w^2) in 0..pi (eqs 3.72, 3.73).
    pub fn harmonic_response(&self, force_amplitude_n: f64, omega: f64) -> Harmonic {
        let h = self.receptance(omega);
        Harmonic {
            amplitude: force_amplitude_n * h.norm(),
            phase_rad: (self.damping_kg_per_s * omega)
                .atan2(self.stiffness_n_per_m - self.mass_kg * omega * omega),
        }
    }

    /// Total response (transient plus steady state) to F(t) = F0 cos(w t + theta) from x0, v0.
    /// At an undamped resonance the particular solution grows linearly, (F0 / 2 m w) t
    /// sin(w t + theta) (eq 3.30). Covers eqs 3.22-3.26, 3.42-3.46 (sine forcing is theta =
    /// -pi/2) and 3.76-3.82.
    ///
    /// ```
    /// // Textbook example 3.2: beats, x(t) = 0.60175 (cos w_n t - cos w t).
    /// let s = modalkit::model::Sdof::new(10.0, 500.0, 0.0).unwrap();
    /// let x1 = s.forced_harmonic_response(100.0, 8.162, 0.0, 0.0, 0.0, 1.0).displacement;
    /// assert!((x1 - 0.60687).abs() < 1e-5);
    /// ```
    pub fn forced_harmonic_response(
        &self,
        force_amplitude_n: f64,
        omega: f64,
        phase_rad: f64,
        x0: f64,
        v0: f64,
        t: f64,
    ) -> Motion {
        let f0 = force_amplitude_n;
        let wn = self.omega_n();
        let undamped_resonance = self.damping_kg_per_s == 0.0 && (omega - wn).abs() <= 1e-12 * wn;
        // Particular solution and its value and slope at t = 0.
        let (xp, vp, xp0, vp0) = if undamped_resonance {
            let a = f0 / (2.0 * self.mass_kg * omega);
            let arg = omega * t + phase_rad;
            let xp = a * t * arg.sin();
            let vp = a * arg.sin() + a * t * omega * arg.cos();
            (xp, vp, 0.0, a * phase_rad.sin())
        } else {
            let h = self.receptance(omega) * f0;
            let e = Complex64::from_polar(1.0, omega * t + phase_rad);
            let e0 = Complex64::from_polar(1.0, phase_rad);
            let jw = Complex64::new(0.0, omega);
            ((h * e).re, (jw * h * e).re, (h * e0).re, (jw * h * e0).re)
        };
        let hom = self.free_response(x0 - xp0, v0 - vp0, t);
        let x = hom.displacement + xp;
        let v = hom.velocity + vp;
        let force = f0 * (omega * t + phase_rad).cos();
        self.motion(x, v, force)
    }

    /// Receptance H(j w) = 1 / (k - m w^2 + j c w), m/N (eq 4.74).
    ///
    /// ```
    /// let s = modalkit::model::Sdof::new(1.0, 4.0, 0.5).unwrap();
    /// let h = s.receptance(2.0); // at w_n: purely imaginary, -1/(c w_n)
    /// assert!(h.re.abs() < 1e-15 && (h.im + 1.0).abs() < 1e-15);
    /// ```
    pub fn receptance(&self, omega: f64) -> Complex64 {
        Complex64::new(1.0, 0.0)
            / Complex64::new(
                self.stiffness_n_per_m - self.mass_kg * omega * omega,
                self.damping_kg_per_s * omega,
            )
    }

    /// Mobility j w H(j w), (m/s)/N.
    pub fn mobility(&self, omega: f64) -> Complex64 {
        FrfForm::Mobility.from_receptance(self.receptance(omega), omega)
    }

    /// Accelerance -w^2 H(j w), (m/s^2)/N.
    pub fn accelerance(&self, omega: f64) -> Complex64 {
        FrfForm::Accelerance.from_receptance(self.receptance(omega), omega)
    }

    /// The FRF in the given form.
    pub fn frf(&self, omega: f64, form: FrfForm) -> Complex64 {
        form.from_receptance(self.receptance(omega), omega)
    }

    /// Frequency of the receptance magnitude peak, omega_n sqrt(1 - 2 zeta^2) (eq 3.94); 0 when
    /// zeta >= 1/sqrt(2) (the maximum is then the static response).
    pub fn peak_frequency_rad_s(&self) -> f64 {
        self.omega_n() * normalized_peak_ratio(self.zeta())
    }

    /// Mean square displacement E[x^2] = pi S0 / (k c) under white-noise force with the
    /// textbook's two-sided PSD per rad/s S0 (N^2 s/rad) (eq 4.117). Infinite when c = 0.
    ///
    /// ```
    /// // Textbook example 4.6 with k = 4, c = 0.5, S0 = 1: pi/2.
    /// let s = modalkit::model::Sdof::new(1.0, 4.0, 0.5).unwrap();
    /// assert!((s.white_noise_mean_square(1.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    pub fn white_noise_mean_square(&self, two_sided_psd_per_rad_s: f64) -> f64 {
        PI * two_sided_psd_per_rad_s / (self.stiffness_n_per_m * self.damping_kg_per_s)
    }

    /// Mean square displacement under white-noise force with a one-sided PSD per Hz G0
    /// (N^2/Hz, the convention of `psd`): G(f) = 4 pi S(2 pi f), so E[x^2] = G0 / (4 k c).
    pub fn white_noise_mean_square_one_sided_hz(&self, one_sided_psd_per_hz: f64) -> f64 {
        self.white_noise_mean_square(one_sided_psd_per_hz / (4.0 * PI))
    }

    /// Motion with the acceleration from the equation of motion under `force`.
    fn motion(&self, x: f64, v: f64, force: f64) -> Motion {
        Motion {
            displacement: x,
            velocity: v,
            acceleration: (force - self.damping_kg_per_s * v - self.stiffness_n_per_m * x)
                / self.mass_kg,
        }
    }
}

/// The damping coefficient c (kg/s) that limits the steady-state amplitude under F0 cos(w t) to
/// X (eq 3.100): c = sqrt(F0^2/(w^2 X^2) - m^2 (w_n^2 - w^2)^2 / w^2).
///
/// ```
/// // Textbook example 3.6: k = 2000, m = 100, F = 20 cos 6.3t, X <= 0.01 m: c = 55.7 kg/s.
/// let c = modalkit::model::damping_for_amplitude(100.0, 2000.0, 20.0, 6.3, 0.01).unwrap();
/// assert!((c - 55.7).abs() < 0.05);
/// ```
pub fn damping_for_amplitude(
    mass_kg: f64,
    stiffness_n_per_m: f64,
    force_amplitude_n: f64,
    omega: f64,
    max_amplitude_m: f64,
) -> Result<f64, ModelError> {
    let m = positive("mass", mass_kg)?;
    let k = positive("stiffness", stiffness_n_per_m)?;
    let f0 = positive("force amplitude", force_amplitude_n)?;
    let w = positive("excitation frequency", omega)?;
    let x = positive("amplitude limit", max_amplitude_m)?;
    let wn2 = k / m;
    let radicand = f0 * f0 / (w * w * x * x) - m * m * (wn2 - w * w).powi(2) / (w * w);
    if radicand < 0.0 {
        return Err(ModelError::BadSettings(format!(
            "no damping is needed: the undamped amplitude {:.6} m is already below {x} m",
            f0 / (k - m * w * w).abs()
        )));
    }
    Ok(radicand.sqrt())
}

/// Normalized amplitude X k / F0 = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2) at r = w / w_n (eq 3.89).
///
/// ```
/// // The section 3.4 table, corrected entry (zeta = 0.25, r = 0.5): 1.2649.
/// let a = modalkit::model::normalized_amplitude(0.5, 0.25);
/// assert!((a - 1.2649).abs() < 1e-4);
/// ```
pub fn normalized_amplitude(r: f64, zeta: f64) -> f64 {
    1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
}

/// Phase lag atan2(2 zeta r, 1 - r^2) of displacement behind force, 0..pi (eq 3.90 with atan2).
pub fn normalized_phase(r: f64, zeta: f64) -> f64 {
    (2.0 * zeta * r).atan2(1.0 - r * r)
}

/// Frequency ratio of the receptance peak, sqrt(1 - 2 zeta^2), or 0 when zeta >= 1/sqrt(2)
/// (eq 3.94).
pub fn normalized_peak_ratio(zeta: f64) -> f64 {
    let a = 1.0 - 2.0 * zeta * zeta;
    if a > 0.0 { a.sqrt() } else { 0.0 }
}

/// Displacement transmissibility X/Y = sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))
/// under base excitation (eq 3.122); also the force isolation ratio T.R. (eq 6.11).
///
/// ```
/// let t = modalkit::model::displacement_transmissibility(2f64.sqrt(), 0.3);
/// assert!((t - 1.0).abs() < 1e-12); // unity at r = sqrt(2) for every zeta
/// ```
pub fn displacement_transmissibility(r: f64, zeta: f64) -> f64 {
    let tz = (2.0 * zeta * r).powi(2);
    ((1.0 + tz) / ((1.0 - r * r).powi(2) + tz)).sqrt()
}

/// Force transmitted to a moving base, normalized: F_T / (k Y) = r^2 X/Y (eq 3.145); equals 2
/// at r = sqrt(2) for every zeta (erratum 11).
pub fn force_transmissibility(r: f64, zeta: f64) -> f64 {
    r * r * displacement_transmissibility(r, zeta)
}

/// Damping ratio from a logarithmic decrement, zeta = delta / sqrt(4 pi^2 + delta^2) (eq 2.148,
/// exact for viscous damping).
///
/// ```
/// // Textbook example 2.9: delta = ln(9.5/1.8)/3 gives zeta = 0.0879.
/// let delta = (9.5f64 / 1.8).ln() / 3.0;
/// assert!((modalkit::model::zeta_from_log_decrement(delta) - 0.0879).abs() < 1e-4);
/// ```
pub fn zeta_from_log_decrement(delta: f64) -> f64 {
    delta / (4.0 * PI * PI + delta * delta).sqrt()
}

/// Logarithmic decrement of one cycle, delta = 2 pi zeta / sqrt(1 - zeta^2) (eq 2.145); infinite
/// for zeta >= 1.
pub fn log_decrement_from_zeta(zeta: f64) -> f64 {
    if zeta >= 1.0 {
        f64::INFINITY
    } else {
        2.0 * PI * zeta / (1.0 - zeta * zeta).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn free_response_satisfies_initial_conditions_in_every_case() {
        for c in [0.0, 0.3, 4.0, 10.0] {
            // k = 25, m = 1: c_cr = 10, so c = 10 is critical.
            let s = Sdof::new(1.0, 25.0, c).unwrap();
            let m = s.free_response(0.02, -0.3, 0.0);
            assert!(close(m.displacement, 0.02, 1e-12), "{c}");
            assert!(close(m.velocity, -0.3, 1e-12), "{c}");
        }
        assert_eq!(
            Sdof::new(1.0, 25.0, 10.0).unwrap().damping_case(),
            DampingCase::CriticallyDamped
        );
        assert_eq!(
            Sdof::new(1.0, 25.0, 12.0).unwrap().damping_case(),
            DampingCase::Overdamped
        );
    }

    #[test]
    fn free_response_obeys_the_equation_of_motion() {
        // Central difference of the velocity must give the acceleration -(c v + k x)/m.
        for c in [0.0, 0.3, 10.0, 30.0] {
            let s = Sdof::new(2.0, 50.0, c).unwrap();
            let h = 1e-5;
            let t = 0.37;
            let a_num = (s.free_response(0.01, 0.2, t + h).velocity
                - s.free_response(0.01, 0.2, t - h).velocity)
                / (2.0 * h);
            let a = s.free_response(0.01, 0.2, t).acceleration;
            assert!(
                (a - a_num).abs() < 1e-6 * (1.0 + a.abs()),
                "c {c}: {a} vs {a_num}"
            );
        }
    }

    #[test]
    fn step_response_settles_at_static_value_and_overshoots_twice_undamped() {
        let s = Sdof::new(2.0, 50.0, 0.0).unwrap();
        let half_period = s.period_s() / 2.0;
        assert!(close(
            s.step_response(half_period).displacement,
            2.0 / 50.0,
            1e-12
        ));
        // Textbook 8.2 numeric check: m = 2, c = 0.6, k = 50 at t = 0.7 s.
        let d = Sdof::new(2.0, 50.0, 0.6).unwrap();
        assert!((d.step_response(0.7).displacement - 0.0370610).abs() < 5e-8);
    }

    #[test]
    fn phase_is_in_the_right_quadrant_above_resonance() {
        let s = Sdof::new(1.0, 1.0, 0.1).unwrap();
        let p = s.harmonic_response(1.0, 3.0).phase_rad;
        assert!(p > PI / 2.0 && p < PI);
        assert!(close(normalized_phase(1.0, 0.05), PI / 2.0, 1e-15));
    }
}
