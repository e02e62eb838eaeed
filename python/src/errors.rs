//! pamkit's errors as Python exceptions: `pamkit.Error` and its subclasses, each carrying the
//! message the CLI prints for the same problem.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    pamkit,
    Error,
    PyException,
    "Any pamkit error; the message is the one the pamkit CLI prints."
);
create_exception!(
    pamkit,
    FileError,
    Error,
    "A file cannot be read, or its contents are not what pamkit expects (robot, actuation, scenario, study or data file)."
);
create_exception!(
    pamkit,
    UnitError,
    Error,
    "A quantity has a missing or unknown unit, or a value out of its plausible range."
);
create_exception!(
    pamkit,
    InputError,
    Error,
    "An argument is not valid (an unknown key or joint, a wrong shape, an impossible setting)."
);
create_exception!(
    pamkit,
    SolverError,
    Error,
    "A simulation, plan, fit or study could not finish, or did not reach its goal."
);

/// Add the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("UnitError", py.get_type::<UnitError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    Ok(())
}

/// A file error with `e`'s message.
pub fn file(e: impl std::fmt::Display) -> PyErr {
    FileError::new_err(e.to_string())
}

/// A unit error with `e`'s message.
pub fn unit(e: impl std::fmt::Display) -> PyErr {
    UnitError::new_err(e.to_string())
}

/// An input error with `e`'s message.
pub fn input(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

/// A solver error with `e`'s message.
pub fn solver(e: impl std::fmt::Display) -> PyErr {
    SolverError::new_err(e.to_string())
}
