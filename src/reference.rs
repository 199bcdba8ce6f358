//! The thesis' data tables, embedded in the binary so that helisim works without the source
//! folder (the files live in `cases/reference/`, see its README for what was repaired).

use std::collections::BTreeMap;

/// A reference table by name.
pub const TABLES: [(&str, &str); 8] = [
    ("robots", include_str!("../cases/reference/robots.csv")),
    ("experiments_channel1", include_str!("../cases/reference/experiments_channel1.csv")),
    ("experiments_channel2", include_str!("../cases/reference/experiments_channel2.csv")),
    ("rft_channel1", include_str!("../cases/reference/rft_channel1.csv")),
    ("rft_channel2", include_str!("../cases/reference/rft_channel2.csv")),
    ("comsol_channel1_center", include_str!("../cases/reference/comsol_channel1_center.csv")),
    ("comsol_channel1_offcenter", include_str!("../cases/reference/comsol_channel1_offcenter.csv")),
    ("comsol_channel2_center", include_str!("../cases/reference/comsol_channel2_center.csv")),
];

/// Errors reading a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// A row has a different number of fields than the header.
    #[error("{table}: line {line} has {found} fields, the header has {expected}")]
    Ragged {
        /// Table name.
        table: String,
        /// 1-based line.
        line: usize,
        /// Fields found.
        found: usize,
        /// Fields expected.
        expected: usize,
    },
    /// Not CSV.
    #[error("{table}: not a CSV table: {reason}")]
    Malformed {
        /// Table name.
        table: String,
        /// What the CSV reader said.
        reason: String,
    },
    /// A column is missing.
    #[error("{table}: no column `{column}`")]
    MissingColumn {
        /// Table name.
        table: String,
        /// Column.
        column: String,
    },
    /// A cell is not a number.
    #[error("{table}: row `{row}`, column `{column}`: `{value}` is not a number")]
    NotANumber {
        /// Table name.
        table: String,
        /// Row key (first column).
        row: String,
        /// Column.
        column: String,
        /// Cell text.
        value: String,
    },
    /// A table whose conventions `cases/reference/tables.csv` does not declare.
    #[error(
        "{table}: not a declared reference table (known: {known}); its columns' meaning and signs would be guesses"
    )]
    Undeclared {
        /// Table name.
        table: String,
        /// The declared tables.
        known: String,
    },
    /// Unknown table name.
    #[error("no built-in reference table `{0}` (known: robots, experiments_channel1, experiments_channel2, rft_channel1, rft_channel2, comsol_channel1_center, comsol_channel1_offcenter, comsol_channel2_center)")]
    Unknown(String),
}

