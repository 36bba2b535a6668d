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

/// The name among `candidates` closest to `name` (edit distance), for "did you mean".
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (levenshtein(name, c), c))
        .min_by_key(|(d, _)| *d)
        .filter(|(d, c)| *d <= (c.len().max(name.len()) / 2).max(2))
        .map(|(_, c)| c)
}

/// `"; did you mean `x`?"` or nothing.
pub fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    nearest(name, candidates)
        .map(|c| format!("; did you mean `{c}`?"))
        .unwrap_or_default()
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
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
    }
}
