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
    hypervolume_of_rows(points.iter().flatten().copied().collect(), reference)
}

/// [`hypervolume`] of points stored one after the other, `reference.len()` values each
/// (a flat buffer: one allocation instead of one per point).
pub(super) fn hypervolume_of_rows(rows: Vec<f64>, reference: &[f64]) -> f64 {
    let m = reference.len();
    if m == 0 {
        return 0.0;
    }
    let inside: Vec<f64> = rows
        .chunks_exact(m)
        .filter(|p| p.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r))
        .flatten()
        // `-0.0 + 0.0` is `0.0`, every other value is unchanged: with one zero,
        // `f64::total_cmp`'s order of the sets agrees with `<=`, which the filter's
        // equivalence to the sorted scan (see `non_dominated_of_dimension`) needs. The
        // volume is the same, `r - 0.0 == r - (-0.0)`.
        .map(|v| v + 0.0)
        .collect();
    volume(&non_dominated(&inside, m), reference, &mut Vec::new())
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

// The sets below are flat: point `i` of an `m`-objective set is `rows[i * m..(i + 1) * m]`.
// Every function does the arithmetic of the one-vector-per-point code it replaced (the
// same operations in the same order, the points sorted into the same order), so the
// volumes are bit-identical to it; `tests::bit_identical_to_one_vector_per_point` checks that
// against a copy of that code.
//
// The order in which a set arrives does not matter: each volume function first sorts its
// points by a total order (ties by `lexicographic`), and the points of a non-dominated
// set are distinct in that order. What matters is which points a set holds, and
// [`non_dominated_into`] keeps the points the replaced sort-and-scan kept, bit for bit.

/// Buffers for one level of the recursion (one objective count), reused by every set
/// solved at that level: WFG solves thousands of small sets per call, and allocating
/// their buffers each time cost as much as the filtering.
#[derive(Default)]
struct Level {
    /// Indices of the set's points in the level's processing order.
    order: Vec<usize>,
    /// One limited point (WFG), or the sorted 3-D points.
    limited: Vec<f64>,
    /// The non-dominated points of the set limited by one point (WFG), or the 3-D
    /// sweep's staircase.
    kept: Vec<f64>,
}

/// Hypervolume of a set whose points all strictly dominate the reference and are
/// mutually non-dominated and distinct (in any order). `levels` holds one [`Level`] per
/// objective count below `reference.len()` that the recursion may reach, or fewer:
/// missing ones are created.
fn volume(rows: &[f64], reference: &[f64], levels: &mut Vec<Level>) -> f64 {
    let m = reference.len();
    if m == 0 {
        return 0.0;
    }
    match (rows.len() / m, m) {
        (0, _) => 0.0,
        // One objective always leaves a single non-dominated point.
        (1, _) => box_volume(rows, reference),
        (_, 2) => volume_2d(rows, reference),
        (_, 3) => volume_3d(rows, reference, levels),
        _ => volume_wfg(rows, reference, levels),
    }
}

/// Volume of the box between one point and the reference.
fn box_volume(point: &[f64], reference: &[f64]) -> f64 {
    point.iter().zip(reference).map(|(p, r)| r - p).product()
}

/// Two objectives: sorted by the first objective, a non-dominated set has the second
/// objective decreasing, so the dominated region is a staircase of rectangles.
fn volume_2d(rows: &[f64], reference: &[f64]) -> f64 {
    let mut points: Vec<[f64; 2]> = rows.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
    // No two points of a non-dominated set share the first objective.
    points.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]));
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
fn volume_3d(rows: &[f64], reference: &[f64], levels: &mut Vec<Level>) -> f64 {
    let level = level_for(levels, 3);
    let points = &mut level.limited;
    points.clear();
    points.extend_from_slice(rows);
    let (points, _) = points.as_chunks_mut::<3>();
    // Ties in the third objective in lexicographic order, as a stable sort of the
    // (lexicographically ordered) set leaves them.
    points.sort_unstable_by(|a, b| a[2].total_cmp(&b[2]).then_with(|| lexicographic(a, b)));
    let staircase = &mut level.kept;
    staircase.clear();
    let mut total = 0.0;
    for (k, p) in points.iter().enumerate() {
        insert_into_staircase(staircase, [p[0], p[1]]);
        let next_level = points.get(k + 1).map_or(reference[2], |q| q[2]);
        if next_level > p[2] {
            total += staircase_area(staircase, reference) * (next_level - p[2]);
        }
    }
    total
}

