//! Conversion of an `fsi-cases` [`Case`] into the parameter structs of this crate.
//!
//! | case key | parameter |
//! |---|---|
//! | `cylinder.centre`, `cylinder.radius`, `plate.length`, `plate.thickness`, `plate.offset` | [`PlateGeometry`] |
//! | `solid.fem.nx`, `solid.fem.ny` | [`MeshParams`] |
//! | `solid.density`, `solid.gravity`, `solid.shear_modulus` or `solid.youngs_modulus`, `solid.poisson_ratio` | [`SolidParams`] |
//! | `solid.fem.newton_rtol`, `solid.fem.newton_max_iter` | [`NewtonParams`] (`du_rtol`, `max_cutbacks` keep their defaults) |
//! | `solid.load_steps` | [`StaticParams`] |
//! | `solid.time_step`, `solid.rho_inf` | [`TimeParams`] |

use fsi_cases::{Case, PlateModel as CasePlateModel, SolidModel};

use crate::error::FemError;
use crate::material::StVenantKirchhoff;
use crate::params::{
    FemParams, MeshParams, NewtonParams, PlateGeometry, SolidParams, StaticParams, TimeParams,
};

/// Why a case cannot be run by the FEM plate.
#[derive(Debug, thiserror::Error)]
pub enum CaseConversionError {
    /// The case has no `[plate]`, `[cylinder]` or `[solid]` table.
    #[error("case {case}: the FEM plate needs a [{table}] table")]
    Missing {
        /// Case name.
        case: String,
        /// The missing table.
        table: &'static str,
    },
    /// The plate is rigid or `solid.model` is not `"fem"`.
    #[error("case {case}: {what}, so there is nothing for the FEM plate to solve")]
    NotFem {
        /// Case name.
        case: String,
        /// What the case says instead.
        what: &'static str,
    },
    /// A converted parameter is out of range.
    #[error("case {case}: {source}")]
    Invalid {
        /// Case name.
        case: String,
        /// The parameter error.
        source: FemError,
    },
}

impl FemParams {
    /// All parameters of the FEM plate from a case (validated).
    pub fn from_case(case: &Case) -> Result<Self, CaseConversionError> {
        let missing = |table| CaseConversionError::Missing {
            case: case.name.clone(),
            table,
        };
        let plate = case.plate.as_ref().ok_or_else(|| missing("plate"))?;
        let cylinder = case.cylinder.as_ref().ok_or_else(|| missing("cylinder"))?;
        let solid = case.solid.as_ref().ok_or_else(|| missing("solid"))?;
        let not_fem = |what| CaseConversionError::NotFem {
            case: case.name.clone(),
            what,
        };
        if plate.model != CasePlateModel::Elastic {
            return Err(not_fem("plate.model is \"rigid\""));
        }
        if solid.model != SolidModel::Fem {
            return Err(not_fem("solid.model is \"sph\""));
        }
        let elastic = solid.elastic();
        let params = FemParams {
            geometry: PlateGeometry {
                cylinder_center: cylinder.centre,
                cylinder_radius: cylinder.radius,
                length: plate.length,
                thickness: plate.thickness,
                offset: plate.offset,
            },
            mesh: MeshParams::new(solid.fem.nx, solid.fem.ny),
            solid: SolidParams {
                density: solid.density,
                gravity: solid.gravity,
                material: StVenantKirchhoff {
                    lambda: elastic.lambda,
                    mu: elastic.shear_modulus,
                },
            },
            newton: NewtonParams {
                rtol: solid.fem.newton_rtol,
                max_iter: solid.fem.newton_max_iter,
                ..NewtonParams::default()
            },
            statics: StaticParams {
                load_steps: solid.load_steps,
            },
            time: TimeParams {
                dt: solid.time_step,
                rho_inf: solid.rho_inf,
            },
        };
        params
            .validate()
            .map_err(|source| CaseConversionError::Invalid {
                case: case.name.clone(),
                source,
            })?;
        Ok(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fsi_cases::bundled_case_path;

    fn load(stem: &str, overrides: &[&str]) -> Case {
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Case::load(&bundled_case_path(stem), &overrides).unwrap()
    }

    #[test]
    fn benchmark_cases_convert_to_the_benchmark_parameters() {
        for (stem, expected) in [
            ("csm1", FemParams::csm1()),
            ("csm2", FemParams::csm2()),
            ("csm3", FemParams::csm3()),
        ] {
            let p = FemParams::from_case(&load(stem, &[])).unwrap();
            assert_eq!(p.geometry, expected.geometry, "{stem}");
            assert_eq!(p.mesh, expected.mesh, "{stem}");
            assert_eq!(p.solid.density, expected.solid.density);
            assert_eq!(p.solid.gravity, expected.solid.gravity);
            let (m, e) = (p.solid.material, expected.solid.material);
            assert!(
                (m.mu - e.mu).abs() < 1e-9 * e.mu && (m.lambda - e.lambda).abs() < 1e-9 * e.lambda
            );
            assert_eq!(p.time, expected.time, "{stem}");
            assert_eq!(p.statics, expected.statics);
            assert_eq!(p.newton, expected.newton);
        }
        let fsi2 = FemParams::from_case(&load("fsi2", &[])).unwrap();
        assert_eq!(fsi2.solid.density, 10_000.0);
        assert_eq!(fsi2.solid.gravity, [0.0, 0.0]);
    }

    #[test]
    fn overrides_reach_the_parameters() {
        let p = FemParams::from_case(&load(
            "csm3",
            &[
                "solid.fem.nx=20",
                "solid.rho_inf=0.8",
                "solid.time_step=0.01",
            ],
        ))
        .unwrap();
        assert_eq!(p.mesh, MeshParams::new(20, 2));
        assert_eq!(p.time.rho_inf, 0.8);
        assert_eq!(p.time.dt, 0.01);
    }

    #[test]
    fn cases_without_an_fem_plate_are_rejected() {
        let err = FemParams::from_case(&load("cfd1", &[])).unwrap_err();
        assert!(
            matches!(
                err,
                CaseConversionError::NotFem { .. } | CaseConversionError::Missing { .. }
            ),
            "{err}"
        );
        let err = FemParams::from_case(&load("csm1", &["solid.model=\"sph\""])).unwrap_err();
        assert!(err.to_string().contains("sph"), "{err}");
    }
}
