//! The life of one rank of `mpirun -np N deposit run SCENE` (the cargo
//! feature `mpi`, docs/SCALING.md): MPI started when an MPI launcher started
//! the process, the rank count checked against the scene's domain layout
//! before any work, and the outputs left to rank 0. Every rank builds the
//! same world and steps the same ticks (the engine's sweeps exchange what
//! each rank's domains changed, `src/engine/domains/ranks.rs`), so rank 0 holds
//! every particle and writes the files of a one-process run; the other
//! ranks run the repeats in memory and write nothing. The repeats run one
//! after another, each over all the ranks.
//!
//! **Stops.** At each tick boundary the ranks agree whether to stop or to
//! checkpoint ([`RunControl::decide`]: a signal any rank caught, rank 0's
//! wall-time limit and checkpoint period); rank 0 writes the checkpoint,
//! each domain's random stream and certificates sent by the rank that ran
//! it, so that it is the checkpoint of one process and resumes on any
//! number of ranks. Rank 0 reads the run folder and tells the others what
//! each repeat starts from (`RepeatWord`). A rank that dies ends the job
//! (`mpirun` kills the others); the last checkpoint stays.

use std::time::Instant;

use anyhow::{Result, bail};

use crate::engine::domains::Domains;
use crate::engine::domains::ranks::{Ranks, from_rank_zero};
use crate::run::checkpoint_files::{RepeatWord, hear_rank_zero, tell_ranks};
use crate::run::control::{Interrupted, RunControl};
use crate::run::repeat::{RepeatResult, follow_repeat};
use crate::run::repeats::AlreadyFinished;
use crate::scene::{ValidScene, parse_scene, to_ron};

/// The environment variables by which the common MPI launchers (OpenMPI's
/// `mpirun`, MPICH's hydra, PMIx under Slurm's `srun`) tell a process it is
/// one of a job, and how many processes the job has.
const LAUNCHER_SIZES: [&str; 3] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"];

/// One rank of an MPI job of several: MPI is finalised when this is dropped.
pub struct RankLife {
    #[cfg(feature = "mpi")]
    _universe: mpi::environment::Universe,
    rank: usize,
    size: usize,
}

impl RankLife {
    /// This rank's index: rank 0 writes the outputs.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Ranks in the job.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Ends this rank's part: MPI finalised on success; on an error, the
    /// error printed with the rank and the whole job aborted (the other
    /// ranks may be waiting in an exchange that will never come).
    pub fn finish(self, result: Result<()>) -> Result<()> {
        if result.is_ok() {
            let (t, ran, of) = crate::engine::domains::ranks::process_traffic();
            // One line a script can read (docs/SCALING.md's table):
            // `bytes sent = 8 x exchanges + 81 x records + 21 x rows`.
            crate::io::progress::line_to_stderr(&format!(
                "MPI rank {} of {}: ran {ran} of {of} domains; {} exchanges ({} of one \
                 domain or block) in {} sweeps, {} reductions; {} bytes sent ({} records, \
                 {} rows), {} received, {:.2} s in exchanges",
                self.rank,
                self.size,
                t.exchanges,
                t.unit_exchanges,
                t.sweeps,
                crate::engine::domains::ranks::reductions(),
                t.bytes_sent,
                t.records_sent,
                t.rows_sent,
                t.bytes_received,
                t.seconds
            ));
        }
        // A stop or nothing to do, which every rank agreed on: MPI ends
        // as on success.
        let agreed = result
            .as_ref()
            .is_err_and(|e| e.is::<Interrupted>() || e.is::<AlreadyFinished>());
        if let Err(error) = result.as_ref()
            && !agreed
        {
            crate::io::progress::line_to_stderr(&format!(
                "error on MPI rank {} of {}: {error:#}",
                self.rank, self.size
            ));
            #[cfg(feature = "mpi")]
            {
                use mpi::traits::Communicator;
                self._universe.world().abort(1);
            }
        }
        result
    }
}

/// The job size an MPI launcher announced, if this process was started by
/// one for a job of more than one process.
fn launched_size() -> Option<usize> {
    LAUNCHER_SIZES
        .iter()
        .filter_map(|name| std::env::var(name).ok()?.parse::<usize>().ok())
        .find(|&n| n > 1)
}

/// Starts MPI when an MPI launcher started this process as one of several
/// (`None`: one process, as without the feature). Refuses, before any work,
/// a build without the feature under a launcher (each copy would run the
/// whole scene into the same folder) and a job of more ranks than the
/// scene's domain layout can give work to.
pub fn start(scene: &ValidScene) -> Result<Option<RankLife>> {
    let Some(life) = join()? else {
        return Ok(None);
    };
    check_layout(scene, life.size)?;
    Ok(Some(life))
}

