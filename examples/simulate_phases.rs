//! Where the time of one `mfde simulate` goes: opening the FMU (unzip, parse, dlopen),
//! the simulation itself, writing the CSV file, formatting alone (the same CSV written
//! to a sink), and dropping the FMU (temp dir removal).
//!
//! `cargo run --release --example simulate_phases -- [X.fmu] [runs]` (defaults:
//! target/fmu/Vehicle5Dof.fmu, 20 runs; 5 s at a 1 ms output interval, all outputs,
//! the CSV written to a fresh file in the system temp directory). Prints medians.

use mfde::fmi::Fmu;
use mfde::fmi::simulation::{SimulationSettings, simulate};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "target/fmu/Vehicle5Dof.fmu".to_owned());
    let runs: usize = args.next().map_or(Ok(20), |s| s.parse())?;
    let settings = SimulationSettings {
        stop_time: Some(5.0),
        output_interval: Some(1e-3),
        ..SimulationSettings::default()
    };
    let csv = tempfile::tempdir()?;
    let mut phases: [Vec<f64>; 5] = Default::default();
    for run in 0..runs {
        let t0 = Instant::now();
        let fmu = Fmu::open(path.as_ref())?;
        let t1 = Instant::now();
        let result = simulate(&fmu, &settings)?;
        let t2 = Instant::now();
        result.write_csv_file(&csv.path().join(format!("{run}.csv")))?;
        let t3 = Instant::now();
        result.write_csv(&mut std::io::sink())?;
        let t4 = Instant::now();
        drop(fmu);
        let t5 = Instant::now();
        let spans = [(t0, t1), (t1, t2), (t2, t3), (t3, t4), (t4, t5)];
        for (phase, (a, b)) in phases.iter_mut().zip(spans) {
            phase.push((b - a).as_secs_f64() * 1e3);
        }
    }
    for (name, mut times) in ["open", "simulate", "write_csv", "format", "drop"]
        .into_iter()
        .zip(phases)
    {
        times.sort_by(f64::total_cmp);
        println!("{name:>10}: {:.3} ms (median of {runs})", times[runs / 2]);
    }
    Ok(())
}
