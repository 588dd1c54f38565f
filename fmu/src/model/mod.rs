//! The vehicle model, its roads and its aggregates (MODEL.md §1-4). Safe Rust, no FMI.
//!
//! CONTRACT between the model and the FMI layer (keep these names and signatures;
//! add what you need, but do not change them without updating both sides):
//!
//! - [`Parameters`]: every parameter of MODEL.md §4 as a typed field, `Default` = the
//!   MODEL.md values.
//! - [`Simulator`]: one per FMU instance. `initialize` (re)starts at a start time with
//!   a parameter set and reuses the cached road when the road parameters did not change;
//!   `do_step(h)` advances by any positive `h`; `outputs()` reads every output of MODEL.md §4.
//! - [`SimState`]: everything needed to resume a simulation bit for bit (the FMU
//!   state), with a versioned byte format checked on the way in.
//!
//! Inside: `params` (defaults, validation, cache keys), `dynamics` (M, C, K, the
//! state space, the exact first-order-hold discretisation, the linear outputs),
//! `modal` (the same recurrence in real modal form, the fast path, set up from the
//! eigen-decomposition alone), `eigenvalues` (those of the system matrix, Hessenberg QR
//! without Schur vectors, for `modal`), `fused` (the modal
//! vehicle and the decoupled filter as one vectorised grid loop), `road` (random
//! road, double bump, wheel inputs on the grid), `aggregates` (peaks, RMS, extremes),
//! `weighting` (the ISO 2631-1 W_k filter as extra states, discretised exactly with the
//! vehicle), `measures` (weighted RMS, VDV, crest factor, dynamic tyre loads, static
//! wheel loads; docs/MEASURES.md), `simulator` (grid, communication steps, caches) and
//! `state` (the V5DS bytes).

/// Which road drives the wheels (MODEL.md §2). FMI Enumeration values 0, 1, 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadType {
    /// Non-stationary random road generated from `road_seed` (MODEL.md §2.1).
    Random = 0,
    /// Two (1 - cos) bumps (MODEL.md §2.2).
    DoubleBump = 1,
    /// Road heights from the FMU inputs `z_p1_in`, `z_p2_in` (MODEL.md §2.3).
    External = 2,
}

/// Every parameter of the FMU, SI units. `Default` gives the MODEL.md values.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    /// Seat stiffness, N/m.
    pub k_ss: f64,
    /// Seat damping, N s/m.
    pub c_ss: f64,
    /// Front suspension stiffness, N/m.
    pub k_s1: f64,
    /// Front suspension damping, N s/m.
    pub c_s1: f64,
    /// Rear suspension stiffness, N/m.
    pub k_s2: f64,
    /// Rear suspension damping, N s/m.
    pub c_s2: f64,
    /// Seat position from the centre of mass, m.
    pub r: f64,
    /// Front unsprung mass, kg.
    pub m_1: f64,
    /// Rear unsprung mass, kg.
    pub m_2: f64,
    /// Seat plus driver mass, kg.
    pub m_c: f64,
    /// Sprung mass, kg.
    pub m_s: f64,
    /// Sprung-mass pitch inertia, kg m^2.
    pub i_s: f64,
    /// Front tyre stiffness, N/m.
    pub k_p1: f64,
    /// Rear tyre stiffness, N/m.
    pub k_p2: f64,
    /// Centre of mass to front axle, m.
    pub l_1: f64,
    /// Centre of mass to rear axle, m.
    pub l_2: f64,
    /// Which road drives the wheels.
    pub road_type: RoadType,
    /// Seed of the random road; the same seed gives the same road everywhere.
    pub road_seed: i32,
    /// Cut-off spatial frequency, 1/m.
    pub n_c: f64,
    /// Reference spatial frequency, 1/m.
    pub n_0: f64,
    /// Road roughness G_q(n_0), m^3.
    pub g_q: f64,
    /// Initial speed, m/s.
    pub v_0: f64,
    /// Acceleration, m/s^2.
    pub a: f64,
    /// Spatial grid of the random road, m.
    pub road_dx: f64,
    /// Bump height, m.
    pub bump_height: f64,
    /// Bump length, m.
    pub bump_length: f64,
    /// Position of the first bump, m.
    pub bump_start: f64,
    /// Distance from the first bump to the second, m.
    pub bump_spacing: f64,
    /// Internal integration step, s.
    pub h_internal: f64,
    /// Whether the ISO 2631-1 W_k filter runs (docs/MEASURES.md §1). Off, its 8 states
    /// are left out of the grid loop and `awk_seat`, `vdv_seat`, `crest_seat` and
    /// `acc_seat_wk` are NaN; every other output keeps its bits.
    pub iso_weighting: bool,
}

/// Road heights supplied by the master for `RoadType::External`, with optional time
/// derivatives (FMI `fmi2SetRealInputDerivatives`); within a step the height is
/// `z + dz * (t - t_step_start)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExternalRoad {
    pub z_p1: f64,
    pub z_p2: f64,
    pub dz_p1: f64,
    pub dz_p2: f64,
}

/// Every output of MODEL.md §4 at the current time, plus the running aggregates since the
/// start time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub acc_seat: f64,
    pub z_c: f64,
    pub z_s: f64,
    pub theta: f64,
    pub z_1: f64,
    pub z_2: f64,
    pub v_c: f64,
    pub v_s: f64,
    pub omega: f64,
    pub v_1: f64,
    pub v_2: f64,
    pub d_1: f64,
    pub d_2: f64,
    pub z_p1: f64,
    pub z_p2: f64,
    pub x: f64,
    pub speed: f64,
    pub peak_acc_seat: f64,
    pub peak_v_1: f64,
    pub peak_v_2: f64,
    pub peak_d_1: f64,
    pub peak_d_2: f64,
    pub rms_acc_seat: f64,
    pub rms_v_1: f64,
    pub rms_v_2: f64,
    pub rms_d_1: f64,
    pub rms_d_2: f64,
    pub min_acc_seat: f64,
    pub max_acc_seat: f64,
    /// W_k-weighted RMS seat acceleration since the start time (ISO 2631-1), m/s^2.
    pub awk_seat: f64,
    /// Vibration dose value of the weighted seat acceleration, m/s^1.75.
    pub vdv_seat: f64,
    /// Crest factor of the weighted seat acceleration (peak over RMS; 0 at rest).
    pub crest_seat: f64,
    /// RMS and peak dynamic tyre force over the static wheel load, per axle.
    pub dtl_rms_1: f64,
    pub dtl_rms_2: f64,
    pub dtl_peak_1: f64,
    pub dtl_peak_2: f64,
    /// Fraction of the grid samples with a negative total tyre force, per axle.
    pub lift_off_1: f64,
    pub lift_off_2: f64,
    /// W_k-weighted seat acceleration at the current time, m/s^2.
    pub acc_seat_wk: f64,
}

/// Why the model refused to do something. The message names the problem and the fix.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

mod aggregates;
mod dynamics;
mod eigenvalues;
mod fused;
mod measures;
mod modal;
mod modes;
pub(crate) mod params;
mod road;
mod simd;
mod simulator;
mod state;
mod symmetric;
mod undamped;
mod weighting;

pub use simulator::Simulator;
pub use state::SimState;
