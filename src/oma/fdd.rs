//! Frequency domain decomposition: singular values of the cross-spectral density matrix at
//! every line, peaks of the first one, first singular vectors as shapes.
//!
//! G(f) = U S U^H with G Hermitian and positive semi-definite, so its singular values are its
//! eigenvalues and U is unitary. Near a well-separated mode G is close to rank one,
//! s1 |phi|^2-shaped, and u1 is the mode shape (Brincker, Zhang and Andersen 2001).

use nalgebra::{DMatrix, SymmetricEigen};
use num_complex::Complex64;
use serde::Serialize;

use super::{OmaError, check_channels, mpc, shape_components};
use crate::Warning;
use crate::modal::peaks::{self, MainsLine};
use crate::modal::{FrfForm, ModalFrf, PickConfig, RejectedPeak, ShapeComponent};
use crate::spectral::{CrossSpectra, SpectralSettings, WelchAnalyzer, WelchConfig};

/// Below this ratio s2 / s1 (in dB) at a peak the first singular value dominates alone; above
/// it a second mode (or strong coloured noise) sits under the same peak, and FDD's shape and
/// frequency are a mix: closely spaced modes need SSI.
pub const CLOSE_MODE_S2_DB: f64 = -10.0;

/// Half-width, in lines, of the most the peak refinement looks at on each side.
const REFINE_MAX_LINES: usize = 25;

/// The CSD matrix of all channels on one frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralMatrix {
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// Number of channels n.
    pub channels: usize,
    /// Line-major: line k holds G_ij at `values[k * n * n + i * n + j]`.
    pub values: Vec<Complex64>,
    /// The Welch settings of the cross spectra.
    pub settings: SpectralSettings,
    /// Warnings of the spectral estimate.
    pub warnings: Vec<Warning>,
}

impl SpectralMatrix {
    /// The full matrix from the auto and cross spectra of a Welch run with all pairs.
    pub fn from_cross_spectra(cs: &CrossSpectra) -> Result<SpectralMatrix, OmaError> {
        let n = cs.auto.len();
        if n == 0 {
            return Err(OmaError::NoChannels);
        }
        let lines = cs.frequency_hz.len();
        let mut values = vec![Complex64::new(0.0, 0.0); lines * n * n];
        for i in 0..n {
            for j in 0..n {
                let g = cs.csd(i, j).ok_or_else(|| OmaError::BadSetting {
                    name: "spectra",
                    reason: format!("cross spectrum ({i}, {j}) was not computed"),
                })?;
                for (k, v) in g.values.iter().enumerate() {
                    values[k * n * n + i * n + j] = *v;
                }
            }
        }
        Ok(SpectralMatrix {
            frequency_hz: cs.frequency_hz.clone(),
            channels: n,
            values,
            settings: cs.settings.clone(),
            warnings: cs.warnings.clone(),
        })
    }

    /// G at line k.
    pub fn at(&self, k: usize) -> DMatrix<Complex64> {
        let n = self.channels;
        // Stored row-major (i, j); nalgebra's from_row_slice takes that order.
        DMatrix::from_row_slice(n, n, &self.values[k * n * n..(k + 1) * n * n])
    }
}

/// A streaming Welch analyzer of every auto and cross spectrum of `channels` channels (push
/// blocks, finish, then [`SpectralMatrix::from_cross_spectra`]): memory independent of the
/// record length.
pub fn analyzer(fs: f64, channels: usize, cfg: &WelchConfig) -> Result<WelchAnalyzer, OmaError> {
    Ok(WelchAnalyzer::new(fs, channels, cfg)?.with_all_pairs()?)
}

/// The spectral matrix of whole channels (a convenience over [`analyzer`]).
pub fn spectral_matrix<S: AsRef<[f64]>>(
    channels: &[S],
    fs: f64,
    cfg: &WelchConfig,
) -> Result<SpectralMatrix, OmaError> {
    let names: Vec<String> = (1..=channels.len()).map(|c| c.to_string()).collect();
    check_channels(channels, &names)?;
    let mut a = analyzer(fs, channels.len(), cfg)?;
    a.push_channels(channels)?;
    SpectralMatrix::from_cross_spectra(&a.finish()?)
}

/// Singular values (descending) and first singular vectors at every line.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SingularSpectra {
    /// Frequency lines, Hz.
    pub frequency_hz: Vec<f64>,
    /// `values[s][k]`: singular value s + 1 at line k (unit^2/Hz for density spectra).
    pub values: Vec<Vec<f64>>,
    /// First singular vector at every line (`first_vectors[k][channel]`), unit length.
    #[serde(skip)]
    pub first_vectors: Vec<Vec<Complex64>>,
}

