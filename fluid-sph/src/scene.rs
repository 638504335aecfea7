//! Initial particle sets: fluid on a Cartesian lattice, dummy wall particles for the channel
//! walls (Adami et al. 2012 layers), concentric rings for the cylinder (as Marrone et al. 2013
//! place body particles) and a lattice filling the plate.

use crate::SphError;
use crate::geometry::{BodyMotion, ChannelEnds, ChannelGeometry, ParabolicInflow, Shape};
use crate::params::{FluidParams, WallExtrapolation};
use serde::Serialize;

/// Role of a moving particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum ParticleKind {
    /// Ordinary fluid particle.
    Fluid = 0,
    /// Inflow buffer: prescribed velocity, density extrapolated from the fluid.
    Inflow = 1,
    /// Outflow buffer: velocity extrapolated from the fluid, p = 0.
    Outflow = 2,
}

/// What a boundary body is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyInfo {
    /// Name ("walls", "cylinder", "plate", …).
    pub name: String,
    /// Fixed or driven from outside.
    pub motion: BodyMotion,
    /// Whether the force on it is accumulated (bodies, not channel walls).
    pub track_force: bool,
}

/// Which wall of [`Scene::annulus`] is driven from outside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnnulusWall {
    /// The inner cylinder.
    Inner,
    /// The outer cylinder.
    Outer,
}

/// Open boundaries of a channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OpenBoundary {
    /// Inflow interface x \[m\].
    pub inlet_x: f64,
    /// Outflow interface x \[m\].
    pub outlet_x: f64,
    /// Buffer length (layers × Δx) \[m\].
    pub buffer_length: f64,
    /// Prescribed inflow.
    pub inflow: ParabolicInflow,
}

/// Where fluid particles may be (for the blow-up check: leaving through a wall).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Confinement {
    /// Wall surfaces in y (bottom, top) \[m\].
    pub y: (f64, f64),
    /// Wall surfaces in x, for closed boxes \[m\].
    pub x: Option<(f64, f64)>,
    /// Fixed solid regions.
    pub obstacles: Vec<Shape>,
}

/// Everything the solver needs to start.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Particle spacing Δx \[m\].
    pub dx: f64,
    /// Lower-left corner of the particle box \[m\].
    pub box_origin: [f64; 2],
    /// Extent of the particle box \[m\].
    pub box_extent: [f64; 2],
    /// Periodic in x with period `box_extent[0]`.
    pub periodic_x: bool,
    /// Moving particles: positions \[m\].
    pub pos: Vec<[f64; 2]>,
    /// Velocities [m/s].
    pub vel: Vec<[f64; 2]>,
    /// Densities [kg/m³].
    pub rho: Vec<f64>,
    /// Kinds.
    pub kind: Vec<ParticleKind>,
    /// Boundary particles: positions \[m\].
    pub wall_pos: Vec<[f64; 2]>,
    /// Boundary particle volumes \[m²\].
    pub wall_volume: Vec<f64>,
    /// Body of each boundary particle (index into `bodies`); bodies are contiguous.
    pub wall_body: Vec<u16>,
    /// Bodies.
    pub bodies: Vec<BodyInfo>,
    /// Open boundaries, if any.
    pub open: Option<OpenBoundary>,
    /// Confinement for the escape check.
    pub confinement: Confinement,
}

fn lattice(i: i64, dx: f64) -> f64 {
    (i as f64 + 0.5) * dx
}

impl Scene {
    fn empty(dx: f64) -> Self {
        Self {
            dx,
            box_origin: [0.0; 2],
            box_extent: [0.0; 2],
            periodic_x: false,
            pos: vec![],
            vel: vec![],
            rho: vec![],
            kind: vec![],
            wall_pos: vec![],
            wall_volume: vec![],
            wall_body: vec![],
            bodies: vec![],
            open: None,
            confinement: Confinement {
                y: (0.0, 0.0),
                x: None,
                obstacles: vec![],
            },
        }
    }

    fn push_fluid(&mut self, p: [f64; 2], rho: f64, kind: ParticleKind) {
        self.pos.push(p);
        self.vel.push([0.0; 2]);
        self.rho.push(rho);
        self.kind.push(kind);
    }

    fn add_body(&mut self, name: &str, motion: BodyMotion, track_force: bool) -> u16 {
        self.bodies.push(BodyInfo {
            name: name.to_string(),
            motion,
            track_force,
        });
        (self.bodies.len() - 1) as u16
    }