/// The buffers of the `m`-objective level (`m >= 3`), created on first use.
fn level_for(levels: &mut Vec<Level>, m: usize) -> &mut Level {
    if levels.len() <= m - 3 {
        levels.resize_with(m - 2, Level::default);
    }
    &mut levels[m - 3]
}

/// Inserts a 2-D point into a staircase (first objective increasing, second strictly
/// decreasing; stored flat, two values a step), dropping the steps it dominates; a
/// dominated point changes nothing.
fn insert_into_staircase(staircase: &mut Vec<f64>, point: [f64; 2]) {
    let (steps, _) = staircase.as_chunks::<2>();
    let at = steps.partition_point(|s| s[0] < point[0]);
    // The step just left of `at` (or at `at`, if equal in the first objective) is the
    // only one that can dominate the new point.
    let dominated_by_left = at > 0 && steps[at - 1][1] <= point[1];
    let dominated_by_equal =
        at < steps.len() && steps[at][0] == point[0] && steps[at][1] <= point[1];
    if dominated_by_left || dominated_by_equal {
        return;
    }
    let end = at + steps[at..].partition_point(|s| s[1] >= point[1]);
    staircase.splice(2 * at..2 * end, point);
}

fn staircase_area(staircase: &[f64], reference: &[f64]) -> f64 {
    let mut area = 0.0;
    let mut ceiling = reference[1];
    for s in staircase.as_chunks::<2>().0 {
        area += (reference[0] - s[0]) * (ceiling - s[1]);
        ceiling = s[1];
    }
    area
}

/// WFG for four or more objectives. Sorting by the last objective, worst first, makes
/// every point after `k` no worse than point `k` in that objective, so the set limited
/// by point `k` lies in the hyperplane of point `k`'s last objective: each exclusive
/// contribution is a slab of height `reference - p_k` over an (m-1)-objective problem.
fn volume_wfg(rows: &[f64], reference: &[f64], levels: &mut Vec<Level>) -> f64 {
    // Fixed sizes for the usual objective counts, so that the loops are unrolled.
    match reference.len() {
        4 => volume_wfg_of_dimension(rows, reference, levels, 4),
        5 => volume_wfg_of_dimension(rows, reference, levels, 5),
        m => volume_wfg_of_dimension(rows, reference, levels, m),
    }
}

/// The longest limited point [`volume_wfg_of_dimension`] makes on the stack.
const MAX_STACK_LIMITED: usize = 4;

/// [`volume_wfg`] of `m`-objective points. Each limited point goes into the filter as
/// it is made, which keeps the points a filter of the whole limited set would.
#[inline(always)]
fn volume_wfg_of_dimension(
    rows: &[f64],
    reference: &[f64],
    levels: &mut Vec<Level>,
    m: usize,
) -> f64 {
    let last = m - 1;
    // This level's buffers leave `levels` while the levels below use it.
    let mut level = std::mem::take(level_for(levels, m));
    let point = |i: usize| &rows[i * m..(i + 1) * m];
    level.order.clear();
    level.order.extend(0..rows.len() / m);
    // Ties in the last objective in lexicographic order, as a stable sort of the
    // (lexicographically ordered) set leaves them.
    level.order.sort_unstable_by(|&a, &b| {
        let (a, b) = (point(a), point(b));
        b[last]
            .total_cmp(&a[last])
            .then_with(|| lexicographic(a, b))
    });
    let lower_reference = &reference[..last];
    let mut total = 0.0;
    for (k, &i) in level.order.iter().enumerate() {
        let p = &point(i)[..last];
        level.kept.clear();
        for &j in &level.order[k + 1..] {
            let q = &point(j)[..last];
            // On the stack for the usual objective counts (the length is known at
            // compile time there). `f64::max`'s NaN handling is not needed: the values
            // are finite and no zero is negative (see `hypervolume_of_rows`), so the
            // larger one, or either of two equal ones, is the same bits.
            let larger = |(a, b): (&f64, &f64)| if a > b { *a } else { *b };
            let mut on_stack = [0.0; MAX_STACK_LIMITED];
            let limited: &[f64] = if last <= MAX_STACK_LIMITED {
                for (slot, pair) in on_stack.iter_mut().zip(q.iter().zip(p)) {
                    *slot = larger(pair);
                }
                &on_stack[..last]
            } else {
                level.limited.clear();
                level.limited.extend(q.iter().zip(p).map(larger));
                &level.limited
            };
            keep_if_non_dominated(&mut level.kept, limited, last);
        }
        let exclusive =
            box_volume(p, lower_reference) - volume(&level.kept, lower_reference, levels);
        total += (reference[last] - point(i)[last]) * exclusive;
    }
    *level_for(levels, m) = level;
    total
}

