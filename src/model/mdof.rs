//! Lumped multi-degree-of-freedom systems M x'' + C x' + K x = F(t).
//!
//! Natural frequencies and mode shapes come from the generalized symmetric eigenproblem
//! K u = lambda M u, solved through the Cholesky factor M = L L^T: K~ = L^-1 K L^-T is symmetric,
//! its eigenvectors v give mass-normalized shapes u = L^-T v (textbook §5.5, eqs 5.94-5.110).
//! No matrix is inverted explicitly; only triangular solves are used.
//!
//! Degrees of freedom are indexed from 0 in the library (channel names and the CLI count from 1).
//!
//! ```
//! use modalkit::model::{Mdof, ShapeNormalization};
//! // Textbook example 5.4: M = diag(9, 1), K = [[27, -3], [-3, 3]].
//! let sys = Mdof::parse("9,0;0,1", "27,-3;-3,3", None).unwrap();
//! let modes = sys.modes().unwrap();
//! assert!((modes.natural_frequency_rad_s[0] - 2f64.sqrt()).abs() < 1e-12);
//! assert!((modes.natural_frequency_rad_s[1] - 2.0).abs() < 1e-12);
//! let u1 = modes.shape(0, ShapeNormalization::MaxAbs);
//! assert!((u1[0] - 1.0 / 3.0).abs() < 1e-12 && (u1[1] - 1.0).abs() < 1e-12);
//! ```

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::ModelError;
use super::sdof::{FrfForm, Sdof};
use super::statespace;

/// Relative tolerance for symmetry of M, K and C: entries may differ by this times the largest
/// entry (room for values typed with rounding, far below any physical asymmetry).
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// An eigenvalue of K~ below this times the largest is a rigid-body mode (lambda = 0): a
/// symmetric eigensolver's rounding is about n * eps * |K~|, far below this.
const RIGID_BODY_TOLERANCE: f64 = 1e-9;

/// Off-diagonal modal damping below this times the largest diagonal term counts as
/// proportional (classical) damping.
const PROPORTIONAL_TOLERANCE: f64 = 1e-8;

/// How a mode shape is scaled for reporting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeNormalization {
    /// Unit 2-norm, sign fixed so the largest component is positive (eqs 5.107-5.108).
    UnitNorm,
    /// Largest component +1 (the reporting convention of Ex 5.4 and 5.7). Where two components
    /// have the same magnitude and opposite signs, the later one is made +1 (as printed in
    /// Ex 5.7, mode 2 = [-1, 0, 1]).
    MaxAbs,
    /// u^T M u = 1 (eq 5.166), sign fixed as for `MaxAbs`.
    Mass,
}

/// How the modal damping ratios were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DampingModel {
    /// No damping matrix given: zeta = 0.
    Undamped,
    /// P^T C P is diagonal (proportional damping): zeta_i = (P^T C P)_ii / (2 w_i), exact.
    Proportional,
    /// General viscous damping: from the complex poles, zeta = -Re(lambda) / |lambda|, matched
    /// to the undamped modes in order of frequency.
    ComplexPoles,
    /// General damping with overdamped (real) poles: the diagonal of P^T C P, an approximation.
    DiagonalApproximation,
}

/// The normal modes of a system, sorted by frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// lambda_i = w_i^2, (rad/s)^2.
    pub eigenvalues: Vec<f64>,
    /// Undamped natural frequencies w_i = sqrt(lambda_i), rad/s; exactly 0 for rigid-body modes.
    pub natural_frequency_rad_s: Vec<f64>,
    /// f_i = w_i / 2 pi, Hz.
    pub natural_frequency_hz: Vec<f64>,
    /// Modal damping ratios; `None` for rigid-body modes (undefined there).
    pub zeta: Vec<Option<f64>>,
    /// How `zeta` was obtained.
    pub zeta_method: DampingModel,
    /// Mass-normalized shapes as columns: P^T M P = I, P^T K P = diag(lambda).
    pub mass_normalized: DMatrix<f64>,
    /// P^T C P (diagonal for proportional damping).
    pub modal_damping: DMatrix<f64>,
    /// True for modes with lambda = 0.
    pub rigid_body: Vec<bool>,
}

