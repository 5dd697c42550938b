//! `cargo xtask validate`: the whole space through naga and spirv-val.

use serde::Serialize;
use ssdo_codegen::{SpirvVal, check_all};
use ssdo_core::{DeviceLimits, limits::PRESET_NAMES, space};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

#[derive(Serialize)]
struct Report {
    variants: usize,
    /// Modules over all variants (one per pass).
    modules: usize,
    /// Distinct modules by code (comments, and so variant names, aside): each checked once.
    distinct_modules: usize,
    naga_passed: usize,
    spirv_val_passed: usize,
    spirv_val: String,
    /// How many variants fit each limits preset.
    fit: BTreeMap<String, usize>,
    failures: Vec<Failure>,
}

#[derive(Serialize)]
struct Failure {
    name: String,
    error: String,
}

/// Validates every variant; fails on any failure.
pub fn run(json: Option<&Path>) -> Result<(), String> {
    let spirv_val = SpirvVal::locate().map_err(|e| e.to_string())?;
    let mut variants = space::all();
    variants.extend(space::planned());
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let progress = |done: usize, total: usize| {
        if done.is_multiple_of(250) || done == total {
            eprint!("\rxtask: validated {done}/{total} variants");
            let _ = std::io::stderr().flush();
            if done == total {
                eprintln!();
            }
        }
    };
    let reports = check_all(&variants, Some(&spirv_val), threads, &progress);
    let failures: Vec<Failure> = reports
        .iter()
        .filter(|r| !(r.naga_passed() && r.spirv_val_passed()))
        .map(|r| Failure {
            name: r.name.clone(),
            error: format!("{:?}", r.modules),
        })
        .collect();
    let fit = PRESET_NAMES
        .iter()
        .map(|&p| {
            let limits = DeviceLimits::preset(p).expect("listed preset");
            (
                p.to_string(),
                variants.iter().filter(|v| v.check(&limits).is_ok()).count(),
            )
        })
        .collect();
    let all_modules: Vec<&str> = reports
        .iter()
        .filter_map(|r| r.modules.as_ref().ok())
        .flatten()
        .map(|m| m.code_hash.as_str())
        .collect();
    let distinct: std::collections::HashSet<&str> = all_modules.iter().copied().collect();
    let report = Report {
        variants: reports.len(),
        modules: all_modules.len(),
        distinct_modules: distinct.len(),
        naga_passed: reports.iter().filter(|r| r.naga_passed()).count(),
        spirv_val_passed: reports.iter().filter(|r| r.spirv_val_passed()).count(),
        spirv_val: spirv_val.path().display().to_string(),
        fit,
        failures,
    };
    let fit_text: Vec<String> = report.fit.iter().map(|(k, v)| format!("{k} {v}")).collect();
    let mut per_method: BTreeMap<&str, usize> = BTreeMap::new();
    for v in &variants {
        *per_method.entry(v.method()).or_default() += 1;
    }
    let method_text: Vec<String> = per_method.iter().map(|(k, v)| format!("{k} {v}")).collect();
    println!(
        "validate: {} variants ({}), {} modules of which {} distinct, each checked once, naga passed {}, spirv-val passed {} (vulkan1.3 + baseline), {} failures; fit per preset: {}",
        report.variants,
        method_text.join(", "),
        report.modules,
        report.distinct_modules,
        report.naga_passed,
        report.spirv_val_passed,
        report.failures.len(),
        fit_text.join(", ")
    );
    for f in report.failures.iter().take(5) {
        eprintln!("failure: {}: {}", f.name, f.error);
    }
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(&report).expect("report serialises");
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if report.failures.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} variants failed validation",
            report.failures.len()
        ))
    }
}
