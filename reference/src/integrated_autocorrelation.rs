//! Standard error of the time average of a correlated, stationary signal, from its integrated
//! autocorrelation time with Sokal's automatic window.
//!
//! A. D. Sokal, "Monte Carlo methods in statistical mechanics: foundations and new
//! algorithms", in *Functional Integration*, NATO ASI Series B 361 (1997) 131–192, §3
//! (N. Madras, A. D. Sokal, J. Stat. Phys. 50 (1988) 109, for the windowed estimator):
//!
//! - autocovariance of the deviations dᵢ = yᵢ − ȳ: C(k) = (1/n) Σᵢ dᵢ dᵢ₊ₖ, ρ(k) = C(k)/C(0);
//! - integrated autocorrelation time, windowed: τ(M) = ½ + Σ_{k=1}^{M} ρ(k) (in samples);
//! - automatic window: the smallest M with M ≥ c τ(M), c = [`SOKAL_WINDOW_FACTOR`];
//! - variance of the mean: var(ȳ) ≈ 2 τ C(0) / n, so the standard error is
//!   s = √(2 τ C(0) / n).
//!
//! Why it is here: the SPH forces and the plate of a "steady" coupled case (FSI1) carry slow,
//! random wander (`docs/fsi.md`, "FSI1"); a time average over a window reported without its
//! uncertainty reads as a measurement when it is noise. The estimate assumes a stationary
//! signal; a trend (the transient not over) shows as no window being found, and then no
//! standard error is given rather than a wrong one. A window shorter than the signal's slowest
//! fluctuation cannot see that fluctuation: measured on FSI1 at Δx = 0.01, the trailing 1.5 s
//! gave u_y(A) = −0.080 ± 0.079 mm (τ = 0.085 s) where the 57 s mean is 0.866 ± 0.087 mm
//! (τ = 0.82 s). The standard error is only as good as the window is long.

/// Sokal's window factor c (Sokal 1997 recommends c ≈ 4–6 for signals whose autocorrelation
/// is roughly exponential; 5 is the middle).
pub const SOKAL_WINDOW_FACTOR: f64 = 5.0;

/// The series is reduced to at most this many block means before the autocovariance is
/// formed, which bounds the cost at O(n + N_max · M). Block means of k consecutive uniform
/// samples are again a uniform series with the same mean and, for k ≪ τ, the same variance of
/// the mean.
pub const MAX_BLOCKS: usize = 4096;

/// Fewest (block) samples an estimate is made from.
pub const MIN_SAMPLES: usize = 16;

/// The uncertainty of a time average.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanUncertainty {
    /// Standard error of the mean, √(2 τ C(0) / n), in the signal's unit.
    pub std_error: f64,
    /// Integrated autocorrelation time τ [s] (τ in samples × the sample spacing).
    pub tau_s: f64,
    /// Standard deviation √C(0) of the signal over the window.
    pub std_dev: f64,
    /// Length of the window over τ, T/τ: the number of "independent" pieces the mean is made
    /// of, ½ of the effective sample size. Sokal asks for T ≫ 1000 τ for τ itself to be
    /// accurate; below ≈ 20 the standard error is a rough guide (its own error is ≈ √(2M/n)).
    pub windows_per_tau: f64,
}

