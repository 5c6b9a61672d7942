//! A result table loaded for reading: typed column access with errors that name the file and
//! the column, row filters, and the sweep metadata it carries.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::SweepTable;
use crate::error::{Error, Result};

/// A loaded table and where it came from (for error messages).
pub struct Table {
    /// The rows.
    pub df: DataFrame,
    /// The file they were read from.
    pub path: PathBuf,
}

impl Table {
    /// Loads the evaluation table of `sweep` (`results/<sweep>.parquet`, one row per episode).
    pub fn sweep_eval(results: &Path, sweep: &str) -> Result<Self> {
        Self::sweep(results, SweepTable::Eval, sweep)
    }

    /// Loads `sweep`'s table of `kind`.
    pub fn sweep(results: &Path, kind: SweepTable, sweep: &str) -> Result<Self> {
        Self::load(results, &kind.file_name(sweep), sweep)
    }

    /// Loads `results/<file>`; a missing file names the sweep that produces it.
    pub fn load(results: &Path, file: &str, sweep: &str) -> Result<Self> {
        let path = table_path(results, file, sweep)?;
        let df = crate::results::parquet::read_parquet(&path)?;
        Ok(Table { df, path })
    }

    /// An error about this table (naming its file).
    pub fn err(&self, e: impl std::fmt::Display) -> Error {
        Error::table(&self.path, e)
    }

    fn column(&self, name: &str) -> Result<&Column> {
        self.df.column(name).map_err(|_| {
            self.err(format!(
                "no column `{name}` (columns: {})",
                self.df
                    .get_column_names()
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })
    }

    /// A numeric column as f64 (nulls are an error).
    pub fn f64s(&self, name: &str) -> Result<Vec<f64>> {
        let c = self
            .column(name)?
            .cast(&DataType::Float64)
            .map_err(|e| self.err(format!("column `{name}`: {e}")))?;
        let ca = c.f64().map_err(|e| self.err(e))?;
        (0..ca.len())
            .map(|i| {
                ca.get(i)
                    .ok_or_else(|| self.err(format!("null in column `{name}`")))
            })
            .collect()
    }

    /// The `scheme` column, every entry a registered scheme or an external one the table's
    /// results directory declares (any other is an error, so no scheme silently drops out of
    /// a figure or a summary).
    pub fn schemes(&self) -> Result<Vec<String>> {
        let names = self.strs(super::columns::job::SCHEME)?;
        let known = crate::schemes::shown(self.root())?;
        if let Some(bad) = names
            .iter()
            .find(|n| !known.iter().any(|s| s.name() == n.as_str()))
        {
            return Err(self.err(format!(
                "unknown scheme `{bad}` (registered: {}; a scheme evaluated elsewhere is declared in {})",
                crate::schemes::Scheme::valid_names(),
                crate::schemes::external::path(self.root()).display()
            )));
        }
        Ok(names)
    }

    /// The results directory the table is in.
    pub fn root(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// The schemes this table's results directory shows, in legend order.
    pub fn shown(&self) -> Result<Vec<crate::schemes::Shown>> {
        crate::schemes::shown(self.root())
    }

    /// A string column.
    pub fn strs(&self, name: &str) -> Result<Vec<String>> {
        let ca = self
            .column(name)?
            .str()
            .map_err(|e| self.err(format!("column `{name}`: {e}")))?;
        (0..ca.len())
            .map(|i| {
                ca.get(i)
                    .map(String::from)
                    .ok_or_else(|| self.err(format!("null in column `{name}`")))
            })
            .collect()
    }

    /// Column `name` as text, one entry per row: numbers as Rust prints them, text as
    /// written, a missing value as `null` (how a grid value of `null` reads in a table).
    pub fn labels(&self, name: &str) -> Result<Vec<String>> {
        let column = self.column(name)?;
        if column.dtype().is_primitive_numeric() {
            let c = column
                .cast(&DataType::Float64)
                .map_err(|e| self.err(format!("column `{name}`: {e}")))?;
            let ca = c.f64().map_err(|e| self.err(e))?;
            Ok((0..ca.len())
                .map(|i| ca.get(i).map_or("null".to_string(), |x| format!("{x}")))
                .collect())
        } else {
            self.strs(name)
        }
    }

    /// The rows where every `name=value` of the comma-separated `filter` holds (numbers compared
    /// as numbers, anything else as text).
    pub fn filtered(&self, filter: &str) -> Result<Table> {
        let mut keep = vec![true; self.height()];
        for cond in filter.split(',') {
            let (name, value) = cond
                .split_once('=')
                .ok_or_else(|| self.err(format!("filter `{cond}`: expected NAME=VALUE")))?;
            let column = self.column(name)?;
            let hits: Vec<bool> = self
                .labels(name)?
                .iter()
                .map(|x| match (x.parse::<f64>(), value.parse::<f64>()) {
                    (Ok(x), Ok(v)) if column.dtype().is_primitive_numeric() => x == v,
                    _ => x == value,
                })
                .collect();
            keep.iter_mut().zip(hits).for_each(|(k, h)| *k &= h);
        }
        let mask = BooleanChunked::from_slice("keep".into(), &keep);
        let df = self.df.filter(&mask).map_err(|e| self.err(e))?;
        if df.height() == 0 {
            return Err(self.err(format!("no rows where {filter}")));
        }
        Ok(Table {
            df,
            path: self.path.clone(),
        })
    }

    /// The value of metadata entry `key` (None when the file has none).
    pub fn metadata(&self, key: &str) -> Result<Option<String>> {
        super::parquet::read_parquet_metadata(&self.path, key)
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.df.height()
    }
}

/// The table a figure needs, with a message naming the command that produces it when
/// missing: into the same results directory, at the profile its other tables were merged at.
pub fn table_path(results: &Path, file: &str, sweep: &str) -> Result<PathBuf> {
    let p = results.join(file);
    if p.exists() {
        return Ok(p);
    }
    let profile = std::fs::read_dir(results)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|f| f.extension().is_some_and(|x| x == "parquet"))
        .find_map(|f| {
            super::parquet::read_parquet_metadata(&f, super::meta::PROFILE)
                .ok()
                .flatten()
        });
    let mut command = format!("`uav-isac sweep sweeps/{sweep}.yaml");
    if let Some(profile) = profile.filter(|p| p != "quick") {
        command.push_str(&format!(" --profile {profile}"));
    }
    if results == Path::new("results") {
        command.push_str("` (or `make figures`)");
    } else {
        command.push_str(&format!(" --results {}`", results.display()));
    }
    Err(Error::table(
        p,
        format!("missing; it is produced by {command}"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_tables_hint_names_the_results_directory() {
        let dir = std::env::temp_dir().join(format!("uav-isac-hint-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = table_path(&dir, "users.parquet", "users")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("sweeps/users.yaml --results {}`", dir.display()))
                && !e.contains("make figures"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
