//! Running a Co-Simulation FMU over a time span, in the manner of fmpy's
//! `simulate_fmu`: set start values, initialise, step from one communication point to
//! the next while feeding interpolated inputs, record outputs, and write them as CSV in
//! fmpy's `write_csv` layout so the two tools' result files can be compared line by line.
//!
//! Communication points are `t0 + k*h`, each computed by one multiplication (summing
//! `h` would drift); the last step is shortened to end exactly at the stop time when
//! the FMU can handle a variable step size.

use super::fmu::{Fmu, FmuLogging};
use super::instance::{FmiStatus, Instance, InstanceError, LogMessage};
use super::model_description::{
    Causality, ModelDescription, ModelDescriptionError, ScalarVariable, Value, Variability,
    VariableType,
};
use super::python_float::{FloatColumn, push_python_float};
use std::io::Write;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error("{0}")]
    Settings(String),
    #[error(transparent)]
    Variable(#[from] ModelDescriptionError),
    #[error("cannot set start value '{assignment}': {reason}")]
    StartValue { assignment: String, reason: String },
    #[error("input file {path}: {reason}")]
    Input { path: String, reason: String },
    #[error("{stage} failed: {source}")]
    Fmu {
        stage: String,
        #[source]
        source: InstanceError,
    },
    #[error("cannot write the result: {0}; check the output path and free space")]
    Write(#[from] std::io::Error),
    /// The streaming writer stopped (its own error is the one reported).
    #[error("the result writer stopped")]
    WriterStopped,
}

type Result<T> = std::result::Result<T, SimulationError>;

/// Rows formatted (and, when streaming, handed over by the simulation) as one block:
/// enough work per hand-over, and small enough that the last block does not leave the
/// other formatters idle for long.
const BLOCK_ROWS: usize = 256;
/// Blocks queued between the simulation, the formatters and the writer (bounds the
/// memory when the writer is the slower one).
const BLOCKS_IN_FLIGHT: usize = 16;

/// Most rows reserved up front when recording (about 8 MB a column).
const RESERVED_ROWS_CAP: usize = 1 << 20;

/// What to simulate; `None` fields fall back to the model's DefaultExperiment.
#[derive(Clone, Debug, Default)]
pub struct SimulationSettings {
    /// Start time, s (default: DefaultExperiment startTime, else 0).
    pub start_time: Option<f64>,
    /// Stop time, s (default: DefaultExperiment stopTime, else start + 1).
    pub stop_time: Option<f64>,
    /// Communication and output interval, s (default: DefaultExperiment stepSize, else
    /// (stop - start) / 500).
    pub output_interval: Option<f64>,
    /// Relative tolerance passed to fmi2SetupExperiment (default: DefaultExperiment's).
    pub tolerance: Option<f64>,
    /// Typed start values, set before initialisation.
    pub start_values: Vec<(String, Value)>,
    /// Input signals, applied at every communication point.
    pub input: Option<InputSignals>,
    /// Variables to record (default: every output that is not a String).
    pub output_variables: Option<Vec<String>>,
    /// Pass input slopes with fmi2SetRealInputDerivatives (needs canInterpolateInputs).
    pub set_input_derivatives: bool,
    /// What the FMU may log (default: its status messages only).
    pub logging: FmuLogging,
}

/// Parses `NAME=VALUE` with the variable's type; enumerations take the item's number or
/// its name.
pub fn parse_start_value(model: &ModelDescription, assignment: &str) -> Result<(String, Value)> {
    let fail = |reason: String| SimulationError::StartValue {
        assignment: assignment.to_owned(),
        reason,
    };
    let (name, text) = assignment
        .split_once('=')
        .ok_or_else(|| fail("expected NAME=VALUE, e.g. k_ss=60000".to_owned()))?;
    let (name, text) = (name.trim(), text.trim());
    let variable = model.variable(name)?;
    if variable.variability == Variability::Constant || variable.causality == Causality::Independent
    {
        return Err(fail(format!(
            "'{name}' is {:?}/{:?}, which FMI 2.0 does not allow to set",
            variable.causality, variable.variability
        )));
    }
    if variable.causality != Causality::Input
        && variable.effective_initial() == Some(super::model_description::Initial::Calculated)
    {
        return Err(fail(format!(
            "'{name}' is calculated by the FMU (initial=calculated); only parameters, inputs and variables with initial exact or approx can be set"
        )));
    }
    let value = parse_typed(model, variable, text).map_err(fail)?;
    Ok((name.to_owned(), value))
}

fn parse_typed(
    model: &ModelDescription,
    variable: &ScalarVariable,
    text: &str,
) -> std::result::Result<Value, String> {
    match variable.kind() {
        VariableType::Real => text
            .parse()
            .map(Value::Real)
            .map_err(|_| format!("'{text}' is not a number (Real variable)")),
        VariableType::Integer => text
            .parse()
            .map(Value::Integer)
            .map_err(|_| format!("'{text}' is not a 32-bit integer (Integer variable)")),
        VariableType::Boolean => parse_bool(text)
            .map(Value::Boolean)
            .ok_or_else(|| format!("'{text}' is not a Boolean: use true/false or 1/0")),
        VariableType::String => Ok(Value::String(text.to_owned())),
        VariableType::Enumeration => {
            let items = model.enumeration_items(variable);
            if let Ok(number) = text.parse::<i32>() {
                return Ok(Value::Integer(number));
            }
            let names: Vec<String> = items
                .iter()
                .map(|i| format!("{}={}", i.value, i.name))
                .collect();
            items
                .iter()
                .find(|item| item.name == text)
                .map(|item| Value::Integer(item.value))
                .ok_or_else(|| {
                    format!(
                        "'{text}' is not an item of this enumeration; use one of: {}",
                        names.join(", ")
                    )
                })
        }
    }
}

fn parse_bool(text: &str) -> Option<bool> {
    match text.to_ascii_lowercase().as_str() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// Sampled input signals: a time column and one column per input variable.
#[derive(Clone, Debug)]
pub struct InputSignals {
    time: Vec<f64>,
    channels: Vec<InputChannel>,
}

#[derive(Clone, Debug)]
struct InputChannel {
    value_reference: u32,
    kind: VariableType,
    /// Held piecewise constant (discrete variables) rather than interpolated.
    discrete: bool,
    samples: Vec<f64>,
}

impl InputSignals {
    /// Reads a CSV file: a header row, the first column time (s, non-decreasing; a
    /// repeated time marks a jump), then one column per input variable name.
    pub fn from_csv(model: &ModelDescription, path: &Path) -> Result<Self> {
        let fail = |reason: String| SimulationError::Input {
            path: path.display().to_string(),
            reason,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| fail(e.to_string()))?;
        let header = reader.headers().map_err(|e| fail(e.to_string()))?.clone();
        if header.len() < 2 {
            return Err(fail(
                "need a header with the time column followed by at least one input name".into(),
            ));
        }
        let mut channels = header
            .iter()
            .skip(1)
            .map(|name| input_channel(model, name).map_err(&fail))
            .collect::<Result<Vec<_>>>()?;
        let mut time = Vec::new();
        for (row, record) in reader.records().enumerate() {
            let record = record.map_err(|e| fail(e.to_string()))?;
            let line = row + 2;
            let number = |column: usize| -> Result<f64> {
                let text = record.get(column).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .or_else(|| parse_bool(text).map(f64::from))
                    .ok_or_else(|| {
                        fail(format!(
                            "line {line}, column {}: '{text}' is not a number",
                            column + 1
                        ))
                    })
            };
            let t = number(0)?;
            if time.last().is_some_and(|last| t < *last) || !t.is_finite() {
                return Err(fail(format!(
                    "line {line}: time {t} is not finite or goes backwards; times must be non-decreasing"
                )));
            }
            time.push(t);
            for (index, channel) in channels.iter_mut().enumerate() {
                channel.samples.push(number(index + 1)?);
            }
        }
        if time.is_empty() {
            return Err(fail("the file has a header but no data rows".into()));
        }
        Ok(Self { time, channels })
    }

    /// Continuous inputs are linearly interpolated (slope returned too); discrete ones
    /// take the last sample at or before `t`. Outside the sampled span the first or last
    /// value is held. At a repeated time the value after the jump is used.
    fn sample(&self, channel: &InputChannel, t: f64) -> (f64, f64) {
        let after = self
            .time
            .partition_point(|&sample_time| sample_time < t || is_close(sample_time, t));
        if after == 0 {
            return (channel.samples[0], 0.0);
        }
        if after == self.time.len() || channel.discrete {
            return (channel.samples[after - 1], 0.0);
        }
        let (t0, t1) = (self.time[after - 1], self.time[after]);
        let (v0, v1) = (channel.samples[after - 1], channel.samples[after]);
        let w0 = (t1 - t) / (t1 - t0);
        (w0 * v0 + (1.0 - w0) * v1, (v1 - v0) / (t1 - t0))
    }

    fn apply(
        &self,
        instance: &mut Instance,
        t: f64,
        with_derivatives: bool,
    ) -> std::result::Result<(), InstanceError> {
        for channel in &self.channels {
            let reference = [channel.value_reference];
            let (value, slope) = self.sample(channel, t);
            match channel.kind {
                VariableType::Real => {
                    instance.set_real(&reference, &[value])?;
                    if with_derivatives && !channel.discrete {
                        instance.set_real_input_derivatives(&reference, &[slope])?;
                    }
                }
                VariableType::Boolean => instance.set_boolean(&reference, &[value != 0.0])?,
                _ => instance.set_integer(&reference, &[value.round() as i32])?,
            }
        }
        Ok(())
    }
}

fn input_channel(
    model: &ModelDescription,
    name: &str,
) -> std::result::Result<InputChannel, String> {
    let variable = model.variable(name).map_err(|e| e.to_string())?;
    if variable.causality != Causality::Input {
        return Err(format!(
            "column '{name}' is not an input of the model (its causality is {:?})",
            variable.causality
        ));
    }
    let kind = variable.kind();
    if kind == VariableType::String {
        return Err(format!(
            "input '{name}' is a String, which input files cannot carry"
        ));
    }
    Ok(InputChannel {
        value_reference: variable.value_reference,
        kind,
        discrete: kind != VariableType::Real || variable.variability == Variability::Discrete,
        samples: Vec::new(),
    })
}

/// Python's `math.isclose` with its default relative tolerance, as fmpy uses it to
/// decide whether a step reaches the stop time.
fn is_close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The recorded variables, grouped by type as fmpy does (Real, then Integer and
/// Enumeration, then Boolean; model order within a group).
#[derive(Clone, Debug, Default)]
pub struct SimulationResult {
    pub real_names: Vec<String>,
    pub integer_names: Vec<String>,
    pub boolean_names: Vec<String>,
    /// Time of each row, s.
    pub time: Vec<f64>,
    /// Row-major: `real[row * real_names.len() + column]`.
    pub real: Vec<f64>,
    pub integer: Vec<i32>,
    pub boolean: Vec<bool>,
    /// Warnings the FMU logged or returned during the run, and any run-level notes.
    pub warnings: Vec<LogMessage>,
    /// Everything the FMU logged (the last 10 000 messages), warnings included.
    pub log: Vec<LogMessage>,
}

impl SimulationResult {
    pub fn rows(&self) -> usize {
        self.time.len()
    }

    /// One Real column by name (Integer/Boolean columns are converted to f64).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let rows = 0..self.rows();
        if let Some(c) = self.real_names.iter().position(|n| n == name) {
            let n = self.real_names.len();
            return Some(rows.map(|r| self.real[r * n + c]).collect());
        }
        if let Some(c) = self.integer_names.iter().position(|n| n == name) {
            let n = self.integer_names.len();
            return Some(rows.map(|r| f64::from(self.integer[r * n + c])).collect());
        }
        let c = self.boolean_names.iter().position(|n| n == name)?;
        let n = self.boolean_names.len();
        Some(
            rows.map(|r| f64::from(u8::from(self.boolean[r * n + c])))
                .collect(),
        )
    }

    /// Writes fmpy's `write_csv` layout: a quoted header starting with `"time"`, values
    /// as Python prints them (shortest round-trip floats, `True`/`False`). Rows are
    /// formatted in parallel blocks (formatting, not writing, is the cost) and written
    /// in order, so the bytes do not depend on the thread count.
    pub fn write_csv(&self, out: &mut impl Write) -> std::io::Result<()> {
        out.write_all(self.header().as_bytes())?;
        self.write_rows(out, formatter_count())
    }

    /// The header line: the quoted names, `"time"` first.
    fn header(&self) -> String {
        let mut header = vec!["\"time\"".to_owned()];
        for name in self
            .real_names
            .iter()
            .chain(&self.integer_names)
            .chain(&self.boolean_names)
        {
            header.push(format!("\"{name}\""));
        }
        header.join(",") + "\n"
    }

    /// The CSV lines of every row, formatted by `formatters` threads.
    fn write_rows(
        &self,
        out: &mut (impl Write + ?Sized),
        formatters: usize,
    ) -> std::io::Result<()> {
        let rows = self.rows();
        let blocks = (0..rows)
            .step_by(BLOCK_ROWS)
            .map(|start| start..rows.min(start + BLOCK_ROWS));
        write_formatted_in_order(
            blocks,
            |_, block, text| self.format_rows(block, text),
            formatters,
            out,
        )
    }

    /// The CSV lines of `rows`, appended to `text`.
    fn format_rows(&self, rows: std::ops::Range<usize>, text: &mut String) {
        let (nr, ni, nb) = (
            self.real_names.len(),
            self.integer_names.len(),
            self.boolean_names.len(),
        );
        let mut columns: Vec<FloatColumn> = (0..nr).map(|_| FloatColumn::default()).collect();
        for row in rows {
            push_python_float(text, self.time[row]);
            for (column, v) in columns.iter_mut().zip(&self.real[row * nr..(row + 1) * nr]) {
                text.push(',');
                column.push(text, *v);
            }
            for v in &self.integer[row * ni..(row + 1) * ni] {
                use std::fmt::Write as _;
                let _ = write!(text, ",{v}");
            }
            for v in &self.boolean[row * nb..(row + 1) * nb] {
                text.push_str(if *v { ",True" } else { ",False" });
            }
            text.push('\n');
        }
    }

    pub fn write_csv_file(&self, path: &Path) -> Result<()> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        self.write_csv(&mut file)?;
        file.flush()?;
        Ok(())
    }
}

/// The resolved time grid of a run.
#[derive(Clone, Copy, Debug)]
struct TimeGrid {
    start: f64,
    stop: f64,
    interval: f64,
}

impl TimeGrid {
    fn resolve(model: &ModelDescription, settings: &SimulationSettings) -> Result<Self> {
        let experiment = model.default_experiment.clone().unwrap_or_default();
        let start = settings.start_time.or(experiment.start_time).unwrap_or(0.0);
        let stop = settings
            .stop_time
            .or(experiment.stop_time)
            .unwrap_or(start + 1.0);
        let interval = settings
            .output_interval
            .or(experiment.step_size)
            .unwrap_or((stop - start) / 500.0);
        if !(start.is_finite() && stop.is_finite() && stop > start) {
            return Err(SimulationError::Settings(format!(
                "the stop time ({stop}) must be finite and after the start time ({start})"
            )));
        }
        if !(interval.is_finite() && interval > 0.0) {
            return Err(SimulationError::Settings(format!(
                "the output interval must be a positive number of seconds, got {interval}"
            )));
        }
        Ok(Self {
            start,
            stop,
            interval,
        })
    }

    /// Rows a run records, for reserving the result (capped: a wrong guess only costs
    /// reallocations).
    fn expected_rows(&self) -> usize {
        let points = ((self.stop - self.start) / self.interval).ceil() + 1.0;
        points.min(RESERVED_ROWS_CAP as f64) as usize
    }

    /// Communication point `k`, clamped to the stop time when within rounding of it.
    fn point(&self, k: u64) -> f64 {
        let t = self.start + k as f64 * self.interval;
        if t > self.stop || is_close(t, self.stop) {
            self.stop
        } else {
            t
        }
    }
}

/// Which variables to record, by type, with their value references.
struct Recorder<'a> {
    /// When streaming: receives the rows recorded so far, every `BLOCK_ROWS`
    /// rows; answers false when the rows can no longer be written.
    hand_over: Option<&'a mut dyn FnMut(SimulationResult) -> bool>,
    real: Vec<u32>,
    integer: Vec<u32>,
    boolean: Vec<u32>,
    real_buffer: Vec<f64>,
    integer_buffer: Vec<i32>,
    boolean_buffer: Vec<bool>,
}

