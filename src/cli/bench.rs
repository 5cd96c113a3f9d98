//! `deposit bench`: the benchmark report, printed and optionally written into BENCHMARKS.md.

use anyhow::Result;

use super::args::BenchArgs;
use super::emit;

/// `deposit bench`: runs the benchmark, prints it, writes it into `write`.
pub fn bench(args: BenchArgs) -> Result<()> {
    let report = crate::studies::bench::run(args.options())?;
    emit(&report);
    if let Some(path) = args.write {
        crate::studies::bench::write_into_document(&path, &report)?;
    }
    Ok(())
}
