//! `--shard K/N`: the designs whose 0-based batch index i has i mod N = K − 1, so the N
//! shards of a batch are disjoint, cover it, and each keeps the batch order.

use super::input::DesignInput;
use crate::error::{Error, Result};
use crate::model::digest::{hash_parts, Parts};
use crate::report::study_files::Studies;

/// One shard of a batch (1 ≤ k ≤ n); `1/1` is the whole batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole batch.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Whether the design at batch index `i` (0-based) belongs to this shard.
    pub fn holds(self, i: usize) -> bool {
        i % self.n == self.k - 1
    }

    /// Designs of this shard in a batch of `total` (the indices k − 1, k − 1 + n, …).
    pub fn size(self, total: usize) -> usize {
        if total < self.k {
            0
        } else {
            (total - self.k) / self.n + 1
        }
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;

    /// `K/N` with 1 ≤ K ≤ N, e.g. `3/8`.
    fn from_str(text: &str) -> Result<Shard> {
        let bad = |why: &str| {
            Error::Usage(format!(
                "--shard {}: {why}; expected K/N with 1 ≤ K ≤ N, e.g. 2/8",
                crate::error::quoted(text)
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
        let parse = |s: &str| s.trim().parse::<usize>().ok();
        let (Some(k), Some(n)) = (parse(k), parse(n)) else {
            return Err(bad("K and N must be whole numbers"));
        };
        if n == 0 || k == 0 || k > n {
            return Err(bad("K must be between 1 and N"));
        }
        Ok(Shard { k, n })
    }
}

/// The id of a batch: the tool's version, its options (source sets, pictures) and its
/// designs (name, file, row, [`DesignInput::identity`]) in order. Shards of one batch
/// share it; `merge` refuses folders whose ids differ.
pub fn batch_id(inputs: &[DesignInput], studies: Studies, plots: bool) -> String {
    let version = concat!("paratol ", env!("CARGO_PKG_VERSION"));
    let options = format!("{version}\n{}\nplots {plots}", studies.names().join(","));
    let mut h = Parts::default();
    h.part(options.as_bytes());
    let mut part = String::new();
    for d in inputs {
        use std::fmt::Write;
        part.clear();
        let row = d.variant_row.map_or(String::new(), |r| r.to_string());
        let _ = write!(part, "{}\n{}\n{row}\n{}", d.name, d.file, d.identity);
        h.part(part.as_bytes());
    }
    h.hex()[..32].to_string()
}

/// The input hash of one design: what its folder depends on (the tool's version, the
/// source sets, whether pictures are drawn, the design's input bytes). The batch id is
/// made of these, so shards run with other options are not merged.
pub fn input_hash(input: &DesignInput, studies: Studies, plots: bool) -> String {
    let version = concat!("paratol ", env!("CARGO_PKG_VERSION"));
    let sources = studies.names().join(",");
    let options = if plots { "plots" } else { "" };
    let parts = [
        version.as_bytes(),
        sources.as_bytes(),
        options.as_bytes(),
        &input.input,
    ];
    hash_parts(&parts)[..32].to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_partition_and_refuse_nonsense() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!(s, Shard { k: 2, n: 3 });
        let held: Vec<usize> = (0..8).filter(|&i| s.holds(i)).collect();
        assert_eq!(held, [1, 4, 7]);
        // The three shards cover 0..8 once each.
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|k| (0..8).filter(move |&i| Shard { k, n: 3 }.holds(i)))
            .collect();
        all.sort();
        assert_eq!(all, (0..8).collect::<Vec<_>>());
        for (k, n, total) in [(1, 3, 8), (3, 3, 8), (3, 3, 2), (1, 1, 0), (2, 5, 7)] {
            let s = Shard { k, n };
            assert_eq!(s.size(total), (0..total).filter(|&i| s.holds(i)).count());
        }
        // A size read from a planted file is computed, not counted to.
        assert_eq!(Shard { k: 1, n: 2 }.size(usize::MAX), usize::MAX / 2 + 1);
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "-1/2", ""] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains("expected K/N"), "{bad}: {e}");
        }
    }
}
