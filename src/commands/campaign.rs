//! `campaign TEST.toml -o DIR`: a modal test over many points, from its test description to
//! the FRF matrix, the checks and the modes of the structure, written to a report folder
//! (report.json/html/md, a shape drawing per mode, UFF 15/82/58/55).
//!
//! The request names the description; every file it lists is read (and hashed) here. The
//! output holds the description, the campaign and the inputs; [`CampaignOutput::write_folder`]
//! writes the folder through `output::ReportDir` (written whole in a temporary folder beside
//! DIR, then renamed into place).

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::Serialize;

use super::{CommandError, Envelope, InputFile, Inputs, input};
use crate::Warning;
use crate::campaign::{self, Campaign, CampaignError, TestDescription};
use crate::geometry::{ModeSet, NodalMode, NodeShape};
use crate::io::ReadOptions;
use crate::io::uff::{self, Function, Ordinate};
use crate::output::{OutputError, ReportDir};
use crate::plot::structure::{NodeValue, mode_shape_svg};

/// What to run.
#[derive(Debug, Clone)]
pub struct CampaignRequest {
    /// The TOML test description.
    pub description: PathBuf,
    /// Hash every input (sha256 in `input`).
    pub hash: bool,
}

/// The settings a campaign used: its `[frf]` table as read, plus the fitted band.
#[derive(Debug, Clone, Serialize, JsonSchema)]
pub struct CampaignSettings {
    /// The description's `[frf]` table as written (absent keys null).
    pub frf: campaign::FrfOptions,
    /// The band the modes were fitted in, `[lo, hi]` Hz.
    pub band_hz: [f64; 2],
    /// Impact frame (or Welch segment) length, samples.
    pub frame_len: usize,
    /// Sample rate of the measurements, Hz.
    pub sample_rate_hz: f64,
}

/// The result of a campaign.
#[derive(Debug, Clone)]
pub struct CampaignOutput {
    /// The test description as read.
    pub description: TestDescription,
    /// The FRF matrix, the modes and the checks.
    pub campaign: Campaign,
    /// The description first, then every measurement file.
    pub inputs: Vec<InputFile>,
    /// The settings used.
    pub settings: CampaignSettings,
    /// The checks of severity warning or error, as document warnings.
    pub warnings: Vec<Warning>,
}

fn data_error(e: CampaignError) -> CommandError {
    CommandError::Data {
        hint: e.hint(),
        message: e.to_string(),
    }
}

/// Files read ahead of the FRF step, each reader thread holding at most this many parsed
/// recordings (so memory stays a few recordings, whatever the campaign's length).
const READ_AHEAD: usize = 1;

/// Reader threads: parsing the files is most of a campaign's time, and the FRF step of one file
/// runs while the next ones are parsed.
const READERS: usize = 2;

type Loaded = Result<(crate::Recording, Option<InputFile>), CommandError>;

/// Reads one file whole, hashing it in the same read when asked.
fn load_one(path: &Path, hash: bool) -> Loaded {
    let (rec, _warnings, hashed) = input::load(path, &ReadOptions::default(), hash)?;
    Ok((rec, hashed.finish_if(hash)?))
}

/// Reads `files` in order on [`READERS`] threads (file i on thread i mod READERS); the
/// receivers hand them back in the same order.
fn read_ahead<'s>(
    scope: &'s std::thread::Scope<'s, '_>,
    files: &'s [PathBuf],
    hash: bool,
) -> Vec<std::sync::mpsc::Receiver<Loaded>> {
    (0..READERS)
        .map(|t| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Loaded>(READ_AHEAD);
            scope.spawn(move || {
                for f in files.iter().skip(t).step_by(READERS) {
                    let loaded = load_one(f, hash);
                    let stop = loaded.is_err();
                    // The campaign stops at its first error: the receiver is gone then.
                    if tx.send(loaded).is_err() || stop {
                        break;
                    }
                }
            });
            rx
        })
        .collect()
}

