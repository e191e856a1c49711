//! Pole stabilization across model orders, shared by LSCF (`modal`) and SSI (`oma`).
//!
//! Each order's poles are first screened: poles with zeta <= 0 (unstable), zeta above
//! [`StabilizationConfig::max_zeta`] (non-physical / noise) or a natural frequency outside the
//! band are dropped and counted. Every remaining pole at order n is compared with the pole of
//! the previous order in the list that is nearest in frequency, and classified:
//!
//! - `New`: no earlier pole within the frequency tolerance (or the first order),
//! - `Frequency`: |f - f'| / f' <= `freq_tol`,
//! - `FrequencyDamping`: also |zeta - zeta'| / max(zeta', [`ZETA_FLOOR`]) <= `zeta_tol`,
//! - `Stable`: also 1 - MAC(v, v') <= `mac_tol` (only when both poles carry a vector).
//!
//! Defaults: 1 % in frequency, 5 % in damping, 2 % in MAC (the values of commercial PolyMAX
//! implementations and of the OMA literature).
//!
//! ```
//! use modalkit::modal::{stabilize, OrderPoles, Pole, Stability, StabilizationConfig};
//! let orders: Vec<OrderPoles> = (2..6)
//!     .map(|n| OrderPoles { order: n, poles: vec![Pole::from_frequency(10.0 + 1e-4 * n as f64, 0.02, None)] })
//!     .collect();
//! let s = stabilize(&orders, &StabilizationConfig::default());
//! assert_eq!(s.poles[0].stability, Stability::New);
//! assert!(s.poles[1..].iter().all(|p| p.stability == Stability::FrequencyDamping));
//! ```

use serde::Serialize;

use super::pole::{OrderPoles, Pole};
use super::shapes::mac_complex;

/// Default relative frequency tolerance between consecutive orders.
pub const DEFAULT_FREQ_TOL: f64 = 0.01;
/// Default relative damping tolerance between consecutive orders.
pub const DEFAULT_ZETA_TOL: f64 = 0.05;
/// Default tolerance on 1 - MAC of the pole vectors between consecutive orders.
pub const DEFAULT_MAC_TOL: f64 = 0.02;
/// Damping differences are relative to at least this damping ratio: the scatter of a damping
/// estimate over orders does not shrink with the damping, so below about 0.5 % a relative
/// tolerance becomes unattainable (a 0.05 % mode whose estimate moves by 0.01 % between
/// orders would move by 20 %), and a nearly undamped mode would never look stable.
pub const ZETA_FLOOR: f64 = 0.005;
/// Poles more damped than this are taken as noise or computational poles, not modes of a
/// lightly damped structure.
pub const DEFAULT_MAX_ZETA: f64 = 0.2;

/// Tolerances and screening limits. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct StabilizationConfig {
    /// Relative frequency difference allowed between consecutive orders.
    pub freq_tol: f64,
    /// Relative damping difference allowed between consecutive orders.
    pub zeta_tol: f64,
    /// 1 - MAC of the pole vectors allowed between consecutive orders.
    pub mac_tol: f64,
    /// Poles with a larger damping ratio are dropped.
    pub max_zeta: f64,
    /// Poles outside this band (Hz) are dropped; `None` keeps every frequency above 0.
    pub band_hz: Option<(f64, f64)>,
}

impl Default for StabilizationConfig {
    fn default() -> Self {
        StabilizationConfig {
            freq_tol: DEFAULT_FREQ_TOL,
            zeta_tol: DEFAULT_ZETA_TOL,
            mac_tol: DEFAULT_MAC_TOL,
            max_zeta: DEFAULT_MAX_ZETA,
            band_hz: None,
        }
    }
}

/// How well a pole agrees with the previous order (ordered: each class implies the ones before).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Stability {
    /// No pole of the previous order matches.
    New,
    /// The frequency matches the previous order's.
    Frequency,
    /// Frequency and damping match.
    FrequencyDamping,
    /// Frequency, damping and vector (MAC) match.
    Stable,
}

impl Stability {
    /// The class's name as in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Stability::New => "new",
            Stability::Frequency => "frequency",
            Stability::FrequencyDamping => "frequency-damping",
            Stability::Stable => "stable",
        }
    }
}

/// A kept pole with its order and class.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ClassifiedPole {
    /// The model order.
    pub order: usize,
    /// The pole (frequency and damping flattened into the JSON object).
    #[serde(flatten)]
    pub pole: Pole,
    /// How well it agrees with the previous order.
    pub stability: Stability,
}

/// How many poles each screening rule dropped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct Dropped {
    /// zeta <= 0: growing (unstable) poles.
    pub unstable: usize,
    /// zeta > `max_zeta`.
    pub overdamped: usize,
    /// Natural frequency outside the band.
    pub out_of_band: usize,
}

/// The poles of every order, classified, in order then frequency.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Stabilization {
    /// Every kept pole, by order then frequency.
    pub poles: Vec<ClassifiedPole>,
    /// Poles the screening rules dropped.
    pub dropped: Dropped,
    /// The orders that were analysed, in the given sequence.
    pub orders: Vec<usize>,
    /// The settings used.
    pub settings: StabilizationConfig,
}

