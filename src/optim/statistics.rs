//! Order statistics of samples, as numpy computes them: the one home of the
//! quantile that the Monte Carlo summaries and `mfde bench-suite` use.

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
}
