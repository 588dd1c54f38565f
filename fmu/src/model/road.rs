//! The roads of MODEL.md §2 and the wheel inputs they give on the internal time grid.
//!
//! Kinematics **[choice]**: the front wheel is at `x(t) = v_0 t + a t^2 / 2` with the
//! absolute time `t` (not the time since the start time), the rear wheel `l_1 + l_2`
//! behind it, and every road is flat for `x <= 0`. The random road is generated in space
//! by the exact Ornstein-Uhlenbeck recursion, from a ChaCha8 stream and a polar
//! (Marsaglia) normal transform on 53-bit uniforms, so its heights depend only on the
//! seed and the road parameters, never on the time steps.
//!
//! Memory is bounded whatever the time, the step or the run length, while repeated runs
//! on the same roads (an optimisation, a robust one on a few roads) reuse what was
//! generated:
//! - up to [`ROADS_KEPT`] roads are kept, each in its own slot, the least recently used
//!   dropped first, and the slots together hold at most [`GRID_WINDOW`] grid points;
//! - the wheel inputs are cached for a window of at most [`GRID_WINDOW`] consecutive grid
//!   points (8 MiB). A run that outgrows it drops the points before its current one; a
//!   run that restarts before the window regenerates from its own first point. The
//!   optimiser's runs (5,001 points from the start time) stay in the window for good;
//! - the random profile is kept as blocks of [`BLOCK_LEN`] heights, at most
//!   [`CACHED_BLOCKS`] of them (the wheels need two each). The recursion is sequential
//!   (no random access into an OU process), so the generator's position in its stream
//!   and the last height are checkpointed at the start of every
//!   [`CHECKPOINT_BLOCKS`]-th block (48 bytes per 32 KiB of road): a block dropped
//!   from the cache is regenerated from the checkpoint at or before it, the same draws
//!   in the same order, instead of from `x = 0`.
//!
//! Every grid input is a function of its grid index alone, so neither the window nor the
//! blocks change a single bit of the trajectory.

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

