//! Running one repeat: the tick loop around the schedule, the sampling of the
//! observables, and the fixed-point stop (MODEL.md "Where the numerics bite").

use std::path::Path;
use std::time::Instant;

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::model::cell_list::CellList;
use crate::model::components::ColourState;
use crate::analysis::observe;
use crate::model::physics;
use crate::model::resources::{Clock, Droplet, FixingRadius, NumericsCounters, TickActivity};
use crate::scene::{Scene, repeat_seed};
use crate::systems::schedule::build_schedule;
use crate::sim::setup::{build_world, derive};
use crate::io::trajectory::{CaptureTicks, TrajectoryWriter};

/// Final peak density below this multiple of the centre density means "no ring".
pub const RING_CONTRAST: f64 = 1.3;

/// One sample of the fixing radius and the ring front.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontSample {
    /// Time `j dt` after tick `j`, s.
    pub time_s: f64,
    /// `R_f(t)` from the formula, um.
    pub fixing_radius_um: f64,
    /// Measured inner front `r_in(t)`, um.
    pub inner_front_um: f64,
}

/// The measured numbers of one repeat (MODEL.md "What a run measures").
/// `None` where the quantity is absent (no ring, no critical time).
#[derive(Debug, Clone, PartialEq)]
pub struct Observables {
    /// Largest bin of the final profile (units of `N_p / R^2`).
    pub peak_density: f64,
    /// Mean of the final profile's bins with `rt < 0.5`.
    pub centre_density: f64,
    /// Whether a ring formed: peak >= 1.3 x centre density.
    pub has_ring: bool,
    /// Mean of the bins whose centres lie between `r_in / R` and `R_f(0) / R`.
    pub ring_density: Option<f64>,
    /// Area fraction of the densest bin: peak density x `pi r_p^2 N_p / R^2`.
    pub plateau_packing_fraction: f64,
    /// Area fraction of the particles with `r >= r_in`.
    pub ring_packing_fraction: Option<f64>,
    /// Mean `|psi6|` of the ring particles.
    pub ring_hexatic_order: Option<f64>,
    /// Final inner front `r_in / R`.
    pub inner_front_over_r: f64,
    /// `t_cri / t_max`: first sampled time with `R_f(t) <= r_in(t) < R_f(0)`.
    pub critical_time_fraction: Option<f64>,
    /// `R_f(t_cri) / R`.
    pub critical_radius_over_r: Option<f64>,
    /// Final count per state (green, yellow, black, red).
    pub final_counts: [u64; 4],
}

/// The configuration at one of the profile times (kept for the evolution picture).
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Time as a fraction of `t_max`.
    pub time_fraction: f64,
    /// Positions, um, by particle index.
    pub positions: Vec<DVec2>,
    /// States, by particle index.
    pub states: Vec<ColourState>,
}

/// Everything one repeat produced.
#[derive(Debug, Clone)]
pub struct RepeatOutput {
    /// Repeat number (0-based).
    pub repeat: u32,
    /// Seed of its Mersenne Twister.
    pub seed: u64,
    /// Density profile per requested time (same order as the scene's list).
    pub profiles: Vec<Vec<f64>>,
    /// Final density profile.
    pub final_profile: Vec<f64>,
    /// Configurations at the profile times (repeat 0 of a scene with pictures only).
    pub snapshots: Vec<Snapshot>,
    /// Configurations for the animation (repeat 0 of an animated scene only).
    pub animation: Vec<Snapshot>,
    /// `R_f` and `r_in` samples.
    pub front: Vec<FrontSample>,
    /// Final positions, um, by particle index.
    pub final_positions: Vec<DVec2>,
    /// Final states, by particle index.
    pub final_states: Vec<ColourState>,
    /// What the numerics had to do.
    pub counters: NumericsCounters,
    /// Ticks actually stepped (fewer than nominal after a fixed-point stop).
    pub ticks_stepped: u64,
    /// Nominal ticks `round(t_max / dt)`.
    pub total_ticks: u64,
    /// The measured numbers.
    pub observables: Observables,
    /// Wall-clock seconds of this repeat.
    pub wall_s: f64,
}

