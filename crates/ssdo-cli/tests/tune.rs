//! `ssdo tune` end to end on a tiny space: an interrupted sweep resumes with every
//! measurement kept and none repeated; a corrupt line and a torn last line are reported and
//! skipped, and a measurement whose shader code changed is taken again; three shards merged
//! hold exactly the unsharded run's measurements; the T4 export validates against the T4
//! schema; an external shader is tuned beside the methods; bench runs the profile's pick.

use assert_cmd::assert::Assert;
use predicates::prelude::*;
use predicates::str::contains;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::has_adapter;

/// The built `ssdo` (a `std` command: the interrupted sweep spawns it), with Mesa's runtime
/// folder set and no shard of the surrounding job.
fn ssdo() -> Command {
    let mut c = Command::new(assert_cmd::cargo::cargo_bin!("ssdo"));
    c.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
        "SSDO_SHARDS",
    ] {
        c.env_remove(k);
    }
    c
}

/// A small, cheap sweep: one view at 48x27, a cheap truth, `extra` arguments.
fn sweep(d: &Path, cache: &Path, extra: &[&str]) -> Command {
    let mut c = ssdo();
    c.args([
        "tune",
        "--scene",
        "cornell",
        "--view",
        "main",
        "--size",
        "48x27",
        "--repeats",
        "2",
        "--samples",
        "64",
        "--noise",
        "0.05",
        "--max-samples",
        "128",
    ])
    .arg("--out")
    .arg(d)
    .arg("--cache")
    .arg(cache)
    .args(extra);
    if !extra.contains(&"--strategy") {
        c.args(["--strategy", "exhaustive"]);
    }
    c
}

/// Runs `c` to its end: it must not panic.
fn run(c: Command) -> Assert {
    assert_cmd::Command::from_std(c)
        .assert()
        .stderr(contains("panicked").not())
}

/// Runs `c` to its end: it must succeed.
fn ok(c: Command) -> Assert {
    run(c).success()
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Every cache line's key (the measurement's identity), as canonical JSON.
fn keys(cache: &Path) -> Vec<String> {
    std::fs::read_to_string(cache)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Value = serde_json::from_str(l).expect("every line is a record");
            serde_json::to_string(&v["key"]).unwrap()
        })
        .collect()
}

/// The evaluations of the sweep below: `none`, and every C variant of the space at each
/// radius scale the one-level grid holds (its middle, and C's shipped value where that differs).
fn c_radius_sweep_evaluations() -> usize {
    use ssdo_core::{Method, SsdoSettings, Variant};
    let variants = ssdo_core::space::all()
        .iter()
        .filter(|v| matches!(v, Variant::C(_)))
        .count();
    let range = ssdo_core::tuning::RANGES
        .iter()
        .find(|r| r.name == "radius_scale")
        .expect("radius_scale is tunable");
    let middle = ssdo_tune::space::grid(range, 1)[0];
    let shipped = SsdoSettings::for_method(Method::C).radius_scale;
    let scales = if (middle - shipped).abs() < 1e-4 {
        1
    } else {
        2
    };
    1 + variants * scales
}

#[test]
fn an_interrupted_sweep_resumes_keeping_everything_and_repeating_nothing() {
    if !has_adapter() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cache = d.join("cache.jsonl");
    // none + every C variant x 2 radius scales: 97 measurements of one view (2026-12-18).
    let total = c_radius_sweep_evaluations();
    let space = [
        "--method",
        "none,c",
        "--settings",
        "radius_scale",
        "--levels",
        "1",
    ];
    let mut c = sweep(d, &cache, &space);
    let mut child = c
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        let n = std::fs::read_to_string(&cache).map_or(0, |t| t.lines().count());
        if n >= 8 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(300), "no progress");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted") && err.contains("resume"),
        "{err}"
    );
    let before = keys(&cache);
    assert!(
        before.len() >= 8 && before.len() < total,
        "{} lines",
        before.len()
    );
    let json_path = d.join("r.json");
    let mut c = sweep(d, &cache, &space);
    c.arg("--json").arg(&json_path);
    ok(c);
    let after = keys(&cache);
    assert_eq!(
        &after[..before.len()],
        &before[..],
        "earlier lines are kept as they were"
    );
    let unique: BTreeSet<&String> = after.iter().collect();
    assert_eq!(unique.len(), after.len(), "a measurement was repeated");
    assert_eq!(after.len(), total);
    let r = json(&json_path);
    assert_eq!(
        r["measured"].as_u64().unwrap() as usize,
        total - before.len()
    );
    assert_eq!(r["cached"].as_u64().unwrap() as usize, before.len());
    assert_eq!(r["evaluations"].as_u64().unwrap() as usize, total);
    assert_eq!(r["strategy"], "exhaustive");
    let front = r["front"].as_array().unwrap();
    assert!(!front.is_empty());
    for f in front {
        for k in [
            "method",
            "variant",
            "settings",
            "gpu_ms_median",
            "final_flip",
        ] {
            assert!(f.get(k).is_some(), "front row lacks {k}: {f}");
        }
    }
    // The same command again measures nothing.
    ok(sweep(d, &cache, &space));
    assert_eq!(keys(&cache).len(), total);
}

