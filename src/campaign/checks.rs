//! Checks across a campaign: rejected hits, low coherence, a DOF pair measured twice, the
//! driving point (present, and its receptance's imaginary part negative at every mode),
//! reciprocity where both H_ij and H_ji are measured, DOFs without a node.
//!
//! A check that fails for one FRF leaves that FRF out of the modal fit (said in the message);
//! nothing is averaged in silently.

use std::collections::BTreeMap;

use super::description::TestDescription;
pub use super::finding::{Check, Severity};
use super::matrix::{FrfMatrix, band_lines};
use super::modes::CampaignModes;

/// A DOF without its sign: (node, axis).
type DofKey = (i64, usize);

/// Mean coherence over the fitted band below which an FRF is left out of the fit.
pub const MIN_MEAN_COHERENCE: f64 = 0.5;

/// Relative difference ||H_ij - H_ji|| / ||H_ij|| over the band above which reciprocity fails.
pub const RECIPROCITY_TOLERANCE: f64 = 0.1;

/// The checks that decide which FRFs the fit uses; returns the entries left out.
pub fn before_fit(d: &TestDescription, m: &FrfMatrix, checks: &mut Vec<Check>) -> Vec<usize> {
    let mut excluded = Vec::new();
    if d.geometry.nodes.is_empty() {
        checks.push(Check::new(
            super::codes::DOF_WITHOUT_NODE,
            Severity::Info,
            "the description has no geometry: shapes are listed by node number but not drawn"
                .into(),
            None,
            None,
        ));
    }
    for log in &m.logs {
        let rejected: Vec<String> = log
            .hits
            .iter()
            .filter(|h| !h.accepted)
            .map(|h| format!("{} at {:.3} s", h.reason, h.start_s))
            .collect();
        if !rejected.is_empty() {
            checks.push(Check::new(
                super::codes::HITS_REJECTED,
                Severity::Warning,
                format!(
                    "measurement {} ({}): {} of {} hits rejected: {}",
                    log.measurement,
                    log.file,
                    rejected.len(),
                    log.hits.len(),
                    rejected.join(", ")
                ),
                node_of(m, log.measurement),
                Some(&log.file),
            ));
        }
        // The hit log's own summary of rejected hits is the check above. Its bandwidth warning
        // speaks of the whole Nyquist band; it matters only when the band fitted reaches above
        // what these hits excited (the default band stops there by construction).
        let excited = crate::frf::result::accepted_bandwidth_hz(&log.hits);
        let fitted_inside = d.frf.band.is_none_or(|[_, hi]| hi <= excited);
        for w in log
            .warnings
            .iter()
            .filter(|w| w.code != crate::frf::codes::HITS_REJECTED)
            .filter(|w| !(w.code == crate::frf::codes::HIT_BANDWIDTH && fitted_inside))
        {
            checks.push(Check::new(
                &w.code,
                Severity::Warning,
                format!(
                    "measurement {} ({}): {}",
                    log.measurement, log.file, w.message
                ),
                node_of(m, log.measurement),
                Some(&log.file),
            ));
        }
    }
    let (a, b) = band_lines(m, d.frf.band);
    let mut seen: BTreeMap<(DofKey, DofKey), usize> = BTreeMap::new();
    for (i, e) in m.entries.iter().enumerate() {
        let key = (e.response.key(), e.reference.key());
        if let Some(&first) = seen.get(&key) {
            checks.push(Check::new(
                super::codes::MEASURED_TWICE,
                Severity::Warning,
                format!(
                    "response {} per reference {} is measured by measurement {} and again by \
                     measurement {} ({}): the later one is left out of the fit",
                    e.response.label(),
                    e.reference.label(),
                    m.entries[first].measurement,
                    e.measurement,
                    e.file
                ),
                Some(e.response.node),
                Some(&e.file),
            ));
            excluded.push(i);
            continue;
        }
        seen.insert(key, i);
        if e.coherence_informative() && b > a {
            let mean = e.coherence[a..=b]
                .iter()
                .filter(|g| g.is_finite())
                .sum::<f64>()
                / (b - a + 1) as f64;
            if mean < MIN_MEAN_COHERENCE {
                checks.push(Check::new(
                    crate::modal::codes::LOW_COHERENCE,
                    Severity::Warning,
                    format!(
                        "response {} per reference {} ({}): mean {} coherence {mean:.2} over \
                         {:.1}..{:.1} Hz, below {MIN_MEAN_COHERENCE}: left out of the fit",
                        e.response.label(),
                        e.reference.label(),
                        e.file,
                        e.coherence_kind,
                        m.frequency_hz[a],
                        m.frequency_hz[b]
                    ),
                    Some(e.response.node),
                    Some(&e.file),
                ));
                excluded.push(i);
            }
        }
    }
    // Reciprocity: H_ij against H_ji.
    for (i, j) in reciprocal_pairs(m) {
        let r = m.entries[i].response.key();
        let (hi, hj) = (&m.entries[i].h, &m.entries[j].h);
        let (mut num, mut den) = (0.0, 0.0);
        for k in a..=b.min(hi.len().saturating_sub(1)) {
            num += (hi[k] - hj[k]).norm_sqr();
            den += hi[k].norm_sqr();
        }
        let rel = if den > 0.0 {
            (num / den).sqrt()
        } else {
            f64::NAN
        };
        let ok = rel <= RECIPROCITY_TOLERANCE;
        checks.push(Check::new(
            super::codes::RECIPROCITY,
            if ok { Severity::Info } else { Severity::Warning },
            format!(
                "H({}, {}) (measurement {}) and H({}, {}) (measurement {}) differ by {:.1} % \
                 (rms over the band){}",
                m.entries[i].response.label(),
                m.entries[i].reference.label(),
                m.entries[i].measurement,
                m.entries[j].response.label(),
                m.entries[j].reference.label(),
                m.entries[j].measurement,
                100.0 * rel,
                if ok {
                    ": reciprocal within noise"
                } else {
                    ": not reciprocal (a wrong direction sign, a loose sensor, mass loading or a nonlinearity)"
                }
            ),
            Some(r.0),
            Some(&m.entries[i].file),
        ));
    }
    excluded.sort_unstable();
    excluded.dedup();
    excluded
}

