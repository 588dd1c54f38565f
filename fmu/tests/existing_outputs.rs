//! The outputs that existed before the W_k filter and the tyre-load measures (issue 18)
//! are bit for bit what the unchanged code gave: `data/existing_outputs.txt` was written
//! by the code of commit 858d7cc (before the filter states were added) from the runs of
//! `support/golden_cases.rs` (four designs, four roads, two step patterns, readings on
//! and between grid points), one line per reading, each value as the hex bits of its f64.
//! The optimizer's stored results depend on these numbers. They stay the same with the
//! filter switched off (`iso_weighting = false`).

#[path = "support/golden_cases.rs"]
mod golden_cases;

use golden_cases::{EXISTING_NAMES, records};

const GOLDEN: &str = include_str!("data/existing_outputs.txt");

fn parse(line: &str) -> (String, Vec<u64>) {
    let fields: Vec<&str> = line.split(' ').collect();
    let (label, values) = fields.split_at(4);
    let values = values
        .iter()
        .map(|hex| u64::from_str_radix(hex, 16).expect("hex bits"))
        .collect();
    (label.join(" "), values)
}

#[test]
fn every_existing_output_is_bit_for_bit_the_unchanged_codes() {
    compare_with_the_golden_file(true);
}

#[test]
fn every_existing_output_keeps_its_bits_with_the_weighting_switched_off() {
    compare_with_the_golden_file(false);
}

fn compare_with_the_golden_file(iso_weighting: bool) {
    let golden: Vec<(String, Vec<u64>)> = GOLDEN.lines().map(parse).collect();
    let now = records(iso_weighting);
    assert_eq!(golden.len(), 80, "the golden file holds 80 readings");
    assert_eq!(
        now.len(),
        golden.len(),
        "same runs as when the file was written"
    );
    let mut differences = Vec::new();
    for ((label, expected), (now_label, values)) in golden.iter().zip(&now) {
        assert_eq!(label, now_label);
        assert_eq!(expected.len(), EXISTING_NAMES.len());
        for ((name, &bits), value) in EXISTING_NAMES.iter().zip(expected).zip(values) {
            if value.to_bits() != bits {
                differences.push(format!(
                    "{label} {name}: {value:e} now, {:e} before",
                    f64::from_bits(bits)
                ));
            }
        }
    }
    assert!(
        differences.is_empty(),
        "{} existing outputs changed (iso_weighting = {iso_weighting}):\n{}",
        differences.len(),
        differences.join("\n")
    );
    // The runs exercise what they claim: every road moves the seat within 5 s.
    assert!(
        now.iter()
            .filter(|(label, _)| label.contains("one_step"))
            .all(|(_, v)| v[17] > 0.1),
        "every run moves the seat"
    );
}