/// MODEL.md §2.2: two `(1 - cos)` bumps of height `bump_height` and length `bump_length`.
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

    /// The stream of `seed` from a recorded position on.
    fn resumed(seed: i32, word_position: u128, spare: Option<f64>) -> Self {
        let mut normals = StandardNormals::new(seed);
        normals.rng.set_word_pos(word_position);
        normals.spare = spare;
        normals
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

/// log2 of the heights per block of the random profile (1,024 heights, 8 KiB). A 5 s
/// run from rest at the default acceleration reaches 4,500 heights: 5 blocks, 5,120
/// heights drawn; blocks of 4,096 drew 8,192 of them (the 18 x 1000 Monte Carlo took
/// 5-8 % more CPU time in 6 alternated runs on a Zen 3 host in its slow phase, within
/// that host's noise in its quick one).
const BLOCK_BITS: u32 = 10;
pub(crate) const BLOCK_LEN: usize = 1 << BLOCK_BITS;
/// Blocks between two checkpoints of the generator (one per 4,096 heights, 32 KiB of
/// road: a checkpoint per block would hold 4.7 MB for the longest road of 1e8 points).
/// A dropped block is regenerated from the checkpoint at or before it, so through at
/// most this many blocks of draws.
const CHECKPOINT_BLOCKS: u64 = 4;
/// Blocks kept: two per wheel (an interpolation may straddle a block boundary), with
/// room for the wheels to move on without evicting what the other wheel needs.
pub(crate) const CACHED_BLOCKS: usize = 8;

/// Where block `k CHECKPOINT_BLOCKS` starts: the generator's position and the height
/// before the block.
#[derive(Clone, Debug)]
struct Checkpoint {
    word_position: u128,
    spare: Option<f64>,
    previous_height: f64,
}

#[derive(Clone, Debug)]
struct CachedBlock {
    index: u64,
    last_use: u64,
    heights: Box<[f64]>,
}

/// MODEL.md §2.1 in space: `z[k+1] = e^(-alpha dx) z[k] + innovation xi[k]`, `z[0] = 0`.
#[derive(Clone, Debug)]
pub(crate) struct RandomRoad {
    key: [u64; 5],
    seed: i32,
    dx: f64,
    decay: f64,
    innovation: f64,
    /// The generator after the last block generated so far, that block's last height,
    /// and the number of blocks generated so far.
    frontier: StandardNormals,
    frontier_height: f64,
    frontier_block: u64,
    /// One per [`CHECKPOINT_BLOCKS`] blocks generated so far.
    checkpoints: Vec<Checkpoint>,
    blocks: Vec<CachedBlock>,
    /// Counts block look-ups, to evict the least recently used block.
    clock: u64,
    /// The slot of the last block looked up (consecutive heights share a block).
    recent: usize,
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
            seed: p.road_seed,
            dx: p.road_dx,
            decay,
            innovation,
            frontier: StandardNormals::new(p.road_seed),
            frontier_height: 0.0,
            frontier_block: 0,
            checkpoints: Vec::new(),
            blocks: Vec::with_capacity(CACHED_BLOCKS),
            clock: 0,
            recent: 0,
        }
    }

    /// Fills `out` with the heights of block `block`, the one after `previous_height`,
    /// drawing from `normals`; returns the block's last height.
    fn fill_block(
        &self,
        block: u64,
        previous_height: f64,
        normals: &mut StandardNormals,
        out: &mut [f64],
    ) -> f64 {
        let mut z = previous_height;
        let first_drawn = if block == 0 {
            out[0] = 0.0;
            z = 0.0;
            1
        } else {
            0
        };
        for height in &mut out[first_drawn..] {
            z = self.decay * z + self.innovation * normals.next();
            *height = z;
        }
        z
    }

    /// The heights of `block` into `out`: from the checkpoint at or before it if it was
    /// generated before, else by advancing the frontier block by block up to it.
    fn generate(&mut self, block: u64, out: &mut [f64]) {
        if block < self.frontier_block {
            let first = block - block % CHECKPOINT_BLOCKS;
            let checkpoint = &self.checkpoints[(first / CHECKPOINT_BLOCKS) as usize];
            let mut normals =
                StandardNormals::resumed(self.seed, checkpoint.word_position, checkpoint.spare);
            let mut height = checkpoint.previous_height;
            for earlier in first..=block {
                height = self.fill_block(earlier, height, &mut normals, out);
            }
            return;
        }
        let mut frontier = self.frontier.clone();
        while self.frontier_block <= block {
            let next = self.frontier_block;
            if next.is_multiple_of(CHECKPOINT_BLOCKS) {
                self.checkpoints.push(Checkpoint {
                    word_position: frontier.rng.get_word_pos(),
                    spare: frontier.spare,
                    previous_height: self.frontier_height,
                });
            }
            self.frontier_height = self.fill_block(next, self.frontier_height, &mut frontier, out);
            self.frontier_block += 1;
        }
        self.frontier = frontier;
    }

    /// The cache slot holding `block`, generating it into the least recently used slot
    /// if it is not cached. Inlined for the common case, the block of the last look-up.
    #[inline]
    fn slot_of(&mut self, block: u64) -> usize {
        self.clock += 1;
        let slot = if self
            .blocks
            .get(self.recent)
            .is_some_and(|b| b.index == block)
        {
            self.recent
        } else {
            self.find_or_load(block)
        };
        self.blocks[slot].last_use = self.clock;
        self.recent = slot;
        slot
    }

    /// The slot of `block` other than the last one looked up, generating it if needed.
    #[cold]
    #[inline(never)]
    fn find_or_load(&mut self, block: u64) -> usize {
        match self.blocks.iter().position(|b| b.index == block) {
            Some(slot) => slot,
            None => self.load(block),
        }
    }

    fn load(&mut self, block: u64) -> usize {
        let slot = if self.blocks.len() < CACHED_BLOCKS {
            self.blocks.push(CachedBlock {
                index: block,
                last_use: 0,
                heights: vec![0.0; BLOCK_LEN].into_boxed_slice(),
            });
            self.blocks.len() - 1
        } else {
            let oldest = self
                .blocks
                .iter()
                .enumerate()
                .min_by_key(|(_, b)| b.last_use);
            oldest.map_or(0, |(slot, _)| slot)
        };
        let mut heights = std::mem::take(&mut self.blocks[slot].heights);
        self.generate(block, &mut heights);
        self.blocks[slot] = CachedBlock {
            index: block,
            last_use: 0,
            heights,
        };
        slot
    }

    /// The height of grid point `index` of the profile (`x = index dx`), m.
    fn point(&mut self, index: u64) -> f64 {
        let slot = self.slot_of(index >> BLOCK_BITS);
        self.blocks[slot].heights[index as usize & (BLOCK_LEN - 1)]
    }

    /// Height at `x`, m: linear interpolation of the grid, flat for `x <= 0`.
    pub fn height(&mut self, x: f64) -> f64 {
        if x <= 0.0 || x.is_nan() {
            return 0.0;
        }
        let position = x / self.dx;
        // `position > 0` and bounded by the simulator (see `MAX_ROAD_POINTS`), so the
        // conversion's truncation is `floor` (which the x86-64 baseline has no
        // instruction for: it would be a call to the C library's). Through `i64`, whose
        // conversions are one instruction each way (`u64`'s are emulated, with a branch).
        let whole = position as i64;
        let fraction = position - whole as f64;
        let index = whole as u64;
        let offset = index as usize & (BLOCK_LEN - 1);
        let (z0, z1) = if offset + 1 < BLOCK_LEN {
            // Both grid points in one block: one look-up.
            let slot = self.slot_of(index >> BLOCK_BITS);
            let heights = &self.blocks[slot].heights;
            (heights[offset], heights[offset + 1])
        } else {
            (self.point(index), self.point(index + 1))
        };
        z0 + fraction * (z1 - z0)
    }

    /// Bytes held by the profile's blocks and checkpoints.
    #[cfg(test)]
    fn footprint_bytes(&self) -> usize {
        self.blocks.len() * (BLOCK_LEN * 8 + size_of::<CachedBlock>())
            + self.checkpoints.capacity() * size_of::<Checkpoint>()
    }
}

