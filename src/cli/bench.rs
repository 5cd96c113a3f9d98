//! `deposit bench`: the benchmark report, printed and optionally written into BENCHMARKS.md.

use std::path::PathBuf;

use anyhow::Result;

use super::emit;

/// `deposit bench`: runs the benchmark, prints it, writes it into `write`.
pub fn bench(options: crate::studies::bench::BenchOptions, write: Option<PathBuf>) -> Result<()> {
    let report = crate::studies::bench::run(options)?;
    emit(&report);
    if let Some(path) = write {
        crate::studies::bench::write_into_document(&path, &report)?;
    }
    Ok(())
}
