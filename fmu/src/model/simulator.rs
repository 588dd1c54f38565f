//! The simulator: the trajectory on the internal grid, communication steps of any
//! length on top of it, and the caches that make repeated runs cheap.
//!
//! The trajectory and the aggregates live on the absolute grid
//! `t_k = start_time + k h_internal` only, so they do not depend on how the master cuts
//! time into communication steps. A communication point between two grid points gets
//! its outputs by exact propagation from the last grid point over the fraction of a
//! step, which does not feed back into the grid trajectory. A communication point
//! within `GRID_SNAP` internal steps of a grid point counts as that grid point, so
//! times accumulated by a master in floating point land on the grid.
//!
//! Memory does not depend on the time, the step length or the run length: a step runs
//! in chunks of at most [`MAX_GRID_REQUEST`] grid points, and the road caches of
//! [`super::road`] are bounded windows (about 10 MB in all).
//!
//! The grid recurrence runs in the modal form of [`super::modal`] when the design's
//! modes are well conditioned (every design of the MODEL.md §1.4 box is), in the dense form
//! otherwise; the fractional steps always use the dense form. With the modal form and the
//! decoupled filter (the common case) the grid loop is that of [`super::fused`], which
//! gives the generic loop's numbers bit for bit.
//!
//! The W_k filter of [`super::weighting`] and the measures of [`super::measures`] run
//! alongside, in the same pass over the grid: they read the vehicle's coordinates and
//! never feed back into them, so the vehicle's recurrence and its outputs are those of
//! the code without them, bit for bit.

use super::aggregates::{Aggregates, SIGNALS};
use super::dynamics::{
    Discretisation, INPUTS, InputMatrix, MechanicalMatrices, OutputMap, RoadInput, STATES, State,
    SystemMatrix, read_out,
};
use super::fused::FusedStep;
use super::measures::{Measures, static_wheel_loads};
use super::modal::ModalStep;
use super::road::{MAX_GRID_REQUEST, RoadCache, front_wheel_position, speed};
use super::simd::{InstructionSet, Kind};
use super::weighting::{
    DecoupledFilter, FILTER_STATES, FilterState, FilterStep, weighted_acceleration,
    weighting_output_row,
};
use super::{ExternalRoad, ModelError, Outputs, Parameters, RoadType, SimState};
use std::collections::VecDeque;

/// `awk_seat`, `vdv_seat` and `crest_seat` with the weighting switched off.
const NOT_WEIGHTED: (f64, f64, f64) = (f64::NAN, f64::NAN, f64::NAN);

/// Distance to a grid point, in internal steps, below which a time is on that point.
const GRID_SNAP: f64 = 1e-7;
/// Fractions of a step are rounded to multiples of `2^-FRACTION_BITS` (below the time
/// resolution of an f64 at a few seconds for the default step), so masters that
/// repeat a step pattern reuse the cached fractional discretisations.
const FRACTION_BITS: i32 = 40;
/// How many fractional discretisations are kept.
const FRACTION_CACHE: usize = 4;
/// How many discretisations of other parameter sets are kept besides the current one,
/// the least recently used dropped first (about 6 KiB each, 17 KiB once fractional steps
/// fill their cache; under 1 MiB in all): a Monte Carlo runs
/// every design on one road before the next, so each instance cycles through the designs.
/// One more than the 31 designs kept besides the current one, for the defaults' that
/// [`Simulator::reset`] (`fmi2Reset`) returns to.
pub(crate) const DYNAMICS_KEPT: usize = 32;
/// Upper limit of the grid index. The index of a time is computed as
/// `(time - start_time) / h_internal`, with a relative rounding error of about 1e-16:
/// at 1e8 steps that is 1e-8 steps, still ten times below [`GRID_SNAP`], so a
/// communication time lands on the grid point it names.
const MAX_GRID_POINTS: f64 = 1e8;
/// Upper limit of `max |A_ij| h_internal` (about 5 for the default vehicle of MODEL.md §1).
const MAX_RATE_PER_STEP: f64 = 1e6;
/// Upper limit of the random road's extent, in road points from `x = 0`. Memory does not
/// depend on it (see [`super::road`]), but time does: the Ornstein-Uhlenbeck recursion
/// has no random access, so reaching point `n` costs `n` draws (about 1 s per 1e8).
const MAX_ROAD_POINTS: f64 = 1e8;

/// The discretisation of one parameter set, with the fractional steps met so far.
#[derive(Clone, Debug)]
struct Dynamics {
    key: [u64; 18],
    a: SystemMatrix,
    b: InputMatrix,
    outputs: OutputMap,
    /// The grid recurrence: modal when the modes are well conditioned, else dense.
    recurrence: Recurrence,
    /// The modal recurrence and the decoupled filter as one loop, when both are there.
    fused: Option<FusedStep>,
    /// The W_k filter and the tyre forces, read from the coordinates of the recurrence
    /// in use (modal when `modal` is there, physical otherwise).
    measures: MeasureMaps,
    /// The seat-acceleration row and the W_k output row.
    seat: State,
    weighting_row: FilterState,
    /// Static wheel loads, N.
    static_loads: [f64; 2],
    /// `(fraction in units of 2^-FRACTION_BITS steps, discretisation, filter update)`,
    /// newest last; no filter update with the weighting off.
    fractional: Vec<(u64, Discretisation, Option<FilterStep>)>,
}

/// The grid recurrence in one of its forms. The modal form is built from the
/// eigen-decomposition alone; the dense discretisation (a 14x14 exponential) is computed
/// only for the fall-back.
#[derive(Clone, Debug)]
// The common variant is the large one, and `Dynamics` is boxed already.
#[allow(clippy::large_enum_variant)]
enum Recurrence {
    Modal(ModalStep),
    Dense(Discretisation),
}

/// How the filter and the dynamic tyre forces follow from the recurrence's coordinates
/// `z` and the road input `u`.
#[derive(Clone, Debug)]
struct MeasureMaps {
    filter: FilterForm,
    readout: Readout,
}

/// The W_k filter in the form the grid loop steps.
#[derive(Clone, Debug)]
enum FilterForm {
    /// Driven by the road only, next to the modal recurrence; its state is its own
    /// shifted modal coordinates.
    Decoupled(Box<DecoupledFilter>),
    /// Driven by the recurrence's coordinates at the start of each step; its state is
    /// the physical filter state. With the dense recurrence, and with the modal one
    /// when a vehicle mode is too close to a filter mode.
    Coupled(Box<FilterStep>),
    /// Switched off (`iso_weighting = false`): no filter states in the grid loop, its
    /// coordinates stay 0.
    Off,
}

/// The signals of the measures that are linear in `(z, u)`, column-wise like the modal
/// signals (the row loop vectorises): the vehicle's part of `a_w` (zero unless the
/// filter is decoupled) and the dynamic tyre forces `k_p (z_p - z_wheel)`, N.
#[derive(Clone, Debug)]
struct Readout {
    columns: [[f64; 4]; STATES + INPUTS],
}

impl Readout {
    /// `[vehicle part of a_w, front tyre force, rear tyre force, 0]`.
    #[inline(always)]
    fn read(&self, z: &State, u: RoadInput) -> [f64; 4] {
        let c = &self.columns;
        std::array::from_fn(|i| read_out(|j| c[j][i], z, u))
    }

    /// The tyre forces `k_pi (u_i - x[3 + i])` of the physical state.
    fn physical(p: &Parameters) -> Self {
        let mut columns = [[0.0; 4]; STATES + INPUTS];
        for (axle, k_p) in [p.k_p1, p.k_p2].into_iter().enumerate() {
            columns[3 + axle][1 + axle] = -k_p;
            columns[STATES + axle][1 + axle] = k_p;
        }
        Readout { columns }
    }

    /// The same read from modal coordinates, `x = W eta + G1 u`.
    fn in_modal_coordinates(&self, modes: &SystemMatrix, g1: &InputMatrix) -> Self {
        let physical = &self.columns;
        let mut columns = [[0.0; 4]; STATES + INPUTS];
        for (j, column) in columns.iter_mut().enumerate() {
            for (i, entry) in column.iter_mut().enumerate() {
                *entry = if j < STATES {
                    (0..STATES).map(|k| physical[k][i] * modes[(k, j)]).sum()
                } else {
                    physical[j][i]
                        + (0..STATES)
                            .map(|k| physical[k][i] * g1[(k, j - STATES)])
                            .sum::<f64>()
                };
            }
        }
        Readout { columns }
    }
}

impl MeasureMaps {
    /// For the recurrence in use: `modal` if given, the physical state otherwise. The
    /// 22x22 exponential of the coupled form is computed only when that form is used.
    fn new(
        (a, b, seat): (&SystemMatrix, &InputMatrix, &State),
        p: &Parameters,
        modal: Option<&ModalStep>,
    ) -> Self {
        let h = p.h_internal;
        let physical = Readout::physical(p);
        if !p.iso_weighting {
            let readout = match modal {
                Some(modal) => physical.in_modal_coordinates(modal.modes(), modal.g1()),
                None => physical,
            };
            return MeasureMaps {
                filter: FilterForm::Off,
                readout,
            };
        }
        let Some(modal) = modal else {
            return MeasureMaps {
                filter: FilterForm::Coupled(Box::new(FilterStep::new(a, b, seat, h))),
                readout: physical,
            };
        };
        let (modes, g1) = (modal.modes(), modal.g1());
        let mut readout = physical.in_modal_coordinates(modes, g1);
        let decoupled = DecoupledFilter::new((a, b, seat), (modes, modal.inverse_modes(), g1), h);
        let filter = match decoupled {
            Some(decoupled) => {
                let (of_modes, of_input) = decoupled.weighted_of_vehicle();
                let coefficients = of_modes.iter().chain(&of_input);
                for (column, value) in readout.columns.iter_mut().zip(coefficients) {
                    column[0] = *value;
                }
                FilterForm::Decoupled(Box::new(decoupled))
            }
            None => FilterForm::Coupled(Box::new(
                FilterStep::new(a, b, seat, h).in_modal_coordinates(modes, g1),
            )),
        };
        MeasureMaps { filter, readout }
    }

    /// The physical filter state from the filter's coordinates at a grid point.
    fn physical_filter(&self, coordinates: &FilterState, z: &State, u: RoadInput) -> FilterState {
        match &self.filter {
            FilterForm::Decoupled(d) => d.physical_state(coordinates, z, u),
            FilterForm::Coupled(_) | FilterForm::Off => *coordinates,
        }
    }

    /// The filter's coordinates of the physical filter state `w` at a grid point.
    fn filter_coordinates(&self, w: &FilterState, z: &State, u: RoadInput) -> FilterState {
        match &self.filter {
            FilterForm::Decoupled(d) => d.coordinates(w, z, u),
            FilterForm::Coupled(_) | FilterForm::Off => *w,
        }
    }
}

/// The vehicle's recurrence as the grid loop uses it, in either of its forms.
trait GridRecurrence {
    /// The coordinates at the end of a step from those at its start and the inputs.
    fn advance(&self, z: &State, u0: RoadInput, u1: RoadInput) -> State;
    /// The objective signals at a grid point.
    fn signals(&self, z: &State, u: RoadInput) -> [f64; SIGNALS];
}

