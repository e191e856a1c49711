//! A uniform Euler-Bernoulli beam by finite elements: cubic Hermite elements with the consistent
//! mass matrix, two DOFs per node (transverse displacement w, then rotation theta), optionally
//! hung on soft springs at both ends as a free-free test article is in the lab.
//!
//! The FE model converges on the analytic free-free modes (beta_r L = 4.7300, 7.8532, 10.9956,
//! 14.1372, 17.2788, ...) from above, the error falling as h^4; with 14 elements the first five
//! bending frequencies are within 0.15 % of them. Its own eigen-solution is the truth for records synthesized from it.

use nalgebra::DMatrix;

use super::mdof::Mdof;
use super::{ModelError, non_negative, positive};

/// beta_r L of the first five free-free bending modes (roots of cos(bL) cosh(bL) = 1).
pub const FREE_FREE_BETA_L: [f64; 5] = [
    4.730_040_744_862_704,
    7.853_204_624_095_838,
    10.995_607_838_001_671,
    14.137_165_491_257_464,
    17.278_759_657_399_48,
];

/// The most elements a beam may have (the model's matrices are dense, 2(n+1) square).
pub const MAX_ELEMENTS: usize = 400;

/// A uniform beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Length, m.
    pub length_m: f64,
    /// Flexural rigidity E I, N m^2.
    pub flexural_rigidity: f64,
    /// Mass per unit length, kg/m.
    pub mass_per_length: f64,
    /// Number of equal elements (nodes: elements + 1, numbered 0.. from one end).
    pub elements: usize,
    /// Stiffness of the transverse spring at each end, N/m (0: truly free-free, with two rigid
    /// body modes at 0 Hz).
    pub suspension_n_per_m: f64,
}

impl Beam {
    /// The analytic natural frequency of free-free bending mode `r` (0-based, r < 5) of the
    /// unsuspended beam, Hz: (beta_r L)^2 / (2 pi L^2) sqrt(EI / m).
    pub fn free_free_frequency_hz(&self, r: usize) -> Option<f64> {
        let bl = *FREE_FREE_BETA_L.get(r)?;
        let l = self.length_m;
        Some(
            bl * bl / (2.0 * std::f64::consts::PI * l * l)
                * (self.flexural_rigidity / self.mass_per_length).sqrt(),
        )
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.elements + 1
    }

    /// The model DOF of node `i`'s transverse displacement.
    pub fn transverse_dof(i: usize) -> usize {
        2 * i
    }

