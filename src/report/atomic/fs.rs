//! The file-system steps of the output layer, none of which follows a symbolic link:
//! files are created with `O_CREAT | O_EXCL` under names nobody can guess, lock files
//! are opened with `O_NOFOLLOW`, results are read back with `O_NOFOLLOW` and only from
//! regular files, and an entry is looked at with `lstat`, never `stat`.
//!
//! Output folders sit in shared places (cluster scratch, `/tmp`), where another user or
//! job may plant a name before paratol uses it: a link planted where paratol writes or
//! reads a result is refused, with a message naming it (see docs/batch.md, "Output
//! folders").

use std::fs::{File, OpenOptions};
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// What a path is, without following it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Missing,
    File,
    Dir,
    Symlink,
    /// A FIFO, socket or device.
    Special,
}

/// The kind of `path` itself (`lstat`). An error other than "not found" counts as missing
/// only to the caller that then fails creating it.
pub fn kind(path: &Path) -> Kind {
    match std::fs::symlink_metadata(path) {
        Err(_) => Kind::Missing,
        Ok(m) => of_type(m.file_type()),
    }
}

/// The kind of a directory entry's type.
pub fn of_type(t: std::fs::FileType) -> Kind {
    if t.is_symlink() {
        Kind::Symlink
    } else if t.is_dir() {
        Kind::Dir
    } else if t.is_file() {
        Kind::File
    } else {
        Kind::Special
    }
}

/// Why a path of kind `k` is refused where paratol wants a regular file or a folder.
pub fn refusal(k: Kind) -> &'static str {
    match k {
        Kind::Symlink => {
            "it is a symbolic link; paratol follows no link where it writes or reads its \
             results: remove it, or choose another folder"
        }
        Kind::Special => {
            "it is a FIFO, socket or device, not a regular file: remove it, or choose another folder"
        }
        Kind::Dir => "it is a folder, not a file",
        Kind::File => "it is a file, not a folder",
        Kind::Missing => "it does not exist",
    }
}

/// The error refusing `path` (of kind `k`) as an output.
pub fn refused(path: &Path, k: Kind) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        reason: std::io::Error::other(refusal(k)),
    }
}

/// The error refusing `path` (of kind `k`) as a result read back.
pub fn refused_input(path: &Path, k: Kind) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(refusal(k)),
    }
}

/// 128 random bits as 32 hex digits, for temporary names nobody can predict. The bits
/// come from the standard library's per-process random hash keys (seeded by the
/// operating system's random source), mixed with the clock and a counter.
pub fn random_suffix() -> String {
    use std::hash::{BuildHasher, Hasher};
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let word = |salt: u64| {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(salt);
        h.write_u64(n);
        h.write_u128(nanos);
        h.write_u32(std::process::id());
        h.finish()
    };
    format!("{:016x}{:016x}", word(0x5eed), word(0xfeed))
}

/// Options that refuse a symbolic link as the last component (`O_NOFOLLOW`) and never
/// block on a FIFO (`O_NONBLOCK`, which regular files ignore).
fn no_follow(o: &mut OpenOptions) -> &mut OpenOptions {
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC);
    }
    o
}

/// A new file at `path`, which must not exist in any form (`O_EXCL`: a planted file or
/// link, dangling or not, makes this fail instead of being written through).
pub fn create_new(path: &Path) -> std::io::Result<File> {
    no_follow(OpenOptions::new().write(true).create_new(true)).open(path)
}

/// A lock file at `path`, opened for reading and writing, created when missing; a link
/// or anything but a regular file there is refused.
pub fn open_lock(path: &Path) -> Result<File> {
    let file = no_follow(
        OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false),
    )
    .open(path)
    .map_err(|e| opened(path, e))?;
    regular(&file, path)?;
    Ok(file)
}

/// The error of an open that failed: a link met by `O_NOFOLLOW` says so.
fn opened(path: &Path, e: std::io::Error) -> Error {
    #[cfg(unix)]
    if e.raw_os_error() == Some(libc::ELOOP) {
        return refused(path, Kind::Symlink);
    }
    Error::Write {
        path: path.to_path_buf(),
        reason: e,
    }
}

/// The open `file` (named `path`) is a regular file; its length.
fn regular(file: &File, path: &Path) -> Result<u64> {
    let m = file.metadata().map_err(|e| opened(path, e))?;
    match of_type(m.file_type()) {
        Kind::File => Ok(m.len()),
        k => Err(refused(path, k)),
    }
}

/// The bytes of the result file `path` (a file paratol wrote, read back by `--resume`
/// or `merge`): a regular file, not a link, at most `limit` bytes (enforced while
/// reading, so a file that grows is cut off, not read without end).
pub fn read_result(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let file = no_follow(OpenOptions::new().read(true))
        .open(path)
        .map_err(|e| match opened(path, e) {
            Error::Write { reason, .. } => io(reason),
            other => other,
        })?;
    let len = regular(&file, path)?;
    // Sized from the file's length (a few reads, not a probe per doubling); the take
    // still bounds a file that grows meanwhile.
    let mut bytes = Vec::with_capacity(len.min(limit).saturating_add(1) as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(io(std::io::Error::other(format!(
            "more than {limit} bytes, larger than any file paratol writes there"
        ))));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_differ_and_new_files_refuse_what_is_there() {
        let a = random_suffix();
        assert_eq!(a.len(), 32);
        assert_ne!(a, random_suffix());
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        create_new(&p).unwrap();
        assert!(create_new(&p).is_err(), "an existing file is not reused");
        assert_eq!(kind(&p), Kind::File);
        assert_eq!(read_result(&p, 10).unwrap(), b"");
        std::fs::write(&p, b"0123456789ab").unwrap();
        assert!(
            read_result(&p, 10).is_err(),
            "the limit holds while reading"
        );
    }

    #[cfg(unix)]
    #[test]
    fn links_are_neither_written_nor_read_through() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"secret").unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        assert_eq!(kind(&link), Kind::Symlink);
        assert!(create_new(&link).is_err());
        let e = open_lock(&link).unwrap_err().to_string();
        assert!(e.contains("symbolic link") && e.contains("link"), "{e}");
        let e = read_result(&link, 100).unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read(&victim).unwrap(), b"secret");
    }
}
