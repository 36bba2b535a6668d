//! paratol's errors as Python exceptions: the library's message (with its causes) as the
//! exception's text, and the place it names as `file`, `line`, `column` attributes.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::{create_exception, PyErr};

use paratol::report::error_report::ErrorReport;

create_exception!(
    paratol,
    ParatolError,
    PyException,
    "Base class of paratol's errors."
);
create_exception!(
    paratol,
    InputError,
    ParatolError,
    "A tolerance file, URDF, variant table or argument that is not valid (file:line in the message)."
);
create_exception!(
    paratol,
    AssemblyError,
    ParatolError,
    "The closure frames do not meet: the robot does not assemble at the pose asked for."
);
create_exception!(
    paratol,
    OutputError,
    ParatolError,
    "An output folder or file that could not be written."
);

/// The message with every cause, as the binary prints it on one line.
fn full_message(e: &paratol::Error) -> String {
    let mut parts = vec![e.to_string()];
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        let text = s.to_string();
        // A variant that prints its source in its own message names it once.
        if !parts.last().is_some_and(|p| p.ends_with(&text)) {
            parts.push(text);
        }
        source = s.source();
    }
    parts.join(": ")
}

/// The Python exception of a library error.
pub fn to_py(py: Python<'_>, e: paratol::Error) -> PyErr {
    let message = full_message(&e);
    let report = ErrorReport::from_error(&e, message.clone());
    let err = match &e {
        paratol::Error::Assembly { .. } => AssemblyError::new_err(message),
        paratol::Error::Write { .. } | paratol::Error::Plot { .. } => OutputError::new_err(message),
        paratol::Error::Problem { .. } => ParatolError::new_err(message),
        _ => InputError::new_err(message),
    };
    let value = err.value(py);
    // Setting an attribute on a fresh exception instance cannot fail short of memory.
    let _ = value.setattr("file", report.file);
    let _ = value.setattr("line", report.line);
    let _ = value.setattr("column", report.column);
    err
}

/// A usage error of the Python call itself (an unknown `sources`, …).
pub fn usage(py: Python<'_>, message: String) -> PyErr {
    to_py(py, paratol::Error::Usage(message))
}

/// Register the exception classes in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ParatolError", py.get_type::<ParatolError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("AssemblyError", py.get_type::<AssemblyError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    Ok(())
}
