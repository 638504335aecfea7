//! The TLSPH plate model: the particle lattice, the clamp, the volumes, the internal forces and
//! the explicit time-step limit.
//!
//! **Lattice.** `n = particles_across` rows through the thickness with the outer two rows on
//! the surfaces, spacing `Δx = t/(n − 1)` (TrixiParticles' CSM3 example; notes/sph.md §D:
//! otherwise the bending stiffness ∝ t³ is off by tens of per cent). Columns step back from the
//! tip (a column on the tip surface, so point A is a particle when n is odd). The plate is held
//! by particles in the (closed) cylinder ([`ClampModel`]): by default one clamped particle per
//! row **on** the arc, the lattice points closer than Δx/2 to the arc dropped, so that no
//! stencil straddles the clamp and the elastic part ends at the arc as in the FEM plate
//! ([`ClampModel::Arc`]); or the lattice continued `clamp_depth` supports into the disc with
//! the points inside held ([`ClampModel::Disc`], SPHinXsys' `FixBodyPartConstraint`). Free
//! particles come first in every array (`0..n_free`), column by column from the tip.
//!
//! **Volumes.** `V0 = Δx² w_i w_j`: along each row the trapezoidal weights of the actual
//! spacing (`½` on the tip and on the arc), through the thickness Simpson's weights
//! `[1, 4, 2, …, 4, 1]/3` ([`SurfaceVolumes`]). `Σ V0` is the plate area and the discrete energy
//! `Π = Σ_a ω_a Ψ(F_a)` (`ω_a = V_a`) integrates the bending energy density (∝ y²) exactly
//! through the thickness; masses `m_a = ρ0 V_a`.
//!
//! **Forces** (Bonet & Lok 1999; Vignjevic et al. 2006; notes/sph.md §D):
//!
//! ```text
//! Π = Σ_a ω_a Ψ(F_a),   F_a = I + Σ_b (u_b − u_a) ⊗ g_ab,   g_ab = V_b G_ab
//! f_a^int = −∂Π/∂x_a = ω_a P_a Σ_b g_ab − Σ_b ω_b P_b g_ba
//! f_a = f_a^int + f_a^HG + m_a g + f_a^ext
//! ```
//!
//! With `ω_a = V_a` and the Bonet–Lok `G_ab = L_a ∇_a W_ab` this is the familiar
//! `V_a Σ_b V_b (P_a L_a + P_b L_b) ∇_a W_ab`.
//!
//! **Time step.** `Δt ≤ cfl · Δx / c_p`, `c_p = √((λ + 2μ)/ρ0)`: the acoustic limit of
//! SPHinXsys' `AcousticTimeStep` and O'Connor & Rogers (2021), written on the spacing rather
//! than h; at h = 1.3 Δx the measured limit lies between cfl = 0.75 and 1.0
//! (`fluid-sph/docs/tlsph.md`).

use super::error::TlsphError;
use super::hourglass_control::GanzenmuellerHourglass;
use super::kernel_correction::CorrectedNeighbourhoods;
use super::mls_interface::MlsInterpolation;
use super::params::{ClampModel, SphSolidParams, SurfaceVolumes};
use super::st_venant_kirchhoff::{Material, StVenantKirchhoff};
use super::tensor2::{IDENTITY, Mat2};
use crate::kernel::Kernel;
use crate::wendland_c2::WendlandC2;
use rayon::prelude::*;

/// From this many particles on, the force passes run on the rayon pool. Measured with the
/// `tlsph_bench` example (fastest of 9 repeats, load average 14–16, `fluid-sph/docs/tlsph.md`):
/// the pool path is not slower than the plain loop even on one thread and two threads at
/// 355 particles (0.10 µs per particle-step against 0.12 µs for the plain loop; at 1269
/// particles 0.09 against 0.20 µs), so every plate of the benchmark (≥ 355 particles) uses it;
/// only tiny test lattices keep the plain loop. Both give bit-identical forces (each
/// particle's sum is formed in the same order).
pub const PARALLEL_MIN_PARTICLES: usize = 256;

/// Scratch arrays of a force evaluation: `F_a` and `ω_a P_a` of every particle.
#[derive(Debug, Clone, Default)]
pub struct ForceWorkspace {
    /// Deformation gradients `F_a`.
    pub deformation_gradient: Vec<Mat2>,
    /// First Piola–Kirchhoff stresses times the energy weights, `ω_a P_a` [N/m · m = N].
    pub weighted_stress: Vec<Mat2>,
}

