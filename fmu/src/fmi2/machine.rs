//! The Co-Simulation state machine of FMI 2.0 (section 4.2.4): the states an instance can
//! be in and, for each function, the states in which the standard allows calling it.

/// The state of one instance. `stepInProgress`, `stepFailed` and `stepCanceled` are never
/// entered: steps are synchronous and never return fmi2Discard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    Fatal,
}

const ALL_STATES: [MachineState; 6] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::Terminated,
    MachineState::Error,
    MachineState::Fatal,
];

impl MachineState {
    /// The name the standard uses for this state.
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The byte used for this state in a serialized FMU state.
    pub fn to_byte(self) -> u8 {
        self as u8
    }

    /// The state of a serialized FMU state; `fatal` is never a state to resume from.
    pub fn from_byte(byte: u8) -> Option<MachineState> {
        ALL_STATES
            .into_iter()
            .find(|state| state.to_byte() == byte && *state != MachineState::Fatal)
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateMask(u8);

use MachineState::{
    Error as E, InitializationMode as IM, Instantiated as I, StepComplete as SC, Terminated as T,
};

const fn mask(states: &[MachineState]) -> StateMask {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i].bit();
        i += 1;
    }
    StateMask(bits)
}

impl StateMask {
    pub fn contains(self, state: MachineState) -> bool {
        self.0 & state.bit() != 0
    }

    /// The names of the states in the mask, for messages.
    pub fn names(self) -> String {
        let names: Vec<&str> = ALL_STATES
            .into_iter()
            .filter(|s| self.contains(*s))
            .map(MachineState::name)
            .collect();
        if names.is_empty() {
            "no state of this FMU".to_owned()
        } else {
            names.join(", ")
        }
    }
}

/// An FMI function as the state machine sees it: its name and where it may be called.
#[derive(Clone, Copy, Debug)]
pub struct FmiFunction {
    pub name: &'static str,
    pub allowed: StateMask,
}

const fn function(name: &'static str, allowed: StateMask) -> FmiFunction {
    FmiFunction { name, allowed }
}

const ANY_LIVE: StateMask = mask(&[I, IM, SC, T, E]);
const BEFORE_STEPPING: StateMask = mask(&[I, IM, SC]);
const READABLE: StateMask = mask(&[IM, SC, T, E]);
const STATUS: StateMask = mask(&[SC, T]);
/// Model Exchange functions are accepted in every live state and answered with an
/// error that says why, rather than with an "illegal call sequence".
const MODEL_EXCHANGE: StateMask = ANY_LIVE;

pub const SET_DEBUG_LOGGING: FmiFunction = function("fmi2SetDebugLogging", ANY_LIVE);
pub const SETUP_EXPERIMENT: FmiFunction = function("fmi2SetupExperiment", mask(&[I]));
pub const ENTER_INITIALIZATION_MODE: FmiFunction =
    function("fmi2EnterInitializationMode", mask(&[I]));
pub const EXIT_INITIALIZATION_MODE: FmiFunction =
    function("fmi2ExitInitializationMode", mask(&[IM]));
pub const TERMINATE: FmiFunction = function("fmi2Terminate", mask(&[SC]));
pub const RESET: FmiFunction = function("fmi2Reset", ANY_LIVE);
pub const GET_REAL: FmiFunction = function("fmi2GetReal", READABLE);
pub const GET_INTEGER: FmiFunction = function("fmi2GetInteger", READABLE);
pub const GET_BOOLEAN: FmiFunction = function("fmi2GetBoolean", READABLE);
pub const GET_STRING: FmiFunction = function("fmi2GetString", READABLE);
pub const SET_REAL: FmiFunction = function("fmi2SetReal", BEFORE_STEPPING);
pub const SET_INTEGER: FmiFunction = function("fmi2SetInteger", BEFORE_STEPPING);
pub const SET_BOOLEAN: FmiFunction = function("fmi2SetBoolean", BEFORE_STEPPING);
pub const SET_STRING: FmiFunction = function("fmi2SetString", BEFORE_STEPPING);
pub const GET_FMU_STATE: FmiFunction = function("fmi2GetFMUstate", ANY_LIVE);
pub const SET_FMU_STATE: FmiFunction = function("fmi2SetFMUstate", ANY_LIVE);
pub const FREE_FMU_STATE: FmiFunction = function("fmi2FreeFMUstate", ANY_LIVE);
pub const SERIALIZED_FMU_STATE_SIZE: FmiFunction = function("fmi2SerializedFMUstateSize", ANY_LIVE);
pub const SERIALIZE_FMU_STATE: FmiFunction = function("fmi2SerializeFMUstate", ANY_LIVE);
pub const DESERIALIZE_FMU_STATE: FmiFunction = function("fmi2DeSerializeFMUstate", ANY_LIVE);
pub const GET_DIRECTIONAL_DERIVATIVE: FmiFunction =
    function("fmi2GetDirectionalDerivative", READABLE);
