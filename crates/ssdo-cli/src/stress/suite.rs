//! `ssdo stress`: both halves, the report, its JSON and plot, and the verdict.

use super::methods;
use super::{DEPTH_TOLERANCE, InputRow, StressArgs, StressReport, plot, print, sat};
use crate::failure::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use ssdo_core::sat::ELEMENT_BYTES;
use ssdo_wgpu::GpuContext;

/// Runs `ssdo stress`.
pub fn run(args: &StressArgs) -> Result<(), Failure> {
    let ctx = GpuContext::new(args.adapter.as_deref())?;
    let sizes = sizes_of(args, &ctx)?;
    let groups = sat::selected(args.only.as_deref())?.len().div_ceil(4) as u64;
    let bar = ProgressBar::new(sizes.len() as u64 * groups).with_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} uploads ({elapsed})")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let mut inputs = if args.no_sat {
        Vec::new()
    } else {
        sat::run(&ctx, &sizes, args.seed, args.only.as_deref(), &bar)?
    };
    let order = |r: &InputRow| {
        sizes
            .iter()
            .position(|&(w, h)| r.resolution == format!("{w}x{h}"))
    };
    inputs.sort_by_key(order);
    let methods = if args.no_methods {
        Vec::new()
    } else {
        let sizes = if args.method_sizes.is_empty() {
            methods::default_sizes(args.quick)
        } else {
            args.method_sizes.clone()
        };
        bar.set_message("methods on hostile G-buffers");
        methods::run(&ctx, &sizes, args.seed)?
    };
    bar.finish_and_clear();
    let non_finite = inputs.iter().map(|r| r.non_finite).sum::<usize>()
        + methods.iter().map(|m| m.non_finite).sum::<usize>();
    let report = StressReport {
        adapter: ctx.name().to_string(),
        quick: args.quick,
        depth_tolerance: DEPTH_TOLERANCE,
        resolutions: sizes.iter().map(|(w, h)| format!("{w}x{h}")).collect(),
        modes: sat::summarise_modes(&inputs, &sizes),
        inputs,
        depth_steps: sat::depth_steps(),
        methods,
        b_u32_steps: methods::b_u32_rows()?,
        non_finite_outputs: non_finite,
    };
    print::print_report(&report);
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).expect("serialises");
        crate::files::write_file(path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        plot::write(path, &report)?;
        eprintln!("wrote {}", path.display());
    }
    verdict(&report)
}

/// The SAT half's sizes: the grid up to `--max-size` (default: the device's largest side),
/// or `--size`'s, checked against the device, by texel count.
fn sizes_of(args: &StressArgs, ctx: &GpuContext) -> Result<Vec<(u32, u32)>, Failure> {
    let device_max = ctx.limits.max_texture_dimension_2d;
    let max = match args.max_size {
        Some(0) => return Err(Failure::input("--max-size 0: the smallest side is 1")),
        Some(m) if m > device_max => {
            return Err(Failure::input(format!(
                "--max-size {m} exceeds the device's largest texture side, {device_max} \
                 (max_texture_dimension_2d of {})",
                ctx.name()
            )));
        }
        Some(m) => m,
        None => device_max,
    };
    let sizes = if args.sizes.is_empty() {
        sat::sizes(args.quick, max, ctx.limits.max_buffer_size)
    } else {
        let mut s = args.sizes.clone();
        if let Some(&(w, h)) = s.iter().find(|&&(w, h)| w > device_max || h > device_max) {
            return Err(Failure::input(format!(
                "--size {w}x{h} exceeds the device's largest texture side, {device_max} \
                 (max_texture_dimension_2d of {})",
                ctx.name()
            )));
        }
        let alloc = ctx.limits.max_buffer_size;
        if let Some(&(w, h)) = s
            .iter()
            .find(|&&(w, h)| w as u64 * h as u64 * ELEMENT_BYTES as u64 > alloc)
        {
            return Err(Failure::input(format!(
                "--size {w}x{h}: its table needs {} bytes (16 per texel), more than the {alloc} \
                 bytes of one allocation (max_buffer_size of {}; lavapipe refuses larger \
                 textures too)",
                w as u64 * h as u64 * ELEMENT_BYTES as u64,
                ctx.name()
            )));
        }
        s.sort_by_key(|&(w, h)| (w as u64 * h as u64, w));
        s.dedup();
        s
    };
    if sizes.is_empty() && !args.no_sat {
        return Err(Failure::input(format!(
            "--max-size {max} leaves no size of the grid (the smallest is 64x64); name sizes \
             with --size WIDTHxHEIGHT"
        )));
    }
    Ok(sizes)
}

/// Exit code 1 where the report found a broken promise.
fn verdict(report: &StressReport) -> Result<(), Failure> {
    let bound_broken = report
        .modes
        .values()
        .any(|m| m.max_error_over_bound.is_some_and(|b| b > 1.0));
    let inexact = report
        .modes
        .values()
        .any(|m| m.exact_box_sums == Some(false));
    let method_fail = report.methods.iter().any(|m| !m.within_tolerance);
    if report.non_finite_outputs > 0 || bound_broken || inexact || method_fail {
        return Err(Failure {
            code: 1,
            message: format!(
                "stress found broken promises: {} non-finite outputs{}{}{}",
                report.non_finite_outputs,
                if bound_broken {
                    ", an f32 error above its a priori bound"
                } else {
                    ""
                },
                if inexact {
                    ", an inexact u32 box sum"
                } else {
                    ""
                },
                if method_fail {
                    ", a method outside its reference tolerance"
                } else {
                    ""
                },
            ),
        });
    }
    Ok(())
}
