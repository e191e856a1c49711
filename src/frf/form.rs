//! Which FRF was measured (receptance, mobility, accelerance) from the channels' units, and
//! conversion between the forms.
//!
//! Receptance is X/F (displacement over force), mobility j w X/F (velocity over force) and
//! accelerance -w^2 X/F (acceleration over force). The output channel's unit decides which one a
//! measurement is: `m/s^2` (or `g`) over `N` is accelerance.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Standard gravity in m/s^2 (CGPM 1901), for outputs measured in `g`.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// The FRF form: what kind of motion over force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrfForm {
    /// Displacement over force, X/F (m/N).
    Receptance,
    /// Velocity over force, j w X/F ((m/s)/N).
    Mobility,
    /// Acceleration over force, -w^2 X/F ((m/s^2)/N).
    Accelerance,
    /// The output's unit is not a motion unit modalkit knows (e.g. `V`).
    Unknown,
}

impl FrfForm {
    /// The name used in JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            FrfForm::Receptance => "receptance",
            FrfForm::Mobility => "mobility",
            FrfForm::Accelerance => "accelerance",
            FrfForm::Unknown => "unknown",
        }
    }

    /// Parses [`FrfForm::name`].
    pub fn parse(s: &str) -> Option<FrfForm> {
        match s.trim().to_ascii_lowercase().as_str() {
            "receptance" => Some(FrfForm::Receptance),
            "mobility" => Some(FrfForm::Mobility),
            "accelerance" | "inertance" => Some(FrfForm::Accelerance),
            "unknown" => Some(FrfForm::Unknown),
            _ => None,
        }
    }

    /// Power of j w relating this form to receptance (0, 1, 2).
    fn order(self) -> Option<i32> {
        match self {
            FrfForm::Receptance => Some(0),
            FrfForm::Mobility => Some(1),
            FrfForm::Accelerance => Some(2),
            FrfForm::Unknown => None,
        }
    }
}

/// A motion unit: its form and the factor to SI (m, m/s, m/s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionUnit {
    pub form: FrfForm,
    /// Multiply by this to get m, m/s or m/s^2.
    pub to_si: f64,
}

/// The form a response unit implies, and its factor to SI.
///
/// ```
/// use modalkit::frf::form::{motion_unit, FrfForm};
/// assert_eq!(motion_unit("m/s^2").form, FrfForm::Accelerance);
/// assert_eq!(motion_unit("g").form, FrfForm::Accelerance);
/// assert_eq!(motion_unit("mm/s").form, FrfForm::Mobility);
/// assert_eq!(motion_unit("um").form, FrfForm::Receptance);
/// assert_eq!(motion_unit("V").form, FrfForm::Unknown);
/// ```
pub fn motion_unit(unit: &str) -> MotionUnit {
    let u: String = unit
        .trim()
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .replace('²', "^2")
        .replace("**", "^")
        .replace("µ", "u")
        .replace("μ", "u");
    let (form, to_si) = match u.as_str() {
        "m/s^2" | "m/s2" | "m*s^-2" | "ms^-2" => (FrfForm::Accelerance, 1.0),
        "mm/s^2" | "mm/s2" => (FrfForm::Accelerance, 1e-3),
        "g" | "G" => (FrfForm::Accelerance, STANDARD_GRAVITY),
        "mg" => (FrfForm::Accelerance, 1e-3 * STANDARD_GRAVITY),
        "in/s^2" | "in/s2" => (FrfForm::Accelerance, 0.0254),
        "m/s" => (FrfForm::Mobility, 1.0),
        "mm/s" => (FrfForm::Mobility, 1e-3),
        "um/s" => (FrfForm::Mobility, 1e-6),
        "in/s" | "ips" => (FrfForm::Mobility, 0.0254),
        "m" => (FrfForm::Receptance, 1.0),
        "mm" => (FrfForm::Receptance, 1e-3),
        "um" => (FrfForm::Receptance, 1e-6),
        "in" => (FrfForm::Receptance, 0.0254),
        _ => (FrfForm::Unknown, 1.0),
    };
    MotionUnit { form, to_si }
}

/// The unit of an FRF: `output/input`, parenthesized where needed (`(m/s^2)/N`), `1/N` or
/// `?/N` when a unit is missing.
///
/// ```
/// assert_eq!(modalkit::frf::form::frf_unit("m/s^2", "N"), "(m/s^2)/N");
/// assert_eq!(modalkit::frf::form::frf_unit("g", "N"), "g/N");
/// ```
pub fn frf_unit(output_unit: &str, input_unit: &str) -> String {
    let wrap = |u: &str| {
        if u.is_empty() {
            "?".to_string()
        } else if u.contains('/') || u.contains(' ') {
            format!("({u})")
        } else {
            u.to_string()
        }
    };
    format!("{}/{}", wrap(output_unit), wrap(input_unit))
}

/// Converts an FRF between forms by multiplying with (j w)^k: receptance -> mobility is one
/// factor j w, receptance -> accelerance is (j w)^2 = -w^2. Dividing by j w at 0 Hz has no
/// finite answer: those bins become NaN. `Unknown` on either side returns `None`.
///
/// ```
/// use modalkit::frf::form::{convert, FrfForm};
/// use num_complex::Complex64;
/// let f = [0.0, 1.0];
/// let receptance = [Complex64::new(1.0, 0.0); 2];
/// let acc = convert(&receptance, &f, FrfForm::Receptance, FrfForm::Accelerance).unwrap();
/// let w = 2.0 * std::f64::consts::PI;
/// assert!((acc[1].re + w * w).abs() < 1e-9);
/// let back = convert(&acc, &f, FrfForm::Accelerance, FrfForm::Receptance).unwrap();
/// assert!((back[1].re - 1.0).abs() < 1e-12);
/// assert!(back[0].re.is_nan());
/// ```
pub fn convert(
    h: &[Complex64],
    frequency_hz: &[f64],
    from: FrfForm,
    to: FrfForm,
) -> Option<Vec<Complex64>> {
    let k = to.order()? - from.order()?;
    Some(
        h.iter()
            .zip(frequency_hz)
            .map(|(v, f)| {
                let jw = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
                if k < 0 && *f == 0.0 {
                    Complex64::new(f64::NAN, f64::NAN)
                } else {
                    v * jw.powi(k)
                }
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mobility_of_receptance_leads_by_90_degrees() {
        let f = [10.0];
        let h = [Complex64::new(2.0, 0.0)];
        let m = convert(&h, &f, FrfForm::Receptance, FrfForm::Mobility).unwrap();
        assert!((m[0].arg() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((m[0].norm() - 2.0 * 2.0 * std::f64::consts::PI * 10.0).abs() < 1e-9);
        assert!(convert(&h, &f, FrfForm::Unknown, FrfForm::Mobility).is_none());
        assert_eq!(FrfForm::parse("Inertance"), Some(FrfForm::Accelerance));
    }
}