impl Modes {
    /// Number of modes (= degrees of freedom).
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// True for a system without degrees of freedom (never for a built [`Mdof`]).
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// Mode `i` (0-based, by frequency) with the given normalization. Panics never: an index
    /// past the end gives an empty vector.
    pub fn shape(&self, i: usize, normalization: ShapeNormalization) -> Vec<f64> {
        if i >= self.mass_normalized.ncols() {
            return Vec::new();
        }
        let u: Vec<f64> = self.mass_normalized.column(i).iter().copied().collect();
        normalize(&u, normalization)
    }

    /// Modal initial conditions q(0) = P^T M x(0), q'(0) = P^T M v(0) (eqs 5.171-5.172).
    pub fn modal_initial_conditions(
        &self,
        system: &Mdof,
        x0: &[f64],
        v0: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
        let n = system.dofs();
        check_len("initial displacement", x0, n)?;
        check_len("initial velocity", v0, n)?;
        let pm = self.mass_normalized.transpose() * &system.mass;
        let q0 = &pm * DVector::from_column_slice(x0);
        let qd0 = &pm * DVector::from_column_slice(v0);
        Ok((q0.iter().copied().collect(), qd0.iter().copied().collect()))
    }

    /// Modal damping coefficient c_i = (P^T C P)_ii used by the modal oscillators.
    pub(crate) fn modal_c(&self, i: usize) -> f64 {
        self.modal_damping[(i, i)]
    }
}

/// Scales a shape: see [`ShapeNormalization`]. A zero vector stays zero (no NaN).
///
/// ```
/// use modalkit::model::{ShapeNormalization, normalize};
/// assert_eq!(normalize(&[0.5, -2.0], ShapeNormalization::MaxAbs), vec![-0.25, 1.0]);
/// ```
pub fn normalize(u: &[f64], normalization: ShapeNormalization) -> Vec<f64> {
    let max_abs = u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if max_abs == 0.0 {
        return u.to_vec();
    }
    // The component that decides the sign: the largest; among near-ties, the last.
    let tie = max_abs * (1.0 - 1e-9);
    let pivot = u
        .iter()
        .rposition(|x| x.abs() >= tie)
        .and_then(|i| u.get(i).copied())
        .unwrap_or(max_abs);
    let sign = if pivot < 0.0 { -1.0 } else { 1.0 };
    let scale = match normalization {
        ShapeNormalization::MaxAbs => sign / max_abs,
        ShapeNormalization::UnitNorm => sign / u.iter().map(|x| x * x).sum::<f64>().sqrt(),
        ShapeNormalization::Mass => sign,
    };
    // Components at rounding level are nodes: exactly 0 (no "-0.0000" in reports).
    let node = max_abs * NODE_TOLERANCE;
    u.iter()
        .map(|x| if x.abs() <= node { 0.0 } else { x * scale })
        .collect()
}

/// A shape component below this times the largest one is rounding noise at a node.
const NODE_TOLERANCE: f64 = 1e-12;

/// A lumped M, C, K system.
#[derive(Debug, Clone, PartialEq)]
pub struct Mdof {
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    damped: bool,
}

impl Mdof {
    /// Builds and checks a system: all matrices square and n x n, finite, M and K symmetric,
    /// M positive definite. `damping = None` means C = 0. C need not be symmetric (general
    /// viscous damping), but must be n x n.
    pub fn new(
        mass: DMatrix<f64>,
        stiffness: DMatrix<f64>,
        damping: Option<DMatrix<f64>>,
    ) -> Result<Self, ModelError> {
        let n = mass.nrows();
        if n == 0 {
            return Err(ModelError::Empty { name: "mass" });
        }
        check_matrix("mass", &mass, n, true)?;
        check_matrix("stiffness", &stiffness, n, true)?;
        if let Some(c) = &damping {
            check_matrix("damping", c, n, false)?;
        }
        if mass.clone().cholesky().is_none() {
            return Err(ModelError::MassNotPositiveDefinite);
        }
        let damped = damping
            .as_ref()
            .is_some_and(|c| c.iter().any(|&v| v != 0.0));
        Ok(Mdof {
            damping: damping.unwrap_or_else(|| DMatrix::zeros(n, n)),
            mass,
            stiffness,
            damped,
        })
    }

    /// From rows of numbers (each matrix a list of rows).
    pub fn from_rows(
        mass: &[Vec<f64>],
        stiffness: &[Vec<f64>],
        damping: Option<&[Vec<f64>]>,
    ) -> Result<Self, ModelError> {
        let c = match damping {
            Some(rows) => Some(rows_to_matrix("damping", rows)?),
            None => None,
        };
        Mdof::new(
            rows_to_matrix("mass", mass)?,
            rows_to_matrix("stiffness", stiffness)?,
            c,
        )
    }