    fn push_wall(&mut self, p: [f64; 2], volume: f64, body: u16) {
        self.wall_pos.push(p);
        self.wall_volume.push(volume);
        self.wall_body.push(body);
    }

    /// Concentric rings of boundary particles for `body` on the side `side` (−1 inside, +1
    /// outside) of the circle (`centre`, `radius`), at radii radius + side (k + ½) Δx for
    /// k < `layers` (inside: while the radius exceeds Δx/4), ⌊2πr/Δx⌉ particles each, every
    /// other ring offset by half a spacing, volume r dφ Δx (as Marrone et al. 2013 place body
    /// particles).
    fn push_rings(&mut self, centre: [f64; 2], radius: f64, side: f64, layers: usize, body: u16) {
        let dx = self.dx;
        for k in 0..layers {
            let r = radius + side * (k as f64 + 0.5) * dx;
            if r <= 0.25 * dx {
                break;
            }
            let n = ((2.0 * std::f64::consts::PI * r / dx).round() as usize).max(1);
            let dphi = 2.0 * std::f64::consts::PI / n as f64;
            let vol = r * dphi * dx;
            for m in 0..n {
                let phi = (m as f64 + 0.5 * (k % 2) as f64) * dphi;
                self.push_wall(
                    [centre[0] + r * phi.cos(), centre[1] + r * phi.sin()],
                    vol,
                    body,
                );
            }
        }
    }

    /// Fluid at rest between two concentric cylinders of radii `r1` < `r2` (a Couette cell),
    /// centred in the particle box, for tests of curved no-slip walls: the fluid on the
    /// lattice where both walls are at least Δx/2 away, the walls as rings of boundary
    /// particles (the inner one inside r1, as the channel's cylinder, the
    /// outer one outside r2), bodies `"outer"` (index 0) and `"inner"` (1), the `driven` one
    /// [`BodyMotion::Driven`], the other fixed, both with their force tracked.
    pub fn annulus(
        r1: f64,
        r2: f64,
        driven: AnnulusWall,
        params: &FluidParams,
    ) -> Result<Self, SphError> {
        params.validate()?;
        let dx = params.dx;
        if !(r1 > 0.0 && r2 > r1 + 3.0 * dx) {
            return Err(SphError::Setup(format!(
                "annulus radii {r1} and {r2} m need 0 < r1 and r2 > r1 + 3 Δx (Δx = {dx} m)"
            )));
        }
        let layers = params.wall_layers();
        let margin = (layers as f64 + 1.0) * dx;
        let n_box = ((2.0 * (r2 + margin)) / dx).ceil() as i64;
        let half = 0.5 * n_box as f64 * dx;
        let c = [half, half];
        let mut s = Scene::empty(dx);
        s.box_extent = [n_box as f64 * dx, n_box as f64 * dx];
        let tol = 0.5 * dx * (1.0 - 1e-9);
        for i in 0..n_box {
            for j in 0..n_box {
                let p = [lattice(i, dx), lattice(j, dx)];
                let r = (p[0] - c[0]).hypot(p[1] - c[1]);
                if r - r1 >= tol && r2 - r >= tol {
                    s.push_fluid(p, params.rho0, ParticleKind::Fluid);
                }
            }
        }
        let motion = |wall| {
            if driven == wall {
                BodyMotion::Driven
            } else {
                BodyMotion::Fixed
            }
        };
        let outer = s.add_body("outer", motion(AnnulusWall::Outer), true);
        s.push_rings(c, r2, 1.0, layers, outer);
        let inner = s.add_body("inner", motion(AnnulusWall::Inner), true);
        s.push_rings(c, r1, -1.0, layers, inner);
        s.confinement = Confinement {
            y: (c[1] - r2, c[1] + r2),
            x: Some((c[0] - r2, c[0] + r2)),
            obstacles: vec![
                Shape::Disc {
                    centre: c,
                    radius: r1,
                },
                Shape::Exterior {
                    centre: c,
                    radius: r2,
                },
            ],
        };
        Ok(s)
    }

    /// Number of fluid particles.
    pub fn fluid_count(&self) -> usize {
        self.kind
            .iter()
            .filter(|&&k| k == ParticleKind::Fluid)
            .count()
    }

