//! `ssdo bench sat`: sweeps SAT variants, best first.
use crate::Failure;
use clap::Args;

/// Arguments of `ssdo bench`.
#[derive(Args)]
pub struct BenchArgs {}

/// Runs a benchmark.
pub fn run(_args: &BenchArgs) -> Result<(), Failure> {
    Err(Failure::input("not yet"))
}
