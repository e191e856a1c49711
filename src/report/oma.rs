//! Operational modal analysis in a report, on a long record without a force channel, fed by
//! the same streaming pass as the spectra ([`super::stream`]): the cross-spectral matrix for
//! FDD/EFDD (the Welch engine, memory nperseg x channels^2) and the output correlations for
//! SSI-cov ([`crate::oma::correlation::CorrelationStream`], memory independent of the length).
//! The modes reported are those FDD and SSI agree on; each method's other modes are listed
//! with what the other method says there.

use super::sections::{
    AgreedMode, FddPart, FddSettings, OmaSection, OmaSectionSettings, SsiPart, SsiPartSettings,
    UnconfirmedMode,
};
use super::{Plot, Section, Settings};
use crate::Warning;
use crate::commands::oma::{OmaMethod, fdd_modes, ssi_modes};
use crate::oma::OmaMode;
use crate::oma::correlation::CorrelationStream;
use crate::oma::fdd::{SingularSpectra, SpectralMatrix};
use crate::oma::ssi::{self, SsiConfig, ssi_from_correlations};
use crate::plot::stabilization::{Background, render_stabilization};
use crate::plot::{Axis, Panel, Series, render};
use crate::spectral::{CrossSpectra, WelchAnalyzer, WelchConfig};

/// An FDD and an SSI mode closer than this (relative), or one spectral line, are one mode.
pub const AGREE_REL: f64 = 0.005;

/// Fewest Welch averages of the report's FDD spectral matrix: s1 of a spectral matrix with
/// few averages is rough line to line, and its noise peaks pass the peak gates.
pub const FDD_MIN_AVERAGES: usize = 64;

/// The FDD segment length for a record of `samples` samples: the largest power of two giving at
/// least `FDD_MIN_AVERAGES` (64) half-overlapping segments, 256..=65536 (the PSD's own default,
/// 16 averages, resolves finer but leaves s1 too rough for peak picking).
///
/// ```
/// use modalkit::report::fdd_nperseg;
/// assert_eq!(fdd_nperseg(222_400), 4096);
/// assert_eq!(fdd_nperseg(1000), 256);
/// ```
pub fn fdd_nperseg(samples: u64) -> usize {
    let mut n = 65_536usize;
    while n > 256 && (samples as f64) < (FDD_MIN_AVERAGES as f64 + 1.0) * n as f64 / 2.0 {
        n /= 2;
    }
    n
}

/// The SSI settings of a report: the `modalkit oma --method ssi` defaults.
pub fn ssi_config() -> SsiConfig {
    SsiConfig::default()
}

/// What the streaming pass feeds for OMA.
pub struct OmaSinks {
    /// The cross-spectral matrix (for FDD/EFDD).
    pub spectra: WelchAnalyzer,
    /// The output correlations (for SSI-cov), when SSI can run.
    pub correlations: Option<CorrelationStream>,
    /// Why SSI does not run, when it cannot (e.g. too many channels for the block rows).
    pub ssi_skipped: Option<String>,
}

impl OmaSinks {
    /// Sinks for `channels` channels at `fs`; `welch` is the spectral matrix's Welch setting.
    pub fn new(fs: f64, channels: usize, frames: u64, welch: &WelchConfig) -> Result<Self, String> {
        let spectra = crate::oma::fdd::analyzer(fs, channels, welch).map_err(|e| e.to_string())?;
        let cfg = ssi_config();
        let samples = usize::try_from(frames).unwrap_or(usize::MAX);
        let (correlations, ssi_skipped) = match ssi::references(&cfg, channels, samples) {
            Ok(refs) => match CorrelationStream::new(channels, &refs, 2 * cfg.block_rows) {
                Ok(c) => (Some(c), None),
                Err(e) => (None, Some(e.to_string())),
            },
            Err(e) => (None, Some(e.to_string())),
        };
        Ok(OmaSinks {
            spectra,
            correlations,
            ssi_skipped,
        })
    }

    /// Pushes one block per channel.
    pub fn push(&mut self, blocks: &[Vec<f64>]) -> Result<(), String> {
        self.spectra
            .push_channels(blocks)
            .map_err(|e| e.to_string())?;
        if let Some(c) = &mut self.correlations
            && let Err(e) = c.push(blocks)
        {
            self.ssi_skipped = Some(e.to_string());
            self.correlations = None;
        }
        Ok(())
    }
}

/// The band the report searches: the peak-picking range (`--fmin`, `--fmax`) when given.
fn band(settings: &Settings, nyquist: f64) -> Option<(f64, f64)> {
    match (settings.fmin_hz, settings.fmax_hz) {
        (None, None) => None,
        (lo, hi) => Some((lo.unwrap_or(0.0), hi.unwrap_or(nyquist))),
    }
}

