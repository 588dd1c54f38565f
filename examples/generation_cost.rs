//! The optimizer's own cost per generation at N = 80, measured as process CPU time (from
//! `/proc/self/stat`, Linux) as well as wall time, so that a loaded machine inflates the
//! figure less than a wall-clock benchmark; the evaluation cost of the analytic problem is
//! measured alone and subtracted. `cargo run --release --example generation_cost -- [generations]`

use std::time::Instant;

use mfde::optim::algorithms::{AlgorithmConfig, uniform_sample};
use mfde::optim::problem::Problem;
use mfde::optim::problems::Benchmark;
use mfde::optim::rng::seeded;
use mfde::optim::run::{RunConfig, Runner};

/// User + system CPU seconds of this process.
fn cpu_seconds() -> anyhow::Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat")?;
    let after_name = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or(&stat);
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // Fields 14 and 15 of proc(5) are utime and stime in clock ticks (100 per second).
    let ticks: f64 = fields[11].parse::<f64>()? + fields[12].parse::<f64>()?;
    Ok(ticks / 100.0)
}

/// (wall, cpu) microseconds per call of `f`, over `repeats` calls.
fn per_call(repeats: usize, mut f: impl FnMut()) -> anyhow::Result<(f64, f64)> {
    let (wall, cpu) = (Instant::now(), cpu_seconds()?);
    for _ in 0..repeats {
        f();
    }
    let scale = 1e6 / repeats as f64;
    Ok((
        wall.elapsed().as_secs_f64() * scale,
        (cpu_seconds()? - cpu) * scale,
    ))
}

fn main() -> anyhow::Result<()> {
    let generations: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(3000);
    println!(
        "algorithm,problem,objectives,wall_us_per_generation,cpu_us_per_generation,evaluation_cpu_us"
    );
    for problem_name in ["zdt1", "dtlz2-5"] {
        let problem = Benchmark::by_name(problem_name)?;
        let sample = uniform_sample(problem.bounds(), 80, &mut seeded(0));
        let (_, evaluation) = per_call(generations, || {
            std::hint::black_box(problem.evaluate_batch(&sample));
        })?;
        for name in AlgorithmConfig::NAMES {
            let config = RunConfig {
                algorithm: AlgorithmConfig::from_name(name).expect("listed name"),
                population_size: 80,
                generations: usize::MAX,
                ..RunConfig::default()
            };
            let mut runner = Runner::new(&problem, config)?;
            (0..50).for_each(|_| runner.step());
            let (wall, cpu) = per_call(generations, || runner.step())?;
            println!(
                "{name},{problem_name},{},{:.1},{:.1},{evaluation:.1}",
                problem.n_objectives(),
                wall - evaluation,
                cpu - evaluation
            );
        }
    }
    Ok(())
}
