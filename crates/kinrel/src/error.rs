//! Typed errors of the library. Each variant carries the data that explains it, and its message
//! says how to fix the input.

use std::path::PathBuf;

/// Every error the library reports.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A study or robot file is not valid TOML or does not have the expected shape.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the parser said, with the line and column.
        message: String,
    },
    /// A value in a study is out of its domain.
    #[error("invalid `{field}`: {message}")]
    Invalid {
        /// Where the value sits in the study, e.g. `robot.joints[2].limits`.
        field: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// A value given to the library (not read from a file) is out of its domain.
    #[error("invalid {input}: {message}")]
    Input {
        /// Which value, as the library names it: `joint 2 b_xy`, `joint 3 error`, `link a2`,
        /// `e_max`, `joint 1 limits`.
        input: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// A value of a file is out of its domain: the error of the value (at its field) and the
    /// file it is in.
    #[error("{path}: {error}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error, naming the field (printed within this one's message, not as its cause).
        error: Box<Error>,
    },
    /// A list of joint values has the wrong length.
    #[error("expected {expected} joint values, found {found}: give one value per joint, comma-separated")]
    JointCount {
        /// The number of joints of the mechanism.
        expected: usize,
        /// The number of values given.
        found: usize,
    },
    /// A joint value is outside its limits.
    #[error("joint {joint} value {value} is outside its limits [{lower}, {upper}] (file units)")]
    OutsideLimits {
        /// The joint (1-based).
        joint: usize,
        /// The value given, in the file's units.
        value: f64,
        /// The lower limit, in the file's units.
        lower: f64,
        /// The upper limit, in the file's units.
        upper: f64,
    },
    /// Inverse kinematics found no configuration within the joint limits.
    #[error("target {target} is out of reach: {message}")]
    Unreachable {
        /// The target, as given.
        target: String,
        /// What the solver found (best residual, reach).
        message: String,
    },
    /// A URDF file could not be turned into a chain.
    #[error("URDF {path}: {message}")]
    Urdf {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A configuration is singular where the method needs a regular one.
    #[error("singular configuration: {message}")]
    Singular {
        /// Which matrix is singular and what to do.
        message: String,
    },
    /// A method cannot give an answer for this problem (e.g. a gradient method at a cusp).
    #[error("method `{method}` cannot be used here: {message}")]
    NotApplicable {
        /// The method's name as on the command line.
        method: String,
        /// Why, and what to use instead.
        message: String,
    },
    /// A run was cancelled through its run context (`reliability::context::RunContext`).
    #[error("{what} was cancelled")]
    Cancelled {
        /// What was running.
        what: String,
    },
    /// An iterative solver did not converge.
    #[error("{what} did not converge: {message}")]
    NotConverged {
        /// The solver.
        what: String,
        /// What was reached and which setting to change.
        message: String,
    },
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Shorthand for an [`Error::Input`].
pub(crate) fn input(name: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Input { input: name.into(), message: message.into() }
}

impl Error {
    /// The same error placed at a field of a file: an [`Error::Input`] becomes an
    /// [`Error::Invalid`] at `field` with its message (and `hint` appended); other errors are
    /// returned unchanged. The study layer uses it to name the field a value came from.
    #[must_use]
    pub fn at_field(self, field: impl Into<String>, hint: &str) -> Self {
        if let Self::InFile { path, error } = self {
            return Self::InFile { path, error: Box::new(error.at_field(field, hint)) };
        }
        match self {
            Self::Input { message, .. } | Self::Invalid { message, .. } => {
                Self::Invalid { field: field.into(), message: format!("{message}{hint}") }
            }
            other => other,
        }
    }
}

impl Error {
    /// The same error about the library input `name`: an [`Error::Invalid`] (from a value's own
    /// check) becomes an [`Error::Input`] naming it; other errors are returned unchanged.
    #[must_use]
    pub(crate) fn at_input(self, name: &str) -> Self {
        match self {
            Self::Invalid { message, .. } => Self::Input { input: name.to_owned(), message },
            other => other,
        }
    }
}

/// Shorthand for an [`Error::Invalid`].
pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Invalid { field: field.into(), message: message.into() }
}
