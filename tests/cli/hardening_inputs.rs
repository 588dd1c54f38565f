//! Mistakes on the command line or in a configuration: each is refused with a message
//! that names the setting, its value and what is valid, before anything is written, so
//! that the run already in the output directory is left exactly as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::assert_refused;
use super::experiment_optimize::{json, mfde, run_ok, short_run};

/// 2^63: one more than TOML's largest integer.
const SEED_TOO_LARGE: &str = "9223372036854775808";
/// 2^63 - 1, the largest seed.
const SEED_MAX: &str = "9223372036854775807";

/// A finished FMU run in `out` (small: population 8, 2 generations).
fn finished_run(out: &Path) {
    short_run("paper-acc-v1", out);
    assert_eq!(json(out.join("run.json"))["outcome"], "finished");
}

/// Every file of a run directory and its bytes, but the claim's lock file (which holds
/// the pid of the last process that claimed the directory).
fn contents(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.file_name().is_some_and(|n| n != ".mfde-out.lock"))
        .map(|path| {
            let bytes = std::fs::read(&path).expect("read");
            (path, bytes)
        })
        .collect()
}

/// A finished run ([`finished_run`]) in `run` of a new temporary directory, and the
/// bytes of its files, to show that a refused command leaves it exactly as it was.
struct FinishedRun {
    dir: tempfile::TempDir,
    out: PathBuf,
    before: BTreeMap<PathBuf, Vec<u8>>,
}

impl FinishedRun {
    fn new() -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join("run");
        finished_run(&out);
        let before = contents(&out);
        FinishedRun { dir, out, before }
    }

    fn out_text(&self) -> &str {
        self.out.to_str().expect("utf-8")
    }

    /// Fails with `what` unless the run directory holds the files it was made with,
    /// byte for byte.
    fn assert_unchanged(&self, what: std::fmt::Arguments) {
        assert_eq!(contents(&self.out), self.before, "{what}");
    }
}

fn command(args: &[&str]) -> Command {
    let mut command = mfde();
    command.args(args);
    command
}

#[test]
fn a_seed_toml_cannot_hold_is_refused_by_every_command_before_anything_is_written() {
    let run = FinishedRun::new();
    let out_text = run.out_text();
    for args in [
        &["optimize", "--preset", "paper-5obj"][..],
        &["optimize", "--problem", "zdt1"],
        &["tui", "--preset", "paper-acc-v1"],
        &["paper", "--quick"],
    ] {
        let mut args = args.to_vec();
        args.extend(["--seed", SEED_TOO_LARGE, "--out", out_text]);
        let stderr = assert_refused(command(&args), &[SEED_TOO_LARGE, SEED_MAX, "--seed"]);
        run.assert_unchanged(format_args!("{args:?} changed the run: {stderr}"));
    }
    // The largest seed runs, and its config.toml reads back.
    let largest = run.dir.path().join("largest");
    let largest_text = largest.to_str().expect("utf-8");
    let budget = ["--generations", "1", "--population", "4", "--quiet"];
    let mut args = vec!["optimize", "--preset", "paper-acc-v1", "--seed", SEED_MAX];
    args.extend(budget);
    args.extend(["--out", largest_text]);
    run_ok(&args);
    let saved = std::fs::read_to_string(largest.join("config.toml")).expect("config.toml");
    assert!(saved.contains(&format!("seed = {SEED_MAX}")), "{saved}");
    run_ok(&["optimize", "--resume", largest_text, "--quiet"]);
    let mut args = vec!["optimize", "--problem", "zdt1", "--seed", SEED_MAX];
    args.extend(budget);
    args.extend(["--out", largest_text]);
    run_ok(&args);
}

#[test]
fn an_event_file_that_cannot_be_created_leaves_the_previous_run_as_it_was() {
    let run = FinishedRun::new();
    let out_text = run.out_text();
    let bad = "/proc/nope/ev.jsonl";
    for args in [
        &["optimize", "--preset", "paper-acc-v1", "--generations", "2"][..],
        &["optimize", "--problem", "zdt1", "--generations", "2"],
    ] {
        let mut args = args.to_vec();
        args.extend(["--events", bad, "--quiet", "--out", out_text]);
        assert_refused(command(&args), &["event file", bad]);
        run.assert_unchanged(format_args!("{args:?}"));
    }
    assert_refused(
        command(&["optimize", "--resume", out_text, "--events", bad]),
        &["event file", bad],
    );
    run.assert_unchanged(format_args!("--resume"));
}

