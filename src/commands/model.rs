//! `model sdof` and `model mdof`: analytic natural frequencies, damping and mode shapes of
//! lumped systems (no input file).

use schemars::JsonSchema;
use serde::Serialize;

use super::{CommandError, Envelope, Inputs};
use crate::model::log_decrement_from_zeta;
use crate::model::{DampingModel, Modes};
use crate::model::{Mdof, ModelError, Sdof, ShapeNormalization};

/// An SDOF system m x'' + c x' + k x = F. With the `cli` feature these are the flags of
/// `modalkit model sdof`; their docs are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct SdofRequest {
    /// Mass m in kg.
    #[cfg_attr(feature = "cli", arg(long = "mass", value_name = "KG"))]
    pub mass_kg: f64,
    /// Stiffness k in N/m.
    #[cfg_attr(feature = "cli", arg(long = "stiffness", value_name = "N_PER_M"))]
    pub stiffness_n_per_m: f64,
    /// Viscous damping coefficient c in kg/s (N s/m). Default 0.
    #[cfg_attr(
        feature = "cli",
        arg(long = "damping", value_name = "C", conflicts_with = "zeta")
    )]
    pub damping_kg_per_s: Option<f64>,
    /// Damping ratio zeta = c / (2 sqrt(k m)) instead of `damping_kg_per_s`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "Z"))]
    pub zeta: Option<f64>,
}

/// `settings` of the `model sdof` document (the values given).
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct SdofSettings {
    /// kg.
    pub mass_kg: f64,
    /// N/m.
    pub stiffness_n_per_m: f64,
    /// kg/s, as given.
    pub damping_kg_per_s: Option<f64>,
    /// As given.
    pub zeta: Option<f64>,
}

/// The SDOF system's properties.
#[derive(Debug, Clone)]
pub struct SdofOutput {
    /// The settings given.
    pub settings: SdofSettings,
    /// The system.
    pub system: Sdof,
}

/// Builds the SDOF system.
///
/// ```
/// use modalkit::commands::model::{SdofRequest, sdof};
/// let out = sdof(&SdofRequest {
///     mass_kg: 1.0,
///     stiffness_n_per_m: 1000.0,
///     damping_kg_per_s: None,
///     zeta: Some(0.05),
/// })
/// .unwrap();
/// // f_n = sqrt(k/m) / 2 pi = 5.033 Hz.
/// assert!((out.system.natural_frequency_hz() - 5.0329).abs() < 1e-4);
/// assert!((out.system.zeta() - 0.05).abs() < 1e-12);
/// ```
pub fn sdof(req: &SdofRequest) -> Result<SdofOutput, CommandError> {
    let system = match req.zeta {
        Some(z) => Sdof::with_zeta(req.mass_kg, req.stiffness_n_per_m, z),
        None => Sdof::new(
            req.mass_kg,
            req.stiffness_n_per_m,
            req.damping_kg_per_s.unwrap_or(0.0),
        ),
    }
    .map_err(|e| model_error(e, SDOF_HINT))?;
    Ok(SdofOutput {
        settings: SdofSettings {
            mass_kg: req.mass_kg,
            stiffness_n_per_m: req.stiffness_n_per_m,
            damping_kg_per_s: req.damping_kg_per_s,
            zeta: req.zeta,
        },
        system,
    })
}

const SDOF_HINT: &str =
    "give `mass` in kg and `stiffness` in N/m as positive numbers, damping as 0 or more";

fn model_error(e: ModelError, hint: &str) -> CommandError {
    CommandError::Data {
        message: e.to_string(),
        hint: Some(hint.to_string()),
    }
}

#[derive(Serialize, JsonSchema)]
struct Pole {
    re: f64,
    im: f64,
}

#[derive(Serialize, JsonSchema)]
struct SdofUnits {
    mass: &'static str,
    stiffness: &'static str,
    damping: &'static str,
    frequency: &'static str,
}

#[derive(Serialize, JsonSchema)]
struct SdofBody {
    natural_frequency_rad_s: f64,
    natural_frequency_hz: f64,
    period_s: f64,
    zeta: f64,
    critical_damping: f64,
    damping_coefficient: f64,
    damped_frequency_rad_s: f64,
    damped_frequency_hz: f64,
    damping_case: &'static str,
    /// null when not finite (zeta >= 1).
    #[schemars(with = "Option<f64>")]
    log_decrement: f64,
    receptance_peak_frequency_hz: f64,
    static_compliance_m_per_n: f64,
    poles: Vec<Pole>,
    units: SdofUnits,
}

impl SdofOutput {
    /// The JSON Schema of the `model sdof` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, SdofSettings, SdofBody>>()
    }

    /// The `model sdof` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let s = &self.system;
        let zeta = s.zeta();
        let body = SdofBody {
            natural_frequency_rad_s: s.omega_n(),
            natural_frequency_hz: s.natural_frequency_hz(),
            period_s: s.period_s(),
            zeta,
            critical_damping: s.critical_damping(),
            damping_coefficient: s.damping_kg_per_s,
            damped_frequency_rad_s: s.omega_d(),
            damped_frequency_hz: s.damped_frequency_hz(),
            damping_case: s.damping_case().as_str(),
            log_decrement: log_decrement_from_zeta(zeta),
            receptance_peak_frequency_hz: s.peak_frequency_rad_s() / (2.0 * std::f64::consts::PI),
            static_compliance_m_per_n: 1.0 / s.stiffness_n_per_m,
            poles: s
                .poles()
                .iter()
                .map(|p| Pole { re: p.re, im: p.im })
                .collect(),
            units: SdofUnits {
                mass: "kg",
                stiffness: "N/m",
                damping: "kg/s",
                frequency: "rad/s and Hz",
            },
        };
        Envelope::new("model sdof", &Inputs::none(), &self.settings, &[], &body).to_value()
    }
}

