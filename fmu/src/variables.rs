//! Safe get/set by value reference between the FMI variable table and the model's
//! [`Parameters`], [`ExternalRoad`] and [`Outputs`]. Every set is checked against the
//! bounds and causality of the model description, and every refusal names the variable.

use crate::model::{ExternalRoad, Outputs, Parameters, RoadType};
use crate::model_description::{Causality, Variable, VariableType, find, vr};

/// Why a get or set by value reference was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VariableError {
    #[error(
        "no {variable_type:?} variable has value reference {value_reference}; see modelDescription.xml"
    )]
    UnknownReference {
        value_reference: u32,
        variable_type: VariableType,
    },
    #[error("{name} = {value} is not a finite number; give a finite value")]
    NotFinite { name: &'static str, value: f64 },
    #[error("{name} = {value} is outside its bounds [{min}, {max}]; choose a value within them")]
    OutOfBounds {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("{name} = {value} is not an item of its enumeration (allowed: {allowed})")]
    NotAnItem {
        name: &'static str,
        value: i32,
        allowed: String,
    },
    #[error("{name} is an output and cannot be set")]
    OutputNotSettable { name: &'static str },
    #[error(
        "{name} is a fixed parameter and cannot be set after initialization; set it before fmi2ExitInitializationMode, or call fmi2Reset"
    )]
    FixedAfterInitialization { name: &'static str },
}

/// Whether `value_reference` names a Real output (read from the model's [`Outputs`]).
pub fn is_real_output(value_reference: u32) -> bool {
    find(value_reference, VariableType::Real).is_some_and(|v| v.causality == Causality::Output)
}

/// Whether `value_reference` names a Real input.
pub fn is_real_input(value_reference: u32) -> bool {
    find(value_reference, VariableType::Real).is_some_and(|v| v.causality == Causality::Input)
}

/// When a set happens: fixed parameters may be set only until initialization ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetPhase {
    BeforeInitializationEnd,
    AfterInitialization,
}

/// The settable values of one FMU instance: the model parameters, the FMI-only
/// fault-injection time and the external road inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableValues {
    pub parameters: Parameters,
    /// A communication step ending after this time fails (negative: never), s.
    pub fault_time: f64,
    pub external: ExternalRoad,
}

impl Default for VariableValues {
    /// The start values of the model description.
    fn default() -> Self {
        let start = |value_reference| {
            find(value_reference, VariableType::Real)
                .and_then(|variable| variable.start)
                .expect("the model description gives every Real input and parameter a start value")
        };
        VariableValues {
            parameters: Parameters::default(),
            fault_time: start(vr::FAULT_TIME),
            external: ExternalRoad {
                z_p1: start(vr::Z_P1_IN),
                z_p2: start(vr::Z_P2_IN),
                dz_p1: 0.0,
                dz_p2: 0.0,
            },
        }
    }
}

/// The one list of Real parameters and inputs and where each lives; it expands into the
/// read and the write accessors so that they cannot disagree.
macro_rules! real_slots {
    ($($reference:ident => $($field:ident).+),+ $(,)?) => {
        impl VariableValues {
            fn real_slot(&self, value_reference: u32) -> Option<f64> {
                match value_reference {
                    $(vr::$reference => Some(self.$($field).+),)+
                    _ => None,
                }
            }

            fn real_slot_mut(&mut self, value_reference: u32) -> Option<&mut f64> {
                match value_reference {
                    $(vr::$reference => Some(&mut self.$($field).+),)+
                    _ => None,
                }
            }
        }
    };
}