    /// From text: rows separated by `;`, entries by `,` (spaces allowed), e.g. `"2,0;0,1"`.
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// assert!(Mdof::parse("1,0;0,1", "2,-1;-1,2", None).is_ok());
    /// let err = Mdof::parse("1,0;0,1", "2,-1;-1.5,2", None).unwrap_err();
    /// assert!(err.to_string().contains("not symmetric"));
    /// assert!(Mdof::parse("1,0;0,1", "2,x;-1,2", None).unwrap_err().to_string().contains("'x'"));
    /// ```
    pub fn parse(mass: &str, stiffness: &str, damping: Option<&str>) -> Result<Self, ModelError> {
        let c = match damping {
            Some(text) => Some(parse_rows("damping", text)?),
            None => None,
        };
        Mdof::from_rows(
            &parse_rows("mass", mass)?,
            &parse_rows("stiffness", stiffness)?,
            c.as_deref(),
        )
    }

    /// A one-DOF system from an [`Sdof`].
    pub fn from_sdof(s: &Sdof) -> Mdof {
        Mdof {
            mass: DMatrix::from_element(1, 1, s.mass_kg),
            stiffness: DMatrix::from_element(1, 1, s.stiffness_n_per_m),
            damping: DMatrix::from_element(1, 1, s.damping_kg_per_s),
            damped: s.damping_kg_per_s != 0.0,
        }
    }

    /// Replaces C by modal (proportional) damping with the given ratios, one per mode in order of
    /// frequency (the last one repeats for the remaining modes): C = M P diag(2 zeta_i w_i) P^T M.
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// let sys = Mdof::parse("1,0;0,1", "2,-1;-1,2", None).unwrap().with_modal_damping(&[0.02]).unwrap();
    /// let modes = sys.modes().unwrap();
    /// assert!((modes.zeta[1].unwrap() - 0.02).abs() < 1e-12);
    /// ```
    pub fn with_modal_damping(mut self, zetas: &[f64]) -> Result<Self, ModelError> {
        let Some(&last) = zetas.last() else {
            return Err(ModelError::BadSettings("no damping ratios given".into()));
        };
        for &z in zetas {
            super::non_negative("zeta", z)?;
        }
        let modes = self.undamped_modes()?;
        let n = self.dofs();
        let mp = &self.mass * &modes.mass_normalized;
        let mut diag = DMatrix::zeros(n, n);
        for i in 0..n {
            let z = zetas.get(i).copied().unwrap_or(last);
            diag[(i, i)] = 2.0 * z * modes.natural_frequency_rad_s[i];
        }
        let c = &mp * diag * mp.transpose();
        self.damping = (&c + c.transpose()) * 0.5;
        self.damped = zetas.iter().any(|&z| z > 0.0);
        Ok(self)
    }

    /// Replaces C by Rayleigh damping C = alpha M + beta K.
    pub fn with_rayleigh_damping(mut self, alpha: f64, beta: f64) -> Result<Self, ModelError> {
        super::non_negative("alpha", alpha)?;
        super::non_negative("beta", beta)?;
        self.damping = &self.mass * alpha + &self.stiffness * beta;
        self.damped = alpha > 0.0 || beta > 0.0;
        Ok(self)
    }

    /// Number of degrees of freedom.
    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// M, kg.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// K, N/m.
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// C, kg/s (zeros when undamped).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// Natural frequencies, mode shapes and modal damping.
    pub fn modes(&self) -> Result<Modes, ModelError> {
        let mut modes = self.undamped_modes()?;
        if !self.damped {
            return Ok(modes);
        }
        let p = &modes.mass_normalized;
        let cm = p.transpose() * &self.damping * p;
        let n = self.dofs();
        let max_diag = (0..n).fold(0.0f64, |m, i| m.max(cm[(i, i)].abs()));
        let max_off = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .fold(0.0f64, |m, (i, j)| m.max(cm[(i, j)].abs()));
        let proportional = max_off <= PROPORTIONAL_TOLERANCE * max_diag.max(f64::MIN_POSITIVE);
        let diagonal: Vec<Option<f64>> = (0..n)
            .map(|i| {
                let w = modes.natural_frequency_rad_s[i];
                (!modes.rigid_body[i]).then(|| cm[(i, i)] / (2.0 * w))
            })
            .collect();
        modes.modal_damping = cm;
        if proportional {
            modes.zeta = diagonal;
            modes.zeta_method = DampingModel::Proportional;
            return Ok(modes);
        }
        // General damping: oscillating poles in the upper half plane, by |lambda|.
        let mut poles: Vec<Complex64> = self.poles()?.into_iter().filter(|p| p.im > 0.0).collect();
        poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        let elastic: Vec<usize> = (0..n).filter(|&i| !modes.rigid_body[i]).collect();
        if poles.len() == elastic.len() {
            modes.zeta = vec![None; n];
            for (&i, p) in elastic.iter().zip(&poles) {
                modes.zeta[i] = Some(-p.re / p.norm());
            }
            modes.zeta_method = DampingModel::ComplexPoles;
        } else {
            modes.zeta = diagonal;
            modes.zeta_method = DampingModel::DiagonalApproximation;
        }
        Ok(modes)
    }

