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

use super::aggregates::Aggregates;
use super::dynamics::{
    Discretisation, InputMatrix, MechanicalMatrices, OutputMap, RoadInput, State, SystemMatrix,
};
use super::road::{RoadCache, front_wheel_position, speed};
use super::{ExternalRoad, ModelError, Outputs, Parameters, RoadType, SimState};

/// Distance to a grid point, in internal steps, below which a time is on that point.
const GRID_SNAP: f64 = 1e-7;
/// Fractions of a step are rounded to multiples of `2^-FRACTION_BITS` (below the time
/// resolution of an f64 at a few seconds for the default step), so masters that
/// repeat a step pattern reuse the cached fractional discretisations.
const FRACTION_BITS: i32 = 40;
/// How many fractional discretisations are kept.
const FRACTION_CACHE: usize = 4;
/// Upper limit of the grid index: the per-grid road inputs take 16 bytes a point.
const MAX_GRID_POINTS: f64 = 1e8;
/// Upper limit of the random road profile, 8 bytes a point.
const MAX_ROAD_POINTS: f64 = 1e8;

/// The discretisation of one parameter set, with the fractional steps met so far.
#[derive(Clone, Debug)]
struct Dynamics {
    key: [u64; 17],
    a: SystemMatrix,
    b: InputMatrix,
    grid_step: Discretisation,
    outputs: OutputMap,
    /// `(fraction in units of 2^-FRACTION_BITS steps, discretisation)`, newest last.
    fractional: Vec<(u64, Discretisation)>,
}

impl Dynamics {
    fn new(p: &Parameters) -> Self {
        let (a, b) = MechanicalMatrices::new(p).state_space();
        Dynamics {
            key: p.dynamics_key(),
            grid_step: Discretisation::new(&a, &b, p.h_internal),
            a,
            b,
            outputs: OutputMap::new(p),
            fractional: Vec::with_capacity(FRACTION_CACHE),
        }
    }

    /// The discretisation over `quantum * 2^-FRACTION_BITS` internal steps.
    fn fractional_step(&mut self, quantum: u64, h_internal: f64) -> &Discretisation {
        let position = match self.fractional.iter().position(|(q, _)| *q == quantum) {
            Some(position) => position,
            None => {
                if self.fractional.len() == FRACTION_CACHE {
                    self.fractional.remove(0);
                }
                let delta = quantum as f64 * (-FRACTION_BITS as f64).exp2() * h_internal;
                self.fractional
                    .push((quantum, Discretisation::new(&self.a, &self.b, delta)));
                self.fractional.len() - 1
            }
        };
        &self.fractional[position].1
    }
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

/// The hot loop: one exact step per grid interval, the aggregates sampled at its end.
/// `inputs[i]` is the road input at the `i`-th grid point from the current one.
fn advance_on_grid(
    step: &Discretisation,
    outputs: &OutputMap,
    state: &mut State,
    aggregates: &mut Aggregates,
    inputs: &[RoadInput],
) {
    let (mut x, mut agg) = (*state, *aggregates);
    for pair in inputs.windows(2) {
        x = step.step(&x, pair[0], pair[1]);
        agg.record(outputs.objective_signals(&x));
    }
    (*state, *aggregates) = (x, agg);
}

/// One simulator per FMU instance. It caches the generated road and the
/// discretisation across [`Simulator::initialize`] calls.
#[derive(Clone, Debug)]
pub struct Simulator {
    road: RoadCache,
    dynamics: Dynamics,
    run: SimState,
    /// Inputs of the grid points of one step on an external road (reused buffer).
    external_inputs: Vec<RoadInput>,
}

impl Default for Simulator {
    fn default() -> Self {
        Self::new()
    }
}

/// The state at the start time: at rest, one aggregate sample.
fn state_at_rest(params: &Parameters, start_time: f64) -> SimState {
    let zero = [0.0; 10];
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
    }
}

impl Simulator {
    /// A simulator at rest at t = 0 with the default parameters, ready to be
    /// initialized with the real ones.
    pub fn new() -> Simulator {
        let params = Parameters::default();
        Simulator {
            road: RoadCache::default(),
            dynamics: Dynamics::new(&params),
            run: state_at_rest(&params, 0.0),
            external_inputs: Vec::new(),
        }
    }

    fn prepare_dynamics(&mut self, p: &Parameters) {
        if self.dynamics.key != p.dynamics_key() {
            self.dynamics = Dynamics::new(p);
        }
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
        self.prepare_dynamics(params);
        self.run = state_at_rest(params, start_time);
        if params.road_type != RoadType::External {
            let input = self.road.grid_inputs(params, start_time, 0)[0];
            (self.run.grid_input, self.run.current_input) = (input, input);
        }
        Ok(())
    }

