//! The staggering residual of explicit coupling, and the watch that stops an explicit run whose
//! staggered solution has come apart from the coupled one.
//!
//! An explicit (loosely coupled, conventional serial staggered) window moves the fluid with
//! the predicted interface data x_n and accepts what the solid returns, x̃_n. Its residual
//!
//! r_n = ‖x̃_n − x_n‖₂ / ‖x̃_n‖₂ (the largest over the interface fields),
//!
//! the one an implicit window would test against `rel_tol` before iterating, is the
//! *staggering residual*: how far the accepted interface is from the one the fluid's loads
//! belong to. When the staggering is stable it is the predictor's error plus the participants'
//! noise and falls as the motion develops; under the added-mass instability of the staggered
//! scheme (Causin, Gerbeau & Nobile 2005; Förster, Wall & Ramm 2007) it grows from window to
//! window until a participant blows up or the loads oscillate at the window's frequency.
//!
//! Measured on FSI2 at Δx = 0.01 from rest (docs/stability.md, "The staggering residual of
//! explicit coupling"): in the runs that stay stable (ρs/ρf = 100, 30 and 10 at 1 ms windows,
//! 100 at 0.4 ms, 10 at 2 ms) the median of r over 50 windows starts at 0.02–0.2 (the
//! displacement is still nanometres), falls to 3e-5–1e-3 and rises again by up to 20× (to
//! at most 3.1e-3, and to 1.4e-2 for a while at the end of the inflow ramp with the linear
//! predictor) without the run going wrong; in the unstable ones (ρs/ρf = 10 at 0.4 and
//! 0.5 ms, and at 1 ms without the plate's numerical damping, ρ∞ = 1) it rises 10–900×
//! from 1e-3–2e-2 to 0.1–1.7 within 0.1 s while the lift oscillates at up to ±9 kN. A level
//! alone cannot tell them apart (the stable start-ups sit higher than the unstable runs'
//! later windows), nor can a rise alone; both together can. So the watch trips when the
//! median m_n of r over the last [`StaggeringParams::span`] windows is both above
//! [`StaggeringParams::limit`] and more than [`StaggeringParams::growth`] times the lowest
//! such median since the watch started:
//!
//! m_n > max(limit, growth · min_{j ≤ n} m_j).
//!
//! An instability that is fully grown within the first span (FSI3's explicit runs blow up
//! within 20 windows) has no lower median to rise from; the participants' own checks stop
//! those. The watch keeps no restart state: after `fsi run --resume` or a fork it starts
//! again, so its reference median is that of the first span after the restart.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// The knobs of the watch (part of [`CouplingParams`](super::CouplingParams)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StaggeringParams {
    /// Level of the windowed median of the staggering residual (dimensionless, relative to
    /// ‖x̃‖₂) above which a rise counts; default 3e-2 (case key `coupling.staggering_limit`):
    /// twice the highest median of the stable runs measured, passed by the unstable ones
    /// within 7 ms of taking off. 0 switches the watch off.
    pub limit: f64,
    /// Rise of the windowed median over its lowest value that counts as unstable
    /// (dimensionless, > 1); default 10.
    pub growth: f64,
    /// Windows of the median (≥ 1); default 50.
    pub span: usize,
}

impl Default for StaggeringParams {
    fn default() -> Self {
        Self {
            limit: 3e-2,
            growth: 10.0,
            span: 50,
        }
    }
}

impl StaggeringParams {
    /// Whether the watch runs (`limit` > 0).
    pub fn enabled(&self) -> bool {
        self.limit > 0.0
    }

    /// The ranges of the knobs, as a message naming the one out of range.
    pub fn check(&self) -> Result<(), String> {
        if !(self.limit.is_finite() && self.limit >= 0.0) {
            return Err(format!(
                "staggering limit = {} must be ≥ 0 (0: off)",
                self.limit
            ));
        }
        if !(self.growth.is_finite() && self.growth > 1.0) {
            return Err(format!("staggering growth = {} must be > 1", self.growth));
        }
        if self.span == 0 {
            return Err("staggering span must be ≥ 1 window".to_owned());
        }
        Ok(())
    }
}

/// Why the watch stopped a run: the windowed median rose past the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaggeringRise {
    /// The median m_n of the last `span` windows.
    pub median: f64,
    /// Windows of the median.
    pub span: usize,
    /// The lowest median since the watch started, and the end time of its last window (s).
    pub lowest: (f64, f64),
    /// The limit it was above.
    pub limit: f64,
}

impl std::fmt::Display for StaggeringRise {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the staggering residual ‖x̃ − x‖₂/‖x̃‖₂ has a median of {:.2e} over the last {} \
             windows, {:.1} × its lowest median {:.1e} (over the windows to t = {:.4} s) and \
             above coupling.staggering_limit = {:e}",
            self.median,
            self.span,
            self.median / self.lowest.0.max(f64::MIN_POSITIVE),
            self.lowest.0,
            self.lowest.1,
            self.limit
        )
    }
}

