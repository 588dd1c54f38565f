//! Isolation (`--isolate`): evaluations in `mfde worker` child processes. With the
//! CrashOscillator fixture, the evaluations whose `fail_at_time` lies inside the run
//! abort their child or hang it; exactly those fail, with the reason, the child is
//! replaced, and every other evaluation equals the in-process pool's result bit for bit.

use mfde_test_support as common;
use mfde_test_support::crashfmu;

use crashfmu::{Crash, crash_fmu, oscillator};
use mfde::experiment::isolate::{IsolatedPool, WorkerCommand};
use mfde::experiment::pool::{Aggregate, Evaluator, FmuPool, Plan, Probe, Settable};
use mfde::fmi::Fmu;
use std::path::Path;

use super::experiment_optimize::{mfde, run_ok, wait_for_progress};
use std::time::Duration;

fn plan(fmu: &Path) -> Plan {
    let fmu = Fmu::open(fmu).expect("open");
    let model = fmu.model_description();
    Plan {
        fixed: vec![(Settable::parameter(model, "d").unwrap(), 0.3)],
        inputs: vec![
            Settable::parameter(model, "k").unwrap(),
            Settable::parameter(model, "fail_at_time").unwrap(),
        ],
        probes: vec![
            Probe::output(model, "x", Aggregate::Peak).unwrap(),
            Probe::output(model, "v", Aggregate::Final).unwrap(),
        ],
        start_time: 0.0,
        stop_time: 2.0,
        step: 0.1,
    }
}

fn worker() -> WorkerCommand {
    WorkerCommand {
        program: env!("CARGO_BIN_EXE_mfde").into(),
        arguments: vec!["worker".into()],
    }
}

/// Eight designs; jobs 2 and 5 misbehave at t = 1 s.
fn jobs() -> Vec<Vec<f64>> {
    (0..8)
        .map(|i| {
            let fault = if i == 2 || i == 5 { 1.0 } else { -1.0 };
            vec![0.5 + f64::from(i), fault]
        })
        .collect()
}

/// The healthy jobs' results, in process, on the plain oscillator.
fn in_process(dir: &Path) -> Vec<Vec<f64>> {
    let path = oscillator(dir);
    let fmu = Fmu::open(&path).expect("open");
    let healthy: Vec<Vec<f64>> = jobs().into_iter().filter(|j| j[1] < 0.0).collect();
    FmuPool::new(&fmu, plan(&path), 1)
        .expect("pool")
        .evaluate(&healthy)
        .into_iter()
        .map(|r| r.expect("healthy jobs succeed"))
        .collect()
}

fn check(
    results: &[Result<Vec<f64>, mfde::optim::problem::EvalError>],
    expected: &[Vec<f64>],
    reason: &str,
) {
    let mut healthy = Vec::new();
    for (index, result) in results.iter().enumerate() {
        match (index, result) {
            (2 | 5, Err(error)) => assert!(
                error.message.contains(reason),
                "job {index}: {}",
                error.message
            ),
            (2 | 5, Ok(values)) => panic!("job {index} should have failed, got {values:?}"),
            (_, Ok(values)) => healthy.push(values.clone()),
            (_, Err(error)) => panic!("job {index} failed: {}", error.message),
        }
    }
    assert_eq!(healthy, expected);
}

#[test]
fn an_aborting_fmu_costs_only_its_evaluations() {
    let dir = tempfile::tempdir().unwrap();
    let expected = in_process(dir.path());
    let path = crash_fmu(dir.path(), Crash::Abort);
    let fmu = Fmu::open(&path).expect("open");
    let pool = IsolatedPool::new(&fmu, &plan(&path), 2, Duration::from_secs(60), worker())
        .expect("workers start");
    assert_eq!(pool.threads(), 2);
    for round in 1..=2 {
        let results = pool.evaluate(&jobs());
        check(&results, &expected, "worker process died");
        assert!(
            results[2]
                .as_ref()
                .unwrap_err()
                .message
                .contains("signal: 6"),
            "{}",
            results[2].as_ref().unwrap_err().message
        );
        assert_eq!(
            pool.lost_workers(),
            2 * round,
            "one lost child per aborting job"
        );
    }
}

#[test]
fn a_hanging_fmu_is_killed_after_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let expected = in_process(dir.path());
    let path = crash_fmu(dir.path(), Crash::Hang);
    let fmu = Fmu::open(&path).expect("open");
    let pool = IsolatedPool::new(&fmu, &plan(&path), 2, Duration::from_secs(2), worker())
        .expect("workers start");
    let results = pool.evaluate(&jobs());
    check(&results, &expected, "did not finish within 2 s");
    assert_eq!(pool.lost_workers(), 2);
}

