//! The library's one error type. Every variant says what was wrong in words a user can act on;
//! the CLI maps [`Error::is_user_error`] to exit code 2.

use std::path::PathBuf;

/// Everything that can go wrong between a model file and a report. New kinds of failure may be
/// added: a `match` outside this crate keeps a catch-all arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A model-file value broke a rule: names the file, the field path, the value and the rule.
    #[error("{file}: {field} = {value}: {rule}")]
    InvalidField {
        /// The file (or where the model came from).
        file: String,
        /// The dotted field path.
        field: String,
        /// The value given.
        value: String,
        /// The rule it broke.
        rule: String,
    },
    /// The model file is not valid JSON or does not have the documented shape.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// What is wrong, with the field path.
        message: String,
    },
    /// A command-line or API argument broke a rule.
    #[error("{name} = {value}: {rule}")]
    InvalidArgument {
        /// The argument's name (option, field or matrix).
        name: String,
        /// The value given.
        value: String,
        /// The rule it broke.
        rule: String,
    },
    /// A channel name that the model does not have.
    #[error("unknown {kind} '{name}' (available: {available})")]
    UnknownChannel {
        /// "input" or "output".
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The names there are.
        available: String,
    },
    /// A design name the model does not offer.
    #[error("unknown design '{name}' for a {vehicle} (available: {available})")]
    UnknownDesign {
        /// The name asked for.
        name: String,
        /// The kind of vehicle.
        vehicle: &'static str,
        /// The designs there are.
        available: String,
    },
    /// A frequency of the grid lies on a pole: the response is infinite there.
    #[error(
        "frequency {freq_hz} Hz lies on a pole of the system ({pole_re} {pole_im:+}j rad/s): \
         the response is infinite there; move the grid point"
    )]
    PoleOnGrid {
        /// The grid frequency, Hz.
        freq_hz: f64,
        /// The pole's real part, rad/s.
        pole_re: f64,
        /// The pole's imaginary part, rad/s.
        pole_im: f64,
    },
    /// A legal model that double precision cannot solve to the promised accuracy (the user can
    /// change it, so it is a user error).
    #[error("the model cannot be solved accurately: {0}")]
    BadlyScaled(String),
    /// A legal request that cannot be carried out as asked (a switching rule that chatters, a run
    /// that leaves the range of doubles); the message says what to change. A user error.
    #[error("{0}")]
    Refused(String),
    /// A result could not be written as JSON (a bug: every result is plain data).
    #[error("writing JSON failed: {0}")]
    Json(#[from] serde_json::Error),
    /// A numerical step failed or produced a non-finite number.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A dense decomposition (faer's) did not converge; the source is faer's own error.
    #[error("numerical failure: {what} did not converge")]
    Decomposition {
        /// What was being decomposed ("the eigenvalues of A", ...).
        what: String,
        /// faer's error.
        #[source]
        source: DecompositionError,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plot '{name}': {message}")]
    Plot {
        /// The plot's name.
        name: String,
        /// What went wrong.
        message: String,
    },
}

/// The failure of one of faer's decompositions, kept as faer reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DecompositionError {
    /// An eigendecomposition (or the eigenvalues alone).
    #[error("eigendecomposition: {0:?}")]
    Eigen(faer::linalg::evd::EvdError),
    /// A singular value decomposition.
    #[error("singular value decomposition: {0:?}")]
    Svd(faer::linalg::svd::SvdError),
    /// A generalised eigendecomposition (QZ).
    #[error("generalised eigendecomposition: {0:?}")]
    GeneralisedEigen(faer::linalg::gevd::GevdError),
}

impl Error {
    /// A decomposition of `what` that failed with faer's error `source`.
    pub(crate) fn decomposition(
        what: impl Into<String>,
        source: impl Into<DecompositionError>,
    ) -> Self {
        Error::Decomposition {
            what: what.into(),
            source: source.into(),
        }
    }
}

impl From<faer::linalg::evd::EvdError> for DecompositionError {
    fn from(e: faer::linalg::evd::EvdError) -> Self {
        DecompositionError::Eigen(e)
    }
}

