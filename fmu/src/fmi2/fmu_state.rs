//! The FMU state of `fmi2GetFMUstate`/`fmi2SetFMUstate`: the model's [`SimState`] plus what
//! the FMI layer owns (state machine, start time, parameters and inputs), and its
//! versioned byte format. A buffer is checked field by field on the way in, so a corrupt
//! one is an error, never undefined behaviour.

use super::machine::MachineState;
use crate::model::SimState;
use crate::model_description::{Causality, VARIABLES, VariableType};
use crate::variables::{SetPhase, VariableValues};

const MAGIC: &[u8; 8] = b"V5DOFMI2";
/// Version 2 added the stop time and the inputs-set flag; version 1 buffers (neither)
/// are still read.
const VERSION: u32 = 2;

/// Everything needed to resume an instance bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuState {
    pub machine: MachineState,
    pub start_time: f64,
    /// The stop time of fmi2SetupExperiment, when defined.
    pub stop_time: Option<f64>,
    /// Whether the parameters changed since the simulator was last initialized.
    pub needs_initialize: bool,
    /// Whether the master set an input since the last step.
    pub inputs_set: bool,
    pub values: VariableValues,
    pub simulation: SimState,
}

impl FmuState {
    /// Little-endian: magic, version, machine state, flag, start time, stop time (a
    /// defined flag, then the time, 0 when undefined), the inputs-set flag, then every
    /// parameter and input in value-reference order as (value reference, f64; a Boolean
    /// as 0 or 1), the two
    /// input derivatives, and the length-prefixed model state.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut bytes = MAGIC.to_vec();
        bytes.extend(VERSION.to_le_bytes());
        bytes.push(self.machine.to_byte());
        bytes.push(u8::from(self.needs_initialize));
        bytes.extend(self.start_time.to_le_bytes());
        bytes.push(u8::from(self.stop_time.is_some()));
        bytes.extend(self.stop_time.unwrap_or(0.0).to_le_bytes());
        bytes.push(u8::from(self.inputs_set));
        let settable: Vec<_> = VARIABLES
            .iter()
            .filter(|v| v.causality != Causality::Output)
            .collect();
        bytes.extend((settable.len() as u32).to_le_bytes());
        for variable in settable {
            let value = match variable.variable_type {
                VariableType::Real => self
                    .values
                    .get_real(&Default::default(), variable.value_reference),
                VariableType::Boolean => self
                    .values
                    .get_boolean(variable.value_reference)
                    .map(|flag| f64::from(u8::from(flag))),
                _ => self
                    .values
                    .get_integer(variable.value_reference)
                    .map(f64::from),
            }
            .expect("every settable variable of the table has an accessor");
            bytes.extend(variable.value_reference.to_le_bytes());
            bytes.extend(value.to_le_bytes());
        }
        bytes.extend(self.values.external.dz_p1.to_le_bytes());
        bytes.extend(self.values.external.dz_p2.to_le_bytes());
        let simulation = self.simulation.to_bytes();
        bytes.extend((simulation.len() as u64).to_le_bytes());
        bytes.extend(simulation);
        bytes
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<FmuState, String> {
        let mut reader = Reader { bytes, position: 0 };
        if reader.take(MAGIC.len())? != MAGIC {
            return Err(
                "it does not start with the Vehicle5Dof magic bytes; was it made by this FMU?"
                    .to_owned(),
            );
        }
        let version = reader.u32()?;
        if version != 1 && version != VERSION {
            return Err(format!(
                "format version {version}, this FMU reads versions 1 to {VERSION}"
            ));
        }
        let machine_byte = reader.u8()?;
        let machine = MachineState::from_byte(machine_byte)
            .ok_or(format!("{machine_byte} is not a machine state"))?;
        let needs_initialize = reader.flag()?;
        let start_time = reader.finite_f64("start time")?;
        let (stop_time, inputs_set) = if version >= 2 {
            (read_stop_time(&mut reader, start_time)?, reader.flag()?)
        } else {
            (None, false)
        };
        let values = read_values(&mut reader)?;
        let length = reader.u64()?;
        let length = usize::try_from(length)
            .map_err(|_| format!("model state length {length} is too large"))?;
        let simulation = SimState::from_bytes(reader.take(length)?).map_err(|e| e.to_string())?;
        if reader.position != bytes.len() {
            return Err(format!(
                "{} trailing bytes after the model state",
                bytes.len() - reader.position
            ));
        }
        Ok(FmuState {
            machine,
            start_time,
            stop_time,
            needs_initialize,
            inputs_set,
            values,
            simulation,
        })
    }
}

/// The stop time as fmi2SetupExperiment accepts it: finite and not before the start.
fn read_stop_time(reader: &mut Reader, start_time: f64) -> Result<Option<f64>, String> {
    let defined = reader.flag()?;
    let stop_time = reader.finite_f64("stop time")?;
    if !defined {
        return Ok(None);
    }
    if stop_time < start_time {
        return Err(format!(
            "stop time {stop_time} s lies before the start time {start_time} s"
        ));
    }
    Ok(Some(stop_time))
}

