//! The optimiser's state as the view model of `mfde-tui`: names and units of the
//! objectives and design variables, the published designs evaluated on the run's own
//! objectives, the hypervolume's reference point, one view snapshot per generation
//! (ranks, first front, fuzzy state, trade-off point), and the decision panel's
//! [`decider`], which is `mfde::experiment::decide`.
//!
//! A conversion is a copy of what the optimiser already computed, never a second
//! computation of it: the fuzzy state comes from `optim::fuzzy`, the ranks from survival.

use std::time::Duration;

use mfde_tui::{
    Decider, DecisionMethod, DecisionSettings, DesignVariable, FrontMember, FuzzySet,
    FuzzyState as ViewFuzzyState, GenerationSnapshot as ViewSnapshot, HypervolumeReference,
    LiteraturePoint, ProblemInfo, Quantity, RankedPoint, Triangle,
};

use mfde::experiment::decide::{Method, decide, ideal_and_nadir};
use mfde::experiment::tradeoff::tradeoff_point;
use mfde::optim::fuzzy::{FuzzyState, INPUT_SETS, OUTPUT_SETS, RULES, TriangularSet};
use mfde::optim::observer::{FrontMember as OptimFrontMember, GenerationSnapshot};
use mfde::optim::problem::{Problem, in_user_sense, negate_maximized};
use mfde::optim::run::{MAX_HV_OBJECTIVES, RunConfig};
use mfde::paper::literature::LiteraturePoint as PublishedPoint;

/// What the UI shows of a problem: each objective and design variable with its unit
/// (from the problem: an FMU's model description; none for a benchmark), and the
/// literature designs.
pub fn problem_info(problem: &dyn Problem, literature: Vec<LiteraturePoint>) -> ProblemInfo {
    // A dimensionless quantity's unit "1" (SI, and the model description's) is shown as
    // none: "dtl_rms_1 0.12", not "dtl_rms_1 (1) 0.12 1".
    let quantity = |name: String, unit: Option<String>| {
        Quantity::new(name, unit.filter(|u| u != "1").unwrap_or_default())
    };
    let objectives = problem
        .objective_names()
        .into_iter()
        .zip(problem.objective_units())
        .map(|(name, unit)| quantity(name, unit))
        .collect();
    let variables = problem
        .variable_names()
        .into_iter()
        .zip(problem.variable_units())
        .zip(problem.bounds())
        .map(|((name, unit), &(lower, upper))| DesignVariable {
            quantity: quantity(name, unit),
            lower,
            upper,
        })
        .collect();
    ProblemInfo {
        objectives,
        variables,
        literature,
        hypervolume_reference: None,
    }
}

/// The run's hypervolume reference point in the user's sense (the run keeps it in the
/// optimizer's, maximised objectives negated), and whether the run derived it; `None`
/// when the run computes no hypervolume.
pub fn hypervolume_reference(
    config: &RunConfig,
    maximized: &[bool],
) -> Option<HypervolumeReference> {
    let point = config.hv_reference.as_deref()?;
    (point.len() <= MAX_HV_OBJECTIVES).then(|| HypervolumeReference {
        point: negate_maximized(maximized, point),
        derived: config.derive_hv_reference,
    })
}

/// The decision panel's choices by `mfde::experiment::decide`. The view sends the first
/// front as displayed (maximised objectives in the user's sense); the methods minimise,
/// so those are negated first, and the panel's normalised reference point (0 the
/// front's ideal, 1 its nadir, per objective) becomes a point in the objectives' units.
pub fn decider(maximized: Vec<bool>) -> Decider {
    Decider::new(move |settings: &DecisionSettings, front: &[Vec<f64>]| {
        let minimised: Vec<Vec<f64>> = front
            .iter()
            .map(|objectives| negate_maximized(&maximized, objectives))
            .collect();
        decide(&minimised, &method(settings, &minimised))
            .map(|decision| decision.index)
            .map_err(|error| error.to_string())
    })
}