/// The OMA section of recording `index`, its plots and the warnings it adds.
pub fn finish(
    index: usize,
    sinks: OmaSinks,
    names: &[String],
    fs: f64,
    samples: u64,
    settings: &Settings,
) -> (Result<OmaSection, String>, Vec<Plot>, Vec<Warning>) {
    let mut plots = Vec::new();
    let mut warnings = Vec::new();
    let spectra: CrossSpectra = match sinks.spectra.finish() {
        Ok(s) => s,
        Err(e) => return (Err(e.to_string()), plots, warnings),
    };
    let g = match SpectralMatrix::from_cross_spectra(&spectra) {
        Ok(g) => g,
        Err(e) => return (Err(e.to_string()), plots, warnings),
    };
    let band = band(settings, fs / 2.0);
    let (fdd, singular, efdd_cfg) = match fdd_modes(&g, names, band, OmaMethod::Efdd) {
        Ok(r) => r,
        Err(e) => return (Err(format!("FDD: {e}")), plots, warnings),
    };
    warnings.extend(fdd.warnings.iter().cloned());
    let cfg = ssi_config();
    let ssi = match (sinks.correlations, sinks.ssi_skipped) {
        (Some(c), _) => c
            .finish()
            .and_then(|corr| {
                ssi_from_correlations(
                    &corr,
                    names.len(),
                    usize::try_from(samples).unwrap_or(usize::MAX),
                    fs,
                    &cfg,
                )
            })
            .map(|res| ssi_modes(&res, names, band))
            .map_err(|e| e.to_string()),
        (None, Some(why)) => Err(why),
        (None, None) => Err("no correlations".to_string()),
    };
    let df = g.settings.df_hz;
    let ssi_modes_list: &[OmaMode] = match &ssi {
        Ok((sel, _, _)) => &sel.modes.modes,
        Err(_) => &[],
    };
    let (agreed, fdd_only, ssi_only) = agree(&fdd.modes, ssi_modes_list, df);
    let selected: Vec<f64> = agreed.iter().map(|a| a.1.frequency_hz).collect();
    plots.extend(singular_plot(index, &singular, &fdd.modes, &selected));
    let ssi_value = match &ssi {
        Ok((sel, stab, clus)) => {
            warnings.extend(sel.modes.warnings.iter().cloned());
            plots.extend(stabilization_plot(index, sel, &singular, &selected, &cfg));
            Section::Done(SsiPart {
                modes: sel.modes.modes.clone(),
                candidates: sel.modes.candidates.clone(),
                settings: SsiPartSettings {
                    block_rows: cfg.block_rows,
                    orders: [cfg.orders.0, cfg.orders.1],
                    order_step: cfg.order_step,
                    references: names.to_vec(),
                    stabilization: stab.clone(),
                    clustering: clus.clone(),
                    correlations: "streamed (unbiased, means removed)",
                },
            })
        }
        Err(reason) => Section::Failed {
            reason: reason.clone(),
        },
    };
    if agreed.is_empty() {
        warnings.push(Warning::new(
            super::codes::OMA_NO_AGREEMENT,
            "OMA: FDD and SSI agree on no mode; the record may hold only forced lines and \
             noise, or the band and settings miss its modes (see the OMA section)",
        ));
    }
    let value = OmaSection {
        modes: agreed
            .iter()
            .map(|(f, s, mac)| AgreedMode {
                frequency_hz: s.frequency_hz,
                zeta: s.zeta,
                fdd_frequency_hz: f.frequency_hz,
                efdd_zeta: f.zeta,
                shape: s.shape.clone(),
                mpc: s.mpc,
                mac_fdd_ssi: *mac,
                method: "fdd+ssi",
            })
            .collect(),
        fdd_only: fdd_only
            .iter()
            .map(|m| note_only(m, "FDD", "SSI"))
            .collect(),
        ssi_only: ssi_only
            .iter()
            .map(|m| note_only(m, "SSI", "FDD"))
            .collect(),
        fdd: FddPart {
            modes: fdd.modes.clone(),
            candidates: fdd.candidates.clone(),
            settings: FddSettings {
                spectral: g.settings.clone(),
                efdd: efdd_cfg,
            },
        },
        ssi: ssi_value,
        settings: OmaSectionSettings {
            band_hz: band.map(|b| [b.0, b.1]),
            agree_rel: AGREE_REL,
            channels: names.to_vec(),
        },
    };
    (Ok(value), plots, warnings)
}

