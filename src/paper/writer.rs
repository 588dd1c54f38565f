//! Writers and renderers of the paper's comparison: `points.csv`, `verdicts.csv`, the
//! fronts figure (Figures 7-10), the Monte Carlo figures (6 and 11), the double-bump
//! files, the field's measures (`measures/`) and `report.md`, from the data of
//! [`super::analysis`].

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::analysis::{
    EvaluatedPoint, MONTE_CARLO_GROUPS, Member, PaperResults, RunResult, Space, spaces_of,
};
use super::files;
use super::literature::{DESIGN_VARIABLES, PAPER_OBJECTIVES};
use super::measures;
use super::montecarlo::{self, MonteCarlo};
use super::response;
use crate::experiment::plots::{self, DOMINATED_GREY, Marker, NamedPoint, PALETTE, ScatterPanel};
use crate::experiment::table::{Cell, write_table};

/// Column names of `points.csv`.
pub fn points_header() -> Vec<String> {
    let mut header: Vec<String> = ["point", "source", "found_by"].map(String::from).to_vec();
    header.extend(DESIGN_VARIABLES.iter().map(|v| (*v).to_owned()));
    header.extend(PAPER_OBJECTIVES.iter().map(|o| (*o).to_owned()));
    header.extend(PAPER_OBJECTIVES.iter().map(|o| format!("printed_{o}")));
    header
}

/// Column names of `verdicts.csv`.
pub const VERDICTS_HEADER: [&str; 8] = [
    "point",
    "space",
    "ours",
    "ours_dominates",
    "it_dominates_ours",
    "front_members_dominating_it",
    "front_members_it_dominates",
    "front_size",
];

/// A row of `points.csv`: a design, its objectives on our road, the printed ones.
#[derive(Serialize)]
struct PointRow<'a> {
    point: &'a str,
    source: &'a str,
    found_by: &'a str,
    design: Vec<Cell>,
    objectives: Vec<Cell>,
    printed: Vec<Cell>,
}

/// A row of `verdicts.csv`.
#[derive(Serialize)]
struct VerdictRow<'a> {
    point: &'a str,
    space: String,
    ours: &'a str,
    ours_dominates: bool,
    it_dominates_ours: bool,
    front_dominating: usize,
    front_dominated: usize,
    front_size: usize,
}

/// Writes every file of `mfde paper` except the run directories.
pub fn write_paper(results: &PaperResults, out: &Path, settings: &str) -> anyhow::Result<()> {
    let rows = results.points.iter().map(|p| PointRow {
        point: &p.label,
        source: &p.source,
        found_by: &p.found_by,
        design: p.design.iter().map(|&v| Cell(Some(v))).collect(),
        objectives: p.objectives.iter().map(|&v| Cell(Some(v))).collect(),
        printed: (0..5)
            .map(|k| Cell(p.printed.map(|printed| printed[k])))
            .collect(),
    });
    write_table(&out.join(files::POINTS), &points_header(), rows)?;
    let header: Vec<String> = VERDICTS_HEADER.iter().map(|h| (*h).to_owned()).collect();
    let rows = results.verdicts.iter().map(|v| VerdictRow {
        point: &v.point,
        space: v.space.describe(),
        ours: &v.ours,
        ours_dominates: v.ours_dominates,
        it_dominates_ours: v.it_dominates_ours,
        front_dominating: v.front_dominating,
        front_dominated: v.front_dominated,
        front_size: v.front_size,
    });
    write_table(&out.join(files::VERDICTS), &header, rows)?;
    plots::write_svg(&out.join(files::FRONTS), &fronts_svg(results)?)?;
    write_monte_carlo_files(&results.monte_carlo, &out.join(files::MONTE_CARLO))?;
    let measures_dir = out.join(files::MEASURES);
    crate::experiment::output::ensure_directory(&measures_dir)?;
    montecarlo::write_values(
        &results.all_points_monte_carlo,
        &measures_dir.join("montecarlo.csv"),
    )?;
    measures::write_measures(&results.field_measures, &measures_dir.join("measures.csv"))?;
    measures::write_winners(&results.field_measures, &measures_dir.join("winners.csv"))?;
    let bump_dir = out.join(files::DOUBLE_BUMP);
    crate::experiment::output::ensure_directory(&bump_dir)?;
    response::write_response(&results.double_bump, &bump_dir)?;
    let report = super::report::report_markdown(results, settings);
    crate::experiment::output::write_atomically(&out.join(files::REPORT), |w| {
        w.write_all(report.as_bytes())
    })
}

