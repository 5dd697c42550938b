//! `cargo xtask codegen [--check]`: writes or checks the curated set in shaders/.

use ssdo_codegen::SpirvVal;
use ssdo_codegen::manifest::generate;
use std::collections::BTreeSet;

/// Writes shaders/ (or, with `check`, compares it and names every stale file).
pub fn run(check: bool) -> Result<(), String> {
    let spirv_val = SpirvVal::locate().map_err(|e| e.to_string())?;
    let files = generate(&spirv_val).map_err(|e| e.to_string())?;
    let dir = crate::root().join("shaders");
    let existing: BTreeSet<String> = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    let generated: BTreeSet<String> = files.iter().map(|f| f.name.clone()).collect();
    let mut stale = Vec::new();
    for f in &files {
        match std::fs::read(dir.join(&f.name)) {
            Ok(bytes) if bytes == f.bytes => {}
            Ok(_) => stale.push(format!("{} (differs)", f.name)),
            Err(_) => stale.push(format!("{} (missing)", f.name)),
        }
    }
    for name in existing.difference(&generated) {
        stale.push(format!("{name} (not generated any more)"));
    }
    if check {
        if stale.is_empty() {
            eprintln!("xtask: shaders/ is up to date ({} files)", files.len());
            return Ok(());
        }
        for s in &stale {
            eprintln!("stale: shaders/{s}");
        }
        return Err(format!(
            "{} stale file(s) in shaders/; run `cargo xtask codegen`",
            stale.len()
        ));
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for name in existing.difference(&generated) {
        let _ = std::fs::remove_file(dir.join(name));
    }
    for f in &files {
        let path = dir.join(&f.name);
        std::fs::write(&path, &f.bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    eprintln!(
        "xtask: wrote {} files to shaders/ ({} changed)",
        files.len(),
        stale.len()
    );
    Ok(())
}
