//! Exact hypervolume of a set of objective vectors (minimisation) with respect to a
//! reference point: the Lebesgue measure of the region dominated by the set and bounded
//! by the reference.
//!
//! Two objectives use a sort and a sweep (O(n log n)); three objectives sweep slices along
//! the third objective keeping the two-dimensional front sorted (O(n^2), exact); four or
//! more use WFG (While, Bradstreet, Barone 2012): the total is the sum of exclusive
//! contributions, each computed from the "limited" set one dimension lower, which is then
//! solved by the same function.

/// The hypervolume dominated by `points` and bounded by `reference`, all objectives
/// minimised.
///
/// Points that do not strictly dominate the reference in every objective contribute
/// nothing and are ignored, as are points with a non-finite objective. Dominated and
/// duplicate points are allowed. An empty (or fully ignored) set has hypervolume 0.
///
/// # Panics
/// If a point's length differs from the reference's: that is a caller's bug, not data.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    for point in points {
        assert_eq!(
            point.len(),
            reference.len(),
            "hypervolume: a point has {} objectives but the reference point has {}",
            point.len(),
            reference.len()
        );
    }
    let m = reference.len();
    if m == 0 {
        return 0.0;
    }
    let mut inside = Vec::with_capacity(points.len() * m);
    for p in points {
        if p.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r) {
            // `+ 0.0` turns -0 into +0 and changes no other value: the sorts order by
            // `total_cmp`, which would put -0 before +0 where dominance sees them equal.
            inside.extend(p.iter().map(|v| v + 0.0));
        }
    }
    let mut order = Vec::new();
    let mut set = Vec::new();
    non_dominated(&inside, m, &mut order, &mut set);
    let mut levels: Vec<Level> = (0..m).map(|_| Level::default()).collect();
    volume(&set, reference, &mut levels)
}

/// Share of the ideal-to-nadir span by which [`derived_reference`] lies beyond the nadir.
pub const DERIVED_REFERENCE_MARGIN: f64 = 0.1;

/// A hypervolume reference point for a problem that gives none, from a set of objective
/// vectors (minimisation; a run passes its initial population's feasible members):
/// `r_j = nadir_j + 0.1 (nadir_j - ideal_j)`, per objective over the set.
///
/// Unlike `1.1 × nadir` this lies beyond the nadir whatever the sign of the values. An
/// objective with no spread in the set takes `0.1 |nadir_j|` as its margin, or 0.1 when
/// the nadir is 0, so that the reference still lies strictly beyond every point. `None`
/// for an empty set or one with a non-finite value.
pub fn derived_reference(points: &[Vec<f64>]) -> Option<Vec<f64>> {
    let first = points.first()?;
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let reference = (0..first.len())
        .map(|j| {
            let (ideal, nadir) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[j]), hi.max(p[j]))
                });
            let span = nadir - ideal;
            let margin = if span > 0.0 {
                DERIVED_REFERENCE_MARGIN * span
            } else if nadir != 0.0 {
                DERIVED_REFERENCE_MARGIN * nadir.abs()
            } else {
                DERIVED_REFERENCE_MARGIN
            };
            nadir + margin
        })
        .collect();
    Some(reference)
}

/// The buffers of one dimension of the recursion, reused by every subproblem of that
/// dimension, so that WFG's O(n^2) limited sets cost no allocation each. Sets are kept
/// flat, one point after another.
#[derive(Default)]
struct Level {
    /// A permutation of a set's points, each with its sort key (the sorts order keys
    /// and indices, not points).
    order: Vec<(f64, usize)>,
    /// The set in the order its sweep visits it.
    sorted: Vec<f64>,
    /// WFG: the set limited by one point, one objective fewer.
    limited: Vec<f64>,
    /// WFG: the non-dominated points of `limited`, the next dimension's set.
    kept: Vec<f64>,
    /// Three objectives: the 2-D front of the points swept so far.
    staircase: Vec<[f64; 2]>,
}

/// Hypervolume of a flat set whose points all strictly dominate the reference and are
/// mutually non-dominated and distinct, in the order [`non_dominated`] leaves them.
/// `levels` holds one [`Level`] per objective; the last is this dimension's.
///
/// Every sum below is taken in the order of the first implementation, which sorted the
/// set lexicographically and then, stably, by its sweep's objective: the results are
/// the same bits, checked against it in the tests.
fn volume(set: &[f64], reference: &[f64], levels: &mut [Level]) -> f64 {
    let m = reference.len();
    match (set.len() / m.max(1), m) {
        (0, _) | (_, 0) => 0.0,
        // One objective always leaves a single non-dominated point.
        (1, _) => box_volume(set, reference),
        (_, 2) => volume_2d(set, reference, &mut levels[1]),
        (_, 3) => volume_3d(set, reference, &mut levels[2]),
        _ => volume_wfg(set, reference, levels),
    }
}

