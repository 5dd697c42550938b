//! `ssdo stress`, methods' half: every method over G-buffers laced with bad values, at far
//! depths and with HDR colour, against its f64 reference, counting non-finite outputs.

use super::{BU32Row, MethodRow};
use crate::failure::Failure;
use ssdo_core::gbuffer::{GBufferData, hostile, synthetic, synthetic_frame};
use ssdo_core::{
    BVariant, Bounds, FrameInfo, Method, OutputError, Precision, SatVariant, SsdoParams,
    SsdoSettings, Variant,
};
use ssdo_wgpu::{GBuffer, GpuContext};

/// Depth scale of the far input: the synthetic scene's 0.1..50 becomes 20..10,000.
const FAR_SCALE: f32 = 200.0;
/// Colour scale of the HDR input: the synthetic colours (at most about 3) reach the f16
/// range's top, 65504.
const HDR_SCALE: f32 = 20000.0;

/// The inputs at a size: name, G-buffer, frame, settings, and the colour scale.
fn inputs(
    w: u32,
    h: u32,
    seed: u64,
) -> Vec<(&'static str, GBufferData, FrameInfo, SsdoSettings, f64)> {
    let frame = synthetic_frame(w, h);
    let settings = SsdoSettings::default();
    let mut far = synthetic(w, h, seed);
    for t in &mut far.levels[0].nd {
        t[3] *= FAR_SCALE;
    }
    let mut far_frame = frame;
    far_frame.projection = ssdo_core::Projection::perspective(
        60f32.to_radians(),
        w as f32 / h as f32,
        0.1 * FAR_SCALE,
        10000.0,
    );
    let far_settings = SsdoSettings {
        radius: settings.radius * FAR_SCALE,
        ..settings
    };
    let mut hdr = synthetic(w, h, seed ^ 0x4d52);
    for t in &mut hdr.levels[0].color {
        for c in &mut t[..3] {
            *c = (*c * HDR_SCALE).min(ssdo_core::output::F16_MAX as f32);
        }
    }
    vec![
        ("hostile", hostile(w, h, seed), frame, settings, 1.0),
        ("far-depth", far, far_frame, far_settings, 1.0),
        ("hdr-colour", hdr, frame, settings, HDR_SCALE as f64),
    ]
}

/// The variants: each method's default on this device, and B in its other precision modes.
fn variants(ctx: &GpuContext) -> Vec<Variant> {
    let mut out: Vec<Variant> = [Method::A, Method::B, Method::C]
        .into_iter()
        .filter_map(|m| ssdo_wgpu::methods::default_variant(ctx, m))
        .collect();
    let b = BVariant::default_for(ctx.kind());
    for precision in Precision::ALL {
        if precision != b.sat.precision {
            out.push(Variant::B(BVariant {
                sat: SatVariant { precision, ..b.sat },
                ..b
            }));
        }
    }
    out
}

/// The exact f64 reference of a variant: its own, except that B's u32 mode (whose reference
/// quantises as the GPU does) is judged against unquantised f64 tables, so that its row
/// measures what 16-bit tables cost.
fn exact(v: &Variant) -> Variant {
    match v {
        Variant::B(b) if b.sat.precision == Precision::FixedU32 => Variant::B(BVariant {
            sat: SatVariant {
                precision: Precision::F32Offset,
                ..b.sat
            },
            ..*b
        }),
        other => *other,
    }
}

/// Where a row's bounds do not apply, and why (its non-finite count always does).
fn not_judged(v: &Variant, input: &str) -> Option<&'static str> {
    let u32_b = matches!(v, Variant::B(b) if b.sat.precision == Precision::FixedU32);
    if input == "hostile" {
        Some("held to its reference by tests/gpu/bad_values.rs, under a norm made for HDR outliers")
    } else if u32_b && input == "hdr-colour" {
        Some(
            "the u32 tables hold colour up to sun / pi + sky, the brightest direct light an albedo <= 1 reflects; HDR beyond it clamps",
        )
    } else {
        None
    }
}