#[test]
fn a_resume_with_a_stop_at_not_after_the_checkpoint_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let out_text = out.to_str().expect("utf-8");
    run_ok(&[
        "optimize",
        "--problem",
        "zdt1",
        "--population",
        "8",
        "--generations",
        "20",
        "--stop-at",
        "10",
        "--quiet",
        "--out",
        out_text,
    ]);
    assert_eq!(json(out.join("checkpoint.json"))["generation"], 10);
    let before = contents(&out);
    for stop in ["5", "10", "0"] {
        let stderr = assert_refused(
            command(&[
                "optimize",
                "--resume",
                out_text,
                "--stop-at",
                stop,
                "--quiet",
            ]),
            &[&format!("--stop-at {stop}"), "generation 10"],
        );
        assert_eq!(contents(&out), before, "--stop-at {stop}: {stderr}");
    }
    run_ok(&[
        "optimize",
        "--resume",
        out_text,
        "--stop-at",
        "15",
        "--quiet",
    ]);
    assert_eq!(json(out.join("checkpoint.json"))["generation"], 15);
    assert_eq!(json(out.join("run.json"))["outcome"], "stopped");
}

/// `[optimizer]` settings outside their range stop the run before it starts, naming
/// the key, the value and the range; before, `cr = nan` ran and recorded `"cr": null`,
/// which a resume could not read.
#[test]
fn optimizer_settings_out_of_range_are_refused_before_the_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let printed = run_ok(&["optimize", "--print-config", "paper-acc-v1"]);
    let text = String::from_utf8(printed.stdout).expect("utf-8");
    let out = dir.path().join("run");
    for (from, to, needles) in [
        ("cr = 0.9", "cr = nan", &["cr", "NaN", "0 to 1"][..]),
        ("cr = 0.9", "cr = 1.5", &["cr", "1.5", "0 to 1"]),
        ("cr = 0.9", "cr = -0.1", &["cr", "-0.1", "0 to 1"]),
        (
            "mutation = \"fuzzy\"",
            "mutation = { fixed = 0.0 }",
            &["mutation.fixed", "= 0", "at most 2"],
        ),
        (
            "mutation = \"fuzzy\"",
            "mutation = { linear = [0.9, inf] }",
            &["mutation.linear", "inf", "at most 2"],
        ),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        let config = dir.path().join("config.toml");
        std::fs::write(&config, text.replacen(from, to, 1)).expect("write");
        let mut refused = mfde();
        refused.args(["optimize", "--config"]).arg(&config);
        refused.arg("--out").arg(&out);
        assert_refused(refused, needles);
        assert!(!out.exists(), "{to}: nothing is written");
    }
}

/// `--threads` beyond the cap (1024; 0 is all cores) is refused by every command that
/// takes it, by one parser, before anything is written. Before, `--threads 1000000`
/// made a million FMU instances up front.
#[test]
fn an_absurd_thread_count_is_refused_by_every_command_before_anything_is_written() {
    let run = FinishedRun::new();
    let out_text = run.out_text();
    let designs = mfde_test_support::workspace_root().join("data/literature_points.csv");
    let designs = designs.to_str().expect("utf-8");
    for args in [
        &["optimize", "--preset", "paper-acc-v1"][..],
        &["optimize", "--problem", "zdt1"],
        &["optimize", "--resume", out_text],
        &["tui", "--preset", "paper-acc-v1"],
        &["montecarlo", "--designs", designs, "--roads", "2"],
        &["holdout", "--literature", "F", "--roads", "2"],
        &["paper", "--quick"],
        &["bench-suite", "--seeds", "1", "--problems", "zdt1"],
    ] {
        let mut args = args.to_vec();
        args.extend(["--threads", "1000000"]);
        if args[0] != "optimize" || args[1] != "--resume" {
            args.extend(["--out", out_text]);
        }
        let stderr = assert_refused(
            command(&args),
            &["--threads", "1000000", "1024", "0 (all cores)"],
        );
        run.assert_unchanged(format_args!("{args:?} changed the run: {stderr}"));
    }
}

/// An `--eval-timeout` outside 0.001 to 1e6 s is refused with the true reason and the
/// range. Before, `1e300` (a Duration overflow) was called "not a positive number".
#[test]
fn an_eval_timeout_out_of_range_is_refused_with_the_reason_and_the_range() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let out_text = out.to_str().expect("utf-8");
    for (value, why) in [
        ("1e300", "too long"),
        ("inf", "too long"),
        ("nan", "NaN"),
        ("0", "more than 0"),
        ("-1", "more than 0"),
        ("1e-12", "too short"),
    ] {
        let timeout = format!("--eval-timeout={value}");
        let stderr = assert_refused(
            command(&[
                "optimize",
                "--problem",
                "zdt1",
                "--isolate",
                &timeout,
                "--out",
                out_text,
            ]),
            &[
                value,
                why,
                "from 0.001 to 1000000 seconds",
                "--eval-timeout",
            ],
        );
        assert!(!stderr.contains("positive number"), "{stderr}");
        assert!(!out.exists(), "{value}: nothing is written");
    }
}

