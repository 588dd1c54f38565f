//! The paper's comparison as data, from the run directories of its five optimisations (written
//! by `mfde optimize`, one subdirectory per preset): our points (A, B1-B3, the trade-off
//! points C1-C4 and F), the literature points re-evaluated on the same road through the
//! same evaluation plan as the optimisation, dominance verdicts per plane and in the
//! five-objective space, the fronts projected on the four `peak_acc_seat` planes
//! (Figures 7-10), the Monte Carlo of C1 against C'1 and C''1 and of F against F'
//! (Figures 6 and 11), every point scored by the field's measures on the same roads
//! ([`super::measures`]) and the double-bump response of F and F' (Figure 13).
//!
//! The literature's printed objectives come from an unknown road realisation (MODEL.md §3),
//! so every comparison here uses values on our road; the printed ones only show orders
//! of magnitude.

use std::path::Path;

use anyhow::Context;

use super::literature::{DESIGN_VARIABLES, Design, PAPER_OBJECTIVES, literature_points};
use super::measures::{FieldMeasures, field_measures};
use super::montecarlo::{self, MonteCarlo};
use super::response::{self, Response, Road};
use crate::experiment::config::ExperimentConfig;
use crate::experiment::pool::FmuPool;
use crate::experiment::presets::preset;
use crate::experiment::tradeoff::tradeoff_point;
use crate::fmi::Fmu;
use crate::optim::population::dominates;

/// The five-objective preset.
pub const FIVE_OBJECTIVE_PRESET: &str = "paper-5obj";

/// The bi-objective presets in plane order: plane `k` (1-4) is (`peak_acc_seat`,
/// `PAPER_OBJECTIVES[k]`), whose trade-off point is `C<k>`.
pub const PLANE_PRESETS: [&str; 4] = [
    "paper-acc-v1",
    "paper-acc-v2",
    "paper-acc-d1",
    "paper-acc-d2",
];

/// One design and its objectives as a run saw them.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// Design variables in the run's order.
    pub design: Vec<f64>,
    /// Objectives in the run's order.
    pub objectives: Vec<f64>,
}

/// The final population of one run, read back from its `front.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The preset.
    pub preset: String,
    /// Design variable names, in column order.
    pub variables: Vec<String>,
    /// Objective names, in column order.
    pub objectives: Vec<String>,
    /// The first non-dominated front.
    pub first_front: Vec<Member>,
    /// The rest of the final population (failed evaluations left out).
    pub dominated: Vec<Member>,
    /// The trade-off point of the first front (MODEL.md §3).
    pub tradeoff: Member,
}

/// Reads the run of `preset_name` in `dir`; column names follow the preset's problem on
/// `model`.
pub fn read_run(
    dir: &Path,
    preset_name: &str,
    model: &crate::fmi::ModelDescription,
) -> anyhow::Result<RunResult> {
    let config = ExperimentConfig::parse(preset(preset_name)?, preset_name)?;
    let spec = config.problem_spec(model)?;
    let variables: Vec<String> = spec.design.iter().map(|d| d.name.clone()).collect();
    let objectives: Vec<String> = spec.objectives.iter().map(|o| o.label.clone()).collect();
    let path = dir.join("front.csv");
    let mut reader = csv::Reader::from_path(&path).with_context(|| {
        format!(
            "cannot read {}; did `mfde optimize` finish?",
            path.display()
        )
    })?;
    let header = reader.headers()?.clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{} has no column `{name}`", path.display()))
    };
    let variable_columns = variables
        .iter()
        .map(|v| column(v))
        .collect::<Result<Vec<_>, _>>()?;
    let objective_columns = objectives
        .iter()
        .map(|o| column(o))
        .collect::<Result<Vec<_>, _>>()?;
    let rank_column = column("rank")?;
    let (mut first_front, mut dominated) = (Vec::new(), Vec::new());
    for record in reader.records() {
        let record = record.with_context(|| format!("{} is not valid CSV", path.display()))?;
        let numbers = |columns: &[usize]| -> Option<Vec<f64>> {
            columns
                .iter()
                .map(|&c| record.get(c)?.parse().ok())
                .collect()
        };
        let (Some(design), Some(values)) =
            (numbers(&variable_columns), numbers(&objective_columns))
        else {
            continue; // a failed evaluation has empty objective cells
        };
        let member = Member {
            design,
            objectives: values,
        };
        if record.get(rank_column) == Some("0") {
            first_front.push(member);
        } else {
            dominated.push(member);
        }
    }
    let front_objectives: Vec<Vec<f64>> =
        first_front.iter().map(|m| m.objectives.clone()).collect();
    let choice = tradeoff_point(&front_objectives)
        .with_context(|| format!("{} has no successful first-front member", path.display()))?;
    Ok(RunResult {
        preset: preset_name.to_owned(),
        variables,
        objectives,
        tradeoff: first_front[choice.index].clone(),
        first_front,
        dominated,
    })
}

