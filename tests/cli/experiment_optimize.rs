//! `mfde optimize` on the real vehicle FMU, end to end through the binary: the run
//! directory's files, thread-count determinism, resume equality, failing evaluations,
//! Ctrl-C and configuration errors.

use mfde_test_support as common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

pub(super) fn mfde() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_mfde"));
    command.env("MFDE_FMU", common::vehicle_fmu());
    command
}

pub(super) fn run_ok(args: &[&str]) -> Output {
    let output = mfde().args(args).output().expect("mfde runs");
    assert!(
        output.status.success(),
        "mfde {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// A short run of `preset` into `out` (population 8, 2 generations), which must succeed.
pub(super) fn short_run(preset: &str, out: &Path) -> Output {
    let out = out.to_str().expect("utf-8 path");
    run_ok(&[
        "optimize",
        "--preset",
        preset,
        "--generations",
        "2",
        "--population",
        "8",
        "--quiet",
        "--out",
        out,
    ])
}

/// Reads a run's standard error up to its first progress line (10 %): the run is under
/// way, its handlers installed, and the next generation's evaluations start now.
pub(super) fn wait_for_progress(stderr: &mut impl BufRead) {
    let mut line = String::new();
    while !line.starts_with("generation") {
        line.clear();
        assert!(
            stderr.read_line(&mut line).expect("read") > 0,
            "mfde ended early"
        );
    }
}

fn small_run(preset: &str, out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().expect("utf-8 path");
    let mut args = vec!["optimize", "--preset", preset, "--generations", "5"];
    args.extend(["--population", "16", "--quiet", "--out", out]);
    args.extend(extra);
    run_ok(&args)
}

/// `mfde optimize --config config --quiet --out out` and `extra`, which must succeed.
fn config_run(config: &Path, out: &Path, extra: &[&str]) -> Output {
    let (config, out) = (
        config.to_str().expect("utf-8"),
        out.to_str().expect("utf-8"),
    );
    let mut args = vec!["optimize", "--config", config, "--quiet", "--out", out];
    args.extend(extra);
    run_ok(&args)
}

pub(super) fn read(path: impl AsRef<Path>) -> String {
    let path = path.as_ref();
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub(super) fn json(path: impl AsRef<Path>) -> Value {
    serde_json::from_str(&read(path)).expect("valid JSON")
}

pub(super) fn csv_table(path: impl AsRef<Path>) -> (Vec<String>, Vec<Vec<String>>) {
    common::read_csv_table(path.as_ref())
}

const DESIGN: [&str; 7] = ["k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"];

#[test]
fn a_small_preset_run_writes_every_file_with_its_columns() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let started = std::time::Instant::now();
    small_run("paper-acc-v1", &out, &[]);
    let process_seconds = started.elapsed().as_secs_f64();

    let (header, rows) = csv_table(out.join("front.csv"));
    let mut expected: Vec<&str> = DESIGN.to_vec();
    expected.extend(["peak_acc_seat", "peak_v_1", "rank", "crowding"]);
    assert_eq!(header, expected);
    assert_eq!(rows.len(), 16);
    assert_eq!(rows[0][9], "0", "first front first");

    let (header, rows) = csv_table(out.join("population.csv"));
    assert_eq!(&header[..3], ["generation", "individual", "k_ss"]);
    assert_eq!(header.len(), 2 + 7 + 2 + 2);
    assert_eq!(rows.len(), 16 * 6);
    assert_eq!(rows[0][0], "0");
    assert_eq!(rows[16 * 6 - 1][..2], ["5".to_owned(), "15".to_owned()]);

    let (header, rows) = csv_table(out.join("history.csv"));
    for column in [
        "generation",
        "evaluations",
        "failed_evaluations",
        "F",
        "diversity",
    ] {
        assert!(header.iter().any(|h| h == column), "{column} in {header:?}");
    }
    assert!(header.iter().any(|h| h == "mu_gen_low"), "{header:?}");
    assert!(
        header.iter().any(|h| h == "rule_gen_high_div_low"),
        "{header:?}"
    );
    assert_eq!(header.last().map(String::as_str), Some("elapsed_s"));
    assert_eq!(rows.len(), 6);
    let f_column = header.iter().position(|h| h == "F").expect("F");
    let f: f64 = rows[5][f_column].parse().expect("F of generation 5");
    assert!(f > 0.0 && f < 1.0, "fuzzy F {f}");

    let run = json(out.join("run.json"));
    assert_eq!(run["outcome"], "finished");
    assert_eq!(run["evaluations"], 16 * 6);
    assert_eq!(run["seed"], 1);
    assert_eq!(run["source"], "preset paper-acc-v1");
    assert_eq!(run["fmu"]["model_name"], "Vehicle5Dof");
    assert!(
        run["fmu"]["guid"]
            .as_str()
            .is_some_and(|g| g.starts_with('{'))
    );
    assert!(run["mfde_version"].is_string());
    // Measured inside the process: positive, and within its lifetime as seen from here.
    let wall = run["wall_seconds"]
        .as_f64()
        .expect("wall_seconds is a number");
    assert!(
        wall > 0.0 && wall < process_seconds,
        "wall_seconds {wall} outside (0, {process_seconds}) s"
    );

    assert_tradeoff_is_a_front_member(&out, &["peak_acc_seat", "peak_v_1"]);

    assert_eq!(json(out.join("checkpoint.json"))["generation"], 5);
    for figure in ["front.svg", "history.svg"] {
        assert!(read(out.join(figure)).starts_with("<svg"), "{figure}");
    }
    let config = read(out.join("config.toml"));
    assert!(config.contains("population = 16"), "{config}");
}

/// `tradeoff.json` of the run in `out` names a member of its final first front: its
/// design and objective values (exact, as both files write shortest round-trip floats)
/// are those of a rank-0 row of `front.csv`, the `index`-th one in file order, and
/// `front_size` counts the rank-0 rows.
fn assert_tradeoff_is_a_front_member(out: &Path, objectives: &[&str]) {
    let tradeoff = json(out.join("tradeoff.json"));
    let (header, rows) = csv_table(out.join("front.csv"));
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("front.csv has no column {name}: {header:?}"))
    };
    let rank = column("rank");
    let front: Vec<&Vec<String>> = rows.iter().filter(|r| r[rank] == "0").collect();
    assert!(!front.is_empty(), "front.csv has no rank-0 row");
    assert_eq!(
        tradeoff["front_size"].as_u64(),
        Some(front.len() as u64),
        "front_size is the number of rank-0 rows"
    );
    let names: Vec<&str> = DESIGN.iter().chain(objectives).copied().collect();
    let chosen: Vec<f64> = names
        .iter()
        .map(|name| {
            let section = if DESIGN.contains(name) {
                "design"
            } else {
                "objectives"
            };
            tradeoff[section][name]
                .as_f64()
                .unwrap_or_else(|| panic!("tradeoff.json has no {section}.{name}: {tradeoff}"))
        })
        .collect();
    let values = |row: &Vec<String>| -> Vec<f64> {
        names
            .iter()
            .map(|name| row[column(name)].parse().expect("a number in front.csv"))
            .collect()
    };
    let matches: Vec<usize> = front
        .iter()
        .enumerate()
        .filter(|(_, row)| values(row) == chosen)
        .map(|(k, _)| k)
        .collect();
    let index = tradeoff["index"].as_u64().expect("index") as usize;
    assert_eq!(
        matches,
        [index],
        "the trade-off point {chosen:?} is the rank-0 row {index} of front.csv, and only it"
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    small_run("paper-5obj", &one, &["--threads", "1"]);
    small_run("paper-5obj", &two, &["--threads", "2"]);
    assert_eq!(json(one.join("run.json"))["threads"], 1);
    assert_eq!(json(two.join("run.json"))["threads"], 2);
    for file in ["front.csv", "population.csv", "tradeoff.json"] {
        assert_eq!(read(one.join(file)), read(two.join(file)), "{file}");
    }
    let objectives = [
        "peak_acc_seat",
        "peak_v_1",
        "peak_v_2",
        "peak_d_1",
        "peak_d_2",
    ];
    assert_tradeoff_is_a_front_member(&one, &objectives);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create");
    for entry in std::fs::read_dir(from).expect("read dir") {
        let entry = entry.expect("entry");
        std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copy");
    }
}

fn without_elapsed(history: &str) -> Vec<String> {
    history
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_owned())
        .collect()
}

