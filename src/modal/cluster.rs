//! Automatic pole selection: hierarchical clustering of the stabilized poles of all orders,
//! shared by LSCF (`modal`) and SSI (`oma`).
//!
//! Poles at least as stable as [`ClusterConfig::min_stability`] are grouped by average-linkage
//! (UPGMA) agglomerative clustering on the distance
//!
//! d(i, j) = |f_i - f_j| / max(f_i, f_j) / freq_tol + |zeta_i - zeta_j| / max(zeta_i, zeta_j, 0.005) / zeta_tol
//!           + (1 - MAC(v_i, v_j)) / mac_tol            (the last term only when both carry a vector)
//!
//! and the tree is cut at d = 1. A physical mode shows up at (nearly) every order above the one
//! where the model first has room for it, so a cluster is kept as a mode when its poles come
//! from at least `min_share` of the analysed orders; the others are returned with their reason.
//! A mode is reported with the median frequency and damping of its cluster and their standard
//! deviations as the spread.
//!
//! ```
//! use modalkit::modal::{select_modes, stabilize, ClusterConfig, OrderPoles, Pole, StabilizationConfig};
//! let orders: Vec<OrderPoles> = (2..20)
//!     .map(|n| OrderPoles {
//!         order: n,
//!         poles: vec![Pole::from_frequency(10.0, 0.02, None), Pole::from_frequency(10.0 + n as f64, 0.05, None)],
//!     })
//!     .collect();
//! let s = stabilize(&orders, &StabilizationConfig::default());
//! let sel = select_modes(&s, &ClusterConfig::default());
//! assert_eq!(sel.modes.len(), 1);
//! assert!((sel.modes[0].frequency_hz - 10.0).abs() < 1e-9);
//! ```

use std::collections::BTreeSet;

use serde::Serialize;

use super::pole::Pole;
use super::shapes::mac_complex;
use super::stabilization::{Stability, Stabilization};

/// Default relative frequency scale of the clustering distance (0.2 %: poles of one mode over
/// orders scatter far less on good data, and modes 0.5 % apart stay apart).
pub const DEFAULT_CLUSTER_FREQ_TOL: f64 = 0.002;
/// Default relative damping scale of the clustering distance (damping scatters over orders
/// much more than frequency does).
pub const DEFAULT_CLUSTER_ZETA_TOL: f64 = 0.5;
/// Default 1 - MAC scale of the clustering distance.
pub const DEFAULT_CLUSTER_MAC_TOL: f64 = 0.1;
/// Default share of the analysed orders a cluster must hold to be a mode.
pub const DEFAULT_MIN_SHARE: f64 = 0.4;

/// Clustering settings. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct ClusterConfig {
    /// Poles less stable than this take no part.
    pub min_stability: Stability,
    /// Frequency scale of the pole distance: relative frequency difference per unit of distance.
    pub freq_tol: f64,
    /// Damping scale of the pole distance: relative damping difference per unit of distance.
    pub zeta_tol: f64,
    /// Shape scale of the pole distance: 1 - MAC per unit of distance.
    pub mac_tol: f64,
    /// A cluster is a mode when its poles come from at least this share of the orders.
    pub min_share: f64,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        ClusterConfig {
            min_stability: Stability::FrequencyDamping,
            freq_tol: DEFAULT_CLUSTER_FREQ_TOL,
            zeta_tol: DEFAULT_CLUSTER_ZETA_TOL,
            mac_tol: DEFAULT_CLUSTER_MAC_TOL,
            min_share: DEFAULT_MIN_SHARE,
        }
    }
}

/// One mode chosen from a cluster of poles.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SelectedMode {
    /// Median natural frequency of the cluster, Hz.
    pub frequency_hz: f64,
    /// Median damping ratio of the cluster.
    pub zeta: f64,
    /// Standard deviation of the cluster's frequencies, Hz.
    pub frequency_spread_hz: f64,
    /// Standard deviation of the cluster's damping ratios.
    pub zeta_spread: f64,
    /// Number of poles in the cluster.
    pub cluster_size: usize,
    /// Number of distinct orders the poles come from.
    pub orders: usize,
    /// The pole with the median frequency and damping; its vector is that of the member at
    /// the median frequency (the lower of the two middle ones when their number is even).
    #[serde(skip)]
    pub pole: Pole,
}

