//! `--distributed mpi` end to end under `mpirun --oversubscribe -np 3` (the `mpi`
//! build: `cargo test -p mfde-cli --features mpi --test cli mpi`, which `cargo xtask
//! test` runs): optimize (ZDT1, `paper-acc-v1`, the BusyOscillator), montecarlo and
//! paper's runs are bit-identical to one process, a worker rank killed mid-run leaves a valid checkpoint
//! that one process resumes to the uninterrupted result, an evaluation past
//! `--eval-timeout` aborts the job naming the rank, an FMU that aborts ends the job
//! (or, with `--isolate`, costs its evaluations), and a one-rank world is a clear error. A missing `mpirun` fails the tests.
//! The default build's test checks that `--distributed mpi` names the fix.

#[cfg(feature = "mpi")]
mod with_mpi {
    use std::ffi::OsStr;
    use std::path::{Path, PathBuf};
    use std::process::{Command, Output, Stdio};
    use std::time::{Duration, Instant};

    use mfde_test_support as common;

    use crate::MFDE;
    use crate::hardening_kill::{check_every_file, check_finished_files};

    const RANKS: &str = "3";

    fn mpirun() -> Command {
        let mut command = Command::new("mpirun");
        command
            .args(["--allow-run-as-root", "--oversubscribe", "-np", RANKS, MFDE])
            .env("MFDE_FMU", common::vehicle_fmu());
        command
    }

    fn output(mut command: Command) -> Output {
        command.output().unwrap_or_else(|e| {
            panic!("cannot run {command:?}: {e}; install Open MPI (apt install openmpi-bin)")
        })
    }