/// Standard error of the mean of `y`, sampled uniformly at `dt` seconds (see the module docs).
/// `None` when there are fewer than [`MIN_SAMPLES`] samples, `dt` is not positive and finite, or
/// Sokal's window does not close within half the series (a trend, or a series too short for
/// its own correlation). A constant signal has standard error 0 and τ = ½ dt. Where the series
/// is reduced to blocks of k samples, its last n mod k samples are left out of the estimate.
pub fn mean_uncertainty(y: &[f64], dt: f64) -> Option<MeanUncertainty> {
    if !(dt > 0.0 && dt.is_finite()) || y.len() < MIN_SAMPLES {
        return None;
    }
    // block means, so that the lag sum stays bounded for long, slowly varying series
    let k = y.len().div_ceil(MAX_BLOCKS);
    let blocks: Vec<f64> = y
        .chunks_exact(k)
        .map(|c| c.iter().sum::<f64>() / k as f64)
        .collect();
    let dt_b = dt * k as f64;
    let n = blocks.len();
    if n < MIN_SAMPLES {
        return None;
    }
    let mean = blocks.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = blocks.iter().map(|v| v - mean).collect();
    let autocovariance = |lag: usize| -> f64 {
        d[..n - lag]
            .iter()
            .zip(&d[lag..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / n as f64
    };
    let c0 = autocovariance(0);
    let std_dev = c0.sqrt();
    if c0 == 0.0 {
        return Some(MeanUncertainty {
            std_error: 0.0,
            tau_s: 0.5 * dt_b,
            std_dev,
            windows_per_tau: f64::INFINITY,
        });
    }
    let mut tau = 0.5;
    for m in 1..n / 2 {
        tau += autocovariance(m) / c0;
        if m as f64 >= SOKAL_WINDOW_FACTOR * tau {
            // a negative τ (anti-correlated noise summed to below zero) is not an estimate
            if tau <= 0.0 {
                return None;
            }
            let std_error = (2.0 * tau * c0 / n as f64).sqrt();
            return Some(MeanUncertainty {
                std_error,
                tau_s: tau * dt_b,
                std_dev,
                windows_per_tau: n as f64 / tau,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic AR(1) series x_{i+1} = φ x_i + e_i with uniform noise from a small
    /// linear congruential generator (no external crate; reproducible).
    fn ar1(n: usize, phi: f64, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                x = phi * x + next();
                x
            })
            .collect()
    }

    #[test]
    fn white_noise_has_tau_one_half_and_the_classical_standard_error() {
        let y = ar1(4000, 0.0, 7);
        let u = mean_uncertainty(&y, 1.0).unwrap();
        assert!((u.tau_s - 0.5).abs() < 0.1, "tau {}", u.tau_s);
        let classical = u.std_dev / (y.len() as f64).sqrt();
        assert!(
            (u.std_error / classical - 1.0).abs() < 0.1,
            "se {} classical {classical}",
            u.std_error
        );
    }

    #[test]
    fn ar1_tau_matches_the_closed_form() {
        // τ_int = ½ (1 + φ)/(1 − φ) for AR(1): φ = 0.9 gives 9.5 samples
        let phi = 0.9;
        let exact = 0.5 * (1.0 + phi) / (1.0 - phi);
        let y = ar1(4000, phi, 11);
        let u = mean_uncertainty(&y, 0.01).unwrap();
        let tau = u.tau_s / 0.01;
        assert!((tau / exact - 1.0).abs() < 0.25, "tau {tau} exact {exact}");
    }

    #[test]
    fn the_standard_error_covers_the_scatter_of_independent_means() {
        // 40 independent AR(1) series: the spread of their means is what the standard error
        // estimates (the spread itself is known to ≈ 1/√78 = 11 %)
        let (means, estimates): (Vec<f64>, Vec<f64>) = (0..40)
            .map(|s| {
                let y = ar1(2000, 0.95, 100 + s);
                let mean = y.iter().sum::<f64>() / y.len() as f64;
                (mean, mean_uncertainty(&y, 1.0).unwrap().std_error)
            })
            .unzip();
        let m = means.iter().sum::<f64>() / means.len() as f64;
        let spread =
            (means.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (means.len() - 1) as f64).sqrt();
        let typical = estimates.iter().sum::<f64>() / estimates.len() as f64;
        assert!(
            (typical / spread - 1.0).abs() < 0.25,
            "estimated {typical} observed {spread}"
        );
    }

    #[test]
    fn block_means_keep_the_estimate() {
        // the same AR(1) series, long enough to be reduced to blocks
        let phi = 0.99;
        let y = ar1(3 * MAX_BLOCKS, phi, 3);
        let u = mean_uncertainty(&y, 1.0).unwrap();
        let direct_tau = 0.5 * (1.0 + phi) / (1.0 - phi);
        assert!(
            (u.tau_s / direct_tau - 1.0).abs() < 0.3,
            "tau {} exact {direct_tau}",
            u.tau_s
        );
    }

    #[test]
    fn a_trend_has_no_standard_error() {
        let y: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        assert_eq!(mean_uncertainty(&y, 1.0), None);
    }

    #[test]
    fn a_constant_has_zero_standard_error_and_short_series_none() {
        let u = mean_uncertainty(&[2.0; 100], 0.5).unwrap();
        assert_eq!(u.std_error, 0.0);
        assert_eq!(mean_uncertainty(&[1.0, 2.0, 3.0], 1.0), None);
        assert_eq!(mean_uncertainty(&[1.0; 100], 0.0), None);
    }
}
