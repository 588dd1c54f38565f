//! (e) What the master costs per evaluation: the wall time of `mfde optimize --preset
//! paper-5obj --threads 1` (process start, FMU unpacking and loading, the optimizer, the
//! pool, the result files) minus the time the same run's evaluations take on their own.
//!
//! The run's designs are recorded once (`--per-scenario` writes every evaluated design
//! to `evaluations.csv`, in order). Each repetition then runs the command, and replays
//! its designs in this process through the importer and the FMU's C ABI with nothing
//! around them ([`AbiEvaluator`]: reset, setup, set, initialise, one step, get), checking
//! that every replayed objective equals the run's bit for bit, so that the two timings
//! are of the same work. The difference over the number of evaluations is the master's
//! cost per evaluation, in wall time and in CPU time; on a loaded machine the wall times
//! include waiting for a core, and the CPU times (the child's user + system time against
//! the replay's) are the steadier figure.

use super::child::{ChildRun, PaperRun};
use super::evaluation::{AbiEvaluator, DESIGN_VARIABLES, OBJECTIVES};
use super::memory::cpu_seconds;
use super::throughput::PRESET;
use super::{BenchConfig, BenchError};
use mfde::experiment::config::ExperimentConfig;
use mfde::experiment::presets::preset;
use mfde::fmi::Fmu;
use std::path::Path;
use std::time::Instant;

/// The designs and objectives of one recorded run, in evaluation order.
pub struct RecordedRun {
    pub designs: Vec<[f64; 7]>,
    pub objectives: Vec<[f64; 5]>,
}

/// Runs `paper` once on one thread with `--per-scenario` and reads its evaluations.
pub fn record(
    config: &BenchConfig,
    paper: &PaperRun,
    scratch: &Path,
) -> Result<RecordedRun, BenchError> {
    let out = scratch.join("recorded");
    let mut arguments = paper.arguments(1, &out);
    arguments.push("--per-scenario".to_owned());
    super::child::run_mfde(&config.mfde_binary, &arguments)?;
    read_evaluations(&out.join("evaluations.csv"))
}

fn read_evaluations(path: &Path) -> Result<RecordedRun, BenchError> {
    let broken = |reason: String| BenchError::Recorded {
        path: path.display().to_string(),
        reason,
    };
    let mut reader = csv::Reader::from_path(path).map_err(|e| broken(e.to_string()))?;
    let headers = reader.headers().map_err(|e| broken(e.to_string()))?.clone();
    let columns = |names: &[&str]| -> Result<Vec<usize>, BenchError> {
        names
            .iter()
            .map(|name| {
                headers
                    .iter()
                    .position(|h| h == *name)
                    .ok_or_else(|| broken(format!("no column `{name}`")))
            })
            .collect()
    };
    let design_columns = columns(&DESIGN_VARIABLES)?;
    let objective_columns = columns(&OBJECTIVES)?;
    let mut run = RecordedRun {
        designs: Vec::new(),
        objectives: Vec::new(),
    };
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| broken(e.to_string()))?;
        let value = |index: usize| -> Result<f64, BenchError> {
            record[index].parse().map_err(|_| {
                broken(format!(
                    "row {}: `{}` is not a number",
                    line + 2,
                    &record[index]
                ))
            })
        };
        let mut design = [0.0; 7];
        for (slot, &column) in design.iter_mut().zip(&design_columns) {
            *slot = value(column)?;
        }
        let mut objectives = [0.0; 5];
        for (slot, &column) in objectives.iter_mut().zip(&objective_columns) {
            *slot = value(column)?;
        }
        run.designs.push(design);
        run.objectives.push(objectives);
    }
    if run.designs.is_empty() {
        return Err(broken("no evaluations".to_owned()));
    }
    Ok(run)
}

/// The time of one replay.
#[derive(Clone, Copy, Debug)]
pub struct Replay {
    pub wall_seconds: f64,
    /// This process's user + system time during the replay (it runs nothing else).
    pub cpu_seconds: f64,
}

