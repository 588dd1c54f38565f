//! Progress of a run on stderr, as an observer of its driver: an indicatif bar when
//! stderr is a terminal, otherwise one plain line per tenth of the run (logs and CI),
//! nothing with `--quiet`.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use std::ops::ControlFlow;

use mfde::optim::observer::{Finish, GenerationSnapshot, Observer, ObserverError, RunView};

/// See the module documentation.
pub struct Progress {
    mode: Mode,
}

enum Mode {
    Quiet,
    Bar(ProgressBar),
    Lines { next_tenth: usize },
}

impl Progress {
    /// Progress for a run of `generations` generations, starting at `start` (non-zero
    /// after a resume).
    pub fn new(generations: usize, start: usize, quiet: bool) -> Progress {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(generations as u64);
            let style = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] gen {pos}/{len} {msg} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            bar.set_style(style);
            bar.set_position(start as u64);
            Mode::Bar(bar)
        } else {
            Mode::Lines {
                next_tenth: tenths_done(start, generations) + 1,
            }
        };
        Progress { mode }
    }

    /// Shows one generation.
    pub fn update(&mut self, s: &GenerationSnapshot) {
        match &mut self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => {
                bar.set_position(s.generation as u64);
                bar.set_message(summary(s));
            }
            Mode::Lines { next_tenth } => {
                if tenths_done(s.generation, s.generations) >= *next_tenth {
                    *next_tenth = tenths_done(s.generation, s.generations) + 1;
                    eprintln!(
                        "generation {}/{} ({:.0}%): {}, {:.1} s",
                        s.generation,
                        s.generations,
                        100.0 * s.generation as f64 / s.generations.max(1) as f64,
                        summary(s),
                        s.elapsed.as_secs_f64()
                    );
                }
            }
        }
    }
}

impl Observer for Progress {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        self.update(view.snapshot);
        Ok(ControlFlow::Continue(()))
    }

    /// Removes the bar (the final summary is printed by the caller).
    fn finish(&mut self, _: &RunView<'_>, _: &Finish) -> Result<(), ObserverError> {
        if let Mode::Bar(bar) = &self.mode {
            bar.finish_and_clear();
        }
        Ok(())
    }
}

fn tenths_done(generation: usize, generations: usize) -> usize {
    10 * generation / generations.max(1)
}

fn summary(s: &GenerationSnapshot) -> String {
    let mut text = format!("front {}", s.first_front.len());
    if let Some(f) = s.control.mutation_factor {
        text.push_str(&format!(", F {f:.3}"));
    }
    if let Some(hv) = s.hypervolume {
        text.push_str(&format!(", HV {hv:.4}"));
    }
    if s.failed_evaluations > 0 {
        text.push_str(&format!(", {} failed", s.failed_evaluations));
    }
    text
}
