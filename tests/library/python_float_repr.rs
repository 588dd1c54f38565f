//! `mfde::fmi::python_float` against CPython's own `repr(float)`, the definition it
//! claims to follow, on 60,000 doubles: random bit patterns, values around the
//! positional/scientific boundaries (1e-4 and 1e16) and
//! around 1e-5 (where ryu's layout and Python's part), and exact halfway cases where two
//! shortest digit strings are equally close (Python rounds those to even).

use mfde::fmi::python_float::python_float;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::process::{Command, Stdio};

fn test_values() -> Vec<f64> {
    let mut rng = ChaCha8Rng::from_seed([7; 32]);
    let mut values: Vec<f64> = (0..30_000)
        .map(|_| f64::from_bits(rng.random::<u64>()))
        .filter(|v| v.is_finite())
        .collect();
    for _ in 0..20_000 {
        let boundary: f64 = [1e-5, 1e-4, 1e16][rng.random_range(0..3)];
        let scale = 1.0 + rng.random_range(-1e-3..1e-3);
        let neighbour = f64::from_bits((boundary * scale).to_bits() + rng.random_range(0..4));
        values.push(if rng.random::<bool>() {
            -neighbour
        } else {
            neighbour
        });
    }
    // Quarters of integers near 2^50: exactly halfway at the 17th significant digit.
    for _ in 0..10_000 {
        let integer = rng.random_range(1e14..4e15_f64).floor();
        values.push(integer + [0.25, 0.75, 0.5, 0.125][rng.random_range(0..4)]);
    }
    values.extend([
        0.0,
        -0.0,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        1e-5,
        1e15,
        1e16,
    ]);
    values
}

#[test]
fn every_value_is_written_as_cpython_writes_it() {
    let values = test_values();
    let mut python = Command::new("python3")
        .args([
            "-c",
            "import struct,sys\n\
             for line in sys.stdin:\n    \
                 print(repr(struct.unpack('<d', int(line).to_bytes(8, 'little'))[0]))",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("python3 must be installed: this test compares with CPython's repr");
    let input: String = values
        .iter()
        .map(|v| format!("{}\n", v.to_bits()))
        .collect();
    let mut stdin = python.stdin.take().expect("piped stdin");
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let output = python.wait_with_output().expect("python3 runs");
    writer.join().unwrap().expect("python3 reads its input");
    assert!(output.status.success(), "python3 failed");
    let reprs: Vec<&str> = std::str::from_utf8(&output.stdout)
        .unwrap()
        .lines()
        .collect();
    assert_eq!(reprs.len(), values.len());
    let mismatches: Vec<String> = values
        .iter()
        .zip(&reprs)
        .filter(|(value, repr)| python_float(**value) != **repr)
        .map(|(value, repr)| {
            format!(
                "{:#x}: ours {}, Python {repr}",
                value.to_bits(),
                python_float(*value)
            )
        })
        .collect();
    assert!(
        mismatches.is_empty(),
        "{} of {} differ, e.g. {:?}",
        mismatches.len(),
        values.len(),
        &mismatches[..mismatches.len().min(5)]
    );
}