    /// The mass-normalized stiffness K~ = L^-1 K L^-T with M = L L^T (eq 5.101; for a diagonal
    /// M this is M^-1/2 K M^-1/2). Symmetric; its eigenvalues are the w_i^2.
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// // Textbook example 5.4: K~ = [[3, -1], [-1, 3]].
    /// let kt = Mdof::parse("9,0;0,1", "27,-3;-3,3", None).unwrap().mass_normalized_stiffness().unwrap();
    /// assert!((kt[(0, 0)] - 3.0).abs() < 1e-12 && (kt[(0, 1)] + 1.0).abs() < 1e-12);
    /// ```
    pub fn mass_normalized_stiffness(&self) -> Result<DMatrix<f64>, ModelError> {
        let l = self
            .mass
            .clone()
            .cholesky()
            .ok_or(ModelError::MassNotPositiveDefinite)?
            .unpack();
        // K~ = L^-1 K L^-T by two triangular solves (K symmetric).
        let y = l
            .solve_lower_triangular(&self.stiffness)
            .ok_or(ModelError::MassNotPositiveDefinite)?;
        let kt = l
            .solve_lower_triangular(&y.transpose())
            .ok_or(ModelError::MassNotPositiveDefinite)?;
        Ok((&kt + kt.transpose()) * 0.5)
    }

    fn undamped_modes(&self) -> Result<Modes, ModelError> {
        let n = self.dofs();
        let l = self
            .mass
            .clone()
            .cholesky()
            .ok_or(ModelError::MassNotPositiveDefinite)?
            .unpack();
        let kt = self.mass_normalized_stiffness()?;
        let eig = kt.symmetric_eigen();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let scale = eig.eigenvalues.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let lt = l.transpose();
        let mut mass_normalized = DMatrix::zeros(n, n);
        let mut eigenvalues = Vec::with_capacity(n);
        let mut rigid_body = Vec::with_capacity(n);
        for (col, &i) in order.iter().enumerate() {
            let mut lambda = eig.eigenvalues[i];
            let rigid = lambda.abs() <= RIGID_BODY_TOLERANCE * scale;
            if rigid {
                lambda = 0.0;
            } else if lambda < 0.0 {
                return Err(ModelError::StiffnessNotPositiveSemiDefinite { eigenvalue: lambda });
            }
            let v = eig.eigenvectors.column(i).into_owned();
            let u = lt
                .solve_upper_triangular(&v)
                .ok_or(ModelError::MassNotPositiveDefinite)?;
            let u = normalize(u.as_slice(), ShapeNormalization::Mass);
            mass_normalized.set_column(col, &DVector::from_vec(u));
            eigenvalues.push(lambda);
            rigid_body.push(rigid);
        }
        let omega: Vec<f64> = eigenvalues.iter().map(|l| l.sqrt()).collect();
        Ok(Modes {
            natural_frequency_hz: omega.iter().map(|w| w / (2.0 * PI)).collect(),
            natural_frequency_rad_s: omega,
            zeta: rigid_body.iter().map(|&r| (!r).then_some(0.0)).collect(),
            zeta_method: DampingModel::Undamped,
            modal_damping: DMatrix::zeros(n, n),
            mass_normalized,
            eigenvalues,
            rigid_body,
        })
    }

    /// True when a nonzero damping matrix was given.
    pub fn is_damped(&self) -> bool {
        self.damped
    }

