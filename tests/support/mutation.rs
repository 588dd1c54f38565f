//! Byte-level mutation fuzzing on stable Rust (cargo-fuzz needs nightly): proptest
//! strategies that edit a valid seed document (flip, overwrite, delete, duplicate,
//! insert, truncate, plant an interesting 8-byte value), and a runner whose case count
//! comes from `PROPTEST_CASES` (default 2,000) and whose seed comes from `FUZZ_SEED`
//! (default 0), so CI runs are reproducible and long local runs can explore new inputs.
//! Shared by the FMU-state fuzzers (`fmu/tests/state_fuzz.rs`) and the model-description
//! fuzzer (`tests/library/fuzz_model_description.rs`).
#![allow(dead_code)] // each fuzzer uses a subset

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

const DEFAULT_CASES: u32 = 2_000;

/// One edit of a byte string; positions are fractions of the current length.
#[derive(Clone, Debug)]
pub enum Edit {
    Flip(Index, u8),
    Overwrite(Index, Vec<u8>),
    Delete(Index, usize),
    Duplicate(Index, usize),
    Insert(Index, Vec<u8>),
    Truncate(Index),
    Interesting(Index, u64),
}

/// Bit patterns that break parsers: NaN, infinities, -0, extremes, huge lengths.
const INTERESTING: [u64; 12] = [
    0x7ff8_0000_0000_0000, // NaN
    0x7ff0_0000_0000_0000, // +inf
    0xfff0_0000_0000_0000, // -inf
    0x8000_0000_0000_0000, // -0.0
    0x7fef_ffff_ffff_ffff, // f64::MAX
    0x0000_0000_0000_0001, // smallest subnormal
    0x7e37_e43c_8800_759c, // 1e300
    u64::MAX,
    0,
    u32::MAX as u64,
    1 << 32,
    0x4415_af1d_78b5_8c40, // 1e20
];

pub fn edit() -> impl Strategy<Value = Edit> {
    let bytes = || vec(any::<u8>(), 1..24);
    prop_oneof![
        (any::<Index>(), 1..=255u8).prop_map(|(i, m)| Edit::Flip(i, m)),
        (any::<Index>(), bytes()).prop_map(|(i, b)| Edit::Overwrite(i, b)),
        (any::<Index>(), 1..64usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<Index>(), 1..256usize).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        (any::<Index>(), bytes()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<Index>().prop_map(Edit::Truncate),
        (any::<Index>(), proptest::sample::select(&INTERESTING[..]))
            .prop_map(|(i, v)| Edit::Interesting(i, v)),
    ]
}

/// One to four edits.
pub fn edits() -> impl Strategy<Value = Vec<Edit>> {
    vec(edit(), 1..=4)
}

/// `seed` with `edits` applied in order.
pub fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for edit in edits {
        let at = |index: &Index, bytes: &Vec<u8>| match bytes.len() {
            0 => 0,
            n => index.index(n),
        };
        let position = match edit {
            Edit::Flip(i, _)
            | Edit::Overwrite(i, _)
            | Edit::Delete(i, _)
            | Edit::Duplicate(i, _)
            | Edit::Insert(i, _)
            | Edit::Truncate(i)
            | Edit::Interesting(i, _) => at(i, &bytes),
        };
        match edit {
            Edit::Flip(_, mask) => {
                if let Some(byte) = bytes.get_mut(position) {
                    *byte ^= mask;
                }
            }
            Edit::Overwrite(_, new) => overwrite(&mut bytes, position, new),
            Edit::Interesting(_, value) => overwrite(&mut bytes, position, &value.to_le_bytes()),
            Edit::Delete(_, length) => {
                let end = (position + length).min(bytes.len());
                bytes.drain(position..end);
            }
            Edit::Duplicate(_, length) => {
                let end = (position + length).min(bytes.len());
                let copy = bytes[position..end].to_vec();
                bytes.splice(position..position, copy);
            }
            Edit::Insert(_, new) => {
                bytes.splice(position..position, new.iter().copied());
            }
            Edit::Truncate(_) => bytes.truncate(position),
        }
    }
    bytes
}

fn overwrite(bytes: &mut [u8], position: usize, new: &[u8]) {
    let end = (position + new.len()).min(bytes.len());
    bytes[position..end].copy_from_slice(&new[..end - position]);
}

/// `PROPTEST_CASES`, or 2,000.
pub fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

fn seed() -> [u8; 32] {
    let seed: u64 = std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(0);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes
}

/// Runs `test` on `cases()` inputs of `strategy`, prints the count, and panics with the
/// shrunk failing input if any case fails or panics.
pub fn fuzz<S: Strategy>(
    name: &str,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) {
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed());
    let mut runner = TestRunner::new_with_rng(config, rng);
    let started = std::time::Instant::now();
    let result = runner.run(&strategy, test);
    println!(
        "fuzz {name}: {} cases in {:.1} s",
        cases(),
        started.elapsed().as_secs_f64()
    );
    if let Err(failure) = result {
        panic!("fuzz {name} found a failing input: {failure}");
    }
}
