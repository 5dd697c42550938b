//! What `ssdo tune` measures with: the scenes' views at one fidelity (G-buffer, truth, the
//! no-occlusion judgement), the passes bound to them, and one candidate measured on one view
//! (final-colour FLIP, time paired with the baseline, the f64 reference gate); and the front's
//! pictures for the report.

use super::{Shots, TuneArgs, scene_names};
use crate::failure::Failure;
use crate::judge::{Judgement, TruthFrame, judge, truth_cache};
use crate::scene_args::load_scene;
use crate::stage::{Stage, none_output};
use ssdo_core::gbuffer::GBufferData;
use ssdo_core::{Bounds, FrameInfo, Method, OutputError, SsdoParams, SsdoSettings, Variant};
use ssdo_tune::cache::{FailureKind, Key, Outcome, ReferenceGate};
use ssdo_tune::evaluation::Evaluation;
use ssdo_tune::space::Candidate;
use ssdo_tune::strategy::Fidelity;
use ssdo_wgpu::measure::Stats;
use ssdo_wgpu::method_measure::measure_methods;
use ssdo_wgpu::{GBuffer, GpuContext, GpuError, SsdoPass, methods};
use std::collections::HashMap;
use std::time::Instant;

/// What a candidate runs.
pub(crate) enum Runnable {
    None,
    Ours(Variant),
    /// An external method with the candidate's settings applied.
    External(Box<ssdo_wgpu::external::ExternalShader>),
}

impl Runnable {
    /// What `c` runs: the baseline, one of our variants, or one of `externals`.
    pub(crate) fn of(
        c: &Candidate,
        externals: &[ssdo_wgpu::external::ExternalShader],
    ) -> Result<Runnable, Failure> {
        Ok(match c.method.as_str() {
            "none" => Runnable::None,
            "external" => {
                let mut x = externals
                    .iter()
                    .find(|x| x.name == c.variant)
                    .ok_or_else(|| Failure::input(format!("no external shader {}", c.variant)))?
                    .clone();
                for (k, v) in &c.settings {
                    if x.declares(k) {
                        x.set(k, *v as f64)?;
                    }
                }
                Runnable::External(Box::new(x))
            }
            _ => Runnable::Ours(Variant::parse(&c.variant).map_err(Failure::input)?),
        })
    }

    /// Its pass over `views` (`None` for the baseline, which has none).
    fn create(
        &self,
        cx: &Ctx,
        views: &ssdo_wgpu::GBufferViews,
    ) -> Option<Result<Box<dyn SsdoPass>, GpuError>> {
        match self {
            Runnable::None => None,
            Runnable::Ours(v) => Some(methods::create(&cx.gpu, v, views)),
            Runnable::External(x) => Some(
                ssdo_wgpu::external::ExternalPass::new(&cx.gpu, x, views)
                    .map(|p| Box::new(p) as Box<dyn SsdoPass>),
            ),
        }
    }
}

/// One view, ready to measure.
pub(crate) struct Case {
    pub(crate) scene: String,
    pub(crate) scene_hash: String,
    pub(crate) view: String,
    pub(crate) radius: f32,
    pub(crate) frame: FrameInfo,
    pub(crate) data: GBufferData,
    pub(crate) truth: TruthFrame,
    pub(crate) none: Judgement,
    /// Timed (the first view of each scene: time depends on the size, not the view).
    pub(crate) timed: bool,
}

/// The views at one fidelity, the G-buffer they are uploaded to and the passes bound to it.
pub(crate) struct Bench {
    pub(crate) size: (u32, u32),
    pub(crate) repeats: usize,
    pub(crate) cases: Vec<Case>,
    pub(crate) gbuffer: GBuffer,
    pub(crate) loaded: Option<usize>,
    pub(crate) baseline: Box<dyn SsdoPass>,
    pub(crate) passes: HashMap<String, (Box<dyn SsdoPass>, f64)>,
    pub(crate) built_fail: HashMap<String, (FailureKind, String)>,
    pub(crate) gates: HashMap<String, ReferenceGate>,
}

