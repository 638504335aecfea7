//! Smoothing-kernel abstraction.
//!
//! A kernel is a radial function W(r; h) with compact support; the solver only needs W, dW/dr and
//! the support radius. `grad_factor(r) = W'(r)/r` gives ∇_i W_ij = grad_factor(r_ij) · r_ij
//! without a division in the hot loops.

/// A radial SPH smoothing kernel in 2D.
pub trait Kernel: Copy + Send + Sync {
    /// Smoothing length h \[m\].
    fn smoothing_length(&self) -> f64;
    /// Support radius (W = 0 for r ≥ support) \[m\].
    fn support_radius(&self) -> f64;
    /// W(r) [1/m²].
    fn w(&self, r: f64) -> f64;
    /// dW/dr (≤ 0) [1/m³].
    fn dw_dr(&self, r: f64) -> f64;
    /// W'(r)/r [1/m⁴]; finite as r → 0.
    fn grad_factor(&self, r: f64) -> f64;
    /// (W(r), W'(r)/r) in one evaluation.
    #[inline(always)]
    fn w_and_grad_factor(&self, r: f64) -> (f64, f64) {
        (self.w(r), self.grad_factor(r))
    }
}
