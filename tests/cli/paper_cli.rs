//! `mfde paper`, `mfde montecarlo` and `mfde response` through the binary, on the real
//! Vehicle5Dof FMU read from `MFDE_VEHICLE_FMU` (default
//! `<repo>/target/fmu/Vehicle5Dof.fmu`); the tests fail, never skip, when it is missing.

use common::vehicle_fmu;
use mfde_test_support as common;

use std::collections::HashMap;
use std::path::Path;
use std::process::{Command, Output};

use mfde::fmi::Fmu;
use mfde::fmi::model_description::Value;

fn mfde(args: &[&str]) -> Output {
    let fmu = vehicle_fmu();
    Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args(args)
        .arg("--fmu")
        .arg(&fmu)
        .output()
        .expect("the mfde binary runs")
}

pub(crate) fn succeed(args: &[&str]) -> Output {
    let output = mfde(args);
    assert!(
        output.status.success(),
        "mfde {args:?} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn fail(args: &[&str]) -> String {
    let output = mfde(args);
    assert!(!output.status.success(), "mfde {args:?} should fail");
    assert_ne!(output.status.code(), Some(0));
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The header of `montecarlo.csv` and of `mfde holdout`'s `holdout.csv`.
pub(crate) const VALUES_HEADER: [&str; 19] = [
    "road",
    "design",
    "min_acc_seat",
    "max_acc_seat",
    "peak_acc_seat",
    "peak_v_1",
    "peak_v_2",
    "peak_d_1",
    "peak_d_2",
    "awk_seat",
    "vdv_seat",
    "crest_seat",
    "dtl_rms_1",
    "dtl_rms_2",
    "dtl_peak_1",
    "dtl_peak_2",
    "lift_off_1",
    "lift_off_2",
    "error",
];

/// The measures of `measures.csv`: the paper's three peaks, then the field's.
fn scored_measures() -> Vec<&'static str> {
    use mfde::paper::measures::{PAPER_MEASURES, field_measure_names};
    PAPER_MEASURES
        .into_iter()
        .chain(field_measure_names())
        .collect()
}

/// Quantile `p` of sorted values, numpy's default (linear between order statistics),
/// written here independently of mfde's.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let position = p * (sorted.len() - 1) as f64;
    let (below, weight) = (position.floor() as usize, position.fract());
    let above = (below + 1).min(sorted.len() - 1);
    sorted[below] + weight * (sorted[above] - sorted[below])
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// `measures.csv` and `winners.csv` of `directory` against the per-road values of
/// `values` (`montecarlo.csv`'s layout): every statistic, rank and winner is the
/// reduction of those values.
fn assert_measures_reduce_the_per_road_values(directory: &Path, values: &[Row], designs: usize) {
    let scored = assert_header(
        &directory.join("measures.csv"),
        &[
            "design", "quantity", "roads", "failed", "mean", "sd", "min", "q05", "q25", "median",
            "q75", "q95", "max", "rank",
        ],
    );
    let measures = scored_measures();
    assert_eq!(
        measures.len(),
        3 + 11,
        "three peaks; comfort, tyre loads, rattle space"
    );
    assert_eq!(scored.len(), measures.len() * designs);
    for measure in measures {
        let rows: Vec<&Row> = scored.iter().filter(|r| r["quantity"] == measure).collect();
        assert_eq!(rows.len(), designs, "{measure}");
        let means: Vec<f64> = rows.iter().map(|r| number(r, "mean")).collect();
        for (row, &mean) in rows.iter().zip(&means) {
            let mut per_road: Vec<f64> = values
                .iter()
                .filter(|v| v["design"] == row["design"] && v["error"].is_empty())
                .map(|v| number(v, measure))
                .collect();
            assert_eq!(row["roads"], per_road.len().to_string());
            let expected_mean = per_road.iter().sum::<f64>() / per_road.len() as f64;
            assert!(
                close(mean, expected_mean),
                "{measure} {}: mean",
                row["design"]
            );
            per_road.sort_by(f64::total_cmp);
            for (column, p) in [("q05", 0.05), ("median", 0.5), ("q95", 0.95), ("max", 1.0)] {
                let expected = quantile(&per_road, p);
                assert!(close(number(row, column), expected), "{measure} {column}");
            }
            let rank = 1 + means.iter().filter(|&&m| m < mean).count();
            assert_eq!(row["rank"], rank.to_string(), "{measure} {}", row["design"]);
        }
    }
    let winners = assert_header(
        &directory.join("winners.csv"),
        &[
            "criterion",
            "paper_measure",
            "paper_winners",
            "field_measure",
            "field_winners",
            "paper_winner_rank",
            "paper_winner_stays",
            "rank_correlation",
        ],
    );
    assert_eq!(
        winners.len(),
        2 + 3 + 3,
        "awk, vdv; dtl_rms, dtl_peak, lift_off per axle"
    );
    let first = |measure: &str| -> Vec<String> {
        scored
            .iter()
            .filter(|r| r["quantity"] == measure && r["rank"] == "1")
            .map(|r| r["design"].clone())
            .collect()
    };
    for w in &winners {
        assert_eq!(w["paper_winners"], first(&w["paper_measure"]).join("; "));
        assert_eq!(w["field_winners"], first(&w["field_measure"]).join("; "));
        let rank_of_winner = scored
            .iter()
            .filter(|r| r["quantity"] == w["field_measure"])
            .filter(|r| first(&w["paper_measure"]).contains(&r["design"]))
            .map(|r| r["rank"].parse::<usize>().unwrap())
            .min()
            .unwrap();
        assert_eq!(w["paper_winner_rank"], rank_of_winner.to_string());
        assert_eq!(w["paper_winner_stays"], (rank_of_winner == 1).to_string());
        // Spearman's correlation has no value when one measure ties every point
        // (lift-off on roads too smooth to lift a wheel).
        let constant = |measure: &str| {
            let means: Vec<&String> = scored
                .iter()
                .filter(|r| r["quantity"] == measure)
                .map(|r| &r["mean"])
                .collect();
            means.iter().all(|m| *m == means[0])
        };
        if constant(&w["paper_measure"]) || constant(&w["field_measure"]) {
            assert_eq!(w["rank_correlation"], "", "{w:?}");
        } else {
            let rho = number(w, "rank_correlation");
            assert!((-1.0..=1.0).contains(&rho), "{rho}");
        }
    }
}

/// A CSV row as column name → cell.
pub(crate) type Row = HashMap<String, String>;

/// The header and the rows of a CSV file.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Row>) {
    let mut reader = csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{} is not readable CSV: {e}", path.display()));
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| {
            let r = r.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(r.len(), header.len(), "{}", path.display());
            header
                .iter()
                .cloned()
                .zip(r.iter().map(String::from))
                .collect()
        })
        .collect();
    (header, rows)
}

