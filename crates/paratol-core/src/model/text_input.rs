//! Reading an input file as text, with the limits checked before anything is
//! allocated for it: a regular file only (a FIFO, device or folder is refused, never
//! read or waited on), its size (from the file system, before reading, and again while
//! reading, so a file that grows meanwhile is cut off), then UTF-8 with the line and
//! column of the first invalid byte.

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
    /// A variant table (at most 16 MiB, `variants::MAX_TABLE_BYTES`).
    Table,
}

impl Input {
    fn limit(self) -> u64 {
        match self {
            Input::Sidecar => MAX_SIDECAR_BYTES,
            Input::Urdf => MAX_URDF_BYTES,
            Input::Table => super::variants::MAX_TABLE_BYTES,
        }
    }

    fn error(self, path: &Path, at: Option<Location>, message: String) -> Error {
        match self {
            Input::Sidecar | Input::Table => Error::Sidecar {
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

/// The bytes of the input file `path`: a regular file (links to one are followed: an
/// input is the user's choice) of at most `limit` bytes.
pub fn read_bytes(path: &Path, input: Input) -> Result<Vec<u8>> {
    use std::io::Read;
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        // A FIFO would block the open until a writer comes; regular files ignore it.
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "a FIFO, socket or device"
        };
        return Err(input.error(
            path,
            None,
            format!("it is {what}, not a regular file; paratol reads inputs from files only"),
        ));
    }
    check_size(path, input, meta.len())?;
    let mut bytes = Vec::new();
    file.take(input.limit() + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    check_size(path, input, bytes.len() as u64)?;
    Ok(bytes)
}

/// The file's text: a regular file of at most the input's size limit, valid UTF-8.
pub fn read_text(path: &Path, input: Input) -> Result<String> {
    let bytes = read_bytes(path, input)?;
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
                Input::Table => "variant table",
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

    #[cfg(unix)]
    #[test]
    fn devices_fifos_and_folders_are_refused_without_reading() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        for p in [Path::new("/dev/zero"), &fifo, dir.path()] {
            let e = read_text(p, Input::Sidecar).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{}: {e}", p.display());
        }
    }
}