/// A cluster (or a lone pole) that was not taken as a mode.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct RejectedCluster {
    /// Median natural frequency of the cluster's poles, Hz.
    pub frequency_hz: f64,
    /// Median damping ratio of its poles.
    pub zeta: f64,
    /// Poles in it.
    pub cluster_size: usize,
    /// Why it is not a mode.
    pub reason: String,
}

/// The modes chosen, by frequency, and the clusters left out.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Selection {
    /// The modes, by frequency.
    pub modes: Vec<SelectedMode>,
    /// Clusters and lone poles not taken.
    pub rejected: Vec<RejectedCluster>,
    /// The settings used.
    pub settings: ClusterConfig,
}

/// Clusters the stable poles of `stabilization` and keeps the clusters that recur over orders.
pub fn select_modes(stabilization: &Stabilization, config: &ClusterConfig) -> Selection {
    let mut poles: Vec<(usize, &Pole)> = stabilization
        .poles
        .iter()
        .filter(|p| p.stability >= config.min_stability)
        .map(|p| (p.order, &p.pole))
        .collect();
    poles.sort_by(|a, b| a.1.frequency_hz.total_cmp(&b.1.frequency_hz));
    let n_orders = stabilization
        .orders
        .iter()
        .collect::<BTreeSet<_>>()
        .len()
        .max(1);
    let needed = (config.min_share * n_orders as f64).ceil().max(1.0) as usize;
    let mut modes = Vec::new();
    let mut rejected = Vec::new();
    // Across a frequency gap wider than freq_tol every pair is farther apart than the cut, and
    // so is every average of such pairs: the segments cluster independently.
    let mut start = 0;
    for end in 1..=poles.len() {
        let split = end == poles.len() || {
            let (a, b) = (poles[end - 1].1.frequency_hz, poles[end].1.frequency_hz);
            (b - a) > config.freq_tol * b
        };
        if !split {
            continue;
        }
        let segment = &poles[start..end];
        for members in average_linkage(segment, config) {
            let cluster: Vec<(usize, &Pole)> = members.iter().map(|&k| segment[k]).collect();
            summarize(&cluster, needed, n_orders, &mut modes, &mut rejected);
        }
        start = end;
    }
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    rejected.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Selection {
        modes,
        rejected,
        settings: config.clone(),
    }
}

