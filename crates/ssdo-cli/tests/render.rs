//! `ssdo render`, `ssdo bench` and `ssdo compare` end to end: pictures written, bad scenes
//! and methods refused with the valid choices, mesh errors with file and line, JSON reports.

use assert_cmd::assert::Assert;
use ssdo_core::Method;

mod common;
use common::{has_adapter, ssdo};

fn stderr(o: &Assert) -> String {
    String::from_utf8_lossy(&o.get_output().stderr).into_owned()
}

#[test]
fn unknown_scene_lists_the_builtin_scenes() {
    let o = ssdo().args(["render", "--scene", "kitchen"]).assert();
    let o = o.code(2);
    let e = stderr(&o);
    assert!(
        e.contains("kitchen") && e.contains("cornell, contact, colonnade"),
        "{e}"
    );
}

#[test]
fn unknown_method_lists_the_valid_methods() {
    let o = ssdo().args(["render", "--method", "a,d"]).assert();
    let o = o.code(2);
    assert!(
        stderr(&o).contains("valid methods: none, a, b, c"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn truncated_mesh_names_the_file_and_line_and_missing_files_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.obj");
    std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").unwrap();
    let o = ssdo()
        .args(["render", "--scene", path.to_str().unwrap()])
        .assert();
    let o = o.code(2);
    assert!(stderr(&o).contains("broken.obj:4"), "{}", stderr(&o));
    let missing = dir.path().join("missing.obj");
    let o = ssdo()
        .args(["render", "--scene", missing.to_str().unwrap()])
        .assert();
    let o = o.code(2);
    assert!(stderr(&o).contains("missing.obj"), "{}", stderr(&o));
}

#[test]
fn render_writes_every_picture_and_counts_degenerate_triangles() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("tent.obj");
    // Two real triangles and one degenerate (repeated vertex).
    std::fs::write(
        &obj,
        "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1 0\nf 1 2 5\nf 2 3 5\nf 3 3 4\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = ssdo()
        .args([
            "render",
            "--scene",
            obj.to_str().unwrap(),
            "--size",
            "64x40",
            "--out",
            out.to_str().unwrap(),
        ])
        .assert();
    let o = o.success();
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

/// The `methods` of a successful run's JSON report but the yardstick's row (`ssdo bench` times
/// it beside the defaults), checked to be none, A, B and C in order.
fn every_method(o: &Assert, json: &std::path::Path, what: &str) -> Vec<serde_json::Value> {
    assert!(o.get_output().status.success(), "{what}: {}", stderr(o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let methods: Vec<serde_json::Value> = v["methods"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["yardstick"] != true)
        .cloned()
        .collect();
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
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let o = ssdo()
        .args([
            "bench",
            "--size",
            "96x64",
            "--warmup",
            "0",
            "--repeats",
            "2",
            "--json",
            json.to_str().unwrap(),
        ])
        .assert();
    let methods = every_method(&o, &json, "bench");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let yardstick: Vec<&serde_json::Value> = report["methods"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["yardstick"] == true)
        .collect();
    assert_eq!(yardstick.len(), 1);
    assert_eq!(yardstick[0]["variant"], ssdo_core::YARDSTICK);
    // Each default is its method's Medium preset (or the nearest class it has), and says so.
    for (m, method) in methods[1..].iter().zip([Method::A, Method::B, Method::C]) {
        let q = ssdo_core::quality::default_quality(method).unwrap();
        assert_eq!(m["quality"], q.token(), "{m}");
    }
    for m in methods[1..].iter().chain(yardstick.iter().copied()) {
        assert!(m["gpu_ms_median"].as_f64().unwrap() > 0.0, "{m}");
        assert!(m["dispatches"].as_u64().unwrap() >= 1, "{m}");
        let e = &m["error"];
        assert_eq!(e["non_finite"].as_u64(), Some(0), "{m}");
        assert!(e["rms"].as_f64().unwrap() < 1e-2, "{m}");
        assert_eq!(m["within_tolerance"], true, "{m}");
    }
    // Run-by-run ratios: the yardstick against itself is exactly 1 in every run; the others
    // are positive.
    assert_eq!(yardstick[0]["ratio_to_a_paired"].as_f64(), Some(1.0));
    for m in &methods[1..] {
        assert!(m["ratio_to_a_paired"].as_f64().unwrap() > 0.0, "{m}");
    }
    let b = &methods[2];
    // Prepare, two per table, one split per level, shade: the default's dispatches.
    let ssdo_core::Variant::B(v) =
        ssdo_core::Variant::parse(b["variant"].as_str().unwrap()).unwrap()
    else {
        panic!("{b}")
    };
    assert_eq!(b["dispatches"].as_u64(), Some(v.dispatches() as u64));
    assert!(v.dispatches() >= 4, "{v}");
    assert!((b["paper_ratio_to_a"].as_f64().unwrap() - 2.648).abs() < 0.01);
}

#[test]
fn compare_against_the_ray_tracer_on_every_builtin_scene() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for scene in ["cornell", "contact", "colonnade"] {
        let json = dir.path().join(format!("{scene}.json"));
        let o = ssdo()
            .args([
                "compare",
                "--scene",
                scene,
                "--size",
                "96x64",
                "--samples",
                "64",
                "--noise",
                "1",
                "--out",
                dir.path().to_str().unwrap(),
                "--json",
                json.to_str().unwrap(),
            ])
            .assert();
        let methods = every_method(&o, &json, scene);
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(
            report["radius"].as_f64(),
            Some(0.6),
            "{scene}: the scene's own radius"
        );
        assert!(stderr(&o).contains("radius 0.6"), "{}", stderr(&o));
        for m in &methods {
            assert!(m["pixels"].as_u64().unwrap() > 1000, "{scene}: {m}");
            for k in [
                "visibility_rms",
                "indirect_rms",
                "final_rmse",
                "final_flip",
                "final_ssim",
                "visibility_bias",
                "final_flip_ratio_to_none",
                "visibility_rms_ratio_to_none",
            ] {
                assert!(m[k].as_f64().unwrap().is_finite(), "{scene}: {k} in {m}");
            }
            assert!(m["final_flip"].as_f64().unwrap() > 0.0, "{scene}: {m}");
            assert!(m["final_ssim"].as_f64().unwrap() <= 1.0, "{scene}: {m}");
        }
        // Every ratio of `none` is 1; `none`'s own final colour is not the truth's.
        assert_eq!(methods[0]["final_flip_ratio_to_none"].as_f64(), Some(1.0));
        assert_eq!(
            methods[0]["visibility_rms_ratio_to_none"].as_f64(),
            Some(1.0)
        );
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
        let sheet = std::fs::read(dir.path().join(scene).join("truth-sheet.png")).unwrap();
        assert_eq!(&sheet[1..4], b"PNG");
    }
}

#[test]
fn compare_takes_a_mesh_on_a_ground_plane_and_derives_its_radius() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("box.obj");
    // A unit cube in its own units, standing nowhere: --ground puts a floor under it.
    std::fs::write(
        &obj,
        "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nv 0 0 2\nv 2 0 2\nv 2 2 2\nv 0 2 2\n\
         f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    )
    .unwrap();
    let json = dir.path().join("box.json");
    let o = ssdo()
        .args([
            "compare",
            "--scene",
            obj.to_str().unwrap(),
            "--ground",
            "--size",
            "80x48",
            "--samples",
            "32",
            "--noise",
            "1",
            "--out",
            dir.path().to_str().unwrap(),
            "--json",
            json.to_str().unwrap(),
        ])
        .assert();
    let methods = every_method(&o, &json, "box on the ground");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // 0.05 of the cube's diagonal (2 sqrt 3), fixed before the ground was added.
    let r = report["radius"].as_f64().unwrap();
    assert!((r - 0.05 * 12f64.sqrt()).abs() < 1e-4, "radius {r}");
    assert!(stderr(&o).contains("radius 0.1732"), "{}", stderr(&o));
    // The ground makes a crease all round the cube: the truth has occlusion, so `none` errs.
    assert!(
        methods[0]["visibility_rms"].as_f64().unwrap() > 0.01,
        "{}",
        methods[0]
    );
}

/// `ssdo fit --method c` at 32x18 with a cheap truth and a one-round search of two steps,
/// seed 5, into `out`, with `extra` arguments.
fn tiny_fit_c(out: &std::path::Path, extra: &[&str]) {
    ssdo()
        .args([
            "fit",
            "--method",
            "c",
            "--size",
            "32x18",
            "--samples",
            "16",
            "--noise",
            "1",
        ])
        .args(["--rounds", "1", "--steps", "2", "--seed", "5", "--out"])
        .arg(out)
        .args(extra)
        .assert()
        .success();
}

#[test]
fn fit_is_reproducible_and_reads_only_training_scenes_while_searching() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &std::path::Path| {
        tiny_fit_c(
            out,
            &[
                "--scatter",
                "2",
                "--only",
                "occlusion_strength,normal_frame",
            ],
        );
        std::fs::read_to_string(out.join("fit-c.toml")).unwrap()
    };
    let (a, b) = (run(&dir.path().join("one")), run(&dir.path().join("two")));
    assert_eq!(a, b, "the same seed must write the same settings");
    assert!(
        a.contains("[c]") && a.contains("occlusion_strength = "),
        "{a}"
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("one").join("fit-c.json")).unwrap(),
    )
    .unwrap();
    let views = report["views"].as_array().unwrap();
    let train: Vec<&str> = views
        .iter()
        .filter(|v| v["split"] == "Train")
        .map(|v| v["scene"].as_str().unwrap())
        .collect();
    let held: Vec<&str> = views
        .iter()
        .filter(|v| v["split"] == "HeldOut")
        .map(|v| v["scene"].as_str().unwrap())
        .collect();
    assert!(!train.is_empty() && !held.is_empty());
    assert!(
        train.iter().all(|t| !held.contains(t)),
        "{train:?} vs {held:?}"
    );
    // The search's figure is the training views' mean, to the printed precision.
    let mean = views
        .iter()
        .filter(|v| v["split"] == "Train")
        .map(|v| v["after"]["flip"].as_f64().unwrap())
        .sum::<f64>()
        / train.len() as f64;
    let after = report["train_flip_after"].as_f64().unwrap();
    assert!((mean - after).abs() < 1e-9, "{mean} vs {after}");
    // The fitted file loads back as settings.
    ssdo()
        .args([
            "render",
            "--size",
            "32x18",
            "--method",
            "c",
            "--settings",
            dir.path().join("one").join("fit-c.toml").to_str().unwrap(),
            "--out",
            dir.path().join("render").to_str().unwrap(),
        ])
        .assert()
        .success();
    // A refinement from that file starts exactly where the first search ended; one from a
    // file that fixes a setting it does not search keeps that value, writes it and says
    // where it started.
    let refine = |from: &std::path::Path, out: &std::path::Path| {
        let from = from.to_str().unwrap();
        tiny_fit_c(
            out,
            &[
                "--scatter",
                "0",
                "--only",
                "occlusion_strength",
                "--from",
                from,
            ],
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("fit-c.json")).unwrap())
                .unwrap();
        let toml = std::fs::read_to_string(out.join("fit-c.toml")).unwrap();
        (json["train_flip_before"].as_f64().unwrap(), toml)
    };
    let (before, _) = refine(
        &dir.path().join("one").join("fit-c.toml"),
        &dir.path().join("r1"),
    );
    assert!((before - after).abs() < 1e-9, "{before} vs {after}");
    let start = dir.path().join("start.toml");
    std::fs::write(&start, "[c]\nnormal_frame = 0.5\n").unwrap();
    let (_, text) = refine(&start, &dir.path().join("r2"));
    assert!(
        text.contains("\nnormal_frame = 0.5\n") && text.contains("--from "),
        "{text}"
    );
}

#[test]
fn fit_objective_covers_every_size() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = ssdo()
        .args([
            "fit",
            "--method",
            "c",
            "--size",
            "32x18,48x27",
            "--samples",
            "16",
            "--noise",
            "1",
            "--rounds",
            "1",
            "--steps",
            "2",
            "--scatter",
            "0",
            "--only",
            "occlusion_strength",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .success();
    // Without a terminal the progress comes as a line per trial.
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("trial 1/~3: best train FLIP "), "{err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("fit-c.json")).unwrap())
            .unwrap();
    assert_eq!(report["sizes"], serde_json::json!([[32, 18], [48, 27]]));
    let train: Vec<&serde_json::Value> = report["views"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|v| v["split"] == "Train")
        .collect();
    // Every training view at both sizes, and the objective is the mean over all of them.
    let at = |w: u64| train.iter().filter(|v| v["width"] == w).count();
    assert!(at(32) > 0 && at(32) == at(48) && at(32) * 2 == train.len());
    let mean = train
        .iter()
        .map(|v| v["after"]["flip"].as_f64().unwrap())
        .sum::<f64>()
        / train.len() as f64;
    let after = report["train_flip_after"].as_f64().unwrap();
    assert!((mean - after).abs() < 1e-9, "{mean} vs {after}");
    let toml = std::fs::read_to_string(dir.path().join("fit-c.toml")).unwrap();
    assert!(toml.contains(" at 32x18,48x27 on "), "{toml}");
    // A fitted value at its range's end is named in the JSON and the report, and only then
    // (two steps over a window from the start: either end of the window may win).
    let ends = report["at_range_ends"].as_array().unwrap();
    let md = std::fs::read_to_string(dir.path().join("fit-c.md")).unwrap();
    assert_eq!(ends.len(), md.matches("is at its range's").count(), "{md}");
    for e in ends {
        assert_eq!(e[0], "occlusion_strength", "{e}");
        assert_eq!(e[1], report["fitted"]["occlusion_strength"], "{e}");
    }
}

#[test]
fn fit_refuses_a_start_that_names_the_radius() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("radius.toml");
    std::fs::write(&bad, "radius = 2\n[c]\nocclusion_strength = 1\n").unwrap();
    let o = ssdo()
        .args(["fit", "--method", "c", "--from", bad.to_str().unwrap()])
        .assert()
        .code(2);
    assert!(stderr(&o).contains("names `radius`"), "{}", stderr(&o));
}

#[test]
fn settings_files_name_bad_keys_and_values() {
    let dir = tempfile::tempdir().unwrap();
    for (text, needle) in [
        ("[c]\nradious = 1\n", "radious"),
        ("occlusion_strength = \"high\"\n", "must be a number"),
        ("radius = -1\n", "radius = -1"),
    ] {
        let path = dir.path().join("s.toml");
        std::fs::write(&path, text).unwrap();
        let o = ssdo()
            .args(["render", "--settings", path.to_str().unwrap()])
            .assert();
        let o = o.append_context("settings file", text).code(2);
        assert!(stderr(&o).contains(needle), "{text}: {}", stderr(&o));
    }
}

#[test]
fn compare_refuses_zero_samples() {
    let o = ssdo().args(["compare", "--samples", "0"]).assert();
    let o = o.code(2);
    assert!(stderr(&o).contains("--samples 0"), "{}", stderr(&o));
}

#[test]
fn render_takes_gltf_and_glb_scenes_with_their_node_transform_and_material() {
    if !has_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let gltf = dir.path().join("quad.gltf");
    // A unit quad in the xz-plane (4 f32 positions, 6 u16 indices), scaled by 3, on a ground.
    let buffer = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAAAAAAIC/AAAAAAAAAAAAAIC/AAABAAIAAAACAAMA";
    std::fs::write(
        &gltf,
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "translation": [0, 0.5, 0], "scale": [3, 3, 3]}}],
  "meshes": [{{"name": "quad", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.1, 0.1, 1.0]}}}}],
  "buffers": [{{"uri": "data:application/octet-stream;base64,{buffer}", "byteLength": 60}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 12}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]}},
                {{"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#
        ),
    )
    .unwrap();
    let o = ssdo()
        .args([
            "render",
            "--scene",
            gltf.to_str().unwrap(),
            "--ground",
            "--method",
            "a",
            "--size",
            "64x48",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert();
    let o = o.success();
    // 0.05 of the scaled quad's diagonal (3 sqrt 2), fixed before the ground was added.
    assert!(stderr(&o).contains("radius 0.2121"), "{}", stderr(&o));
    let png = std::fs::read(dir.path().join("quad").join("a-final.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // The same scene as binary glTF: a JSON chunk and a BIN chunk holding the buffer.
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 1., 0., -1., 0., 0., -1.]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "translation": [0, 0.5, 0], "scale": [3, 3, 3]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0]}}],
  "buffers": [{"byteLength": 60}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, -1], "max": [1, 0, 0]},
                {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]}"#;
    let mut json = json.as_bytes().to_vec();
    json.resize(json.len().div_ceil(4) * 4, b' ');
    bin.resize(bin.len().div_ceil(4) * 4, 0);
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend(((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
    glb.extend((json.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(&json);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(&bin);
    let glb_path = dir.path().join("quadbin.glb");
    std::fs::write(&glb_path, &glb).unwrap();
    let o = ssdo()
        .args([
            "render",
            "--scene",
            glb_path.to_str().unwrap(),
            "--ground",
            "--method",
            "a",
            "--size",
            "64x48",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .assert();
    let o = o.success();
    assert!(stderr(&o).contains("radius 0.2121"), "{}", stderr(&o));
    let png = std::fs::read(dir.path().join("quadbin").join("a-final.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // A truncated file is a clear error naming it, not a panic.
    let cut = dir.path().join("cut.gltf");
    std::fs::write(&cut, &std::fs::read(&gltf).unwrap()[..120]).unwrap();
    let o = ssdo()
        .args([
            "render",
            "--scene",
            cut.to_str().unwrap(),
            "--size",
            "32x24",
        ])
        .assert();
    let o = o.code(2);
    assert!(stderr(&o).contains("cut.gltf"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}
