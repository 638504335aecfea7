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

/// Mean, amplitude and frequency over the last full period of `y(t)`, the window between the
/// last two local maxima (benchmark definition: mean = (max + min)/2, amplitude =
/// (max − min)/2 over the window, frequency = 1 / period). Peak times are refined by a
/// parabola through the three samples around each maximum.
pub struct LastPeriod {
    pub mean: f64,
    pub amplitude: f64,
    pub frequency: f64,
    pub window: (usize, usize),
}

pub fn last_period(t: &[f64], y: &[f64]) -> LastPeriod {
    let peaks: Vec<usize> = (1..y.len() - 1)
        .filter(|&i| y[i] > y[i - 1] && y[i] >= y[i + 1])
        .collect();
    assert!(peaks.len() >= 2, "fewer than two maxima");
    let (i0, i1) = (peaks[peaks.len() - 2], peaks[peaks.len() - 1]);
    let refine = |i: usize| {
        let (a, b, c) = (y[i - 1], y[i], y[i + 1]);
        let shift = 0.5 * (a - c) / (a - 2.0 * b + c);
        t[i] + shift * (t[i + 1] - t[i])
    };
    last_period_in(t, y, i0, i1, 1.0 / (refine(i1) - refine(i0)))
}

/// The same statistics of `y` over samples `i0..=i1` with a given frequency.
pub fn last_period_in(_t: &[f64], y: &[f64], i0: usize, i1: usize, frequency: f64) -> LastPeriod {
    let window = &y[i0..=i1];
    let max = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = window.iter().copied().fold(f64::INFINITY, f64::min);
    LastPeriod {
        mean: 0.5 * (max + min),
        amplitude: 0.5 * (max - min),
        frequency,
        window: (i0, i1),
    }
}
