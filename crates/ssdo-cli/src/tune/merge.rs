//! `ssdo tune merge`: joins the caches of several sweeps.

use crate::failure::Failure;
use std::path::{Path, PathBuf};

/// Runs `ssdo tune merge`.
pub fn run(inputs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let (report, warnings) = ssdo_tune::cache::merge(inputs, out).map_err(|e| Failure {
        code: 1,
        message: e.to_string(),
    })?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "merged {} caches into {}: {} measurements ({} repeated keys dropped)",
        inputs.len(),
        out.display(),
        report.records,
        report.duplicates
    );
    for (adapter, n) in &report.per_adapter {
        println!("  {n:>6}  {adapter}");
    }
    Ok(())
}
