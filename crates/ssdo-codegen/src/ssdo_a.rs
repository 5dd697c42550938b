//! SSDO-A: variant -> template context -> WGSL, one module per pass: `sample`, and with the
//! blur on `blur_h` and `blur_v` (the vertical pass composes the output).

use crate::bindings::Bindings;
use crate::error::CodegenError;
use crate::render::{Consts, Module, render_template};
use serde::Serialize;
use ssdo_core::image_pass::IMAGE_WORKGROUP;
use ssdo_core::reference::a::{
    interleaved_rotations, inverse_weight_sum, kernel, ray_kernel, ray_starts, ray_step,
};
use ssdo_core::settings::SsdoParams;
use ssdo_core::uniforms::{UniformBlock, WgslConst};
use ssdo_core::{APass, AVariant, Rotation};

/// The templates of this method: `(name, text)`.
#[cfg(feature = "generate")]
pub(crate) const TEMPLATES: &[(&str, &str)] = &[
    (
        "ssdo_a_compose.wgsl.tera",
        include_str!("../../../templates/ssdo_a_compose.wgsl.tera"),
    ),
    (
        "ssdo_a_sample.wgsl.tera",
        include_str!("../../../templates/ssdo_a_sample.wgsl.tera"),
    ),
    (
        "ssdo_a_blur.wgsl.tera",
        include_str!("../../../templates/ssdo_a_blur.wgsl.tera"),
    ),
];

/// What the sample pass's template reads (the blur's is `crate::blur`'s); the tables are WGSL
/// literals already.
#[derive(Serialize)]
struct AContext {
    name: String,
    pass: &'static str,
    params: String,
    wg_x: u32,
    wg_y: u32,
    samples: u32,
    march: u32,
    ray_starts: String,
    kernel: Vec<String>,
    rotation: &'static str,
    rotations: Vec<String>,
    blur: u32,
    consts: Consts,
}

use crate::render::f32_literal;

fn vec_literal(v: &[f32]) -> String {
    let parts: Vec<String> = v.iter().map(|&c| f32_literal(c)).collect();
    format!("vec{}({})", v.len(), parts.join(", "))
}

fn context(v: &AVariant, pass: &'static str) -> AContext {
    let k = if v.march > 0 {
        ray_kernel(v.samples)
    } else {
        kernel(v.samples)
    };
    let starts: Vec<String> = ray_starts(v.samples, v.march)
        .into_iter()
        .map(f32_literal)
        .collect();
    AContext {
        name: v.name(),
        pass,
        params: SsdoParams::wgsl(),
        wg_x: IMAGE_WORKGROUP[0],
        wg_y: IMAGE_WORKGROUP[1],
        samples: v.samples,
        march: v.march,
        ray_starts: starts.join(", "),
        kernel: k.iter().map(|s| vec_literal(s)).collect(),
        rotation: match v.rotation {
            Rotation::None => "none",
            Rotation::Interleaved4 => "interleaved",
            Rotation::Hash => "hash",
        },
        rotations: interleaved_rotations()
            .iter()
            .map(|r| vec_literal(r))
            .collect(),
        blur: v.blur,
        consts: Consts::shader()
            .with(WgslConst::u32("SAMPLES", v.samples).inferred())
            .with(WgslConst::u32("MARCH", v.march).inferred())
            .with(WgslConst::f32("RAY_STEP", ray_step(v.march)).inferred())
            .with(WgslConst::f32("INV_WEIGHT_SUM", inverse_weight_sum(&k) as f32).inferred()),
    }
}

/// The bindings of one pass: the G-buffer it reads, the buffer between the passes and, in the
/// last pass, the albedo and the two padded output rows the host copies into the output.
pub fn bindings(v: &AVariant, pass: APass) -> Bindings {
    let outputs = |b: Bindings| {
        b.texture("albedo")
            .read_write("out_color", "vec2<u32>")
            .read_write("out_indirect", "vec2<u32>")
    };
    let b = Bindings::new()
        .uniform("params", "SsdoParams")
        .texture("nd");
    match pass {
        APass::Sample if v.blur > 0 => b
            .texture("color")
            .texture("albedo")
            .read_write("raw", "vec4<f32>")
            .note("(visibility, irradiance) per pixel, row-major, for the blur passes."),
        APass::Sample => outputs(b.texture("color")),
        APass::BlurH => b.read("src", "vec4<f32>").read_write("dst", "vec4<f32>"),
        APass::BlurV => outputs(b.read("src", "vec4<f32>").texture("color")),
    }
}

/// A's blur: adjacent taps over (visibility, irradiance), composed by `ssdo_a_compose`.
fn blur(v: &AVariant) -> crate::blur::Blur {
    crate::blur::Blur {
        taps: v.blur,
        strided: false,
        compose: crate::blur::Compose {
            template: "ssdo_a_compose.wgsl.tera",
            call: "compose(id.xy, clamp(v.x, 0.0, 1.0), v.yzw)",
        },
        white: false,
    }
}

