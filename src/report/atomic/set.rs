//! An output set written whole or not at all: every file of a run goes into a fresh
//! temporary folder beside the output folder (same parent, so one file system), and the
//! finished folder replaces the old one in one step.
//!
//! The replacement is `renameat2(RENAME_EXCHANGE)` on Linux: the old and the new folder
//! swap names atomically, so at every instant `DIR` is one complete set, old or new; the
//! old one (now under the temporary name) is then removed. Where the exchange is not
//! available the folder is replaced by two renames, `DIR` → `.DIR.old-<random>` then
//! the temporary folder → `DIR`. A crash between the two (a kill -9 or a power cut;
//! SIGINT and SIGTERM are held off by the binary while it commits) leaves no `DIR` but
//! the old complete set at `.DIR.old-<random>`: the next run into `DIR` puts it back
//! before anything else ([`OutputSet::begin`]), and removes every stale temporary entry
//! of `DIR` (a stray file or link of that name is removed, or skipped when it cannot be).
//!
//! Temporary names end in 128 random bits and are made with `mkdir` / `O_EXCL`, so a
//! name planted beside the folder is never written through ([`super::fs`]). `DIR`
//! itself, and every entry of an old set, must be a real folder or file: a symbolic link
//! there is refused with a message naming it.
//!
//! Writers are serialised by a [`DirLock`]. The old folder is only replaced when it holds
//! nothing but paratol's own files; `study.json` (written by `paratol study`) is carried
//! into the new set, everything else of the old set is dropped, so no picture or table of
//! an earlier run survives beside the new results. A batch folder ([`Layout::Batch`])
//! holds the batch's files and design folders; its new set is built in the kept folder
//! `.DIR.next` ([`Staging::Kept`]), so the designs an interrupted run finished are there
//! for `--resume`.

use std::path::{Path, PathBuf};

use super::fs::{self, Kind};
use super::lock::DirLock;
use crate::error::{Error, Result};

/// A set being written: lock held, temporary folder created. Dropped without
/// [`OutputSet::commit`], it removes its temporary folder (unless kept) and leaves `DIR`
/// as it was.
#[derive(Debug)]
pub struct OutputSet {
    /// The output folder as the user named it (for messages).
    shown: PathBuf,
    /// The output folder, absolute, its parent's symlinks resolved.
    target: PathBuf,
    /// The temporary folder the set is written into.
    tmp: PathBuf,
    lock: DirLock,
    layout: Layout,
    staging: Staging,
    committed: bool,
}

/// What kind of output folder a set replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `analyze`: results, pictures, `study.json`.
    Analyze,
    /// `batch` and `merge`: batch.csv, batch.json, reports, timings and design folders.
    Batch,
}

/// Where the new set is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Staging {
    /// A fresh temporary folder, removed if the set is not committed.
    Fresh,
    /// `.DIR.next`, kept when the set is not committed; `resume` keeps what an earlier
    /// run left in it, otherwise it is emptied first.
    Kept { resume: bool },
}

/// What an entry of an existing output folder is to a new set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    /// Written by paratol (or a stray temporary file of an older run): replaced.
    Replaced,
    /// Written by another paratol command: carried into the new set.
    Carried,
    /// Not paratol's: the folder is not replaced.
    Foreign,
}

/// The files of a batch folder besides its design folders.
pub const BATCH_FILES: [&str; 5] = [
    "batch.csv",
    "batch.json",
    "timings.csv",
    "report.html",
    "report.md",
];

fn classify(name: &str) -> Entry {
    let ours = [
        "results.csv",
        "summary.json",
        "panels",
        "clearances",
        "worst_robot.yaml",
        "population.csv",
        "yield_curve.csv",
        "yield_curve.svg",
        "yield_curve.png",
        crate::report::file_names::SHARD_FILE,
    ];
    let picture = [
        "_fig5.svg",
        "_fig5.png",
        "_worst_margin.svg",
        "_worst_margin.png",
    ]
    .iter()
    .any(|end| name.ends_with(end));
    let stray = name.starts_with('.') && name.contains(".tmp");
    // A design folder of `paratol batch` also holds its row, hash and digests.
    let batch = crate::report::file_names::DESIGN_FILES.contains(&name);
    if ours.contains(&name) || picture || stray || batch {
        Entry::Replaced
    } else if name == "study.json" {
        Entry::Carried
    } else {
        Entry::Foreign
    }
}