#[test]
fn a_resumed_run_ends_with_the_uninterrupted_front() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = |name: &str| -> PathBuf { dir.path().join(name) };
    let budget = [
        "--generations",
        "6",
        "--population",
        "16",
        "--checkpoint-every",
        "2",
    ];
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec!["optimize", "--preset", "paper-acc-d1", "--quiet"];
        args.extend(budget);
        args.extend(["--out", out.to_str().expect("utf-8")]);
        args.extend(extra);
        run_ok(&args)
    };
    run(&path("full"), &[]);
    run(&path("stopped"), &["--stop-at", "4"]);
    assert_eq!(
        json(path("stopped").join("checkpoint.json"))["generation"],
        4
    );
    assert_eq!(json(path("stopped").join("run.json"))["outcome"], "stopped");
    copy_dir(&path("stopped"), &path("resumed"));
    let resumed = path("resumed");
    run_ok(&[
        "optimize",
        "--resume",
        resumed.to_str().expect("utf-8"),
        "--quiet",
    ]);

    for file in ["front.csv", "population.csv", "tradeoff.json"] {
        assert_eq!(
            read(path("full").join(file)),
            read(resumed.join(file)),
            "{file}"
        );
    }
    assert_eq!(
        without_elapsed(&read(path("full").join("history.csv"))),
        without_elapsed(&read(resumed.join("history.csv")))
    );
    let record = json(resumed.join("run.json"));
    assert_eq!(record["resumed_from_generation"], 4);
    assert_eq!(record["outcome"], "finished");
    assert_eq!(record["evaluations"], 16 * 7);
    // The stopped run's own front is a different (earlier) population.
    assert_ne!(
        read(path("full").join("front.csv")),
        read(path("stopped").join("front.csv"))
    );
}