real_slots!(
    K_SS => parameters.k_ss, C_SS => parameters.c_ss, K_S1 => parameters.k_s1,
    C_S1 => parameters.c_s1, K_S2 => parameters.k_s2, C_S2 => parameters.c_s2,
    R => parameters.r, M_1 => parameters.m_1, M_2 => parameters.m_2,
    M_C => parameters.m_c, M_S => parameters.m_s, I_S => parameters.i_s,
    K_P1 => parameters.k_p1, K_P2 => parameters.k_p2, L_1 => parameters.l_1,
    L_2 => parameters.l_2, N_C => parameters.n_c, N_0 => parameters.n_0,
    G_Q => parameters.g_q, V_0 => parameters.v_0, A => parameters.a,
    ROAD_DX => parameters.road_dx, BUMP_HEIGHT => parameters.bump_height,
    BUMP_LENGTH => parameters.bump_length, BUMP_START => parameters.bump_start,
    BUMP_SPACING => parameters.bump_spacing, H_INTERNAL => parameters.h_internal,
    FAULT_TIME => fault_time, Z_P1_IN => external.z_p1, Z_P2_IN => external.z_p2,
);

impl VariableValues {
    /// The value of a Real variable: a parameter, an input, or an output read from `outputs`.
    pub fn get_real(&self, outputs: &Outputs, value_reference: u32) -> Result<f64, VariableError> {
        let unknown = || VariableError::UnknownReference {
            value_reference,
            variable_type: VariableType::Real,
        };
        let variable = find(value_reference, VariableType::Real).ok_or_else(unknown)?;
        match variable.causality {
            Causality::Output => output(outputs, value_reference).ok_or_else(unknown),
            Causality::Parameter | Causality::Input => {
                self.real_slot(value_reference).ok_or_else(unknown)
            }
        }
    }

    /// Sets a Real parameter or input after checking finiteness, bounds and causality.
    /// Setting an input value clears its derivative: a new value without a derivative is
    /// held constant over the next step.
    pub fn set_real(
        &mut self,
        value_reference: u32,
        value: f64,
        phase: SetPhase,
    ) -> Result<(), VariableError> {
        let variable = settable(value_reference, VariableType::Real, phase)?;
        check_real_bounds(variable, value)?;
        match value_reference {
            vr::Z_P1_IN => self.external.dz_p1 = 0.0,
            vr::Z_P2_IN => self.external.dz_p2 = 0.0,
            _ => {}
        }
        let slot = self
            .real_slot_mut(value_reference)
            .ok_or(VariableError::UnknownReference {
                value_reference,
                variable_type: VariableType::Real,
            })?;
        *slot = value;
        Ok(())
    }

    /// Sets the first time derivative of a Real input (`fmi2SetRealInputDerivatives`).
    pub fn set_input_derivative(
        &mut self,
        value_reference: u32,
        derivative: f64,
    ) -> Result<(), VariableError> {
        let unknown = VariableError::UnknownReference {
            value_reference,
            variable_type: VariableType::Real,
        };
        let variable = find(value_reference, VariableType::Real).ok_or(unknown.clone())?;
        if !derivative.is_finite() {
            return Err(VariableError::NotFinite {
                name: variable.name,
                value: derivative,
            });
        }
        match value_reference {
            vr::Z_P1_IN => self.external.dz_p1 = derivative,
            vr::Z_P2_IN => self.external.dz_p2 = derivative,
            _ => return Err(unknown),
        }
        Ok(())
    }

    /// The value of an Integer or Enumeration variable (both travel as `fmi2Integer`).
    pub fn get_integer(&self, value_reference: u32) -> Result<i32, VariableError> {
        match value_reference {
            vr::ROAD_TYPE => Ok(self.parameters.road_type as i32),
            vr::ROAD_SEED => Ok(self.parameters.road_seed),
            _ => Err(unknown_integer(value_reference)),
        }
    }

    /// Sets an Integer or Enumeration parameter; an enumeration must be one of its items.
    pub fn set_integer(
        &mut self,
        value_reference: u32,
        value: i32,
        phase: SetPhase,
    ) -> Result<(), VariableError> {
        let variable = integer_variable(value_reference)?;
        settable(value_reference, variable.variable_type, phase)?;
        match value_reference {
            vr::ROAD_TYPE => self.parameters.road_type = road_type(variable, value)?,
            vr::ROAD_SEED => self.parameters.road_seed = value,
            _ => return Err(unknown_integer(value_reference)),
        }
        Ok(())
    }
}

