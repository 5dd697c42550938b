//! The pass library without a template engine: every variant it picks by itself is among the
//! modules compiled in from `shaders/`, and `ssdo-wgpu` depends on neither tera nor the
//! scenes crate.
//!
//! `cargo xtask test` runs this file twice: in the workspace (with the `generate` feature the
//! CLI turns on) and as `cargo test -p ssdo-wgpu --test prebuilt` (no `generate`: no tera
//! in the build at all), where a variant outside the shipped set must be refused by name.
//! That second build shares every third-party crate's build with the workspace's (the
//! `workspace-hack` dev-dependency holds each at the workspace's features): only
//! ssdo-codegen, ssdo-wgpu and this test are compiled again, without `generate`.

use ssdo_codegen::{CodegenError, prebuilt, render_with_tables};
use ssdo_core::space::planned_forms;
use ssdo_core::{DeviceKind, Method, SatVariant, Variant, default_variant};

/// Every variant the library may run without being asked for it by name: each method's
/// default and quality presets on each kind of device, the planner's forms of them, and
/// `ssdo sat`'s builder.
fn picked_by_the_library() -> Vec<Variant> {
    let mut out = Vec::new();
    for kind in DeviceKind::ALL {
        for m in Method::ALL {
            let presets = ssdo_core::Quality::ALL
                .into_iter()
                .filter_map(|q| ssdo_core::preset(m, q, kind).map(|p| p.variant));
            for v in default_variant(m, kind).into_iter().chain(presets) {
                out.extend(planned_forms(&v));
                out.push(v);
            }
        }
        out.push(Variant::Sat(SatVariant::default_for(kind)));
    }
    out
}

#[test]
fn every_variant_the_library_picks_is_prebuilt() {
    let stems: Vec<&str> = prebuilt::stems().collect();
    let mut missing = Vec::new();
    for v in picked_by_the_library() {
        match render_with_tables(&v) {
            Ok(modules) => missing.extend(
                modules
                    .iter()
                    .map(|m| m.stem())
                    .filter(|s| !stems.contains(&s.as_str())),
            ),
            Err(CodegenError::NotPrebuilt { variant, pass, .. }) => {
                missing.push(format!("{variant}.{pass}"))
            }
            Err(e) => panic!("{}: {e}", v.name()),
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "not in shaders/ (add a `shaders` row to tests/cases/*.toml, then `cargo xtask codegen`):\n{}",
        missing.join("\n")
    );
    use ssdo_core::{InputSet, Storage};
    let copies = [InputSet::One, InputSet::Two]
        .into_iter()
        .flat_map(|i| [Storage::Buffer, Storage::Texture].map(|s| ssdo_codegen::render_copy(i, s)));
    for fixed in [
        ssdo_codegen::render_gbuffer(),
        ssdo_codegen::render_mip(),
        ssdo_codegen::render_features(),
    ]
    .into_iter()
    .chain(copies)
    {
        let m = fixed.expect("the fixed passes render");
        assert_eq!(prebuilt::wgsl(&m.stem()), Some(m.wgsl.as_str()));
    }
}

#[test]
// `GENERATES` is a constant per build: which one this build is, is what the test checks.
#[allow(clippy::assertions_on_constants)]
fn a_variant_outside_the_shipped_set_needs_the_generate_feature() {
    // A's 64 samples without rotation or blur: valid, not curated.
    let v = Variant::parse("ssdo-a-s64-rotnone-b0").expect("a valid name");
    assert!(prebuilt::wgsl(&format!("{}.sample", v.name())).is_none());
    match ssdo_codegen::render(&v) {
        Ok(m) => assert!(prebuilt::GENERATES, "rendered {} without tera", m[0].stem()),
        Err(e @ CodegenError::NotPrebuilt { .. }) => {
            assert!(!prebuilt::GENERATES);
            let text = e.to_string();
            assert!(
                text.contains("ssdo-a-s64-rotnone-b0") && text.contains("`generate`"),
                "{text}"
            );
        }
        Err(e) => panic!("{e}"),
    }
}

/// `cargo tree` of the library's normal dependencies holds neither tera (without `generate`)
/// nor the scenes crate (BVH, OBJ, glTF), nor the workspace's feature-holding crate; and the
/// build of this very test (with its dev-dependencies, the feature-holding crate among them)
/// holds neither tera nor the scenes crate either.
#[test]
fn the_pass_library_depends_on_neither_tera_nor_the_scenes() {
    let tree = |edges: &str| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = std::process::Command::new(cargo)
            .args(["tree", "-p", "ssdo-wgpu", "-e", edges, "--prefix", "none"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("cargo tree runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let banned = ["ssdo-scenes", "tera", "obvhs", "tobj", "gltf", "rayon"];
    for (edges, banned) in [
        ("normal", &[&banned[..], &["workspace-hack"]].concat()),
        ("normal,build,dev", &banned.to_vec()),
    ] {
        let tree = tree(edges);
        let crates: Vec<&str> = tree.lines().filter_map(|l| l.split(' ').next()).collect();
        for b in banned {
            assert!(
                !crates.contains(b),
                "ssdo-wgpu ({edges}) depends on {b}:\n{tree}"
            );
        }
    }
}

/// Each method's default on each kind of device, built from whatever this build has (the
/// prebuilt modules, without `generate`), runs and matches its f64 reference on a synthetic
/// G-buffer (seed 7) within the bounds its GPU test holds it to. Without an adapter it is
/// skipped, unless `SSDO_REQUIRE_ADAPTER` is set.
#[test]
fn the_defaults_run_from_the_prebuilt_modules() {
    let ctx = match ssdo_wgpu::GpuContext::new(None) {
        Ok(ctx) => ctx,
        Err(e) if std::env::var_os("SSDO_REQUIRE_ADAPTER").is_some() => {
            panic!("SSDO_REQUIRE_ADAPTER is set but: {e}")
        }
        Err(e) => return eprintln!("skipping (set SSDO_REQUIRE_ADAPTER=1 to fail instead): {e}"),
    };
    let (w, h) = (64, 48);
    let data = ssdo_core::gbuffer::synthetic(w, h, 7);
    let g = ssdo_wgpu::GBuffer::new(&ctx, w, h).expect("G-buffer");
    g.upload(&ctx, &data).expect("upload");
    let held = g.read(&ctx).expect("readback");
    let frame = ssdo_core::gbuffer::synthetic_frame(w, h);
    let params = ssdo_core::SsdoParams::new(&frame, &ssdo_core::SsdoSettings::default());
    for kind in DeviceKind::ALL {
        for m in [Method::A, Method::B, Method::C] {
            let v = default_variant(m, kind).expect("a method");
            let pass = ssdo_wgpu::methods::create(&ctx, &v, g.views())
                .unwrap_or_else(|e| panic!("{}: {e}", v.name()));
            let got = ssdo_wgpu::run_frame(&ctx, pass.as_ref(), &params).expect("runs");
            let want = ssdo_core::reference::run(&v, &held, &params)
                .expect("a method")
                .expect("the reference runs");
            let bounds = ssdo_core::Bounds::for_variant(&v).expect("a method");
            let e = ssdo_core::OutputError::between(&got, &want, bounds.channel);
            assert!(
                bounds.hold(&e),
                "{} on {kind:?}: {e:?} beyond {bounds:?}",
                v.name()
            );
        }
    }
}
