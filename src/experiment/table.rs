//! Result tables: typed rows (serde structs) written through one writer, with one float
//! rule for every result file.
//!
//! **The float rule.** A number is written in the shortest form that reads back to the
//! same double, as Python's `repr(float)` writes it (`0.1`, `2.047e-36`, `1e+16`), so
//! that pandas, numpy and fmpy read exactly the value mfde computed. A missing value
//! (a failed evaluation's objectives, `F` of an algorithm without one) and NaN are an
//! empty cell; infinities are `inf` and `-inf` (the crowding distance of a front's
//! boundary members), which pandas and numpy read as infinities.
//!
//! Whole tables are written atomically ([`write_table`]). Tables that grow during a run
//! (`history.csv`, `population.csv`) are [`AppendTable`]s: each checkpoint appends its
//! rows with one `write`, and a resume first cuts the file back to the length the
//! checkpoint recorded, so the rows always match `checkpoint.json`. A row of numbers
//! only may also be queued as its text ([`AppendTable::push_number_row`]): the text the
//! serialiser would write, without its work per cell (`population.csv`'s rows).

use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Serialize, Serializer};

use super::output::write_atomically;
use crate::fmi::python_float::push_python_float;

/// A number in a result file, written by the float rule (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&float_cell(Some(self.0)))
    }
}

/// An optional number: `None` is an empty cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell(pub Option<f64>);

impl Serialize for Cell {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&float_cell(self.0))
    }
}

/// The text of one number cell by the float rule.
pub fn float_cell(value: Option<f64>) -> String {
    let mut text = String::new();
    push_float_cell(&mut text, value);
    text
}

/// [`float_cell`], appended to `out`.
pub fn push_float_cell(out: &mut String, value: Option<f64>) {
    match value {
        Some(v) if !v.is_nan() => push_python_float(out, v),
        _ => {}
    }
}

/// Serialises rows into CSV text without a header.
fn rows_text<R: Serialize>(rows: impl IntoIterator<Item = R>) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    writer.flush()?;
    Ok(writer.into_inner().map_err(|e| e.into_error())?)
}

fn header_text(header: &[String]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(header)?;
    writer.flush()?;
    Ok(writer.into_inner().map_err(|e| e.into_error())?)
}

/// Writes a whole table atomically: `header`, then one line per row.
pub fn write_table<R: Serialize>(
    path: &Path,
    header: &[String],
    rows: impl IntoIterator<Item = R>,
) -> anyhow::Result<()> {
    let mut text = header_text(header)?;
    text.extend(rows_text(rows)?);
    write_atomically(path, |out| out.write_all(&text))
}

/// A table that grows during a run: rows are queued with [`push`](Self::push) and
/// appended with one `write` by [`flush`](Self::flush); the file is never rewritten.
pub struct AppendTable {
    path: PathBuf,
    /// The rows queued since the last flush, as CSV text.
    pending: csv::Writer<Queue>,
    length: u64,
    /// The file, opened for appending at the first flush and kept open.
    file: Option<std::fs::File>,
}

impl std::fmt::Debug for AppendTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AppendTable")
            .field("path", &self.path)
            .field("length", &self.length)
            .finish()
    }
}

fn row_writer() -> csv::Writer<Queue> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Queue::default())
}

/// The rows queued since the last flush, as CSV text: the CSV writer's destination,
/// readable through the writer (`get_ref`) so that [`AppendTable::push_number_row`] can
/// append to it, in order, between the writer's rows.
#[derive(Default)]
struct Queue(std::cell::RefCell<Vec<u8>>);

impl Write for Queue {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.0.get_mut().extend_from_slice(bytes);
        Ok(bytes.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Why an appended table cannot be continued.
#[derive(Debug, thiserror::Error)]
pub enum AppendError {
    /// Reading, truncating or appending failed.
    #[error("{path}: {source}")]
    Io {
        /// The table.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// A row could not be serialised.
    #[error("{path}: {source}")]
    Csv {
        /// The table.
        path: String,
        /// The cause.
        source: csv::Error,
    },
    /// The file is shorter than the checkpoint says, or has another header.
    #[error(
        "{path} does not match the checkpoint ({reason}); it was changed after the run stopped, so the run cannot be resumed: start a new run with another --out"
    )]
    Mismatch {
        /// The table.
        path: String,
        /// What does not match.
        reason: String,
    },
}

impl AppendTable {
    /// A new table at `path` holding only `header` (an existing file is replaced).
    pub fn create(path: &Path, header: &[String]) -> anyhow::Result<AppendTable> {
        let text = header_text(header)?;
        write_atomically(path, |out| out.write_all(&text))?;
        Ok(AppendTable {
            path: path.to_owned(),
            pending: row_writer(),
            length: text.len() as u64,
            file: None,
        })
    }

