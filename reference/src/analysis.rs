//! Signal analysis: a time series → mean ± amplitude [frequency] over its last full period, or
//! the settled value of a steady signal.
//!
//! The Turek–Hron benchmark defines its periodic values over **the last full period** of the
//! oscillation: mean = (max + min)/2, amplitude = (max − min)/2, frequency = 1/T
//! (S. Turek, J. Hron, LNCSE 53, 2006, §"quantities for comparison"). The benchmark does not fix
//! where a period starts; Featflow uses upward crossings of the lift mid-level, solids4foam upward
//! crossings of the window mean. Here a period is the interval between two consecutive
//! **upward crossings of the mid-level**, detected with a Schmitt trigger (hysteresis), so that
//! sample-to-sample noise (SPH pressure noise, sub-iteration jitter) cannot fake a crossing:
//!
//! 1. Mid-level m = (max + min)/2 and amplitude estimate a₀ = (max − min)/2 over the trailing
//!    [`PeriodOptions::level_window_fraction`] of the series' time span (default: the last half;
//!    a start-up transient earlier in the run does not bias the level).
//! 2. Hysteresis half-band b = [`PeriodOptions::hysteresis`] · a₀ (default 0.25 a₀). The trigger
//!    is *armed* when the signal falls below m − b; an armed trigger *fires* when the signal
//!    rises above m + b. The accepted crossing time is the zero of the least-squares line
//!    through the samples of that rising passage (from the last sample below m − b to the
//!    first above m + b), t* = t̄ + (m − ȳ)/β, which averages the noise over the passage
//!    ([`PeriodOptions::crossing_fit`]); without the fit, the last upward crossing of m before
//!    firing, interpolated linearly between the two samples that bracket it:
//!    t* = tᵢ₋₁ + (m − yᵢ₋₁)/(yᵢ − yᵢ₋₁) · (tᵢ − tᵢ₋₁).
//!    Noise of peak-to-peak size below 2b therefore produces no extra crossing.
//! 3. One refinement pass: the last cycle's own (max + min)/2 and amplitude replace m and a₀
//!    and the crossings are detected again. This makes the level the benchmark's mid-level of
//!    the last period, also when the trailing window contains a slow drift.
//! 4. Statistics over the last cycle [c_{K−1}, c_K]: max, min (optionally refined by a parabola
//!    through the extreme sample and its two neighbours, [`PeriodOptions::parabolic_extrema`]),
//!    mean, amplitude, frequency = 1/(c_K − c_{K−1}); the number of complete cycles found and
//!    the spread of period and amplitude over the last [`PeriodOptions::spread_periods`] cycles.
//!
//! For steady cases [`settled`] gives the time average over a trailing window, its range and its
//! least-squares slope, from which a settledness measure follows, and the standard error of the
//! average from the signal's integrated autocorrelation time
//! ([`crate::integrated_autocorrelation`]).

use crate::integrated_autocorrelation::{MeanUncertainty, mean_uncertainty};
use thiserror::Error;

/// A sampled signal y(t): times in s, strictly increasing; values in any unit.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    /// Sample times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Sample values, one per time.
    pub y: Vec<f64>,
}

/// Why a signal could not be analysed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AnalysisError {
    /// `t` and `y` have different lengths.
    #[error("time series has {t} times but {y} values")]
    LengthMismatch {
        /// Number of times.
        t: usize,
        /// Number of values.
        y: usize,
    },
    /// Too few samples for the requested analysis.
    #[error("time series too short: {len} samples, at least {needed} needed")]
    TooShort {
        /// Samples available.
        len: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A time or value is NaN or infinite.
    #[error("non-finite sample at index {index} (t = {t}, y = {y})")]
    NonFinite {
        /// Index of the sample.
        index: usize,
        /// Its time.
        t: f64,
        /// Its value.
        y: f64,
    },
    /// Times are not strictly increasing.
    #[error("times not strictly increasing at index {index}: t = {t} after {previous}")]
    NotIncreasing {
        /// Index of the offending sample.
        index: usize,
        /// Its time.
        t: f64,
        /// The previous time.
        previous: f64,
    },
    /// The signal is constant over the analysis window: no oscillation to measure.
    #[error("signal is constant (= {value}) over the analysis window")]
    Flat {
        /// The constant value.
        value: f64,
    },
    /// Fewer than two accepted upward crossings: no full period.
    #[error(
        "only {found} upward mid-level crossing(s) found (level {level}, hysteresis band ±{band}); \
         a full period needs 2"
    )]
    TooFewCrossings {
        /// Accepted crossings.
        found: usize,
        /// Mid-level used.
        level: f64,
        /// Hysteresis half-band used.
        band: f64,
    },
    /// An option is out of its allowed range.
    #[error("invalid analysis option {name} = {value}: {allowed}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Given value.
        value: f64,
        /// Allowed range.
        allowed: &'static str,
    },
}

impl TimeSeries {
    /// Makes a series and checks it ([`TimeSeries::validate`]).
    pub fn new(t: Vec<f64>, y: Vec<f64>) -> Result<Self, AnalysisError> {
        let ts = Self { t, y };
        ts.validate()?;
        Ok(ts)
    }

