//! The test cases as data, as naga keeps a declaration beside each shader test: one TOML file
//! per family under `tests/cases/` (`sat.toml`, `ssdo_a.toml`, `ssdo_b.toml`, `ssdo_c.toml`),
//! each row a variant name, the checks it takes part in and why it is there. A row with
//! `shaders` is generated into `shaders/` (WGSL and SPIR-V: the curated set, and the snapshot
//! the tests compare the generator's output with); a row with `gpu` runs on the GPU against its
//! f64 reference at each of its `sizes`. Adding a row is all it takes. The files are compiled
//! in, so a library user gets the curated set without the repository.

use crate::Variant;
use serde::Deserialize;

/// A family of variants: one case file each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// The SAT builder (`sat-`).
    Sat,
    /// SSDO-A (`ssdo-a-`).
    A,
    /// SSDO-B (`ssdo-b-`).
    B,
    /// SSDO-C (`ssdo-c-`).
    C,
}

impl Family {
    /// Every family, in the order the curated set lists them.
    pub const ALL: [Family; 4] = [Family::Sat, Family::A, Family::B, Family::C];

    /// The case file's path from the repository root.
    pub fn path(self) -> &'static str {
        match self {
            Family::Sat => "tests/cases/sat.toml",
            Family::A => "tests/cases/ssdo_a.toml",
            Family::B => "tests/cases/ssdo_b.toml",
            Family::C => "tests/cases/ssdo_c.toml",
        }
    }

    fn text(self) -> &'static str {
        match self {
            Family::Sat => include_str!("../../../tests/cases/sat.toml"),
            Family::A => include_str!("../../../tests/cases/ssdo_a.toml"),
            Family::B => include_str!("../../../tests/cases/ssdo_b.toml"),
            Family::C => include_str!("../../../tests/cases/ssdo_c.toml"),
        }
    }

    /// The family a variant belongs to.
    pub fn of(v: &Variant) -> Family {
        match v {
            Variant::Sat(_) => Family::Sat,
            Variant::A(_) => Family::A,
            Variant::B(_) => Family::B,
            Variant::C(_) => Family::C,
        }
    }
}

/// One row of a case file.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The variant.
    pub variant: Variant,
    /// Whether it is generated into `shaders/` (and snapshot-checked there).
    pub shaders: bool,
    /// Whether it runs on the GPU against its f64 reference.
    pub gpu: bool,
    /// The sizes a GPU run uses, `(width, height)`.
    pub sizes: Vec<(u32, u32)>,
    /// Why the row is there.
    pub why: String,
}

