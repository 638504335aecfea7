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

use std::ops::Range;

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use nalgebra::{Matrix2, Vector2};
use rayon::prelude::*;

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
    /// Reference gradients `G_a = ∇_X N_a` \[1/m\].
    pub grad: [[f64; 2]; q2::NODES],
    /// `dV = w_q det J_e` \[m²\].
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
    phases: Vec<Vec<Block>>,
}

/// Element columns per assembly block.
const BLOCK_COLUMNS: usize = 2;
/// Meshes with at least this many elements are assembled on the rayon pool (smaller ones
/// sequentially: the fork/join costs more than it saves). The result is bit-identical either
/// way, because the blocks and their order are fixed.
const PARALLEL_MIN_ELEMENTS: usize = 400;

/// A run of consecutive elements whose force entries fill `full` and whose tangent entries
/// fill `values` (the CSC value range of the columns of its free dofs).
#[derive(Debug, Clone, PartialEq)]
struct Block {
    elements: Range<usize>,
    full: Range<usize>,
    values: Range<usize>,
}

/// Splits `data` into the windows `ranges` (sorted, disjoint).
fn split_ranges(
    mut data: &mut [f64],
    ranges: impl Iterator<Item = Range<usize>>,
) -> Vec<&mut [f64]> {
    let mut consumed = 0;
    let mut parts = Vec::new();
    for r in ranges {
        let (_, rest) = std::mem::take(&mut data).split_at_mut(r.start - consumed);
        let (part, rest) = rest.split_at_mut(r.end - r.start);
        parts.push(part);
        data = rest;
        consumed = r.end;
    }
    parts
}

/// Two phases of blocks such that the blocks of one phase write disjoint windows: blocks of
/// `BLOCK_COLUMNS · ny` consecutive elements (element columns of the structured mesh), even
/// ones first, then odd ones. Neighbouring blocks share one node column, never blocks two
/// apart. Falls back to one sequential block if the windows of a phase overlap (a mesh
/// numbered otherwise).
fn assembly_phases(
    elements: &[[usize; q2::NODES]],
    dofs: &DofMap,
    col_ptr: &[usize],
    per_block: usize,
) -> Vec<Vec<Block>> {
    let block_of = |range: Range<usize>| {
        let mut full = (usize::MAX, 0);
        let mut free = (usize::MAX, 0);
        for nodes in &elements[range.clone()] {
            for &node in nodes {
                for d in [2 * node, 2 * node + 1] {
                    full = (full.0.min(d), full.1.max(d + 1));
                    if let Some(i) = dofs.free_index(d) {
                        free = (free.0.min(i), free.1.max(i + 1));
                    }
                }
            }
        }
        let values = if free.0 < free.1 {
            col_ptr[free.0]..col_ptr[free.1]
        } else {
            0..0
        };
        Block {
            elements: range,
            full: full.0..full.1,
            values,
        }
    };
    let n = elements.len();
    let blocks: Vec<Block> = (0..n.div_ceil(per_block.max(1)))
        .map(|k| block_of(k * per_block..((k + 1) * per_block).min(n)))
        .collect();
    let phases: Vec<Vec<Block>> = (0..2)
        .map(|p| blocks.iter().skip(p).step_by(2).cloned().collect())
        .collect();
    let disjoint = |ranges: Vec<&Range<usize>>| {
        ranges
            .windows(2)
            .all(|w| w[0].end <= w[1].start || w[1].is_empty())
    };
    let ok = phases.iter().all(|phase| {
        disjoint(phase.iter().map(|b| &b.full).collect())
            && disjoint(
                phase
                    .iter()
                    .map(|b| &b.values)
                    .filter(|r| !r.is_empty())
                    .collect(),
            )
    });
    if ok {
        phases
    } else {
        vec![vec![block_of(0..n)], Vec::new()]
    }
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
        let phases = assembly_phases(&mesh.elements, &dofs, &col_ptr, BLOCK_COLUMNS * mesh.ny);
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Self {
            elements: mesh.elements.clone(),
            quadrature,
            dofs,
            pattern,
            scatter,
            phases,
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

    /// Number of blocks per assembly phase (2 phases for the structured mesh; a fallback
    /// to one sequential block shows as `[1, 0]`).
    pub fn phase_sizes(&self) -> [usize; 2] {
        [self.phases[0].len(), self.phases[1].len()]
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
    /// \[J/m\].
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
        let parallel = self.elements.len() >= PARALLEL_MIN_ELEMENTS;
        let mut energy = 0.0;
        for phase in &self.phases {
            let f_parts = split_ranges(f_full, phase.iter().map(|b| b.full.clone()));
            let t_parts: Vec<Option<&mut [f64]>> = match tangent.as_deref_mut() {
                Some(t) => split_ranges(t, phase.iter().map(|b| b.values.clone()))
                    .into_iter()
                    .map(Some)
                    .collect(),
                None => phase.iter().map(|_| None).collect(),
            };
            let work: Vec<_> = phase.iter().zip(f_parts).zip(t_parts).collect();
            let run = |((block, f), t): ((&Block, &mut [f64]), Option<&mut [f64]>)| {
                self.assemble_block(material, block, u_full, f, t)
            };
            // Collected in block order, so the sum does not depend on the thread count.
            let energies: Vec<f64> = if parallel {
                work.into_par_iter().map(run).collect()
            } else {
                work.into_iter().map(run).collect()
            };
            energy += energies.iter().sum::<f64>();
        }
        energy
    }

    /// Element loop of one block; `f` and `t` are the block's windows of the force vector
    /// and of the tangent values.
    fn assemble_block<M: HyperelasticMaterial>(
        &self,
        material: &M,
        block: &Block,
        u_full: &[f64],
        f: &mut [f64],
        mut t: Option<&mut [f64]>,
    ) -> f64 {
        let mut f_e = [0.0; ELEMENT_DOFS];
        let mut k_e = [0.0; ELEMENT_DOFS * ELEMENT_DOFS];
        let mut energy = 0.0;
        for e in block.elements.clone() {
            let u_e = self.element_displacements(e, u_full);
            energy += element_force_tangent(
                material,
                &self.quadrature[e],
                &u_e,
                &mut f_e,
                t.is_some().then_some(&mut k_e),
            );
            let nodes = &self.elements[e];
            for (p, fp) in f_e.iter().enumerate() {
                f[2 * nodes[p / 2] + p % 2 - block.full.start] += fp;
            }
            if let Some(t) = t.as_deref_mut() {
                for (&pos, &kv) in self.scatter[e].iter().zip(k_e.iter()) {
                    if pos != NONE {
                        t[pos as usize - block.values.start] += kv;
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

    /// Reference area `Σ_e Σ_q dV` \[m²\].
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