pub(crate) struct Ctx<'a> {
    pub(crate) a: &'a TuneArgs,
    pub(crate) gpu: GpuContext,
    pub(crate) driver: String,
    pub(crate) backend: String,
    pub(crate) externals: Vec<ssdo_wgpu::external::ExternalShader>,
}

impl Ctx<'_> {
    /// The cases of every scene at `size` (`first_only`: each scene's first view).
    pub(crate) fn cases(&self, size: (u32, u32), first_only: bool) -> Result<Vec<Case>, Failure> {
        let budget = self.a.truth.budget()?;
        let cache = truth_cache(&self.a.out);
        let mut out = Vec::new();
        for name in scene_names(&self.a.scene) {
            let base = load_scene(&name)?;
            let builtin = ssdo_scenes::BUILTIN_NAMES.contains(&name.as_str());
            let views: Vec<(String, ssdo_scenes::Camera)> = if builtin {
                ssdo_scenes::views(&name)
                    .map_err(Failure::input)?
                    .into_iter()
                    .filter(|v| self.a.view.as_ref().is_none_or(|w| *w == v.name))
                    .map(|v| (v.name, v.camera))
                    .collect()
            } else {
                vec![("main".into(), base.camera)]
            };
            if views.is_empty() {
                return Err(Failure::input(format!(
                    "--view {}: scene {name} has no such view",
                    self.a.view.as_deref().unwrap_or("")
                )));
            }
            let hash: String = ssdo_scenes::truth_cache::scene_hash(&base)[..8]
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect();
            for (i, (view, camera)) in views.into_iter().enumerate() {
                if first_only && i > 0 {
                    break;
                }
                let mut scene = base.clone();
                scene.camera = camera;
                let radius = scene.reach().0;
                let mut stage = Stage::read_back(&self.gpu, scene, size)?;
                stage.trace(&cache, radius, budget)?;
                let none = stage.judge_none()?;
                // The G-buffer goes: every case is uploaded to the fidelity's one G-buffer.
                let Stage {
                    frame, data, truth, ..
                } = stage;
                out.push(Case {
                    scene: name.clone(),
                    scene_hash: hash.clone(),
                    view,
                    radius,
                    frame,
                    data: data.expect("read back"),
                    truth: truth.expect("traced"),
                    none,
                    timed: i == 0,
                });
            }
        }
        Ok(out)
    }

    pub(crate) fn bench(&self, fidelity: Fidelity) -> Result<Bench, Failure> {
        let (size, repeats, first_only) = match fidelity {
            Fidelity::Full => (self.a.size, self.a.repeats.max(1), false),
            Fidelity::Low => (
                ((self.a.size.0 / 2).max(16), (self.a.size.1 / 2).max(16)),
                self.a.repeats.clamp(1, 3),
                true,
            ),
        };
        let cases = self.cases(size, first_only)?;
        let gbuffer = GBuffer::new(&self.gpu, size.0, size.1)?;
        let baseline = methods::create(&self.gpu, &super::baseline(), gbuffer.views())?;
        Ok(Bench {
            size,
            repeats,
            cases,
            gbuffer,
            loaded: None,
            baseline,
            passes: HashMap::new(),
            built_fail: HashMap::new(),
            gates: HashMap::new(),
        })
    }

    pub(crate) fn key(&self, code: &str, c: &Candidate, case: &Case, b: &Bench) -> Key {
        Key {
            adapter: self.gpu.name().to_string(),
            driver: self.driver.clone(),
            backend: self.backend.clone(),
            code: code.to_string(),
            variant: c.variant.clone(),
            settings: c.settings.clone(),
            scene: case.scene.clone(),
            scene_hash: case.scene_hash.clone(),
            view: case.view.clone(),
            width: b.size.0,
            height: b.size.1,
            repeats: if case.timed { b.repeats as u32 } else { 0 },
        }
    }
}

/// The hash of every module a variant runs (B's SAT modules included), comments aside.
pub(crate) fn variant_code(v: &Variant) -> Result<String, Failure> {
    ssdo_codegen::variant_code_hash(v).map_err(|e| Failure {
        code: 1,
        message: format!("{v}: {e}"),
    })
}

