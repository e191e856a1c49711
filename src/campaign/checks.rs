//! Checks across a campaign: rejected hits, low coherence, a DOF pair measured twice, the
//! driving point (present, and its receptance's imaginary part negative at every mode),
//! reciprocity where both H_ij and H_ji are measured, DOFs without a node.
//!
//! A check that fails for one FRF leaves that FRF out of the modal fit (said in the message);
//! nothing is averaged in silently.

use std::collections::BTreeMap;

use serde::Serialize;

use super::description::TestDescription;
use super::matrix::FrfMatrix;
use super::modes::CampaignModes;

/// A DOF without its sign: (node, axis).
type DofKey = (i64, usize);

/// Mean coherence over the fitted band below which an FRF is left out of the fit.
pub const MIN_MEAN_COHERENCE: f64 = 0.5;

/// Relative difference ||H_ij - H_ji|| / ||H_ij|| over the band above which reciprocity fails.
pub const RECIPROCITY_TOLERANCE: f64 = 0.1;

/// How serious a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Info,
    Warning,
    Error,
}

/// One finding: `{code, severity, message, node, measurement}` in report.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    pub code: String,
    pub severity: Severity,
    pub message: String,
    /// The node it is about, when it is about one.
    pub node: Option<i64>,
    /// The measurement's `file` as written, when it is about one.
    pub measurement: Option<String>,
}

impl Check {
    pub fn new(
        code: &str,
        severity: Severity,
        message: String,
        node: Option<i64>,
        measurement: Option<&str>,
    ) -> Check {
        Check {
            code: code.to_string(),
            severity,
            message,
            node,
            measurement: measurement.map(str::to_string),
        }
    }
}

/// Lines of the band the checks look at: above 0 Hz and within the excited band.
pub fn band_lines(matrix: &FrfMatrix, band: Option<[f64; 2]>) -> (usize, usize) {
    let f = &matrix.frequency_hz;
    let (lo, hi) = match band {
        Some([lo, hi]) => (lo, hi),
        None => (
            f64::MIN_POSITIVE,
            matrix
                .excited_band_hz
                .min(0.9 * f.last().copied().unwrap_or(0.0)),
        ),
    };
    let a = f.iter().position(|&x| x >= lo && x > 0.0).unwrap_or(0);
    let b = f.iter().rposition(|&x| x <= hi).unwrap_or(0);
    (a, b.max(a))
}

/// The checks that decide which FRFs the fit uses; returns the entries left out.
pub fn before_fit(d: &TestDescription, m: &FrfMatrix, checks: &mut Vec<Check>) -> Vec<usize> {
    let mut excluded = Vec::new();
    if d.geometry.nodes.is_empty() {
        checks.push(Check::new(
            "dof-without-node",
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
                "rejected-hits",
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
        // what these hits excited.
        let excited = crate::frf::result::accepted_bandwidth_hz(&log.hits);
        let fitted_inside = d.frf.band.is_some_and(|[_, hi]| hi <= excited);
        for w in log
            .warnings
            .iter()
            .filter(|w| w.code != "hits-rejected")
            .filter(|w| !(w.code == "hit-bandwidth" && fitted_inside))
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
                "measured-twice",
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
                    "low-coherence",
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
    for (&(r, c), &i) in &seen {
        if r >= c {
            continue;
        }
        let Some(&j) = seen.get(&(c, r)) else {
            continue;
        };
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
            "reciprocity",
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
            "no-driving-point",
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
                "driving-point",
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
                "driving-point-phase",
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

/// Index of the line nearest to `f`.
pub fn nearest_line(frequency_hz: &[f64], f: f64) -> usize {
    frequency_hz
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
        .map_or(0, |(i, _)| i)
}
