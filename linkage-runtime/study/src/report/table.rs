//! Tables of numbers (and the odd text cell) and their CSV files.

use super::{write_atomic, ReportError};
pub use linkage_sim::text::format_num;
use std::path::Path;

/// One table cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Num(f64),
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Cell {
        Cell::Num(v)
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Cell {
        Cell::Text(s.to_string())
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Cell {
        Cell::Text(s)
    }
}

impl Cell {
    /// The number, or NaN for a text cell.
    pub fn as_f64(&self) -> f64 {
        match self {
            Cell::Num(v) => *v,
            Cell::Text(_) => f64::NAN,
        }
    }

    /// The text written to a CSV file: [`format_num`] for numbers, the text as is.
    pub fn to_field(&self) -> String {
        match self {
            Cell::Num(v) => format_num(*v),
            Cell::Text(s) => s.clone(),
        }
    }
}

/// A table: named columns and rows of cells, every row as wide as `columns`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// An empty table with these column names (SI units belong in the names, e.g. `tau_Nm`).
    pub fn new(columns: &[&str]) -> Table {
        Table {
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    ///
    /// # Panics
    /// If the row's width differs from the number of columns.
    pub fn push(&mut self, row: Vec<Cell>) {
        assert!(
            row.len() == self.columns.len(),
            "table row has {} cells but the table has {} columns ({})",
            row.len(),
            self.columns.len(),
            self.columns.join(", ")
        );
        self.rows.push(row);
    }

    /// Appends a row of numbers.
    ///
    /// # Panics
    /// If the row's width differs from the number of columns.
    pub fn push_nums(&mut self, row: &[f64]) {
        self.push(row.iter().map(|&v| Cell::Num(v)).collect());
    }

    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The column called `name` as numbers (text cells give NaN).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.column_index(name)?;
        Some(self.rows.iter().map(|r| r[i].as_f64()).collect())
    }

    /// Points `(x, y)` from two numeric columns, for a plot [`super::Series`].
    pub fn xy(&self, x: &str, y: &str) -> Option<Vec<(f64, f64)>> {
        let (xs, ys) = (self.column(x)?, self.column(y)?);
        Some(xs.into_iter().zip(ys).collect())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The CSV text: a header row, then the rows ([`Cell::to_field`]).
    pub fn to_csv_bytes(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.columns)?;
        for row in &self.rows {
            w.write_record(row.iter().map(Cell::to_field))?;
        }
        w.into_inner()
            .map_err(|e| csv::Error::from(std::io::Error::other(e.to_string())))
    }
}

/// Writes `table` to `path` as CSV (header row, full-precision numbers), atomically.
///
/// # Errors
/// [`ReportError::Csv`] if encoding fails, [`ReportError::Io`] if the file cannot be written.
pub fn write_csv(path: &Path, table: &Table) -> Result<(), ReportError> {
    let bytes = table.to_csv_bytes().map_err(|e| ReportError::Csv {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Reads a CSV file with a header row written by [`write_csv`] (or any other): fields that
/// parse as `f64` become [`Cell::Num`], the rest [`Cell::Text`].
///
/// # Errors
/// [`ReportError::Io`] if the file cannot be read, [`ReportError::Csv`] if it is not valid CSV
/// or its rows differ in width.
pub fn read_csv(path: &Path) -> Result<Table, ReportError> {
    let bytes = std::fs::read(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let csv_err = |e: csv::Error| ReportError::Csv {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let columns: Vec<String> = r
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(csv_err)?;
        rows.push(
            rec.iter()
                .map(|f| match f.trim().parse::<f64>() {
                    Ok(v) => Cell::Num(v),
                    Err(_) => Cell::Text(f.to_string()),
                })
                .collect(),
        );
    }
    Ok(Table { columns, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::atomic::tests::TempDir;

    fn awkward_values() -> Vec<f64> {
        vec![
            0.0,
            -0.0,
            1.0,
            -2.5,
            0.1 + 0.2,
            std::f64::consts::PI,
            1.0 / 3.0,
            1e-7,
            -1.234_567_890_123_456_7e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e16 - 2.0,
            1e16,
            6.02214076e23,
            f64::MAX,
            f64::MIN,
            12_345.678_901_234_567,
        ]
    }

    #[test]
    fn format_num_round_trips_bit_for_bit() {
        for v in awkward_values() {
            let s = format_num(v);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} -> {s}");
            assert!(s.len() <= 25, "{s}");
        }
        assert_eq!(format_num(0.25), "0.25");
        assert_eq!(format_num(-3.0), "-3");
        assert_eq!(format_num(1.5e-7), "1.5e-7");
        assert!(format_num(f64::NAN).parse::<f64>().unwrap().is_nan());
        assert_eq!(
            format_num(f64::INFINITY).parse::<f64>().unwrap(),
            f64::INFINITY
        );
        assert_eq!(
            format_num(f64::NEG_INFINITY).parse::<f64>().unwrap(),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn csv_round_trip_through_the_csv_crate() {
        let dir = TempDir::new("csv");
        let path = dir.0.join("e1_kinematics.csv");
        let mut t = Table::new(&["q_rad", "x_m", "label, with comma"]);
        let vals = awkward_values();
        for (i, &v) in vals.iter().enumerate() {
            t.push(vec![
                Cell::Num(i as f64),
                Cell::Num(v),
                Cell::from(format!("row \"{i}\"")),
            ]);
        }
        write_csv(&path, &t).unwrap();
        assert_eq!(dir.entries(), vec!["e1_kinematics.csv".to_string()]);

        let mut r = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        assert_eq!(header, vec!["q_rad", "x_m", "label, with comma"]);
        let mut n = 0;
        for (i, rec) in r.records().enumerate() {
            let rec = rec.unwrap();
            assert_eq!(rec.len(), 3);
            assert_eq!(rec[0].parse::<f64>().unwrap(), i as f64);
            let v: f64 = rec[1].parse().unwrap();
            assert_eq!(v.to_bits(), vals[i].to_bits(), "row {i}: {}", &rec[1]);
            assert_eq!(&rec[2], format!("row \"{i}\""));
            n += 1;
        }
        assert_eq!(n, vals.len());

        let back = read_csv(&path).unwrap();
        assert_eq!(back.columns, t.columns);
        assert_eq!(back.len(), t.len());
        let x = back.column("x_m").unwrap();
        for (a, b) in x.iter().zip(&vals) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn header_only_table_and_first_line() {
        let dir = TempDir::new("csv-empty");
        let path = dir.0.join("empty.csv");
        let t = Table::new(&["t_s", "tau_Nm"]);
        assert!(t.is_empty());
        write_csv(&path, &t).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "t_s,tau_Nm\n");
        let mut t = t;
        t.push_nums(&[0.5, -1.25]);
        write_csv(&path, &t).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "t_s,tau_Nm\n0.5,-1.25\n"
        );
    }

    #[test]
    fn columns_by_name() {
        let mut t = Table::new(&["a", "b"]);
        t.push_nums(&[1.0, 2.0]);
        t.push(vec![Cell::from("x"), Cell::from(4.0)]);
        assert_eq!(t.len(), 2);
        assert_eq!(t.column("b"), Some(vec![2.0, 4.0]));
        let a = t.column("a").unwrap();
        assert_eq!(a[0], 1.0);
        assert!(a[1].is_nan());
        assert_eq!(t.column("c"), None);
        assert_eq!(t.xy("b", "b").unwrap(), vec![(2.0, 2.0), (4.0, 4.0)]);
    }

    #[test]
    #[should_panic(expected = "table row has 3 cells but the table has 2 columns")]
    fn wrong_width_panics() {
        let mut t = Table::new(&["a", "b"]);
        t.push_nums(&[1.0, 2.0, 3.0]);
    }

    #[test]
    fn write_csv_error_names_the_path() {
        let dir = TempDir::new("csv-err");
        let path = dir.0.join("missing").join("x.csv");
        let err = write_csv(&path, &Table::new(&["a"])).unwrap_err();
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
    }
}