/// Screens and classifies the poles of each order against the previous order in `orders`.
pub fn stabilize(orders: &[OrderPoles], config: &StabilizationConfig) -> Stabilization {
    let mut dropped = Dropped::default();
    let mut out = Vec::new();
    let mut previous: Vec<Pole> = Vec::new();
    for set in orders {
        let mut kept: Vec<Pole> = Vec::with_capacity(set.poles.len());
        for p in &set.poles {
            if p.zeta.is_nan() || p.zeta <= 0.0 {
                dropped.unstable += 1;
            } else if p.zeta > config.max_zeta {
                dropped.overdamped += 1;
            } else if !in_band(p.frequency_hz, config.band_hz) {
                dropped.out_of_band += 1;
            } else {
                kept.push(p.clone());
            }
        }
        kept.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        for p in &kept {
            let stability = classify(p, &previous, config);
            out.push(ClassifiedPole {
                order: set.order,
                pole: p.clone(),
                stability,
            });
        }
        previous = kept;
    }
    Stabilization {
        poles: out,
        dropped,
        orders: orders.iter().map(|o| o.order).collect(),
        settings: config.clone(),
    }
}

fn in_band(f: f64, band: Option<(f64, f64)>) -> bool {
    match band {
        Some((lo, hi)) => f >= lo && f <= hi,
        None => f > 0.0,
    }
}

/// The class of `p` against the nearest-in-frequency pole of `previous` (sorted by frequency).
fn classify(p: &Pole, previous: &[Pole], config: &StabilizationConfig) -> Stability {
    let i = previous.partition_point(|q| q.frequency_hz < p.frequency_hz);
    let nearest = [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|j| previous.get(j))
        .min_by(|a, b| {
            (a.frequency_hz - p.frequency_hz)
                .abs()
                .total_cmp(&(b.frequency_hz - p.frequency_hz).abs())
        });
    let Some(q) = nearest else {
        return Stability::New;
    };
    if (p.frequency_hz - q.frequency_hz).abs() > config.freq_tol * q.frequency_hz {
        return Stability::New;
    }
    if (p.zeta - q.zeta).abs() > config.zeta_tol * q.zeta.max(ZETA_FLOOR) {
        return Stability::Frequency;
    }
    let vector_mac = match (&p.vector, &q.vector) {
        (Some(a), Some(b)) => mac_complex(a, b),
        _ => None,
    };
    match vector_mac {
        Some(m) if 1.0 - m <= config.mac_tol => Stability::Stable,
        _ => Stability::FrequencyDamping,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    fn pole(f: f64, z: f64, v: Option<[f64; 2]>) -> Pole {
        Pole::from_frequency(
            f,
            z,
            v.map(|v| v.iter().map(|&x| Complex64::new(x, 0.0)).collect()),
        )
    }

    #[test]
    fn classes_follow_the_tolerances() {
        let cfg = StabilizationConfig::default();
        let orders = vec![
            OrderPoles {
                order: 4,
                poles: vec![
                    pole(100.0, 0.010, Some([1.0, 0.0])),
                    pole(200.0, 0.010, Some([1.0, 0.0])),
                    pole(300.0, 0.010, Some([1.0, 0.0])),
                    pole(400.0, 0.010, Some([1.0, 0.0])),
                ],
            },
            OrderPoles {
                order: 6,
                poles: vec![
                    // 0.5 % off in f, 1 % in zeta, same vector: stable.
                    pole(100.5, 0.0101, Some([1.0, 0.0])),
                    // f within 1 %, zeta 10 % off: frequency only.
                    pole(201.0, 0.011, Some([1.0, 0.0])),
                    // f, zeta fine, vector rotated: MAC = 0.5.
                    pole(300.0, 0.010, Some([1.0, 1.0])),
                    // 2 % off in f: new.
                    pole(408.0, 0.010, Some([1.0, 0.0])),
                    // Non-physical: unstable, overdamped.
                    pole(500.0, -0.01, None),
                    pole(600.0, 0.5, None),
                ],
            },
        ];
        let s = stabilize(&orders, &cfg);
        let classes: Vec<Stability> = s
            .poles
            .iter()
            .filter(|p| p.order == 6)
            .map(|p| p.stability)
            .collect();
        assert_eq!(
            classes,
            vec![
                Stability::Stable,
                Stability::Frequency,
                Stability::FrequencyDamping,
                Stability::New
            ]
        );
        assert!(
            s.poles
                .iter()
                .filter(|p| p.order == 4)
                .all(|p| p.stability == Stability::New)
        );
        assert_eq!(s.dropped.unstable, 1);
        assert_eq!(s.dropped.overdamped, 1);
        assert_eq!(s.orders, vec![4, 6]);
    }

    #[test]
    fn band_drops_poles_outside() {
        let cfg = StabilizationConfig {
            band_hz: Some((50.0, 150.0)),
            ..Default::default()
        };
        let orders = vec![OrderPoles {
            order: 2,
            poles: vec![pole(40.0, 0.01, None), pole(100.0, 0.01, None)],
        }];
        let s = stabilize(&orders, &cfg);
        assert_eq!(s.poles.len(), 1);
        assert_eq!(s.dropped.out_of_band, 1);
    }

    #[test]
    fn nearest_previous_pole_is_the_reference() {
        // Two close modes 0.5 % apart: each must be compared with its own predecessor.
        let cfg = StabilizationConfig::default();
        let orders: Vec<OrderPoles> = (0..3)
            .map(|k| OrderPoles {
                order: 10 + 2 * k,
                poles: vec![pole(100.0, 0.01, None), pole(100.5, 0.02, None)],
            })
            .collect();
        let s = stabilize(&orders, &cfg);
        assert!(
            s.poles
                .iter()
                .filter(|p| p.order > 10)
                .all(|p| p.stability == Stability::FrequencyDamping)
        );
    }
}