/// The running watch over the explicit windows of one run.
#[derive(Debug, Clone)]
pub struct StaggeringWatch {
    params: StaggeringParams,
    recent: VecDeque<f64>,
    lowest: Option<(f64, f64)>,
    sorted: Vec<f64>,
}

impl StaggeringWatch {
    /// A watch with `params` that has seen no window.
    pub fn new(params: StaggeringParams) -> Self {
        Self {
            params,
            recent: VecDeque::with_capacity(params.span),
            lowest: None,
            sorted: Vec::with_capacity(params.span),
        }
    }

    /// The median of r over the last `span` windows (None before `span` windows).
    pub fn median(&self) -> Option<f64> {
        (self.recent.len() == self.params.span).then(|| median_of(&self.recent))
    }

    /// Adds the staggering residual `r` of the window ending at `t_end` (s); returns the rise
    /// if the watch trips at this window.
    pub fn push(&mut self, t_end: f64, r: f64) -> Option<StaggeringRise> {
        if self.recent.len() == self.params.span {
            self.recent.pop_front();
        }
        self.recent.push_back(r);
        if self.recent.len() < self.params.span {
            return None;
        }
        self.sorted.clear();
        self.sorted.extend(self.recent.iter().copied());
        let m = median_sorted(&mut self.sorted);
        let lowest = match self.lowest {
            Some(low) if low.0 <= m => low,
            _ => (m, t_end),
        };
        self.lowest = Some(lowest);
        let p = &self.params;
        (p.enabled() && m > p.limit && m > p.growth * lowest.0).then_some(StaggeringRise {
            median: m,
            span: p.span,
            lowest,
            limit: p.limit,
        })
    }
}

fn median_of(values: &VecDeque<f64>) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().collect();
    median_sorted(&mut v)
}

/// Median of `v` (sorted in place; NaN last); the mean of the middle two for an even length.
fn median_sorted(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(span: usize) -> StaggeringParams {
        StaggeringParams {
            limit: 1e-2,
            growth: 10.0,
            span,
        }
    }

    #[test]
    fn a_start_up_that_falls_from_above_the_limit_does_not_trip() {
        // The stable runs' shape: r ≈ 0.2 at first, falling by 3 decades, with noise.
        let mut w = StaggeringWatch::new(params(5));
        for n in 0..400 {
            let r = 0.2 * (-(n as f64) / 60.0).exp() * (1.0 + 0.5 * (n as f64 * 1.7).sin());
            assert_eq!(w.push(n as f64 * 1e-3, r), None, "window {n}");
        }
        assert!(w.median().is_some_and(|m| m < 1e-3));
    }

    #[test]
    fn a_rise_of_the_median_past_the_limit_trips_and_says_how_far() {
        // Falls to 2e-3, then grows by 5 % per window.
        let mut w = StaggeringWatch::new(params(5));
        let mut tripped = None;
        for n in 0..400u32 {
            let r = if n < 100 {
                2e-3
            } else {
                2e-3 * 1.05f64.powi(n as i32 - 100)
            };
            if let Some(rise) = w.push(f64::from(n) * 1e-3, r) {
                tripped = Some((n, rise));
                break;
            }
        }
        let (n, rise) = tripped.expect("the watch trips");
        // 2e-3 · 1.05^k > 10 · 2e-3 first at k = 48, seen by the median two windows later.
        assert_eq!(n, 150);
        assert!(rise.median > 2e-2 && rise.lowest.0 == 2e-3);
        let text = rise.to_string();
        assert!(text.contains("over the last 5 windows"), "{text}");
        assert!(text.contains("coupling.staggering_limit = 1e-2"), "{text}");
    }

    #[test]
    fn a_rise_that_stays_below_the_limit_or_a_watch_switched_off_does_not_trip() {
        let rise = |n: u32| 1e-5 * 1.05f64.powi(n as i32);
        let mut below = StaggeringWatch::new(params(5));
        // 1e-5 · 1.05^140 ≈ 9.2e-3 < 1e-2: a thousandfold rise, under the limit.
        assert!((0..140).all(|n| below.push(f64::from(n), rise(n)).is_none()));
        let mut off = StaggeringWatch::new(StaggeringParams {
            limit: 0.0,
            ..params(5)
        });
        assert!((0..400).all(|n| off.push(f64::from(n), rise(n)).is_none()));
        assert!(off.median().is_some_and(|m| m > 1.0));
    }

    #[test]
    fn knobs_out_of_range_are_named() {
        let bad = [
            (
                StaggeringParams {
                    limit: -1.0,
                    ..params(5)
                },
                "limit",
            ),
            (
                StaggeringParams {
                    growth: 1.0,
                    ..params(5)
                },
                "growth",
            ),
            (params(0), "span"),
        ];
        for (p, what) in bad {
            let e = p.check().unwrap_err();
            assert!(e.contains(what), "{e}");
        }
        assert!(StaggeringParams::default().check().is_ok());
    }
}
