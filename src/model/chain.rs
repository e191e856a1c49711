//! Builders for common lumped models: spring-mass chains and shear buildings, and the
//! stiffness formulas they use.

use nalgebra::DMatrix;

use super::mdof::Mdof;
use super::{ModelError, non_negative, positive};

/// How a chain of masses is held, decided by the number of springs given for n masses:
/// n - 1 springs: free-free; n: fixed (to ground) at the first mass, free at the last;
/// n + 1: fixed at both ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// Both ends free.
    FreeFree,
    /// First end fixed, last end free.
    FixedFree,
    /// Both ends fixed.
    FixedFixed,
}

/// Assembles the chain matrix for element values (springs or dampers) by the rule of [`Ends`].
fn chain_matrix(
    n: usize,
    elements: &[f64],
    name: &'static str,
) -> Result<DMatrix<f64>, ModelError> {
    let ends = match elements.len() {
        l if l + 1 == n => Ends::FreeFree,
        l if l == n => Ends::FixedFree,
        l if l == n + 1 => Ends::FixedFixed,
        l => {
            return Err(ModelError::BadSettings(format!(
                "{n} masses need {} ({name}s for a free-free chain), {n} (fixed-free) or {} \
                 (fixed-fixed) {name}s, got {l}",
                n.saturating_sub(1),
                n + 1
            )));
        }
    };
    for &k in elements {
        non_negative(name, k)?;
    }
    let mut m = DMatrix::zeros(n, n);
    // Element e joins node a to node b; ground is None.
    let offset = if ends == Ends::FreeFree { 1 } else { 0 };
    for (e, &k) in elements.iter().enumerate() {
        let b = e + offset; // right node index
        let a = b.checked_sub(1); // left node (None = ground)
        let b = (b < n).then_some(b); // None = ground at the right end
        if let Some(a) = a {
            m[(a, a)] += k;
        }
        if let Some(b) = b {
            m[(b, b)] += k;
        }
        if let (Some(a), Some(b)) = (a, b) {
            m[(a, b)] -= k;
            m[(b, a)] -= k;
        }
    }
    Ok(m)
}

/// A spring-mass(-damper) chain: masses in a line, `springs` between neighbours, grounded per the
/// rule of [`Ends`] (so `springs.len()` is n - 1, n or n + 1). `dampers`, when given, follow the
/// same rule and must have the same length as `springs`.
///
/// ```
/// use modalkit::model::spring_mass_chain;
/// // Textbook example 5.9: m = [10, 1], k = [30, 5, 1] (fixed-fixed).
/// let sys = spring_mass_chain(&[10.0, 1.0], &[30.0, 5.0, 1.0], None).unwrap();
/// assert_eq!(sys.stiffness()[(0, 0)], 35.0);
/// assert_eq!(sys.stiffness()[(1, 1)], 6.0);
/// assert_eq!(sys.stiffness()[(0, 1)], -5.0);
/// ```
pub fn spring_mass_chain(
    masses: &[f64],
    springs: &[f64],
    dampers: Option<&[f64]>,
) -> Result<Mdof, ModelError> {
    let n = masses.len();
    if n == 0 {
        return Err(ModelError::Empty { name: "mass" });
    }
    for &m in masses {
        positive("mass", m)?;
    }
    let k = chain_matrix(n, springs, "spring")?;
    let c = match dampers {
        Some(d) if d.len() != springs.len() => {
            return Err(ModelError::BadSettings(format!(
                "{} dampers given for {} springs: give one per spring (0 where there is none)",
                d.len(),
                springs.len()
            )));
        }
        Some(d) => Some(chain_matrix(n, d, "damper")?),
        None => None,
    };
    Mdof::new(
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(masses)),
        k,
        c,
    )
}

/// A shear building: storey masses from the ground up, storey stiffnesses (storey i joins floor
/// i - 1, or the ground, to floor i) and optional storey dampers. A fixed-free chain.
///
/// ```
/// use modalkit::model::{shear_building, fixed_fixed_column_stiffness};
/// // Textbook §8.3: M = diag(2m, m), k1 = 2k, k2 = k gives K = k [[3, -1], [-1, 1]].
/// let k = 24.0 * fixed_fixed_column_stiffness(1.0, 1.0, 1.0).unwrap() / 12.0;
/// let sys = shear_building(&[2.0, 1.0], &[2.0 * k, k], None).unwrap();
/// assert_eq!(sys.stiffness()[(0, 0)], 3.0 * k);
/// ```
pub fn shear_building(
    storey_masses: &[f64],
    storey_stiffness: &[f64],
    storey_damping: Option<&[f64]>,
) -> Result<Mdof, ModelError> {
    if storey_stiffness.len() != storey_masses.len() {
        return Err(ModelError::BadSettings(format!(
            "a shear building needs one storey stiffness per floor: {} floors, {} stiffnesses",
            storey_masses.len(),
            storey_stiffness.len()
        )));
    }
    spring_mass_chain(storey_masses, storey_stiffness, storey_damping)
}

