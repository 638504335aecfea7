//! The human-readable resolved case, printed by `fsi check`.

use crate::format::{fmt_num, fmt_si, fmt_xy};
use crate::schema::{Analysis, Case, PlateModel, Scheme, SolidModel};

impl Case {
    /// The case with every default resolved, followed by its derived numbers (Re, ρs/ρf, E, μ,
    /// λ, point A, particle counts, time-step estimates). Plain ASCII apart from units.
    pub fn describe(&self) -> String {
        let d = self.derived();
        let mut s = String::new();
        let mut line = |text: String| {
            s.push_str(&text);
            s.push('\n');
        };
        let head = if self.description.is_empty() {
            format!("case {}", self.name)
        } else {
            format!("case {}: {}", self.name, self.description)
        };
        line(head);
        if !self.origin.is_empty() {
            line(format!("  from {}", self.origin));
        }
        line(format!("  kind: {}", d.kind));

        line("geometry".into());
        line(format!(
            "  channel   {} m x {} m",
            fmt_num(self.channel.length),
            fmt_num(self.channel.height)
        ));
        if let Some(c) = &self.cylinder {
            line(format!(
                "  cylinder  centre {} m, radius {} m (D = {} m), rigid",
                fmt_xy(c.centre),
                fmt_num(c.radius),
                fmt_num(2.0 * c.radius)
            ));
        }
        if let (Some(p), Some(g)) = (&self.plate, &d.plate) {
            let model = match p.model {
                PlateModel::Elastic => "elastic",
                PlateModel::Rigid => "rigid",
            };
            line(format!(
                "  plate     {model}, free length {} m, thickness {} m, offset {} m; root x = {} m, y in [{}, {}] m",
                fmt_num(p.length),
                fmt_num(p.thickness),
                fmt_num(p.offset),
                fmt_num(g.root_x),
                fmt_num(g.bottom_y),
                fmt_num(g.top_y)
            ));
        }
        if let Some(a) = d.point_a {
            line(format!(
                "  point A = {} m (plate tip, mid-thickness)",
                fmt_xy(a)
            ));
        }
        if let Some(b) = d.point_b {
            line(format!(
                "  point B = {} m (upstream end of the cylinder)",
                fmt_xy(b)
            ));
        }

        if let Some(f) = &self.fluid {
            line("fluid".into());
            line(format!(
                "  rho_f = {} kg/m^3, nu_f = {} m^2/s, U_mean = {} m/s (peak {} m/s, parabolic), ramp {} s",
                fmt_num(f.density),
                fmt_num(f.viscosity),
                fmt_num(f.mean_inflow),
                fmt_num(f.peak_inflow()),
                fmt_num(f.ramp_time)
            ));
            let c0_note = if f.sound_speed.is_some() {
                "given"
            } else {
                "default: 10 x peak inflow"
            };
            line(format!(
                "  dx = {} m, h = {} m (h/dx = {}), c0 = {} m/s ({c0_note}), delta = {}, CFL = {}, shifting {}",
                fmt_num(f.dx),
                fmt_num(f.smoothing_length()),
                fmt_num(f.h_over_dx),
                fmt_num(f.resolved_sound_speed()),
                fmt_num(f.density_diffusion),
                fmt_num(f.cfl),
                match (f.shifting, f.shifting_at_walls) {
                    (false, _) => "off",
                    (true, crate::ShiftingAtWalls::Full) => "on",
                    (true, crate::ShiftingAtWalls::Tangential) => "on (tangential at walls)",
                }
            ));
            match f.viscous_form {
                crate::ViscousForm::Morris => {}
                crate::ViscousForm::Monaghan => {
                    line("  viscous pair force: Monaghan (central) for every pair".into())
                }
                crate::ViscousForm::MonaghanWallPairs => line(
                    "  viscous pair force: Morris between fluid particles, Monaghan (central) at walls"
                        .into(),
                ),
            }
            match f.tensile_instability_control {
                crate::TensileInstabilityControl::Everywhere => {}
                crate::TensileInstabilityControl::AwayFromWalls => line(
                    "  tensile-instability control: away from walls only (symmetric beside walls)"
                        .into(),
                ),
                crate::TensileInstabilityControl::Off => {
                    line("  tensile-instability control: off".into())
                }
            }
            if f.background_pressure != 0.0 {
                line(format!(
                    "  background pressure p_b = {} Pa in the equation of state",
                    fmt_num(f.background_pressure)
                ));
            }
        }

        if let Some(sol) = &self.solid {
            let used = if d.scene.solid {
                ""
            } else {
                " (unused: the plate is rigid)"
            };
            line(format!("solid{used}"));
            let given = if sol.youngs_modulus.is_some() {
                "E given"
            } else {
                "mu_s given"
            };
            line(format!(
                "  St.Venant-Kirchhoff, plane strain: rho_s = {} kg/m^3, nu_s = {}, {given}; gravity {} m/s^2",
                fmt_num(sol.density),
                fmt_num(sol.poisson_ratio),
                fmt_xy(sol.gravity)
            ));
            match sol.model {
                SolidModel::Fem => line(format!(
                    "  model fem: {} x {} Q2 elements, Newton rtol {}, at most {} iterations",
                    sol.fem.nx,
                    sol.fem.ny,
                    fmt_num(sol.fem.newton_rtol),
                    sol.fem.newton_max_iter
                )),
                SolidModel::Sph => line(format!(
                    "  model sph: {} particles across the plate, interface velocity {}",
                    sol.sph.particles_across,
                    match sol.sph.interface_velocity {
                        crate::InterfaceVelocity::WindowMean => "window mean",
                        crate::InterfaceVelocity::EndOfWindow => "end of window",
                    }
                )),
            }
            match sol.analysis {
                Analysis::Static => {
                    line(format!("  analysis static, {} load steps", sol.load_steps))
                }
                Analysis::Dynamic if sol.model == SolidModel::Fem => line(format!(
                    "  analysis dynamic, generalized-alpha rho_inf = {}{}, standalone time step {} s",
                    fmt_num(sol.rho_inf),
                    if sol.rho_inf == 1.0 {
                        " (Newmark average acceleration)"
                    } else {
                        ""
                    },
                    fmt_num(sol.time_step)
                )),
                Analysis::Dynamic => line(format!(
                    "  analysis dynamic, standalone time step {} s",
                    fmt_num(sol.time_step)
                )),
            }
        }

        if let Some(c) = &self.coupling {
            let used = if d.kind == crate::CaseKind::Fsi {
                ""
            } else {
                " (unused: not an FSI case)"
            };
            line(format!("coupling{used}"));
            let scheme = match c.scheme {
                Scheme::Explicit => "explicit",
                Scheme::Constant => "constant relaxation",
                Scheme::Aitken => "aitken",
                Scheme::IqnIls => "iqn-ils",
            };
            let predictor = match c.predictor {
                crate::Predictor::Constant => "constant",
                crate::Predictor::Linear => "linear",
                crate::Predictor::Quadratic => "quadratic",
            };
            line(format!(
                "  {scheme}, window {} s, rel_tol {}, abs_tol {} m, at most {} iterations ({}), omega {}, predictor {predictor}",
                fmt_num(c.window),
                fmt_num(c.rel_tol),
                fmt_num(c.abs_tol),
                c.max_iterations,
                if c.strict {
                    "strict: hitting it is an error"
                } else {
                    "not strict: logged as unconverged"
                },
                fmt_num(c.omega)
            ));
        }

        line("run".into());
        line(format!(
            "  end_time {} s, VTK every {} s, probes every {} s, {} extra probe(s)",
            fmt_num(self.run.end_time),
            fmt_num(self.run.output_interval),
            fmt_num(self.run.probe_interval),
            self.run.probes.len()
        ));
        for p in &self.run.probes {
            line(format!("    {} at {} m", p.name, fmt_xy(p.at)));
        }

        line("derived".into());
        if let Some(re) = d.reynolds {
            line(format!("  Re = {}  (U_mean D / nu_f)", fmt_num(re)));
        }
        if let Some(beta) = d.density_ratio {
            line(format!("  rho_s/rho_f = {}", fmt_num(beta)));
        }
        if let Some(m) = d.elastic {
            line(format!("  E = {}", fmt_si(m.youngs_modulus, "Pa")));
            line(format!(
                "  mu = {}  (shear modulus)",
                fmt_si(m.shear_modulus, "Pa")
            ));
            line(format!("  lambda = {}  (Lame)", fmt_si(m.lambda, "Pa")));
        }
        if let Some(ae) = d.aeroelastic {
            line(format!("  Ae = E/(rho_f U_mean^2) = {}", fmt_num(ae)));
        }
        if let Some(mach) = d.mach {
            line(format!("  Mach = U_peak/c0 = {}", fmt_num(mach)));
        }
        if let Some(n) = d.plate_spacings {
            line(format!("  plate thickness / dx = {}", fmt_num(n)));
        }
        if let Some(n) = d.fluid_particles {
            line(format!(
                "  fluid particles ~ {n} (without walls and buffers)"
            ));
        }
        if let (Some(a), Some(v)) = (d.dt_acoustic, d.dt_viscous) {
            line(format!(
                "  dt acoustic = CFL h/c0 = {} s, dt viscous = 0.125 h^2/nu = {} s",
                fmt_num(a),
                fmt_num(v)
            ));
        }
        if let Some(n) = d.fluid_steps {
            line(format!("  fluid steps ~ {n}"));
        }
        if let Some(n) = d.solid_dofs {
            line(format!("  solid dofs = {n} (Q2, 2 (2nx+1)(2ny+1))"));
        }
        if let Some(n) = d.solid_particles {
            line(format!("  solid particles ~ {n} (free part of the plate)"));
        }
        if let Some(c) = d.solid_wave_speed {
            line(format!("  solid P-wave speed = {} m/s", fmt_num(c)));
        }
        if let Some(n) = d.coupling_windows {
            line(format!("  coupling windows = {n}"));
        }
        s
    }
}
