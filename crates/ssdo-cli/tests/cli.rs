//! The `ssdo` binary on bad input: a clear message and exit code, never a panic.

use predicates::prelude::*;
use predicates::str::contains;

mod common;
use common::{has_adapter, ssdo};

/// Stderr without a panic.
fn no_panic() -> impl Predicate<str> {
    contains("panicked").not()
}

#[test]
fn tile_not_a_power_of_two_is_refused_with_the_limit() {
    ssdo()
        .args([
            "sat",
            "--variant",
            "sat-t1000-e2-serial-nopad-x1-f32off-colserial-buf",
        ])
        .assert()
        .code(2)
        .stderr(
            contains("tile = 1000")
                .and(contains("power of two"))
                .and(no_panic()),
        );
}

#[test]
fn unknown_variant_name_says_the_accepted_form() {
    ssdo()
        .args(["sat", "--variant", "sat-fast"])
        .assert()
        .code(2)
        .stderr(contains("expected sat-t<TILE>").and(no_panic()));
}

#[test]
fn zero_size_is_a_usage_error() {
    ssdo()
        .args(["sat", "--size", "0x100"])
        .assert()
        .code(2)
        .stderr(contains("at least 1"));
}

#[test]
fn no_adapter_at_all_says_how_to_get_one() {
    ssdo()
        .arg("sat")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .assert()
        .code(3)
        .stderr(contains("mesa-vulkan-drivers").and(no_panic()));
}

#[test]
fn unknown_adapter_and_oversized_image_name_the_limit() {
    if !has_adapter() {
        return;
    }
    ssdo()
        .args(["sat", "--adapter", "no-such-gpu"])
        .assert()
        .code(2)
        .stderr(contains("available:"));
    ssdo()
        .args(["sat", "--size", "100000x4"])
        .assert()
        .code(2)
        .stderr(contains("max_texture_dimension_2d"));
    ssdo()
        .args([
            "sat",
            "--variant",
            "sat-t8192-e2-blelloch-nopad-x1-f32-coltree-buf",
        ])
        .assert()
        .code(2)
        .stderr(contains("invocations per workgroup").and(no_panic()));
}

#[test]
fn sat_json_has_the_documented_fields() {
    if !has_adapter() {
        return;
    }
    let o = ssdo()
        .args(["sat", "--size", "200x50", "--repeats", "2", "--json"])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&o.get_output().stdout);
    for key in [
        "gpu_ms_median",
        "copy_ms_median",
        "max_abs_error",
        "rms_error",
        "max_error_over_tolerance",
        "adapter",
    ] {
        assert!(
            text.contains(&format!("\"{key}\"")),
            "missing {key} in {text}"
        );
    }
    assert!(text.contains("\"within_tolerance\": true"), "{text}");
}

#[test]
fn stress_quick_maps_every_mode_and_finds_no_non_finite_output() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (json, svg) = (
        dir.path().join("stress.json"),
        dir.path().join("stress.svg"),
    );
    ssdo()
        .args(["stress", "--quick", "--json"])
        .arg(&json)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success()
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let resolutions = v["resolutions"].as_array().unwrap();
    assert!(resolutions.len() >= 3);
    for mode in ["f32", "f32off", "u32fix"] {
        let m = &v["modes"][mode];
        assert!(m.get("first_failing_resolution").is_some(), "{mode}: {m}");
        let errors = m["max_abs_error"].as_object().unwrap();
        assert_eq!(errors.len(), resolutions.len(), "{mode}");
        assert!(
            errors
                .values()
                .all(|e| e.as_f64().is_some_and(f64::is_finite))
        );
    }
    // The fixed-point mode never fails on depth and sums exactly; plain f32 fails somewhere
    // in the quick grid already (its NDC-depth sums lose the low bits by 128x128).
    assert!(v["modes"]["u32fix"]["first_failing_resolution"].is_null());
    assert_eq!(v["modes"]["u32fix"]["exact_box_sums"], true);
    assert!(v["modes"]["f32"]["first_failing_resolution"].is_string());
    assert_eq!(v["non_finite_outputs"], 0);
    let methods = v["methods"].as_array().unwrap();
    assert!(methods.iter().any(|m| m["input"] == "hostile"));
    assert!(
        methods.iter().all(|m| m["within_tolerance"] == true),
        "{methods:?}"
    );
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(
        plot.starts_with("<svg") && plot.contains("u32fix"),
        "{plot:.200}"
    );
}

#[test]
fn stress_refuses_a_size_above_the_device_and_an_unknown_input() {
    if !has_adapter() {
        return;
    }
    ssdo()
        .args(["stress", "--max-size", "999999", "--no-methods"])
        .assert()
        .code(2)
        .stderr(contains("max_texture_dimension_2d"));
    ssdo()
        .args(["stress", "--quick", "--only", "nothing-like-this"])
        .assert()
        .code(2)
        .stderr(contains("depth-ndc").and(no_panic()));
}

