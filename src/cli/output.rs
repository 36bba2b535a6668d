//! The output folder of a command: an [`OutputSet`] held under the signal guard, begun
//! before the computation (so a folder that cannot be written fails at once) and
//! committed after the last file.

use std::path::Path;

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