fn distance(a: &Pole, b: &Pole, config: &ClusterConfig) -> f64 {
    let df = (a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz.max(b.frequency_hz);
    // Relative to at least the stabilization's damping floor (a nearly undamped mode's
    // damping scatters by far more than its own size).
    let dz = (a.zeta - b.zeta).abs() / a.zeta.max(b.zeta).max(super::stabilization::ZETA_FLOOR);
    let dm = match (&a.vector, &b.vector) {
        (Some(u), Some(v)) => mac_complex(u, v).map_or(0.0, |m| 1.0 - m),
        _ => 0.0,
    };
    df / config.freq_tol + dz / config.zeta_tol + dm / config.mac_tol
}

/// Average-linkage clusters of `poles` cut at distance 1, by the nearest-neighbour chain
/// algorithm (O(n^2) time and memory for the segment).
fn average_linkage(poles: &[(usize, &Pole)], config: &ClusterConfig) -> Vec<Vec<usize>> {
    let n = poles.len();
    let mut d = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..i {
            let v = distance(poles[i].1, poles[j].1, config);
            d[i * n + j] = v;
            d[j * n + i] = v;
        }
    }
    let mut members: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    let mut active: Vec<bool> = vec![true; n];
    let mut remaining = n;
    let mut done = Vec::new();
    let mut chain: Vec<usize> = Vec::new();
    while remaining > 0 {
        if chain.is_empty() {
            chain.push(active.iter().position(|&a| a).expect("an active cluster"));
        }
        let a = *chain.last().expect("chain not empty");
        let prev = chain.len().checked_sub(2).map(|k| chain[k]);
        // Nearest active neighbour of a; the chain's previous element wins ties, which is
        // what makes the chain terminate.
        let mut best: Option<(usize, f64)> = prev.map(|p| (p, d[a * n + p]));
        for (b, &is_active) in active.iter().enumerate() {
            if is_active && b != a && best.is_none_or(|(_, v)| d[a * n + b] < v) {
                best = Some((b, d[a * n + b]));
            }
        }
        match best {
            Some((b, v)) if v <= 1.0 => {
                if Some(b) == prev {
                    chain.truncate(chain.len() - 2);
                    // Merge b into a (Lance-Williams update for average linkage).
                    let (na, nb) = (members[a].len() as f64, members[b].len() as f64);
                    for k in 0..n {
                        if active[k] && k != a && k != b {
                            let v = (na * d[a * n + k] + nb * d[b * n + k]) / (na + nb);
                            d[a * n + k] = v;
                            d[k * n + a] = v;
                        }
                    }
                    let moved = std::mem::take(&mut members[b]);
                    members[a].extend(moved);
                    active[b] = false;
                    remaining -= 1;
                } else {
                    chain.push(b);
                }
            }
            _ => {
                // Nothing within the cut: merging never brings an average-linkage distance
                // below the smaller of the two it replaces, so this cluster is final.
                chain.pop();
                active[a] = false;
                remaining -= 1;
                done.push(std::mem::take(&mut members[a]));
            }
        }
    }
    done
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

fn std_dev(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

fn summarize(
    cluster: &[(usize, &Pole)],
    needed: usize,
    n_orders: usize,
    modes: &mut Vec<SelectedMode>,
    rejected: &mut Vec<RejectedCluster>,
) {
    let mut f: Vec<f64> = cluster.iter().map(|p| p.1.frequency_hz).collect();
    let mut z: Vec<f64> = cluster.iter().map(|p| p.1.zeta).collect();
    let (fs, zs) = (std_dev(&f), std_dev(&z));
    let (fm, zm) = (median(&mut f), median(&mut z));
    let orders = cluster.iter().map(|p| p.0).collect::<BTreeSet<_>>().len();
    if orders < needed {
        rejected.push(RejectedCluster {
            frequency_hz: fm,
            zeta: zm,
            cluster_size: cluster.len(),
            reason: format!(
                "stable at {orders} of {n_orders} orders, fewer than the {needed} required"
            ),
        });
        return;
    }
    // The shape is the member's at the median frequency, the lower of the two middle members
    // when their number is even: "nearest to the median" was then a tie that rounding decided
    // (the real operational record's 182.2 Hz SSI mode: order 24's shape, MPC 0.9418, or
    // order 26's, 0.9411, as the last bit of the median fell).
    let mut by_f: Vec<&(usize, &Pole)> = cluster.iter().collect();
    by_f.sort_by(|a, b| {
        a.1.frequency_hz
            .total_cmp(&b.1.frequency_hz)
            .then(a.0.cmp(&b.0))
    });
    let nearest = by_f[(by_f.len() - 1) / 2];
    modes.push(SelectedMode {
        frequency_hz: fm,
        zeta: zm,
        frequency_spread_hz: fs,
        zeta_spread: zs,
        cluster_size: cluster.len(),
        orders,
        pole: Pole::from_frequency(fm, zm, nearest.1.vector.clone()),
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::pole::OrderPoles;
    use crate::modal::stabilization::{StabilizationConfig, stabilize};
    use num_complex::Complex64;

    /// A deterministic scatter in [-1, 1].
    fn jitter(k: usize) -> f64 {
        ((k as f64 * 12.9898).sin() * 43_758.545).fract() * 2.0 - 1.0
    }

    fn orders_with(
        modes: &[(f64, f64, Option<[f64; 2]>)],
        spurious: bool,
        scatter: f64,
    ) -> Vec<OrderPoles> {
        (4..40)
            .map(|n| {
                let mut poles: Vec<Pole> = modes
                    .iter()
                    .enumerate()
                    .map(|(m, &(f, z, v))| {
                        let k = n * 7 + m;
                        Pole::from_frequency(
                            f * (1.0 + scatter * jitter(k)),
                            z * (1.0 + 10.0 * scatter * jitter(k + 1000)),
                            v.map(|v| v.iter().map(|&x| Complex64::new(x, 0.1)).collect()),
                        )
                    })
                    .collect();
                if spurious {
                    // Computational poles that wander from order to order.
                    poles.push(Pole::from_frequency(50.0 + 3.7 * n as f64, 0.03, None));
                    poles.push(Pole::from_frequency(
                        120.0 + 20.0 * jitter(n),
                        0.01 + 0.005 * jitter(n + 1),
                        None,
                    ));
                }
                OrderPoles { order: n, poles }
            })
            .collect()
    }

    #[test]
    fn three_modes_among_spurious_poles() {
        let truth = [(30.0, 0.01, None), (95.0, 0.02, None), (160.0, 0.005, None)];
        let s = stabilize(&orders_with(&truth, true, 2e-5), &Default::default());
        let sel = select_modes(&s, &ClusterConfig::default());
        assert_eq!(sel.modes.len(), 3, "{:?}", sel.modes);
        for (m, t) in sel.modes.iter().zip(&truth) {
            assert!((m.frequency_hz / t.0 - 1.0).abs() < 1e-4);
            assert!((m.zeta / t.1 - 1.0).abs() < 1e-3);
            assert!(m.frequency_spread_hz > 0.0 && m.frequency_spread_hz < 1e-3 * t.0);
            assert!(m.orders >= 30);
        }
        // The wandering poles never stabilize, so they take no part.
        let new = s.poles.iter().filter(|p| p.stability == Stability::New);
        assert!(new.count() >= 36 + 18);
    }

    #[test]
    fn close_modes_stay_apart() {
        let truth = [(100.0, 0.01, None), (100.5, 0.01, None)];
        let s = stabilize(&orders_with(&truth, false, 1e-5), &Default::default());
        let sel = select_modes(&s, &ClusterConfig::default());
        assert_eq!(sel.modes.len(), 2);
        assert!((sel.modes[0].frequency_hz - 100.0).abs() < 0.01);
        assert!((sel.modes[1].frequency_hz - 100.5).abs() < 0.01);
    }

    #[test]
    fn vectors_separate_modes_at_one_frequency() {
        // Two modes at (nearly) the same frequency and damping, orthogonal vectors.
        let truth = [
            (100.0, 0.01, Some([1.0, 0.0])),
            (100.01, 0.01, Some([0.0, 1.0])),
        ];
        let s = stabilize(&orders_with(&truth, false, 0.0), &Default::default());
        let sel = select_modes(&s, &ClusterConfig::default());
        assert_eq!(sel.modes.len(), 2);
        let without = ClusterConfig {
            mac_tol: f64::INFINITY,
            ..Default::default()
        };
        assert_eq!(select_modes(&s, &without).modes.len(), 1);
    }

    #[test]
    fn rare_clusters_are_rejected_with_a_reason() {
        let mut orders = orders_with(&[(30.0, 0.01, None)], false, 0.0);
        for o in orders.iter_mut().take(5) {
            o.poles.push(Pole::from_frequency(70.0, 0.02, None));
        }
        let s = stabilize(&orders, &StabilizationConfig::default());
        let sel = select_modes(&s, &ClusterConfig::default());
        assert_eq!(sel.modes.len(), 1);
        assert_eq!(sel.rejected.len(), 1);
        assert!((sel.rejected[0].frequency_hz - 70.0).abs() < 1e-9);
        assert!(sel.rejected[0].reason.contains("4 of 36 orders"));
    }

    #[test]
    fn nn_chain_matches_a_naive_average_linkage() {
        // Random points on a line: compare with a brute-force UPGMA cut at 1.
        let cfg = ClusterConfig::default();
        let poles: Vec<Pole> = (0..60)
            .map(|k| Pole::from_frequency(100.0 * (1.0 + 0.004 * jitter(k)), 0.01, None))
            .collect();
        let tagged: Vec<(usize, &Pole)> = poles.iter().enumerate().collect();
        let mut fast: Vec<Vec<usize>> = average_linkage(&tagged, &cfg)
            .into_iter()
            .map(|mut c| {
                c.sort();
                c
            })
            .collect();
        fast.sort();
        let mut slow: Vec<Vec<usize>> = (0..poles.len()).map(|i| vec![i]).collect();
        loop {
            let mut best = (f64::INFINITY, 0, 0);
            for i in 0..slow.len() {
                for j in 0..i {
                    let mut s = 0.0;
                    for &a in &slow[i] {
                        for &b in &slow[j] {
                            s += distance(&poles[a], &poles[b], &cfg);
                        }
                    }
                    let v = s / (slow[i].len() * slow[j].len()) as f64;
                    if v < best.0 {
                        best = (v, i, j);
                    }
                }
            }
            if best.0 > 1.0 {
                break;
            }
            let moved = slow.remove(best.1);
            slow[best.2].extend(moved);
        }
        for c in &mut slow {
            c.sort();
        }
        slow.sort();
        assert_eq!(fast, slow);
        assert!(fast.len() > 1 && fast.len() < 60);
    }
}
