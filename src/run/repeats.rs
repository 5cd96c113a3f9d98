//! All repeats of a scene, in parallel: each repeat is sequential and owns its
//! world and random stream, so the results do not depend on the thread count.
//! In a run folder, each finished repeat is saved as it finishes and each
//! repeat in progress is checkpointed when the run control asks, so that a
//! stopped or crashed run is taken up again by [`resume_folder`].

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::analysis::ensemble::{Ensemble, Performance, aggregate};
use crate::analysis::repeat::RepeatOutput;
use crate::io::folder_lock::{Acquired, FolderLock};
use crate::io::outputs::write_outputs;
use crate::io::run_folder::{FolderKind, RunFolder};
use crate::run::checkpoint_files::{self as checkpoint, RepeatWord, checkpoint_dir, tell_ranks};
use crate::run::control::{Interrupted, RunControl};
use crate::run::preflight::{Preflight, available_memory_bytes};
use crate::run::repeat::{RepeatResult, repeat_to_end};
use crate::scene::{ValidScene, parse_scene, to_ron};

/// Runs every repeat of `scene` on a pool of `threads` threads, with no run
/// folder. Returns the repeats in order and the timing.
pub fn repeats_in_memory(
    scene: &ValidScene,
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<RepeatOutput>, Performance)> {
    let (results, performance) =
        every_repeat(scene, threads, None, &RunControl::default(), progress)?;
    let repeats = results
        .into_iter()
        .map(|r| match r {
            RepeatResult::Finished(output) => *output,
            RepeatResult::Stopped => unreachable!("no folder: nothing stops early"),
        })
        .collect();
    Ok((repeats, performance))
}

/// Every repeat of `scene`, each taken from the run folder `folder` when it
/// finished there before, resumed from its checkpoint when it has one, or
/// run from the start.
fn every_repeat(
    scene: &ValidScene,
    threads: usize,
    folder: Option<&Path>,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<RepeatResult>, Performance)> {
    let started = Instant::now();
    // Over MPI ranks every repeat uses all the ranks: one after another.
    let over_ranks = crate::engine::domains::ranks::process().is_some();
    let total_ticks = scene.derived().total_ticks;
    let one = |k: u32| -> Result<RepeatResult> {
        match folder {
            None => repeat_to_end(scene, k, None, control, progress),
            Some(dir) => repeat_in_folder(scene, k, dir, control, progress),
        }
    };
    let resumed = folder.is_some_and(|dir| {
        (0..scene.repeats).any(|k| {
            checkpoint::done_path(dir, k).exists() || checkpoint::state_path(dir, k).exists()
        })
    });
    let at_once = if over_ranks { 1 } else { threads };
    let results = repeats_side_by_side(scene.repeats, threads, at_once, &one)?;
    let process_wall_time_s = started.elapsed().as_secs_f64();
    let (earlier_s, earlier_processes) = folder.map_or((0.0, 0), earlier_wall_time);
    let wall_time_s = earlier_s + process_wall_time_s;
    let particle_steps =
        scene.particles.total_count() as f64 * total_ticks as f64 * scene.repeats as f64;
    let performance = Performance {
        wall_time_s,
        process_wall_time_s,
        processes: earlier_processes + 1,
        threads,
        particle_steps,
        particle_steps_per_second: particle_steps / wall_time_s,
        checkpoints_written: control
            .checkpoints_written
            .load(std::sync::atomic::Ordering::Relaxed),
        resumed,
    };
    Ok((results, performance))
}

/// `one(k)` for every repeat `k` in `0..count`, up to `at_once` of them
/// side by side and no more than `threads` (in order,
/// `side_by_side_in_order`), each in a rayon pool of its own share of the
/// `threads`, whose size its world's crew takes: repeats side by side do
/// not each spin a crew of every thread. How `deposit run` shares out its
/// threads, and what `deposit bench` times.
pub fn repeats_side_by_side<T: Send>(
    count: u32,
    threads: usize,
    at_once: usize,
    one: &(dyn Fn(u32) -> Result<T> + Sync),
) -> Result<Vec<T>> {
    let threads = threads.max(1);
    let side_by_side = (count as usize).clamp(1, at_once.clamp(1, threads));
    let share = (threads / side_by_side).max(1);
    let in_own_pool = |k: u32| -> Result<T> {
        let own = rayon::ThreadPoolBuilder::new().num_threads(share).build()?;
        own.install(|| one(k))
    };
    side_by_side_in_order(count, side_by_side, &in_own_pool)
}