impl From<faer::linalg::svd::SvdError> for DecompositionError {
    fn from(e: faer::linalg::svd::SvdError) -> Self {
        DecompositionError::Svd(e)
    }
}

impl From<faer::linalg::gevd::GevdError> for DecompositionError {
    fn from(e: faer::linalg::gevd::GevdError) -> Self {
        DecompositionError::GeneralisedEigen(e)
    }
}

impl Error {
    /// True when the error comes from the user's input (model file, arguments), not from the tool.
    pub fn is_user_error(&self) -> bool {
        !matches!(
            self,
            Error::Numerical(_) | Error::Decomposition { .. } | Error::Json(_) | Error::Plot { .. }
        )
    }

    /// A failed read or write of `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// A bad argument: its name, the value given and the rule it broke.
    pub fn argument(
        name: impl AsRef<str>,
        value: impl std::fmt::Display,
        rule: impl AsRef<str>,
    ) -> Self {
        Error::InvalidArgument {
            name: name.as_ref().to_string(),
            value: value.to_string(),
            rule: rule.as_ref().to_string(),
        }
    }
}

impl Error {
    /// A bad argument's rule with another way out appended (`", or use --format csv"`); any
    /// other error unchanged.
    pub fn or_else_hint(self, hint: &str) -> Self {
        match self {
            Error::InvalidArgument { name, value, rule } => Error::InvalidArgument {
                name,
                value,
                rule: rule + hint,
            },
            other => other,
        }
    }
}

/// ridelab's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// `text` safe to print on one terminal line: control characters (line breaks, terminal escape
/// sequences) appear as escapes (`\n`, `\u{1b}`), so an echoed name can neither span lines nor
/// drive the terminal.
pub fn printable(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return text.into();
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out.into()
}

/// `text` with every long decimal number in short scientific form (`1e300`, not 301 digits), as
/// messages print values that came from the user.
pub fn short_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut token = String::new();
    let flush = |token: &mut String, out: &mut String| {
        let digits = token.chars().filter(char::is_ascii_digit).count();
        match token.parse::<f64>() {
            Ok(v) if digits > 17 && v != 0.0 && (v.abs() >= 1e17 || v.abs() < 1e-6) => {
                out.push_str(&format!("{v:e}"))
            }
            _ => out.push_str(token),
        }
        token.clear();
    };
    for c in text.chars() {
        let continues =
            c.is_ascii_digit() || (c == '.' && !token.is_empty()) || (c == '-' && token.is_empty());
        if continues {
            token.push(c);
        } else {
            flush(&mut token, &mut out);
            out.push(c);
        }
    }
    flush(&mut token, &mut out);
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_json_failure_keeps_its_source_and_is_not_the_users() {
        let bad = serde_json::from_str::<f64>("x").unwrap_err();
        let e = super::Error::from(bad);
        assert!(std::error::Error::source(&e).is_some());
        assert!(!e.is_user_error());
        assert!(e.to_string().starts_with("writing JSON failed: "), "{e}");
    }

    #[test]
    fn long_numbers_are_shortened_and_short_ones_kept() {
        let long = format!("{} Hz", 1e300);
        assert_eq!(super::short_numbers(&long), "1e300 Hz");
        let tiny = format!("mass_kg = {}", 1e-30);
        assert_eq!(super::short_numbers(&tiny), "mass_kg = 1e-30");
        let plain = "fmin 0.5 > fmax 0.25, seed 12345678901, v1.2.3, t = 0.10814061791462103 s";
        assert_eq!(super::short_numbers(plain), plain);
    }

    #[test]
    fn a_decomposition_failure_keeps_faer_error_as_its_source() {
        let e = super::Error::decomposition(
            "the eigenvalues of A",
            faer::linalg::evd::EvdError::NoConvergence,
        );
        assert_eq!(
            e.to_string(),
            "numerical failure: the eigenvalues of A did not converge"
        );
        let source = std::error::Error::source(&e).expect("a source");
        assert!(source.to_string().contains("NoConvergence"), "{source}");
        assert!(!e.is_user_error());
    }
}