/// Runs a campaign.
///
/// ```
/// use modalkit::commands::campaign::{CampaignRequest, run};
/// // The example roving-hammer test of a softly suspended beam (data/campaign/truth.json: its
/// // first mode at 15.426 Hz).
/// let out = run(&CampaignRequest {
///     description: "data/campaign/test.toml".into(),
///     hash: false,
/// })
/// .unwrap();
/// let first = &out.campaign.modes.modes[0];
/// assert!((first.frequency_hz - 15.426).abs() < 0.1);
/// assert_eq!(out.inputs.len(), 1); // the description; measurement files only when hashed
/// ```
pub fn run(req: &CampaignRequest) -> Result<CampaignOutput, CommandError> {
    let description = campaign::read_description(&req.description).map_err(data_error)?;
    let mut inputs = vec![input::describe(&req.description)?];
    let files: Vec<PathBuf> = description
        .measurements
        .iter()
        .flat_map(|m| m.files.iter().cloned())
        .collect();
    std::thread::scope(|scope| {
        let readers = read_ahead(scope, &files, req.hash);
        let mut next = 0usize;
        let mut load_error = None;
        let mut load = |path: &Path| -> Result<crate::Recording, CampaignError> {
            // The campaign asks for the files in the order they are listed.
            let expected = files.get(next).filter(|f| f.as_path() == path);
            let loaded = match expected {
                Some(_) => readers[next % READERS].recv().unwrap_or_else(|_| {
                    Err(CommandError::Data {
                        message: format!("{}: its reader stopped", path.display()),
                        hint: None,
                    })
                }),
                None => load_one(path, req.hash),
            };
            next += 1;
            match loaded {
                Ok((rec, hashed)) => {
                    inputs.extend(hashed);
                    Ok(rec)
                }
                Err(e) => {
                    let msg = e.to_string();
                    load_error = Some(e);
                    Err(CampaignError::Read {
                        path: path.display().to_string(),
                        message: msg,
                    })
                }
            }
        };
        let result = campaign::analyse(&description, &mut load);
        drop(readers);
        finish(result, load_error, description, inputs)
    })
}

fn finish(
    result: Result<Campaign, CampaignError>,
    mut load_error: Option<CommandError>,
    description: TestDescription,
    inputs: Vec<InputFile>,
) -> Result<CampaignOutput, CommandError> {
    let campaign = match result {
        Ok(c) => c,
        Err(CampaignError::Read { .. }) if load_error.is_some() => {
            return Err(load_error.take().expect("checked"));
        }
        Err(e) => return Err(data_error(e)),
    };
    let warnings = campaign
        .checks
        .iter()
        .filter(|c| c.severity != campaign::Severity::Info)
        .map(|c| Warning::new(c.code.clone(), c.message.clone()))
        .collect();
    Ok(CampaignOutput {
        settings: CampaignSettings {
            frf: description.frf.clone(),
            band_hz: campaign.modes.band_hz,
            frame_len: campaign.matrix.frame_len,
            sample_rate_hz: campaign.matrix.sample_rate_hz,
        },
        description,
        campaign,
        inputs,
        warnings,
    })
}

/// One FRF of the matrix in the document.
#[derive(Serialize, JsonSchema)]
pub struct FrfRow<'a> {
    /// The measurement's number (1-based).
    measurement: usize,
    /// Its file, as the description names it.
    file: &'a str,
    /// Response DOF, `node+axis` (e.g. `3+Z`).
    response: String,
    /// Reference (excitation) DOF, `node+axis`.
    reference: String,
    /// The response's channel name in the file.
    response_channel: &'a str,
    /// The reference's channel name in the file.
    reference_channel: &'a str,
    /// `ordinary` (one reference) or `multiple` (several).
    coherence_kind: &'a str,
    /// Hits or segments averaged.
    averages: usize,
}