    /// Checks equal lengths, finite samples and strictly increasing times.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        if self.t.len() != self.y.len() {
            return Err(AnalysisError::LengthMismatch {
                t: self.t.len(),
                y: self.y.len(),
            });
        }
        for (i, (&t, &y)) in self.t.iter().zip(&self.y).enumerate() {
            if !t.is_finite() || !y.is_finite() {
                return Err(AnalysisError::NonFinite { index: i, t, y });
            }
            if i > 0 && t <= self.t[i - 1] {
                return Err(AnalysisError::NotIncreasing {
                    index: i,
                    t,
                    previous: self.t[i - 1],
                });
            }
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Time span t_last − t_first [s] (0 for fewer than two samples).
    pub fn span(&self) -> f64 {
        match (self.t.first(), self.t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// The samples with t0 ≤ t ≤ t1.
    pub fn window(&self, t0: f64, t1: f64) -> TimeSeries {
        let (t, y) = self
            .t
            .iter()
            .zip(&self.y)
            .filter(|(t, _)| **t >= t0 && **t <= t1)
            .map(|(t, y)| (*t, *y))
            .unzip();
        TimeSeries { t, y }
    }

    /// The samples of the last `duration` seconds (t ≥ t_last − duration).
    pub fn tail(&self, duration: f64) -> TimeSeries {
        match self.t.last() {
            Some(&last) => self.window(last - duration, last),
            None => self.clone(),
        }
    }

    /// The series with every value multiplied by `factor` (e.g. 1e3 for m → mm).
    pub fn scaled(&self, factor: f64) -> TimeSeries {
        TimeSeries {
            t: self.t.clone(),
            y: self.y.iter().map(|y| y * factor).collect(),
        }
    }

    /// The series with every time shifted by `dt` seconds.
    pub fn shifted(&self, dt: f64) -> TimeSeries {
        TimeSeries {
            t: self.t.iter().map(|t| t + dt).collect(),
            y: self.y.clone(),
        }
    }
}

/// Knobs of [`last_full_period`]. All fractions are dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodOptions {
    /// Trailing fraction of the time span over which the first mid-level m = (max + min)/2 and
    /// amplitude estimate a₀ = (max − min)/2 are taken, in (0, 1]. Default 0.5: the last half,
    /// so that a start-up transient in the first half does not shift the level.
    pub level_window_fraction: f64,
    /// Hysteresis half-band as a fraction of the amplitude estimate: b = hysteresis · a₀, in
    /// (0, 1). Default 0.25: noise up to half the amplitude peak-to-peak cannot fake a crossing,
    /// while the trigger still fires on every real cycle (which reaches m ± a₀).
    pub hysteresis: f64,
    /// Number of trailing cycles over which the period-to-period spread is measured (≥ 2).
    /// Default 4.
    pub spread_periods: usize,
    /// Refine each cycle's max and min with the vertex of the parabola through the extreme
    /// sample and its two neighbours (exact for a locally quadratic peak; bounded by 1/8 of the
    /// neighbours' difference, so noise cannot make it run away). Default true: with 20–50
    /// samples per period, the raw sample maximum under-reads a sine's amplitude by up to
    /// (πΔt/T)²/2 ≈ 0.1–1 %.
    pub parabolic_extrema: bool,
    /// Crossing time from the least-squares line through the rising passage of the band
    /// (see [`upward_crossings`]) instead of two-sample interpolation. Default true: with
    /// noise σ on a slope s, two-sample crossings jitter by ~σ/s each; the fit over the m
    /// samples of the passage reduces that by about √m.
    pub crossing_fit: bool,
}

impl Default for PeriodOptions {
    fn default() -> Self {
        Self {
            level_window_fraction: 0.5,
            hysteresis: 0.25,
            spread_periods: 4,
            parabolic_extrema: true,
            crossing_fit: true,
        }
    }
}

impl PeriodOptions {
    fn check(&self) -> Result<(), AnalysisError> {
        let f = self.level_window_fraction;
        if !(f > 0.0 && f <= 1.0) {
            return Err(AnalysisError::InvalidOption {
                name: "level_window_fraction",
                value: f,
                allowed: "0 < value <= 1",
            });
        }
        let h = self.hysteresis;
        if !(h > 0.0 && h < 1.0) {
            return Err(AnalysisError::InvalidOption {
                name: "hysteresis",
                value: h,
                allowed: "0 < value < 1",
            });
        }
        if self.spread_periods < 2 {
            return Err(AnalysisError::InvalidOption {
                name: "spread_periods",
                value: self.spread_periods as f64,
                allowed: "at least 2",
            });
        }
        Ok(())
    }
}

/// One complete cycle between two accepted upward crossings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Interpolated time of the opening upward crossing [s].
    pub t_start: f64,
    /// Interpolated time of the closing upward crossing [s].
    pub t_end: f64,
    /// Maximum of the signal in the cycle.
    pub max: f64,
    /// Minimum of the signal in the cycle.
    pub min: f64,
}

