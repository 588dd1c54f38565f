//! Population diversity in decision space, the second input of the fuzzy controller.

use serde::{Deserialize, Serialize};

/// How the raw diversity `D` is normalised to [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DiversityMeasure {
    /// `D(g) / D(0)` (MODEL.md default).
    #[default]
    Init,
    /// `D(g) / sqrt(n)`, the largest possible distance in the unit cube being `sqrt(n)`.
    Diag,
    /// `D(g) / (sqrt(n) / 2)`: the spread relative to the largest mean distance to the
    /// centroid any population in the box can have (half of it on one corner, half on
    /// the opposite one). Never clipped; a uniform sample gives about `1 / sqrt(3)`.
    Box,
}

/// `D`: the mean Euclidean distance of the individuals to their centroid, each variable
/// scaled to [0, 1] by its bounds (a fixed variable contributes nothing).
pub fn mean_distance_to_centroid(xs: &[&[f64]], bounds: &[(f64, f64)]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let scale = |j: usize, v: f64| {
        let (lower, upper) = bounds[j];
        if upper > lower {
            (v - lower) / (upper - lower)
        } else {
            0.0
        }
    };
    let n = xs.len() as f64;
    let centroid: Vec<f64> = (0..bounds.len())
        .map(|j| xs.iter().map(|x| scale(j, x[j])).sum::<f64>() / n)
        .collect();
    xs.iter()
        .map(|x| {
            centroid
                .iter()
                .enumerate()
                .map(|(j, c)| (scale(j, x[j]) - c).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum::<f64>()
        / n
}

impl DiversityMeasure {
    /// The normalised diversity in [0, 1]; `initial` is `D(0)`. A population that started
    /// collapsed (`D(0) = 0`) has diversity 0.
    pub fn normalise(self, distance: f64, initial: f64, n_variables: usize) -> f64 {
        let reference = match self {
            DiversityMeasure::Init => initial,
            DiversityMeasure::Diag => (n_variables as f64).sqrt(),
            DiversityMeasure::Box => (n_variables as f64).sqrt() / 2.0,
        };
        if reference > 0.0 {
            (distance / reference).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_of_two_opposite_corners() {
        let a = [0.0, 10.0];
        let b = [2.0, 20.0];
        let d = mean_distance_to_centroid(&[&a, &b], &[(0.0, 2.0), (10.0, 20.0)]);
        assert!((d - 0.5_f64.sqrt()).abs() < 1e-12);
        assert_eq!(DiversityMeasure::Diag.normalise(d, 99.0, 2), 0.5);
        assert_eq!(DiversityMeasure::Init.normalise(d, d / 2.0, 2), 1.0);
        assert_eq!(DiversityMeasure::Init.normalise(d, 0.0, 2), 0.0);
        // Two opposite corners are the box's largest spread: exactly 1.
        assert_eq!(DiversityMeasure::Box.normalise(d, 99.0, 2), 1.0);
    }

    #[test]
    fn a_uniform_sample_sits_near_one_over_sqrt_3_in_the_box_measure() {
        use rand::Rng;
        let mut rng = crate::optim::rng::seeded(1);
        let n = 12;
        let xs: Vec<Vec<f64>> = (0..2000)
            .map(|_| (0..n).map(|_| rng.random::<f64>()).collect())
            .collect();
        let refs: Vec<&[f64]> = xs.iter().map(Vec::as_slice).collect();
        let d = mean_distance_to_centroid(&refs, &vec![(0.0, 1.0); n]);
        let div = DiversityMeasure::Box.normalise(d, 0.0, n);
        // The root mean square distance is sqrt(n / 12), i.e. 1 / sqrt(3) normalised;
        // the mean is a little below it.
        assert!((0.54..=1.0 / 3f64.sqrt()).contains(&div), "{div}");
    }
}
