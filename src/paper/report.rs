//! `report.md` of `mfde paper`: a Table-1-like table of our points next to the
//! literature's (all evaluated on our road), the literature's printed values beside
//! ours for orders of magnitude, one dominance verdict per literature point and space,
//! the five-objective comparison of F with F and F', the Monte Carlo and double-bump
//! summaries, every point by the field's measures (do the peak winners stay winners?),
//! and links to the figures. Every statement is computed from the results;
//! nothing is claimed that the numbers do not show.

use std::fmt::Write;

use super::analysis::{EvaluatedPoint, MONTE_CARLO_GROUPS, PaperResults, Space, Verdict};
use super::files;
use super::literature::{DESIGN_VARIABLES, PAPER_OBJECTIVES};
use super::measures::{CREST_LIMIT, FieldMeasures, PAPER_MEASURES, field_measure_names};
use super::montecarlo::MonteCarlo;
use super::response::Response;
use crate::optim::population::dominates;

/// The whole report; `settings` describes the budget (population, generations, seed,
/// roads).
pub fn report_markdown(results: &PaperResults, settings: &str) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# The paper's experiments through Vehicle5Dof.fmu\n\n{settings}\n\n\
         **Caveat (docs/MODEL.md §3).** The paper's Table 1 values come from one road realisation \
         that is not published. Every value below is computed on *our* optimisation road \
         (`road_seed = 1`, 5 s, peak aggregates), the literature designs included; the \
         printed values are shown only to compare orders of magnitude. Compare dominance \
         relations and orders of magnitude, never digits.\n"
    );
    points_table(&mut text, &results.points);
    printed_table(&mut text, &results.points);
    verdicts_section(&mut text, &results.verdicts);
    five_objective_section(&mut text, &results.points);
    monte_carlo_section(&mut text, &results.monte_carlo);
    field_measures_section(&mut text, &results.field_measures);
    double_bump_section(&mut text, &results.double_bump);
    figures_section(&mut text);
    text
}

fn number(value: f64) -> String {
    if !value.is_finite() {
        "-".to_owned()
    } else if value.abs() >= 1000.0 {
        format!("{value:.0}")
    } else if value != 0.0 && value.abs() < 1e-3 {
        // Lift-off fractions of a few samples in 5000: four decimals would show 0.
        format!("{value:.2e}")
    } else {
        format!("{value:.4}")
    }
}

fn yes_no(value: bool) -> &'static str {
    if value { "yes" } else { "no" }
}

fn points_table(text: &mut String, points: &[EvaluatedPoint]) {
    let _ = writeln!(
        text,
        "## Table 1 on our road\n\nOur points (A, B1-B3: extremes of our bi-objective \
         fronts; C1-C4, F: trade-off points) and the literature's, all evaluated by the \
         five-objective preset's plan. Objectives in m/s^2 (acceleration), m/s \
         (velocities), m (travels).\n"
    );
    let mut header = vec!["point", "source"];
    header.extend(DESIGN_VARIABLES);
    header.extend(PAPER_OBJECTIVES);
    table_header(text, &header);
    for p in points {
        let mut cells = vec![p.label.clone(), p.source.clone()];
        cells.extend(p.design.iter().map(|v| number(*v)));
        cells.extend(p.objectives.iter().map(|v| number(*v)));
        table_row(text, &cells);
    }
    text.push('\n');
}

fn printed_table(text: &mut String, points: &[EvaluatedPoint]) {
    let _ = writeln!(
        text,
        "## Printed values against our road\n\nFor each literature point, the paper's \
         printed objective / the value on our road (a ratio far from 1 says the roads \
         differ, not that either model is wrong).\n"
    );
    let mut header = vec!["point"];
    header.extend(PAPER_OBJECTIVES);
    table_header(text, &header);
    for p in points {
        let Some(printed) = p.printed else { continue };
        let mut cells = vec![p.label.clone()];
        cells.extend((0..5).map(|k| {
            format!(
                "{} / {} ({:.2})",
                number(printed[k]),
                number(p.objectives[k]),
                printed[k] / p.objectives[k]
            )
        }));
        table_row(text, &cells);
    }
    text.push('\n');
}

