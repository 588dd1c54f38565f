//! Progress of a run on stderr, as an observer of its driver: an indicatif bar when
//! stderr is a terminal, otherwise one plain line per tenth of the run (logs and CI),
//! nothing with `--quiet`. A hypervolume reference the run derived is named once, at
//! the first generation shown, so the HV figures can be read.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use std::ops::ControlFlow;

use mfde::optim::observer::{Finish, GenerationSnapshot, Observer, ObserverError, RunView};
use mfde::optim::problem::negate_maximized;
use mfde::optim::run::RunConfig;

/// See the module documentation.
pub struct Progress {
    mode: Mode,
    reference_named: bool,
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
        Progress {
            mode,
            reference_named: false,
        }
    }

    /// Prints a line above the bar, or as a plain line.
    fn note(&self, line: &str) {
        match &self.mode {
            Mode::Quiet => {}
            Mode::Bar(bar) => bar.println(line),
            Mode::Lines { .. } => eprintln!("{line}"),
        }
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
        if !self.reference_named {
            self.reference_named = true;
            if let Some(line) = derived_reference_note(view.config, &view.problem.maximized()) {
                self.note(&line);
            }
        }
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

/// `HV reference derived from the initial population: (...)`, in the user's sense, for a
/// run that derived its reference; `None` otherwise.
fn derived_reference_note(config: &RunConfig, maximized: &[bool]) -> Option<String> {
    let point = config.hv_reference.as_deref()?;
    if !config.derive_hv_reference {
        return None;
    }
    let shown: Vec<String> = negate_maximized(maximized, point)
        .iter()
        .map(|v| format!("{v:.6}"))
        .collect();
    Some(format!(
        "HV reference derived from the initial population (nadir + 0.1 x (nadir - ideal)): ({}); recorded in run.json",
        shown.join(", ")
    ))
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
        // Five objectives' hypervolumes are products of five spans: 1e-4 is common.
        let hv = if hv == 0.0 || hv.abs() >= 0.01 {
            format!("{hv:.4}")
        } else {
            format!("{hv:.3e}")
        };
        text.push_str(&format!(", HV {hv}"));
    }
    if s.failed_evaluations > 0 {
        text.push_str(&format!(", {} failed", s.failed_evaluations));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_derived_reference_is_named_and_in_the_user_s_sense() {
        let derived = RunConfig {
            hv_reference: Some(vec![1.5, -2.0]),
            derive_hv_reference: true,
            ..RunConfig::default()
        };
        let line = derived_reference_note(&derived, &[false, true]).expect("derived");
        assert!(line.contains("(1.500000, 2.000000)"), "{line}");
        let given = RunConfig {
            derive_hv_reference: false,
            ..derived
        };
        assert_eq!(derived_reference_note(&given, &[false, true]), None);
        assert_eq!(derived_reference_note(&RunConfig::default(), &[]), None);
    }
}
