//! Reading an input file as text, with the limits checked before anything is
//! allocated for it: its size (from the file system, before reading), then
//! UTF-8 with the line and column of the first invalid byte.

use std::path::Path;

use crate::error::{Error, Location, Result};

/// Largest tolerance file (bytes). A hand-written one is a few kB; generated
/// ones for large robots stay well below a megabyte.
pub const MAX_SIDECAR_BYTES: u64 = 16 << 20;

/// Largest URDF (bytes). Meshes live in their own files; the largest robot
/// descriptions in common use (humanoids with every sensor) are a few MB.
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Which input a text is, for the error variant and the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    Sidecar,
    Urdf,
}

impl Input {
    fn limit(self) -> u64 {
        match self {
            Input::Sidecar => MAX_SIDECAR_BYTES,
            Input::Urdf => MAX_URDF_BYTES,
        }
    }

    fn error(self, path: &Path, at: Option<Location>, message: String) -> Error {
        match self {
            Input::Sidecar => Error::Sidecar {
                path: path.to_path_buf(),
                at,
                message,
            },
            Input::Urdf => Error::Urdf {
                path: path.to_path_buf(),
                message: match at {
                    Some(l) => format!("line {}: {message}", l.line),
                    None => message,
                },
            },
        }
    }
}

/// The file's text: at most the input's size limit, valid UTF-8.
pub fn read_text(path: &Path, input: Input) -> Result<String> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    check_size(path, input, size)?;
    let bytes = std::fs::read(path).map_err(io)?;
    check_size(path, input, bytes.len() as u64)?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        // `valid` is UTF-8 by construction: count its lines and characters.
        let text = std::str::from_utf8(valid).unwrap_or_default();
        let line_start = text.rfind('\n').map_or(0, |i| i + 1);
        let at = Location {
            line: text.matches('\n').count() + 1,
            column: text[line_start..].chars().count() + 1,
        };
        input.error(
            path,
            Some(at),
            format!(
                "invalid UTF-8 at byte {}: the file must be UTF-8 text",
                valid.len()
            ),
        )
    })
}

/// An error when a text of `size` bytes is over the input's limit.
pub fn check_size(path: &Path, input: Input, size: u64) -> Result<()> {
    if size <= input.limit() {
        return Ok(());
    }
    Err(input.error(
        path,
        None,
        format!(
            "the file is {size} bytes, more than the {} bytes a {} may have",
            input.limit(),
            match input {
                Input::Sidecar => "tolerance file",
                Input::Urdf => "URDF",
            }
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_utf8_is_located() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.yaml");
        std::fs::write(&p, b"robot: r\nplatform: \xc3\xa9\xff\n").unwrap();
        match read_text(&p, Input::Sidecar) {
            Err(Error::Sidecar {
                at: Some(at),
                message,
                ..
            }) => {
                assert_eq!((at.line, at.column), (2, 12), "{message}");
                assert!(message.contains("UTF-8"));
            }
            other => panic!("{other:?}"),
        }
        let e = read_text(&p, Input::Urdf).unwrap_err().to_string();
        assert!(e.contains("line 2: invalid UTF-8"), "{e}");
    }
}
