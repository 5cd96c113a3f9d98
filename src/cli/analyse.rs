//! `deposit analyse`: a deposit measured as a run measures its own.

use anyhow::Result;

use super::args::AnalyseArgs;
use super::emit;

/// `deposit analyse PATH`: measures every deposit of `path` (the options
/// checked by the library's one check, which Python's `analyse` shares),
/// prints the reports and writes the outputs into `out` if given.
pub fn analyse(args: AnalyseArgs) -> Result<()> {
    let (path, options) = (args.path.as_path(), &args.options());
    let (out, force) = (args.out.as_deref(), args.force);
    use crate::studies::analyse::{analyse_path, report, write_outputs};
    let analysed = analyse_path(path, options)?;
    let text: String = analysed.iter().map(report).collect();
    emit(&text);
    if let Some(out) = out {
        let dir = write_outputs(out, force, &analysed, &text, args.vector)?;
        emit(&format!("written to {}\n", dir.display()));
    }
    Ok(())
}
