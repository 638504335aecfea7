//! Structured Q2 mesh of the plate, clamped along the cylinder arc.
//!
//! Nodes form a `(2 nx + 1) × (2 ny + 1)` grid. Column `i` and row `j` map to
//! `s = i / (2 nx)`, `y = yc − h/2 + h j / (2 ny)` (`yc` the centreline) and
//! `x = x_left(y) + (x_tip − x_left(y)) s`, so every node of the left column lies exactly on
//! the arc `x_left(y) = cx + √(r² − (y − cy)²)`. Elements are isoparametric: between nodes the
//! clamped edge is the quadratic interpolant of the arc (within 3 µm of it for `ny = 1`).
//! Clamping a straight cut at `x = 0.25` instead would stiffen CSM1 by ≈1 %, more than the
//! whole 0.5 % error budget.
//!
//! Point A (tip, mid-thickness) is node `(2 nx, ny)` for every `ny ≥ 1`.

use crate::error::FemError;
use crate::params::{MeshParams, PlateGeometry};
use crate::q2;

/// Tolerance on the reference coordinates `(ξ, η)` when deciding whether a point lies in an
/// element: `|ξ|, |η| ≤ 1 + LOCATE_TOLERANCE`.
pub const LOCATE_TOLERANCE: f64 = 1e-9;

/// The structured mesh.
#[derive(Debug, Clone)]
pub struct PlateMesh {
    /// Geometry it was built from.
    pub geometry: PlateGeometry,
    /// Elements along the plate.
    pub nx: usize,
    /// Elements across the plate.
    pub ny: usize,
    /// Reference node coordinates `X` \[m\].
    pub nodes: Vec<[f64; 2]>,
    /// Element connectivity, local nodes in the tensor order of [`crate::q2`].
    pub elements: Vec<[usize; q2::NODES]>,
    /// `true` for the nodes on the clamped arc (`u = 0`).
    pub clamped: Vec<bool>,
    /// Index of the node at point A.
    pub point_a: usize,
}

impl PlateMesh {
    /// Builds the `nx × ny` mesh; fails on `nx < 1`, `ny < 1` or invalid geometry.
    pub fn new(geometry: &PlateGeometry, params: &MeshParams) -> Result<Self, FemError> {
        params.validate()?;
        geometry.validate()?;
        let (nx, ny) = (params.nx, params.ny);
        let (ni, nj) = (2 * nx + 1, 2 * ny + 1);
        let y0 = geometry.centre_y() - 0.5 * geometry.thickness;
        let x_tip = geometry.tip_x();
        let mut nodes = Vec::with_capacity(ni * nj);
        let mut clamped = Vec::with_capacity(ni * nj);
        for i in 0..ni {
            let s = i as f64 / (2 * nx) as f64;
            for j in 0..nj {
                let y = y0 + geometry.thickness * j as f64 / (2 * ny) as f64;
                let x_left = geometry.clamp_x(y);
                let x = if i + 1 == ni {
                    x_tip
                } else {
                    x_left + (x_tip - x_left) * s
                };
                nodes.push([x, y]);
                clamped.push(i == 0);
            }
        }
        let node = |i: usize, j: usize| i * nj + j;
        let mut elements = Vec::with_capacity(nx * ny);
        for ex in 0..nx {
            for ey in 0..ny {
                elements.push(std::array::from_fn(|a| {
                    node(2 * ex + a % 3, 2 * ey + a / 3)
                }));
            }
        }
        Ok(Self {
            geometry: *geometry,
            nx,
            ny,
            nodes,
            elements,
            clamped,
            point_a: node(2 * nx, ny),
        })
    }

    /// Number of nodes `(2 nx + 1)(2 ny + 1)`.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Number of elements `nx · ny`.
    pub fn n_elements(&self) -> usize {
        self.elements.len()
    }

    /// Element index of column `ex` (along the plate) and row `ey`.
    pub fn element_index(&self, ex: usize, ey: usize) -> usize {
        ex * self.ny + ey
    }

    /// Reference node coordinates of element `e`.
    pub fn element_coords(&self, e: usize) -> [[f64; 2]; q2::NODES] {
        std::array::from_fn(|a| self.nodes[self.elements[e][a]])
    }

    /// Isoparametric map `X(ξ) = Σ_a N_a(ξ) X_a` of element `e`.
    pub fn map(&self, e: usize, xi: [f64; 2]) -> [f64; 2] {
        let n = q2::shape_values(xi);
        let coords = self.element_coords(e);
        let mut x = [0.0; 2];
        for (na, xa) in n.iter().zip(coords.iter()) {
            x[0] += na * xa[0];
            x[1] += na * xa[1];
        }
        x
    }

