//! The view model: plain, cloneable data the optimiser side converts its state into.
//!
//! `mfde-tui` does not depend on `mfde` (which depends on it), so everything the panels
//! draw arrives as these types. They carry values and their units, never behaviour: the
//! fuzzy controller, the dominance ranks, the trade-off point and the decisions are
//! computed by the optimiser and only displayed here.

use std::time::Duration;

/// A named physical quantity, e.g. an objective `peak_acc_seat` in `m/s^2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    pub name: String,
    pub unit: String,
}

impl Quantity {
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }

    /// `name (unit)`, the form every axis title and table heading uses.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }
}

/// A design variable with its search bounds `[lower, upper]`, in `quantity.unit`.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariable {
    pub quantity: Quantity,
    pub lower: f64,
    pub upper: f64,
}

/// A published design re-evaluated on the optimisation road (MODEL.md §3), drawn on the fronts.
#[derive(Debug, Clone, PartialEq)]
pub struct LiteraturePoint {
    pub label: String,
    /// One value per objective, in the order of [`ProblemInfo::objectives`].
    pub objectives: Vec<f64>,
}

/// The reference point of the run's hypervolume.
#[derive(Debug, Clone, PartialEq)]
pub struct HypervolumeReference {
    /// One value per objective, in the order of [`ProblemInfo::objectives`], in the
    /// objectives' own sense and units.
    pub point: Vec<f64>,
    /// True when the run derived it from its initial population (no reference given).
    pub derived: bool,
}

/// What does not change during a run; sent once, before the first snapshot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProblemInfo {
    pub objectives: Vec<Quantity>,
    pub variables: Vec<DesignVariable>,
    pub literature: Vec<LiteraturePoint>,
    /// `None` when the run computes no hypervolume (more than five objectives).
    pub hypervolume_reference: Option<HypervolumeReference>,
}

/// A triangular membership function with feet `a`, `c` and peak `b` (`a <= b <= c`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangle {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

/// A linguistic value (`Low`, `Very High`, ...) and its membership function.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzySet {
    pub name: String,
    pub triangle: Triangle,
}

/// The fuzzy controller of MODEL.md §5 as evaluated for one generation.
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyState {
    /// `gen = g / G_max`, on [0, 1].
    pub generation_input: f64,
    /// `div = D(g) / D(0)` clipped to [0, 1].
    pub diversity_input: f64,
    /// Low, Medium, High of both inputs.
    pub input_sets: [FuzzySet; 3],
    /// Very Low ... Very High.
    pub output_sets: Vec<FuzzySet>,
    /// Degree of `generation_input` in Low, Medium, High.
    pub generation_degrees: [f64; 3],
    /// Degree of `diversity_input` in Low, Medium, High.
    pub diversity_degrees: [f64; 3],
    /// The rule consequents: an index into `output_sets`, `[generation level][diversity level]`.
    pub rule_outputs: [[usize; 3]; 3],
    /// Each rule's firing strength (AND = min), `[generation level][diversity level]`.
    pub firing_strengths: [[f64; 3]; 3],
    /// The aggregated output set as a polyline of `(F, mu)` breakpoints on F in [0, 1].
    pub aggregated_output: Vec<(f64, f64)>,
    /// The centroid of `aggregated_output`: the mutation factor used this generation.
    pub centroid: f64,
}

/// One member of the population in objective space.
#[derive(Debug, Clone, PartialEq)]
pub struct RankedPoint {
    pub objectives: Vec<f64>,
    /// Non-domination rank; 0 is the first front.
    pub rank: usize,
    /// False when the design violates a constraint; the first front of a constrained
    /// run holds feasible designs only, unless none is feasible.
    pub feasible: bool,
}

/// A member of the first front with its design.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontMember {
    pub objectives: Vec<f64>,
    /// One value per design variable, in the order of [`ProblemInfo::variables`].
    pub variables: Vec<f64>,
}

/// The optimiser's state after one generation.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationSnapshot {
    /// Generations completed; 0 is the evaluated initial population.
    pub generation: usize,
    pub max_generations: usize,
    pub evaluations: u64,
    pub evaluations_per_second: f64,
    pub elapsed: Duration,
    /// The mutation factor F used for this generation.
    pub mutation_factor: f64,
    /// The diversity input `div` of this generation.
    pub diversity: f64,
    /// `None` when F is not fuzzy-controlled (a constant-F variant).
    pub fuzzy: Option<FuzzyState>,
    pub population: Vec<RankedPoint>,
    pub first_front: Vec<FrontMember>,
    /// Index into `first_front` of the smallest sum of min-max normalised objectives.
    pub trade_off: Option<usize>,
    /// Hypervolume of the first front, when the run computes it.
    pub hypervolume: Option<f64>,
    pub failed_evaluations: u64,
    pub last_failure: Option<String>,
}

/// Which road a time response was simulated on (MODEL.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Road {
    /// The fixed random road realisation the objectives are computed on.
    Optimisation,
    /// The two `(1 - cos)` bumps of MODEL.md §2.2, at 10 m/s.
    DoubleBump,
}

impl Road {
    pub fn title(self) -> &'static str {
        match self {
            Road::Optimisation => "optimisation road",
            Road::DoubleBump => "double bump",
        }
    }

    pub fn other(self) -> Road {
        match self {
            Road::Optimisation => Road::DoubleBump,
            Road::DoubleBump => Road::Optimisation,
        }
    }
}

/// The seat acceleration of one design over time, answering an `Action::RequestResponse`.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeResponse {
    /// The design that was simulated, as sent in the request.
    pub variables: Vec<f64>,
    pub road: Road,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Seat acceleration `z_c''`, m/s^2, one per sample time.
    pub seat_acceleration: Vec<f64>,
}

/// Where the run is, as the UI shows it.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    Running,
    Paused,
    Finished,
    Failed(String),
}

/// Per-generation values the UI accumulates from every snapshot it receives.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    pub generation: Vec<usize>,
    pub mutation_factor: Vec<f64>,
    pub diversity: Vec<f64>,
    pub hypervolume: Vec<Option<f64>>,
}

impl History {
    /// Appends a snapshot's values; a generation not after the last one (a restarted run)
    /// drops the later part first so the series stay ordered by generation.
    pub fn record(&mut self, snapshot: &GenerationSnapshot) {
        let keep = self
            .generation
            .partition_point(|&g| g < snapshot.generation);
        self.generation.truncate(keep);
        self.mutation_factor.truncate(keep);
        self.diversity.truncate(keep);
        self.hypervolume.truncate(keep);
        self.generation.push(snapshot.generation);
        self.mutation_factor.push(snapshot.mutation_factor);
        self.diversity.push(snapshot.diversity);
        self.hypervolume.push(snapshot.hypervolume);
    }
}
