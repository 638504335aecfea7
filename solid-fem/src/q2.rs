//! The 9-node biquadratic Lagrange quadrilateral (Q2) on the reference square `[−1, 1]²`, and
//! the 3×3 Gauss rule that integrates it (2×2 would leave spurious zero-energy modes).
//!
//! Local node numbering is the tensor ordering `a = i + 3 j`, `i` along ξ and `j` along η,
//! with 1D nodes at `−1, 0, 1`:
//!
//! ```text
//!  η
//!  6 --- 7 --- 8
//!  |           |
//!  3     4     5
//!  |           |
//!  0 --- 1 --- 2  → ξ
//! ```
//!
//! [`VTK_ORDER`] maps it to VTK's `VTK_BIQUADRATIC_QUAD` (type 28) order.

/// Number of nodes of the element.
pub const NODES: usize = 9;

/// Number of quadrature points of the 3×3 Gauss rule.
pub const QUADRATURE_POINTS: usize = 9;

/// Reference coordinates of the 9 nodes in tensor order.
pub const NODE_COORDS: [[f64; 2]; NODES] = [
    [-1.0, -1.0],
    [0.0, -1.0],
    [1.0, -1.0],
    [-1.0, 0.0],
    [0.0, 0.0],
    [1.0, 0.0],
    [-1.0, 1.0],
    [0.0, 1.0],
    [1.0, 1.0],
];

/// Local node indices in VTK biquadratic-quad order: 4 corners counter-clockwise, the 4
/// mid-edge nodes (edges 0–1, 1–2, 2–3, 3–0), then the centre.
pub const VTK_ORDER: [usize; NODES] = [0, 2, 8, 6, 1, 5, 7, 3, 4];

/// 1D quadratic Lagrange basis on nodes `−1, 0, 1` and its derivative:
/// `ℓ₀ = t(t−1)/2`, `ℓ₁ = 1 − t²`, `ℓ₂ = t(t+1)/2`.
#[inline]
pub fn lagrange_1d(t: f64) -> ([f64; 3], [f64; 3]) {
    (
        [0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)],
        [t - 0.5, -2.0 * t, t + 0.5],
    )
}

/// Shape functions `N_a(ξ, η) = ℓ_i(ξ) ℓ_j(η)`.
#[inline]
pub fn shape_values(xi: [f64; 2]) -> [f64; NODES] {
    let (lx, _) = lagrange_1d(xi[0]);
    let (ly, _) = lagrange_1d(xi[1]);
    std::array::from_fn(|a| lx[a % 3] * ly[a / 3])
}

/// Reference gradients `∇_ξ N_a = (ℓ_i'(ξ) ℓ_j(η), ℓ_i(ξ) ℓ_j'(η))`.
#[inline]
pub fn shape_gradients(xi: [f64; 2]) -> [[f64; 2]; NODES] {
    let (lx, dx) = lagrange_1d(xi[0]);
    let (ly, dy) = lagrange_1d(xi[1]);
    std::array::from_fn(|a| [dx[a % 3] * ly[a / 3], lx[a % 3] * dy[a / 3]])
}

/// One point of a quadrature rule on the reference square.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadraturePoint {
    /// Reference coordinates `(ξ, η)`.
    pub xi: [f64; 2],
    /// Weight.
    pub weight: f64,
}

/// Tensor-product 3-point Gauss–Legendre rule: points `0, ±√(3/5)`, weights `8/9, 5/9`;
/// exact for polynomials of degree 5 in each variable.
pub fn gauss_3x3() -> [QuadraturePoint; QUADRATURE_POINTS] {
    let p = (0.6f64).sqrt();
    let points = [-p, 0.0, p];
    let weights = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    std::array::from_fn(|q| QuadraturePoint {
        xi: [points[q % 3], points[q / 3]],
        weight: weights[q % 3] * weights[q / 3],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_are_nodal_and_a_partition_of_unity() {
        for (b, xb) in NODE_COORDS.iter().enumerate() {
            let n = shape_values(*xb);
            for (a, na) in n.iter().enumerate() {
                assert_eq!(*na, if a == b { 1.0 } else { 0.0 });
            }
        }
        let xi = [0.37, -0.81];
        let n = shape_values(xi);
        let g = shape_gradients(xi);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!(g.iter().map(|g| g[0]).sum::<f64>().abs() < 1e-15);
        assert!(g.iter().map(|g| g[1]).sum::<f64>().abs() < 1e-15);
    }

    #[test]
    fn gradients_match_finite_differences() {
        let xi = [0.21, 0.66];
        let g = shape_gradients(xi);
        let h = 1e-6;
        for d in 0..2 {
            let mut p = xi;
            let mut m = xi;
            p[d] += h;
            m[d] -= h;
            let (np, nm) = (shape_values(p), shape_values(m));
            for a in 0..NODES {
                assert!(((np[a] - nm[a]) / (2.0 * h) - g[a][d]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn gauss_rule_integrates_degree_five_exactly() {
        let rule = gauss_3x3();
        let sum: f64 = rule.iter().map(|q| q.weight).sum();
        assert!((sum - 4.0).abs() < 1e-14);
        // ∫∫ ξ⁴ η² = (2/5)(2/3)
        let v: f64 = rule
            .iter()
            .map(|q| q.weight * q.xi[0].powi(4) * q.xi[1].powi(2))
            .sum();
        assert!((v - 4.0 / 15.0).abs() < 1e-14);
    }

    #[test]
    fn vtk_order_is_a_permutation() {
        let mut seen = [false; NODES];
        for &a in &VTK_ORDER {
            seen[a] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
