//! A calibration that can be checked: simulates Vehicle5Dof at known front-suspension
//! damping and stiffness, adds seeded Gaussian noise to the front suspension travel
//! `d_1` and writes it as `measured.csv`, beside a copy of `calibration.toml` (its
//! `rmse` objective compares `d_1` with that file); `mfde optimize --config` on the copy
//! should then find the known values again (docs/CALIBRATION.md).
//!
//! `cargo run --release --example calibration -- [DIR] [NOISE_SEED]` (defaults:
//! target/calibration, 1; the FMU from `$MFDE_FMU`, else target/fmu/Vehicle5Dof.fmu).

use mfde::experiment::reference::{synthetic_measurement, write_reference};
use mfde::fmi::Fmu;

/// The values the calibration should recover: c_s1 in N.s/m, k_s1 in N/m.
const TRUTH: [(&str, f64); 2] = [("c_s1", 1100.0), ("k_s1", 17_000.0)];
/// Standard deviation of the measurement noise on d_1, m: a fifth of the travel's RMS
/// (5 mm) on the FMU's default road.
const NOISE: f64 = 1e-3;
/// The measurement: 0 to 2 s (the configuration's stop time) at 1 kHz, a finer grid than
/// the configuration's 2 ms step, as a logger's would be.
const SAMPLING: (f64, f64) = (2.0, 1e-3);

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "target/calibration".into()));
    let seed: u64 = args.next().map_or(Ok(1), |s| s.parse())?;
    let fmu_path = std::env::var_os("MFDE_FMU").map_or_else(
        || "target/fmu/Vehicle5Dof.fmu".into(),
        std::path::PathBuf::from,
    );
    let fmu = Fmu::open(&fmu_path)?;
    let measured = synthetic_measurement(&fmu, &TRUTH, &["d_1"], SAMPLING, &[NOISE], seed)?;
    std::fs::create_dir_all(&dir)?;
    write_reference(&dir.join("measured.csv"), &measured)?;
    let config = dir.join("calibration.toml");
    std::fs::write(&config, include_str!("calibration.toml"))?;
    let rms = (measured.values[0].iter().map(|v| v * v).sum::<f64>()
        / measured.values[0].len() as f64)
        .sqrt();
    println!("measured d_1: RMS {rms:.4} m with noise {NOISE} m (seed {seed})");
    println!("now run: mfde optimize --config {}", config.display());
    Ok(())
}
