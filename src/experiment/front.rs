//! A front read back to choose from ([`super::decide`]): the feasible first front of a
//! run directory, or the rows of any CSV file (a front written by another tool).
//!
//! A run directory gives its designs in `front.csv` (the final population, in the user's
//! sense: a maximised objective as the FMU gives it), its variable and objective names in
//! `tradeoff.json` and each objective's sense and unit in `run.json`'s `problem_spec`
//! (benchmark runs have none: they minimise every objective, without units). Only the
//! members of rank 0 that meet every constraint (`violation` 0, or no `violation`
//! column) are kept, in the file's order, which is the order of the run's own first
//! front: [`super::decide::Method::NormalisedSum`] on it chooses the design of
//! `tradeoff.json`.
//!
//! A [`Front`] keeps its objectives in the **minimisation** sense (maximised ones
//! negated, [`negate_maximized`]), as [`super::decide::decide`] needs them;
//! [`Front::in_user_sense`] turns a vector back.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::run_dir::{files, read_chosen_design, read_run_record, run_record_if_any};
use crate::optim::problem::negate_maximized;

/// One objective of a front.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontObjective {
    /// Its column name.
    pub name: String,
    /// Its unit, where the run knows one.
    pub unit: Option<String>,
    /// Whether larger is better.
    pub maximized: bool,
}

/// One design of a front.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontMember {
    /// Its data row in the file (0 is the first row after the header).
    pub row: usize,
    /// Its design variables, in [`Front::variables`]' order.
    pub design: Vec<f64>,
    /// Its objectives in the minimisation sense, in [`Front::objectives`]' order.
    pub objectives: Vec<f64>,
}

/// A set of designs to choose one from.
#[derive(Clone, Debug, PartialEq)]
pub struct Front {
    /// The file the designs come from.
    pub file: PathBuf,
    /// Design variable names.
    pub variables: Vec<String>,
    /// The objectives.
    pub objectives: Vec<FrontObjective>,
    /// The designs, in the file's order.
    pub members: Vec<FrontMember>,
}

impl Front {
    /// The feasible first front of the finished run in `dir`.
    pub fn of_run(dir: &Path) -> anyhow::Result<Front> {
        if !dir.is_dir() {
            bail!(
                "{} is not a directory: give the --out directory of a finished `mfde optimize` \
                 run (e.g. `mfde optimize --preset paper-5obj --out {}`), or a CSV file with --front",
                dir.display(),
                dir.display()
            );
        }
        let chosen = read_chosen_design(dir)?;
        let variables: Vec<String> = chosen.design.into_iter().map(|(name, _)| name).collect();
        let names: Vec<String> = chosen
            .objectives
            .into_iter()
            .map(|(name, _)| name)
            .collect();
        let objectives = objectives_of_run(dir, names)?;
        let file = dir.join(files::FRONT);
        let table = Table::read(&file)?;
        let variable_columns = table.columns(&variables)?;
        let names: Vec<String> = objectives.iter().map(|o| o.name.clone()).collect();
        let objective_columns = table.columns(&names)?;
        let rank = table.columns(&["rank".to_owned()])?[0];
        let violation = table.header.iter().position(|h| h == "violation");
        let maximized: Vec<bool> = objectives.iter().map(|o| o.maximized).collect();
        let mut members = Vec::new();
        for (row, cells) in table.rows.iter().enumerate() {
            let feasible = violation.is_none_or(|c| cells[c].parse::<f64>() == Ok(0.0));
            if cells[rank] != "0" || !feasible {
                continue;
            }
            // A failed evaluation has empty objective cells; it is never in the front.
            let (Some(design), Some(values)) = (
                numbers(cells, &variable_columns),
                numbers(cells, &objective_columns),
            ) else {
                continue;
            };
            members.push(FrontMember {
                row,
                design,
                objectives: negate_maximized(&maximized, &values),
            });
        }
        if members.is_empty() {
            bail!(
                "{} holds no feasible non-dominated design: no design of the run meets every \
                 constraint (see {}); {}",
                file.display(),
                dir.join(files::RUN).display(),
                infeasible_advice(dir)
            );
        }
        Ok(Front {
            file,
            variables,
            objectives,
            members,
        })
    }

