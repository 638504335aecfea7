//! Second-order consistent particle gradients by weighted least squares on the Taylor
//! expansion (generalized finite differences: T. Liszka, J. Orkisz, *The finite difference
//! method at arbitrary irregular grids and its application in applied mechanics*, Comput.
//! Struct. 11 (1980) 83–95; the SPH counterpart of second-order consistency is G. M. Zhang,
//! R. C. Batra, *Modified smoothed particle hydrodynamics method and its application to
//! transient problems*, Comput. Mech. 34 (2004) 137–146).
//!
//! For particle `a` and neighbours `b` with `d_b = (X_b − X_a)/h`, weights `w_b = V_b W_ab`
//! and the basis `p_b = [d_x, d_y, ½d_x², d_x d_y, ½d_y²]`:
//!
//! ```text
//! A_a = Σ_b w_b p_b p_bᵀ   (5 × 5),   ∇φ_a = (1/h) [A_a⁻¹ Σ_b w_b p_b (φ_b − φ_a)]_{0,1}
//! ```
//!
//! so the gradient is exact for every **quadratic** φ, at surfaces and corners too. The
//! Bonet–Lok correction ([`super::kernel_correction`]) is exact only for linear φ: in a thin
//! plate the bilinear part `x y` of a bending field is then under-estimated on the one-sided
//! neighbourhoods of the surface rows, at 5 particles across by 30 % (h = 1.3 Δx) to 35 %
//! (h = 1.5 Δx), which makes the lattice's bending energy 29–30 % too low (the
//! `tlsph_bending` example, `fluid-sph/docs/tlsph.md`). Both corrections give the
//! gradient in the form `Σ_b V_b (φ_b − φ_a) G_ab`, so the deformation gradient, the
//! variational force and the conservation properties are the same.

use super::error::TlsphError;

/// Smallest accepted Cholesky pivot relative to the largest diagonal entry of `A_a`.
const MIN_PIVOT: f64 = 1e-10;

/// Gradient weights `V_b G_ab` [1/m] of particle `a` (at `x0[a]`) for its neighbours
/// `neighbours` (with `w[k] = V_b W_ab`), written into `out` (one per neighbour).
pub fn gradient_weights(
    a: usize,
    x0: &[[f64; 2]],
    neighbours: &[u32],
    w: &[f64],
    h: f64,
    out: &mut [[f64; 2]],
) -> Result<(), TlsphError> {
    let s = 1.0 / h;
    let xa = x0[a];
    let basis = |b: usize| {
        let d = [(x0[b][0] - xa[0]) * s, (x0[b][1] - xa[1]) * s];
        [
            d[0],
            d[1],
            0.5 * d[0] * d[0],
            d[0] * d[1],
            0.5 * d[1] * d[1],
        ]
    };
    let mut m = [[0.0; 5]; 5];
    for (&b, &wb) in neighbours.iter().zip(w) {
        let p = basis(b as usize);
        for i in 0..5 {
            for j in 0..5 {
                m[i][j] += wb * p[i] * p[j];
            }
        }
    }
    let l = cholesky5(&m).ok_or(TlsphError::DegenerateNeighbourhood {
        index: a,
        x: xa[0],
        y: xa[1],
        det: determinant_estimate(&m),
    })?;
    for ((&b, &wb), o) in neighbours.iter().zip(w).zip(out.iter_mut()) {
        let c = solve5(&l, basis(b as usize));
        *o = [s * wb * c[0], s * wb * c[1]];
    }
    Ok(())
}

/// Lower Cholesky factor of a symmetric positive-definite 5 × 5 matrix, or `None`.
#[allow(clippy::needless_range_loop)] // index loops read as the textbook algorithm
fn cholesky5(m: &[[f64; 5]; 5]) -> Option<[[f64; 5]; 5]> {
    let scale = (0..5).map(|i| m[i][i]).fold(0.0, f64::max);
    let mut l = [[0.0; 5]; 5];
    for j in 0..5 {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= MIN_PIVOT * scale {
            return None;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..5 {
            let mut v = m[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            l[i][j] = v / l[j][j];
        }
    }
    Some(l)
}

/// Solves `L Lᵀ c = r`.
#[allow(clippy::needless_range_loop)]
fn solve5(l: &[[f64; 5]; 5], r: [f64; 5]) -> [f64; 5] {
    let mut y = [0.0; 5];
    for i in 0..5 {
        let mut v = r[i];
        for k in 0..i {
            v -= l[i][k] * y[k];
        }
        y[i] = v / l[i][i];
    }
    let mut c = [0.0; 5];
    for i in (0..5).rev() {
        let mut v = y[i];
        for k in i + 1..5 {
            v -= l[k][i] * c[k];
        }
        c[i] = v / l[i][i];
    }
    c
}

/// Product of the diagonal (a scale indicator for the error message only).
fn determinant_estimate(m: &[[f64; 5]; 5]) -> f64 {
    (0..5).map(|i| m[i][i]).product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Kernel;
    use crate::wendland_c2::WendlandC2;

    /// Exact for quadratics at every particle of a 9 × 5 patch (corners included).
    #[test]
    fn quadratic_fields_are_differentiated_exactly() {
        let dx = 0.005;
        let h = 1.5 * dx;
        let k = WendlandC2::new(h);
        let mut x0 = Vec::new();
        for i in 0..9 {
            for j in 0..5 {
                x0.push([i as f64 * dx, j as f64 * dx]);
            }
        }
        let phi = |p: [f64; 2]| {
            1.0 + 3.0 * p[0] - p[1] + 40.0 * p[0] * p[0] - 70.0 * p[0] * p[1] + 25.0 * p[1] * p[1]
        };
        let grad = |p: [f64; 2]| {
            [
                3.0 + 80.0 * p[0] - 70.0 * p[1],
                -1.0 - 70.0 * p[0] + 50.0 * p[1],
            ]
        };
        for a in 0..x0.len() {
            let nb: Vec<u32> = (0..x0.len() as u32)
                .filter(|&b| {
                    let b = b as usize;
                    b != a && (x0[a][0] - x0[b][0]).hypot(x0[a][1] - x0[b][1]) < k.support_radius()
                })
                .collect();
            let w: Vec<f64> = nb
                .iter()
                .map(|&b| {
                    dx * dx
                        * k.w((x0[a][0] - x0[b as usize][0]).hypot(x0[a][1] - x0[b as usize][1]))
                })
                .collect();
            let mut g = vec![[0.0; 2]; nb.len()];
            gradient_weights(a, &x0, &nb, &w, h, &mut g).unwrap();
            let mut est = [0.0; 2];
            for (&b, gb) in nb.iter().zip(&g) {
                let d = phi(x0[b as usize]) - phi(x0[a]);
                est[0] += d * gb[0];
                est[1] += d * gb[1];
            }
            let ex = grad(x0[a]);
            assert!(
                (est[0] - ex[0]).abs() < 1e-9 && (est[1] - ex[1]).abs() < 1e-9,
                "{a}: {est:?} vs {ex:?}"
            );
        }
    }
}
