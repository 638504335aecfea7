//! Fluid parameters and geometry from a case file (fsi-cases).

use crate::SphError;
use crate::geometry::{BodyMotion, ChannelEnds, ChannelGeometry, Cylinder, ParabolicInflow, Plate};
use crate::params::{DensityDiffusion, FluidParams, ViscousForm};
use fsi_cases::{Case, PlateModel};

/// The channel, cylinder and plate of a case, with the inflow of its `[fluid]` table. An elastic
/// plate becomes a driven body (its kinematics come from the structural solver); a rigid plate
/// is fixed. A mean inflow of 0 closes the channel ends with walls.
pub fn geometry_from_case(case: &Case) -> Result<ChannelGeometry, SphError> {
    let fluid = case
        .fluid
        .as_ref()
        .ok_or_else(|| SphError::Setup(format!("case {} has no [fluid] table", case.name)))?;
    let cylinder = case.cylinder.as_ref().map(|c| Cylinder {
        centre: c.centre,
        radius: c.radius,
    });
    let plate = case.plate.as_ref().map(|p| Plate {
        length: p.length,
        thickness: p.thickness,
        y_offset: p.offset,
        motion: match p.model {
            PlateModel::Rigid => BodyMotion::Fixed,
            _ => BodyMotion::Driven,
        },
    });
    let ends = if fluid.mean_inflow > 0.0 {
        ChannelEnds::Open(ParabolicInflow {
            mean: fluid.mean_inflow,
            y0: 0.0,
            height: case.channel.height,
            ramp_time: fluid.ramp_time,
        })
    } else {
        ChannelEnds::Closed
    };
    Ok(ChannelGeometry {
        length: case.channel.length,
        height: case.channel.height,
        cylinder,
        plate,
        ends,
    })
}

/// Fluid parameters of a case: ρ0, ν, Δx, h/Δx, c0 (the case's resolved sound speed, default
/// 10 × the peak inflow), δ (0 = no diffusion), shifting on/off, and the case's `cfl` as the
/// acoustic Courant number of Δt = cfl · h/(c0 + |v|max). U_ref for shifting is the peak
/// inflow 1.5 Ū (or c0/10 without inflow). All other knobs keep their [`FluidParams`] defaults.
pub fn params_from_case(case: &Case) -> Result<FluidParams, SphError> {
    let f = case
        .fluid
        .as_ref()
        .ok_or_else(|| SphError::Setup(format!("case {} has no [fluid] table", case.name)))?;
    let c0 = f.resolved_sound_speed();
    let peak = f.peak_inflow();
    let mut p = FluidParams {
        rho0: f.density,
        nu: f.viscosity,
        dx: f.dx,
        h_over_dx: f.h_over_dx,
        sound_speed: c0,
        u_ref: if peak > 0.0 { peak } else { 0.1 * c0 },
        cfl_acoustic: f.cfl,
        background_pressure: f.background_pressure,
        density_diffusion: if f.density_diffusion > 0.0 {
            DensityDiffusion::MolteniColagrossi {
                delta: f.density_diffusion,
            }
        } else {
            DensityDiffusion::None
        },
        ..FluidParams::default()
    };
    p.viscous_form = match f.viscous_form {
        fsi_cases::ViscousForm::Morris => ViscousForm::Morris,
        fsi_cases::ViscousForm::Monaghan => ViscousForm::Monaghan,
        fsi_cases::ViscousForm::MonaghanWallPairs => ViscousForm::MonaghanWallPairs,
    };
    (p.tensile_instability_control, p.tic_beside_walls) = match f.tensile_instability_control {
        fsi_cases::TensileInstabilityControl::Everywhere => (true, true),
        fsi_cases::TensileInstabilityControl::AwayFromWalls => (true, false),
        fsi_cases::TensileInstabilityControl::Off => (false, true),
    };
    if !f.shifting {
        p.shifting = None;
    } else if let Some(s) = p.shifting.as_mut() {
        s.tangential_at_walls = f.shifting_at_walls == fsi_cases::ShiftingAtWalls::Tangential;
    }
    p.validate()?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `fluid.tensile_instability_control` reaches the fluid parameters; a value it does not
    /// know is refused with the key named.
    #[test]
    fn tensile_instability_control_reaches_the_fluid_parameters() {
        let path = fsi_cases::bundled_case_path("fsi2");
        let load = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            fsi_cases::Case::load(&path, &sets).map(|case| {
                let p = params_from_case(&case).unwrap();
                (p.tensile_instability_control, p.tic_beside_walls)
            })
        };
        assert_eq!(load(&[]).unwrap(), (true, true));
        let key = "fluid.tensile_instability_control";
        assert_eq!(
            load(&[&format!("{key}=away_from_walls")]).unwrap(),
            (true, false)
        );
        assert_eq!(load(&[&format!("{key}=off")]).unwrap(), (false, true));
        let err = load(&[&format!("{key}=sometimes")])
            .unwrap_err()
            .to_string();
        assert!(err.contains("tensile_instability_control"), "{err}");
    }

    /// `fluid.shifting_at_walls` reaches the shifting parameters; `shifting = false` still
    /// switches the shifting off whatever it says.
    #[test]
    fn shifting_at_walls_reaches_the_shifting_parameters() {
        let path = fsi_cases::bundled_case_path("cfd2");
        let tangential = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let case = fsi_cases::Case::load(&path, &sets).unwrap();
            params_from_case(&case)
                .unwrap()
                .shifting
                .map(|s| s.tangential_at_walls)
        };
        assert_eq!(tangential(&[]), Some(false));
        assert_eq!(
            tangential(&["fluid.shifting_at_walls=tangential"]),
            Some(true)
        );
        assert_eq!(
            tangential(&["fluid.shifting_at_walls=tangential", "fluid.shifting=false"]),
            None
        );
    }

    /// `fluid.background_pressure` reaches the fluid parameters; 0 by default; a value beyond
    /// ρ c0² is refused naming the key.
    #[test]
    fn background_pressure_reaches_the_fluid_parameters() {
        let path = fsi_cases::bundled_case_path("fsi2");
        let load = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            fsi_cases::Case::load(&path, &sets)
        };
        let p_b = |sets: &[&str]| {
            params_from_case(&load(sets).unwrap())
                .unwrap()
                .background_pressure
        };
        assert_eq!(p_b(&[]), 0.0);
        assert_eq!(p_b(&["fluid.background_pressure=5000"]), 5000.0);
        // c0 = 15 m/s in FSI2: ρ c0² = 225 000 Pa
        let err = load(&["fluid.background_pressure=300000"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("fluid.background_pressure"), "{err}");
        let err = load(&["fluid.background_pressure=-1"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("fluid.background_pressure"), "{err}");
    }

    /// `fluid.viscous_form` reaches the fluid parameters; Morris' form is the default.
    #[test]
    fn viscous_form_reaches_the_fluid_parameters() {
        let path = fsi_cases::bundled_case_path("cfd2");
        let form = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let case = fsi_cases::Case::load(&path, &sets).unwrap();
            params_from_case(&case).unwrap().viscous_form
        };
        assert_eq!(form(&[]), ViscousForm::Morris);
        assert_eq!(
            form(&["fluid.viscous_form=monaghan"]),
            ViscousForm::Monaghan
        );
        assert_eq!(
            form(&["fluid.viscous_form=monaghan_wall_pairs"]),
            ViscousForm::MonaghanWallPairs
        );
    }
}
