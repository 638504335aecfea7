//! Element kernels of the total-Lagrangian weak form and their global assembly into a sparsity
//! pattern that is built once.
//!
//! With `G_a = ∇_X N_a = J_e^{-T} ∇_ξ N_a` and `dV = w_q det J_e` at each Gauss point
//! (precomputed: the reference configuration never changes):
//!
//! * `F = I + Σ_a u_a ⊗ G_a`, internal force `f_a = Σ_q dV · P(F) G_a`;
//! * tangent block `K_ab = Σ_q dV · 𝒞_P(F, G_a, G_b)` (see [`crate::material`]);
//! * consistent mass `M_ab = Σ_q dV ρ₀ N_a N_b I`, body load `f_a = Σ_q dV ρ₀ N_a g`.
//!
//! Clamped dofs are eliminated: the global matrices act on the free dofs only, which keeps
//! them symmetric. Each element keeps, for each of its 18 × 18 local entries, the position of
//! that entry in the CSC value array, so re-assembly is a scatter-add with no search.

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use nalgebra::{Matrix2, Vector2};

use crate::material::HyperelasticMaterial;
use crate::mesh::PlateMesh;
use crate::q2;

/// Dofs per element (9 nodes × 2 components).
pub const ELEMENT_DOFS: usize = 2 * q2::NODES;
const NONE: u32 = u32::MAX;

/// Numbering of the free dofs. Full vectors hold `2 · n_nodes` entries, dof `2 k + c` being
/// component `c` of node `k`; free vectors hold only the unconstrained ones, in the same order.
#[derive(Debug, Clone)]
pub struct DofMap {
    free_of_full: Vec<u32>,
    full_of_free: Vec<u32>,
}

impl DofMap {
    /// Frees every dof of every node that is not clamped.
    pub fn new(mesh: &PlateMesh) -> Self {
        let mut free_of_full = vec![NONE; 2 * mesh.n_nodes()];
        let mut full_of_free = Vec::new();
        for (k, &clamped) in mesh.clamped.iter().enumerate() {
            if !clamped {
                for c in 0..2 {
                    free_of_full[2 * k + c] = full_of_free.len() as u32;
                    full_of_free.push((2 * k + c) as u32);
                }
            }
        }
        Self {
            free_of_full,
            full_of_free,
        }
    }

    /// Number of free dofs (the size of the linear systems).
    pub fn n_free(&self) -> usize {
        self.full_of_free.len()
    }

    /// Number of dofs including the clamped ones.
    pub fn n_full(&self) -> usize {
        self.free_of_full.len()
    }

    /// Free index of a full dof, `None` if it is clamped.
    pub fn free_index(&self, full: usize) -> Option<usize> {
        let i = self.free_of_full[full];
        (i != NONE).then_some(i as usize)
    }

    /// `free[i] = full[dof(i)]`.
    pub fn gather(&self, full: &[f64], free: &mut [f64]) {
        for (f, &d) in free.iter_mut().zip(&self.full_of_free) {
            *f = full[d as usize];
        }
    }

    /// `full[dof(i)] = free[i]`; clamped entries are left untouched.
    pub fn scatter(&self, free: &[f64], full: &mut [f64]) {
        for (f, &d) in free.iter().zip(&self.full_of_free) {
            full[d as usize] = *f;
        }
    }
}

/// Precomputed data of one Gauss point.
#[derive(Debug, Clone, Copy)]
pub struct QuadratureData {
    /// Shape function values `N_a`.
    pub n: [f64; q2::NODES],
    /// Reference gradients `G_a = ∇_X N_a` [1/m].
    pub grad: [[f64; 2]; q2::NODES],
    /// `dV = w_q det J_e` [m²].
    pub dv: f64,
}

/// Gradients `∇_X N_a` and `det J_e` at reference point `xi` of an element with nodes
/// `coords`, `J_e = Σ_a X_a ⊗ ∇_ξ N_a`.
pub fn reference_gradients(
    coords: &[[f64; 2]; q2::NODES],
    xi: [f64; 2],
) -> ([[f64; 2]; q2::NODES], f64) {
    let g = q2::shape_gradients(xi);
    let mut jac = Matrix2::zeros();
    for (xa, ga) in coords.iter().zip(&g) {
        jac += Vector2::new(xa[0], xa[1]) * Vector2::new(ga[0], ga[1]).transpose();
    }
    let det = jac.determinant();
    // G = J^{-T} ∇ξN, written out for the 2×2 inverse.
    let inv_t = Matrix2::new(jac[(1, 1)], -jac[(1, 0)], -jac[(0, 1)], jac[(0, 0)]) / det;
    let grad = std::array::from_fn(|a| {
        let v = inv_t * Vector2::new(g[a][0], g[a][1]);
        [v[0], v[1]]
    });
    (grad, det)
}