/// An entry of a batch folder: its files, stray temporary files, and design folders (a
/// folder holding a `row.json`).
fn classify_batch(name: &str, path: &Path, kind: Kind) -> Entry {
    let stray = name.starts_with('.') && name.contains(".tmp");
    let design = kind == Kind::Dir
        && fs::kind(&path.join(crate::report::file_names::ROW_FILE)) == Kind::File;
    if BATCH_FILES.contains(&name) || stray || design {
        Entry::Replaced
    } else {
        Entry::Foreign
    }
}

fn write_error(path: &Path, reason: std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        reason,
    }
}

fn reason(text: String) -> std::io::Error {
    std::io::Error::other(text)
}

/// `dir` made absolute with its parent's symlinks resolved (the user's path), its parent
/// created; `dir` itself need not exist, but when it does it must be a real folder.
fn resolve(dir: &Path) -> Result<PathBuf> {
    match fs::kind(dir) {
        // A real folder (`lstat`): only the path leading to it is resolved.
        Kind::Dir => return std::fs::canonicalize(dir).map_err(|e| write_error(dir, e)),
        Kind::Missing => {}
        k => return Err(fs::refused(dir, k)),
    }
    let name = dir
        .file_name()
        .ok_or_else(|| write_error(dir, reason("the path names no folder".into())))?;
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty());
    let parent = parent.unwrap_or(Path::new("."));
    if let Some(file) = parent.ancestors().find(|a| a.is_file()) {
        let why = format!("`{}` is a file, not a folder", file.display());
        return Err(write_error(dir, reason(why)));
    }
    std::fs::create_dir_all(parent).map_err(|e| write_error(parent, e))?;
    let parent = std::fs::canonicalize(parent).map_err(|e| write_error(parent, e))?;
    Ok(parent.join(name))
}

/// Hidden siblings of `target`: `.<name>.<kind>-<hex digits>`.
fn siblings(target: &Path, kind: &str) -> Vec<PathBuf> {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Vec::new();
    };
    let prefix = format!(".{name}.{kind}-");
    let Some(Ok(entries)) = target.parent().map(std::fs::read_dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.strip_prefix(&prefix).is_some_and(|suffix| {
                !suffix.is_empty() && suffix.bytes().all(|b| b.is_ascii_hexdigit())
            })
        })
        .map(|e| e.path())
        .collect()
}

/// `.<name>.<kind>-<random>` beside `target`.
fn sibling(target: &Path, kind: &str) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.{kind}-{}", fs::random_suffix()))
}

/// `.<name>.next` beside `target`: where a batch builds its next set.
pub fn next_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.next"))
}

/// Remove a stale temporary entry, whatever it is; one that cannot be removed (another
/// user's, in a shared folder) is skipped: new temporary names never collide with it.
pub fn remove_stale(path: &Path) {
    let _ = match fs::kind(path) {
        Kind::Dir => std::fs::remove_dir_all(path),
        Kind::Missing => Ok(()),
        _ => std::fs::remove_file(path),
    };
}

/// What an interrupted earlier run left (the lock is held, so nobody else is writing):
/// the old set put back when `DIR` is missing, every temporary entry removed.
fn recover(target: &Path) -> Result<()> {
    for old in siblings(target, "old") {
        if fs::kind(target) == Kind::Missing && fs::kind(&old) == Kind::Dir {
            std::fs::rename(&old, target).map_err(|e| write_error(target, e))?;
        } else {
            remove_stale(&old);
        }
    }
    for tmp in siblings(target, "tmp") {
        remove_stale(&tmp);
    }
    Ok(())
}