impl Cycle {
    /// Period T = t_end − t_start [s].
    pub fn period(&self) -> f64 {
        self.t_end - self.t_start
    }
    /// Mean (max + min)/2.
    pub fn mean(&self) -> f64 {
        0.5 * (self.max + self.min)
    }
    /// Amplitude (max − min)/2.
    pub fn amplitude(&self) -> f64 {
        0.5 * (self.max - self.min)
    }
}

/// The benchmark statistics of the last full period, plus how regular the cycles before it were.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodStats {
    /// Start of the last full period (upward crossing) [s].
    pub t_start: f64,
    /// End of the last full period (upward crossing) [s].
    pub t_end: f64,
    /// Period T [s].
    pub period: f64,
    /// Frequency 1/T [Hz].
    pub frequency_hz: f64,
    /// Maximum over the period.
    pub max: f64,
    /// Minimum over the period.
    pub min: f64,
    /// Mean (max + min)/2.
    pub mean: f64,
    /// Amplitude (max − min)/2.
    pub amplitude: f64,
    /// Mid-level whose upward crossings delimit the cycles.
    pub level: f64,
    /// Hysteresis half-band used around the level.
    pub band: f64,
    /// Number of complete cycles found in the series.
    pub n_periods: usize,
    /// (max T − min T)/mean T over the last `spread_periods` cycles; `None` with one cycle.
    pub period_spread: Option<f64>,
    /// (max a − min a)/mean a over the same cycles; `None` with one cycle.
    pub amplitude_spread: Option<f64>,
    /// All complete cycles found, in time order (the last one is the period reported).
    pub cycles: Vec<Cycle>,
}

/// Mean ± amplitude [frequency] over the last full period of `ts` (see the module docs for the
/// method). Errors when the series is invalid, too short (< 4 samples), flat, or has fewer than
/// two accepted upward crossings.
pub fn last_full_period(
    ts: &TimeSeries,
    opts: &PeriodOptions,
) -> Result<PeriodStats, AnalysisError> {
    opts.check()?;
    ts.validate()?;
    if ts.len() < 4 {
        return Err(AnalysisError::TooShort {
            len: ts.len(),
            needed: 4,
        });
    }
    // 1. First level from the trailing window.
    let t_last = ts.t[ts.len() - 1];
    let t_from = t_last - opts.level_window_fraction * ts.span();
    let (lo, hi) = min_max(
        ts.t.iter()
            .zip(&ts.y)
            .filter(|(t, _)| **t >= t_from)
            .map(|(_, y)| *y),
    );
    if hi <= lo {
        return Err(AnalysisError::Flat { value: hi });
    }
    let level0 = 0.5 * (hi + lo);
    let band0 = opts.hysteresis * 0.5 * (hi - lo);
    let crossings0 = upward_crossings(ts, level0, band0, opts.crossing_fit);
    let cycles0 = cycles_between(ts, &crossings0, opts.parabolic_extrema);
    let Some(last0) = cycles0.last() else {
        return Err(AnalysisError::TooFewCrossings {
            found: crossings0.len(),
            level: level0,
            band: band0,
        });
    };
    // 3. Refinement on the last cycle's own mid-level and amplitude.
    let level1 = last0.mean();
    let band1 = opts.hysteresis * last0.amplitude();
    let refined = if band1 > 0.0 {
        cycles_between(
            ts,
            &upward_crossings(ts, level1, band1, opts.crossing_fit),
            opts.parabolic_extrema,
        )
    } else {
        Vec::new()
    };
    // Refinement can only lose all cycles in degenerate cases (a last cycle much smaller than
    // the window's range); then keep the first pass.
    let (level, band, cycles) = if refined.is_empty() {
        (level0, band0, cycles0)
    } else {
        (level1, band1, refined)
    };
    let Some(last) = cycles.last().copied() else {
        return Err(AnalysisError::TooFewCrossings {
            found: 0,
            level,
            band,
        });
    };
    // 4. Spread over the trailing cycles.
    let k = opts.spread_periods.min(cycles.len());
    let recent = &cycles[cycles.len() - k..];
    let rel_spread = |f: &dyn Fn(&Cycle) -> f64| -> Option<f64> {
        if recent.len() < 2 {
            return None;
        }
        let (lo, hi) = min_max(recent.iter().map(f));
        let mean = recent.iter().map(f).sum::<f64>() / recent.len() as f64;
        Some((hi - lo) / mean.abs())
    };
    let period_spread = rel_spread(&|c: &Cycle| c.period());
    let amplitude_spread = rel_spread(&|c: &Cycle| c.amplitude());
    Ok(PeriodStats {
        t_start: last.t_start,
        t_end: last.t_end,
        period: last.period(),
        frequency_hz: 1.0 / last.period(),
        max: last.max,
        min: last.min,
        mean: last.mean(),
        amplitude: last.amplitude(),
        level,
        band,
        n_periods: cycles.len(),
        period_spread,
        amplitude_spread,
        cycles,
    })
}

