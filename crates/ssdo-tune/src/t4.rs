//! Export to T4, the tuning-results format Kernel Tuner reads and writes, so a sweep's
//! results load in its tools. Time goes in `times.runtimes` (ms) and `measurements`; the
//! error against the truth is a second measurement and objective; a variant the device
//! refuses is a `constraints` result, a failed build `compile`, a failed run `runtime`, a
//! reference mismatch `correctness`.

use crate::cache::FailureKind;
use crate::evaluation::Evaluation;
use crate::space::Refused;
use serde_json::{Value, json};

/// The T4 schema version written.
pub const SCHEMA_VERSION: &str = "1.0.0";

/// The T4 schema this module's output is tested against.
pub const SCHEMA: &str = include_str!("../schema/t4-results.schema.json");

/// What the document says about the run.
pub struct Meta<'a> {
    /// Adapter name.
    pub adapter: &'a str,
    /// Driver.
    pub driver: &'a str,
    /// Backend.
    pub backend: &'a str,
    /// Strategy name.
    pub strategy: &'a str,
    /// Scenes swept.
    pub scenes: &'a [String],
    /// Image size.
    pub size: (u32, u32),
}

/// The T4 document of `evals` and the `refused` variants.
pub fn export(evals: &[&Evaluation], refused: &[Refused], meta: &Meta) -> Value {
    let mut results: Vec<Value> = evals.iter().map(|e| result(e, meta)).collect();
    results.extend(refused.iter().map(|r| {
        json!({
            "configuration": { "variant": r.variant, "refused": r.reason },
            "times": times(0.0, &[], 0.0),
            "invalidity": "constraints",
            "correctness": 0,
            "objectives": ["time", "final_flip"],
        })
    }));
    json!({
        "schema_version": SCHEMA_VERSION,
        "metadata": {
            "timeunit": "milliseconds",
            "tool": "ssdo tune",
            "tool_version": env!("CARGO_PKG_VERSION"),
            "adapter": meta.adapter,
            "driver": meta.driver,
            "backend": meta.backend,
            "strategy": meta.strategy,
            "scenes": meta.scenes,
            "problem_size": [meta.size.0, meta.size.1],
        },
        "results": results,
    })
}

fn times(compile_s: f64, runs: &[f64], validation_s: f64) -> Value {
    json!({
        "compilation_time": compile_s * 1e3,
        "runtimes": runs,
        "framework": 0.0,
        "search_algorithm": 0.0,
        "validation": validation_s * 1e3,
    })
}

fn result(e: &Evaluation, _meta: &Meta) -> Value {
    let mut configuration = serde_json::Map::new();
    configuration.insert("method".into(), json!(e.method));
    configuration.insert("variant".into(), json!(e.variant));
    for (k, v) in &e.settings {
        configuration.insert(k.clone(), json!(v));
    }
    let invalidity = match &e.failure {
        None => "correct",
        Some((FailureKind::Build | FailureKind::Validation, _)) => "compile",
        Some((FailureKind::Run, _)) => "runtime",
        Some((FailureKind::Timeout, _)) => "timeout",
        Some((FailureKind::Reference, _)) => "correctness",
    };
    let mut measurements = vec![];
    if e.valid() {
        measurements.push(json!({"name": "time", "value": e.gpu_ms_median, "unit": "ms"}));
        measurements.push(json!({"name": "gpu_ms_raw", "value": e.gpu_ms_raw, "unit": "ms"}));
        measurements.push(json!({"name": "final_flip", "value": e.final_flip, "unit": ""}));
        measurements.push(json!({"name": "final_rmse", "value": e.final_rmse, "unit": ""}));
    }
    if let Some(g) = e.reference {
        measurements.push(json!({"name": "reference_rms", "value": g.rms, "unit": ""}));
    }
    json!({
        "configuration": configuration,
        "times": times(e.build_s, &e.runs_ms, 0.0),
        "invalidity": invalidity,
        "correctness": if e.valid() { 1 } else { 0 },
        "objectives": ["time", "final_flip"],
        "measurements": measurements,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cache::{Key, Outcome, Record, ReferenceGate};
    use crate::space::Candidate;
    use crate::strategy::Fidelity;
    use std::collections::BTreeMap;

    fn eval(outcome: Outcome) -> Evaluation {
        let r = Record {
            v: 1,
            key: Key {
                adapter: "a".into(),
                driver: "d".into(),
                backend: "vulkan".into(),
                code: "c".into(),
                variant: "ssdo-c-k3-m0-noedge".into(),
                settings: BTreeMap::new(),
                scene: "cornell".into(),
                scene_hash: "h".into(),
                view: "main".into(),
                width: 8,
                height: 8,
                repeats: 2,
            },
            outcome,
            at: 0,
        };
        let c = Candidate {
            method: "c".into(),
            variant: "ssdo-c-k3-m0-noedge".into(),
            settings: BTreeMap::from([("radius_scale".into(), 0.5)]),
        };
        Evaluation::join(0, &c, Fidelity::Full, &[&r])
    }

    #[test]
    fn export_validates_against_the_t4_schema_and_the_schema_has_teeth() {
        let ok = eval(Outcome::Ok {
            flip: 0.05,
            rmse: 0.02,
            gpu_ms: Some(1.5),
            baseline_ms: Some(3.0),
            paired_ratio: Some(0.5),
            runs_ms: vec![1.4, 1.5, 1.6],
            build_s: 0.2,
            reference: Some(ReferenceGate {
                rms: 1e-4,
                ok: true,
            }),
        });
        let bad_ref = eval(Outcome::Ok {
            flip: 0.05,
            rmse: 0.02,
            gpu_ms: None,
            baseline_ms: None,
            paired_ratio: None,
            runs_ms: vec![],
            build_s: 0.0,
            reference: Some(ReferenceGate {
                rms: 0.5,
                ok: false,
            }),
        });
        let failed = eval(Outcome::Failed {
            kind: crate::cache::FailureKind::Build,
            message: "no".into(),
        });
        let refused = [Refused {
            variant: "ssdo-b-x".into(),
            reason: "workgroup storage 40000 bytes > 32768".into(),
        }];
        let doc = export(
            &[&ok, &bad_ref, &failed],
            &refused,
            &Meta {
                adapter: "llvmpipe",
                driver: "mesa",
                backend: "vulkan",
                strategy: "exhaustive",
                scenes: &["cornell".into()],
                size: (8, 8),
            },
        );
        let schema: Value = serde_json::from_str(SCHEMA).unwrap();
        let v = jsonschema::validator_for(&schema).unwrap();
        let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{errors:?}");
        let kinds: Vec<&str> = doc["results"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["invalidity"].as_str().unwrap())
            .collect();
        assert_eq!(kinds, ["correct", "correctness", "compile", "constraints"]);
        // A result without `invalidity`, or with a kind T4 does not know, is refused.
        let mut broken = doc.clone();
        broken["results"][0]
            .as_object_mut()
            .unwrap()
            .remove("invalidity");
        assert!(!v.is_valid(&broken));
        let mut broken = doc.clone();
        broken["results"][1]["invalidity"] = json!("slow");
        assert!(!v.is_valid(&broken));
    }
}
