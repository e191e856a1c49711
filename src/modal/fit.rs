//! Multi-mode curve fitting, the whole chain: LSCF poles over a range of orders,
//! stabilization, automatic (or manual) pole selection, LSFD residues, shapes, MPC, MPD,
//! MAC and the fit error per FRF.

use num_complex::Complex64;
use serde::Serialize;

use super::cluster::{ClusterConfig, RejectedCluster, select_modes};
use super::lscf::{FrfRows, LscfConfig, lscf};
use super::lsfd::{lsfd, shape_fit};
use super::stabilization::{Stabilization, StabilizationConfig, stabilize};
use super::{FrfForm, ModalError, ShapeComponent, mac};

/// Default lowest and highest model order.
pub const DEFAULT_ORDERS: (usize, usize) = (2, 60);

/// Settings of [`fit_modes`]. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FitConfig {
    /// Band fitted, Hz (`None`: every line above 0 Hz).
    pub band_hz: Option<(f64, f64)>,
    /// Model orders, lowest and highest, and the step.
    pub orders: (usize, usize),
    /// Step between model orders.
    pub order_step: usize,
    /// Tolerances of the stabilization diagram.
    pub stabilization: StabilizationConfig,
    /// Clustering of the stable poles.
    pub cluster: ClusterConfig,
    /// Manual selection: for each frequency, the stable pole nearest to it (at the highest
    /// order where it is stable) replaces the automatic choice.
    pub select_hz: Option<Vec<f64>>,
    /// FRF row (output, reference) measured at one DOF in one direction, for modal scaling.
    pub driving_point: Option<(usize, usize)>,
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            band_hz: None,
            orders: DEFAULT_ORDERS,
            order_step: 2,
            stabilization: StabilizationConfig::default(),
            cluster: ClusterConfig::default(),
            select_hz: None,
            driving_point: None,
        }
    }
}

/// One fitted mode.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FittedMode {
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Spread of the cluster's frequencies (standard deviation), Hz.
    pub frequency_spread_hz: f64,
    /// Spread of the cluster's damping ratios (standard deviation).
    pub zeta_spread: f64,
    /// Poles in the cluster (0 for a manual selection).
    pub cluster_size: usize,
    /// Real normal-mode shape, max |value| = 1.
    pub shape: Vec<ShapeComponent>,
    /// Complex shape (same scaling), one entry per output.
    #[serde(skip)]
    pub complex_shape: Vec<Complex64>,
    /// Modal phase collinearity of the complex shape, 0..1 (1: a real, normal mode).
    pub mpc: f64,
    /// Mean phase deviation of the complex shape from its principal direction, degrees.
    pub mpd_deg: f64,
    /// Modal mass for the real shape's scaling, when a driving point was given.
    pub modal_mass: Option<f64>,
    /// Continuous-time pole, rad/s.
    #[serde(skip)]
    pub lambda: Complex64,
}

/// Everything the fit found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FitResult {
    /// The fitted modes, by frequency.
    pub modes: Vec<FittedMode>,
    /// Clusters not taken as modes.
    pub rejected: Vec<RejectedCluster>,
    /// Auto-MAC of the real shapes.
    pub mac: Vec<Vec<f64>>,
    /// Fit error per FRF row, percent.
    pub fit_error_percent: Vec<f64>,
    /// The stabilization diagram the modes were chosen from.
    #[serde(skip)]
    pub stabilization: Stabilization,
    /// The synthesized FRFs on `synthesis_lines`, one per row.
    #[serde(skip)]
    pub synthesized: Vec<Vec<Complex64>>,
    /// The line indices the synthesized FRFs are on.
    #[serde(skip)]
    pub synthesis_lines: Vec<usize>,
    /// The settings used.
    pub settings: FitConfig,
}