/// A case file that does not say what it should, with the file, the row and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}{}: {message}", row.map(|r| format!(", case {r}")).unwrap_or_default())]
pub struct CaseError {
    /// The file's path from the repository root.
    pub file: &'static str,
    /// The 1-based row (`[[case]]` table), when the error is in one.
    pub row: Option<usize>,
    /// What is wrong.
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    case: Vec<Row>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Row {
    variant: String,
    checks: Vec<String>,
    #[serde(default)]
    sizes: Vec<String>,
    why: String,
}

/// Parses `WxH`.
fn size(s: &str) -> Option<(u32, u32)> {
    let (w, h) = s.split_once('x')?;
    let (w, h) = (w.parse().ok()?, h.parse().ok()?);
    (w > 0 && h > 0).then_some((w, h))
}

/// Parses one family's case text.
pub fn parse(family: Family, text: &str) -> Result<Vec<Case>, CaseError> {
    let file = family.path();
    let err = |row: Option<usize>, message: String| CaseError { file, row, message };
    let parsed: File = toml::from_str(text).map_err(|e| err(None, e.to_string()))?;
    let mut out: Vec<Case> = Vec::new();
    for (i, row) in parsed.case.into_iter().enumerate() {
        let at = Some(i + 1);
        let variant = Variant::parse(&row.variant)
            .map_err(|e| err(at, format!("variant `{}`: {e}", row.variant)))?;
        if Family::of(&variant) != family {
            return Err(err(
                at,
                format!("`{}` is not of this file's family", row.variant),
            ));
        }
        variant
            .check_structure()
            .map_err(|e| err(at, format!("`{}` is refused: {e}", row.variant)))?;
        if let Some(c) = row
            .checks
            .iter()
            .find(|c| !["shaders", "gpu"].contains(&c.as_str()))
        {
            return Err(err(at, format!("unknown check `{c}` (shaders, gpu)")));
        }
        let sizes = row
            .sizes
            .iter()
            .map(|s| size(s).ok_or_else(|| err(at, format!("size `{s}` is not WxH"))))
            .collect::<Result<Vec<_>, _>>()?;
        let gpu = row.checks.iter().any(|c| c == "gpu");
        if gpu && sizes.is_empty() {
            return Err(err(at, "a `gpu` case needs `sizes`".into()));
        }
        if out.iter().any(|c| c.variant == variant) {
            return Err(err(at, format!("`{}` is listed twice", row.variant)));
        }
        out.push(Case {
            variant,
            shaders: row.checks.iter().any(|c| c == "shaders"),
            gpu,
            sizes,
            why: row.why,
        });
    }
    Ok(out)
}

/// One family's cases, from its compiled-in file.
pub fn load(family: Family) -> Result<Vec<Case>, CaseError> {
    parse(family, family.text())
}

/// Every family's cases, in [`Family::ALL`] order.
pub fn all() -> Result<Vec<Case>, CaseError> {
    let mut out = Vec::new();
    for f in Family::ALL {
        out.extend(load(f)?);
    }
    Ok(out)
}

/// The curated set: every case with `shaders`, and the SAT variant each such B case builds
/// its tables with.
pub fn curated() -> Result<Vec<Variant>, CaseError> {
    let mut out: Vec<Variant> = all()?
        .into_iter()
        .filter(|c| c.shaders)
        .map(|c| c.variant)
        .collect();
    for v in out.clone() {
        if let Variant::B(b) = v {
            let sat = Variant::Sat(b.sat);
            if !out.contains(&sat) {
                out.push(sat);
            }
        }
    }
    Ok(out)
}

/// The cases of a family that run on the GPU.
pub fn gpu(family: Family) -> Result<Vec<Case>, CaseError> {
    Ok(load(family)?.into_iter().filter(|c| c.gpu).collect())
}

/// A knob value the `shaders` rows of a family never take, as `knob=value`: empty when the
/// rows cover every value of every knob (the snapshot covers the whole space's code paths).
pub fn uncovered(family: Family) -> Result<Vec<String>, CaseError> {
    Ok(uncovered_by(family, &load(family)?))
}

/// [`uncovered`] for the given rows of `family`.
fn uncovered_by(family: Family, cases: &[Case]) -> Vec<String> {
    use std::collections::BTreeSet;
    let rows: Vec<Variant> = cases
        .iter()
        .filter(|c| c.shaders)
        .map(|c| c.variant)
        .collect();
    // Every knob of a variant as `knob=value`, read from the variant type's own serialised
    // fields (nested ones, such as B's SAT, as `sat.tile`), so no list restates them.
    fn knobs(v: &Variant) -> Vec<String> {
        fn flatten(prefix: &str, value: &toml::Value, out: &mut Vec<String>) {
            match value {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        flatten(&key, v, out);
                    }
                }
                leaf => out.push(format!("{prefix}={leaf}")),
            }
        }
        let mut out = Vec::new();
        // A variant always serialises (plain fields and unit or tagged enums).
        if let Ok(value) = toml::Value::try_from(v) {
            flatten("", &value, &mut out);
        }
        out
    }
    let space: Vec<Variant> = match family {
        Family::Sat => crate::space::sat_space()
            .into_iter()
            .map(Variant::Sat)
            .collect(),
        Family::A => crate::AVariant::space()
            .into_iter()
            .map(Variant::A)
            .collect(),
        Family::B => crate::BVariant::space()
            .into_iter()
            .map(Variant::B)
            .collect(),
        Family::C => crate::CVariant::space()
            .into_iter()
            .map(Variant::C)
            .collect(),
    };
    let planned = crate::space::planned()
        .into_iter()
        .filter(|v| Family::of(v) == family);
    let wanted: BTreeSet<String> = space
        .iter()
        .chain(&planned.collect::<Vec<_>>())
        .flat_map(knobs)
        .collect();
    let seen: BTreeSet<String> = rows.iter().flat_map(knobs).collect();
    wanted.difference(&seen).cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_file_parses_and_covers_every_knob_value() {
        for f in Family::ALL {
            let cases = load(f).unwrap_or_else(|e| panic!("{e}"));
            assert!(!cases.is_empty(), "{f:?}");
            assert!(cases.iter().any(|c| c.gpu), "{f:?} has no GPU case");
            let missing = uncovered(f).unwrap();
            assert!(
                missing.is_empty(),
                "{}: no `shaders` case has {missing:?}",
                f.path()
            );
        }
        let curated = curated().unwrap();
        let names: std::collections::HashSet<String> = curated.iter().map(|v| v.name()).collect();
        assert_eq!(names.len(), curated.len(), "curated names repeat");
    }

    #[test]
    fn a_knob_value_no_row_takes_is_named() {
        let one =
            "[[case]]\nvariant = \"ssdo-a-s16-rot4x4-b5\"\nchecks = [\"shaders\"]\nwhy = \"x\"\n";
        let missing = uncovered_by(Family::A, &parse(Family::A, one).unwrap());
        for knob in ["samples=4", "rotation=\"hash\"", "blur=0"] {
            assert!(
                missing.iter().any(|m| m == knob),
                "{knob} not in {missing:?}"
            );
        }
        assert!(!missing.iter().any(|m| m == "samples=16"), "{missing:?}");
        // Nested knobs are named with their path.
        let b = "[[case]]\nvariant = \"ssdo-b-l4-m1-sat-t256-e2-serial-nopad-x2-u32fix-colserial-buf\"\nchecks = [\"shaders\"]\nwhy = \"x\"\n";
        let missing = uncovered_by(Family::B, &parse(Family::B, b).unwrap());
        assert!(
            missing.iter().any(|m| m.starts_with("sat.precision=")),
            "{missing:?}"
        );
    }

    #[test]
    fn bad_rows_are_refused_with_file_and_row() {
        let text = "[[case]]\nvariant = \"ssdo-a-s16-rot4x4-b5\"\nchecks = [\"gpu\"]\nsizes = [\"64x48\"]\nwhy = \"ok\"\n\n[[case]]\nvariant = \"ssdo-a-s5-rot4x4-b5\"\nchecks = [\"gpu\"]\nsizes = [\"64x48\"]\nwhy = \"bad\"\n";
        let e = parse(Family::A, text).unwrap_err();
        assert_eq!((e.file, e.row), ("tests/cases/ssdo_a.toml", Some(2)), "{e}");
        let e = parse(Family::B, text).unwrap_err();
        assert!(e.message.contains("family"), "{e}");
        let e = parse(Family::A, &text.replace("64x48", "64")).unwrap_err();
        assert!(e.message.contains("WxH"), "{e}");
        let e = parse(Family::A, &text.replace("\"gpu\"", "\"fast\"")).unwrap_err();
        assert!(e.message.contains("unknown check"), "{e}");
        let no_sizes =
            "[[case]]\nvariant = \"ssdo-a-s16-rot4x4-b5\"\nchecks = [\"gpu\"]\nwhy = \"x\"\n";
        assert!(
            parse(Family::A, no_sizes)
                .unwrap_err()
                .message
                .contains("sizes")
        );
    }
}