/// The pairs of FRF entries (H_ij, H_ji) measured both ways, i < j in DOF order (the first
/// entry of a DOF pair measured twice): what the reciprocity check compares and the report
/// draws.
pub fn reciprocal_pairs(m: &FrfMatrix) -> Vec<(usize, usize)> {
    let mut seen: BTreeMap<(DofKey, DofKey), usize> = BTreeMap::new();
    for (i, e) in m.entries.iter().enumerate() {
        seen.entry((e.response.key(), e.reference.key()))
            .or_insert(i);
    }
    seen.iter()
        .filter(|((r, c), _)| r < c)
        .filter_map(|(&(r, c), &i)| seen.get(&(c, r)).map(|&j| (i, j)))
        .collect()
}

/// The node a measurement's (first) reference is at.
fn node_of(m: &FrfMatrix, measurement: usize) -> Option<i64> {
    m.entries
        .iter()
        .find(|e| e.measurement == measurement)
        .map(|e| e.reference.node)
}

/// The checks that need the modes: the driving point's phase at every mode. Returns the
/// response DOFs (node, axis) whose driving point failed.
pub fn after_fit(
    _d: &TestDescription,
    m: &FrfMatrix,
    modes: &CampaignModes,
    checks: &mut Vec<Check>,
) -> Vec<(i64, usize)> {
    let mut bad = Vec::new();
    let driving: Vec<&super::FrfEntry> = m
        .entries
        .iter()
        .filter(|e| e.response.key() == e.reference.key())
        .collect();
    if driving.is_empty() {
        checks.push(Check::new(
            super::codes::NO_DRIVING_POINT,
            Severity::Info,
            "no FRF has its response and reference at one DOF: the shapes cannot be scaled to \
             modal mass (modal_mass_kg is null)"
                .into(),
            None,
            None,
        ));
        return bad;
    }
    for e in driving {
        let mut wrong = Vec::new();
        for mode in &modes.modes {
            let k = nearest_line(&m.frequency_hz, mode.frequency_hz);
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz[k];
            // Receptance = accelerance / -(w^2): its imaginary part is negative at a mode of a
            // driving point (every residue psi_i^2 is positive).
            let im_receptance = -e.h[k].im / (w * w).max(f64::MIN_POSITIVE);
            if im_receptance > 0.0 {
                wrong.push(format!("{:.2} Hz", mode.frequency_hz));
            }
        }
        if wrong.is_empty() {
            checks.push(Check::new(
                super::codes::DRIVING_POINT,
                Severity::Info,
                format!(
                    "driving point {} (measurement {}, {}): the imaginary part of its \
                     receptance is negative at every mode, as it must be",
                    e.response.label(),
                    e.measurement,
                    e.file
                ),
                Some(e.response.node),
                Some(&e.file),
            ));
        } else {
            bad.push(e.response.key());
            checks.push(Check::new(
                super::codes::DRIVING_POINT_PHASE,
                Severity::Error,
                format!(
                    "driving point {} (measurement {}, {}): the imaginary part of its receptance \
                     is positive at {}: the force and response channels '{}' and '{}' do not \
                     point the way the description says (a sensor mounted reversed, or a wrong \
                     direction sign)",
                    e.response.label(),
                    e.measurement,
                    e.file,
                    wrong.join(", "),
                    e.reference_channel,
                    e.response_channel
                ),
                Some(e.response.node),
                Some(&e.file),
            ));
        }
    }
    bad
}

