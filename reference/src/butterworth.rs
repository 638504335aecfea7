//! Zero-phase Butterworth low-pass filter: a digital Butterworth filter applied forward and
//! backward over a uniformly sampled series.
//!
//! * Design: the analog Butterworth low-pass of order N (S. Butterworth, "On the theory of
//!   filter amplifiers", Wireless Engineer 7, 1930, 536–541) has its poles on the circle
//!   |s| = Ω_c at angles φ_k = π(2k + 1)/(2N) from the imaginary axis; each conjugate pair is
//!   the section Ω_c²/(s² + 2 sin φ_k Ω_c s + Ω_c²), an odd order adds Ω_c/(s + Ω_c). The
//!   digital filter follows from the bilinear transform s = 2 f_s (1 − z⁻¹)/(1 + z⁻¹) with the
//!   cut-off pre-warped, Ω_c = 2 f_s tan(π f_c/f_s), so that the −3 dB point is exactly f_c
//!   (A. V. Oppenheim, R. W. Schafer, "Discrete-Time Signal Processing", 3rd ed., 2010, §7.2).
//!   With w = tan(π f_c/f_s) and q = 2 sin φ_k a section is
//!   H(z) = w²(1 + 2z⁻¹ + z⁻²) / ((1 + qw + w²) + (2w² − 2) z⁻¹ + (1 − qw + w²) z⁻²),
//!   the first-order one H(z) = w(1 + z⁻¹)/((1 + w) + (w − 1) z⁻¹). Sections are run in
//!   cascade (transposed direct form II), which stays accurate at the low f_c/f_s of force
//!   probes (f_c/f_s ≈ 0.02).
//! * Forward–backward filtering (J. Kormylo, V. Jain, "Two-pass recursive digital filter with
//!   zero phase shift", IEEE Trans. ASSP 22, 1974, 384–387): the series is filtered, reversed,
//!   filtered again and reversed back, so the phase shifts cancel and the magnitude response is
//!   |H(f)|² = 1/(1 + (tan(πf/f_s)/tan(πf_c/f_s))^{2N}) ([`Butterworth::zero_phase_gain`]).
//! * Ends: the series is extended at each end by its point reflection about the end sample,
//!   x₋ᵢ = 2x₀ − xᵢ (value and slope continue), [`Butterworth::pad_len`] samples long, and each
//!   pass starts from the steady state of a constant input equal to its first sample, so that
//!   the start-up transient of the recursion dies out in the padding. The end sample's own
//!   noise still pins the filtered ends: within [`Butterworth::edge_s`] = 3/f_c of either end
//!   the result is not trusted ([`Butterworth::trusted_span`]); beyond it the error is that of
//!   the interior (tests).

use thiserror::Error;

/// Errors of the filter design and application.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FilterError {
    /// A parameter is outside its range.
    #[error("low-pass filter: {name} = {value} is out of range: {allowed}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The series is too short to be filtered.
    #[error("low-pass filter: the series has {len} samples, at least {needed} are needed")]
    TooShort {
        /// Samples given.
        len: usize,
        /// Samples needed.
        needed: usize,
    },
}

/// One second-order (or first-order, b2 = a2 = 0) section, normalised to a0 = 1.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    /// Filters `x` in place (transposed direct form II), starting from the steady state of a
    /// constant input x[0] (unit DC gain: the output starts at x[0] too).
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        // Steady state of y = b0 x + z1, z1' = b1 x − a1 y + z2, z2' = b2 x − a2 y at x = y = x0.
        let mut z2 = (b2 - a2) * x0;
        let mut z1 = (b1 - a1) * x0 + z2;
        for v in x.iter_mut() {
            let xi = *v;
            let y = b0 * xi + z1;
            z1 = b1 * xi - a1 * y + z2;
            z2 = b2 * xi - a2 * y;
            *v = y;
        }
    }
}

/// A digital Butterworth low-pass filter of order N, cut-off f_c, sample rate f_s.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
    sections: Vec<Section>,
}