/// Deformation gradient `F = I + Σ_a u_a ⊗ G_a`.
#[allow(non_snake_case)]
#[inline]
pub fn deformation_gradient(
    u: &[[f64; 2]; q2::NODES],
    grad: &[[f64; 2]; q2::NODES],
) -> Matrix2<f64> {
    let mut F = Matrix2::identity();
    for (ua, ga) in u.iter().zip(grad) {
        F[(0, 0)] += ua[0] * ga[0];
        F[(0, 1)] += ua[0] * ga[1];
        F[(1, 0)] += ua[1] * ga[0];
        F[(1, 1)] += ua[1] * ga[1];
    }
    F
}

/// Element internal force `f_e` (18 entries, `2a + i`) and, if requested, the element tangent
/// `K_e` (18 × 18 row-major, symmetric). Returns the element strain energy `Σ_q dV ψ`.
#[allow(non_snake_case)]
pub fn element_force_tangent<M: HyperelasticMaterial>(
    material: &M,
    quadrature: &[QuadratureData; q2::QUADRATURE_POINTS],
    u: &[[f64; 2]; q2::NODES],
    f: &mut [f64; ELEMENT_DOFS],
    mut k: Option<&mut [f64; ELEMENT_DOFS * ELEMENT_DOFS]>,
) -> f64 {
    f.fill(0.0);
    if let Some(k) = k.as_deref_mut() {
        k.fill(0.0);
    }
    let mut energy = 0.0;
    for qp in quadrature {
        let F = deformation_gradient(u, &qp.grad);
        let state = material.point_state(&F);
        energy += qp.dv * material.strain_energy_density(&state);
        let P = material.first_piola_kirchhoff(&state) * qp.dv;
        let g: [Vector2<f64>; q2::NODES] =
            std::array::from_fn(|a| Vector2::new(qp.grad[a][0], qp.grad[a][1]));
        for a in 0..q2::NODES {
            let pg = P * g[a];
            f[2 * a] += pg[0];
            f[2 * a + 1] += pg[1];
        }
        if let Some(k) = k.as_deref_mut() {
            material.add_tangent_blocks(&state, &g, qp.dv, k);
        }
    }
    if let Some(k) = k {
        // Lower blocks from the upper ones: K_ba = K_abᵀ.
        for p in 0..ELEMENT_DOFS {
            for q in 0..p {
                if q / 2 != p / 2 {
                    k[p * ELEMENT_DOFS + q] = k[q * ELEMENT_DOFS + p];
                }
            }
        }
    }
    energy
}

/// Global assembly on a fixed pattern: quadrature data, free-dof numbering, CSC pattern of the
/// free-dof matrices and the scatter positions of every element entry.
#[derive(Debug, Clone)]
pub struct Assembler {
    elements: Vec<[usize; q2::NODES]>,
    quadrature: Vec<[QuadratureData; q2::QUADRATURE_POINTS]>,
    dofs: DofMap,
    pattern: SymbolicSparseColMat<usize>,
    scatter: Vec<[u32; ELEMENT_DOFS * ELEMENT_DOFS]>,
}

