//! Crash safety of `mfde optimize`: a run killed with SIGKILL at a random generation and
//! then resumed (`--resume DIR`) ends with the same final population and front as an
//! uninterrupted run, and no file in the run directory is ever truncated or half-written:
//! every file parses completely at every poll while the run is alive (the atomic
//! writer's `.mfde-tmp*` files, which are renamed when complete, and the directory's lock file
//! are the only exceptions, and the growing tables' last row, which a live run may be
//! appending: see [`check_files`]). Also: what a killed run leaves outside its run directory
//! (its unpacked FMU) is removed by the next run, and a run directory in use by a live
//! run is refused to a second one.

use mfde::experiment::run_dir::files;
use mfde_test_support as common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const GENERATIONS: usize = 40;

fn optimize(arguments: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_mfde"));
    command
        .arg("optimize")
        .args(arguments)
        .args(["--quiet", "--threads", "2"])
        .env("MFDE_FMU", common::vehicle_fmu())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

fn new_run(out: &Path) -> Command {
    let generations = GENERATIONS.to_string();
    optimize(&[
        "--preset",
        "paper-acc-v1",
        "--generations",
        &generations,
        "--population",
        "16",
        "--checkpoint-every",
        "1",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn finish(mut command: Command) {
    let output = command.output().expect("mfde runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The tables a run appends to at each checkpoint, and the key of their recorded length
/// in `checkpoint.json`'s `tables`.
const GROWING_TABLES: [(&str, &str); 3] = [
    (files::HISTORY, "history"),
    (files::POPULATION, "population"),
    (files::EVALUATIONS, "evaluations"),
];

/// Parses every finished file of `dir` of a live or killed run ([`check_files`] with
/// the growing tables' last row allowed to be cut); returns the checkpoint's generation.
pub fn check_every_file(dir: &Path) -> Option<usize> {
    check_files(dir, true)
}

/// [`check_every_file`] for a run that has finished: no row may be cut.
pub fn check_finished_files(dir: &Path) {
    check_files(dir, false);
}

/// Parses every finished file of `dir` completely; returns the checkpoint's generation.
///
/// The growing tables are checked as far as a reader may rely on them: their whole rows.
/// A live run appends a checkpoint's rows with one `write`, and a read at the same time
/// can see part of it (Linux does not order a read of a regular file against a write),
/// so the last row may be cut while the run is alive; `checkpoint.json` is replaced only
/// after the append, and the lengths it records, which `--resume` cuts the tables back
/// to, must end on a whole row of a table at least that long. With `cut_rows` false
/// (a finished run) the whole table is checked.
fn check_files(dir: &Path, cut_rows: bool) -> Option<usize> {
    let mut generation = None;
    // Read first: the tables can only have grown past its lengths by the time they are.
    let recorded: Option<serde_json::Value> = std::fs::read_to_string(dir.join(files::CHECKPOINT))
        .ok()
        .map(|text| serde_json::from_str(&text).expect("checkpoint.json parses"));
    for entry in std::fs::read_dir(dir).expect("the run directory exists") {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with(mfde::experiment::output::TEMPORARY_PREFIX)
            || name == mfde::experiment::output::OUTPUT_LOCK
        {
            continue;
        }
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue, // replaced
            Err(e) => panic!("cannot read {name}: {e}"),
        };
        match path.extension().and_then(|e| e.to_str()) {
            Some("json") => {
                let value: serde_json::Value = serde_json::from_str(&text)
                    .unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
                if name == "checkpoint.json" {
                    generation = value["generation"].as_u64().map(|g| g as usize);
                }
            }
            Some("csv") => {
                let growing = GROWING_TABLES.iter().find(|(file, _)| *file == name);
                let text = match growing {
                    Some((_, key)) => {
                        let length = recorded.as_ref().and_then(|c| c["tables"][key].as_u64());
                        if let Some(length) = length.map(|l| l as usize) {
                            assert!(text.len() >= length, "{name} is shorter than recorded");
                            assert!(
                                length == 0 || text.as_bytes()[length - 1] == b'\n',
                                "{name}'s recorded length {length} is not at the end of a row"
                            );
                        }
                        match text.rfind('\n') {
                            Some(end) if cut_rows => &text[..=end],
                            None if cut_rows => continue, // not even its header yet
                            _ => &text[..],
                        }
                    }
                    None => &text[..],
                };
                let mut reader = csv::Reader::from_reader(text.as_bytes());
                let width = reader.headers().expect("a header").len();
                for record in reader.records() {
                    let record = record.unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
                    assert_eq!(record.len(), width, "{name} has a short row");
                }
                assert!(text.ends_with('\n'), "{name} ends mid-line");
            }
            Some("toml") => {
                text.parse::<toml::Table>()
                    .unwrap_or_else(|e| panic!("{name} does not parse: {e}"));
            }
            Some("svg") => assert!(text.trim_end().ends_with("</svg>"), "{name} is cut"),
            _ => panic!("unexpected file {name} in the run directory"),
        }
    }
    generation
}

/// Starts a run, polls its directory until the checkpoint reaches `kill_at`, SIGKILLs it.
fn run_and_kill(out: &Path, kill_at: usize) -> usize {
    let mut child: Child = new_run(out).spawn().expect("mfde starts");
    let mut polls = 0;
    loop {
        if out.exists() {
            polls += 1;
            if check_every_file(out).is_some_and(|g| g >= kill_at) {
                child.kill().expect("SIGKILL");
                child.wait().unwrap();
                break;
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before generation {kill_at}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    check_every_file(out);
    polls
}

#[test]
fn a_run_killed_at_a_random_generation_resumes_to_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference");
    finish(new_run(&reference));
    let expected_front = std::fs::read_to_string(reference.join("front.csv")).unwrap();
    let expected_population = std::fs::read_to_string(reference.join("population.csv")).unwrap();

    let mut rng = ChaCha8Rng::from_seed([11; 32]);
    for attempt in 0..3 {
        let kill_at = rng.random_range(2..GENERATIONS - 4);
        let out = dir.path().join(format!("killed-{attempt}"));
        let polls = run_and_kill(&out, kill_at);
        println!("killed at generation >= {kill_at} after {polls} polls of every file");
        finish(optimize(&["--resume", out.to_str().unwrap()]));
        check_finished_files(&out);
        assert_eq!(
            std::fs::read_to_string(out.join("front.csv")).unwrap(),
            expected_front,
            "attempt {attempt}: the resumed front differs"
        );
        assert_eq!(
            std::fs::read_to_string(out.join("population.csv")).unwrap(),
            expected_population,
            "attempt {attempt}: the resumed population history differs"
        );
    }
}

/// The directories named like an unpacked FMU's in `temp`, with their lock file.
fn unpacked_fmus(temp: &Path) -> Vec<std::path::PathBuf> {
    let mut found: Vec<_> = std::fs::read_dir(temp)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| {
            path.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("mfde-fmu-")
                && path.join(".mfde-lock").is_file()
        })
        .collect();
    found.sort();
    found
}

/// Starts a long run with `temp` as its temporary directory, once it has unpacked its
/// FMU: returns the child and the directory it unpacked it in.
fn start_unpacked(temp: &Path, out: &Path) -> (Child, std::path::PathBuf) {
    let before = unpacked_fmus(temp);
    let mut command = optimize(&[
        "--preset",
        "paper-acc-v1",
        "--generations",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let mut child = command.env("TMPDIR", temp).spawn().expect("mfde starts");
    for _ in 0..6000 {
        if let Some(new) = unpacked_fmus(temp)
            .into_iter()
            .find(|d| !before.contains(d))
        {
            return (child, new);
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it unpacked its FMU");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the run did not unpack its FMU within 60 s");
}

/// A SIGKILLed process cannot remove the directory it unpacked its FMU in; the next
/// mfde to unpack one removes it, and leaves alone the directory of a run still going.
#[test]
fn the_unpacked_fmu_of_a_killed_run_is_removed_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let temp = dir.path().join("tmp");
    std::fs::create_dir(&temp).unwrap();
    let (mut alive, alive_dir) = start_unpacked(&temp, &dir.path().join("alive"));
    let (mut killed, killed_dir) = start_unpacked(&temp, &dir.path().join("killed"));
    killed.kill().expect("SIGKILL");
    killed.wait().unwrap();
    assert!(killed_dir.exists(), "SIGKILL leaves the directory");

    let next = dir.path().join("next");
    let mut command = optimize(&["--preset", "paper-acc-v1", "--generations", "1"]);
    command
        .args(["--population", "8", "--out", next.to_str().unwrap()])
        .env("TMPDIR", &temp);
    finish(command);
    let running = alive.try_wait().unwrap().is_none();
    alive.kill().expect("SIGKILL");
    alive.wait().unwrap();
    assert!(running, "the long run was still going");
    assert_eq!(
        unpacked_fmus(&temp),
        vec![alive_dir],
        "the killed run's directory {} is removed, the live run's is kept, and the next run removed its own",
        killed_dir.display()
    );
    assert!(!killed_dir.exists());
}

/// A run directory belongs to one process at a time: while a run writes it, a new run
/// and a resume into it are refused with the run's pid; once the run is killed, the
/// directory is free again and the run resumes.
#[test]
fn a_run_directory_in_use_is_refused_to_a_second_run() {
    let dir = tempfile::tempdir().unwrap();
    let temp = dir.path().join("tmp");
    std::fs::create_dir(&temp).unwrap();
    let out = dir.path().join("run");
    let (mut first, _) = start_unpacked(&temp, &out);
    let lock = out.join(mfde::experiment::output::OUTPUT_LOCK);
    let pid = format!("pid {}", first.id());
    for _ in 0..6000 {
        let claimed = std::fs::read_to_string(&lock).is_ok_and(|text| text.contains(&pid));
        if claimed && check_every_file(&out).is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out_text = out.to_str().unwrap();
    let mut second = optimize(&["--preset", "paper-acc-v1", "--generations", "1"]);
    second.args(["--out", out_text]).env("TMPDIR", &temp);
    let refused = second.output().expect("mfde runs");
    let expected = [
        out_text,
        "is in use by another mfde process",
        pid.as_str(),
        "choose another --out",
    ];
    common::testfmu::assert_clean_failure(&refused, &expected);
    let mut resume = optimize(&["--resume", out_text]);
    resume.env("TMPDIR", &temp);
    common::testfmu::assert_clean_failure(&resume.output().expect("mfde runs"), &expected);
    assert!(first.try_wait().unwrap().is_none(), "the first run goes on");

    first.kill().expect("SIGKILL");
    first.wait().unwrap();
    let stop = (check_every_file(&out).expect("a checkpoint") + 1).to_string();
    let mut resume = optimize(&["--resume", out_text, "--stop-at", &stop]);
    resume.env("TMPDIR", &temp);
    finish(resume);
    check_finished_files(&out);
}