/// The SVD of the spectral matrix at every line.
///
/// ```
/// use modalkit::oma::fdd::{singular_spectra, spectral_matrix};
/// use modalkit::spectral::WelchConfig;
/// // Two channels carrying the same signal: rank one, s2 = 0.
/// let x: Vec<f64> = (0..4096).map(|n| ((n * 7919) % 613) as f64 - 306.0).collect();
/// let y: Vec<f64> = x.iter().map(|v| -2.0 * v).collect();
/// let g = spectral_matrix(&[x, y], 100.0, &WelchConfig::new(256)).unwrap();
/// let s = singular_spectra(&g);
/// assert!(s.values[1][10] < 1e-9 * s.values[0][10]);
/// let u = &s.first_vectors[10];
/// assert!(((u[1] / u[0]).re + 2.0).abs() < 1e-9);
/// ```
pub fn singular_spectra(g: &SpectralMatrix) -> SingularSpectra {
    let n = g.channels;
    let lines = g.frequency_hz.len();
    let mut values = vec![vec![0.0; lines]; n];
    let mut first_vectors = Vec::with_capacity(lines);
    for (k, block) in g.values.chunks_exact(n * n).enumerate().take(lines) {
        let m = DMatrix::from_row_slice(n, n, block);
        // Hermitian: the eigen decomposition is the SVD (eigenvalues >= 0 up to rounding).
        let eig = SymmetricEigen::new(m);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        for (s, &i) in order.iter().enumerate() {
            values[s][k] = eig.eigenvalues[i].max(0.0);
        }
        first_vectors.push(eig.eigenvectors.column(order[0]).iter().copied().collect());
    }
    SingularSpectra {
        frequency_hz: g.frequency_hz.clone(),
        values,
        first_vectors,
    }
}

/// FDD settings: the peak gates of the FRF peak picking (prominence over the local noise,
/// minimum separation, band, maximum count, mains lines).
#[derive(Debug, Clone, PartialEq, Serialize, Default, schemars::JsonSchema)]
pub struct FddConfig {
    /// The peak-picking gates applied to s1.
    pub peaks: PickConfig,
}

/// A mode from FDD: an s1 peak and the first singular vector there.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FddMode {
    /// Peak frequency interpolated between lines, Hz.
    pub frequency_hz: f64,
    /// Line index of the peak.
    pub index: usize,
    /// Prominence of sqrt(s1) in dB and its local noise.
    pub prominence_db: f64,
    /// Local noise of the dB spectrum around the peak, dB.
    pub noise_db: f64,
    /// s2 / s1 at the peak, dB: near 0 means two modes under one peak.
    pub s2_db: f64,
    /// Real mode shape from the first singular vector, max |component| = 1.
    pub shape: Vec<ShapeComponent>,
    /// The first singular vector itself (complex).
    #[serde(skip)]
    pub shape_complex: Vec<Complex64>,
    /// Modal phase collinearity of the singular vector, 0..1 (1: a real, normal mode).
    pub mpc: f64,
}

/// What FDD found.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct FddResult {
    /// The modes, by frequency.
    pub modes: Vec<FddMode>,
    /// Peaks that failed a gate, with the reason.
    pub rejected: Vec<RejectedPeak>,
    /// Peaks on mains lines (50/60 Hz harmonics), not reported as modes.
    pub mains: Vec<MainsLine>,
    /// The singular values of the spectral matrix.
    pub singular: SingularSpectra,
    /// The channel names, in the order of the shape components.
    pub outputs: Vec<String>,
    /// Line spacing, Hz.
    pub df_hz: f64,
    /// Warnings with stable codes.
    pub warnings: Vec<Warning>,
}

/// Runs FDD on a spectral matrix of channels named `outputs`.
///
/// ```
/// use modalkit::model::shear_building;
/// use modalkit::model::synth::{ambient, AmbientTest};
/// use modalkit::oma::fdd::{fdd, spectral_matrix, FddConfig};
/// use modalkit::spectral::WelchConfig;
/// let sys = shear_building(&[1.0, 1.0], &[4e3, 4e3], Some(&[0.4, 0.4])).unwrap();
/// let test = AmbientTest { duration_s: 120.0, response_dofs: vec![0, 1], seed: 3, ..AmbientTest::default() };
/// let rec = ambient(&sys, &test).unwrap();
/// let x: Vec<&[f64]> = rec.recording.channels.iter().map(|c| &c.samples[..]).collect();
/// let g = spectral_matrix(&x, 100.0, &WelchConfig::new(2048)).unwrap();
/// let names = vec!["acc1".to_string(), "acc2".to_string()];
/// let res = fdd(&g, &names, &FddConfig::default()).unwrap();
/// let f1 = rec.truth.modes[0].natural_frequency_hz;
/// assert!(res.modes.iter().any(|m| (m.frequency_hz - f1).abs() < 0.01 * f1));
/// ```
pub fn fdd(g: &SpectralMatrix, outputs: &[String], cfg: &FddConfig) -> Result<FddResult, OmaError> {
    if g.channels == 0 {
        return Err(OmaError::NoChannels);
    }
    if outputs.len() != g.channels {
        return Err(OmaError::BadSetting {
            name: "outputs",
            reason: format!("{} names for {} channels", outputs.len(), g.channels),
        });
    }
    let singular = singular_spectra(g);
    Ok(pick(singular, outputs, g.settings.df_hz, cfg, &g.warnings))
}