/// A mode's peak in one FRF may move by this share of its frequency (or by half a line, or by
/// zeta f, when those are larger) from the median over the points before it is a
/// `frequency-shift`.
pub const MAX_FREQUENCY_SHIFT: f64 = 0.01;

/// Two fitted modes closer than this share of their frequency, one of them seen at a single
/// point only, are one mode shifted at that point.
const NEIGHBOUR_SHARE: f64 = 0.05;

/// Where each FRF shows a peak of mode `r`: the parabola vertex through log|H| on its three
/// highest lines within half the distance to the neighbouring modes (and +-10 %), kept when
/// the peak is at least a tenth of the largest; FRFs in `left_out` are not looked at.
fn located_peaks(m: &FrfMatrix, freqs: &[f64], r: usize, left_out: &[usize]) -> Vec<(usize, f64)> {
    let f = &m.frequency_hz;
    let df = f[1] - f[0];
    let fr = freqs[r];
    let below = if r > 0 {
        0.5 * (fr + freqs[r - 1])
    } else {
        0.5 * fr
    };
    let above = freqs.get(r + 1).map_or(1.5 * fr, |&n| 0.5 * (fr + n));
    let (lo, hi) = (below.max(fr * 0.9), above.min(fr * 1.1));
    let (Some(a), Some(b)) = (
        f.iter().position(|&x| x >= lo),
        f.iter().rposition(|&x| x <= hi),
    ) else {
        return Vec::new();
    };
    if b < a + 2 {
        return Vec::new();
    }
    let peaks: Vec<Option<(f64, f64)>> = m
        .entries
        .iter()
        .enumerate()
        .map(|(i, e)| {
            if left_out.contains(&i) {
                return None;
            }
            let k = (a..=b).max_by(|&i, &j| e.h[i].norm().total_cmp(&e.h[j].norm()))?;
            // A peak, not a flank running into the window (a node, or a neighbour's peak).
            let n = |j: usize| e.h[j].norm();
            if k == 0 || k + 1 >= e.h.len() || n(k - 1) > n(k) || n(k + 1) > n(k) {
                return None;
            }
            let (y0, y1, y2) = (
                e.h[k - 1].norm().ln(),
                e.h[k].norm().ln(),
                e.h[k + 1].norm().ln(),
            );
            let den = y0 - 2.0 * y1 + y2;
            let shift = if den < 0.0 {
                0.5 * (y0 - y2) / den
            } else {
                0.0
            };
            Some((f[k] + shift.clamp(-0.5, 0.5) * df, e.h[k].norm()))
        })
        .collect();
    let largest = peaks.iter().flatten().map(|p| p.1).fold(0.0f64, f64::max);
    peaks
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.filter(|p| p.1 >= 0.1 * largest).map(|p| (i, p.0)))
        .collect()
}