    /// Assembles M and K (C = 0; add damping with [`Mdof::with_modal_damping`]).
    ///
    /// ```
    /// use modalkit::model::Beam;
    /// // A steel flat bar 1 m x 50 mm x 10 mm, bending about its weak axis.
    /// let beam = Beam { length_m: 1.0, flexural_rigidity: 875.0, mass_per_length: 3.925,
    ///     elements: 14, suspension_n_per_m: 0.0 };
    /// let modes = beam.model().unwrap().modes().unwrap();
    /// assert!(modes.rigid_body[0] && modes.rigid_body[1]);
    /// let f1 = modes.natural_frequency_hz[2];
    /// assert!((f1 / beam.free_free_frequency_hz(0).unwrap() - 1.0).abs() < 1e-4);
    /// ```
    pub fn model(&self) -> Result<Mdof, ModelError> {
        let l = positive("beam length", self.length_m)?;
        let ei = positive("flexural rigidity", self.flexural_rigidity)?;
        let m = positive("mass per length", self.mass_per_length)?;
        let ks = non_negative("suspension stiffness", self.suspension_n_per_m)?;
        if self.elements == 0 || self.elements > MAX_ELEMENTS {
            return Err(ModelError::BadSettings(format!(
                "a beam needs 1..={MAX_ELEMENTS} elements, got {}",
                self.elements
            )));
        }
        let le = l / self.elements as f64;
        let k = ei / le.powi(3);
        let ke = [
            [12.0, 6.0 * le, -12.0, 6.0 * le],
            [6.0 * le, 4.0 * le * le, -6.0 * le, 2.0 * le * le],
            [-12.0, -6.0 * le, 12.0, -6.0 * le],
            [6.0 * le, 2.0 * le * le, -6.0 * le, 4.0 * le * le],
        ];
        let c = m * le / 420.0;
        let me = [
            [156.0, 22.0 * le, 54.0, -13.0 * le],
            [22.0 * le, 4.0 * le * le, 13.0 * le, -3.0 * le * le],
            [54.0, 13.0 * le, 156.0, -22.0 * le],
            [-13.0 * le, -3.0 * le * le, -22.0 * le, 4.0 * le * le],
        ];
        let n = 2 * self.nodes();
        let mut kg = DMatrix::zeros(n, n);
        let mut mg = DMatrix::zeros(n, n);
        for e in 0..self.elements {
            let at = 2 * e;
            for a in 0..4 {
                for b in 0..4 {
                    kg[(at + a, at + b)] += k * ke[a][b];
                    mg[(at + a, at + b)] += c * me[a][b];
                }
            }
        }
        kg[(0, 0)] += ks;
        kg[(n - 2, n - 2)] += ks;
        Mdof::new(mg, kg, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bar(elements: usize) -> Beam {
        Beam {
            length_m: 1.2,
            flexural_rigidity: 875.0,
            mass_per_length: 3.925,
            elements,
            suspension_n_per_m: 0.0,
        }
    }

    #[test]
    fn free_free_modes_converge_on_the_analytic_ones() {
        let errors = |elements: usize| -> Vec<f64> {
            let beam = bar(elements);
            let modes = beam.model().unwrap().modes().unwrap();
            assert!(modes.rigid_body[0] && modes.rigid_body[1]);
            assert!(!modes.rigid_body[2]);
            (0..5)
                .map(|r| {
                    modes.natural_frequency_hz[r + 2] / beam.free_free_frequency_hz(r).unwrap()
                        - 1.0
                })
                .collect()
        };
        let (e14, e28) = (errors(14), errors(28));
        for r in 0..5 {
            // From above (the FE model is stiffer), within 0.15 % at 14 elements...
            assert!(e14[r] > 0.0 && e14[r] < 1.5e-3, "mode {r}: {e14:?}");
            // ...and the error falls as h^4: halving the elements divides it by about 16.
            let ratio = e14[r] / e28[r];
            assert!((12.0..20.0).contains(&ratio), "mode {r}: ratio {ratio}");
        }
    }

    #[test]
    fn the_first_bending_shape_has_its_nodes_at_0_224_and_0_776_of_the_length() {
        let beam = bar(100);
        let modes = beam.model().unwrap().modes().unwrap();
        let p = modes.shape(2, crate::model::ShapeNormalization::MaxAbs);
        let w: Vec<f64> = (0..beam.nodes())
            .map(|i| p[Beam::transverse_dof(i)])
            .collect();
        let crossings: Vec<f64> = w
            .windows(2)
            .enumerate()
            .filter(|(_, a)| a[0] * a[1] < 0.0)
            .map(|(i, a)| (i as f64 + a[0] / (a[0] - a[1])) / 100.0)
            .collect();
        assert_eq!(crossings.len(), 2, "{crossings:?}");
        assert!((crossings[0] - 0.2242).abs() < 2e-3, "{crossings:?}");
        assert!((crossings[1] - 0.7758).abs() < 2e-3, "{crossings:?}");
    }

    #[test]
    fn suspension_lifts_the_rigid_modes_and_stiffens_bending_as_perturbation_theory_says() {
        let mut beam = bar(14);
        beam.suspension_n_per_m = 2000.0;
        let modes = beam.model().unwrap().modes().unwrap();
        // Bounce: sqrt(2 k / m_total) / 2 pi.
        let bounce = (2.0f64 * 2000.0 / (3.925 * 1.2)).sqrt() / (2.0 * std::f64::consts::PI);
        // The beam's flexibility lowers it a little below the rigid-body value.
        let f0 = modes.natural_frequency_hz[0];
        assert!(f0 < bounce && f0 > 0.95 * bounce, "{f0} against {bounce}");
        // First-order perturbation: the end springs add 2 k phi_end^2 to w^2, and a free end of
        // the mass-normalized first bending mode has phi_end^2 = 4 / (m L).
        let w0 = 2.0 * std::f64::consts::PI * beam.free_free_frequency_hz(0).unwrap();
        let predicted =
            (w0 * w0 + 8.0 * 2000.0 / (3.925 * 1.2)).sqrt() / (2.0 * std::f64::consts::PI);
        let f1 = modes.natural_frequency_hz[2];
        assert!(
            (f1 / predicted - 1.0).abs() < 5e-3,
            "{f1} against {predicted}"
        );
    }

    #[test]
    fn bad_settings_are_refused() {
        let mut b = bar(0);
        assert!(b.model().is_err());
        b.elements = MAX_ELEMENTS + 1;
        assert!(b.model().is_err());
        let mut b = bar(4);
        b.length_m = -1.0;
        assert!(b.model().is_err());
    }
}