fn write_monte_carlo_files(result: &MonteCarlo, dir: &Path) -> anyhow::Result<()> {
    crate::experiment::output::ensure_directory(dir)?;
    montecarlo::write_monte_carlo(result, dir)?;
    let figures = [
        (
            files::MONTE_CARLO_C1,
            MONTE_CARLO_GROUPS[0],
            "C1 against C'1 and C''1",
        ),
        (files::MONTE_CARLO_F, MONTE_CARLO_GROUPS[1], "F against F'"),
    ];
    let parent = dir
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_owned);
    for (file, labels, what) in figures {
        let title = format!(
            "{what}: seat acceleration extremes on {} roads",
            result.roads
        );
        let svg = montecarlo::monte_carlo_svg(
            result,
            &montecarlo::design_indices(result, labels),
            &title,
        )?;
        plots::write_svg(&parent.join(file), &svg)?;
    }
    Ok(())
}

/// Figures 7-10: in each plane, the five-objective front projected (grey), the
/// bi-objective front (blue), our trade-off points and the literature points of the
/// plane, all on our road.
pub fn fronts_svg(results: &PaperResults) -> Result<String, plots::PlotError> {
    let five = &results.runs[4];
    let panels: Vec<ScatterPanel> = (1..=4).map(|k| plane_panel(results, five, k)).collect();
    plots::scatter_grid_svg("Fronts on the peak_acc_seat planes", &panels, 2, (800, 600))
}

fn plane_panel(results: &PaperResults, five: &RunResult, k: usize) -> ScatterPanel {
    let bi = &results.runs[k - 1];
    let project = |members: &[Member], objectives: &[String]| -> Vec<(f64, f64)> {
        let x = objectives.iter().position(|o| o == PAPER_OBJECTIVES[0]);
        let y = objectives.iter().position(|o| o == PAPER_OBJECTIVES[k]);
        match (x, y) {
            (Some(x), Some(y)) => members
                .iter()
                .map(|m| (m.objectives[x], m.objectives[y]))
                .collect(),
            _ => Vec::new(),
        }
    };
    let named = |filter: &dyn Fn(&EvaluatedPoint) -> bool| -> Vec<NamedPoint> {
        results
            .points
            .iter()
            .filter(|p| filter(p))
            .map(|p| NamedPoint {
                label: p
                    .label
                    .replace(" (ours)", "")
                    .replace(" (paper)", " [paper]"),
                x: p.objectives[0],
                y: p.objectives[k],
            })
            .collect()
    };
    let digit = char::from_digit(k as u32, 10).unwrap_or('?');
    let ours_here = named(&|p| {
        p.source == "ours"
            && (p.label.starts_with(&format!("C{digit}")) || p.label.starts_with("F "))
    });
    let literature_here = named(&|p| {
        p.source != "ours"
            && (spaces_of(p.label.trim_end_matches(" (paper)")).contains(&Space::Plane(k))
                || p.label == "F'"
                || p.label == "F (paper)")
    });
    ScatterPanel {
        title: format!("plane {k}: {} (Figure {})", PAPER_OBJECTIVES[k], k + 6),
        x_label: plots::axis_label(PAPER_OBJECTIVES[0], results.objective_units[0].as_deref()),
        y_label: plots::axis_label(PAPER_OBJECTIVES[k], results.objective_units[k].as_deref()),
        layers: vec![
            plots::plain_layer(
                "five-objective front",
                DOMINATED_GREY,
                Marker::Ring,
                3,
                &project(&five.first_front, &five.objectives),
            ),
            plots::plain_layer(
                "bi-objective front",
                PALETTE[0],
                Marker::Dot,
                3,
                &project(&bi.first_front, &bi.objectives),
            ),
            plots::named_layer(
                "literature (our road)",
                PALETTE[3],
                Marker::Triangle,
                &literature_here,
            ),
            plots::named_layer("ours", plots::PALETTE[2], Marker::Square, &ours_here),
        ],
    }
}
