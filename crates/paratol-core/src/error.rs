//! The library's error type: every variant names the place (file, line, name)
//! and what was expected, so the binary can print it as is.

use std::path::PathBuf;

/// A position in a text file, 1-based, as the YAML parser or a text search gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// `file:line:column` when the location is known, else the file alone.
pub fn place(file: &std::path::Path, at: Option<Location>) -> String {
    match at {
        Some(l) => format!("{}:{}:{}", file.display(), l.line, l.column),
        None => file.display().to_string(),
    }
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An output could not be written (or its folder locked, renamed, cleaned).
    #[error("cannot write {}: {reason}", path.display())]
    Write {
        path: PathBuf,
        reason: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Urdf { path: PathBuf, message: String },
    #[error("{}: {message}", place(path, *at))]
    Sidecar {
        path: PathBuf,
        at: Option<Location>,
        message: String,
    },
    /// A request that does not fit the model (a coordinate that is not prescribed, …).
    #[error("{0}")]
    Usage(String),
    /// The closure frames do not meet after the assembly solve.
    #[error("{}: {message}", path.display())]
    Assembly { path: PathBuf, message: String },
    /// A conic problem (built, or re-read from exported JSON) that is malformed:
    /// `field` names the part (`A.colptr`, `cones`, `scale[3]`, …).
    #[error("conic problem: {field}: {message}")]
    Problem { field: String, message: String },
    /// A picture could not be drawn or written (bad panel data, backend failure).
    #[error("{}: {message}", path.display())]
    Plot { path: PathBuf, message: String },
}

pub type Result<T> = std::result::Result<T, Error>;

/// Longest name (in characters) that "did you mean" compares: names are a few dozen
/// characters; a longer one is a generated mistake and gets no suggestion.
pub const MAX_SUGGEST_LEN: usize = 256;

/// Cells of edit-distance table one "did you mean" may fill (about 10 ms).
pub const SUGGEST_WORK: usize = 20_000_000;

/// The name among `candidates` closest to `name` (edit distance), for "did you mean".
///
/// Bounded: a candidate is compared only when its length is within the distance
/// budget (half the longer length, at least 2) of `name`'s, so a 10 MB name meets
/// no candidate, and names longer than [`MAX_SUGGEST_LEN`] are not compared at all;
/// and the whole search stops after [`SUGGEST_WORK`] cells of distance table (a few
/// milliseconds), keeping the best name found so far.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let n = name.chars().count();
    if n > MAX_SUGGEST_LEN {
        return None;
    }
    let mut best: Option<(usize, &str)> = None;
    let mut work = 0usize;
    for c in candidates {
        if work > SUGGEST_WORK {
            break;
        }
        if c.len() > 4 * MAX_SUGGEST_LEN {
            continue;
        }
        let m = c.chars().count();
        let budget = (m.max(n) / 2).max(2);
        let budget = best.map_or(budget, |(d, _)| budget.min(d.saturating_sub(1)));
        if m.abs_diff(n) > budget || m > MAX_SUGGEST_LEN {
            continue;
        }
        work += (n + 1) * (m + 1);
        if let Some(d) = levenshtein_within(name, c, budget) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// `"; did you mean `x`?"` or nothing.
pub fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    nearest(name, candidates)
        .map(|c| format!("; did you mean `{c}`?"))
        .unwrap_or_default()
}

/// `` `text` `` for a message; beyond 40 characters, the first 40, `…` and the length.
pub fn quoted(text: &str) -> String {
    const SHOWN: usize = 40;
    match text.char_indices().nth(SHOWN) {
        None => format!("`{text}`"),
        Some((cut, _)) => format!("`{}…` ({} bytes)", &text[..cut], text.len()),
    }
}

/// Edit distance between `a` and `b` (in characters) when it is at most `budget`, else
/// `None`; the callers bound the lengths, so the full table is small.
fn levenshtein_within(a: &str, b: &str, budget: usize) -> Option<usize> {
    Some(strsim::levenshtein(a, b)).filter(|&d| d <= budget)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_name_is_suggested() {
        let names = ["leg1_q1", "leg2_q1", "platform"];
        assert_eq!(nearest("leg1_q2", names), Some("leg1_q1"));
        assert_eq!(nearest("platfrom", names), Some("platform"));
        assert_eq!(nearest("zzzzzzzzzzzz", names), None);
        // Ties keep the first; a huge name is compared with nothing.
        assert_eq!(nearest("leg3_q1", names), Some("leg1_q1"));
        assert_eq!(nearest(&"x".repeat(1 << 20), names), None);
    }

    #[test]
    fn long_text_is_quoted_short() {
        assert_eq!(quoted("abc"), "`abc`");
        let q = quoted(&"é".repeat(100));
        assert!(q.starts_with(&format!("`{}…`", "é".repeat(40))) && q.ends_with("(200 bytes)"));
    }
}
