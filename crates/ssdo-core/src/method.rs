//! The methods the toolkit runs, by name.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A screen-space directional occlusion method (or none at all, the baseline row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// No occlusion: the G-buffer's direct-lit colour as it is.
    None,
    /// SSDO-A: hemisphere sampling with one indirect bounce (eq. 5, 6), then a blur.
    A,
    /// SSDO-B: StatVO on summed-area tables with adaptive layers (eq. 2, 7-9).
    B,
    /// SSDO-C: StatVO on a depth- and normal-aware blur of a mip (eq. 2, 7-9, no SATs).
    C,
}

impl Method {
    /// Every method, in the order tables and contact sheets show them.
    pub const ALL: [Method; 4] = [Method::None, Method::A, Method::B, Method::C];

    /// The command-line word: `none`, `a`, `b`, `c`.
    pub fn token(self) -> &'static str {
        match self {
            Method::None => "none",
            Method::A => "a",
            Method::B => "b",
            Method::C => "c",
        }
    }

    /// The label pictures and tables use: `none`, `SSDO-A`, ...
    pub fn label(self) -> &'static str {
        match self {
            Method::None => "none",
            Method::A => "SSDO-A",
            Method::B => "SSDO-B",
            Method::C => "SSDO-C",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.token())
    }
}

/// A method name that is not one of [`Method::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown method `{0}`; valid methods: none, a, b, c")]
pub struct UnknownMethod(pub String);

impl FromStr for Method {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.to_ascii_lowercase();
        let word = lower.strip_prefix("ssdo-").unwrap_or(&lower);
        Method::ALL
            .into_iter()
            .find(|m| m.token() == word)
            .ok_or_else(|| UnknownMethod(s.into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_round_trip_and_unknown_names_list_the_valid_ones() {
        for m in Method::ALL {
            assert_eq!(m.token().parse::<Method>().unwrap(), m);
            assert_eq!(m.label().parse::<Method>().unwrap(), m);
        }
        let e = "d".parse::<Method>().unwrap_err().to_string();
        assert!(e.contains("`d`") && e.contains("none, a, b, c"), "{e}");
    }
}
