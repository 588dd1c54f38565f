//! Measured time series for calibration objectives (`aggregate = "rmse"` or `"mae"`
//! with `reference = "measured.csv"`): reading and checking the file, and interpolating
//! it onto the evaluation's communication grid, once, before anything runs.
//!
//! A reference file is CSV with one header row: a time column named `time` (or `t`), in
//! s and strictly increasing, and a column named after the output; other columns are
//! ignored, so one file can hold the measurements of several outputs. Its samples must
//! cover `[0, stop_time]`. They are interpolated linearly onto the
//! [`communication_points`], so the samples need not be on the simulation's grid, and a
//! file sampled on that grid is taken as it is (interpolation at a sample time returns
//! the sample).
//!
//! [`synthetic_measurement`] simulates the FMU at known parameters and adds noise, and
//! [`write_reference`] writes the series in this format: the way to check that a
//! calibration set-up recovers known parameters before trusting it on measured data
//! (`examples/calibration.rs`, docs/CALIBRATION.md).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rand::Rng;

use super::pool::{
    Aggregate, FmuPool, Plan, PlanError, Probe, Settable, TimeSeries, communication_points,
};
use super::table::{Num, write_table};
use crate::fmi::Fmu;
use crate::optim::rng::seeded;

/// The accepted names of the time column, in order of preference.
pub const TIME_COLUMNS: [&str; 2] = ["time", "t"];

/// Why a reference file cannot be used; every message names the file and the fix.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The file cannot be opened or read.
    #[error(
        "cannot read the reference {}: {error}; check the path (a relative `reference` is taken from the configuration file's directory)",
        path.display()
    )]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// Not CSV (a row with another number of cells, invalid UTF-8, ...).
    #[error(
        "reference {}: {error}; write comma-separated values with one header row and the same number of cells on every line",
        path.display()
    )]
    Csv {
        /// The file.
        path: PathBuf,
        /// csv's error, with the line.
        error: csv::Error,
    },
    /// No column named `time` or `t`.
    #[error(
        "reference {} has no time column (its columns are: {header}); name the column of sample times, in s, `time` or `t`",
        path.display()
    )]
    NoTimeColumn {
        /// The file.
        path: PathBuf,
        /// The header, comma-separated.
        header: String,
    },
    /// No column named after the output.
    #[error(
        "reference {} has no column `{column}` (its columns are: {header}); add the measured `{column}` as a column of that name",
        path.display()
    )]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The output's name.
        column: String,
        /// The header, comma-separated.
        header: String,
    },
    /// A cell of the time or the output column that is not a finite number.
    #[error(
        "reference {} line {line}, column `{column}`: `{cell}` is not a finite number; write a number (with `.` as the decimal point) in every cell of the time column and of the output's column",
        path.display()
    )]
    NotNumeric {
        /// The file.
        path: PathBuf,
        /// The line in the file (1 = the header).
        line: u64,
        /// The cell's column.
        column: String,
        /// The cell's text.
        cell: String,
    },
    /// A time not above the one before.
    #[error(
        "reference {} line {line}: time {time} does not follow {previous} on the line before; the time column must increase strictly, so sort the rows by time and remove repeated times",
        path.display()
    )]
    NotIncreasing {
        /// The file.
        path: PathBuf,
        /// The line of the offending row.
        line: u64,
        /// Its time, s.
        time: f64,
        /// The time before it, s.
        previous: f64,
    },
    /// A header and no samples.
    #[error("reference {} has no data rows; add the samples below the header", path.display())]
    NoRows {
        /// The file.
        path: PathBuf,
    },
    /// The samples start after the start time or end before the stop time.
    #[error(
        "reference {} covers [{first}, {last}] s but the simulation runs over [{start_time}, {stop_time}] s; give samples from {start_time} to at least {stop_time} s, or set [simulation] start_time and stop_time inside [{first}, {last}]",
        path.display()
    )]
    DoesNotCover {
        /// The file.
        path: PathBuf,
        /// The first sample time, s.
        first: f64,
        /// The last sample time, s.
        last: f64,
        /// The simulation's start time, s.
        start_time: f64,
        /// The simulation's stop time, s.
        stop_time: f64,
    },
}

/// One output's measured series, read and checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The file, for messages.
    pub path: PathBuf,
    /// Sample times, s, strictly increasing.
    pub time: Vec<f64>,
    /// The output's measured values, one per time.
    pub values: Vec<f64>,
}

