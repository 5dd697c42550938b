//! `cargo xtask bench --check`: every method's presets (its default among them: Medium) at
//! 320x180, a few repeats interleaved, each as a paired ratio to the yardstick, held to the
//! ratios recorded in `docs/measurements/baseline.json`. A ratio more than [`MARGIN`] times its
//! baseline fails, naming the variant and both ratios; so does a preset the baseline does not
//! hold or holds under another variant (a preset changed: record it with `--update`, in a
//! commit of its own that says why). It is a ratio with a wide margin, not a timed test: a
//! slower machine slows the yardstick too.

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// How much a paired ratio may grow over its baseline before the check fails: a shared 2-core
/// machine moved paired ratios by up to about 20% between runs of the same tree.
pub const MARGIN: f64 = 1.5;

/// The `ssdo bench` arguments of the check (before `--json FILE`).
pub const ARGS: &[&str] = &[
    "bench",
    "--scene",
    "cornell",
    "--size",
    "320x180",
    "--quality",
    "all",
    "--warmup",
    "1",
    "--repeats",
    "7",
    "--no-error",
];

/// The recorded baseline.
pub fn baseline_path() -> PathBuf {
    crate::root()
        .join("docs")
        .join("measurements")
        .join("baseline.json")
}

/// One preset's row: (method, quality, variant, paired ratio to the yardstick).
type Entry = (String, String, String, f64);

/// The preset rows of an `ssdo bench --json` report (or of the baseline, which keeps them).
fn entries(report: &Value) -> Result<Vec<Entry>, String> {
    let rows = report["methods"]
        .as_array()
        .ok_or("the report has no `methods` array")?;
    let mut out = Vec::new();
    for r in rows {
        let (Some(q), Some(v)) = (r["quality"].as_str(), r["variant"].as_str()) else {
            continue;
        };
        let ratio = r["ratio_to_a_paired"]
            .as_f64()
            .ok_or_else(|| format!("{v}: no `ratio_to_a_paired`"))?;
        let method = r["method"].as_str().unwrap_or("?").to_string();
        out.push((method, q.to_string(), v.to_string(), ratio));
    }
    Ok(out)
}

/// Compares `run` with `baseline`: the failures, one line each (empty: the check passes).
pub fn compare(run: &[Entry], baseline: &[Entry]) -> Vec<String> {
    let mut failures = Vec::new();
    for (m, q, v, ratio) in run {
        match baseline.iter().find(|(bm, bq, _, _)| bm == m && bq == q) {
            None => failures.push(format!(
                "{m} {q} ({v}): not in the baseline; record it with `cargo xtask bench --check --update`"
            )),
            Some((_, _, bv, base)) if bv != v => failures.push(format!(
                "{m} {q}: the preset is now {v}, the baseline has {bv}: paired ratio to the yardstick {ratio:.3}, baseline {base:.3} ({:.2}x); record it with `cargo xtask bench --check --update`",
                ratio / base
            )),
            Some((_, _, _, base)) if *ratio > base * MARGIN => failures.push(format!(
                "{m} {q} ({v}): paired ratio to the yardstick {ratio:.3}, baseline {base:.3} ({:.2}x, more than {MARGIN}x)",
                ratio / base
            )),
            Some(_) => {}
        }
    }
    for (m, q, v, _) in baseline {
        if !run.iter().any(|(rm, rq, _, _)| rm == m && rq == q) {
            failures.push(format!(
                "{m} {q} ({v}): in the baseline but no longer a preset; record the change with `cargo xtask bench --check --update`"
            ));
        }
    }
    failures
}

fn read_json(path: &Path) -> Result<Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", path.display()))
}

