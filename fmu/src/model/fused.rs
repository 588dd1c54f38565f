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
use super::dynamics::{INPUTS, RoadInput, STATES, dot4};
use super::modal::{ModalParts, ModalStep};
use super::simd::{InstructionSet, Kind};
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
            a[i] = dot4([p[i], q[i], ja0[i], ja1[i]], [ai, bi, u[0], u[1]]);
            b[i] = dot4([s[i], r[i], jb0[i], jb1[i]], [bi, ai, u[0], u[1]]);
        }
    }

    /// The outputs at a grid point from its coordinates and road input, whole columns at
    /// a time in the tree of [`read_out`] (each output's three groups of four terms in
    /// [`dot4`]'s order), with the vehicle's part of `a_w` in its place, and the filter's
    /// own part of `a_w` (0 unless `W`).
    ///
    /// [`read_out`]: super::dynamics::read_out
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
    /// The loop exists three times: this portable one for the baseline x86-64 (SSE2,
    /// two lanes, the fused multiply-adds in software), written out for AVX2 and FMA
    /// ([`avx2`]: the 8 outputs and the first 8 coordinate lanes in two registers each),
    /// and for AVX-512 ([`avx512`]: in one register each), the widest the CPU has
    /// chosen at run time. (The portable loop compiled for AVX2, as it was before
    /// [`avx2`], took 16-17 ns a step on a Zen 3 host, with spills and 128-bit halves.)
    /// All do the same IEEE operations in the same order on each lane (`f64::mul_add`
    /// is one exactly rounded operation either way, and Rust never contracts `a * b + c`
    /// on its own), so they give the same numbers bit for bit on every machine (tested:
    /// the test runs every instruction set the CPU has, so the AVX-512 loop only on a
    /// CPU with AVX-512).
    pub fn run(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        self.run_on(InstructionSet::widest(), run, inputs, loads);
    }

    /// [`FusedStep::run`] compiled for `set`.
    pub(crate) fn run_on(
        &self,
        set: InstructionSet,
        run: &mut SimState,
        inputs: &[RoadInput],
        loads: [f64; 2],
    ) {
        let on = self.weighting.is_some();
        match set.kind() {
            // SAFETY: calling a `target_feature` function is sound when the CPU has its
            // features, which holding an `InstructionSet` of that kind guarantees;
            // both copies are otherwise safe code.
            #[cfg(target_arch = "x86_64")]
            Kind::Avx512 => {
                #[allow(unsafe_code)]
                unsafe {
                    if on {
                        avx512::run::<true>(self, run, inputs, loads)
                    } else {
                        avx512::run::<false>(self, run, inputs, loads)
                    }
                }
            }
            #[cfg(target_arch = "x86_64")]
            Kind::Avx2Fma => {
                #[allow(unsafe_code)]
                unsafe {
                    if on {
                        avx2::run::<true>(self, run, inputs, loads)
                    } else {
                        avx2::run::<false>(self, run, inputs, loads)
                    }
                }
            }
            Kind::Baseline => {
                if on {
                    self.run_lanes::<true>(run, inputs, loads)
                } else {
                    self.run_lanes::<false>(run, inputs, loads)
                }
            }
        }
    }

    /// The loop with (`W`) or without the filter.
    #[inline(always)]
    fn run_lanes<const W: bool>(&self, run: &mut SimState, inputs: &[RoadInput], loads: [f64; 2]) {
        let mut lanes = Lanes::load::<W>(run);
        let Lanes {
            a,
            b,
            peak,
            squares,
            weighted_peak,
            weighted_squares,
            fourth_powers,
            lowest,
            highest,
            lift_off,
        } = &mut lanes;
        // No load on the other lanes: `inf + x < 0` is false for every `x`.
        let lane_loads = [f64::INFINITY, f64::INFINITY, loads[0], loads[1]];
        for pair in inputs.windows(2) {
            self.step::<W>(a, b, pair[0]);
            let (out, own) = self.read::<W>(a, b, pair[1]);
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
        lanes.store::<W>(run, inputs.len().saturating_sub(1) as u64);
    }
}