#[test]
fn isolated_results_equal_in_process_results_whatever_the_worker_count() {
    let dir = tempfile::tempdir().unwrap();
    let path = oscillator(dir.path());
    let fmu = Fmu::open(&path).expect("open");
    let healthy: Vec<Vec<f64>> = jobs().into_iter().filter(|j| j[1] < 0.0).collect();
    // From 0 and from a later start time, which the workers must get with the plan:
    // the run from 1 s is half as long, so its peaks and final values are others.
    let mut from_zero = None;
    for start_time in [0.0, 1.0] {
        let plan = Plan {
            start_time,
            ..plan(&path)
        };
        let expected = FmuPool::new(&fmu, plan.clone(), 1)
            .unwrap()
            .evaluate(&healthy);
        for workers in [1, 3] {
            let pool =
                IsolatedPool::new(&fmu, &plan, workers, Duration::from_secs(60), worker()).unwrap();
            let results = pool.evaluate(&healthy);
            assert_eq!(results, expected, "{workers} workers from {start_time} s");
            assert_eq!(pool.lost_workers(), 0);
        }
        if let Some(from_zero) = &from_zero {
            assert_ne!(&expected, from_zero, "the start time changes the results");
        }
        from_zero.get_or_insert(expected);
    }
}

#[test]
fn a_broken_plan_is_reported_when_the_pool_starts() {
    let dir = tempfile::tempdir().unwrap();
    let path = oscillator(dir.path());
    let mut plan = plan(&path);
    plan.inputs[0].name = "no_such_parameter".to_owned();
    let fmu = Fmu::open(&path).expect("open");
    let error = IsolatedPool::new(&fmu, &plan, 1, Duration::from_secs(60), worker()).unwrap_err();
    assert!(error.to_string().contains("no_such_parameter"), "{error}");
}

#[test]
fn optimize_with_isolate_gives_the_in_process_front() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let output = mfde()
            .args(["optimize", "--preset", "paper-acc-v1", "--generations", "3"])
            .args(["--population", "8", "--threads", "2", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .expect("mfde runs");
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        std::fs::read_to_string(out.join("front.csv")).unwrap()
    };
    let in_process = run("in-process", &[]);
    let isolated = run("isolated", &["--isolate", "--eval-timeout", "30"]);
    assert_eq!(isolated, in_process);
}

/// The children open the directory the parent unpacked the FMU in: a child that aborts
/// leaves nothing in the temporary directory, and the parent removes its own directory
/// when the run ends.
#[test]
fn aborting_children_leave_no_unpacked_fmu_behind() {
    let dir = tempfile::tempdir().unwrap();
    let config = crashfmu::crash_config(dir.path());
    let temp = dir.path().join("tmp");
    std::fs::create_dir(&temp).unwrap();
    let out = dir.path().join("run");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args([
            "optimize",
            "--isolate",
            "--threads",
            "2",
            "--quiet",
            "--config",
        ])
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .env("TMPDIR", &temp)
        .output()
        .expect("mfde runs");
    assert!(
        output.status.success(),
        "{}",
        common::testfmu::stderr(&output)
    );
    let run = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(
        run.contains("worker process died"),
        "some children aborted: {run}"
    );
    let left: Vec<_> = std::fs::read_dir(&temp)
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left in the temporary directory: {left:?}");
}

/// Everything of a table but its last column (the elapsed time in history.csv).
fn without_last_column(path: &Path) -> Vec<Vec<String>> {
    let (header, rows) = common::read_csv_table(path);
    std::iter::once(header)
        .chain(rows)
        .map(|mut row| {
            row.pop();
            row
        })
        .collect()
}