    /// Advances by `h > 0` (any length, not only multiples of h_internal), using
    /// `external` when road_type is External (ignored otherwise).
    pub fn do_step(&mut self, h: f64, external: &ExternalRoad) -> Result<(), ModelError> {
        let (run, dynamics) = (&mut self.run, &mut self.dynamics);
        if !(h.is_finite() && h > 0.0) {
            return Err(ModelError(format!(
                "communication step {h} s must be finite and > 0"
            )));
        }
        let p = &run.params;
        let end_time = run.time + h;
        check_run_length(p, run.start_time, end_time)?;
        let (last, quantum) = grid_position(p, run.start_time, end_time);
        let first = run.grid_index as usize;
        let needed = last as usize + usize::from(quantum > 0);
        let inputs: &[RoadInput] = if p.road_type == RoadType::External {
            let on_grid = grid_position(p, run.start_time, run.time).1 == 0;
            if on_grid {
                // From a grid point on, the master's new input holds: it is the left end.
                run.grid_input = [external.z_p1, external.z_p2];
            }
            self.external_inputs.clear();
            self.external_inputs.push(run.grid_input);
            for j in first + 1..=last as usize {
                let t = run.start_time + j as f64 * p.h_internal;
                self.external_inputs
                    .push(external_at(external, t - run.time));
            }
            &self.external_inputs
        } else {
            &self.road.grid_inputs(p, run.start_time, needed)[first..]
        };
        let grid_points = last as usize - first;
        advance_on_grid(
            &dynamics.grid_step,
            &dynamics.outputs,
            &mut run.grid_state,
            &mut run.aggregates,
            &inputs[..=grid_points],
        );
        run.grid_index = last;
        run.grid_input = inputs[grid_points];
        if quantum == 0 {
            (run.current_state, run.current_input) = (run.grid_state, run.grid_input);
        } else {
            let end_input = if p.road_type == RoadType::External {
                external_at(external, h)
            } else {
                // The first-order hold between the grid points: the grid model's own input.
                let fraction = quantum as f64 * (-FRACTION_BITS as f64).exp2();
                let (u0, u1) = (inputs[grid_points], inputs[grid_points + 1]);
                [
                    u0[0] + fraction * (u1[0] - u0[0]),
                    u0[1] + fraction * (u1[1] - u0[1]),
                ]
            };
            let step = dynamics.fractional_step(quantum, p.h_internal);
            run.current_state = step.step(&run.grid_state, run.grid_input, end_input);
            run.current_input = end_input;
        }
        run.time = end_time;
        Ok(())
    }

    /// The master's current time (start time plus the communication steps), s.
    pub fn time(&self) -> f64 {
        self.run.time
    }

    /// Every output of SPEC §4 at the current time.
    pub fn outputs(&self) -> Outputs {
        let run = &self.run;
        let (x, map, agg) = (&run.current_state, &self.dynamics.outputs, &run.aggregates);
        let rms = agg.rms();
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
        }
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
        self.prepare_dynamics(&state.params);
        self.run = state.clone();
        Ok(())
    }
}

/// The master's external input `dt` after the start of its step.
fn external_at(external: &ExternalRoad, dt: f64) -> RoadInput {
    [
        external.z_p1 + external.dz_p1 * dt,
        external.z_p2 + external.dz_p2 * dt,
    ]
}

/// Refuses runs whose cached grid inputs or road profile would not fit in memory.
fn check_run_length(p: &Parameters, start_time: f64, end_time: f64) -> Result<(), ModelError> {
    if (end_time - start_time) / p.h_internal > MAX_GRID_POINTS {
        return Err(ModelError(format!(
            "the run to t = {end_time} s needs more than {MAX_GRID_POINTS:e} internal steps of \
             {} s; increase h_internal or shorten the run",
            p.h_internal
        )));
    }
    let mut farthest = front_wheel_position(p, end_time).abs();
    let turning_time = if p.a != 0.0 { -p.v_0 / p.a } else { f64::NAN };
    if turning_time > start_time && turning_time < end_time {
        farthest = farthest.max(front_wheel_position(p, turning_time).abs());
    }
    if p.road_type == RoadType::Random && farthest / p.road_dx > MAX_ROAD_POINTS {
        return Err(ModelError(format!(
            "the vehicle would travel {farthest:.0} m, more than {MAX_ROAD_POINTS:e} road points \
             of {} m; increase road_dx, lower v_0 or a, or shorten the run",
            p.road_dx
        )));
    }
    Ok(())
}