/// A design with all five objectives on our road.
#[derive(Clone, Debug, PartialEq)]
pub struct EvaluatedPoint {
    /// Label (`C1 (ours)`, `C'1`, ...).
    pub label: String,
    /// `ours`, or the literature source (`seed`, `ref10 MUGA`, `ref12 PSO-GA`).
    pub source: String,
    /// How the point was chosen.
    pub found_by: String,
    /// Design variables in [`DESIGN_VARIABLES`] order.
    pub design: [f64; 7],
    /// Objectives on our road in [`PAPER_OBJECTIVES`] order (NaN if the run failed).
    pub objectives: [f64; 5],
    /// The paper's printed objectives (literature points only).
    pub printed: Option<[f64; 5]>,
}

impl EvaluatedPoint {
    /// The point in plane `k` (1-4): (`peak_acc_seat`, `PAPER_OBJECTIVES[k]`).
    pub fn in_plane(&self, k: usize) -> [f64; 2] {
        [self.objectives[0], self.objectives[k]]
    }
}

/// Where a literature point is judged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// Plane `k` (1-4) against our `C<k>` and our bi-objective front `k`.
    Plane(usize),
    /// All five objectives against our `F` and our five-objective front.
    Five,
}

impl Space {
    /// The point's objectives in this space.
    pub fn project(&self, point: &EvaluatedPoint) -> Vec<f64> {
        match self {
            Space::Plane(k) => point.in_plane(*k).to_vec(),
            Space::Five => point.objectives.to_vec(),
        }
    }

    /// Human-readable name.
    pub fn describe(&self) -> String {
        match self {
            Space::Plane(k) => format!("(peak_acc_seat, {})", PAPER_OBJECTIVES[*k]),
            Space::Five => "all five objectives".to_owned(),
        }
    }
}

/// The dominance relations of one literature point with our results in one space.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// The literature point.
    pub point: String,
    /// Where it is judged.
    pub space: Space,
    /// Our point it is compared with (`C1 (ours)`, ..., `F (ours)`).
    pub ours: String,
    /// Our point dominates the literature point.
    pub ours_dominates: bool,
    /// The literature point dominates ours.
    pub it_dominates_ours: bool,
    /// Members of our final first front that dominate the literature point.
    pub front_dominating: usize,
    /// Members of our final first front that the literature point dominates.
    pub front_dominated: usize,
    /// Size of our first front.
    pub front_size: usize,
}

impl Verdict {
    /// One sentence saying what the relation is.
    pub fn sentence(&self) -> String {
        let relation = match (self.ours_dominates, self.it_dominates_ours) {
            (true, _) => format!("{} dominates {}", self.ours, self.point),
            (_, true) => format!("{} dominates {}", self.point, self.ours),
            _ => format!(
                "{} and {} do not dominate each other",
                self.ours, self.point
            ),
        };
        format!(
            "{relation}; {} of our {} front members dominate {}, {} dominates {} of them",
            self.front_dominating, self.front_size, self.point, self.point, self.front_dominated
        )
    }
}

