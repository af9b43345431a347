//! The advisory lock on a run directory. Every command that writes into a run directory holds
//! it from its first read of what it will overwrite to its last write, so two writers never mix
//! their files (a `compare.json` of one beside the `compare.md` of the other) and a check such
//! as "this run already exists" stays true until the write it guards.
//!
//! The lock is `flock(2)` on `DIR/.polebench.lock` (the standard library's `File::try_lock`),
//! which the kernel releases when the holder dies, so a killed writer never leaves the directory
//! locked. The file holds the holder's PID and command, which a refused writer names. The holder
//! removes the file before it unlocks; a writer that locked a file already removed tries again
//! on the new one, so no two processes ever hold locks on different files of one path.
//!
//! `reproduce` runs its stages as child processes under its own lock: it hands them
//! [`INHERIT_ENV`], and a child whose parent holds the lock on the same directory writes under
//! the parent's lock instead of being refused by it.

use crate::{Error, Result};
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The lock file's name inside the run directory.
pub const LOCK_FILE: &str = ".polebench.lock";

/// `PID:DIR` of a holder whose child processes write under its lock.
pub const INHERIT_ENV: &str = "POLEBENCH_RUN_LOCK_HELD";

/// A held lock; dropping it removes the lock file and releases the lock.
#[derive(Debug)]
pub struct DirLock {
    dir: PathBuf,
    /// `None` when writing under a parent process's lock.
    held: Option<(PathBuf, File)>,
    /// The directories [`lock`] created, deepest first: removed again on release while empty,
    /// so a command refused after locking leaves no directory behind.
    created: Vec<PathBuf>,
}

impl DirLock {
    /// The directory locked (as given, created if it was missing).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `(PID:DIR)` for [`INHERIT_ENV`] in a child process's environment.
    pub fn inherit_value(&self) -> Result<String> {
        let canon = std::fs::canonicalize(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        Ok(format!("{}:{}", std::process::id(), canon.display()))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if let Some((path, file)) = self.held.take() {
            // Removed while still locked: a waiting writer that then locks the removed file
            // sees that it is gone and opens the new one.
            let _ = std::fs::remove_file(&path);
            drop(file);
        }
        for d in &self.created {
            if std::fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
}

/// Lock run directory `dir` (created if missing) for `command`, or fail naming the process
/// that holds it.
pub fn lock(dir: &Path, command: &str) -> Result<DirLock> {
    let created: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect();
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::invalid("output directory", format!("{} is not writable: {e}", dir.display())))?;
    let mut out = DirLock { dir: dir.to_path_buf(), held: None, created };
    if inherited(dir) {
        return Ok(out);
    }
    let path = dir.join(LOCK_FILE);
    loop {
        let mut file = open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                // Not ours to remove: the holder's directories stay.
                out.created.clear();
                return Err(refusal(dir, &path));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(&path, e)),
        }
        if !same_file(&file, &path) {
            continue;
        }
        let who = format!("{} {command}\n", std::process::id());
        file.set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| file.write_all(who.as_bytes()))
            .and_then(|()| file.sync_data())
            .map_err(|e| Error::io(&path, e))?;
        out.held = Some((path, file));
        return Ok(out);
    }
}

/// Opened for reading and writing, created if missing, never through a symlink (a link planted
/// at the name would make the PID land outside the directory).
fn open(path: &Path) -> Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| Error::io(path, e))
}

/// Whether `file` is still the file at `path` (its holder may have removed it meanwhile).
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Whether this process's parent holds the lock on `dir` and handed it down ([`INHERIT_ENV`]).
fn inherited(dir: &Path) -> bool {
    let Ok(value) = std::env::var(INHERIT_ENV) else { return false };
    let Some((pid, held)) = value.split_once(':') else { return false };
    let parent = std::os::unix::process::parent_id();
    let canon = std::fs::canonicalize(dir).ok();
    pid.parse::<u32>().ok() == Some(parent) && canon.as_deref() == Some(Path::new(held))
}

/// The error for a directory another process holds: its PID and command, as its lock file says.
fn refusal(dir: &Path, path: &Path) -> Error {
    // The holder writes its PID just after locking: a refusal in between reads again briefly.
    let mut holder = String::new();
    for _ in 0..20 {
        holder = read_holder(path);
        if !holder.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let who = match holder.split_once(' ') {
        Some((pid, cmd)) => format!("PID {pid} (`polebench {cmd}`)"),
        None if !holder.is_empty() => format!("PID {holder}"),
        None => "another process (PID not yet written)".to_string(),
    };
    Error::Io {
        path: dir.to_path_buf(),
        source: std::io::Error::new(
            std::io::ErrorKind::WouldBlock,
            format!(
                "run directory is being written by {who}; wait for it to finish or use another directory (lock: {})",
                path.display()
            ),
        ),
    }
}

fn read_holder(path: &Path) -> String {
    let mut text = String::new();
    if let Ok(mut f) = File::open(path) {
        let _ = f.read_to_string(&mut text);
    }
    text.trim().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_naming_the_holder_and_released_on_drop() {
        let dir = std::env::temp_dir().join(format!("polebench-lock-{}", std::process::id()));
        let first = lock(&dir, "compare --runs x").unwrap();
        let text = std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap();
        assert_eq!(text, format!("{} compare --runs x\n", std::process::id()));
        // flock locks belong to the open file, so a second open in this process is refused too.
        let e = lock(&dir, "limit").unwrap_err().to_string();
        assert!(e.contains(&format!("PID {}", std::process::id())) && e.contains("compare --runs x"), "{e}");
        drop(first);
        assert!(!dir.join(LOCK_FILE).exists(), "the lock file goes with the lock");
        let again = lock(&dir, "limit").unwrap();
        assert_eq!(again.dir(), dir);
        drop(again);
        assert!(!dir.exists(), "the directory the lock created goes with it while empty");
        let kept = lock(&dir.join("a/b"), "train").unwrap();
        std::fs::write(dir.join("a/b/seed0.json"), b"{}").unwrap();
        drop(kept);
        assert!(dir.join("a/b/seed0.json").exists(), "a directory with results stays");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_symlink_at_the_lock_name_is_not_followed() {
        let dir = std::env::temp_dir().join(format!("polebench-lock-link-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let outside = dir.with_extension("outside");
        std::fs::write(&outside, b"keep").unwrap();
        std::os::unix::fs::symlink(&outside, dir.join(LOCK_FILE)).unwrap();
        assert!(lock(&dir, "x").is_err());
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep");
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_file(&outside).unwrap();
    }
}
