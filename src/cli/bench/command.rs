//! `mfde bench`: mfde's speed on Vehicle5Dof, side by side with fmpy and pymoo; prints
//! the table and writes `bench.json` and `bench.md` (see the `bench` module).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::bench::{self, BenchConfig, peers};
use mfde::experiment::output::{claim_output_directory, write_atomically, write_json_atomically};

/// Arguments of `mfde bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Few repetitions and evaluations: a check that everything runs, not a measurement.
    #[arg(long)]
    pub quick: bool,
    /// Also run the Python peers (fmpy, pymoo) in benches/peers/ if python3 has them.
    #[arg(long)]
    pub peers: bool,
    /// Repetitions of every figure (the median is reported) [default: 7, --quick: 1].
    #[arg(long)]
    pub repeat: Option<usize>,
    /// Output directory for bench.json and bench.md (created if missing).
    #[arg(long, default_value = "bench")]
    pub out: PathBuf,
    /// The Vehicle5Dof FMU (build it with `cargo xtask fmu`).
    #[arg(long, default_value = "target/fmu/Vehicle5Dof.fmu")]
    pub fmu: PathBuf,
    /// Directory of the peer scripts.
    #[arg(long, default_value = peers::DEFAULT_PEERS_DIR)]
    pub peers_dir: PathBuf,
}

pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let repetitions = args.repeat.unwrap_or(if args.quick { 1 } else { 7 }).max(1);
    let config = BenchConfig {
        fmu: args.fmu.clone(),
        mfde_binary: std::env::current_exe()
            .context("cannot find the running mfde binary, which the benchmark runs again")?,
        quick: args.quick,
        repetitions,
        evaluations_per_repetition: if args.quick { 20 } else { 1000 },
        peers_dir: args.peers.then(|| args.peers_dir.clone()),
    };
    let _claim = claim_output_directory(&args.out)?;
    let report = bench::run(&config)?;
    let table = report.markdown();
    println!("{table}");
    write_json_atomically(&args.out.join("bench.json"), &report)?;
    write_atomically(&args.out.join("bench.md"), |out| {
        out.write_all(table.as_bytes())
    })?;
    eprintln!(
        "wrote {} and {}",
        args.out.join("bench.json").display(),
        args.out.join("bench.md").display()
    );
    Ok(())
}
