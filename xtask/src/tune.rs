//! `cargo xtask tune`: the README's sweep. The exhaustive front over the training scenes at
//! 320x180, then every other strategy with a quarter of its evaluations on the same cache (so
//! they measure nothing new: each replays the measurements the exhaustive run took, the way
//! Kernel Tuner's simulation mode compares strategies), and each one's hypervolume against
//! the exhaustive front's, with one reference point for all.

use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// The space: no occlusion, SSDO-A's 120 and SSDO-C's 24 variants, each with
/// occlusion_strength at the middle of its range and at the method's shipped value: 289
/// candidates. (B's variants run up to 45 times A's time on lavapipe, which would make the
/// exhaustive reference sweep take hours here; `--method all` tunes them on a GPU.)
const SPACE: &[&str] = &[
    "--scene",
    "train",
    "--method",
    "none,a,c",
    "--settings",
    "occlusion_strength",
    "--levels",
    "1",
    "--size",
    "320x180",
];

fn read(path: &Path) -> Result<Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the sweep; `extra` goes to every `ssdo tune` (e.g. `--adapter`).
pub fn run(extra: &[String]) -> Result<(), String> {
    let out = crate::root().join("ssdo-out").join("tune");
    let cache = out.join("train.jsonl");
    let arg = |p: &Path| p.display().to_string();
    let exhaustive = out.join("exhaustive.json");
    let mut args: Vec<String> = SPACE.iter().map(|s| s.to_string()).collect();
    args.extend([
        "--strategy".into(),
        "exhaustive".into(),
        "--cache".into(),
        arg(&cache),
        "--json".into(),
        arg(&exhaustive),
        "--report".into(),
        arg(&out.join("report")),
        "--t4".into(),
        arg(&out.join("exhaustive.t4.json")),
    ]);
    args.extend(extra.iter().cloned());
    crate::run(
        crate::ssdo(&["tune"], &args),
        "ssdo tune --strategy exhaustive",
    )?;
    let ex = read(&exhaustive)?;
    let n = ex["evaluations"].as_u64().unwrap_or(0) as usize;
    let hv_ex = ex["hypervolume"].as_f64().unwrap_or(0.0);
    let reference = format!(
        "{},{}",
        ex["hv_reference"][0].as_f64().unwrap_or(1.0),
        ex["hv_reference"][1].as_f64().unwrap_or(1.0)
    );
    // A quarter of the evaluations, `none` (which every strategy gets first) included.
    let budget = (n / 4).saturating_sub(1);
    let mut table = String::new();
    let _ = writeln!(
        table,
        "| strategy | full evaluations | of exhaustive | cheap (half-size) evaluations | hypervolume | of exhaustive |\n|---|---|---|---|---|---|\n| exhaustive | {n} | 100% | 0 | {hv_ex:.6} | 100% |"
    );
    for strategy in ["surrogate", "evolve", "random", "halving"] {
        let json = out.join(format!("{strategy}.json"));
        let mut args: Vec<String> = SPACE.iter().map(|s| s.to_string()).collect();
        args.extend([
            "--strategy".into(),
            strategy.into(),
            "--budget".into(),
            budget.to_string(),
            "--hv-reference".into(),
            reference.clone(),
            "--cache".into(),
            arg(&cache),
            "--json".into(),
            arg(&json),
            "--profile-out".into(),
            arg(&out.join(format!("{strategy}-profile.toml"))),
        ]);
        args.extend(extra.iter().cloned());
        crate::run(
            crate::ssdo(&["tune"], &args),
            &format!("ssdo tune --strategy {strategy} --budget {budget} (replayed from the cache)"),
        )?;
        let r = read(&json)?;
        let e = r["full_evaluations"].as_u64().unwrap_or(0) as usize;
        let low = r["evaluations"].as_u64().unwrap_or(0) as usize - e;
        let hv = r["hypervolume"].as_f64().unwrap_or(0.0);
        let _ = writeln!(
            table,
            "| {} | {e} | {:.1}% | {low} | {hv:.6} | {:.1}% |",
            r["strategy"].as_str().unwrap_or(strategy),
            100.0 * e as f64 / n.max(1) as f64,
            100.0 * hv / hv_ex.max(1e-300)
        );
    }
    println!("\n{table}");
    let path = out.join("strategies.md");
    std::fs::write(&path, &table).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