impl<'a> Recorder<'a> {
    fn new(
        model: &ModelDescription,
        requested: Option<&[String]>,
        result: &mut SimulationResult,
        hand_over: Option<&'a mut dyn FnMut(SimulationResult) -> bool>,
    ) -> Result<Self> {
        let selected: Vec<&ScalarVariable> = match requested {
            Some(names) => {
                let mut chosen = Vec::new();
                for name in names {
                    let variable = model.variable(name)?;
                    if variable.kind() == VariableType::String {
                        return Err(SimulationError::Settings(format!(
                            "'{name}' is a String variable, which result files cannot hold; leave it out of the output variables"
                        )));
                    }
                    chosen.push(variable);
                }
                // fmpy's order: model order within each type group.
                model
                    .variables()
                    .iter()
                    .filter(|v| chosen.iter().any(|c| std::ptr::eq(*c, *v)))
                    .collect()
            }
            None => model
                .outputs()
                .filter(|v| v.kind() != VariableType::String)
                .collect(),
        };
        let mut recorder = Recorder {
            hand_over,
            real: Vec::new(),
            integer: Vec::new(),
            boolean: Vec::new(),
            real_buffer: Vec::new(),
            integer_buffer: Vec::new(),
            boolean_buffer: Vec::new(),
        };
        for variable in selected.into_iter().filter(|v| v.name != "time") {
            let (names, references) = match variable.kind() {
                VariableType::Real => (&mut result.real_names, &mut recorder.real),
                VariableType::Boolean => (&mut result.boolean_names, &mut recorder.boolean),
                _ => (&mut result.integer_names, &mut recorder.integer),
            };
            names.push(variable.name.clone());
            references.push(variable.value_reference);
        }
        recorder.real_buffer = vec![0.0; recorder.real.len()];
        recorder.integer_buffer = vec![0; recorder.integer.len()];
        recorder.boolean_buffer = vec![false; recorder.boolean.len()];
        Ok(recorder)
    }

