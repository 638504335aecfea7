//! The low-pass applied to the SPH drag and lift before their periodic analysis.
//!
//! Forces from a weakly compressible SPH fluid carry acoustic noise (pressure waves at the
//! artificial sound speed c₀, tens of Hz at Δx = 0.01, plus particle-scale noise) on top of the
//! physical oscillation. Before the last-full-period analysis the force probes are filtered by a
//! zero-phase Butterworth low-pass ([`crate::butterworth`]) with the cut-off tied to the run's
//! own slow frequency: f_c = [`ForceFilterOptions::cutoff_factor`] × f_ref, f_ref the u_y(A)
//! frequency of the same run (the plate's oscillation, measured on the unfiltered displacement,
//! which carries no acoustic noise); without a measured u_y(A) frequency, the Featflow u_y(A)
//! frequency of the case, then the Featflow lift frequency (CFD3). With the default factor 10
//! and order 4 the forward–backward gain 1/(1 + (f/f_c)^8) is 1 − 10⁻⁸ at f_ref, 1 − 2.6·10⁻⁶ at
//! the drag's 2 f_ref, 0.996 at 5 f_ref and 0.946 at 7 f_ref, and below 2·10⁻³ beyond 2.2 f_c.
//! The same rule is applied to every periodic run; the raw probes stay in probes.csv and their
//! unfiltered analysis is reported next to the filtered one. Steady runs are measured by a
//! trailing time average, which already removes the noise: no filter there.
//!
//! Filtering needs uniform samples: a series whose sample intervals differ from their mean by
//! more than [`UNIFORM_TOLERANCE`] is first interpolated linearly onto a uniform grid of the mean
//! interval. The filtered series is trimmed by [`crate::butterworth::Butterworth::edge_s`] at
//! both ends (the end transient) before it is analysed.

use crate::analysis::TimeSeries;
use crate::butterworth::{Butterworth, FilterError};
use serde_json::{Value, json};

/// Largest relative deviation of a sample interval from the mean interval for which a series
/// counts as uniformly sampled.
pub const UNIFORM_TOLERANCE: f64 = 1e-3;

/// Knobs of the force filter (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceFilterOptions {
    /// Filter drag and lift of periodic runs (default true).
    pub enabled: bool,
    /// f_c / f_ref, dimensionless (default 10).
    pub cutoff_factor: f64,
    /// Butterworth order N of one pass (default 4; forward–backward doubles it in magnitude).
    pub order: usize,
}

impl Default for ForceFilterOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            cutoff_factor: 10.0,
            order: 4,
        }
    }
}

/// Where f_ref came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceSource {
    /// The u_y(A) frequency measured in this run.
    RunUy,
    /// The Featflow u_y(A) frequency of the case.
    FeatflowUy,
    /// The Featflow lift frequency of the case.
    FeatflowLift,
}

impl ReferenceSource {
    /// Text for reports and summary.json.
    pub fn describe(self) -> &'static str {
        match self {
            ReferenceSource::RunUy => "u_y(A) frequency of this run",
            ReferenceSource::FeatflowUy => "Featflow u_y(A) frequency of the case",
            ReferenceSource::FeatflowLift => "Featflow lift frequency of the case",
        }
    }
}

/// The filter as applied to a run.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedFilter {
    /// The options.
    pub options: ForceFilterOptions,
    /// f_ref [Hz].
    pub reference_hz: f64,
    /// Where f_ref came from.
    pub reference_source: ReferenceSource,
    /// f_c [Hz].
    pub cutoff_hz: f64,
    /// Sample interval of the filtered series [s].
    pub sample_interval_s: f64,
    /// Trimmed at each end [s].
    pub edge_s: f64,
    /// The series had to be resampled onto a uniform grid.
    pub resampled: bool,
}

impl AppliedFilter {
    /// The description of the filter for summary.json's `force_filter`.
    pub fn to_json(&self) -> Value {
        json!({
            "method": "zero-phase Butterworth low-pass (forward-backward, point-reflected ends)",
            "order": self.options.order,
            "cutoff_factor": self.options.cutoff_factor,
            "reference_frequency_hz": self.reference_hz,
            "reference_frequency_source": self.reference_source.describe(),
            "cutoff_hz": self.cutoff_hz,
            "sample_interval_s": self.sample_interval_s,
            "edge_trimmed_s": self.edge_s,
            "resampled": self.resampled,
            "applied_to": ["drag", "lift"],
        })
    }

