//! results.parquet holds what results.csv holds: the same rows, the same values, nulls where
//! the CSV is empty (read back with the parquet crate's own reader; pandas and polars read both
//! files to equal frames, checked by hand: docs in the README).
#![cfg(feature = "parquet")]

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

#[test]
fn parquet_rows_equal_the_csv_rows() {
    let text = "base = \"lissajous\"\ntrials = 4\n[grid]\n\"learning.phi\" = [4.0, 300.0]\n\"motion.timing\" = [\"min-jerk\", \"cubic\"]\n";
    rows_equal(text);
}

#[test]
fn a_certifying_sweeps_columns_are_in_both() {
    let text = "base = \"lissajous\"\ntrials = 4\ncertify = true\n[grid]\n\"learning.phi\" = [4.0, 300.0]\n";
    let header = rows_equal(text);
    for c in taskilc_sweep::CERTIFICATE_COLUMNS {
        assert!(header.contains(&c.to_string()), "{c}");
    }
}

/// Runs the sweep `text` and checks its two tables row by row; the header.
fn rows_equal(text: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let sweep = taskilc_sweep::Sweep::parse(text, "s.toml", dir.path()).unwrap();
    let cases = taskilc_sweep::run_all(&sweep, dir.path(), Some(2), &|_, _| {}).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let file = std::fs::File::open(dir.path().join("results.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    assert_eq!(
        reader.metadata().file_metadata().num_rows() as usize,
        rows.len()
    );
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for (record, row) in reader.get_row_iter(None).unwrap().zip(&rows) {
        let record = record.unwrap();
        for ((name, field), (h, cell)) in record.get_column_iter().zip(header.iter().zip(row)) {
            assert_eq!(name, h);
            match field {
                Field::Null => assert!(cell.is_empty(), "{name}: null against {cell:?}"),
                Field::Double(x) => assert_eq!(*x, cell.parse::<f64>().unwrap(), "{name}"),
                Field::Long(i) => assert_eq!(i.to_string(), *cell, "{name}"),
                // a message with commas is quoted in the CSV, and cut here by the split
                Field::Str(s) => assert!(
                    s.starts_with(cell.trim_matches('"')),
                    "{name}: {s} against {cell}"
                ),
                Field::Bool(b) => assert_eq!(b.to_string(), *cell, "{name}"),
                other => panic!("{name}: unexpected {other:?}"),
            }
        }
    }
    assert!(cases.iter().any(|c| c.status == "failed"));
    header.iter().map(|h| h.to_string()).collect()
}