/// The wheel inputs at the internal grid times `t_j = start_time + j h_internal` for
/// `j` in `first..first + inputs.len()`.
#[derive(Clone, Debug)]
struct GridInputs {
    key: [u64; 15],
    start_time: f64,
    first: u64,
    inputs: Vec<RoadInput>,
}

/// The roads under both wheels, cached across runs of one simulator: up to
/// [`ROADS_KEPT`] roads (a robust optimisation evaluates every design on the same few
/// roads), the least recently used dropped first, and never more than [`GRID_WINDOW`]
/// grid points in all, so memory stays bounded whatever the runs.
#[derive(Clone, Debug, Default)]
pub(crate) struct RoadCache {
    slots: Vec<RoadSlot>,
    /// Counts look-ups, to drop the least recently used road.
    clock: u64,
}

/// One road: its random profile and its wheel inputs on the grid.
#[derive(Clone, Debug, Default)]
struct RoadSlot {
    random: Option<RandomRoad>,
    grid: Option<GridInputs>,
    last_used: u64,
}

/// Most roads one simulator keeps (a 5 s run's road: 80 KiB of wheel inputs and at most
/// [`CACHED_BLOCKS`] blocks of profile).
pub(crate) const ROADS_KEPT: usize = 32;

impl RoadCache {
    /// The wheel inputs at grid points `from..=to` (at most [`MAX_GRID_REQUEST`] of
    /// them) of the grid starting at `start_time`, for a road of `p` other than External
    /// (which has no stored road), from the road's own slot: a road seen before is not
    /// generated again.
    pub fn grid_inputs(
        &mut self,
        p: &Parameters,
        start_time: f64,
        from: u64,
        to: u64,
    ) -> &[RoadInput] {
        self.clock += 1;
        let key = p.wheel_input_key();
        let holds = |slot: &RoadSlot| {
            slot.grid
                .as_ref()
                .is_some_and(|g| g.key == key && g.start_time.to_bits() == start_time.to_bits())
        };
        let points = (to + 1 - from) as usize;
        let index = match self.slots.iter().position(holds) {
            Some(index) => index,
            None => self.free_slot(points),
        };
        let index = self.keep_within_window(index, points);
        let slot = &mut self.slots[index];
        slot.last_used = self.clock;
        slot.grid_inputs(p, start_time, from, to)
    }