impl VariableValues {
    /// The value of a Boolean variable.
    pub fn get_boolean(&self, value_reference: u32) -> Result<bool, VariableError> {
        match value_reference {
            vr::ISO_WEIGHTING => Ok(self.parameters.iso_weighting),
            _ => Err(unknown_boolean(value_reference)),
        }
    }

    /// Sets a Boolean parameter.
    pub fn set_boolean(
        &mut self,
        value_reference: u32,
        value: bool,
        phase: SetPhase,
    ) -> Result<(), VariableError> {
        settable(value_reference, VariableType::Boolean, phase)?;
        match value_reference {
            vr::ISO_WEIGHTING => self.parameters.iso_weighting = value,
            _ => return Err(unknown_boolean(value_reference)),
        }
        Ok(())
    }
}

fn unknown_boolean(value_reference: u32) -> VariableError {
    VariableError::UnknownReference {
        value_reference,
        variable_type: VariableType::Boolean,
    }
}

/// Integer and Enumeration variables both travel as `fmi2Integer`.
fn integer_variable(value_reference: u32) -> Result<&'static Variable, VariableError> {
    find(value_reference, VariableType::Integer)
        .or_else(|| find(value_reference, VariableType::Enumeration))
        .ok_or(unknown_integer(value_reference))
}

fn unknown_integer(value_reference: u32) -> VariableError {
    VariableError::UnknownReference {
        value_reference,
        variable_type: VariableType::Integer,
    }
}

fn settable(
    value_reference: u32,
    variable_type: VariableType,
    phase: SetPhase,
) -> Result<&'static Variable, VariableError> {
    let variable = find(value_reference, variable_type).ok_or(VariableError::UnknownReference {
        value_reference,
        variable_type,
    })?;
    match (variable.causality, phase) {
        (Causality::Output, _) => Err(VariableError::OutputNotSettable {
            name: variable.name,
        }),
        (Causality::Parameter, SetPhase::AfterInitialization) => {
            Err(VariableError::FixedAfterInitialization {
                name: variable.name,
            })
        }
        _ => Ok(variable),
    }
}

fn check_real_bounds(variable: &Variable, value: f64) -> Result<(), VariableError> {
    if !value.is_finite() {
        return Err(VariableError::NotFinite {
            name: variable.name,
            value,
        });
    }
    let min = variable.min.unwrap_or(f64::NEG_INFINITY);
    let max = variable.max.unwrap_or(f64::INFINITY);
    if value < min || value > max {
        return Err(VariableError::OutOfBounds {
            name: variable.name,
            value,
            min,
            max,
        });
    }
    Ok(())
}