/// Volume of the box between one point and the reference.
fn box_volume(point: &[f64], reference: &[f64]) -> f64 {
    point.iter().zip(reference).map(|(p, r)| r - p).product()
}

/// Two objectives: sorted by the first objective, a non-dominated set has the second
/// objective decreasing, so the dominated region is a staircase of rectangles.
fn volume_2d(set: &[f64], reference: &[f64], level: &mut Level) -> f64 {
    let Level { order, sorted, .. } = level;
    // Distinct non-dominated points differ in the first objective: no ties.
    order.clear();
    order.extend((0..set.len() / 2).map(|i| (set[2 * i], i)));
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    sorted.clear();
    for &(_, i) in order.iter() {
        sorted.extend_from_slice(&set[2 * i..2 * i + 2]);
    }
    let mut area = 0.0;
    let mut ceiling = reference[1];
    for p in sorted.chunks_exact(2) {
        if p[1] < ceiling {
            area += (reference[0] - p[0]) * (ceiling - p[1]);
            ceiling = p[1];
        }
    }
    area
}

/// Three objectives: sweep upwards along the third objective. Between two consecutive
/// third-objective values the dominated cross-section is the 2-D hypervolume of the points
/// seen so far, kept as a staircase sorted by the first objective. The set comes
/// from [`non_dominated`] sorted by the third objective already.
fn volume_3d(set: &[f64], reference: &[f64], level: &mut Level) -> f64 {
    let staircase = &mut level.staircase;
    staircase.clear();
    let mut total = 0.0;
    let n = set.len() / 3;
    for k in 0..n {
        let p = &set[3 * k..3 * k + 3];
        insert_into_staircase(staircase, [p[0], p[1]]);
        let next_level = if k + 1 < n {
            set[3 * (k + 1) + 2]
        } else {
            reference[2]
        };
        if next_level > p[2] {
            total += staircase_area(staircase, reference) * (next_level - p[2]);
        }
    }
    total
}

/// Inserts a 2-D point into a staircase (first objective increasing, second strictly
/// decreasing), dropping the steps it dominates; a dominated point changes nothing.
fn insert_into_staircase(staircase: &mut Vec<[f64; 2]>, point: [f64; 2]) {
    let at = staircase.partition_point(|s| s[0] < point[0]);
    // The step just left of `at` (or at `at`, if equal in the first objective) is the
    // only one that can dominate the new point.
    let dominated_by_left = at > 0 && staircase[at - 1][1] <= point[1];
    let dominated_by_equal =
        at < staircase.len() && staircase[at][0] == point[0] && staircase[at][1] <= point[1];
    if dominated_by_left || dominated_by_equal {
        return;
    }
    let end = at + staircase[at..].partition_point(|s| s[1] >= point[1]);
    staircase.splice(at..end, [point]);
}

fn staircase_area(staircase: &[[f64; 2]], reference: &[f64]) -> f64 {
    let mut area = 0.0;
    let mut ceiling = reference[1];
    for s in staircase {
        area += (reference[0] - s[0]) * (ceiling - s[1]);
        ceiling = s[1];
    }
    area
}

/// WFG for four or more objectives. Sorting by the last objective, worst first, makes
/// every point after `k` no worse than point `k` in that objective, so the set limited
/// by point `k` lies in the hyperplane of point `k`'s last objective: each exclusive
/// contribution is a slab of height `reference - p_k` over an (m-1)-objective problem.
fn volume_wfg(set: &[f64], reference: &[f64], levels: &mut [Level]) -> f64 {
    let m = reference.len();
    let last = m - 1;
    let (lower_levels, this) = levels.split_at_mut(last);
    let Level {
        order,
        sorted,
        limited,
        kept,
        ..
    } = &mut this[0];
    worst_last_first(set, m, sorted);
    let lower_reference = &reference[..last];
    let n = sorted.len() / m;
    let mut total = 0.0;
    for k in 0..n {
        let p = &sorted[k * m..(k + 1) * m];
        limited.clear();
        for q in sorted[(k + 1) * m..].chunks_exact(m) {
            limited.extend(q[..last].iter().zip(&p[..last]).map(|(a, b)| a.max(*b)));
        }
        non_dominated(limited, last, order, kept);
        let exclusive =
            box_volume(&p[..last], lower_reference) - volume(kept, lower_reference, lower_levels);
        total += (reference[last] - p[last]) * exclusive;
    }
    total
}