#[test]
fn variants_json_counts_modules_and_refuses_b_over_webgpu_storage_buffers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("variants.json");
    ssdo()
        .args(["variants", "--limits", "webgpu", "--json"])
        .arg(&path)
        .assert()
        .success();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let variants = v["variants"].as_u64().unwrap();
    let distinct = v["distinct_modules"].as_u64().unwrap();
    assert!(variants > 5000 && distinct > 0 && distinct < v["modules"].as_u64().unwrap());
    // Every name generates a set of modules no other name does.
    assert_eq!(v["distinct_module_sets"].as_u64(), Some(variants));
    for preset in ["webgpu", "lavapipe", "desktop"] {
        assert!(
            v["fit"][preset]
                .as_u64()
                .is_some_and(|n| n > 0 && n <= variants)
        );
    }
    let refused = v["refused"].as_array().unwrap();
    let b8: Vec<&serde_json::Value> = refused
        .iter()
        .filter(|r| r[0].as_str().unwrap().starts_with("ssdo-b-l8-"))
        .collect();
    assert!(!b8.is_empty());
    for r in b8 {
        let why = r[1].as_str().unwrap();
        assert!(
            why.contains("max_storage_buffers_per_shader_stage") || why.contains("invocations"),
            "{why}"
        );
    }
}

/// The example external shader, by absolute path.
const PLAIN_AO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/external/plain-ao.wgsl"
);

#[test]
fn bench_times_an_external_shader_beside_the_methods() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    ssdo()
        .args([
            "bench",
            "--external",
            PLAIN_AO,
            "--size",
            "96x64",
            "--warmup",
            "1",
            "--repeats",
            "3",
            "--json",
        ])
        .arg(&json)
        .assert()
        .success()
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = v["methods"].as_array().unwrap();
    let ext: Vec<&serde_json::Value> = rows.iter().filter(|r| r["method"] == "external").collect();
    assert_eq!(ext.len(), 1, "{rows:?}");
    let e = ext[0];
    assert_eq!(e["variant"], "external:plain-ao");
    assert_eq!(e["dispatches"], 1);
    assert_eq!(e["runs"], 3);
    assert!(e["gpu_ms_median"].as_f64().is_some_and(|t| t > 0.0), "{e}");
    assert_eq!(e["passes"][0]["name"], "external");
    // No f64 reference: no error, no tolerance; timed against A in the same runs.
    assert!(
        e["error"].is_null() && e["within_tolerance"].is_null(),
        "{e}"
    );
    assert!(e["ratio_to_a"].as_f64().is_some_and(|r| r > 0.0), "{e}");
    assert!(
        e["external"]["code_hash"]
            .as_str()
            .is_some_and(|h| h.len() == 16)
    );
    // The methods are all still there, with their references.
    for m in ["none", "SSDO-A", "SSDO-B", "SSDO-C"] {
        assert!(rows.iter().any(|r| r["method"] == m), "{m} missing");
    }
}