fn road_type(variable: &Variable, value: i32) -> Result<RoadType, VariableError> {
    match value {
        0 => Ok(RoadType::Random),
        1 => Ok(RoadType::DoubleBump),
        2 => Ok(RoadType::External),
        _ => Err(VariableError::NotAnItem {
            name: variable.name,
            value,
            allowed: variable
                .items
                .iter()
                .map(|item| format!("{} {}", item.value, item.name))
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

fn output(outputs: &Outputs, value_reference: u32) -> Option<f64> {
    let o = outputs;
    Some(match value_reference {
        vr::ACC_SEAT => o.acc_seat,
        vr::Z_C => o.z_c,
        vr::Z_S => o.z_s,
        vr::THETA => o.theta,
        vr::Z_1 => o.z_1,
        vr::Z_2 => o.z_2,
        vr::V_C => o.v_c,
        vr::V_S => o.v_s,
        vr::OMEGA => o.omega,
        vr::V_1 => o.v_1,
        vr::V_2 => o.v_2,
        vr::D_1 => o.d_1,
        vr::D_2 => o.d_2,
        vr::Z_P1 => o.z_p1,
        vr::Z_P2 => o.z_p2,
        vr::X => o.x,
        vr::SPEED => o.speed,
        vr::PEAK_ACC_SEAT => o.peak_acc_seat,
        vr::PEAK_V_1 => o.peak_v_1,
        vr::PEAK_V_2 => o.peak_v_2,
        vr::PEAK_D_1 => o.peak_d_1,
        vr::PEAK_D_2 => o.peak_d_2,
        vr::RMS_ACC_SEAT => o.rms_acc_seat,
        vr::RMS_V_1 => o.rms_v_1,
        vr::RMS_V_2 => o.rms_v_2,
        vr::RMS_D_1 => o.rms_d_1,
        vr::RMS_D_2 => o.rms_d_2,
        vr::MIN_ACC_SEAT => o.min_acc_seat,
        vr::MAX_ACC_SEAT => o.max_acc_seat,
        vr::AWK_SEAT => o.awk_seat,
        vr::VDV_SEAT => o.vdv_seat,
        vr::CREST_SEAT => o.crest_seat,
        vr::DTL_RMS_1 => o.dtl_rms_1,
        vr::DTL_RMS_2 => o.dtl_rms_2,
        vr::DTL_PEAK_1 => o.dtl_peak_1,
        vr::DTL_PEAK_2 => o.dtl_peak_2,
        vr::LIFT_OFF_1 => o.lift_off_1,
        vr::LIFT_OFF_2 => o.lift_off_2,
        vr::ACC_SEAT_WK => o.acc_seat_wk,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model_description::VARIABLES;

    #[test]
    fn every_variable_of_the_description_is_reachable() {
        let values = VariableValues::default();
        for variable in VARIABLES {
            let read = match variable.variable_type {
                VariableType::Real => values
                    .get_real(&Outputs::default(), variable.value_reference)
                    .is_ok(),
                VariableType::Boolean => values.get_boolean(variable.value_reference).is_ok(),
                _ => values.get_integer(variable.value_reference).is_ok(),
            };
            assert!(read, "{} has no accessor", variable.name);
        }
    }

    #[test]
    fn start_values_of_the_description_equal_the_model_defaults() {
        let values = VariableValues::default();
        for variable in VARIABLES
            .iter()
            .filter(|v| v.causality != Causality::Output)
        {
            let actual = match variable.variable_type {
                VariableType::Real => values
                    .get_real(&Outputs::default(), variable.value_reference)
                    .unwrap(),
                VariableType::Boolean => f64::from(u8::from(
                    values.get_boolean(variable.value_reference).unwrap(),
                )),
                _ => f64::from(values.get_integer(variable.value_reference).unwrap()),
            };
            assert_eq!(Some(actual), variable.start, "start of {}", variable.name);
        }
    }

    #[test]
    fn each_output_reads_its_own_field() {
        let outputs = Outputs {
            peak_d_2: 0.25,
            rms_v_1: 0.5,
            ..Outputs::default()
        };
        let values = VariableValues::default();
        assert_eq!(values.get_real(&outputs, vr::PEAK_D_2), Ok(0.25));
        assert_eq!(values.get_real(&outputs, vr::RMS_V_1), Ok(0.5));
        assert_eq!(values.get_real(&outputs, vr::PEAK_D_1), Ok(0.0));
        // The measures of issue 18, each with a distinct value.
        let measures = Outputs {
            awk_seat: 1.0,
            vdv_seat: 2.0,
            crest_seat: 3.0,
            dtl_rms_1: 4.0,
            dtl_rms_2: 5.0,
            dtl_peak_1: 6.0,
            dtl_peak_2: 7.0,
            lift_off_1: 8.0,
            lift_off_2: 9.0,
            acc_seat_wk: 10.0,
            ..Outputs::default()
        };
        let references = [
            vr::AWK_SEAT,
            vr::VDV_SEAT,
            vr::CREST_SEAT,
            vr::DTL_RMS_1,
            vr::DTL_RMS_2,
            vr::DTL_PEAK_1,
            vr::DTL_PEAK_2,
            vr::LIFT_OFF_1,
            vr::LIFT_OFF_2,
            vr::ACC_SEAT_WK,
        ];
        for (expected, reference) in (1..).zip(references) {
            assert_eq!(
                values.get_real(&measures, reference),
                Ok(f64::from(expected))
            );
        }
    }

    #[test]
    fn out_of_bounds_and_non_finite_sets_name_the_variable_and_bounds() {
        let mut values = VariableValues::default();
        let error = values
            .set_real(vr::K_SS, 1.0, SetPhase::BeforeInitializationEnd)
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "k_ss = 1 is outside its bounds [50000, 150000]; choose a value within them"
        );
        let error = values
            .set_real(vr::R, f64::NAN, SetPhase::BeforeInitializationEnd)
            .unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("r = NaN is not a finite number")
        );
        assert_eq!(values, VariableValues::default());
    }

    /// The Real parameters with their declared bounds (infinite where none is declared).
    fn bounded_real_parameters() -> impl Iterator<Item = (&'static Variable, f64, f64)> {
        VARIABLES
            .iter()
            .filter(|v| v.variable_type == VariableType::Real)
            .filter(|v| v.causality == Causality::Parameter)
            .filter(|v| v.min.is_some() || v.max.is_some())
            .map(|v| {
                let min = v.min.unwrap_or(f64::NEG_INFINITY);
                let max = v.max.unwrap_or(f64::INFINITY);
                (v, min, max)
            })
    }

    #[test]
    fn every_declared_bound_and_value_between_is_accepted_by_the_model() {
        for (variable, min, max) in bounded_real_parameters() {
            let start = variable.start.unwrap();
            let mut inside = vec![start];
            for bound in [min, max].into_iter().filter(|b| b.is_finite()) {
                inside.push(bound);
                inside.push(0.5 * (bound + start));
                inside.push(if bound == min {
                    bound.next_up()
                } else {
                    bound.next_down()
                });
            }
            if max.is_infinite() {
                inside.push(1e3 * start);
            }
            for value in inside {
                let mut values = VariableValues::default();
                values
                    .set_real(
                        variable.value_reference,
                        value,
                        SetPhase::BeforeInitializationEnd,
                    )
                    .unwrap_or_else(|e| panic!("{} = {value}: {e}", variable.name));
                assert_eq!(
                    values.parameters.validate(),
                    Ok(()),
                    "{} = {value} is within its declared bounds [{min}, {max}]",
                    variable.name
                );
            }
            for outside in [min.next_down(), max.next_up()]
                .into_iter()
                .filter(|v| v.is_finite())
            {
                let mut values = VariableValues::default();
                assert!(
                    matches!(
                        values.set_real(
                            variable.value_reference,
                            outside,
                            SetPhase::BeforeInitializationEnd
                        ),
                        Err(VariableError::OutOfBounds { .. })
                    ),
                    "{} = {outside} is outside [{min}, {max}]",
                    variable.name
                );
            }
        }
    }

    #[test]
    fn the_smallest_positive_values_the_model_accepts_are_the_declared_minimums() {
        let p = Parameters::default();
        let mut checked: Vec<&str> = Vec::new();
        let floors = p
            .strictly_positive()
            .map(|(name, _, minimum, _)| (name, minimum))
            .into_iter()
            .chain([("h_internal", crate::model::params::MIN_H_INTERNAL)]);
        for (name, minimum) in floors {
            let variable = VARIABLES.iter().find(|v| v.name == name).unwrap();
            assert_eq!(variable.min, Some(minimum), "declared min of {name}");
            let mut values = VariableValues::default();
            let slot = values.real_slot_mut(variable.value_reference).unwrap();
            *slot = minimum.next_down();
            let error = values.parameters.validate().expect_err(name);
            assert!(error.0.contains(name), "{error}");
            *values.real_slot_mut(variable.value_reference).unwrap() = minimum;
            assert_eq!(values.parameters.validate(), Ok(()), "{name} = {minimum}");
            checked.push(name);
        }
        // Every parameter declared with min 0 is one the model accepts at 0 (and the
        // ones it needs positive are all above).
        for (variable, min, _) in bounded_real_parameters() {
            if min == 0.0 {
                assert!(!checked.contains(&variable.name), "{}", variable.name);
                let mut values = VariableValues::default();
                *values.real_slot_mut(variable.value_reference).unwrap() = 0.0;
                assert_eq!(
                    values.parameters.validate(),
                    Ok(()),
                    "{} = 0",
                    variable.name
                );
            }
        }
    }

    #[test]
    fn fixed_parameters_are_refused_after_initialization_but_inputs_are_not() {
        let mut values = VariableValues::default();
        assert!(matches!(
            values.set_real(vr::C_SS, 2000.0, SetPhase::AfterInitialization),
            Err(VariableError::FixedAfterInitialization { name: "c_ss" })
        ));
        values
            .set_real(vr::Z_P1_IN, 0.01, SetPhase::AfterInitialization)
            .unwrap();
        assert_eq!(values.external.z_p1, 0.01);
        assert!(matches!(
            values.set_real(vr::ACC_SEAT, 1.0, SetPhase::BeforeInitializationEnd),
            Err(VariableError::OutputNotSettable { .. })
        ));
    }

    #[test]
    fn setting_an_input_clears_its_derivative() {
        let mut values = VariableValues::default();
        values.set_input_derivative(vr::Z_P2_IN, 0.3).unwrap();
        assert_eq!(values.external.dz_p2, 0.3);
        values
            .set_real(vr::Z_P2_IN, 0.1, SetPhase::AfterInitialization)
            .unwrap();
        assert_eq!(values.external.dz_p2, 0.0);
        assert!(values.set_input_derivative(vr::K_SS, 1.0).is_err());
    }

    #[test]
    fn the_weighting_switch_is_a_boolean_parameter_fixed_after_initialization() {
        let mut values = VariableValues::default();
        assert_eq!(values.get_boolean(vr::ISO_WEIGHTING), Ok(true));
        values
            .set_boolean(vr::ISO_WEIGHTING, false, SetPhase::BeforeInitializationEnd)
            .unwrap();
        assert!(!values.parameters.iso_weighting);
        assert!(matches!(
            values.set_boolean(vr::ISO_WEIGHTING, true, SetPhase::AfterInitialization),
            Err(VariableError::FixedAfterInitialization {
                name: "iso_weighting"
            })
        ));
        assert!(values.get_boolean(vr::K_SS).is_err());
        assert!(
            values
                .set_boolean(vr::K_SS, true, SetPhase::BeforeInitializationEnd)
                .is_err()
        );
        assert!(values.get_integer(vr::ISO_WEIGHTING).is_err());
    }

    #[test]
    fn road_type_accepts_only_its_items() {
        let mut values = VariableValues::default();
        values
            .set_integer(vr::ROAD_TYPE, 1, SetPhase::BeforeInitializationEnd)
            .unwrap();
        assert_eq!(values.parameters.road_type, RoadType::DoubleBump);
        let error = values
            .set_integer(vr::ROAD_TYPE, 3, SetPhase::BeforeInitializationEnd)
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains("0 random, 1 double_bump, 2 external"),
            "{error}"
        );
        values
            .set_integer(vr::ROAD_SEED, -7, SetPhase::BeforeInitializationEnd)
            .unwrap();
        assert_eq!(values.get_integer(vr::ROAD_SEED), Ok(-7));
        assert!(values.get_integer(vr::K_SS).is_err());
    }
}
