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
    let expected = FmuPool::new(&fmu, plan(&path), 1)
        .unwrap()
        .evaluate(&healthy);
    for workers in [1, 3] {
        let pool = IsolatedPool::new(
            &fmu,
            &plan(&path),
            workers,
            Duration::from_secs(60),
            worker(),
        )
        .unwrap();
        assert_eq!(pool.evaluate(&healthy), expected, "{workers} workers");
        assert_eq!(pool.lost_workers(), 0);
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
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_mfde"))
            .args(["optimize", "--preset", "paper-acc-v1", "--generations", "3"])
            .args(["--population", "8", "--threads", "2", "--quiet", "--out"])
            .arg(&out)
            .args(extra)
            .env("MFDE_FMU", common::vehicle_fmu())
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
