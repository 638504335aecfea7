//! Steady stop: decides from the probe series when a steady run has settled, so that it can
//! stop before its end time (`[run.steady]` of the case).
//!
//! With m₁, m₂, m₃ the sample means of a monitored quantity over the three consecutive spans
//! (t − 3S, t − 2S], (t − 2S, t − S] and (t − S, t] (S = `span`), the run has settled at probe
//! time t when t ≥ `after` + 3S and max(m) − min(m) ≤ `rel_tol` · |m₃| for every monitored
//! quantity.
//!
//! Span means rather than the range of the raw signal: the forces of a weakly compressible SPH
//! fluid carry acoustic and particle noise of several per cent (CFD1 at Δx = 0.01: drag range
//! 20 %, lift range 700 % of the mean over 1 s) that averages out over a span but never settles
//! sample by sample. Three spans rather than two: the difference of two running means of a
//! slowly oscillating signal crosses zero twice per period, so a two-span test passes by
//! chance (it stopped the SPH–FEM FSI1 at t = 5.8 s while u_y(A) still oscillated by ±25 %
//! with a period of about 2 s); three means of an oscillation agree only where they all equal
//! its mean (periods S and 2S) or not at all.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// The knobs of the steady-stop test (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyCriterion {
    /// Relative spread allowed among the three span means (dimensionless, in (0, 1)).
    pub rel_tol: f64,
    /// Length S of each averaging span [s].
    pub span: f64,
    /// No test before t = after + 2S [s] (e.g. the inflow ramp).
    pub after: f64,
}

/// One monitored quantity at the time the test passed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettledQuantity {
    /// Column name (`drag`, `uy_A` …).
    pub name: String,
    /// Means over (t − 3S, t − 2S], (t − 2S, t − S], (t − S, t].
    pub means: [f64; 3],
    /// (max(m) − min(m)) / |m₃|.
    pub rel_change: f64,
}

/// Why and when a run stopped early.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyVerdict {
    /// Probe time at which the test passed [s].
    pub t: f64,
    /// The criterion used.
    pub criterion: SteadyCriterion,
    /// Every monitored quantity.
    pub quantities: Vec<SettledQuantity>,
}

impl SteadyVerdict {
    /// The `stopped_early` object of `summary.json`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut q = serde_json::Map::new();
        for s in &self.quantities {
            q.insert(
                s.name.clone(),
                serde_json::json!({
                    "span_means": s.means,
                    "rel_change": s.rel_change,
                }),
            );
        }
        serde_json::json!({
            "reason": "steady",
            "t": self.t,
            "rel_tol": self.criterion.rel_tol,
            "span_s": self.criterion.span,
            "after_s": self.criterion.after,
            "quantities": q,
        })
    }
}

/// The running test: fed one probe row at a time, keeps the last 3S of samples. Serializable
/// so that a restarted run takes the same decision as an uninterrupted one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyMonitor {
    names: Vec<String>,
    criterion: SteadyCriterion,
    samples: VecDeque<(f64, Vec<f64>)>,
}

impl SteadyMonitor {
    /// A monitor of the quantities `names` (one value each per [`SteadyMonitor::push`]).
    pub fn new(names: Vec<String>, criterion: SteadyCriterion) -> Self {
        Self {
            names,
            criterion,
            samples: VecDeque::new(),
        }
    }