/// The loop's state between two calls: the coordinates by lane and the accumulators.
/// The accumulators are updated a quarter of the outputs at a time, each on the 4 lanes
/// of one vector: the peaks and sums of squares on all 8 lanes, the minimum and maximum
/// on the first 4 (the seat acceleration is lane 0), `a_w`'s own and the lift-off
/// counts on the last 4 (`a_w` is lane 5, the tyre forces 6 and 7). Lanes that are not
/// read back cost nothing more than the vector.
struct Lanes {
    a: Half,
    b: Half,
    peak: Outputs,
    squares: Outputs,
    weighted_peak: [f64; 4],
    weighted_squares: [f64; 4],
    fourth_powers: [f64; 4],
    lowest: [f64; 4],
    highest: [f64; 4],
    lift_off: [u64; 4],
}

/// Where `a_w`'s accumulators are in the last 4 lanes.
const UPPER: usize = WEIGHTED - 4;

impl Lanes {
    /// The coordinates and accumulators of `run`, laid out by lane.
    #[inline(always)]
    fn load<const W: bool>(run: &SimState) -> Self {
        let (agg, measures) = (&run.aggregates, &run.measures);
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
        Lanes {
            a: lanes(0),
            b: lanes(1),
            peak: fuse(&agg.peak, 0.0, measures.tyre_peak),
            squares: fuse(&agg.sum_of_squares, 0.0, measures.tyre_sum_of_squares),
            weighted_peak: [measures.weighted_peak; 4],
            weighted_squares: [measures.weighted_sum_of_squares; 4],
            fourth_powers: [measures.weighted_sum_of_fourth_powers; 4],
            lowest: [agg.min_acc_seat; 4],
            highest: [agg.max_acc_seat; 4],
            lift_off: [0; 4],
        }
    }

    /// Back into `run`, after `samples` more grid samples.
    #[inline(always)]
    fn store<const W: bool>(&self, run: &mut SimState, samples: u64) {
        let (agg, measures) = (&mut run.aggregates, &mut run.measures);
        let interleaved = |i: usize| {
            let lane = lane_of(i / 2, W);
            if i.is_multiple_of(2) {
                self.a[lane]
            } else {
                self.b[lane]
            }
        };
        run.grid_state = std::array::from_fn(interleaved);
        if W {
            run.grid_filter = std::array::from_fn(|i| interleaved(STATES + i));
        }
        agg.peak = std::array::from_fn(|i| self.peak[i]);
        agg.sum_of_squares = std::array::from_fn(|i| self.squares[i]);
        (agg.min_acc_seat, agg.max_acc_seat) = (self.lowest[0], self.highest[0]);
        agg.samples += samples;
        measures.weighted_peak = self.weighted_peak[UPPER];
        measures.tyre_peak = [self.peak[WEIGHTED + 1], self.peak[WEIGHTED + 2]];
        measures.weighted_sum_of_squares = self.weighted_squares[UPPER];
        measures.tyre_sum_of_squares = [self.squares[WEIGHTED + 1], self.squares[WEIGHTED + 2]];
        measures.weighted_sum_of_fourth_powers = self.fourth_powers[UPPER];
        for axle in 0..2 {
            measures.lift_off_samples[axle] += self.lift_off[UPPER + 1 + axle];
        }
    }
}

