//! Files written whole or not at all: one file into a temporary file beside the target,
//! then renamed over it ([`write_atomic`]); a whole output folder into a temporary folder
//! that replaces it in one step ([`OutputSet`]); one writer per folder ([`DirLock`]).
//! No step follows a symbolic link ([`fs`]).

pub mod fs;
pub mod lock;
pub mod set;
pub mod stage;

use std::io::Write;
use std::path::Path;

pub use lock::DirLock;
pub use set::OutputSet;

use crate::error::{Error, Result};

/// Write `bytes` to `path` atomically: a new temporary file beside it, under a name
/// nobody can predict and created with `O_EXCL` (a planted file or link there is never
/// written through), then renamed over `path`. A link or special file at `path` is
/// refused. Inside a set's temporary folder the file is not flushed on its own: the set
/// flushes its whole tree before it is committed ([`OutputSet::commit`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |reason| Error::Write {
        path: path.to_path_buf(),
        reason,
    };
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    match fs::kind(path) {
        fs::Kind::Missing | fs::Kind::File => {}
        k => return Err(fs::refused(path, k)),
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", fs::random_suffix()));
    let result = (|| {
        let mut f = fs::create_new(&tmp)?;
        f.write_all(bytes)?;
        if !set::in_temporary_set(dir) {
            f.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/out.csv");
        write_atomic(&p, b"a,b\n1,2\n").unwrap();
        write_atomic(&p, b"a,b\n3,4\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a,b\n3,4\n");
        let names: Vec<_> = std::fs::read_dir(p.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[cfg(unix)]
    #[test]
    fn a_link_planted_under_a_guessable_temporary_name_is_not_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        // The names an older version used: `.<name>.tmp-<pid>`.
        let guess = dir
            .path()
            .join(format!(".batch.csv.tmp-{}", std::process::id()));
        std::os::unix::fs::symlink(&victim, &guess).unwrap();
        let target = dir.path().join("batch.csv");
        write_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        // A link at the target itself is refused, not replaced or followed.
        let linked = dir.path().join("linked.csv");
        std::os::unix::fs::symlink(&victim, &linked).unwrap();
        let e = write_atomic(&linked, b"x").unwrap_err().to_string();
        assert!(
            e.contains("linked.csv") && e.contains("symbolic link"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    }
}