/// A terminal's Ctrl-C sends SIGINT to the whole foreground process group. The worker
/// children are in a group of their own, so it reaches only the parent, which finishes
/// the generation with its children: no evaluation fails, and the resumed run ends
/// with the uninterrupted run's history and population. Before, the children shared
/// the parent's group and died of the signal, and their deaths were counted as failed
/// evaluations that the resumed run kept.
#[test]
fn a_ctrl_c_to_the_process_group_stops_an_isolated_run_as_without_isolate() {
    use std::os::unix::process::CommandExt;
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &Path| {
        let mut command = mfde();
        command
            .args(["optimize", "--preset", "paper-5obj-robust", "--seed", "3"])
            .args([
                "--generations",
                "100",
                "--population",
                "40",
                "--threads",
                "2",
            ])
            .args(["--isolate", "--checkpoint-every", "0", "--out"])
            .arg(out);
        command
    };
    let full = dir.path().join("full");
    let output = run(&full).arg("--quiet").output().expect("mfde runs");
    assert!(
        output.status.success(),
        "{}",
        common::testfmu::stderr(&output)
    );

    let interrupted = dir.path().join("interrupted");
    let mut child = run(&interrupted)
        .process_group(0)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    let group = child.id();
    let mut stderr = std::io::BufReader::new(child.stderr.take().expect("piped"));
    // The next generation's evaluations take tens of milliseconds; the signal comes in
    // the middle of them.
    wait_for_progress(&mut stderr);
    std::thread::sleep(Duration::from_millis(10));
    let signalled = std::process::Command::new("kill")
        .args(["-INT", "--", &format!("-{group}")])
        .status()
        .expect("kill");
    assert!(signalled.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).expect("read");
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), Some(130), "{rest}");
    let stopped = std::fs::read_to_string(interrupted.join("run.json")).unwrap();
    let record: serde_json::Value = serde_json::from_str(&stopped).unwrap();
    assert_eq!(record["outcome"], "interrupted", "{stopped}");
    assert_eq!(record["failed_evaluations"], 0, "{stopped}");
    assert!(
        record["generations_completed"].as_u64().unwrap() < 100,
        "{stopped}"
    );

    let interrupted_text = interrupted.to_str().expect("utf-8");
    run_ok(&["optimize", "--resume", interrupted_text, "--quiet"]);
    let resumed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(interrupted.join("run.json")).unwrap())
            .unwrap();
    assert_eq!(resumed["outcome"], "finished");
    assert_eq!(resumed["failed_evaluations"], 0);
    for table in ["history.csv", "population.csv"] {
        assert_eq!(
            without_last_column(&interrupted.join(table)),
            without_last_column(&full.join(table)),
            "{table}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(interrupted.join("front.csv")).unwrap(),
        std::fs::read_to_string(full.join("front.csv")).unwrap()
    );
}

/// The pids of `pid`'s children, from every thread of it (a child belongs to the thread
/// that started it).
fn children(pid: u32) -> Vec<u32> {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    tasks
        .filter_map(|task| std::fs::read_to_string(task.ok()?.path().join("children")).ok())
        .flat_map(|text| {
            text.split_whitespace()
                .filter_map(|p| p.parse().ok())
                .collect::<Vec<u32>>()
        })
        .collect()
}

/// Alive: not gone and not a zombie.
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        stat.rsplit_once(')')
            .is_some_and(|(_, rest)| !rest.trim_start().starts_with('Z'))
    })
}

/// A parent killed outright (SIGKILL: it cannot stop its children) leaves no worker
/// behind, not even one inside an evaluation that hangs: a worker ends itself once its
/// parent is gone.
#[test]
fn workers_end_when_their_parent_is_killed_even_inside_a_hanging_evaluation() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = crash_fmu(dir.path(), Crash::Hang);
    // Every design's fail_at_time is before the stop time: every evaluation hangs.
    let config = common::testfmu::Experiment {
        fmu: &fmu,
        stop_time: 1.0,
        step: 0.01,
        design: &[("k", 0.5, 2.0), ("fail_at_time", 0.2, 0.3)],
        objectives: &[("x", "fmu"), ("v", "fmu")],
        population: 8,
        generations: 2,
    }
    .write(&dir.path().join("hang.toml"));
    let mut parent = std::process::Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args([
            "optimize",
            "--isolate",
            "--eval-timeout",
            "600",
            "--threads",
            "2",
        ])
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(dir.path().join("run"))
        .arg("--quiet")
        .spawn()
        .expect("spawn");
    let started = std::time::Instant::now();
    let mut workers = Vec::new();
    while workers.len() < 2 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the workers did not start: {workers:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
        workers = children(parent.id());
    }
    // Both are in their first evaluation, which hangs.
    std::thread::sleep(Duration::from_millis(500));
    parent.kill().expect("SIGKILL");
    parent.wait().expect("wait");
    let killed = std::time::Instant::now();
    while workers.iter().any(|&pid| alive(pid)) && killed.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let left: Vec<u32> = workers.iter().copied().filter(|&pid| alive(pid)).collect();
    for pid in &left {
        let _ = std::process::Command::new("kill")
            .args(["-KILL", &pid.to_string()])
            .status();
    }
    assert!(left.is_empty(), "workers left running: {left:?}");
}