    fn reserve(&self, result: &mut SimulationResult, rows: usize) {
        result.time.reserve(rows);
        result.real.reserve(rows * self.real.len());
        result.integer.reserve(rows * self.integer.len());
        result.boolean.reserve(rows * self.boolean.len());
    }

    fn sample(
        &mut self,
        instance: &mut Instance,
        t: f64,
        result: &mut SimulationResult,
    ) -> Result<()> {
        self.read(instance, t, result)
            .map_err(at_stage("recording"))?;
        if result.rows() >= BLOCK_ROWS {
            self.hand_over_rows(result)?;
        }
        Ok(())
    }

    fn read(
        &mut self,
        instance: &mut Instance,
        t: f64,
        result: &mut SimulationResult,
    ) -> std::result::Result<(), InstanceError> {
        if !self.real.is_empty() {
            instance.get_real(&self.real, &mut self.real_buffer)?;
        }
        if !self.integer.is_empty() {
            instance.get_integer(&self.integer, &mut self.integer_buffer)?;
        }
        if !self.boolean.is_empty() {
            instance.get_boolean(&self.boolean, &mut self.boolean_buffer)?;
        }
        result.time.push(t);
        result.real.extend_from_slice(&self.real_buffer);
        result.integer.extend_from_slice(&self.integer_buffer);
        result.boolean.extend_from_slice(&self.boolean_buffer);
        Ok(())
    }

