//! The seat acceleration of one design over time, simulated on a thread of its own with
//! fresh FMU instances, so a request from the UI never slows the optimisation down.
//!
//! Only the newest waiting request is simulated: a user walking the front quickly wants
//! the design under the cursor, not every design passed on the way.

use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::{self, JoinHandle};

use mfde_tui::{ResponseRequest, Road, TimeResponse, UiEvent};

use mfde::fmi::Fmu;
use mfde::fmi::model_description::Value;
use mfde::fmi::simulation::{SimulationError, SimulationSettings, simulate};

/// The FMU output the Design panel plots.
pub const SEAT_ACCELERATION: &str = "acc_seat";
/// Output interval of a response, s.
pub const OUTPUT_INTERVAL: f64 = 1e-3;

/// How to simulate a design the way the optimisation evaluates it.
#[derive(Clone, Debug)]
pub struct ResponseSetup {
    pub fmu: Fmu,
    /// Start values of the optimisation road and model (e.g. `road_seed`), set before the
    /// design; the double bump overrides the road on top of them.
    pub road_start_values: Vec<(String, Value)>,
    /// FMU parameter names of the design variables, in the problem's order.
    pub variable_names: Vec<String>,
    /// End of the simulated interval (from 0), s: the optimisation's horizon.
    pub stop_time: f64,
}

impl ResponseSetup {
    /// The start values for `variables` on `road`: the optimisation road's own, then for
    /// the double bump `road_type = 1, v_0 = 10, a = 0` (MODEL.md §2.2), then the design.
    pub fn start_values(&self, variables: &[f64], road: Road) -> Vec<(String, Value)> {
        let mut values = self.road_start_values.clone();
        if road == Road::DoubleBump {
            values.extend([
                ("road_type".to_owned(), Value::Integer(1)),
                ("v_0".to_owned(), Value::Real(10.0)),
                ("a".to_owned(), Value::Real(0.0)),
            ]);
        }
        values.extend(
            self.variable_names
                .iter()
                .cloned()
                .zip(variables.iter().map(|&v| Value::Real(v))),
        );
        values
    }

    /// Simulates one design up to `stop_time` with outputs every [`OUTPUT_INTERVAL`].
    pub fn simulate(&self, variables: &[f64], road: Road) -> Result<TimeResponse, SimulationError> {
        let settings = SimulationSettings {
            start_time: Some(0.0),
            stop_time: Some(self.stop_time),
            output_interval: Some(OUTPUT_INTERVAL),
            start_values: self.start_values(variables, road),
            output_variables: Some(vec![SEAT_ACCELERATION.to_owned()]),
            ..SimulationSettings::default()
        };
        let result = simulate(&self.fmu, &settings)?;
        let seat_acceleration = result.column(SEAT_ACCELERATION).ok_or_else(|| {
            SimulationError::Settings(format!(
                "the FMU recorded no `{SEAT_ACCELERATION}`; use an FMU with the docs/MODEL.md §4 outputs"
            ))
        })?;
        Ok(TimeResponse {
            variables: variables.to_vec(),
            road,
            time: result.time,
            seat_acceleration,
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