/// `one(k)` for every `k` in `0..count`, on `threads` threads, each taking
/// the next `k` not yet taken; once one fails no other starts (the first
/// failure by `k` is the result). Plain threads, not a rayon pool: a
/// rayon worker waiting in another pool's `install` runs its own pool's
/// jobs meanwhile, so more repeats would run at once than `threads`, and
/// on one thread a repeat after a failed one would still start.
fn side_by_side_in_order<T: Send>(
    count: u32,
    threads: usize,
    one: &(dyn Fn(u32) -> Result<T> + Sync),
) -> Result<Vec<T>> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
    let next = AtomicU32::new(0);
    let failed = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<T>>>> = (0..count).map(|_| Mutex::new(None)).collect();
    let work = || {
        while !failed.load(Ordering::SeqCst) {
            let k = next.fetch_add(1, Ordering::SeqCst);
            if k >= count {
                return;
            }
            let result = one(k);
            failed.fetch_or(result.is_err(), Ordering::SeqCst);
            *slots[k as usize].lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..threads {
            scope.spawn(work);
        }
        work();
    });
    let mut results = Vec::with_capacity(count as usize);
    for slot in slots {
        match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Some(Ok(result)) => results.push(result),
            Some(Err(e)) => return Err(e),
            None => unreachable!("repeats are taken in order: one not started follows a failure"),
        }
    }
    Ok(results)
}