    /// When streaming, moves the recorded rows out of `result` to the receiver.
    fn hand_over_rows(&mut self, result: &mut SimulationResult) -> Result<()> {
        let Some(hand_over) = self.hand_over.as_mut() else {
            return Ok(());
        };
        if result.rows() == 0 {
            return Ok(());
        }
        // The next block's vectors are reserved whole: no growth while recording.
        fn fresh<T>(rows: &mut Vec<T>) -> Vec<T> {
            let capacity = rows.capacity();
            std::mem::replace(rows, Vec::with_capacity(capacity))
        }
        let block = SimulationResult {
            real_names: result.real_names.clone(),
            integer_names: result.integer_names.clone(),
            boolean_names: result.boolean_names.clone(),
            time: fresh(&mut result.time),
            real: fresh(&mut result.real),
            integer: fresh(&mut result.integer),
            boolean: fresh(&mut result.boolean),
            ..SimulationResult::default()
        };
        if hand_over(block) {
            Ok(())
        } else {
            Err(SimulationError::WriterStopped)
        }
    }
}

fn at_stage(stage: impl Into<String>) -> impl FnOnce(InstanceError) -> SimulationError {
    let stage = stage.into();
    move |source| SimulationError::Fmu { stage, source }
}

/// Simulates one fresh instance of `fmu` with `settings`.
pub fn simulate(fmu: &Fmu, settings: &SimulationSettings) -> Result<SimulationResult> {
    run(fmu, settings, None)
}