/// The spaces in which the paper discusses each literature point: `Ck`, `C'k`, `C''k`
/// in plane `k`; B1, B2 and B3 in the planes of their objective (v_1, v_2, d_2); A, the
/// best seat acceleration over all bi-objective fronts, in every plane; F and F' in all
/// five objectives.
pub fn spaces_of(label: &str) -> Vec<Space> {
    match label {
        "A" => (1..=4).map(Space::Plane).collect(),
        "B1" => vec![Space::Plane(1)],
        "B2" => vec![Space::Plane(2)],
        "B3" => vec![Space::Plane(4)],
        "F" | "F'" => vec![Space::Five],
        other => other
            .chars()
            .last()
            .and_then(|c| c.to_digit(10))
            .filter(|k| (1..=4).contains(k))
            .map(|k| vec![Space::Plane(k as usize)])
            .unwrap_or_default(),
    }
}

/// Everything `mfde paper` reports.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperResults {
    /// The four bi-objective runs in plane order, then the five-objective run.
    pub runs: Vec<RunResult>,
    /// Our points, then the literature's, all on our road.
    pub points: Vec<EvaluatedPoint>,
    /// One verdict per literature point and space.
    pub verdicts: Vec<Verdict>,
    /// C1 (ours), C1 (paper), C'1, C''1, F (ours), F (paper), F' on the random roads.
    pub monte_carlo: MonteCarlo,
    /// Every point, ours and the literature's, on the same roads.
    pub all_points_monte_carlo: MonteCarlo,
    /// Every point scored by the field's measures over those roads.
    pub field_measures: FieldMeasures,
    /// F (ours), F (paper), F' on the double bump.
    pub double_bump: Response,
    /// The unit of each of the paper's objectives, from the model description.
    pub objective_units: Vec<Option<String>>,
}

/// Designs of the Monte Carlo figures: Figure 6, then Figure 11.
pub const MONTE_CARLO_GROUPS: [&[&str]; 2] = [
    &["C1 (ours)", "C1 (paper)", "C'1", "C''1"],
    &["F (ours)", "F (paper)", "F'"],
];

/// Designs of the double-bump figure.
pub const DOUBLE_BUMP_DESIGNS: [&str; 3] = ["F (ours)", "F (paper)", "F'"];