    /// The monitored names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Adds the probe row at time `t` (values in the order of the names; a non-finite value
    /// counts as not settled) and returns the verdict once the test passes.
    pub fn push(&mut self, t: f64, values: &[f64]) -> Option<SteadyVerdict> {
        let s = self.criterion.span;
        self.samples.push_back((t, values.to_vec()));
        while self
            .samples
            .front()
            .is_some_and(|(t0, _)| *t0 <= t - 3.0 * s)
        {
            self.samples.pop_front();
        }
        if t < self.criterion.after + 3.0 * s {
            return None;
        }
        let mut quantities = Vec::with_capacity(self.names.len());
        for (q, name) in self.names.iter().enumerate() {
            let (mut sum, mut n) = ([0.0; 3], [0usize; 3]);
            for (ti, v) in &self.samples {
                let y = v.get(q).copied().unwrap_or(f64::NAN);
                let k = if *ti > t - s {
                    2
                } else if *ti > t - 2.0 * s {
                    1
                } else {
                    0
                };
                sum[k] += y;
                n[k] += 1;
            }
            if n.iter().any(|&c| c < 2) {
                return None;
            }
            let means = [
                sum[0] / n[0] as f64,
                sum[1] / n[1] as f64,
                sum[2] / n[2] as f64,
            ];
            let hi = means.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = means.iter().copied().fold(f64::INFINITY, f64::min);
            let rel_change = (hi - lo) / means[2].abs();
            // NaN (a non-finite sample, or 0/0) is not settled.
            if rel_change.is_nan() || rel_change > self.criterion.rel_tol {
                return None;
            }
            quantities.push(SettledQuantity {
                name: name.clone(),
                means,
                rel_change,
            });
        }
        Some(SteadyVerdict {
            t,
            criterion: self.criterion,
            quantities,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn monitor(rel_tol: f64) -> SteadyMonitor {
        SteadyMonitor::new(
            vec!["drag".into(), "lift".into()],
            SteadyCriterion {
                rel_tol,
                span: 1.0,
                after: 2.0,
            },
        )
    }

    /// y = 14 + 6 e^{−t/τ} + noise: settles when the span means differ by ≤ rel_tol, which
    /// for an exponential approach happens at a time that follows from the formula.
    #[test]
    fn exponential_approach_with_noise_settles_when_the_span_means_agree() {
        let tau = 0.8;
        let dt = 1e-3;
        let mut m = monitor(1e-3);
        let mut seed = 12345u64;
        let mut noise = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0
        };
        let mut stop = None;
        for i in 1..=20_000 {
            let t = i as f64 * dt;
            let drag = 14.0 + 6.0 * (-t / tau).exp() + 0.1 * noise();
            let lift = 1.0 + 0.5 * (-t / tau).exp() + 0.02 * noise();
            if let Some(v) = m.push(t, &[drag, lift]) {
                stop = Some(v);
                break;
            }
        }
        let v = stop.expect("settles");
        // Without noise the span mean over (a, a + 1] is 14 + 6τ(1 − e^{−1/τ}) e^{−a/τ}, so the
        // first and last of the three differ by 6τ(1 − e^{−1/τ})(1 − e^{−2/τ}) e^{−(t−3)/τ};
        // that equals rel_tol·14 at t_expect. The stop must be near it (noise of the span
        // means ≈ 0.1/√1000·0.6, well below rel_tol·14).
        let c = 6.0 * tau * (1.0 - (-1.0f64 / tau).exp()) * (1.0 - (-2.0f64 / tau).exp());
        let t_expect = 3.0 + tau * (c / (1e-3 * 14.0)).ln();
        assert!(
            (v.t - t_expect).abs() < 1.0,
            "stopped at {} s, expected about {t_expect} s",
            v.t
        );
        assert!(v.quantities.iter().all(|q| q.rel_change <= 1e-3));
        assert_eq!(v.quantities[0].name, "drag");
        // The final mean is within the tolerance of the limit.
        assert!((v.quantities[0].means[2] - 14.0).abs() / 14.0 < 5e-3);
    }

    #[test]
    fn never_before_after_plus_three_spans_and_never_while_drifting_oscillating_or_nan() {
        let mut m = monitor(0.5);
        for i in 1..5000 {
            let t = i as f64 * 1e-3;
            assert!(m.push(t, &[1.0, 1.0]).is_none(), "tested at {t} s");
        }
        // A constant signal passes as soon as the test may run.
        assert!(m.push(5.0, &[1.0, 1.0]).is_some());
        // A slow oscillation of period 3 S around a constant, ±25 %: two span means agree twice
        // per period, three (120° apart) never within 5 %.
        let mut slow = monitor(5e-2);
        for i in 1..20_000 {
            let t = i as f64 * 1e-3;
            let y = 1.0 + 0.25 * (2.0 * std::f64::consts::PI * t / 3.0 + 0.3).sin();
            assert!(slow.push(t, &[y, 1.0]).is_none(), "settled at {t} s");
        }
        // A linear ramp y = t never settles at 1 % (span means differ by 1/(t − 0.5)·…).
        let mut ramp = monitor(1e-2);
        for i in 1..10_000 {
            let t = i as f64 * 1e-3;
            assert!(ramp.push(t, &[t, 1.0]).is_none());
        }
        let mut nan = monitor(0.5);
        for i in 1..5000 {
            let t = i as f64 * 1e-3;
            assert!(nan.push(t, &[1.0, f64::NAN]).is_none());
        }
    }

    #[test]
    fn a_restored_monitor_takes_the_same_decision() {
        let mut a = monitor(1e-3);
        let mut first = None;
        let mut copy = None;
        for i in 1..20_000 {
            let t = i as f64 * 1e-3;
            let y = [14.0 + (-t).exp(), 1.0];
            if i == 3500 {
                copy = Some(serde_json::to_string(&a).unwrap());
            }
            if let Some(v) = a.push(t, &y) {
                first = Some(v);
                break;
            }
        }
        let mut b: SteadyMonitor = serde_json::from_str(&copy.unwrap()).unwrap();
        let mut second = None;
        for i in 3500..20_000 {
            let t = i as f64 * 1e-3;
            if let Some(v) = b.push(t, &[14.0 + (-t).exp(), 1.0]) {
                second = Some(v);
                break;
            }
        }
        assert_eq!(first.unwrap(), second.unwrap());
    }
}