/// The geometry in the document: global coordinates.
#[derive(Serialize, JsonSchema)]
pub struct GeometryJson {
    /// `[id, x, y, z]` per node, global coordinates in the description's length unit.
    nodes: Vec<[f64; 4]>,
    /// Each line as the node ids it joins.
    lines: Vec<Vec<i64>>,
    /// The local coordinate systems and the nodes whose directions are given in them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    csys: Vec<CsysJson>,
}

/// A local coordinate system in the document.
#[derive(Serialize, JsonSchema)]
pub struct CsysJson {
    /// The csys id of the description.
    id: i64,
    /// Rows: the local x, y and z axes in global coordinates.
    axes: [[f64; 3]; 3],
    /// The nodes whose directions are given in it.
    nodes: Vec<i64>,
}

/// The campaign document's own fields.
#[derive(Serialize, JsonSchema)]
pub struct CampaignBody<'a> {
    /// The test's name from the description.
    name: &'a str,
    /// The modes of the structure, lowest first.
    modes: &'a [campaign::CampaignMode],
    /// Every finding of the checks, info included.
    checks: &'a [campaign::Check],
    /// AutoMAC of the mode shapes, one row per mode (null where a shape is zero).
    #[schemars(with = "Vec<Vec<Option<f64>>>")]
    auto_mac: &'a [Vec<f64>],
    /// How the modes were fitted.
    fit: FitInfo<'a>,
    /// One row per FRF of the matrix.
    frf_matrix: Vec<FrfRow<'a>>,
    /// The hit log of each measurement.
    hits: &'a [campaign::MeasurementLog],
    /// Nodes, lines and coordinate systems.
    geometry: GeometryJson,
    /// Every file of the folder besides report.html/json/md.
    files: Vec<String>,
}

/// How the modes were fitted.
#[derive(Serialize, JsonSchema)]
pub struct FitInfo<'a> {
    /// `lscf`, `peak` or `none`.
    method: &'a str,
    /// `responses` (rows are response DOFs) or `references` (transposed by reciprocity).
    rows_are: &'a str,
    /// The fixed DOFs of the fit, `node+axis`.
    columns: &'a [String],
    /// The driving point used for modal mass, if any.
    driving_point: Option<&'a str>,
    /// Band fitted, Hz.
    band_hz: [f64; 2],
}

/// The campaign document's type (`campaign --json` and its report.json).
pub type CampaignDocument<'a> = Envelope<'a, CampaignSettings, CampaignBody<'a>>;

/// File name of mode `i`'s drawing (1-based in the name).
pub fn shape_file_name(i: usize) -> String {
    format!("mode{:02}_shape.svg", i + 1)
}

/// File name of the `k`-th reciprocity figure (1-based in the name).
pub fn reciprocity_file_name(k: usize) -> String {
    format!("reciprocity{:02}.svg", k + 1)
}

/// Files in the folder besides the reports and drawings.
pub const UFF_FRF: &str = "frf.uff";
/// Geometry (15, 82) and shapes (55).
pub const UFF_MODES: &str = "modes.uff";

impl CampaignOutput {
    /// The JSON Schema of the campaign document (`campaign --json`, and its report.json).
    pub fn json_schema() -> schemars::Schema {
        super::output_schema::<CampaignDocument<'static>>()
    }