pub(crate) fn assert_header(path: &Path, expected: &[&str]) -> Vec<Row> {
    let (header, rows) = read_csv(path);
    assert_eq!(header, expected, "{}", path.display());
    assert!(!rows.is_empty(), "{} has no rows", path.display());
    rows
}

/// Parses an SVG file with quick-xml to the end; its root must be `<svg>` and it must
/// hold text (axis labels).
pub(crate) fn assert_valid_svg(path: &Path) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{} is not readable: {e}", path.display()));
    let mut reader = quick_xml::Reader::from_str(&text);
    let (mut root, mut texts) = (None, 0);
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                texts += usize::from(name == "text");
                root.get_or_insert(name);
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("{} is not valid XML: {e}", path.display()),
        }
    }
    assert_eq!(root.as_deref(), Some("svg"), "{}", path.display());
    assert!(texts > 3, "{} has no labels", path.display());
}

pub(crate) fn number(row: &Row, column: &str) -> f64 {
    row[column]
        .parse()
        .unwrap_or_else(|_| panic!("column {column}: `{}` is not a number", row[column]))
}

#[test]
fn paper_quick_writes_every_file_plot_and_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let output = succeed(&[
        "paper",
        "--quick",
        "--quiet",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    // --quiet means what it means for `mfde optimize`: no progress, the summary stays.
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        !stdout.contains("[1/5]"),
        "progress despite --quiet:\n{stdout}"
    );
    assert!(stdout.contains("paper: done in"), "{stdout}");
    assert!(String::from_utf8_lossy(&output.stderr).is_empty());

    for preset in [
        "paper-acc-v1",
        "paper-acc-v2",
        "paper-acc-d1",
        "paper-acc-d2",
        "paper-5obj",
    ] {
        for file in ["front.csv", "history.csv", "run.json", "tradeoff.json"] {
            assert!(out.join(preset).join(file).is_file(), "{preset}/{file}");
        }
    }
    let mut points_header = vec!["point", "source", "found_by"];
    let variables = ["k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"];
    let objectives = [
        "peak_acc_seat",
        "peak_v_1",
        "peak_v_2",
        "peak_d_1",
        "peak_d_2",
    ];
    let printed: Vec<String> = objectives.iter().map(|o| format!("printed_{o}")).collect();
    points_header.extend(variables);
    points_header.extend(objectives);
    points_header.extend(printed.iter().map(String::as_str));
    let points = assert_header(&out.join("points.csv"), &points_header);
    assert_eq!(
        points.len(),
        9 + 18,
        "our A, B1-B3, C1-C4, F and 18 literature points"
    );
    for row in &points {
        for objective in objectives {
            assert!(number(row, objective) > 0.0, "{} {objective}", row["point"]);
        }
    }
    let verdicts = assert_header(
        &out.join("verdicts.csv"),
        &[
            "point",
            "space",
            "ours",
            "ours_dominates",
            "it_dominates_ours",
            "front_members_dominating_it",
            "front_members_it_dominates",
            "front_size",
        ],
    );
    assert_verdicts_follow_from_the_written_values(&out, &points, &verdicts);
    let mc = out.join("montecarlo");
    let figure_values = assert_header(&mc.join("montecarlo.csv"), &VALUES_HEADER);
    // The field's measures: every point on the same roads; the figures' Monte Carlo is
    // the selection of its designs.
    let measures = out.join("measures");
    let all_values = assert_header(&measures.join("montecarlo.csv"), &VALUES_HEADER);
    assert_eq!(
        all_values.len(),
        27 * 20,
        "every point on the 20 roads of --quick"
    );
    for row in &figure_values {
        let same = all_values
            .iter()
            .find(|r| r["road"] == row["road"] && r["design"] == row["design"])
            .unwrap_or_else(|| panic!("{} on road {}", row["design"], row["road"]));
        assert_eq!(same, row);
    }
    assert_measures_reduce_the_per_road_values(&measures, &all_values, 27);
    let summary = read_csv(&mc.join("summary.csv")).1;
    assert_eq!(summary.len(), 2 * 7, "7 designs x (max, -min)");
    assert!(
        summary.iter().all(|r| r["roads"] == "20"),
        "--quick runs 20 roads"
    );
    read_csv(&mc.join("dominance.csv"));
    assert_header(
        &out.join("double_bump/response.csv"),
        &[
            "design", "time", "acc_seat", "z_c", "d_1", "d_2", "v_1", "v_2",
        ],
    );
    for svg in [
        "fronts.svg",
        "montecarlo/montecarlo.svg",
        "montecarlo/montecarlo_c1.svg",
        "montecarlo/montecarlo_f.svg",
        "double_bump/response.svg",
    ] {
        assert_valid_svg(&out.join(svg));
    }

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Table 1 on our road"));
    assert!(report.contains("| point | source | k_ss |"));
    assert!(
        report.contains("never digits"),
        "the MODEL.md §3 caveat is stated"
    );
    assert!(report.contains("## Five objectives: F (ours) against F (paper) and F'"));
    let section = report
        .split("## The field's measures on 20 random roads: do the paper's winners stay winners?")
        .nth(1)
        .expect("the field's measures section");
    let section = section.split("\n## ").next().unwrap();
    for point in &points {
        assert_eq!(
            section
                .matches(&format!("\n| {} |", point["point"]))
                .count(),
            2,
            "{}: a row in the means and in the quantiles table",
            point["point"]
        );
    }
    assert!(
        section.contains("| ride comfort | peak_acc_seat |"),
        "{section}"
    );
    assert!(section.contains("The paper's winner stays the winner by "));
    for literature in [
        "C'1", "C''1", "C'2", "C''2", "C'3", "C''3", "C'4", "C''4", "F'",
    ] {
        let verdict = format!("- {literature} in ");
        assert!(report.contains(&verdict), "no verdict for {literature}");
    }
    assert_eq!(
        report.matches("\n- ").count() - 2 - 4,
        verdicts.len(),
        "one sentence per verdict (plus two five-objective sentences and four figure items)"
    );
}