/// `c_0 x + (c_1 y + (c_2 z + c_3 w))` of four columns, element-wise: [`dot4`] of
/// every output. A plain loop, not `array::from_fn`, which is not always inlined and
/// would leave its fused multiply-adds compiled without FMA.
#[inline(always)]
fn group(c: &[Outputs], [x, y, z, w]: [f64; 4]) -> Outputs {
    let mut out = [0.0; OUTPUTS];
    for (i, out) in out.iter_mut().enumerate() {
        *out = dot4([c[0][i], c[1][i], c[2][i], c[3][i]], [x, y, z, w]);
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

/// The loop on 8 lanes of AVX-512: the coordinates' first 8 lanes in one register (the
/// vehicle's 5 blocks without the filter; its first 4 and the filter's 4 with it), the
/// 8 outputs in one register, so that a read-out column is one fused multiply-add. The
/// same operations in the same order on each lane as [`FusedStep::run_lanes`], hence
/// the same numbers bit for bit (tested against the portable loop).
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::avx2::{Block, filter_part, load4, store2, store4};
    use super::{
        FusedStep, Half, LANES, Lanes, OUTPUTS, RoadInput, SimState, WEIGHTED, last_vehicle_lane,
    };
    use std::arch::x86_64::{
        __m256d, __m512d, _CMP_LT_OQ, _mm_set_pd, _mm256_add_pd, _mm256_and_pd,
        _mm256_castsi256_pd, _mm256_fmadd_pd, _mm256_max_pd, _mm256_mul_pd, _mm256_set1_epi64x,
        _mm512_abs_pd, _mm512_add_pd, _mm512_cmp_pd_mask, _mm512_extractf64x4_pd, _mm512_fmadd_pd,
        _mm512_loadu_pd, _mm512_mask_add_epi64, _mm512_max_pd, _mm512_min_pd, _mm512_mul_pd,
        _mm512_set1_epi64, _mm512_set1_pd, _mm512_setzero_pd, _mm512_setzero_si512,
        _mm512_storeu_epi64, _mm512_storeu_pd,
    };

    /// `a_w`'s accumulators on 4 lanes (lane `UPPER` is read back): its peak, its sum
    /// of squares and its sum of fourth powers.
    type Weighted = [__m256d; 3];

    #[inline(always)]
    fn load_weighted(lanes: &Lanes) -> Weighted {
        [
            load4(&lanes.weighted_peak),
            load4(&lanes.weighted_squares),
            load4(&lanes.fourth_powers),
        ]
    }

    #[inline(always)]
    fn store_weighted([peak, squares, fourth_powers]: &Weighted, lanes: &mut Lanes) {
        store4(*peak, &mut lanes.weighted_peak);
        store4(*squares, &mut lanes.weighted_squares);
        store4(*fourth_powers, &mut lanes.fourth_powers);
    }

    /// `a_w = own + out` on the upper 4 outputs `upper`, with the filter's own part
    /// from `t = wa a + wb b` on the filter's lanes ([`filter_part`]), into `weighted`.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn accumulate_weighted(t: __m256d, upper: __m256d, weighted: &mut Weighted) {
        let [peak, squares, fourth_powers] = weighted;
        let magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        let value = _mm256_add_pd(filter_part(t), upper);
        let square = _mm256_mul_pd(value, value);
        *squares = _mm256_add_pd(*squares, square);
        *fourth_powers = _mm256_fmadd_pd(square, square, *fourth_powers);
        *peak = _mm256_max_pd(_mm256_and_pd(value, magnitude), *peak);
    }

    /// 8 lanes from an array.
    #[inline(always)]
    fn load8(x: &[f64; 8]) -> __m512d {
        // SAFETY: `x` is 8 readable f64s; the load is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm512_loadu_pd(x.as_ptr())
        }
    }

    #[inline(always)]
    fn store8(v: __m512d) -> [f64; 8] {
        let mut x = [0.0; 8];
        // SAFETY: `x` is 8 writable f64s; the store is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm512_storeu_pd(x.as_mut_ptr(), v)
        };
        x
    }

    fn low8(h: &Half) -> [f64; 8] {
        std::array::from_fn(|i| h[i])
    }

    /// [`FusedStep::run`] on AVX-512.
    ///
    /// # Safety
    /// The CPU must have AVX-512 F, DQ and VL, AVX2 and FMA
    /// (an [`InstructionSet`](super::super::simd::InstructionSet) of that kind).
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
    #[allow(unsafe_code)]
    pub(super) unsafe fn run<const W: bool>(
        fused: &FusedStep,
        run: &mut SimState,
        inputs: &[RoadInput],
        loads: [f64; 2],
    ) {
        const { assert!(LANES == 12 && OUTPUTS == 8) };
        let mut lanes = Lanes::load::<W>(run);
        let (p, q, r, s) = (
            load8(&low8(&fused.p)),
            load8(&low8(&fused.q)),
            load8(&low8(&fused.r)),
            load8(&low8(&fused.s)),
        );
        let j = fused.input.each_ref().map(|h| load8(&low8(h)));
        // Lane 8 (the vehicle's last block, with the filter on) as one 2-lane register.
        let last_lane = last_vehicle_lane(true);
        let block = Block::new(fused, last_lane);
        let c: [__m512d; 12] = std::array::from_fn(|k| load8(&fused.outputs[k]));
        let mut a = load8(&low8(&lanes.a));
        let mut b = load8(&low8(&lanes.b));
        let mut ab2 = _mm_set_pd(lanes.b[last_lane], lanes.a[last_lane]);
        let mut peak = load8(&lanes.peak);
        let mut squares = load8(&lanes.squares);
        let mut lowest = _mm512_set1_pd(lanes.lowest[0]);
        let mut highest = _mm512_set1_pd(lanes.highest[0]);
        // No load on the other lanes: `inf + x < 0` is false for every `x`.
        let mut lane_loads = [f64::INFINITY; OUTPUTS];
        lane_loads[WEIGHTED + 1..].copy_from_slice(&loads);
        let lane_loads = load8(&lane_loads);
        let (mut lift_off, one) = (_mm512_setzero_si512(), _mm512_set1_epi64(1));
        // `a_w`'s accumulators on the 4 upper output lanes, as in `run_lanes` (lane
        // `UPPER` is read back); its weights on the filter's lanes 4..8 of `a` and `b`.
        let mut weighted = load_weighted(&lanes);
        let (wa, wb) = match &fused.weighting {
            Some([wa, wb]) => (*wa, *wb),
            None => ([0.0; 4], [0.0; 4]),
        };
        let on_filter_lanes = |w: [f64; 4]| {
            load8(&std::array::from_fn(
                |i| if i >= 4 { w[i - 4] } else { 0.0 },
            ))
        };
        let (wa, wb) = (on_filter_lanes(wa), on_filter_lanes(wb));
        let last = last_vehicle_lane(W);
        for pair in inputs.windows(2) {
            let (u0, u1) = (_mm512_set1_pd(pair[0][0]), _mm512_set1_pd(pair[0][1]));
            let (a0, b0) = (a, b);
            a = _mm512_fmadd_pd(
                p,
                a0,
                _mm512_fmadd_pd(q, b0, _mm512_fmadd_pd(j[0], u0, _mm512_mul_pd(j[1], u1))),
            );
            b = _mm512_fmadd_pd(
                s,
                b0,
                _mm512_fmadd_pd(r, a0, _mm512_fmadd_pd(j[2], u0, _mm512_mul_pd(j[3], u1))),
            );
            if W {
                // The vehicle's last block, in lane 8.
                ab2 = block.step(ab2, pair[0]);
            }
            // Through memory on purpose: each read-out coordinate is then broadcast by a
            // load (`vbroadcastsd` from memory, on the load ports) instead of a shuffle
            // of the register (port 5, which the arithmetic needs).
            let (za, zb) = (store8(a), store8(b));
            let (za, zb) = (std::hint::black_box(&za), std::hint::black_box(&zb));
            let (la, lb) = if W {
                let block = std::hint::black_box(store2(ab2));
                (block[0], block[1])
            } else {
                (za[last], zb[last])
            };
            // Columns `k..k + 4` times four coordinates, in `dot4`'s order.
            let group = |k: usize, [x0, x1, x2, x3]: [f64; 4]| {
                let [x0, x1, x2, x3] = [x0, x1, x2, x3].map(|x| _mm512_set1_pd(x));
                _mm512_fmadd_pd(
                    c[k],
                    x0,
                    _mm512_fmadd_pd(
                        c[k + 1],
                        x1,
                        _mm512_fmadd_pd(c[k + 2], x2, _mm512_mul_pd(c[k + 3], x3)),
                    ),
                )
            };
            let g0 = group(0, [za[0], zb[0], za[1], zb[1]]);
            let g1 = group(4, [za[2], zb[2], za[3], zb[3]]);
            let g2 = group(8, [la, lb, pair[1][0], pair[1][1]]);
            let out = _mm512_add_pd(_mm512_add_pd(g0, g1), g2);
            // `larger(peak, |out|)` is `|out| > peak ? |out| : peak`, which is `max(|out|, peak)`.
            peak = _mm512_max_pd(_mm512_abs_pd(out), peak);
            squares = _mm512_fmadd_pd(out, out, squares);
            lowest = _mm512_min_pd(out, lowest);
            highest = _mm512_max_pd(out, highest);
            let lifted = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(
                _mm512_add_pd(lane_loads, out),
                _mm512_setzero_pd(),
            );
            lift_off = _mm512_mask_add_epi64(lift_off, lifted, lift_off, one);
            if W {
                let t = _mm512_fmadd_pd(wa, a, _mm512_mul_pd(wb, b));
                let upper = _mm512_extractf64x4_pd::<1>(out);
                accumulate_weighted(_mm512_extractf64x4_pd::<1>(t), upper, &mut weighted);
            }
        }
        let (za, zb) = (store8(a), store8(b));
        lanes.a[..8].copy_from_slice(&za);
        lanes.b[..8].copy_from_slice(&zb);
        [lanes.a[last_lane], lanes.b[last_lane]] = store2(ab2);
        lanes.peak = store8(peak);
        lanes.squares = store8(squares);
        lanes.lowest[0] = store8(lowest)[0];
        lanes.highest[0] = store8(highest)[0];
        let mut counts = [0_u64; 8];
        // SAFETY: `counts` is 8 writable u64s; the store is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm512_storeu_epi64(counts.as_mut_ptr().cast(), lift_off)
        };
        lanes.lift_off.copy_from_slice(&counts[4..]);
        store_weighted(&weighted, &mut lanes);
        lanes.store::<W>(run, inputs.len().saturating_sub(1) as u64);
    }
}

