//! One FMU instance: the model, its variable values, its logger and its place in the
//! state machine. Every FMI operation is a safe method here; `exports` only turns C
//! arguments into Rust ones and statuses back.

use super::fmu_state::FmuState;
use super::logging::{LOG_CALLS, LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_FATAL, Logger};
use super::machine::{FmiFunction, MachineState};
use super::types::{FMI2_FALSE, fmi2Boolean, fmi2Status};
use crate::model::{ModelError, Outputs, Simulator};
use crate::variables::{SetPhase, VariableError, VariableValues, is_real_input, is_real_output};

/// Why an FMI call failed. [`FmiError::StatusNotAvailable`] is a discard; the rest are
/// errors that move the instance to the `error` state, as the standard requires.
#[derive(Debug, thiserror::Error)]
pub enum FmiError {
    #[error("illegal call sequence: not allowed in state {state} (allowed in: {allowed})")]
    IllegalCall {
        state: &'static str,
        allowed: String,
    },
    #[error(
        "no {variable_type} variable has value reference {value_reference}: Vehicle5Dof has none"
    )]
    NoVariablesOfType {
        variable_type: &'static str,
        value_reference: u32,
    },
    #[error("argument {0} must not be NULL")]
    NullArgument(&'static str),
    #[error(transparent)]
    Variable(#[from] VariableError),
    #[error("the model refused: {0}")]
    Model(#[from] ModelError),
    #[error(
        "tolerance = {0} must be a finite number >= 0 when toleranceDefined = fmi2True \
         (it does not change the results: the model's discretisation is exact); give such a \
         tolerance or pass toleranceDefined = fmi2False"
    )]
    InvalidTolerance(f64),
    #[error("startTime = {0} s must be a finite number")]
    NonFiniteStartTime(f64),
    #[error(
        "stopTime = {stop_time} s must be a finite time at or after startTime = {start_time} s; \
         give such a stopTime or pass stopTimeDefined = fmi2False"
    )]
    InvalidStopTime { start_time: f64, stop_time: f64 },
    #[error(
        "the step to t = {end} s passes stopTime = {stop_time} s set in fmi2SetupExperiment; \
         end the last step at stopTime, or set a later stopTime after fmi2Reset"
    )]
    PastStopTime { end: f64, stop_time: f64 },
    #[error("communicationStepSize = {0} s must be positive and finite")]
    NonPositiveStep(f64),
    #[error(
        "currentCommunicationPoint = {given} s is not the FMU time {expected} s; \
         step from the time the last step ended (or call fmi2SetFMUstate first)"
    )]
    CommunicationPoint { given: f64, expected: f64 },
    #[error(
        "injected fault: fault_time = {fault_time} s lies before the step's end {end} s; set fault_time < 0 to disable"
    )]
    InjectedFault { fault_time: f64, end: f64 },
    #[error("this is a Model Exchange function; Vehicle5Dof supports only Co-Simulation")]
    ModelExchangeOnly,
    #[error("{0}")]
    NotProvided(&'static str),
    #[error("input derivative order {0} is not supported: only order 1 (canInterpolateInputs)")]
    UnsupportedDerivativeOrder(i32),
    #[error("{0}")]
    LogCategory(String),
    #[error("{0}")]
    StatusNotAvailable(&'static str),
    #[error("status kind {0} is not one this function reports; see fmi2StatusKind")]
    WrongStatusKind(i32),
    #[error("the FMU state buffer is invalid: {0}")]
    CorruptState(String),
    #[error(
        "the buffer holds {given} bytes, the FMU state needs {needed}; ask fmi2SerializedFMUstateSize"
    )]
    BufferSize { given: usize, needed: usize },
}

impl FmiError {
    pub fn status(&self) -> fmi2Status {
        match self {
            FmiError::StatusNotAvailable(_) => fmi2Status::fmi2Discard,
            _ => fmi2Status::fmi2Error,
        }
    }
}

pub struct Instance {
    logger: Logger,
    machine: MachineState,
    start_time: f64,
    /// The stop time of fmi2SetupExperiment, when defined: no step may end after it.
    stop_time: Option<f64>,
    needs_initialize: bool,
    /// Whether the master set an input since the last step (or before it): the outputs
    /// that follow from the inputs at the current time then show the new values.
    inputs_set: bool,
    values: VariableValues,
    simulator: Simulator,
}

/// Relative tolerance on `currentCommunicationPoint`: the master's time and the FMU's
/// are sums of the same steps in possibly different orders.
const TIME_TOLERANCE: f64 = 1e-9;