/// Renders every pass of an SSDO-A variant that `crate::render` has checked.
pub(crate) fn render(v: &AVariant) -> Result<Vec<Module>, CodegenError> {
    let name = v.name();
    APass::of(v)
        .iter()
        .map(|&pass| {
            let horizontal = match pass {
                APass::Sample => {
                    return render_template(
                        "ssdo_a_sample.wgsl.tera",
                        &context(v, pass.name()),
                        &name,
                        pass.name(),
                        "main",
                        false,
                        bindings(v, pass),
                    );
                }
                APass::BlurH => true,
                APass::BlurV => false,
            };
            crate::blur::render(blur(v), &name, pass.name(), horizontal, bindings(v, pass))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::check_variant;
    use crate::spirv::validate;
    use ssdo_core::Variant;
    use ssdo_core::shading::blur_weights;

    #[test]
    fn every_variant_renders_and_passes_naga() {
        let space = AVariant::space();
        assert_eq!(
            space.len(),
            ssdo_core::ssdo_a::SAMPLE_COUNTS.len()
                * Rotation::ALL.len()
                * ssdo_core::ssdo_a::BLUR_SIZES.len()
                * ssdo_core::ssdo_a::MARCH_STEPS.len()
        );
        for v in space {
            let r = check_variant(&Variant::A(v), None);
            assert!(r.naga_passed(), "{}: {:?}", v, r.modules);
            let mods = r.modules.unwrap();
            assert_eq!(mods.len() as u32, v.dispatches(), "{v}");
            let passes: Vec<&str> = mods.iter().map(|m| m.pass).collect();
            let want: &[&str] = if v.blur == 0 {
                &["sample"]
            } else {
                &["sample", "blur_h", "blur_v"]
            };
            assert_eq!(passes, want, "{v}");
        }
    }

    #[test]
    fn refused_variants_name_the_knob() {
        let e = crate::render(&ssdo_core::Variant::A(AVariant {
            samples: 5,
            ..Default::default()
        }))
        .unwrap_err();
        assert!(
            matches!(e, CodegenError::Refused { ref refusal, .. } if refusal.knob == "samples"),
            "{e}"
        );
    }

    /// Every f32 literal of a naga constant's initializer, in source order.
    fn literals(m: &naga::Module, e: naga::Handle<naga::Expression>, out: &mut Vec<f32>) {
        match &m.global_expressions[e] {
            naga::Expression::Literal(naga::Literal::F32(v)) => out.push(*v),
            naga::Expression::Compose { components, .. } => {
                for &c in components {
                    literals(m, c, out);
                }
            }
            naga::Expression::Constant(c) => literals(m, m.constants[*c].init, out),
            other => panic!("unexpected constant expression {other:?}"),
        }
    }

    fn constant(m: &naga::Module, name: &str) -> Vec<f32> {
        let (_, c) = m
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no constant {name}"));
        let mut out = Vec::new();
        literals(m, c.init, &mut out);
        out
    }

    #[test]
    fn baked_tables_are_bit_identical_to_the_rust_ones() {
        for samples in [4, 16, 64] {
            for rotation in Rotation::ALL {
                let v = AVariant {
                    samples,
                    rotation,
                    blur: 9,
                    march: 0,
                };
                let mods = render(&v).unwrap();
                let sample = validate(&mods[0]).unwrap().module;
                let want: Vec<u32> = kernel(samples)
                    .iter()
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect();
                let got: Vec<u32> = constant(&sample, "KERNEL")
                    .iter()
                    .map(|x| x.to_bits())
                    .collect();
                assert_eq!(got, want, "{v}");
                if rotation == Rotation::Interleaved4 {
                    let want: Vec<u32> = interleaved_rotations()
                        .iter()
                        .flatten()
                        .map(|x| x.to_bits())
                        .collect();
                    let got: Vec<u32> = constant(&sample, "ROTATIONS")
                        .iter()
                        .map(|x| x.to_bits())
                        .collect();
                    assert_eq!(got, want);
                }
                let blur = validate(&mods[1]).unwrap().module;
                let want: Vec<u32> = blur_weights(9).iter().map(|x| x.to_bits()).collect();
                let got: Vec<u32> = constant(&blur, "WEIGHTS")
                    .iter()
                    .map(|x| x.to_bits())
                    .collect();
                assert_eq!(got, want);
            }
        }
    }

    #[test]
    fn marched_tables_are_bit_identical_to_the_rust_ones() {
        for (samples, march) in [(4, 4), (8, 16), (64, 8)] {
            let v = AVariant {
                samples,
                march,
                ..Default::default()
            };
            let sample = validate(&render(&v).unwrap()[0]).unwrap().module;
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
            let dirs: Vec<f32> = ray_kernel(samples).into_iter().flatten().collect();
            assert_eq!(bits(&constant(&sample, "KERNEL")), bits(&dirs), "{v}");
            assert_eq!(
                bits(&constant(&sample, "RAY_STARTS")),
                bits(&ray_starts(samples, march)),
                "{v}"
            );
            assert_eq!(
                bits(&constant(&sample, "RAY_STEP")),
                bits(&[ray_step(march)])
            );
            assert_eq!(
                bits(&constant(&sample, "GRAZING")),
                bits(&[ssdo_core::reference::a::GRAZING as f32])
            );
        }
    }

    #[test]
    fn literals_round_trip_awkward_values() {
        for v in [
            0.1f32,
            -0.5,
            1.0,
            1e-7,
            3.4e38,
            -0.0,
            0.33333334,
            f32::MIN_POSITIVE,
        ] {
            let s = f32_literal(v);
            let parsed: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(parsed.to_bits(), v.to_bits(), "{s}");
        }
    }
}
