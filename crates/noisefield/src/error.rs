//! The one error type of the core. Every message names what was wrong (a recipe key such as
//! `fractal.octaves`, or an argument such as `out`), the value given and what is allowed.

use std::fmt;

/// What went wrong, always with a message fit to show a person.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// A recipe key has a bad value, or the recipe cannot be parsed.
    Recipe { key: String, message: String },
    /// An argument of a call (a buffer, a shape, a point array) does not fit.
    Argument { name: String, message: String },
    /// The combination is well-formed but not offered (e.g. the gradient of a ridged fractal).
    Unsupported { message: String },
}

impl Error {
    pub fn recipe(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Recipe {
            key: key.into(),
            message: message.into(),
        }
    }
    pub fn argument(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Argument {
            name: name.into(),
            message: message.into(),
        }
    }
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