    /// Every row of the CSV file at `path`: the columns named in `objectives` (all
    /// numeric columns when `None`) are the objectives, the other numeric columns the
    /// design variables; the objectives named in `maximized` are maximised, the others
    /// minimised.
    pub fn of_csv(
        path: &Path,
        objectives: Option<&[String]>,
        maximized: &[String],
    ) -> anyhow::Result<Front> {
        let table = Table::read(path)?;
        if table.rows.is_empty() {
            bail!(
                "{} has a header but no rows: there is nothing to choose from",
                path.display()
            );
        }
        let is_number = |cell: &String| cell.trim().parse::<f64>().is_ok();
        let is_empty = |cell: &String| cell.trim().is_empty();
        // A column of numbers: every cell parses, `nan` and `inf` included (they are
        // refused below as objectives, naming the row, rather than silently turning the
        // column into a non-objective).
        let numeric: Vec<usize> = (0..table.header.len())
            .filter(|&c| table.rows.iter().all(|r| is_number(&r[c])))
            .collect();
        let objective_columns = match objectives {
            Some(names) => table.columns(names)?,
            // Every column of numbers, and every column of numbers with gaps (an empty
            // cell, as pandas writes NaN), whose gaps are refused below.
            None => (0..table.header.len())
                .filter(|&c| {
                    table.rows.iter().any(|r| is_number(&r[c]))
                        && table
                            .rows
                            .iter()
                            .all(|r| is_number(&r[c]) || is_empty(&r[c]))
                })
                .collect(),
        };
        if objective_columns.is_empty() {
            bail!(
                "{} has no column of numbers only; name the objective columns with --objectives a,b",
                path.display()
            );
        }
        let fix = match objectives {
            Some(_) => "fix the value or remove the row",
            None => {
                "fix the value or remove the row; if the column is not an objective, name the \
                 objective columns with --objectives a,b (every column of numbers is one \
                 without it)"
            }
        };
        let variable_columns: Vec<usize> = numeric
            .into_iter()
            .filter(|c| !objective_columns.contains(c))
            .collect();
        let name_of = |c: &usize| table.header[*c].clone();
        let objective_names: Vec<String> = objective_columns.iter().map(name_of).collect();
        if let Some(unknown) = maximized.iter().find(|m| !objective_names.contains(m)) {
            bail!(
                "--maximize names `{unknown}`, which is not an objective of {} (objectives: {})",
                path.display(),
                objective_names.join(", ")
            );
        }
        let objectives: Vec<FrontObjective> = objective_names
            .into_iter()
            .map(|name| FrontObjective {
                maximized: maximized.contains(&name),
                name,
                unit: None,
            })
            .collect();
        let senses: Vec<bool> = objectives.iter().map(|o| o.maximized).collect();
        let mut members = Vec::new();
        for (row, cells) in table.rows.iter().enumerate() {
            let values =
                numbers(cells, &objective_columns).filter(|v| v.iter().all(|x| x.is_finite()));
            let Some(values) = values else {
                let (column, cell) = objective_columns
                    .iter()
                    .map(|&c| (c, cells[c].trim()))
                    .find(|(_, cell)| !cell.parse::<f64>().is_ok_and(f64::is_finite))
                    .unwrap_or((objective_columns[0], ""));
                let cell = if cell.is_empty() {
                    "empty".to_owned()
                } else {
                    format!("`{cell}`")
                };
                bail!(
                    "row {row} of {} (0 = the first after the header), objective column `{}`: \
                     {cell} is not a finite number; {fix}",
                    path.display(),
                    table.header[column]
                );
            };
            members.push(FrontMember {
                row,
                design: numbers(cells, &variable_columns).unwrap_or_default(),
                objectives: negate_maximized(&senses, &values),
            });
        }
        Ok(Front {
            file: path.to_path_buf(),
            variables: variable_columns.iter().map(name_of).collect(),
            objectives,
            members,
        })
    }

    /// The members' objectives, minimised, as [`super::decide::decide`] takes them.
    pub fn minimised(&self) -> Vec<Vec<f64>> {
        self.members.iter().map(|m| m.objectives.clone()).collect()
    }

    /// `objectives` (minimisation sense) in the user's sense: maximised ones negated back.
    /// The negation is its own inverse, so this also turns a vector given in the user's
    /// sense (an ASF reference point) into the minimisation sense.
    pub fn in_user_sense(&self, objectives: &[f64]) -> Vec<f64> {
        let maximized: Vec<bool> = self.objectives.iter().map(|o| o.maximized).collect();
        negate_maximized(&maximized, objectives)
    }
}

