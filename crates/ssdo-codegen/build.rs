//! Embeds the shipped shader set (`shaders/*.wgsl`, written by `cargo xtask codegen` and held
//! to the templates by `tests/snapshots.rs`) as a sorted table: the prebuilt modules that
//! `render` hands out when the `generate` feature (tera at run time) is off.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"))
        .join("../../shaders");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut stems: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter_map(|p| {
                    let name = p.file_name()?.to_str()?;
                    let stem = name.strip_suffix(".wgsl")?.to_string();
                    Some((stem, p.canonicalize().ok()?))
                })
                .collect()
        })
        // No shader set (a packaged crate without it): nothing is prebuilt, and `render`
        // without `generate` refuses every variant by name.
        .unwrap_or_default();
    stems.sort();
    let mut out = String::from(
        "/// `(stem, WGSL)` of every shipped module, sorted by stem (`{variant}.{pass}`).\n\
         pub(crate) static PREBUILT: &[(&str, &str)] = &[\n",
    );
    for (stem, path) in &stems {
        println!("cargo:rerun-if-changed={}", path.display());
        writeln!(
            out,
            "    ({stem:?}, include_str!({:?})),",
            path.display().to_string()
        )
        .expect("writing to a String");
    }
    out.push_str("];\n");
    let dest = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("prebuilt.rs");
    std::fs::write(&dest, out).expect("OUT_DIR is writable");
}