/// Repeat `k` of `scene` in the run folder `dir`: taken from it when it
/// finished there before, resumed from its checkpoint when it has one, or
/// run from the start. Over MPI ranks, rank 0 tells the others which
/// ([`tell_ranks`]), before any of them starts.
fn repeat_in_folder(
    scene: &ValidScene,
    k: u32,
    dir: &Path,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RepeatResult> {
    if checkpoint::done_path(dir, k).exists() {
        let output = checkpoint::load_done(dir, scene, k)?;
        tell_ranks(RepeatWord::Done);
        progress(scene.derived().total_ticks);
        return Ok(RepeatResult::Finished(Box::new(output)));
    }
    let state = checkpoint::state_path(dir, k);
    let started = state.exists();
    match started {
        true => tell_ranks(RepeatWord::From(checkpoint::raw(&state, scene)?)),
        false => tell_ranks(RepeatWord::Fresh),
    }
    // Over MPI ranks, the other ranks decide here too.
    if !started && control.decide(0, Instant::now()).stop {
        return Ok(RepeatResult::Stopped);
    }
    repeat_to_end(scene, k, Some(dir), control, progress)
}

/// Runs every repeat of `scene` and writes the outputs to `target` atomically.
/// Refuses an occupied `target` (unless `force`) before running anything.
pub fn run_to_folder(
    scene: &ValidScene,
    threads: usize,
    target: &Path,
    force: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    start_in_folder(
        scene,
        threads,
        target,
        force,
        &RunControl::default(),
        progress,
    )
}

/// [`run_to_folder`] under `control`: a run it stops returns an
/// [`Interrupted`] error, and its temporary folder is kept for `deposit resume`.
pub fn start_in_folder(
    scene: &ValidScene,
    threads: usize,
    target: &Path,
    force: bool,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    let threads = preflight(scene, threads)?;
    // The folder is created first so that trajectories can stream into it; it
    // only gets its final name once everything is written.
    let folder = RunFolder::create(target, force, FolderKind::Run)?;
    let setup = || -> Result<()> {
        let dir = checkpoint_dir(folder.partial_dir());
        fs::create_dir(&dir)?;
        // The owner first: the scene makes the folder a stopped run that
        // others look for, and they must find it locked and named.
        folder.record_owner()?;
        fs::write(dir.join("scene.ron"), to_ron(scene))?;
        fs::write(dir.join("target"), target_record(folder.target(), force))?;
        Ok(())
    };
    setup().with_context(|| format!("cannot prepare {}", folder.partial_dir().display()))?;
    finish_in_folder(folder, scene, threads, control, progress)
}

/// Takes up the run whose temporary folder is `dir` (left by a stopped or
/// crashed `deposit run`): finished repeats are kept, checkpointed ones go on
/// from their checkpoint, and the outputs go where the run was to put them.
///
/// Only one process at a time works in a folder: another one's live run or
/// resume is refused by name, or waited for when `control.wait_for_folder`
/// (then, if that process finished the run, [`AlreadyFinished`]).
pub fn resume_folder(
    dir: &Path,
    threads: usize,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    let lock = match FolderLock::acquire(dir, control.wait_for_folder)? {
        Acquired::Locked(lock) => lock,
        Acquired::Gone => {
            return Err(AlreadyFinished {
                folder: dir.to_path_buf(),
                why: None,
            }
            .into());
        }
    };
    let scene = stopped_run_scene(dir)?;
    let checkpoints = checkpoint_dir(dir);
    let record = crate::scene::text::read_text_file(&checkpoints.join("target"))
        .map_err(|why| anyhow::anyhow!("cannot read {}/target: {why}", checkpoints.display()))?;
    let (target, force) = parse_target_record(&record)
        .with_context(|| format!("{}/target is damaged", checkpoints.display()))?;
    let threads = preflight(&scene, threads)?;
    let folder = RunFolder::adopt(lock, &target, force, FolderKind::Run)?;
    finish_in_folder(folder, &scene, threads, control, progress)
}

/// The scene of the stopped run whose temporary folder is `dir`.
pub fn stopped_run_scene(dir: &Path) -> Result<ValidScene> {
    let checkpoints = checkpoint_dir(dir);
    let scene_path = checkpoints.join("scene.ron");
    if !scene_path.is_file() {
        if let Some(finished) = AlreadyFinished::in_place_of(dir) {
            return Err(finished.into());
        }
        bail!(
            "{} is not a stopped run: it has no {}/scene.ron (a stopped or crashed run leaves a folder `.<name>.partial-<pid>` beside its target)",
            dir.display(),
            checkpoint::CHECKPOINT_DIR
        );
    }
    let text = crate::scene::text::read_text_file(&scene_path)
        .map_err(|why| anyhow::anyhow!("cannot read {}: {why}", scene_path.display()))?;
    Ok(parse_scene(&text, &scene_path.display().to_string())?)
}

/// Refuses what cannot fit before touching anything; the threads to use.
fn preflight(scene: &ValidScene, threads: usize) -> Result<usize> {
    let preflight = Preflight::of(scene);
    let threads = preflight.threads(threads);
    if let Some(available) = available_memory_bytes() {
        preflight
            .fits(threads, available)
            .map_err(|e| anyhow::anyhow!("scene `{}`: {e}", scene.name))?;
    }
    Ok(threads)
}

/// Runs (or takes up) the repeats in `folder`, then writes the outputs and
/// moves the folder into place; keeps the folder when the run stops early or
/// fails with repeats worth keeping.
fn finish_in_folder(
    folder: RunFolder,
    scene: &ValidScene,
    threads: usize,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    let dir = folder.partial_dir().to_path_buf();
    // This process is a part of the run: a resume after a rebuild says so.
    crate::io::provenance::record_part_and_warn(&checkpoint_dir(&dir));
    let result = every_repeat(scene, threads, Some(&dir), control, progress);
    let (results, performance) = match result {
        Ok(r) => r,
        Err(e) => return Err(keep_if_worth_it(folder, e)),
    };
    let finished = results
        .iter()
        .filter(|r| matches!(r, RepeatResult::Finished(_)))
        .count() as u32;
    if finished < scene.repeats {
        record_wall_time(&dir, &performance);
        folder.keep();
        return Err(Interrupted {
            folder: dir,
            finished: (finished, scene.repeats),
        }
        .into());
    }
    let repeats: Vec<RepeatOutput> = results
        .into_iter()
        .filter_map(|r| match r {
            RepeatResult::Finished(output) => Some(*output),
            RepeatResult::Stopped => None,
        })
        .collect();
    let ensemble = aggregate(scene, &repeats, performance);
    if let Err(e) = write_outputs(&folder, scene, &repeats, &ensemble) {
        return Err(keep_if_worth_it(folder, e));
    }
    // The checkpoints stay until the outputs are in place: if the move fails,
    // the folder is kept whole and `deposit resume` moves it once the cause
    // is fixed.
    let out = folder.commit().map_err(|e| {
        anyhow::anyhow!(
            "{e:#}; after fixing the cause, `deposit resume {}` moves them into place",
            dir.display()
        )
    })?;
    let checkpoints = checkpoint_dir(&out);
    if let Err(e) = fs::remove_dir_all(&checkpoints) {
        eprintln!(
            "warning: the outputs are complete in {}, but its {} folder could not be removed: {e}",
            out.display(),
            checkpoint::CHECKPOINT_DIR
        );
    }
    Ok((out, ensemble))
}

/// A resume with nothing left to do: the process it waited for finished the
/// run meanwhile, or the run had finished before (exit status 0, so that a
/// job script resubmitted after success does not report a failure).
#[derive(Debug)]
pub struct AlreadyFinished {
    /// The temporary folder, now moved into place by the other process; or
    /// the finished run folder.
    pub folder: PathBuf,
    /// Why there is nothing to do, when it is not that the process waited
    /// for finished the run.
    pub why: Option<String>,
}

impl AlreadyFinished {
    /// When `dir`, given as a stopped run, is a finished run folder, or is
    /// gone and the target its name points to (`.<name>.partial-<pid>`
    /// beside `<name>`) holds a finished run.
    pub fn in_place_of(dir: &Path) -> Option<Self> {
        if is_finished_run(dir) {
            return Some(Self {
                folder: dir.to_path_buf(),
                why: Some(format!(
                    "{} holds a finished run (no stopped run is left in it)",
                    dir.display()
                )),
            });
        }
        let name = dir.file_name()?.to_str()?;
        let (target_name, pid) = name.strip_prefix('.')?.rsplit_once(".partial-")?;
        let target = dir.with_file_name(target_name);
        let gone = fs::symlink_metadata(dir).is_err();
        (gone && pid.parse::<u32>().is_ok() && is_finished_run(&target)).then(|| Self {
            folder: target.clone(),
            why: Some(format!(
                "{} is gone, and its target {} holds a finished run (a stopped run moves its outputs there when it finishes)",
                dir.display(),
                target.display()
            )),
        })
    }
}

/// Whether `dir` is a finished run folder: a run's signature files, no
/// checkpoint.
pub fn is_finished_run(dir: &Path) -> bool {
    FolderKind::Run.is_earlier_output(dir) && !checkpoint_dir(dir).exists()
}

impl std::fmt::Display for AlreadyFinished {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.why {
            Some(why) => write!(f, "nothing to do: {why}"),
            None => write!(
                f,
                "nothing to resume: the process working in {} finished the run while this one waited, and moved its outputs into place",
                self.folder.display()
            ),
        }
    }
}