/// Pareto dominance for minimisation, written here independently of mfde's:
/// `a` is nowhere worse than `b` and somewhere better.
fn dominates(a: &[f64], b: &[f64]) -> bool {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// The objective columns of a verdict's `space` cell (`(peak_acc_seat, peak_v_1)` or
/// `all five objectives`) and the preset whose run the front counts come from.
fn space_columns(space: &str) -> (Vec<&'static str>, &'static str) {
    const OBJECTIVES: [&str; 5] = [
        "peak_acc_seat",
        "peak_v_1",
        "peak_v_2",
        "peak_d_1",
        "peak_d_2",
    ];
    const PLANE_PRESETS: [&str; 4] = [
        "paper-acc-v1",
        "paper-acc-v2",
        "paper-acc-d1",
        "paper-acc-d2",
    ];
    if space == "all five objectives" {
        return (OBJECTIVES.to_vec(), "paper-5obj");
    }
    let k = (1..5)
        .find(|&k| space == format!("(peak_acc_seat, {})", OBJECTIVES[k]))
        .unwrap_or_else(|| panic!("unknown space `{space}`"));
    (vec![OBJECTIVES[0], OBJECTIVES[k]], PLANE_PRESETS[k - 1])
}

/// Every verdict of `verdicts.csv` recomputed from the values the run wrote: the two
/// dominance flags from the objectives in `points.csv` (written as shortest round-trip
/// floats, so parsing them gives the values judged), the front counts from the rank-0
/// rows of the preset's `front.csv` (rows with empty objective cells, failed
/// evaluations, are left out as `mfde paper` leaves them out).
fn assert_verdicts_follow_from_the_written_values(out: &Path, points: &[Row], verdicts: &[Row]) {
    let point = |label: &str| -> &Row {
        points
            .iter()
            .find(|p| p["point"] == label)
            .unwrap_or_else(|| panic!("verdicts.csv names `{label}`, which points.csv lacks"))
    };
    let flag = |row: &Row, column: &str| match row[column].as_str() {
        "true" => true,
        "false" => false,
        other => panic!("{column} is `{other}`, not true or false: {row:?}"),
    };
    let count = |row: &Row, column: &str| -> usize {
        row[column]
            .parse()
            .unwrap_or_else(|_| panic!("{column} is not a count: {row:?}"))
    };
    for row in verdicts {
        let (columns, preset) = space_columns(&row["space"]);
        let project = |r: &Row| -> Vec<f64> { columns.iter().map(|c| number(r, c)).collect() };
        let (theirs, ours) = (point(&row["point"]), point(&row["ours"]));
        assert_ne!(
            theirs["source"], "ours",
            "a literature point is judged: {row:?}"
        );
        assert_eq!(ours["source"], "ours", "against one of ours: {row:?}");
        let (theirs, ours) = (project(theirs), project(ours));
        assert_eq!(
            (flag(row, "ours_dominates"), flag(row, "it_dominates_ours")),
            (dominates(&ours, &theirs), dominates(&theirs, &ours)),
            "dominance of {ours:?} and {theirs:?}: {row:?}"
        );
        let front: Vec<Vec<f64>> = read_csv(&out.join(preset).join("front.csv"))
            .1
            .iter()
            .filter(|r| r["rank"] == "0" && columns.iter().all(|c| !r[*c].is_empty()))
            .map(project)
            .collect();
        let dominating = front.iter().filter(|m| dominates(m, &theirs)).count();
        let dominated = front.iter().filter(|m| dominates(&theirs, m)).count();
        assert_eq!(
            (
                count(row, "front_members_dominating_it"),
                count(row, "front_members_it_dominates"),
                count(row, "front_size"),
            ),
            (dominating, dominated, front.len()),
            "front counts of {preset}: {row:?}"
        );
    }
}

/// Runs the designs of `csv` on five roads and returns the rows of montecarlo.csv and
/// dominance.csv.
fn monte_carlo(csv: &str, roads: &str) -> (Vec<Row>, Vec<Row>) {
    let dir = tempfile::tempdir().unwrap();
    let designs = dir.path().join("designs.csv");
    std::fs::write(&designs, csv).unwrap();
    let out = dir.path().join("mc");
    succeed(&[
        "montecarlo",
        "--designs",
        designs.to_str().unwrap(),
        "--roads",
        roads,
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    for file in ["summary.csv", "summary.md", "dominance.csv"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    assert_valid_svg(&out.join("montecarlo.svg"));
    let values = assert_header(&out.join("montecarlo.csv"), &VALUES_HEADER);
    let designs = values.iter().filter(|r| r["road"] == "1").count();
    assert_measures_reduce_the_per_road_values(&out, &values, designs);
    (values, read_csv(&out.join("dominance.csv")).1)
}

/// One 5 s step of the FMU on road `seed`, read from its running aggregates.
fn direct_evaluation(fmu: &Fmu, design: &[(&str, f64)], seed: i32) -> HashMap<String, f64> {
    let mut instance = fmu.instantiate("direct").unwrap();
    instance.setup_experiment(None, 0.0, Some(5.0)).unwrap();
    for (name, value) in design {
        instance.set_value(name, &Value::Real(*value)).unwrap();
    }
    instance
        .set_value("road_seed", &Value::Integer(seed))
        .unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
    instance.do_step(0.0, 5.0, true).unwrap();
    // The quantities between `road, design` and `error`.
    VALUES_HEADER[2..VALUES_HEADER.len() - 1]
        .iter()
        .map(|name| match instance.get_value(name).unwrap() {
            Value::Real(v) => ((*name).to_owned(), v),
            other => panic!("{name} is {other:?}"),
        })
        .collect()
}

#[test]
fn montecarlo_values_equal_a_direct_fmu_evaluation_per_road() {
    let soft = [
        ("k_ss", 60000.0),
        ("c_ss", 1500.0),
        ("k_s1", 12000.0),
        ("c_s1", 900.0),
        ("k_s2", 14000.0),
        ("c_s2", 1100.0),
        ("r", 0.25),
    ];
    let stiff = [
        ("k_ss", 140000.0),
        ("c_ss", 3500.0),
        ("k_s1", 19000.0),
        ("c_s1", 1900.0),
        ("k_s2", 19500.0),
        ("c_s2", 1800.0),
        ("r", 0.45),
    ];
    let row = |label: &str, d: &[(&str, f64)]| {
        let values: Vec<String> = d.iter().map(|(_, v)| v.to_string()).collect();
        format!("{label},{}\n", values.join(","))
    };
    let csv = format!(
        "point,k_ss,c_ss,k_s1,c_s1,k_s2,c_s2,r\n{}{}",
        row("soft", &soft),
        row("stiff", &stiff)
    );
    let (values, dominance) = monte_carlo(&csv, "5");
    assert_eq!(values.len(), 10, "2 designs x 5 roads");
    let fmu = Fmu::open(&vehicle_fmu()).unwrap();
    for row in &values {
        let seed: i32 = row["road"].parse().unwrap();
        let design = if row["design"] == "soft" {
            &soft
        } else {
            &stiff
        };
        let direct = direct_evaluation(&fmu, design, seed);
        for (name, expected) in &direct {
            assert_eq!(
                number(row, name),
                *expected,
                "road {seed} {} {name}",
                row["design"]
            );
        }
        assert!(row["error"].is_empty());
    }
    assert_ne!(
        values[0]["max_acc_seat"], values[2]["max_acc_seat"],
        "roads differ"
    );

    assert_eq!(dominance.len(), 2, "both ordered pairs");
    let fraction = |a: &str, b: &str, column: &str| {
        let row = dominance
            .iter()
            .find(|r| r["design_a"] == a && r["design_b"] == b)
            .unwrap();
        let f = number(row, column);
        assert!((0.0..=1.0).contains(&f), "{a} over {b} {column}: {f}");
        f
    };
    for column in ["a_dominates_b_envelope", "a_dominates_b_peaks"] {
        let sum = fraction("soft", "stiff", column) + fraction("stiff", "soft", column);
        assert!(sum <= 1.0, "{column}: {sum}");
    }
}

#[test]
fn montecarlo_accepts_the_literature_table_as_it_is() {
    let csv = std::fs::read_to_string(
        mfde_test_support::workspace_root().join("data/literature_points.csv"),
    )
    .unwrap();
    let (values, dominance) = monte_carlo(&csv, "1");
    assert_eq!(values.len(), 18);
    assert_eq!(values[0]["design"], "A");
    assert_eq!(dominance.len(), 18 * 17);
}

#[test]
fn response_on_the_double_bump_is_still_until_the_front_wheel_reaches_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("response");
    succeed(&[
        "response",
        "--point",
        "F",
        "--design",
        "k_ss=60000,c_ss=2000,k_s1=15000,c_s1=1000,k_s2=15000,c_s2=1000,r=0.3",
        "--road",
        "double-bump",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_valid_svg(&out.join("response.svg"));
    let rows = assert_header(
        &out.join("response.csv"),
        &[
            "design", "time", "acc_seat", "z_c", "d_1", "d_2", "v_1", "v_2",
        ],
    );
    for label in ["F", "design"] {
        let series: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r["design"] == label)
            .map(|r| (number(r, "time"), number(r, "acc_seat")))
            .collect();
        assert_eq!(series.len(), 5001, "{label}: 0 to 5 s at 1 ms");
        // The first bump starts at x = 5 m, reached at t = 0.5 s at 10 m/s.
        for &(t, acc) in series.iter().filter(|(t, _)| *t < 0.5) {
            assert_eq!(acc, 0.0, "{label} at t = {t}");
        }
        let after: Vec<f64> = series
            .iter()
            .filter(|(t, _)| *t > 0.5 && *t < 0.6)
            .map(|(_, acc)| *acc)
            .collect();
        assert!(
            after.iter().all(|acc| *acc != 0.0),
            "{label}: moving on the bump"
        );
    }
}

#[test]
fn bad_inputs_fail_with_a_message_that_says_what_to_fix() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let designs = dir.path().join("designs.csv");
    std::fs::write(&designs, "point,k_sss,c_ss\nX,60000,2000\n").unwrap();
    let message = fail(&[
        "montecarlo",
        "--designs",
        designs.to_str().unwrap(),
        "--roads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        message.contains("`k_sss`") && message.contains("k_ss"),
        "{message}"
    );

    std::fs::write(&designs, "label,k_ss\nX,60000\n").unwrap();
    let message = fail(&[
        "montecarlo",
        "--designs",
        designs.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(message.contains("`point`"), "{message}");

    let message = fail(&["response", "--point", "C9", "--out", out.to_str().unwrap()]);
    assert!(
        message.contains("`C9`") && message.contains("C''4"),
        "{message}"
    );

    let message = fail(&[
        "response",
        "--point",
        "F",
        "--road",
        "bumpy",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        message.contains("`bumpy`") && message.contains("random:SEED"),
        "{message}"
    );

    let message = fail(&[
        "response",
        "--design",
        "k_ss=abc",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        message.contains("k_ss") && message.contains("number"),
        "{message}"
    );
}

#[test]
fn montecarlo_files_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let designs = mfde_test_support::workspace_root().join("data/literature_points.csv");
    let run = |threads: &str| {
        let out = dir.path().join(format!("threads-{threads}"));
        succeed(&[
            "montecarlo",
            "--designs",
            designs.to_str().unwrap(),
            "--roads",
            "3",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        [
            "montecarlo.csv",
            "summary.csv",
            "dominance.csv",
            "montecarlo.svg",
            "measures.csv",
            "winners.csv",
        ]
        .map(|file| std::fs::read(out.join(file)).unwrap())
    };
    assert_eq!(run("1"), run("2"), "same bytes on 1 and 2 threads");
}

mod judging {
    //! `judge` on points whose relations are known by construction, without the FMU.

    use mfde::paper::analysis::{EvaluatedPoint, Member, RunResult, Space, Verdict, judge};

    /// A point in [`PAPER_OBJECTIVES`](mfde::paper::literature::PAPER_OBJECTIVES)
    /// order; the design does not take part in judging.
    fn point(label: &str, source: &str, objectives: [f64; 5]) -> EvaluatedPoint {
        EvaluatedPoint {
            label: label.to_owned(),
            source: source.to_owned(),
            found_by: "test".to_owned(),
            design: [0.0; 7],
            objectives,
            printed: None,
        }
    }

    fn member(objectives: &[f64]) -> Member {
        Member {
            design: vec![0.0; 7],
            objectives: objectives.to_vec(),
        }
    }

    /// A run whose first front is `front` (objectives in the run's order).
    fn run(preset: &str, objectives: &[&str], front: &[&[f64]]) -> RunResult {
        let first_front: Vec<Member> = front.iter().map(|o| member(o)).collect();
        RunResult {
            preset: preset.to_owned(),
            variables: vec!["k_ss".to_owned()],
            objectives: objectives.iter().map(|o| (*o).to_owned()).collect(),
            tradeoff: first_front[0].clone(),
            first_front,
            dominated: vec![member(&[9.0; 5][..objectives.len()])],
        }
    }

    fn verdict(
        point: &str,
        space: Space,
        ours: &str,
        (ours_dominates, it_dominates_ours): (bool, bool),
        (front_dominating, front_dominated, front_size): (usize, usize, usize),
    ) -> Verdict {
        Verdict {
            point: point.to_owned(),
            space,
            ours: ours.to_owned(),
            ours_dominates,
            it_dominates_ours,
            front_dominating,
            front_dominated,
            front_size,
        }
    }

    #[test]
    fn judge_finds_dominating_dominated_incomparable_and_equal_points() {
        let runs = vec![
            // Plane 1 (peak_acc_seat, peak_v_1): [1, 1] dominates C'1 = [2, 2], [3, 1]
            // does not, [1.5, 3] neither; none is dominated by C'1.
            run(
                "paper-acc-v1",
                &["peak_acc_seat", "peak_v_1"],
                &[&[1.0, 1.0], &[3.0, 1.0], &[1.5, 3.0]],
            ),
            // Plane 2: C'2 = [0.5, 0.5] dominates both members.
            run(
                "paper-acc-v2",
                &["peak_acc_seat", "peak_v_2"],
                &[&[1.0, 1.0], &[0.6, 2.0]],
            ),
            // Plane 3: C'3 = [0.5, 2] is dominated by [0.4, 2] and dominates [0.5, 3].
            run(
                "paper-acc-d1",
                &["peak_acc_seat", "peak_d_1"],
                &[&[1.0, 1.0], &[0.4, 2.0], &[0.5, 3.0]],
            ),
            // Plane 4: C'4 = [1, 1] equals the one member.
            run(
                "paper-acc-d2",
                &["peak_acc_seat", "peak_d_2"],
                &[&[1.0, 1.0]],
            ),
            // Five objectives: F' is worse than the first member in one objective only
            // and better than the second in all.
            run(
                "paper-5obj",
                &[
                    "peak_acc_seat",
                    "peak_v_1",
                    "peak_v_2",
                    "peak_d_1",
                    "peak_d_2",
                ],
                &[&[1.0, 1.0, 1.0, 1.0, 1.0], &[2.0, 2.0, 2.0, 2.0, 2.0]],
            ),
        ];
        // The objectives outside a plane would change the verdicts of C'1, C'2 and C'4
        // (to incomparable, incomparable and dominated) if they were wrongly judged too.
        let points = vec![
            point("C1 (ours)", "ours", [1.0, 1.0, 9.0, 9.0, 9.0]),
            point("C2 (ours)", "ours", [1.0, 0.0, 1.0, 0.0, 0.0]),
            point("C3 (ours)", "ours", [1.0, 9.0, 9.0, 1.0, 9.0]),
            point("C4 (ours)", "ours", [1.0, 0.0, 0.0, 0.0, 1.0]),
            point("F (ours)", "ours", [1.0, 1.0, 1.0, 1.0, 1.0]),
            point("C'1", "ref10 MUGA", [2.0, 2.0, 0.0, 0.0, 0.0]), // dominated by C1
            point("C'2", "ref10 MUGA", [0.5, 9.0, 0.5, 9.0, 9.0]), // dominates C2
            point("C'3", "ref12 PSO-GA", [0.5, 0.0, 0.0, 2.0, 0.0]), // incomparable with C3
            point("C'4", "ref12 PSO-GA", [1.0, 9.0, 9.0, 9.0, 1.0]), // equal to C4
            point("F'", "ref12 PSO-GA", [1.0, 1.0, 1.0, 1.0, 1.5]), // dominated by F
            point("C1 (paper)", "seed", [1.0, 0.5, 0.0, 0.0, 0.0]), // dominates C1
        ];
        let c = |k: usize| format!("C{k} (ours)");
        let expected = vec![
            verdict("C'1", Space::Plane(1), &c(1), (true, false), (1, 0, 3)),
            verdict("C'2", Space::Plane(2), &c(2), (false, true), (0, 2, 2)),
            verdict("C'3", Space::Plane(3), &c(3), (false, false), (1, 1, 3)),
            verdict("C'4", Space::Plane(4), &c(4), (false, false), (0, 0, 1)),
            verdict("F'", Space::Five, "F (ours)", (true, false), (1, 1, 2)),
            verdict(
                "C1 (paper)",
                Space::Plane(1),
                &c(1),
                (false, true),
                (0, 3, 3),
            ),
        ];
        assert_eq!(judge(&runs, &points), expected);
    }

    #[test]
    fn judge_skips_our_own_points_and_spaces_without_our_point() {
        let runs: Vec<RunResult> = (0..5)
            .map(|_| run("any", &["peak_acc_seat", "peak_v_1"], &[&[1.0, 1.0]]))
            .collect();
        // Only our C1 exists: C'2 has nothing to be compared with, our points are not
        // judged, A (judged in every plane) only in plane 1.
        let points = vec![
            point("C1 (ours)", "ours", [1.0; 5]),
            point("C2 (paper)", "ours", [1.0; 5]),
            point("C'2", "ref10 MUGA", [2.0; 5]),
            point("A (paper)", "seed", [2.0; 5]),
        ];
        let verdicts = judge(&runs, &points);
        assert_eq!(
            verdicts,
            [verdict(
                "A (paper)",
                Space::Plane(1),
                "C1 (ours)",
                (true, false),
                (1, 0, 1)
            )]
        );
    }
}