/// `mfde response --road random:SEED` takes the road seeds of the Monte Carlo and the
/// hold-out, 0 to 2^31 - 1. Before, `random:-1` ran.
#[test]
fn a_response_road_seed_outside_the_road_seeds_is_refused_naming_the_range() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("response");
    let out_text = out.to_str().expect("utf-8");
    for road in ["random:-1", "random:2147483648"] {
        assert_refused(
            command(&[
                "response", "--point", "F", "--road", road, "--out", out_text,
            ]),
            &[road, "0 to 2147483647", "road_seed"],
        );
        assert!(!out.exists(), "{road}: nothing is written");
    }
}

/// `mfde tui` without a terminal fails before it touches the run directory: a new
/// run would remove the earlier run's files first. Before, they were gone when the
/// terminal could not be taken.
#[test]
fn tui_without_a_terminal_fails_and_leaves_the_run_directory_as_it_was() {
    let run = FinishedRun::new();
    let out_text = run.out_text();
    for args in [
        &["tui", "--preset", "paper-acc-v1", "--out", out_text][..],
        &["tui", "--resume", out_text],
    ] {
        // `output()`: standard input is /dev/null, standard output a pipe.
        let stderr = assert_refused(
            command(args),
            &[
                "needs a terminal",
                "standard input and standard output",
                "mfde optimize",
            ],
        );
        run.assert_unchanged(format_args!("{args:?} changed the run: {stderr}"));
    }
}

/// The oscillator FMU with another GUID (its model description's and the one its
/// binary accepts): another FMU with the same variables, as a rebuilt FMU whose model
/// description changed is.
fn oscillator_with_guid(dir: &Path, name: &str, guid: &str) -> PathBuf {
    use mfde_test_support::testfmu::{GUID, Recipe, XML, build_fmu};
    let define = format!("-DGUID=\"{guid}\"");
    build_fmu(
        dir,
        name,
        Recipe {
            xml: Some(XML.replace(GUID, guid)),
            cflags: &[&define],
            ..Recipe::default()
        },
    )
}

/// A resume opens the FMU and compares its GUID with the one the checkpoint records
/// (for an older checkpoint without one, `run.json`'s; with neither, the check is
/// skipped with a note). Before, a resume with another FMU went on with it.
#[test]
fn a_resume_with_an_fmu_of_another_guid_is_refused_naming_both() {
    use mfde_test_support::testfmu::{Experiment, GUID, oscillator};
    let dir = tempfile::tempdir().expect("temp dir");
    let original = oscillator(dir.path());
    let other_guid = "{8c4e810f-3df3-4a00-8276-176fa3c9f0ff}";
    let other = oscillator_with_guid(dir.path(), "Other", other_guid);
    let config = Experiment {
        fmu: &original,
        stop_time: 1.0,
        step: 0.01,
        design: &[("k", 0.5, 2.0)],
        objectives: &[("x", "peak"), ("v", "max")],
        population: 8,
        generations: 4,
    }
    .write(&dir.path().join("config.toml"));
    let out = dir.path().join("run");
    let out_text = out.to_str().expect("utf-8");
    let config_text = config.to_str().expect("utf-8");
    let other_text = other.to_str().expect("utf-8");
    run_ok(&[
        "optimize",
        "--config",
        config_text,
        "--stop-at",
        "2",
        "--quiet",
        "--out",
        out_text,
    ]);
    let checkpoint = out.join("checkpoint.json");
    assert_eq!(json(&checkpoint)["fmu_guid"], GUID);
    let before = contents(&out);
    let resume_other = [
        "optimize", "--resume", out_text, "--fmu", other_text, "--quiet",
    ];
    let stderr = assert_refused(
        command(&resume_other),
        &[
            GUID,
            other_guid,
            "checkpoint.json",
            "original FMU",
            "new run",
        ],
    );
    assert_eq!(contents(&out), before, "{stderr}");

    // A checkpoint of an older mfde, without the GUID: run.json's is compared.
    let mut old = json(&checkpoint);
    old.as_object_mut().expect("an object").remove("fmu_guid");
    std::fs::write(&checkpoint, old.to_string()).expect("write");
    assert_refused(command(&resume_other), &[GUID, other_guid, "run.json"]);
    // Without run.json either, the resume goes on, saying the check was skipped.
    std::fs::remove_file(out.join("run.json")).expect("remove run.json");
    let resumed = run_ok(&["optimize", "--resume", out_text, "--quiet"]);
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("records no FMU GUID") && stderr.contains("skipped"),
        "{stderr}"
    );
    assert_eq!(json(out.join("run.json"))["outcome"], "finished");
    assert_eq!(json(&checkpoint)["fmu_guid"], GUID);
}
