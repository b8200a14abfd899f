//! The one error type of the core. Every message names what was wrong (a recipe key such as
//! `fractal.octaves`, or an argument such as `out`), the value given and what is allowed.

use std::fmt;

/// What went wrong, always with a message fit to show a person.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// A recipe key has a bad value, or the recipe cannot be parsed.
    Recipe {
        /// The key's path, e.g. `fractal.octaves` (empty when the whole recipe is at fault).
        key: String,
        /// The value given and what is allowed.
        message: String,
    },
    /// An argument of a call (a buffer, a shape, a point array) does not fit.
    Argument {
        /// The argument's name, e.g. `out` or `origin[1]`.
        name: String,
        /// What it was and what is needed.
        message: String,
    },
    /// The combination is well-formed but not offered (e.g. the gradient of a ridged fractal).
    Unsupported {
        /// What is not offered, and what is.
        message: String,
    },
}

impl Error {
    /// A recipe error for `key`.
    pub fn recipe(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Recipe {
            key: key.into(),
            message: message.into(),
        }
    }
    /// An argument error for `name`.
    pub fn argument(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Argument {
            name: name.into(),
            message: message.into(),
        }
    }
    /// An unsupported combination.
    pub fn unsupported(message: impl Into<String>) -> Self {
        Error::Unsupported {
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Recipe { key, message } if key.is_empty() => write!(f, "recipe: {message}"),
            Error::Recipe { key, message } => write!(f, "recipe key `{key}` {message}"),
            Error::Argument { name, message } => write!(f, "argument `{name}` {message}"),
            Error::Unsupported { message } => write!(f, "unsupported: {message}"),
        }
    }
}

impl std::error::Error for Error {}