/// Starts MPI when an MPI launcher started this process as one of
/// several, as [`start`] does, before the scene is known.
pub fn join() -> Result<Option<RankLife>> {
    launched_size().map(initialise).transpose()
}

/// The scene of a stopped run over MPI ranks: `read` on rank 0 (which
/// reads the run folder) and sent to the others; on them `None` when rank
/// 0 could not read it (rank 0's error says why).
pub fn shared_scene(
    life: &RankLife,
    read: impl FnOnce() -> Result<ValidScene>,
) -> Result<Option<ValidScene>> {
    if life.rank == 0 {
        let scene = read();
        let mut bytes = match &scene {
            Ok(s) => to_ron(s).into_bytes(),
            Err(_) => Vec::new(),
        };
        from_rank_zero(&mut bytes);
        return scene.map(Some);
    }
    let mut bytes = Vec::new();
    from_rank_zero(&mut bytes);
    if bytes.is_empty() {
        return Ok(None);
    }
    let text = String::from_utf8(bytes)?;
    Ok(Some(parse_scene(&text, "the scene rank 0 sent")?))
}

/// Rank 0's part ended with `result`: when it found nothing to do (the run
/// had finished), it tells the other ranks, which wait for its word of the
/// first repeat.
pub fn lead(result: Result<()>) -> Result<()> {
    if result.as_ref().is_err_and(|e| e.is::<AlreadyFinished>()) {
        tell_ranks(RepeatWord::End);
    }
    result
}

#[cfg(feature = "mpi")]
fn initialise(_launched: usize) -> Result<RankLife> {
    use mpi::traits::Communicator;
    // The sweeps call MPI from whichever thread steps the repeat, one at a
    // time: serialised calls, not only the main thread's.
    let Some((universe, _)) =
        mpi::initialize_with_threading(mpi::environment::Threading::Serialized)
    else {
        bail!("MPI was initialised already");
    };
    let world = universe.world();
    Ok(RankLife {
        rank: world.rank() as usize,
        size: world.size() as usize,
        _universe: universe,
    })
}

#[cfg(not(feature = "mpi"))]
fn initialise(launched: usize) -> Result<RankLife> {
    bail!(
        "started as one of {launched} MPI processes, but this deposit was built without \
         MPI: every process would run the whole scene into the same folder. Build it with \
         `cargo build --release --features mpi` (README, \"On a cluster, over MPI ranks\")"
    )
}

/// Refuses more ranks than the scene's domain layout has
/// ownership units, naming the field that makes more.
pub fn check_layout(scene: &ValidScene, ranks: usize) -> Result<()> {
    let derived = scene.derived();
    let domains = Domains::new(
        &derived.grid,
        derived.halo_um,
        scene.numerics.domain_side_um,
        0,
    );
    let unit = derived.ownership_unit(&domains);
    let empty = vec![0; domains.count()];
    match Ranks::along_curve(&domains, unit, 0, ranks, &empty) {
        Ok(_) => Ok(()),
        Err(e) => bail!("scene {}: {e}", scene.name),
    }
}

/// A rank other than 0: runs each repeat as rank 0 tells it (finished
/// before: skipped; from the checkpoint rank 0 read; from the start), over
/// all the ranks, in memory, and writes nothing (rank 0 writes the outputs);
/// stops when the ranks agree to. A stop ends it with success: rank 0
/// alone exits 75 and names the folder, and `mpirun` (or `srun`) reports
/// that code, once every rank has done its part (a rank that exits with an
/// error first has `mpirun` kill the others, rank 0 maybe mid-write).
pub fn follow(scene: &ValidScene, threads: usize, control: &RunControl) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let mut stopped = false;
    for k in 0..scene.repeats {
        let result = match hear_rank_zero()? {
            RepeatWord::Done => continue,
            RepeatWord::End => return Ok(()),
            RepeatWord::From(file) => {
                pool.install(|| follow_repeat(scene, k, Some(&file), control))?
            }
            RepeatWord::Fresh => {
                // Rank 0 decides here too, before it starts the repeat.
                if control.decide(0, Instant::now()).stop {
                    stopped = true;
                    continue;
                }
                pool.install(|| follow_repeat(scene, k, None, control))?
            }
        };
        stopped |= matches!(result, RepeatResult::Stopped);
    }
    if stopped {
        eprintln!(
            "MPI rank {}: stopped with the others; rank 0 wrote the checkpoint",
            rank_of()
        );
    }
    Ok(())
}

/// This process's MPI rank (0 alone).
fn rank_of() -> usize {
    crate::engine::domains::ranks::process().map_or(0, |(rank, _)| rank)
}
