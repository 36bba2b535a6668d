//! One writer per output folder: an advisory lock (`flock`) on `.<name>.lock` beside the
//! folder, holding the writer's pid.
//!
//! The lock file sits beside the folder, not in it, because the folder itself is
//! replaced when a set is committed. The kernel releases the lock when its holder dies
//! however it dies, so a lock file left by a dead process is simply taken over; its pid is
//! kept in [`DirLock::stale_pid`] for the report.

use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The lock on one output folder, released (and its file removed) on drop.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
    /// The pid a dead run left in the lock file, when this lock was taken over.
    pub stale_pid: Option<u32>,
}

/// `<parent>/.<name>.lock` for the folder `dir` (an absolute path with a file name).
pub fn lock_path(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!(".{name}.lock"))
}

fn write_error(path: &Path, reason: std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        reason,
    }
}

impl DirLock {
    /// Take the lock of the folder `dir`, or fail with the holder's pid. Never waits.
    pub fn acquire(dir: &Path) -> Result<DirLock> {
        let path = lock_path(dir);
        // A holder that releases removes the file: a file opened just before that is
        // no longer the lock, so the lock is taken on the file the path names now.
        for _ in 0..16 {
            // O_NOFOLLOW, regular files only: a link planted as the lock file is
            // refused, never opened (and truncated) through.
            let mut file = super::fs::open_lock(&path)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let pid = read_pid(&mut file)
                        .map_or_else(|| "pid unknown".to_string(), |p| format!("pid {p}"));
                    return Err(write_error(
                        dir,
                        std::io::Error::new(
                            std::io::ErrorKind::WouldBlock,
                            format!(
                                "another paratol run ({pid}) is writing it (lock file {}); \
                                 wait for it to finish or choose another --out",
                                path.display()
                            ),
                        ),
                    ));
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(write_error(&path, e)),
            }
            if !same_file(&file, &path) {
                continue;
            }
            let stale_pid = read_pid(&mut file).filter(|&p| p != std::process::id());
            let mut lock = DirLock {
                file,
                path,
                stale_pid,
            };
            lock.record_pid().map_err(|e| write_error(&lock.path, e))?;
            return Ok(lock);
        }
        Err(write_error(
            &path,
            std::io::Error::other("the lock file keeps being replaced by another process"),
        ))
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn record_pid(&mut self) -> std::io::Result<()> {
        self.file.set_len(0)?;
        self.file.rewind()?;
        writeln!(self.file, "{}", std::process::id())?;
        self.file.sync_all()
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still held: a run that opened it meanwhile sees the path gone
        // (or a new file) and retries; the lock itself ends with the file handle.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The pid written in a lock file, if any.
fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.rewind().ok()?;
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// `path` still names the open `file`.
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_lock_names_the_holder_and_a_released_lock_is_free_again() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = DirLock::acquire(&out).unwrap();
        assert_eq!(first.stale_pid, None);
        let text = std::fs::read_to_string(first.path()).unwrap();
        assert_eq!(text.trim(), std::process::id().to_string());
        // flock locks belong to the open file: a second open in this process conflicts too.
        let e = DirLock::acquire(&out).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("cannot write {}: ", out.display())),
            "{e}"
        );
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        drop(first);
        assert!(
            !lock_path(&out).exists(),
            "the lock file is removed on release"
        );
        let again = DirLock::acquire(&out).unwrap();
        drop(again);
    }

    #[cfg(unix)]
    #[test]
    fn a_lock_file_that_is_a_link_is_refused_and_its_target_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, "precious\n").unwrap();
        std::os::unix::fs::symlink(&victim, lock_path(&out)).unwrap();
        let e = DirLock::acquire(&out).unwrap_err().to_string();
        assert!(
            e.contains("symbolic link") && e.contains(".out.lock"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    }

    #[test]
    fn lock_file_of_a_dead_run_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        // A pid that no live process holds the lock for: the file is there, unlocked.
        std::fs::write(lock_path(&out), "4194303\n").unwrap();
        let lock = DirLock::acquire(&out).unwrap();
        assert_eq!(lock.stale_pid, Some(4194303));
        let text = std::fs::read_to_string(lock.path()).unwrap();
        assert_eq!(text.trim(), std::process::id().to_string());
    }
}
