//! `deposit analyse`: a deposit measured as a run measures its own.

use anyhow::Result;

use super::args::AnalyseArgs;
use super::emit;

/// `deposit analyse PATH`: checks the options, measures every deposit of
/// `path`, prints the reports and writes the outputs into `out` if given.
pub fn analyse(args: AnalyseArgs) -> Result<()> {
    let (path, options) = (args.path.as_path(), &args.options());
    let (out, force) = (args.out.as_deref(), args.force);
    use crate::studies::analyse::{analyse_path, report, write_outputs};
    let positive = |v: Option<f64>| v.is_none_or(|v| v.is_finite() && v > 0.0);
    anyhow::ensure!(
        positive(options.read.radius_um)
            && positive(options.read.pixel_um)
            && positive(options.contact_radius_um),
        "--radius-um, --pixel-um and --contact-radius-um must be positive numbers of um"
    );
    anyhow::ensure!(
        (2..=10_000).contains(&options.profile_bins),
        "--bins {}: must lie in 2..=10000",
        options.profile_bins
    );
    let analysed = analyse_path(path, options)?;
    let text: String = analysed.iter().map(report).collect();
    emit(&text);
    if let Some(out) = out {
        let dir = write_outputs(out, force, &analysed, &text)?;
        emit(&format!("written to {}\n", dir.display()));
    }
    Ok(())
}
