//! The tera templates, embedded at build time from the workspace's `templates/` folder.

use std::sync::OnceLock;

/// `(name, text)` of every template and shared snippet.
const SOURCES: &[(&str, &str)] = &[
    (
        "sat/header.wgsl",
        include_str!("../../../templates/sat/header.wgsl"),
    ),
    (
        "sat/sources.wgsl",
        include_str!("../../../templates/sat/sources.wgsl"),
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

/// The loaded template set, built once (autoescape off: this is WGSL, not HTML).
pub(crate) fn tera() -> &'static tera::Tera {
    static TERA: OnceLock<tera::Tera> = OnceLock::new();
    TERA.get_or_init(|| {
        let mut t = tera::Tera::new();
        t.autoescape_on(Vec::<&str>::new());
        t.add_raw_templates(SOURCES.iter().copied())
            .expect("the embedded templates parse (checked by the snapshot tests)");
        t
    })
}