    /// The state matrix A = [[0, I], [-M^-1 K, -M^-1 C]] for the state [x; v] (M^-1 applied by
    /// Cholesky solves).
    pub(crate) fn state_matrix(&self) -> Result<DMatrix<f64>, ModelError> {
        let n = self.dofs();
        let chol = self
            .mass
            .clone()
            .cholesky()
            .ok_or(ModelError::MassNotPositiveDefinite)?;
        let mk = chol.solve(&self.stiffness);
        let mc = chol.solve(&self.damping);
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        a.view_mut((n, 0), (n, n)).copy_from(&(-mk));
        a.view_mut((n, n), (n, n)).copy_from(&(-mc));
        Ok(a)
    }

    /// M^-1 e_dof (the input column of the state equation), by a Cholesky solve.
    pub(crate) fn mass_solve_unit(&self, dof: usize) -> Result<DVector<f64>, ModelError> {
        let n = self.dofs();
        self.check_dof(dof)?;
        let chol = self
            .mass
            .clone()
            .cholesky()
            .ok_or(ModelError::MassNotPositiveDefinite)?;
        let mut e = DVector::zeros(n);
        e[dof] = 1.0;
        Ok(chol.solve(&e))
    }

    /// The 2n complex poles (eigenvalues of the state matrix), for any viscous damping.
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// let sys = Mdof::parse("1", "4", Some("0.4")).unwrap();
    /// let p = sys.poles().unwrap();
    /// assert!(p.iter().all(|p| (p.re + 0.2).abs() < 1e-12));
    /// ```
    pub fn poles(&self) -> Result<Vec<Complex64>, ModelError> {
        let a = self.state_matrix()?;
        Ok(a.complex_eigenvalues().iter().copied().collect())
    }

    /// The FRF matrix H(j w) = (K - w^2 M + j w C)^-1 (receptance, m/N) for any viscous damping.
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// let sys = Mdof::parse("1", "4", Some("0.5")).unwrap();
    /// let h = sys.frf_matrix(2.0).unwrap();
    /// assert!((h[(0, 0)].im + 1.0).abs() < 1e-12);
    /// ```
    pub fn frf_matrix(&self, omega: f64) -> Result<DMatrix<Complex64>, ModelError> {
        self.dynamic_stiffness(omega)
            .try_inverse()
            .ok_or(ModelError::Singular { omega_rad_s: omega })
    }

    /// One FRF: response at `output` per force at `input` (0-based DOFs) in the given form.
    pub fn frf(
        &self,
        omega: f64,
        output: usize,
        input: usize,
        form: FrfForm,
    ) -> Result<Complex64, ModelError> {
        self.check_dof(output)?;
        self.check_dof(input)?;
        let n = self.dofs();
        let mut e = DVector::<Complex64>::zeros(n);
        e[input] = Complex64::new(1.0, 0.0);
        let x = self
            .dynamic_stiffness(omega)
            .lu()
            .solve(&e)
            .ok_or(ModelError::Singular { omega_rad_s: omega })?;
        Ok(form.from_receptance(x[output], omega))
    }

