//! The seat acceleration of one design over time, simulated on a thread of its own with
//! fresh FMU instances, so a request from the UI never slows the optimisation down.
//!
//! Only the newest waiting request is simulated: a user walking the front quickly wants
//! the design under the cursor, not every design passed on the way.

use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::{self, JoinHandle};

use mfde_tui::{ResponseRequest, Road, TimeResponse, UiEvent};

use mfde::experiment::pool::Settable;
use mfde::fmi::Fmu;
use mfde::paper::response::{self as paper_response, ResponseError};

/// The FMU output the Design panel plots.
pub const SEAT_ACCELERATION: &str = "acc_seat";

/// How to simulate a design the way the optimisation evaluates it.
#[derive(Clone, Debug)]
pub struct ResponseSetup {
    pub fmu: Fmu,
    /// The evaluation plan's fixed values (its road, e.g. `road_seed`), set before the
    /// design; the double bump replaces the road's parameters on top of them.
    pub base: Vec<(Settable, f64)>,
    /// FMU parameter names of the design variables, in the problem's order.
    pub variable_names: Vec<String>,
    /// The simulated interval `(start_time, stop_time)`, s: the optimisation's.
    pub interval: (f64, f64),
}

/// The road of the library's one response path for the UI's choice: the optimisation
/// road is the plan's own, the double bump the paper's.
fn road_of(road: Road) -> Option<paper_response::Road> {
    match road {
        Road::Optimisation => None,
        Road::DoubleBump => Some(paper_response::Road::DoubleBump),
    }
}

impl ResponseSetup {
    /// Simulates one design over `interval`, the seat acceleration every 1 ms.
    pub fn simulate(&self, variables: &[f64], road: Road) -> Result<TimeResponse, ResponseError> {
        let mut series = paper_response::simulate_design(
            &self.fmu,
            &self.base,
            &self.variable_names,
            variables,
            road_of(road),
            &[SEAT_ACCELERATION],
            self.interval,
        )?;
        Ok(TimeResponse {
            variables: variables.to_vec(),
            road,
            time: series.time,
            seat_acceleration: series.values.swap_remove(0),
        })
    }
}

/// Starts the response thread: it answers `requests` on `events` until either channel
/// closes. Without a setup (a benchmark problem) every request gets a notice instead.
pub fn spawn(
    setup: Option<ResponseSetup>,
    requests: Receiver<ResponseRequest>,
    events: SyncSender<UiEvent>,
) -> std::io::Result<JoinHandle<()>> {
    thread::Builder::new()
        .name("mfde-response".into())
        .spawn(move || serve(setup.as_ref(), &requests, &events))
}

fn serve(
    setup: Option<&ResponseSetup>,
    requests: &Receiver<ResponseRequest>,
    events: &SyncSender<UiEvent>,
) {
    while let Ok(first) = requests.recv() {
        let request = requests.try_iter().last().unwrap_or(first);
        let event = match setup {
            None => UiEvent::Notice(
                "time responses need an FMU problem; this run has no FMU".to_owned(),
            ),
            Some(setup) => match setup.simulate(&request.variables, request.road) {
                Ok(response) => UiEvent::Response(response),
                Err(error) => UiEvent::Notice(format!(
                    "cannot simulate the design on the {}: {error}",
                    request.road.title()
                )),
            },
        };
        if events.send(event).is_err() {
            return;
        }
    }
}