/// Fills `sorted` with the points of `set` (in [`non_dominated`]'s order: last
/// objective increasing, ties lexicographic) by decreasing last objective, ties still
/// lexicographic: its runs of equal last objective, last run first.
fn worst_last_first(set: &[f64], m: usize, sorted: &mut Vec<f64>) {
    sorted.clear();
    let mut end = set.len() / m;
    while end > 0 {
        let key = set[end * m - 1];
        let mut start = end - 1;
        while start > 0 && set[start * m - 1].total_cmp(&key).is_eq() {
            start -= 1;
        }
        sorted.extend_from_slice(&set[start * m..end * m]);
        end = start;
    }
}

/// Fills `kept` with the points of the flat `set` that no other point weakly dominates,
/// one copy of each duplicate, ordered by the last objective and then lexicographically:
/// the order in which the three-objective sweep visits them, and from which WFG's order
/// is one pass ([`worst_last_first`]).
fn non_dominated(set: &[f64], m: usize, order: &mut Vec<(f64, usize)>, kept: &mut Vec<f64>) {
    // A point that weakly dominates another is no greater in the last objective and, on
    // a tie there, lexicographically smaller: it comes first, so one forward pass against
    // the kept set finds every dominated point and every duplicate. Points equal in this
    // order have the same bits, so the order of ties cannot matter.
    let point = |i: usize| &set[i * m..(i + 1) * m];
    order.clear();
    order.extend((0..set.len() / m).map(|i| (set[i * m + m - 1], i)));
    order.sort_unstable_by(|a, b| {
        a.0.total_cmp(&b.0).then_with(|| {
            point(a.1)
                .iter()
                .zip(point(b.1))
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    kept.clear();
    for &(_, i) in order.iter() {
        let p = point(i);
        if !kept.chunks_exact(m).any(|k| weakly_dominates(k, p)) {
            kept.extend_from_slice(p);
        }
    }
}

fn weakly_dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Inclusion-exclusion over every non-empty subset: the union's volume is the
    /// alternating sum of the volumes of the boxes' intersections.
    fn brute_force(points: &[Vec<f64>], reference: &[f64]) -> f64 {
        let inside: Vec<&Vec<f64>> = points
            .iter()
            .filter(|p| p.iter().zip(reference).all(|(v, r)| v < r))
            .collect();
        let mut total = 0.0;
        for mask in 1u32..(1 << inside.len()) {
            let mut corner = vec![f64::NEG_INFINITY; reference.len()];
            for (i, p) in inside.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    for (c, v) in corner.iter_mut().zip(p.iter()) {
                        *c = c.max(*v);
                    }
                }
            }
            let sign = if mask.count_ones() % 2 == 1 {
                1.0
            } else {
                -1.0
            };
            total += sign * box_volume(&corner, reference);
        }
        total
    }

    fn random_set(rng: &mut ChaCha8Rng, n: usize, m: usize) -> Vec<Vec<f64>> {
        // Coarse values make ties and duplicates common, which the sweeps must handle.
        (0..n)
            .map(|_| {
                (0..m)
                    .map(|_| f64::from(rng.random_range(0..8u8)) / 7.0)
                    .collect()
            })
            .collect()
    }

    /// The straightforward nested-`Vec` implementation the flat one replaced, kept as
    /// the oracle of its bits: the same sorts and sums in the same order (its staircase
    /// functions are the module's, unchanged).
    fn nested_hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
        let inside: Vec<Vec<f64>> = points
            .iter()
            .filter(|p| p.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r))
            .cloned()
            .collect();
        nested_volume(nested_non_dominated(inside), reference)
    }

    fn nested_volume(points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
        match (points.len(), reference.len()) {
            (0, _) | (_, 0) => 0.0,
            // One objective always leaves a single non-dominated point.
            (1, _) => box_volume(&points[0], reference),
            (_, 2) => nested_volume_2d(points, reference),
            (_, 3) => nested_volume_3d(points, reference),
            _ => nested_volume_wfg(points, reference),
        }
    }

    /// Volume of the box between one point and the reference.
    fn box_volume(point: &[f64], reference: &[f64]) -> f64 {
        point.iter().zip(reference).map(|(p, r)| r - p).product()
    }

    /// Two objectives: sorted by the first objective, a non-dominated set has the second
    /// objective decreasing, so the dominated region is a staircase of rectangles.
    fn nested_volume_2d(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
        points.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut area = 0.0;
        let mut ceiling = reference[1];
        for p in &points {
            if p[1] < ceiling {
                area += (reference[0] - p[0]) * (ceiling - p[1]);
                ceiling = p[1];
            }
        }
        area
    }

    /// Three objectives: sweep upwards along the third objective. Between two consecutive
    /// third-objective values the dominated cross-section is the 2-D hypervolume of the points
    /// seen so far, kept as a staircase sorted by the first objective.
    fn nested_volume_3d(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
        points.sort_by(|a, b| a[2].total_cmp(&b[2]));
        let mut staircase: Vec<[f64; 2]> = Vec::with_capacity(points.len());
        let mut total = 0.0;
        for (k, p) in points.iter().enumerate() {
            insert_into_staircase(&mut staircase, [p[0], p[1]]);
            let next_level = points.get(k + 1).map_or(reference[2], |q| q[2]);
            if next_level > p[2] {
                total += staircase_area(&staircase, reference) * (next_level - p[2]);
            }
        }
        total
    }

    /// WFG for four or more objectives. Sorting by the last objective, worst first, makes
    /// every point after `k` no worse than point `k` in that objective, so the set limited
    /// by point `k` lies in the hyperplane of point `k`'s last objective: each exclusive
    /// contribution is a slab of height `reference - p_k` over an (m-1)-objective problem.
    fn nested_volume_wfg(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
        let last = reference.len() - 1;
        points.sort_by(|a, b| b[last].total_cmp(&a[last]));
        let lower_reference = &reference[..last];
        let mut total = 0.0;
        for (k, p) in points.iter().enumerate() {
            let limited: Vec<Vec<f64>> = points[k + 1..]
                .iter()
                .map(|q| {
                    q[..last]
                        .iter()
                        .zip(&p[..last])
                        .map(|(a, b)| a.max(*b))
                        .collect()
                })
                .collect();
            let exclusive = box_volume(&p[..last], lower_reference)
                - nested_volume(nested_non_dominated(limited), lower_reference);
            total += (reference[last] - p[last]) * exclusive;
        }
        total
    }

    /// The points that no other point weakly dominates, one copy of each duplicate.
    fn nested_non_dominated(mut points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        // Lexicographic order puts every dominating point before the points it dominates
        // and duplicates next to each other, so one forward pass against the kept set works.
        points.sort_by(|a, b| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut kept: Vec<Vec<f64>> = Vec::with_capacity(points.len());
        for p in points {
            if !kept.iter().any(|k| weakly_dominates(k, &p)) {
                kept.push(p);
            }
        }
        kept
    }

    #[test]
    fn the_flat_buffers_give_the_nested_implementations_bits() {
        let mut rng = ChaCha8Rng::from_seed([5; 32]);
        for m in 1..=6 {
            for trial in 0..40 {
                let n = 1 + trial * 2;
                // Coarse sets have ties in every sort; continuous ones are fronts.
                let points = if trial % 2 == 0 {
                    random_set(&mut rng, n, m)
                } else {
                    (0..n)
                        .map(|_| (0..m).map(|_| rng.random::<f64>()).collect())
                        .collect()
                };
                let reference = vec![1.05; m];
                let flat = hypervolume(&points, &reference);
                let nested = nested_hypervolume(&points, &reference);
                assert_eq!(
                    flat.to_bits(),
                    nested.to_bits(),
                    "m={m} n={n}: {flat} vs {nested}"
                );
            }
        }
        // Fronts of the paper runs' size: 80 mutually non-dominated points (on a simplex).
        for m in 4..=6 {
            let points: Vec<Vec<f64>> = (0..80)
                .map(|_| {
                    let p: Vec<f64> = (0..m).map(|_| rng.random::<f64>()).collect();
                    let sum: f64 = p.iter().sum();
                    p.iter().map(|v| v / sum).collect()
                })
                .collect();
            let reference = vec![1.1; m];
            let flat = hypervolume(&points, &reference);
            assert!(flat > 0.0);
            assert_eq!(
                flat.to_bits(),
                nested_hypervolume(&points, &reference).to_bits()
            );
        }
    }

    #[test]
    fn minus_zero_counts_as_zero() {
        let reference = [1.0; 4];
        let plus = vec![vec![0.0, 0.5, 0.2, 0.0], vec![0.5, 0.0, 0.0, 0.2]];
        let minus = vec![vec![-0.0, 0.5, 0.2, 0.0], vec![0.5, -0.0, 0.0, 0.2]];
        assert_eq!(
            hypervolume(&minus, &reference).to_bits(),
            hypervolume(&plus, &reference).to_bits()
        );
    }

    #[test]
    fn matches_inclusion_exclusion_on_random_sets_for_two_to_five_objectives() {
        let mut rng = ChaCha8Rng::from_seed([7; 32]);
        for m in 2..=5 {
            for trial in 0..60 {
                let n = 1 + trial % 10;
                let points = random_set(&mut rng, n, m);
                let reference = vec![1.05; m];
                let exact = brute_force(&points, &reference);
                let fast = hypervolume(&points, &reference);
                assert!(
                    (exact - fast).abs() < 1e-12,
                    "m={m} n={n}: brute force {exact}, hypervolume {fast}, points {points:?}"
                );
            }
        }
    }

    #[test]
    fn matches_inclusion_exclusion_on_continuous_random_sets() {
        let mut rng = ChaCha8Rng::from_seed([11; 32]);
        for m in 2..=5 {
            for _ in 0..30 {
                let points: Vec<Vec<f64>> = (0..10)
                    .map(|_| (0..m).map(|_| rng.random::<f64>()).collect())
                    .collect();
                let reference = vec![0.9; m];
                let exact = brute_force(&points, &reference);
                assert!((exact - hypervolume(&points, &reference)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn the_derived_reference_lies_a_tenth_of_the_span_beyond_the_nadir_whatever_the_sign() {
        let points = vec![vec![-3.0, 10.0, 5.0], vec![-1.0, 20.0, 5.0]];
        let reference = derived_reference(&points).expect("points");
        assert_eq!(
            reference[0],
            -1.0 + 0.1 * 2.0,
            "negative values: beyond -1, not 1.1 x -1"
        );
        assert_eq!(reference[1], 20.0 + 0.1 * 10.0);
        assert_eq!(
            reference[2],
            5.0 + 0.1 * 5.0,
            "no spread: a tenth of |nadir|"
        );
        assert_eq!(derived_reference(&[vec![0.0]]), Some(vec![0.1]));
        assert!(hypervolume(&points, &reference) > 0.0, "every point counts");
        assert_eq!(derived_reference(&[]), None);
        assert_eq!(derived_reference(&[vec![f64::NAN, 1.0]]), None);
    }

    #[test]
    fn ignores_points_not_strictly_dominating_the_reference() {
        let reference = [1.0, 1.0, 1.0];
        let points = vec![
            vec![0.5, 0.5, 0.5],
            vec![1.0, 0.0, 0.0],
            vec![0.0, 2.0, 0.0],
            vec![f64::NAN, 0.0, 0.0],
        ];
        assert!((hypervolume(&points, &reference) - 0.125).abs() < 1e-15);
        assert_eq!(hypervolume(&[], &reference), 0.0);
    }

    #[test]
    fn one_objective_is_the_distance_from_the_best_point_to_the_reference() {
        let points = vec![vec![0.5], vec![0.2], vec![0.2], vec![1.5]];
        assert!((hypervolume(&points, &[1.0]) - 0.8).abs() < 1e-15);
    }

    #[test]
    fn dense_zdt1_front_tends_to_the_analytic_value() {
        // HV of f2 = 1 - sqrt(f1) at (1.1, 1.1) = 1.1 * 0.1 + integral of (0.1 + sqrt f1)
        // over [0, 1] = 0.11 + 0.1 + 2/3.
        let n = 10_001;
        let front: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let f1 = i as f64 / (n - 1) as f64;
                vec![f1, 1.0 - f1.sqrt()]
            })
            .collect();
        let analytic = 0.11 + 0.1 + 2.0 / 3.0;
        assert!((hypervolume(&front, &[1.1, 1.1]) - analytic).abs() < 1e-4);
    }

    #[test]
    fn simplex_front_in_four_objectives_agrees_between_wfg_and_brute_force() {
        let points = vec![
            vec![0.1, 0.2, 0.3, 0.4],
            vec![0.4, 0.3, 0.2, 0.1],
            vec![0.25, 0.25, 0.25, 0.25],
            vec![0.3, 0.1, 0.4, 0.2],
            vec![0.3, 0.1, 0.4, 0.2],
        ];
        let reference = [1.0; 4];
        assert!(
            (brute_force(&points, &reference) - hypervolume(&points, &reference)).abs() < 1e-12
        );
    }
}