/// Runs the chain on the FRF rows (`form` is the rows' form, used by LSFD).
pub fn fit_modes(
    frf: &FrfRows<'_>,
    form: FrfForm,
    outputs: &[String],
    config: &FitConfig,
) -> Result<FitResult, ModalError> {
    let (lo, hi) = config.orders;
    if lo == 0 || hi < lo || config.order_step == 0 {
        return Err(ModalError::BadSetting {
            name: "orders",
            reason: format!("need 1 <= LO <= HI and a step >= 1, got {lo}:{hi}"),
        });
    }
    let orders: Vec<usize> = (lo..=hi).step_by(config.order_step).collect();
    let band = config.band_hz.or(Some((f64::MIN_POSITIVE, f64::INFINITY)));
    let poles = lscf(
        frf,
        &LscfConfig {
            band_hz: band,
            orders,
        },
    )?;
    let mut stab_config = config.stabilization.clone();
    if stab_config.band_hz.is_none() {
        stab_config.band_hz = Some(poles.band_hz);
    }
    let stabilization = stabilize(&poles.orders, &stab_config);
    let selection = select_modes(&stabilization, &config.cluster);
    let mut chosen: Vec<(f64, f64, f64, f64, usize, Complex64)> = selection
        .modes
        .iter()
        .map(|m| {
            (
                m.frequency_hz,
                m.zeta,
                m.frequency_spread_hz,
                m.zeta_spread,
                m.cluster_size,
                m.pole.lambda,
            )
        })
        .collect();
    if let Some(targets) = &config.select_hz {
        chosen = targets
            .iter()
            .filter_map(|&t| {
                stabilization
                    .poles
                    .iter()
                    .filter(|p| p.stability >= config.cluster.min_stability)
                    .min_by(|a, b| {
                        (a.pole.frequency_hz - t)
                            .abs()
                            .total_cmp(&(b.pole.frequency_hz - t).abs())
                            .then(b.order.cmp(&a.order))
                    })
                    .map(|p| (p.pole.frequency_hz, p.pole.zeta, 0.0, 0.0, 0, p.pole.lambda))
            })
            .collect();
    }
    let lambdas: Vec<Complex64> = chosen.iter().map(|c| c.5).collect();
    let fit = lsfd(frf, form, &lambdas, Some(poles.band_hz))?;
    let modes: Vec<FittedMode> = chosen
        .iter()
        .enumerate()
        .map(|(r, c)| {
            let s = shape_fit(&fit.residues[r], frf.references, c.5, config.driving_point);
            FittedMode {
                frequency_hz: c.0,
                zeta: c.1,
                frequency_spread_hz: c.2,
                zeta_spread: c.3,
                cluster_size: c.4,
                shape: outputs
                    .iter()
                    .zip(&s.real)
                    .map(|(o, v)| ShapeComponent {
                        output: o.clone(),
                        value: *v,
                    })
                    .collect(),
                complex_shape: s.complex,
                mpc: s.mpc,
                mpd_deg: s.mpd_deg,
                modal_mass: s.modal_mass,
                lambda: c.5,
            }
        })
        .collect();
    let mac_matrix = modes
        .iter()
        .map(|a| {
            modes
                .iter()
                .map(|b| {
                    let va: Vec<f64> = a.shape.iter().map(|c| c.value).collect();
                    let vb: Vec<f64> = b.shape.iter().map(|c| c.value).collect();
                    mac(&va, &vb).unwrap_or(f64::NAN)
                })
                .collect()
        })
        .collect();
    Ok(FitResult {
        modes,
        rejected: selection.rejected,
        mac: mac_matrix,
        fit_error_percent: fit.fit_error_percent,
        stabilization,
        synthesized: fit.synthesized,
        synthesis_lines: fit.lines,
        settings: config.clone(),
    })
}

/// [`fit_modes`] on peak-picking's inputs: one reference, the outputs' FRFs converted to the
/// first output's form, weighted by coherence where it carries information.
///
/// ```
/// use modalkit::modal::fit::{fit_outputs, FitConfig};
/// use modalkit::modal::{FrfForm, ModalFrf};
/// use num_complex::Complex64;
/// let f: Vec<f64> = (0..=800).map(|k| k as f64 * 0.05).collect();
/// let h = |fk: f64, fn_hz: f64, z: f64| {
///     let (w, wn) = (2.0 * std::f64::consts::PI * fk, 2.0 * std::f64::consts::PI * fn_hz);
///     Complex64::new(1.0, 0.0) / Complex64::new(wn * wn - w * w, 2.0 * z * wn * w)
/// };
/// let x1: Vec<Complex64> = f.iter().map(|&fk| h(fk, 10.0, 0.02) + h(fk, 25.0, 0.01)).collect();
/// let x2: Vec<Complex64> = f.iter().map(|&fk| h(fk, 10.0, 0.02) - h(fk, 25.0, 0.01)).collect();
/// let outs = [ModalFrf::new("x1", FrfForm::Receptance, x1), ModalFrf::new("x2", FrfForm::Receptance, x2)];
/// let cfg = FitConfig { band_hz: Some((2.0, 38.0)), orders: (2, 30), ..Default::default() };
/// let res = fit_outputs(&f, &outs, &cfg).unwrap();
/// assert_eq!(res.modes.len(), 2);
/// assert!((res.modes[1].frequency_hz - 25.0).abs() < 1e-3);
/// ```
pub fn fit_outputs(
    frequency_hz: &[f64],
    outputs: &[super::ModalFrf],
    config: &FitConfig,
) -> Result<FitResult, ModalError> {
    let first = outputs.first().ok_or(ModalError::NoOutputs)?;
    let form = first.form;
    let rows: Vec<Vec<Complex64>> = outputs
        .iter()
        .map(|o| super::in_form(&o.values, frequency_hz, o.form, form))
        .collect();
    let weights: Option<Vec<Vec<f64>>> = outputs.iter().all(|o| o.coherence.is_some()).then(|| {
        outputs
            .iter()
            .map(|o| {
                o.coherence
                    .as_ref()
                    .expect("checked")
                    .iter()
                    .map(|g| g.clamp(0.0, 1.0))
                    .collect()
            })
            .collect()
    });
    let names: Vec<String> = outputs.iter().map(|o| o.name.clone()).collect();
    let frf = FrfRows {
        frequency_hz,
        rows: &rows,
        references: 1,
        weights: weights.as_deref(),
    };
    fit_modes(&frf, form, &names, config)
}