fn note_only(m: &OmaMode, found: &str, other: &str) -> UnconfirmedMode {
    UnconfirmedMode {
        frequency_hz: m.frequency_hz,
        zeta: m.zeta,
        mpc: m.mpc,
        note: format!(
            "{found} finds a mode at {:.3} Hz that {other} does not confirm within {:.1} %: not \
             reported as a mode",
            m.frequency_hz,
            100.0 * AGREE_REL
        ),
    }
}

fn mac_of(a: &OmaMode, b: &OmaMode) -> Option<f64> {
    let va: Vec<f64> = a.shape.iter().map(|c| c.value).collect();
    let vb: Vec<f64> = b.shape.iter().map(|c| c.value).collect();
    crate::modal::mac(&va, &vb)
}

/// Pairs FDD and SSI modes closer than [`AGREE_REL`] or one line (closest pairs first).
#[allow(clippy::type_complexity)]
pub fn agree<'a>(
    fdd: &'a [OmaMode],
    ssi: &'a [OmaMode],
    df_hz: f64,
) -> (
    Vec<(&'a OmaMode, &'a OmaMode, Option<f64>)>,
    Vec<&'a OmaMode>,
    Vec<&'a OmaMode>,
) {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, f) in fdd.iter().enumerate() {
        for (j, s) in ssi.iter().enumerate() {
            let d = (f.frequency_hz - s.frequency_hz).abs();
            if d <= (AGREE_REL * s.frequency_hz).max(df_hz) {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut used_f, mut used_s) = (vec![false; fdd.len()], vec![false; ssi.len()]);
    let mut agreed = Vec::new();
    for (_, i, j) in pairs {
        if !used_f[i] && !used_s[j] {
            used_f[i] = true;
            used_s[j] = true;
            agreed.push((&fdd[i], &ssi[j], mac_of(&fdd[i], &ssi[j])));
        }
    }
    agreed.sort_by(|a, b| a.1.frequency_hz.total_cmp(&b.1.frequency_hz));
    let fdd_only = fdd
        .iter()
        .zip(&used_f)
        .filter(|p| !p.1)
        .map(|p| p.0)
        .collect();
    let ssi_only = ssi
        .iter()
        .zip(&used_s)
        .filter(|p| !p.1)
        .map(|p| p.0)
        .collect();
    (agreed, fdd_only, ssi_only)
}

fn singular_plot(
    index: usize,
    s: &SingularSpectra,
    fdd: &[OmaMode],
    agreed_hz: &[f64],
) -> Option<Plot> {
    let mut panel = Panel::new(
        "Singular values of the cross-spectral matrix (FDD)",
        Axis::linear("frequency [Hz]"),
        Axis::log("singular value"),
    );
    for (k, sv) in s.values.iter().enumerate().take(3) {
        panel = panel.with(Series::log_line(format!("s{}", k + 1), &s.frequency_hz, sv));
    }
    let s1 = s.values.first()?;
    let (mf, mv): (Vec<f64>, Vec<f64>) = fdd
        .iter()
        .filter_map(|m| {
            let k = s.frequency_hz.iter().position(|&f| f >= m.frequency_hz)?;
            Some((m.frequency_hz, s1[k]))
        })
        .filter(|(_, v)| *v > 0.0)
        .unzip();
    panel = panel.with(Series::points("FDD peaks", mf, mv));
    for &f in agreed_hz {
        panel.markers.push((f, format!("{f:.2}")));
    }
    let svg = render(
        &[panel],
        super::plots::PLOT_WIDTH,
        super::plots::PANEL_HEIGHT + 80,
    )
    .ok()?;
    Some(Plot {
        file_name: format!("oma_singular_values_{}.svg", index + 1),
        section: format!("recording:{index}:oma"),
        caption: "FDD: the first singular values of the cross-spectral matrix, FDD peaks as \
                  points, the modes FDD and SSI agree on marked"
            .into(),
        svg,
    })
}

fn stabilization_plot(
    index: usize,
    sel: &crate::oma::select::SsiSelection,
    s: &SingularSpectra,
    agreed_hz: &[f64],
    cfg: &SsiConfig,
) -> Option<Plot> {
    let s1 = s.values.first()?;
    let svg = render_stabilization(
        &sel.stabilization,
        Some(Background {
            label: "s1",
            frequency_hz: &s.frequency_hz,
            values: s1,
        }),
        agreed_hz,
        super::plots::PLOT_WIDTH,
        2 * super::plots::PANEL_HEIGHT,
    )
    .ok()?;
    Some(Plot {
        file_name: format!("oma_stabilization_{}.svg", index + 1),
        section: format!("recording:{index}:oma"),
        caption: format!(
            "SSI-cov stabilization diagram ({} block rows, orders {}..{}) over s1, the modes \
             FDD and SSI agree on marked",
            cfg.block_rows, cfg.orders.0, cfg.orders.1
        ),
        svg,
    })
}