impl GridRecurrence for ModalStep {
    #[inline(always)]
    fn advance(&self, eta: &State, u0: RoadInput, _: RoadInput) -> State {
        self.step(eta, u0)
    }

    #[inline(always)]
    fn signals(&self, eta: &State, u: RoadInput) -> [f64; SIGNALS] {
        ModalStep::signals(self, eta, u)
    }
}

/// The dense recurrence: the discretisation and the output map.
struct Dense<'a>(&'a Discretisation, &'a OutputMap);

impl GridRecurrence for Dense<'_> {
    #[inline(always)]
    fn advance(&self, x: &State, u0: RoadInput, u1: RoadInput) -> State {
        self.0.step(x, u0, u1)
    }

    #[inline(always)]
    fn signals(&self, x: &State, _: RoadInput) -> [f64; SIGNALS] {
        self.1.objective_signals(x)
    }
}

/// The grid loop of one recurrence and one filter form: one exact step per grid
/// interval, the aggregates and the measures sampled at its end; the filter steps from
/// the coordinates at the start of each interval.
#[inline(always)]
fn run_grid(
    run: &mut SimState,
    inputs: &[RoadInput],
    recurrence: &impl GridRecurrence,
    filter: &impl GridFilter,
    readout: &Readout,
    loads: [f64; 2],
) {
    let (mut z, mut agg) = (run.grid_state, run.aggregates);
    let (mut w, mut measures) = (run.grid_filter, run.measures);
    for pair in inputs.windows(2) {
        w = filter.advance(&w, &z, pair[0], pair[1]);
        z = recurrence.advance(&z, pair[0], pair[1]);
        agg.record(recurrence.signals(&z, pair[1]));
        let [vehicle_part, front, rear, _] = readout.read(&z, pair[1]);
        let weighted = filter.weighted_at(&w, vehicle_part);
        measures.record(weighted, [front, rear], loads);
    }
    (run.grid_state, run.aggregates) = (z, agg);
    (run.grid_filter, run.measures) = (w, measures);
}

/// The filter as the grid loop uses it, in either of its forms.
trait GridFilter {
    /// The filter's coordinates at the end of a step from those at its start, the
    /// recurrence's coordinates `z` at its start and the inputs at its ends.
    fn advance(&self, w: &FilterState, z: &State, u0: RoadInput, u1: RoadInput) -> FilterState;
    /// `a_w` at a grid point, given the vehicle's part of it from the [`Readout`].
    fn weighted_at(&self, w: &FilterState, vehicle_part: f64) -> f64;
}

impl GridFilter for FilterStep {
    #[inline(always)]
    fn advance(&self, w: &FilterState, z: &State, u0: RoadInput, u1: RoadInput) -> FilterState {
        self.step(w, z, u0, u1)
    }

    #[inline(always)]
    fn weighted_at(&self, w: &FilterState, _: f64) -> f64 {
        self.weighted(w)
    }
}

/// No filter (`a_w = 0`): the weighting switched off on the dense recurrence.
struct NoFilter;

impl GridFilter for NoFilter {
    #[inline(always)]
    fn advance(&self, w: &FilterState, _: &State, _: RoadInput, _: RoadInput) -> FilterState {
        *w
    }

    #[inline(always)]
    fn weighted_at(&self, _: &FilterState, _: f64) -> f64 {
        0.0
    }
}

impl GridFilter for DecoupledFilter {
    #[inline(always)]
    fn advance(&self, phi: &FilterState, _: &State, u0: RoadInput, _: RoadInput) -> FilterState {
        self.step(phi, u0)
    }

    #[inline(always)]
    fn weighted_at(&self, phi: &FilterState, vehicle_part: f64) -> f64 {
        self.weighted_own(phi) + vehicle_part
    }
}

impl Dynamics {
    /// The discretisation of `p`, or an error where its rates are too fast for its
    /// `h_internal` ([`check_rates`]).
    fn new(p: &Parameters) -> Result<Box<Self>, ModelError> {
        let mechanics = MechanicalMatrices::new(p);
        let (a, b) = mechanics.state_space();
        check_rates(&a, p.h_internal)?;
        let outputs = OutputMap::new(p);
        let modal = ModalStep::new((&a, &b, &mechanics.masses()), &outputs, p.h_internal);
        let seat = outputs.signal_rows().row(0).transpose().into();
        let measures = MeasureMaps::new((&a, &b, &seat), p, modal.as_ref());
        // Written straight into its allocation: `Box::new` built the 6 kB on the stack
        // and copied it.
        Ok(Box::write(
            Box::new_uninit(),
            Dynamics {
                key: p.dynamics_key(),
                fused: fused_step(modal.as_ref(), &measures),
                measures,
                recurrence: match modal {
                    Some(modal) => Recurrence::Modal(modal),
                    None => Recurrence::Dense(Discretisation::new(&a, &b, p.h_internal)),
                },
                seat,
                weighting_row: weighting_output_row(),
                static_loads: static_wheel_loads(p),
                a,
                b,
                outputs,
                // Allocated at the first fractional step: most runs never take one, and
                // reserving the cache for each new design cost an allocation of 4
                // discretisations (10 KiB) and its release.
                fractional: Vec::new(),
            },
        ))
    }

    /// The modal recurrence, when it is the one in use.
    fn modal(&self) -> Option<&ModalStep> {
        match &self.recurrence {
            Recurrence::Modal(modal) => Some(modal),
            Recurrence::Dense(_) => None,
        }
    }

    /// The recurrence's coordinates of the physical state `x` with road input `u`.
    fn coordinates(&self, x: &State, u: RoadInput) -> State {
        self.modal().map_or(*x, |modal| modal.coordinates(x, u))
    }

    /// The physical state from the recurrence's coordinates.
    fn physical_state(&self, coordinates: &State, u: RoadInput) -> State {
        self.modal()
            .map_or(*coordinates, |modal| modal.physical_state(coordinates, u))
    }

    /// The physical filter state from the filter's and the recurrence's coordinates.
    fn physical_filter(&self, coordinates: &FilterState, z: &State, u: RoadInput) -> FilterState {
        self.measures.physical_filter(coordinates, z, u)
    }

    /// The filter's coordinates of the physical filter state `w`.
    fn filter_coordinates(&self, w: &FilterState, z: &State, u: RoadInput) -> FilterState {
        self.measures.filter_coordinates(w, z, u)
    }

    /// The hot loop ([`run_grid`]) with the recurrence and the filter form in use.
    /// `inputs[i]` is the road input at the `i`-th grid point from the current one.
    fn advance_on_grid(&self, run: &mut SimState, inputs: &[RoadInput]) {
        if let Some(fused) = &self.fused {
            return fused.run(run, inputs, self.static_loads);
        }
        match InstructionSet::widest().kind() {
            Kind::Baseline => self.advance_unfused(run, inputs),
            // SAFETY: calling a `target_feature` function is sound when the CPU has its
            // features: every wider set includes AVX2 and FMA, and holding an
            // `InstructionSet` guarantees the CPU has it; `advance_unfused_avx2` is
            // otherwise the safe `advance_unfused`.
            #[cfg(target_arch = "x86_64")]
            Kind::Avx2Fma | Kind::Avx512 => {
                #[allow(unsafe_code)]
                unsafe {
                    self.advance_unfused_avx2(run, inputs)
                }
            }
        }
    }

    /// [`Dynamics::advance_unfused`] compiled for AVX2 and FMA, so that its fused
    /// multiply-adds are instructions, not calls (see [`super::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn advance_unfused_avx2(&self, run: &mut SimState, inputs: &[RoadInput]) {
        self.advance_unfused(run, inputs);
    }

    /// The grid loop of the forms the fused loop does not cover.
    #[inline(always)]
    fn advance_unfused(&self, run: &mut SimState, inputs: &[RoadInput]) {
        let (loads, readout) = (self.static_loads, &self.measures.readout);
        match (&self.recurrence, &self.measures.filter) {
            (Recurrence::Modal(modal), FilterForm::Decoupled(filter)) => {
                run_grid(run, inputs, modal, filter.as_ref(), readout, loads)
            }
            (Recurrence::Modal(modal), FilterForm::Coupled(filter)) => {
                run_grid(run, inputs, modal, filter.as_ref(), readout, loads)
            }
            (Recurrence::Dense(step), FilterForm::Coupled(filter)) => {
                let dense = Dense(step, &self.outputs);
                run_grid(run, inputs, &dense, filter.as_ref(), readout, loads);
            }
            // The modal recurrence without the filter is always fused.
            (Recurrence::Modal(modal), FilterForm::Off) => {
                run_grid(run, inputs, modal, &NoFilter, readout, loads)
            }
            // Not built: the decoupled form exists only with the modal recurrence.
            (Recurrence::Dense(step), FilterForm::Off | FilterForm::Decoupled(_)) => {
                let dense = Dense(step, &self.outputs);
                run_grid(run, inputs, &dense, &NoFilter, readout, loads);
            }
        }
    }

    /// The dense recurrence from now on, with its measure maps (tests compare forms).
    #[cfg(test)]
    fn force_dense(&mut self, p: &Parameters) {
        let dense = Discretisation::new(&self.a, &self.b, p.h_internal);
        self.recurrence = Recurrence::Dense(dense);
        self.fused = None;
        self.measures = MeasureMaps::new((&self.a, &self.b, &self.seat), p, None);
    }

    /// The modal recurrence with the coupled filter (tests compare forms).
    #[cfg(test)]
    fn force_coupled_filter(&mut self, p: &Parameters) {
        let modal = self.modal().expect("the modal form");
        let (modes, g1) = (modal.modes(), modal.g1());
        let coupled = FilterStep::new(&self.a, &self.b, &self.seat, p.h_internal)
            .in_modal_coordinates(modes, g1);
        self.fused = None;
        self.measures.filter = FilterForm::Coupled(Box::new(coupled));
        for column in &mut self.measures.readout.columns {
            column[0] = 0.0;
        }
    }

    /// The discretisation and the filter update (none with the weighting off) over
    /// `quantum * 2^-FRACTION_BITS` internal steps.
    fn fractional_step(
        &mut self,
        quantum: u64,
        h_internal: f64,
    ) -> (&Discretisation, Option<&FilterStep>) {
        let weighting = !matches!(self.measures.filter, FilterForm::Off);
        let position = match self.fractional.iter().position(|(q, _, _)| *q == quantum) {
            Some(position) => position,
            None => {
                if self.fractional.len() == FRACTION_CACHE {
                    self.fractional.remove(0);
                }
                self.fractional
                    .reserve_exact(FRACTION_CACHE - self.fractional.len());
                let delta = quantum as f64 * (-FRACTION_BITS as f64).exp2() * h_internal;
                self.fractional.push((
                    quantum,
                    Discretisation::new(&self.a, &self.b, delta),
                    weighting.then(|| FilterStep::new(&self.a, &self.b, &self.seat, delta)),
                ));
                self.fractional.len() - 1
            }
        };
        let (_, step, filter) = &self.fractional[position];
        (step, filter.as_ref())
    }
}