/// A CSV table: a header and rows of text cells, keyed by the first column.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Name (file stem).
    pub name: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, in file order.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Parse CSV text (RFC 4180: quoted cells may hold commas).
    pub fn parse(name: &str, text: &str) -> Result<Self, TableError> {
        let mut rd = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(text.as_bytes());
        let header: Vec<String> = rd
            .headers()
            .map_err(|e| TableError::Malformed { table: name.into(), reason: e.to_string() })?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, r) in rd.records().enumerate() {
            let r = r.map_err(|e| TableError::Malformed { table: name.into(), reason: e.to_string() })?;
            if r.iter().all(|c| c.trim().is_empty()) {
                continue;
            }
            if r.len() != header.len() {
                return Err(TableError::Ragged {
                    table: name.into(),
                    line: r.position().map_or(i + 2, |p| p.line() as usize),
                    found: r.len(),
                    expected: header.len(),
                });
            }
            rows.push(r.iter().map(str::to_string).collect());
        }
        Ok(Self { name: name.to_string(), header, rows })
    }

    /// A built-in table by name.
    pub fn builtin(name: &str) -> Result<Self, TableError> {
        let text = TABLES.iter().find(|(n, _)| *n == name).ok_or_else(|| TableError::Unknown(name.into()))?.1;
        Self::parse(name, text)
    }

    /// Index of a column.
    pub fn column(&self, column: &str) -> Result<usize, TableError> {
        self.header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| TableError::MissingColumn { table: self.name.clone(), column: column.into() })
    }

    /// Whether a column exists.
    pub fn has(&self, column: &str) -> bool {
        self.header.iter().any(|h| h == column)
    }

    /// Rows as maps from column to cell.
    pub fn records(&self) -> Vec<BTreeMap<&str, &str>> {
        self.rows
            .iter()
            .map(|r| self.header.iter().map(String::as_str).zip(r.iter().map(String::as_str)).collect())
            .collect()
    }

    /// The number in `column` of the row whose first cell is `key`; `Ok(None)` for an empty cell.
    pub fn number(&self, key: &str, column: &str) -> Result<Option<f64>, TableError> {
        let c = self.column(column)?;
        let row = self.rows.iter().find(|r| r[0] == key);
        let Some(row) = row else { return Ok(None) };
        let cell = row[c].trim();
        if cell.is_empty() {
            return Ok(None);
        }
        cell.parse().map(Some).map_err(|_| TableError::NotANumber {
            table: self.name.clone(),
            row: key.into(),
            column: column.into(),
            value: cell.into(),
        })
    }

    /// First-column keys in file order.
    pub fn keys(&self) -> Vec<&str> {
        self.rows.iter().map(|r| r[0].as_str()).collect()
    }

    /// The `flag` cell of a row, if the table has one and it is not empty.
    pub fn flag(&self, key: &str) -> Option<&str> {
        let c = self.column("flag").ok()?;
        self.rows.iter().find(|r| r[0] == key).map(|r| r[c].as_str()).filter(|s| !s.is_empty())
    }
}

/// The thesis' own numbers for a robot of an experiment set: `(U [m/s], Omega [Hz])` of its RFT
/// table for the given coefficients (`lauga` = its RFTwall columns) and of the measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisValues {
    /// The thesis' RFT result, with the frequency it used.
    pub rft: Option<(f64, f64, f64)>,
    /// The measurement (mean U, mean Omega).
    pub experiment: Option<(f64, f64)>,
}

/// Look up the thesis' values of robot `name` in channel `channel` (1 or 2).
pub fn thesis_values(channel: u8, name: &str, lauga: bool) -> ThesisValues {
    let get = |table: &str, cols: [&str; 2]| -> Option<(f64, f64)> {
        let t = Table::builtin(table).ok()?;
        Some((t.number(name, cols[0]).ok()??, t.number(name, cols[1]).ok()??))
    };
    let rft_cols = if lauga { ["U_rftwall_m_s", "Omega_rftwall_hz"] } else { ["U_rft_m_s", "Omega_rft_hz"] };
    let rft_table = format!("rft_channel{channel}");
    let rft = get(&rft_table, rft_cols).and_then(|(u, w)| {
        let f = Table::builtin(&rft_table).ok()?.number(name, "f_hz").ok()??;
        Some((u, w, f))
    });
    ThesisValues { rft, experiment: get(&format!("experiments_channel{channel}"), ["U_m_s", "Omega_hz"]) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_table_parses_and_its_numbers_are_numbers() {
        for (name, _) in TABLES {
            let t = Table::builtin(name).unwrap();
            assert!(!t.rows.is_empty(), "{name}");
            for key in t.keys() {
                for col in &t.header[1..] {
                    if col == "flag" {
                        continue;
                    }
                    t.number(key, col).unwrap_or_else(|e| panic!("{e}"));
                }
            }
        }
    }

    #[test]
    fn quoted_cells_keep_their_commas() {
        let t = Table::builtin("rft_channel1").unwrap();
        assert!(t.flag("D6").unwrap().contains("0.51667"));
        assert_eq!(t.number("D6", "f_hz").unwrap(), Some(0.8917));
    }
}