/// The entries of the existing folder, each classified; an error names the first entry
/// that is not paratol's, or that is a link or special file.
fn entries(target: &Path, shown: &Path, layout: Layout) -> Result<Vec<(PathBuf, Entry)>> {
    let Ok(list) = std::fs::read_dir(target) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for e in list {
        let e = e.map_err(|e| write_error(shown, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let kind = e.file_type().map_or(Kind::Special, fs::of_type);
        if matches!(kind, Kind::Symlink | Kind::Special) {
            return Err(fs::refused(&shown.join(&name), kind));
        }
        let class = match layout {
            Layout::Analyze => classify(&name),
            Layout::Batch => classify_batch(&name, &e.path(), kind),
        };
        if class == Entry::Foreign {
            let why = format!(
                "it holds `{name}`, which paratol did not write; an output folder is replaced \
                 as a whole, so choose a new or empty folder, or move `{name}` away"
            );
            return Err(write_error(shown, reason(why)));
        }
        out.push((e.path(), class));
    }
    Ok(out)
}

/// Lock the folder `dir` for a command that writes single files into it with
/// [`super::write_atomic`] (e.g. `study.json`), after the recovery [`OutputSet::begin`]
/// does. Returns the lock and the resolved folder.
pub fn lock_folder(dir: &Path) -> Result<(DirLock, PathBuf)> {
    let target = resolve(dir)?;
    let lock = DirLock::acquire(&target)?;
    recover(&target)?;
    Ok((lock, target))
}

/// Whether `dir` is inside a set's temporary folder (whose tree is flushed as a whole
/// before the commit, so its files need no flush of their own).
pub fn in_temporary_set(dir: &Path) -> bool {
    dir.components().any(|c| {
        let c = c.as_os_str().to_string_lossy();
        c.starts_with('.') && (c.contains(".tmp-") || c.ends_with(".next"))
    })
}

/// The staging folder of a batch: `.DIR.next`, a real folder; emptied unless `resume`.
fn kept(target: &Path, resume: bool) -> Result<PathBuf> {
    let next = next_path(target);
    match fs::kind(&next) {
        Kind::Dir if resume => return Ok(next),
        Kind::Dir => std::fs::remove_dir_all(&next).map_err(|e| write_error(&next, e))?,
        Kind::Missing => {}
        k => return Err(fs::refused(&next, k)),
    }
    std::fs::create_dir(&next).map_err(|e| write_error(&next, e))?;
    Ok(next)
}

impl OutputSet {
    /// Lock `dir`, recover what an interrupted run left, check that an existing `dir`
    /// holds only paratol's files, and create the empty temporary folder. Call it before
    /// the long computation, so that a run that cannot write fails at once.
    pub fn begin(dir: &Path) -> Result<OutputSet> {
        OutputSet::begin_as(dir, Layout::Analyze, Staging::Fresh)
    }

    /// [`OutputSet::begin`] for a folder of the given layout, built where `staging` says.
    pub fn begin_as(dir: &Path, layout: Layout, staging: Staging) -> Result<OutputSet> {
        let target = resolve(dir)?;
        let lock = DirLock::acquire(&target)?;
        recover(&target)?;
        entries(&target, dir, layout)?;
        let tmp = match staging {
            Staging::Fresh => {
                let tmp = sibling(&target, "tmp");
                std::fs::create_dir(&tmp).map_err(|e| write_error(&tmp, e))?;
                tmp
            }
            Staging::Kept { resume } => kept(&target, resume)?,
        };
        Ok(OutputSet {
            shown: dir.to_path_buf(),
            target,
            tmp,
            lock,
            layout,
            staging,
            committed: false,
        })
    }

    /// The folder to write the set into (the temporary folder).
    pub fn root(&self) -> &Path {
        &self.tmp
    }

    /// The output folder, resolved (where the old set is).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The output folder as the user named it.
    pub fn shown(&self) -> &Path {
        &self.shown
    }

    /// Where `path`, a file inside [`OutputSet::root`], ends up once committed, as the
    /// user named the output folder.
    pub fn final_path(&self, path: &Path) -> PathBuf {
        final_path(&self.tmp, &self.shown, path)
    }

    /// `e` with a path inside [`OutputSet::root`] replaced by its final place, so a write
    /// failure names the file the user asked for.
    pub fn explain(&self, e: Error) -> Error {
        explain(&self.tmp, &self.shown, e)
    }

    /// The paths to remove if the process must stop before the set is committed: the
    /// temporary folder (unless kept) and the lock file.
    pub fn cleanup_paths(&self) -> Vec<PathBuf> {
        let mut paths = vec![self.lock.path().to_path_buf()];
        if self.staging == Staging::Fresh {
            paths.insert(0, self.tmp.clone());
        }
        paths
    }

    /// The taken-over lock's pid, when a dead run had left its lock file.
    pub fn stale_lock(&self) -> Option<u32> {
        self.lock.stale_pid
    }

    /// Put the finished set in place of the old one (see the module doc).
    pub fn commit(mut self) -> Result<()> {
        for (path, kind) in entries(&self.target, &self.shown, self.layout)? {
            if kind == Entry::Carried {
                let dest = self.tmp.join(path.file_name().unwrap_or_default());
                if fs::kind(&dest) == Kind::Missing && std::fs::hard_link(&path, &dest).is_err() {
                    std::fs::copy(&path, &dest).map_err(|e| write_error(&dest, e))?;
                }
            }
        }
        sync_tree(&self.tmp);
        if fs::kind(&self.target) == Kind::Dir {
            self.replace(exchange)?;
        } else {
            std::fs::rename(&self.tmp, &self.target).map_err(|e| write_error(&self.shown, e))?;
        }
        self.committed = true;
        if let Some(parent) = self.target.parent() {
            sync_dir(parent);
        }
        Ok(())
    }

    /// Swap the new folder in; the old one is removed afterwards (best effort: what is
    /// left is removed by the next run's recovery).
    fn replace(&mut self, exchange: Exchange) -> Result<()> {
        if exchange(&self.tmp, &self.target).is_ok() {
            remove_set(&self.tmp);
            return Ok(());
        }
        let old = sibling(&self.target, "old");
        std::fs::rename(&self.target, &old).map_err(|e| write_error(&self.shown, e))?;
        if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
            let _ = std::fs::rename(&old, &self.target);
            return Err(write_error(&self.shown, e));
        }
        remove_set(&old);
        Ok(())
    }
}

/// Remove a replaced set, best effort: its entries on a few threads, then the folder.
/// Unlinking the files of a resumed batch's 10 000 design folders is most of its commit,
/// and the folders are independent, so the wall time divides by the threads.
fn remove_set(dir: &Path) {
    let Ok(list) = std::fs::read_dir(dir) else {
        return;
    };
    let entries: Vec<std::fs::DirEntry> = list.flatten().collect();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(4));
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..threads.min(entries.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(e) = entries.get(k) else { break };
                // `file_type` is the entry's own (never followed): a link is unlinked.
                let _ = match e.file_type().map(|t| t.is_dir()) {
                    Ok(true) => std::fs::remove_dir_all(e.path()),
                    _ => std::fs::remove_file(e.path()),
                };
            });
        }
    });
    let _ = std::fs::remove_dir_all(dir);
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.committed && self.staging == Staging::Fresh {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Swaps the names of two folders in one step, or fails.
type Exchange = fn(&Path, &Path) -> std::io::Result<()>;

/// Flush a folder's entries to disk (so a power cut after the rename finds the files).
fn sync_dir(dir: &Path) {
    if let Ok(f) = std::fs::File::open(dir) {
        let _ = f.sync_all();
    }
}

/// Flush every file under `dir`, then the folders: the pictures are written without a
/// sync of their own, and a set must be on disk whole before it replaces the old one.
/// On Linux one `syncfs` of the set's file system does it: a resumed set of 10 000
/// design folders (hard links, whose inodes changed) would otherwise cost ~100 000
/// `fsync` calls, each a journal commit.
pub fn sync_tree(dir: &Path) {
    #[cfg(target_os = "linux")]
    if let Ok(f) = std::fs::File::open(dir) {
        if rustix::fs::syncfs(&f).is_ok() {
            return;
        }
    }
    sync_each(dir);
}

/// [`sync_tree`] file by file, then folder by folder.
fn sync_each(dir: &Path) {
    if let Ok(list) = std::fs::read_dir(dir) {
        for e in list.flatten() {
            let path = e.path();
            match e.file_type().map_or(Kind::Special, fs::of_type) {
                Kind::Dir => sync_each(&path),
                Kind::File => {
                    if let Ok(f) = std::fs::File::open(&path) {
                        let _ = f.sync_all();
                    }
                }
                _ => {}
            }
        }
    }
    sync_dir(dir);
}

/// Swap the names of two folders atomically (Linux 3.15+, most local file systems).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(std::io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::ErrorKind::Unsupported.into())
}