/// Simulates like [`simulate`] and writes [`SimulationResult::write_csv`]'s bytes to
/// `out` while the simulation runs. The FMU steps on a thread of its own and hands its
/// rows over in blocks; one formatting thread per core takes the next block and formats
/// it whole; this thread writes the formatted blocks in their order. Returns the result
/// without its rows: the names, the warnings and the log. The FMU is taken by value so
/// that, when this is its last handle, unloading it (and removing its unpacked files)
/// overlaps the writing of the last rows. If writing fails, the simulation stops and
/// the write error is returned.
pub fn simulate_to_csv(
    fmu: Fmu,
    settings: &SimulationSettings,
    out: &mut dyn Write,
) -> Result<SimulationResult> {
    let (block_sender, blocks) = std::sync::mpsc::sync_channel(BLOCKS_IN_FLIGHT);
    std::thread::scope(|scope| {
        let simulation = scope.spawn(move || {
            let mut hand_over = move |block: SimulationResult| block_sender.send(block).is_ok();
            let result = run(&fmu, settings, Some(&mut hand_over));
            drop(hand_over);
            drop(fmu);
            result
        });
        // When writing fails, the formatters stop and drop `blocks`; the simulation's
        // next hand-over then fails and it stops.
        let written = write_formatted_in_order(
            blocks.into_iter(),
            |index, block: SimulationResult, text| {
                if index == 0 {
                    text.push_str(&block.header());
                }
                block.format_rows(0..block.rows(), text);
            },
            formatter_count(),
            out,
        );
        let result = simulation
            .join()
            .expect("the simulation thread does not panic");
        written?;
        result
    })
}