/// The fused loop of the modal recurrence with the decoupled filter or without the
/// filter, when the modal recurrence is used.
fn fused_step(modal: Option<&ModalStep>, measures: &MeasureMaps) -> Option<FusedStep> {
    let filter = match (modal, &measures.filter) {
        (Some(_), FilterForm::Decoupled(filter)) => Some(filter.as_ref()),
        (Some(_), FilterForm::Off) => None,
        _ => return None,
    };
    Some(FusedStep::new(modal?, filter, &measures.readout.columns))
}

/// Where a time lies on the grid: the last grid index at or before it and the fraction
/// of a step beyond it, in units of `2^-FRACTION_BITS` (0 on a grid point).
fn grid_position(p: &Parameters, start_time: f64, time: f64) -> (u64, u64) {
    let steps = (time - start_time) / p.h_internal;
    let nearest = steps.round();
    if (steps - nearest).abs() <= GRID_SNAP {
        return (nearest as u64, 0);
    }
    let index = steps.floor();
    let quantum = ((steps - index) * (FRACTION_BITS as f64).exp2()).round() as u64;
    (index as u64, quantum)
}

/// One simulator per FMU instance. It caches the generated road and the
/// discretisation across [`Simulator::initialize`] calls.
#[derive(Clone, Debug)]
pub struct Simulator {
    road: RoadCache,
    /// Boxed, like the kept ones, so that changing designs moves pointers, not the
    /// discretisations' kilobytes.
    dynamics: Box<Dynamics>,
    /// Discretisations of earlier parameter sets, most recently used last.
    kept: VecDeque<Box<Dynamics>>,
    run: SimState,
    /// Inputs of the grid points of one step on an external road (reused buffer).
    external_inputs: Vec<RoadInput>,
}

impl Default for Simulator {
    fn default() -> Self {
        Self::new()
    }
}

/// The measures of the sample at the start time: the state `x` there (at rest), the W_k
/// filter at rest (`a_w = 0`) and the dynamic tyre forces `k_p (u - z_wheel)` on the road
/// input `input` there, which is not 0 on a road that is not flat at the start.
fn measures_at_start(params: &Parameters, x: &State, input: RoadInput) -> Measures {
    let mut measures = Measures::default();
    let tyre_forces = [
        params.k_p1 * (input[0] - x[3]),
        params.k_p2 * (input[1] - x[4]),
    ];
    measures.record(0.0, tyre_forces, static_wheel_loads(params));
    measures
}

/// The state at the start time: at rest, one aggregate sample (on a flat road; the
/// road input there is recorded once it is known, see [`measures_at_start`]).
fn state_at_rest(params: &Parameters, start_time: f64) -> SimState {
    let zero = [0.0; 10];
    let measures = measures_at_start(params, &zero, [0.0; 2]);
    SimState {
        params: params.clone(),
        start_time,
        time: start_time,
        grid_index: 0,
        grid_state: zero,
        grid_input: [0.0; 2],
        current_state: zero,
        current_input: [0.0; 2],
        aggregates: Aggregates::starting_at(OutputMap::new(params).objective_signals(&zero)),
        grid_filter: [0.0; FILTER_STATES],
        current_filter: [0.0; FILTER_STATES],
        measures,
    }
}

impl Simulator {
    /// A simulator at rest at t = 0 with the default parameters, ready to be
    /// initialized with the real ones.
    pub fn new() -> Simulator {
        let params = Parameters::default();
        Simulator {
            road: RoadCache::default(),
            dynamics: Dynamics::new(&params).expect("the default parameters are valid"),
            kept: VecDeque::new(),
            run: state_at_rest(&params, 0.0),
            external_inputs: Vec::new(),
        }
    }

    /// Back to the state of [`Simulator::new`] (at rest at t = 0 with the default
    /// parameters), keeping the road and the discretisations cached.
    pub fn reset(&mut self) -> Result<(), ModelError> {
        let params = Parameters::default();
        self.prepare_dynamics(&params)?;
        self.run = state_at_rest(&params, 0.0);
        Ok(())
    }

    /// Makes `p`'s discretisation the current one: the current one if its key matches,
    /// else a kept one (the same bits: a discretisation is a function of its key), else a
    /// new one. The one it replaces is kept.
    fn prepare_dynamics(&mut self, p: &Parameters) -> Result<(), ModelError> {
        let key = p.dynamics_key();
        // Word by word with an early exit (`==` on the arrays is a call to `bcmp`, and
        // a new design is compared with all the kept ones).
        let same = |other: &[u64; 18]| other.iter().zip(&key).all(|(a, b)| a == b);
        if same(&self.dynamics.key) {
            return Ok(());
        }
        let kept = self.kept.iter().position(|d| same(&d.key));
        let next = match kept.and_then(|index| self.kept.remove(index)) {
            Some(dynamics) => dynamics,
            None => Dynamics::new(p)?,
        };
        if self.kept.len() >= DYNAMICS_KEPT {
            self.kept.pop_front();
        }
        self.kept
            .push_back(std::mem::replace(&mut self.dynamics, next));
        Ok(())
    }

    /// Starts (or restarts) at `start_time` with `params`: zero state, aggregates reset.
    /// Reuses the cached road and discretisation when their inputs are unchanged.
    /// Errors on invalid parameters (non-physical masses, h_internal <= 0, ...).
    pub fn initialize(&mut self, params: &Parameters, start_time: f64) -> Result<(), ModelError> {
        params.validate()?;
        if !start_time.is_finite() {
            return Err(ModelError(format!(
                "start time {start_time} is not finite; give a finite start time"
            )));
        }
        check_road_extent(params, start_time, 0, 0)?;
        self.prepare_dynamics(params)?;
        self.run = state_at_rest(params, start_time);
        if params.road_type != RoadType::External {
            let input = self.road.grid_inputs(params, start_time, 0, 0)[0];
            (self.run.grid_input, self.run.current_input) = (input, input);
            // The start sample of the tyre forces is on the road there (flat at x <= 0,
            // so this changes nothing for a start at t = 0). An external road's input
            // is the master's, known at the first step (`adopt_external_input`).
            self.run.measures = measures_at_start(params, &self.run.current_state, input);
        }
        self.run.grid_state = self
            .dynamics
            .coordinates(&self.run.current_state, self.run.grid_input);
        self.run.grid_filter = self.dynamics.filter_coordinates(
            &self.run.current_filter,
            &self.run.grid_state,
            self.run.grid_input,
        );
        Ok(())
    }

    /// Advances by `h > 0` (any length, not only multiples of h_internal), using
    /// `external` when road_type is External (ignored otherwise). A long step runs in
    /// chunks of grid points, so its memory does not grow with its length.
    pub fn do_step(&mut self, h: f64, external: &ExternalRoad) -> Result<(), ModelError> {
        self.step_from(self.run.time, h, external)
    }

    /// [`Simulator::do_step`] for a step the master starts at `start`, its communication
    /// point (the simulator's time up to the master's rounding): the step ends at
    /// `start + h`, and the external input is the master's from `start` on. Taking the
    /// master's time rather than summing the step lengths keeps a master's grid points on
    /// the grid however long it runs; the sum of 1e5 steps of 1 ms is more than
    /// `GRID_SNAP` off the grid.
    pub fn step_from(
        &mut self,
        start: f64,
        h: f64,
        external: &ExternalRoad,
    ) -> Result<(), ModelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError(format!(
                "communication step {h} s must be finite and > 0"
            )));
        }
        let Simulator {
            road,
            dynamics,
            run,
            external_inputs,
            ..
        } = self;
        let end_time = start + h;
        if end_time.is_nan() || end_time < run.time {
            return Err(ModelError(format!(
                "the step from t = {start} s ends at {end_time} s, before the time already \
                 reached, {} s; start each step where the last one ended",
                run.time
            )));
        }
        check_grid_length(&run.params, run.start_time, end_time)?;
        let (last, quantum) = grid_position(&run.params, run.start_time, end_time);
        let needed = last + u64::from(quantum > 0);
        check_road_extent(&run.params, run.start_time, run.grid_index, needed)?;
        let external_road = run.params.road_type == RoadType::External;
        if external_road {
            adopt_external_input(run, dynamics, external);
        }
        loop {
            let to = last.min(run.grid_index + MAX_GRID_REQUEST as u64 - 1);
            let inputs: &[RoadInput] = if external_road {
                fill_external_inputs(external_inputs, run, external, start, to);
                external_inputs
            } else {
                road.grid_inputs(&run.params, run.start_time, run.grid_index, to)
            };
            dynamics.advance_on_grid(run, inputs);
            run.grid_index = to;
            run.grid_input = inputs[inputs.len() - 1];
            if to == last {
                break;
            }
        }
        let grid_state = dynamics.physical_state(&run.grid_state, run.grid_input);
        let grid_filter =
            dynamics.physical_filter(&run.grid_filter, &run.grid_state, run.grid_input);
        if quantum == 0 {
            (run.current_state, run.current_input) = (grid_state, run.grid_input);
            run.current_filter = grid_filter;
        } else {
            let end_input = if external_road {
                external_at(external, h)
            } else {
                // The first-order hold between the grid points: the grid model's own input.
                let fraction = quantum as f64 * (-FRACTION_BITS as f64).exp2();
                let pair = road.grid_inputs(&run.params, run.start_time, last, needed);
                let (u0, u1) = (pair[0], pair[1]);
                std::array::from_fn(|i| u0[i] + fraction * (u1[i] - u0[i]))
            };
            let (step, filter) = dynamics.fractional_step(quantum, run.params.h_internal);
            run.current_state = step.step(&grid_state, run.grid_input, end_input);
            if let Some(filter) = filter {
                run.current_filter =
                    filter.step(&grid_filter, &grid_state, run.grid_input, end_input);
            }
            run.current_input = end_input;
        }
        run.time = end_time;
        Ok(())
    }

    /// The master's current time (start time plus the communication steps), s.
    pub fn time(&self) -> f64 {
        self.run.time
    }

    /// Every output of MODEL.md §4 at the current time.
    pub fn outputs(&self) -> Outputs {
        let run = &self.run;
        let (x, map, agg) = (&run.current_state, &self.dynamics.outputs, &run.aggregates);
        let rms = agg.rms();
        let dynamics = &self.dynamics;
        let mut measures =
            run.measures
                .values(agg.samples, run.params.h_internal, dynamics.static_loads);
        let mut acc_seat_wk = weighted_acceleration(&dynamics.weighting_row, &run.current_filter);
        if !run.params.iso_weighting {
            // Not computed: NaN, so that a run optimising them fails loudly.
            (measures.awk_seat, measures.vdv_seat, measures.crest_seat) = NOT_WEIGHTED;
            acc_seat_wk = f64::NAN;
        }
        Outputs {
            acc_seat: map.seat_acceleration(x),
            z_c: x[0],
            z_s: x[1],
            theta: x[2],
            z_1: x[3],
            z_2: x[4],
            v_c: x[5],
            v_s: x[6],
            omega: x[7],
            v_1: x[8],
            v_2: x[9],
            d_1: map.front_travel(x),
            d_2: map.rear_travel(x),
            z_p1: run.current_input[0],
            z_p2: run.current_input[1],
            x: front_wheel_position(&run.params, run.time),
            speed: speed(&run.params, run.time),
            peak_acc_seat: agg.peak[0],
            peak_v_1: agg.peak[1],
            peak_v_2: agg.peak[2],
            peak_d_1: agg.peak[3],
            peak_d_2: agg.peak[4],
            rms_acc_seat: rms[0],
            rms_v_1: rms[1],
            rms_v_2: rms[2],
            rms_d_1: rms[3],
            rms_d_2: rms[4],
            min_acc_seat: agg.min_acc_seat,
            max_acc_seat: agg.max_acc_seat,
            awk_seat: measures.awk_seat,
            vdv_seat: measures.vdv_seat,
            crest_seat: measures.crest_seat,
            dtl_rms_1: measures.dtl_rms[0],
            dtl_rms_2: measures.dtl_rms[1],
            dtl_peak_1: measures.dtl_peak[0],
            dtl_peak_2: measures.dtl_peak[1],
            lift_off_1: measures.lift_off[0],
            lift_off_2: measures.lift_off[1],
            acc_seat_wk,
        }
    }

    /// [`Simulator::outputs`] when the master has set the external input `external` at
    /// the current time: on an external road at a grid point the new input replaces the
    /// stored one (MODEL.md §2.3), so the road heights are the master's. The state is
    /// continuous, and no other output is a function of the input at the current time.
    pub fn outputs_with_input(&self, external: &ExternalRoad) -> Outputs {
        let mut outputs = self.outputs();
        if let Some([z_p1, z_p2]) = replacing_input(&self.run, external) {
            (outputs.z_p1, outputs.z_p2) = (z_p1, z_p2);
        }
        outputs
    }

    /// The resumable state.
    pub fn state(&self) -> SimState {
        self.run.clone()
    }

    /// Resumes from `state`, rebuilding (or reusing) the caches for its parameters.
    pub fn set_state(&mut self, state: &SimState) -> Result<(), ModelError> {
        state.check()?;
        let (index, _) = grid_position(&state.params, state.start_time, state.time);
        if index != state.grid_index {
            return Err(ModelError(format!(
                "the state's grid index {} does not match its time {} s (grid point {index}); \
                 pass a state produced by this FMU",
                state.grid_index, state.time
            )));
        }
        self.prepare_dynamics(&state.params)?;
        self.run = state.clone();
        Ok(())
    }
}