/// Whether `given` is `expected` up to [`TIME_TOLERANCE`]; written so that a NaN is never
/// within it.
fn within_tolerance(given: f64, expected: f64) -> bool {
    (given - expected).abs() <= TIME_TOLERANCE * expected.abs().max(1.0)
}

impl Instance {
    pub fn new(logger: Logger) -> Instance {
        Instance {
            logger,
            machine: MachineState::Instantiated,
            start_time: 0.0,
            stop_time: None,
            needs_initialize: true,
            inputs_set: false,
            values: VariableValues::default(),
            simulator: Simulator::new(),
        }
    }

    /// Runs one FMI function: checks the state machine, runs `body`, logs a failure under
    /// the function's name and moves to `error` when the standard says so.
    pub fn call(
        &mut self,
        function: FmiFunction,
        body: impl FnOnce(&mut Instance) -> Result<(), FmiError>,
    ) -> fmi2Status {
        self.logger
            .log(fmi2Status::fmi2OK, LOG_CALLS, function.name);
        let result = if function.allowed.contains(self.machine) {
            body(self)
        } else {
            Err(FmiError::IllegalCall {
                state: self.machine.name(),
                allowed: function.allowed.names(),
            })
        };
        match result {
            Ok(()) => fmi2Status::fmi2OK,
            Err(error) => {
                let status = error.status();
                let category = if status == fmi2Status::fmi2Discard {
                    LOG_STATUS_DISCARD
                } else {
                    LOG_STATUS_ERROR
                };
                self.logger
                    .log(status, category, &format!("{}: {error}", function.name));
                if status == fmi2Status::fmi2Error && self.machine != MachineState::Fatal {
                    self.machine = MachineState::Error;
                }
                status
            }
        }
    }

