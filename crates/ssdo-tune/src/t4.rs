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
