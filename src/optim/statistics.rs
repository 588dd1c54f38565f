//! Statistics of samples, as numpy computes them: the one home of the mean, the sample
//! standard deviation and the quantile that the Monte Carlo summaries, the hold-out
//! validation and `mfde bench-suite` use, and of the standard error of a mean of `n`
//! values, by formula and from disjoint blocks.

/// Arithmetic mean; NaN for no values.
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Sample standard deviation (divisor n - 1, numpy's `ddof=1`); NaN for fewer than two
/// values.
pub fn sample_sd(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    let mean = mean(values);
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
}

/// The standard error of the mean of `n` values drawn like `sample`'s, two ways.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandardError {
    /// Values per mean.
    pub n: usize,
    /// `sd(sample) / sqrt(n)`: what independent draws give.
    pub formula: f64,
    /// Disjoint blocks of `n` consecutive values the sample holds (a shorter rest is
    /// left out).
    pub blocks: usize,
    /// The sample standard deviation of the blocks' means: measured, without assuming
    /// independence; NaN for fewer than two blocks.
    pub empirical: f64,
}

/// The standard error of an `n`-value mean from `sample` (in drawing order): by the
/// formula and as the spread of the means of disjoint blocks of `n` values.
pub fn standard_error(sample: &[f64], n: usize) -> StandardError {
    let n = n.max(1);
    let block_means: Vec<f64> = sample.chunks_exact(n).map(mean).collect();
    StandardError {
        n,
        formula: sample_sd(sample) / (n as f64).sqrt(),
        blocks: block_means.len(),
        empirical: sample_sd(&block_means),
    }
}

/// Quantile `p` of sorted values by linear interpolation between order statistics
/// (numpy's default, Hyndman-Fan type 7); NaN for no values.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n => {
            let position = p * (n - 1) as f64;
            let below = position.floor() as usize;
            let above = (below + 1).min(n - 1);
            let weight = position - below as f64;
            sorted[below] + weight * (sorted[above] - sorted[below])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy_and_nothing_has_none() {
        // numpy: np.percentile([1, 2, 4, 8], [0, 25, 50, 75, 100]).
        let sorted = [1.0, 2.0, 4.0, 8.0];
        let levels = [0.0, 0.25, 0.5, 0.75, 1.0];
        let expected = [1.0, 1.75, 3.0, 5.0, 8.0];
        for (p, want) in levels.into_iter().zip(expected) {
            assert_eq!(quantile(&sorted, p), want, "p = {p}");
        }
        assert_eq!(quantile(&[2.5], 0.3), 2.5);
        assert!(quantile(&[], 0.5).is_nan());
    }

    #[test]
    fn mean_and_sd_match_numpy() {
        // np.mean, np.std(ddof=1) of [2, 4, 4, 4, 5, 5, 7, 9]: 5 and sqrt(32 / 7).
        let values = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_eq!(mean(&values), 5.0);
        assert!((sample_sd(&values) - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        assert!(sample_sd(&[1.0]).is_nan());
        assert!(mean(&[]).is_nan());
    }

    #[test]
    fn standard_error_by_formula_and_from_blocks() {
        // Blocks of 2: means 2, 6, 10, 14 (sd sqrt(80 / 3)); the rest [17] is left out.
        let sample = [1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0, 17.0];
        let se = standard_error(&sample, 2);
        assert_eq!((se.n, se.blocks), (2, 4));
        assert!((se.formula - sample_sd(&sample) / 2f64.sqrt()).abs() < 1e-15);
        assert!((se.empirical - (80.0f64 / 3.0).sqrt()).abs() < 1e-12);
        // n = 1: the blocks are the values themselves, so both ways agree.
        let one = standard_error(&sample, 1);
        assert_eq!((one.blocks, one.formula), (9, one.empirical));
        // One block only: no spread to measure.
        let whole = standard_error(&sample, 5);
        assert_eq!(whole.blocks, 1);
        assert!(whole.empirical.is_nan() && whole.formula.is_finite());
    }

    #[test]
    fn block_means_of_independent_draws_agree_with_the_formula() {
        // A fixed pseudo-random sample (xorshift): for independent values the two
        // estimates of the standard error of a 16-value mean agree within their noise.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let sample: Vec<f64> = (0..4096)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        let se = standard_error(&sample, 16);
        assert_eq!(se.blocks, 256);
        let ratio = se.empirical / se.formula;
        assert!((0.85..1.15).contains(&ratio), "{ratio}");
    }
}