impl Reference {
    /// Reads the column `output` of the file at `path`; see the module documentation.
    pub fn read(path: &Path, output: &str) -> Result<Reference, ReferenceError> {
        let file = std::fs::File::open(path).map_err(|error| ReferenceError::Read {
            path: path.to_owned(),
            error,
        })?;
        Reference::from_reader(file, path, output)
    }

    /// As [`read`](Self::read) from any reader; `path` names it in errors.
    pub fn from_reader(
        reader: impl Read,
        path: &Path,
        output: &str,
    ) -> Result<Reference, ReferenceError> {
        let csv_error = |error| ReferenceError::Csv {
            path: path.to_owned(),
            error,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let header = reader.headers().map_err(csv_error)?.clone();
        let listed = || header.iter().collect::<Vec<_>>().join(", ");
        let position = |name: &str| header.iter().position(|h| h == name);
        let (time_name, time_column) = TIME_COLUMNS
            .iter()
            .find_map(|&name| Some((name, position(name)?)))
            .ok_or_else(|| ReferenceError::NoTimeColumn {
                path: path.to_owned(),
                header: listed(),
            })?;
        let value_column = position(output).ok_or_else(|| ReferenceError::MissingColumn {
            path: path.to_owned(),
            column: output.to_owned(),
            header: listed(),
        })?;
        let mut reference = Reference {
            path: path.to_owned(),
            time: Vec::new(),
            values: Vec::new(),
        };
        for record in reader.records() {
            let record = record.map_err(csv_error)?;
            let line = record.position().map_or(0, csv::Position::line);
            let number = |column: usize, name: &str| {
                let cell = &record[column];
                cell.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| ReferenceError::NotNumeric {
                        path: path.to_owned(),
                        line,
                        column: name.to_owned(),
                        cell: cell.to_owned(),
                    })
            };
            let time = number(time_column, time_name)?;
            let value = number(value_column, output)?;
            if let Some(&previous) = reference.time.last()
                && time <= previous
            {
                return Err(ReferenceError::NotIncreasing {
                    path: path.to_owned(),
                    line,
                    time,
                    previous,
                });
            }
            reference.time.push(time);
            reference.values.push(value);
        }
        if reference.time.is_empty() {
            return Err(ReferenceError::NoRows {
                path: path.to_owned(),
            });
        }
        Ok(reference)
    }

    /// The reference at every communication point of a run from `start_time` to
    /// `stop_time` at `step` (what
    /// [`Probe::reference_samples`](super::pool::Probe::reference_samples) holds), or why
    /// the samples do not cover the run.
    pub fn samples(
        &self,
        (start_time, stop_time): (f64, f64),
        step: f64,
    ) -> Result<Arc<[f64]>, ReferenceError> {
        let (first, last) = (self.time[0], self.time[self.time.len() - 1]);
        if first > start_time || last < stop_time {
            return Err(ReferenceError::DoesNotCover {
                path: self.path.clone(),
                first,
                last,
                start_time,
                stop_time,
            });
        }
        Ok(self
            .interpolate(communication_points(start_time, stop_time, step))
            .into())
    }

    /// Linear interpolation at `times`, which must be increasing and inside the samples'
    /// range. At a sample time it returns that sample exactly.
    pub fn interpolate(&self, times: impl Iterator<Item = f64>) -> Vec<f64> {
        let (time, values) = (&self.time, &self.values);
        let mut j = 0;
        times
            .map(|t| {
                while j + 1 < time.len() && time[j + 1] <= t {
                    j += 1;
                }
                if time[j] == t || j + 1 == time.len() {
                    return values[j];
                }
                let weight = (t - time[j]) / (time[j + 1] - time[j]);
                values[j] + weight * (values[j + 1] - values[j])
            })
            .collect()
    }
}

/// Writes `series` as a reference file: a `time` column, then one column per probe.
pub fn write_reference(path: &Path, series: &TimeSeries) -> anyhow::Result<()> {
    let mut header = vec!["time".to_owned()];
    header.extend(series.names.iter().cloned());
    let rows = series.time.iter().enumerate().map(|(i, &t)| {
        let mut row = vec![Num(t)];
        row.extend(series.values.iter().map(|column| Num(column[i])));
        row
    });
    write_table(path, &header, rows)
}

