//! Snapshots of the generated WGSL, kept in one place: `shaders/`, which `cargo xtask codegen`
//! writes from the `shaders` rows of `tests/cases/*.toml` (the case files' own test checks
//! that those rows take every value of every knob). Every module the generator ships must
//! match its file byte for byte, and every `.wgsl` file there must still be generated.

use ssdo_codegen::manifest::shipped_modules;
use std::collections::BTreeSet;
use std::path::Path;

#[test]
fn generated_wgsl_matches_the_files_in_shaders() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let modules = shipped_modules().unwrap_or_else(|e| panic!("{e}"));
    let mut stale = Vec::new();
    let mut generated = BTreeSet::new();
    for m in &modules {
        let name = format!("{}.wgsl", m.stem());
        match std::fs::read_to_string(dir.join(&name)) {
            Ok(text) if text == m.wgsl => {}
            Ok(text) => {
                // The first differing line, to show what changed.
                let line = text
                    .lines()
                    .zip(m.wgsl.lines())
                    .position(|(a, b)| a != b)
                    .map_or(text.lines().count().min(m.wgsl.lines().count()), |i| i)
                    + 1;
                stale.push(format!("{name}: differs from line {line}"));
            }
            Err(_) => stale.push(format!("{name}: missing")),
        }
        generated.insert(name);
    }
    let on_disk: BTreeSet<String> = std::fs::read_dir(&dir)
        .expect("shaders/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".wgsl"))
        .collect();
    for name in on_disk.difference(&generated) {
        stale.push(format!("{name}: not generated any more"));
    }
    assert!(
        stale.is_empty(),
        "{} of {} modules differ from shaders/ (review the change, then run `cargo xtask codegen`):\n{}",
        stale.len(),
        modules.len(),
        stale.join("\n")
    );
}

#[test]
fn every_module_declares_its_bindings_once_and_in_order() {
    for m in shipped_modules().unwrap() {
        // The template writes the declarations from `Module::bindings` and nothing else.
        let declared: Vec<&str> = m
            .wgsl
            .lines()
            .filter(|l| l.starts_with("@group(0) @binding("))
            .collect();
        assert_eq!(declared.len(), m.bindings.len(), "{}", m.stem());
        for (i, line) in declared.iter().enumerate() {
            assert!(
                line.starts_with(&format!("@group(0) @binding({i}) ")),
                "{}: {line}",
                m.stem()
            );
        }
    }
}