fn verdicts_section(text: &mut String, verdicts: &[Verdict]) {
    let _ = writeln!(
        text,
        "## Dominance verdicts\n\nEach literature point in the space where the paper \
         discusses it, against our trade-off point of that space and our final first \
         front (on our road).\n"
    );
    table_header(
        text,
        &[
            "point",
            "space",
            "our point",
            "ours dominates it",
            "it dominates ours",
            "our front members dominating it",
            "our front members it dominates",
        ],
    );
    for v in verdicts {
        table_row(
            text,
            &[
                v.point.clone(),
                v.space.describe(),
                v.ours.clone(),
                yes_no(v.ours_dominates).to_owned(),
                yes_no(v.it_dominates_ours).to_owned(),
                format!("{} of {}", v.front_dominating, v.front_size),
                format!("{} of {}", v.front_dominated, v.front_size),
            ],
        );
    }
    text.push('\n');
    let ours_wins = verdicts.iter().filter(|v| v.ours_dominates).count();
    let theirs_wins = verdicts.iter().filter(|v| v.it_dominates_ours).count();
    let beaten_by_front = verdicts.iter().filter(|v| v.front_dominating > 0).count();
    let _ = writeln!(
        text,
        "In {ours_wins} of {} comparisons our trade-off point dominates the literature \
         point, in {theirs_wins} the literature point dominates ours, and in the others \
         neither dominates. {beaten_by_front} of the {} literature points are dominated by \
         at least one member of our front.\n",
        verdicts.len(),
        verdicts.len()
    );
    for v in verdicts {
        let _ = writeln!(
            text,
            "- {} in {}: {}.",
            v.point,
            v.space.describe(),
            v.sentence()
        );
    }
    text.push('\n');
}

fn five_objective_section(text: &mut String, points: &[EvaluatedPoint]) {
    let find = |label: &str| points.iter().find(|p| p.label == label);
    let _ = writeln!(
        text,
        "## Five objectives: F (ours) against F (paper) and F'\n"
    );
    let mut header = vec!["point"];
    header.extend(PAPER_OBJECTIVES);
    table_header(text, &header);
    let compared: Vec<&EvaluatedPoint> = ["F (ours)", "F (paper)", "F'"]
        .iter()
        .filter_map(|l| find(l))
        .collect();
    for p in &compared {
        let mut cells = vec![p.label.clone()];
        cells.extend(p.objectives.iter().map(|v| number(*v)));
        table_row(text, &cells);
    }
    text.push('\n');
    let Some((ours, others)) = compared.split_first() else {
        return;
    };
    for other in others {
        let five = Space::Five;
        let (a, b) = (five.project(ours), five.project(other));
        let better: Vec<&str> = (0..5)
            .filter(|&k| a[k] < b[k])
            .map(|k| PAPER_OBJECTIVES[k])
            .collect();
        let relation = if dominates(&a, &b) {
            format!("{} dominates {}", ours.label, other.label)
        } else if dominates(&b, &a) {
            format!("{} dominates {}", other.label, ours.label)
        } else {
            format!(
                "neither of {} and {} dominates the other",
                ours.label, other.label
            )
        };
        let _ = writeln!(
            text,
            "- {relation}: {} is lower in {} of 5 objectives ({}).",
            ours.label,
            better.len(),
            if better.is_empty() {
                "none".to_owned()
            } else {
                better.join(", ")
            }
        );
    }
    text.push('\n');
}

