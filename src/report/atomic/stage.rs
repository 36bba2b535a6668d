//! A folder inside a set being built (a design folder of a batch inside `.DIR.next`):
//! written into `.<name>.tmp-<random>` beside it, then renamed in place, so the staged set
//! holds every folder complete or not at all. The enclosing set's lock covers it: no
//! lock, recovery or rescan of the parent per folder, so a batch's cost stays linear in
//! its designs.
//!
//! [`link_tree`] fills such a folder from another one (a shard's, or the old set's)
//! with hard links, or copies: only real folders and regular files, never a link.

use std::path::{Path, PathBuf};

use super::fs::{self, Kind};
use crate::error::{Error, Result};

/// A folder being written inside a staged set.
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    target: PathBuf,
    /// Where the folder ends up once the whole set is committed (for messages).
    shown: PathBuf,
    committed: bool,
}

fn write_error(path: &Path, reason: std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        reason,
    }
}

impl Staged {
    /// Begin the folder `parent/name` (`shown` names it for the user).
    pub fn begin(parent: &Path, name: &str, shown: PathBuf) -> Result<Staged> {
        let tmp = parent.join(format!(".{name}.tmp-{}", fs::random_suffix()));
        std::fs::create_dir(&tmp).map_err(|e| write_error(&shown, e))?;
        Ok(Staged {
            tmp,
            target: parent.join(name),
            shown,
            committed: false,
        })
    }

    /// The folder to write into.
    pub fn root(&self) -> &Path {
        &self.tmp
    }

    /// `path` inside [`Staged::root`] as the user will find it.
    pub fn final_path(&self, path: &Path) -> PathBuf {
        super::set::final_path(&self.tmp, &self.shown, path)
    }

    /// `e` naming the final place of the file it is about.
    pub fn explain(&self, e: Error) -> Error {
        super::set::explain(&self.tmp, &self.shown, e)
    }

    /// Put the folder in place of what the staged set held under its name.
    pub fn commit(mut self) -> Result<()> {
        match fs::kind(&self.target) {
            Kind::Missing => {}
            Kind::Dir => {
                let old = self.target.with_file_name(format!(
                    ".{}.tmp-{}",
                    self.target
                        .file_name()
                        .unwrap_or_default()
                        .to_string_lossy(),
                    fs::random_suffix()
                ));
                std::fs::rename(&self.target, &old).map_err(|e| write_error(&self.shown, e))?;
                let _ = std::fs::remove_dir_all(&old);
            }
            _ => std::fs::remove_file(&self.target).map_err(|e| write_error(&self.shown, e))?,
        }
        std::fs::rename(&self.tmp, &self.target).map_err(|e| write_error(&self.shown, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Hard-link (or copy) every file of `from` into `to` (an existing, empty folder),
/// keeping the folder structure. A link, FIFO, socket or device in `from` is refused,
/// naming it (as `shown` + its place); so is anything that turns into one meanwhile:
/// each linked entry is checked again once it is in `to`, where nobody else writes.
pub fn link_tree(from: &Path, to: &Path, shown: &Path) -> Result<()> {
    let list = std::fs::read_dir(from).map_err(|source| Error::Io {
        path: shown.to_path_buf(),
        source,
    })?;
    for entry in list {
        let entry = entry.map_err(|source| Error::Io {
            path: shown.to_path_buf(),
            source,
        })?;
        let name = entry.file_name();
        let (src, dst, seen) = (entry.path(), to.join(&name), shown.join(&name));
        match entry.file_type().map_or(Kind::Special, fs::of_type) {
            Kind::Dir => {
                std::fs::create_dir(&dst).map_err(|e| write_error(&dst, e))?;
                link_tree(&src, &dst, &seen)?;
            }
            Kind::File => link_file(&src, &dst, &seen)?,
            k => return Err(fs::refused_input(&seen, k)),
        }
    }
    Ok(())
}

/// One regular file linked or copied, never through a link.
fn link_file(src: &Path, dst: &Path, seen: &Path) -> Result<()> {
    if std::fs::hard_link(src, dst).is_err() {
        let bytes = fs::read_result(src, u64::MAX - 1).map_err(|e| match e {
            Error::Io { source, .. } => Error::Io {
                path: seen.to_path_buf(),
                source,
            },
            Error::Write { reason, .. } => write_error(seen, reason),
            e => e,
        })?;
        let mut f = fs::create_new(dst).map_err(|e| write_error(dst, e))?;
        std::io::Write::write_all(&mut f, &bytes).map_err(|e| write_error(dst, e))?;
    }
    // A hard link to a link (the entry replaced between the listing and the link) is a
    // link here: removed and refused.
    match fs::kind(dst) {
        Kind::File => Ok(()),
        k => {
            let _ = std::fs::remove_file(dst);
            Err(fs::refused_input(seen, k))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_folder_replaces_the_old_one_whole() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("d")).unwrap();
        std::fs::write(dir.path().join("d/old"), "old").unwrap();
        let s = Staged::begin(dir.path(), "d", PathBuf::from("OUT/d")).unwrap();
        std::fs::write(s.root().join("new"), "new").unwrap();
        let e = s.explain(Error::Write {
            path: s.root().join("new"),
            reason: std::io::ErrorKind::StorageFull.into(),
        });
        assert!(e.to_string().contains("OUT/d/new"), "{e}");
        s.commit().unwrap();
        let names: Vec<_> = std::fs::read_dir(dir.path().join("d"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["new"]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn link_tree_refuses_links_and_loops() {
        let dir = tempfile::tempdir().unwrap();
        let from = dir.path().join("from");
        std::fs::create_dir_all(from.join("sub")).unwrap();
        std::fs::write(from.join("sub/a.csv"), "a").unwrap();
        let to = dir.path().join("to");
        std::fs::create_dir(&to).unwrap();
        link_tree(&from, &to, Path::new("SHARD/d")).unwrap();
        assert_eq!(std::fs::read_to_string(to.join("sub/a.csv")).unwrap(), "a");
        std::os::unix::fs::symlink("..", from.join("sub/loop")).unwrap();
        let to2 = dir.path().join("to2");
        std::fs::create_dir(&to2).unwrap();
        let e = link_tree(&from, &to2, Path::new("SHARD/d")).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("SHARD/d/sub/loop") && e.contains("symbolic link"),
            "{e}"
        );
    }
}