impl std::error::Error for AlreadyFinished {}

/// After a failure: keeps the temporary folder when it holds finished
/// repeats or checkpoints (and says so), removes it otherwise.
fn keep_if_worth_it(folder: RunFolder, error: anyhow::Error) -> anyhow::Error {
    let dir = folder.partial_dir().to_path_buf();
    let saved = fs::read_dir(checkpoint_dir(&dir))
        .map(|entries| {
            entries.flatten().any(|e| {
                let name = e.file_name();
                let name = name.to_string_lossy();
                name.ends_with(".done") || name.ends_with(".state")
            })
        })
        .unwrap_or(false);
    if saved {
        folder.keep();
        error.context(format!(
            "the finished repeats and checkpoints are kept in {}; after fixing the cause, `deposit resume {}` goes on",
            dir.display(),
            dir.display()
        ))
    } else {
        folder.abandon();
        error
    }
}

/// The file in `checkpoint/` that carries the wall time of the processes
/// that stopped before: seconds, then the number of processes.
const WALL_TIME_FILE: &str = "wall_time";

/// The wall time and count of the processes that worked on the run in
/// `dir` before this one (0 and 0 for a fresh run, or an unreadable record).
fn earlier_wall_time(dir: &Path) -> (f64, u32) {
    let path = checkpoint_dir(dir).join(WALL_TIME_FILE);
    let text = crate::scene::text::read_text_file(&path).unwrap_or_default();
    let mut words = text.split_whitespace();
    let seconds = words.next().and_then(|w| w.parse::<f64>().ok());
    let processes = words.next().and_then(|w| w.parse::<u32>().ok());
    match (seconds, processes) {
        (Some(s), Some(n)) if s.is_finite() && s >= 0.0 => (s, n),
        _ => (0.0, 0),
    }
}

