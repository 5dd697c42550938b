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

/// Reads the dash-separated fields of a method variant's name, with errors that quote the
/// name and the accepted form.
/// `name` without a trailing `-{flag}`, and whether it had one (the optional knobs that
/// variant names spell only when they differ from the default).
pub(crate) fn strip_flag<'a>(name: &'a str, flag: &str) -> (&'a str, bool) {
    match name.strip_suffix(flag).and_then(|n| n.strip_suffix('-')) {
        Some(rest) => (rest, true),
        None => (name, false),
    }
}

/// `rest` without a trailing `-{tag}{digits}`, and the number (the optional numbered knobs,
/// e.g. `-blur9`); digits that overflow a u32 are a bad `field` of `name`, followed by
/// `expected`.
pub(crate) fn strip_number<'a>(
    name: &str,
    rest: &'a str,
    tag: &str,
    field: &str,
    expected: &str,
) -> Result<(&'a str, Option<u32>), ParseError> {
    match rest.rsplit_once(&format!("-{tag}")) {
        Some((head, digits))
            if !digits.is_empty() && digits.bytes().all(|c| c.is_ascii_digit()) =>
        {
            let n = digits.parse::<u32>().map_err(|_| ParseError {
                name: name.into(),
                reason: format!("bad {field} field `{tag}{digits}`{expected}"),
            })?;
            Ok((head, Some(n)))
        }
        _ => Ok((rest, None)),
    }
}

pub(crate) struct NameFields<'a> {
    name: &'a str,
    form: &'static str,
    /// The fields after the prefix; the last one takes the rest of the name.
    pub fields: Vec<&'a str>,
}

impl<'a> NameFields<'a> {
    /// Splits `name` after `prefix` into exactly `count` fields.
    pub fn split(
        name: &'a str,
        prefix: &str,
        count: usize,
        form: &'static str,
    ) -> Result<Self, ParseError> {
        let mut me = NameFields {
            name,
            form,
            fields: Vec::new(),
        };
        let rest = name
            .strip_prefix(prefix)
            .ok_or_else(|| me.bad(&format!("no {prefix} prefix")))?;
        me.fields = rest.splitn(count, '-').collect();
        if me.fields.len() != count || me.fields.iter().any(|f| f.is_empty()) {
            return Err(me.bad("wrong number of fields"));
        }
        Ok(me)
    }

    /// A parse error for this name.
    pub fn bad(&self, reason: &str) -> ParseError {
        ParseError {
            name: self.name.into(),
            reason: format!("{reason}; expected {}", self.form),
        }
    }

    /// Field `i` as a number after its one-letter `tag` (`s16` -> 16).
    pub fn number(&self, i: usize, tag: &str, what: &str) -> Result<u32, ParseError> {
        let f = self.fields[i];
        f.strip_prefix(tag)
            .and_then(|n| n.parse::<u32>().ok())
            .ok_or_else(|| self.bad(&format!("bad {what} field `{f}`")))
    }
}