/// A synthetic measurement: `outputs` of `fmu` simulated with the parameters `truth`
/// (the values a calibration should recover; the others keep their start values) at
/// every `step` to `stop_time`, each with Gaussian noise of standard deviation
/// `noise[k]` added ([`add_gaussian_noise`] with `seed`).
pub fn synthetic_measurement(
    fmu: &Fmu,
    truth: &[(&str, f64)],
    outputs: &[&str],
    (stop_time, step): (f64, f64),
    noise: &[f64],
    seed: u64,
) -> anyhow::Result<TimeSeries> {
    let model = fmu.model_description();
    let plan = Plan {
        fixed: truth
            .iter()
            .map(|&(name, value)| Ok((Settable::parameter(model, name)?, value)))
            .collect::<Result<_, PlanError>>()?,
        inputs: Vec::new(),
        probes: outputs
            .iter()
            .map(|name| Probe::output(model, name, Aggregate::Final))
            .collect::<Result<_, _>>()?,
        start_time: 0.0,
        stop_time,
        step,
    };
    let pool = FmuPool::new(fmu, plan, 1)?;
    let simulated = pool.time_series(&[Vec::new()]).pop();
    let mut series = simulated
        .expect("one job gives one series")
        .map_err(|e| anyhow::anyhow!("the simulation at the true parameters failed: {e}"))?;
    add_gaussian_noise(&mut series, noise, seed);
    Ok(series)
}