#[test]
fn a_resume_refuses_budget_changes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    small_run("paper-acc-v2", &out, &[]);
    let output = mfde()
        .args([
            "optimize",
            "--resume",
            out.to_str().expect("utf-8"),
            "--generations",
            "9",
        ])
        .output()
        .expect("runs");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--generations cannot change a resumed run"),
        "{stderr}"
    );
}

const FAULTY: &str = r#"
[simulation]
stop_time = 5.0

[[design]]
name = "k_ss"

[[design]]
name = "fault_time"   # steps ending after fault_time fail: [0, 5) fails
lower = -1.0
upper = 10.0

[[objective]]
output = "peak_acc_seat"
aggregate = "fmu"

[[objective]]
output = "acc_seat"
aggregate = "rms"

[optimizer]
population = 16
generations = 4

[output]
checkpoint_every = 2
"#;

#[test]
fn failing_evaluations_are_counted_and_the_run_finishes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("faulty.toml");
    std::fs::write(&config, FAULTY).expect("write config");
    let out = dir.path().join("run");
    let fmu = common::vehicle_fmu();
    run_ok(&[
        "optimize",
        "--config",
        config.to_str().expect("utf-8"),
        "--fmu",
        fmu.to_str().expect("utf-8"),
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let run = json(out.join("run.json"));
    assert_eq!(run["outcome"], "finished");
    assert_eq!(run["evaluations"], 16 * 5);
    let failed = run["failed_evaluations"].as_u64().expect("count");
    assert!(failed > 0 && failed < 80, "{failed} of 80 failed");
    assert_eq!(run["failures"]["count"].as_u64(), Some(failed));
    let first = run["failures"]["first_messages"][0]
        .as_str()
        .expect("a message");
    assert!(first.contains("fmi2DoStep"), "{first}");

    let (header, rows) = csv_table(out.join("population.csv"));
    let fault = header
        .iter()
        .position(|h| h == "fault_time")
        .expect("column");
    let objective = header
        .iter()
        .position(|h| h == "peak_acc_seat")
        .expect("column");
    assert_eq!(header[objective + 1], "rms_acc_seat");
    for row in &rows {
        let t: f64 = row[fault].parse().expect("number");
        let should_fail = (0.0..5.0).contains(&t);
        assert_eq!(
            row[objective].is_empty(),
            should_fail,
            "fault_time {t}: {row:?}"
        );
    }
}

/// An experiment on the oscillator built with `-DNAN_AT_FAIL_TIME`: the step passing
/// `fail_at_time` succeeds with a NaN state, so the designs whose `fail_at_time` is
/// before the stop time break down part way without an error status.
fn breaking_oscillator_config(dir: &Path) -> PathBuf {
    let recipe = common::testfmu::Recipe {
        cflags: &["-DNAN_AT_FAIL_TIME"],
        ..Default::default()
    };
    let fmu = common::testfmu::build_fmu(dir, "Breaking", recipe);
    common::testfmu::Experiment {
        fmu: &fmu,
        stop_time: 1.0,
        step: 0.01,
        design: &[("k", 0.5, 2.0), ("fail_at_time", 0.5, 1.5)],
        objectives: &[("x", "peak"), ("v", "max")],
        population: 16,
        generations: 1,
    }
    .write(&dir.join("breaking.toml"))
}

#[test]
fn a_design_whose_outputs_turn_nan_part_way_fails_with_the_time() {
    // `f64::max` passes over NaN: the peak of a run that broke down at 0.7 s would be
    // that of its first 0.7 s, a good-looking design.
    let dir = tempfile::tempdir().expect("temp dir");
    let config = breaking_oscillator_config(dir.path());
    let out = dir.path().join("run");
    config_run(&config, &out, &["--threads", "1"]);
    let (header, rows) = csv_table(out.join("population.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (fail_at, peak, max) = (column("fail_at_time"), column("peak_x"), column("max_v"));
    let mut broken = 0;
    for row in &rows {
        let t: f64 = row[fail_at].parse().expect("number");
        let breaks = t < 1.0;
        broken += usize::from(breaks);
        assert_eq!(row[peak].is_empty(), breaks, "fail_at_time {t}: {row:?}");
        assert_eq!(row[max].is_empty(), breaks, "fail_at_time {t}: {row:?}");
    }
    assert!(
        broken > 0 && broken < rows.len(),
        "{broken} of {}",
        rows.len()
    );
    let run = json(out.join("run.json"));
    // population.csv holds the final population; the count is over every evaluation.
    let failed = run["failed_evaluations"].as_u64().expect("count");
    assert!(
        failed >= broken as u64 && failed < 32,
        "{failed} of 32 failed"
    );
    let first = run["failures"]["first_messages"][0]
        .as_str()
        .expect("a message");
    assert!(first.contains("output `x` was NaN at t = "), "{first}");
    assert!(first.contains("mfde simulate"), "{first}");
}

/// An experiment over `stop_time` with step 0.3 on the oscillator built as a fixed-step
/// FMU (`-DFIXED_STEP`: it refuses any step size but its first, bit for bit, and any
/// communication point but the end of the last step).
fn fixed_step_config(dir: &Path, stop_time: f64) -> PathBuf {
    let xml = common::testfmu::XML.replace(
        r#"canHandleVariableCommunicationStepSize="true""#,
        r#"canHandleVariableCommunicationStepSize="false""#,
    );
    assert_ne!(xml, common::testfmu::XML, "the capability was switched off");
    let recipe = common::testfmu::Recipe {
        xml: Some(xml),
        cflags: &["-DFIXED_STEP"],
        ..Default::default()
    };
    let fmu = common::testfmu::build_fmu(dir, "FixedStep", recipe);
    common::testfmu::Experiment {
        fmu: &fmu,
        stop_time,
        step: 0.3,
        design: &[("k", 0.5, 2.0)],
        objectives: &[("x", "peak"), ("v", "final")],
        population: 8,
        generations: 1,
    }
    .write(&dir.join(format!("fixed-{stop_time}.toml")))
}

#[test]
fn a_fixed_step_fmu_gets_one_step_size_and_a_stop_time_off_its_steps_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    // 0.9 is three steps of 0.3, but 0.9 - 0.6 is 0.30000000000000004 in floating
    // point: a master stepping from one grid point to the next changes the step size.
    let config = fixed_step_config(dir.path(), 0.9);
    let out = dir.path().join("run");
    config_run(&config, &out, &[]);
    let run = json(out.join("run.json"));
    assert_eq!(run["failed_evaluations"], 0, "{run}");

    // From a later start time: the FMU is set up at it, and each step starts where the
    // last ended (the fixture refuses any other time or step size).
    let later = dir.path().join("fixed-later.toml");
    let text = std::fs::read_to_string(fixed_step_config(dir.path(), 1.35)).expect("config");
    let text = text.replacen("[simulation]\n", "[simulation]\nstart_time = 0.45\n", 1);
    std::fs::write(&later, text).expect("write the config");
    let out = dir.path().join("run-later");
    config_run(&later, &out, &[]);
    let run = json(out.join("run.json"));
    assert_eq!(run["failed_evaluations"], 0, "{run}");

    let config = fixed_step_config(dir.path(), 1.0);
    let refused = mfde()
        .args(["optimize", "--config", config.to_str().expect("utf-8")])
        .args([
            "--quiet",
            "--out",
            dir.path().join("off").to_str().expect("utf-8"),
        ])
        .output()
        .expect("mfde runs");
    common::testfmu::assert_clean_failure(
        &refused,
        &[
            "cannot handle a variable communication step size",
            "stop_time 1 is not a whole number of steps of 0.3 s",
            "such as 0.9 or 1.2",
        ],
    );
    assert!(!dir.path().join("off").join("history.csv").exists());
}

#[test]
fn a_model_that_ends_the_simulation_itself_ends_its_evaluation_there() {
    // `-DTERMINATE_AT_FAIL_TIME`: the step passing `fail_at_time` ends there with
    // fmi2Discard and fmi2Terminated, a stop condition of the model's own, which
    // `mfde simulate` (and fmpy) take as the end of the run, not as a failure.
    let dir = tempfile::tempdir().expect("temp dir");
    let recipe = common::testfmu::Recipe {
        cflags: &["-DTERMINATE_AT_FAIL_TIME"],
        ..Default::default()
    };
    let fmu = common::testfmu::build_fmu(dir.path(), "Terminating", recipe);
    let config = common::testfmu::Experiment {
        fmu: &fmu,
        stop_time: 1.0,
        step: 0.01,
        design: &[("k", 0.5, 2.0), ("fail_at_time", 0.5, 1.5)],
        objectives: &[("x", "final"), ("v", "peak")],
        population: 16,
        generations: 1,
    }
    .write(&dir.path().join("terminating.toml"));
    let out = dir.path().join("run");
    config_run(&config, &out, &[]);
    let run = json(out.join("run.json"));
    assert_eq!(run["failed_evaluations"], 0, "{run}");
    let (header, rows) = csv_table(out.join("population.csv"));
    let column = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (fail_at, last) = (column("fail_at_time"), column("final_x"));
    let ended_early = rows
        .iter()
        .filter(|row| row[fail_at].parse::<f64>().expect("number") < 1.0)
        .inspect(|row| assert!(row[last].parse::<f64>().is_ok(), "{row:?}"))
        .count();
    assert!(ended_early > 0, "some designs end before the stop time");
}

#[test]
fn a_run_whose_initial_population_fails_entirely_stops_with_an_error() {
    // `comfort-holding` optimises awk_seat; with the W_k filter switched off the FMU
    // reports it as NaN, so every design fails, and the run stops after its initial
    // population instead of spending its budget on designs that fail alike.
    let dir = tempfile::tempdir().expect("temp dir");
    let preset = run_ok(&["optimize", "--print-config", "comfort-holding"]);
    let text = String::from_utf8(preset.stdout).expect("utf-8");
    assert!(text.contains("[parameters]\n"), "{text}");
    let config = dir.path().join("switched_off.toml");
    let switched_off = text.replacen("[parameters]\n", "[parameters]\niso_weighting = false\n", 1);
    std::fs::write(&config, switched_off).expect("write config");
    let out = dir.path().join("run");
    let config = config.to_str().expect("utf-8");
    let out_arg = out.to_str().expect("utf-8");
    let output = mfde()
        .args(["optimize", "--config", config, "--population", "8"])
        .args(["--generations", "3", "--quiet", "--out", out_arg])
        .output()
        .expect("mfde runs");
    common::testfmu::assert_clean_failure(
        &output,
        &[
            "every one of the 8 evaluations of the initial population failed",
            "`awk_seat` is NaN",
            "mfde simulate",
        ],
    );
    let run = json(out.join("run.json"));
    assert_eq!(run["evaluations"], 8, "the initial population only: {run}");
    assert_eq!(run["failed_evaluations"], 8, "{run}");
    let first = run["failures"]["first_messages"][0]
        .as_str()
        .expect("a message");
    assert!(first.contains("`awk_seat` is NaN"), "{first}");
}

#[test]
fn ctrl_c_writes_results_and_a_checkpoint_and_exits_130() {
    stop_signal_writes_results_and_a_checkpoint_and_exits_130("-INT");
}

/// A batch scheduler's time limit (SIGTERM) stops a run as Ctrl-C does.
#[test]
fn sigterm_writes_results_and_a_checkpoint_and_exits_130() {
    stop_signal_writes_results_and_a_checkpoint_and_exits_130("-TERM");
}

fn stop_signal_writes_results_and_a_checkpoint_and_exits_130(signal: &str) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let mut child = mfde()
        .args(["optimize", "--preset", "paper-acc-v1", "--population", "16"])
        .args(["--generations", "3000", "--checkpoint-every", "0", "--out"])
        .arg(&out)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("spawn");
    let mut stderr = BufReader::new(child.stderr.take().expect("piped"));
    wait_for_progress(&mut stderr);
    let killed = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).expect("read");
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "{rest}");
    assert!(rest.contains("--resume"), "{rest}");

    let run = json(out.join("run.json"));
    assert_eq!(run["outcome"], "interrupted");
    let done = run["generations_completed"].as_u64().expect("generations");
    assert!((300..3000).contains(&done), "{done}");
    assert_eq!(
        json(out.join("checkpoint.json"))["generation"].as_u64(),
        Some(done)
    );
    let (_, front) = csv_table(out.join("front.csv"));
    assert_eq!(front.len(), 16);
    let (_, history) = csv_table(out.join("history.csv"));
    assert_eq!(history.len() as u64, done + 1);
}