    /// Continues the table at `path` from a checkpoint that recorded it `length` bytes
    /// long: checks the header and cuts off whatever was appended after the checkpoint.
    pub fn resume(path: &Path, header: &[String], length: u64) -> Result<AppendTable, AppendError> {
        let name = path.display().to_string();
        let io = |source| AppendError::Io {
            path: name.clone(),
            source,
        };
        let mismatch = |reason: String| AppendError::Mismatch {
            path: name.clone(),
            reason,
        };
        let expected = header_text(header).map_err(|source| AppendError::Csv {
            path: name.clone(),
            source,
        })?;
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io)?;
        let actual = file.metadata().map_err(io)?.len();
        if actual < length {
            return Err(mismatch(format!(
                "it has {actual} bytes, the checkpoint recorded {length}"
            )));
        }
        let mut start = vec![0; expected.len()];
        io::Read::read_exact(&mut &file, &mut start).map_err(io)?;
        if start != expected {
            return Err(mismatch("its header differs from this run's".to_owned()));
        }
        file.set_len(length).map_err(io)?;
        Ok(AppendTable {
            path: path.to_owned(),
            pending: row_writer(),
            length,
            file: None,
        })
    }

    /// Queues one row.
    pub fn push<R: Serialize>(&mut self, row: R) -> Result<(), AppendError> {
        self.pending
            .serialize(row)
            .map_err(|source| AppendError::Csv {
                path: self.path.display().to_string(),
                source,
            })
    }

    /// Queues one row given as its text: cells of numbers (integers, or floats by the
    /// float rule, or empty), comma-separated, without the line's end. Such cells never
    /// need quoting, so the text is the row [`push`](Self::push) would write, without
    /// the serialiser's work per cell (`population.csv` writes tens of thousands of
    /// rows a run).
    pub fn push_number_row(&mut self, row: &str) -> Result<(), AppendError> {
        debug_assert!(
            !row.is_empty() && !row.contains(['"', '\n', '\r']),
            "not a row of number cells: {row:?}"
        );
        // Rows queued by `push` are in the writer's buffer until flushed.
        self.pending.flush().map_err(|source| AppendError::Io {
            path: self.path.display().to_string(),
            source,
        })?;
        let mut text = self.pending.get_ref().0.borrow_mut();
        text.extend_from_slice(row.as_bytes());
        text.push(b'\n');
        Ok(())
    }