/// Every recorded design through the C ABI, one instance, timed; with the preset's
/// fixed parameters (`[parameters]`) set as its runs set them, so that the replay does
/// the same work (the peaks do not show whether the W_k filter ran, the time does).
pub fn replay(fmu: &Fmu, run: &RecordedRun) -> Result<Replay, BenchError> {
    let config = ExperimentConfig::parse(preset(PRESET)?, PRESET)?;
    let fixed = config.problem_spec(fmu.model_description())?.plan.fixed;
    let mut evaluator = AbiEvaluator::new(fmu)?.with_fixed(fixed);
    let mut replayed = Vec::with_capacity(run.designs.len());
    let cpu = || cpu_seconds().unwrap_or(f64::NAN);
    let (start, cpu_start) = (Instant::now(), cpu());
    for design in &run.designs {
        replayed.push(evaluator.evaluate(design)?);
    }
    let timed = Replay {
        wall_seconds: start.elapsed().as_secs_f64(),
        cpu_seconds: cpu() - cpu_start,
    };
    for (index, (got, want)) in replayed.iter().zip(&run.objectives).enumerate() {
        if got.map(f64::to_bits) != want.map(f64::to_bits) {
            return Err(BenchError::ReplayDiffers {
                index,
                replayed: *got,
                recorded: *want,
            });
        }
    }
    Ok(timed)
}

/// The master's cost per evaluation of one repetition, µs: `(wall, cpu)`.
pub fn cost_per_evaluation_us(run: &ChildRun, replay: &Replay, evaluations: usize) -> (f64, f64) {
    let per = |run: f64, replay: f64| (run - replay) / evaluations as f64 * 1e6;
    (
        per(run.wall_seconds, replay.wall_seconds),
        per(run.cpu_seconds, replay.cpu_seconds),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recorded_run_is_read_by_column_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("evaluations.csv");
        std::fs::write(
            &path,
            "generation,design,scenario,scenario_label,r,k_ss,c_ss,k_s1,c_s1,k_s2,c_s2,\
             peak_d_2,peak_acc_seat,peak_v_1,peak_v_2,peak_d_1,error\n\
             0,0,0,nominal,0.25,1,2,3,4,5,6,0.05,2.5,0.7,0.8,0.04,\n",
        )
        .unwrap();
        let run = read_evaluations(&path).unwrap();
        assert_eq!(run.designs, vec![[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.25]]);
        assert_eq!(run.objectives, vec![[2.5, 0.7, 0.8, 0.04, 0.05]]);
    }

    #[test]
    fn a_recording_without_a_column_or_rows_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("evaluations.csv");
        std::fs::write(&path, "k_ss,c_ss\n1,2\n").unwrap();
        let message = read_evaluations(&path).err().unwrap().to_string();
        assert!(message.contains("no column `k_s1`"), "{message}");
        std::fs::write(
            &path,
            "k_ss,c_ss,k_s1,c_s1,k_s2,c_s2,r,peak_acc_seat,peak_v_1,peak_v_2,peak_d_1,peak_d_2\n",
        )
        .unwrap();
        let message = read_evaluations(&path).err().unwrap().to_string();
        assert!(message.contains("no evaluations"), "{message}");
    }

    #[test]
    fn the_cost_is_the_difference_per_evaluation() {
        let run = ChildRun {
            wall_seconds: 3.0,
            cpu_seconds: 2.9,
            peak_rss_kb: 1,
        };
        let replay = Replay {
            wall_seconds: 2.0,
            cpu_seconds: 2.4,
        };
        let (wall, cpu) = cost_per_evaluation_us(&run, &replay, 100_000);
        assert!(
            (wall - 10.0).abs() < 1e-9 && (cpu - 5.0).abs() < 1e-9,
            "{wall} {cpu}"
        );
    }
}
