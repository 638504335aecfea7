//! Helpers shared by the integration tests.
#![allow(dead_code)]

use solid_fem::{FemParams, GeneralizedAlpha, PlateModel};

/// Point-A history of a dynamic run from rest: `(t, u_x, u_y)`.
pub struct History {
    pub t: Vec<f64>,
    pub ux: Vec<f64>,
    pub uy: Vec<f64>,
    pub newton_iterations: usize,
}

/// Runs `params` (dynamic) from rest to `end_time` under the body load, one sample per step.
pub fn run_dynamic(params: &FemParams, end_time: f64) -> History {
    let model = PlateModel::new(params).unwrap();
    let load = model.body_load().to_vec();
    let mut integrator = GeneralizedAlpha::new(model, params.time, params.newton).unwrap();
    let steps = (end_time / params.time.dt).round() as usize;
    let mut h = History {
        t: vec![0.0],
        ux: vec![0.0],
        uy: vec![0.0],
        newton_iterations: 0,
    };
    for _ in 0..steps {
        let report = integrator.advance(params.time.dt, &load).unwrap();
        h.newton_iterations += report.newton_iterations;
        let a = integrator.model().point_a(&integrator.state().u);
        h.t.push(integrator.state().t);
        h.ux.push(a[0]);
        h.uy.push(a[1]);
    }
    h
}
