//! End to end: the real `mfde tui` in a real terminal (tmux, 120x40), driven by keys
//! and read back from the screen. tmux is required: without it these tests fail.

use common::vehicle_fmu;
use mfde_test_support as common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

const WAIT: Duration = Duration::from_secs(30);

/// A detached tmux session, killed however the test ends.
struct Session {
    name: String,
}

impl Session {
    /// Starts `command` in a new 120x40 session.
    fn start(label: &str, command: &str) -> Session {
        let version = Command::new("tmux").arg("-V").output();
        assert!(
            version.is_ok_and(|o| o.status.success()),
            "tmux is required for the TUI end-to-end tests: install it (apt-get install tmux)"
        );
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let name = format!("mfde-{label}-{}-{nanos}", std::process::id());
        let status = Command::new("tmux")
            .args([
                "new-session",
                "-d",
                "-x",
                "120",
                "-y",
                "40",
                "-s",
                &name,
                command,
            ])
            .status()
            .expect("tmux starts");
        assert!(status.success(), "tmux new-session failed for `{command}`");
        Session { name }
    }

    fn screen(&self) -> String {
        let output = Command::new("tmux")
            .args(["capture-pane", "-p", "-t", &self.name])
            .output()
            .expect("tmux capture-pane runs");
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    fn press(&self, key: &str) {
        let status = Command::new("tmux")
            .args(["send-keys", "-t", &self.name, key])
            .status()
            .expect("tmux send-keys runs");
        assert!(status.success(), "send-keys {key}");
    }

    /// Polls the screen until `ready` holds; fails with the last screen after [`WAIT`].
    fn wait_for(&self, what: &str, ready: impl Fn(&str) -> bool) -> String {
        let started = Instant::now();
        loop {
            let screen = self.screen();
            if ready(&screen) {
                return screen;
            }
            assert!(
                started.elapsed() < WAIT,
                "timed out waiting for {what}; the screen was:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["kill-session", "-t", &self.name])
            .status();
    }
}

/// Files the wrapper shell writes after `mfde` exits: its status and the terminal modes.
struct Wrapper {
    dir: tempfile::TempDir,
}

impl Wrapper {
    fn new() -> Wrapper {
        Wrapper {
            dir: tempfile::tempdir().expect("temporary directory"),
        }
    }

    fn out(&self) -> PathBuf {
        self.dir.path().join("run")
    }

    /// `mfde tui <args> --out <out>`, then the exit status and `stty -a` into files and
    /// a marker line on the (hopefully normal) screen.
    fn command(&self, args: &str) -> String {
        let path = |name: &str| self.dir.path().join(name).display().to_string();
        format!(
            "'{}' tui {args} --out '{}'; echo $? > '{}'; stty -a > '{}'; echo mfde-tui-exited; sleep 600",
            env!("CARGO_BIN_EXE_mfde"),
            self.out().display(),
            path("status"),
            path("stty"),
        )
    }

    fn read(&self, name: &str) -> Option<String> {
        std::fs::read_to_string(self.dir.path().join(name)).ok()
    }
}

/// True if the plot area (not the legend) holds Braille dots, i.e. points are drawn.
fn fronts_show_points(screen: &str) -> bool {
    screen.contains("1 Fronts")
        && screen
            .lines()
            .filter(|line| !line.contains("first front"))
            .any(|line| line.chars().any(|c| ('\u{2801}'..='\u{28FF}').contains(&c)))
}

/// The x-axis title: the centred line holding only an objective's label.
fn x_axis_label(screen: &str) -> Option<String> {
    screen.lines().find_map(|line| {
        let inner = line.trim_start_matches('│').trim_end_matches('│');
        let label = inner.trim();
        let centred = inner.len() - inner.trim_start().len() > 20;
        (centred && !label.is_empty() && !label.contains(' ')).then(|| label.to_owned())
    })
}

fn panel_title(screen: &str) -> Option<String> {
    let line = screen.lines().find(|l| l.starts_with('╭'))?;
    Some(line.trim_start_matches("╭ ").split(" ─").next()?.to_owned())
}

fn assert_results_written(out: &Path, outcome: &str) {
    let run = std::fs::read_to_string(out.join("run.json")).expect("run.json written");
    let run: serde_json::Value = serde_json::from_str(&run).expect("run.json is JSON");
    assert_eq!(run["outcome"], outcome, "{run}");
    let front = std::fs::read_to_string(out.join("front.csv")).expect("front.csv written");
    assert!(front.lines().count() > 1, "front.csv has rows:\n{front}");
}

/// Waits for the wrapper's marker; checks the exit status, that the alternate screen was
/// left (the UI is gone from the screen) and that raw mode is off again.
fn assert_exited_cleanly(session: &Session, wrapper: &Wrapper) {
    let screen = session.wait_for("mfde to exit", |s| s.contains("mfde-tui-exited"));
    assert_eq!(wrapper.read("status").as_deref().map(str::trim), Some("0"));
    assert!(
        !screen.contains('╭') && !screen.contains("q quit"),
        "the UI is still on the screen after exit:\n{screen}"
    );
    assert!(screen.contains("results in"), "{screen}");
    let stty = wrapper.read("stty").expect("stty -a written");
    assert!(
        stty.contains(" icanon") && stty.contains(" echo "),
        "the terminal is still in raw mode: {stty}"
    );
}

#[test]
fn keys_change_the_screen_and_quit_restores_the_terminal_and_writes_results() {
    let wrapper = Wrapper::new();
    // Enough generations that the run is still going when the keys arrive.
    let command = wrapper.command("--problem dtlz2 --generations 1000000 --population 16");
    let session = Session::start("keys", &command);

    let screen = session.wait_for("points on the fronts panel", fronts_show_points);
    let x_before = x_axis_label(&screen).expect("an x-axis title");
    assert_eq!(x_before, "f1");

    session.press("x");
    let screen = session.wait_for("the x axis to change", |s| {
        x_axis_label(s).is_some_and(|label| label != x_before)
    });
    assert_eq!(x_axis_label(&screen).as_deref(), Some("f3"), "y shows f2");

    session.press("Tab");
    let screen = session.wait_for("the next panel", |s| {
        panel_title(s).is_some_and(|t| t != "1 Fronts")
    });
    assert_eq!(panel_title(&screen).as_deref(), Some("2 Fuzzy F"));

    session.press("Space");
    session.wait_for("the paused state", |s| s.contains("paused"));

    session.press("q");
    assert_exited_cleanly(&session, &wrapper);
    assert_results_written(&wrapper.out(), "interrupted");

    // The quit left a checkpoint at the last generation, and the run resumes from it.
    let out = wrapper.out();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let stopped = run["generations_completed"].as_u64().expect("a generation");
    let checkpoint: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap())
            .expect("checkpoint.json written on quit");
    assert_eq!(checkpoint["generation"].as_u64(), Some(stopped));
    let stop_at = (stopped + 2).to_string();
    let resumed = std::process::Command::new(env!("CARGO_BIN_EXE_mfde"))
        .args(["optimize", "--resume", out.to_str().unwrap()])
        .args(["--stop-at", &stop_at, "--quiet"])
        .output()
        .expect("mfde runs");
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["resumed_from_generation"].as_u64(), Some(stopped));
    assert_eq!(run["generations_completed"].as_u64(), Some(stopped + 2));
}

#[test]
fn the_ui_stays_open_after_the_run_and_ctrl_c_exits() {
    let wrapper = Wrapper::new();
    let command = wrapper.command("--problem zdt1 --generations 30 --population 16");
    let session = Session::start("finish", &command);

    let screen = session.wait_for("the end of the run", |s| s.contains("finished"));
    assert!(screen.contains("gen 30/30"), "{screen}");
    assert!(fronts_show_points(&screen), "{screen}");
    // The results are on disk before the user quits.
    assert_results_written(&wrapper.out(), "finished");

    session.press("C-c");
    assert_exited_cleanly(&session, &wrapper);
}

/// The vehicle FMU: `$MFDE_VEHICLE_FMU`, else `target/fmu/Vehicle5Dof.fmu` of this
/// repository.

#[test]
fn the_paper_preset_shows_literature_points_and_simulates_the_selected_design() {
    let fmu = vehicle_fmu();
    let wrapper = Wrapper::new();
    let command = wrapper.command(&format!(
        "--preset paper-5obj --generations 30 --population 16 --threads 1 --fmu '{}'",
        fmu.display()
    ));
    let session = Session::start("fmu", &command);

    let screen = session.wait_for("the end of the run", |s| s.contains("finished"));
    assert!(fronts_show_points(&screen), "{screen}");
    assert!(screen.contains("+ literature"), "{screen}");
    assert!(screen.contains("peak_acc_seat (m/s2)"), "{screen}");
    assert_results_written(&wrapper.out(), "finished");

    // The Design panel asks for the selected design's response on the optimisation road;
    // its peak is the design's own peak_acc_seat objective.
    session.press("4");
    let screen = session.wait_for("the optimisation-road response", |s| {
        s.contains("optimisation road · peak")
    });
    let peak = |s: &str| {
        s.lines()
            .find_map(|l| l.split("peak |z_c''| ").nth(1))
            .and_then(|rest| rest.split_whitespace().next())
            .map(str::to_owned)
    };
    let objective = screen.lines().find_map(|l| {
        let rest = l.split("peak_acc_seat").nth(1)?;
        let value = rest.split_whitespace().next()?;
        value.parse::<f64>().is_ok().then(|| value.to_owned())
    });
    assert!(objective.is_some(), "{screen}");
    assert_eq!(peak(&screen), objective, "{screen}");

    session.press("b");
    let screen = session.wait_for("the double-bump response", |s| {
        s.contains("double bump · peak")
    });
    assert!(peak(&screen).is_some(), "{screen}");

    // The preset gives no hypervolume reference: the run derived one for its five
    // objectives, shows it with the hypervolume, and recorded it in run.json.
    session.press("3");
    let screen = session.wait_for("the progress panel", |s| s.contains("HV reference"));
    assert!(screen.contains("derived from generation 0"), "{screen}");
    let hypervolume = screen
        .lines()
        .find_map(|l| l.split("hypervolume ").nth(1))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|value| value.parse::<f64>().ok());
    assert!(hypervolume.is_some_and(|hv| hv > 0.0), "{screen}");
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(wrapper.out().join("run.json")).expect("run.json"),
    )
    .expect("JSON");
    assert_eq!(run["config"]["derive_hv_reference"], true, "{run}");
    assert_eq!(
        run["config"]["hv_reference"].as_array().map(Vec::len),
        Some(5),
        "{run}"
    );
    assert!(
        run["final_hypervolume"].as_f64().is_some_and(|hv| hv > 0.0),
        "{run}"
    );

    // The decision panel: the paper's rule first, then asf with a heavier first weight.
    session.press("5");
    let screen = session.wait_for("the decision panel", |s| s.contains("5 Decide ─"));
    assert!(screen.contains("◆ chosen: design"), "{screen}");
    session.press("m");
    session.wait_for("asf's keys", |s| s.contains("[] reference"));
    session.press("+");
    let screen = session.wait_for("the raised weight", |s| {
        s.lines()
            .any(|l| l.contains("▸ peak_acc_seat") && l.contains("0.25"))
    });
    assert!(screen.contains("◆ chosen: design"), "{screen}");

    // The Fronts panel in parallel coordinates: one labelled axis per objective.
    session.press("1");
    session.press("v");
    let screen = session.wait_for("parallel coordinates", |s| s.contains("v projection"));
    for axis in ["peak_v_1 (m/s)", "peak_d_2 (m)"] {
        assert!(screen.contains(axis), "{axis}:\n{screen}");
    }
    assert!(
        screen.contains("◆ asf"),
        "the legend names the method:\n{screen}"
    );

    session.press("q");
    assert_exited_cleanly(&session, &wrapper);
}