/// Adds independent Gaussian noise of standard deviation `standard_deviations[k]` to
/// every sample of column `k` of `series`, drawn from the generator seeded with `seed`
/// (the optimizer's ChaCha8, so the same seed gives the same noise everywhere).
pub fn add_gaussian_noise(series: &mut TimeSeries, standard_deviations: &[f64], seed: u64) {
    let mut rng = seeded(seed);
    for (column, &sd) in series.values.iter_mut().zip(standard_deviations) {
        for value in column {
            // Box-Muller; 1 - u is in (0, 1], so its logarithm is finite.
            let radius = (-2.0 * (1.0 - rng.random::<f64>()).ln()).sqrt();
            let angle = std::f64::consts::TAU * rng.random::<f64>();
            *value += sd * radius * angle.cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, output: &str) -> Result<Reference, ReferenceError> {
        Reference::from_reader(text.as_bytes(), Path::new("measured.csv"), output)
    }

    #[test]
    fn interpolation_is_exact_for_a_linear_reference() {
        // Samples off the grid, unevenly spaced, beyond both ends.
        let time = [-0.3, 0.0, 0.137, 0.5, 0.501, 1.29, 2.0, 2.7];
        let line = |t: f64| 0.25 - 1.5 * t;
        let mut text = String::from("time,d_1\n");
        for t in time {
            text.push_str(&format!("{t},{}\n", line(t)));
        }
        let reference = parse(&text, "d_1").expect("valid");
        let samples = reference.samples((0.0, 2.0), 0.01).expect("covers");
        let grid: Vec<f64> = communication_points(0.0, 2.0, 0.01).collect();
        assert_eq!(samples.len(), grid.len());
        assert_eq!(samples.len(), 201);
        for (&t, &r) in grid.iter().zip(samples.iter()) {
            assert!((r - line(t)).abs() <= 1e-15, "at {t}: {r} vs {}", line(t));
        }
        // At a sample time, the sample itself.
        assert_eq!(
            reference.interpolate([0.5, 2.0].into_iter()),
            [line(0.5), line(2.0)]
        );
    }

    #[test]
    fn a_run_from_a_later_start_reads_the_reference_from_there() {
        let line = |t: f64| 3.0 + 2.0 * t;
        let text: String = std::iter::once("time,y\n".to_owned())
            .chain(
                (0..=40).map(|i| format!("{},{}\n", 0.1 * f64::from(i), line(0.1 * f64::from(i)))),
            )
            .collect();
        let reference = parse(&text, "y").expect("valid");
        let grid: Vec<f64> = communication_points(1.5, 3.0, 0.5).collect();
        assert_eq!(grid, [1.5, 2.0, 2.5, 3.0]);
        let samples = reference.samples((1.5, 3.0), 0.5).expect("covers");
        assert_eq!(samples.len(), 4);
        for (&t, &r) in grid.iter().zip(samples.iter()) {
            assert!((r - line(t)).abs() <= 1e-12, "at {t}: {r} vs {}", line(t));
        }
    }

    #[test]
    fn a_reference_on_the_grid_is_taken_as_it_is() {
        let grid: Vec<f64> = communication_points(0.0, 1.0, 0.3).collect();
        assert_eq!(grid, [0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
        let mut text = String::from("t,a_column,y\n");
        for (i, t) in grid.iter().enumerate() {
            text.push_str(&format!("{t},x,{}\n", (i * i) as f64));
        }
        let samples = parse(&text, "y").expect("valid").samples((0.0, 1.0), 0.3);
        assert_eq!(&*samples.expect("covers"), [0.0, 1.0, 4.0, 9.0, 16.0]);
    }

    #[test]
    fn every_problem_names_the_file_the_place_and_the_fix() {
        let cases = [
            (
                "time,d_2\n0,1\n",
                "d_1",
                &["no column `d_1`", "time, d_2", "add the measured `d_1`"][..],
            ),
            ("x,d_1\n0,1\n", "d_1", &["no time column", "`time` or `t`"]),
            (
                "time,d_1\n0,1\n0.5,oops\n",
                "d_1",
                &["line 3, column `d_1`", "`oops` is not a finite number"],
            ),
            (
                "time,d_1\n0,1\n,2\n",
                "d_1",
                &["line 3, column `time`", "`` is not"],
            ),
            (
                "time,d_1\n0,1\n1,nan\n",
                "d_1",
                &["line 3", "`nan` is not a finite number"],
            ),
            (
                "time,d_1\n0,1\n1,2\n0.5,3\n",
                "d_1",
                &["line 4: time 0.5 does not follow 1", "sort the rows"],
            ),
            (
                "time,d_1\n0,1\n0,2\n",
                "d_1",
                &["line 3: time 0 does not follow 0", "remove repeated times"],
            ),
            (
                "time,d_1\n0,1\n1\n",
                "d_1",
                &["measured.csv", "same number of cells"],
            ),
            ("time,d_1\n", "d_1", &["no data rows"]),
        ];
        for (text, output, expected) in cases {
            let err = parse(text, output).expect_err(text).to_string();
            assert!(err.contains("reference measured.csv"), "{err}");
            for part in expected {
                assert!(err.contains(part), "{part:?} not in: {err}");
            }
        }
    }

    #[test]
    fn samples_that_do_not_cover_the_run_are_refused() {
        let reference = parse("time,y\n0.1,1\n1,2\n", "y").expect("valid");
        let err = reference
            .samples((0.0, 1.0), 0.1)
            .expect_err("starts late")
            .to_string();
        assert!(
            err.contains("covers [0.1, 1] s") && err.contains("from 0"),
            "{err}"
        );
        // From a later start time the same samples cover the run.
        let from_there = reference.samples((0.1, 1.0), 0.1).expect("covers");
        assert_eq!(from_there.len(), 10);
        let reference = parse("time,y\n0,1\n0.9,2\n", "y").expect("valid");
        let err = reference
            .samples((0.0, 1.0), 0.1)
            .expect_err("ends early")
            .to_string();
        assert!(
            err.contains("[0, 1] s") && err.contains("stop_time inside [0, 0.9]"),
            "{err}"
        );
    }

    #[test]
    fn a_written_series_reads_back_with_its_noise() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("measured.csv");
        let mut series = TimeSeries {
            names: vec!["a".into(), "b".into()],
            time: vec![0.0, 0.5, 1.0],
            values: vec![vec![1.0; 3], vec![2.0; 3]],
        };
        add_gaussian_noise(&mut series, &[0.1, 0.0], 7);
        assert!(
            series.values[0]
                .iter()
                .all(|v| *v != 1.0 && (v - 1.0).abs() < 1.0)
        );
        assert_eq!(series.values[1], [2.0; 3]);
        write_reference(&path, &series).expect("writes");
        let a = Reference::read(&path, "a").expect("reads");
        assert_eq!(
            (a.time, a.values),
            (series.time.clone(), series.values[0].clone())
        );
        let err = Reference::read(&dir.path().join("none.csv"), "a").expect_err("missing");
        assert!(err.to_string().contains("check the path"), "{err}");
    }
}
