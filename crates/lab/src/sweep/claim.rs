//! Claim files: which process runs a job. A claim is written complete and hard-linked into
//! place, kept fresh by a heartbeat while its job runs, and taken over once stale (its writer
//! dead on this host, or silent for [`CLAIM_STALE_AFTER`]); temporaries of dead writers are
//! removed.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

use super::job::Layout;
use crate::error::{Error, Result};

/// A live holder refreshes its claims' modification time this often…
const CLAIM_HEARTBEAT: Duration = Duration::from_secs(30);
/// …so a claim untouched this long was left by a dead process, on whatever host.
const CLAIM_STALE_AFTER: Duration = Duration::from_secs(600);

/// The claims this process holds, refreshed by [`heartbeat`].
static HELD_CLAIMS: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

/// A claim on a job by this process, removed when dropped.
pub(super) struct Claim(PathBuf);

impl Claim {
    fn new(path: PathBuf) -> Self {
        HELD_CLAIMS
            .lock()
            .unwrap()
            .get_or_insert_with(HashSet::new)
            .insert(path.clone());
        Claim(path)
    }
}

impl Drop for Claim {
    fn drop(&mut self) {
        if let Some(set) = HELD_CLAIMS.lock().unwrap().as_mut() {
            set.remove(&self.0);
        }
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Refreshes the modification time of every held claim until `done`.
pub(super) fn heartbeat(done: &AtomicBool) {
    let mut last = Instant::now();
    while !done.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
        if last.elapsed() < CLAIM_HEARTBEAT {
            continue;
        }
        last = Instant::now();
        let held: Vec<PathBuf> = HELD_CLAIMS
            .lock()
            .unwrap()
            .iter()
            .flatten()
            .cloned()
            .collect();
        for p in held {
            if let Ok(f) = std::fs::File::options().append(true).open(&p) {
                let _ = f.set_modified(SystemTime::now());
            }
        }
    }
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// Whether a claim file was left by a dead process: its pid is gone from this host, or (any
/// host, e.g. a requeued cluster task on another node) it has missed its heartbeats.
fn claim_is_stale(path: &Path) -> bool {
    let silent = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age > CLAIM_STALE_AFTER);
    if silent {
        return true;
    }
    let Ok(text) = std::fs::read_to_string(path) else {
        return false;
    };
    let mut it = text.split_whitespace();
    let (Some(pid), Some(host)) = (it.next(), it.next()) else {
        return false;
    };
    host == hostname() && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Claims `id`; None when a live process holds it. The claim file is written complete under a
/// temporary name and hard-linked into place, which fails if the claim exists: another process
/// never reads a half-written claim.
fn try_claim(layout: &Layout, id: &str) -> Result<Option<Claim>> {
    let path = layout.claim(id);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = uav_isac_sim::io::temp_sibling(&path);
    if let Err(e) = std::fs::write(&tmp, format!("{} {}\n", std::process::id(), hostname())) {
        // A full disk can leave a partial file: nothing of a failed claim stays behind.
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(&tmp, e));
    }
    let mut claimed = None;
    for _ in 0..2 {
        match std::fs::hard_link(&tmp, &path) {
            Ok(()) => {
                claimed = Some(Claim::new(path.clone()));
                break;
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                if claim_is_stale(&path) {
                    let _ = std::fs::remove_file(&path);
                    continue;
                }
                break;
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                return Err(Error::io(&path, e));
            }
        }
    }
    let _ = std::fs::remove_file(&tmp);
    Ok(claimed)
}

/// Claims `id`, or, while another live process holds it, waits for that process to finish it.
/// None: the job was finished elsewhere (or its claim is held by another host past the wait).
pub(super) fn claim_or_wait(layout: &Layout, id: &str, force: bool) -> Result<Option<Claim>> {
    let deadline = Instant::now() + std::time::Duration::from_secs(7 * 24 * 3600);
    loop {
        if let Some(c) = try_claim(layout, id)? {
            if layout.is_done(id) && !force {
                // Finished by the holder between our check and our claim.
                return Ok(None);
            }
            return Ok(Some(c));
        }
        if (layout.is_done(id) && !force) || Instant::now() > deadline {
            return Ok(None);
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
}

/// Removes the hidden temporary files that killed writers left anywhere under the results
/// directory (tables, job results, run directories, claims; never visible as results).
/// A file is removed only when the process that made it is no longer alive on this host.
pub fn remove_stale_temporaries(root: &Path) {
    let pid = std::process::id();
    let mut dirs = vec![root.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                dirs.push(path);
                continue;
            }
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(owner) = uav_isac_sim::io::temp_owner(&name) {
                if owner != pid && !Path::new(&format!("/proc/{owner}")).exists() {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_from_another_host_expires_without_heartbeat() {
        let root = std::env::temp_dir().join(format!("uav-isac-claims-{}", std::process::id()));
        let layout = Layout::new(&root);
        let path = layout.claim("abc");
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "1 some-other-node\n").unwrap();
        assert!(
            try_claim(&layout, "abc").unwrap().is_none(),
            "a fresh claim of another host must be respected"
        );
        let old = SystemTime::now() - CLAIM_STALE_AFTER - Duration::from_secs(5);
        std::fs::File::options()
            .append(true)
            .open(&path)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let claim = try_claim(&layout, "abc").unwrap();
        assert!(claim.is_some(), "a silent claim should be taken over");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(&std::process::id().to_string()), "{text}");
        drop(claim);
        assert!(!path.exists(), "dropping a claim removes it");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