    /// A channel with optional cylinder and plate. Walls have ⌈2h/Δx⌉ layers; open ends get
    /// inflow/outflow buffers. Fails when the plate is so thin that the kernel support reaches
    /// across it (2h ≥ t + Δx, `notes/sph.md` §C.5) or the lattice does not fit the channel.
    pub fn channel(geom: &ChannelGeometry, params: &FluidParams) -> Result<Self, SphError> {
        params.validate()?;
        let dx = params.dx;
        let (len, hgt) = (geom.length, geom.height);
        let nxf = (len / dx).round() as i64;
        let nyf = (hgt / dx).round() as i64;
        if nxf < 3 || nyf < 3 {
            return Err(SphError::Setup(format!(
                "channel {len} × {hgt} m is too small for Δx = {dx}"
            )));
        }
        if ((nyf as f64) * dx - hgt).abs() > 1e-6 * hgt {
            return Err(SphError::Setup(format!(
                "channel height {hgt} m is not a multiple of Δx = {dx} m"
            )));
        }
        let h = params.h();
        let nw = params.wall_layers() as i64;
        let mut s = Scene::empty(dx);
        let rho0 = params.rho0;

        let mut obstacles = Vec::new();
        if let Some(c) = geom.cylinder {
            obstacles.push(Shape::Disc {
                centre: c.centre,
                radius: c.radius,
            });
        }
        if let Some(p) = geom.plate {
            if geom.cylinder.is_none() {
                return Err(SphError::Setup("a plate needs the cylinder".into()));
            }
            if 2.0 * h >= p.thickness + dx {
                return Err(SphError::Setup(format!(
                    "kernel support 2h = {:.4} m reaches across the plate (t + Δx = {:.4} m); \
                     lower h/Δx or refine Δx",
                    2.0 * h,
                    p.thickness + dx
                )));
            }
            if params.wall_extrapolation == WallExtrapolation::Shepard
                && let Some(Shape::Rect { min, max }) = geom.plate_rect()
            {
                // the plate's dummy rows y_j = (j + ½)Δx: the innermost one, m = min_j
                // max(y_j − y_min, y_max − y_j) from the farther face, must stay beyond the
                // support of fluid a quarter spacing off that face
                let m = ((min[1] / dx).floor() as i64..(max[1] / dx).ceil() as i64)
                    .map(|j| lattice(j, dx))
                    .filter(|&y| y > min[1] && y < max[1])
                    .map(|y| (y - min[1]).max(max[1] - y))
                    .fold(f64::INFINITY, f64::min);
                if m + 0.25 * dx < 2.0 * h {
                    return Err(SphError::Setup(format!(
                        "wall_extrapolation = shepard averages each dummy particle over the fluid \
                         within 2h = {:.4} m; the plate's innermost dummy row is {:.4} m from its \
                         farther face, so it would average the fluid of both sides (needs \
                         2h ≤ that + Δx/4); refine Δx, lower h/Δx or use the pairwise \
                         extrapolation",
                        2.0 * h,
                        m
                    )));
                }
            }
            if let Some(r) = geom.plate_rect() {
                obstacles.push(r);
            }
        }
        let solid_distance = |p: [f64; 2]| {
            obstacles
                .iter()
                .map(|o| o.signed_distance(p))
                .fold(f64::INFINITY, f64::min)
        };

        // x-extent of the moving particles and walls
        let (nb, x_lo, x_hi) = match geom.ends {
            ChannelEnds::Open(_) => {
                let nb = params.buffer_layers() as i64;
                (nb, -nb - nw, nxf + nb + nw)
            }
            ChannelEnds::Periodic => (0, 0, nxf),
            ChannelEnds::Closed => (0, -nw, nxf + nw),
        };

        // fluid
        for i in 0..nxf {
            for j in 0..nyf {
                let p = [lattice(i, dx), lattice(j, dx)];
                if solid_distance(p) >= 0.5 * dx * (1.0 - 1e-9) {
                    s.push_fluid(p, rho0, ParticleKind::Fluid);
                }
            }
        }
        // buffers
        if let ChannelEnds::Open(inflow) = geom.ends {
            for i in 0..nb {
                for j in 0..nyf {
                    s.push_fluid(
                        [lattice(-1 - i, dx), lattice(j, dx)],
                        rho0,
                        ParticleKind::Inflow,
                    );
                    s.push_fluid(
                        [lattice(nxf + i, dx), lattice(j, dx)],
                        rho0,
                        ParticleKind::Outflow,
                    );
                }
            }
            s.open = Some(OpenBoundary {
                inlet_x: 0.0,
                outlet_x: nxf as f64 * dx,
                buffer_length: nb as f64 * dx,
                inflow,
            });
        }

        // channel walls
        let walls = s.add_body("walls", BodyMotion::Fixed, false);
        for i in x_lo..x_hi {
            for k in 0..nw {
                s.push_wall([lattice(i, dx), lattice(-1 - k, dx)], dx * dx, walls);
                s.push_wall([lattice(i, dx), lattice(nyf + k, dx)], dx * dx, walls);
            }
        }
        if geom.ends == ChannelEnds::Closed {
            for j in 0..nyf {
                for k in 0..nw {
                    s.push_wall([lattice(-1 - k, dx), lattice(j, dx)], dx * dx, walls);
                    s.push_wall([lattice(nxf + k, dx), lattice(j, dx)], dx * dx, walls);
                }
            }
        }
        // cylinder: concentric rings inside the surface
        if let Some(c) = geom.cylinder {
            let body = s.add_body("cylinder", BodyMotion::Fixed, true);
            s.push_rings(c.centre, c.radius, -1.0, nw as usize, body);
        }
        // plate: lattice points inside the plate rectangle and outside the disc
        if let (Some(c), Some(p), Some(Shape::Rect { min, max })) =
            (geom.cylinder, geom.plate, geom.plate_rect())
        {
            let body = s.add_body("plate", p.motion, true);
            let disc = Shape::Disc {
                centre: c.centre,
                radius: c.radius,
            };
            let i0 = (min[0] / dx).floor() as i64;
            let i1 = (max[0] / dx).ceil() as i64;
            let j0 = (min[1] / dx).floor() as i64;
            let j1 = (max[1] / dx).ceil() as i64;
            let mut count = 0;
            for i in i0..i1 {
                for j in j0..j1 {
                    let q = [lattice(i, dx), lattice(j, dx)];
                    let inside = q[0] > min[0] && q[0] < max[0] && q[1] > min[1] && q[1] < max[1];
                    if inside && disc.signed_distance(q) >= 0.0 {
                        s.push_wall(q, dx * dx, body);
                        count += 1;
                    }
                }
            }
            if count == 0 {
                return Err(SphError::Setup(
                    "the plate holds no particle at this Δx".into(),
                ));
            }
        }

        let x_origin = match geom.ends {
            ChannelEnds::Periodic => 0.0,
            _ => x_lo as f64 * dx,
        };
        let x_extent = match geom.ends {
            ChannelEnds::Periodic => nxf as f64 * dx,
            _ => (x_hi - x_lo) as f64 * dx,
        };
        s.box_origin = [x_origin, -(nw as f64) * dx];
        s.box_extent = [x_extent, (nyf + 2 * nw) as f64 * dx];
        s.periodic_x = geom.ends == ChannelEnds::Periodic;
        s.confinement = Confinement {
            y: (0.0, nyf as f64 * dx),
            x: (geom.ends == ChannelEnds::Closed).then_some((0.0, nxf as f64 * dx)),
            obstacles: obstacles
                .into_iter()
                .filter(|_| geom.plate.map(|p| p.motion) != Some(BodyMotion::Driven))
                .collect(),
        };
        if let (Some(c), Some(p)) = (geom.cylinder, geom.plate)
            && p.motion == BodyMotion::Driven
        {
            s.confinement.obstacles = vec![Shape::Disc {
                centre: c.centre,
                radius: c.radius,
            }];
        }
        Ok(s)
    }

    /// Set a hydrostatic initial density ρ = ρ0 + ρ0 g·(x − x_top)/c0² … for gravity g = (0, −g)
    /// and a free level at y = `top` (pressure ρ0 g (top − y)).
    pub fn set_hydrostatic(&mut self, params: &FluidParams, top: f64) {
        let g = -params.gravity[1];
        for (p, rho) in self.pos.iter().zip(self.rho.iter_mut()) {
            let pressure = params.rho0 * g * (top - p[1]);
            *rho = params.rho0 + pressure / (params.sound_speed * params.sound_speed);
        }
    }
}