/// The library's method for the panel's settings on `front` (minimised).
fn method(settings: &DecisionSettings, front: &[Vec<f64>]) -> Method {
    let weights = settings.weights.clone();
    match settings.method {
        DecisionMethod::NormalisedSum => Method::NormalisedSum,
        DecisionMethod::Asf => {
            let (ideal, nadir) = ideal_and_nadir(front);
            let reference = settings
                .reference
                .iter()
                .zip(ideal.iter().zip(&nadir))
                .map(|(r, (lo, hi))| lo + r * (hi - lo))
                .collect();
            Method::Asf { reference, weights }
        }
        DecisionMethod::PseudoWeights => Method::PseudoWeights { weights },
        DecisionMethod::Knee => Method::Knee,
        DecisionMethod::Compromise => Method::Compromise {
            p: settings.p,
            weights: Some(weights),
        },
    }
}

/// The published designs as `(label, design)`, each design in the order of
/// `variable_names`. Empty when a published design lacks one of the variables: the
/// designs belong to another problem (a benchmark has `x1..xn`, the vehicle `k_ss..r`).
pub fn literature_designs(
    points: &[PublishedPoint],
    variable_names: &[String],
) -> Vec<(String, Vec<f64>)> {
    points
        .iter()
        .map(|point| {
            let design = point.to_design().values_of(variable_names).ok()?;
            Some((point.label.clone(), design))
        })
        .collect::<Option<Vec<_>>>()
        .unwrap_or_default()
}

/// The literature designs evaluated by `problem` itself, so they are drawn on the run's
/// objectives and road (MODEL.md §3: the printed values come from another road). A design
/// whose evaluation fails is left out.
pub fn literature_points(
    problem: &dyn Problem,
    designs: Vec<(String, Vec<f64>)>,
) -> Vec<LiteraturePoint> {
    let (labels, xs): (Vec<String>, Vec<Vec<f64>>) = designs.into_iter().unzip();
    let results = problem.evaluate_batch(&xs);
    labels
        .into_iter()
        .zip(results)
        .filter_map(|(label, result)| {
            result.ok().map(|evaluation| LiteraturePoint {
                label,
                objectives: in_user_sense(problem, &evaluation.objectives),
            })
        })
        .collect()
}

/// The view of one generation. `trade_off` is the first-front index of the trade-off
/// point, computed by the caller with the experiment's trade-off rule; `maximized`
/// ([`Problem::maximized`]) says which objectives to show negated back, in the user's
/// sense; `feasible` says for each member of the population whether it meets every
/// constraint (missing entries: feasible).
pub fn snapshot(
    snapshot: &GenerationSnapshot,
    trade_off: Option<usize>,
    maximized: &[bool],
    feasible: &[bool],
) -> ViewSnapshot {
    let shown = |objectives: &[f64]| negate_maximized(maximized, objectives);
    let population = snapshot
        .objectives
        .iter()
        .zip(&snapshot.ranks)
        .zip(feasible.iter().chain(std::iter::repeat(&true)))
        .filter_map(|((objectives, &rank), &feasible)| {
            objectives.as_ref().map(|objectives| RankedPoint {
                objectives: shown(objectives),
                rank,
                feasible,
            })
        })
        .collect();
    let first_front = snapshot
        .first_front
        .iter()
        .map(|member| FrontMember {
            objectives: shown(&member.objectives),
            variables: member.x.clone(),
        })
        .collect();
    let control = &snapshot.control;
    ViewSnapshot {
        generation: snapshot.generation,
        max_generations: snapshot.generations,
        evaluations: snapshot.evaluations as u64,
        evaluations_per_second: rate(snapshot.evaluations, snapshot.elapsed),
        elapsed: snapshot.elapsed,
        mutation_factor: control.mutation_factor.unwrap_or(f64::NAN),
        diversity: control.diversity.unwrap_or(f64::NAN),
        fuzzy: control.fuzzy.as_ref().map(fuzzy_state),
        population,
        first_front,
        trade_off,
        hypervolume: snapshot.hypervolume,
        failed_evaluations: snapshot.failed_evaluations as u64,
        last_failure: None,
    }
}

/// The trade-off point of a first front by the experiments' rule (MODEL.md §3: smallest sum
/// of min-max normalised objectives), as an index into `front`.
pub fn trade_off_index(front: &[OptimFrontMember]) -> Option<usize> {
    let objectives: Vec<Vec<f64>> = front.iter().map(|m| m.objectives.clone()).collect();
    tradeoff_point(&objectives).map(|point| point.index)
}