/// Records the wall time of the processes so far, this one's included, for
/// the one that takes the run up (a failure to write it loses only timing).
fn record_wall_time(dir: &Path, performance: &Performance) {
    let path = checkpoint_dir(dir).join(WALL_TIME_FILE);
    let text = format!("{} {}\n", performance.wall_time_s, performance.processes);
    if let Err(e) = fs::write(&path, text) {
        eprintln!("warning: cannot write {}: {e}", path.display());
    }
}

/// The `checkpoint/target` file: the target's path, then whether `--force` was given.
fn target_record(target: &Path, force: bool) -> String {
    format!(
        "{}\n{}\n",
        target.display(),
        if force { "force" } else { "no-force" }
    )
}

fn parse_target_record(text: &str) -> Result<(PathBuf, bool)> {
    let mut lines = text.lines();
    let target = lines
        .next()
        .filter(|l| !l.is_empty())
        .context("no target path")?;
    let force = match lines.next() {
        Some("force") => true,
        Some("no-force") => false,
        other => bail!("expected `force` or `no-force` on line 2, found {other:?}"),
    };
    Ok((PathBuf::from(target), force))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The pool size each of `count` repeats saw, and the most that ran at
    /// once.
    fn shared_out(count: u32, threads: usize, at_once: usize) -> (Vec<usize>, usize) {
        let (running, most) = (AtomicUsize::new(0), AtomicUsize::new(0));
        let one = |_k: u32| -> Result<usize> {
            let now = running.fetch_add(1, Ordering::SeqCst) + 1;
            most.fetch_max(now, Ordering::SeqCst);
            std::thread::sleep(std::time::Duration::from_millis(20));
            running.fetch_sub(1, Ordering::SeqCst);
            Ok(rayon::current_num_threads())
        };
        let pools = repeats_side_by_side(count, threads, at_once, &one).unwrap();
        (pools, most.into_inner())
    }

    #[test]
    fn repeats_side_by_side_each_get_their_share_of_the_threads() {
        // Regression: `deposit bench` ran its parallel repeats in one pool
        // of every thread, so each repeat's crew took every thread too.
        let (pools, most) = shared_out(6, 2, 2);
        assert_eq!(pools, vec![1; 6]);
        assert!(most <= 2, "{most} at once");
        // One repeat takes every thread; so does each, one at a time.
        assert_eq!(shared_out(1, 2, 2).0, vec![2]);
        let (pools, most) = shared_out(3, 2, 1);
        assert_eq!((pools, most), (vec![2; 3], 1));
        // Three threads over two repeats: one each, none idle but the third.
        assert_eq!(shared_out(2, 3, 3).0, vec![1, 1]);
    }
}
