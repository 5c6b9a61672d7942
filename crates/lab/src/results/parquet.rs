//! Parquet tables on disk: encoded in memory, then written atomically (`uav_isac_sim::io`),
//! with string key-value metadata; and read back.

use std::fs::File;
use std::path::Path;

use polars::prelude::*;

use crate::error::{Error, Result};
use uav_isac_sim::io::write_atomic;

/// Writes `df` as Parquet at `path` atomically, with string key-value metadata. The table is
/// encoded in memory first, so a failing disk reports its own error ("No space left on
/// device") rather than the encoder's.
pub fn write_parquet(path: &Path, df: &mut DataFrame, metadata: &[(&str, String)]) -> Result<()> {
    let kv: Vec<(String, String)> = metadata
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let mut bytes = Vec::new();
    let mut w = ParquetWriter::new(&mut bytes);
    if !kv.is_empty() {
        w = w.with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)));
    }
    w.finish(df).map_err(|e| Error::table(path, e))?;
    write_atomic(path, |f| {
        use std::io::Write;
        f.write_all(&bytes).map_err(|e| Error::io(path, e))
    })
}

/// Reads a Parquet file.
pub fn read_parquet(path: &Path) -> Result<DataFrame> {
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    ParquetReader::new(f)
        .finish()
        .map_err(|e| Error::table(path, e))
}

/// Reads the value of key-value metadata entry `key` of a Parquet file.
pub fn read_parquet_metadata(path: &Path, key: &str) -> Result<Option<String>> {
    Ok(read_parquet_key_values(path)?
        .into_iter()
        .find(|(k, _)| k == key)
        .and_then(|(_, v)| v))
}

/// Reads every key-value metadata entry of a Parquet file, in file order.
pub fn read_parquet_key_values(path: &Path) -> Result<Vec<(String, Option<String>)>> {
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = ParquetReader::new(f);
    let md = reader.get_metadata().map_err(|e| Error::table(path, e))?;
    Ok(md
        .key_value_metadata()
        .as_ref()
        .map(|kvs| {
            kvs.iter()
                .map(|kv| (kv.key.clone(), kv.value.clone()))
                .collect()
        })
        .unwrap_or_default())
}
