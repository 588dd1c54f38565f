//! `mfde response`: time series of designs on the double bump or a random road
//! ([`mfde::paper::response`]), written as `response.csv` and `response.svg`.

use std::path::PathBuf;

use clap::Args;

use super::montecarlo::open_fmu;
use mfde::experiment::output::claim_output_directory;
use mfde::paper::literature::{Design, literature_point};
use mfde::paper::response::{Road, parse_design, run_response, write_response};

/// Arguments of `mfde response`.
#[derive(Debug, Args)]
pub struct ResponseArgs {
    /// A design as name=value pairs, e.g. k_ss=60000,c_ss=2000,k_s1=15000,c_s1=1000,
    /// k_s2=15000,c_s2=1000,r=0.3 (repeatable; unset parameters keep the FMU's defaults).
    #[arg(long, value_name = "NAME=VALUE,...")]
    pub design: Vec<String>,
    /// A literature point of data/literature_points.csv by label, e.g. F or "F'"
    /// (repeatable).
    #[arg(long, value_name = "LABEL")]
    pub point: Vec<String>,
    /// Road: double-bump (road_type 1 at 10 m/s), random (seed 1) or random:SEED.
    #[arg(long, default_value = "double-bump")]
    pub road: String,
    /// The FMU (default: $MFDE_FMU, then <exe dir>/../fmu/Vehicle5Dof.fmu, then
    /// ./target/fmu/Vehicle5Dof.fmu).
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `mfde response`.
pub fn run(args: &ResponseArgs) -> anyhow::Result<()> {
    let road: Road = args.road.parse()?;
    let mut designs: Vec<Design> = args
        .point
        .iter()
        .map(|label| literature_point(label).map(|p| p.to_design()))
        .collect::<Result<_, _>>()?;
    let fmu = open_fmu(args.fmu.as_deref())?;
    for (k, spec) in args.design.iter().enumerate() {
        let label = if args.design.len() == 1 {
            "design".to_owned()
        } else {
            format!("design {}", k + 1)
        };
        designs.push(parse_design(spec, &label, fmu.model_description())?);
    }
    let response = run_response(&fmu, &designs, road)?;
    let _claim = claim_output_directory(&args.out)?;
    write_response(&response, &args.out)?;
    println!(
        "{} design(s) on the {}: {} samples each; results in {}",
        designs.len(),
        road.describe(),
        response.time.len(),
        args.out.display()
    );
    Ok(())
}