impl Butterworth {
    /// Designs the filter (module docs). `order` in 1..=16; 0 < `cutoff_hz` < f_s/2.
    pub fn design(
        order: usize,
        cutoff_hz: f64,
        sample_rate_hz: f64,
    ) -> Result<Butterworth, FilterError> {
        if !(1..=16).contains(&order) {
            return Err(FilterError::InvalidParameter {
                name: "order",
                value: order as f64,
                allowed: "1 to 16",
            });
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::InvalidParameter {
                name: "sample rate [Hz]",
                value: sample_rate_hz,
                allowed: "a positive number",
            });
        }
        if !(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz) {
            return Err(FilterError::InvalidParameter {
                name: "cut-off [Hz]",
                value: cutoff_hz,
                allowed: "between 0 and half the sample rate",
            });
        }
        let w = (std::f64::consts::PI * cutoff_hz / sample_rate_hz).tan();
        let w2 = w * w;
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        for k in 0..order / 2 {
            let phi = std::f64::consts::PI * (2 * k + 1) as f64 / (2 * order) as f64;
            let q = 2.0 * phi.sin();
            let a0 = 1.0 + q * w + w2;
            sections.push(Section {
                b: [w2 / a0, 2.0 * w2 / a0, w2 / a0],
                a: [(2.0 * w2 - 2.0) / a0, (1.0 - q * w + w2) / a0],
            });
        }
        if order % 2 == 1 {
            let a0 = 1.0 + w;
            sections.push(Section {
                b: [w / a0, w / a0, 0.0],
                a: [(w - 1.0) / a0, 0.0],
            });
        }
        Ok(Butterworth {
            order,
            cutoff_hz,
            sample_rate_hz,
            sections,
        })
    }

    /// The order N.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The cut-off f_c [Hz] (−3 dB of one pass, −6 dB of the forward–backward filter).
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The sample rate f_s [Hz].
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Length of the reflected extension at each end [samples]: three cut-off periods,
    /// 3 f_s/f_c, over which the recursion's start-up transient decays.
    pub fn pad_len(&self) -> usize {
        (3.0 * self.sample_rate_hz / self.cutoff_hz).ceil() as usize
    }

    /// Duration at each end of a filtered series that carries the end transient [s]:
    /// the padding length, 3/f_c.
    pub fn edge_s(&self) -> f64 {
        self.pad_len() as f64 / self.sample_rate_hz
    }

    /// The part [t₀ + edge, t₁ − edge] of a filtered series spanning [t₀, t₁] that is free of
    /// the end transient; `None` when the series is shorter than two edges.
    pub fn trusted_span(&self, t0: f64, t1: f64) -> Option<(f64, f64)> {
        let e = self.edge_s();
        (t1 - t0 > 2.0 * e).then_some((t0 + e, t1 - e))
    }

    /// Magnitude of the forward–backward response at `f` [Hz]:
    /// |H(f)|² = 1/(1 + (tan(πf/f_s)/tan(πf_c/f_s))^{2N}) (zero phase).
    pub fn zero_phase_gain(&self, f: f64) -> f64 {
        let pi = std::f64::consts::PI;
        let r = (pi * f / self.sample_rate_hz).tan()
            / (pi * self.cutoff_hz / self.sample_rate_hz).tan();
        1.0 / (1.0 + r.abs().powi(2 * self.order as i32))
    }

    /// One causal pass over `x` (phase-shifting), from the steady state of x[0].
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            s.run(&mut y);
        }
        y
    }

    /// Zero-phase forward–backward filtering of `x` with reflected ends (module docs). Needs
    /// at least 3 samples; the padding is shortened to len − 1 on short series.
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, FilterError> {
        let n = x.len();
        if n < 3 {
            return Err(FilterError::TooShort { len: n, needed: 3 });
        }
        let pad = self.pad_len().min(n - 1);
        let (first, last) = (x[0], x[n - 1]);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * first - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * last - x[n - 1 - i]));
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        for s in &self.sections {
            s.run(&mut ext);
        }
        ext.reverse();
        Ok(ext[pad..pad + n].to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Amplitude and phase of the component at `f` of `y` (least squares on sin and cos over
    /// whole periods of the middle of the series).
    fn component(t: &[f64], y: &[f64], f: f64) -> (f64, f64) {
        let (mut ss, mut sc) = (0.0, 0.0);
        for (&t, &y) in t.iter().zip(y) {
            ss += y * (2.0 * PI * f * t).sin();
            sc += y * (2.0 * PI * f * t).cos();
        }
        let n = t.len() as f64;
        let (a, b) = (2.0 * ss / n, 2.0 * sc / n);
        (a.hypot(b), b.atan2(a))
    }

    #[test]
    fn design_errors_name_the_parameter() {
        let e = Butterworth::design(0, 10.0, 1000.0).unwrap_err();
        assert!(e.to_string().contains("order"), "{e}");
        let e = Butterworth::design(4, 600.0, 1000.0).unwrap_err();
        assert!(e.to_string().contains("cut-off"), "{e}");
        let e = Butterworth::design(4, 10.0, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("sample rate"), "{e}");
        let f = Butterworth::design(4, 10.0, 1000.0).unwrap();
        assert!(matches!(
            f.filtfilt(&[1.0, 2.0]),
            Err(FilterError::TooShort { len: 2, .. })
        ));
    }

    #[test]
    fn constants_pass_unchanged_and_one_pass_is_the_butterworth_response() {
        for order in [1, 2, 3, 4, 5] {
            let f = Butterworth::design(order, 20.0, 1000.0).unwrap();
            let y = f.filtfilt(&[3.5; 500]).unwrap();
            assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-12), "order {order}");
            // Steady-state response of one causal pass to sines at 0.5, 1 and 2 f_c matches
            // |H| = 1/sqrt(1 + (tan(πf/fs)/tan(πfc/fs))^2N); at f_c it is 1/√2.
            for ratio in [0.5, 1.0, 2.0] {
                let fr = ratio * 20.0;
                let t: Vec<f64> = (0..20000).map(|k| k as f64 / 1000.0).collect();
                let x: Vec<f64> = t.iter().map(|t| (2.0 * PI * fr * t).sin()).collect();
                let y = f.filter(&x);
                let (amp, _) = component(&t[10000..], &y[10000..], fr);
                let expected = f.zero_phase_gain(fr).sqrt();
                assert!(
                    (amp - expected).abs() < 2e-3,
                    "order {order} f {fr}: {amp} vs {expected}"
                );
            }
            assert!((f.zero_phase_gain(20.0) - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_phase_keeps_the_slow_component_and_removes_the_fast_one() {
        // 2 Hz sine of amplitude 1 plus a 60 Hz one of amplitude 0.5, f_c = 20 Hz, order 4.
        let f = Butterworth::design(4, 20.0, 1000.0).unwrap();
        let t: Vec<f64> = (0..4000).map(|k| k as f64 / 1000.0).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * PI * 2.0 * t + 0.3).sin() + 0.5 * (2.0 * PI * 60.0 * t).sin())
            .collect();
        let y = f.filtfilt(&x).unwrap();
        let (amp, phase) = component(&t, &y, 2.0);
        let (_, phase0) = component(&t, &x, 2.0);
        assert!((amp - 1.0).abs() < 1e-3, "slow amplitude {amp}");
        // Phase shift below 1e-3 rad (0.08 ms at 2 Hz).
        assert!((phase - phase0).abs() < 1e-3, "phase {phase} vs {phase0}");
        let (fast, _) = component(&t, &y, 60.0);
        assert!(fast < 0.5 * 2e-3, "fast amplitude left {fast}");
        // Pointwise over the trusted span (3/f_c = 0.15 s from the ends): within 1e-3 of the
        // slow sine (the interior error is the 60 Hz residue 0.5 × |H(60 Hz)|² ≈ 7e-5); at the
        // very ends the error is of the order of the noise.
        let (a, b) = f.trusted_span(t[0], t[t.len() - 1]).unwrap();
        assert!((a - 0.15).abs() < 1e-9 && (b - (3.999 - 0.15)).abs() < 1e-9);
        let err = |t: f64, y: f64| (y - (2.0 * PI * 2.0 * t + 0.3).sin()).abs();
        let worst = t
            .iter()
            .zip(&y)
            .filter(|(t, _)| **t >= a && **t <= b)
            .map(|(t, y)| err(*t, *y))
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-3,
            "largest deviation in the trusted span {worst}"
        );
        let interior = t
            .iter()
            .zip(&y)
            .filter(|(t, _)| **t >= 1.0 && **t <= 3.0)
            .map(|(t, y)| err(*t, *y))
            .fold(0.0, f64::max);
        assert!(interior < 1e-4, "interior deviation {interior}");
    }
}