    /// Inverse of the isoparametric map of element `e` by Newton's method,
    /// `ξ ← ξ − (∂X/∂ξ)⁻¹ (X(ξ) − x)`, from the element centre. Returns `None` if the iteration
    /// does not converge or the point is outside the element (beyond [`LOCATE_TOLERANCE`]);
    /// coordinates within the tolerance are clamped to `[−1, 1]`.
    pub fn inverse_map(&self, e: usize, x: [f64; 2]) -> Option<[f64; 2]> {
        let coords = self.element_coords(e);
        let mut xi = [0.0f64; 2];
        for _ in 0..30 {
            let n = q2::shape_values(xi);
            let g = q2::shape_gradients(xi);
            let (mut r, mut jac) = ([-x[0], -x[1]], [[0.0f64; 2]; 2]);
            for a in 0..q2::NODES {
                for d in 0..2 {
                    r[d] += n[a] * coords[a][d];
                    jac[d][0] += coords[a][d] * g[a][0];
                    jac[d][1] += coords[a][d] * g[a][1];
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            let d0 = (jac[1][1] * r[0] - jac[0][1] * r[1]) / det;
            let d1 = (-jac[1][0] * r[0] + jac[0][0] * r[1]) / det;
            xi[0] -= d0;
            xi[1] -= d1;
            // Far outside: the map is only meaningful near the element.
            if xi[0].abs() > 3.0 || xi[1].abs() > 3.0 {
                return None;
            }
            // Converged when the Newton update is at the round-off of ξ: the residual's
            // round-off (~1e-17 m) over the element's half-size (~3e-3 m on the default mesh)
            // keeps |δξ| near 1e-14, so a 1e-14 test rejected some interior points. 1e-12 in ξ
            // is 1e-15 m or less in x here.
            if d0.abs().max(d1.abs()) < 1e-12 {
                let limit = 1.0 + LOCATE_TOLERANCE;
                if xi[0].abs() <= limit && xi[1].abs() <= limit {
                    return Some([xi[0].clamp(-1.0, 1.0), xi[1].clamp(-1.0, 1.0)]);
                }
                return None;
            }
        }
        None
    }

    /// Finds the element containing the reference point `x` and its reference coordinates
    /// there; `None` if `x` lies outside the plate. Only elements whose bounding box contains
    /// `x` are tried.
    pub fn locate(&self, x: [f64; 2]) -> Option<(usize, [f64; 2])> {
        let slack = 1e-9 * self.geometry.thickness;
        (0..self.n_elements()).find_map(|e| {
            let coords = self.element_coords(e);
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for c in &coords {
                for d in 0..2 {
                    lo[d] = lo[d].min(c[d]);
                    hi[d] = hi[d].max(c[d]);
                }
            }
            // The curved edge bulges at most slightly beyond the nodes' box.
            let pad = [slack + 0.05 * (hi[0] - lo[0]), slack];
            let inside_box = (0..2).all(|d| x[d] >= lo[d] - pad[d] && x[d] <= hi[d] + pad[d]);
            if !inside_box {
                return None;
            }
            self.inverse_map(e, x).map(|xi| (e, xi))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(nx: usize, ny: usize) -> PlateMesh {
        PlateMesh::new(&PlateGeometry::turek_hron(), &MeshParams::new(nx, ny)).unwrap()
    }

    #[test]
    fn counts_and_point_a() {
        for (nx, ny) in [(1, 1), (4, 2), (5, 3)] {
            let m = mesh(nx, ny);
            assert_eq!(m.n_nodes(), (2 * nx + 1) * (2 * ny + 1));
            assert_eq!(m.n_elements(), nx * ny);
            assert_eq!(m.nodes[m.point_a], [0.6, 0.2]);
            assert_eq!(m.clamped.iter().filter(|&&c| c).count(), 2 * ny + 1);
        }
    }

    #[test]
    fn clamped_nodes_lie_on_the_arc() {
        let m = mesh(3, 4);
        for (x, _) in m.nodes.iter().zip(&m.clamped).filter(|(_, c)| **c) {
            let r = ((x[0] - 0.2).powi(2) + (x[1] - 0.2).powi(2)).sqrt();
            assert!((r - 0.05).abs() < 1e-15, "r = {r}");
        }
    }

    #[test]
    fn elements_are_counter_clockwise() {
        let m = mesh(3, 2);
        for e in 0..m.n_elements() {
            let c = m.element_coords(e);
            let (a, b, d) = (c[0], c[2], c[6]);
            let cross = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
            assert!(cross > 0.0);
        }
    }

    #[test]
    fn inverse_map_recovers_reference_coordinates() {
        let m = mesh(3, 2);
        for e in [0, 3, 5] {
            for xi in [[0.3, -0.7], [-1.0, 1.0], [0.99, 0.0]] {
                let x = m.map(e, xi);
                let back = m.inverse_map(e, x).unwrap();
                assert!((back[0] - xi[0]).abs() < 1e-12 && (back[1] - xi[1]).abs() < 1e-12);
            }
        }
        assert!(m.locate([0.45, 0.2]).is_some());
        assert!(m.locate([0.45, 0.2105]).is_none());
        assert!(m.locate([0.61, 0.2]).is_none());
        assert!(m.locate([0.2495, 0.2]).is_none()); // inside the cylinder
    }

    #[test]
    fn every_interior_point_of_the_default_mesh_is_located() {
        // A lattice of points strictly inside the free plate (x from the clamp arc
        // 0.2 + sqrt(r² − (y − 0.2)²) to the tip, |y − 0.2| < 0.01), on the default 60 × 2 and
        // a fine 320 × 16 mesh: each must be found, and map back to itself.
        for (nx, ny) in [(60, 2), (320, 16)] {
            let m = mesh(nx, ny);
            let mut missed = Vec::new();
            for j in 1..20 {
                let y = 0.19 + 0.02 * j as f64 / 20.0;
                let x_arc = 0.2 + (0.05f64.powi(2) - (y - 0.2).powi(2)).sqrt();
                for i in 1..400 {
                    let x = [x_arc + (0.6 - x_arc) * i as f64 / 400.0, y];
                    match m.locate(x) {
                        Some((e, xi)) => {
                            let back = m.map(e, xi);
                            assert!(
                                (back[0] - x[0]).abs() < 1e-13 && (back[1] - x[1]).abs() < 1e-13,
                                "{x:?} -> {back:?}"
                            );
                        }
                        None => missed.push(x),
                    }
                }
            }
            assert!(
                missed.is_empty(),
                "{nx} x {ny}: {} missed, e.g. {:?}",
                missed.len(),
                missed.first()
            );
        }
    }
}