/// Peak picking on s1 of computed singular spectra.
pub fn pick(
    singular: SingularSpectra,
    outputs: &[String],
    df_hz: f64,
    cfg: &FddConfig,
    spectral_warnings: &[Warning],
) -> FddResult {
    let f = &singular.frequency_hz;
    // sqrt(s1) has the scale of an FRF magnitude, so the FRF picking's dB gates mean the same.
    let amplitude: Vec<f64> = singular.values[0].iter().map(|v| v.sqrt()).collect();
    let pseudo = ModalFrf::new(
        "s1",
        FrfForm::Receptance,
        amplitude.iter().map(|&v| Complex64::new(v, 0.0)).collect(),
    );
    let det = peaks::detect(f, &amplitude, &[pseudo], &cfg.peaks, df_hz);
    let mut warnings = spectral_warnings.to_vec();
    warnings.extend(det.warnings);
    let mut modes = Vec::with_capacity(det.accepted.len());
    for c in det.accepted {
        let u = singular.first_vectors[c.index].clone();
        let s1 = singular.values[0][c.index];
        let s2 = singular.values.get(1).map_or(0.0, |s| s[c.index]);
        let s2_db = 10.0 * (s2.max(f64::MIN_POSITIVE) / s1.max(f64::MIN_POSITIVE)).log10();
        if s2_db > CLOSE_MODE_S2_DB {
            warnings.push(Warning::new(
                super::codes::OMA_CLOSE_MODES,
                format!(
                    "at {:.4} Hz the second singular value is only {:.1} dB below the first: \
                     two modes (or strong noise) share this peak, so FDD's frequency and shape \
                     are a mix; use `method` ssi for closely spaced modes",
                    c.frequency_hz, -s2_db
                ),
            ));
        }
        modes.push(FddMode {
            frequency_hz: refine_peak(f, &singular.values[0], c.index).unwrap_or(c.frequency_hz),
            index: c.index,
            prominence_db: c.prominence_db,
            noise_db: c.noise_db,
            s2_db,
            shape: shape_components(&u, outputs),
            mpc: mpc(&u),
            shape_complex: u,
        });
    }
    FddResult {
        modes,
        rejected: det.rejected,
        mains: det.mains,
        singular,
        outputs: outputs.to_vec(),
        df_hz,
        warnings,
    }
}

/// The peak of s1 near line `k` by a least-squares parabola through dB(s1) over the lines
/// above half the peak's power (at least one on each side, at most [`REFINE_MAX_LINES`]). A
/// random spectrum is rough line to line, so the three-line vertex of a broad bell wanders by
/// a line or two; the fit over the bell's top averages that out. `None` when the fit has no
/// maximum inside the lines used.
fn refine_peak(f: &[f64], s1: &[f64], k: usize) -> Option<f64> {
    let peak = *s1.get(k)?;
    if peak.is_nan() || peak <= 0.0 || k == 0 || k + 1 >= s1.len() {
        return None;
    }
    let above = |j: usize| s1[j] >= 0.5 * peak;
    let mut a = k - 1;
    while a > 1 && k - a < REFINE_MAX_LINES && above(a - 1) {
        a -= 1;
    }
    let mut b = k + 1;
    while b + 2 < s1.len() && b - k < REFINE_MAX_LINES && above(b + 1) {
        b += 1;
    }
    // Normal equations of y = c0 + c1 x + c2 x^2 with x in lines from k.
    let mut sums = [0.0f64; 5];
    let mut rhs = [0.0f64; 3];
    for (j, v) in s1.iter().enumerate().take(b + 1).skip(a) {
        let x = j as f64 - k as f64;
        let y = 10.0 * v.max(f64::MIN_POSITIVE).log10();
        let mut p = 1.0;
        for (e, sum) in sums.iter_mut().enumerate() {
            *sum += p;
            if e < 3 {
                rhs[e] += p * y;
            }
            p *= x;
        }
    }
    let m = nalgebra::Matrix3::new(
        sums[0], sums[1], sums[2], sums[1], sums[2], sums[3], sums[2], sums[3], sums[4],
    );
    let c = m
        .lu()
        .solve(&nalgebra::Vector3::new(rhs[0], rhs[1], rhs[2]))?;
    if c[2].is_nan() || c[2] >= 0.0 {
        return None;
    }
    let vertex = -c[1] / (2.0 * c[2]);
    let (lo, hi) = (a as f64 - k as f64, b as f64 - k as f64);
    if !(lo..=hi).contains(&vertex) {
        return None;
    }
    let df = f.get(k + 1)? - f.get(k)?;
    Some(f[k] + vertex * df)
}
