//! Roots of a real monic polynomial by the Ehrlich-Aberth iteration, started from a guess.
//!
//! LSCF with one reference finds the poles of each order as the roots of the denominator
//! polynomial. The eigenvalues of its companion matrix cost O(n^3) per order; the roots of
//! order n lie close to those of the order before, and from there the Aberth iteration
//!
//!   z_i <- z_i - N_i / (1 - N_i sum_{j != i} 1 / (z_i - z_j)),  N_i = p(z_i) / p'(z_i)
//!
//! converges (cubically, all roots at once) in a few O(n^2) sweeps. A root is final when
//! |p(z_i)| is at the rounding level of its Horner evaluation, 4 eps sum |c_k| |z_i|^k
//! (z_i is then an exact root of a polynomial whose coefficients differ in the last bits), or
//! when the step is below 4 eps |z_i|. The first two power sums of the roots are checked
//! against the coefficients (Newton's identities), so two approximations on one root are
//! caught; the caller then falls back to the companion matrix.

use num_complex::Complex64;

/// Sweeps before giving up (a warm start needs a handful, a cold start a few tens).
const MAX_SWEEPS: usize = 200;

/// Roots of `z^n + c[n-1] z^(n-1) + .. + c[0]` (n = `c.len()`), starting from `start` (any
/// number of guesses, e.g. the roots of a lower order; the remaining ones are spread on a
/// circle). `None` when the iteration does not settle or the roots fail the power-sum check.
///
/// ```
/// use modalkit::modal::roots::monic_roots;
/// // (z - 2)(z^2 + 1) = z^3 - 2 z^2 + z - 2
/// let mut r = monic_roots(&[-2.0, 1.0, -2.0], &[]).unwrap();
/// r.sort_by(|a, b| a.im.total_cmp(&b.im));
/// assert!((r[0] - num_complex::Complex64::new(0.0, -1.0)).norm() < 1e-14);
/// assert!((r[1] - num_complex::Complex64::new(2.0, 0.0)).norm() < 1e-14);
/// ```
pub fn monic_roots(c: &[f64], start: &[Complex64]) -> Option<Vec<Complex64>> {
    let n = c.len();
    if n == 0 {
        return Some(Vec::new());
    }
    if let Some(z) = aberth(c, start) {
        return Some(z);
    }
    // A warm start that did not settle: once more from the circle.
    if start.is_empty() {
        None
    } else {
        aberth(c, &[])
    }
}