/// `path` under the temporary folder `tmp`, named at its final place under `shown`.
pub(crate) fn final_path(tmp: &Path, shown: &Path, path: &Path) -> PathBuf {
    match path.strip_prefix(tmp) {
        Ok(rest) => shown.join(rest),
        Err(_) => path.to_path_buf(),
    }
}

/// `e` naming the final place (under `shown`) of a file written under `tmp`.
pub(crate) fn explain(tmp: &Path, shown: &Path, e: Error) -> Error {
    match e {
        Error::Write { path, reason } => Error::Write {
            path: final_path(tmp, shown, &path),
            reason,
        },
        Error::Plot { path, message } => Error::Plot {
            path: final_path(tmp, shown, &path),
            message,
        },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A set begun over `out` holding the old `results.csv`, with the new one written.
    fn half_done(out: &Path) -> OutputSet {
        std::fs::create_dir_all(out).unwrap();
        std::fs::write(out.join("results.csv"), "old").unwrap();
        let set = OutputSet::begin(out).unwrap();
        std::fs::write(set.root().join("results.csv"), "new").unwrap();
        set
    }

    #[test]
    fn entries_are_told_apart() {
        for n in [
            "results.csv",
            "panels",
            "clearances",
            "irsbot2_fig5.png",
            ".x.tmp-12",
        ] {
            assert_eq!(classify(n), Entry::Replaced, "{n}");
        }
        assert_eq!(classify("study.json"), Entry::Carried);
        for n in ["notes.txt", "fig5.png", ".DS_Store", "results.csv.bak"] {
            assert_eq!(classify(n), Entry::Foreign, "{n}");
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn exchange_swaps_two_folders() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir(&a).unwrap();
        std::fs::create_dir(&b).unwrap();
        std::fs::write(a.join("in_a"), "").unwrap();
        match exchange(&a, &b) {
            Ok(()) => {
                assert!(b.join("in_a").exists() && !a.join("in_a").exists());
            }
            // A file system without RENAME_EXCHANGE: the two-rename path is used.
            Err(e) => eprintln!("skipped: renameat2(RENAME_EXCHANGE) unsupported here: {e}"),
        }
    }

    #[test]
    fn the_two_rename_fallback_leaves_the_new_set_and_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let mut set = half_done(&out);
        set.replace(|_, _| Err(std::io::ErrorKind::Unsupported.into()))
            .unwrap();
        set.committed = true;
        drop(set);
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "new"
        );
        assert_eq!(names(dir.path()), ["out"]);
    }

    #[test]
    fn errors_name_the_final_path() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let set = OutputSet::begin(&out).unwrap();
        let e = Error::Write {
            path: set.root().join("panels/energy.png"),
            reason: std::io::ErrorKind::StorageFull.into(),
        };
        let text = set.explain(e).to_string();
        let expected = format!("cannot write {}: ", out.join("panels/energy.png").display());
        assert!(text.starts_with(&expected), "{text}");
    }

    #[test]
    fn commit_replaces_the_old_set_and_carries_the_study() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir_all(out.join("panels")).unwrap();
        std::fs::write(out.join("panels/energy.png"), "old picture").unwrap();
        std::fs::write(out.join("old_fig5.svg"), "old picture").unwrap();
        std::fs::write(out.join("study.json"), "{}").unwrap();
        let set = half_done(&out);
        set.commit().unwrap();
        assert_eq!(names(&out), ["results.csv", "study.json"]);
        assert_eq!(
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
            "new"
        );
        assert_eq!(names(dir.path()), ["out"], "no temporary folder, no lock");
    }
}