#[test]
fn a_config_error_exits_non_zero_and_shows_the_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = dir.path().join("typo.toml");
    let text = FAULTY.replace("generations = 4", "generatons = 4");
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("generatons"))
        .expect("edited");
    std::fs::write(&config, text).expect("write");
    let output = mfde()
        .args(["optimize", "--config"])
        .arg(&config)
        .args(["--out"])
        .arg(dir.path().join("run"))
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains(&format!("line {line}")), "{stderr}");
    assert!(stderr.contains("generatons"), "{stderr}");
    assert!(
        !dir.path().join("run").exists(),
        "nothing written for a bad config"
    );
}

#[test]
fn print_config_prints_the_preset_and_a_missing_fmu_says_how_to_build_it() {
    let output = run_ok(&["optimize", "--print-config", "paper-5obj"]);
    let text = String::from_utf8(output.stdout).expect("utf-8");
    assert_eq!(
        text,
        mfde::experiment::presets::preset("paper-5obj").expect("preset")
    );

    // A copy of the binary in an empty directory finds no FMU next to itself either.
    let dir = tempfile::tempdir().expect("temp dir");
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).expect("bin dir");
    std::fs::copy(env!("CARGO_BIN_EXE_mfde"), bin.join("mfde")).expect("copy binary");
    let output = Command::new(bin.join("mfde"))
        .args(["optimize", "--preset", "paper-5obj", "--out", "run"])
        .env_remove("MFDE_FMU")
        .current_dir(dir.path())
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("build it with `cargo xtask fmu`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("bin/../fmu/Vehicle5Dof.fmu") && stderr.contains("target/fmu"),
        "lists the paths tried: {stderr}"
    );

    // A misspelt MFDE_FMU is an error of its own, not a silent fall-back to another FMU.
    let output = Command::new(bin.join("mfde"))
        .args(["optimize", "--preset", "paper-5obj", "--out", "run"])
        .env("MFDE_FMU", dir.path().join("missing.fmu"))
        .current_dir(dir.path())
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("MFDE_FMU is set to") && stderr.contains("missing.fmu"),
        "{stderr}"
    );
    assert!(stderr.contains("unset it"), "{stderr}");
}