fn aberth(c: &[f64], start: &[Complex64]) -> Option<Vec<Complex64>> {
    let n = c.len();
    let eps = f64::EPSILON;
    // The geometric mean of the roots' moduli.
    let rho = match c[0].abs().powf(1.0 / n as f64) {
        r if r.is_finite() && r > 0.0 => r,
        _ => 1.0,
    };
    let mut zr = Vec::with_capacity(n);
    let mut zi = Vec::with_capacity(n);
    for z in start.iter().take(n) {
        zr.push(z.re);
        zi.push(z.im);
    }
    let extra = n - zr.len();
    for j in 0..extra {
        // Off the real axis and not in conjugate pairs: a symmetric start can trap an
        // approximation on the real axis.
        let a = 0.4 + 2.0 * std::f64::consts::PI * j as f64 / extra as f64;
        zr.push(rho * a.cos());
        zi.push(rho * a.sin());
    }
    let abs_c: Vec<f64> = c.iter().map(|x| x.abs()).collect();
    let mut active: Vec<usize> = (0..n).collect();
    let (mut pr, mut pi, mut dr, mut di, mut bound, mut xr, mut xi, mut xa) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for _ in 0..MAX_SWEEPS {
        if active.is_empty() {
            break;
        }
        let na = active.len();
        // Horner at every active root at once (the inner loop runs over roots).
        for (q, &i) in active.iter().enumerate() {
            xr[q] = zr[i];
            xi[q] = zi[i];
            xa[q] = (zr[i] * zr[i] + zi[i] * zi[i]).sqrt();
            pr[q] = 1.0;
            pi[q] = 0.0;
            dr[q] = 0.0;
            di[q] = 0.0;
            bound[q] = 1.0;
        }
        for k in (0..n).rev() {
            let (ck, ak) = (c[k], abs_c[k]);
            for q in 0..na {
                let (x, y) = (xr[q], xi[q]);
                let (p_r, p_i) = (pr[q], pi[q]);
                let ndr = dr[q] * x - di[q] * y + p_r;
                let ndi = dr[q] * y + di[q] * x + p_i;
                dr[q] = ndr;
                di[q] = ndi;
                pr[q] = p_r * x - p_i * y + ck;
                pi[q] = p_r * y + p_i * x;
                bound[q] = bound[q] * xa[q] + ak;
            }
        }
        let mut still = Vec::with_capacity(na);
        let tol2 = 16.0 * eps * eps;
        for (q, &i) in active.iter().enumerate() {
            let p = Complex64::new(pr[q], pi[q]);
            if p.norm_sqr() <= tol2 * bound[q] * bound[q] {
                continue;
            }
            let dp = Complex64::new(dr[q], di[q]);
            let newton = p / dp;
            let (x, y) = (zr[i], zi[i]);
            // sum over j != i of 1 / (z_i - z_j), in two runs of four lanes each (a strict
            // floating-point sum would not vectorize).
            let pair_sum = |re: &[f64], im: &[f64]| {
                let (mut sr, mut si) = ([0.0; 4], [0.0; 4]);
                let (rc, ic) = (re.chunks_exact(4), im.chunks_exact(4));
                let (r_rest, i_rest) = (rc.remainder(), ic.remainder());
                for (a, b) in rc.zip(ic) {
                    for t in 0..4 {
                        let (ur, ui) = (x - a[t], y - b[t]);
                        let inv = 1.0 / (ur * ur + ui * ui);
                        sr[t] += ur * inv;
                        si[t] -= ui * inv;
                    }
                }
                let (mut tr, mut ti) = (sr.iter().sum::<f64>(), si.iter().sum::<f64>());
                for (&a, &b) in r_rest.iter().zip(i_rest) {
                    let (ur, ui) = (x - a, y - b);
                    let inv = 1.0 / (ur * ur + ui * ui);
                    tr += ur * inv;
                    ti -= ui * inv;
                }
                (tr, ti)
            };
            let (ar, ai) = pair_sum(&zr[..i], &zi[..i]);
            let (br, bi) = pair_sum(&zr[i + 1..], &zi[i + 1..]);
            let w = newton / (Complex64::new(1.0, 0.0) - newton * Complex64::new(ar + br, ai + bi));
            if !w.re.is_finite() || !w.im.is_finite() {
                return None;
            }
            zr[i] -= w.re;
            zi[i] -= w.im;
            if w.norm_sqr() > tol2 * (zr[i] * zr[i] + zi[i] * zi[i]) {
                still.push(i);
            }
        }
        active = still;
    }
    if !active.is_empty() {
        return None;
    }
    let roots: Vec<Complex64> = zr
        .iter()
        .zip(&zi)
        .map(|(&re, &im)| Complex64::new(re, im))
        .collect();
    // Newton's identities: sum z = -c[n-1], sum z^2 = c[n-1]^2 - 2 c[n-2].
    let s1: Complex64 = roots.iter().sum();
    let s2: Complex64 = roots.iter().map(|z| z * z).sum();
    let m1: f64 = roots.iter().map(|z| z.norm()).sum();
    let m2: f64 = roots.iter().map(|z| z.norm_sqr()).sum();
    let e1 = -c[n - 1];
    let want2 = e1 * e1 - 2.0 * if n >= 2 { c[n - 2] } else { 0.0 };
    let tol = 1e-8;
    if (s1 - e1).norm() > tol * m1.max(f64::MIN_POSITIVE)
        || (s2 - want2).norm() > tol * m2.max(f64::MIN_POSITIVE)
    {
        return None;
    }
    Some(roots)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coefficients (low to high, monic dropped) of prod (z - r).
    fn poly(roots: &[Complex64]) -> Vec<f64> {
        let mut p = vec![Complex64::new(1.0, 0.0)];
        for r in roots {
            let mut q = vec![Complex64::new(0.0, 0.0); p.len() + 1];
            for (i, a) in p.iter().enumerate() {
                q[i + 1] += a;
                q[i] -= a * r;
            }
            p = q;
        }
        p.pop();
        p.iter().map(|z| z.re).collect()
    }

    #[test]
    fn lightly_damped_z_domain_poles_from_cold_and_warm_starts() {
        // 20 conjugate pairs near the unit circle (z = exp(lambda dt)) and two real roots,
        // the shape of an LSCF denominator. The coefficients' rounding alone moves these roots
        // by up to 2e-8 (numpy's companion-matrix roots of the same coefficients are as far).
        let mut truth = Vec::new();
        for r in 0..20 {
            let theta = 0.1 + 0.15 * r as f64;
            let radius = 1.0 - 0.01 * (1 + r % 7) as f64;
            let z = Complex64::from_polar(radius, theta);
            truth.push(z);
            truth.push(z.conj());
        }
        truth.push(Complex64::new(0.3, 0.0));
        truth.push(Complex64::new(-0.6, 0.0));
        let c = poly(&truth);
        // The eigenvalues of the companion matrix of the same coefficients.
        let n = c.len();
        let companion = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i == n - 1 {
                -c[j]
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let eig: Vec<Complex64> = companion.complex_eigenvalues().iter().copied().collect();
        let nearest = |set: &[Complex64], t: &Complex64| {
            set.iter()
                .map(|g| (g - t).norm())
                .fold(f64::INFINITY, f64::min)
        };
        let check = |got: &[Complex64]| {
            assert_eq!(got.len(), truth.len());
            for t in &truth {
                let d = nearest(got, t);
                assert!(d < 1e-7, "root {t} missed by {d}");
            }
            for e in &eig {
                let d = nearest(got, e);
                assert!(d < 1e-9, "eigenvalue {e} missed by {d}");
            }
        };
        let cold = monic_roots(&c, &[]).expect("cold start");
        check(&cold);
        // Warm: a perturbed copy of all but the last two roots.
        let start: Vec<Complex64> = truth[..truth.len() - 2]
            .iter()
            .map(|z| z * Complex64::from_polar(1.0 + 1e-4, 1e-4))
            .collect();
        let warm = monic_roots(&c, &start).expect("warm start");
        check(&warm);
    }

    #[test]
    fn a_double_guess_still_finds_every_root() {
        // Two guesses on one root: the repulsion of the Aberth term separates them.
        let truth = [
            Complex64::new(0.5, 0.5),
            Complex64::new(0.5, -0.5),
            Complex64::new(-0.9, 0.0),
        ];
        let c = poly(&truth);
        let got = monic_roots(&c, &[truth[0], truth[0] * 1.000001]).expect("roots");
        for t in &truth {
            assert!(got.iter().any(|g| (g - t).norm() < 1e-12));
        }
    }
}
