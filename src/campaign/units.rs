//! Units of campaign channels: the factor to SI of a force or motion unit, and a sensor's
//! calibration applied to a record in volts.
//!
//! ```
//! use modalkit::campaign::to_si;
//! assert_eq!(to_si("kN"), Some((1000.0, "N")));
//! assert_eq!(to_si("g").unwrap().1, "m/s^2");
//! assert!(to_si("V").is_none());
//! ```

use crate::frf::FrfForm;
use crate::frf::form::motion_unit;

/// Pound-force in newtons (exact by definition of the avoirdupois pound and standard gravity).
pub const LBF_IN_N: f64 = 4.448_221_615_260_5;

/// Factor to SI and the SI unit of a force or motion unit (`None`: not one modalkit knows).
pub fn to_si(unit: &str) -> Option<(f64, &'static str)> {
    match unit.trim() {
        "N" => return Some((1.0, "N")),
        "kN" => return Some((1e3, "N")),
        "lbf" => return Some((LBF_IN_N, "N")),
        _ => {}
    }
    let m = motion_unit(unit);
    m.form.map(|f| {
        (
            m.to_si,
            match f {
                FrfForm::Receptance => "m",
                FrfForm::Mobility => "m/s",
                FrfForm::Accelerance => "m/s^2",
            },
        )
    })
}

/// Factor from a record's voltage unit to volts (`V`, `mV`, or no unit, taken as volts).
pub fn volts(unit: &str) -> Option<f64> {
    match unit.trim() {
        "V" | "v" | "" => Some(1.0),
        "mV" | "mv" => Some(1e-3),
        _ => None,
    }
}
