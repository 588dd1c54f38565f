//! The roads of SPEC §2 and the wheel inputs they give on the internal time grid.
//!
//! Kinematics **[choice]**: the front wheel is at `x(t) = v_0 t + a t^2 / 2` with the
//! absolute time `t` (not the time since the start time), the rear wheel `l_1 + l_2`
//! behind it, and every road is flat for `x <= 0`. The random road is generated in space
//! by the exact Ornstein-Uhlenbeck recursion, from a ChaCha8 stream and a polar
//! (Marsaglia) normal transform on 53-bit uniforms, so its heights depend only on the
//! seed and the road parameters, never on the time steps. Both the profile and the
//! per-grid wheel inputs are cached and extended on demand; repeated runs on the same
//! road (an optimisation) reuse them.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Parameters;
use super::RoadType;
use super::dynamics::RoadInput;

/// Front wheel position `x(t)`, m.
pub(crate) fn front_wheel_position(p: &Parameters, t: f64) -> f64 {
    p.v_0 * t + 0.5 * p.a * t * t
}

/// Vehicle speed `s'(t)`, m/s.
pub(crate) fn speed(p: &Parameters, t: f64) -> f64 {
    p.v_0 + p.a * t
}

/// SPEC §2.2: two `(1 - cos)` bumps of height `bump_height` and length `bump_length`.
pub(crate) fn double_bump_height(p: &Parameters, x: f64) -> f64 {
    [p.bump_start, p.bump_start + p.bump_spacing]
        .iter()
        .map(|&start| {
            let along = x - start;
            if (0.0..=p.bump_length).contains(&along) {
                0.5 * p.bump_height * (1.0 - (std::f64::consts::TAU * along / p.bump_length).cos())
            } else {
                0.0
            }
        })
        .sum()
}

/// Standard normal numbers, pinned: ChaCha8 seeded with the seed's little-endian bytes
/// (zero padded), 53-bit uniforms, Marsaglia's polar method (pairs, both used).
#[derive(Clone, Debug)]
struct StandardNormals {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl StandardNormals {
    fn new(seed: i32) -> Self {
        let mut bytes = [0u8; 32];
        bytes[..4].copy_from_slice(&seed.to_le_bytes());
        StandardNormals {
            rng: ChaCha8Rng::from_seed(bytes),
            spare: None,
        }
    }

    /// Uniform on `(-1, 1)` from the top 53 bits of one `u64`.
    fn symmetric_uniform(&mut self) -> f64 {
        let unit = (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        2.0 * unit - 1.0
    }

    fn next(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        loop {
            let (u, v) = (self.symmetric_uniform(), self.symmetric_uniform());
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let factor = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * factor);
                return u * factor;
            }
        }
    }
}

/// SPEC §2.1 in space: `z[k+1] = e^(-alpha dx) z[k] + innovation xi[k]`, `z[0] = 0`.
#[derive(Clone, Debug)]
pub(crate) struct RandomRoad {
    key: [u64; 5],
    dx: f64,
    decay: f64,
    innovation: f64,
    heights: Vec<f64>,
    normals: StandardNormals,
}

impl RandomRoad {
    pub fn new(p: &Parameters) -> Self {
        let alpha = std::f64::consts::TAU * p.n_c;
        let sigma = std::f64::consts::TAU * p.n_0 * p.g_q.sqrt();
        let decay = (-alpha * p.road_dx).exp();
        // -expm1 keeps the variance factor accurate when alpha dx is small.
        let innovation = sigma * (-(-2.0 * alpha * p.road_dx).exp_m1() / (2.0 * alpha)).sqrt();
        RandomRoad {
            key: p.random_road_key(),
            dx: p.road_dx,
            decay,
            innovation,
            heights: vec![0.0],
            normals: StandardNormals::new(p.road_seed),
        }
    }

    fn extend_to(&mut self, index: usize) {
        if index < self.heights.len() {
            return;
        }
        self.heights.reserve(index + 1 - self.heights.len());
        let mut z = self.heights[self.heights.len() - 1];
        while self.heights.len() <= index {
            z = self.decay * z + self.innovation * self.normals.next();
            self.heights.push(z);
        }
    }

    /// Height at `x`, m: linear interpolation of the grid, flat for `x <= 0`.
    pub fn height(&mut self, x: f64) -> f64 {
        if x <= 0.0 || x.is_nan() {
            return 0.0;
        }
        let position = x / self.dx;
        let index = position.floor();
        let fraction = position - index;
        // Beyond ~9e15 grid points the profile could not be stored anyway.
        let index = index as usize;
        self.extend_to(index + 1);
        let (z0, z1) = (self.heights[index], self.heights[index + 1]);
        z0 + fraction * (z1 - z0)
    }
}

/// The wheel inputs at the internal grid times `t_j = start_time + j h_internal`.
#[derive(Clone, Debug)]
struct GridInputs {
    key: [u64; 15],
    start_time: f64,
    inputs: Vec<RoadInput>,
}

/// The road under both wheels, cached across runs of one simulator.
#[derive(Clone, Debug, Default)]
pub(crate) struct RoadCache {
    random: Option<RandomRoad>,
    grid: Option<GridInputs>,
}

/// Grid inputs are extended at least this far at a time, so a master taking tiny steps
/// does not re-enter the generator at every step.
const MIN_GRID_EXTENSION: usize = 1024;

