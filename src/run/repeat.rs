//! Running one repeat: the tick loop around [`Simulation::step`], the sampling
//! of the observables after each tick, trajectory frames, and the fixed-point
//! stop (MODEL.md "Where the numerics bite").

use std::path::Path;
use std::time::Instant;

use anyhow::Context;

use glam::DVec2;

use crate::analysis::deposit::{DepositOptions, measure_deposit};
use crate::analysis::morphology::CONTACT_FACTOR;
use crate::analysis::observables::{FinalDeposit, measure};
use crate::analysis::radial;
use crate::analysis::repeat::RepeatOutput;
use crate::analysis::species::species_placements;
use crate::io::trajectory::{DiscRadii, TrajectoryMark, TrajectoryWriter};
use crate::model::components::ColourState;
use crate::model::resources::{FixingRadius, NumericsCounters, TickActivity};
use crate::model::species::SpeciesTable;
use crate::run::checkpoint_files as checkpoint;
use crate::run::control::RunControl;
use crate::scene::{Derived, ValidScene, repeat_seed};
use crate::sim::Simulation;
use crate::sim::checkpoint::{RepeatState, WorldState};
use crate::sim::sampler::Sampler;

/// Whether nothing can change any more: every particle red, or no green or
/// yellow particle left (nothing draws random numbers), `R_f` clamped (it stays
/// constant) and a tick that changed nothing (so the next one repeats it).
fn frozen(activity: &TickActivity, fixing: &FixingRadius) -> bool {
    let mobile = activity.count(ColourState::Green) + activity.count(ColourState::Yellow);
    let black = activity.count(ColourState::Black);
    mobile == 0 && (black == 0 || (fixing.clamped && activity.changes == 0))
}

/// One repeat in progress: its simulation, sampler and trajectory files.
struct RepeatRun<'a> {
    scene: &'a ValidScene,
    repeat: u32,
    seed: u64,
    derived: &'a Derived,
    sim: Simulation,
    sampler: Sampler<'a>,
    trajectory: Option<TrajectoryWriter>,
    /// The run folder (trajectories and checkpoints), if any.
    folder: Option<&'a Path>,
    /// Wall-clock seconds spent before this process took the repeat up.
    earlier_wall_s: f64,
    /// An MPI rank other than 0 of a run in a folder: no file of its own;
    /// at a checkpoint it sends rank 0 its share of the state.
    follows: bool,
}

/// How the tick loop of a repeat ended.
enum Stepped {
    /// Every tick done (or the rest skipped at the fixed point): ticks stepped.
    Finished(u64),
    /// Stopped early, as the run control asked, and checkpointed.
    Stopped,
}

/// What one repeat of a run gave.
pub enum RepeatResult {
    /// The repeat finished.
    Finished(Box<RepeatOutput>),
    /// The repeat stopped early; its checkpoint is in the run folder.
    Stopped,
}

impl<'a> RepeatRun<'a> {
    /// Builds the world and opens the trajectory files (if the scene asks for
    /// them and `trajectory_dir` is given), then records tick 0.
    fn start(scene: &'a ValidScene, repeat: u32, folder: Option<&'a Path>) -> anyhow::Result<Self> {
        let mut run = Self::build(scene, repeat, folder)?;
        if let (Some(spec), Some(dir)) = (&scene.outputs.trajectory, folder) {
            let droplet = run.derived.droplet;
            run.trajectory = Some(TrajectoryWriter::create(
                dir,
                repeat,
                spec,
                droplet.contact_radius_um,
                run.disc_radii(),
                run.derived.total_ticks,
            )?);
        }
        run.record(0)?;
        Ok(run)
    }

    /// The discs' radii for the trajectory: the one `r_p`, or each
    /// particle's by id.
    fn disc_radii(&mut self) -> DiscRadii {
        let one = self.derived.droplet.particle_radius_um;
        let (particles, world) = self.sim.particles_and_world();
        match world.get_resource::<SpeciesTable>() {
            Some(table) => DiscRadii::ById {
                radius_um: particles.radii_by_id(Some(table), one),
                species: particles.species_by_id(),
                names: self
                    .scene
                    .particles
                    .kinds()
                    .into_iter()
                    .map(|k| k.name)
                    .collect(),
            },
            None => DiscRadii::One(one),
        }
    }

