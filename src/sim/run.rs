//! Running one repeat: the tick loop around [`Simulation::step`], the sampling
//! of the observables after each tick, trajectory frames, and the fixed-point
//! stop (MODEL.md "Where the numerics bite").

use std::path::Path;
use std::time::Instant;

use crate::analysis::observables::measure;
use crate::analysis::observe;
use crate::analysis::repeat::RepeatOutput;
use crate::io::trajectory::TrajectoryWriter;
use crate::model::components::ColourState;
use crate::model::grid::CellGrid;
use crate::model::resources::{CaptureTicks, FixingRadius, NumericsCounters, TickActivity};
use crate::scene::{Derived, Scene, derive, repeat_seed};
use crate::sim::Simulation;
use crate::sim::observer::Observer;

/// Whether nothing can change any more: every particle red, or no green or
/// yellow particle left (nothing draws random numbers), `R_f` clamped (it stays
/// constant) and a tick that changed nothing (so the next one repeats it).
fn frozen(activity: &TickActivity, fixing: &FixingRadius) -> bool {
    let mobile = activity.count(ColourState::Green) + activity.count(ColourState::Yellow);
    let black = activity.count(ColourState::Black);
    mobile == 0 && (black == 0 || (fixing.clamped && activity.changes == 0))
}

/// One repeat in progress: its simulation, observer and trajectory files.
struct RepeatRun<'a> {
    scene: &'a Scene,
    derived: Derived,
    sim: Simulation,
    observer: Observer<'a>,
    trajectory: Option<TrajectoryWriter>,
}

impl<'a> RepeatRun<'a> {
    /// Builds the world and opens the trajectory files (if the scene asks for
    /// them and `trajectory_dir` is given), then records tick 0.
    fn start(
        scene: &'a Scene,
        repeat: u32,
        seed: u64,
        trajectory_dir: Option<&Path>,
    ) -> anyhow::Result<Self> {
        let derived = derive(scene);
        let mut sim = Simulation::new(scene, seed)?;
        let trajectory = match (&scene.outputs.trajectory, trajectory_dir) {
            (Some(spec), Some(dir)) => {
                let capture = CaptureTicks(vec![u32::MAX; scene.particles.count as usize]);
                sim.world_mut().insert_resource(capture);
                Some(TrajectoryWriter::create(
                    dir,
                    repeat,
                    spec,
                    derived.droplet.contact_radius_um,
                    derived.droplet.particle_radius_um,
                    derived.total_ticks,
                )?)
            }
            _ => None,
        };
        let observer = Observer::new(scene, derived.droplet, repeat, derived.total_ticks);
        let mut run = Self {
            scene,
            derived,
            sim,
            observer,
            trajectory,
        };
        run.record(0)?;
        Ok(run)
    }

    /// Samples and writes whatever is due after `tick`, from the current
    /// configuration.
    fn record(&mut self, tick: u64) -> anyhow::Result<()> {
        let dt = self.scene.time_step_s;
        let (particles, world) = self.sim.particles_and_world();
        self.observer.observe(tick, dt, &particles);
        if let Some(writer) = self.trajectory.as_mut().filter(|w| w.due(tick)) {
            let capture = &world.resource::<CaptureTicks>().0;
            let columns = (particles.ids, particles.positions, particles.states);
            writer.write_frame(tick, tick as f64 * dt, columns, capture)?;
        }
        Ok(())
    }

    /// Steps every tick (or up to the fixed point, then records the remaining
    /// samples from the frozen configuration); returns the ticks stepped.
    /// `progress(ticks)` gets the ticks done since its last call.
    fn step_all(&mut self, progress: &(dyn Fn(u64) + Sync)) -> anyhow::Result<u64> {
        let total_ticks = self.derived.total_ticks;
        let report_every = (total_ticks / 200).max(1);
        let mut reported = 0;
        let mut ticks_stepped = total_ticks;
        while self.sim.tick() < total_ticks {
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
                for later in tick + 1..=total_ticks {
                    self.record(later)?;
                }
                break;
            }
        }
        progress(total_ticks - reported);
        Ok(ticks_stepped)
    }

    /// Closes the trajectory and measures the final configuration.
    fn finish(
        mut self,
        repeat: u32,
        seed: u64,
        ticks_stepped: u64,
    ) -> anyhow::Result<RepeatOutput> {
        if let Some(writer) = self.trajectory {
            writer.finish()?;
        }
        let counters = *self.sim.resource::<NumericsCounters>();
        let (particles, world) = self.sim.particles_and_world();
        let droplet = self.derived.droplet;
        let mut final_profile = Vec::new();
        observe::radial_profile(
            particles.points(),
            droplet.contact_radius_um,
            self.scene.outputs.profile_bins as usize,
            &mut final_profile,
        );
        let columns = (particles.positions, particles.states);
        let grid = world.resource::<CellGrid>();
        let observables = measure(
            &droplet,
            grid,
            columns,
            &final_profile,
            &self.observer.front,
        );
        let (final_positions, final_states) = particles.by_id();
        Ok(RepeatOutput {
            repeat,
            seed,
            profiles: self.observer.profiles,
            final_profile,
            snapshots: self.observer.snapshots,
            animation: self.observer.animation,
            front: self.observer.front,
            final_positions,
            final_states,
            counters,
            ticks_stepped,
            total_ticks: self.derived.total_ticks,
            observables,
            wall_s: 0.0,
        })
    }
}

/// Runs repeat `repeat` of `scene`, streaming its trajectory into
/// `trajectory_dir` if the scene asks for one. `progress(ticks)` is called now
/// and then with the number of ticks done since the last call.
pub fn run_repeat(
    scene: &Scene,
    repeat: u32,
    trajectory_dir: Option<&Path>,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<RepeatOutput> {
    let started = Instant::now();
    let seed = repeat_seed(scene.seed, repeat);
    let mut run = RepeatRun::start(scene, repeat, seed, trajectory_dir)?;
    let ticks_stepped = run.step_all(progress)?;
    let mut output = run.finish(repeat, seed, ticks_stepped)?;
    output.wall_s = started.elapsed().as_secs_f64();
    Ok(output)
}