/// One formatter per core.
fn formatter_count() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Formats `blocks` on `formatters` threads, each taking the next block and formatting
/// it whole (`format(index, block, text)` appends to `text`), while the calling thread
/// writes the texts to `out` in the blocks' order. Texts the writer is done with go back
/// to the formatters (fresh buffers of this size would each be mapped, and faulted in
/// page by page). On a write error the formatters stop, and `blocks` is dropped with
/// the last of them.
fn write_formatted_in_order<B>(
    blocks: impl Iterator<Item = B> + Send,
    format: impl Fn(usize, B, &mut String) + Sync,
    formatters: usize,
    out: &mut (impl Write + ?Sized),
) -> std::io::Result<()> {
    use std::sync::{Arc, Mutex};
    let blocks = Arc::new(Mutex::new(blocks.enumerate()));
    let spare_texts = Mutex::new(Vec::<String>::new());
    std::thread::scope(|scope| {
        // Created here so that a return on a write error drops the receiver before the
        // scope waits for the formatters: their next send fails and they stop.
        let (text_sender, texts) =
            std::sync::mpsc::sync_channel::<(usize, String)>(BLOCKS_IN_FLIGHT);
        for _ in 0..formatters.max(1) {
            let (blocks, text_sender) = (Arc::clone(&blocks), text_sender.clone());
            let (format, spare_texts) = (&format, &spare_texts);
            scope.spawn(move || {
                loop {
                    let next = lock(&blocks).next();
                    let Some((index, block)) = next else { break };
                    let mut text = lock(spare_texts).pop().unwrap_or_default();
                    text.clear();
                    format(index, block, &mut text);
                    if text_sender.send((index, text)).is_err() {
                        break;
                    }
                }
            });
        }
        drop((blocks, text_sender));
        let (mut waiting, mut next) = (std::collections::BTreeMap::new(), 0);
        for (index, text) in texts.iter() {
            waiting.insert(index, text);
            while let Some(text) = waiting.remove(&next) {
                out.write_all(text.as_bytes())?;
                lock(&spare_texts).push(text);
                next += 1;
            }
        }
        Ok(())
    })
}