pub const SET_REAL_INPUT_DERIVATIVES: FmiFunction =
    function("fmi2SetRealInputDerivatives", BEFORE_STEPPING);
pub const GET_REAL_OUTPUT_DERIVATIVES: FmiFunction =
    function("fmi2GetRealOutputDerivatives", mask(&[SC, T, E]));
pub const DO_STEP: FmiFunction = function("fmi2DoStep", mask(&[SC]));
/// Only allowed in stepInProgress, which this FMU never enters.
pub const CANCEL_STEP: FmiFunction = function("fmi2CancelStep", mask(&[]));
pub const GET_STATUS: FmiFunction = function("fmi2GetStatus", STATUS);
pub const GET_REAL_STATUS: FmiFunction = function("fmi2GetRealStatus", STATUS);
pub const GET_INTEGER_STATUS: FmiFunction = function("fmi2GetIntegerStatus", STATUS);
pub const GET_BOOLEAN_STATUS: FmiFunction = function("fmi2GetBooleanStatus", STATUS);
pub const GET_STRING_STATUS: FmiFunction = function("fmi2GetStringStatus", STATUS);
pub const ENTER_EVENT_MODE: FmiFunction = function("fmi2EnterEventMode", MODEL_EXCHANGE);
pub const NEW_DISCRETE_STATES: FmiFunction = function("fmi2NewDiscreteStates", MODEL_EXCHANGE);
pub const ENTER_CONTINUOUS_TIME_MODE: FmiFunction =
    function("fmi2EnterContinuousTimeMode", MODEL_EXCHANGE);
pub const COMPLETED_INTEGRATOR_STEP: FmiFunction =
    function("fmi2CompletedIntegratorStep", MODEL_EXCHANGE);
pub const SET_TIME: FmiFunction = function("fmi2SetTime", MODEL_EXCHANGE);
pub const SET_CONTINUOUS_STATES: FmiFunction = function("fmi2SetContinuousStates", MODEL_EXCHANGE);
pub const GET_DERIVATIVES: FmiFunction = function("fmi2GetDerivatives", MODEL_EXCHANGE);
pub const GET_EVENT_INDICATORS: FmiFunction = function("fmi2GetEventIndicators", MODEL_EXCHANGE);
pub const GET_CONTINUOUS_STATES: FmiFunction = function("fmi2GetContinuousStates", MODEL_EXCHANGE);
pub const GET_NOMINALS_OF_CONTINUOUS_STATES: FmiFunction =
    function("fmi2GetNominalsOfContinuousStates", MODEL_EXCHANGE);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_is_allowed_only_in_step_complete() {
        for state in ALL_STATES {
            assert_eq!(
                DO_STEP.allowed.contains(state),
                state == SC,
                "{}",
                state.name()
            );
        }
        assert_eq!(DO_STEP.allowed.names(), "stepComplete");
    }

    #[test]
    fn fixed_parameters_phase_and_reads_follow_the_standard() {
        assert!(SET_REAL.allowed.contains(I) && !SET_REAL.allowed.contains(T));
        assert!(!GET_REAL.allowed.contains(I) && GET_REAL.allowed.contains(E));
        assert!(!CANCEL_STEP.allowed.contains(SC));
        assert!(!RESET.allowed.contains(MachineState::Fatal));
    }

    #[test]
    fn state_bytes_round_trip_and_fatal_is_refused() {
        for state in ALL_STATES.into_iter().filter(|s| *s != MachineState::Fatal) {
            assert_eq!(MachineState::from_byte(state.to_byte()), Some(state));
        }
        assert_eq!(MachineState::from_byte(MachineState::Fatal.to_byte()), None);
        assert_eq!(MachineState::from_byte(200), None);
    }
}
