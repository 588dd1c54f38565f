//! Distance-based indicators: IGD and IGD+ measure how far a sampled true front is from
//! an approximation set; Schott's spacing measures how evenly the set is spread.

/// Inverted generational distance: the mean, over the reference front's points, of the
/// Euclidean distance to the nearest point of `points`. Returns `f64::INFINITY` for an
/// empty set (nothing approximates the front) and `NaN` for an empty front.
pub fn igd(points: &[Vec<f64>], front: &[Vec<f64>]) -> f64 {
    mean_nearest(points, front, |z, a| {
        z.iter()
            .zip(a)
            .map(|(z, a)| (a - z).powi(2))
            .sum::<f64>()
            .sqrt()
    })
}

/// IGD+ (Ishibuchi et al. 2015), for minimisation: like IGD but counting only the amount
/// by which a point is worse than the front point in each objective, `d+(z, a) =
/// sqrt(sum max(a_i - z_i, 0)^2)`, which makes it weakly Pareto compliant.
pub fn igd_plus(points: &[Vec<f64>], front: &[Vec<f64>]) -> f64 {
    mean_nearest(points, front, |z, a| {
        z.iter()
            .zip(a)
            .map(|(z, a)| (a - z).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt()
    })
}

fn mean_nearest(
    points: &[Vec<f64>],
    front: &[Vec<f64>],
    distance: impl Fn(&[f64], &[f64]) -> f64,
) -> f64 {
    let total: f64 = front
        .iter()
        .map(|z| {
            points
                .iter()
                .map(|a| distance(z, a))
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    total / front.len() as f64
}

/// Schott's spacing: the sample standard deviation (divisor `n - 1`) of each point's
/// Manhattan distance to its nearest neighbour in objective space. Zero means evenly
/// spaced; `NaN` for fewer than two points, where it is undefined.
pub fn spacing(points: &[Vec<f64>]) -> f64 {
    let n = points.len();
    if n < 2 {
        return f64::NAN;
    }
    let nearest: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i)
                .map(|j| {
                    points[i]
                        .iter()
                        .zip(&points[j])
                        .map(|(a, b)| (a - b).abs())
                        .sum()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mean = nearest.iter().sum::<f64>() / n as f64;
    let squares: f64 = nearest.iter().map(|d| (d - mean).powi(2)).sum();
    (squares / (n - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn igd_is_the_mean_nearest_euclidean_distance_from_the_front() {
        let front = vec![vec![0.0, 1.0], vec![1.0, 0.0]];
        let points = vec![vec![0.0, 2.0], vec![4.0, 4.0]];
        // (0,1) -> (0,2): 1. (1,0) -> (0,2): sqrt 5; -> (4,4): 5.
        assert!((igd(&points, &front) - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
        assert_eq!(igd(&front, &front), 0.0);
    }

    #[test]
    fn igd_plus_ignores_objectives_where_the_point_is_better() {
        let front = vec![vec![1.0, 1.0]];
        // Better in f1 by 0.5 (ignored), worse in f2 by 0.5: IGD+ 0.5; IGD would be 0.707.
        let points = vec![vec![0.5, 1.5]];
        assert!((igd_plus(&points, &front) - 0.5).abs() < 1e-15);
        assert!((igd(&points, &front) - 0.5f64.sqrt()).abs() < 1e-15);
        // A point dominating the front point has distance 0.
        assert_eq!(igd_plus(&[vec![0.0, 0.0]], &front), 0.0);
    }

    #[test]
    fn spacing_is_zero_for_even_spread_and_matches_a_hand_computation() {
        let even: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, 4.0 - i as f64]).collect();
        assert!(spacing(&even).abs() < 1e-15);
        // Nearest Manhattan distances: (0,0)->(1,0): 1, (1,0): 1, (3,0)->(1,0): 2.
        // Mean 4/3; squares 1/9 + 1/9 + 4/9 = 6/9; divided by 2 -> 1/3.
        let uneven = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![3.0, 0.0]];
        assert!((spacing(&uneven) - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!(spacing(&even[..1]).is_nan());
    }
}
