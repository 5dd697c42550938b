//! Typed errors: why a variant is refused, why a name does not parse.

use serde::Serialize;
use std::fmt;

/// A variant refused by a constraint: which knob, its value, and the limit it breaks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Refusal {
    /// The knob (or derived quantity) that breaks the limit, e.g. `tile`.
    pub knob: &'static str,
    /// The offending value, as text.
    pub value: String,
    /// The limit, in words, e.g. `a power of two in 64..=8192`.
    pub limit: String,
}

impl Refusal {
    /// A refusal of `knob = value` because it breaks `limit`.
    pub fn new(knob: &'static str, value: impl ToString, limit: impl ToString) -> Self {
        Refusal {
            knob,
            value: value.to_string(),
            limit: limit.to_string(),
        }
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} breaks the limit: {}",
            self.knob, self.value, self.limit
        )
    }
}

impl std::error::Error for Refusal {}

/// A variant name that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot parse variant name `{name}`: {reason}")]
pub struct ParseError {
    /// The name as given.
    pub name: String,
    /// What is wrong with it, including the accepted forms.
    pub reason: String,
}