/// Consistency of each mode's frequency across the points. A point whose peak of a mode sits
/// away from the median of all points, or whose FRF alone carries a "mode" next to one the
/// other points share (the fit then reports the shifted peak as a mode of its own), has a
/// loose sensor or mass loading there: `frequency-shift`, once per measurement and mode.
pub fn frequency_consistency(
    m: &FrfMatrix,
    modes: &CampaignModes,
    left_out: &[usize],
    checks: &mut Vec<Check>,
) {
    let f = &m.frequency_hz;
    if f.len() < 3 || m.entries.len() < 3 {
        return;
    }
    let df = f[1] - f[0];
    let freqs: Vec<f64> = modes.modes.iter().map(|md| md.frequency_hz).collect();
    let located: Vec<Vec<(usize, f64)>> = (0..freqs.len())
        .map(|r| located_peaks(m, &freqs, r, left_out))
        .collect();
    let medians: Vec<Option<f64>> = located
        .iter()
        .map(|l| {
            (l.len() >= 3).then(|| {
                let mut v: Vec<f64> = l.iter().map(|p| p.1).collect();
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            })
        })
        .collect();
    let mut found: Vec<(usize, usize, f64, f64)> = Vec::new(); // entry, mode, peak, median
    for (r, l) in located.iter().enumerate() {
        if let Some(median) = medians[r] {
            // A peak of |H| sits off the natural frequency by a share of the half-power band
            // that depends on the other modes' residues, so the point-to-point spread of a
            // mode with damping zeta is up to about zeta f without any fault.
            let zeta = modes.modes[r].zeta.unwrap_or(0.0).max(0.0);
            let tolerance = (MAX_FREQUENCY_SHIFT * median)
                .max(0.5 * df)
                .max(zeta * median);
            for &(i, fp) in l.iter().filter(|p| (p.1 - median).abs() > tolerance) {
                found.push((i, r, fp, median));
            }
        } else if l.len() == 1 || l.len() * 10 <= m.entries.len() {
            let neighbour = [r.wrapping_sub(1), r + 1].into_iter().find_map(|s| {
                let med = (*medians.get(s)?)?;
                ((freqs[s] / freqs[r] - 1.0).abs() < NEIGHBOUR_SHARE).then_some((s, med))
            });
            if let Some((s, median)) = neighbour {
                for &(i, fp) in l {
                    found.push((i, s, fp, median));
                }
            }
        }
    }
    found.sort_by_key(|p| (p.0, p.1));
    found.dedup_by_key(|p| (p.0, p.1));
    let rows_are_references = modes.rows_are == "references";
    for (i, r, fp, median) in found {
        let e = &m.entries[i];
        let point = if rows_are_references {
            &e.reference
        } else {
            &e.response
        };
        checks.push(Check::new(
            crate::modal::codes::FREQUENCY_SHIFT,
            Severity::Warning,
            format!(
                "measurement {} ({}): the mode near {:.2} Hz peaks at {fp:.2} Hz in H({}/{}), \
                 {:+.1} % from the {median:.2} Hz of the other points: a loose sensor or mass \
                 loading at point {}",
                e.measurement,
                e.file,
                freqs[r],
                e.response.label(),
                e.reference.label(),
                100.0 * (fp / median - 1.0),
                point.label()
            ),
            Some(point.node),
            Some(&e.file),
        ));
    }
}

/// Index of the line nearest to `f`.
pub fn nearest_line(frequency_hz: &[f64], f: f64) -> usize {
    frequency_hz
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
        .map_or(0, |(i, _)| i)
}
