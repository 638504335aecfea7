//! The discretised plate: mesh, material, precomputed quadrature, pattern, mass and body load.
//! Everything here is built once and never changes during a run.

use nalgebra::Matrix2;

use crate::assembly::{Assembler, DofMap};
use crate::error::FemError;
use crate::material::{HyperelasticMaterial, StVenantKirchhoff, cauchy_stress, von_mises};
use crate::mesh::PlateMesh;
use crate::params::{FemParams, MeshParams, PlateGeometry};
use crate::q2;

/// The semi-discrete plate `M ü + f_int(u) = f_ext` on the free dofs.
#[derive(Debug, Clone)]
pub struct PlateModel<M: HyperelasticMaterial = StVenantKirchhoff> {
    mesh: PlateMesh,
    assembler: Assembler,
    material: M,
    density: f64,
    gravity: [f64; 2],
    mass: Vec<f64>,
    body_load: Vec<f64>,
}

impl PlateModel<StVenantKirchhoff> {
    /// The St.Venant–Kirchhoff plate of `params` (validated first).
    pub fn new(params: &FemParams) -> Result<Self, FemError> {
        params.validate()?;
        Self::with_material(
            &params.geometry,
            &params.mesh,
            params.solid.density,
            params.solid.gravity,
            params.solid.material,
        )
    }
}

impl<M: HyperelasticMaterial> PlateModel<M> {
    /// A plate of any hyperelastic material; `density` \[kg/m³\], `gravity` \[m/s²\].
    pub fn with_material(
        geometry: &PlateGeometry,
        mesh: &MeshParams,
        density: f64,
        gravity: [f64; 2],
        material: M,
    ) -> Result<Self, FemError> {
        let mesh = PlateMesh::new(geometry, mesh)?;
        let assembler = Assembler::new(&mesh);
        let mass = assembler.mass_values(density);
        let body_load = assembler.body_load(density, gravity, 2 * mesh.n_nodes());
        Ok(Self {
            mesh,
            assembler,
            material,
            density,
            gravity,
            mass,
            body_load,
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &PlateMesh {
        &self.mesh
    }

    /// Assembly data (pattern, quadrature, dof numbering).
    pub fn assembler(&self) -> &Assembler {
        &self.assembler
    }

    /// Free-dof numbering.
    pub fn dofs(&self) -> &DofMap {
        self.assembler.dofs()
    }

    /// The constitutive law.
    pub fn material(&self) -> &M {
        &self.material
    }

    /// Reference density ρ₀ \[kg/m³\].
    pub fn density(&self) -> f64 {
        self.density
    }

    /// Body acceleration g \[m/s²\].
    pub fn gravity(&self) -> [f64; 2] {
        self.gravity
    }

    /// Number of full dofs `2 · n_nodes` (vectors of this length are "full").
    pub fn n_full(&self) -> usize {
        self.dofs().n_full()
    }

    /// Number of free dofs (the unknowns).
    pub fn n_free(&self) -> usize {
        self.dofs().n_free()
    }

    /// Consistent mass values on the pattern (free dofs).
    pub fn mass_values(&self) -> &[f64] {
        &self.mass
    }

    /// Body load `∫ ρ₀ N_a g dV` on all dofs (clamped ones included).
    pub fn body_load(&self) -> &[f64] {
        &self.body_load
    }

    /// Internal force on all dofs and optionally the tangent values (free pattern); returns
    /// the strain energy \[J/m\].
    pub fn internal_force(
        &self,
        u_full: &[f64],
        f_full: &mut [f64],
        tangent: Option<&mut [f64]>,
    ) -> f64 {
        self.assembler
            .internal_force(&self.material, u_full, f_full, tangent)
    }

    /// Displacement of point A `(u_x, u_y)` \[m\] from a full displacement vector.
    pub fn point_a(&self, u_full: &[f64]) -> [f64; 2] {
        let a = self.mesh.point_a;
        [u_full[2 * a], u_full[2 * a + 1]]
    }

    /// Nodal Cauchy stress `(σ₁₁, σ₂₂, σ₁₂, σ₃₃)` \[Pa\] averaged over the elements that share
    /// each node; `F` is evaluated at the node inside each element.
    #[allow(non_snake_case)]
    pub fn nodal_cauchy_stress(&self, u_full: &[f64]) -> Vec<[f64; 4]> {
        let mut sum = vec![[0.0; 4]; self.mesh.n_nodes()];
        let mut count = vec![0u32; self.mesh.n_nodes()];
        for (e, nodes) in self.mesh.elements.iter().enumerate() {
            let coords = self.mesh.element_coords(e);
            let u: [[f64; 2]; q2::NODES] =
                std::array::from_fn(|a| [u_full[2 * nodes[a]], u_full[2 * nodes[a] + 1]]);
            for (a, &node) in nodes.iter().enumerate() {
                let (grad, _) = crate::assembly::reference_gradients(&coords, q2::NODE_COORDS[a]);
                let F: Matrix2<f64> = crate::assembly::deformation_gradient(&u, &grad);
                let (sigma, s33) = cauchy_stress(&self.material, &F);
                let s = &mut sum[node];
                s[0] += sigma[(0, 0)];
                s[1] += sigma[(1, 1)];
                s[2] += sigma[(0, 1)];
                s[3] += s33;
                count[node] += 1;
            }
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| s.map(|v| v / c as f64))
            .collect()
    }

    /// Von Mises stress per node from [`Self::nodal_cauchy_stress`] output \[Pa\].
    pub fn von_mises(stress: &[[f64; 4]]) -> Vec<f64> {
        stress
            .iter()
            .map(|s| von_mises(&Matrix2::new(s[0], s[2], s[2], s[1]), s[3]))
            .collect()
    }
}