/// Evaluations per second of wall time; 0 before any time has passed.
fn rate(evaluations: usize, elapsed: Duration) -> f64 {
    let seconds = elapsed.as_secs_f64();
    if seconds > 0.0 {
        evaluations as f64 / seconds
    } else {
        0.0
    }
}

/// The controller's evaluation for one generation, with the constant sets and rules it
/// was evaluated with.
pub fn fuzzy_state(state: &FuzzyState) -> ViewFuzzyState {
    ViewFuzzyState {
        generation_input: state.generation,
        diversity_input: state.diversity,
        input_sets: INPUT_SETS.map(|set| fuzzy_set(&set)),
        output_sets: OUTPUT_SETS.iter().map(fuzzy_set).collect(),
        generation_degrees: state.generation_memberships,
        diversity_degrees: state.diversity_memberships,
        rule_outputs: RULES,
        firing_strengths: state.firing_strengths,
        aggregated_output: state.aggregated.clone(),
        centroid: state.mutation_factor,
    }
}

fn fuzzy_set(set: &TriangularSet) -> FuzzySet {
    FuzzySet {
        name: set.name.to_owned(),
        triangle: Triangle {
            a: set.a,
            b: set.b,
            c: set.c,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mfde::optim::algorithms::ControlInfo;
    use mfde::optim::fuzzy::infer;
    use mfde::optim::problems::Benchmark;
    use mfde::paper::literature::{DESIGN_VARIABLES, literature_points as published_points};

    fn optim_snapshot() -> GenerationSnapshot {
        GenerationSnapshot {
            generation: 7,
            generations: 20,
            evaluations: 640,
            failed_evaluations: 1,
            control: ControlInfo {
                mutation_factor: Some(0.42),
                fuzzy: Some(infer(0.35, 0.8)),
                diversity: Some(0.8),
                operator_shares: None,
            },
            first_front: vec![
                OptimFrontMember {
                    x: vec![0.1, 0.2],
                    objectives: vec![0.0, 1.0],
                },
                OptimFrontMember {
                    x: vec![0.3, 0.4],
                    objectives: vec![1.0, 0.0],
                },
            ],
            objectives: vec![
                Some(vec![0.0, 1.0]),
                Some(vec![1.0, 0.0]),
                None,
                Some(vec![1.5, 1.5]),
            ],
            ranks: vec![0, 0, 3, 1],
            hypervolume: Some(0.5),
            elapsed: Duration::from_secs(2),
        }
    }

    #[test]
    fn ranks_follow_their_members_and_failed_evaluations_are_left_out() {
        let view = snapshot(&optim_snapshot(), None, &[], &[]);
        let ranked: Vec<(Vec<f64>, usize)> = view
            .population
            .iter()
            .map(|p| (p.objectives.clone(), p.rank))
            .collect();
        assert_eq!(
            ranked,
            vec![
                (vec![0.0, 1.0], 0),
                (vec![1.0, 0.0], 0),
                (vec![1.5, 1.5], 1)
            ]
        );
        assert_eq!(view.failed_evaluations, 1);
    }

    #[test]
    fn maximised_objectives_are_shown_in_the_user_s_sense() {
        let view = snapshot(&optim_snapshot(), None, &[false, true], &[true, false]);
        assert_eq!(view.population[0].objectives, vec![0.0, -1.0]);
        assert!(view.population[0].feasible && !view.population[1].feasible);
        assert_eq!(view.first_front[1].objectives, vec![1.0, -0.0]);
    }

    #[test]
    fn the_first_front_keeps_each_design_with_its_objectives() {
        let view = snapshot(&optim_snapshot(), Some(1), &[], &[]);
        assert_eq!(view.first_front.len(), 2);
        assert_eq!(view.first_front[1].variables, vec![0.3, 0.4]);
        assert_eq!(view.first_front[1].objectives, vec![1.0, 0.0]);
        assert_eq!(view.trade_off, Some(1));
        assert_eq!((view.generation, view.max_generations), (7, 20));
        assert_eq!(view.evaluations_per_second, 320.0);
    }

    #[test]
    fn the_trade_off_index_points_at_the_knee_whatever_the_objective_scales() {
        let member = |f1: f64, f2: f64| OptimFrontMember {
            x: vec![f1],
            objectives: vec![f1, f2],
        };
        // Raw sums would pick the first point (0 + 1); the normalised sums are 1, 0.5
        // and 1, so the knee wins.
        let front = vec![member(0.0, 1.0), member(200.0, 0.3), member(1000.0, 0.0)];
        assert_eq!(trade_off_index(&front), Some(1));
        assert_eq!(trade_off_index(&[]), None);
    }

    fn front_of(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
        points.iter().map(|p| p.to_vec()).collect()
    }

    #[test]
    fn the_decider_is_the_library_s_decide_for_every_method() {
        // A convex front with a knee at (0.2, 0.2).
        let front = front_of(&[[0.0, 1.0], [0.2, 0.2], [0.5, 0.1], [1.0, 0.0]]);
        let decider = decider(vec![false, false]);
        let mut settings = DecisionSettings::new(2);
        for view_method in DecisionMethod::ALL {
            settings.method = view_method;
            let expected = decide(&front, &method(&settings, &front))
                .expect("valid")
                .index;
            assert_eq!(
                decider.decide(&settings, &front),
                Ok(expected),
                "{}",
                view_method.name()
            );
        }
        settings.method = DecisionMethod::Knee;
        assert_eq!(decider.decide(&settings, &front), Ok(1), "the knee");
    }

    #[test]
    fn the_panel_s_normalised_reference_becomes_a_point_in_units() {
        let front = front_of(&[[10.0, 300.0], [20.0, 100.0]]);
        let mut settings = DecisionSettings::new(2);
        settings.method = DecisionMethod::Asf;
        settings.reference = vec![0.5, 1.0];
        let Method::Asf { reference, weights } = method(&settings, &front) else {
            panic!("asf");
        };
        assert_eq!(reference, vec![15.0, 300.0]);
        assert_eq!(weights, vec![0.5, 0.5]);
    }

    #[test]
    fn a_maximised_objective_is_chosen_in_the_user_s_sense() {
        // f2 is maximised: shown as is, (1, 5) is better than (1, 3) in f2.
        let shown = front_of(&[[1.0, 3.0], [1.0, 5.0]]);
        let mut settings = DecisionSettings::new(2);
        settings.method = DecisionMethod::Compromise;
        assert_eq!(decider(vec![false, true]).decide(&settings, &shown), Ok(1));
        assert_eq!(decider(vec![false, false]).decide(&settings, &shown), Ok(0));
    }

    #[test]
    fn bad_settings_and_an_empty_front_are_messages_not_panics() {
        let decider = decider(vec![false, false]);
        let mut settings = DecisionSettings::new(2);
        settings.method = DecisionMethod::PseudoWeights;
        settings.weights = vec![0.0, 0.0];
        let front = front_of(&[[0.0, 1.0], [1.0, 0.0]]);
        let error = decider.decide(&settings, &front).expect_err("all zero");
        assert!(error.contains("not all zero"), "{error}");
        let error = decider.decide(&settings, &[]).expect_err("empty");
        assert!(error.contains("empty"), "{error}");
    }

    #[test]
    fn the_hypervolume_reference_is_shown_in_the_user_s_sense() {
        let config = RunConfig {
            hv_reference: Some(vec![2.0, -3.0]),
            derive_hv_reference: true,
            ..RunConfig::default()
        };
        let shown = hypervolume_reference(&config, &[false, true]).expect("reference");
        assert_eq!(shown.point, vec![2.0, 3.0]);
        assert!(shown.derived);
        let none = RunConfig::default();
        assert_eq!(hypervolume_reference(&none, &[false, false]), None);
        let six = RunConfig {
            hv_reference: Some(vec![1.0; 6]),
            ..RunConfig::default()
        };
        assert_eq!(hypervolume_reference(&six, &[false; 6]), None);
    }

    #[test]
    fn a_run_without_a_mutation_factor_shows_none_rather_than_a_number() {
        let mut optim = optim_snapshot();
        optim.control = ControlInfo::default();
        let view = snapshot(&optim, None, &[], &[]);
        assert!(view.mutation_factor.is_nan());
        assert!(view.diversity.is_nan());
        assert!(view.fuzzy.is_none());
    }

    #[test]
    fn the_fuzzy_state_maps_inputs_degrees_rules_and_centroid() {
        let state = infer(0.35, 0.8);
        let view = fuzzy_state(&state);
        assert_eq!(view.generation_input, 0.35);
        assert_eq!(view.diversity_input, 0.8);
        assert_eq!(view.generation_degrees, state.generation_memberships);
        assert_eq!(view.diversity_degrees, state.diversity_memberships);
        assert_eq!(view.firing_strengths, state.firing_strengths);
        assert_eq!(view.centroid, state.mutation_factor);
        assert_eq!(view.aggregated_output, state.aggregated);
        // Early with high diversity fires (Low, High), whose consequent is Very High.
        assert_eq!(view.output_sets[view.rule_outputs[0][2]].name, "Very High");
        assert_eq!(view.input_sets[1].name, "Medium");
        assert_eq!(
            view.input_sets[1].triangle,
            Triangle {
                a: 0.0,
                b: 0.5,
                c: 1.0
            }
        );
        assert_eq!(view.output_sets.len(), 5);
    }

    #[test]
    fn literature_designs_are_read_in_the_problems_variable_order() {
        let mut names: Vec<String> = DESIGN_VARIABLES.map(String::from).to_vec();
        names.reverse();
        let designs = literature_designs(published_points(), &names);
        assert_eq!(designs.len(), published_points().len());
        let (label, design) = &designs[0];
        assert_eq!(label, "A");
        assert_eq!(design[0], 0.472488, "r comes first when asked first");
        assert_eq!(design[6], 50195.9, "k_ss last");
    }

    #[test]
    fn a_problem_with_other_variables_gets_no_literature_designs() {
        let names = Benchmark::by_name("zdt1").expect("zdt1").variable_names();
        assert!(literature_designs(published_points(), &names).is_empty());
        let mut almost: Vec<String> = DESIGN_VARIABLES.map(String::from).to_vec();
        almost.push("m_c".to_owned());
        assert!(literature_designs(published_points(), &almost).is_empty());
    }

    #[test]
    fn literature_points_are_evaluated_by_the_problem_itself() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let design = vec![0.25; 30];
        let points = literature_points(&zdt1, vec![("P".to_owned(), design.clone())]);
        assert_eq!(points.len(), 1);
        assert_eq!(points[0].label, "P");
        assert_eq!(points[0].objectives, zdt1.objectives(&design));
    }

    #[test]
    fn problem_info_carries_names_units_and_bounds() {
        /// ZDT4 whose first objective and second variable have units.
        struct WithUnits(Benchmark);
        impl Problem for WithUnits {
            fn name(&self) -> &str {
                self.0.name()
            }
            fn bounds(&self) -> &[(f64, f64)] {
                self.0.bounds()
            }
            fn n_objectives(&self) -> usize {
                2
            }
            fn evaluate_batch(
                &self,
                xs: &[Vec<f64>],
            ) -> Vec<Result<mfde::optim::problem::Evaluation, mfde::optim::problem::EvalError>>
            {
                self.0.evaluate_batch(xs)
            }
            fn objective_units(&self) -> Vec<Option<String>> {
                vec![Some("m".to_owned()), Some("1".to_owned())]
            }
            fn variable_units(&self) -> Vec<Option<String>> {
                let mut units = vec![None; 10];
                units[1] = Some("N/m".to_owned());
                units
            }
        }
        let zdt4 = WithUnits(Benchmark::by_name("zdt4").expect("zdt4"));
        let info = problem_info(&zdt4, Vec::new());
        assert_eq!(info.objectives[0].label(), "f1 (m)");
        assert_eq!(
            info.objectives[1].label(),
            "f2",
            "dimensionless: no unit shown"
        );
        assert_eq!(info.variables[1].quantity.label(), "x2 (N/m)");
        assert_eq!(info.variables.len(), 10);
        assert_eq!(
            (info.variables[1].lower, info.variables[1].upper),
            (-5.0, 5.0)
        );
        assert_eq!(info.variables[0].quantity.name, "x1");
    }
}
