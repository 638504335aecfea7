//! 2×2 tensors (row-major `m[i][j]`) and the few operations the TLSPH plate needs.

/// A 2×2 tensor, `m[i][j]` the row-i, column-j entry.
pub type Mat2 = [[f64; 2]; 2];

/// The identity.
pub const IDENTITY: Mat2 = [[1.0, 0.0], [0.0, 1.0]];

/// `A B`.
#[inline(always)]
pub fn mul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// `Aᵀ B`.
#[inline(always)]
pub fn tmul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[1][0] * b[1][0],
            a[0][0] * b[0][1] + a[1][0] * b[1][1],
        ],
        [
            a[0][1] * b[0][0] + a[1][1] * b[1][0],
            a[0][1] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// `A v`.
#[inline(always)]
pub fn mul_vec(a: &Mat2, v: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

/// `det A`.
#[inline(always)]
pub fn det(a: &Mat2) -> f64 {
    a[0][0] * a[1][1] - a[0][1] * a[1][0]
}

/// `A⁻¹`, or `None` when |det A| ≤ `tiny`.
#[inline]
pub fn inverse(a: &Mat2, tiny: f64) -> Option<Mat2> {
    let d = det(a);
    if d.is_nan() || d.abs() <= tiny {
        return None;
    }
    let r = 1.0 / d;
    Some([[a[1][1] * r, -a[0][1] * r], [-a[1][0] * r, a[0][0] * r]])
}

/// Frobenius norm.
#[inline]
pub fn norm(a: &Mat2) -> f64 {
    (a[0][0].powi(2) + a[0][1].powi(2) + a[1][0].powi(2) + a[1][1].powi(2)).sqrt()
}