impl RoadCache {
    /// Road heights under both wheels at time `t`, for the road of `p`.
    fn wheel_heights(random: &mut Option<RandomRoad>, p: &Parameters, t: f64) -> RoadInput {
        let front = front_wheel_position(p, t);
        let rear = front - (p.l_1 + p.l_2);
        match (p.road_type, random) {
            (RoadType::Random, Some(road)) => [road.height(front), road.height(rear)],
            (RoadType::DoubleBump, _) => {
                [double_bump_height(p, front), double_bump_height(p, rear)]
            }
            _ => [0.0, 0.0],
        }
    }

    /// The wheel inputs at grid points `0..=last_index` of the grid starting at
    /// `start_time`, for a road of `p` other than External (which has no stored road).
    /// Regenerates only what `p` or `start_time` invalidated.
    pub fn grid_inputs(
        &mut self,
        p: &Parameters,
        start_time: f64,
        last_index: usize,
    ) -> &[RoadInput] {
        let RoadCache { random, grid } = self;
        if p.road_type == RoadType::Random
            && random.as_ref().is_none_or(|r| r.key != p.random_road_key())
        {
            *random = Some(RandomRoad::new(p));
        }
        let key = p.wheel_input_key();
        let same = |g: &GridInputs| g.key == key && g.start_time.to_bits() == start_time.to_bits();
        if !grid.as_ref().is_some_and(same) {
            *grid = None;
        }
        let grid = grid.get_or_insert_with(|| GridInputs {
            key,
            start_time,
            inputs: Vec::new(),
        });
        let needed = last_index + 1;
        if grid.inputs.len() < needed {
            let target = needed.max(2 * grid.inputs.len()).max(MIN_GRID_EXTENSION);
            grid.inputs.reserve(target - grid.inputs.len());
            for j in grid.inputs.len()..target {
                let t = start_time + j as f64 * p.h_internal;
                grid.inputs.push(Self::wheel_heights(random, p, t));
            }
        }
        &grid.inputs[..needed]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_parameters(seed: i32) -> Parameters {
        Parameters {
            road_seed: seed,
            ..Parameters::default()
        }
    }

    #[test]
    fn stationary_variance_matches_theory() {
        let p = Parameters::default();
        let expected = std::f64::consts::PI * p.n_0 * p.n_0 * p.g_q / p.n_c;
        let (skip, samples) = (50_000, 2_500_000); // 500 m burn-in (30 correlation lengths), 25 km each
        let mut sum_of_squares = 0.0;
        let seeds = 1..=8;
        for seed in seeds.clone() {
            let mut road = RandomRoad::new(&random_parameters(seed));
            road.extend_to(skip + samples);
            sum_of_squares += road.heights[skip..skip + samples]
                .iter()
                .map(|z| z * z)
                .sum::<f64>();
        }
        let variance = sum_of_squares / (samples * seeds.count()) as f64;
        let relative = (variance / expected - 1.0).abs();
        assert!(
            relative < 0.05,
            "variance {variance:.4e}, expected {expected:.4e} ({relative:.3})"
        );
    }

    #[test]
    fn same_seed_same_road_different_seed_different_road() {
        let sample = |seed: i32| -> Vec<f64> {
            let mut road = RandomRoad::new(&random_parameters(seed));
            (0..500)
                .map(|i| road.height(0.037 * f64::from(i)))
                .collect()
        };
        assert_eq!(sample(1), sample(1));
        assert_ne!(sample(1), sample(2));
        assert!(sample(1).iter().any(|&z| z != 0.0));
    }

    #[test]
    fn road_is_flat_behind_the_start_and_continuous_at_zero() {
        let mut road = RandomRoad::new(&Parameters::default());
        assert_eq!(road.height(-3.0), 0.0);
        assert_eq!(road.height(0.0), 0.0);
        assert!(road.height(1e-9).abs() < 1e-9);
    }

    #[test]
    fn extension_order_does_not_change_heights() {
        let p = Parameters::default();
        let mut long_first = RandomRoad::new(&p);
        let far = long_first.height(80.0);
        let mut short_first = RandomRoad::new(&p);
        let near = short_first.height(0.5);
        assert_eq!(short_first.height(80.0), far);
        assert_eq!(long_first.height(0.5), near);
    }

    #[test]
    fn double_bump_has_its_shape() {
        let p = Parameters::default();
        assert_eq!(double_bump_height(&p, 4.99), 0.0);
        assert!((double_bump_height(&p, 5.5) - 0.05).abs() < 1e-15);
        assert!((double_bump_height(&p, 10.5) - 0.05).abs() < 1e-15);
        assert!((double_bump_height(&p, 5.25) - 0.025).abs() < 1e-15);
        assert_eq!(double_bump_height(&p, 7.0), 0.0);
    }

    #[test]
    fn grid_inputs_do_not_depend_on_how_far_they_were_extended() {
        let p = Parameters::default();
        let all = RoadCache::default().grid_inputs(&p, 0.0, 5000).to_vec();
        let mut piecewise = RoadCache::default();
        for last in [3, 1500, 4000, 5000] {
            assert_eq!(piecewise.grid_inputs(&p, 0.0, last), &all[..=last]);
        }
        assert_eq!(all[0], [0.0, 0.0]);
        assert!(
            all[5000][1] != 0.0,
            "the rear wheel is on the road after 5 s"
        );
    }
}
