//! The grid loop of the common case (every design of the MODEL.md §1.4 box): the modal
//! vehicle recurrence of [`super::modal`] and the decoupled W_k filter of
//! [`super::weighting`] stepped as one system, its outputs read in one pass.
//!
//! The generic loop of [`super::simulator`] steps the vehicle (5 blocks), then the filter
//! (4 blocks), reads the 5 objective signals, then the 3 measure signals, and folds
//! each into its own accumulator. Here the 9 blocks are one structure of arrays (the
//! first coordinate of every block in one array, the second in another, so a step is
//! element-wise with no shuffles), the 8 signals are one matrix-vector product whose
//! columns are 8 wide, and their peaks and sums of squares one element-wise update.
//! Every value is computed by the same operations in the same order as in the generic
//! loop, so both give the same numbers bit for bit (tested); only the grouping into
//! vectors differs.
//!
//! With the weighting switched off (`iso_weighting = false`) the same loop runs without
//! the filter: the vehicle's 5 blocks in 8 lanes instead of 12, no `a_w` and none of
//! its accumulators. The vehicle's lanes do the same operations either way, so every
//! other output keeps its bits (tested).

use super::aggregates::SIGNALS;
use super::dynamics::{INPUTS, RoadInput, STATES};
use super::modal::{ModalParts, ModalStep};
use super::state::SimState;
use super::weighting::{DecoupledFilter, FILTER_STATES};

/// Number of 2x2 blocks: the vehicle's 5, then the filter's 4.
const BLOCKS: usize = (STATES + FILTER_STATES) / 2;
/// Lanes of each half of the coordinates: the blocks, padded with still ones to a
/// multiple of 4 so that vectors of 2 or 4 lanes cover them without a remainder.
const LANES: usize = 12;
/// The lanes in use: all 12 with the filter, 8 without it.
const fn lanes_in_use(weighting: bool) -> usize {
    if weighting { LANES } else { 8 }
}
/// The lanes of the filter's 4 blocks: one vector of 4, so that its part of `a_w` is
/// one element-wise product and a sum of 4.
const FILTER_LANES: std::ops::Range<usize> = 4..8;
/// The lane of the vehicle's last block; its first 4 are in lanes 0 to 3. Without the
/// filter it takes the filter's first lane.
const fn last_vehicle_lane(weighting: bool) -> usize {
    if weighting { 8 } else { 4 }
}

/// The block in a lane: the vehicle's `0..5`, the filter's `5..9` (with the
/// weighting on), none in the padding.
fn block_at(lane: usize, weighting: bool) -> Option<usize> {
    match lane {
        0..4 => Some(lane),
        lane if lane == last_vehicle_lane(weighting) => Some(STATES / 2 - 1),
        4..8 if weighting => Some(STATES / 2 + lane - 4),
        _ => None,
    }
}

/// The lane of a block, the inverse of [`block_at`].
fn lane_of(block: usize, weighting: bool) -> usize {
    (0..LANES)
        .find(|&lane| block_at(lane, weighting) == Some(block))
        .expect("every block has a lane")
}
/// `[acc_seat, v_1, v_2, d_1, d_2, a_w, front tyre force, rear tyre force]`: the five
/// objective signals, then the weighted seat acceleration (the vehicle's part of it in
/// the matrix) and the dynamic tyre forces.
const OUTPUTS: usize = 8;
/// Where `a_w` is in the outputs.
const WEIGHTED: usize = SIGNALS;

/// One half of the coordinates: the first (`a`) or the second (`b`) of every block.
type Half = [f64; LANES];
type Outputs = [f64; OUTPUTS];

/// The fused recurrence and its read-out, as a structure of arrays: block `m`'s
/// coordinates `(a_m, b_m)` go to `(p_m a_m + q_m b_m, s_m b_m + r_m a_m) + J_m u`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FusedStep {
    p: Half,
    q: Half,
    r: Half,
    s: Half,
    /// `J` by half and input: `[a of u_0, a of u_1, b of u_0, b of u_1]`.
    input: [Half; 4],
    /// Columns of the outputs in `(eta, u)`.
    outputs: [Outputs; STATES + INPUTS],
    /// The filter's own part of `a_w`, `c V psi`, by half: `c V` at `(a, b)` of each
    /// filter block; `None` with the weighting off.
    weighting: Option<[[f64; 4]; 2]>,
}