    /// The campaign's JSON document (also report.json).
    pub fn to_json(&self) -> Result<serde_json::Value, CommandError> {
        let c = &self.campaign;
        let body = CampaignBody {
            name: &self.description.name,
            modes: &c.modes.modes,
            checks: &c.checks,
            auto_mac: &c.modes.auto_mac,
            fit: FitInfo {
                method: &c.modes.method,
                rows_are: &c.modes.rows_are,
                columns: &c.modes.columns,
                driving_point: c.modes.driving_point.as_deref(),
                band_hz: c.modes.band_hz,
            },
            frf_matrix: c
                .matrix
                .entries
                .iter()
                .map(|e| FrfRow {
                    measurement: e.measurement,
                    file: &e.file,
                    response: e.response.label(),
                    reference: e.reference.label(),
                    response_channel: &e.response_channel,
                    reference_channel: &e.reference_channel,
                    coherence_kind: e.coherence_kind,
                    averages: e.averages,
                })
                .collect(),
            hits: &c.matrix.logs,
            geometry: GeometryJson {
                nodes: self
                    .description
                    .geometry
                    .nodes
                    .iter()
                    .map(|n| {
                        let p = self.description.geometry.global_xyz(n).unwrap_or(n.xyz);
                        [n.id as f64, p[0], p[1], p[2]]
                    })
                    .collect(),
                lines: self
                    .description
                    .geometry
                    .lines
                    .iter()
                    .map(|l| l.nodes.clone())
                    .collect(),
                csys: self
                    .description
                    .geometry
                    .coordinate_systems
                    .iter()
                    .map(|cs| CsysJson {
                        id: cs.id,
                        axes: cs.axes,
                        nodes: self
                            .description
                            .geometry
                            .nodes
                            .iter()
                            .filter(|n| n.disp_cs == cs.id)
                            .map(|n| n.id)
                            .collect(),
                    })
                    .collect(),
            },
            files: self.file_names(),
        };
        let inputs = Inputs::Many(self.inputs.clone());
        Envelope::new("campaign", &inputs, &self.settings, &self.warnings, &body).to_value()
    }

    /// Names of every file the folder holds besides report.html/json/md.
    pub fn file_names(&self) -> Vec<String> {
        let mut v: Vec<String> = if self.description.geometry.nodes.is_empty() {
            Vec::new()
        } else {
            (0..self.campaign.modes.modes.len())
                .map(shape_file_name)
                .collect()
        };
        v.extend(
            (0..campaign::reciprocal_pairs(&self.campaign.matrix).len()).map(reciprocity_file_name),
        );
        v.push(UFF_FRF.into());
        v.push(UFF_MODES.into());
        v
    }