/// The points of an `m`-objective set that no other point weakly dominates, one copy
/// of each duplicate.
fn non_dominated(rows: &[f64], m: usize) -> Vec<f64> {
    let mut kept = Vec::with_capacity(rows.len());
    non_dominated_into(rows, m, &mut kept);
    kept
}

/// [`non_dominated`] into `kept` (cleared first).
fn non_dominated_into(rows: &[f64], m: usize, kept: &mut Vec<f64>) {
    kept.clear();
    // Fixed sizes for the usual objective counts, so that the comparisons are unrolled.
    match m {
        2 => non_dominated_of::<2>(rows, kept),
        3 => non_dominated_of::<3>(rows, kept),
        4 => non_dominated_of::<4>(rows, kept),
        5 => non_dominated_of::<5>(rows, kept),
        _ => non_dominated_of_dimension(rows, m, kept),
    }
}

/// [`non_dominated_into`] of `M`-objective points, through [`non_dominated_of_dimension`]
/// with the dimension known at compile time.
fn non_dominated_of<const M: usize>(rows: &[f64], kept: &mut Vec<f64>) {
    non_dominated_of_dimension(rows, M, kept);
}

/// One pass, no sort: each point is compared with the points kept so far, which are
/// mutually non-dominated. If one of them weakly dominates it, it is dropped (no kept
/// point can then be dominated by it: that one would dominate it too); otherwise it
/// removes the kept points it dominates and is kept.
///
/// The kept set is the one the replaced code kept by sorting the set lexicographically
/// (`f64::total_cmp`) and keeping each point that no earlier kept point weakly
/// dominated: the non-dominated points, one copy of each duplicate. (That holds for sets
/// without a negative zero, which [`hypervolume_of_rows`] ensures: with both zeros the
/// sorted scan could keep a point after one that dominates it.) Without the sort the work
/// is the comparisons alone, some of them in both directions, where sorting the limited
/// sets was half of WFG's time.
#[inline(always)]
fn non_dominated_of_dimension(rows: &[f64], m: usize, kept: &mut Vec<f64>) {
    for p in rows.chunks_exact(m) {
        keep_if_non_dominated(kept, p, m);
    }
}

/// One step of [`non_dominated_of_dimension`]: `p` against the mutually non-dominated
/// `m`-objective points of `kept`.
///
/// Every kept point is compared, with no exit at the first that dominates `p`: the
/// sets WFG filters hold a few points each (3.5 on average for the fronts of
/// `paper-5obj`), and where the scan would end is data no branch predictor learns. A
/// scan of fixed length costs a few comparisons more and one unpredictable branch
/// instead of several. With WFG's limited points on the stack, it made the hypervolume
/// of `paper-5obj`'s fronts 1.45x faster (`examples/history_hypervolume`: 80.8 -> 56.3
/// us a generation, medians of 12 alternated runs). A point some kept one weakly
/// dominates cannot dominate another kept one (that one would then be dominated too),
/// so the kept points `p` dominates are looked for only when it is kept.
#[inline(always)]
fn keep_if_non_dominated(kept: &mut Vec<f64>, p: &[f64], m: usize) {
    // Of length `m`, which the callers know at compile time: the comparisons unroll and
    // the copy below is a few moves, not a call of `memcpy`.
    let p = &p[..m];
    let (mut dominated, mut dominates) = (false, false);
    for k in kept.chunks_exact(m) {
        let (k_over_p, p_over_k) = weak_dominance(k, p);
        dominated |= k_over_p;
        dominates |= p_over_k;
    }
    if dominated {
        return;
    }
    if dominates {
        let mut at = 0;
        while at < kept.len() {
            if weak_dominance(p, &kept[at..at + m]).0 {
                // Swap-remove: the last kept point takes this place and is compared next.
                let end = kept.len() - m;
                kept.copy_within(end.., at);
                kept.truncate(end);
            } else {
                at += m;
            }
        }
    }
    kept.extend_from_slice(p);
}