    /// One line for report.md.
    pub fn describe(&self) -> String {
        format!(
            "zero-phase Butterworth low-pass, order {} (forward–backward), cut-off f_c = {} × \
             f_ref = {:.2} Hz with f_ref = {:.4} Hz ({}); sample interval {:.4e} s{}; the first and \
             last {:.3} s of the filtered series (end transient) are not analysed",
            self.options.order,
            self.options.cutoff_factor,
            self.cutoff_hz,
            self.reference_hz,
            self.reference_source.describe(),
            self.sample_interval_s,
            if self.resampled {
                " (resampled linearly onto a uniform grid)"
            } else {
                ""
            },
            self.edge_s,
        )
    }
}

/// Errors of [`filter_force`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ForceFilterError {
    /// The filter cannot be designed or applied.
    #[error(transparent)]
    Filter(#[from] FilterError),
    /// Nothing is left after trimming the ends.
    #[error(
        "the series ({span:.3} s) is shorter than the two filter edges of {edge:.3} s each: nothing left to analyse"
    )]
    TooShort {
        /// Series span [s].
        span: f64,
        /// Edge [s].
        edge: f64,
    },
}

/// The filtered, trimmed series of `ts` with f_c = factor × `reference_hz` (module docs).
pub fn filter_force(
    ts: &TimeSeries,
    reference_hz: f64,
    reference_source: ReferenceSource,
    options: &ForceFilterOptions,
) -> Result<(TimeSeries, AppliedFilter), ForceFilterError> {
    let n = ts.len();
    if n < 3 {
        return Err(FilterError::TooShort { len: n, needed: 3 }.into());
    }
    let dt = ts.span() / (n - 1) as f64;
    let uniform =
        ts.t.windows(2)
            .all(|w| ((w[1] - w[0]) - dt).abs() <= UNIFORM_TOLERANCE * dt);
    let (t, y) = if uniform {
        (ts.t.clone(), ts.y.clone())
    } else {
        resample(ts, dt)
    };
    let cutoff_hz = options.cutoff_factor * reference_hz;
    let filter = Butterworth::design(options.order, cutoff_hz, 1.0 / dt)?;
    let y = filter.filtfilt(&y)?;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let edge = filter.edge_s();
    let (a, b) = filter
        .trusted_span(t0, t1)
        .ok_or(ForceFilterError::TooShort {
            span: t1 - t0,
            edge,
        })?;
    let filtered = TimeSeries { t, y }.window(a, b);
    Ok((
        filtered,
        AppliedFilter {
            options: *options,
            reference_hz,
            reference_source,
            cutoff_hz,
            sample_interval_s: dt,
            edge_s: edge,
            resampled: !uniform,
        },
    ))
}