/// A lumped MDOF system M x'' + C x' + K x = F, matrices in the text form of
/// [`Mdof::parse`] (rows separated by `;`, entries by `,`), kept as given for the document's
/// `settings`. With the `cli` feature these are the flags of `modalkit model mdof`; their docs
/// are its `--help`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct MdofRequest {
    /// Mass matrix M in kg: rows separated by ';', entries by ',' (e.g. "2,0;0,1").
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "M11,M12;M21,M22", allow_hyphen_values = true)
    )]
    pub mass: String,
    /// Stiffness matrix K in N/m, same layout.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "K11,K12;K21,K22", allow_hyphen_values = true)
    )]
    pub stiffness: String,
    /// Damping matrix C in kg/s, same layout (general viscous damping allowed).
    #[cfg_attr(
        feature = "cli",
        arg(
            long,
            value_name = "C11,C12;C21,C22",
            allow_hyphen_values = true,
            conflicts_with = "zeta"
        )
    )]
    pub damping: Option<String>,
    /// Modal damping ratios instead of `damping`, one per mode in order of frequency (the last
    /// repeats), e.g. 0.02 or 0.01,0.02,0.03.
    #[cfg_attr(
        feature = "cli",
        arg(long, value_name = "Z1,Z2,...", value_delimiter = ',')
    )]
    pub zeta: Option<Vec<f64>>,
}

/// `settings` of the `model mdof` document.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct MdofSettings {
    /// As given.
    pub mass: String,
    /// As given.
    pub stiffness: String,
    /// As given.
    pub damping: Option<String>,
    /// As given.
    pub zeta: Option<Vec<f64>>,
    /// Degrees of freedom.
    pub dofs: usize,
}

/// The MDOF system's modes.
#[derive(Debug, Clone)]
pub struct MdofOutput {
    /// The settings used.
    pub settings: MdofSettings,
    /// Natural frequencies, damping and shapes, in order of frequency (at least one).
    pub modes: Modes,
}

const MATRIX_HINT: &str = "write each matrix as rows separated by ';' and entries by ',', \
    e.g. `mass` \"2,0;0,1\"; all matrices must be square and the same size, M and K \
    symmetric, M positive definite";

/// Solves the MDOF system's eigenproblem.
///
/// ```
/// use modalkit::commands::model::{MdofRequest, mdof};
/// // Two unit masses, each on a 1000 N/m spring to ground: both modes at sqrt(1000) rad/s.
/// let out = mdof(&MdofRequest {
///     mass: "1,0;0,1".into(),
///     stiffness: "1000,0;0,1000".into(),
///     damping: None,
///     zeta: None,
/// })
/// .unwrap();
/// assert_eq!(out.modes.natural_frequency_rad_s.len(), 2);
/// assert!((out.modes.natural_frequency_rad_s[0] - 1000f64.sqrt()).abs() < 1e-9);
/// ```
pub fn mdof(req: &MdofRequest) -> Result<MdofOutput, CommandError> {
    let mut sys = Mdof::parse(&req.mass, &req.stiffness, req.damping.as_deref())
        .map_err(|e| model_error(e, MATRIX_HINT))?;
    if let Some(z) = &req.zeta {
        sys = sys.with_modal_damping(z).map_err(|e| {
            model_error(
                e,
                "`zeta` takes damping ratios >= 0, e.g. 0.02 or 0.01,0.02",
            )
        })?;
    }
    let modes = sys.modes().map_err(|e| {
        model_error(
            e,
            "the stiffness matrix must be positive semi-definite (a stable structure)",
        )
    })?;
    if modes.is_empty() {
        return Err(CommandError::Data {
            message: "the model has no degrees of freedom".into(),
            hint: None,
        });
    }
    Ok(MdofOutput {
        settings: MdofSettings {
            mass: req.mass.clone(),
            stiffness: req.stiffness.clone(),
            damping: req.damping.clone(),
            zeta: req.zeta.clone(),
            dofs: sys.dofs(),
        },
        modes,
    })
}

#[derive(Serialize, JsonSchema)]
struct MdofMode {
    mode: usize,
    natural_frequency_rad_s: f64,
    natural_frequency_hz: f64,
    eigenvalue: f64,
    zeta: Option<f64>,
    rigid_body: bool,
    shape: Vec<f64>,
    shape_mass_normalized: Vec<f64>,
}

#[derive(Serialize, JsonSchema)]
struct MdofBody<'a> {
    modes: Vec<MdofMode>,
    shape_normalization: &'static str,
    zeta_method: &'a DampingModel,
}

impl MdofOutput {
    /// The JSON Schema of the `model mdof` document.
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<Envelope<'static, MdofSettings, MdofBody<'static>>>()
    }

    /// The `model mdof` JSON document.
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let m = &self.modes;
        let body = MdofBody {
            modes: (0..m.len())
                .map(|i| MdofMode {
                    mode: i + 1,
                    natural_frequency_rad_s: m.natural_frequency_rad_s[i],
                    natural_frequency_hz: m.natural_frequency_hz[i],
                    eigenvalue: m.eigenvalues[i],
                    zeta: m.zeta[i],
                    rigid_body: m.rigid_body[i],
                    shape: m.shape(i, ShapeNormalization::MaxAbs),
                    shape_mass_normalized: m.shape(i, ShapeNormalization::Mass),
                })
                .collect(),
            shape_normalization: "max_abs (largest component +1); shape_mass_normalized has u^T M u = 1",
            zeta_method: &m.zeta_method,
        };
        Envelope::new("model mdof", &Inputs::none(), &self.settings, &[], &body).to_value()
    }
}