/// What to do about the run in `dir` none of whose designs meets its constraints: a new,
/// longer run (a resumed run cannot change its --generations or --population), from the
/// run's own configuration, or with relaxed limits in it.
fn infeasible_advice(dir: &Path) -> String {
    let record = run_record_if_any(dir);
    let generations = record
        .as_ref()
        .and_then(|r| r.pointer("/config/generations"))
        .and_then(serde_json::Value::as_u64);
    let problem = record
        .as_ref()
        .and_then(|r| r["problem"].as_str())
        .map(str::to_owned);
    let config = dir.join(files::CONFIG);
    let improved = dir.join(files::BASELINE).is_file();
    let source = if config.is_file() {
        format!("--config {}", config.display())
    } else {
        match problem.as_deref() {
            Some(name) if !name.starts_with("fmu:") => format!("--problem {name}"),
            _ => "--config FILE.toml".to_owned(),
        }
    };
    let longer = match generations {
        Some(g) => format!("--generations {}", g.saturating_mul(2).max(1)),
        None => "--generations N".to_owned(),
    };
    let baseline = if improved { " --improve-on DESIGN" } else { "" };
    let mut advice = format!(
        "a resumed run cannot change its --generations or --population, so start a new, \
         longer run: `mfde optimize {source}{baseline} {longer} --out NEW_DIR`"
    );
    let mut notes = Vec::new();
    if improved {
        notes.push(format!(
            "DESIGN: the design the run improved on, recorded in {}",
            dir.join(files::BASELINE).display()
        ));
    }
    if let Some(g) = generations {
        notes.push(format!("this run had {g} generations"));
    }
    if !notes.is_empty() {
        advice += &format!(" ({})", notes.join("; "));
    }
    advice += "; a larger --population helps too";
    if improved {
        advice += &format!(
            "; the constraints include the baseline's bounds (--improve-on): no design was \
             found that dominates the baseline, {} is empty and run.json's `improve_on` holds \
             the closest one; run without --improve-on to choose from the whole front",
            files::IMPROVEMENTS
        );
    }
    // A benchmark's constraints are its own; an FMU run's are in its configuration.
    let configured = if config.is_file() {
        Some(config.display().to_string())
    } else {
        source
            .ends_with("FILE.toml")
            .then(|| "FILE.toml".to_owned())
    };
    if let Some(configured) = configured {
        advice += &format!(
            "; or relax the `[[constraint]]` limits (or widen the design bounds) in \
             {configured} and start the new run from it"
        );
    }
    advice
}

/// The objectives named `names`, with the sense and unit `run.json` gives them.
fn objectives_of_run(dir: &Path, names: Vec<String>) -> anyhow::Result<Vec<FrontObjective>> {
    let record = read_run_record(dir, |path| format!("cannot read {}", path.display()))?;
    let specified = record
        .pointer("/problem_spec/objectives")
        .and_then(serde_json::Value::as_array);
    Ok(names
        .into_iter()
        .map(|name| {
            let spec =
                specified.and_then(|all| all.iter().find(|o| o["label"].as_str() == Some(&name)));
            FrontObjective {
                unit: spec.and_then(|o| o["unit"].as_str()).map(str::to_owned),
                maximized: spec.is_some_and(|o| o["sense"].as_str() == Some("maximize")),
                name,
            }
        })
        .collect())
}

/// The numbers in `columns` of a row, `None` if one is empty or not a number.
fn numbers(cells: &[String], columns: &[usize]) -> Option<Vec<f64>> {
    columns
        .iter()
        .map(|&c| cells[c].trim().parse().ok())
        .collect()
}