impl Assembler {
    /// Precomputes everything that depends only on the reference mesh.
    pub fn new(mesh: &PlateMesh) -> Self {
        let rule = q2::gauss_3x3();
        let quadrature = (0..mesh.n_elements())
            .map(|e| {
                let coords = mesh.element_coords(e);
                std::array::from_fn(|q| {
                    let (grad, det) = reference_gradients(&coords, rule[q].xi);
                    QuadratureData {
                        n: q2::shape_values(rule[q].xi),
                        grad,
                        dv: rule[q].weight * det,
                    }
                })
            })
            .collect();
        let dofs = DofMap::new(mesh);
        let element_dofs: Vec<[u32; ELEMENT_DOFS]> = mesh
            .elements
            .iter()
            .map(|nodes| std::array::from_fn(|p| dofs.free_of_full[2 * nodes[p / 2] + p % 2]))
            .collect();

        // Pattern: rows of each column = free dofs sharing an element with it.
        let n = dofs.n_free();
        let mut columns: Vec<Vec<u32>> = vec![Vec::new(); n];
        for ed in &element_dofs {
            for &col in ed.iter().filter(|&&d| d != NONE) {
                columns[col as usize].extend(ed.iter().copied().filter(|&d| d != NONE));
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0usize);
        for rows in &mut columns {
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend(rows.iter().map(|&r| r as usize));
            col_ptr.push(row_idx.len());
        }
        let scatter = element_dofs
            .iter()
            .map(|ed| {
                std::array::from_fn(|pq| {
                    let (row, col) = (ed[pq / ELEMENT_DOFS], ed[pq % ELEMENT_DOFS]);
                    if row == NONE || col == NONE {
                        return NONE;
                    }
                    let (start, end) = (col_ptr[col as usize], col_ptr[col as usize + 1]);
                    let offset = row_idx[start..end]
                        .binary_search(&(row as usize))
                        .unwrap_or_else(|_| unreachable!("row of an element entry in its column"));
                    (start + offset) as u32
                })
            })
            .collect();
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Self {
            elements: mesh.elements.clone(),
            quadrature,
            dofs,
            pattern,
            scatter,
        }
    }

    /// Free-dof numbering.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// The CSC pattern shared by the tangent, the mass and every Jacobian.
    pub fn pattern(&self) -> &SymbolicSparseColMat<usize> {
        &self.pattern
    }

    /// Number of stored entries of the pattern.
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// A matrix of zeros on the pattern.
    pub fn zero_matrix(&self) -> SparseColMat<usize, f64> {
        SparseColMat::new(self.pattern.clone(), vec![0.0; self.nnz()])
    }

    /// Precomputed quadrature of element `e`.
    pub fn quadrature(&self, e: usize) -> &[QuadratureData; q2::QUADRATURE_POINTS] {
        &self.quadrature[e]
    }

    fn element_displacements(&self, e: usize, u_full: &[f64]) -> [[f64; 2]; q2::NODES] {
        let nodes = &self.elements[e];
        std::array::from_fn(|a| [u_full[2 * nodes[a]], u_full[2 * nodes[a] + 1]])
    }

    /// Internal force `f_int(u)` on all dofs (clamped ones receive the reaction) and, if
    /// `tangent` is given, the values of `K_T(u)` on the free pattern (overwritten). `u_full`
    /// and `f_full` have `2 · n_nodes` entries. Returns the strain energy `Σ_e Σ_q dV ψ`
    /// [J/m].
    pub fn internal_force<M: HyperelasticMaterial>(
        &self,
        material: &M,
        u_full: &[f64],
        f_full: &mut [f64],
        mut tangent: Option<&mut [f64]>,
    ) -> f64 {
        f_full.fill(0.0);
        if let Some(t) = tangent.as_deref_mut() {
            t.fill(0.0);
        }
        let mut f_e = [0.0; ELEMENT_DOFS];
        let mut k_e = [0.0; ELEMENT_DOFS * ELEMENT_DOFS];
        let mut energy = 0.0;
        for e in 0..self.elements.len() {
            let u_e = self.element_displacements(e, u_full);
            let want_k = tangent.is_some();
            energy += element_force_tangent(
                material,
                &self.quadrature[e],
                &u_e,
                &mut f_e,
                want_k.then_some(&mut k_e),
            );
            let nodes = &self.elements[e];
            for (p, fp) in f_e.iter().enumerate() {
                f_full[2 * nodes[p / 2] + p % 2] += fp;
            }
            if let Some(t) = tangent.as_deref_mut() {
                for (&pos, &kv) in self.scatter[e].iter().zip(k_e.iter()) {
                    if pos != NONE {
                        t[pos as usize] += kv;
                    }
                }
            }
        }
        energy
    }

    /// Consistent mass `M_ab = ∫ ρ₀ N_a N_b dV · I` on the free pattern.
    pub fn mass_values(&self, density: f64) -> Vec<f64> {
        let mut values = vec![0.0; self.nnz()];
        for (e, scatter) in self.scatter.iter().enumerate() {
            for qp in &self.quadrature[e] {
                for a in 0..q2::NODES {
                    for b in 0..q2::NODES {
                        let m = density * qp.dv * qp.n[a] * qp.n[b];
                        for c in 0..2 {
                            let pos = scatter[(2 * a + c) * ELEMENT_DOFS + 2 * b + c];
                            if pos != NONE {
                                values[pos as usize] += m;
                            }
                        }
                    }
                }
            }
        }
        values
    }

    /// Body load `f_a = ∫ ρ₀ N_a g dV` on all dofs.
    pub fn body_load(&self, density: f64, gravity: [f64; 2], n_full: usize) -> Vec<f64> {
        let mut f = vec![0.0; n_full];
        for (e, nodes) in self.elements.iter().enumerate() {
            for qp in &self.quadrature[e] {
                for a in 0..q2::NODES {
                    let w = density * qp.dv * qp.n[a];
                    f[2 * nodes[a]] += w * gravity[0];
                    f[2 * nodes[a] + 1] += w * gravity[1];
                }
            }
        }
        f
    }

    /// Reference area `Σ_e Σ_q dV` [m²].
    pub fn area(&self) -> f64 {
        self.quadrature.iter().flatten().map(|q| q.dv).sum()
    }

    /// Free-dof matrix–vector product `y = A x` for a matrix with `values` on the
    /// pattern.
    pub fn matvec(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        let col_ptr = self.pattern.col_ptr();
        let row_idx = self.pattern.row_idx();
        for (j, &xj) in x.iter().enumerate() {
            for pos in col_ptr[j]..col_ptr[j + 1] {
                y[row_idx[pos]] += values[pos] * xj;
            }
        }
    }
}

#[cfg(test)]
mod tests;