/// The default sizes of the methods' half.
pub fn default_sizes(quick: bool) -> Vec<(u32, u32)> {
    if quick {
        vec![(64, 48), (97, 61)]
    } else {
        vec![(64, 48), (97, 61), (640, 360), (1920, 1080)]
    }
}

/// Runs every variant on every input at each size.
pub fn run(ctx: &GpuContext, sizes: &[(u32, u32)], seed: u64) -> Result<Vec<MethodRow>, Failure> {
    let mut rows = Vec::new();
    for &(w, h) in sizes {
        for (name, data, frame, settings, scale) in inputs(w, h, seed) {
            let g = GBuffer::new(ctx, w, h)?;
            g.upload(ctx, &data)?;
            // The references read what the GPU holds (f16 colour, mips built on the GPU).
            let held = g.read(ctx)?;
            let params = SsdoParams::new(&frame, &settings);
            for v in variants(ctx) {
                let pass = ssdo_wgpu::methods::create(ctx, &v, g.views())?;
                pass.set_frame(&ctx.queue, &params);
                let mut enc = ctx.device.create_command_encoder(&Default::default());
                pass.encode(&mut enc, None);
                ctx.queue.submit([enc.finish()]);
                let got = pass.output().read(ctx)?;
                let want = ssdo_core::reference::run(&exact(&v), &held, &params)
                    .expect("a method variant")
                    .map_err(|r| Failure::input(format!("{v}: {r}")))?;
                let tol = Bounds::for_variant(&v)
                    .expect("a method variant")
                    .scaled(scale);
                let e = OutputError::between(&got, &want, tol.channel);
                let not_judged = not_judged(&v, name);
                rows.push(MethodRow {
                    variant: v.name(),
                    input: name.into(),
                    resolution: format!("{w}x{h}"),
                    rms: e.rms,
                    max_abs: e.max_abs,
                    outlier_fraction: e.outlier_fraction,
                    non_finite: e.non_finite,
                    tolerance: tol,
                    within_tolerance: e.non_finite == 0 && (not_judged.is_some() || tol.hold(&e)),
                    not_judged,
                });
            }
        }
    }
    Ok(rows)
}

/// Prints the methods' rows.
pub fn print_rows(rows: &[MethodRow]) {
    let mut t = crate::table::new(
        [
            "method variant",
            "input",
            "size",
            "rms",
            "max abs",
            "outliers",
            "non-finite",
            "ok",
        ],
        2..8,
    );
    for r in rows {
        t.add_row([
            r.variant.to_string(),
            r.input.to_string(),
            r.resolution.to_string(),
            format!("{:.2e}", r.rms),
            format!("{:.2e}", r.max_abs),
            format!("{:.2}%", 100.0 * r.outlier_fraction),
            r.non_finite.to_string(),
            if r.within_tolerance { "yes" } else { "NO" }.to_string(),
        ]);
    }
    println!("\n{t}");
}

/// One u32 step of B's table values on every built-in view.
pub fn b_u32_rows() -> Result<Vec<BU32Row>, Failure> {
    let step = 1.0 / ssdo_core::sat::FIXED_SCALE as f64;
    let mut out = Vec::new();
    for e in ssdo_scenes::CATALOG {
        let scene = ssdo_scenes::builtin(e.name).map_err(Failure::input)?;
        let radius = scene.reach().0;
        for v in ssdo_scenes::views(e.name).map_err(Failure::input)? {
            let c = v.camera;
            let half_width = c.far as f64 * (c.fov_y_radians as f64 * 0.5).tan() * 16.0 / 9.0;
            let x = 2.0 * half_width * step / radius as f64;
            let z = c.far as f64 * step / radius as f64;
            out.push(BU32Row {
                view: format!("{}/{}", e.name, v.name),
                far: c.far,
                radius,
                x_step_over_radius: x,
                z_step_over_radius: z,
            });
        }
    }
    Ok(out)
}
