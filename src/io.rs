//! Parquet tables on disk: written to a temporary file in the target's directory and renamed
//! into place, so a reader never sees a half-written file, whatever kills the writer.

use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::error::{Error, Result};

/// The marker of a temporary file's name: `.<name>.tmp-<pid>-<n>[.<ext>]`.
pub const TEMP_MARKER: &str = ".tmp-";

/// A temporary sibling of `path`, unique to this process and call: hidden, named after the
/// writer's pid (so a later run can tell a dead writer's leftovers), and with `path`'s
/// extension (writers that pick a format by extension, such as image encoders, still work).
pub fn temp_sibling(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let unique = COUNTER.fetch_add(1, Ordering::Relaxed);
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(
        ".{name}{TEMP_MARKER}{}-{unique}{ext}",
        std::process::id()
    ))
}

/// The pid of the process that made temporary file `name`, if it is one of [`temp_sibling`]'s.
pub fn temp_owner(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    name.rsplit_once(TEMP_MARKER)?
        .1
        .split('-')
        .next()?
        .parse()
        .ok()
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut File) -> Result<()>) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut f = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        write(&mut f)?;
        f.sync_all().map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Like [`write_atomic`] for writers that want a path (they create the file themselves): the
/// temporary file is synced and renamed into place, or removed on error.
pub fn write_atomic_path(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        write(&tmp)?;
        File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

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
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = ParquetReader::new(f);
    let md = reader.get_metadata().map_err(|e| Error::table(path, e))?;
    Ok(md
        .key_value_metadata()
        .as_ref()
        .and_then(|kvs| kvs.iter().find(|kv| kv.key == key))
        .and_then(|kv| kv.value.clone()))
}