/// A CSV file as text cells.
struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &Path) -> anyhow::Result<Table> {
        let mut reader = csv::Reader::from_path(path).with_context(|| {
            format!(
                "cannot read {}; give a run directory written by `mfde optimize --out`, or a CSV front",
                path.display()
            )
        })?;
        let invalid = || format!("{} is not valid CSV", path.display());
        let header: Vec<String> = reader
            .headers()
            .with_context(invalid)?
            .iter()
            .map(str::to_owned)
            .collect();
        let rows = reader
            .records()
            .map(|r| Ok(r?.iter().map(str::to_owned).collect()))
            .collect::<Result<Vec<Vec<String>>, csv::Error>>()
            .with_context(invalid)?;
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// The positions of the columns named `names`.
    fn columns(&self, names: &[String]) -> anyhow::Result<Vec<usize>> {
        names
            .iter()
            .map(|name| {
                self.header.iter().position(|h| h == name).with_context(|| {
                    format!(
                        "{} has no column `{name}` (its columns: {})",
                        self.path.display(),
                        self.header.join(", ")
                    )
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::decide::{Method, decide};

    /// A run directory by hand: two variables, `comfort` minimised, `grip` maximised,
    /// one infeasible member of rank 0 and one dominated member.
    fn run_dir(dir: &Path) {
        std::fs::write(
            dir.join(files::FRONT),
            "a,b,comfort,grip,violation,rank,crowding\n\
             1,10,0.5,9,0.0,0,inf\n\
             2,20,0.1,1,0.0,0,inf\n\
             3,30,0.01,100,0.25,0,inf\n\
             4,40,0.3,7,0.0,0,0.5\n\
             5,50,0.6,2,0.0,1,inf\n\
             6,60,,,,2,inf\n",
        )
        .expect("front.csv");
        std::fs::write(
            dir.join(files::TRADEOFF),
            r#"{"design": {"a": 4, "b": 40}, "objectives": {"comfort": 0.3, "grip": 7}}"#,
        )
        .expect("tradeoff.json");
        std::fs::write(
            dir.join(files::RUN),
            r#"{"problem_spec": {"objectives": [
                {"label": "comfort", "sense": "minimize", "unit": "m/s2"},
                {"label": "grip", "sense": "maximize", "unit": null}]}}"#,
        )
        .expect("run.json");
    }

    #[test]
    fn a_run_gives_its_feasible_first_front_minimised() {
        let dir = tempfile::tempdir().expect("temp dir");
        run_dir(dir.path());
        let front = Front::of_run(dir.path()).expect("a front");
        assert_eq!(front.variables, ["a", "b"]);
        assert_eq!(
            front.objectives,
            [
                FrontObjective {
                    name: "comfort".into(),
                    unit: Some("m/s2".into()),
                    maximized: false
                },
                FrontObjective {
                    name: "grip".into(),
                    unit: None,
                    maximized: true
                },
            ]
        );
        // The infeasible (row 2), dominated (row 4) and failed (row 5) members are out.
        let rows: Vec<usize> = front.members.iter().map(|m| m.row).collect();
        assert_eq!(rows, [0, 1, 3]);
        assert_eq!(front.minimised(), [[0.5, -9.0], [0.1, -1.0], [0.3, -7.0]]);
        assert_eq!(front.members[2].design, [4.0, 40.0]);
        assert_eq!(front.in_user_sense(&[0.3, -7.0]), [0.3, 7.0]);
        // The normalised sum in the minimisation sense: (0.3, 7) is the only balanced
        // one; maximising grip as if minimised would choose (0.1, 1) instead.
        let d = decide(&front.minimised(), &Method::NormalisedSum).expect("a decision");
        assert_eq!(front.members[d.index].row, 3);
        let as_if_minimised: Vec<Vec<f64>> = front
            .minimised()
            .iter()
            .map(|f| front.in_user_sense(f))
            .collect();
        let wrong = decide(&as_if_minimised, &Method::NormalisedSum).expect("a decision");
        assert_eq!(front.members[wrong.index].row, 1);
    }

    #[test]
    fn a_run_without_a_front_or_without_feasible_designs_names_the_fix() {
        let dir = tempfile::tempdir().expect("temp dir");
        let message = format!("{:#}", Front::of_run(dir.path()).expect_err("no run"));
        assert!(
            message.contains("mfde optimize --preset paper-5obj --out"),
            "{message}"
        );
        let missing = format!(
            "{:#}",
            Front::of_run(&dir.path().join("nowhere")).expect_err("no directory")
        );
        assert!(missing.contains("is not a directory") && missing.contains("--front"));
        run_dir(dir.path());
        std::fs::write(
            dir.path().join(files::FRONT),
            "a,b,comfort,grip,violation,rank,crowding\n1,10,0.5,9,0.5,0,inf\n",
        )
        .expect("front.csv");
        let message = format!("{:#}", Front::of_run(dir.path()).expect_err("infeasible"));
        assert!(
            message.contains("no feasible non-dominated design") && message.contains("relax"),
            "{message}"
        );
    }

    /// The refusal of a run without a feasible design, on the run `run_dir` writes with
    /// `run.json` replaced by `record` and the extra files `extra`.
    fn infeasible_refusal(record: &str, extra: &[&str]) -> (tempfile::TempDir, String) {
        let dir = tempfile::tempdir().expect("temp dir");
        run_dir(dir.path());
        std::fs::write(
            dir.path().join(files::FRONT),
            "a,b,comfort,grip,violation,rank,crowding\n1,10,0.5,9,0.5,0,inf\n",
        )
        .expect("front.csv");
        std::fs::write(dir.path().join(files::RUN), record).expect("run.json");
        for file in extra {
            std::fs::write(dir.path().join(file), "").expect("an extra file");
        }
        let message = format!("{:#}", Front::of_run(dir.path()).expect_err("infeasible"));
        (dir, message)
    }

    #[test]
    fn an_infeasible_run_is_advised_a_new_longer_run_not_a_refused_resume() {
        // An FMU run: a new run from its config.toml, or relaxed limits in it.
        let fmu = r#"{"problem": "fmu:Vehicle5Dof", "config": {"generations": 3}}"#;
        let (dir, message) = infeasible_refusal(fmu, &[files::CONFIG]);
        let config = dir.path().join(files::CONFIG);
        let command = format!(
            "`mfde optimize --config {} --generations 6 --out NEW_DIR`",
            config.display()
        );
        assert!(message.contains(&command), "{message}");
        assert!(message.contains("[[constraint]]"), "{message}");
        // `--resume` refuses a changed --generations: it must not be the advice.
        assert!(!message.contains("optimize --resume"), "{message}");
        assert!(message.contains("cannot change"), "{message}");
        // A benchmark's constraints are its own: only a longer run.
        let benchmark = r#"{"problem": "bnh", "config": {"generations": 10}}"#;
        let (_dir, message) = infeasible_refusal(benchmark, &[]);
        assert!(
            message.contains("`mfde optimize --problem bnh --generations 20 --out NEW_DIR`"),
            "{message}"
        );
        assert!(!message.contains("[[constraint]]"), "{message}");
        // A run of --improve-on: its constraints are the baseline's bounds too.
        let (_dir, message) = infeasible_refusal(benchmark, &[files::BASELINE]);
        assert!(
            message.contains("--improve-on DESIGN") && message.contains(files::BASELINE),
            "{message}"
        );
        assert!(message.contains("improvements.csv"), "{message}");
    }

    #[test]
    fn a_csv_front_takes_its_numeric_or_named_columns() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("front.csv");
        std::fs::write(
            &path,
            "label,x,f1,f2\nA,1,0.0,1.0\nB,2,0.5,0.5\nC,3,1.0,0.0\n",
        )
        .expect("csv");
        let all = Front::of_csv(&path, None, &[]).expect("a front");
        let names: Vec<&str> = all.objectives.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["x", "f1", "f2"]);
        assert!(all.variables.is_empty());
        let named = ["f1".to_owned(), "f2".to_owned()];
        let front = Front::of_csv(&path, Some(&named), &["f2".to_owned()]).expect("a front");
        assert_eq!(front.variables, ["x"]);
        assert_eq!(front.minimised(), [[0.0, -1.0], [0.5, -0.5], [1.0, -0.0]]);
        assert_eq!(front.members[1].design, [2.0]);
        let message = format!(
            "{:#}",
            Front::of_csv(&path, Some(&["f3".to_owned()]), &[]).expect_err("no f3")
        );
        assert!(message.contains("no column `f3`") && message.contains("label, x, f1, f2"));
        std::fs::write(&path, "f1,f2\n0,1\n0.5,\n").expect("csv");
        let message = format!(
            "{:#}",
            Front::of_csv(&path, Some(&named), &[]).expect_err("a gap")
        );
        assert!(message.contains("row 1"), "{message}");
    }

    #[test]
    fn a_csv_column_of_numbers_with_a_nan_an_inf_or_a_gap_is_refused_not_dropped() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("front.csv");
        for (b, shown) in [
            ("nan", "`nan`"),
            ("inf", "`inf`"),
            ("-inf", "`-inf`"),
            ("NaN", "`NaN`"),
            ("", "empty"),
        ] {
            std::fs::write(&path, format!("label,a,b\nA,1,{b}\nB,2,1\n")).expect("csv");
            // Without --objectives, `b` is a column of numbers: an objective, refused
            // naming the row and the column, not left out of the objectives.
            let message = format!(
                "{:#}",
                Front::of_csv(&path, None, &[]).expect_err("a non-finite objective")
            );
            for needle in [
                "row 0",
                "objective column `b`",
                &format!("{shown} is not a finite number"),
                "--objectives",
            ] {
                assert!(message.contains(needle), "{needle} in {message}");
            }
            // Named, the same refusal.
            let named = ["a".to_owned(), "b".to_owned()];
            let message = format!(
                "{:#}",
                Front::of_csv(&path, Some(&named), &[]).expect_err("a non-finite objective")
            );
            assert!(
                message.contains("row 0") && message.contains("objective column `b`"),
                "{message}"
            );
        }
        // A text column stays a label; an empty file has nothing to choose from.
        std::fs::write(&path, "label,a,b\nA,1,2\nB,2,1\n").expect("csv");
        let front = Front::of_csv(&path, None, &[]).expect("a front");
        let names: Vec<&str> = front.objectives.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        std::fs::write(&path, "a,b\n").expect("csv");
        let message = format!(
            "{:#}",
            Front::of_csv(&path, None, &[]).expect_err("no rows")
        );
        assert!(message.contains("no rows"), "{message}");
    }
}
