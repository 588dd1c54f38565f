//! Fuzzing `mfde::fmi::ModelDescription::from_xml` with mutated real model descriptions
//! (Vehicle5Dof's and the C test FMU's): byte edits (flips, overwrites, deletions,
//! duplications of up to 256 bytes, insertions, truncation, planted 8-byte values),
//! read back as UTF-8 with replacement characters. Every input must be refused with an
//! error or accepted as a model whose every variable can be looked up and described; no
//! input may panic, and every refusal must name its problem (the rules per error kind
//! are in `support/model_description_errors.rs`). Cases: `PROPTEST_CASES` (default 2,000); seed: `FUZZ_SEED`.

use crate::model_description_errors::unnamed_problem;
use mfde_test_support::mutation;

use mfde::fmi::ModelDescription;
use mutation::{apply, edits, fuzz};
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

const SEEDS: [&str; 2] = [
    include_str!("../../modelDescription/modelDescription.xml"),
    include_str!("../fixtures/testfmu/modelDescription.xml"),
];

/// Everything an importer asks of an accepted model, for every variable.
fn describe_every_variable(model: &ModelDescription) -> Result<(), TestCaseError> {
    let _ = model.co_simulation();
    for variable in model.variables() {
        prop_assert!(
            model.variable(&variable.name).is_ok(),
            "{} not found by name",
            variable.name
        );
        let _ = (
            variable.kind(),
            variable.start(),
            variable.effective_initial(),
        );
        let _ = (
            model.unit(variable),
            model.bounds(variable),
            model.enumeration_items(variable),
        );
    }
    let _ = model.outputs().count();
    Ok(())
}

#[test]
fn mutated_model_descriptions_are_refused_or_fully_usable() {
    let (accepted, refused) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let strategy = (0..SEEDS.len(), edits()).prop_map(|(seed, edits)| {
        String::from_utf8_lossy(&apply(SEEDS[seed].as_bytes(), &edits)).into_owned()
    });
    fuzz("ModelDescription::from_xml", strategy, |xml| {
        match ModelDescription::from_xml(&xml) {
            Ok(model) => {
                accepted.fetch_add(1, Ordering::Relaxed);
                describe_every_variable(&model)?;
            }
            Err(error) => {
                refused.fetch_add(1, Ordering::Relaxed);
                if let Some(why) = unnamed_problem(&xml, &error) {
                    return Err(TestCaseError::fail(why));
                }
            }
        }
        Ok(())
    });
    let (accepted, refused) = (accepted.into_inner(), refused.into_inner());
    println!("  accepted: {accepted}, refused: {refused}");
    assert!(
        refused > 0,
        "some mutations must be refused, or no message was checked"
    );
    assert!(
        accepted > 0,
        "some mutations (e.g. in descriptions) must still parse"
    );
}

#[test]
fn both_seed_documents_parse() {
    for xml in SEEDS {
        let model = ModelDescription::from_xml(xml).unwrap();
        assert!(!model.variables().is_empty());
    }
}