/// The loop on 8 lanes of AVX2 as two 4-lane registers each: the coordinates' first 8
/// lanes (as in [`avx512`]) and the 8 outputs, so that a read-out column is two fused
/// multiply-adds. Every lane does the operations of [`FusedStep::run_lanes`] in the same
/// order, hence the same numbers bit for bit (tested against the portable loop). The
/// vehicle's last block is one 2-lane register with or without the filter, so without
/// it the upper half of the coordinates is not stepped; the accumulators read back from
/// one half only (the seat acceleration's minimum and maximum, the lift-off counts) are
/// updated on that half alone. The read-out's coordinates are broadcast from their
/// registers: on a Zen 3 host that took 10.6 ns a step against 12.2 ns with broadcasts
/// from memory (as [`avx512`] does for Intel's port 5), minimum of 5 alternated runs of
/// `eval_bench 200 3` with the filter off.
///
/// With the filter, `a_w` takes the place of its vehicle part in output lane 5 (which
/// is never read back), so that its peak is kept in the outputs' peak register and its
/// sum of squares in lane 5 of theirs (blended in: `a_w`'s is a sum of rounded squares,
/// the others' fused multiply-adds): two fewer registers than accumulators of their own,
/// hence fewer spills. On a Zen 3 host that took the filter-on step from 14.0 to
/// 13.4 ns (ASLR off, the stack shifted by 0, 16, 32 and 48 bytes, the mean of the
/// shifts' minima over 4 runs of `eval_bench 300 3` each).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{
        FusedStep, Half, LANES, Lanes, OUTPUTS, RoadInput, SimState, UPPER, WEIGHTED,
        last_vehicle_lane,
    };
    use std::arch::x86_64::{
        __m128d, __m256d, _CMP_LT_OQ, _mm_fmadd_pd, _mm_mul_pd, _mm_permute_pd, _mm_set_pd,
        _mm_set1_pd, _mm_storeu_pd, _mm256_add_pd, _mm256_and_pd, _mm256_blend_pd,
        _mm256_castpd_si256, _mm256_castpd128_pd256, _mm256_castsi256_pd, _mm256_cmp_pd,
        _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_max_pd, _mm256_min_pd, _mm256_mul_pd,
        _mm256_permute_pd, _mm256_permute2f128_pd, _mm256_permute4x64_pd, _mm256_set1_epi64x,
        _mm256_set1_pd, _mm256_setzero_pd, _mm256_setzero_si256, _mm256_storeu_pd,
        _mm256_storeu_si256, _mm256_sub_epi64,
    };

    /// 8 lanes as two registers, lanes 0..4 then 4..8.
    type V8 = [__m256d; 2];

    /// One block's coordinates as one 2-lane register `[a, b]`:
    /// `[a, b]' = [p, s] [a, b] + ([q, r] [b, a] + ([j0, j2] u0 + [j1, j3] u1))`, each
    /// lane in `dot4`'s order, as the 4- and 8-lane updates.
    pub(super) struct Block {
        own: __m128d,
        cross: __m128d,
        input: [__m128d; 2],
    }

    impl Block {
        /// The block in `lane` of `fused`.
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        pub(super) fn new(fused: &FusedStep, lane: usize) -> Self {
            let two = |x: f64, y: f64| _mm_set_pd(y, x);
            Block {
                own: two(fused.p[lane], fused.s[lane]),
                cross: two(fused.q[lane], fused.r[lane]),
                input: [
                    two(fused.input[0][lane], fused.input[2][lane]),
                    two(fused.input[1][lane], fused.input[3][lane]),
                ],
            }
        }

        /// `[a, b]` one step on, with the road input `u` at its start.
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        pub(super) fn step(&self, ab: __m128d, u: RoadInput) -> __m128d {
            let (u0, u1) = (_mm_set1_pd(u[0]), _mm_set1_pd(u[1]));
            let inputs = _mm_fmadd_pd(self.input[0], u0, _mm_mul_pd(self.input[1], u1));
            let swapped = _mm_permute_pd::<0b01>(ab);
            _mm_fmadd_pd(self.own, ab, _mm_fmadd_pd(self.cross, swapped, inputs))
        }
    }

    /// The filter's own part `(t4 + t5) + (t6 + t7)` of `a_w`, from `t = wa a + wb b`
    /// on the filter's 4 lanes, in every lane (addition commutes exactly, so each lane's
    /// sum is that one): the tree of `weighted` in [`super::super::weighting`].
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) fn filter_part(t: __m256d) -> __m256d {
        let pairs = _mm256_add_pd(t, _mm256_permute_pd::<0b0101>(t));
        _mm256_add_pd(pairs, _mm256_permute2f128_pd::<0x01>(pairs, pairs))
    }

    #[inline(always)]
    pub(super) fn load4(x: &[f64]) -> __m256d {
        assert!(x.len() >= 4);
        // SAFETY: `x` has at least 4 readable f64s (checked); the load is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm256_loadu_pd(x.as_ptr())
        }
    }

    #[inline(always)]
    pub(super) fn store4(v: __m256d, x: &mut [f64]) {
        assert!(x.len() >= 4);
        // SAFETY: `x` has at least 4 writable f64s (checked); the store is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm256_storeu_pd(x.as_mut_ptr(), v)
        };
    }

    #[inline(always)]
    fn load8(x: &[f64]) -> V8 {
        [load4(&x[..4]), load4(&x[4..8])]
    }

    #[inline(always)]
    fn store8(v: V8) -> [f64; 8] {
        let mut x = [0.0; 8];
        store4(v[0], &mut x[..4]);
        store4(v[1], &mut x[4..]);
        x
    }

    #[inline(always)]
    pub(super) fn store2(v: __m128d) -> [f64; 2] {
        let mut x = [0.0; 2];
        // SAFETY: `x` is 2 writable f64s; the store is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm_storeu_pd(x.as_mut_ptr(), v)
        };
        x
    }

    /// [`FusedStep::run`] on AVX2 and FMA.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA (an
    /// [`InstructionSet`](super::super::simd::InstructionSet) of that kind or wider).
    #[target_feature(enable = "avx2,fma")]
    #[allow(unsafe_code)]
    pub(super) unsafe fn run<const W: bool>(
        fused: &FusedStep,
        run: &mut SimState,
        inputs: &[RoadInput],
        loads: [f64; 2],
    ) {
        const { assert!(LANES == 12 && OUTPUTS == 8) };
        super::super::simd::align_frame();
        let fmadd = |x: V8, y: V8, z: V8| {
            [
                _mm256_fmadd_pd(x[0], y[0], z[0]),
                _mm256_fmadd_pd(x[1], y[1], z[1]),
            ]
        };
        let mul = |x: V8, y: V8| [_mm256_mul_pd(x[0], y[0]), _mm256_mul_pd(x[1], y[1])];
        let add = |x: V8, y: V8| [_mm256_add_pd(x[0], y[0]), _mm256_add_pd(x[1], y[1])];
        let splat = |x: f64| [_mm256_set1_pd(x); 2];
        let mut lanes = Lanes::load::<W>(run);
        let half = |h: &Half| load8(&h[..8]);
        let (p, q, r, s) = (
            half(&fused.p),
            half(&fused.q),
            half(&fused.r),
            half(&fused.s),
        );
        let j = fused.input.each_ref().map(half);
        // The vehicle's last block (lane 8 with the filter on, lane 4 without it) as one
        // 2-lane register `[a, b]`, as lane 8 in [`super::avx512`]: without the filter
        // the upper half of the lanes is then not stepped at all.
        let last_lane = last_vehicle_lane(W);
        let block = Block::new(fused, last_lane);
        let c: [V8; 12] = std::array::from_fn(|k| load8(&fused.outputs[k]));
        let mut a = half(&lanes.a);
        let mut b = half(&lanes.b);
        let mut ab2 = _mm_set_pd(lanes.b[last_lane], lanes.a[last_lane]);
        // With the filter, `a_w`'s peak and sum of squares in its own output lane (5),
        // whose vehicle part is never read back.
        let (mut peak, mut squares) = (lanes.peak, lanes.squares);
        if W {
            peak[WEIGHTED] = lanes.weighted_peak[UPPER];
            squares[WEIGHTED] = lanes.weighted_squares[UPPER];
        }
        let (mut peak, mut squares) = (load8(&peak), load8(&squares));
        let mut fourth_powers = _mm256_set1_pd(lanes.fourth_powers[UPPER]);
        // The seat acceleration's extremes on the lower half (lane 0 is read back).
        let mut lowest = _mm256_set1_pd(lanes.lowest[0]);
        let mut highest = _mm256_set1_pd(lanes.highest[0]);
        // The tyre forces' lift-off counts on the upper half (lanes 6 and 7), the other
        // lanes with no load: `inf + x < 0` is false for every `x`.
        let mut upper_loads = [f64::INFINITY; 4];
        upper_loads[WEIGHTED + 1 - 4..].copy_from_slice(&loads);
        let upper_loads = load4(&upper_loads);
        // A lane of the comparison's mask is all ones, -1: subtracting it counts.
        let mut lift_off = _mm256_setzero_si256();
        let (wa, wb) = match &fused.weighting {
            Some([wa, wb]) => (load4(wa), load4(wb)),
            None => (_mm256_setzero_pd(), _mm256_setzero_pd()),
        };
        // `|x|`: the sign bit cleared.
        let magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX));
        for pair in inputs.windows(2) {
            let (u0, u1) = (splat(pair[0][0]), splat(pair[0][1]));
            let (a0, b0) = (a, b);
            let halves = if W { 2 } else { 1 };
            for k in 0..halves {
                let (u0, u1) = (u0[k], u1[k]);
                let (a0, b0) = (a0[k], b0[k]);
                let step = |own: V8, cross: V8, [j0, j1]: [&V8; 2], x: __m256d, y: __m256d| {
                    let inputs = _mm256_fmadd_pd(j0[k], u0, _mm256_mul_pd(j1[k], u1));
                    _mm256_fmadd_pd(own[k], x, _mm256_fmadd_pd(cross[k], y, inputs))
                };
                a[k] = step(p, q, [&j[0], &j[1]], a0, b0);
                b[k] = step(s, r, [&j[2], &j[3]], b0, a0);
            }
            // The vehicle's last block.
            ab2 = block.step(ab2, pair[0]);
            // Each read-out coordinate broadcast from its register.
            let lane = |v: __m256d, k: i32| -> V8 {
                let x = match k {
                    0 => _mm256_permute4x64_pd::<0x00>(v),
                    1 => _mm256_permute4x64_pd::<0x55>(v),
                    2 => _mm256_permute4x64_pd::<0xaa>(v),
                    _ => _mm256_permute4x64_pd::<0xff>(v),
                };
                [x; 2]
            };
            let wide = _mm256_castpd128_pd256(ab2);
            // Columns `k..k + 4` times four coordinates, in `dot4`'s order.
            let group = |k: usize, [x0, x1, x2, x3]: [V8; 4]| {
                fmadd(
                    c[k],
                    x0,
                    fmadd(c[k + 1], x1, fmadd(c[k + 2], x2, mul(c[k + 3], x3))),
                )
            };
            let g0 = group(
                0,
                [lane(a[0], 0), lane(b[0], 0), lane(a[0], 1), lane(b[0], 1)],
            );
            let g1 = group(
                4,
                [lane(a[0], 2), lane(b[0], 2), lane(a[0], 3), lane(b[0], 3)],
            );
            let g2 = group(
                8,
                [
                    lane(wide, 0),
                    lane(wide, 1),
                    splat(pair[1][0]),
                    splat(pair[1][1]),
                ],
            );
            let mut out = add(add(g0, g1), g2);
            // `a_w = own + out_5` in lane 5 and `out + 0` in the others, which changes no
            // bit that is read: `x + 0` is `x` but for `-0`, which becomes `+0`, with the
            // same magnitude, square and sign test.
            let aw_square = if W {
                let t = _mm256_fmadd_pd(wa, a[1], _mm256_mul_pd(wb, b[1]));
                let own = _mm256_blend_pd::<0b0010>(_mm256_setzero_pd(), filter_part(t));
                out[1] = _mm256_add_pd(own, out[1]);
                let square = _mm256_mul_pd(out[1], out[1]);
                fourth_powers = _mm256_fmadd_pd(square, square, fourth_powers);
                square
            } else {
                _mm256_setzero_pd()
            };
            // `larger(peak, |out|)` is `|out| > peak ? |out| : peak`, `max(|out|, peak)`.
            for k in 0..2 {
                peak[k] = _mm256_max_pd(_mm256_and_pd(out[k], magnitude), peak[k]);
            }
            squares[0] = _mm256_fmadd_pd(out[0], out[0], squares[0]);
            let upper = _mm256_fmadd_pd(out[1], out[1], squares[1]);
            // `a_w`'s sum of squares adds its rounded square, as `run_lanes` does.
            squares[1] = if W {
                _mm256_blend_pd::<0b0010>(upper, _mm256_add_pd(squares[1], aw_square))
            } else {
                upper
            };
            lowest = _mm256_min_pd(out[0], lowest);
            highest = _mm256_max_pd(out[0], highest);
            let lifted = _mm256_cmp_pd::<_CMP_LT_OQ>(
                _mm256_add_pd(upper_loads, out[1]),
                _mm256_setzero_pd(),
            );
            lift_off = _mm256_sub_epi64(lift_off, _mm256_castpd_si256(lifted));
        }
        let (za, zb) = (store8(a), store8(b));
        lanes.a[..8].copy_from_slice(&za);
        lanes.b[..8].copy_from_slice(&zb);
        [lanes.a[last_lane], lanes.b[last_lane]] = store2(ab2);
        lanes.peak = store8(peak);
        lanes.squares = store8(squares);
        if W {
            lanes.weighted_peak[UPPER] = lanes.peak[WEIGHTED];
            lanes.weighted_squares[UPPER] = lanes.squares[WEIGHTED];
            store4(fourth_powers, &mut lanes.fourth_powers);
        }
        let mut extreme = [0.0; 4];
        store4(lowest, &mut extreme);
        lanes.lowest[0] = extreme[0];
        store4(highest, &mut extreme);
        lanes.highest[0] = extreme[0];
        // SAFETY: `lanes.lift_off` is 4 writable u64s; the store is unaligned.
        #[allow(unsafe_code)]
        unsafe {
            _mm256_storeu_si256(lanes.lift_off.as_mut_ptr().cast(), lift_off)
        };
        lanes.store::<W>(run, inputs.len().saturating_sub(1) as u64);
    }
}
