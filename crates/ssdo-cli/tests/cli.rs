//! The `ssdo` binary on bad input: a clear message and exit code, never a panic.

use std::process::{Command, Output};

fn ssdo(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ssdo"));
    c.args(args).env("XDG_RUNTIME_DIR", std::env::temp_dir());
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("ssdo runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn no_panic(o: &Output) {
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
}

fn has_adapter() -> bool {
    let ok = ssdo(&["adapters"], &[]).status.success();
    if !ok && std::env::var_os("SSDO_REQUIRE_ADAPTER").is_some() {
        panic!("SSDO_REQUIRE_ADAPTER is set but `ssdo adapters` found none");
    }
    ok
}

#[test]
fn tile_not_a_power_of_two_is_refused_with_the_limit() {
    let o = ssdo(
        &[
            "sat",
            "--variant",
            "sat-t1000-e2-serial-nopad-x1-f32off-colserial-buf",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("tile = 1000") && stderr(&o).contains("power of two"),
        "{}",
        stderr(&o)
    );
    no_panic(&o);
}

#[test]
fn unknown_variant_name_says_the_accepted_form() {
    let o = ssdo(&["sat", "--variant", "sat-fast"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("expected sat-t<TILE>"),
        "{}",
        stderr(&o)
    );
    no_panic(&o);
}

#[test]
fn zero_size_is_a_usage_error() {
    let o = ssdo(&["sat", "--size", "0x100"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("at least 1"), "{}", stderr(&o));
}

#[test]
fn no_adapter_at_all_says_how_to_get_one() {
    let o = ssdo(
        &["sat"],
        &[
            ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
            ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
        ],
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("mesa-vulkan-drivers"), "{}", stderr(&o));
    no_panic(&o);
}

#[test]
fn unknown_adapter_and_oversized_image_name_the_limit() {
    if !has_adapter() {
        return;
    }
    let o = ssdo(&["sat", "--adapter", "no-such-gpu"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("available:"), "{}", stderr(&o));
    let o = ssdo(&["sat", "--size", "100000x4"], &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("max_texture_dimension_2d"),
        "{}",
        stderr(&o)
    );
    let o = ssdo(
        &[
            "sat",
            "--variant",
            "sat-t8192-e2-blelloch-nopad-x1-f32-coltree-buf",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invocations per workgroup"),
        "{}",
        stderr(&o)
    );
    no_panic(&o);
}

#[test]
fn sat_json_has_the_documented_fields() {
    if !has_adapter() {
        return;
    }
    let o = ssdo(
        &["sat", "--size", "200x50", "--repeats", "2", "--json"],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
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
    let dir = std::env::temp_dir().join(format!("ssdo-stress-{}", std::process::id()));
    let (json, svg) = (dir.join("stress.json"), dir.join("stress.svg"));
    let o = ssdo(
        &[
            "stress",
            "--quick",
            "--json",
            json.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    no_panic(&o);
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
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn stress_refuses_a_size_above_the_device_and_an_unknown_input() {
    if !has_adapter() {
        return;
    }
    let o = ssdo(&["stress", "--max-size", "999999", "--no-methods"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("max_texture_dimension_2d"),
        "{}",
        stderr(&o)
    );
    let o = ssdo(&["stress", "--quick", "--only", "nothing-like-this"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("depth-ndc"), "{}", stderr(&o));
    no_panic(&o);
}

#[test]
fn variants_json_counts_modules_and_refuses_b_over_webgpu_storage_buffers() {
    let path = std::env::temp_dir().join(format!("ssdo-variants-{}.json", std::process::id()));
    let o = ssdo(
        &[
            "variants",
            "--limits",
            "webgpu",
            "--json",
            path.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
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
    let _ = std::fs::remove_file(&path);
}