/// Reads the five runs under `out`, evaluates every point on the optimisation road,
/// judges the literature points, runs every point over `roads` random roads (the
/// Monte Carlo of the figures is the selection of its designs, and every point is
/// scored by the field's measures) and the double bump.
pub fn analyse(fmu: &Fmu, out: &Path, roads: u32, threads: usize) -> anyhow::Result<PaperResults> {
    let runs = PLANE_PRESETS
        .iter()
        .chain(std::iter::once(&FIVE_OBJECTIVE_PRESET))
        .map(|name| read_run(&out.join(name), name, fmu.model_description()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let points = evaluate_points(fmu, &our_points(&runs), threads)?;
    let verdicts = judge(&runs, &points);
    let by_label = |label: &str| -> anyhow::Result<Design> {
        let point = points
            .iter()
            .find(|p| p.label == label)
            .with_context(|| format!("no point labelled {label}"))?;
        Ok(design_of(&point.label, &point.design))
    };
    let every_design: Vec<Design> = points
        .iter()
        .map(|p| design_of(&p.label, &p.design))
        .collect();
    let all_points_monte_carlo =
        montecarlo::run_monte_carlo(fmu, &every_design, 1, roads, threads)?;
    let figure_designs = MONTE_CARLO_GROUPS
        .iter()
        .flat_map(|group| group.iter())
        .map(|label| {
            all_points_monte_carlo
                .designs
                .iter()
                .position(|d| d == label)
                .with_context(|| format!("no point labelled {label}"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let monte_carlo = all_points_monte_carlo.subset(&figure_designs);
    let field_measures = field_measures(&all_points_monte_carlo);
    let bump_designs = DOUBLE_BUMP_DESIGNS
        .iter()
        .map(|label| by_label(label))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let double_bump = response::run_response(fmu, &bump_designs, Road::DoubleBump)?;
    let model = fmu.model_description();
    let objective_units = PAPER_OBJECTIVES
        .iter()
        .map(|o| {
            let variable = model.variable(o).ok()?;
            model.unit(variable).map(str::to_owned)
        })
        .collect();
    Ok(PaperResults {
        runs,
        points,
        verdicts,
        monte_carlo,
        all_points_monte_carlo,
        field_measures,
        double_bump,
        objective_units,
    })
}

fn design_of(label: &str, values: &[f64; 7]) -> Design {
    Design {
        label: label.to_owned(),
        assignments: DESIGN_VARIABLES
            .iter()
            .map(|n| (*n).to_owned())
            .zip(values.iter().copied())
            .collect(),
    }
}

/// Our named points (label, found by, design in [`DESIGN_VARIABLES`] order): A, B1, B2,
/// B3 (extremes of the bi-objective fronts, as the paper's), C1-C4 and F.
fn our_points(runs: &[RunResult]) -> Vec<(String, String, [f64; 7])> {
    let in_order = |run: &RunResult, member: &Member| -> [f64; 7] {
        DESIGN_VARIABLES.map(|name| {
            run.variables
                .iter()
                .position(|v| v == name)
                .map_or(f64::NAN, |k| member.design[k])
        })
    };
    let best = |run: &RunResult, objective: usize| {
        run.first_front
            .iter()
            .min_by(|a, b| a.objectives[objective].total_cmp(&b.objectives[objective]))
            .map(|m| in_order(run, m))
    };
    let mut points = Vec::new();
    let a = runs[..4]
        .iter()
        .flat_map(|run| run.first_front.iter().map(move |m| (run, m)))
        .min_by(|(_, a), (_, b)| a.objectives[0].total_cmp(&b.objectives[0]));
    if let Some((run, member)) = a {
        points.push(ours(
            "A",
            "best peak_acc_seat (bi-objective fronts)",
            in_order(run, member),
        ));
    }
    for (label, run, objective) in [("B1", 0, 1), ("B2", 1, 1), ("B3", 3, 1)] {
        if let Some(design) = best(&runs[run], objective) {
            let found_by = format!("best {}", runs[run].objectives[objective]);
            points.push(ours(label, &found_by, design));
        }
    }
    for (k, run) in runs.iter().enumerate() {
        let label = if k < 4 {
            format!("C{}", k + 1)
        } else {
            "F".to_owned()
        };
        let found_by = format!("trade-off ({})", run.objectives.join("; "));
        points.push(ours(&label, &found_by, in_order(run, &run.tradeoff)));
    }
    points
}

fn ours(label: &str, found_by: &str, design: [f64; 7]) -> (String, String, [f64; 7]) {
    (format!("{label} (ours)"), found_by.to_owned(), design)
}

/// Evaluates our points and every literature point with the five-objective preset's
/// plan: the optimisation road, horizon and aggregates.
fn evaluate_points(
    fmu: &Fmu,
    ours: &[(String, String, [f64; 7])],
    threads: usize,
) -> anyhow::Result<Vec<EvaluatedPoint>> {
    let config = ExperimentConfig::parse(preset(FIVE_OBJECTIVE_PRESET)?, FIVE_OBJECTIVE_PRESET)?;
    let spec = config.problem_spec(fmu.model_description())?;
    let names: Vec<String> = spec.design.iter().map(|d| d.name.clone()).collect();
    let mut points: Vec<EvaluatedPoint> = ours
        .iter()
        .map(|(label, found_by, design)| EvaluatedPoint {
            label: label.clone(),
            source: "ours".to_owned(),
            found_by: found_by.clone(),
            design: *design,
            objectives: [f64::NAN; 5],
            printed: None,
        })
        .collect();
    points.extend(literature_points().iter().map(|p| EvaluatedPoint {
        label: literature_label(&p.label),
        source: p.source.clone(),
        found_by: p.found_by.clone(),
        design: p.design,
        objectives: [f64::NAN; 5],
        printed: Some(p.printed),
    }));
    let jobs = points
        .iter()
        .map(|p| design_of(&p.label, &p.design).values_of(&names))
        .collect::<Result<Vec<_>, _>>()?;
    let pool = FmuPool::new(fmu, spec.plan.clone(), threads)?;
    let order: Vec<Option<usize>> = PAPER_OBJECTIVES
        .iter()
        .map(|o| spec.objectives.iter().position(|s| s.label == *o))
        .collect();
    for (point, outcome) in points.iter_mut().zip(pool.evaluate_jobs(&jobs)) {
        if let Ok(values) = outcome {
            for (k, index) in order.iter().enumerate() {
                point.objectives[k] = index.map_or(f64::NAN, |i| values[i]);
            }
        }
    }
    Ok(points)
}

/// The seed paper's own points get "(paper)" to tell them from ours; the references'
/// primed labels are unique already.
fn literature_label(label: &str) -> String {
    if label.contains('\'') {
        label.to_owned()
    } else {
        format!("{label} (paper)")
    }
}

/// One verdict per literature point (`source` other than `ours`) and space of
/// [`spaces_of`]: against our `C<k> (ours)` and `runs[k - 1]` in plane `k`, against
/// `F (ours)` and `runs[4]` in all five objectives.
pub fn judge(runs: &[RunResult], points: &[EvaluatedPoint]) -> Vec<Verdict> {
    let mut verdicts = Vec::new();
    for point in points.iter().filter(|p| p.source != "ours") {
        let bare = point.label.trim_end_matches(" (paper)");
        for space in spaces_of(bare) {
            let (ours_label, run) = match space {
                Space::Plane(k) => (format!("C{k} (ours)"), &runs[k - 1]),
                Space::Five => ("F (ours)".to_owned(), &runs[4]),
            };
            let Some(our_point) = points.iter().find(|p| p.label == ours_label) else {
                continue;
            };
            let (mine, theirs) = (space.project(our_point), space.project(point));
            verdicts.push(Verdict {
                point: point.label.clone(),
                space,
                ours: ours_label,
                ours_dominates: dominates(&mine, &theirs),
                it_dominates_ours: dominates(&theirs, &mine),
                front_dominating: count(&run.first_front, |m| dominates(&m.objectives, &theirs)),
                front_dominated: count(&run.first_front, |m| dominates(&theirs, &m.objectives)),
                front_size: run.first_front.len(),
            });
        }
    }
    verdicts
}

fn count(members: &[Member], predicate: impl Fn(&Member) -> bool) -> usize {
    members.iter().filter(|m| predicate(m)).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literature_points_are_judged_where_the_paper_discusses_them() {
        assert_eq!(spaces_of("C''3"), vec![Space::Plane(3)]);
        assert_eq!(spaces_of("C'1"), vec![Space::Plane(1)]);
        assert_eq!(spaces_of("C4"), vec![Space::Plane(4)]);
        assert_eq!(spaces_of("B3"), vec![Space::Plane(4)]);
        assert_eq!(spaces_of("F'"), vec![Space::Five]);
        assert_eq!(spaces_of("A").len(), 4);
        for point in literature_points() {
            assert!(!spaces_of(&point.label).is_empty(), "{}", point.label);
        }
    }

    #[test]
    fn a_verdict_states_both_directions() {
        let verdict = Verdict {
            point: "C'1".into(),
            space: Space::Plane(1),
            ours: "C1 (ours)".into(),
            ours_dominates: false,
            it_dominates_ours: false,
            front_dominating: 3,
            front_dominated: 0,
            front_size: 40,
        };
        let sentence = verdict.sentence();
        assert!(
            sentence.contains("do not dominate each other"),
            "{sentence}"
        );
        assert!(
            sentence.contains("3 of our 40 front members dominate C'1"),
            "{sentence}"
        );
    }
}