#[test]
fn corrupt_and_torn_lines_are_reported_and_skipped() {
    if !has_adapter() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let cache = d.join("cache.jsonl");
    let space = ["--method", "none,c", "--filter", "none,-k3-"];
    ok(sweep(d, &cache, &space));
    let text = std::fs::read_to_string(&cache).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let n = lines.len();
    assert!(n >= 4, "{n} lines");
    lines[2] = "{\"v\":1,\"key\":{\"adapter\":".into();
    // Line 2 as if its shader code had changed since: it must be measured again.
    let mut stale: Value = serde_json::from_str(&lines[1]).unwrap();
    assert_ne!(stale["key"]["code"], "none", "line 2 is a variant's");
    stale["key"]["code"] = "0123456789abcdef".into();
    lines[1] = serde_json::to_string(&stale).unwrap();
    let last = lines.pop().unwrap();
    let mut broken = lines.join("\n");
    broken.push('\n');
    broken.push_str(&last[..last.len() / 2]);
    std::fs::write(&cache, broken).unwrap();
    let json_path = d.join("r.json");
    let mut c = sweep(d, &cache, &space);
    c.arg("--json").arg(&json_path);
    let o = ok(c);
    let err = String::from_utf8_lossy(&o.get_output().stderr);
    assert!(err.contains(":3: skipped"), "{err}");
    assert!(err.contains(&format!(":{n}: skipped")), "{err}");
    assert!(
        err.contains("1 cached measurements are of shader code that has changed"),
        "{err}"
    );
    let r = json(&json_path);
    assert_eq!(
        r["measured"], 3,
        "the two lost measurements and the stale one are taken again"
    );
    assert_eq!(r["cached"].as_u64().unwrap() as usize, n - 3);
    // The file now holds every measurement once (beside the two bad lines and the stale one).
    let good: BTreeSet<String> = std::fs::read_to_string(&cache)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .map(|v| serde_json::to_string(&v["key"]).unwrap())
        .collect();
    assert_eq!(good.len(), n + 1);
}