    /// The repeat with its world freshly built (tick 0, nothing recorded).
    fn build(scene: &'a ValidScene, repeat: u32, folder: Option<&'a Path>) -> anyhow::Result<Self> {
        let derived = scene.derived();
        let seed = repeat_seed(scene.seed, repeat);
        let sim = Simulation::new(scene, seed)?;
        let sampler = Sampler::new(scene, derived.droplet, repeat, derived.total_ticks);
        Ok(Self {
            scene,
            repeat,
            seed,
            derived,
            sim,
            sampler,
            trajectory: None,
            folder,
            earlier_wall_s: 0.0,
            follows: false,
        })
    }

    /// The repeat as checkpointed in `folder`.
    fn resume(scene: &'a ValidScene, repeat: u32, folder: &'a Path) -> anyhow::Result<Self> {
        let path = checkpoint::state_path(folder, repeat);
        let state: RepeatState = checkpoint::load(&path, scene)?;
        Self::resumed_from(
            scene,
            repeat,
            Some(folder),
            state,
            &path.display().to_string(),
        )
    }

    /// The repeat as `state` (read from the file `named`) holds it, its
    /// trajectory files reopened in `folder` if it is given.
    fn resumed_from(
        scene: &'a ValidScene,
        repeat: u32,
        folder: Option<&'a Path>,
        state: RepeatState,
        named: &str,
    ) -> anyhow::Result<Self> {
        let mut run = Self::build(scene, repeat, folder)?;
        let damaged = |why: String| anyhow::anyhow!("{named} does not fit the scene: {why}");
        if state.repeat != repeat || state.seed != run.seed {
            return Err(damaged(format!(
                "it is of repeat {} with seed {}",
                state.repeat, state.seed
            )));
        }
        state.world.restore(&mut run.sim).map_err(damaged)?;
        run.sampler.restore(state.sampler).map_err(damaged)?;
        if let (Some(spec), Some(folder)) = (&scene.outputs.trajectory, folder) {
            let droplet = run.derived.droplet;
            let radii = run.disc_radii();
            let total = run.derived.total_ticks;
            run.trajectory = Some(TrajectoryWriter::reopen(
                folder,
                repeat,
                spec,
                droplet.contact_radius_um,
                radii,
                total,
                state.trajectory,
            )?);
        }
        run.earlier_wall_s = state.wall_s;
        Ok(run)
    }

    /// Saves the repeat as it stands after its last tick (and counts it in
    /// `control`).
    /// Over MPI ranks, rank 0 writes the file, with each domain's streams
    /// and certificates from the rank that ran it: the checkpoint of one
    /// process.
    fn checkpoint(&mut self, wall_s: f64, control: &RunControl) -> anyhow::Result<()> {
        use crate::engine::domains::ranks::{at_rank_zero, process};
        if self.follows {
            at_rank_zero(&WorldState::rank_share(&mut self.sim));
            return Ok(());
        }
        let Some(folder) = self.folder else {
            return Ok(());
        };
        let mut world = WorldState::capture(&mut self.sim);
        if process().is_some() {
            let shares = at_rank_zero(&WorldState::rank_share(&mut self.sim));
            world
                .take_shares(&mut self.sim, &shares)
                .map_err(|why| anyhow::anyhow!("the ranks' checkpoint shares: {why}"))?;
        }
        control.count_checkpoint();
        let trajectory = match self.trajectory.as_mut() {
            Some(writer) => writer.mark()?,
            None => TrajectoryMark::default(),
        };
        let state = RepeatState {
            repeat: self.repeat,
            seed: self.seed,
            wall_s: self.earlier_wall_s + wall_s,
            world,
            sampler: self.sampler.state(),
            trajectory,
        };
        checkpoint::save(
            &checkpoint::state_path(folder, self.repeat),
            self.scene,
            &state,
        )
    }

    /// Samples and writes whatever is due after `tick`, from the current
    /// configuration.
    fn record(&mut self, tick: u64) -> anyhow::Result<()> {
        let dt = self.scene.time_step_s;
        let (particles, world) = self.sim.particles_and_world();
        let crew = world.get_resource::<crate::engine::parallel::Crew>();
        self.sampler.sample(tick, dt, &particles, crew);
        if let Some(writer) = self.trajectory.as_mut().filter(|w| w.due(tick)) {
            writer.write_frame(tick, tick as f64 * dt, &particles)?;
        }
        Ok(())
    }

    /// The first tick after `tick`, up to the last, at which a sample or a
    /// trajectory frame is due.
    fn next_due_after(&self, tick: u64) -> Option<u64> {
        let frame = self.trajectory.as_ref().map(|w| w.next_due_after(tick));
        [self.sampler.next_due_after(tick), frame.flatten()]
            .into_iter()
            .flatten()
            .min()
            .filter(|&t| t <= self.derived.total_ticks)
    }

