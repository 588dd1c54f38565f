//! The cost of writing floats as result files need them, per value: mfde's Python
//! `repr` layout (on ryu), bare ryu, and core's `{:e}` (which the layout cannot use:
//! it rounds halfway cases differently from Python).
//!
//! `cargo run --release --example float_format_speed -- [values]` (default 1,000,000
//! values spread over 9 decades, like a simulation's outputs); prints the median of 7
//! rounds for each.

use mfde::fmi::python_float::push_python_float;
use std::fmt::Write as _;
use std::time::Instant;

fn median_ns_per_value(values: &[f64], mut format: impl FnMut(&mut String, f64)) -> f64 {
    let mut rounds: Vec<f64> = (0..7)
        .map(|_| {
            let mut text = String::with_capacity(values.len() * 24);
            let started = Instant::now();
            for &value in values {
                format(&mut text, value);
                text.push(',');
            }
            std::hint::black_box(&text);
            started.elapsed().as_secs_f64() * 1e9 / values.len() as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[3]
}

fn main() -> anyhow::Result<()> {
    let count: usize = std::env::args()
        .nth(1)
        .map_or(Ok(1_000_000), |s| s.parse())?;
    // A chaotic sequence (the logistic map) scaled over 1e-6..1e2.
    let mut x = 0.3f64;
    let values: Vec<f64> = (0..count)
        .map(|i| {
            x = 3.9 * x * (1.0 - x);
            (x - 0.5) * 10f64.powi((i % 9) as i32 - 6)
        })
        .collect();
    let mut ryu = ryu::Buffer::new();
    let rows = [
        (
            "python repr (ryu)",
            median_ns_per_value(&values, push_python_float),
        ),
        (
            "ryu",
            median_ns_per_value(&values, |t, v| t.push_str(ryu.format_finite(v))),
        ),
        (
            "core {:e}",
            median_ns_per_value(&values, |t, v| {
                let _ = write!(t, "{v:e}");
            }),
        ),
    ];
    for (name, ns) in rows {
        println!("{name:>20}: {ns:.1} ns/value");
    }
    Ok(())
}