#[test]
fn bench_quality_runs_each_methods_presets_beside_the_yardstick_and_names_them() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    ssdo()
        .args([
            "bench",
            "--method",
            "b,c",
            "--quality",
            "low,medium,high",
            "--size",
            "64x36",
            "--warmup",
            "0",
            "--repeats",
            "2",
            "--no-error",
            "--json",
        ])
        .arg(&json)
        .assert()
        .success()
        // A class a method has no preset of says so instead of running a dominated point.
        .stderr(contains("SSDO-B has no medium preset").and(contains("SSDO-C has no high preset")))
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["yardstick"], ssdo_core::YARDSTICK);
    let rows = v["methods"].as_array().unwrap();
    let yard: Vec<_> = rows.iter().filter(|r| r["yardstick"] == true).collect();
    assert_eq!(yard.len(), 1, "{rows:?}");
    assert_eq!(yard[0]["variant"], ssdo_core::YARDSTICK);
    assert!((yard[0]["ratio_to_a_paired"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    let kind = ssdo_core::DeviceKind::Cpu;
    for (m, method, q) in [
        ("SSDO-B", ssdo_core::Method::B, ssdo_core::Quality::Low),
        ("SSDO-C", ssdo_core::Method::C, ssdo_core::Quality::Low),
        ("SSDO-C", ssdo_core::Method::C, ssdo_core::Quality::Medium),
    ] {
        let row = rows
            .iter()
            .find(|r| r["method"] == m && r["quality"] == q.token())
            .unwrap_or_else(|| panic!("no {m} {q} row in {rows:?}"));
        let gpu = ssdo_core::preset(method, q, ssdo_core::DeviceKind::Gpu).unwrap();
        let cpu = ssdo_core::preset(method, q, kind).unwrap();
        let v = row["variant"].as_str().unwrap();
        assert!(v == cpu.variant.name() || v == gpu.variant.name(), "{row}");
        assert!(
            row["ratio_to_a_paired"].as_f64().is_some_and(|r| r > 0.0),
            "{row}"
        );
    }
    assert!(!rows.iter().any(|r| r["quality"] == "high"), "{rows:?}");
    assert!(
        !rows
            .iter()
            .any(|r| r["method"] == "SSDO-B" && r["quality"] == "medium"),
        "{rows:?}"
    );
    // A bad word is exit 2 naming it and the valid ones.
    ssdo()
        .args(["bench", "--quality", "fast"])
        .assert()
        .code(2)
        .stderr(contains("fast").and(contains("low, medium, high, ultra")))
        .stderr(no_panic());
}

#[test]
fn compare_rows_carry_their_preset_class() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("compare.json");
    ssdo()
        .args([
            "compare",
            "--method",
            "a",
            "--quality",
            "medium,high,ultra",
            "--size",
            "64x36",
            "--out",
        ])
        .arg(dir.path())
        .arg("--json")
        .arg(&json)
        .assert()
        .success()
        .stderr(no_panic().and(contains("SSDO-A has no medium preset")));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = v["methods"].as_array().unwrap();
    let q: Vec<&str> = rows.iter().filter_map(|r| r["quality"].as_str()).collect();
    assert_eq!(q, ["high", "ultra"], "{rows:?}");
    assert!(
        rows.iter()
            .any(|r| r["method"] == "none" && r["quality"].is_null())
    );
}

#[test]
fn compare_judges_an_external_shader_against_the_truth() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("compare.json");
    ssdo()
        .args([
            "compare",
            "--method",
            "none",
            "--external",
            PLAIN_AO,
            "--size",
            "64x36",
            "--out",
        ])
        .arg(dir.path())
        .arg("--json")
        .arg(&json)
        .assert()
        .success()
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = v["methods"].as_array().unwrap();
    let row = |m: &str| {
        rows.iter()
            .find(|r| r["method"] == m)
            .unwrap_or_else(|| panic!("no {m} row in {rows:?}"))
    };
    let (none, ext) = (row("none"), row("external"));
    assert_eq!(ext["variant"], "external:plain-ao");
    let flip = |r: &serde_json::Value| r["final_flip"].as_f64().unwrap();
    // The plain AO darkens creases and brings the occluders' colour back: on the default
    // scene its final colour is closer to the truth than no AO at all (FLIP 0.053 against
    // none's 0.068 on llvmpipe at this size), and its visibility is too.
    assert!(flip(ext).is_finite() && flip(ext) > 0.0, "{ext}");
    assert!(flip(ext) < flip(none), "external {ext}\nnone {none}");
    assert!(
        ext["visibility_rms_ratio_to_none"]
            .as_f64()
            .is_some_and(|r| r < 1.0),
        "{ext}"
    );
    assert!(dir.path().join("cornell").join("truth-sheet.png").is_file());
}