#[test]
fn events_stream_every_evaluation_and_generation_and_resume_appends() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("run");
    let events = dir.path().join("events.jsonl");
    let events_arg = events.to_str().expect("utf-8 path");
    small_run(
        "paper-acc-v1",
        &out,
        &["--events", events_arg, "--stop-at", "3"],
    );
    let lines = |path: &Path| -> Vec<Value> {
        read(path)
            .lines()
            .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
            .collect()
    };
    let first = lines(&events);
    // Generations 0..=3 of 16 evaluations each, then one generation line each.
    assert_eq!(first.len(), 4 * (16 + 1));
    assert_eq!(first.last().expect("lines")["event"], "generation");
    assert_eq!(first.last().expect("lines")["generation"], 3);
    run_ok(&[
        "optimize",
        "--resume",
        out.to_str().expect("utf-8"),
        "--quiet",
        "--events",
        events_arg,
    ]);
    let all = lines(&events);
    assert_eq!(all.len(), 6 * (16 + 1), "generations 4 and 5 were appended");
    let generations: Vec<u64> = all
        .iter()
        .filter(|l| l["event"] == "generation")
        .map(|l| l["generation"].as_u64().expect("a number"))
        .collect();
    assert_eq!(generations, [0, 1, 2, 3, 4, 5]);
    // The last generation's evaluations are the children whose survivors are in the
    // final population: every population member was evaluated and streamed.
    let (header, rows) = csv_table(out.join("front.csv"));
    let x0 = header
        .iter()
        .position(|h| h == "k_ss")
        .expect("k_ss column");
    let streamed: Vec<f64> = all
        .iter()
        .filter(|l| l["event"] == "evaluation")
        .map(|l| l["x"][0].as_f64().expect("a number"))
        .collect();
    for row in rows {
        let value: f64 = row[x0].parse().expect("a number");
        assert!(
            streamed.iter().any(|v| v.to_bits() == value.to_bits()),
            "{value} of front.csv was never streamed"
        );
    }
}

