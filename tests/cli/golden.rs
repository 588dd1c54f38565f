//! Golden results: the numbers that refactors must not change.
//!
//! Each case runs the `mfde` binary and compares its result files with values recorded
//! before the architecture refactor (`tests/golden/`). Numbers must be bit-identical
//! when parsed as f64; their text form may differ (the result files' float rule).
//! Columns are matched by name, so a column may move; the elapsed-time column of
//! `history.csv` is not compared (it is a measurement). `population.csv` (80 x 241
//! rows) is compared through one FNV-1a digest per column over the bit patterns of its
//! parsed values, plus its row count.
//!
//! To record the golden values again (only in a commit that says why the numbers
//! changed): `MFDE_RECORD_GOLDEN=1 cargo test --test golden`.

use mfde_test_support as common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn golden_dir() -> PathBuf {
    mfde_test_support::workspace_root().join("tests/golden")
}

fn recording() -> bool {
    std::env::var_os("MFDE_RECORD_GOLDEN").is_some_and(|v| v == "1")
}

fn run_mfde(args: &[&str]) {
    let output = Command::new(env!("CARGO_BIN_EXE_mfde"))
        .env("MFDE_FMU", common::vehicle_fmu())
        .current_dir(mfde_test_support::workspace_root())
        .args(args)
        .output()
        .expect("mfde runs");
    assert!(
        output.status.success(),
        "mfde {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A CSV file as its header and rows of cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn read_table(path: &Path) -> Table {
    let (header, rows) = mfde_test_support::read_csv_table(path);
    Table { header, rows }
}

/// What a cell means, whatever its text: a number by its bits, a missing or
/// non-finite value, or text.
#[derive(Debug, PartialEq)]
enum Cell {
    Number(u64),
    NotFinite,
    Text(String),
}

fn cell(text: &str) -> Cell {
    match text.trim().parse::<f64>() {
        // +0 and -0 are told apart by their bits, like every other value.
        Ok(v) if v.is_finite() => Cell::Number(v.to_bits()),
        // Infinite crowding distances are numbers, too.
        Ok(v) if v.is_infinite() => Cell::Number(v.to_bits()),
        Ok(_) => Cell::NotFinite,
        Err(_) if text.trim().is_empty() => Cell::NotFinite,
        Err(_) => Cell::Text(text.to_owned()),
    }
}

fn fnv1a(digest: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *digest ^= u64::from(b);
        *digest = digest.wrapping_mul(0x0100_0000_01b3);
    }
}

/// One digest per column over the meaning of its cells, in row order.
fn column_digests(table: &Table) -> BTreeMap<String, String> {
    let mut digests = BTreeMap::new();
    for (k, name) in table.header.iter().enumerate() {
        let mut digest = 0xcbf2_9ce4_8422_2325_u64;
        for row in &table.rows {
            match cell(&row[k]) {
                Cell::Number(bits) => fnv1a(&mut digest, &bits.to_le_bytes()),
                Cell::NotFinite => fnv1a(&mut digest, b"non-finite"),
                Cell::Text(text) => fnv1a(&mut digest, text.as_bytes()),
            }
        }
        digests.insert(name.clone(), format!("{digest:016x}"));
    }
    digests.insert("rows".to_owned(), table.rows.len().to_string());
    digests
}

/// Compares `actual` with the golden table cell by cell, columns matched by name.
fn assert_same_values(golden: &Table, actual: &Table, what: &str, ignored: &[&str]) {
    assert_eq!(
        golden.rows.len(),
        actual.rows.len(),
        "{what}: row count changed"
    );
    for (k, name) in golden.header.iter().enumerate() {
        if ignored.contains(&name.as_str()) {
            continue;
        }
        let j = actual
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{what}: column `{name}` is gone"));
        for (r, (g, a)) in golden.rows.iter().zip(&actual.rows).enumerate() {
            assert_eq!(
                cell(&g[k]),
                cell(&a[j]),
                "{what}: row {r}, column `{name}`: golden `{}`, now `{}`",
                g[k],
                a[j]
            );
        }
    }
}

/// Copies the compared part of `file` into the golden directory.
fn record(case: &str, file: &str, table: &Table, digest_only: bool) {
    let dir = golden_dir().join(case);
    std::fs::create_dir_all(&dir).expect("golden directory");
    if digest_only {
        let json = serde_json::to_string_pretty(&column_digests(table)).expect("json");
        std::fs::write(dir.join(format!("{file}.digest.json")), json + "\n").expect("write");
    } else {
        let mut writer = csv::Writer::from_path(dir.join(file)).expect("golden file");
        writer.write_record(&table.header).expect("write");
        for row in &table.rows {
            writer.write_record(row).expect("write");
        }
        writer.flush().expect("flush");
    }
}

/// Checks (or records) one result file of one case.
fn check_file(case: &str, out: &Path, file: &str, digest_only: bool, ignored: &[&str]) {
    let actual = read_table(&out.join(file));
    if recording() {
        record(case, file, &actual, digest_only);
        return;
    }
    let what = format!("{case}/{file}");
    if digest_only {
        let path = golden_dir().join(case).join(format!("{file}.digest.json"));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let golden: BTreeMap<String, String> = serde_json::from_str(&text).expect("json");
        let now = column_digests(&actual);
        for (name, digest) in &golden {
            assert_eq!(
                now.get(name),
                Some(digest),
                "{what}: column `{name}` changed"
            );
        }
    } else {
        let golden = read_table(&golden_dir().join(case).join(file));
        assert_same_values(&golden, &actual, &what, ignored);
    }
}

fn check_optimize_run(case: &str, args: &[&str]) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("run");
    let out_arg = out.to_str().expect("utf-8 path");
    let mut all = vec!["optimize"];
    all.extend(args);
    all.extend(["--seed", "1", "--quiet", "--out", out_arg]);
    run_mfde(&all);
    check_file(case, &out, "front.csv", false, &[]);
    check_file(case, &out, "history.csv", false, &["elapsed_s"]);
    check_file(case, &out, "population.csv", true, &[]);
}

#[test]
fn paper_5obj_seed_1_is_unchanged() {
    check_optimize_run("paper-5obj", &["--preset", "paper-5obj"]);
}

#[test]
fn zdt1_is_unchanged_for_every_algorithm() {
    for algorithm in ["mfde", "mfde-plus", "nsga2", "gde3"] {
        check_optimize_run(
            &format!("zdt1-{algorithm}"),
            &["--problem", "zdt1", "--algorithm", algorithm],
        );
    }
}

#[test]
fn montecarlo_is_unchanged() {
    let dir = tempfile::tempdir().expect("temporary directory");
    let out = dir.path().join("mc");
    run_mfde(&[
        "montecarlo",
        "--designs",
        "data/literature_points.csv",
        "--roads",
        "25",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    check_file("montecarlo", &out, "montecarlo.csv", false, &[]);
    check_file("montecarlo", &out, "summary.csv", false, &[]);
    check_file("montecarlo", &out, "dominance.csv", false, &[]);
    check_file("montecarlo", &out, "measures.csv", false, &[]);
    check_file("montecarlo", &out, "winners.csv", false, &[]);
}