/// Runs the check (or, with `update`, records its run as the new baseline). `extra` goes to
/// `ssdo bench` after the check's own arguments (e.g. `--adapter NAME`).
pub fn run(update: bool, extra: &[String]) -> Result<(), String> {
    let out = crate::root().join("target").join("bench-check.json");
    let json_arg = out.display().to_string();
    let mut args: Vec<String> = ARGS.iter().map(|s| s.to_string()).collect();
    args.extend(extra.iter().cloned());
    args.extend(["--json".to_string(), json_arg]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    crate::run(crate::ssdo(&refs, &[]), &format!("ssdo {}", refs.join(" ")))?;
    let report = read_json(&out)?;
    let got = entries(&report)?;
    if got.is_empty() {
        return Err("the run named no preset (no row has a `quality`)".into());
    }
    let path = baseline_path();
    if update {
        let baseline = json!({
            "what": "paired ratios of every preset to the yardstick; `cargo xtask bench --check` fails when one grows by more than 1.5x",
            "command": format!("ssdo {}", ARGS.join(" ")),
            "date": crate::measure::utc_now(),
            "adapter": report["adapter"],
            "yardstick": report["yardstick"],
            "methods": report["methods"].as_array().map(|rows| rows.iter().filter(|r| r["quality"].is_string()).map(|r| json!({
                "method": r["method"],
                "quality": r["quality"],
                "variant": r["variant"],
                "ratio_to_a_paired": r["ratio_to_a_paired"],
                "gpu_ms_median": r["gpu_ms_median"],
            })).collect::<Vec<_>>()),
        });
        let text = serde_json::to_string_pretty(&baseline).expect("serialises") + "\n";
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!(
            "xtask: wrote {} ({} presets); commit it on its own, saying why",
            path.display(),
            got.len()
        );
        return Ok(());
    }
    let baseline = entries(&read_json(&path).map_err(|e| {
        format!("{e} (record a baseline with `cargo xtask bench --check --update`)")
    })?)?;
    for (m, q, v, ratio) in &got {
        let base = baseline
            .iter()
            .find(|(bm, bq, _, _)| bm == m && bq == q)
            .map_or("-".to_string(), |b| format!("{:.3}", b.3));
        eprintln!("xtask: {m:7} {q:6} {ratio:.3} (baseline {base})  {v}");
    }
    let failures = compare(&got, &baseline);
    if failures.is_empty() {
        eprintln!(
            "xtask: bench --check: {} presets within {MARGIN}x of their baseline ratios",
            got.len()
        );
        Ok(())
    } else {
        Err(format!(
            "bench --check: {} of {} presets off their baseline:\n  {}",
            failures.len(),
            got.len(),
            failures.join("\n  ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(m: &str, q: &str, v: &str, r: f64) -> Entry {
        (m.into(), q.into(), v.into(), r)
    }

    #[test]
    fn a_ratio_past_the_margin_a_changed_preset_and_a_missing_one_fail_by_name() {
        let base = vec![
            e("SSDO-C", "medium", "c1", 0.10),
            e("SSDO-A", "low", "a1", 0.2),
        ];
        assert!(compare(&base, &base).is_empty());
        let within = vec![
            e("SSDO-C", "medium", "c1", 0.149),
            e("SSDO-A", "low", "a1", 0.1),
        ];
        assert!(compare(&within, &base).is_empty());
        let slow = vec![
            e("SSDO-C", "medium", "c1", 0.21),
            e("SSDO-A", "low", "a1", 0.2),
        ];
        let f = compare(&slow, &base);
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(f[0].contains("c1") && f[0].contains("0.210") && f[0].contains("0.100"));
        let changed = vec![
            e("SSDO-C", "medium", "c2", 0.1),
            e("SSDO-A", "low", "a1", 0.2),
        ];
        assert!(compare(&changed, &base)[0].contains("now c2"));
        let gone = vec![e("SSDO-C", "medium", "c1", 0.1)];
        assert!(compare(&gone, &base)[0].contains("no longer a preset"));
    }

    #[test]
    fn entries_skip_rows_without_a_quality() {
        let report = json!({"methods": [
            {"method": "none", "variant": null, "quality": null, "ratio_to_a_paired": 0.0},
            {"method": "SSDO-A", "variant": "y", "quality": null, "ratio_to_a_paired": 1.0},
            {"method": "SSDO-C", "variant": "c", "quality": "low", "ratio_to_a_paired": 0.05},
        ]});
        assert_eq!(
            entries(&report).unwrap(),
            vec![e("SSDO-C", "low", "c", 0.05)]
        );
    }
}