    /// Steps every tick (or up to the fixed point, then records the remaining
    /// samples from the frozen configuration); returns the ticks stepped.
    /// `progress(ticks)` gets the ticks done since its last call.
    fn step_until_done(
        &mut self,
        control: &RunControl,
        progress: &(dyn Fn(u64) + Sync),
    ) -> anyhow::Result<Stepped> {
        let started = Instant::now();
        let mut last_checkpoint = started;
        let total_ticks = self.derived.total_ticks;
        let report_every = (total_ticks / 200).max(1);
        let mut reported = self.sim.tick();
        let mut ticks_stepped = total_ticks;
        let saves = self.folder.is_some() || self.follows;
        while self.sim.tick() < total_ticks {
            // Every rank of an MPI run decides here, at the same tick.
            let decision = control.decide(self.sim.tick(), last_checkpoint);
            if decision.stop && saves {
                self.checkpoint(started.elapsed().as_secs_f64(), control)?;
                return Ok(Stepped::Stopped);
            }
            if decision.checkpoint {
                self.checkpoint(started.elapsed().as_secs_f64(), control)?;
                last_checkpoint = Instant::now();
            }
            self.sim.step();
            let tick = self.sim.tick();
            self.record(tick)?;
            if tick.is_multiple_of(report_every) {
                progress(tick - reported);
                reported = tick;
            }
            let stop = self.scene.numerics.stop_when_frozen
                && tick < total_ticks
                && frozen(self.sim.resource(), self.sim.resource());
            if stop {
                // Every later tick would leave the configuration as it is.
                ticks_stepped = tick;
                // Only the ticks where a sample or frame is due are visited
                // (a frozen drop of 1e10 ticks would otherwise take minutes).
                let mut later = tick;
                while let Some(next) = self.next_due_after(later) {
                    self.record(next)?;
                    later = next;
                }
                break;
            }
        }
        progress(total_ticks - reported);
        Ok(Stepped::Finished(ticks_stepped))
    }

    /// The final configuration measured: the profile, the columns in id
    /// order, where each species ended, the deposit as `deposit analyse`
    /// measures any, and the observables.
    fn measure_final(&mut self) -> FinalMeasures {
        let (particles, world) = self.sim.particles_and_world();
        let droplet = self.derived.droplet;
        let bins = self.scene.outputs.profile_bins as usize;
        let mut profile = Vec::new();
        radial::radial_profile(
            particles.points(),
            droplet.contact_radius_um,
            bins,
            &mut profile,
        );
        let (positions, states) = particles.by_id();
        let heights = particles.heights_by_id();
        let surface_carried = particles.surface_carried_by_id();
        let table = world.get_resource::<SpeciesTable>();
        let radii = particles.radii_by_id(table, droplet.particle_radius_um);
        let species = particles.species_by_id();
        let placements = table.map_or_else(Vec::new, |t| {
            species_placements(
                &positions,
                &species,
                t.len(),
                droplet.contact_radius_um,
                bins,
            )
        });
        let options = DepositOptions {
            centre: DVec2::ZERO,
            contact_radius_um: droplet.contact_radius_um,
            contact_factor: CONTACT_FACTOR,
            profile_bins: bins,
        };
        let names: Vec<String> = self
            .scene
            .particles
            .kinds()
            .into_iter()
            .map(|k| k.name)
            .collect();
        let by_species = (!species.is_empty()).then_some((species.as_slice(), names.as_slice()));
        let deposit = measure_deposit(&positions, &radii, by_species, &options);
        let final_deposit = FinalDeposit {
            positions: &positions,
            radii: &radii,
            states: &states,
            order: &deposit.order,
        };
        let observables = measure(&droplet, &final_deposit, &profile, &self.sampler.front);
        FinalMeasures {
            profile,
            positions,
            states,
            heights,
            surface_carried,
            species,
            placements,
            deposit,
            observables,
        }
    }

