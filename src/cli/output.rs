//! The output of a command: its output folder, an [`OutputSet`] held under the signal
//! guard, begun before the computation (so a folder that cannot be written fails at
//! once) and committed after the last file; and its standard output, every write
//! checked ([`print_line`], [`finish`]).

use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

use paratol::report::atomic::{set::lock_folder, DirLock, OutputSet};

use super::interrupt::{self, Guard};

/// Lock `out`, check it can be replaced, and open its temporary folder.
pub fn begin(out: &Path) -> anyhow::Result<Guard<OutputSet>> {
    let set = interrupt::guarded(|| OutputSet::begin(out), OutputSet::cleanup_paths)?;
    if let Some(pid) = set.stale_lock() {
        eprintln!(
            "note: {}: took over the lock left by pid {pid}, which no longer holds it",
            out.display()
        );
    }
    Ok(set)
}

/// Put the finished set in place; an interrupt before leaves `out` as it was.
pub fn commit(set: Guard<OutputSet>, out: &Path) -> anyhow::Result<()> {
    interrupt::checkpoint(&format!(
        "while writing; {} is left as it was",
        out.display()
    ))?;
    set.finish(OutputSet::commit).transpose()?;
    Ok(())
}

/// After the commit: stop with the signal that arrived while committing, if any.
pub fn committed(out: &Path) -> anyhow::Result<()> {
    interrupt::checkpoint(&format!(
        "while committing; {} holds the new complete set",
        out.display()
    ))?;
    Ok(())
}

/// Lock `out` for a command that writes single files into it (each atomically).
pub fn lock(out: &Path) -> anyhow::Result<Guard<DirLock>> {
    interrupt::guarded(
        || lock_folder(out).map(|(lock, _)| lock),
        |lock| vec![lock.path().to_path_buf()],
    )
}

/// A write error of the set with the file's final path instead of its temporary one.
pub fn shown(set: &OutputSet, e: anyhow::Error) -> anyhow::Error {
    match e.downcast::<paratol::Error>() {
        Ok(e) => set.explain(e).into(),
        Err(e) => e,
    }
}

/// What went wrong writing the standard output: the reader closed the pipe (the rest is
/// dropped, the exit code stays the command's), or another error (exit 2).
#[derive(Debug, Default)]
struct Stdout {
    closed: bool,
    error: Option<String>,
}

static STDOUT: Mutex<Stdout> = Mutex::new(Stdout {
    closed: false,
    error: None,
});

fn note(e: std::io::Error) {
    let mut s = STDOUT.lock().unwrap_or_else(|p| p.into_inner());
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        s.closed = true;
    } else if s.error.is_none() {
        s.error = Some(e.to_string());
    }
}

/// One line to the standard output (the `out!` macro). After a failed write nothing more
/// is written; [`finish`] reports it.
pub fn print_line(args: std::fmt::Arguments<'_>) {
    {
        let s = STDOUT.lock().unwrap_or_else(|p| p.into_inner());
        if s.closed || s.error.is_some() {
            return;
        }
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        note(e);
    }
}

/// The exit code once the command is done, `code` being the command's own: the standard
/// output flushed, and a write error (a full disk, a closed descriptor) turned into exit
/// 2 with a message. A pipe closed by its reader (`| head`) keeps `code`: the command's
/// verdict does not depend on how much of its text was read, so every run exits alike.
pub fn finish(code: i32) -> i32 {
    if let Err(e) = std::io::stdout().lock().flush() {
        note(e);
    }
    let s = STDOUT.lock().unwrap_or_else(|p| p.into_inner());
    match &s.error {
        Some(e) => {
            eprintln!("error: cannot write to the standard output: {e}");
            if code == 0 || code == 1 {
                2
            } else {
                code
            }
        }
        None => code,
    }
}
