//! The constrained bi-objective test problems BNH, SRN, TNK and OSY as pymoo 0.6.2 defines
//! them (`pymoo/problems/multi/{bnh,srn,tnk,osy}.py`): the same bounds, objectives and
//! constraint values `g_j <= 0`, normalised (or not: SRN) exactly as pymoo does, so that
//! runs compare with `data/pymoo_constrained_baseline.csv`. BNH's and SRN's fronts are
//! sampled as pymoo's `pareto_front()`; pymoo downloads TNK's and OSY's, so these two are
//! sampled here from their known shapes (Deb 2001, §9.2).

use std::f64::consts::{FRAC_PI_2, PI};

use super::zdt::linspace;
use crate::optim::survival::non_dominated_fronts;

/// Points sampled on BNH's, SRN's and each OSY segment's front.
const FRONT_POINTS: usize = 100;

/// Binh and Korn: x1 in [0, 5], x2 in [0, 3].
pub const BNH_BOUNDS: [(f64, f64); 2] = [(0.0, 5.0), (0.0, 3.0)];
/// SRN: both in [-20, 20].
pub const SRN_BOUNDS: [(f64, f64); 2] = [(-20.0, 20.0), (-20.0, 20.0)];
/// TNK: both in (0, pi]; pymoo keeps x2 off 0 (`1e-30`) for `atan(x1 / x2)`.
pub const TNK_BOUNDS: [(f64, f64); 2] = [(0.0, PI), (1e-30, PI)];
/// Osyczka and Kundu.
pub const OSY_BOUNDS: [(f64, f64); 6] = [
    (0.0, 10.0),
    (0.0, 10.0),
    (1.0, 5.0),
    (0.0, 6.0),
    (1.0, 5.0),
    (0.0, 10.0),
];

/// BNH's objectives and its two constraints, divided by 25 and 7.7.
pub fn bnh(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let f1 = 4.0 * x[0].powi(2) + 4.0 * x[1].powi(2);
    let f2 = (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2);
    let g1 = (1.0 / 25.0) * ((x[0] - 5.0).powi(2) + x[1].powi(2) - 25.0);
    let g2 = -1.0 / 7.7 * ((x[0] - 8.0).powi(2) + (x[1] + 3.0).powi(2) - 7.7);
    (vec![f1, f2], vec![g1, g2])
}

/// SRN's objectives and its two constraints, not normalised (as pymoo).
pub fn srn(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let f1 = 2.0 + (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2);
    let f2 = 9.0 * x[0] - (x[1] - 1.0).powi(2);
    let g1 = x[0].powi(2) + x[1].powi(2) - 225.0;
    let g2 = x[0] - 3.0 * x[1] + 10.0;
    (vec![f1, f2], vec![g1, g2])
}

/// TNK: `f = x`, outside a wavy circle of radius about 1 and inside a circle of radius
/// `sqrt(0.5)` about (0.5, 0.5).
pub fn tnk(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let g1 = -(x[0].powi(2) + x[1].powi(2) - 1.0 - 0.1 * (16.0 * (x[0] / x[1]).atan()).cos());
    let g2 = 2.0 * ((x[0] - 0.5).powi(2) + (x[1] - 0.5).powi(2)) - 1.0;
    (vec![x[0], x[1]], vec![g1, g2])
}

/// OSY's objectives and its six constraints, normalised and negated as pymoo does.
pub fn osy(x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let f1 = -(25.0 * (x[0] - 2.0).powi(2)
        + (x[1] - 2.0).powi(2)
        + (x[2] - 1.0).powi(2)
        + (x[3] - 4.0).powi(2)
        + (x[4] - 1.0).powi(2));
    let f2 = x.iter().map(|v| v * v).sum();
    let g = [
        (x[0] + x[1] - 2.0) / 2.0,
        (6.0 - x[0] - x[1]) / 6.0,
        (2.0 - x[1] + x[0]) / 2.0,
        (2.0 - x[0] + 3.0 * x[1]) / 2.0,
        (4.0 - (x[2] - 3.0).powi(2) - x[3]) / 4.0,
        ((x[4] - 3.0).powi(2) + x[5] - 4.0) / 4.0,
    ];
    (vec![f1, f2], g.iter().map(|v| -v).collect())
}

/// pymoo's BNH front: `x1` over [0, 5], `x2 = x1` up to 3, then 3.
pub fn bnh_front() -> Vec<Vec<f64>> {
    linspace(0.0, 5.0, FRONT_POINTS)
        .map(|v| bnh(&[v, if v >= 3.0 { 3.0 } else { v }]).0)
        .collect()
}

/// pymoo's SRN front: `x1 = -2.5`, `x2` over [2.5, 14.7902].
pub fn srn_front() -> Vec<Vec<f64>> {
    linspace(2.5, 14.7902, FRONT_POINTS)
        .map(|v| srn(&[-2.5, v]).0)
        .collect()
}

/// TNK's front: the non-dominated feasible points of the boundary `g1 = 0`, sampled at
/// 1000 angles `atan(x1 / x2)` in (0, pi/2].
pub fn tnk_front() -> Vec<Vec<f64>> {
    let boundary: Vec<Vec<f64>> = linspace(FRAC_PI_2 / 1000.0, FRAC_PI_2, 1000)
        .map(|angle| {
            let radius = (1.0 + 0.1 * (16.0 * angle).cos()).sqrt();
            vec![radius * angle.sin(), radius * angle.cos()]
        })
        .filter(|x| tnk(x).1[1] <= 0.0)
        .collect();
    non_dominated(boundary)
}

/// OSY's front: five segments of decision space (Deb 2001, §9.2), each sampled at 100
/// points, then their non-dominated points.
pub fn osy_front() -> Vec<Vec<f64>> {
    let unit = || linspace(0.0, 1.0, FRONT_POINTS);
    let segments: [&dyn Fn(f64) -> [f64; 6]; 5] = [
        &|t| [5.0, 1.0, 1.0 + 4.0 * t, 0.0, 5.0, 0.0],
        &|t| [5.0, 1.0, 1.0 + 4.0 * t, 0.0, 1.0, 0.0],
        &|t| {
            let x1 = 4.056 + (5.0 - 4.056) * t;
            [x1, (x1 - 2.0) / 3.0, 1.0, 0.0, 1.0, 0.0]
        },
        &|t| [0.0, 2.0, 1.0 + 2.732 * t, 0.0, 1.0, 0.0],
        &|t| [t, 2.0 - t, 1.0, 0.0, 1.0, 0.0],
    ];
    let points = segments
        .iter()
        .flat_map(|segment| unit().map(|t| osy(&segment(t)).0))
        .collect();
    non_dominated(points)
}

fn non_dominated(points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let refs: Vec<&[f64]> = points.iter().map(Vec::as_slice).collect();
    let first = non_dominated_fronts(&refs).swap_remove(0);
    first.into_iter().map(|i| points[i].clone()).collect()
}