#[test]
fn a_bad_external_shader_is_exit_code_2_naming_the_file() {
    // Checked before any adapter is opened, so this holds without a GPU too.
    ssdo()
        .args(["bench", "--external", "no/such/shader.wgsl"])
        .assert()
        .code(2)
        .stderr(contains("no/such/shader.wgsl").and(no_panic()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-albedo.wgsl");
    let text = std::fs::read_to_string(PLAIN_AO)
        .unwrap()
        .replace("@group(0) @binding(3)", "@group(0) @binding(7)");
    std::fs::write(&path, text).unwrap();
    ssdo()
        .args(["compare", "--external"])
        .arg(&path)
        .assert()
        .code(2)
        .stderr(
            contains(path.to_str().unwrap())
                .and(contains("@group(0) @binding(7)"))
                .and(no_panic()),
        );
}

/// The GTAO example's folder, by absolute path.
const GTAO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/external/gtao");

/// A copy of the GTAO example in a fresh folder, with `edit` applied to the file `name`.
fn gtao_copy(name: &str, edit: impl Fn(String) -> String) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for f in [
        "gtao.toml",
        "common.wgsl",
        "prefilter.wgsl",
        "main.wgsl",
        "denoise.wgsl",
    ] {
        let text = std::fs::read_to_string(format!("{GTAO}/{f}")).unwrap();
        let text = if f == name { edit(text) } else { text };
        std::fs::write(dir.path().join(f), text).unwrap();
    }
    dir
}

/// A manifest file, how to break it, and what the error must name.
type ManifestCase = (&'static str, fn(String) -> String, &'static [&'static str]);

#[test]
fn a_bad_manifest_is_exit_code_2_naming_the_file_the_key_and_the_fault() {
    // Each is refused before any adapter is opened, so this holds without a GPU too.
    let cases: [ManifestCase; 5] = [
        (
            "gtao.toml",
            |t| t.replace("file = \"denoise.wgsl\"", "file = \"denoiser.wgsl\""),
            &["pass `denoise`", "denoiser.wgsl", "cannot read"],
        ),
        (
            "gtao.toml",
            |t| t.replace("format = \"rgba8unorm\"", "format = \"r16snorm\""),
            &["[targets] edges", "format `r16snorm` is not one of"],
        ),
        (
            // The denoiser uses `edges`, which its pass no longer reads.
            "gtao.toml",
            |t| t.replace("reads = [\"ao\", \"edges\",", "reads = [\"ao\","),
            &[
                "pass `denoise`",
                "`edges`, a binding the manifest does not declare for this pass",
                "reads",
            ],
        ),
        (
            "main.wgsl",
            |t| t + "\n@group(0) @binding(20) var extra: texture_2d<f32>;\n",
            &[
                "pass `main`",
                "`var extra: texture_2d<f32>` at @group(0) @binding(20) is not declared by the manifest",
            ],
        ),
        (
            "gtao.toml",
            |t| t.replace("ultra = { slices = 9,", "ultra = { slices = 12,"),
            &[
                "[presets] ultra",
                "`slices` = 12 is outside its range [1, 9]",
            ],
        ),
    ];
    for (file, edit, says) in cases {
        let dir = gtao_copy(file, edit);
        let manifest = dir.path().join("gtao.toml");
        let mut expect = contains(manifest.to_str().unwrap()).and(no_panic()).boxed();
        for s in says {
            expect = expect.and(contains(*s)).boxed();
        }
        ssdo()
            .args(["compare", "--method", "none", "--external"])
            .arg(&manifest)
            .assert()
            .code(2)
            .stderr(expect);
    }
    // A setting outside its range from a settings file, and a key nobody declares.
    let dir = tempfile::tempdir().unwrap();
    for (text, says) in [
        (
            "[external]\nslices = 12\n",
            "`slices` = 12 is outside its range [1, 9]",
        ),
        (
            "[external]\nslicez = 3\n",
            "`slicez` is neither a setting of the methods",
        ),
    ] {
        let settings = dir.path().join("s.toml");
        std::fs::write(&settings, text).unwrap();
        ssdo()
            .args(["bench", "--method", "none", "--external"])
            .arg(format!("{GTAO}/gtao.toml"))
            .arg("--settings")
            .arg(&settings)
            .assert()
            .code(2)
            .stderr(contains(says).and(no_panic()));
    }
}

#[test]
fn compare_runs_gtaos_passes_at_its_presets_and_bench_takes_its_settings() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("compare.json");
    ssdo()
        .args(["compare", "--method", "none", "--quality", "low,high"])
        .arg("--external")
        .arg(format!("{GTAO}/gtao.toml"))
        .args(["--size", "64x36", "--out"])
        .arg(dir.path())
        .arg("--json")
        .arg(&json)
        .assert()
        .success()
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = v["methods"].as_array().unwrap();
    let ext: Vec<_> = rows.iter().filter(|r| r["method"] == "external").collect();
    let names: Vec<_> = ext.iter().map(|r| r["variant"].as_str().unwrap()).collect();
    assert_eq!(names, ["external:gtao-low", "external:gtao-high"]);
    assert_eq!(ext[0]["quality"], "low");
    for r in &ext {
        assert!(r["final_flip"].as_f64().is_some_and(|f| f > 0.0), "{r}");
    }
    // At this size one slice is mostly noise, three slices of three steps are not: High's
    // visibility is closer to the truth than none's and than Low's.
    let vis = |r: &serde_json::Value| r["visibility_rms_ratio_to_none"].as_f64().unwrap();
    assert!(vis(ext[1]) < 1.0, "{}", ext[1]);
    assert!(vis(ext[1]) < vis(ext[0]), "high {} low {}", ext[1], ext[0]);
    // `[external] slices = 9` reaches the manifest's uniform block and the bench's JSON.
    let settings = dir.path().join("s.toml");
    std::fs::write(&settings, "[external]\nslices = 9\n").unwrap();
    let bench = dir.path().join("bench.json");
    ssdo()
        .args(["bench", "--method", "none", "--no-error", "--size", "64x36"])
        .args(["--warmup", "1", "--repeats", "3", "--external"])
        .arg(format!("{GTAO}/gtao.toml"))
        .arg("--settings")
        .arg(&settings)
        .arg("--json")
        .arg(&bench)
        .assert()
        .success()
        .stderr(no_panic());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&bench).unwrap()).unwrap();
    let row = v["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == "external")
        .expect("an external row")
        .clone();
    assert_eq!(row["external"]["settings"]["slices"], 9.0);
    let passes: Vec<_> = row["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(passes, ["prefilter", "main", "denoise"]);
}