    /// A slot for a new road: a new one, after dropping the least recently used road
    /// when [`ROADS_KEPT`] are kept.
    fn free_slot(&mut self, points: usize) -> usize {
        if self.slots.len() >= ROADS_KEPT {
            self.drop_oldest_but(usize::MAX);
        }
        self.slots.push(RoadSlot::default());
        let index = self.slots.len() - 1;
        self.keep_within_window(index, points)
    }

    /// Drops other roads, least recently used first, until the grid points cached in
    /// all, with `points` more for the road in `index`, fit in [`GRID_WINDOW`]; returns
    /// that road's index after the drops.
    fn keep_within_window(&mut self, mut index: usize, points: usize) -> usize {
        let held = |slot: &RoadSlot| slot.grid.as_ref().map_or(0, |g| g.inputs.capacity());
        loop {
            let others: usize = (0..self.slots.len())
                .filter(|&i| i != index)
                .map(|i| held(&self.slots[i]))
                .sum();
            let own = held(&self.slots[index]).max(points).min(GRID_WINDOW);
            if others + own <= GRID_WINDOW || self.slots.len() == 1 {
                return index;
            }
            let dropped = self.drop_oldest_but(index);
            if dropped < index {
                index -= 1;
            }
        }
    }

    /// Drops the least recently used road other than the one in `keep`; returns the
    /// dropped index.
    fn drop_oldest_but(&mut self, keep: usize) -> usize {
        let oldest = (0..self.slots.len())
            .filter(|&i| i != keep)
            .min_by_key(|&i| self.slots[i].last_used)
            .expect("another road to drop");
        self.slots.remove(oldest);
        oldest
    }

    /// Bytes held by the cached wheel inputs and road profiles.
    #[cfg(test)]
    pub(crate) fn footprint_bytes(&self) -> usize {
        self.slots.iter().map(RoadSlot::footprint_bytes).sum()
    }

    /// Number of roads kept.
    #[cfg(test)]
    pub(crate) fn roads(&self) -> usize {
        self.slots.len()
    }
}

/// Most grid points whose wheel inputs are cached (16 bytes each: 8 MiB, 524 s at the
/// default step).
pub(crate) const GRID_WINDOW: usize = 1 << 19;
/// Most grid points one request may span: callers cut longer runs into chunks of this.
pub(crate) const MAX_GRID_REQUEST: usize = 1 << 16;

impl RoadSlot {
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

