//! Interpolation operator `H` between interface points and the FE nodes.
//!
//! Each point `p` is given once in material (reference) coordinates; it is located in its
//! element by inverting the isoparametric map, and `H_pa = N_a(ξ_p)`. The same operator maps
//! both ways (preCICE's consistent / conservative pair):
//!
//! * kinematics to the points: `u_p = Σ_a H_pa u_a` (likewise `v`, `a`) — consistent, exact
//!   for fields in the element space, in particular linear fields;
//! * forces to the nodes: `f_a = Σ_p H_pa F_p`, i.e. `f = Hᵀ F` — conservative: `Σ_a f_a =
//!   Σ_p F_p` because `Σ_a N_a = 1`, and the interface power matches,
//!   `Σ_a f_a · v_a = Σ_p F_p · v_p`.

use crate::error::FemError;
use crate::mesh::PlateMesh;
use crate::q2;

/// One row of `H`: the nine nodes of the point's element and their weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceRow {
    /// Element containing the point.
    pub element: usize,
    /// Reference coordinates of the point in that element.
    pub xi: [f64; 2],
    /// Global node indices.
    pub nodes: [usize; q2::NODES],
    /// `N_a(ξ_p)`.
    pub weights: [f64; q2::NODES],
}

/// The operator `H` (points × nodes, 9 non-zeros per row).
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceOperator {
    points: Vec<[f64; 2]>,
    rows: Vec<InterfaceRow>,
}

impl InterfaceOperator {
    /// Locates every point in the reference plate; fails on the first point outside it.
    pub fn new(mesh: &PlateMesh, points: &[[f64; 2]]) -> Result<Self, FemError> {
        let rows = points
            .iter()
            .enumerate()
            .map(|(index, &x)| {
                if !(x[0].is_finite() && x[1].is_finite()) {
                    return Err(FemError::PointOutsidePlate {
                        index,
                        x: x[0],
                        y: x[1],
                    });
                }
                let (element, xi) = mesh.locate(x).ok_or(FemError::PointOutsidePlate {
                    index,
                    x: x[0],
                    y: x[1],
                })?;
                Ok(InterfaceRow {
                    element,
                    xi,
                    nodes: mesh.elements[element],
                    weights: q2::shape_values(xi),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            points: points.to_vec(),
            rows,
        })
    }

    /// Number of points.
    pub fn n_points(&self) -> usize {
        self.rows.len()
    }

    /// Reference coordinates of the points \[m\].
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The rows of `H`.
    pub fn rows(&self) -> &[InterfaceRow] {
        &self.rows
    }

    /// `out_p = Σ_a H_pa w_a` for a nodal field `w` on all dofs (`2 · n_nodes`).
    pub fn interpolate(&self, nodal: &[f64], out: &mut [[f64; 2]]) {
        for (row, o) in self.rows.iter().zip(out.iter_mut()) {
            let mut w = [0.0; 2];
            for (&node, &h) in row.nodes.iter().zip(&row.weights) {
                w[0] += h * nodal[2 * node];
                w[1] += h * nodal[2 * node + 1];
            }
            *o = w;
        }
    }

    /// `nodal += Hᵀ forces` (all dofs; forces on clamped nodes go into the reaction).
    pub fn add_nodal_forces(&self, forces: &[[f64; 2]], nodal: &mut [f64]) {
        for (row, f) in self.rows.iter().zip(forces) {
            for (&node, &h) in row.nodes.iter().zip(&row.weights) {
                nodal[2 * node] += h * f[0];
                nodal[2 * node + 1] += h * f[1];
            }
        }
    }
}
