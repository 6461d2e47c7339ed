//! Result tables: rows of named values, written as CSV and Parquet through polars.

use polars::prelude::*;
use std::path::Path;

/// One cell of a result row.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number; non-finite values are stored as null, never as NaN.
    F64(f64),
    /// An integer count.
    Int(i64),
    /// Text.
    Str(String),
    /// A flag.
    Bool(bool),
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::F64(x)
    }
}
impl From<usize> for Value {
    fn from(x: usize) -> Self {
        Value::Int(x as i64)
    }
}
impl From<bool> for Value {
    fn from(x: bool) -> Self {
        Value::Bool(x)
    }
}
impl From<&str> for Value {
    fn from(x: &str) -> Self {
        Value::Str(x.to_string())
    }
}
impl From<String> for Value {
    fn from(x: String) -> Self {
        Value::Str(x)
    }
}

/// A row: column name → value, in column order.
pub type Row = Vec<(String, Value)>;

/// Error writing a table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// Rows disagree on their columns.
    #[error("row {row} has columns that differ from the first row")]
    Ragged {
        /// Index of the offending row.
        row: usize,
    },
    /// polars or the file system failed.
    #[error("writing {path}: {source}")]
    Write {
        /// File being written.
        path: String,
        /// Cause.
        source: PolarsError,
    },
    /// Could not create the file.
    #[error("creating {path}: {source}")]
    Io {
        /// File being written.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}

/// Build a polars DataFrame from rows that share one set of columns (types from the first
/// non-null value of each column).
pub fn to_dataframe(rows: &[Row]) -> Result<DataFrame, TableError> {
    let Some(first) = rows.first() else {
        return Ok(DataFrame::empty());
    };
    for (r, row) in rows.iter().enumerate() {
        if row.len() != first.len() || row.iter().zip(first).any(|(a, b)| a.0 != b.0) {
            return Err(TableError::Ragged { row: r });
        }
    }
    let mut columns = Vec::with_capacity(first.len());
    for (c, (name, _)) in first.iter().enumerate() {
        let cells: Vec<&Value> = rows.iter().map(|r| &r[c].1).collect();
        let name: PlSmallStr = name.as_str().into();
        let column = match cells
            .iter()
            .find(|v| !matches!(v, Value::F64(x) if !x.is_finite()))
        {
            Some(Value::Int(_)) => Column::new(
                name,
                cells
                    .iter()
                    .map(|v| {
                        if let Value::Int(i) = v {
                            Some(*i)
                        } else {
                            None
                        }
                    })
                    .collect::<Vec<_>>(),
            ),
            Some(Value::Str(_)) => Column::new(
                name,
                cells
                    .iter()
                    .map(|v| {
                        if let Value::Str(s) = v {
                            Some(s.clone())
                        } else {
                            None
                        }
                    })
                    .collect::<Vec<_>>(),
            ),
            Some(Value::Bool(_)) => Column::new(
                name,
                cells
                    .iter()
                    .map(|v| {
                        if let Value::Bool(b) = v {
                            Some(*b)
                        } else {
                            None
                        }
                    })
                    .collect::<Vec<_>>(),
            ),
            _ => Column::new(
                name,
                cells
                    .iter()
                    .map(|v| match v {
                        Value::F64(x) if x.is_finite() => Some(*x),
                        Value::Int(i) => Some(*i as f64),
                        _ => None,
                    })
                    .collect::<Vec<_>>(),
            ),
        };
        columns.push(column);
    }
    DataFrame::new(rows.len(), columns).map_err(|source| TableError::Write {
        path: "<memory>".into(),
        source,
    })
}

/// `path` with `.partial` added: where a file is written before it is renamed into place.
pub fn partial(path: &Path) -> std::path::PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(".partial");
    s.into()
}

/// Write a file through `write` under a temporary name, then rename it into place: a reader
/// (or an interrupted run) sees the old file or the new one, never half of one.
fn atomically<E>(
    path: &Path,
    write: impl FnOnce(std::fs::File) -> Result<(), E>,
    io: impl Fn(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = partial(path);
    write(std::fs::File::create(&tmp).map_err(&io)?)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Write `rows` to `<stem>.csv` and `<stem>.parquet`, each atomically.
pub fn write_csv_and_parquet(rows: &[Row], stem: &Path) -> Result<DataFrame, TableError> {
    let mut df = to_dataframe(rows)?;
    let csv = crate::plot::suffixed(stem, "csv");
    let pq = crate::plot::suffixed(stem, "parquet");
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| TableError::Io {
            path: path.clone(),
            source,
        }
    };
    let polars = |p: &Path| {
        let path = p.display().to_string();
        move |source| TableError::Write {
            path: path.clone(),
            source,
        }
    };
    atomically(
        &csv,
        |f| CsvWriter::new(f).finish(&mut df).map_err(polars(&csv)),
        io(&csv),
    )?;
    atomically(
        &pq,
        |f| {
            ParquetWriter::new(f)
                .finish(&mut df)
                .map(|_| ())
                .map_err(polars(&pq))
        },
        io(&pq),
    )?;
    Ok(df)
}

/// Write two numeric columns as CSV with a header (time series; plain I/O, no polars needed),
/// atomically.
pub fn write_series(path: &Path, names: [&str; 2], a: &[f64], b: &[f64]) -> std::io::Result<()> {
    use std::io::Write;
    atomically(
        path,
        |f| {
            let mut f = std::io::BufWriter::new(f);
            writeln!(f, "{},{}", names[0], names[1])?;
            for (x, y) in a.iter().zip(b) {
                writeln!(f, "{x:.12e},{y:.12e}")?;
            }
            f.flush()
        },
        |e| e,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_numbers_become_nulls_not_nan() {
        let rows: Vec<Row> = vec![
            vec![("a".into(), 1.0.into()), ("s".into(), "ok".into())],
            vec![("a".into(), f64::NAN.into()), ("s".into(), "failed".into())],
        ];
        let df = to_dataframe(&rows).unwrap();
        assert_eq!(df.column("a").unwrap().null_count(), 1);
    }

    #[test]
    fn ragged_rows_are_refused() {
        let rows: Vec<Row> = vec![
            vec![("a".into(), 1.0.into())],
            vec![("b".into(), 1.0.into())],
        ];
        assert!(matches!(
            to_dataframe(&rows),
            Err(TableError::Ragged { row: 1 })
        ));
    }
}

#[cfg(test)]
mod write_tests {
    use super::*;

    #[test]
    fn csv_and_parquet_hold_every_row() {
        let dir = std::env::temp_dir().join(format!("rheo-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows: Vec<Row> = (0..3)
            .map(|k| {
                vec![
                    ("omega".to_string(), Value::F64(k as f64)),
                    ("status".to_string(), Value::from("ok")),
                    ("steps".to_string(), Value::from(k as usize)),
                    ("steady".to_string(), Value::from(true)),
                    ("diagnostic".to_string(), Value::from("")),
                ]
            })
            .collect();
        write_csv_and_parquet(&rows, &dir.join("t")).unwrap();
        let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
        assert_eq!(csv.lines().count(), 4, "{csv}");
        assert!(std::fs::metadata(dir.join("t.parquet")).unwrap().len() > 0);
        std::fs::remove_dir_all(&dir).ok();
    }
}
