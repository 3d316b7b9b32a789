//! Throughput benchmarks.
use anyhow::Result;
use std::path::Path;

/// Runs the throughput benchmark.
pub fn run_bench(_out: &Path, _steps: u64) -> Result<()> {
    anyhow::bail!("not yet")
}