    /// Closes the trajectory and measures the final configuration; the
    /// trajectory's final mark goes with it.
    fn finish(mut self, ticks_stepped: u64) -> anyhow::Result<(RepeatOutput, TrajectoryMark)> {
        let mark = match self.trajectory.take() {
            Some(writer) => writer.finish()?,
            None => TrajectoryMark::default(),
        };
        let counters = *self.sim.resource::<NumericsCounters>();
        let last = self.measure_final();
        Ok((
            RepeatOutput {
                repeat: self.repeat,
                seed: self.seed,
                profiles: self.sampler.profiles,
                final_profile: last.profile,
                snapshots: self.sampler.snapshots,
                animation: self.sampler.animation,
                front: self.sampler.front,
                angular_front: self.sampler.angular_front,
                final_positions: last.positions,
                final_states: last.states,
                final_heights: last.heights,
                final_surface_carried: last.surface_carried,
                final_order: last.deposit.order,
                counters,
                ticks_stepped,
                total_ticks: self.derived.total_ticks,
                observables: last.observables,
                morphology: last.deposit.morphology,
                order_profile: last.deposit.order_profile,
                wall_s: 0.0,
                final_species: last.species,
                species: last.placements,
            },
            mark,
        ))
    }
}

/// What [`RepeatRun::measure_final`] measures of the final configuration.
struct FinalMeasures {
    profile: Vec<f64>,
    positions: Vec<DVec2>,
    states: Vec<ColourState>,
    heights: Vec<f64>,
    surface_carried: Vec<bool>,
    species: Vec<u8>,
    placements: Vec<crate::analysis::species::SpeciesPlacement>,
    deposit: crate::analysis::deposit::DepositMeasures,
    observables: crate::analysis::observables::Observables,
}

/// Runs repeat `repeat` of `scene`, without a run folder (no trajectory, no
/// checkpoint). `progress(ticks)` is called now and then with the number of
/// ticks done since the last call.
pub fn repeat_in_memory(
    scene: &ValidScene,
    repeat: u32,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<RepeatOutput> {
    match repeat_to_end(scene, repeat, None, &RunControl::default(), progress)? {
        RepeatResult::Finished(output) => Ok(*output),
        RepeatResult::Stopped => unreachable!("a repeat without a folder never stops early"),
    }
}

/// Runs repeat `repeat` of `scene` in the run folder `folder` (if any): takes
/// up its checkpoint there if it has one, streams its trajectory, saves a
/// checkpoint when `control` asks and, once finished, its outputs (so that
/// a resumed run does not run it again).
pub fn repeat_to_end(
    scene: &ValidScene,
    repeat: u32,
    folder: Option<&Path>,
    control: &RunControl,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<RepeatResult> {
    let started = Instant::now();
    let mut run = match folder {
        Some(dir) if checkpoint::state_path(dir, repeat).exists() => {
            let run = RepeatRun::resume(scene, repeat, dir)?;
            progress(run.sim.tick());
            run
        }
        _ => RepeatRun::start(scene, repeat, folder)?,
    };
    let earlier_wall_s = run.earlier_wall_s;
    let Stepped::Finished(ticks_stepped) = run.step_until_done(control, progress)? else {
        return Ok(RepeatResult::Stopped);
    };
    let (mut output, mark) = run.finish(ticks_stepped)?;
    output.wall_s = earlier_wall_s + started.elapsed().as_secs_f64();
    if let Some(dir) = folder {
        checkpoint::save_done(dir, scene, &output, mark)
            .with_context(|| format!("saving the finished repeat {repeat}"))?;
    }
    Ok(RepeatResult::Finished(Box::new(output)))
}

/// Repeat `repeat` of `scene` on an MPI rank other than 0 of a run in a
/// folder: from `state` (the bytes of its checkpoint file, which rank 0
/// read and sent) or from the start, in memory, sending rank 0 its share
/// of each checkpoint the ranks agree on. The outputs are rank 0's.
pub fn follow_repeat(
    scene: &ValidScene,
    repeat: u32,
    state: Option<&[u8]>,
    control: &RunControl,
) -> anyhow::Result<RepeatResult> {
    let mut run = match state {
        Some(bytes) => {
            let named = format!("repeat {repeat}'s checkpoint from rank 0");
            let state: RepeatState = checkpoint::decode(bytes, scene, &named)?;
            RepeatRun::resumed_from(scene, repeat, None, state, &named)?
        }
        None => RepeatRun::build(scene, repeat, None)?,
    };
    run.follows = true;
    if state.is_none() {
        run.record(0)?;
    }
    let Stepped::Finished(ticks_stepped) = run.step_until_done(control, &|_| {})? else {
        return Ok(RepeatResult::Stopped);
    };
    let (output, _) = run.finish(ticks_stepped)?;
    Ok(RepeatResult::Finished(Box::new(output)))
}
