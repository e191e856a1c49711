//! Which FRF was measured (receptance, mobility, accelerance) from the channels' units, and
//! conversion between the forms.
//!
//! Receptance is X/F (displacement over force), mobility j w X/F (velocity over force) and
//! accelerance -w^2 X/F (acceleration over force). The output channel's unit decides which one a
//! measurement is: `m/s^2` (or `g`) over `N` is accelerance.

use num_complex::Complex64;

/// Standard gravity in m/s^2 (CGPM 1901), for outputs measured in `g`.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

pub use crate::model::FrfForm;

/// The form written for an output whose unit is not a motion unit (no [`FrfForm`]); a known
/// form is written as [`FrfForm::name`].
pub const UNKNOWN_FORM: &str = "unknown";

/// Parses [`FrfForm::name`] (`inertance` is accepted for accelerance).
///
/// ```
/// use modalkit::frf::form::{parse_form, FrfForm};
/// assert_eq!(parse_form("Inertance"), Some(FrfForm::Accelerance));
/// assert_eq!(parse_form("unknown"), None);
/// ```
pub fn parse_form(s: &str) -> Option<FrfForm> {
    match s.trim().to_ascii_lowercase().as_str() {
        "receptance" => Some(FrfForm::Receptance),
        "mobility" => Some(FrfForm::Mobility),
        "accelerance" | "inertance" => Some(FrfForm::Accelerance),
        _ => None,
    }
}

/// Its [`FrfForm::name`].
impl std::fmt::Display for FrfForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// [`parse_form`], with a message naming the forms.
///
/// ```
/// use modalkit::frf::FrfForm;
/// assert_eq!("mobility".parse::<FrfForm>(), Ok(FrfForm::Mobility));
/// assert!("unknown".parse::<FrfForm>().is_err());
/// ```
impl std::str::FromStr for FrfForm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_form(s).ok_or_else(|| format!("'{s}' is not receptance, mobility or accelerance"))
    }
}

/// Power of j w relating a form to receptance (0, 1, 2).
fn order(form: FrfForm) -> i32 {
    match form {
        FrfForm::Receptance => 0,
        FrfForm::Mobility => 1,
        FrfForm::Accelerance => 2,
    }
}

/// A motion unit: its form and the factor to SI (m, m/s, m/s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionUnit {
    /// `None` when the unit is not a motion unit modalkit knows (e.g. `V`).
    pub form: Option<FrfForm>,
    /// Multiply by this to get m, m/s or m/s^2.
    pub to_si: f64,
}

/// The form a response unit implies, and its factor to SI.
///
/// ```
/// use modalkit::frf::form::{motion_unit, FrfForm};
/// assert_eq!(motion_unit("m/s^2").form, Some(FrfForm::Accelerance));
/// assert_eq!(motion_unit("g").form, Some(FrfForm::Accelerance));
/// assert_eq!(motion_unit("mm/s").form, Some(FrfForm::Mobility));
/// assert_eq!(motion_unit("um").form, Some(FrfForm::Receptance));
/// assert_eq!(motion_unit("V").form, None);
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
        "m/s^2" | "m/s2" | "m*s^-2" | "ms^-2" => (Some(FrfForm::Accelerance), 1.0),
        "mm/s^2" | "mm/s2" => (Some(FrfForm::Accelerance), 1e-3),
        "g" | "G" => (Some(FrfForm::Accelerance), STANDARD_GRAVITY),
        "mg" => (Some(FrfForm::Accelerance), 1e-3 * STANDARD_GRAVITY),
        "in/s^2" | "in/s2" => (Some(FrfForm::Accelerance), 0.0254),
        "m/s" => (Some(FrfForm::Mobility), 1.0),
        "mm/s" => (Some(FrfForm::Mobility), 1e-3),
        "um/s" => (Some(FrfForm::Mobility), 1e-6),
        "in/s" | "ips" => (Some(FrfForm::Mobility), 0.0254),
        "m" => (Some(FrfForm::Receptance), 1.0),
        "mm" => (Some(FrfForm::Receptance), 1e-3),
        "um" => (Some(FrfForm::Receptance), 1e-6),
        "in" => (Some(FrfForm::Receptance), 0.0254),
        _ => (None, 1.0),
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
/// finite answer: those bins become NaN. Units are unchanged (SI in, SI out; see
/// [`motion_unit`] for the factor of `g`, `mm/s`, ...).
///
/// ```
/// use modalkit::frf::form::{convert, FrfForm};
/// use num_complex::Complex64;
/// let f = [0.0, 1.0];
/// let receptance = [Complex64::new(1.0, 0.0); 2];
/// let acc = convert(&receptance, &f, FrfForm::Receptance, FrfForm::Accelerance);
/// let w = 2.0 * std::f64::consts::PI;
/// assert!((acc[1].re + w * w).abs() < 1e-9);
/// let back = convert(&acc, &f, FrfForm::Accelerance, FrfForm::Receptance);
/// assert!((back[1].re - 1.0).abs() < 1e-12);
/// assert!(back[0].re.is_nan());
/// ```
pub fn convert(
    h: &[Complex64],
    frequency_hz: &[f64],
    from: FrfForm,
    to: FrfForm,
) -> Vec<Complex64> {
    let k = order(to) - order(from);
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
        .collect()
}

/// The SI unit of a form's motion quantity: `m`, `m/s` or `m/s^2`.
pub fn si_motion_unit(form: FrfForm) -> &'static str {
    match form {
        FrfForm::Receptance => "m",
        FrfForm::Mobility => "m/s",
        FrfForm::Accelerance => "m/s^2",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mobility_of_receptance_leads_by_90_degrees() {
        let f = [10.0];
        let h = [Complex64::new(2.0, 0.0)];
        let m = convert(&h, &f, FrfForm::Receptance, FrfForm::Mobility);
        assert!((m[0].arg() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((m[0].norm() - 2.0 * 2.0 * std::f64::consts::PI * 10.0).abs() < 1e-9);
        // And back again through the model's own conversion.
        let w = 2.0 * std::f64::consts::PI * 10.0;
        assert!((FrfForm::Mobility.from_receptance(h[0], w) - m[0]).norm() < 1e-9);
    }
}
