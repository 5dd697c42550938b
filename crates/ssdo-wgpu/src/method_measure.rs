//! Timing method passes on one G-buffer, interleaved: each run rotates the order of the
//! methods; each method is timed as one submission of all its dispatches, and each dispatch
//! in a submission of its own (per-pass times).

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::measure::{Stats, submit_timed};
use crate::pass::SsdoPass;
use crate::timer::Timer;
use serde::Serialize;

/// One dispatch's time.
#[derive(Debug, Clone, Serialize)]
pub struct PassTiming {
    /// The pass name.
    pub name: String,
    /// Its time over the runs.
    pub ms: Stats,
}

/// One method's times.
#[derive(Debug, Clone, Serialize)]
pub struct MethodTiming {
    /// Variant name.
    pub variant: String,
    /// Compute dispatches per frame.
    pub dispatches: u32,
    /// `timestamps` or `wall-clock` (used when timestamps are missing or implausible).
    pub timing: &'static str,
    /// The whole method in one submission.
    pub total_ms: Stats,
    /// The samples behind `total_ms`, one per timed run in run order: run `r` of every method
    /// falls in the same round, so ratios between methods can be taken run by run.
    pub runs_ms: Vec<f64>,
    /// Each dispatch alone.
    pub passes: Vec<PassTiming>,
}

/// Times every pass after `warmup` untimed runs, `repeats` timed runs, interleaved.
pub fn measure_methods(
    ctx: &GpuContext,
    methods: &[&dyn SsdoPass],
    warmup: usize,
    repeats: usize,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<MethodTiming>, GpuError> {
    let max_passes = methods
        .iter()
        .map(|m| m.pass_names().len())
        .max()
        .unwrap_or(1) as u32;
    let timer = Timer::new(ctx, max_passes.max(1));
    let n = methods.len();
    let runs = warmup + repeats.max(1);
    // [method] -> samples
    let mut total_wall = vec![Vec::new(); n];
    let mut total_ts = vec![Vec::new(); n];
    let mut pass_wall: Vec<Vec<Vec<f64>>> = methods
        .iter()
        .map(|m| vec![Vec::new(); m.pass_names().len()])
        .collect();
    let mut pass_ts = pass_wall.clone();
    for run in 0..runs {
        progress(run, runs);
        for step in 0..n {
            let i = (step + run) % n;
            let m = methods[i];
            let k = m.pass_names().len() as u32;
            let (wall, ns) = submit_timed(ctx, timer.as_ref(), |enc| {
                m.encode(enc, timer.as_ref().map(|t| (t, 0)))
            })?;
            if run >= warmup {
                total_wall[i].push(wall);
                if let Some(ns) = ns {
                    total_ts[i].push(Timer::span_ms(&ns, 0, k - 1));
                }
            }
            for p in 0..k {
                let (wall, ns) = submit_timed(ctx, timer.as_ref(), |enc| {
                    m.encode_pass(enc, p, timer.as_ref().map(|t| (t, 0)))
                })?;
                if run >= warmup {
                    pass_wall[i][p as usize].push(wall);
                    if let Some(ns) = ns {
                        pass_ts[i][p as usize].push(Timer::span_ms(&ns, 0, 0));
                    }
                }
            }
        }
    }
    // Timestamps count only if every pass's timestamp time covers at least half its wall time
    // (lavapipe writes some end timestamps before the work is done).
    let plausible = timer.is_some()
        && (0..n).all(|i| {
            pass_ts[i]
                .iter()
                .zip(&pass_wall[i])
                .all(|(t, w)| !t.is_empty() && Stats::of(t).median >= 0.5 * Stats::of(w).median)
        });
    Ok((0..n)
        .map(|i| {
            let names = methods[i].pass_names();
            let (total, passes) = if plausible {
                (&total_ts[i], &pass_ts[i])
            } else {
                (&total_wall[i], &pass_wall[i])
            };
            MethodTiming {
                variant: methods[i].variant_name(),
                dispatches: names.len() as u32,
                timing: if plausible {
                    "timestamps"
                } else {
                    "wall-clock"
                },
                total_ms: Stats::of(total),
                runs_ms: total.clone(),
                passes: names
                    .into_iter()
                    .zip(passes)
                    .map(|(name, s)| PassTiming {
                        name,
                        ms: Stats::of(s),
                    })
                    .collect(),
            }
        })
        .collect())
}