pub(crate) fn failure_kind(e: &GpuError) -> FailureKind {
    let text = e.to_string().to_ascii_lowercase();
    if text.contains("validation") || text.contains("shader") || text.contains("naga") {
        FailureKind::Validation
    } else {
        FailureKind::Build
    }
}

/// One candidate on one case.
pub(crate) fn measure(
    cx: &Ctx,
    b: &mut Bench,
    c: &Candidate,
    run: &Runnable,
    case_idx: usize,
) -> Result<Outcome, Failure> {
    let start = Instant::now();
    let case = &b.cases[case_idx];
    let settings = c.run_settings().with_scene_radius(case.radius);
    let params = SsdoParams::new(&case.frame, &settings);
    if let Runnable::None = run {
        let t = case.timed;
        return Ok(Outcome::Ok {
            flip: case.none.final_error.flip,
            rmse: case.none.final_error.rmse,
            gpu_ms: t.then_some(0.0),
            baseline_ms: None,
            paired_ratio: t.then_some(0.0),
            runs_ms: vec![],
            build_s: 0.0,
            reference: None,
        });
    }
    let build_s = match build(cx, b, c, run) {
        Ok(s) => s,
        Err(failed) => return Ok(failed),
    };
    let failed = |e: GpuError| Outcome::Failed {
        kind: FailureKind::Run,
        message: e.to_string(),
    };
    if b.loaded != Some(case_idx) {
        if let Err(e) = b.gbuffer.upload(&cx.gpu, &b.cases[case_idx].data) {
            return Ok(failed(e));
        }
        b.loaded = Some(case_idx);
    }
    let gpu = match ssdo_wgpu::run_frame(&cx.gpu, b.passes[&c.variant].0.as_ref(), &params) {
        Ok(o) => o,
        Err(e) => return Ok(failed(e)),
    };
    // A judgement that cannot be made is this candidate's failure, not the sweep's.
    let j = match judge(&gpu, &b.cases[case_idx].truth) {
        Ok((j, _)) => j,
        Err(e) => {
            return Ok(Outcome::Failed {
                kind: FailureKind::Run,
                message: e.message,
            });
        }
    };
    let timing = if b.cases[case_idx].timed {
        match time_paired(cx, b, &c.variant, case_idx) {
            Ok(t) => t,
            Err(e) => return Ok(failed(e)),
        }
    } else {
        Timing::default()
    };
    // The f64 reference gate: once per variant and size, at the first settings it runs with.
    let reference = match run {
        Runnable::Ours(v) => gate(b, c, v, case_idx, &params, &gpu),
        _ => None,
    };
    if start.elapsed().as_secs_f64() > cx.a.timeout {
        return Ok(Outcome::Failed {
            kind: FailureKind::Timeout,
            message: format!(
                "took {:.1} s, over the limit of {} s",
                start.elapsed().as_secs_f64(),
                cx.a.timeout
            ),
        });
    }
    Ok(Outcome::Ok {
        flip: j.final_error.flip,
        rmse: j.final_error.rmse,
        gpu_ms: timing.gpu_ms,
        baseline_ms: timing.baseline_ms,
        paired_ratio: timing.paired,
        runs_ms: timing.runs_ms,
        build_s,
        reference,
    })
}

/// Builds `c`'s pass where the bench does not hold it: the seconds it took (0 where it was
/// built before), or the failure (remembered: a variant that fails to build is not tried
/// again).
fn build(cx: &Ctx, b: &mut Bench, c: &Candidate, run: &Runnable) -> Result<f64, Outcome> {
    if let Some((kind, message)) = b.built_fail.get(&c.variant) {
        return Err(Outcome::Failed {
            kind: *kind,
            message: message.clone(),
        });
    }
    if b.passes.contains_key(&c.variant) {
        return Ok(0.0);
    }
    // B's tables are large: keep a few passes, not the whole sweep's.
    if b.passes.len() >= 3 {
        b.passes.clear();
    }
    let t = Instant::now();
    let made = run
        .create(cx, b.gbuffer.views())
        .expect("none is handled above");
    match made {
        Ok(p) => {
            let build_s = t.elapsed().as_secs_f64();
            b.passes.insert(c.variant.clone(), (p, build_s));
            Ok(build_s)
        }
        Err(e) => {
            let f = (failure_kind(&e), e.to_string());
            b.built_fail.insert(c.variant.clone(), f.clone());
            Err(Outcome::Failed {
                kind: f.0,
                message: f.1,
            })
        }
    }
}

