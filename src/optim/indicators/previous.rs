//! The hypervolume and the contributions as they were computed before the flat sets of
//! `hypervolume.rs` (one vector per point; the code of commit 70485df, unchanged): the
//! oracle that the tests of `hypervolume.rs` and `contribution.rs` compare with bit for
//! bit, so that MFDE-HV's survival removes the same points as it did. Test-only.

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
    let inside: Vec<Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r))
        .cloned()
        .collect();
    volume(non_dominated(inside), reference)
}

/// Hypervolume of a set whose points all strictly dominate the reference and are
/// mutually non-dominated and distinct.
fn volume(points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
    match (points.len(), reference.len()) {
        (0, _) | (_, 0) => 0.0,
        // One objective always leaves a single non-dominated point.
        (1, _) => box_volume(&points[0], reference),
        (_, 2) => volume_2d(points, reference),
        (_, 3) => volume_3d(points, reference),
        _ => volume_wfg(points, reference),
    }
}

/// Volume of the box between one point and the reference.
fn box_volume(point: &[f64], reference: &[f64]) -> f64 {
    point.iter().zip(reference).map(|(p, r)| r - p).product()
}

/// Two objectives: sorted by the first objective, a non-dominated set has the second
/// objective decreasing, so the dominated region is a staircase of rectangles.
fn volume_2d(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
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
fn volume_3d(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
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
fn volume_wfg(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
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
            - volume(non_dominated(limited), lower_reference);
        total += (reference[last] - p[last]) * exclusive;
    }
    total
}

/// The points that no other point weakly dominates, one copy of each duplicate.
pub(super) fn non_dominated(mut points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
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

fn weakly_dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y)
}

/// The volume only `points[k]` dominates within the box bounded by `reference`
/// (minimisation). Zero when `points[k]` does not strictly dominate the reference, when
/// another point weakly dominates it (a duplicate included), or when it has a
/// non-finite objective.
pub fn exclusive_contribution(points: &[Vec<f64>], k: usize, reference: &[f64]) -> f64 {
    let inside = |q: &[f64]| q.iter().zip(reference).all(|(v, r)| v.is_finite() && v < r);
    let p = &points[k];
    if !inside(p) {
        return 0.0;
    }
    // Points outside the box dominate nothing in it; a NaN must not be limited away
    // (`f64::max` ignores NaN).
    let limited: Vec<Vec<f64>> = points
        .iter()
        .enumerate()
        .filter(|&(j, q)| j != k && inside(q))
        .map(|(_, q)| q.iter().zip(p).map(|(a, b)| a.max(*b)).collect())
        .collect();
    let own: f64 = p.iter().zip(reference).map(|(v, r)| r - v).product();
    (own - hypervolume(&limited, reference)).max(0.0)
}

/// The exclusive contribution of every point (see [`exclusive_contribution`]).
pub fn exclusive_contributions(points: &[Vec<f64>], reference: &[f64]) -> Vec<f64> {
    (0..points.len())
        .map(|k| exclusive_contribution(points, k, reference))
        .collect()
}

/// Removes `count` points one at a time, each time the one with the smallest exclusive
/// contribution to the points still there; returns the removed indices in removal
/// order. Ties are broken by removing the highest index first, so among equals the
/// points that came first stay. `count` is capped at `points.len()`.
pub fn least_contributor_removals(
    points: &[Vec<f64>],
    count: usize,
    reference: &[f64],
) -> Vec<usize> {
    let n = points.len();
    let count = count.min(n);
    let mut alive: Vec<usize> = (0..n).collect();
    let mut bound = exclusive_contributions(points, reference);
    let mut fresh = vec![true; n];
    let mut removed = Vec::with_capacity(count);
    while removed.len() < count {
        // Smallest bound, highest index among equal bounds.
        let position = (0..alive.len())
            .min_by(|&a, &b| {
                bound[alive[a]]
                    .total_cmp(&bound[alive[b]])
                    .then(alive[b].cmp(&alive[a]))
            })
            .expect("fewer removals than points");
        let k = alive[position];
        if fresh[k] {
            alive.remove(position);
            removed.push(k);
            fresh.iter_mut().for_each(|f| *f = false);
        } else {
            let current: Vec<Vec<f64>> = alive.iter().map(|&i| points[i].clone()).collect();
            bound[k] = exclusive_contribution(&current, position, reference);
            fresh[k] = true;
        }
    }
    removed
}
