//! `--events FILE`: a JSON-lines stream of a run, one JSON object per line, for tools
//! that follow a run as it goes (a dashboard, `jq`, pandas' `read_json(lines=True)`).
//!
//! Each generation writes one `evaluation` line per individual it evaluated, in
//! evaluation order, then one `generation` line; the file is flushed after every
//! generation, so a reader never waits for more than one generation. A resumed run
//! appends to the file, starting with the generation after its checkpoint; after a run
//! that was killed (not stopped), the generations between its last checkpoint and the
//! kill appear twice, the second time as the resumed run made them again (bit for bit
//! the same values).
//!
//! The schema (every field always present; `null` where a value is undefined; numbers
//! are written in their shortest round-trip form, as in every result file):
//!
//! ```text
//! {"event":"evaluation","generation":3,"index":0,"x":[...],"objectives":[...],"error":null}
//! {"event":"evaluation","generation":3,"index":1,"x":[...],"objectives":null,"error":"the FMU ..."}
//! {"event":"generation","generation":3,"evaluations":320,"failed_evaluations":1,
//!  "mutation_factor":0.81,"diversity":1.0,"hypervolume":null,"first_front_size":12,
//!  "elapsed_s":0.05}
//! ```
//!
//! - `generation`: the generation the line belongs to (0 = the initial sample);
//! - `index`: the individual's position in that generation's evaluated batch;
//! - `x`: the decision vector in the problem's variable order; `objectives`: the
//!   objective values in the problem's objective order and the user's sense (a
//!   maximised objective as the FMU gives it), `null` for a failed evaluation,
//!   whose message is `error`;
//! - `evaluations`, `failed_evaluations`: totals since the start of the run;
//! - `mutation_factor`, `diversity`: the control state that made the generation (`null`
//!   for algorithms without one); `hypervolume` of the first front (`null` without a
//!   reference point or above three objectives); `first_front_size`; `elapsed_s`:
//!   seconds since this session started.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use crate::optim::observer::{Observer, ObserverError, RunView};
use crate::optim::problem::negate_maximized;

/// One evaluation.
#[derive(Serialize)]
struct EvaluationEvent<'a> {
    event: &'static str,
    generation: usize,
    index: usize,
    x: &'a [f64],
    objectives: Option<Vec<f64>>,
    error: Option<&'a str>,
}

/// One generation's summary.
#[derive(Serialize)]
struct GenerationEvent {
    event: &'static str,
    generation: usize,
    evaluations: usize,
    failed_evaluations: usize,
    mutation_factor: Option<f64>,
    diversity: Option<f64>,
    hypervolume: Option<f64>,
    first_front_size: usize,
    elapsed_s: f64,
}

/// Writes the event stream; see the module documentation.
pub struct EventStream {
    out: BufWriter<File>,
}

impl EventStream {
    /// A new stream in `path` (replaced if it exists).
    pub fn create(path: &Path) -> anyhow::Result<EventStream> {
        let file = File::create(path).with_context(|| {
            format!(
                "cannot create the event file {}; check that its directory exists and is writable",
                path.display()
            )
        })?;
        Ok(EventStream {
            out: BufWriter::new(file),
        })
    }

    /// A stream appending to `path` (created if missing), for a resumed run.
    pub fn append(path: &Path) -> anyhow::Result<EventStream> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot open the event file {}", path.display()))?;
        Ok(EventStream {
            out: BufWriter::new(file),
        })
    }

    fn line(&mut self, event: &impl Serialize) -> Result<(), ObserverError> {
        serde_json::to_writer(&mut self.out, event)?;
        self.out.write_all(b"\n")?;
        Ok(())
    }
}

impl Observer for EventStream {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        let s = view.snapshot;
        if view.seen_before_resume() {
            return Ok(ControlFlow::Continue(()));
        }
        let maximized = view.problem.maximized();
        for (index, individual) in view.evaluated.iter().enumerate() {
            self.line(&EvaluationEvent {
                event: "evaluation",
                generation: s.generation,
                index,
                x: &individual.x,
                objectives: individual
                    .objectives()
                    .map(|f| negate_maximized(&maximized, f)),
                error: individual
                    .evaluation
                    .as_ref()
                    .err()
                    .map(|e| e.message.as_str()),
            })?;
        }
        self.line(&GenerationEvent {
            event: "generation",
            generation: s.generation,
            evaluations: s.evaluations,
            failed_evaluations: s.failed_evaluations,
            mutation_factor: s.control.mutation_factor,
            diversity: s.control.diversity,
            hypervolume: s.hypervolume,
            first_front_size: s.first_front.len(),
            elapsed_s: s.elapsed.as_secs_f64(),
        })?;
        self.out.flush()?;
        Ok(ControlFlow::Continue(()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::driver::{Driver, DriverSettings};
    use crate::optim::problems::Benchmark;
    use crate::optim::run::{RunConfig, Runner};

    #[test]
    fn every_evaluation_and_generation_is_one_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("events.jsonl");
        let zdt1 = Benchmark::by_name("zdt1").unwrap();
        let config = RunConfig {
            population_size: 8,
            generations: 3,
            ..RunConfig::default()
        };
        let mut events = EventStream::create(&path).unwrap();
        let mut driver = Driver::new(
            Runner::new(&zdt1, config).unwrap(),
            DriverSettings::default(),
        );
        driver.run(&mut [&mut events]).unwrap();
        drop(events);
        let lines: Vec<serde_json::Value> = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 4 * (8 + 1));
        let generations: Vec<&serde_json::Value> = lines
            .iter()
            .filter(|l| l["event"] == "generation")
            .collect();
        assert_eq!(generations.len(), 4);
        assert_eq!(generations[3]["evaluations"], 32);
        assert!(generations[3]["mutation_factor"].as_f64().is_some());
        let last_evaluation = &lines[lines.len() - 2];
        assert_eq!(last_evaluation["event"], "evaluation");
        assert_eq!(last_evaluation["generation"], 3);
        assert_eq!(last_evaluation["index"], 7);
        assert_eq!(last_evaluation["x"].as_array().unwrap().len(), 30);
        assert_eq!(last_evaluation["objectives"].as_array().unwrap().len(), 2);
        assert!(last_evaluation["error"].is_null());
        // The evaluated children of the last generation are the ones in the stream.
        let child = &driver.runner().last_evaluated()[7];
        assert_eq!(
            last_evaluation["x"][0].as_f64().unwrap().to_bits(),
            child.x[0].to_bits()
        );
    }
}
