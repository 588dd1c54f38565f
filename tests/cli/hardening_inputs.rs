//! Mistakes on the command line or in a configuration: each is refused with a message
//! that names the setting, its value and what is valid, before anything is written, so
//! that the run already in the output directory is left exactly as it was.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::assert_refused;
use super::experiment_optimize::{json, mfde, run_ok};

/// 2^63: one more than TOML's largest integer.
const SEED_TOO_LARGE: &str = "9223372036854775808";
/// 2^63 - 1, the largest seed.
const SEED_MAX: &str = "9223372036854775807";

/// A finished FMU run in `out` (small: population 8, 2 generations).
fn finished_run(out: &Path) {
    run_ok(&[
        "optimize",
        "--preset",
        "paper-acc-v1",
        "--generations",
        "2",
        "--population",
        "8",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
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

fn command(args: &[&str]) -> Command {
    let mut command = mfde();
    command.args(args);
    command
}

#[test]
fn a_seed_toml_cannot_hold_is_refused_by_every_command_before_anything_is_written() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    finished_run(&out);
    let before = contents(&out);
    let out_text = out.to_str().expect("utf-8");
    for args in [
        &["optimize", "--preset", "paper-5obj"][..],
        &["optimize", "--problem", "zdt1"],
        &["tui", "--preset", "paper-acc-v1"],
        &["paper", "--quick"],
    ] {
        let mut args = args.to_vec();
        args.extend(["--seed", SEED_TOO_LARGE, "--out", out_text]);
        let stderr = assert_refused(command(&args), &[SEED_TOO_LARGE, SEED_MAX, "--seed"]);
        assert_eq!(contents(&out), before, "{args:?} changed the run: {stderr}");
    }
    // The largest seed runs, and its config.toml reads back.
    let largest = dir.path().join("largest");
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
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    finished_run(&out);
    let before = contents(&out);
    let out_text = out.to_str().expect("utf-8");
    let bad = "/proc/nope/ev.jsonl";
    for args in [
        &["optimize", "--preset", "paper-acc-v1", "--generations", "2"][..],
        &["optimize", "--problem", "zdt1", "--generations", "2"],
    ] {
        let mut args = args.to_vec();
        args.extend(["--events", bad, "--quiet", "--out", out_text]);
        assert_refused(command(&args), &["event file", bad]);
        assert_eq!(contents(&out), before, "{args:?}");
    }
    assert_refused(
        command(&["optimize", "--resume", out_text, "--events", bad]),
        &["event file", bad],
    );
    assert_eq!(contents(&out), before, "--resume");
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