#[test]
fn three_shards_merged_hold_exactly_the_unsharded_run_and_t4_validates() {
    if !has_adapter() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let external = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/external/plain-ao.wgsl"
    );
    let space = [
        "--method",
        "none,c",
        "--filter",
        "none,-k3-,-k5-",
        "--external",
        external,
    ];
    let whole = d.join("whole.jsonl");
    let t4 = d.join("t4.json");
    let report = d.join("report");
    let json_path = d.join("whole.json");
    let mut c = sweep(d, &whole, &space);
    c.arg("--t4")
        .arg(&t4)
        .arg("--report")
        .arg(&report)
        .arg("--json")
        .arg(&json_path);
    ok(c);
    let r = json(&json_path);
    assert!(
        r["results"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["method"] == "external"
                && e["final_flip"].as_f64().is_some_and(f64::is_finite)),
        "the external shader is scored: {}",
        r["results"]
    );
    for f in ["report.md", "plot.svg", "plot-cornell.svg", "front-0.png"] {
        assert!(report.join(f).exists(), "{f} missing");
    }
    assert!(
        d.join("profile.toml").exists(),
        "the profile goes beside the cache"
    );
    let shards: Vec<PathBuf> = (0..3).map(|k| d.join(format!("shard{k}.jsonl"))).collect();
    // One shard by flag, one as a Slurm array task, one as a Kubernetes Indexed Job pod.
    let mut c = sweep(d, &shards[0], &space);
    c.args(["--shard", "0/3"]);
    ok(c);
    let mut c = sweep(d, &shards[1], &space);
    c.envs([
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ]);
    ok(c);
    let mut c = sweep(d, &shards[2], &space);
    c.envs([("JOB_COMPLETION_INDEX", "2"), ("SSDO_SHARDS", "3")]);
    ok(c);
    let sizes: Vec<usize> = shards.iter().map(|s| keys(s).len()).collect();
    assert!(
        sizes.iter().all(|&n| n > 0),
        "every shard has work: {sizes:?}"
    );
    let merged = d.join("merged.jsonl");
    let mut c = ssdo();
    c.args(["tune", "merge"])
        .args(&shards)
        .arg("--out")
        .arg(&merged);
    ok(c);
    let a: BTreeSet<String> = keys(&whole).into_iter().collect();
    let b: Vec<String> = keys(&merged);
    assert_eq!(b.len(), sizes.iter().sum::<usize>(), "shards overlap");
    assert_eq!(a, b.into_iter().collect::<BTreeSet<_>>());
    // T4.
    let schema: Value = serde_json::from_str(ssdo_tune::t4::SCHEMA).unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    let doc = json(&t4);
    let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert!(doc["results"].as_array().unwrap().len() >= a.len());
}

#[test]
fn bad_tune_arguments_name_the_value() {
    let cases: &[(&[&str], &str)] = &[
        (&["--strategy", "annealing"], "annealing"),
        (&["--shard", "3/3"], "not below"),
        (&["--settings", "radious"], "radious"),
        (&["--method", "b", "--settings", "depth_bias"], "depth_bias"),
        (&["--hv-reference", "x"], "RATIO,FLIP"),
        (&["--timeout", "0"], "--timeout 0"),
        (&["--time-budget", "nan"], "--time-budget NaN"),
    ];
    for (args, needle) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        let o = run(sweep(d, &d.join("c.jsonl"), args));
        let err = String::from_utf8_lossy(&o.get_output().stderr);
        // 2 = bad input; 3 = no adapter (the space is checked against the device's limits).
        assert!(
            matches!(o.get_output().status.code(), Some(2) | Some(3)),
            "{args:?}: {err}"
        );
        if o.get_output().status.code() == Some(2) {
            assert!(err.contains(needle), "{args:?}: {err}");
        }
    }
}

#[test]
fn an_external_manifest_is_measured_at_its_defaults_first_and_its_settings_are_searched() {
    if !has_adapter() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let gtao = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/external/gtao/gtao.toml"
    );
    let json_path = d.join("t.json");
    // A surrogate with two measurements over many candidates: the external's defaults are
    // measured anyway, as `none` is.
    let mut c = sweep(
        d,
        &d.join("cache.jsonl"),
        &[
            "--method",
            "none,c",
            "--strategy",
            "surrogate",
            "--budget",
            "2",
            "--external",
            gtao,
            "--external-settings",
            "slices",
            "--levels",
            "2",
        ],
    );
    c.arg("--json").arg(&json_path);
    ok(c);
    let r = json(&json_path);
    let results = r["results"].as_array().unwrap();
    let gtao_rows: Vec<&Value> = results
        .iter()
        .filter(|e| e["variant"] == "external:gtao")
        .collect();
    assert!(
        gtao_rows
            .iter()
            .any(|e| e["settings"].as_object().is_some_and(|s| s.is_empty())
                && e["final_flip"].as_f64().is_some_and(f64::is_finite)),
        "GTAO at its defaults is scored: {results:?}"
    );
    // The space holds its presets and the slices grid: an unknown name is refused.
    let mut c = ssdo();
    c.args(["tune", "--method", "none", "--external", gtao])
        .args(["--external-settings", "slicez"]);
    run(c).code(2).stderr(contains(
        "--external-settings slicez: no --external manifest declares it",
    ));
}
