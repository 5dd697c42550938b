//! `ssdo render`, `ssdo bench` and `ssdo compare` end to end: pictures written, bad scenes
//! and methods refused with the valid choices, mesh errors with file and line, JSON reports.

use std::path::PathBuf;
use std::process::{Command, Output};

fn ssdo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ssdo"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("ssdo runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let d = std::env::temp_dir().join(format!("ssdo-cli-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn has_adapter() -> bool {
    let ok = ssdo(&["adapters"]).status.success();
    if !ok && std::env::var_os("SSDO_REQUIRE_ADAPTER").is_some() {
        panic!("SSDO_REQUIRE_ADAPTER is set but `ssdo adapters` found none");
    }
    ok
}

#[test]
fn unknown_scene_lists_the_builtin_scenes() {
    let o = ssdo(&["render", "--scene", "kitchen"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("kitchen") && e.contains("cornell, contact, colonnade"),
        "{e}"
    );
}

#[test]
fn unknown_method_lists_the_valid_methods() {
    let o = ssdo(&["render", "--method", "a,d"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("valid methods: none, a, b, c"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn truncated_mesh_names_the_file_and_line_and_missing_files_the_path() {
    let dir = temp("obj");
    let path = dir.join("broken.obj");
    std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").unwrap();
    let o = ssdo(&["render", "--scene", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("broken.obj:4"), "{}", stderr(&o));
    let missing = dir.join("missing.obj");
    let o = ssdo(&["render", "--scene", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing.obj"), "{}", stderr(&o));
}

#[test]
fn render_writes_every_picture_and_counts_degenerate_triangles() {
    if !has_adapter() {
        return;
    }
    let dir = temp("render");
    let obj = dir.join("tent.obj");
    // Two real triangles and one degenerate (repeated vertex).
    std::fs::write(
        &obj,
        "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1 0\nf 1 2 5\nf 2 3 5\nf 3 3 4\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = ssdo(&[
        "render",
        "--scene",
        obj.to_str().unwrap(),
        "--size",
        "64x40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 degenerate triangles skipped"),
        "{}",
        stderr(&o)
    );
    for m in ["none", "a", "b", "c"] {
        for k in ["final", "visibility", "indirect"] {
            let p = out.join("tent").join(format!("{m}-{k}.png"));
            assert!(p.is_file(), "{} missing", p.display());
        }
    }
    let sheet = std::fs::read(out.join("tent").join("contact-sheet.png")).unwrap();
    assert_eq!(&sheet[1..4], b"PNG");
}

/// The `methods` of a successful run's JSON report, checked to be none, A, B and C in order.
fn every_method(o: &Output, json: &std::path::Path, what: &str) -> Vec<serde_json::Value> {
    assert!(o.status.success(), "{what}: {}", stderr(o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let methods = v["methods"].as_array().unwrap().clone();
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["none", "SSDO-A", "SSDO-B", "SSDO-C"], "{what}");
    methods
}

#[test]
fn bench_json_has_every_method_with_time_dispatches_and_error() {
    if !has_adapter() {
        return;
    }
    let dir = temp("bench");
    let json = dir.join("bench.json");
    let o = ssdo(&[
        "bench",
        "--size",
        "96x64",
        "--warmup",
        "0",
        "--repeats",
        "2",
        "--json",
        json.to_str().unwrap(),
    ]);
    let methods = every_method(&o, &json, "bench");
    for m in &methods[1..] {
        assert!(m["gpu_ms_median"].as_f64().unwrap() > 0.0, "{m}");
        assert!(m["dispatches"].as_u64().unwrap() >= 1, "{m}");
        let e = &m["error"];
        assert_eq!(e["non_finite"].as_u64(), Some(0), "{m}");
        assert!(e["rms"].as_f64().unwrap() < 1e-2, "{m}");
    }
    // Run-by-run ratios: A against itself is exactly 1 in every run; the others are positive.
    assert_eq!(methods[1]["ratio_to_a_paired"].as_f64(), Some(1.0));
    for m in &methods[2..] {
        assert!(m["ratio_to_a_paired"].as_f64().unwrap() > 0.0, "{m}");
    }
    let b = &methods[2];
    assert_eq!(b["dispatches"].as_u64(), Some(12));
    assert!((b["paper_ratio_to_a"].as_f64().unwrap() - 2.648).abs() < 0.01);
}

#[test]
fn compare_against_the_ray_tracer_on_every_builtin_scene() {
    if !has_adapter() {
        return;
    }
    let dir = temp("compare");
    for scene in ["cornell", "contact", "colonnade"] {
        let json = dir.join(format!("{scene}.json"));
        let o = ssdo(&[
            "compare",
            "--scene",
            scene,
            "--size",
            "96x64",
            "--samples",
            "64",
            "--out",
            dir.to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ]);
        let methods = every_method(&o, &json, scene);
        for m in &methods {
            assert!(m["pixels"].as_u64().unwrap() > 1000, "{scene}: {m}");
            assert!(m["visibility_rms"].as_f64().unwrap().is_finite(), "{m}");
            assert!(m["indirect_rms"].as_f64().unwrap().is_finite(), "{m}");
        }
        // `none` never darkens, so it has no correlation; A samples the same hemisphere as
        // the ray tracer, so it must land its darkening where the truth's is (measured
        // 0.74-0.76 at this size) and beat `none`'s error.
        assert!(methods[0]["visibility_correlation"].is_null(), "{scene}");
        let (none, a) = (&methods[0], &methods[1]);
        assert!(
            a["visibility_correlation"].as_f64().unwrap() > 0.5,
            "{scene}: {a}"
        );
        assert!(
            a["visibility_rms"].as_f64().unwrap() < none["visibility_rms"].as_f64().unwrap(),
            "{scene}: {a} vs {none}"
        );
        let sheet = std::fs::read(dir.join(scene).join("truth-sheet.png")).unwrap();
        assert_eq!(&sheet[1..4], b"PNG");
    }
}

#[test]
fn compare_refuses_zero_samples() {
    let o = ssdo(&["compare", "--samples", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--samples 0"), "{}", stderr(&o));
}
