//! One candidate's measurements joined: its objectives (drift-cancelled time, mean FLIP over
//! the views), or the failure that stopped it; and the results a sweep reports (the front,
//! the pick under an error budget, the pick under a time budget).

use crate::cache::{FailureKind, Outcome, Record, ReferenceGate};
use crate::pareto::{Point, front};
use crate::space::Candidate;
use crate::strategy::Fidelity;
use serde::Serialize;
use std::collections::BTreeMap;

/// A candidate's measurements at one fidelity, joined.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// Index into the space.
    #[serde(skip)]
    pub index: usize,
    /// `none`, `a`, `b`, `c` or `external`.
    pub method: String,
    /// Variant name.
    pub variant: String,
    /// Settings that the space varies.
    pub settings: BTreeMap<String, f32>,
    /// How carefully it was measured.
    pub fidelity: Fidelity,
    /// The failure, if any measurement failed.
    pub failure: Option<(FailureKind, String)>,
    /// Time (ms): the median ratio to the baseline in the same runs, times the baseline's
    /// median over the whole sweep, so that the machine's drift between candidates cancels.
    pub gpu_ms_median: f64,
    /// The candidate's own median time (ms), drift included.
    pub gpu_ms_raw: f64,
    /// Median ratio to the baseline, run by run (mean over the timed views).
    pub paired_ratio: f64,
    /// Mean final-colour FLIP over the views.
    pub final_flip: f64,
    /// Mean final-colour RMSE over the views.
    pub final_rmse: f64,
    /// Mean FLIP per scene.
    pub per_scene: BTreeMap<String, f64>,
    /// Every timed run (ms).
    pub runs_ms: Vec<f64>,
    /// Seconds spent building its passes.
    pub build_s: f64,
    /// The f64 reference check.
    pub reference: Option<ReferenceGate>,
    /// Views measured.
    pub views: usize,
}

impl Evaluation {
    /// Joins the records of one candidate (every view it was measured on).
    pub fn join(index: usize, c: &Candidate, fidelity: Fidelity, records: &[&Record]) -> Self {
        let mut e = Evaluation {
            index,
            method: c.method.clone(),
            variant: c.variant.clone(),
            settings: c.settings.clone(),
            fidelity,
            failure: None,
            gpu_ms_median: 0.0,
            gpu_ms_raw: 0.0,
            paired_ratio: 0.0,
            final_flip: 0.0,
            final_rmse: 0.0,
            per_scene: BTreeMap::new(),
            runs_ms: vec![],
            build_s: 0.0,
            reference: None,
            views: records.len(),
        };
        let mut scene_n: BTreeMap<String, usize> = BTreeMap::new();
        let (mut timed, mut raw, mut ratio) = (0usize, 0.0, 0.0);
        for r in records {
            match &r.outcome {
                Outcome::Failed { kind, message } => {
                    e.failure.get_or_insert((*kind, message.clone()));
                }
                Outcome::Ok {
                    flip,
                    rmse,
                    gpu_ms,
                    paired_ratio,
                    runs_ms,
                    build_s,
                    reference,
                    ..
                } => {
                    e.final_flip += flip;
                    e.final_rmse += rmse;
                    *e.per_scene.entry(r.key.scene.clone()).or_default() += flip;
                    *scene_n.entry(r.key.scene.clone()).or_default() += 1;
                    if let (Some(ms), Some(q)) = (gpu_ms, paired_ratio) {
                        timed += 1;
                        raw += ms;
                        ratio += q;
                        e.runs_ms.extend(runs_ms);
                    }
                    e.build_s += build_s;
                    if let Some(g) = reference {
                        // The worst check wins.
                        if e.reference.is_none_or(|old| !g.ok || g.rms > old.rms) {
                            e.reference = Some(*g);
                        }
                    }
                }
            }
        }
        if let Some(g) = e.reference.filter(|g| !g.ok) {
            e.failure.get_or_insert((
                FailureKind::Reference,
                format!("disagrees with its f64 reference (rms {:.2e})", g.rms),
            ));
        }
        let n = records.len().max(1) as f64;
        e.final_flip /= n;
        e.final_rmse /= n;
        for (s, v) in e.per_scene.iter_mut() {
            *v /= scene_n[s] as f64;
        }
        if timed > 0 {
            e.gpu_ms_raw = raw / timed as f64;
            e.paired_ratio = ratio / timed as f64;
        }
        e
    }

    /// Whether it ran and agrees with its reference.
    pub fn valid(&self) -> bool {
        self.failure.is_none() && self.final_flip.is_finite()
    }

    /// The objectives (time, error); infinite when invalid.
    pub fn point(&self) -> Point {
        if self.valid() {
            Point {
                time: self.gpu_ms_median,
                error: self.final_flip,
            }
        } else {
            Point {
                time: f64::INFINITY,
                error: f64::INFINITY,
            }
        }
    }