    /// The drawing of each mode on the geometry (none without geometry): (file name, SVG).
    pub fn shape_drawings(&self) -> Vec<(String, String)> {
        if self.description.geometry.nodes.is_empty() {
            return Vec::new();
        }
        self.campaign
            .modes
            .modes
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let values: Vec<NodeValue> = m
                    .shape
                    .iter()
                    .map(|s| NodeValue {
                        node: s.node,
                        axis: axis_of(&s.direction),
                        value: s.value,
                    })
                    .collect();
                let title = format!(
                    "mode {}: {:.3} Hz, zeta {}",
                    i + 1,
                    m.frequency_hz,
                    m.zeta.map_or("n/a".into(), |z| format!("{:.4}", z))
                );
                (
                    shape_file_name(i),
                    mode_shape_svg(&self.description.geometry, &values, &title),
                )
            })
            .collect()
    }

    /// A figure per reciprocity pair (H_ij and H_ji both measured): |H| of the two overlaid
    /// over the fitted band (log), their phase beneath: (file name, caption, SVG), one per
    /// pair of `campaign::reciprocal_pairs` (a pair with no line to draw gets a figure
    /// that says so).
    pub fn reciprocity_plots(&self) -> Vec<(String, String, String)> {
        use crate::plot::{Axis, Panel, Series, render};
        let m = &self.campaign.matrix;
        let [lo, hi] = self.campaign.modes.band_hz;
        campaign::reciprocal_pairs(m)
            .into_iter()
            .enumerate()
            .map(|(k, (i, j))| {
                let label = |e: &campaign::FrfEntry| {
                    format!(
                        "H({}, {}) measurement {}",
                        e.response.label(),
                        e.reference.label(),
                        e.measurement
                    )
                };
                let (a, b) = (&m.entries[i], &m.entries[j]);
                let series = |e: &campaign::FrfEntry, f: &dyn Fn(num_complex::Complex64) -> f64| {
                    m.frequency_hz
                        .iter()
                        .zip(&e.h)
                        .filter(|(fr, h)| (lo..=hi).contains(*fr) && h.norm() > 0.0)
                        .map(|(fr, h)| (*fr, f(*h)))
                        .filter(|(_, v)| v.is_finite())
                        .unzip::<f64, f64, Vec<f64>, Vec<f64>>()
                };
                let mut mag = Panel::new(
                    format!("reciprocity: {} against {}", label(a), label(b)),
                    Axis::linear("frequency [Hz]"),
                    Axis::log("|H| [(m/s^2)/N]"),
                );
                let mut phase = Panel::new(
                    "phase",
                    Axis::linear("frequency [Hz]"),
                    Axis::linear("phase [deg]").with_range(-180.0, 180.0),
                );
                for e in [a, b] {
                    let (f, v) = series(e, &|h| h.norm());
                    mag = mag.with(Series::line(label(e), f, v));
                    let (f, v) = series(e, &|h| h.arg().to_degrees());
                    phase = phase.with(Series::points(label(e), f, v));
                }
                let svg = render(&[mag, phase], 900, 560).unwrap_or_else(|e| {
                    format!(
                        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"40\">\
                         <text x=\"10\" y=\"25\">not drawn: {}</text></svg>",
                        crate::report::escape_html(&e.to_string())
                    )
                });
                (
                    reciprocity_file_name(k),
                    format!(
                        "{} against {}: the two curves lie on each other when the pair is \
                         reciprocal",
                        label(a),
                        label(b)
                    ),
                    svg,
                )
            })
            .collect()
    }

    /// The modes as UFF 55 (normal modes, real shapes, three translations per node, in global
    /// axes: a value along a node's local axis is turned into global components).
    pub fn mode_set(&self) -> ModeSet {
        ModeSet {
            modes: self
                .campaign
                .modes
                .modes
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    let mut by_node: std::collections::BTreeMap<i64, Vec<num_complex::Complex64>> =
                        Default::default();
                    for s in &m.shape {
                        let v = by_node
                            .entry(s.node)
                            .or_insert_with(|| vec![Default::default(); 3]);
                        let axis = self.description.axis_vector(s.node, axis_of(&s.direction));
                        for (k, a) in axis.iter().enumerate() {
                            v[k] += num_complex::Complex64::new(s.value * a, 0.0);
                        }
                    }
                    NodalMode {
                        number: i as i64 + 1,
                        frequency_hz: m.frequency_hz,
                        zeta: m.zeta.unwrap_or(f64::NAN),
                        modal_mass: m.modal_mass_kg,
                        shape: by_node
                            .into_iter()
                            .map(|(node, values)| NodeShape { node, values })
                            .collect(),
                        complex: false,
                        label: format!("mode {} {:.4} Hz", i + 1, m.frequency_hz),
                    }
                })
                .collect(),
        }
    }

    /// The geometry as modes.uff holds it: global coordinates and directions (the shapes of
    /// [`Self::mode_set`] are global), so no node refers to a csys.
    pub fn export_geometry(&self) -> crate::geometry::Geometry {
        let g = &self.description.geometry;
        let mut out = g.clone();
        for n in &mut out.nodes {
            n.xyz = g.global_xyz(n).unwrap_or(n.xyz);
            n.def_cs = 0;
            n.disp_cs = 0;
        }
        out.coordinate_systems.clear();
        out
    }

    /// Writes the FRF matrix as UFF 58 (accelerance, SI) into `w`.
    fn write_frf_uff(&self, w: &mut dyn std::io::Write) -> Result<(), crate::io::IoError> {
        let mut w = w;
        uff::write::write_151(&mut w, &self.description.name, "campaign FRF matrix")?;
        uff::write::write_164(&mut w, &uff::Units::si())?;
        let m = &self.campaign.matrix;
        let df = m.frequency_hz.get(1).copied().unwrap_or(1.0);
        let axis = |data_type: i64, length_exp: i64, force_exp: i64, label: &str, unit: &str| {
            uff::AxisInfo {
                data_type,
                length_exp,
                force_exp,
                temperature_exp: 0,
                label: label.into(),
                unit: unit.into(),
            }
        };
        for (i, e) in m.entries.iter().enumerate() {
            let dof = |d: &campaign::Dof| uff::FunctionDof {
                entity: "NONE".into(),
                node: d.node,
                direction: d.direction.axis as i64 + 1,
            };
            let f = Function {
                id: [
                    format!("H1 {} / {}", e.response.label(), e.reference.label()),
                    format!("measurement {} {}", e.measurement, e.file),
                    "NONE".into(),
                    format!("averages {}", e.averages),
                    "modalkit campaign, accelerance along +axes".into(),
                ],
                function_type: 4,
                function_id: i as i64 + 1,
                version: 0,
                load_case: 0,
                response: dof(&e.response),
                reference: dof(&e.reference),
                ordinate_type: 6,
                even: true,
                abscissa_min: m.frequency_hz.first().copied().unwrap_or(0.0),
                abscissa_inc: df,
                abscissa_inc_resolution: 0.0,
                z_value: 0.0,
                abscissa: axis(18, 0, 0, "Frequency", "Hz"),
                ordinate: axis(12, 1, 0, "Response", "m/s^2"),
                denominator: axis(13, 0, 1, "Reference", "N"),
                z_axis: axis(0, 0, 0, "NONE", "NONE"),
                x: None,
                values: Ordinate::Complex(e.h.clone()),
            };
            uff::write::write_58(&mut w, &f, &uff::write::WriteOptions::default())?;
        }
        Ok(())
    }

    /// Did a check across the campaign find a warning or an error (`--strict` exits 1)?
    pub fn quality_failed(&self) -> bool {
        let info = crate::campaign::Severity::Info;
        self.campaign.checks.iter().any(|c| c.severity != info)
    }

    /// Writes the whole folder (report.html and report.md rendered from this output). Nothing
    /// is left behind when it fails.
    pub fn write_folder(&self, dir: &Path, force: bool) -> Result<(), OutputError> {
        crate::output::check_report_target(dir, force)?;
        let html = crate::report::render_campaign_html(self);
        let markdown = crate::report::render_campaign_markdown(self);
        let out = ReportDir::begin(dir)?;
        let json = self.to_json().map_err(|e| OutputError::Write {
            path: dir.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
        out.write_with("report.json", |w| {
            serde_json::to_writer_pretty(&mut *w, &json).map_err(std::io::Error::from)?;
            w.write_all(b"\n")
        })?;
        out.write_with("report.html", |w| w.write_all(html.as_bytes()))?;
        out.write_with("report.md", |w| w.write_all(markdown.as_bytes()))?;
        for (name, svg) in self.shape_drawings() {
            out.write_with(&name, |w| w.write_all(svg.as_bytes()))?;
        }
        for (name, _, svg) in self.reciprocity_plots() {
            out.write_with(&name, |w| w.write_all(svg.as_bytes()))?;
        }
        out.write_with(UFF_FRF, |w| {
            self.write_frf_uff(w).map_err(std::io::Error::other)
        })?;
        let geometry = self.export_geometry();
        out.write_with(UFF_MODES, |w| {
            let mut w = w;
            uff::write::write_modes(&self.mode_set(), Some(&geometry), &mut w)
                .map_err(std::io::Error::other)
        })?;
        out.commit(force)
    }
}

/// Axis index of `+X`, `+Y`, `+Z`.
fn axis_of(direction: &str) -> usize {
    match direction.trim_start_matches(['+', '-']) {
        "X" => 0,
        "Y" => 1,
        _ => 2,
    }
}