/// Max, min, mean and amplitude of `ts` over [t0, t1] (for example a quantity oscillating at
/// twice the frequency, evaluated over the period of another). Errors when fewer than one
/// sample falls in the window.
pub fn stats_over(
    ts: &TimeSeries,
    t0: f64,
    t1: f64,
    parabolic_extrema: bool,
) -> Result<Cycle, AnalysisError> {
    ts.validate()?;
    let idx: Vec<usize> = (0..ts.len())
        .filter(|&i| ts.t[i] >= t0 && ts.t[i] <= t1)
        .collect();
    if idx.is_empty() {
        return Err(AnalysisError::TooShort { len: 0, needed: 1 });
    }
    Ok(extremes(
        ts,
        idx[0],
        idx[idx.len() - 1],
        t0,
        t1,
        parabolic_extrema,
    ))
}

/// Accepted upward crossing times of `level` with hysteresis half-band `band` (Schmitt trigger,
/// see the module docs). With `fit`, each crossing time is the zero of the least-squares line
/// y = α + β t through the rising passage of the band (from the last sample below
/// `level − band` to the first above `level + band`): t* = t̄ + (level − ȳ)/β, which averages
/// sample noise over the passage; without `fit` (or when the fit is degenerate: β ≤ 0 or t*
/// outside the passage) it is the linear interpolation between the two samples that bracket
/// the last upward crossing of the level.
pub fn upward_crossings(ts: &TimeSeries, level: f64, band: f64, fit: bool) -> Vec<f64> {
    #[derive(PartialEq)]
    enum State {
        Unknown,
        Low,
        High,
    }
    let mut state = State::Unknown;
    let mut last_up: Option<f64> = None;
    let mut last_low = 0usize;
    let mut out = Vec::new();
    for i in 0..ts.len() {
        let y = ts.y[i];
        if i > 0 {
            let y0 = ts.y[i - 1];
            if y0 <= level && y > level {
                let (t0, t1) = (ts.t[i - 1], ts.t[i]);
                last_up = Some(t0 + (level - y0) / (y - y0) * (t1 - t0));
            }
        }
        if y < level - band {
            state = State::Low;
            last_low = i;
        } else if y > level + band && state != State::High {
            if state == State::Low
                && let Some(tc) = last_up
            {
                let fitted = if fit {
                    passage_fit(ts, last_low, i, level)
                } else {
                    None
                };
                out.push(fitted.unwrap_or(tc));
            }
            state = State::High;
        }
    }
    out
}

/// Zero of the least-squares line through samples `a..=b` shifted by `level`.
fn passage_fit(ts: &TimeSeries, a: usize, b: usize, level: f64) -> Option<f64> {
    let n = (b - a + 1) as f64;
    let t_mean = ts.t[a..=b].iter().sum::<f64>() / n;
    let y_mean = ts.y[a..=b].iter().sum::<f64>() / n;
    let (mut stt, mut sty) = (0.0, 0.0);
    for k in a..=b {
        let dt = ts.t[k] - t_mean;
        stt += dt * dt;
        sty += dt * (ts.y[k] - y_mean);
    }
    let beta = sty / stt;
    if beta.is_nan() || beta <= 0.0 {
        return None;
    }
    let tc = t_mean + (level - y_mean) / beta;
    (tc >= ts.t[a] && tc <= ts.t[b]).then_some(tc)
}

/// Cycles between consecutive crossing times.
fn cycles_between(ts: &TimeSeries, crossings: &[f64], parabolic: bool) -> Vec<Cycle> {
    let mut out = Vec::with_capacity(crossings.len().saturating_sub(1));
    // Sample indices are found by a forward scan (crossings are sorted).
    let mut i = 0;
    for w in crossings.windows(2) {
        let (c0, c1) = (w[0], w[1]);
        while i < ts.len() && ts.t[i] < c0 {
            i += 1;
        }
        let first = i;
        let mut last = first;
        while last + 1 < ts.len() && ts.t[last + 1] <= c1 {
            last += 1;
        }
        if first >= ts.len() || ts.t[first] > c1 {
            continue;
        }
        out.push(extremes(ts, first, last, c0, c1, parabolic));
    }
    out
}

/// Max and min over samples `first..=last`, optionally refined by a parabola through the
/// extreme sample and its neighbours (neighbours may lie just outside the cycle).
fn extremes(
    ts: &TimeSeries,
    first: usize,
    last: usize,
    t_start: f64,
    t_end: f64,
    parabolic: bool,
) -> Cycle {
    let (mut imax, mut imin) = (first, first);
    for i in first..=last {
        if ts.y[i] > ts.y[imax] {
            imax = i;
        }
        if ts.y[i] < ts.y[imin] {
            imin = i;
        }
    }
    let (mut max, mut min) = (ts.y[imax], ts.y[imin]);
    if parabolic {
        if let Some(v) = parabola_vertex(ts, imax) {
            max = max.max(v);
        }
        if let Some(v) = parabola_vertex(ts, imin) {
            min = min.min(v);
        }
    }
    Cycle {
        t_start,
        t_end,
        max,
        min,
    }
}

