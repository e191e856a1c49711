//! Exact discretization of linear systems x' = A x + B u for a force that is piecewise linear
//! between samples (first-order hold), by the matrix exponential of an augmented matrix
//! (Van Loan's construction). For such a force the sampled response is exact, not an
//! approximation of the ODE: the only error is rounding.

use nalgebra::{DMatrix, DVector};

use super::ModelError;

/// x[k+1] = phi x[k] + gamma1 u[k] + gamma2 (u[k+1] - u[k]).
#[derive(Debug, Clone)]
pub(crate) struct Foh {
    pub phi: DMatrix<f64>,
    pub gamma1: DVector<f64>,
    pub gamma2: DVector<f64>,
}

impl Foh {
    /// Discretizes (A, b) for step `dt`.
    pub fn new(a: &DMatrix<f64>, b: &DVector<f64>, dt: f64) -> Result<Foh, ModelError> {
        let n = a.nrows();
        // d/ds [x; u; du] = [A dt x + b dt u; du; 0] over one step s in 0..1 with
        // u(s) = u_k + s du: the exponential maps [x_k; u_k; du] to [x_k+1; u_k+1; du].
        let mut aug = DMatrix::<f64>::zeros(n + 2, n + 2);
        aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
        aug.view_mut((0, n), (n, 1)).copy_from(&(b * dt));
        aug[(n, n + 1)] = 1.0;
        let e = checked_exp(&aug)?;
        Ok(Foh {
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma1: e.view((0, n), (n, 1)).column(0).into_owned(),
            gamma2: e.view((0, n + 1), (n, 1)).column(0).into_owned(),
        })
    }
}

/// The transition matrix e^(A t) for free response.
pub(crate) fn transition(a: &DMatrix<f64>, t: f64) -> Result<DMatrix<f64>, ModelError> {
    checked_exp(&(a * t))
}

/// e^X, refusing matrices with non-finite entries (extreme parameters overflow) and results
/// that overflow, so no NaN reaches a recording.
fn checked_exp(x: &DMatrix<f64>) -> Result<DMatrix<f64>, ModelError> {
    let bad = || {
        ModelError::BadSettings(
            "the model's matrices overflow over one time step (parameters too extreme for \
             double precision)"
                .into(),
        )
    };
    if x.iter().any(|v| !v.is_finite()) {
        return Err(bad());
    }
    let e = x.exp();
    if e.iter().any(|v| !v.is_finite()) {
        return Err(bad());
    }
    Ok(e)
}

/// A 2-state modal oscillator q'' + c q' + w^2 q = u, discretized with a first-order hold.
/// Unrolled for speed (this is the inner loop of hammer-test synthesis).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ModalFoh {
    phi: [[f64; 2]; 2],
    g1: [f64; 2],
    g2: [f64; 2],
}

impl ModalFoh {
    pub fn new(omega: f64, c: f64, dt: f64) -> Result<ModalFoh, ModelError> {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega * omega, -c]);
        let b = DVector::from_column_slice(&[0.0, 1.0]);
        let d = Foh::new(&a, &b, dt)?;
        Ok(ModalFoh {
            phi: [
                [d.phi[(0, 0)], d.phi[(0, 1)]],
                [d.phi[(1, 0)], d.phi[(1, 1)]],
            ],
            g1: [d.gamma1[0], d.gamma1[1]],
            g2: [d.gamma2[0], d.gamma2[1]],
        })
    }

    /// One step from state `s` with input u_k and u_k+1.
    #[inline]
    pub fn step(&self, s: [f64; 2], u0: f64, u1: f64) -> [f64; 2] {
        let du = u1 - u0;
        [
            self.phi[0][0] * s[0] + self.phi[0][1] * s[1] + self.g1[0] * u0 + self.g2[0] * du,
            self.phi[1][0] * s[0] + self.phi[1][1] * s[1] + self.g1[1] * u0 + self.g2[1] * du,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foh_is_exact_for_a_ramp_into_a_first_order_system() {
        // x' = -x + u, u = t: x(t) = t - 1 + e^-t from rest.
        let a = DMatrix::from_element(1, 1, -1.0);
        let b = DVector::from_element(1, 1.0);
        let dt = 0.3;
        let d = Foh::new(&a, &b, dt).unwrap();
        let mut x = 0.0;
        for k in 0..10 {
            let (u0, u1) = (k as f64 * dt, (k + 1) as f64 * dt);
            x = d.phi[(0, 0)] * x + d.gamma1[0] * u0 + d.gamma2[0] * (u1 - u0);
        }
        let t: f64 = 3.0;
        assert!((x - (t - 1.0 + (-t).exp())).abs() < 1e-13);
    }
}