fn monte_carlo_section(text: &mut String, result: &MonteCarlo) {
    let _ = writeln!(
        text,
        "## Monte Carlo on {} random roads (Figures 6 and 11)\n\nMean and 95 % quantile of \
         the per-road maximum and minus the minimum of the seat acceleration, m/s^2; then \
         the fraction of roads on which our point dominates the other in (max, -min) and \
         in the five peaks. Full tables: `montecarlo/summary.md`, \
         `montecarlo/dominance.csv`.\n",
        result.roads
    );
    table_header(
        text,
        &[
            "design",
            "roads",
            "mean max",
            "q95 max",
            "mean -min",
            "q95 -min",
        ],
    );
    let summary = result.summary();
    for pair in summary.chunks(2) {
        let [max, min] = pair else { continue };
        table_row(
            text,
            &[
                max.design.clone(),
                max.roads.to_string(),
                number(max.mean),
                number(max.quantiles[4]),
                number(min.mean),
                number(min.quantiles[4]),
            ],
        );
    }
    text.push('\n');
    table_header(
        text,
        &[
            "ours",
            "other",
            "ours dominates (envelope)",
            "other dominates (envelope)",
            "ours dominates (peaks)",
            "other dominates (peaks)",
        ],
    );
    let dominance = result.dominance();
    let fraction = |a: &str, b: &str| {
        dominance
            .iter()
            .find(|r| r.a == a && r.b == b)
            .map(|r| (r.envelope, r.peaks))
    };
    for group in MONTE_CARLO_GROUPS {
        let Some((ours, others)) = group.split_first() else {
            continue;
        };
        for other in others {
            let (Some(forward), Some(backward)) = (fraction(ours, other), fraction(other, ours))
            else {
                continue;
            };
            table_row(
                text,
                &[
                    (*ours).to_owned(),
                    (*other).to_owned(),
                    number(forward.0),
                    number(backward.0),
                    number(forward.1),
                    number(backward.1),
                ],
            );
        }
    }
    text.push('\n');
}

/// Every point by the field's measures: the means with ranks, the 95 % quantiles, and
/// per criterion whether the paper's winner stays the winner.
fn field_measures_section(text: &mut String, scored: &FieldMeasures) {
    let _ = writeln!(
        text,
        "## The field's measures on {} random roads: do the paper's winners stay winners?\n\n\
         Every point on roads 1..={} (5 s each, the W_k filter on), scored by the paper's \
         peaks and by the measures vehicle engineers use (docs/MEASURES.md): `awk_seat` \
         (ISO 2631-1 W_k-weighted RMS, m/s^2), `vdv_seat` (m/s^1.75), `crest_seat`, the \
         dynamic tyre loads `dtl_*` (over the static wheel load), the lift-off fractions \
         `lift_off_*` and the rattle space `peak_d_*` (m). Mean over the roads, and in \
         brackets the point's rank among the {} points by that mean (1 = lowest; ties \
         share a rank). Full statistics: `{m}/measures.csv`; per-road values: \
         `{m}/montecarlo.csv`; winners: `{m}/winners.csv`.\n",
        scored.roads,
        scored.roads,
        scored.designs.len(),
        m = files::MEASURES,
    );
    let measures: Vec<&str> = PAPER_MEASURES
        .into_iter()
        .chain(field_measure_names())
        .collect();
    let cell = |measure: &str, d: usize, statistic: fn(&super::measures::MeasureRow) -> String| {
        scored.row(measure, d).map_or("-".to_owned(), statistic)
    };
    for (title, statistic) in [
        (
            "mean (rank)",
            mean_and_rank as fn(&super::measures::MeasureRow) -> String,
        ),
        ("95 % quantile", |r| number(r.summary.quantiles[4])),
    ] {
        let _ = writeln!(text, "{title}:\n");
        let mut header = vec!["point"];
        header.extend(&measures);
        table_header(text, &header);
        for (d, label) in scored.designs.iter().enumerate() {
            let mut cells = vec![label.clone()];
            cells.extend(measures.iter().map(|m| cell(m, d, statistic)));
            table_row(text, &cells);
        }
        text.push('\n');
    }
    let _ = writeln!(
        text,
        "Per criterion, the point(s) with the lowest mean by the paper's measure and by each \
         of the field's, the field rank of the paper's winner, and Spearman's rank \
         correlation of all {} points' means by the two measures.\n",
        scored.designs.len()
    );
    table_header(
        text,
        &[
            "criterion",
            "paper measure",
            "its winner",
            "field measure",
            "its winner",
            "rank of the paper's winner",
            "stays the winner",
            "rank correlation",
        ],
    );
    let winners = |names: &[String]| {
        if names.len() == scored.designs.len() && names.len() > 1 {
            "every point (a tie)".to_owned()
        } else {
            names.join(", ")
        }
    };
    for w in &scored.winners {
        table_row(
            text,
            &[
                w.criterion.to_owned(),
                w.paper_measure.to_owned(),
                winners(&w.paper_winners),
                w.field_measure.to_owned(),
                winners(&w.field_winners),
                w.paper_winner_rank.to_string(),
                yes_no(w.stays()).to_owned(),
                if w.rank_correlation.is_finite() {
                    format!("{:.2}", w.rank_correlation)
                } else {
                    "- (a measure ties every point)".to_owned()
                },
            ],
        );
    }
    let stay = scored.winners.iter().filter(|w| w.stays()).count();
    let crest = scored.largest_crest_q95();
    let _ = writeln!(
        text,
        "\nThe paper's winner stays the winner by {stay} of the {} field measures. The \
         largest 95 % quantile of the crest factor over the points is {}: {} ISO 2631-1's \
         limit of {CREST_LIMIT}, {}.\n",
        scored.winners.len(),
        number(crest),
        if crest <= CREST_LIMIT {
            "within"
        } else {
            "above"
        },
        if crest <= CREST_LIMIT {
            "so the weighted RMS `awk_seat` is the standard's basic measure here"
        } else {
            "so on some roads the vibration dose value `vdv_seat` is the measure to use"
        },
    );
}