#[test]
fn a_missing_fmu_is_named_once() {
    let output = mfde()
        .args([
            "optimize",
            "--preset",
            "paper-5obj",
            "--fmu",
            "/nonexistent/x.fmu",
        ])
        .args(["--out", "/nonexistent/out"])
        .output()
        .expect("mfde runs");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.matches("/nonexistent/x.fmu").count(), 1, "{stderr}");
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
    assert!(stderr.contains("check the path"), "{stderr}");
}

/// A new run in the directory of an earlier one replaces it: no file of the earlier run
/// stays (here the FMU run's `config.toml` and `evaluations.csv`, which a benchmark run
/// does not write), and a new run killed before its first checkpoint leaves no
/// checkpoint, rather than the earlier run's, for `--resume` to take.
#[test]
fn a_new_run_replaces_every_file_of_the_run_that_was_in_its_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    small_run("paper-acc-v1", &out, &["--per-scenario"]);
    for name in ["config.toml", "evaluations.csv", "checkpoint.json"] {
        assert!(out.join(name).is_file(), "the FMU run wrote {name}");
    }
    let out_text = out.to_str().unwrap();
    let mut benchmark = vec!["optimize", "--problem", "zdt1", "--generations", "2"];
    benchmark.extend(["--population", "8", "--quiet", "--out", out_text]);
    run_ok(&benchmark);
    assert!(!out.join("config.toml").exists() && !out.join("evaluations.csv").exists());
    assert_eq!(json(out.join("run.json"))["problem"], "zdt1");

    // A population large enough that evaluating it takes a while: the first checkpoint
    // comes after it.
    let mut long = mfde()
        .args([
            "optimize",
            "--preset",
            "paper-acc-v1",
            "--population",
            "20000",
        ])
        .args(["--threads", "1", "--quiet", "--out", out_text])
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("mfde starts");
    let history = out.join("history.csv");
    for _ in 0..60_000 {
        // Only the new run's header: the benchmark run's table had 3 rows.
        if std::fs::read_to_string(&history).is_ok_and(|text| text.lines().count() == 1) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert!(long.try_wait().unwrap().is_none(), "still evaluating");
    long.kill().expect("SIGKILL");
    long.wait().unwrap();
    assert!(
        !out.join("checkpoint.json").exists(),
        "the earlier run's checkpoint is gone"
    );
    let resumed = mfde()
        .args(["optimize", "--resume", out_text])
        .output()
        .unwrap();
    common::testfmu::assert_clean_failure(&resumed, &["needs the checkpoint.json"]);
}