    fn succeed(command: Command) -> Output {
        let output = output(command);
        assert!(
            output.status.success(),
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        output
    }

    fn single<S: AsRef<OsStr>>(args: &[S]) -> Command {
        let mut command = Command::new(MFDE);
        command.args(args).env("MFDE_FMU", common::vehicle_fmu());
        command
    }

    fn distributed<S: AsRef<OsStr>>(args: &[S]) -> Command {
        let mut command = mpirun();
        command.args(args).args(["--distributed", "mpi"]);
        command
    }

    fn read(path: PathBuf) -> String {
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// history.csv without its wall-clock column.
    fn history_without_time(dir: &Path) -> Vec<String> {
        read(dir.join("history.csv"))
            .lines()
            .map(|line| line.rsplit_once(',').expect("a last column").0.to_owned())
            .collect()
    }

    fn assert_same_run(reference: &Path, other: &Path) {
        for file in ["front.csv", "population.csv"] {
            assert_eq!(
                read(reference.join(file)),
                read(other.join(file)),
                "{file} differs from the single-process run"
            );
        }
        assert_eq!(
            history_without_time(reference),
            history_without_time(other),
            "history.csv differs from the single-process run"
        );
    }

    fn compare(args: &[&str]) {
        let dir = tempfile::tempdir().unwrap();
        let (one, three) = (dir.path().join("one"), dir.path().join("three"));
        let with_out = |out: &Path| {
            let mut all = vec!["optimize".to_owned()];
            all.extend(args.iter().map(|s| (*s).to_owned()));
            all.extend(["--out".to_owned(), out.display().to_string()]);
            all
        };
        succeed(single(&with_out(&one)));
        let run = succeed(distributed(&with_out(&three)));
        assert_same_run(&one, &three);
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert_eq!(
            stdout.matches("results in").count(),
            1,
            "only rank 0 reports: {stdout}"
        );
    }

    #[test]
    fn zdt1_on_three_ranks_is_bit_identical_to_one_process() {
        compare(&["--problem", "zdt1", "--generations", "30"]);
    }

    #[test]
    fn paper_acc_v1_on_three_ranks_is_bit_identical_to_one_process() {
        compare(&[
            "--preset",
            "paper-acc-v1",
            "--population",
            "24",
            "--generations",
            "8",
            "--quiet",
        ]);
    }

    /// The rank's pid among the children of `mpirun` (a single-node job).
    fn rank_pid(mpirun: u32, rank: &str) -> Option<u32> {
        let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
        std::fs::read_dir("/proc").ok()?.find_map(|entry| {
            let pid: u32 = entry.ok()?.file_name().to_str()?.parse().ok()?;
            let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
            let parent: u32 = stat
                .rsplit_once(')')?
                .1
                .split_whitespace()
                .nth(1)?
                .parse()
                .ok()?;
            let environ = std::fs::read(format!("/proc/{pid}/environ")).ok()?;
            let has_rank = environ
                .split(|b| *b == 0)
                .any(|variable| variable == wanted.as_bytes());
            (parent == mpirun && has_rank).then_some(pid)
        })
    }

    #[test]
    fn a_killed_worker_rank_leaves_a_checkpoint_that_one_process_resumes() {
        let dir = tempfile::tempdir().unwrap();
        let (reference, killed) = (dir.path().join("reference"), dir.path().join("killed"));
        let run = |out: &Path| -> Vec<String> {
            [
                "optimize",
                "--preset",
                "paper-acc-v1",
                "--population",
                "16",
                "--generations",
                "40",
                "--checkpoint-every",
                "1",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ]
            .map(String::from)
            .to_vec()
        };
        succeed(single(&run(&reference)));

        let mut command = distributed(&run(&killed));
        command.stdout(Stdio::null()).stderr(Stdio::piped());
        let child = command
            .spawn()
            .unwrap_or_else(|e| panic!("cannot run mpirun: {e}; install openmpi-bin"));
        let started = Instant::now();
        loop {
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "no checkpoint at generation 3 within a minute"
            );
            if killed.exists() && check_every_file(&killed).is_some_and(|g| g >= 3) {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let victim = rank_pid(child.id(), "1").expect("rank 1 is a child of mpirun");
        let killed_ok = Command::new("kill")
            .args(["-KILL", &victim.to_string()])
            .status()
            .unwrap();
        assert!(killed_ok.success());
        let ended = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&ended.stderr);
        assert!(!ended.status.success(), "the job ends when a rank dies");
        assert!(stderr.contains("rank 1"), "the rank is named: {stderr}");
        let generation = check_every_file(&killed).expect("a checkpoint is left");
        assert!(generation < 40, "the run was cut short at {generation}");

        // One process, no MPI, continues the run to the uninterrupted result.
        succeed(single(&[
            "optimize",
            "--resume",
            killed.to_str().unwrap(),
            "--quiet",
        ]));
        check_finished_files(&killed);
        for file in ["front.csv", "population.csv"] {
            assert_eq!(
                read(reference.join(file)),
                read(killed.join(file)),
                "{file}: the resumed run differs from the uninterrupted one"
            );
        }
    }

    #[test]
    fn montecarlo_on_three_ranks_is_bit_identical_to_one_process() {
        let dir = tempfile::tempdir().unwrap();
        let designs = common::workspace_root().join("data/literature_points.csv");
        let run = |out: &Path| -> Vec<String> {
            [
                "montecarlo",
                "--designs",
                designs.to_str().unwrap(),
                "--roads",
                "4",
                "--threads",
                "1",
                "--out",
                out.to_str().unwrap(),
            ]
            .map(String::from)
            .to_vec()
        };
        let (one, three) = (dir.path().join("one"), dir.path().join("three"));
        succeed(single(&run(&one)));
        succeed(distributed(&run(&three)));
        for file in ["montecarlo.csv", "summary.csv", "dominance.csv"] {
            assert_eq!(
                read(one.join(file)),
                read(three.join(file)),
                "{file} differs from the single-process run"
            );
        }
    }

    #[test]
    fn paper_quick_on_three_ranks_has_the_single_process_fronts() {
        let dir = tempfile::tempdir().unwrap();
        let (one, three) = (dir.path().join("one"), dir.path().join("three"));
        let run = |out: &Path| {
            [
                "paper",
                "--quick",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ]
            .map(String::from)
            .to_vec()
        };
        succeed(single(&run(&one)));
        succeed(distributed(&run(&three)));
        for preset in [
            "paper-acc-v1",
            "paper-acc-v2",
            "paper-acc-d1",
            "paper-acc-d2",
            "paper-5obj",
        ] {
            assert_same_run(&one.join(preset), &three.join(preset));
        }
    }

    /// An experiment on the BusyOscillator whose evaluations take `cost_ms` of CPU.
    fn busy_config(dir: &Path, cost_ms: f64) -> PathBuf {
        let fmu = common::busyfmu::busy_fmu(dir);
        let config = dir.join("busy.toml");
        let text = format!(
            "[fmu]\npath = {fmu:?}\n\n[simulation]\nstop_time = 1.0\nstep = 0.01\n\n\
             [parameters]\ncost_ms = {cost_ms}\n\n\
             [[design]]\nname = \"k\"\nlower = 0.5\nupper = 2.0\n\n\
             [[design]]\nname = \"d\"\nlower = 0.05\nupper = 0.5\n\n\
             [[objective]]\noutput = \"x\"\naggregate = \"fmu\"\n\n\
             [[objective]]\noutput = \"v\"\naggregate = \"fmu\"\n\n\
             [optimizer]\npopulation = 8\ngenerations = 2\n"
        );
        std::fs::write(&config, text).unwrap();
        config
    }

    #[test]
    fn an_evaluation_past_the_timeout_aborts_the_job_naming_the_rank() {
        let dir = tempfile::tempdir().unwrap();
        let config = busy_config(dir.path(), 20_000.0);
        let out = dir.path().join("run");
        let started = Instant::now();
        let ended = output(distributed(&[
            "optimize",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--eval-timeout",
            "0.5",
        ]));
        let stderr = String::from_utf8_lossy(&ended.stderr);
        assert!(!ended.status.success(), "{stderr}");
        assert!(
            started.elapsed() < Duration::from_secs(15),
            "the timeout ends the job, not the 20 s evaluations"
        );
        assert!(
            stderr.contains("did not return jobs") && stderr.contains("--eval-timeout"),
            "the rank and its jobs are named: {stderr}"
        );
    }

    #[test]
    fn the_busy_fmu_on_three_ranks_is_bit_identical_to_one_process() {
        let dir = tempfile::tempdir().unwrap();
        let config = busy_config(dir.path(), 2.0);
        let (one, three) = (dir.path().join("one"), dir.path().join("three"));
        let run = |out: &Path| {
            vec![
                "optimize".to_owned(),
                "--config".to_owned(),
                config.display().to_string(),
                "--threads".to_owned(),
                "1".to_owned(),
                "--quiet".to_owned(),
                "--out".to_owned(),
                out.display().to_string(),
            ]
        };
        succeed(single(&run(&one)));
        succeed(distributed(&run(&three)));
        assert_same_run(&one, &three);
    }

    #[test]
    fn an_fmu_crashing_a_rank_ends_the_job_and_with_isolate_costs_one_evaluation() {
        let dir = tempfile::tempdir().unwrap();
        let config = common::crashfmu::crash_config(dir.path());
        let run = |out: &Path, extra: &[&str]| {
            let mut all = vec![
                "optimize".to_owned(),
                "--config".to_owned(),
                config.display().to_string(),
                "--quiet".to_owned(),
                "--out".to_owned(),
                out.display().to_string(),
            ];
            all.extend(extra.iter().map(|s| (*s).to_owned()));
            all
        };
        let crashed = output(distributed(&run(&dir.path().join("crashed"), &[])));
        let stderr = String::from_utf8_lossy(&crashed.stderr);
        assert!(!crashed.status.success(), "{stderr}");
        assert!(
            stderr.contains("rank") && stderr.contains("signal 6"),
            "the aborted rank is named: {stderr}"
        );

        let (one, three) = (dir.path().join("one"), dir.path().join("three"));
        succeed(single(&run(&one, &["--isolate", "--threads", "1"])));
        succeed(distributed(&run(&three, &["--isolate"])));
        assert_same_run(&one, &three);
        assert!(
            read(three.join("run.json")).contains("worker process died"),
            "the aborting evaluations failed, the run went on"
        );
    }

    #[test]
    fn a_world_of_one_rank_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let mut one = Command::new("mpirun");
        one.args(["--allow-run-as-root", "-np", "1", MFDE]).args([
            "optimize",
            "--problem",
            "zdt1",
            "--out",
            out.to_str().unwrap(),
            "--distributed",
            "mpi",
        ]);
        let ended = output(one);
        let stderr = String::from_utf8_lossy(&ended.stderr);
        assert!(!ended.status.success());
        assert!(
            stderr.contains("start at least 2 ranks"),
            "the error says what to do: {stderr}"
        );
        assert!(!out.exists(), "nothing is written");
    }
}

#[cfg(not(feature = "mpi"))]
#[test]
fn distributed_mpi_without_the_feature_names_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let ended = crate::mfde(&[
        "optimize",
        "--problem",
        "zdt1",
        "--out",
        out.to_str().unwrap(),
        "--distributed",
        "mpi",
    ]);
    let stderr = String::from_utf8_lossy(&ended.stderr);
    assert!(!ended.status.success());
    assert!(
        stderr.contains("--features mpi") && stderr.contains("libopenmpi-dev"),
        "the error names the fix: {stderr}"
    );
    assert!(!out.exists(), "nothing is written");
}