/// A lock whose data stays valid when a holder panicked (none of ours does).
fn lock<T>(mutex: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn run(
    fmu: &Fmu,
    settings: &SimulationSettings,
    hand_over: Option<&mut dyn FnMut(SimulationResult) -> bool>,
) -> Result<SimulationResult> {
    let model = fmu.model_description();
    let grid = TimeGrid::resolve(model, settings)?;
    let capabilities = model.co_simulation();
    if settings.set_input_derivatives && !capabilities.can_interpolate_inputs {
        return Err(SimulationError::Settings(
            "input derivatives were requested but the FMU does not declare canInterpolateInputs; run without them".into(),
        ));
    }
    let mut result = SimulationResult::default();
    let streaming = hand_over.is_some();
    let mut recorder = Recorder::new(
        model,
        settings.output_variables.as_deref(),
        &mut result,
        hand_over,
    )?;
    let rows = if streaming {
        BLOCK_ROWS
    } else {
        grid.expected_rows()
    };
    recorder.reserve(&mut result, rows);
    let mut instance = fmu
        .instantiate_with_logging("mfde", settings.logging)
        .map_err(at_stage("instantiation"))?;
    let tolerance = settings
        .tolerance
        .or(model.default_experiment.as_ref().and_then(|e| e.tolerance));
    instance
        .setup_experiment(tolerance, grid.start, Some(grid.stop))
        .map_err(at_stage("fmi2SetupExperiment"))?;
    for (name, value) in &settings.start_values {
        instance
            .set_value(name, value)
            .map_err(at_stage(format!("setting start value {name}={value}")))?;
    }
    instance
        .enter_initialization_mode()
        .map_err(at_stage("initialization"))?;
    let with_derivatives = settings.set_input_derivatives;
    if let Some(input) = &settings.input {
        input
            .apply(&mut instance, grid.start, false)
            .map_err(at_stage("applying inputs at the start time"))?;
    }
    instance
        .exit_initialization_mode()
        .map_err(at_stage("initialization"))?;
    recorder.sample(&mut instance, grid.start, &mut result)?;
    step_until_stop(
        &mut instance,
        grid,
        settings.input.as_ref(),
        with_derivatives,
        &mut recorder,
        &mut result,
    )?;
    instance.terminate().map_err(at_stage("fmi2Terminate"))?;
    let run_notes = std::mem::take(&mut result.warnings);
    result.warnings = instance.warnings();
    result.warnings.extend(run_notes);
    result.log = instance.take_messages();
    recorder.hand_over_rows(&mut result)?;
    Ok(result)
}

fn step_until_stop(
    instance: &mut Instance,
    grid: TimeGrid,
    input: Option<&InputSignals>,
    with_derivatives: bool,
    recorder: &mut Recorder,
    result: &mut SimulationResult,
) -> Result<()> {
    let variable_step = instance
        .model_description()
        .co_simulation()
        .can_handle_variable_communication_step_size;
    let mut time = grid.start;
    let mut k = 0u64;
    while time < grid.stop {
        let next = grid.point(k + 1);
        let full_step = grid.start + (k + 1) as f64 * grid.interval;
        if next != full_step && !is_close(next, full_step) && !variable_step {
            result.warnings.push(LogMessage {
                status: FmiStatus::Warning,
                category: "mfde".into(),
                message: format!(
                    "stopped at t = {time}: the last step would be shorter than the output interval and the FMU cannot handle a variable step size; choose a stop time that is a multiple of the interval"
                ),
            });
            break;
        }
        if let Some(input) = input {
            input
                .apply(instance, time, with_derivatives)
                .map_err(at_stage(format!("applying inputs at t = {time}")))?;
        }
        let stepped = instance.do_step(time, next - time, true);
        let ended = instance
            .ended_by_the_model(stepped)
            .map_err(at_stage(format!("fmi2DoStep at t = {time}")))?;
        if ended {
            let last = instance
                .last_successful_time()
                .map_err(at_stage("reading the last successful time"))?;
            recorder.sample(instance, last, result)?;
            return Ok(());
        }
        time = next;
        k += 1;
        recorder.sample(instance, time, result)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::python_float::python_float;

    #[test]
    fn csv_rows_do_not_depend_on_the_thread_count() {
        let rows = 40 * BLOCK_ROWS + 7;
        let result = SimulationResult {
            real_names: vec!["x".into(), "y".into()],
            integer_names: vec!["n".into()],
            boolean_names: vec!["b".into()],
            time: (0..rows).map(|k| k as f64 * 1e-3).collect(),
            real: (0..2 * rows).map(|k| (k as f64).sin() * 1e-5).collect(),
            integer: (0..rows as i32).collect(),
            boolean: (0..rows).map(|k| k % 3 == 0).collect(),
            ..SimulationResult::default()
        };
        let text = |threads: usize| {
            let mut bytes = Vec::new();
            result.write_rows(&mut bytes, threads).unwrap();
            String::from_utf8(bytes).unwrap()
        };
        let serial = text(1);
        assert_eq!(serial.lines().count(), rows);
        assert_eq!(serial.lines().nth(3).unwrap(), {
            let x = python_float(6f64.sin() * 1e-5);
            let y = python_float(7f64.sin() * 1e-5);
            format!("0.003,{x},{y},3,True")
        });
        for threads in [2, 3, 8] {
            assert_eq!(text(threads), serial, "{threads} threads");
        }
    }

    #[test]
    fn grid_points_are_multiplied_and_clamped() {
        let grid = TimeGrid {
            start: 0.0,
            stop: 0.25,
            interval: 0.1,
        };
        assert_eq!(grid.point(3), 0.25);
        assert_eq!(grid.point(2), 2.0 * 0.1);
        let exact = TimeGrid {
            start: 0.0,
            stop: 1.0,
            interval: 1e-3,
        };
        assert_eq!(exact.point(1000), 1.0);
    }

    #[test]
    fn interpolation_holds_ends_and_takes_value_after_jump() {
        let signals = InputSignals {
            time: vec![0.0, 1.0, 1.0, 2.0],
            channels: vec![],
        };
        let channel = InputChannel {
            value_reference: 0,
            kind: VariableType::Real,
            discrete: false,
            samples: vec![0.0, 10.0, 20.0, 40.0],
        };
        assert_eq!(signals.sample(&channel, -1.0), (0.0, 0.0));
        assert_eq!(signals.sample(&channel, 0.5), (5.0, 10.0));
        assert_eq!(signals.sample(&channel, 1.0).0, 20.0);
        assert_eq!(signals.sample(&channel, 1.5), (30.0, 20.0));
        assert_eq!(signals.sample(&channel, 3.0), (40.0, 0.0));
        let held = InputChannel {
            discrete: true,
            ..channel
        };
        assert_eq!(signals.sample(&held, 0.5).0, 0.0);
    }
}