/// Linear interpolation of `ts` onto t₀ + k·dt, k = 0 … n − 1.
fn resample(ts: &TimeSeries, dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = ts.len();
    let t0 = ts.t[0];
    let mut j = 0;
    (0..n)
        .map(|k| {
            let t = if k + 1 == n {
                ts.t[n - 1]
            } else {
                t0 + k as f64 * dt
            };
            while j + 2 < n && ts.t[j + 1] < t {
                j += 1;
            }
            let (ta, tb) = (ts.t[j], ts.t[j + 1]);
            let s = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
            (t, ts.y[j] + s * (ts.y[j + 1] - ts.y[j]))
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{PeriodOptions, last_full_period};
    use std::f64::consts::PI;

    /// A deterministic pseudo-random sequence in [−1, 1] (xorshift64*).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s ^= s >> 12;
                s ^= s << 25;
                s ^= s >> 27;
                let v = s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
                2.0 * (v as f64 / (1u64 << 53) as f64) - 1.0
            })
            .collect()
    }

    /// An FSI2-like lift: 0.6 + 237.8 sin(2π 1.93 t) N plus acoustic noise (sines at 43, 51
    /// and 57 Hz of 20 N each) and white noise of ±40 N, sampled every ms for 8 s.
    fn noisy_lift() -> (TimeSeries, Vec<f64>) {
        let f = 1.93;
        let t: Vec<f64> = (0..=8000).map(|k| k as f64 * 1e-3).collect();
        let w = noise(t.len(), 7);
        let slow: Vec<f64> = t
            .iter()
            .map(|t| 0.6 + 237.8 * (2.0 * PI * f * t).sin())
            .collect();
        let y = t
            .iter()
            .zip(&slow)
            .zip(&w)
            .map(|((t, s), w)| {
                s + 20.0
                    * [43.0, 51.0, 57.0]
                        .iter()
                        .map(|fa| (2.0 * PI * fa * t + fa).sin())
                        .sum::<f64>()
                    + 40.0 * w
            })
            .collect();
        (TimeSeries { t, y }, slow)
    }

    #[test]
    fn noisy_sine_recovers_mean_amplitude_frequency() {
        let (ts, _) = noisy_lift();
        let opts = ForceFilterOptions::default();
        let (filtered, applied) = filter_force(&ts, 1.93, ReferenceSource::RunUy, &opts).unwrap();
        assert!((applied.cutoff_hz - 19.3).abs() < 1e-9);
        assert!(!applied.resampled);
        let p = last_full_period(&filtered, &PeriodOptions::default()).unwrap();
        // Stated tolerances: amplitude and frequency within 0.5 %, mean within 1 % of the
        // amplitude (the white noise inside the pass band, σ ≈ 23 N × √(19.3/500) ≈ 4.5 N,
        // stays and moves max and min by a few N).
        assert!(
            (p.amplitude - 237.8).abs() / 237.8 < 5e-3,
            "amp {}",
            p.amplitude
        );
        assert!(
            (p.frequency_hz - 1.93).abs() / 1.93 < 5e-3,
            "f {}",
            p.frequency_hz
        );
        assert!((p.mean - 0.6).abs() < 0.01 * 237.8, "mean {}", p.mean);
        // Unfiltered, the noise inflates the amplitude by more than 10 %.
        let raw = last_full_period(&ts, &PeriodOptions::default()).unwrap();
        assert!(raw.amplitude > 1.1 * 237.8, "raw amp {}", raw.amplitude);
    }

    #[test]
    fn no_phase_shift_and_no_loss_of_the_slow_component() {
        let (ts, slow) = noisy_lift();
        let (filtered, _) = filter_force(
            &ts,
            1.93,
            ReferenceSource::RunUy,
            &ForceFilterOptions::default(),
        )
        .unwrap();
        // Least-squares sine/cosine fit at 1.93 Hz of the filtered series against the clean one
        // over the same samples: amplitude ratio within 0.2 %, phase within 2 ms × 2π f.
        let fit = |t: &[f64], y: &[f64]| {
            let (mut a, mut b) = (0.0, 0.0);
            for (t, y) in t.iter().zip(y) {
                a += y * (2.0 * PI * 1.93 * t).sin();
                b += y * (2.0 * PI * 1.93 * t).cos();
            }
            (a.hypot(b), b.atan2(a))
        };
        let k0 = ts.t.iter().position(|t| *t >= filtered.t[0]).unwrap();
        let clean = &slow[k0..k0 + filtered.len()];
        let (af, pf) = fit(&filtered.t, &filtered.y);
        let (ac, pc) = fit(&filtered.t, clean);
        assert!((af / ac - 1.0).abs() < 2e-3, "amplitude ratio {}", af / ac);
        let shift_s = (pf - pc) / (2.0 * PI * 1.93);
        assert!(shift_s.abs() < 2e-3, "time shift {shift_s} s");
    }

    #[test]
    fn irregular_samples_are_resampled_and_short_series_refused() {
        let t: Vec<f64> = (0..3000)
            .map(|k| k as f64 * 1e-3 + if k % 2 == 1 { 3e-4 } else { 0.0 })
            .collect();
        let y: Vec<f64> = t.iter().map(|t| (2.0 * PI * 2.0 * t).sin()).collect();
        let ts = TimeSeries::new(t, y).unwrap();
        let (f, applied) = filter_force(
            &ts,
            2.0,
            ReferenceSource::FeatflowUy,
            &ForceFilterOptions::default(),
        )
        .unwrap();
        assert!(applied.resampled);
        let p = last_full_period(&f, &PeriodOptions::default()).unwrap();
        assert!((p.amplitude - 1.0).abs() < 2e-3, "amp {}", p.amplitude);
        let short = TimeSeries::new(vec![0.0, 0.1, 0.2, 0.3], vec![0.0, 1.0, 0.0, 1.0]).unwrap();
        let e = filter_force(
            &short,
            2.0,
            ReferenceSource::RunUy,
            &ForceFilterOptions {
                cutoff_factor: 1.0,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, ForceFilterError::TooShort { .. }), "{e}");
    }
}
