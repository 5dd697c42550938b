//! `ssdo plan` and `ssdo bench --plan auto` end to end: the documented JSON fields, the rules
//! that fire on the floating scene, and the planned variant judged beside the full one.

use predicates::prelude::*;
use predicates::str::contains;

mod common;
use common::{has_adapter, ssdo};

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn plan_json_has_the_variant_the_skips_and_the_features() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    let picture = dir.path().join("plan.png");
    let o = ssdo()
        .args([
            "plan",
            "--scene",
            "floating",
            "--size",
            "160x90",
            "--json",
            path.to_str().unwrap(),
            "--picture",
            picture.to_str().unwrap(),
        ])
        .assert()
        .success();
    assert!(std::fs::metadata(&picture).is_ok_and(|m| m.len() > 1000));
    let stdout = String::from_utf8_lossy(&o.get_output().stdout);
    assert!(stdout.contains("sky_tiles"), "{stdout}");
    let v = json(&path);
    // The first planned method is B: a white sun; its four horizons keep the colour tables
    // for this grey albedo (the bounce takes the blockers' own direct colour).
    let variant = v["variant"].as_str().unwrap();
    assert!(
        variant.starts_with("ssdo-b-")
            && variant.contains("-white")
            && variant.contains("-horizons")
            && !variant.contains("-nocolor"),
        "{variant}"
    );
    let rules: Vec<&str> = v["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            assert!(!s["reason"].as_str().unwrap().is_empty());
            s["rule"].as_str().unwrap()
        })
        .collect();
    for r in ["sky_tiles", "white_light"] {
        assert!(rules.contains(&r), "{rules:?}");
    }
    assert!(!rules.contains(&"weak_indirect"), "{rules:?}");
    let f = &v["features"];
    let sky = f["sky_share"].as_f64().unwrap();
    assert!((0.6..0.9).contains(&sky), "{f}");
    assert_eq!(f["light_white"], true);
    assert_eq!(f["sky_uniform"], true);
    assert!(f["depth_steps"].as_f64().unwrap() >= 0.0);
    assert!(f["geometry_region"]["x1"].as_u64().unwrap() <= 160);
    // C is planned too.
    let methods = v["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 2);
    assert!(
        methods[1]["variant"]
            .as_str()
            .unwrap()
            .starts_with("ssdo-c-")
    );
    // The exact target keeps the approximate skips out.
    ssdo()
        .args([
            "plan",
            "--scene",
            "floating",
            "--size",
            "160x90",
            "--plan-quality",
            "exact",
            "--json",
            path.to_str().unwrap(),
        ])
        .assert()
        .success();
    let v = json(&path);
    let rules: Vec<String> = v["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["rule"].as_str().unwrap().to_string())
        .collect();
    assert!(
        !rules
            .iter()
            .any(|r| r == "weak_indirect" || r == "few_discontinuities")
    );
}

#[test]
fn plan_refuses_methods_it_has_no_rule_for_and_a_bad_quality() {
    ssdo()
        .args(["plan", "--method", "a"])
        .assert()
        .code(2)
        .stderr(contains("SSDO-B and SSDO-C"));
    ssdo()
        .args(["plan", "--plan-quality", "fast"])
        .assert()
        .code(2)
        .stderr(contains("exact or balanced"));
    ssdo()
        .args(["bench", "--plan", "sometimes"])
        .assert()
        .code(2)
        .stderr(contains("panicked").not());
}

#[test]
fn bench_plan_auto_judges_planned_beside_full_against_the_truth() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.json");
    ssdo()
        .args([
            "bench",
            "--plan",
            "auto",
            "--scene",
            "floating",
            "--view",
            "main",
            "--size",
            "96x54",
            "--repeats",
            "2",
            "--warmup",
            "1",
            "--samples",
            "32",
            "--out",
            dir.path().to_str().unwrap(),
            "--json",
            path.to_str().unwrap(),
        ])
        .assert()
        .success();
    let v = json(&path);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_ne!(r["full"], r["planned"], "{r}");
        // sky_tiles and white_light at least (B's horizons keep their colour tables and
        // layers; C drops its colour blur too).
        assert!(r["rules"].as_array().unwrap().len() >= 2, "{r}");
        let (ff, fp) = (
            r["full_flip"].as_f64().unwrap(),
            r["planned_flip"].as_f64().unwrap(),
        );
        assert!(ff > 0.0 && fp > 0.0, "{r}");
        assert!(fp <= ff * 1.02, "{r}");
        assert!(r["planned_ms"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(v["all_within_tolerance"], true);
}