    /// After a panic was caught: nothing but fmi2FreeInstance is allowed any more.
    pub fn enter_fatal(&mut self, function: FmiFunction, panic_message: &str) {
        self.machine = MachineState::Fatal;
        let message = format!(
            "{}: internal error, the instance is unusable (free it): {panic_message}",
            function.name
        );
        self.logger
            .log(fmi2Status::fmi2Fatal, LOG_STATUS_FATAL, &message);
    }

    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[String],
    ) -> Result<(), FmiError> {
        self.logger
            .set_debug_logging(logging_on, categories)
            .map_err(FmiError::LogCategory)
    }

    /// `tolerance` is `None` when toleranceDefined is false, `stop_time` when
    /// stopTimeDefined is. A defined tolerance must be finite and >= 0 but changes
    /// nothing: the exact discretisation has no error to control (MODEL.md §4).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
        if let Some(tolerance) = tolerance {
            // Written so that a NaN tolerance is refused too.
            if !(tolerance.is_finite() && tolerance >= 0.0) {
                return Err(FmiError::InvalidTolerance(tolerance));
            }
        }
        if !start_time.is_finite() {
            return Err(FmiError::Model(ModelError(format!(
                "startTime = {start_time} must be finite"
            ))));
        }
        if let Some(stop_time) = stop_time {
            // Written so that a NaN stop time is refused too.
            if !(stop_time.is_finite() && stop_time >= start_time) {
                return Err(FmiError::InvalidStopTime {
                    start_time,
                    stop_time,
                });
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.needs_initialize = true;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.machine = MachineState::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.ensure_initialized()?;
        self.machine = MachineState::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.machine = MachineState::Terminated;
        Ok(())
    }

    /// Back to `instantiated` with the start values and the outputs of a fresh instance.
    /// The simulator keeps its cached road and discretisations, reused when the
    /// parameters allow.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.simulator.reset()?;
        self.machine = MachineState::Instantiated;
        self.start_time = 0.0;
        self.stop_time = None;
        self.needs_initialize = true;
        self.inputs_set = false;
        self.values = VariableValues::default();
        Ok(())
    }

    fn ensure_initialized(&mut self) -> Result<(), FmiError> {
        if self.needs_initialize {
            self.simulator
                .initialize(&self.values.parameters, self.start_time)?;
            self.needs_initialize = false;
        }
        Ok(())
    }

    fn set_phase(&self) -> SetPhase {
        match self.machine {
            MachineState::Instantiated | MachineState::InitializationMode => {
                SetPhase::BeforeInitializationEnd
            }
            _ => SetPhase::AfterInitialization,
        }
    }

    pub fn get_real(
        &mut self,
        value_references: &[u32],
        values: &mut [f64],
    ) -> Result<(), FmiError> {
        // Parameters and inputs are read as set; only outputs need the model, which in
        // initialization mode is initialised with the values set so far.
        let reads_an_output = value_references.iter().any(|&r| is_real_output(r));
        if reads_an_output && self.machine == MachineState::InitializationMode {
            self.ensure_initialized()?;
        }
        let outputs = if !reads_an_output {
            Outputs::default()
        } else if self.inputs_set {
            self.simulator.outputs_with_input(&self.values.external)
        } else {
            self.simulator.outputs()
        };
        for (value, &value_reference) in values.iter_mut().zip(value_references) {
            *value = self.values.get_real(&outputs, value_reference)?;
        }
        Ok(())
    }

    pub fn get_integer(
        &mut self,
        value_references: &[u32],
        values: &mut [i32],
    ) -> Result<(), FmiError> {
        for (value, &value_reference) in values.iter_mut().zip(value_references) {
            *value = self.values.get_integer(value_reference)?;
        }
        Ok(())
    }

    /// Sets Real variables in order; the first refused one stops the call.
    pub fn set_real(&mut self, value_references: &[u32], values: &[f64]) -> Result<(), FmiError> {
        let phase = self.set_phase();
        for (&value, &value_reference) in values.iter().zip(value_references) {
            self.values.set_real(value_reference, value, phase)?;
            self.needs_initialize |= phase == SetPhase::BeforeInitializationEnd;
            self.inputs_set |= is_real_input(value_reference);
        }
        Ok(())
    }

    pub fn set_integer(
        &mut self,
        value_references: &[u32],
        values: &[i32],
    ) -> Result<(), FmiError> {
        let phase = self.set_phase();
        for (&value, &value_reference) in values.iter().zip(value_references) {
            self.values.set_integer(value_reference, value, phase)?;
            self.needs_initialize = true;
        }
        Ok(())
    }

    pub fn get_boolean(
        &mut self,
        value_references: &[u32],
        values: &mut [fmi2Boolean],
    ) -> Result<(), FmiError> {
        for (value, &value_reference) in values.iter_mut().zip(value_references) {
            *value = fmi2Boolean::from(self.values.get_boolean(value_reference)?);
        }
        Ok(())
    }

    /// Sets Boolean variables in order; any non-zero value is `fmi2True`.
    pub fn set_boolean(
        &mut self,
        value_references: &[u32],
        values: &[fmi2Boolean],
    ) -> Result<(), FmiError> {
        let phase = self.set_phase();
        for (&value, &value_reference) in values.iter().zip(value_references) {
            self.values
                .set_boolean(value_reference, value != FMI2_FALSE, phase)?;
            self.needs_initialize = true;
        }
        Ok(())
    }

    pub fn set_real_input_derivatives(
        &mut self,
        value_references: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), FmiError> {
        for ((&value_reference, &order), &value) in value_references.iter().zip(orders).zip(values)
        {
            if order != 1 {
                return Err(FmiError::UnsupportedDerivativeOrder(order));
            }
            self.values.set_input_derivative(value_reference, value)?;
        }
        Ok(())
    }

    pub fn do_step(
        &mut self,
        current_communication_point: f64,
        step_size: f64,
    ) -> Result<(), FmiError> {
        if !(step_size > 0.0 && step_size.is_finite()) {
            return Err(FmiError::NonPositiveStep(step_size));
        }
        let time = self.simulator.time();
        if !within_tolerance(current_communication_point, time) {
            return Err(FmiError::CommunicationPoint {
                given: current_communication_point,
                expected: time,
            });
        }
        // The step starts at the master's time, not the FMU's: a master passing exact
        // communication points (k h) then stays on the internal grid in any run length.
        let end = current_communication_point + step_size;
        if let Some(stop_time) = self.stop_time
            && end > stop_time
            && !within_tolerance(end, stop_time)
        {
            return Err(FmiError::PastStopTime { end, stop_time });
        }
        let fault_time = self.values.fault_time;
        if fault_time >= 0.0 && end > fault_time {
            return Err(FmiError::InjectedFault { fault_time, end });
        }
        self.simulator.step_from(
            current_communication_point,
            step_size,
            &self.values.external,
        )?;
        self.inputs_set = false;
        Ok(())
    }

    pub fn last_successful_time(&self) -> f64 {
        self.simulator.time()
    }

    pub fn fmu_state(&self) -> FmuState {
        FmuState {
            machine: self.machine,
            start_time: self.start_time,
            stop_time: self.stop_time,
            needs_initialize: self.needs_initialize,
            inputs_set: self.inputs_set,
            values: self.values.clone(),
            simulation: self.simulator.state(),
        }
    }

    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), FmiError> {
        self.simulator.set_state(&state.simulation)?;
        self.machine = state.machine;
        self.start_time = state.start_time;
        self.stop_time = state.stop_time;
        self.needs_initialize = state.needs_initialize;
        self.inputs_set = state.inputs_set;
        self.values = state.values.clone();
        Ok(())
    }
}
