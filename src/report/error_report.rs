//! The JSON object a `--json` command prints on stdout when it stops on bad
//! input: `{"error": MESSAGE, "file": PATH, "line": N, "column": N}` (the
//! place fields when known), so scripts read one object whatever happens.

use serde::Serialize;

use crate::error::Error;

/// One error, with its place when the library knows it.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct ErrorReport {
    /// The whole message, as printed on stderr.
    pub error: String,
    pub file: Option<String>,
    pub line: Option<usize>,
    pub column: Option<usize>,
}

/// `line N: …` at the start of a URDF message (the URDF reader puts it there).
fn leading_line(message: &str) -> Option<usize> {
    message
        .strip_prefix("line ")?
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
}

impl ErrorReport {
    /// The report of a library error; `message` is the full text to show (the
    /// error with its causes).
    pub fn from_error(e: &Error, message: String) -> ErrorReport {
        let (file, line, column) = match e {
            Error::Sidecar { path, at, .. } => (
                Some(path.display().to_string()),
                at.map(|l| l.line),
                at.map(|l| l.column),
            ),
            Error::Urdf { path, message } => (
                Some(path.display().to_string()),
                leading_line(message),
                None,
            ),
            Error::Io { path, .. } | Error::Assembly { path, .. } | Error::Plot { path, .. } => {
                (Some(path.display().to_string()), None, None)
            }
            _ => (None, None, None),
        };
        ErrorReport {
            error: message,
            file,
            line,
            column,
        }
    }

    /// An error from outside the library (usage, I/O of the binary): the file the
    /// command was given.
    pub fn other(message: String, file: Option<String>) -> ErrorReport {
        ErrorReport {
            error: message,
            file,
            line: None,
            column: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Location;

    #[test]
    fn places_are_kept() {
        let e = Error::Sidecar {
            path: "t.yaml".into(),
            at: Some(Location { line: 4, column: 7 }),
            message: "bad".into(),
        };
        let r = ErrorReport::from_error(&e, e.to_string());
        assert_eq!((r.line, r.column), (Some(4), Some(7)));
        assert_eq!(r.file.as_deref(), Some("t.yaml"));
        let u = Error::Urdf {
            path: "r.urdf".into(),
            message: "line 12: not a readable URDF".into(),
        };
        assert_eq!(ErrorReport::from_error(&u, u.to_string()).line, Some(12));
    }
}