impl FusedStep {
    /// From the modal vehicle, the decoupled filter (`None`: the weighting is off) and
    /// the measure read-out columns `[vehicle part of a_w, front tyre force, rear tyre
    /// force, _]` in `(eta, u)`.
    pub fn new(
        modal: &ModalStep,
        filter: Option<&DecoupledFilter>,
        readout: &[[f64; 4]; STATES + INPUTS],
    ) -> Self {
        let ModalParts {
            blocks,
            input: vehicle_input,
            signal_of_mode: of_mode,
            signal_of_input: of_input,
        } = modal.parts();
        let (still, still_input) = ([0.0; FILTER_STATES], [[0.0; FILTER_STATES]; INPUTS]);
        let (filter_diagonal, filter_across, filter_input, weighting) = filter.map_or(
            (&still, &still, &still_input, &still),
            DecoupledFilter::parts,
        );
        let on = filter.is_some();
        // Entry `(row, column)` of block `m`'s 2x2 matrix, and its input entries.
        let entry = |m: usize, row: usize, column: usize| -> f64 {
            if m < STATES / 2 {
                blocks[m][2 * row + column]
            } else if m < BLOCKS {
                let i = 2 * (m - STATES / 2) + row;
                if row == column {
                    filter_diagonal[i]
                } else {
                    filter_across[i]
                }
            } else {
                0.0
            }
        };
        let input_of = |m: usize, row: usize, k: usize| -> f64 {
            if m < STATES / 2 {
                vehicle_input[k][2 * m + row]
            } else if m < BLOCKS {
                filter_input[k][2 * (m - STATES / 2) + row]
            } else {
                0.0
            }
        };
        let half = |f: &dyn Fn(usize) -> f64| -> Half {
            std::array::from_fn(|lane| block_at(lane, on).map_or(0.0, f))
        };
        let outputs = std::array::from_fn(|j| {
            let signals = if j < STATES {
                of_mode[j]
            } else {
                of_input[j - STATES]
            };
            std::array::from_fn(|i| {
                if i < SIGNALS {
                    signals[i]
                } else {
                    readout[j][i - SIGNALS]
                }
            })
        });
        FusedStep {
            p: half(&|m| entry(m, 0, 0)),
            q: half(&|m| entry(m, 0, 1)),
            r: half(&|m| entry(m, 1, 0)),
            s: half(&|m| entry(m, 1, 1)),
            input: [(0, 0), (0, 1), (1, 0), (1, 1)].map(|(row, k)| half(&|m| input_of(m, row, k))),
            outputs,
            weighting: on.then(|| [0, 1].map(|k| std::array::from_fn(|f| weighting[2 * f + k]))),
        }
    }

    /// One step of the vehicle and (`W`) the filter: each coordinate in the fused
    /// multiply-adds of [`ModalStep::step`] and the decoupled filter's step.
    #[inline(always)]
    fn step<const W: bool>(&self, a: &mut Half, b: &mut Half, u: RoadInput) {
        let [ja0, ja1, jb0, jb1] = &self.input;
        let (p, q, r, s) = (&self.p, &self.q, &self.r, &self.s);
        for i in 0..lanes_in_use(W) {
            let (ai, bi) = (a[i], b[i]);
            a[i] = p[i].mul_add(ai, q[i].mul_add(bi, ja0[i].mul_add(u[0], ja1[i] * u[1])));
            b[i] = s[i].mul_add(bi, r[i].mul_add(ai, jb0[i].mul_add(u[0], jb1[i] * u[1])));
        }
    }

