//! `paratol merge SHARD_DIR… --out DIR`: shard folders joined into one batch; exits like
//! `batch` on the merged report (0 all ok, 1 some failing, 2 input errors).

use std::path::{Path, PathBuf};

use super::Outcome;

pub fn run(shards: &[PathBuf], out: &Path, quiet: bool) -> Outcome {
    let report = paratol::batch::merge(shards, out)?;
    if !quiet {
        out!("{}", paratol::batch::ranked::render(&report, 20).trim_end());
        out!("merged {} shards → {}", shards.len(), out.display());
    }
    super::batch::verdict(&report, out)
}