/// Reads the parameters and inputs through the same checked setters as `fmi2SetXXX`.
fn read_values(reader: &mut Reader) -> Result<VariableValues, String> {
    let settable: Vec<_> = VARIABLES
        .iter()
        .filter(|v| v.causality != Causality::Output)
        .collect();
    let count = reader.u32()? as usize;
    if count != settable.len() {
        return Err(format!(
            "{count} variables, this FMU has {}",
            settable.len()
        ));
    }
    let mut values = VariableValues::default();
    for variable in settable {
        let value_reference = reader.u32()?;
        if value_reference != variable.value_reference {
            return Err(format!(
                "value reference {value_reference} where {} ({}) belongs",
                variable.value_reference, variable.name
            ));
        }
        let value = reader.finite_f64(variable.name)?;
        let set = match variable.variable_type {
            VariableType::Real => {
                values.set_real(value_reference, value, SetPhase::BeforeInitializationEnd)
            }
            VariableType::Boolean if value == 0.0 || value == 1.0 => values.set_boolean(
                value_reference,
                value == 1.0,
                SetPhase::BeforeInitializationEnd,
            ),
            VariableType::Boolean => {
                return Err(format!("{} = {value} is not 0 or 1", variable.name));
            }
            _ => {
                if value.fract() != 0.0
                    || value < f64::from(i32::MIN)
                    || value > f64::from(i32::MAX)
                {
                    return Err(format!(
                        "{} = {value} is not a 32-bit integer",
                        variable.name
                    ));
                }
                values.set_integer(
                    value_reference,
                    value as i32,
                    SetPhase::BeforeInitializationEnd,
                )
            }
        };
        set.map_err(|e| e.to_string())?;
    }
    values.external.dz_p1 = reader.finite_f64("dz_p1")?;
    values.external.dz_p2 = reader.finite_f64("dz_p2")?;
    Ok(values)
}

struct Reader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, length: usize) -> Result<&'a [u8], String> {
        let end = self
            .position
            .checked_add(length)
            .filter(|end| *end <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "it ends after {} bytes, {} more were expected",
                    self.bytes.len(),
                    length
                )
            })?;
        let slice = &self.bytes[self.position..end];
        self.position = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self
            .take(N)?
            .try_into()
            .expect("take returns exactly N bytes"))
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }

    fn flag(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(format!("{other} is not a boolean flag")),
        }
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    fn finite_f64(&mut self, what: &str) -> Result<f64, String> {
        let value = f64::from_le_bytes(self.array()?);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(format!("{what} = {value} is not finite"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Parameters, Simulator};
    use crate::model_description::vr;

    fn sample_state() -> FmuState {
        let mut simulator = Simulator::new();
        simulator.initialize(&Parameters::default(), 0.0).unwrap();
        simulator.do_step(0.01, &Default::default()).unwrap();
        let mut values = VariableValues::default();
        values
            .set_real(vr::K_SS, 60_000.0, SetPhase::BeforeInitializationEnd)
            .unwrap();
        values
            .set_integer(vr::ROAD_SEED, 42, SetPhase::BeforeInitializationEnd)
            .unwrap();
        values.external.dz_p1 = 0.5;
        FmuState {
            machine: MachineState::StepComplete,
            start_time: 0.0,
            stop_time: Some(5.0),
            needs_initialize: false,
            inputs_set: true,
            values,
            simulation: simulator.state(),
        }
    }

    #[test]
    fn bytes_round_trip() {
        let state = sample_state();
        assert_eq!(FmuState::from_bytes(&state.to_bytes()), Ok(state));
    }

    #[test]
    fn every_truncation_and_every_flipped_structural_byte_is_an_error() {
        let bytes = sample_state().to_bytes();
        for length in 0..bytes.len() {
            assert!(
                FmuState::from_bytes(&bytes[..length]).is_err(),
                "truncated to {length}"
            );
        }
        // Skip the start and stop times (bytes 14..22, 23..31): flipping one yields
        // another valid time.
        for index in (0..14).chain([22]).chain(31..40) {
            let mut corrupt = bytes.clone();
            corrupt[index] ^= 0x5a;
            assert!(
                FmuState::from_bytes(&corrupt).is_err(),
                "byte {index} flipped"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(
            FmuState::from_bytes(&longer)
                .unwrap_err()
                .contains("trailing")
        );
    }

    #[test]
    fn an_out_of_bounds_parameter_in_the_buffer_is_refused() {
        let mut bytes = sample_state().to_bytes();
        // The first variable is k_ss: after the 32-byte header, the 4-byte count and its
        // 4-byte value reference.
        let value_offset = 8 + 4 + 1 + 1 + 8 + 1 + 8 + 1 + 4 + 4;
        bytes[value_offset..value_offset + 8].copy_from_slice(&1.0f64.to_le_bytes());
        let error = FmuState::from_bytes(&bytes).unwrap_err();
        assert!(
            error.contains("k_ss") && error.contains("[50000, 150000]"),
            "{error}"
        );
    }

    /// The buffer of format version 1 (before the stop time) with the same content.
    fn version_1_bytes(state: &FmuState) -> Vec<u8> {
        let mut bytes = state.to_bytes();
        bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
        bytes.drain(22..32);
        bytes
    }

    #[test]
    fn the_stop_time_round_trips_and_version_1_buffers_load_without_it_and_the_input_flag() {
        let state = sample_state();
        assert_eq!(state.stop_time, Some(5.0));
        let undefined = FmuState {
            stop_time: None,
            inputs_set: false,
            ..state.clone()
        };
        assert_eq!(
            FmuState::from_bytes(&undefined.to_bytes()),
            Ok(undefined.clone())
        );
        assert_eq!(
            FmuState::from_bytes(&version_1_bytes(&state)),
            Ok(undefined)
        );
        let mut bytes = state.to_bytes();
        bytes[8..12].copy_from_slice(&3u32.to_le_bytes());
        let error = FmuState::from_bytes(&bytes).unwrap_err();
        assert!(error.contains("versions 1 to 2"), "{error}");
    }

    #[test]
    fn a_stop_time_before_the_start_time_is_refused() {
        let state = FmuState {
            start_time: 2.0,
            stop_time: Some(1.0),
            ..sample_state()
        };
        let error = FmuState::from_bytes(&state.to_bytes()).unwrap_err();
        assert!(error.contains("before the start time"), "{error}");
    }
}