    fn dynamic_stiffness(&self, omega: f64) -> DMatrix<Complex64> {
        let n = self.dofs();
        DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(
                self.stiffness[(i, j)] - omega * omega * self.mass[(i, j)],
                omega * self.damping[(i, j)],
            )
        })
    }

    /// Displacement at `output` (m) per unit impulse (N s) at `input`, at time `t` >= 0.
    /// Proportional damping: sum over modes of P_out,r P_in,r h_r(t) (rigid-body modes grow
    /// linearly); general damping: the state transition e^(A t).
    ///
    /// ```
    /// use modalkit::model::Mdof;
    /// let sys = Mdof::parse("2", "50", Some("0.6")).unwrap();
    /// let s = modalkit::model::Sdof::new(2.0, 50.0, 0.6).unwrap();
    /// let h = sys.impulse_response(0, 0, 0.3).unwrap();
    /// assert!((h - s.impulse_response(0.3).displacement).abs() < 1e-12);
    /// ```
    pub fn impulse_response(&self, output: usize, input: usize, t: f64) -> Result<f64, ModelError> {
        self.check_dof(output)?;
        self.check_dof(input)?;
        if t < 0.0 {
            return Ok(0.0);
        }
        let modes = self.modes()?;
        if modes.zeta_method != DampingModel::ComplexPoles
            && modes.zeta_method != DampingModel::DiagonalApproximation
        {
            let p = &modes.mass_normalized;
            let mut sum = 0.0;
            for r in 0..modes.len() {
                let (q, _) = modal_free(&modes, r, 0.0, 1.0, t);
                sum += p[(output, r)] * p[(input, r)] * q;
            }
            return Ok(sum);
        }
        let a = self.state_matrix()?;
        let b = self.mass_solve_unit(input)?;
        let n = self.dofs();
        let mut s0 = DVector::zeros(2 * n);
        s0.rows_mut(n, n).copy_from(&b);
        Ok((statespace::transition(&a, t)? * s0)[output])
    }

    /// Free response x(t) from x(0), v(0), by modal superposition for proportional damping
    /// (eqs 5.159-5.172) and by the state transition e^(A t) otherwise. Returns displacements.
    pub fn free_response(&self, x0: &[f64], v0: &[f64], t: f64) -> Result<Vec<f64>, ModelError> {
        let modes = self.modes()?;
        let n = self.dofs();
        let (q0, qd0) = modes.modal_initial_conditions(self, x0, v0)?;
        if matches!(
            modes.zeta_method,
            DampingModel::Undamped | DampingModel::Proportional
        ) {
            let mut q = DVector::zeros(n);
            for r in 0..n {
                q[r] = modal_free(&modes, r, q0[r], qd0[r], t).0;
            }
            return Ok((&modes.mass_normalized * q).iter().copied().collect());
        }
        let a = self.state_matrix()?;
        let mut s0 = DVector::zeros(2 * n);
        for i in 0..n {
            s0[i] = x0[i];
            s0[n + i] = v0[i];
        }
        let s = statespace::transition(&a, t)? * s0;
        Ok(s.rows(0, n).iter().copied().collect())
    }

    pub(crate) fn check_dof(&self, dof: usize) -> Result<(), ModelError> {
        if dof < self.dofs() {
            Ok(())
        } else {
            Err(ModelError::DofOutOfRange {
                dof: dof + 1,
                count: self.dofs(),
            })
        }
    }
}

/// Free response (q, q') of modal oscillator `r` (unit modal mass, stiffness w_r^2, damping
/// c_r) from q0, q'0: an SDOF for elastic modes, a free (possibly damped) mass for rigid ones.
pub(crate) fn modal_free(modes: &Modes, r: usize, q0: f64, qd0: f64, t: f64) -> (f64, f64) {
    let c = modes.modal_c(r);
    if modes.rigid_body[r] {
        if c == 0.0 {
            return (q0 + qd0 * t, qd0);
        }
        let e = (-c * t).exp();
        return (q0 + qd0 * (1.0 - e) / c, qd0 * e);
    }
    let w = modes.natural_frequency_rad_s[r];
    match Sdof::new(1.0, w * w, c.max(0.0)) {
        Ok(s) => {
            let m = s.free_response(q0, qd0, t);
            (m.displacement, m.velocity)
        }
        Err(_) => (q0, qd0),
    }
}

fn check_len(name: &'static str, v: &[f64], n: usize) -> Result<(), ModelError> {
    if v.len() == n {
        Ok(())
    } else {
        Err(ModelError::BadSettings(format!(
            "{name} has {} entries but the model has {n} degrees of freedom",
            v.len()
        )))
    }
}

fn check_matrix(
    name: &'static str,
    m: &DMatrix<f64>,
    n: usize,
    symmetric: bool,
) -> Result<(), ModelError> {
    if m.nrows() != m.ncols() {
        return Err(ModelError::NotSquare {
            name,
            rows: m.nrows(),
            row: 1,
            cols: m.ncols(),
        });
    }
    if m.nrows() != n {
        return Err(ModelError::SizeMismatch {
            name,
            got: m.nrows(),
            expected: n,
        });
    }
    for i in 0..n {
        for j in 0..n {
            if !m[(i, j)].is_finite() {
                return Err(ModelError::NotFinite {
                    name,
                    row: i + 1,
                    col: j + 1,
                });
            }
        }
    }
    if symmetric {
        let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for i in 0..n {
            for j in (i + 1)..n {
                let (a, b) = (m[(i, j)], m[(j, i)]);
                if (a - b).abs() > SYMMETRY_TOLERANCE * scale {
                    return Err(ModelError::NotSymmetric {
                        name,
                        row: i + 1,
                        col: j + 1,
                        a,
                        b,
                    });
                }
            }
        }
    }
    Ok(())
}