/// Value at the vertex of the parabola through samples i−1, i, i+1 (Lagrange form, any
/// spacing), if the vertex lies between the outer two samples.
fn parabola_vertex(ts: &TimeSeries, i: usize) -> Option<f64> {
    if i == 0 || i + 1 >= ts.len() {
        return None;
    }
    let (t0, t1, t2) = (ts.t[i - 1], ts.t[i], ts.t[i + 1]);
    let (y0, y1, y2) = (ts.y[i - 1], ts.y[i], ts.y[i + 1]);
    // y(t) = y1 + b (t − t1) + a (t − t1)²; from the divided differences.
    let d01 = (y1 - y0) / (t1 - t0);
    let d12 = (y2 - y1) / (t2 - t1);
    let a = (d12 - d01) / (t2 - t0);
    if a == 0.0 {
        return None;
    }
    let b = d01 + a * (t1 - t0);
    let tv = -b / (2.0 * a);
    if tv < t0 - t1 || tv > t2 - t1 {
        return None;
    }
    Some(y1 + b * tv + a * tv * tv)
}

fn min_max(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// The settled value of a steady signal and how settled it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyStats {
    /// Time average over the window, (1/(t₁ − t₀)) ∫ y dt by the trapezoidal rule.
    pub value: f64,
    /// Minimum over the window.
    pub min: f64,
    /// Maximum over the window.
    pub max: f64,
    /// Least-squares slope dy/dt over the window [unit/s].
    pub slope_per_s: f64,
    /// Start of the window actually used [s].
    pub t_start: f64,
    /// End of the window [s].
    pub t_end: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Standard error of `value` from the signal's integrated autocorrelation time
    /// ([`crate::integrated_autocorrelation`], the samples taken as uniform at the window's
    /// mean spacing); `None` where it cannot be estimated (a trend, or a window shorter than a
    /// few correlation times of its own signal).
    pub uncertainty: Option<MeanUncertainty>,
}

impl SteadyStats {
    /// Range max − min over the window.
    pub fn range(&self) -> f64 {
        self.max - self.min
    }
    /// Drift over the window: |slope| · (t₁ − t₀).
    pub fn drift(&self) -> f64 {
        self.slope_per_s.abs() * (self.t_end - self.t_start)
    }
    /// Range relative to the value, (max − min)/|value| (∞ when the value is 0).
    pub fn rel_range(&self) -> f64 {
        self.range() / self.value.abs()
    }
    /// Drift relative to the value, drift/|value| (∞ when the value is 0).
    pub fn rel_drift(&self) -> f64 {
        self.drift() / self.value.abs()
    }
    /// Settledness test: both the relative range and the relative drift are ≤ `rel_tol`.
    pub fn is_settled(&self, rel_tol: f64) -> bool {
        self.rel_range() <= rel_tol && self.rel_drift() <= rel_tol
    }
}

/// Settled value over the trailing `window` seconds of a steady signal: the time average, the
/// range and the least-squares slope (see [`SteadyStats`]). A window longer than the series
/// uses the whole series. Errors when the window holds fewer than 2 samples or `window` ≤ 0.
pub fn settled(ts: &TimeSeries, window: f64) -> Result<SteadyStats, AnalysisError> {
    if !(window > 0.0 && window.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "window",
            value: window,
            allowed: "finite and > 0 s",
        });
    }
    ts.validate()?;
    let w = ts.tail(window);
    if w.len() < 2 {
        return Err(AnalysisError::TooShort {
            len: w.len(),
            needed: 2,
        });
    }
    let (t0, t1) = (w.t[0], w.t[w.len() - 1]);
    let integral: f64 = (1..w.len())
        .map(|i| 0.5 * (w.y[i] + w.y[i - 1]) * (w.t[i] - w.t[i - 1]))
        .sum();
    let value = integral / (t1 - t0);
    let n = w.len() as f64;
    let t_mean = w.t.iter().sum::<f64>() / n;
    let y_mean = w.y.iter().sum::<f64>() / n;
    let (mut stt, mut sty) = (0.0, 0.0);
    for (t, y) in w.t.iter().zip(&w.y) {
        stt += (t - t_mean) * (t - t_mean);
        sty += (t - t_mean) * (y - y_mean);
    }
    let (min, max) = min_max(w.y.iter().copied());
    let uncertainty = mean_uncertainty(&w.y, (t1 - t0) / (w.len() - 1) as f64);
    Ok(SteadyStats {
        value,
        min,
        max,
        slope_per_s: sty / stt,
        t_start: t0,
        t_end: t1,
        samples: w.len(),
        uncertainty,
    })
}

/// Whether a signal oscillates (periodic) or settles (steady).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SignalKind {
    /// Settles to a constant: report the settled value.
    Steady,
    /// Oscillates: report mean ± amplitude [frequency].
    Periodic,
}

/// Relative amplitude below which [`detect_kind`] calls a signal steady: amplitude ≤
/// `STEADY_AMPLITUDE_FRACTION` · |mean|.
pub const STEADY_AMPLITUDE_FRACTION: f64 = 0.05;

