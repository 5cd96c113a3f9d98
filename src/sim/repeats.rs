//! All repeats of a scene, in parallel: each repeat is sequential and owns its
//! world and random stream, so the results do not depend on the thread count.

use std::path::{Path, PathBuf};

use anyhow::Result;
use std::time::Instant;

use crate::analysis::ensemble::{Ensemble, Performance, aggregate};
use crate::analysis::repeat::RepeatOutput;
use crate::io::outputs::write_outputs;
use crate::io::run_folder::{FolderKind, RunFolder};
use crate::scene::{Scene, derive};
use crate::sim::preflight::{Preflight, available_memory_bytes};
use crate::sim::run::run_repeat;

/// Runs every repeat of `scene` on a pool of `threads` threads. Returns the
/// repeats in order and the timing.
pub fn run_scene(
    scene: &Scene,
    threads: usize,
    trajectory_dir: Option<&Path>,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<(Vec<RepeatOutput>, Performance)> {
    use rayon::prelude::*;
    let started = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let repeats: anyhow::Result<Vec<RepeatOutput>> = pool.install(|| {
        (0..scene.repeats)
            .into_par_iter()
            .map(|k| run_repeat(scene, k, trajectory_dir, progress))
            .collect()
    });
    let repeats = repeats?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let particle_steps =
        scene.particles.count as f64 * derive(scene).total_ticks as f64 * scene.repeats as f64;
    let performance = Performance {
        wall_time_s,
        threads,
        particle_steps,
        particle_steps_per_second: particle_steps / wall_time_s,
    };
    Ok((repeats, performance))
}

/// Runs every repeat of `scene` and writes the outputs to `target` atomically.
/// Refuses an occupied `target` (unless `force`) before running anything.
pub fn run_to_folder(
    scene: &Scene,
    threads: usize,
    target: &Path,
    force: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    // Refuse what cannot fit before touching anything.
    let preflight = Preflight::of(scene);
    let threads = preflight.threads(threads);
    if let Some(available) = available_memory_bytes() {
        preflight
            .fits(threads, available)
            .map_err(|e| anyhow::anyhow!("scene `{}`: {e}", scene.name))?;
    }
    // The folder is created first so that trajectories can stream into it; it
    // only gets its final name once everything is written.
    let folder = RunFolder::create(target, force, FolderKind::Run)?;
    let result = run_scene(scene, threads, Some(folder.partial_dir()), progress).and_then(
        |(repeats, performance)| {
            let ensemble = aggregate(scene, &repeats, performance);
            write_outputs(&folder, scene, &repeats, &ensemble).map(|_| ensemble)
        },
    );
    match result {
        Ok(ensemble) => Ok((folder.commit()?, ensemble)),
        Err(e) => {
            folder.abandon();
            Err(e)
        }
    }
}