fn rows_to_matrix(name: &'static str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>, ModelError> {
    let n = rows.len();
    if n == 0 {
        return Err(ModelError::Empty { name });
    }
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            return Err(ModelError::NotSquare {
                name,
                rows: n,
                row: i + 1,
                cols: r.len(),
            });
        }
    }
    Ok(DMatrix::from_fn(n, n, |i, j| rows[i][j]))
}

/// Parses `"a,b;c,d"` into rows (no shape checks beyond numbers).
pub fn parse_rows(name: &'static str, text: &str) -> Result<Vec<Vec<f64>>, ModelError> {
    if text.trim().is_empty() {
        return Err(ModelError::Empty { name });
    }
    text.split(';')
        .enumerate()
        .map(|(i, row)| {
            row.split(',')
                .enumerate()
                .map(|(j, cell)| {
                    let cell = cell.trim();
                    cell.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| ModelError::Parse {
                            name,
                            row: i + 1,
                            col: j + 1,
                            text: cell.to_string(),
                        })
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_normalized_shapes_diagonalize_m_and_k() {
        let sys = Mdof::parse("2,0.5,0;0.5,3,0;0,0,1", "5,-2,0;-2,4,-2;0,-2,2", None).unwrap();
        let modes = sys.modes().unwrap();
        let p = &modes.mass_normalized;
        let ptmp = p.transpose() * sys.mass() * p;
        let ptkp = p.transpose() * sys.stiffness() * p;
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((ptmp[(i, j)] - id).abs() < 1e-12);
                let lam = if i == j { modes.eigenvalues[i] } else { 0.0 };
                assert!((ptkp[(i, j)] - lam).abs() < 1e-11);
            }
        }
    }

    #[test]
    fn rejects_malformed_matrices() {
        assert!(matches!(
            Mdof::parse("1,0;0", "1,0;0,1", None),
            Err(ModelError::NotSquare { .. })
        ));
        assert!(matches!(
            Mdof::parse("1,0;0,1", "1", None),
            Err(ModelError::SizeMismatch { .. })
        ));
        assert!(matches!(
            Mdof::parse("1,0;0,-1", "1,0;0,1", None),
            Err(ModelError::MassNotPositiveDefinite)
        ));
        assert!(matches!(
            Mdof::parse("1,0;0,1", "-1,0;0,1", None).unwrap().modes(),
            Err(ModelError::StiffnessNotPositiveSemiDefinite { .. })
        ));
        assert!(matches!(
            Mdof::parse("", "1", None),
            Err(ModelError::Empty { .. })
        ));
        assert!(matches!(
            Mdof::parse("1", "nan", None),
            Err(ModelError::Parse { .. })
        ));
    }

    #[test]
    fn frf_matrix_matches_modal_sum_for_proportional_damping() {
        let sys = Mdof::parse("1,0;0,2", "3,-1;-1,1", None)
            .unwrap()
            .with_modal_damping(&[0.03, 0.05])
            .unwrap();
        let modes = sys.modes().unwrap();
        let w = 0.9;
        let h = sys.frf_matrix(w).unwrap();
        let p = &modes.mass_normalized;
        for (i, j) in [(0, 0), (0, 1), (1, 1)] {
            let mut sum = Complex64::new(0.0, 0.0);
            for r in 0..2 {
                let wr = modes.natural_frequency_rad_s[r];
                let zr = modes.zeta[r].unwrap();
                sum += p[(i, r)] * p[(j, r)] / Complex64::new(wr * wr - w * w, 2.0 * zr * wr * w);
            }
            assert!((h[(i, j)] - sum).norm() < 1e-12);
        }
    }

    #[test]
    fn general_damping_impulse_response_matches_modal_for_proportional() {
        // The e^(At) path must agree with the modal path on a proportional system.
        let sys = Mdof::parse("1,0;0,2", "3,-1;-1,1", Some("0.3,-0.1;-0.1,0.1")).unwrap();
        let a = sys.state_matrix().unwrap();
        let b = sys.mass_solve_unit(1).unwrap();
        let mut s0 = DVector::zeros(4);
        s0.rows_mut(2, 2).copy_from(&b);
        let t = 1.7;
        let via_exp = (statespace::transition(&a, t).unwrap() * s0)[0];
        let modal = sys.impulse_response(0, 1, t).unwrap();
        assert!((via_exp - modal).abs() < 1e-12, "{via_exp} {modal}");
    }
}
