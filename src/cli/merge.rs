//! `paratol merge SHARD_DIR… --out DIR`: shard folders joined into one batch; exits like
//! `batch` on the merged report (0 all ok, 1 some failing, 2 input errors).

use std::path::{Path, PathBuf};

use super::Outcome;

pub fn run(shards: &[PathBuf], out: &Path, quiet: bool) -> Outcome {
    if shards
        .first()
        .is_some_and(|d| paratol::batch::draws_merge::is_draws_shard(d))
    {
        return super::draws_shard::merge(shards, out, quiet);
    }
    // A merge links files and takes seconds: SIGINT / SIGTERM wait for its end (every
    // design folder and batch file then complete), and the binary exits 130 / 143.
    let hold = super::interrupt::guarded(|| Ok(()), |_| Vec::new())?;
    hold.start_writing();
    let report = paratol::batch::merge(shards, out);
    super::interrupt::checkpoint(&format!(
        "while merging; what {} holds is complete",
        out.display()
    ))?;
    drop(hold);
    let report = report?;
    if !quiet {
        out!("{}", paratol::batch::ranked::render(&report, 20).trim_end());
        out!("merged {} shards → {}", shards.len(), out.display());
    }
    super::batch::verdict(&report, out)
}