/// A timed case's figures: the candidate's median, the baseline's, their paired ratio and
/// the candidate's runs.
#[derive(Default)]
struct Timing {
    gpu_ms: Option<f64>,
    baseline_ms: Option<f64>,
    paired: Option<f64>,
    runs_ms: Vec<f64>,
}

/// `variant`'s pass timed run by run against the baseline on case `case_idx`.
fn time_paired(cx: &Ctx, b: &Bench, variant: &str, case_idx: usize) -> Result<Timing, GpuError> {
    let case = &b.cases[case_idx];
    let pass = &b.passes[variant].0;
    let base_params = SsdoParams::new(
        &case.frame,
        &SsdoSettings::for_method(Method::A).with_scene_radius(case.radius),
    );
    b.baseline.set_frame(&cx.gpu.queue, &base_params);
    let t = measure_methods(
        &cx.gpu,
        &[b.baseline.as_ref(), pass.as_ref()],
        1,
        b.repeats,
        |_, _| {},
    )?;
    let ratios: Vec<f64> = t[1]
        .runs_ms
        .iter()
        .zip(&t[0].runs_ms)
        .map(|(m, base)| m / base.max(1e-9))
        .collect();
    Ok(Timing {
        gpu_ms: Some(t[1].total_ms.median),
        baseline_ms: Some(t[0].total_ms.median),
        paired: Some(Stats::of(&ratios).median),
        runs_ms: t[1].runs_ms.clone(),
    })
}

/// The f64 reference gate of `v` at this size: measured on its first case, then remembered.
fn gate(
    b: &mut Bench,
    c: &Candidate,
    v: &Variant,
    case_idx: usize,
    params: &SsdoParams,
    gpu: &ssdo_core::MethodOutput,
) -> Option<ReferenceGate> {
    let gate_key = format!("{}@{}x{}", c.variant, b.size.0, b.size.1);
    if let Some(g) = b.gates.get(&gate_key) {
        return Some(*g);
    }
    let (Some(Ok(r)), Some(tol)) = (
        ssdo_core::reference::run(v, &b.cases[case_idx].data, params),
        Bounds::for_variant(v),
    ) else {
        return None;
    };
    let e = OutputError::between(gpu, &r, tol.channel);
    let g = ReferenceGate {
        rms: e.rms,
        ok: tol.hold(&e),
    };
    b.gates.insert(gate_key, g);
    Some(g)
}

/// The final colour of each evaluation on the first view of each scene, beside the truth.
pub(crate) fn pictures_of(cx: &Ctx, evals: &[&Evaluation]) -> Result<Shots, Failure> {
    let cases = cx.cases(cx.a.size, true)?;
    let gbuffer = GBuffer::new(&cx.gpu, cx.a.size.0, cx.a.size.1)?;
    let mut out: Shots = Vec::new();
    for case in &cases {
        let (w, h) = (case.truth.width, case.truth.height);
        let truth: Vec<[f32; 4]> = case
            .truth
            .color
            .iter()
            .map(|c| [c[0], c[1], c[2], 1.0])
            .collect();
        let mut shots = vec![("truth".to_string(), w, h, truth)];
        gbuffer.upload(&cx.gpu, &case.data)?;
        for (k, e) in evals.iter().enumerate() {
            let c = Candidate {
                method: e.method.clone(),
                variant: e.variant.clone(),
                settings: e.settings.clone(),
            };
            let settings = c.run_settings().with_scene_radius(case.radius);
            let params = SsdoParams::new(&case.frame, &settings);
            let o = match Runnable::of(&c, &cx.externals)?.create(cx, gbuffer.views()) {
                None => none_output(&case.data),
                Some(pass) => ssdo_wgpu::run_frame(&cx.gpu, pass?.as_ref(), &params)?,
            };
            shots.push((format!("#{k} {}", e.method), w, h, o.color));
        }
        out.push((format!("{} ({})", case.scene, case.view), shots));
    }
    Ok(out)
}