/// On a grid point the master's new external input replaces the stored one (the
/// physical state is kept), since from there on the master's input holds.
fn adopt_external_input(run: &mut SimState, dynamics: &Dynamics, external: &ExternalRoad) {
    let Some(new_input) = replacing_input(run, external) else {
        return;
    };
    if new_input != run.grid_input {
        let x = dynamics.physical_state(&run.grid_state, run.grid_input);
        let w = dynamics.physical_filter(&run.grid_filter, &run.grid_state, run.grid_input);
        run.grid_state = dynamics.coordinates(&x, new_input);
        run.grid_filter = dynamics.filter_coordinates(&w, &run.grid_state, new_input);
        run.grid_input = new_input;
        if run.grid_index == 0 {
            // At the start time (grid point 0): its sample, the only one so far, is the
            // one with the master's input, as the built-in roads' is with theirs.
            run.measures = measures_at_start(&run.params, &run.current_state, new_input);
        }
    }
}

/// The master's input where it replaces the stored one: on an external road, at a grid
/// point.
fn replacing_input(run: &SimState, external: &ExternalRoad) -> Option<RoadInput> {
    let on_grid = grid_position(&run.params, run.start_time, run.time).1 == 0;
    (run.params.road_type == RoadType::External && on_grid)
        .then_some([external.z_p1, external.z_p2])
}

/// The inputs at the grid points from the current one to `to` on an external road: the
/// current grid input, then the master's input (given at the step's start `start`)
/// extrapolated with its derivative.
fn fill_external_inputs(
    buffer: &mut Vec<RoadInput>,
    run: &SimState,
    external: &ExternalRoad,
    start: f64,
    to: u64,
) {
    buffer.clear();
    buffer.push(run.grid_input);
    for j in run.grid_index + 1..=to {
        let t = run.start_time + j as f64 * run.params.h_internal;
        buffer.push(external_at(external, t - start));
    }
}

/// The master's external input `dt` after the start of its step.
fn external_at(external: &ExternalRoad, dt: f64) -> RoadInput {
    [
        external.z_p1 + external.dz_p1 * dt,
        external.z_p2 + external.dz_p2 * dt,
    ]
}

/// Refuses parameter sets whose fastest rate, relative to the internal step, is beyond
/// any vehicle (the matrix exponential would overflow long before it is inaccurate).
fn check_rates(a: &SystemMatrix, h_internal: f64) -> Result<(), ModelError> {
    // The largest |a_ij|, NaN if an entry is not finite (a NaN entry would escape max).
    let entries = a.as_slice();
    let largest = entries
        .iter()
        .fold(0.0, |largest: f64, v| largest.max(v.abs()));
    let finite = entries.iter().all(|v| v.is_finite());
    let largest = if finite { largest } else { f64::NAN };
    let rate_per_step = largest * h_internal;
    if rate_per_step.is_finite() && rate_per_step <= MAX_RATE_PER_STEP {
        return Ok(());
    }
    Err(ModelError(format!(
        "the model's fastest rate times h_internal is {rate_per_step:e}, above \
         {MAX_RATE_PER_STEP:e}: a stiffness or damping is far too large for its mass; \
         check the masses, stiffnesses and dampings (SI units) or reduce h_internal"
    )))
}

/// Refuses runs so long that the grid index computed from the time would no longer
/// put communication points on the grid (see [`MAX_GRID_POINTS`]).
fn check_grid_length(p: &Parameters, start_time: f64, end_time: f64) -> Result<(), ModelError> {
    if (end_time - start_time) / p.h_internal > MAX_GRID_POINTS {
        return Err(ModelError(format!(
            "the run to t = {end_time} s is more than {MAX_GRID_POINTS:e} internal steps of {} s \
             from its start time {start_time} s, beyond the precision that puts communication \
             points on the internal grid; increase h_internal or shorten the run",
            p.h_internal
        )));
    }
    Ok(())
}