    /// The outputs at a grid point from its coordinates and road input, whole columns at
    /// a time in the tree of [`read_out`] (each output's three groups of four terms in
    /// [`dot4`]'s order), with the vehicle's part of `a_w` in its place, and the filter's
    /// own part of `a_w` (0 unless `W`).
    ///
    /// [`read_out`]: super::dynamics::read_out
    /// [`dot4`]: super::dynamics::dot4
    #[inline(always)]
    fn read<const W: bool>(&self, a: &Half, b: &Half, u: RoadInput) -> (Outputs, f64) {
        let c = &self.outputs;
        let last = last_vehicle_lane(W);
        let modes01 = group(&c[0..4], [a[0], b[0], a[1], b[1]]);
        let modes23 = group(&c[4..8], [a[2], b[2], a[3], b[3]]);
        let rest = group(&c[8..12], [a[last], b[last], u[0], u[1]]);
        let out = sum(&sum(&modes01, &modes23), &rest);
        let Some([wa, wb]) = self.weighting.as_ref().filter(|_| W) else {
            return (out, 0.0);
        };
        // The tree of `weighted` in [`super::weighting`]: a sum of 4 block terms.
        let (fa, fb) = (&a[FILTER_LANES], &b[FILTER_LANES]);
        let mut blocks = [0.0; 4];
        for (f, block) in blocks.iter_mut().enumerate() {
            *block = wa[f].mul_add(fa[f], wb[f] * fb[f]);
        }
        let own = (blocks[0] + blocks[1]) + (blocks[2] + blocks[3]);
        (out, own)
    }