fn mean_and_rank(row: &super::measures::MeasureRow) -> String {
    format!("{} ({})", number(row.summary.mean), row.rank)
}

fn double_bump_section(text: &mut String, response: &Response) {
    let _ = writeln!(
        text,
        "## Double bump at 10 m/s (Figure 13)\n\nPeak and RMS of the seat acceleration over \
         the 5 s run, m/s^2 (`double_bump/response.csv`). The paper's F' was designed for \
         this road; ours for the random one.\n"
    );
    table_header(text, &["design", "peak abs(acc_seat)", "rms acc_seat"]);
    for (label, signals) in response.designs.iter().zip(&response.values) {
        let acc = &signals[0];
        let peak = acc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rms = (acc.iter().map(|v| v * v).sum::<f64>() / acc.len().max(1) as f64).sqrt();
        table_row(text, &[label.clone(), number(peak), number(rms)]);
    }
    text.push('\n');
}

fn figures_section(text: &mut String) {
    let _ = writeln!(
        text,
        "## Figures\n\n\
         - `{}`: the five-objective front projected on the four peak_acc_seat planes with \
         the bi-objective fronts, our points and the literature points (Figures 7-10);\n\
         - `<preset>/`: each run's directory from `mfde optimize` (front, population, \
         history, trade-off, checkpoint, plots);\n\
         - `{}` and `{}`: Monte Carlo extremes (Figures 6 and 11);\n\
         - `{}/response.svg`: seat acceleration on the double bump (Figure 13).",
        files::FRONTS,
        files::MONTE_CARLO_C1,
        files::MONTE_CARLO_F,
        files::DOUBLE_BUMP
    );
}

fn table_header(text: &mut String, names: &[&str]) {
    let _ = writeln!(text, "| {} |", names.join(" | "));
    let _ = writeln!(text, "|{}", "---|".repeat(names.len()));
}

fn table_row(text: &mut String, cells: &[String]) {
    let _ = writeln!(text, "| {} |", cells.join(" | "));
}