    /// Appends the queued rows with one `write` and returns the table's new length.
    pub fn flush(&mut self) -> Result<u64, AppendError> {
        let io = |source| AppendError::Io {
            path: self.path.display().to_string(),
            source,
        };
        self.pending.flush().map_err(io)?;
        let mut text = self.pending.get_ref().0.borrow_mut();
        if !text.is_empty() {
            let file = match &mut self.file {
                Some(file) => file,
                None => self.file.insert(
                    OpenOptions::new()
                        .append(true)
                        .open(&self.path)
                        .map_err(io)?,
                ),
            };
            let written = file.write_all(&text).map(|()| text.len() as u64);
            // Cleared, not replaced: the next rows reuse the buffer, where growing a new
            // one to a checkpoint's rows (200 kB of `population.csv`) cost reallocations
            // and page faults every time. Cleared on a failure too: the run stops there,
            // and a resume cuts the file back to the checkpoint's length.
            text.clear();
            self.length += written.map_err(io)?;
        }
        Ok(self.length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_the_float_rule() {
        assert_eq!(float_cell(Some(0.1)), "0.1");
        assert_eq!(float_cell(Some(2.047e-36)), "2.047e-36");
        assert_eq!(float_cell(Some(1e16)), "1e+16");
        assert_eq!(float_cell(Some(3.0)), "3.0");
        assert_eq!(float_cell(Some(f64::INFINITY)), "inf");
        assert_eq!(float_cell(Some(f64::NEG_INFINITY)), "-inf");
        assert_eq!(float_cell(Some(f64::NAN)), "");
        assert_eq!(float_cell(None), "");
        // Appended to a row: NaN adds nothing (an empty cell), a number its text.
        let mut row = String::from("3,");
        push_float_cell(&mut row, Some(f64::NAN));
        assert_eq!(row, "3,");
        push_float_cell(&mut row, Some(0.5));
        assert_eq!(row, "3,0.5");
        for v in [
            0.1 + 0.2,
            1.0 / 3.0,
            5e-324,
            f64::MAX,
            -1.7127582505535835e-05,
        ] {
            assert_eq!(
                float_cell(Some(v)).parse::<f64>().unwrap().to_bits(),
                v.to_bits()
            );
        }
    }

    #[derive(Serialize)]
    struct Row {
        generation: usize,
        values: Vec<Num>,
        missing: Cell,
    }

    #[test]
    fn rows_with_sequences_are_flat_csv_rows() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let header: Vec<String> = ["generation", "a", "b", "missing"]
            .map(String::from)
            .to_vec();
        let rows = [Row {
            generation: 2,
            values: vec![Num(0.5), Num(f64::INFINITY)],
            missing: Cell(None),
        }];
        write_table(&path, &header, rows).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "generation,a,b,missing\n2,0.5,inf,\n"
        );
    }

    #[test]
    fn number_rows_are_the_text_of_serialised_rows_in_queue_order() {
        let dir = tempfile::tempdir().unwrap();
        let header: Vec<String> = ["generation", "x", "y"].map(String::from).to_vec();
        let serialised = dir.path().join("serialised.csv");
        let mut table = AppendTable::create(&serialised, &header).unwrap();
        for (g, x, y) in [
            (0, 0.1, Some(2.5e-7)),
            (1, f64::INFINITY, None),
            (2, -3.0, Some(1e16)),
        ] {
            table.push((g, Num(x), Cell(y))).unwrap();
        }
        table.flush().unwrap();
        let mixed = dir.path().join("mixed.csv");
        let mut table = AppendTable::create(&mixed, &header).unwrap();
        table.push((0, Num(0.1), Cell(Some(2.5e-7)))).unwrap();
        table.push_number_row("1,inf,").unwrap();
        table.push((2, Num(-3.0), Cell(Some(1e16)))).unwrap();
        let length = table.flush().unwrap();
        let text = std::fs::read_to_string(&mixed).unwrap();
        assert_eq!(text, std::fs::read_to_string(&serialised).unwrap());
        assert_eq!(
            text,
            "generation,x,y\n0,0.1,2.5e-07\n1,inf,\n2,-3.0,1e+16\n"
        );
        assert_eq!(length, text.len() as u64);
    }

    #[test]
    fn an_appended_table_resumes_at_the_recorded_length() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("history.csv");
        let header: Vec<String> = ["generation", "x"].map(String::from).to_vec();
        let mut table = AppendTable::create(&path, &header).unwrap();
        table.push((0, Num(1.5))).unwrap();
        let checkpoint = table.flush().unwrap();
        table.push((1, Num(2.5))).unwrap();
        table.flush().unwrap();
        // A crash mid-append leaves half a row behind the checkpoint.
        let mut file = OpenOptions::new().append(true).open(&path).unwrap();
        file.write_all(b"2,3.").unwrap();
        let mut resumed = AppendTable::resume(&path, &header, checkpoint).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "generation,x\n0,1.5\n"
        );
        resumed.push((1, Num(4.0))).unwrap();
        resumed.flush().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "generation,x\n0,1.5\n1,4.0\n"
        );
        let other: Vec<String> = ["generation", "y"].map(String::from).to_vec();
        let err = AppendTable::resume(&path, &other, checkpoint).unwrap_err();
        assert!(err.to_string().contains("header differs"), "{err}");
        let err = AppendTable::resume(&path, &header, 10_000).unwrap_err();
        assert!(
            err.to_string().contains("the checkpoint recorded 10000"),
            "{err}"
        );
    }
}
