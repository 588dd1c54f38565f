//! The per-generation hypervolume of a finished run, recomputed from its files: the first
//! front of every generation of `population.csv` (rank 0), against the reference derived
//! from generation 0 as a run without constraints derives it. Each value is checked bit
//! for bit against the run's `history.csv`, then the whole history is recomputed
//! `repeats` times, so that `perf stat -e instructions:u` of this example counts the
//! hypervolume's instructions on real fronts (the fronts of `paper-5obj`: about 80
//! mostly non-dominated points in 5-D).
//!
//! `cargo run --release --example history_hypervolume -- <run directory> [repeats] [objectives]`
//! (`repeats` 1 and `objectives` 5 unless given).

use std::path::PathBuf;

use anyhow::{Context, bail, ensure};
use mfde::optim::indicators::{derived_reference, hypervolume};

/// A run's first fronts, one per generation, and its `hv` column.
struct History {
    fronts: Vec<Vec<Vec<f64>>>,
    recorded: Vec<f64>,
    reference: Vec<f64>,
}

fn read_history(dir: &std::path::Path, objectives: usize) -> anyhow::Result<History> {
    let mut population = csv::Reader::from_path(dir.join("population.csv"))?;
    let header = population.headers()?.clone();
    let column = |name: &str| header.iter().position(|h| h == name);
    let (Some(rank), Some(crowding)) = (column("rank"), column("crowding")) else {
        bail!("population.csv has no rank and crowding columns");
    };
    if column("violation").is_some() {
        bail!("a run with constraints derives its reference from the feasible members only");
    }
    let history = csv::Reader::from_path(dir.join("history.csv"))?
        .deserialize::<std::collections::HashMap<String, String>>()
        .map(|row| -> anyhow::Result<f64> { Ok(row?["hv"].parse()?) })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    // The objectives sit between the variables and the rank.
    let first_objective = rank - objectives;
    ensure!(crowding == rank + 1, "unexpected population.csv layout");
    let mut fronts: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut generation_zero = Vec::new();
    for row in population.records() {
        let row = row?;
        let generation: usize = row[0].parse()?;
        let f: Vec<f64> = (first_objective..rank)
            .map(|j| row[j].parse::<f64>())
            .collect::<Result<_, _>>()?;
        if generation == 0 {
            generation_zero.push(f.clone());
        }
        if fronts.len() <= generation {
            fronts.resize(generation + 1, Vec::new());
        }
        if &row[rank] == "0" {
            fronts[generation].push(f);
        }
    }
    let reference = derived_reference(&generation_zero).context("no generation 0")?;
    ensure!(
        fronts.len() == history.len(),
        "population.csv and history.csv disagree"
    );
    Ok(History {
        fronts,
        recorded: history,
        reference,
    })
}

fn main() -> anyhow::Result<()> {
    let dir: PathBuf = std::env::args()
        .nth(1)
        .context("usage: history_hypervolume <run directory> [repeats] [objectives]")?
        .into();
    let repeats: usize = std::env::args().nth(2).map_or(Ok(1), |s| s.parse())?;
    let objectives: usize = std::env::args().nth(3).map_or(Ok(5), |s| s.parse())?;
    let history = read_history(&dir, objectives)?;
    for (generation, (front, recorded)) in history.fronts.iter().zip(&history.recorded).enumerate()
    {
        let value = hypervolume(front, &history.reference);
        ensure!(
            value.to_bits() == recorded.to_bits(),
            "generation {generation}: {value} recomputed, {recorded} in history.csv"
        );
    }
    let started = std::time::Instant::now();
    let mut checksum = 0.0;
    for _ in 0..repeats {
        for front in &history.fronts {
            checksum += hypervolume(std::hint::black_box(front), &history.reference);
        }
    }
    let points: usize = history.fronts.iter().map(Vec::len).sum();
    println!(
        "{} generations ({} front points) bit-identical to history.csv; {repeats} repeats: \
         {:.1} us per generation (checksum {checksum:e})",
        history.fronts.len(),
        points,
        1e6 * started.elapsed().as_secs_f64() / (repeats * history.fronts.len()) as f64
    );
    Ok(())
}