/// Auto-detection of the kind: **periodic** when [`last_full_period`] finds at least two
/// complete cycles, the last two cycles' amplitudes agree within a factor 2 (not a decaying
/// start-up wiggle), and the amplitude exceeds [`STEADY_AMPLITUDE_FRACTION`] of |mean|
/// (a settled force with small noise is not an oscillation); otherwise **steady**.
pub fn detect_kind(ts: &TimeSeries, opts: &PeriodOptions) -> SignalKind {
    match last_full_period(ts, opts) {
        Ok(p) if p.n_periods >= 2 => {
            let prev = p.cycles[p.cycles.len() - 2].amplitude();
            let ratio = p.amplitude / prev;
            if (0.5..=2.0).contains(&ratio)
                && p.amplitude > STEADY_AMPLITUDE_FRACTION * p.mean.abs()
            {
                SignalKind::Periodic
            } else {
                SignalKind::Steady
            }
        }
        _ => SignalKind::Steady,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Deterministic uniform noise in [−1, 1] (xorshift64*), so tests are reproducible.
    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
            (v >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn sample(mut f: impl FnMut(f64) -> f64, t_end: f64, dt: f64) -> TimeSeries {
        let n = (t_end / dt).round() as usize;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
        let y = t.iter().map(|&t| f(t)).collect();
        TimeSeries { t, y }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn pure_sine_parabolic_refinement_is_exact_to_sampling_order() {
        // 1.93 Hz, 1 ms steps: 518 samples per period.
        let (m, a, f) = (1.25e-3, 0.0817, 1.93);
        let ts = sample(|t| m + a * (2.0 * PI * f * t + 0.3).sin(), 5.0, 1e-3);
        let p = last_full_period(&ts, &PeriodOptions::default()).unwrap();
        assert!(rel(p.amplitude, a) < 1e-6, "amp {}", p.amplitude);
        assert!((p.mean - m).abs() < 1e-8, "mean {}", p.mean);
        assert!(rel(p.frequency_hz, f) < 1e-5, "f {}", p.frequency_hz);
        // Upward crossings at t = (2πk − 0.3)/(2πf), k = 1…9 (t = 0 starts above the band, so
        // the trigger is not armed there): 9 crossings, 8 complete cycles.
        assert_eq!(p.n_periods, 8);
        assert!(p.period_spread.unwrap() < 1e-5);
    }

    #[test]
    fn coarse_sampling_parabola_beats_raw_samples() {
        // 20 samples per period: raw maxima under-read by up to (π/20)²/2 ≈ 1.2 %.
        let (a, f) = (1.0, 5.0);
        let dt = 1.0 / (f * 20.0);
        let ts = sample(|t| a * (2.0 * PI * f * t + 0.1234).sin(), 3.0, dt);
        let raw = last_full_period(
            &ts,
            &PeriodOptions {
                parabolic_extrema: false,
                ..Default::default()
            },
        )
        .unwrap();
        let par = last_full_period(&ts, &PeriodOptions::default()).unwrap();
        assert!(
            rel(par.amplitude, a) < 2e-3,
            "parabolic amp {}",
            par.amplitude
        );
        assert!(rel(par.amplitude, a) < rel(raw.amplitude, a));
        assert!(rel(par.frequency_hz, f) < 1e-3, "f {}", par.frequency_hz);
    }

    #[test]
    fn noise_does_not_create_extra_crossings() {
        // Noise of ±10 % of the amplitude, sampled every 0.2 ms: many raw zero crossings per
        // cycle, but exactly one accepted crossing per period.
        let (m, a, f) = (0.3, 2.0, 2.0);
        let mut noise = Noise(0x9E37_79B9_7F4A_7C15);
        let ts = sample(
            |t| m + a * (2.0 * PI * f * t).sin() + 0.2 * noise.next(),
            10.0,
            2e-4,
        );
        let raw_up = (1..ts.len())
            .filter(|&i| ts.y[i - 1] <= m && ts.y[i] > m)
            .count();
        assert!(
            raw_up > 40,
            "test signal should be noisy at the level: {raw_up}"
        );
        let two_point = PeriodOptions {
            parabolic_extrema: false,
            crossing_fit: false,
            ..Default::default()
        };
        let p = last_full_period(&ts, &two_point).unwrap();
        // 10 s at 2 Hz: sin starts at the level going up at t=0 (not armed yet), so crossings
        // at t = 0.5, 1.0, … 9.5 → 19 crossings, 18 cycles.
        assert_eq!(p.n_periods, 18, "cycles {:?}", p.cycles.len());
        // Each two-sample crossing time is jittered by noise/slope ≈ 0.2/(2π f a) ≈ 8 ms at
        // most; the period within 2 × that.
        assert!((p.period - 0.5).abs() < 0.016, "period {}", p.period);
        // Noise adds up to ±0.2 to extrema.
        assert!((p.amplitude - a).abs() < 0.2 + 1e-9, "amp {}", p.amplitude);
        assert!((p.mean - m).abs() < 0.2, "mean {}", p.mean);
        // The passage fit averages the noise over ~110 samples per crossing: the worst period
        // error over all 18 cycles drops well below the two-sample bound.
        let fit = last_full_period(&ts, &PeriodOptions::default()).unwrap();
        assert_eq!(fit.n_periods, 18);
        let worst = |p: &PeriodStats| {
            p.cycles
                .iter()
                .map(|c| (c.period() - 0.5).abs())
                .fold(0.0, f64::max)
        };
        assert!(worst(&fit) < 2e-3, "fit worst {}", worst(&fit));
        assert!(worst(&fit) < 0.5 * worst(&p));
    }

    #[test]
    fn drift_and_startup_transient() {
        // Amplitude grows as (1 − e^{−t/τ}) with τ = 1 s, mean decays from 5 to 0.5 with τ = 0.5 s,
        // plus a slow drift 0.01/s: the last period still gives the late-time values.
        let (a, f) = (1.0, 3.0);
        let y = |t: f64| {
            let amp = a * (1.0 - (-t / 1.0f64).exp());
            let mean = 0.5 + 4.5 * (-t / 0.5f64).exp() + 0.01 * t;
            mean + amp * (2.0 * PI * f * t).sin()
        };
        let t_end = 12.0;
        let ts = sample(y, t_end, 1e-3);
        let p = last_full_period(&ts, &PeriodOptions::default()).unwrap();
        assert!(rel(p.frequency_hz, f) < 1e-3, "f {}", p.frequency_hz);
        let mid = 0.5 * (p.t_start + p.t_end);
        let amp_true = a * (1.0 - (-mid).exp());
        assert!(rel(p.amplitude, amp_true) < 2e-3, "amp {}", p.amplitude);
        // Mean: the drift shifts max and min by ≤ 0.01 × T/2 each.
        assert!(
            (p.mean - (0.5 + 0.01 * mid)).abs() < 0.01 / f,
            "mean {}",
            p.mean
        );
        assert!(p.n_periods > 25);
    }

    #[test]
    fn too_short_and_flat_and_one_crossing_are_errors() {
        let short = TimeSeries::new(vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 0.0]).unwrap();
        assert!(matches!(
            last_full_period(&short, &PeriodOptions::default()),
            Err(AnalysisError::TooShort { len: 3, .. })
        ));
        let flat = sample(|_| 2.0, 1.0, 0.01);
        assert!(matches!(
            last_full_period(&flat, &PeriodOptions::default()),
            Err(AnalysisError::Flat { .. })
        ));
        // One period of −cos from its minimum: one armed upward crossing only (t = 0.25).
        let one = sample(|t| -(2.0 * PI * t).cos(), 1.0, 0.01);
        assert!(matches!(
            last_full_period(&one, &PeriodOptions::default()),
            Err(AnalysisError::TooFewCrossings { found: 1, .. })
        ));
        // Two crossings (t = 0.25, 1.25) are enough.
        let two = sample(|t| -(2.0 * PI * t).cos(), 1.5, 0.01);
        let p = last_full_period(&two, &PeriodOptions::default()).unwrap();
        assert_eq!(p.n_periods, 1);
        assert_eq!(p.period_spread, None);
        assert!(rel(p.period, 1.0) < 1e-3);
    }

    #[test]
    fn invalid_series_and_options_are_errors() {
        let bad = TimeSeries {
            t: vec![0.0, 1.0, 1.0, 2.0],
            y: vec![0.0; 4],
        };
        assert!(matches!(
            bad.validate(),
            Err(AnalysisError::NotIncreasing { index: 2, .. })
        ));
        let nan = TimeSeries {
            t: vec![0.0, 1.0],
            y: vec![0.0, f64::NAN],
        };
        assert!(matches!(
            nan.validate(),
            Err(AnalysisError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            TimeSeries::new(vec![0.0], vec![]),
            Err(AnalysisError::LengthMismatch { t: 1, y: 0 })
        ));
        let ts = sample(|t| t.sin(), 10.0, 0.1);
        let opts = PeriodOptions {
            hysteresis: 1.5,
            ..Default::default()
        };
        assert!(matches!(
            last_full_period(&ts, &opts),
            Err(AnalysisError::InvalidOption {
                name: "hysteresis",
                ..
            })
        ));
    }

    #[test]
    fn settled_value_range_and_drift() {
        // Exponential approach to 14.29 plus a tiny drift: value and slope measured.
        let ts = sample(
            |t| 14.29 * (1.0 - (-t / 0.3f64).exp()) + 1e-3 * t,
            10.0,
            1e-2,
        );
        let s = settled(&ts, 2.0).unwrap();
        assert!((s.value - (14.29 + 9e-3)).abs() < 1e-4, "value {}", s.value);
        assert!(
            (s.slope_per_s - 1e-3).abs() < 1e-6,
            "slope {}",
            s.slope_per_s
        );
        assert!(s.is_settled(1e-3));
        assert!(!s.is_settled(1e-4));
        // The whole series is not settled.
        let all = settled(&ts, 100.0).unwrap();
        assert_eq!(all.samples, ts.len());
        assert!(!all.is_settled(0.1));
        assert!(matches!(
            settled(&ts, 0.0),
            Err(AnalysisError::InvalidOption { .. })
        ));
        let one = TimeSeries::new(vec![0.0], vec![1.0]).unwrap();
        assert!(matches!(
            settled(&one, 1.0),
            Err(AnalysisError::TooShort { len: 1, .. })
        ));
    }

    #[test]
    fn kind_detection() {
        let opts = PeriodOptions::default();
        let osc = sample(|t| 0.2 + (2.0 * PI * 2.0 * t).sin(), 5.0, 1e-3);
        assert_eq!(detect_kind(&osc, &opts), SignalKind::Periodic);
        let mut noise = Noise(42);
        let steady = sample(|_| 14.3 + 0.05 * noise.next(), 5.0, 1e-3);
        assert_eq!(detect_kind(&steady, &opts), SignalKind::Steady);
        // A decaying start-up wiggle settling to a constant.
        let decay = sample(
            |t| 1.0 + 0.5 * (-t * 3.0).exp() * (2.0 * PI * 2.0 * t).sin(),
            5.0,
            1e-3,
        );
        assert_eq!(detect_kind(&decay, &opts), SignalKind::Steady);
    }

    #[test]
    fn stats_over_window() {
        let ts = sample(|t| (2.0 * PI * t).sin(), 2.0, 1e-3);
        let c = stats_over(&ts, 0.0, 1.0, true).unwrap();
        assert!((c.max - 1.0).abs() < 1e-9 && (c.min + 1.0).abs() < 1e-9);
        assert!(stats_over(&ts, 5.0, 6.0, true).is_err());
    }
}

/// The benchmark numbers recomputed from the Featflow reference series (data README):
/// FSI2 u_y = 1.2535 ± 81.656 mm at 1.9306 Hz, FSI3 1.4507 ± 34.916 mm at 5.4736 Hz.
///
/// Tolerance 0.1 % on each of mean, amplitude and frequency. The stored series has 6
/// significant digits (1e-7 m at the peaks), so the mean's rounding error is ≤ 1e-7 m
/// ≈ 0.008 % of 1.25 mm: the 0.1 % test on the mean is meaningful. Raw sample extrema and
/// parabola-refined extrema differ by 0.014 % in the mean; both pass.
#[cfg(test)]
mod featflow_tests {
    use super::*;
    use crate::data::featflow_series;

    fn check(case: &str, mean_mm: f64, amp_mm: f64, f_hz: f64, cycles: usize, window: (f64, f64)) {
        let ts = featflow_series(case).unwrap();
        for (parabolic_extrema, crossing_fit) in [(true, true), (false, false), (true, false)] {
            let opts = PeriodOptions {
                parabolic_extrema,
                crossing_fit,
                ..Default::default()
            };
            let p = last_full_period(&ts, &opts).unwrap();
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            let msg = format!(
                "{case} (parabolic {parabolic_extrema}, fit {crossing_fit}): {:.5} ± {:.5} mm \
                 [{:.5} Hz]",
                p.mean * 1e3,
                p.amplitude * 1e3,
                p.frequency_hz
            );
            assert!(rel(p.mean * 1e3, mean_mm) < 1e-3, "mean: {msg}");
            assert!(rel(p.amplitude * 1e3, amp_mm) < 1e-3, "amplitude: {msg}");
            assert!(rel(p.frequency_hz, f_hz) < 1e-3, "frequency: {msg}");
            assert_eq!(p.n_periods, cycles, "{msg}");
            // The last period lies where the zero-crossing evaluation put it (the mid-level
            // of ~1.3 mm shifts the crossings by ~1 ms).
            assert!(
                (p.t_start - window.0).abs() < 3e-3,
                "start {} {msg}",
                p.t_start
            );
            assert!((p.t_end - window.1).abs() < 3e-3, "end {} {msg}", p.t_end);
        }
    }

    #[test]
    fn featflow_fsi2_last_period() {
        check("fsi2", 1.2535, 81.656, 1.9306, 8, (13.689, 14.207));
    }

    #[test]
    fn featflow_fsi3_last_period() {
        check("fsi3", 1.4507, 34.916, 5.4736, 7, (6.230, 6.413));
    }

    #[test]
    fn featflow_spreads_match_the_reference_regularity() {
        // FSI3: per-cycle amplitude 34.89–35.12 mm over all cycles; over the last four cycles
        // the spread is below 0.2 %; FSI2 is regular to 1e-4.
        let p3 =
            last_full_period(&featflow_series("fsi3").unwrap(), &PeriodOptions::default()).unwrap();
        let a = p3.amplitude_spread.unwrap();
        assert!(a > 1e-4 && a < 2e-3, "fsi3 amplitude spread {a}");
        let p2 =
            last_full_period(&featflow_series("fsi2").unwrap(), &PeriodOptions::default()).unwrap();
        assert!(p2.period_spread.unwrap() < 1e-4 && p2.amplitude_spread.unwrap() < 1e-4);
    }
}
