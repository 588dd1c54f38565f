//! One optimiser evaluation of Vehicle5Dof (MODEL.md §3: the 7 design variables in, the 5
//! peak objectives out over a 5 s random road), two ways:
//!
//! - [`AbiEvaluator`]: through the FMU's C ABI with mfde's importer, as the optimiser
//!   drives an FMU. The instance is created once; per evaluation: `fmi2Reset`,
//!   `fmi2SetupExperiment`, `fmi2SetReal` (7 values), enter/exit initialization, one
//!   5 s `fmi2DoStep`, `fmi2GetReal` of the 5 aggregates.
//! - [`DirectEvaluator`]: the same work as a plain Rust call into the `vehicle5dof`
//!   crate's `model::Simulator`, the floor the C ABI is compared with.
//!
//! Both take the same design sequence ([`design`]), which moves every variable each
//! evaluation so that no cache inside the model can return an earlier result.

use super::BenchError;
use mfde::experiment::pool::{Settable, SettableKind};
use mfde::fmi::library::ValueReference;
use mfde::fmi::{Fmu, Instance, ModelDescription};
use vehicle5dof::model::{ExternalRoad, Parameters, Simulator};

/// The design variables, in the order of [`design`].
pub const DESIGN_VARIABLES: [&str; 7] = ["k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"];
/// The objectives of the paper's five-objective run, read from the FMU's aggregates.
pub const OBJECTIVES: [&str; 5] = [
    "peak_acc_seat",
    "peak_v_1",
    "peak_v_2",
    "peak_d_1",
    "peak_d_2",
];
/// The objectives' horizon (MODEL.md §3), s.
pub const HORIZON: f64 = 5.0;

/// Design number `index`: every variable swept across its bounds (MODEL.md §1.4) with
/// `s = (index mod 17) / 16` (the same sequence as `benches/peers/common.py`).
pub fn design(index: usize) -> [f64; 7] {
    let s = (index % 17) as f64 / 16.0;
    [
        50_000.0 + 1e5 * s,
        1000.0 + 3000.0 * s,
        10_000.0 + 1e4 * s,
        500.0 + 1500.0 * s,
        20_000.0 - 1e4 * s,
        2000.0 - 1500.0 * s,
        0.5 * s,
    ]
}

/// Evaluates designs through the importer and the FMU's C ABI; one instance reused.
pub struct AbiEvaluator {
    instance: Instance,
    design_references: [ValueReference; 7],
    objective_references: [ValueReference; 5],
    /// Parameters set before the design in every evaluation (none: the FMU's defaults).
    fixed: Vec<(Settable, f64)>,
}

impl AbiEvaluator {
    pub fn new(fmu: &Fmu) -> Result<AbiEvaluator, BenchError> {
        let model = fmu.model_description();
        Ok(AbiEvaluator {
            design_references: references(model, DESIGN_VARIABLES)?,
            objective_references: references(model, OBJECTIVES)?,
            instance: fmu.instantiate("mfde-bench")?,
            fixed: Vec::new(),
        })
    }

    /// Also sets `fixed` (a preset's `[parameters]`, e.g. `iso_weighting = false`) in
    /// every evaluation, as the preset's runs do.
    pub fn with_fixed(mut self, fixed: Vec<(Settable, f64)>) -> AbiEvaluator {
        self.fixed = fixed;
        self
    }

    pub fn evaluate(&mut self, design: &[f64; 7]) -> Result<[f64; 5], BenchError> {
        let instance = &mut self.instance;
        instance.reset()?;
        instance.setup_experiment(None, 0.0, Some(HORIZON))?;
        for (settable, value) in &self.fixed {
            let reference = [settable.reference];
            match settable.kind {
                SettableKind::Real => instance.set_real(&reference, &[*value])?,
                // The preset's values were checked to be whole when it was parsed.
                SettableKind::Integer => instance.set_integer(&reference, &[*value as i32])?,
                SettableKind::Boolean => instance.set_boolean(&reference, &[*value != 0.0])?,
            }
        }
        instance.set_real(&self.design_references, design)?;
        instance.enter_initialization_mode()?;
        instance.exit_initialization_mode()?;
        instance.do_step(0.0, HORIZON, true)?;
        let mut objectives = [0.0; 5];
        instance.get_real(&self.objective_references, &mut objectives)?;
        Ok(objectives)
    }
}

/// The value references of `names`, in order.
fn references<const N: usize>(
    model: &ModelDescription,
    names: [&str; N],
) -> Result<[ValueReference; N], BenchError> {
    let mut references = [0; N];
    for (slot, name) in references.iter_mut().zip(names) {
        *slot = model.variable(name)?.value_reference;
    }
    Ok(references)
}

/// Evaluates designs by calling the model directly; one simulator reused.
#[derive(Default)]
pub struct DirectEvaluator {
    simulator: Simulator,
}

impl DirectEvaluator {
    pub fn evaluate(&mut self, design: &[f64; 7]) -> Result<[f64; 5], BenchError> {
        let [k_ss, c_ss, k_s1, c_s1, k_s2, c_s2, r] = *design;
        let parameters = Parameters {
            k_ss,
            c_ss,
            k_s1,
            c_s1,
            k_s2,
            c_s2,
            r,
            ..Parameters::default()
        };
        self.simulator.initialize(&parameters, 0.0)?;
        self.simulator.do_step(HORIZON, &ExternalRoad::default())?;
        let o = self.simulator.outputs();
        Ok([
            o.peak_acc_seat,
            o.peak_v_1,
            o.peak_v_2,
            o.peak_d_1,
            o.peak_d_2,
        ])
    }
}

/// Checks that both paths give the same objectives, bit for bit, on 17 designs (one
/// sweep of [`design`]): a timing of two different computations would mean nothing.
pub fn check_agreement(
    abi: &mut AbiEvaluator,
    direct: &mut DirectEvaluator,
) -> Result<(), BenchError> {
    for index in 0..17 {
        let x = design(index);
        let (through_abi, directly) = (abi.evaluate(&x)?, direct.evaluate(&x)?);
        if through_abi != directly {
            return Err(BenchError::Disagreement {
                design: index,
                abi: through_abi,
                direct: directly,
            });
        }
    }
    Ok(())
}
