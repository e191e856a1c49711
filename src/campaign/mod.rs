//! Modal test campaigns: many measurement files on one structure, described by a TOML file
//! (geometry, sensors, which channel is which node and direction), turned into the FRF matrix,
//! checks across the campaign and the modes of the whole structure.
//!
//! The flow: [`read_description`] -> [`build_matrix`] (one FRF per response and reference
//! DOF: hammer hits through `frf::estimate`, several shaker drives through `frf::mimo`) ->
//! [`before_fit`] -> [`fit_modes`] (LSCF over the whole matrix, peak picking as fallback) ->
//! [`after_fit`]. Each
//! FRF is stored as accelerance in SI ((m/s^2)/N), its sign turned so that it relates the
//! positive global axes of its two DOFs.
//!
//! See `docs/campaign.md` for the keys of the description and a complete example.

mod checks;
pub mod codes;
mod description;
mod finding;
mod matrix;
mod modes;
mod units;

use serde::Serialize;
use thiserror::Error;

pub use checks::{
    MAX_FREQUENCY_SHIFT, MIN_MEAN_COHERENCE, RECIPROCITY_TOLERANCE, after_fit, before_fit,
    frequency_consistency, nearest_line, reciprocal_pairs,
};
pub use description::{
    ChannelRole, Direction, Dof, FrfOptions, MAX_FILES_PER_GLOB, MAX_MEASUREMENTS, Measurement,
    Sensor, TestDescription, axis_name, glob_match, parse as parse_description,
    read as read_description,
};
pub use finding::{Check, Severity};
pub use matrix::{
    FrfEntry, FrfMatrix, MeasurementLog, band_lines, build as build_matrix, frf_config,
};
pub use modes::{CampaignMode, CampaignModes, MIN_MPC, ShapeValue, fit as fit_modes};
pub use units::{LBF_IN_N, to_si, volts};

/// Why a campaign could not be analysed.
#[derive(Debug, Error)]
pub enum CampaignError {
    /// The test description is wrong at a line.
    #[error("{path}, line {line}: {message}")]
    Description {
        /// The description file.
        path: String,
        /// The line (1-based).
        line: usize,
        /// What is wrong there.
        message: String,
        /// What to do about it.
        hint: String,
    },
    /// A file cannot be read.
    #[error("cannot read '{path}': {message}")]
    Read {
        /// The file.
        path: String,
        /// Why it cannot be read.
        message: String,
    },
    /// A measurement's file does not fit its description.
    #[error("{measurement}, file '{file}': {message}")]
    Measurement {
        /// `measurement N (pattern)` with the line of the description.
        measurement: String,
        /// The file.
        file: String,
        /// What does not fit.
        message: String,
        /// What to do about it.
        hint: String,
    },
}

impl CampaignError {
    /// What to do about it.
    pub fn hint(&self) -> Option<String> {
        match self {
            CampaignError::Description { hint, .. } | CampaignError::Measurement { hint, .. } => {
                Some(hint.clone())
            }
            CampaignError::Read { .. } => None,
        }
    }
}

/// Everything a campaign gives.
#[derive(Debug, Clone, Serialize)]
pub struct Campaign {
    /// The modes of the structure and how they were fitted.
    pub modes: CampaignModes,
    /// Every finding of the checks, info included.
    pub checks: Vec<Check>,
    #[serde(skip)]
    /// The FRF matrix (not in the JSON: its FRFs go to frf.uff).
    pub matrix: FrfMatrix,
}

/// Runs the campaign on a read description; `load` reads one file (the command layer hashes it
/// on the way).
pub fn analyse(
    description: &TestDescription,
    load: &mut dyn FnMut(&std::path::Path) -> Result<crate::Recording, CampaignError>,
) -> Result<Campaign, CampaignError> {
    let mut checks = Vec::new();
    let matrix = matrix::build(description, load, &mut checks)?;
    if matrix.entries.is_empty() {
        return Err(CampaignError::Read {
            path: description.path.display().to_string(),
            message: "no measurement gave a usable FRF (see the checks above)".into(),
        });
    }
    let excluded = checks::before_fit(description, &matrix, &mut checks);
    let mut fit_checks = Vec::new();
    let mut modes = modes::fit(description, &matrix, &excluded, &mut fit_checks);
    let mut left_out = excluded.clone();
    let mut after = Vec::new();
    let bad = checks::after_fit(description, &matrix, &modes, &mut after);
    if !bad.is_empty() {
        // A sensor whose driving point has the wrong phase points the wrong way: its FRFs are
        // left out and the modes fitted again without them (when anything is left).
        let mut without = excluded.clone();
        without.extend(
            (0..matrix.entries.len()).filter(|&i| bad.contains(&matrix.entries[i].response.key())),
        );
        without.sort_unstable();
        without.dedup();
        if without.len() < matrix.entries.len() {
            fit_checks.clear();
            modes = modes::fit(description, &matrix, &without, &mut fit_checks);
            left_out = without;
            let labels: Vec<String> = bad
                .iter()
                .map(|&(n, a)| format!("{n}+{}", description::axis_name(a)))
                .collect();
            checks.push(Check::new(
                codes::LEFT_OUT,
                checks::Severity::Warning,
                format!(
                    "the FRFs measured at {} are left out of the modal fit: the driving-point \
                     check failed there",
                    labels.join(", ")
                ),
                bad.first().map(|k| k.0),
                None,
            ));
        }
    }
    checks.extend(fit_checks);
    checks.extend(after);
    checks::frequency_consistency(&matrix, &modes, &left_out, &mut checks);
    Ok(Campaign {
        modes,
        checks,
        matrix,
    })
}
