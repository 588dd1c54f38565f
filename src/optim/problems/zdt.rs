//! The ZDT bi-objective test problems (Zitzler, Deb, Thiele 2000) as pymoo 0.6.2 defines
//! them, and their true fronts sampled exactly as pymoo's `pareto_front()` does, so that
//! IGD figures are comparable with pymoo's.

use std::f64::consts::PI;

/// Points pymoo samples on every ZDT front.
const FRONT_POINTS: usize = 100;

/// `g = 1 + 9 * mean(x[1..])`, shared by ZDT1-3.
fn linear_g(x: &[f64]) -> f64 {
    1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64
}

pub fn zdt1(x: &[f64]) -> Vec<f64> {
    let (f1, g) = (x[0], linear_g(x));
    vec![f1, g * (1.0 - (f1 / g).sqrt())]
}

pub fn zdt2(x: &[f64]) -> Vec<f64> {
    let (f1, g) = (x[0], linear_g(x));
    vec![f1, g * (1.0 - (f1 / g).powi(2))]
}

pub fn zdt3(x: &[f64]) -> Vec<f64> {
    let (f1, g) = (x[0], linear_g(x));
    let ratio = f1 / g;
    vec![
        f1,
        g * (1.0 - ratio.sqrt() - ratio * (10.0 * PI * f1).sin()),
    ]
}

/// ZDT4: x1 in [0, 1], the others in [-5, 5] with a Rastrigin-like, highly multimodal `g`.
pub fn zdt4(x: &[f64]) -> Vec<f64> {
    let f1 = x[0];
    let g = 1.0
        + 10.0 * (x.len() - 1) as f64
        + x[1..]
            .iter()
            .map(|v| v * v - 10.0 * (4.0 * PI * v).cos())
            .sum::<f64>();
    vec![f1, g * (1.0 - (f1 / g).sqrt())]
}

pub fn zdt6(x: &[f64]) -> Vec<f64> {
    let f1 = 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6);
    let g = 1.0 + 9.0 * (x[1..].iter().sum::<f64>() / (x.len() - 1) as f64).powf(0.25);
    vec![f1, g * (1.0 - (f1 / g).powi(2))]
}

/// `count` evenly spaced values from `start` to `end` inclusive, like `numpy.linspace`.
pub(super) fn linspace(start: f64, end: f64, count: usize) -> impl Iterator<Item = f64> {
    let step = if count > 1 {
        (end - start) / (count - 1) as f64
    } else {
        0.0
    };
    (0..count).map(move |i| start + step * i as f64)
}

fn sampled_front(start: f64, f2_of_f1: impl Fn(f64) -> f64) -> Vec<Vec<f64>> {
    linspace(start, 1.0, FRONT_POINTS)
        .map(|f1| vec![f1, f2_of_f1(f1)])
        .collect()
}

/// ZDT1 and ZDT4 share the front `f2 = 1 - sqrt(f1)`.
pub fn convex_front() -> Vec<Vec<f64>> {
    sampled_front(0.0, |f1| 1.0 - f1.sqrt())
}

pub fn zdt2_front() -> Vec<Vec<f64>> {
    sampled_front(0.0, |f1| 1.0 - f1 * f1)
}

/// ZDT3's front is five disconnected pieces; pymoo samples 20 points on each.
pub fn zdt3_front() -> Vec<Vec<f64>> {
    const REGIONS: [(f64, f64); 5] = [
        (0.0, 0.0830015349),
        (0.182228780, 0.2577623634),
        (0.4093136748, 0.4538821041),
        (0.6183967944, 0.6525117038),
        (0.8233317983, 0.8518328654),
    ];
    REGIONS
        .iter()
        .flat_map(|&(start, end)| linspace(start, end, FRONT_POINTS / REGIONS.len()))
        .map(|f1| vec![f1, 1.0 - f1.sqrt() - f1 * (10.0 * PI * f1).sin()])
        .collect()
}

/// ZDT6's front starts where `f1` reaches its minimum over x1 in [0, 1].
pub fn zdt6_front() -> Vec<Vec<f64>> {
    sampled_front(0.2807753191, |f1| 1.0 - f1 * f1)
}
