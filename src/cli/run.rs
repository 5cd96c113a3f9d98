//! `deposit run` and `deposit resume`: a scene run (or taken up) with a
//! progress bar, and its summary printed.

use std::path::Path;

use anyhow::{Context, Result};

use super::args::{LimitArgs, OutputArgs, RunArgs};
use super::{emit, load};
use crate::io::progress::Progress;
use crate::io::report::plural;
use crate::run::control::Interrupted;
use crate::run::repeats::{resume_folder, start_in_folder};
use crate::scene::{TrajectoryFormat, TrajectorySpec, ValidScene, apply_overrides, disable};

/// The scene of `deposit run`, with every command-line change applied and
/// validated: `--repeats` and `--seed`, `--set`, then the other options,
/// each a new scene whose lab forms are resolved again (so that
/// `time_step_s: Auto` follows `--without diffusion`).
pub fn scene_from_args(args: &RunArgs) -> Result<ValidScene> {
    let mut loaded = load(args.scene.as_ref())?;
    if args.repeats.is_some() || args.seed.is_some() {
        loaded = loaded
            .with(|scene| {
                scene.repeats = args.repeats.unwrap_or(scene.repeats);
                scene.seed = args.seed.unwrap_or(scene.seed);
            })
            .context("after command-line overrides")?;
    }
    apply_overrides(&mut loaded, &args.set)?;
    let changed = loaded
        .with(|scene| {
            if let Some(every_ticks) = args.trajectory_every {
                let formats = scene
                    .outputs
                    .trajectory
                    .take()
                    .map(|t| t.formats)
                    .unwrap_or_else(TrajectoryFormat::both);
                scene.outputs.trajectory = Some(TrajectorySpec {
                    every_ticks,
                    formats,
                });
            }
            if let Some(frames) = args.animate {
                scene.outputs.animation_frames = Some(frames);
            }
            for effect in &args.without {
                disable(scene, (*effect).into());
            }
        })
        .context("after command-line overrides")?;
    Ok(changed)
}

/// `deposit run [SCENE]` (and the bare `deposit`): runs the scene, or takes
/// up its stopped run with `--resume`, and prints the summary.
pub fn run_command(args: RunArgs) -> Result<()> {
    let loaded = scene_from_args(&args)?;
    // The signal handlers first: under MPI a signal may come at any time.
    let control = args.limits.control()?;
    // Under an MPI launcher: one rank of several (rank 0 writes).
    match crate::run::ranks::start(&loaded)? {
        None => run_loaded(&args, &loaded, control),
        Some(life) => {
            let result = match life.rank() {
                0 => crate::run::ranks::lead(run_loaded(&args, &loaded, control)),
                _ => crate::run::ranks::follow(&loaded, args.output.threads(), &control),
            };
            life.finish(result)
        }
    }
}

/// [`run_command`] of a loaded scene under `control`.
fn run_loaded(
    args: &RunArgs,
    loaded: &ValidScene,
    control: crate::run::control::RunControl,
) -> Result<()> {
    use crate::run::launch::{Launch, Start};
    let scene = loaded;
    let target = args.output.target(&scene.name);
    let threads = args.output.threads();
    let launch = Launch {
        scene,
        target: &target,
        threads,
        force: args.output.force,
        resume: args.resume,
        control: &control,
    };
    if let Start::Resumed(dir) = launch.plan()? {
        return resume_under(&dir, &args.limits, args.output.threads, control);
    }
    for note in launch.notes() {
        eprintln!("{note}");
    }
    let bar = run_progress(scene, threads, args.limits.progress_every);
    let (dir, ensemble) = start_in_folder(
        scene,
        threads,
        &target,
        args.output.force,
        &control,
        &|ticks: u64| bar.add(ticks),
    )
    .map_err(|e| match e.downcast_ref::<Interrupted>() {
        Some(_) => e,
        None => e.context(format!("scene {}", loaded.origin())),
    })?;
    bar.finish();
    emit(&crate::io::report::run_summary(
        loaded.origin(),
        &ensemble.summary,
        &dir,
    ));
    Ok(())
}

/// The progress bar of a run of `scene` on up to `threads` threads: every
/// tick of every repeat, labelled with the repeats and the threads used.
fn run_progress(scene: &ValidScene, threads: usize, every: std::time::Duration) -> Progress {
    let total = scene.derived().total_ticks * scene.repeats as u64;
    // The threads the run will use: no more than its repeats and domains.
    let used = crate::run::preflight::Preflight::of(scene).threads(threads);
    Progress::new(
        total,
        format!(
            "{}: {} on {}",
            scene.name,
            plural(scene.repeats as usize, "repeat"),
            plural(used, "thread")
        ),
        every,
        false,
    )
}

/// `deposit resume DIR`: takes up the stopped run in `dir` and prints the
/// summary. Under an MPI launcher, rank 0 reads the folder and sends the
/// scene and the checkpoints to the other ranks, whatever their number
/// when the run stopped.
pub fn resume_command(dir: &Path, limits: &LimitArgs, threads: Option<usize>) -> Result<()> {
    use crate::run::ranks;
    let control = limits.control()?;
    let Some(life) = ranks::join()? else {
        return resume_under(dir, limits, threads, control);
    };
    let part = || -> Result<()> {
        let read = || crate::run::repeats::stopped_run_scene(dir);
        let Some(scene) = ranks::shared_scene(&life, read)? else {
            return Ok(()); // rank 0 says why
        };
        ranks::check_layout(&scene, life.size())?;
        match life.rank() {
            0 => ranks::lead(resume_under(dir, limits, threads, control)),
            _ => ranks::follow(&scene, threads_or_all(threads), &control),
        }
    };
    let result = part();
    life.finish(result)
}

/// The worker threads of `--threads` (all cores when not given).
fn threads_or_all(threads: Option<usize>) -> usize {
    OutputArgs {
        threads,
        ..OutputArgs::default()
    }
    .threads()
}

/// [`resume_command`] in one process (or on rank 0) under `control`.
fn resume_under(
    dir: &Path,
    limits: &LimitArgs,
    threads: Option<usize>,
    control: crate::run::control::RunControl,
) -> Result<()> {
    let threads = threads_or_all(threads);
    let scene = crate::run::repeats::stopped_run_scene(dir)?;
    let total = scene.derived().total_ticks * scene.repeats as u64;
    let bar = Progress::new(
        total,
        format!(
            "{}: resumed on {}",
            scene.name,
            plural(
                crate::run::preflight::Preflight::of(&scene).threads(threads),
                "thread"
            )
        ),
        limits.progress_every,
        true,
    );
    let progress = |ticks: u64| bar.add(ticks);
    let (out, ensemble) = resume_folder(dir, threads, &control, &progress)?;
    bar.finish();
    emit(&crate::io::report::run_summary(
        &dir.display().to_string(),
        &ensemble.summary,
        &out,
    ));
    Ok(())
}
