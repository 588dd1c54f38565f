//! The `mfde` library's integration tests, in one binary (one link instead of one per
//! file): the importer against fixture FMUs, model-description parsing and fuzzing,
//! float formatting, experiment configurations and the evaluation pool. Tests that run
//! the `mfde` binary are in `tests/cli/`.

mod dependencies;
mod experiment_config;
mod experiment_pool;
mod experiment_robust;
mod fmi_instance;
mod fmi_model_description_proptest;
mod fuzz_model_description;
mod hardening_pool;
mod model_description_errors;
mod python_float_repr;
