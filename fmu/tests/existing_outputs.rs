//! The outputs that existed before the W_k filter and the tyre-load measures (issue 18),
//! from the runs of `support/golden_cases.rs` (four designs, four roads, two step
//! patterns, readings on and between grid points), one line per reading, each value as
//! the hex bits of its f64. The optimizer's stored results depend on these numbers.
//!
//! - `data/existing_outputs.txt` holds the bits of the current code: every output must
//!   keep them, with the filter on and switched off (`iso_weighting = false`). Recorded
//!   again only in a commit that says why the numbers changed:
//!   `MFDE_RECORD_GOLDEN=1 cargo test -p vehicle5dof --test existing_outputs`.
//! - `data/existing_outputs_858d7cc.txt` was written by the code of commit 858d7cc,
//!   before the filter states were added and before the grid loops used fused
//!   multiply-adds: every output must stay within 1e-9 of it, relative to that output's
//!   largest magnitude over the readings (the bound a faster model may move results by).

#[path = "support/golden_cases.rs"]
mod golden_cases;

use golden_cases::{EXISTING_NAMES, records};

const GOLDEN: &str = include_str!("data/existing_outputs.txt");
const BEFORE_FMA: &str = include_str!("data/existing_outputs_858d7cc.txt");
/// Largest move from the outputs of 858d7cc, relative to each output's largest magnitude.
const RELATIVE_MOVE: f64 = 1e-9;

fn recording() -> bool {
    std::env::var_os("MFDE_RECORD_GOLDEN").is_some_and(|v| v == "1")
}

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
fn every_existing_output_is_bit_for_bit_the_recorded_one() {
    if recording() {
        let lines: Vec<String> = records(true)
            .iter()
            .map(|(label, values)| {
                let bits: Vec<String> = values
                    .iter()
                    .map(|v| format!("{:x}", v.to_bits()))
                    .collect();
                format!("{label} {}\n", bits.join(" "))
            })
            .collect();
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/existing_outputs.txt"
        );
        std::fs::write(path, lines.concat()).expect("write the golden file");
        return;
    }
    compare_with_the_golden_file(true);
}

#[test]
fn every_existing_output_keeps_its_bits_with_the_weighting_switched_off() {
    compare_with_the_golden_file(false);
}

#[test]
fn every_existing_output_is_within_1e_9_of_the_code_before_fused_multiply_adds() {
    let before: Vec<(String, Vec<u64>)> = BEFORE_FMA.lines().map(parse).collect();
    let now = records(true);
    assert_eq!(
        now.len(),
        before.len(),
        "same runs as when the file was written"
    );
    let scale: Vec<f64> = (0..EXISTING_NAMES.len())
        .map(|i| {
            before
                .iter()
                .map(|(_, bits)| f64::from_bits(bits[i]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let mut worst = (0.0_f64, String::new());
    for ((label, bits), (now_label, values)) in before.iter().zip(&now) {
        assert_eq!(label, now_label);
        for (i, (&bits, value)) in bits.iter().zip(values).enumerate() {
            let was = f64::from_bits(bits);
            let moved = if was == *value || (was.is_nan() && value.is_nan()) {
                0.0
            } else {
                (value - was).abs() / scale[i]
            };
            if moved > worst.0 || moved.is_nan() {
                worst = (
                    moved,
                    format!(
                        "{label} {}: {value:e} now, {was:e} before",
                        EXISTING_NAMES[i]
                    ),
                );
            }
        }
    }
    assert!(
        worst.0 <= RELATIVE_MOVE,
        "an output moved by {:.2e} of its scale (at most {RELATIVE_MOVE:e}): {}",
        worst.0,
        worst.1
    );
    // Not vacuous: the fused multiply-adds do move the last bits.
    assert!(
        worst.0 > 0.0,
        "no output moved: the code before FMA is still in use"
    );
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