    /// The wheel inputs at grid points `from..=to` (at most [`MAX_GRID_REQUEST`] of
    /// them) of the grid starting at `start_time`, for a road of `p` other than External
    /// (which has no stored road). Regenerates only what `p` or `start_time`
    /// invalidated, or what the window dropped.
    fn grid_inputs(&mut self, p: &Parameters, start_time: f64, from: u64, to: u64) -> &[RoadInput] {
        debug_assert!(from <= to && to - from < MAX_GRID_REQUEST as u64);
        let RoadSlot { random, grid, .. } = self;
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
            first: from,
            inputs: Vec::new(),
        });
        let cached_end = grid.first + grid.inputs.len() as u64;
        if from < grid.first || from > cached_end {
            // A restart before the window, or a jump past it: start the window here.
            grid.inputs.clear();
            grid.first = from;
        } else if to - grid.first >= GRID_WINDOW as u64 {
            grid.inputs.drain(..(from - grid.first) as usize);
            grid.first = from;
        }
        let needed = (to + 1 - grid.first) as usize;
        if grid.inputs.len() < needed {
            // Doubling, but never beyond the window.
            let capacity = needed.max(2 * grid.inputs.capacity()).min(GRID_WINDOW);
            grid.inputs
                .reserve_exact(capacity.saturating_sub(grid.inputs.len()));
            for j in grid.first + grid.inputs.len() as u64..=to {
                // `j < 2^63`: `i64`'s conversion (one instruction; `u64`'s is emulated)
                // rounds the same integer to the same value.
                let t = start_time + j as i64 as f64 * p.h_internal;
                grid.inputs.push(Self::wheel_heights(random, p, t));
            }
        }
        &grid.inputs[(from - grid.first) as usize..needed]
    }

    /// Bytes held by the cached wheel inputs and road profile.
    #[cfg(test)]
    fn footprint_bytes(&self) -> usize {
        let grid = self
            .grid
            .as_ref()
            .map_or(0, |g| g.inputs.capacity() * size_of::<RoadInput>());
        grid + self.random.as_ref().map_or(0, RandomRoad::footprint_bytes)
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
            sum_of_squares += (skip..skip + samples)
                .map(|i| road.point(i as u64).powi(2))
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
        let all = RoadCache::default().grid_inputs(&p, 0.0, 0, 5000).to_vec();
        let mut piecewise = RoadCache::default();
        for (from, to) in [(0, 3), (3, 1500), (1500, 4000), (4000, 5000), (20, 4020)] {
            assert_eq!(
                piecewise.grid_inputs(&p, 0.0, from, to),
                &all[from as usize..=to as usize]
            );
        }
        assert_eq!(all[0], [0.0, 0.0]);
        assert!(
            all[5000][1] != 0.0,
            "the rear wheel is on the road after 5 s"
        );
    }

    #[test]
    fn roads_seen_before_are_kept_and_give_the_same_inputs() {
        let roads: Vec<Parameters> = (1..=16).map(random_parameters).collect();
        let fresh: Vec<Vec<RoadInput>> = roads
            .iter()
            .map(|p| RoadCache::default().grid_inputs(p, 0.0, 0, 5000).to_vec())
            .collect();
        let mut cache = RoadCache::default();
        for round in 0..3 {
            for (p, expected) in roads.iter().zip(&fresh) {
                assert_eq!(
                    cache.grid_inputs(p, 0.0, 0, 5000),
                    &expected[..],
                    "round {round}"
                );
            }
            assert_eq!(cache.roads(), 16, "every road kept, none generated twice");
        }
    }

    #[test]
    fn the_road_cache_stays_bounded_in_roads_and_in_grid_points() {
        let mut cache = RoadCache::default();
        for seed in 1..=(ROADS_KEPT as i32 + 9) {
            cache.grid_inputs(&random_parameters(seed), 0.0, 0, 5000);
            assert!(cache.roads() <= ROADS_KEPT);
        }
        assert_eq!(cache.roads(), ROADS_KEPT);
        // The least recently used went first: seed 1 is generated again, bit for bit.
        let again = cache
            .grid_inputs(&random_parameters(1), 0.0, 0, 5000)
            .to_vec();
        assert_eq!(
            again,
            RoadCache::default().grid_inputs(&random_parameters(1), 0.0, 0, 5000)
        );
        // A long road makes room for itself within the window.
        let long = random_parameters(99);
        let mut from = 0;
        while from < GRID_WINDOW as u64 {
            let to = from + MAX_GRID_REQUEST as u64 - 1;
            cache.grid_inputs(&long, 0.0, from, to);
            from = to + 1;
        }
        assert!(
            cache.roads() < ROADS_KEPT,
            "older roads dropped for the long one"
        );
        let grid_bytes = GRID_WINDOW * size_of::<RoadInput>();
        let profile_bytes = ROADS_KEPT * CACHED_BLOCKS * (BLOCK_LEN * 8 + 64);
        assert!(
            cache.footprint_bytes() <= grid_bytes + profile_bytes,
            "{} bytes",
            cache.footprint_bytes()
        );
    }

    /// The profile of `p` as MODEL.md §2.1 writes it, one height after the other from
    /// `z[0] = 0`, with no blocks.
    fn sequential_profile(p: &Parameters, len: usize) -> Vec<f64> {
        let road = RandomRoad::new(p);
        let mut normals = StandardNormals::new(p.road_seed);
        let mut heights = vec![0.0];
        while heights.len() < len {
            let z = heights[heights.len() - 1];
            heights.push(road.decay * z + road.innovation * normals.next());
        }
        heights
    }

    #[test]
    fn blocks_dropped_from_the_cache_are_regenerated_bit_for_bit() {
        let p = random_parameters(7);
        let len = (3 * CACHED_BLOCKS + 1) * BLOCK_LEN + 17;
        let reference = sequential_profile(&p, len);
        let mut road = RandomRoad::new(&p);
        let read = |road: &mut RandomRoad, indices: &mut dyn Iterator<Item = usize>| {
            indices
                .map(|i| (i, road.point(i as u64)))
                .collect::<Vec<_>>()
        };
        let first = read(&mut road, &mut (0..len));
        assert!(first.iter().all(|&(i, z)| z == reference[i]));
        let blocks = len.div_ceil(BLOCK_LEN) as u64;
        assert_eq!(road.frontier_block, blocks);
        assert_eq!(
            road.checkpoints.len() as u64,
            blocks.div_ceil(CHECKPOINT_BLOCKS)
        );
        // Every block but the last CACHED_BLOCKS was evicted: read backwards, then
        // in a scattered order, from the checkpoints.
        let again = read(&mut road, &mut (0..len).rev());
        assert!(again.iter().all(|&(i, z)| z == reference[i]));
        let scattered = read(&mut road, &mut (0..len).step_by(BLOCK_LEN * 5 / 3 + 1));
        assert!(scattered.iter().all(|&(i, z)| z == reference[i]));
        assert_eq!(road.frontier_block, blocks, "no new blocks");
        assert!(road.blocks.len() <= CACHED_BLOCKS);
    }

    #[test]
    fn a_far_point_needs_checkpoints_not_the_whole_profile() {
        let p = random_parameters(3);
        let far = 200 * BLOCK_LEN + 5;
        let mut road = RandomRoad::new(&p);
        let z = road.point(far as u64);
        assert_eq!(z, sequential_profile(&p, far + 1)[far]);
        assert!(
            road.footprint_bytes() < far * size_of::<f64>() / 10,
            "{} bytes",
            road.footprint_bytes()
        );
    }

    #[test]
    fn the_grid_window_drops_its_prefix_and_regenerates_on_a_restart() {
        let p = Parameters {
            road_type: RoadType::DoubleBump,
            v_0: 10.0,
            a: 0.0,
            bump_start: 0.5,
            ..Parameters::default()
        };
        let request = MAX_GRID_REQUEST as u64;
        let mut cache = RoadCache::default();
        let early = cache.grid_inputs(&p, 0.0, 0, 200).to_vec();
        let mut from = 0;
        while from < 3 * GRID_WINDOW as u64 {
            cache.grid_inputs(&p, 0.0, from, from + request - 1);
            from += request - 1;
        }
        assert!(cache.footprint_bytes() <= GRID_WINDOW * size_of::<RoadInput>());
        assert_eq!(cache.grid_inputs(&p, 0.0, 0, 200), &early[..]);
        assert!(
            early.iter().any(|u| u[0] != 0.0),
            "the bump is in the early part"
        );
    }
}
