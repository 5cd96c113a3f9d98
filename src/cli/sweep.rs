//! `deposit sweep` and `deposit collect`: a parameter sweep run locally or
//! written as a row project, and its points merged.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::args::{LimitArgs, OutputArgs};
use super::emit;

/// `deposit sweep FILE`: the sweep run locally, or written as a row project
/// (`--workspace`).
pub fn run_sweep(
    path: PathBuf,
    output: &OutputArgs,
    workspace: Option<PathBuf>,
    set: &[String],
    resume: bool,
    limits: &LimitArgs,
) -> Result<()> {
    use crate::studies::sweep::{LocalSweep, load_with, run_local, write_workspace};
    let loaded = load_with(&path, set)?;
    let count = loaded.points.len();
    if let Some(dir) = workspace {
        let exe = std::env::current_exe()?;
        write_workspace(&loaded, &dir, &exe)?;
        emit(&format!(
            "wrote a row project with {count} points to {}: `cd {} && row submit` runs them on the cluster, `deposit collect {}` merges them\n",
            dir.display(),
            dir.display(),
            dir.display()
        ));
        return Ok(());
    }
    // A resumed sweep without --out is the one in runs/<name> itself.
    let out = match (&output.out, resume) {
        (None, true) => Path::new("runs").join(&loaded.sweep.name),
        _ => output.target(&loaded.sweep.name),
    };
    let control = limits.control()?;
    let options = LocalSweep {
        out: &out,
        threads: output.threads(),
        force: output.force,
        resume,
        control: &control,
        progress_every: limits.progress_every,
    };
    let dir = run_local(&loaded, &options)?;
    emit(&format!(
        "sweep of {count} points written to {} (sweep.csv, sweep.png)\n",
        dir.display()
    ));
    Ok(())
}