/// Refuses runs whose grid points `from..=to` take the vehicle farther along a random
/// road than [`MAX_ROAD_POINTS`].
fn check_road_extent(
    p: &Parameters,
    start_time: f64,
    from: u64,
    to: u64,
) -> Result<(), ModelError> {
    if p.road_type != RoadType::Random {
        return Ok(());
    }
    let [t_from, t_to] = [from, to].map(|j| start_time + j as f64 * p.h_internal);
    // x(t) is a parabola: its largest value on [t_from, t_to] is at an end or at the turn.
    let mut farthest = front_wheel_position(p, t_from).max(front_wheel_position(p, t_to));
    let turning_time = if p.a != 0.0 { -p.v_0 / p.a } else { f64::NAN };
    if turning_time > t_from && turning_time < t_to {
        farthest = farthest.max(front_wheel_position(p, turning_time));
    }
    if farthest / p.road_dx > MAX_ROAD_POINTS {
        return Err(ModelError(format!(
            "the vehicle would reach x = {farthest:.0} m by t = {t_to} s, more than \
             {MAX_ROAD_POINTS:e} road points of {} m: the random road is generated point by \
             point from x = 0 (about 1 s per 1e8 points); increase road_dx, lower v_0 or a, \
             or start and end the run earlier",
            p.road_dx
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::tests::rk4_step;
    use crate::model::road::GRID_WINDOW;
    use crate::model::road::double_bump_height;

    const NO_INPUT: ExternalRoad = ExternalRoad {
        z_p1: 0.0,
        z_p2: 0.0,
        dz_p1: 0.0,
        dz_p2: 0.0,
    };

    fn started(params: &Parameters) -> Simulator {
        let mut sim = Simulator::new();
        sim.initialize(params, 0.0).expect("valid parameters");
        sim
    }

    fn run_in_steps(params: &Parameters, steps: &[f64]) -> Simulator {
        let mut sim = started(params);
        for &h in steps {
            sim.do_step(h, &NO_INPUT).expect("valid step");
        }
        sim
    }

    fn bump_run() -> Parameters {
        Parameters {
            road_type: RoadType::DoubleBump,
            v_0: 10.0,
            a: 0.0,
            ..Parameters::default()
        }
    }

    #[test]
    fn a_flat_road_gives_exactly_zero_response() {
        let flat_roads = [
            Parameters {
                g_q: 0.0,
                ..Parameters::default()
            },
            Parameters {
                bump_height: 0.0,
                ..bump_run()
            },
            Parameters {
                road_type: RoadType::External,
                ..Parameters::default()
            },
        ];
        for params in flat_roads {
            let sim = run_in_steps(&params, &[1.2345, 2.0, 1.7655]);
            assert_eq!(
                sim.outputs(),
                Outputs {
                    x: sim.outputs().x,
                    speed: sim.outputs().speed,
                    ..Outputs::default()
                }
            );
            assert!(sim.outputs().x > 0.0);
        }
    }

    /// `q'^T M q' / 2 + q^T K q / 2` of a state with the road flat.
    fn mechanical_energy(m: &MechanicalMatrices, x: &State) -> f64 {
        let mut energy = 0.0;
        for i in 0..5 {
            energy += 0.5 * m.mass[i][i] * x[5 + i] * x[5 + i];
            for j in 0..5 {
                energy += 0.5 * x[i] * m.stiffness[i][j] * x[j];
            }
        }
        energy
    }

    #[test]
    fn free_response_loses_energy_and_decays() {
        let params = Parameters {
            road_type: RoadType::External,
            ..Parameters::default()
        };
        let mut sim = started(&params);
        let mut displaced = sim.state();
        displaced.current_state[1] = 0.02;
        displaced.current_state[2] = 0.01;
        displaced.grid_state = sim
            .dynamics
            .coordinates(&displaced.current_state, displaced.grid_input);
        sim.set_state(&displaced).expect("consistent state");
        let matrices = MechanicalMatrices::new(&params);
        let initial = mechanical_energy(&matrices, &sim.state().current_state);
        let mut previous = initial;
        for _ in 0..5000 {
            sim.do_step(1e-3, &NO_INPUT).expect("valid step");
            let energy = mechanical_energy(&matrices, &sim.state().current_state);
            assert!(
                energy <= previous * (1.0 + 1e-12),
                "energy grew: {previous} -> {energy}"
            );
            previous = energy;
        }
        assert!(
            previous < 1e-4 * initial,
            "energy left after 5 s: {}",
            previous / initial
        );
        assert!(sim.outputs().peak_acc_seat > 0.1, "the seat moved");
    }

    /// Peaks of the five objective signals of a classical RK4 run over `duration` with
    /// `substeps` RK4 steps per `h_internal`, sampled on the internal grid.
    fn rk4_peaks(
        params: &Parameters,
        duration: f64,
        substeps: usize,
        road: &dyn Fn(f64) -> RoadInput,
    ) -> [f64; 5] {
        let (a, b) = MechanicalMatrices::new(params).state_space();
        let map = OutputMap::new(params);
        let grid_points = (duration / params.h_internal).round() as usize;
        let dt = params.h_internal / substeps as f64;
        let (mut x, mut peaks) = ([0.0; 10], [0.0f64; 5]);
        for k in 0..grid_points * substeps {
            x = rk4_step(&a, &b, &x, k as f64 * dt, dt, road);
            if (k + 1) % substeps == 0 {
                for (peak, s) in peaks.iter_mut().zip(map.objective_signals(&x)) {
                    *peak = peak.max(s.abs());
                }
            }
        }
        peaks
    }

    /// Largest relative difference of the peaks of acc_seat, v_1 and d_1.
    fn worst_peak_difference(out: &Outputs, reference: &[f64; 5]) -> f64 {
        [
            (out.peak_acc_seat, reference[0]),
            (out.peak_v_1, reference[1]),
            (out.peak_d_1, reference[3]),
        ]
        .iter()
        .map(|(exact, rk4)| (exact / rk4 - 1.0).abs())
        .fold(0.0, f64::max)
    }

    fn bump_under_wheels(params: &Parameters, t: f64) -> RoadInput {
        let x = front_wheel_position(params, t);
        let rear = x - (params.l_1 + params.l_2);
        [
            double_bump_height(params, x),
            double_bump_height(params, rear),
        ]
    }

    #[test]
    fn discretisation_matches_rk4_on_the_same_sampled_bump() {
        // Same input as the grid model (the bump sampled every h_internal, linear in
        // between): only the integrator differs, so the agreement must be tight.
        let params = bump_run();
        let sim = run_in_steps(&params, &[3.0]);
        let h = params.h_internal;
        let sampled = |t: f64| -> RoadInput {
            let k = (t / h).floor();
            let (u0, u1) = (
                bump_under_wheels(&params, k * h),
                bump_under_wheels(&params, (k + 1.0) * h),
            );
            let w = t / h - k;
            [u0[0] + w * (u1[0] - u0[0]), u0[1] + w * (u1[1] - u0[1])]
        };
        let difference =
            worst_peak_difference(&sim.outputs(), &rk4_peaks(&params, 3.0, 8, &sampled));
        assert!(
            difference < 1e-8,
            "relative peak difference {difference:.2e}"
        );
        assert!(
            sim.outputs().peak_acc_seat > 0.5,
            "the bump excites the seat"
        );
    }

    #[test]
    fn exact_discretisation_matches_fine_rk4_on_the_true_bump() {
        // Against the bump itself, the first-order hold of the input is the only error.
        // Measured: 2.4e-4 at the default 1 ms, 8.4e-5 at 0.5 ms, 2.1e-5 at 0.25 ms.
        let params = Parameters {
            h_internal: 0.25e-3,
            ..bump_run()
        };
        let sim = run_in_steps(&params, &[3.0]);
        let exact_road = |t: f64| bump_under_wheels(&params, t);
        let difference =
            worst_peak_difference(&sim.outputs(), &rk4_peaks(&params, 3.0, 10, &exact_road));
        assert!(
            difference < 1e-4,
            "relative peak difference {difference:.2e}"
        );
    }

    /// The aggregates, and the outputs that depend only on the grid state, of a run
    /// that ends on a grid point.
    fn aggregates(o: &Outputs) -> [f64; 14] {
        [
            o.peak_acc_seat,
            o.peak_v_1,
            o.peak_v_2,
            o.peak_d_1,
            o.peak_d_2,
            o.rms_acc_seat,
            o.rms_v_1,
            o.rms_v_2,
            o.rms_d_1,
            o.rms_d_2,
            o.min_acc_seat,
            o.max_acc_seat,
            o.acc_seat,
            o.d_1,
        ]
    }

    #[test]
    fn aggregates_do_not_depend_on_the_communication_steps() {
        let params = Parameters::default();
        let one_step = run_in_steps(&params, &[5.0]).outputs();
        let fine = run_in_steps(&params, &vec![1e-3; 5000]).outputs();
        let mut uneven = vec![1.5e-3; 3333];
        uneven.push(5.0 - 3333.0 * 1.5e-3);
        let uneven = run_in_steps(&params, &uneven).outputs();
        assert!(one_step.peak_acc_seat > 0.1);
        assert_eq!(aggregates(&one_step), aggregates(&fine));
        assert_eq!(aggregates(&one_step), aggregates(&uneven));
    }

    /// The measures of issue 18, and the weighted acceleration at a grid point.
    fn measures(o: &Outputs) -> [f64; 10] {
        [
            o.awk_seat,
            o.vdv_seat,
            o.crest_seat,
            o.dtl_rms_1,
            o.dtl_rms_2,
            o.dtl_peak_1,
            o.dtl_peak_2,
            o.lift_off_1,
            o.lift_off_2,
            o.acc_seat_wk,
        ]
    }

    #[test]
    fn measures_do_not_depend_on_the_communication_steps() {
        // A rough road, so that the lift-off counts are not zero.
        let params = Parameters {
            g_q: 64.0 * 256e-6,
            ..Parameters::default()
        };
        let one_step = run_in_steps(&params, &[5.0]);
        let fine = run_in_steps(&params, &vec![1e-3; 5000]);
        let mut uneven = vec![1.5e-3; 3333];
        uneven.push(5.0 - 3333.0 * 1.5e-3);
        let uneven = run_in_steps(&params, &uneven);
        let o = one_step.outputs();
        assert!(o.awk_seat > 0.1 && o.vdv_seat > 0.1 && o.crest_seat > 1.0);
        assert!(o.dtl_rms_1 > 0.01 && o.dtl_peak_2 > o.dtl_rms_2);
        assert!(o.lift_off_1 > 0.0 && o.lift_off_1 < 0.5, "{}", o.lift_off_1);
        assert!(o.acc_seat_wk != 0.0);
        for other in [&fine, &uneven] {
            assert_eq!(measures(&o), measures(&other.outputs()));
            let (a, b) = (one_step.state(), other.state());
            assert_eq!(
                (a.grid_filter, a.current_filter, a.measures),
                (b.grid_filter, b.current_filter, b.measures)
            );
        }
    }

    #[test]
    fn the_decoupled_coupled_and_dense_filters_agree_over_the_design_box() {
        for params in design_box_corners() {
            let decoupled = run_in_steps(&params, &[5.0]);
            assert!(
                matches!(decoupled.dynamics.measures.filter, FilterForm::Decoupled(_)),
                "coupled fallback at {params:?}"
            );
            let mut coupled = started(&params);
            coupled.dynamics.force_coupled_filter(&params);
            coupled.do_step(5.0, &NO_INPUT).expect("valid step");
            let mut dense = started(&params);
            dense.dynamics.force_dense(&params);
            dense.do_step(5.0, &NO_INPUT).expect("valid step");
            let reference = measures(&decoupled.outputs());
            for other in [&coupled, &dense] {
                for (value, expected) in measures(&other.outputs()).into_iter().zip(reference) {
                    let relative = (value - expected).abs() / expected.abs().max(1e-6);
                    assert!(relative < 1e-9, "{value} vs {expected} at {params:?}");
                }
            }
            assert!(reference[0] > 0.01, "the road excites the seat");
        }
    }

    #[test]
    fn the_weighted_acceleration_between_grid_points_is_the_filters_exact_response() {
        // A run that ends 0.4 steps after a grid point reads the filter propagated over
        // the fraction; a grid of a quarter of the step lands on that time exactly. The
        // external ramp is reproduced exactly by both first-order holds.
        let ([coarse, fine], ramp) = grids_and_ramp();
        let [c, f] = [coarse, fine].map(|p| {
            let mut sim = started(&p);
            sim.do_step(0.5005, &ramp).expect("valid step");
            sim.outputs().acc_seat_wk
        });
        assert!(c.abs() > 1e-3, "the step input moves the seat: {c}");
        assert!((c - f).abs() <= 1e-9 * f.abs(), "{c} vs {f}");
    }

    #[test]
    fn the_dynamic_tyre_force_averages_to_zero_and_grows_with_the_tyre_stiffness() {
        // 200 s at 20 m/s (4 km of road, 250 correlation lengths), sampled every 10 ms.
        let rms_and_mean = |k_p: f64| {
            let params = Parameters {
                k_p1: k_p,
                k_p2: k_p,
                ..long_run()
            };
            let mut sim = started(&params);
            let (mut sum, mut squares, mut n) = (0.0, 0.0, 0.0);
            for _ in 0..20_000 {
                sim.do_step(0.01, &NO_INPUT).expect("valid step");
                let o = sim.outputs();
                let force = k_p * (o.z_p1 - o.z_1);
                (sum, squares, n) = (sum + force, squares + force * force, n + 1.0);
            }
            let static_front = static_wheel_loads(&params)[0];
            let o = sim.outputs();
            let rms = (squares / n).sqrt();
            // The sampled series and the FMU's own aggregate (every 1 ms) agree.
            assert!((o.dtl_rms_1 * static_front / rms - 1.0).abs() < 0.02);
            (rms, sum / n)
        };
        let mut previous = 0.0;
        for k_p in [100_000.0, 175_500.0, 300_000.0] {
            let (rms, mean) = rms_and_mean(k_p);
            assert!(
                mean.abs() < 0.01 * rms,
                "k_p {k_p}: mean {mean} N, RMS {rms} N"
            );
            assert!(rms > previous, "k_p {k_p}: RMS {rms} N after {previous} N");
            previous = rms;
        }
    }

    /// A run of 600 s on the random road at 20 m/s: 600,001 grid points, more than the
    /// grid window holds, and 1.2 million road points (293 blocks).
    fn long_run() -> Parameters {
        Parameters {
            v_0: 20.0,
            a: 0.0,
            ..Parameters::default()
        }
    }
    const LONG: f64 = 600.0;

    #[test]
    fn a_run_longer_than_the_caches_matches_its_step_pattern_variants() {
        let params = long_run();
        assert!(LONG / params.h_internal > GRID_WINDOW as f64);
        let mut one_step = run_in_steps(&params, &[LONG]);
        let reference = (aggregates(&one_step.outputs()), one_step.state().grid_state);
        assert!(reference.0[0] > 0.1, "the road excites the seat");
        let result = |sim: &Simulator| (aggregates(&sim.outputs()), sim.state().grid_state);
        // Half-second requests move the window point by point rather than by chunks.
        assert_eq!(result(&run_in_steps(&params, &[0.5; 1200])), reference);
        let mut uneven = vec![7.3; 82];
        uneven.push(LONG - 82.0 * 7.3);
        assert_eq!(result(&run_in_steps(&params, &uneven)), reference);
        // A restart before the window regenerates the grid inputs, and the road blocks
        // the block cache dropped, from their checkpoints.
        one_step.initialize(&params, 0.0).expect("valid");
        one_step.do_step(LONG, &NO_INPUT).expect("valid step");
        assert_eq!(result(&one_step), reference);
        assert!(
            one_step.road.footprint_bytes() < 10 << 20,
            "{} bytes cached",
            one_step.road.footprint_bytes()
        );
        // A state resumed halfway, in a simulator whose caches start there.
        let halfway = run_in_steps(&params, &[LONG / 2.0]).state();
        let mut resumed = Simulator::new();
        resumed.set_state(&halfway).expect("consistent");
        resumed.do_step(LONG / 2.0, &NO_INPUT).expect("valid step");
        assert_eq!(result(&resumed), reference);
    }

    #[test]
    fn a_long_step_on_the_external_road_runs_in_bounded_chunks() {
        let params = Parameters {
            road_type: RoadType::External,
            ..Parameters::default()
        };
        let held = ExternalRoad {
            z_p1: 0.01,
            z_p2: -0.02,
            dz_p1: 0.0,
            dz_p2: 0.0,
        };
        let run = |steps: &[f64]| {
            let mut sim = started(&params);
            for &h in steps {
                sim.do_step(h, &held).expect("valid step");
            }
            sim
        };
        let one_step = run(&[200.0]);
        assert!(one_step.external_inputs.capacity() <= 2 * MAX_GRID_REQUEST);
        let short = run(&[0.25; 800]);
        assert_eq!(
            aggregates(&one_step.outputs()),
            aggregates(&short.outputs())
        );
        assert!(
            one_step.outputs().peak_acc_seat > 0.1,
            "the step input moved the seat"
        );
    }

    /// Found by the long `SimState::from_bytes` fuzz run (FUZZ_SEED=2): at rest at t = 0
    /// with v_0 = 1.14e-100 m/s and a = 2.55e9 m/s^2. A 10 ms step reaches 127,617 m
    /// (12.8 million road points, accepted), but the wheel inputs were cached at least
    /// 1,024 grid points ahead, to x(1.023 s) = 1.3e9 m: 1.3e11 road points, stored from
    /// x = 0 at 8 bytes each, until the kernel killed the process at 23 GB. It was the
    /// same through `initialize` (an FMU initialized with these parameters).
    #[test]
    fn a_huge_acceleration_steps_in_bounded_memory() {
        let params = Parameters {
            v_0: 1.1426249537406935e-100,
            a: 2552338882.6584563,
            ..Parameters::default()
        };
        let mut sim = Simulator::new();
        sim.set_state(&state_at_rest(&params, 0.0))
            .expect("consistent");
        sim.do_step(0.01, &NO_INPUT).expect("valid step");
        assert!(sim.outputs().z_p1 != 0.0, "on the road");
        assert!(
            sim.road.footprint_bytes() < 4 << 20,
            "{} bytes cached",
            sim.road.footprint_bytes()
        );
        sim.initialize(&params, 0.0).expect("valid");
        sim.do_step(0.01, &NO_INPUT).expect("valid step");
        let refused = sim.do_step(1.0, &NO_INPUT).unwrap_err().0;
        assert!(refused.contains("road points"), "{refused}");
    }

    #[test]
    fn a_start_far_down_the_random_road_is_refused_at_initialization() {
        let mut sim = Simulator::new();
        let refused = sim.initialize(&Parameters::default(), 1e4).unwrap_err().0;
        assert!(refused.contains("road points"), "{refused}");
        let bump = bump_run();
        sim.initialize(&bump, 1e4)
            .expect("no road to generate on the bump road");
        sim.do_step(1.0, &NO_INPUT).expect("valid step");
    }

    /// The external road on a 1 ms and a 0.25 ms grid, and a linear road input (which any
    /// first-order hold reproduces exactly).
    fn grids_and_ramp() -> ([Parameters; 2], ExternalRoad) {
        let coarse = Parameters {
            road_type: RoadType::External,
            ..Parameters::default()
        };
        let fine = Parameters {
            h_internal: 0.25e-3,
            ..coarse.clone()
        };
        let ramp = ExternalRoad {
            z_p1: 0.01,
            z_p2: -0.005,
            dz_p1: 0.02,
            dz_p2: 0.03,
        };
        ([coarse, fine], ramp)
    }

    #[test]
    fn fractional_outputs_are_exact_between_grid_points() {
        // A linear road input is reproduced exactly by any first-order hold, so grids of
        // 1 ms and 0.25 ms must agree at 0.5005 s, which is between two 1 ms points.
        let ([coarse, fine], ramp) = grids_and_ramp();
        let mut states = [coarse, fine].map(|p| {
            let mut sim = started(&p);
            sim.do_step(0.5005, &ramp).expect("valid step");
            sim.state()
        });
        assert_eq!(states[0].grid_index, 500);
        assert_eq!(states[1].grid_index, 2002);
        let [coarse, fine] = &mut states;
        for i in 0..10 {
            let (c, f) = (coarse.current_state[i], fine.current_state[i]);
            assert!(
                (c - f).abs() <= 1e-10 * f.abs().max(1e-6),
                "state {i}: {c} vs {f}"
            );
        }
        assert!((coarse.current_input[0] - (0.01 + 0.02 * 0.5005)).abs() < 1e-15);
    }

    #[test]
    fn a_restored_state_resumes_bit_for_bit() {
        let params = Parameters::default();
        let mut original = run_in_steps(&params, &[2.5003]);
        let bytes = original.state().to_bytes();
        let mut restored = Simulator::new();
        restored
            .set_state(&SimState::from_bytes(&bytes).expect("valid bytes"))
            .expect("consistent");
        assert_eq!(restored.outputs(), original.outputs());
        for sim in [&mut original, &mut restored] {
            sim.do_step(0.7, &NO_INPUT).expect("valid step");
            sim.do_step(1.8, &NO_INPUT).expect("valid step");
        }
        assert_eq!(restored.outputs(), original.outputs());
        assert_eq!(restored.time(), original.time());
    }

    #[test]
    fn the_fractional_cache_is_allocated_at_its_first_step_and_stays_bounded() {
        let params = Parameters::default();
        // Whole grid steps only: a new design allocates no cache of fractional steps.
        let mut sim = run_in_steps(&params, &[0.01, 0.02]);
        assert_eq!(sim.dynamics.fractional.capacity(), 0);
        // Steps of many different fractions of h_internal.
        for k in 1..=2 * FRACTION_CACHE {
            sim.do_step(0.01 + k as f64 * 1.1e-4, &NO_INPUT)
                .expect("valid step");
        }
        assert_eq!(sim.dynamics.fractional.len(), FRACTION_CACHE);
        assert_eq!(sim.dynamics.fractional.capacity(), FRACTION_CACHE);
    }

    #[test]
    fn a_new_road_seed_reuses_the_discretisation_and_a_new_design_does_not() {
        // The fractional discretisations belong to the cached `Dynamics`: they survive
        // exactly when the discretisation is reused (keyed on the bitwise mechanics).
        let params = Parameters::default();
        let mut sim = run_in_steps(&params, &[0.0105]);
        assert_eq!(sim.dynamics.fractional.len(), 1);
        let new_road = Parameters {
            road_seed: 99,
            ..params.clone()
        };
        sim.initialize(&new_road, 0.0).expect("valid");
        assert_eq!(sim.dynamics.fractional.len(), 1, "discretisation rebuilt");
        sim.do_step(5.0, &NO_INPUT).expect("valid step");
        assert_eq!(
            bits(&sim),
            bits(&run_in_steps(&new_road, &[5.0])),
            "a reused discretisation gives a fresh simulator's numbers"
        );
        let new_design = Parameters {
            k_ss: params.k_ss.next_up(),
            ..new_road
        };
        sim.initialize(&new_design, 0.0).expect("valid");
        assert!(
            sim.dynamics.fractional.is_empty(),
            "one ulp is a new design"
        );
    }

    #[test]
    fn designs_met_before_are_kept_and_give_a_fresh_simulators_numbers() {
        // A Monte Carlo cycles through its designs road by road: each design's
        // discretisation is built once per instance, and reused bit for bit.
        const STEPS: [f64; 2] = [0.0105, 5.0 - 0.0105];
        let on_road = |i: usize, road_seed: i32| Parameters {
            k_ss: 60_000.0 + 2_000.0 * i as f64,
            road_seed,
            ..Parameters::default()
        };
        let mut sim = Simulator::new();
        for road_seed in 1..=2 {
            for i in 0..DYNAMICS_KEPT {
                let p = on_road(i, road_seed);
                sim.initialize(&p, 0.0).expect("valid");
                let reused = !sim.dynamics.fractional.is_empty();
                assert_eq!(reused, road_seed == 2, "design {i} on road {road_seed}");
                for h in STEPS {
                    sim.do_step(h, &NO_INPUT).expect("valid step");
                }
                assert_eq!(bits(&sim), bits(&run_in_steps(&p, &STEPS)), "design {i}");
            }
        }
        assert_eq!(
            sim.kept.len(),
            DYNAMICS_KEPT - 1,
            "the current one is not kept twice"
        );
        // Two designs more: the kept ones are full, then the least recently used, design 0,
        // is dropped.
        for i in [DYNAMICS_KEPT, DYNAMICS_KEPT + 1] {
            sim.initialize(&on_road(i, 1), 0.0).expect("valid");
            assert_eq!(sim.kept.len(), DYNAMICS_KEPT, "kept at most");
        }
        sim.initialize(&on_road(0, 1), 0.0).expect("valid");
        assert!(sim.dynamics.fractional.is_empty(), "design 0 was dropped");
        for h in STEPS {
            sim.do_step(h, &NO_INPUT).expect("valid step");
        }
        assert_eq!(bits(&sim), bits(&run_in_steps(&on_road(0, 1), &STEPS)));
    }

    #[test]
    fn repeated_runs_reuse_the_road_and_give_the_same_result() {
        let params = Parameters::default();
        let mut sim = run_in_steps(&params, &[5.0]);
        let first = sim.outputs();
        let generated = sim.road.grid_inputs(&params, 0.0, 0, 0).as_ptr();
        let stiffer = Parameters {
            k_ss: 120_000.0,
            ..params.clone()
        };
        sim.initialize(&stiffer, 0.0).expect("valid");
        sim.do_step(5.0, &NO_INPUT).expect("valid step");
        assert_ne!(sim.outputs().peak_acc_seat, first.peak_acc_seat);
        assert_eq!(
            sim.road.grid_inputs(&stiffer, 0.0, 0, 0).as_ptr(),
            generated,
            "road regenerated"
        );
        sim.initialize(&params, 0.0).expect("valid");
        sim.do_step(5.0, &NO_INPUT).expect("valid step");
        assert_eq!(sim.outputs(), first);
    }

    #[test]
    fn an_external_road_fed_with_the_bump_reproduces_the_built_in_bump() {
        let bump = bump_run();
        let external = Parameters {
            road_type: RoadType::External,
            ..bump.clone()
        };
        let (mut built_in, mut fed) = (started(&bump), started(&external));
        let h = bump.h_internal;
        for k in 0..2000 {
            let (now, next) = (
                bump_under_wheels(&bump, k as f64 * h),
                bump_under_wheels(&bump, (k + 1) as f64 * h),
            );
            let input = ExternalRoad {
                z_p1: now[0],
                z_p2: now[1],
                dz_p1: (next[0] - now[0]) / h,
                dz_p2: (next[1] - now[1]) / h,
            };
            built_in.do_step(h, &NO_INPUT).expect("valid step");
            fed.do_step(h, &input).expect("valid step");
        }
        let (b, f) = (built_in.outputs(), fed.outputs());
        assert!(b.peak_acc_seat > 1.0);
        for (built, external) in [
            (b.peak_acc_seat, f.peak_acc_seat),
            (b.peak_d_2, f.peak_d_2),
            (b.z_s, f.z_s),
        ] {
            assert!(
                (built - external).abs() <= 1e-9 * built.abs(),
                "{built} vs {external}"
            );
        }
    }

    /// The tyre-load measures: RMS, peak and lift-off per axle.
    fn tyre_loads(o: &Outputs) -> [f64; 6] {
        [
            o.dtl_rms_1,
            o.dtl_rms_2,
            o.dtl_peak_1,
            o.dtl_peak_2,
            o.lift_off_1,
            o.lift_off_2,
        ]
    }

    /// The tyre-load measures of samples with these dynamic tyre forces, N, per axle.
    fn tyre_loads_of(forces: &[[f64; 2]], loads: [f64; 2]) -> [f64; 6] {
        let n = forces.len() as f64;
        let axle = |i: usize| forces.iter().map(move |f| f[i]);
        let rms = |i: usize| (axle(i).map(|f| f * f).sum::<f64>() / n).sqrt() / loads[i];
        let peak = |i: usize| axle(i).fold(0.0, |m: f64, f| m.max(f.abs())) / loads[i];
        let lift = |i: usize| axle(i).filter(|f| loads[i] + f < 0.0).count() as f64 / n;
        [rms(0), rms(1), peak(0), peak(1), lift(0), lift(1)]
    }

    fn assert_close(actual: [f64; 6], expected: [f64; 6], what: &str) {
        for (a, e) in actual.into_iter().zip(expected) {
            assert!(
                (a - e).abs() <= 1e-12 * e.abs(),
                "{what}: {actual:?} vs {expected:?}"
            );
        }
    }

    #[test]
    fn a_non_zero_external_input_at_the_start_time_is_in_the_tyre_load_measures() {
        let p = Parameters {
            road_type: RoadType::External,
            ..Parameters::default()
        };
        let loads = static_wheel_loads(&p);
        // The front tyre compressed, the rear one pulled off the road (its dynamic
        // force below minus its static load) from the start time on.
        let input = ExternalRoad {
            z_p1: 0.01,
            z_p2: -0.05,
            dz_p1: 0.0,
            dz_p2: 0.0,
        };
        let mut sim = started(&p);
        sim.do_step(p.h_internal, &input).expect("valid step");
        let o = sim.outputs();
        assert_eq!(
            sim.run.aggregates.samples, 2,
            "the start time and one grid point"
        );
        let at_start = [p.k_p1 * input.z_p1, p.k_p2 * input.z_p2];
        let at_first = [p.k_p1 * (o.z_p1 - o.z_1), p.k_p2 * (o.z_p2 - o.z_2)];
        assert!(
            at_start[1] < -loads[1],
            "the rear tyre lifts off at the start"
        );
        assert!(
            at_start[0].abs() > at_first[0].abs() && at_start[1].abs() > at_first[1].abs(),
            "the wheels follow the road, so the start sets the peaks"
        );
        let measured = tyre_loads(&o);
        assert_close(
            measured,
            tyre_loads_of(&[at_start, at_first], loads),
            "external",
        );
        assert_eq!(
            (o.lift_off_1, o.lift_off_2),
            (0.0, 1.0),
            "both samples of the rear tyre lifted off"
        );
        // The same from a state saved at the start time with another input: the start
        // sample is the input the run starts with.
        let mut again = started(&p);
        let saved = again.state();
        again.do_step(p.h_internal, &NO_INPUT).expect("valid step");
        again.set_state(&saved).expect("a state of this simulator");
        again.do_step(p.h_internal, &input).expect("valid step");
        assert_eq!(tyre_loads(&again.outputs()), measured);
    }

    #[test]
    fn a_road_not_flat_at_the_start_time_is_in_the_tyre_load_measures_built_in_or_external() {
        // At 0.55 s the front wheel is on top of the first bump.
        let bump = bump_run();
        let start_time = 0.55;
        let loads = static_wheel_loads(&bump);
        let mut built_in = Simulator::new();
        built_in
            .initialize(&bump, start_time)
            .expect("valid parameters");
        let at_start = built_in.outputs();
        assert!(
            at_start.z_p1 > 0.04 && at_start.z_p2 == 0.0,
            "{}",
            at_start.z_p1
        );
        let start_forces = [bump.k_p1 * at_start.z_p1, bump.k_p2 * at_start.z_p2];
        assert_close(
            tyre_loads(&at_start),
            tyre_loads_of(&[start_forces], loads),
            "built-in, at the start",
        );
        // An external road fed with the same heights gives the same measures.
        let external = Parameters {
            road_type: RoadType::External,
            ..bump.clone()
        };
        let mut fed = Simulator::new();
        fed.initialize(&external, start_time)
            .expect("valid parameters");
        let h = bump.h_internal;
        for k in 0..500 {
            let t = start_time + k as f64 * h;
            let (now, next) = (bump_under_wheels(&bump, t), bump_under_wheels(&bump, t + h));
            let input = ExternalRoad {
                z_p1: now[0],
                z_p2: now[1],
                dz_p1: (next[0] - now[0]) / h,
                dz_p2: (next[1] - now[1]) / h,
            };
            built_in.step_from(t, h, &NO_INPUT).expect("valid step");
            fed.step_from(t, h, &input).expect("valid step");
        }
        let (b, f) = (tyre_loads(&built_in.outputs()), tyre_loads(&fed.outputs()));
        assert!(
            b[2] >= start_forces[0] / loads[0],
            "the start counts in the peak"
        );
        for (built, external) in b.into_iter().zip(f) {
            assert!(
                (built - external).abs() <= 1e-9 * built.abs(),
                "{b:?} vs {f:?}"
            );
        }
    }

    /// Every corner of the design box of MODEL.md §1.4, on the default random road.
    fn design_box_corners() -> Vec<Parameters> {
        (0..128u32)
            .map(|corner| {
                let pick =
                    |bit: u32, low: f64, high: f64| if corner >> bit & 1 == 1 { high } else { low };
                Parameters {
                    k_ss: pick(0, 50_000.0, 150_000.0),
                    c_ss: pick(1, 1_000.0, 4_000.0),
                    k_s1: pick(2, 10_000.0, 20_000.0),
                    c_s1: pick(3, 500.0, 2_000.0),
                    k_s2: pick(4, 10_000.0, 20_000.0),
                    c_s2: pick(5, 500.0, 2_000.0),
                    r: pick(6, 0.0, 0.5),
                    ..Parameters::default()
                }
            })
            .collect()
    }

    /// The box's 128 corners, then `random` designs drawn in it ([`random_designs`]).
    fn corners_and_random(random: usize) -> Vec<Parameters> {
        let mut designs = design_box_corners();
        designs.extend(random_designs(random));
        designs
    }

    /// `count` designs drawn uniformly from the design box of MODEL.md §1.4 (seeded).
    fn random_designs(count: usize) -> Vec<Parameters> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        let box_ = design_box_corners();
        let (low, high) = (&box_[0], &box_[127]);
        (0..count)
            .map(|_| {
                let mut pick = |l: f64, h: f64| l + (h - l) * rng.random::<f64>();
                Parameters {
                    k_ss: pick(low.k_ss, high.k_ss),
                    c_ss: pick(low.c_ss, high.c_ss),
                    k_s1: pick(low.k_s1, high.k_s1),
                    c_s1: pick(low.c_s1, high.c_s1),
                    k_s2: pick(low.k_s2, high.k_s2),
                    c_s2: pick(low.c_s2, high.c_s2),
                    r: pick(low.r, high.r),
                    ..Parameters::default()
                }
            })
            .collect()
    }

    /// Every output and the whole state, bit for bit (`-0.0` and `0.0` differ).
    fn bits(sim: &Simulator) -> (String, Vec<u8>) {
        (format!("{:?}", sim.outputs()), sim.state().to_bytes())
    }

    #[test]
    fn the_fused_loop_gives_the_generic_loops_numbers_bit_for_bit() {
        for params in corners_and_random(32) {
            let fused = run_in_steps(&params, &[2.5003, 2.4997]);
            assert!(fused.dynamics.fused.is_some(), "fused loop at {params:?}");
            let mut generic = started(&params);
            generic.dynamics.fused = None;
            for h in [2.5003, 2.4997] {
                generic.do_step(h, &NO_INPUT).expect("valid step");
            }
            assert_eq!(bits(&fused), bits(&generic), "at {params:?}");
        }
    }

    /// Every output but the four weighted ones, as bits.
    fn unweighted_bits(o: &Outputs) -> Vec<u64> {
        let weighted = Outputs {
            awk_seat: 0.0,
            vdv_seat: 0.0,
            crest_seat: 0.0,
            acc_seat_wk: 0.0,
            ..*o
        };
        format!("{weighted:?}").bytes().map(u64::from).collect()
    }

    #[test]
    fn the_weighting_switch_changes_only_the_weighted_outputs() {
        // The fused loop (every corner and random designs), the dense recurrence, and
        // steps that end between grid points (fractional steps without the filter).
        for params in corners_and_random(16) {
            let off = Parameters {
                iso_weighting: false,
                ..params.clone()
            };
            let steps = [2.5003, 0.0123, 2.4874];
            let (with, without) = (run_in_steps(&params, &steps), run_in_steps(&off, &steps));
            assert!(
                without.dynamics.fused.is_some(),
                "the fused loop at {off:?}"
            );
            let (w, o) = (with.outputs(), without.outputs());
            assert_eq!(unweighted_bits(&w), unweighted_bits(&o), "at {params:?}");
            assert!(w.awk_seat > 0.0 && w.acc_seat_wk.is_finite());
            for value in [o.awk_seat, o.vdv_seat, o.crest_seat, o.acc_seat_wk] {
                assert!(
                    value.is_nan(),
                    "a weighted output is NaN with the switch off"
                );
            }
            assert!(o.dtl_rms_1 > 0.0 && o.peak_acc_seat > 0.1);
            assert_eq!(without.run.grid_filter, [0.0; FILTER_STATES]);
            assert_eq!(without.run.measures.weighted_sum_of_squares, 0.0);
        }
        for params in [Parameters::default(), design_box_corners().remove(77)] {
            let off = Parameters {
                iso_weighting: false,
                ..params.clone()
            };
            let (mut with, mut without) = (started(&params), started(&off));
            with.dynamics.force_dense(&params);
            without.dynamics.force_dense(&off);
            for h in [1.2345, 3.7655] {
                with.do_step(h, &NO_INPUT).expect("valid step");
                without.do_step(h, &NO_INPUT).expect("valid step");
            }
            let (w, o) = (with.outputs(), without.outputs());
            assert_eq!(
                unweighted_bits(&w),
                unweighted_bits(&o),
                "dense at {params:?}"
            );
            assert!(o.awk_seat.is_nan() && w.awk_seat > 0.0);
        }
    }

    #[test]
    fn switching_the_weighting_rebuilds_the_dynamics_and_a_state_resumes_with_it() {
        let on = Parameters::default();
        let off = Parameters {
            iso_weighting: false,
            ..on.clone()
        };
        let mut sim = started(&on);
        sim.initialize(&off, 0.0).expect("valid");
        assert!(matches!(sim.dynamics.measures.filter, FilterForm::Off));
        sim.do_step(1.0005, &NO_INPUT).expect("valid step");
        let state = sim.state();
        let mut resumed = started(&on);
        resumed
            .set_state(&state)
            .expect("a state with the switch off");
        assert!(matches!(resumed.dynamics.measures.filter, FilterForm::Off));
        for sim in [&mut sim, &mut resumed] {
            sim.do_step(1.5, &NO_INPUT).expect("valid step");
        }
        assert_eq!(bits(&sim), bits(&resumed));
        assert!(resumed.outputs().awk_seat.is_nan());
    }

    #[test]
    fn the_fused_loop_gives_the_same_bits_on_every_instruction_set() {
        // The baseline loop (software fused multiply-adds), AVX2 + FMA and AVX-512, as
        // far as the CPU has them, with the filter on and off, on 4500 grid steps of
        // the default road; and `run` (the widest the CPU has) as the simulator uses it.
        // What the CPU reports, checked here directly rather than through `simd`.
        #[cfg(target_arch = "x86_64")]
        let expected_sets = {
            use std::arch::is_x86_feature_detected as has;
            let avx2_fma = has!("avx2") && has!("fma");
            let avx512 = std::env::var_os("MFDE_FMU_NO_AVX512").is_none()
                && has!("avx512f")
                && has!("avx512dq")
                && has!("avx512vl")
                && avx2_fma;
            1 + usize::from(avx2_fma) + usize::from(avx512)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let expected_sets = 1;
        for iso_weighting in [true, false] {
            let params = Parameters {
                iso_weighting,
                ..Parameters::default()
            };
            let mut sim = started(&params);
            sim.do_step(0.5, &NO_INPUT).expect("valid step");
            let inputs = sim
                .road
                .grid_inputs(&sim.run.params, 0.0, 500, 4500)
                .to_vec();
            let fused = sim.dynamics.fused.as_ref().expect("the fused loop");
            // The static loads, and loads light enough that the wheels lift off (to
            // count lift-off samples on every instruction set).
            let static_loads = sim.dynamics.static_loads;
            for loads in [static_loads, static_loads.map(|load| load * 1e-3)] {
                let results: Vec<(String, SimState)> = InstructionSet::available()
                    .into_iter()
                    .map(|set| {
                        let mut state = sim.run.clone();
                        fused.run_on(set, &mut state, &inputs, loads);
                        (format!("{:?}", set.kind()), state)
                    })
                    .collect();
                assert_eq!(results.len(), expected_sets, "every instruction set ran");
                let mut dispatched = sim.run.clone();
                fused.run(&mut dispatched, &inputs, loads);
                let baseline = results[0].1.to_bytes();
                for (name, state) in results.iter().chain([&("run".to_owned(), dispatched)]) {
                    assert_eq!(
                        state.to_bytes(),
                        baseline,
                        "{name} against the baseline, iso_weighting = {iso_weighting}, \
                         loads {loads:?}"
                    );
                }
                let state = &results[0].1;
                assert!(state.aggregates.peak[0] > 0.1, "the road moved the seat");
                assert!(state.measures.tyre_peak[0] > 100.0, "the tyre forces moved");
                if iso_weighting {
                    assert!(state.measures.weighted_peak > 0.01, "a_w moved");
                }
                let lifted = state.measures.lift_off_samples;
                if loads == static_loads {
                    assert_eq!(lifted, sim.run.measures.lift_off_samples, "no lift-off");
                } else {
                    assert!(
                        lifted
                            .iter()
                            .zip(sim.run.measures.lift_off_samples)
                            .all(|(l, s)| *l > s + 10),
                        "light wheels lift off: {lifted:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_undamped_modes_estimates_serve_the_design_box_and_the_qr_the_rest() {
        // The QR iteration is the fall-back, not the rule: the refinement from the
        // undamped modes finds every mode at nearly all corners of the box and random
        // designs in it (it misses 4 of these 384, where the two wheel hops have
        // nearly the same frequency and very different damping), and the QR's
        // estimates serve those.
        let designs = corners_and_random(256);
        let mut missed = 0;
        for params in &designs {
            let mechanics = MechanicalMatrices::new(params);
            let (a, b) = mechanics.state_space();
            if !crate::model::modes::undamped_estimates_suffice(&a, &mechanics.masses()) {
                missed += 1;
                let outputs = OutputMap::new(params);
                let modal =
                    ModalStep::new((&a, &b, &mechanics.masses()), &outputs, params.h_internal);
                assert!(modal.is_some(), "no modal form at {params:?}");
            }
        }
        assert!(
            missed * 100 <= 3 * designs.len(),
            "{missed} of {} designs need the QR",
            designs.len()
        );
    }

    #[test]
    fn newtons_refinement_serves_the_design_box_alike_with_every_instruction_set() {
        // Newton's method in the undamped modes' basis is the rule, inverse iteration
        // its fall-back: it serves nearly every eigenpair of the box's corners and
        // random designs, with the same bits whatever the vector width, and what its
        // check in the modal basis accepts is an eigenpair of A to rounding.
        let designs = corners_and_random(256);
        let (mut served, mut total) = (0, 0);
        for params in &designs {
            let mechanics = MechanicalMatrices::new(params);
            let (a, _) = mechanics.state_space();
            let (s, t) = crate::model::modes::newton_serves(&a, &mechanics.masses());
            (served, total) = (served + s, total + t);
        }
        assert!(
            total >= 5 * designs.len(),
            "{total} eigenpairs: a block each at least"
        );
        assert!(
            served * 100 >= 97 * total,
            "Newton served {served} of {total} eigenpairs"
        );
    }

    #[test]
    fn the_closed_form_modal_setup_matches_the_matrix_exponential_over_the_design_box() {
        // The modal form's coefficients come from the eigen-decomposition alone; the
        // dense form's from the 14x14 exponential. In the modal basis of the former,
        // `W^-1 Phi W` must be the block rotation, `W^-1 (Phi G1 + G0)` its input
        // columns and `G1` its G1, to a few rounding errors of each column's size (at
        // most 5e-14 of the column's largest entry, measured).
        for params in corners_and_random(32) {
            let mechanics = MechanicalMatrices::new(&params);
            let (a, b) = mechanics.state_space();
            let outputs = OutputMap::new(&params);
            let h = params.h_internal;
            let modal = ModalStep::new((&a, &b, &mechanics.masses()), &outputs, h)
                .unwrap_or_else(|| panic!("dense fallback at {params:?}"));
            let (phi, g0, g1) = Discretisation::new(&a, &b, h).blocks();
            let (w, inverse) = (modal.modes(), modal.inverse_modes());
            let rotation = inverse * phi * w;
            let parts = modal.parts();
            let input = inverse * (phi * g1 + g0);
            let worst = |exact: &[f64], got: &dyn Fn(usize) -> f64| {
                let scale = exact.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
                (0..exact.len()).fold(0.0_f64, |m, i| m.max((got(i) - exact[i]).abs() / scale))
            };
            for j in 0..STATES {
                let block = parts.blocks[j / 2];
                let column: Vec<f64> = rotation.column(j).iter().copied().collect();
                let difference = worst(&column, &|i| match (i / 2 == j / 2, i % 2, j % 2) {
                    (false, _, _) => 0.0,
                    (true, row, col) => block[2 * row + col],
                });
                assert!(
                    difference < 1e-12,
                    "R column {j}: {difference:.1e} at {params:?}"
                );
            }
            for j in 0..INPUTS {
                let column: Vec<f64> = input.column(j).iter().copied().collect();
                let difference = worst(&column, &|i| parts.input[j][i]);
                assert!(
                    difference < 1e-12,
                    "input {j}: {difference:.1e} at {params:?}"
                );
                let column: Vec<f64> = g1.column(j).iter().copied().collect();
                let difference = worst(&column, &|i| modal.g1()[(i, j)]);
                assert!(
                    difference < 1e-12,
                    "G1 column {j}: {difference:.1e} at {params:?}"
                );
            }
        }
    }

    #[test]
    fn modal_and_dense_forms_agree_over_the_design_box() {
        for params in corners_and_random(32) {
            let modal = run_in_steps(&params, &[5.0]);
            assert!(
                modal.dynamics.modal().is_some(),
                "dense fallback at {params:?}"
            );
            let mut dense = started(&params);
            dense.dynamics.force_dense(&params);
            dense.do_step(5.0, &NO_INPUT).expect("valid step");
            let (m, d) = (modal.outputs(), dense.outputs());
            let pairs = [
                (m.peak_acc_seat, d.peak_acc_seat),
                (m.peak_v_1, d.peak_v_1),
                (m.peak_v_2, d.peak_v_2),
                (m.peak_d_1, d.peak_d_1),
                (m.peak_d_2, d.peak_d_2),
                (m.rms_acc_seat, d.rms_acc_seat),
                (m.min_acc_seat, d.min_acc_seat),
                (m.z_s, d.z_s),
            ];
            for (modal_value, dense_value) in pairs {
                let relative = (modal_value - dense_value).abs() / dense_value.abs().max(1e-6);
                assert!(
                    relative < 1e-9,
                    "{modal_value} vs {dense_value} at {params:?}"
                );
            }
        }
    }

    #[test]
    fn steps_from_the_masters_communication_points_stay_on_the_grid_and_summed_ones_drift() {
        let params = Parameters {
            road_type: RoadType::External,
            ..Parameters::default()
        };
        let (h, steps) = (1e-3, 120_000);
        let mut summed = started(&params);
        let mut from_master = started(&params);
        for k in 0..steps {
            summed.do_step(h, &NO_INPUT).unwrap();
            from_master.step_from(k as f64 * h, h, &NO_INPUT).unwrap();
        }
        assert!(
            !summed.dynamics.fractional.is_empty(),
            "the sum of the steps drifts off the grid"
        );
        assert!(
            from_master.dynamics.fractional.is_empty(),
            "no fractional discretisation is made"
        );
        assert_eq!(from_master.state().grid_index, steps);
        let error = from_master.step_from(0.0, h, &NO_INPUT).unwrap_err();
        assert!(error.0.contains("start each step where the last one ended"));
    }

    #[test]
    fn a_reset_simulator_reads_as_a_new_one_and_keeps_its_discretisations() {
        let design = Parameters {
            k_ss: 60_000.0,
            ..bump_run()
        };
        let mut sim = run_in_steps(&design, &[1.5]);
        sim.reset().unwrap();
        assert_eq!(sim.outputs(), Simulator::new().outputs());
        assert_eq!(sim.state(), Simulator::new().state());
        assert!(
            sim.kept.iter().any(|d| d.key == design.dynamics_key()),
            "the design's discretisation is kept"
        );
    }

    #[test]
    fn invalid_steps_and_parameters_are_refused() {
        let mut sim = started(&Parameters::default());
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(sim.do_step(h, &NO_INPUT).is_err(), "step {h}");
        }
        let err = sim
            .initialize(
                &Parameters {
                    i_s: 0.0,
                    ..Parameters::default()
                },
                0.0,
            )
            .unwrap_err();
        assert!(err.0.contains("I_s"));
        // Each value at or above its smallest accepted one; together beyond any vehicle.
        let absurd = Parameters {
            m_1: crate::model::params::MIN_MASS,
            k_p1: 1e12,
            ..Parameters::default()
        };
        assert!(
            sim.initialize(&absurd, 0.0)
                .unwrap_err()
                .0
                .contains("fastest rate")
        );
        assert!(
            sim.do_step(1e6, &NO_INPUT)
                .unwrap_err()
                .0
                .contains("h_internal")
        );
    }
}
