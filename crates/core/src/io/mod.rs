//! Files: every result is written atomically (a temporary file in the same directory, synced,
//! then renamed over the target), so an interrupted write never leaves a half-written result
//! and never destroys the previous one.

pub mod float;

use crate::{Error, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically, creating parent directories as needed.
///
/// The temporary is created exclusively (`O_EXCL`, never through a symlink) in the target's
/// directory by `tempfile`, named `.NAME.PID.RANDOM.tmp`: the random part makes the name
/// unpredictable, and the PID lets a later run tell a dead writer's leftover from a live one's
/// (see `study::runner::remove_stale_temporaries`). It is synced, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::invalid("output path", format!("{} has no file name", path.display())))?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let prefix = temporary_prefix(&name.to_string_lossy());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // What `File::create` gives (0666 less the umask), not tempfile's private 0600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder.tempfile_in(dir).map_err(|e| Error::io(dir, e))?;
    tmp.write_all(bytes).and_then(|()| tmp.as_file().sync_all()).map_err(|e| Error::io(path, e))?;
    // On failure the temporary is dropped, which removes it.
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// `.NAME.PID.`: the start of every temporary [`write_atomic`] makes for a file `NAME`.
pub fn temporary_prefix(name: &str) -> String {
    format!(".{name}.{}.", std::process::id())
}

/// The PID in the name of a temporary [`write_atomic`] made (`.NAME.PID.RANDOM.tmp`), or an
/// earlier build made (`.NAME.PID.tmp`), if `name` is one.
pub fn temporary_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (head, last) = rest.rsplit_once('.')?;
    let current = head.rsplit_once('.').and_then(|(_, pid)| pid.parse().ok());
    current.or_else(|| last.parse().ok())
}

/// Remove, anywhere under `dir`, the temporaries a process `pid` (now dead) left; returns them.
pub fn remove_temporaries_of(dir: &Path, pid: u32) -> Vec<std::path::PathBuf> {
    let mut removed = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(path);
            } else if temporary_pid(&e.file_name().to_string_lossy()) == Some(pid)
                && std::fs::remove_file(&path).is_ok()
            {
                removed.push(path);
            }
        }
    }
    removed
}

/// FNV-1a 64 of `bytes`, continuing from `h` (start with [`FNV_OFFSET`]): the checksum the
/// checkpoints and the run files carry. It detects damage, not tampering.
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// FNV-1a 64's starting value.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// `bytes`' FNV-1a 64 as 16 hex digits.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(FNV_OFFSET, bytes))
}

/// Lower-case hex SHA-256 of `bytes`: what identifies a policy file's contents (zoo manifests,
/// `compare.json`, the leaderboard's reuse).
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Serialise `value` as pretty JSON and write it atomically.
pub fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    write_atomic(path, json_text(path, value)?.as_bytes())
}

/// Serialise `value` as the pretty JSON [`write_json`] writes.
pub fn json_text<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<String> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::Corrupt { path: path.into(), detail: format!("cannot serialise: {e}") })?;
    text.push('\n');
    Ok(text)
}

/// Write two files that belong together (a result's `.json` and its `.md`), each atomically,
/// `first` then `second`. The pair is one result only under the run directory's lock
/// ([`crate::lock`]), which every caller holds.
pub fn write_pair(first: (&Path, &[u8]), second: (&Path, &[u8])) -> Result<()> {
    write_atomic(first.0, first.1)?;
    pause_between_writes();
    write_atomic(second.0, second.1)
}

/// The one test hook of the concurrency test: `POLEBENCH_TEST_PAUSE_BETWEEN_WRITES_MS` holds a
/// writer between the two files of a pair, where a second writer without the lock would mix
/// them.
fn pause_between_writes() {
    let ms = std::env::var("POLEBENCH_TEST_PAUSE_BETWEEN_WRITES_MS").ok().and_then(|v| v.parse::<u64>().ok());
    if let Some(ms) = ms {
        std::thread::sleep(std::time::Duration::from_millis(ms.min(60_000)));
    }
}

/// Read and parse a JSON file, reporting a missing file as I/O and bad contents as corrupt.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Corrupt {
        path: path.into(),
        detail: format!("not valid JSON for this file: {e}"),
    })
}

/// Fail early, with the directory named, if `dir` cannot be created or written. The probe is
/// a file of a name no other process picks (`tempfile`: random, created exclusively), so two
/// processes starting on one directory do not collide on it.
pub fn check_writable(dir: &Path) -> Result<()> {
    let r = std::fs::create_dir_all(dir)
        .and_then(|()| tempfile::Builder::new().prefix(".polebench-write-test-").tempfile_in(dir))
        .and_then(|probe| probe.close());
    r.map_err(|e| Error::invalid("output directory", format!("{} is not writable: {e}", dir.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("polebench-io-{}", std::process::id()));
        let path = dir.join("sub/x.json");
        write_json(&path, &vec![1, 2, 3]).unwrap();
        write_json(&path, &vec![4]).unwrap();
        let back: Vec<i32> = read_json(&path).unwrap();
        assert_eq!(back, vec![4]);
        let leftovers = std::fs::read_dir(path.parent().unwrap()).unwrap().count();
        assert_eq!(leftovers, 1);
        assert!(matches!(read_json::<Vec<i32>>(&dir.join("missing.json")), Err(Error::Io { .. })));
        std::fs::write(&path, "{not json").unwrap();
        assert!(matches!(read_json::<Vec<i32>>(&path), Err(Error::Corrupt { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporary_names_give_their_pid() {
        assert_eq!(
            temporary_pid(&format!("{}Ab3xYz.tmp", temporary_prefix("seed1.json"))),
            Some(std::process::id())
        );
        assert_eq!(temporary_pid(".report.html.77.tmp"), Some(77));
        assert_eq!(temporary_pid(".seed1.json.77.Q9wErt.tmp"), Some(77));
        assert_eq!(temporary_pid("seed1.json"), None);
        assert_eq!(temporary_pid(".x.tmp"), None);
    }

    /// Issue 15: the temporary was `.NAME.PID.tmp`, opened following symlinks, so a link
    /// planted at the next name made a write land outside the directory given.
    #[cfg(unix)]
    #[test]
    fn a_planted_symlink_at_the_old_temporary_name_is_not_followed() {
        let dir = std::env::temp_dir().join(format!("polebench-io-link-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("out")).unwrap();
        let outside = dir.join("outside.txt");
        std::fs::write(&outside, "untouched").unwrap();
        let planted = dir.join(format!("out/.x.svg.{}.tmp", std::process::id()));
        std::os::unix::fs::symlink(&outside, &planted).unwrap();
        write_atomic(&dir.join("out/x.svg"), b"<svg/>").unwrap();
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "untouched");
        assert_eq!(std::fs::read(dir.join("out/x.svg")).unwrap(), b"<svg/>");
        // Only the result and the planted link (left alone) are in the directory.
        assert_eq!(std::fs::read_dir(dir.join("out")).unwrap().count(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