/// Whether `a` weakly dominates `b`, and whether `b` weakly dominates `a`: both in one
/// pass without early exits. Two early-exit scans branched unpredictably on almost
/// every pair WFG filters (most pairs are mutually non-dominated); with the length known
/// at compile time this runs about as many instructions in 17 % less time
/// (`examples/history_hypervolume`).
#[inline(always)]
fn weak_dominance(a: &[f64], b: &[f64]) -> (bool, bool) {
    let (mut a_over_b, mut b_over_a) = (true, true);
    for (x, y) in a.iter().zip(b) {
        a_over_b &= x <= y;
        b_over_a &= y <= x;
    }
    (a_over_b, b_over_a)
}

/// Lexicographic order of two points by `f64::total_cmp`.
fn lexicographic(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    for (x, y) in a.iter().zip(b) {
        let o = x.total_cmp(y);
        if o.is_ne() {
            return o;
        }
    }
    std::cmp::Ordering::Equal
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

    /// `n` points of `m` objectives uniform in the unit cube: ties have probability 0.
    fn continuous_set(rng: &mut ChaCha8Rng, n: usize, m: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|_| (0..m).map(|_| rng.random::<f64>()).collect())
            .collect()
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
                let points = continuous_set(&mut rng, 10, m);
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

    #[test]
    fn the_one_pass_filter_keeps_the_points_of_the_sorted_scan() {
        let mut rng = ChaCha8Rng::from_seed([17; 32]);
        for m in 1..=6 {
            for trial in 0..200 {
                let n = 1 + trial % 40;
                let points = if trial % 2 == 0 {
                    random_set(&mut rng, n, m)
                } else {
                    continuous_set(&mut rng, n, m)
                };
                let flat: Vec<f64> = points.iter().flatten().copied().collect();
                let bits = |rows: Vec<Vec<f64>>| {
                    let mut rows: Vec<Vec<u64>> = rows
                        .into_iter()
                        .map(|p| p.into_iter().map(f64::to_bits).collect())
                        .collect();
                    rows.sort_unstable();
                    rows
                };
                let now = bits(
                    non_dominated(&flat, m)
                        .chunks(m)
                        .map(<[f64]>::to_vec)
                        .collect(),
                );
                let before = bits(super::super::previous::non_dominated(points.clone()));
                assert_eq!(now, before, "m={m} n={n}: {points:?}");
            }
        }
    }

    #[test]
    fn a_negative_zero_counts_as_zero() {
        // Coarse sets hold many zeros; some of them made negative must change nothing.
        let mut rng = ChaCha8Rng::from_seed([19; 32]);
        for m in 2..=5 {
            for trial in 0..60 {
                let points = random_set(&mut rng, 1 + trial % 30, m);
                let mut signed = points.clone();
                for v in signed.iter_mut().flatten() {
                    if *v == 0.0 && rng.random::<bool>() {
                        *v = -0.0;
                    }
                }
                let reference = vec![0.95; m];
                let expected = super::super::previous::hypervolume(&points, &reference);
                assert_eq!(
                    hypervolume(&signed, &reference).to_bits(),
                    expected.to_bits(),
                    "m={m}: {signed:?}"
                );
            }
        }
    }

    #[test]
    fn bit_identical_to_one_vector_per_point() {
        // The flat sets must give the bits of the code they replaced, on coarse sets
        // (ties, duplicates, dominated points), continuous ones and points outside the
        // reference, for one to six objectives.
        let mut rng = ChaCha8Rng::from_seed([13; 32]);
        for m in 1..=6 {
            for trial in 0..40 {
                let n = 1 + trial % 25;
                let mut points = if trial % 2 == 0 {
                    random_set(&mut rng, n, m)
                } else {
                    continuous_set(&mut rng, n, m)
                };
                if trial % 5 == 0 {
                    points[0][0] = f64::NAN;
                }
                let reference = vec![0.95; m];
                let now = hypervolume(&points, &reference);
                let before = super::super::previous::hypervolume(&points, &reference);
                assert_eq!(
                    now.to_bits(),
                    before.to_bits(),
                    "m={m} n={n}: {now} vs {before}"
                );
            }
        }
        assert_eq!(hypervolume(&[vec![], vec![]], &[]), 0.0);
    }
}
