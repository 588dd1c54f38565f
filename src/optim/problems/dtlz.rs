//! The DTLZ scalable test problems (Deb, Thiele, Laumanns, Zitzler 2002) DTLZ1 and DTLZ2
//! as pymoo 0.6.2 defines them, and their fronts sampled on Das-Dennis reference
//! directions as pymoo's `pareto_front()` does.

use std::f64::consts::PI;

/// Splits `x` into the position variables (first `M - 1`) and the distance variables.
fn split(x: &[f64], n_objectives: usize) -> (&[f64], &[f64]) {
    x.split_at(n_objectives - 1)
}

/// DTLZ1: linear front `sum f = 0.5`, with a multimodal `g` (11^k - 1 local fronts).
pub fn dtlz1(x: &[f64], n_objectives: usize) -> Vec<f64> {
    let (position, distance) = split(x, n_objectives);
    let g = 100.0
        * (distance.len() as f64
            + distance
                .iter()
                .map(|v| (v - 0.5).powi(2) - (20.0 * PI * (v - 0.5)).cos())
                .sum::<f64>());
    let m = position.len();
    (0..n_objectives)
        .map(|i| {
            let mut f = 0.5 * (1.0 + g) * position[..m - i].iter().product::<f64>();
            if i > 0 {
                f *= 1.0 - position[m - i];
            }
            f
        })
        .collect()
}

/// DTLZ2: spherical front `sum f^2 = 1`.
pub fn dtlz2(x: &[f64], n_objectives: usize) -> Vec<f64> {
    let (position, distance) = split(x, n_objectives);
    let g: f64 = distance.iter().map(|v| (v - 0.5).powi(2)).sum();
    let m = position.len();
    let angle = |v: f64| v * PI / 2.0;
    (0..n_objectives)
        .map(|i| {
            let mut f = (1.0 + g)
                * position[..m - i]
                    .iter()
                    .map(|&v| angle(v).cos())
                    .product::<f64>();
            if i > 0 {
                f *= angle(position[m - i]).sin();
            }
            f
        })
        .collect()
}

/// Das-Dennis points on the unit simplex with `partitions` divisions per axis, in
/// pymoo's order (lexicographic in the first coordinates).
pub fn das_dennis(partitions: usize, dimensions: usize) -> Vec<Vec<f64>> {
    let mut points = Vec::new();
    let mut current = vec![0.0; dimensions];
    das_dennis_fill(&mut points, &mut current, partitions, partitions, 0);
    points
}

fn das_dennis_fill(
    points: &mut Vec<Vec<f64>>,
    current: &mut [f64],
    partitions: usize,
    remaining: usize,
    depth: usize,
) {
    if depth == current.len() - 1 {
        current[depth] = remaining as f64 / partitions as f64;
        points.push(current.to_vec());
        return;
    }
    for i in 0..=remaining {
        current[depth] = i as f64 / partitions as f64;
        das_dennis_fill(points, current, partitions, remaining - i, depth + 1);
    }
}

/// The reference directions behind the sampled fronts: pymoo uses 15 partitions for
/// three objectives (136 points) and has no default beyond three. **[choice]** for five
/// objectives, 6 partitions (210 points).
fn reference_directions(n_objectives: usize) -> Vec<Vec<f64>> {
    let partitions = if n_objectives == 3 { 15 } else { 6 };
    das_dennis(partitions, n_objectives)
}

/// DTLZ1's front is the simplex scaled by one half.
pub fn dtlz1_front(n_objectives: usize) -> Vec<Vec<f64>> {
    let mut front = reference_directions(n_objectives);
    front.iter_mut().flatten().for_each(|v| *v *= 0.5);
    front
}

/// DTLZ2's front: the reference directions projected onto the unit sphere.
pub fn dtlz2_front(n_objectives: usize) -> Vec<Vec<f64>> {
    let mut front = reference_directions(n_objectives);
    for point in &mut front {
        let norm = point.iter().map(|v| v * v).sum::<f64>().sqrt();
        point.iter_mut().for_each(|v| *v /= norm);
    }
    front
}