    /// The grid loop: one step per grid interval, the aggregates and measures of the
    /// sample at its end. `inputs[i]` is the road input at the `i`-th grid point from the
    /// current one.
    ///
    /// The loop is compiled twice: for the baseline x86-64 (SSE2, two lanes, the fused
    /// multiply-adds in software) and with AVX2 and FMA (four lanes), chosen at run time.
    /// Both do the same IEEE operations in the same order on each lane (`f64::mul_add`
    /// is one exactly rounded operation either way, and Rust never contracts `a * b + c`
    /// on its own), so they give the same numbers bit for bit on every machine (tested).
    /// AVX-512 (eight lanes) was measured 1.8x slower than AVX2 on the development
    /// machine (before the loop used FMA).
    pub fn run(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        #[cfg(target_arch = "x86_64")]
        if super::simd::has_avx2_fma() {
            // SAFETY: calling a `target_feature` function is sound when the CPU has the
            // features, checked just above; `run_avx2` is otherwise the safe
            // `run_portable`, compiled for AVX2 and FMA.
            #[allow(unsafe_code)]
            unsafe {
                if self.weighting.is_some() {
                    self.run_avx2::<true>(run, inputs, loads)
                } else {
                    self.run_avx2::<false>(run, inputs, loads)
                }
            };
            return;
        }
        self.run_portable(run, inputs, loads);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_avx2<const W: bool>(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        self.run_lanes::<W>(run, inputs, loads);
    }

    /// [`FusedStep::run`] for the instruction set the crate is compiled for.
    pub(crate) fn run_portable(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        if self.weighting.is_some() {
            self.run_lanes::<true>(run, inputs, loads)
        } else {
            self.run_lanes::<false>(run, inputs, loads)
        }
    }

    /// The loop with (`W`) or without the filter.
    #[inline(always)]
    fn run_lanes<const W: bool>(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        let (agg, measures) = (&mut run.aggregates, &mut run.measures);
        // Coordinate `k` of block `m`: the vehicle's, then the filter's.
        let coordinate = |m: usize, k: usize| -> f64 {
            if m < STATES / 2 {
                run.grid_state[2 * m + k]
            } else {
                run.grid_filter[2 * (m - STATES / 2) + k]
            }
        };
        let lanes = |k: usize| -> Half {
            std::array::from_fn(|lane| block_at(lane, W).map_or(0.0, |m| coordinate(m, k)))
        };
        let (mut a, mut b) = (lanes(0), lanes(1));
        // The accumulators are updated a quarter of the outputs at a time, each on the
        // 4 lanes of one vector: the peaks and sums of squares on all 8 lanes, the
        // minimum and maximum on the first 4 (the seat acceleration is lane 0), `a_w`'s
        // own and the lift-off counts on the last 4 (`a_w` is lane 5, the tyre forces
        // 6 and 7). Lanes that are not read back cost nothing more than the vector.
        let mut peak = fuse(&agg.peak, 0.0, measures.tyre_peak);
        let mut squares = fuse(&agg.sum_of_squares, 0.0, measures.tyre_sum_of_squares);
        let mut weighted_peak = [measures.weighted_peak; 4];
        let mut weighted_squares = [measures.weighted_sum_of_squares; 4];
        let mut fourth_powers = [measures.weighted_sum_of_fourth_powers; 4];
        let mut lowest = [agg.min_acc_seat; 4];
        let mut highest = [agg.max_acc_seat; 4];
        let mut lift_off = [0; 4];
        // No load on the other lanes: `inf + x < 0` is false for every `x`.
        let lane_loads = [f64::INFINITY, f64::INFINITY, loads[0], loads[1]];
        for pair in inputs.windows(2) {
            self.step::<W>(&mut a, &mut b, pair[0]);
            let (out, own) = self.read::<W>(&a, &b, pair[1]);
            for i in 0..OUTPUTS {
                peak[i] = larger(peak[i], out[i].abs());
                squares[i] = out[i].mul_add(out[i], squares[i]);
            }
            for i in 0..4 {
                lowest[i] = smaller(lowest[i], out[i]);
                highest[i] = larger(highest[i], out[i]);
            }
            for i in 0..4 {
                let value = out[4 + i];
                lift_off[i] += u64::from(lane_loads[i] + value < 0.0);
                if W {
                    let weighted = own + value;
                    let square = weighted * weighted;
                    weighted_squares[i] += square;
                    fourth_powers[i] = square.mul_add(square, fourth_powers[i]);
                    weighted_peak[i] = larger(weighted_peak[i], weighted.abs());
                }
            }
        }
        let interleaved = |i: usize| {
            let lane = lane_of(i / 2, W);
            if i.is_multiple_of(2) {
                a[lane]
            } else {
                b[lane]
            }
        };
        run.grid_state = std::array::from_fn(interleaved);
        if W {
            run.grid_filter = std::array::from_fn(|i| interleaved(STATES + i));
        }
        agg.peak = std::array::from_fn(|i| peak[i]);
        agg.sum_of_squares = std::array::from_fn(|i| squares[i]);
        (agg.min_acc_seat, agg.max_acc_seat) = (lowest[0], highest[0]);
        agg.samples += inputs.len().saturating_sub(1) as u64;
        let upper = WEIGHTED - 4;
        measures.weighted_peak = weighted_peak[upper];
        measures.tyre_peak = [peak[WEIGHTED + 1], peak[WEIGHTED + 2]];
        measures.weighted_sum_of_squares = weighted_squares[upper];
        measures.tyre_sum_of_squares = [squares[WEIGHTED + 1], squares[WEIGHTED + 2]];
        measures.weighted_sum_of_fourth_powers = fourth_powers[upper];
        for axle in 0..2 {
            measures.lift_off_samples[axle] += lift_off[upper + 1 + axle];
        }
    }
}

/// `c_0 x + (c_1 y + (c_2 z + c_3 w))` of four columns, element-wise: [`dot4`] of
/// every output. A plain loop, not `array::from_fn`, which is not always inlined and
/// would leave its fused multiply-adds compiled without FMA.
///
/// [`dot4`]: super::dynamics::dot4
#[inline(always)]
fn group(c: &[Outputs], [x, y, z, w]: [f64; 4]) -> Outputs {
    let mut out = [0.0; OUTPUTS];
    for (i, out) in out.iter_mut().enumerate() {
        *out = c[0][i].mul_add(x, c[1][i].mul_add(y, c[2][i].mul_add(z, c[3][i] * w)));
    }
    out
}

#[inline(always)]
fn sum(x: &Outputs, y: &Outputs) -> Outputs {
    let mut sum = [0.0; OUTPUTS];
    for ((sum, x), y) in sum.iter_mut().zip(x).zip(y) {
        *sum = x + y;
    }
    sum
}

/// One value per lane: the five signals', `a_w`'s, the two tyre forces'.
fn fuse(signals: &[f64; SIGNALS], weighted: f64, tyres: [f64; 2]) -> Outputs {
    std::array::from_fn(|i| match i {
        i if i < SIGNALS => signals[i],
        WEIGHTED => weighted,
        i => tyres[i - WEIGHTED - 1],
    })
}

/// `a.max(b)` for a running peak `a` that is never NaN: the same value (a NaN `b` is
/// ignored by both), as one compare-and-select (`f64::max` also orders a NaN `a`).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// `a.min(b)` for a running minimum `a` that is never NaN, see [`larger`].
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}