/// Ticks after which observations are due: profile times and front samples.
struct SamplePlan {
    profile_ticks: Vec<u64>,
    front_ticks: Vec<u64>,
    total_ticks: u64,
}

impl SamplePlan {
    fn new(scene: &Scene, total_ticks: u64) -> Self {
        let profile_ticks = scene
            .outputs
            .profile_times
            .iter()
            .map(|f| (f * total_ticks as f64).round() as u64)
            .collect();
        let samples = scene.outputs.front_samples as u64;
        let mut front_ticks: Vec<u64> = (0..=samples)
            .map(|k| ((k as f64 / samples as f64) * total_ticks as f64).round() as u64)
            .collect();
        front_ticks.dedup();
        Self {
            profile_ticks,
            front_ticks,
            total_ticks,
        }
    }
}

/// State carried through the loop for observations (buffers reused).
struct Observer<'a> {
    scene: &'a Scene,
    droplet: Droplet,
    plan: SamplePlan,
    profiles: Vec<Vec<f64>>,
    front: Vec<FrontSample>,
    next_front: usize,
    scratch: Vec<u32>,
    keep_snapshots: bool,
    snapshots: Vec<Snapshot>,
    animation_ticks: Vec<u64>,
    animation: Vec<Snapshot>,
}

impl Observer<'_> {
    /// Records whatever is due after tick `tick` from the cell list's mirror.
    fn observe(&mut self, tick: u64, time_step_s: f64, cells: &CellList) {
        for (k, &due) in self.plan.profile_ticks.iter().enumerate() {
            if due == tick {
                observe::radial_profile(
                    cells.positions(),
                    self.droplet.contact_radius_um,
                    self.scene.outputs.profile_bins as usize,
                    &mut self.profiles[k],
                );
                if self.keep_snapshots {
                    self.snapshots.push(Snapshot {
                        time_fraction: self.scene.outputs.profile_times[k],
                        positions: cells.positions().to_vec(),
                        states: cells.states().to_vec(),
                    });
                }
            }
        }
        if self.animation_ticks.binary_search(&tick).is_ok() {
            self.animation.push(Snapshot {
                time_fraction: tick as f64 / self.plan.total_ticks as f64,
                positions: cells.positions().to_vec(),
                states: cells.states().to_vec(),
            });
        }
        while self.next_front < self.plan.front_ticks.len()
            && self.plan.front_ticks[self.next_front] == tick
        {
            let time_s = tick as f64 * time_step_s;
            let angle = physics::contact_angle_rad(
                self.droplet.initial_contact_angle_rad,
                time_s,
                self.droplet.drying_time_s,
            );
            let rf = physics::fixing_radius(
                self.droplet.contact_radius_um,
                self.droplet.particle_radius_um,
                angle,
            );
            let front = observe::inner_front(
                cells.positions(),
                cells.states(),
                self.droplet.initial_fixing_radius_um,
                self.droplet.particle_radius_um,
                &mut self.scratch,
            );
            self.front.push(FrontSample {
                time_s,
                fixing_radius_um: rf.radius_um,
                inner_front_um: front,
            });
            self.next_front += 1;
        }
    }
}

/// Whether nothing can change any more: every particle red, or no green or
/// yellow particle left (nothing draws random numbers), `R_f` clamped (it stays
/// constant) and a tick that changed nothing (so the next one repeats it).
fn frozen(activity: &TickActivity, fixing: &FixingRadius) -> bool {
    let mobile = activity.count(ColourState::Green) + activity.count(ColourState::Yellow);
    let black = activity.count(ColourState::Black);
    mobile == 0 && (black == 0 || (fixing.clamped && activity.changes == 0))
}