/// How point A is read: the particle on it, or a moving-least-squares interpolation.
#[derive(Debug, Clone)]
enum PointProbe {
    Particle(usize),
    Interpolated(MlsInterpolation),
}

/// The plate: reference particles, neighbourhoods, material and limits.
#[derive(Debug, Clone)]
pub struct TlsphPlate<K: Kernel = WendlandC2, M: Material = StVenantKirchhoff> {
    params: SphSolidParams,
    kernel: K,
    material: M,
    spacing: f64,
    lattice: [usize; 2],
    x0: Vec<[f64; 2]>,
    volume: Vec<f64>,
    energy_weight: Vec<f64>,
    mass: Vec<f64>,
    n_free: usize,
    neighbourhoods: CorrectedNeighbourhoods,
    hourglass: Option<GanzenmuellerHourglass>,
    body_force: Vec<[f64; 2]>,
    point_a: PointProbe,
    bounds: [[f64; 2]; 2],
    dt_max: f64,
}

impl TlsphPlate<WendlandC2, StVenantKirchhoff> {
    /// The plate of `params` with the Wendland C2 kernel and St.Venant–Kirchhoff.
    pub fn new(params: &SphSolidParams) -> Result<Self, TlsphError> {
        params.validate()?;
        let kernel = WendlandC2::new(params.smoothing_length());
        let material = StVenantKirchhoff {
            lambda: params.material.lambda,
            mu: params.material.mu,
        };
        Self::with_kernel(params, kernel, material)
    }
}

