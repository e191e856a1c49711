//! `model`: the analytic SDOF properties and the MDOF modes.

use crate::commands::model::{MdofOutput, SdofOutput};
use crate::model::{ShapeNormalization, log_decrement_from_zeta};

impl SdofOutput {
    /// The text `modalkit model sdof` prints: one row per property (natural and damped
    /// frequency in rad/s and Hz, period, critical damping, c, zeta and the damping case, the
    /// log decrement when underdamped), value and unit.
    pub fn summary(&self) -> String {
        let s = &self.system;
        let zeta = s.zeta();
        let rows: Vec<(&str, String, &str)> = vec![
            ("natural frequency", format!("{:.6}", s.omega_n()), "rad/s"),
            (
                "natural frequency",
                format!("{:.6}", s.natural_frequency_hz()),
                "Hz",
            ),
            ("period", format!("{:.6}", s.period_s()), "s"),
            (
                "critical damping",
                format!("{:.6}", s.critical_damping()),
                "kg/s",
            ),
            (
                "damping coefficient",
                format!("{:.6}", s.damping_kg_per_s),
                "kg/s",
            ),
            ("damping ratio zeta", format!("{zeta:.6}"), ""),
            (
                "damping case",
                s.damping_case().as_str().replace('_', " "),
                "",
            ),
            ("damped frequency", format!("{:.6}", s.omega_d()), "rad/s"),
            (
                "damped frequency",
                format!("{:.6}", s.damped_frequency_hz()),
                "Hz",
            ),
            (
                "log decrement",
                if zeta < 1.0 {
                    format!("{:.6}", log_decrement_from_zeta(zeta))
                } else {
                    "-".into()
                },
                "",
            ),
        ];
        let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
        let mut out = String::new();
        for (name, value, unit) in rows {
            outln!(out, "{name:<width$}  {value:>14} {unit}");
        }
        out
    }
}

impl MdofOutput {
    /// The text `modalkit model mdof` prints: per mode w_n, f_n, zeta (`rigid` for a
    /// rigid-body mode) and the shape scaled so that its largest component is +1.
    ///
    /// ```
    /// use modalkit::commands::model::{MdofRequest, mdof};
    /// let out = mdof(&MdofRequest {
    ///     mass: "1,0;0,1".into(),
    ///     stiffness: "2,-1;-1,2".into(),
    ///     damping: None,
    ///     zeta: None,
    /// })
    /// .unwrap();
    /// let text = out.summary();
    /// // w_1 = 1 rad/s, shape [1, 1]; w_2 = sqrt(3) rad/s, shape [1, -1].
    /// assert!(text.contains("1        1.000000"), "{text}");
    /// assert!(text.contains("[1.0000, 1.0000]"), "{text}");
    /// ```
    pub fn summary(&self) -> String {
        let modes = &self.modes;
        let mut out = String::new();
        outln!(
            out,
            "{:>4}  {:>14}  {:>12}  {:>9}  shape (largest component +1)",
            "mode",
            "w_n [rad/s]",
            "f_n [Hz]",
            "zeta"
        );
        for i in 0..modes.len() {
            let shape = modes
                .shape(i, ShapeNormalization::MaxAbs)
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", ");
            let zeta = match modes.zeta[i] {
                Some(z) => format!("{z:.5}"),
                None => "rigid".into(),
            };
            outln!(
                out,
                "{:>4}  {:>14.6}  {:>12.6}  {:>9}  [{shape}]",
                i + 1,
                modes.natural_frequency_rad_s[i],
                modes.natural_frequency_hz[i],
                zeta
            );
        }
        out
    }
}
