//! A roving-hammer campaign: one [`hammer`] record per excitation point, the response sensors
//! fixed, each record with its own seed (independent noise and hit timing).

use serde::Serialize;

use super::{HammerTest, Synthesized, hammer};
use crate::model::{Mdof, ModelError};

/// The points hit and the fixed response DOFs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RovingHammerTest {
    /// 0-based DOFs the hammer visits, one record each.
    pub points: Vec<usize>,
    /// `base.excitation_dof` is replaced by each point, `base.seed` by `base.seed + index`.
    pub base: HammerTest,
}

/// One synthesized record per point, in the order of `test.points`.
///
/// ```
/// use modalkit::model::{spring_mass_chain, synth::{roving_hammer, HammerTest, RovingHammerTest}};
/// let sys = spring_mass_chain(&[1.0, 1.0], &[1e4, 1e4], None).unwrap()
///     .with_modal_damping(&[0.02]).unwrap();
/// let test = RovingHammerTest {
///     points: vec![0, 1],
///     base: HammerTest { hits: 2, response_dofs: vec![1], ..HammerTest::default() },
/// };
/// let recs = roving_hammer(&sys, &test).unwrap();
/// assert_eq!(recs.len(), 2);
/// assert_eq!(recs[1].truth.excitation_dof, Some(2));
/// ```
pub fn roving_hammer(
    system: &Mdof,
    test: &RovingHammerTest,
) -> Result<Vec<Synthesized>, ModelError> {
    test.points
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut t = test.base.clone();
            t.excitation_dof = p;
            t.seed = test.base.seed.wrapping_add(i as u64);
            hammer(system, &t)
        })
        .collect()
}
