//! Wendland C2 kernel in 2D (Wendland 1995; Dehnen & Aly, MNRAS 425 (2012) 1068).
//!
//! W(q) = α (1 − q/2)⁴ (1 + 2q),  q = r/h ∈ [0, 2],  α = 7/(4π h²),
//! W'(r) = −5 α q (1 − q/2)³ / h,  so  W'(r)/r = −5 α (1 − q/2)³ / h².

use crate::kernel::Kernel;

/// Wendland C2 kernel with support 2h.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2 {
    h: f64,
    inv_h: f64,
    /// α = 7/(4π h²)
    alpha: f64,
    /// −5α/h² (prefactor of W'/r)
    grad_prefactor: f64,
}

impl WendlandC2 {
    /// Kernel with smoothing length `h` \[m\] (> 0).
    pub fn new(h: f64) -> Self {
        let alpha = 7.0 / (4.0 * std::f64::consts::PI * h * h);
        Self {
            h,
            inv_h: 1.0 / h,
            alpha,
            grad_prefactor: -5.0 * alpha / (h * h),
        }
    }
}

impl Kernel for WendlandC2 {
    #[inline(always)]
    fn smoothing_length(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support_radius(&self) -> f64 {
        2.0 * self.h
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let s = 1.0 - 0.5 * q;
        let s2 = s * s;
        self.alpha * s2 * s2 * (1.0 + 2.0 * q)
    }
    #[inline(always)]
    fn dw_dr(&self, r: f64) -> f64 {
        r * self.grad_factor(r)
    }
    #[inline(always)]
    fn w_and_grad_factor(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return (0.0, 0.0);
        }
        let s = 1.0 - 0.5 * q;
        let s3 = s * s * s;
        (
            self.alpha * s3 * s * (1.0 + 2.0 * q),
            self.grad_prefactor * s3,
        )
    }
    #[inline(always)]
    fn grad_factor(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let s = 1.0 - 0.5 * q;
        self.grad_prefactor * s * s * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ W dA = 1 (midpoint rule in polar coordinates).
    #[test]
    fn normalised_in_2d() {
        for h in [0.013, 1.0, 3.7] {
            let k = WendlandC2::new(h);
            let n = 20_000;
            let dr = 2.0 * h / n as f64;
            let integral: f64 = (0..n)
                .map(|i| {
                    let r = (i as f64 + 0.5) * dr;
                    2.0 * std::f64::consts::PI * r * k.w(r) * dr
                })
                .sum();
            assert!((integral - 1.0).abs() < 1e-8, "h = {h}: ∫W = {integral}");
        }
    }

    /// dW/dr against central finite differences; zero at and beyond the support.
    #[test]
    fn derivative_matches_finite_differences() {
        let k = WendlandC2::new(0.5);
        for i in 1..40 {
            let r = i as f64 * 0.025;
            let e = 1e-6;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            assert!((fd - k.dw_dr(r)).abs() < 1e-6 * k.w(0.0) / 0.5, "r = {r}");
        }
        assert_eq!(k.w(1.0), 0.0);
        assert_eq!(k.dw_dr(1.2), 0.0);
    }

    /// Gradient consistency on a lattice: Σ_j V_j ∇W_ij = 0 and Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij = I
    /// (within the lattice quadrature error of a few per cent at h = 1.3 Δx).
    #[test]
    fn lattice_gradient_consistency() {
        for h_over_dx in [1.3, 1.5, 2.0] {
            let dx = 0.01;
            let k = WendlandC2::new(h_over_dx * dx);
            let v = dx * dx;
            let mut g = [0.0f64; 2];
            let mut m = [[0.0f64; 2]; 2];
            let mut shepard = 0.0;
            for a in -5i32..=5 {
                for b in -5i32..=5 {
                    let rx = -(a as f64) * dx; // r_i − r_j with r_i = 0
                    let ry = -(b as f64) * dx;
                    let r = (rx * rx + ry * ry).sqrt();
                    shepard += v * k.w(r);
                    if r == 0.0 {
                        continue;
                    }
                    let f = k.grad_factor(r);
                    g[0] += v * f * rx;
                    g[1] += v * f * ry;
                    // (x_j − x_i) ⊗ ∇_i W = (−r) ⊗ f r
                    for p in 0..2 {
                        for q in 0..2 {
                            let rp = [rx, ry][p];
                            let rq = [rx, ry][q];
                            m[p][q] += -v * rp * f * rq;
                        }
                    }
                }
            }
            assert!(g[0].abs() < 1e-9 && g[1].abs() < 1e-9);
            assert!((m[0][0] - 1.0).abs() < 0.03, "{h_over_dx}: {m:?}");
            assert!((m[1][1] - 1.0).abs() < 0.03);
            assert!(m[0][1].abs() < 1e-12);
            assert!(
                (shepard - 1.0).abs() < 0.03,
                "{h_over_dx}: Σ V W = {shepard}"
            );
        }
    }
}