impl<K: Kernel, M: Material> TlsphPlate<K, M> {
    /// The plate of `params` with another kernel or material (`kernel` sets h; the lattice is
    /// `params`').
    pub fn with_kernel(
        params: &SphSolidParams,
        kernel: K,
        material: M,
    ) -> Result<Self, TlsphError> {
        params.validate()?;
        let g = &params.geometry;
        let d = &params.discretisation;
        let n_rows = d.particles_across;
        let spacing = params.spacing();
        let support = kernel.support_radius();
        let y_bottom = g.centreline_y() - 0.5 * g.thickness;
        let y_top = g.centreline_y() + 0.5 * g.thickness;
        let x_tip = g.tip_x();
        let (free, clamped, n_cols) = match d.clamp {
            ClampModel::Disc => disc_lattice(params, support),
            ClampModel::Arc => arc_lattice(params),
        };
        let slack = 1e-9 * spacing;
        let n_free = free.len();
        let (x0, volume): (Vec<[f64; 2]>, Vec<f64>) = free.into_iter().chain(clamped).unzip();
        let energy_weight: Vec<f64> = (0..x0.len())
            .map(|a| {
                if a >= n_free && !d.clamped_energy {
                    0.0
                } else {
                    volume[a]
                }
            })
            .collect();
        let rho = params.material.density;
        let mass: Vec<f64> = volume.iter().map(|v| rho * v).collect();
        let neighbourhoods = CorrectedNeighbourhoods::new(&kernel, &x0, &volume, d.gradient)?;
        let hourglass = (params.hourglass.alpha > 0.0).then(|| {
            GanzenmuellerHourglass::new(
                &neighbourhoods,
                &volume,
                params.hourglass.alpha,
                params.material.youngs_modulus(),
            )
        });
        let gravity = params.material.gravity;
        let body_force = (0..x0.len())
            .map(|a| {
                if a < n_free {
                    [mass[a] * gravity[0], mass[a] * gravity[1]]
                } else {
                    [0.0; 2]
                }
            })
            .collect();
        let x_left = x0.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let bounds = [[x_left, y_bottom], [x_tip, y_top]];
        let a = g.point_a();
        let point_a = match (0..n_free)
            .find(|&i| (x0[i][0] - a[0]).abs() < slack && (x0[i][1] - a[1]).abs() < slack)
        {
            Some(i) => PointProbe::Particle(i),
            None => PointProbe::Interpolated(MlsInterpolation::new(
                &kernel,
                &x0,
                &volume,
                &[a],
                |_| true,
            )?),
        };
        let dt_max = params.time.cfl * spacing / params.material.wave_speed();
        Ok(Self {
            params: *params,
            kernel,
            material,
            spacing,
            lattice: [n_cols, n_rows],
            x0,
            volume,
            energy_weight,
            mass,
            n_free,
            neighbourhoods,
            hourglass,
            body_force,
            point_a,
            bounds,
            dt_max,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &SphSolidParams {
        &self.params
    }

    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }

    /// The material.
    pub fn material(&self) -> &M {
        &self.material
    }

    /// Particle spacing Δx \[m\].
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Lattice size `[columns, rows]` (clamped columns included).
    pub fn lattice(&self) -> [usize; 2] {
        self.lattice
    }

    /// All particles (free and clamped).
    pub fn n_particles(&self) -> usize {
        self.x0.len()
    }

    /// Free particles: indices `0..n_free`.
    pub fn n_free(&self) -> usize {
        self.n_free
    }

    /// Whether particle `a` is clamped.
    pub fn is_clamped(&self, a: usize) -> bool {
        a >= self.n_free
    }

    /// Reference positions `X_a` \[m\].
    pub fn reference_positions(&self) -> &[[f64; 2]] {
        &self.x0
    }

    /// Reference volumes `V_a` \[m²\].
    pub fn volumes(&self) -> &[f64] {
        &self.volume
    }

    /// Weights `ω_a` of the discrete energy `Π = Σ_a ω_a Ψ(F_a)` \[m²\].
    pub fn energy_weights(&self) -> &[f64] {
        &self.energy_weight
    }

    /// Masses `m_a = ρ0 V_a` [kg/m].
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Body forces `m_a g` [N/m] (zero on clamped particles).
    pub fn body_forces(&self) -> &[[f64; 2]] {
        &self.body_force
    }

    /// The fixed reference neighbourhoods with the corrected gradients.
    pub fn neighbourhoods(&self) -> &CorrectedNeighbourhoods {
        &self.neighbourhoods
    }

    /// Largest time step `cfl · Δx / c_p` \[s\].
    pub fn max_time_step(&self) -> f64 {
        self.dt_max
    }

    /// Whether the reference point `x` lies in the lattice's rectangle (slack 1e-9 t), the
    /// region the interface points may come from.
    pub fn contains(&self, x: [f64; 2]) -> bool {
        let s = 1e-9 * self.params.geometry.thickness;
        let [lo, hi] = self.bounds;
        x[0] >= lo[0] - s && x[0] <= hi[0] + s && x[1] >= lo[1] - s && x[1] <= hi[1] + s
    }

    /// A workspace sized for this plate.
    pub fn workspace(&self) -> ForceWorkspace {
        ForceWorkspace {
            deformation_gradient: vec![IDENTITY; self.n_particles()],
            weighted_stress: vec![[[0.0; 2]; 2]; self.n_particles()],
        }
    }

    /// `F_a` and `ω_a P_a` of particle `a` at displacements `u`.
    #[inline(always)]
    fn stress_of(&self, a: usize, u: &[[f64; 2]]) -> (Mat2, Mat2) {
        let f = self.neighbourhoods.deformation_gradient(a, u);
        let w = self.energy_weight[a];
        let wp = if w == 0.0 {
            [[0.0; 2]; 2]
        } else {
            let p = self.material.pk1(&f);
            [[w * p[0][0], w * p[0][1]], [w * p[1][0], w * p[1][1]]]
        };
        (f, wp)
    }

    /// Force on particle `a` from the stresses in `ws`: `ω_a P_a Σ_b g_ab − Σ_b ω_b P_b g_ba`
    /// plus the hourglass penalty.
    #[inline(always)]
    fn force_of(&self, a: usize, u: &[[f64; 2]], ws: &ForceWorkspace) -> [f64; 2] {
        let nb = &self.neighbourhoods;
        let p = &ws.weighted_stress;
        let (pa, sa) = (&p[a], nb.grad_sum(a));
        let mut s0 = pa[0][0] * sa[0] + pa[0][1] * sa[1];
        let mut s1 = pa[1][0] * sa[0] + pa[1][1] * sa[1];
        match &self.hourglass {
            None => {
                for k in nb.pairs(a) {
                    let pb = &p[nb.neighbour(k)];
                    let gb = nb.grad_ba(k);
                    s0 -= pb[0][0] * gb[0] + pb[0][1] * gb[1];
                    s1 -= pb[1][0] * gb[0] + pb[1][1] * gb[1];
                }
            }
            Some(hg) => {
                let (fa, ua) = (&ws.deformation_gradient[a], u[a]);
                for k in nb.pairs(a) {
                    let b = nb.neighbour(k);
                    let pb = &p[b];
                    let gb = nb.grad_ba(k);
                    s0 -= pb[0][0] * gb[0] + pb[0][1] * gb[1];
                    s1 -= pb[1][0] * gb[0] + pb[1][1] * gb[1];
                    let d0 = nb.x0_ab(k);
                    let u_ab = [ua[0] - u[b][0], ua[1] - u[b][1]];
                    let h = hg.pair_force(k, fa, &ws.deformation_gradient[b], d0, u_ab);
                    s0 += h[0];
                    s1 += h[1];
                }
            }
        }
        [s0, s1]
    }

    /// Fills `ws` with `F_a` and `ω_a P_a` at displacements `u` (in parallel from
    /// [`PARALLEL_MIN_PARTICLES`] particles on).
    pub fn evaluate_stress(&self, u: &[[f64; 2]], ws: &mut ForceWorkspace) {
        let n = self.n_particles();
        ws.deformation_gradient.resize(n, IDENTITY);
        ws.weighted_stress.resize(n, [[0.0; 2]; 2]);
        let run = |(a, (f, wp)): (usize, (&mut Mat2, &mut Mat2))| {
            (*f, *wp) = self.stress_of(a, u);
        };
        if n >= PARALLEL_MIN_PARTICLES {
            ws.deformation_gradient
                .par_iter_mut()
                .zip(ws.weighted_stress.par_iter_mut())
                .enumerate()
                .for_each(run);
        } else {
            ws.deformation_gradient
                .iter_mut()
                .zip(ws.weighted_stress.iter_mut())
                .enumerate()
                .for_each(run);
        }
    }

    /// Internal forces `f_a^int + f_a^HG` [N/m] of every particle (clamped ones included: their
    /// forces are the support reactions' opposite) at displacements `u`; `out` has
    /// `n_particles` entries and is overwritten.
    pub fn internal_forces(&self, u: &[[f64; 2]], ws: &mut ForceWorkspace, out: &mut [[f64; 2]]) {
        self.evaluate_stress(u, ws);
        let ws = &*ws;
        if out.len() >= PARALLEL_MIN_PARTICLES {
            out.par_iter_mut()
                .enumerate()
                .for_each(|(a, f)| *f = self.force_of(a, u, ws));
        } else {
            for (a, f) in out.iter_mut().enumerate() {
                *f = self.force_of(a, u, ws);
            }
        }
    }

    /// Discrete strain energy `Π = Σ_a ω_a Ψ(F_a)` [J/m] at displacements `u`.
    pub fn strain_energy(&self, u: &[[f64; 2]]) -> f64 {
        (0..self.n_particles())
            .map(|a| {
                self.energy_weight[a]
                    * self
                        .material
                        .energy_density(&self.neighbourhoods.deformation_gradient(a, u))
            })
            .sum()
    }

    /// Deformation gradient of particle `a` at displacements `u`.
    pub fn deformation_gradient(&self, a: usize, u: &[[f64; 2]]) -> Mat2 {
        self.neighbourhoods.deformation_gradient(a, u)
    }

    /// Cauchy stress `(σ_xx, σ_yy, σ_xy, σ_zz)` \[Pa\] of every particle at displacements `u`.
    pub fn cauchy_stresses(&self, u: &[[f64; 2]]) -> Vec<[f64; 4]> {
        (0..self.n_particles())
            .map(|a| {
                self.material
                    .cauchy(&self.neighbourhoods.deformation_gradient(a, u))
            })
            .collect()
    }

    /// Displacement of point A \[m\] from the particle displacements `u`.
    pub fn point_a_displacement(&self, u: &[[f64; 2]]) -> [f64; 2] {
        match &self.point_a {
            PointProbe::Particle(i) => u[*i],
            PointProbe::Interpolated(h) => {
                let mut out = [[0.0; 2]];
                h.interpolate(u, &mut out);
                out[0]
            }
        }
    }

    /// Euler–Bernoulli estimate of the first bending circular frequency of the clamped plate,
    /// `ω₁ = 1.8751² √(E′ t²/(12 ρ0 L⁴))`, `E′ = E/(1 − ν²)` (plane strain) [rad/s]
    /// (Turek–Hron CSM: 6.8 rad/s, 1.08 Hz against the measured 1.0995 Hz).
    pub fn first_bending_frequency(&self) -> f64 {
        let m = &self.params.material;
        let g = &self.params.geometry;
        let nu = m.poisson_ratio();
        let e_plane = m.youngs_modulus() / (1.0 - nu * nu);
        1.875_104_f64.powi(2)
            * (e_plane * g.thickness * g.thickness / (12.0 * m.density * g.length.powi(4))).sqrt()
    }
}

/// A particle: reference position [m] and volume [m²].
type Seed = ([f64; 2], f64);

/// Row weight `w_j` (in units of Δx) of row `j` of `n` through the thickness.
fn row_weight(rule: SurfaceVolumes, j: usize, n: usize) -> f64 {
    let surface = j == 0 || j + 1 == n;
    match rule {
        SurfaceVolumes::Full => 1.0,
        SurfaceVolumes::Trapezoidal if surface => 0.5,
        SurfaceVolumes::Trapezoidal => 1.0,
        SurfaceVolumes::Simpson if surface => 1.0 / 3.0,
        SurfaceVolumes::Simpson if j % 2 == 1 => 4.0 / 3.0,
        SurfaceVolumes::Simpson => 2.0 / 3.0,
    }
}

/// Row `j`'s y [m].
fn row_y(params: &SphSolidParams, j: usize) -> f64 {
    let g = &params.geometry;
    let n = params.discretisation.particles_across;
    g.centreline_y() - 0.5 * g.thickness + g.thickness * j as f64 / (n - 1) as f64
}

/// [`ClampModel::Disc`]: the full lattice from the tip to `clamp_depth` supports behind the
/// arc; lattice points in the closed disc are clamped. Returns (free, clamped, columns).
fn disc_lattice(params: &SphSolidParams, support: f64) -> (Vec<Seed>, Vec<Seed>, usize) {
    let g = &params.geometry;
    let d = &params.discretisation;
    let dx = params.spacing();
    let reach = g.offset.abs() + 0.5 * g.thickness;
    let arc_min_x = g.cylinder_centre[0] + (g.cylinder_radius.powi(2) - reach * reach).sqrt();
    let x_tip = g.tip_x();
    let x_min = arc_min_x - d.clamp_depth * support;
    let n_cols = ((x_tip - x_min) / dx).floor() as usize + 1;
    let slack = 1e-9 * dx;
    let (mut free, mut clamped) = (Vec::new(), Vec::new());
    for i in 0..n_cols {
        let x = x_tip - i as f64 * dx;
        let wi = match (i, d.surface_volumes) {
            (_, SurfaceVolumes::Full) => 1.0,
            (0, _) => 0.5,
            _ => 1.0,
        };
        for j in 0..d.particles_across {
            let y = row_y(params, j);
            let p = (
                [x, y],
                wi * row_weight(d.surface_volumes, j, d.particles_across) * dx * dx,
            );
            if g.in_cylinder([x, y], slack) {
                clamped.push(p);
            } else {
                free.push(p);
            }
        }
    }
    (free, clamped, n_cols)
}

/// [`ClampModel::Arc`]: per row, lattice points from the tip back to at least `Δx/2` outside
/// the arc are free, and one clamped particle sits on the arc. Along each row the volumes are
/// the trapezoidal weights of the (then slightly irregular) spacing, so the elastic part ends
/// exactly at the arc. Returns (free, clamped, columns of the longest row).
fn arc_lattice(params: &SphSolidParams) -> (Vec<Seed>, Vec<Seed>, usize) {
    let g = &params.geometry;
    let d = &params.discretisation;
    let dx = params.spacing();
    let x_tip = g.tip_x();
    let n = d.particles_across;
    let mut rows: Vec<Vec<[f64; 2]>> = Vec::with_capacity(n);
    for j in 0..n {
        let y = row_y(params, j);
        let dy = y - g.cylinder_centre[1];
        let x_arc = g.cylinder_centre[0] + (g.cylinder_radius.powi(2) - dy * dy).max(0.0).sqrt();
        let mut row = Vec::new();
        let mut i = 0;
        loop {
            let x = x_tip - i as f64 * dx;
            if x - x_arc < 0.5 * dx * (1.0 - 1e-9) {
                break;
            }
            row.push([x, y]);
            i += 1;
        }
        row.push([x_arc, y]);
        rows.push(row);
    }
    // Free particles column by column from the tip (locality), then the arc.
    let n_cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let (mut free, mut clamped) = (Vec::new(), Vec::new());
    for i in 0..n_cols {
        for (j, row) in rows.iter().enumerate() {
            if i >= row.len() {
                continue;
            }
            let left = if i + 1 < row.len() {
                row[i + 1][0]
            } else {
                row[i][0]
            };
            let right = if i > 0 { row[i - 1][0] } else { row[i][0] };
            let wi = match d.surface_volumes {
                SurfaceVolumes::Full => 1.0,
                _ => 0.5 * (right - left) / dx,
            };
            let p = (row[i], wi * row_weight(d.surface_volumes, j, n) * dx * dx);
            if i + 1 == row.len() {
                clamped.push(p);
            } else {
                free.push(p);
            }
        }
    }
    (free, clamped, n_cols)
}
