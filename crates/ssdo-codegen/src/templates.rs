//! The tera templates, embedded at build time from the workspace's `templates/` folder.

use std::sync::OnceLock;

/// `(name, text)` of every template and shared snippet.
const SOURCES: &[(&str, &str)] = &[
    (
        "sat/header.wgsl",
        include_str!("../../../templates/sat/header.wgsl"),
    ),
    (
        "sat/to_elem.wgsl",
        include_str!("../../../templates/sat/to_elem.wgsl"),
    ),
    (
        "sat_lines.wgsl.tera",
        include_str!("../../../templates/sat_lines.wgsl.tera"),
    ),
    (
        "sat_columns_serial.wgsl.tera",
        include_str!("../../../templates/sat_columns_serial.wgsl.tera"),
    ),
    (
        "copy.wgsl.tera",
        include_str!("../../../templates/copy.wgsl.tera"),
    ),
];

/// Templates every method shares.
const SHARED: &[(&str, &str)] = &[
    (
        "ssdo/sanitise.wgsl",
        include_str!("../../../templates/ssdo/sanitise.wgsl"),
    ),
    (
        "ssdo/common.wgsl",
        include_str!("../../../templates/ssdo/common.wgsl"),
    ),
    (
        "ssdo/mip_level.wgsl",
        include_str!("../../../templates/ssdo/mip_level.wgsl"),
    ),
    (
        "ssdo/output.wgsl",
        include_str!("../../../templates/ssdo/output.wgsl"),
    ),
    (
        "ssdo/statvo.wgsl",
        include_str!("../../../templates/ssdo/statvo.wgsl"),
    ),
    (
        "ssdo/chords.wgsl",
        include_str!("../../../templates/ssdo/chords.wgsl"),
    ),
    (
        "ssdo/tap_stride.wgsl",
        include_str!("../../../templates/ssdo/tap_stride.wgsl"),
    ),
    (
        "mip.wgsl.tera",
        include_str!("../../../templates/mip.wgsl.tera"),
    ),
    (
        "gbuffer.wgsl.tera",
        include_str!("../../../templates/gbuffer.wgsl.tera"),
    ),
    (
        "features.wgsl.tera",
        include_str!("../../../templates/features.wgsl.tera"),
    ),
];

/// Every template and snippet: `(name, text)`.
fn all() -> impl Iterator<Item = (&'static str, &'static str)> {
    SOURCES
        .iter()
        .chain(SHARED)
        .chain(crate::ssdo_a::TEMPLATES)
        .chain(crate::ssdo_b::TEMPLATES)
        .chain(crate::ssdo_c::TEMPLATES)
        .copied()
}

/// The loaded template set, built once (autoescape off: this is WGSL, not HTML).
pub(crate) fn tera() -> &'static tera::Tera {
    static TERA: OnceLock<tera::Tera> = OnceLock::new();
    TERA.get_or_init(|| {
        let mut t = tera::Tera::new();
        t.autoescape_on(Vec::<&str>::new());
        t.add_raw_templates(all())
            .expect("the embedded templates parse (checked by the snapshot tests)");
        t
    })
}

#[cfg(test)]
mod tests {
    use ssdo_core::gbuffer::{COLOR_MAX, FALLBACK_NORMAL, MAX_DEPTH, MIN_DEPTH};

    /// Bindings are declared once, in Rust (`crate::bindings`): no template numbers one.
    #[test]
    fn no_template_declares_a_binding() {
        for (name, text) in super::all() {
            assert!(
                !text.contains("@binding("),
                "{name} declares a binding itself"
            );
        }
    }

    /// Constants are declared once, in Rust (`ssdo_core::wgsl_consts!`, placed as
    /// `{{ consts.NAME }}`): no template declares one from a context field.
    #[test]
    fn no_template_declares_a_constant_from_a_context_field() {
        for (name, text) in super::all() {
            for line in text.lines() {
                let declares = line.split("const ").skip(1).any(|rest| {
                    let end = rest.find(" = ").unwrap_or(rest.len());
                    let (head, value) = rest.split_at(end);
                    let ident = head.split(':').next().unwrap_or("");
                    !ident.is_empty()
                        && ident
                            .chars()
                            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
                        && value.starts_with(" = {{")
                });
                assert!(!declares, "{name} declares `{line}` from a context field");
            }
        }
    }

    /// The bad-value rules' constants in `templates/ssdo/sanitise.wgsl` are
    /// `ssdo_core::gbuffer`'s, which the references use.
    #[test]
    fn sanitise_constants_are_the_references() {
        let text = super::SHARED
            .iter()
            .find(|(name, _)| *name == "ssdo/sanitise.wgsl")
            .expect("the snippet")
            .1;
        for line in [
            format!(
                "const MIN_DEPTH_BITS: u32 = 0x{:08x}u;",
                MIN_DEPTH.to_bits()
            ),
            format!(
                "const MAX_DEPTH_BITS: u32 = 0x{:08x}u;",
                MAX_DEPTH.to_bits()
            ),
            format!("const COLOR_MAX: f32 = {COLOR_MAX:.1};"),
            format!(
                "const FALLBACK_NORMAL = vec3({:.1}, {:.1}, {:.1});",
                FALLBACK_NORMAL[0], FALLBACK_NORMAL[1], FALLBACK_NORMAL[2]
            ),
        ] {
            assert!(text.contains(&line), "sanitise.wgsl lacks `{line}`");
        }
    }
}