    /// Sets the drift-cancelled time from the sweep's baseline median.
    pub fn set_baseline(&mut self, baseline_ms: f64) {
        self.gpu_ms_median = self.paired_ratio * baseline_ms;
    }
}

/// The non-dominated evaluations, fastest first.
pub fn pareto<'a>(evals: &[&'a Evaluation]) -> Vec<&'a Evaluation> {
    let pts: Vec<Point> = evals.iter().map(|e| e.point()).collect();
    front(&pts).into_iter().map(|i| evals[i]).collect()
}

/// The fastest valid evaluation with FLIP at most `budget`.
pub fn fastest_within<'a>(evals: &[&'a Evaluation], budget: f64) -> Option<&'a Evaluation> {
    evals
        .iter()
        .copied()
        .filter(|e| e.valid() && e.final_flip <= budget)
        .min_by(|a, b| {
            a.gpu_ms_median
                .total_cmp(&b.gpu_ms_median)
                .then(a.final_flip.total_cmp(&b.final_flip))
        })
}

/// The most accurate valid evaluation with time at most `budget_ms`.
pub fn most_accurate_within<'a>(
    evals: &[&'a Evaluation],
    budget_ms: f64,
) -> Option<&'a Evaluation> {
    evals
        .iter()
        .copied()
        .filter(|e| e.valid() && e.gpu_ms_median <= budget_ms)
        .min_by(|a, b| {
            a.final_flip
                .total_cmp(&b.final_flip)
                .then(a.gpu_ms_median.total_cmp(&b.gpu_ms_median))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cache::Key;

    fn rec(scene: &str, flip: f64, ms: Option<f64>, gate_ok: bool) -> Record {
        Record {
            v: 1,
            key: Key {
                adapter: "a".into(),
                driver: "d".into(),
                backend: "b".into(),
                code: "c".into(),
                variant: "v".into(),
                settings: BTreeMap::new(),
                scene: scene.into(),
                scene_hash: "h".into(),
                view: "main".into(),
                width: 8,
                height: 8,
                repeats: 3,
            },
            outcome: Outcome::Ok {
                flip,
                rmse: flip,
                gpu_ms: ms,
                baseline_ms: ms.map(|m| m * 2.0),
                paired_ratio: ms.map(|_| 0.5),
                runs_ms: vec![],
                build_s: 0.0,
                reference: Some(ReferenceGate {
                    rms: 0.1,
                    ok: gate_ok,
                }),
            },
            at: 0,
        }
    }

    fn cand() -> Candidate {
        Candidate {
            method: "a".into(),
            variant: "v".into(),
            settings: BTreeMap::new(),
        }
    }

    #[test]
    fn joins_views_into_means_and_a_failed_gate_invalidates() {
        let rs = [
            rec("x", 0.1, Some(1.0), true),
            rec("y", 0.3, None, true),
            rec("y", 0.5, None, true),
        ];
        let refs: Vec<&Record> = rs.iter().collect();
        let mut e = Evaluation::join(0, &cand(), Fidelity::Full, &refs);
        assert!(e.valid());
        assert!((e.final_flip - 0.3).abs() < 1e-12);
        assert!((e.per_scene["y"] - 0.4).abs() < 1e-12);
        e.set_baseline(4.0);
        assert_eq!(e.gpu_ms_median, 2.0);
        let bad = [rec("x", 0.1, Some(1.0), false)];
        let refs: Vec<&Record> = bad.iter().collect();
        let e = Evaluation::join(0, &cand(), Fidelity::Full, &refs);
        assert!(!e.valid());
        assert_eq!(e.failure.as_ref().unwrap().0, FailureKind::Reference);
        assert!(e.point().time.is_infinite());
    }

    #[test]
    fn budgets_pick_from_the_valid() {
        let mk = |ms: f64, flip: f64| {
            let r = [rec("x", flip, Some(ms), true)];
            let refs: Vec<&Record> = r.iter().collect();
            let mut e = Evaluation::join(0, &cand(), Fidelity::Full, &refs);
            e.set_baseline(2.0 * ms / 0.5 / 2.0);
            e
        };
        let es = [mk(1.0, 0.05), mk(2.0, 0.03), mk(3.0, 0.04), mk(4.0, 0.02)];
        let refs: Vec<&Evaluation> = es.iter().collect();
        assert_eq!(pareto(&refs).len(), 3);
        assert_eq!(fastest_within(&refs, 0.035).unwrap().final_flip, 0.03);
        assert_eq!(most_accurate_within(&refs, 3.5).unwrap().final_flip, 0.03);
        assert!(fastest_within(&refs, 0.01).is_none());
    }
}