/// Lateral stiffness of a column fixed at both ends, 12 E I / h^3 (eq 8.7), N/m.
///
/// ```
/// let k = modalkit::model::fixed_fixed_column_stiffness(200e9, 1e-5, 3.0).unwrap();
/// assert!((k - 12.0 * 200e9 * 1e-5 / 27.0).abs() < 1e-6);
/// ```
pub fn fixed_fixed_column_stiffness(
    youngs_modulus_pa: f64,
    second_moment_m4: f64,
    height_m: f64,
) -> Result<f64, ModelError> {
    let e = positive("Young's modulus", youngs_modulus_pa)?;
    let i = positive("second moment of area", second_moment_m4)?;
    let h = positive("column height", height_m)?;
    Ok(12.0 * e * i / (h * h * h))
}

/// Storey stiffness of `columns` equal fixed-fixed columns: columns x 12 E I / h^3 (eq 8.8-8.10).
pub fn storey_stiffness(
    columns: usize,
    youngs_modulus_pa: f64,
    second_moment_m4: f64,
    height_m: f64,
) -> Result<f64, ModelError> {
    Ok(columns as f64
        * fixed_fixed_column_stiffness(youngs_modulus_pa, second_moment_m4, height_m)?)
}

/// Tip stiffness of a cantilever, 3 E I / l^3 (eq 1.11), N/m.
pub fn cantilever_tip_stiffness(
    youngs_modulus_pa: f64,
    second_moment_m4: f64,
    length_m: f64,
) -> Result<f64, ModelError> {
    let e = positive("Young's modulus", youngs_modulus_pa)?;
    let i = positive("second moment of area", second_moment_m4)?;
    let l = positive("length", length_m)?;
    Ok(3.0 * e * i / (l * l * l))
}

/// Axial stiffness of a rod, E A / l (eq 1.9), N/m.
pub fn axial_stiffness(
    youngs_modulus_pa: f64,
    area_m2: f64,
    length_m: f64,
) -> Result<f64, ModelError> {
    Ok(
        positive("Young's modulus", youngs_modulus_pa)? * positive("area", area_m2)?
            / positive("length", length_m)?,
    )
}

/// Springs in series: 1 / sum(1 / k_i) (eq 1.16).
pub fn series(springs: &[f64]) -> f64 {
    1.0 / springs.iter().map(|k| 1.0 / k).sum::<f64>()
}

/// Springs in parallel: sum(k_i) (eq 1.20).
pub fn parallel(springs: &[f64]) -> f64 {
    springs.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_ends_follow_the_number_of_springs() {
        let ff = spring_mass_chain(&[1.0, 1.0, 1.0], &[1.0, 1.0], None).unwrap();
        assert_eq!(ff.stiffness()[(0, 0)], 1.0);
        assert_eq!(ff.stiffness()[(1, 1)], 2.0);
        let modes = ff.modes().unwrap();
        assert!(modes.rigid_body[0] && modes.natural_frequency_rad_s[0] == 0.0);
        let fx = spring_mass_chain(&[1.0, 1.0], &[2.0, 1.0], None).unwrap();
        assert_eq!(fx.stiffness()[(0, 0)], 3.0);
        assert_eq!(fx.stiffness()[(1, 1)], 1.0);
        assert!(spring_mass_chain(&[1.0, 1.0], &[1.0; 4], None).is_err());
        assert!(spring_mass_chain(&[1.0, 1.0], &[1.0; 2], Some(&[1.0])).is_err());
        // Textbook example 1.2 network check: ((k1+k2+k5)(k3+k4)+k3k4)/(k3+k4) form.
        assert!((parallel(&[1.0, 2.0, 5.0, series(&[3.0, 4.0])]) - 9.714286).abs() < 1e-6);
    }
}
