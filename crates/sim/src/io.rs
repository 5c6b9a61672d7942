//! Files written atomically: to a temporary file in the target's directory, then renamed into
//! place, so a reader never sees a half-written file, whatever kills the writer.

use std::fs::File;
use std::path::{Path, PathBuf};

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

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename). Generic over the
/// writer's error so that every layer writes through this one function with its own error.
pub fn write_atomic<E: From<Error>>(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), E>,
) -> Result<(), E> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut f = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        write(&mut f)?;
        f.sync_all().map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e).into())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Like [`write_atomic`] for writers that want a path (they create the file themselves): the
/// temporary file is synced and renamed into place, or removed on error.
pub fn write_atomic_path<E: From<Error>>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_sibling(path);
    let result = (|| {
        write(&tmp)?;
        File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e).into())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