/// Writes a trajectory frame after `tick` if one is due.
fn trajectory_frame(
    writer: &mut Option<TrajectoryWriter>,
    world: &World,
    tick: u64,
    time_step_s: f64,
) -> anyhow::Result<()> {
    if let Some(w) = writer.as_mut().filter(|w| w.due(tick)) {
        let cells = world.resource::<CellList>();
        let capture = &world.resource::<CaptureTicks>().0;
        w.write_frame(
            tick,
            tick as f64 * time_step_s,
            cells.positions(),
            cells.states(),
            capture,
        )?;
    }
    Ok(())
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
    let derived = derive(scene);
    let mut world = build_world(scene, seed)?;
    let mut schedule = build_schedule(&scene.effects);
    let total_ticks = derived.total_ticks;
    let mut trajectory = match (&scene.outputs.trajectory, trajectory_dir) {
        (Some(spec), Some(dir)) => {
            world.insert_resource(CaptureTicks(vec![u32::MAX; scene.particles.count as usize]));
            Some(TrajectoryWriter::create(
                dir,
                repeat,
                spec,
                derived.droplet.contact_radius_um,
                derived.droplet.particle_radius_um,
                total_ticks,
            )?)
        }
        _ => None,
    };
    trajectory_frame(&mut trajectory, &world, 0, scene.time_step_s)?;
    let mut observer = Observer {
        scene,
        droplet: derived.droplet,
        plan: SamplePlan::new(scene, total_ticks),
        profiles: vec![Vec::new(); scene.outputs.profile_times.len()],
        front: Vec::with_capacity(scene.outputs.front_samples as usize + 1),
        next_front: 0,
        scratch: Vec::new(),
        keep_snapshots: repeat == 0 && scene.outputs.picture,
        snapshots: Vec::new(),
        animation_ticks: match scene.outputs.animation_frames.filter(|_| repeat == 0) {
            Some(frames) => {
                let mut ticks: Vec<u64> = (0..frames)
                    .map(|k| (k as f64 / (frames - 1) as f64 * total_ticks as f64).round() as u64)
                    .collect();
                ticks.dedup();
                ticks
            }
            None => Vec::new(),
        },
        animation: Vec::new(),
    };
    observer.observe(0, scene.time_step_s, world.resource::<CellList>());
    let report_every = (total_ticks / 200).max(1);
    let mut reported = 0;
    let mut ticks_stepped = total_ticks;
    for tick in 1..=total_ticks {
        world.resource_mut::<Clock>().tick = tick;
        world.resource_mut::<TickActivity>().changes = 0;
        schedule.run(&mut world);
        observer.observe(tick, scene.time_step_s, world.resource::<CellList>());
        trajectory_frame(&mut trajectory, &world, tick, scene.time_step_s)?;
        if tick % report_every == 0 {
            progress(tick - reported);
            reported = tick;
        }
        if scene.numerics.stop_when_frozen
            && tick < total_ticks
            && frozen(
                world.resource::<TickActivity>(),
                world.resource::<FixingRadius>(),
            )
        {
            // Every later tick would leave the configuration as it is: take the
            // remaining samples from it.
            ticks_stepped = tick;
            let cells = world.resource::<CellList>();
            for later in tick + 1..=total_ticks {
                observer.observe(later, scene.time_step_s, cells);
                trajectory_frame(&mut trajectory, &world, later, scene.time_step_s)?;
            }
            break;
        }
    }
    progress(total_ticks - reported);
    if let Some(writer) = trajectory {
        writer.finish()?;
    }
    let cells = world.resource::<CellList>().clone();
    let counters = *world.resource::<NumericsCounters>();
    let mut final_profile = Vec::new();
    observe::radial_profile(
        cells.positions(),
        derived.droplet.contact_radius_um,
        scene.outputs.profile_bins as usize,
        &mut final_profile,
    );
    let observables = measure(
        scene,
        &derived.droplet,
        &cells,
        &final_profile,
        &observer.front,
    );
    Ok(RepeatOutput {
        repeat,
        seed,
        profiles: observer.profiles,
        final_profile,
        snapshots: observer.snapshots,
        animation: observer.animation,
        front: observer.front,
        final_positions: cells.positions().to_vec(),
        final_states: cells.states().to_vec(),
        counters,
        ticks_stepped,
        total_ticks,
        observables,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The summary numbers of one repeat from its final state and front samples.
fn measure(
    scene: &Scene,
    droplet: &Droplet,
    cells: &CellList,
    profile: &[f64],
    front: &[FrontSample],
) -> Observables {
    let bins = profile.len();
    let centre_of = |k: usize| (k as f64 + 0.5) / bins as f64;
    let peak_density = profile.iter().copied().fold(0.0, f64::max);
    let centre: Vec<f64> = (0..bins)
        .filter(|&k| centre_of(k) < 0.5)
        .map(|k| profile[k])
        .collect();
    let centre_density = centre.iter().sum::<f64>() / centre.len().max(1) as f64;
    let has_ring = peak_density >= RING_CONTRAST * centre_density;
    let r = droplet.contact_radius_um;
    let rf0 = droplet.initial_fixing_radius_um;
    let rp = droplet.particle_radius_um;
    let inner_front_um = front.last().map(|f| f.inner_front_um).unwrap_or(rf0);
    let n_p = scene.particles.count as f64;
    let plateau_packing_fraction = peak_density * std::f64::consts::PI * rp * rp * n_p / (r * r);
    let ring_density = has_ring.then(|| {
        let (lo, hi) = (inner_front_um / r, rf0 / r);
        let inside: Vec<f64> = (0..bins)
            .filter(|&k| centre_of(k) >= lo && centre_of(k) <= hi)
            .map(|k| profile[k])
            .collect();
        if inside.is_empty() {
            // A ring narrower than a bin: the bin holding the ring's middle.
            let mid = 0.5 * (lo + hi);
            profile[((mid * bins as f64) as usize).min(bins - 1)]
        } else {
            inside.iter().sum::<f64>() / inside.len() as f64
        }
    });
    let ring_packing_fraction = if has_ring {
        observe::ring_packing_fraction(cells.positions(), rp, inner_front_um)
    } else {
        None
    };
    let ring_hexatic_order = if has_ring {
        observe::mean_ring_hexatic_order(cells, rp, inner_front_um)
    } else {
        None
    };
    let critical = if has_ring {
        front
            .iter()
            .find(|f| f.inner_front_um < rf0 && f.fixing_radius_um <= f.inner_front_um)
    } else {
        None
    };
    Observables {
        peak_density,
        centre_density,
        has_ring,
        ring_density,
        plateau_packing_fraction,
        ring_packing_fraction,
        ring_hexatic_order,
        inner_front_over_r: inner_front_um / r,
        critical_time_fraction: critical.map(|f| f.time_s / droplet.drying_time_s),
        critical_radius_over_r: critical.map(|f| f.fixing_radius_um / r),
        final_counts: observe::state_counts(cells.states()),
    }
}

/// Runs every repeat of `scene` on a pool of `threads` threads (repeats in
/// parallel; each repeat is sequential and owns its world and random stream, so
/// the results do not depend on the thread count). Returns the repeats in order
/// and the timing.
pub fn run_scene(
    scene: &Scene,
    threads: usize,
    trajectory_dir: Option<&Path>,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<(Vec<RepeatOutput>, crate::analysis::ensemble::Performance)> {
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
    Ok((
        repeats,
        crate::analysis::ensemble::Performance {
            wall_time_s,
            threads,
            particle_steps,
            particle_steps_per_second: particle_steps / wall_time_s,
        },
    ))
}
