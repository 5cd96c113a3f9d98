//! Sampling during a run: the density profiles at the requested times, the
//! fixing radius and the ring front every few ticks, and the snapshots for the
//! pictures, read from the cell list's mirrors after a tick.

use crate::analysis::observables::FrontSample;
use crate::analysis::radial;
use crate::analysis::repeat::Snapshot;
use crate::analysis::roughness;
use crate::engine::parallel::Crew;
use crate::model::contact_line::LineLaw;
use crate::model::physics;
use crate::model::resources::Droplet;
use crate::scene::ValidScene;
use crate::sim::Particles;
use crate::sim::checkpoint::SamplerState;
use crate::sim::run_front::RunFront;

/// Most panels of `evolution.png` (and configurations kept for it): a scene
/// with more profile times draws this many of them, evenly chosen.
pub const MAX_EVOLUTION_PANELS: usize = 12;

/// The profile times (their indices) whose configurations `evolution.png`
/// draws: all of them, or [`MAX_EVOLUTION_PANELS`] evenly chosen.
fn evolution_panels(times: usize) -> Vec<usize> {
    match times <= MAX_EVOLUTION_PANELS {
        true => (0..times).collect(),
        false => {
            let mut picked: Vec<usize> = (0..MAX_EVOLUTION_PANELS)
                .map(|k| {
                    (k as f64 * (times - 1) as f64 / (MAX_EVOLUTION_PANELS - 1) as f64).round()
                        as usize
                })
                .collect();
            picked.dedup();
            picked
        }
    }
}

/// The configuration of `particles` at `time_fraction` of `t_max`, in id
/// order (the order of the final positions and of the discs' radii that
/// the pictures draw them with; rows are regrouped by domain as the run
/// goes): positions, states and (in a vertical scene) heights.
fn snapshot_of(time_fraction: f64, particles: &Particles) -> Snapshot {
    let (positions, states) = particles.by_id();
    Snapshot {
        time_fraction,
        positions,
        states,
        heights: particles.heights_by_id(),
    }
}

/// Ticks after which observations are due: profile times and front samples.
pub(crate) struct SamplePlan {
    profile_ticks: Vec<u64>,
    front_ticks: Vec<u64>,
    total_ticks: u64,
}

impl SamplePlan {
    pub(crate) fn new(scene: &crate::scene::Scene, total_ticks: u64) -> Self {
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
pub(crate) struct Sampler<'a> {
    scene: &'a ValidScene,
    droplet: Droplet,
    /// The moving line's `R(t)` and `theta(t)` (none when pinned).
    line: Option<LineLaw>,
    plan: SamplePlan,
    /// Density profile per requested time.
    pub(crate) profiles: Vec<Vec<f64>>,
    /// `R_f` and `r_in` samples so far.
    pub(crate) front: Vec<FrontSample>,
    /// `r_in(phi)` at each front sample (repeat 0), um.
    pub(crate) angular_front: Vec<Vec<f32>>,
    keep_angular_front: bool,
    next_front: usize,
    scratch: Vec<u32>,
    /// The angular front, kept from sample to sample.
    run_front: RunFront,
    /// The profile times whose configurations are kept (repeat 0 with
    /// pictures only; at most [`MAX_EVOLUTION_PANELS`]).
    snapshot_times: Vec<usize>,
    /// Configurations at the profile times (repeat 0 with pictures only).
    pub(crate) snapshots: Vec<Snapshot>,
    animation_ticks: Vec<u64>,
    /// Configurations for the animation.
    pub(crate) animation: Vec<Snapshot>,
}

impl<'a> Sampler<'a> {
    /// A sampler of repeat `repeat` of `scene` (`total_ticks` nominal ticks):
    /// snapshots and animation frames are kept for repeat 0 only.
    pub(crate) fn new(
        scene: &'a ValidScene,
        droplet: Droplet,
        repeat: u32,
        total_ticks: u64,
    ) -> Self {
        Self {
            scene,
            droplet,
            line: scene.derived().line.clone(),
            plan: SamplePlan::new(scene, total_ticks),
            profiles: vec![Vec::new(); scene.outputs.profile_times.len()],
            front: Vec::with_capacity(scene.outputs.front_samples as usize + 1),
            angular_front: Vec::new(),
            keep_angular_front: repeat == 0,
            next_front: 0,
            scratch: Vec::new(),
            run_front: RunFront::new(&droplet),
            snapshot_times: match repeat == 0 && scene.outputs.picture {
                true => evolution_panels(scene.outputs.profile_times.len()),
                false => Vec::new(),
            },
            snapshots: Vec::new(),
            animation_ticks: match scene.outputs.animation_frames.filter(|_| repeat == 0) {
                Some(frames) => evenly_spaced_ticks(frames, total_ticks),
                None => Vec::new(),
            },
            animation: Vec::new(),
        }
    }

    /// The first tick after `tick` at which a sample is due.
    pub(crate) fn next_due_after(&self, tick: u64) -> Option<u64> {
        let profile = self
            .plan
            .profile_ticks
            .iter()
            .copied()
            .filter(|&t| t > tick)
            .min();
        let front = self.plan.front_ticks[self.next_front..].first().copied();
        let frame = self.animation_ticks.iter().copied().find(|&t| t > tick);
        [profile, front, frame].into_iter().flatten().min()
    }

    /// The samples so far, for a checkpoint.
    pub(crate) fn state(&self) -> SamplerState {
        SamplerState {
            profiles: self.profiles.clone(),
            front: self.front.clone(),
            angular_front: self.angular_front.clone(),
            next_front: self.next_front,
            snapshots: self.snapshots.clone(),
            animation: self.animation.clone(),
        }
    }

    /// Takes up the samples of a checkpoint.
    pub(crate) fn restore(&mut self, state: SamplerState) -> Result<(), String> {
        if state.profiles.len() != self.profiles.len()
            || state.next_front > self.plan.front_ticks.len()
        {
            return Err("its samples do not fit the scene's outputs".into());
        }
        self.profiles = state.profiles;
        self.front = state.front;
        self.angular_front = state.angular_front;
        self.next_front = state.next_front;
        self.snapshots = state.snapshots;
        self.animation = state.animation;
        Ok(())
    }

    /// Records whatever is due after tick `tick` from the cell list's mirror
    /// (the front's discs shared out on `crew`, if any).
    pub(crate) fn sample(
        &mut self,
        tick: u64,
        time_step_s: f64,
        particles: &Particles,
        crew: Option<&Crew>,
    ) {
        for k in 0..self.plan.profile_ticks.len() {
            if self.plan.profile_ticks[k] == tick {
                self.profile(k, particles);
            }
        }
        if self.animation_ticks.binary_search(&tick).is_ok() {
            let time_fraction = tick as f64 / self.plan.total_ticks as f64;
            self.animation.push(snapshot_of(time_fraction, particles));
        }
        while self.next_front < self.plan.front_ticks.len()
            && self.plan.front_ticks[self.next_front] == tick
        {
            self.front_sample(tick as f64 * time_step_s, particles, crew);
            self.next_front += 1;
        }
    }

    /// The density profile of the `k`-th requested time (and its snapshot).
    fn profile(&mut self, k: usize, particles: &Particles) {
        radial::radial_profile(
            particles.points(),
            self.droplet.contact_radius_um,
            self.scene.outputs.profile_bins as usize,
            &mut self.profiles[k],
        );
        if self.snapshot_times.contains(&k) {
            let time_fraction = self.scene.outputs.profile_times[k];
            self.snapshots.push(snapshot_of(time_fraction, particles));
        }
    }

    /// `R_f(t)` from the formula (with the moving line's `R` and `theta`
    /// when it moves) and the measured inner front at `time_s`.
    fn front_sample(&mut self, time_s: f64, particles: &Particles, crew: Option<&Crew>) {
        let (radius, angle) = match &self.line {
            Some(line) => {
                let now = line.at(time_s);
                (now.radius_um, now.angle_rad)
            }
            None => (
                self.droplet.contact_radius_um,
                physics::contact_angle_rad(
                    self.droplet.initial_contact_angle_rad,
                    time_s,
                    self.droplet.drying_time_s,
                ),
            ),
        };
        let rf = physics::fixing_radius(radius, self.droplet.particle_radius_um, angle);
        let front = radial::inner_front(
            particles.points(),
            particles.states,
            self.droplet.initial_fixing_radius_um,
            self.droplet.particle_radius_um,
            &mut self.scratch,
        );
        // Along the contact line: the same rule per sector (MODEL.md "The
        // front's roughness"), over the discs that are not green.
        let sectors = self.run_front.measure(particles, crew);
        if self.keep_angular_front {
            self.angular_front
                .push(sectors.iter().map(|&r| r as f32).collect());
        }
        self.front.push(FrontSample {
            time_s,
            fixing_radius_um: rf.radius_um,
            inner_front_um: front,
            front_width_um: roughness::width(self.run_front.r_in_um()),
        });
    }
}

/// `frames` ticks evenly spaced from 0 to `total_ticks` (duplicates merged).
fn evenly_spaced_ticks(frames: u32, total_ticks: u64) -> Vec<u64> {
    let mut ticks: Vec<u64> = (0..frames)
        .map(|k| (k as f64 / (frames - 1) as f64 * total_ticks as f64).round() as u64)
        .collect();
    ticks.dedup();
    ticks
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::model::components::{ColourState, Height, ParticleId, Position};

    #[test]
    fn a_snapshot_is_in_id_order_whatever_the_rows() {
        // Regression: snapshots kept the rows' order while the pictures draw
        // them with the radii of the ids, so after rows were regrouped by
        // domain a bidisperse evolution.png gave discs the wrong sizes.
        let ids = [ParticleId(2), ParticleId(0), ParticleId(1)];
        let positions = [2.0, 0.0, 1.0].map(|x| Position(DVec2::new(x, 0.0)));
        let states = [ColourState::Red, ColourState::Green, ColourState::Yellow];
        let heights = [2.5, 0.5, 1.5].map(|z_um| Height {
            z_um,
            ..Height::default()
        });
        let particles = Particles {
            ids: &ids,
            positions: &positions,
            states: &states,
            heights: &heights,
            ..Particles::default()
        };
        let snap = snapshot_of(0.5, &particles);
        let xs: Vec<f64> = snap.positions.iter().map(|p| p.x).collect();
        assert_eq!(xs, [0.0, 1.0, 2.0]);
        assert_eq!(
            snap.states,
            [ColourState::Green, ColourState::Yellow, ColourState::Red]
        );
        assert_eq!(snap.heights, [0.5, 1.5, 2.5]);
    }

    #[test]
    fn the_run_s_angular_front_is_the_front_of_all_its_non_green_discs() {
        // The sampler adds each red disc once, as it turns red; at every
        // sample its sectors must be the bits of the front measured afresh
        // from every disc that is not green (a red disc that moved, or one
        // added twice or never, breaks it).
        let text = "Scene(name: \"f\", droplet: (contact_radius_um: 20.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 600, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 1.4), time_step_s: 0.002, seed: 5, outputs: (front_samples: 100))";
        let scene = crate::scene::parse_scene(text, "front test").unwrap();
        let derived = scene.derived();
        let mut sampler = Sampler::new(&scene, derived.droplet, 0, derived.total_ticks);
        let mut sim = crate::sim::Simulation::new(&scene, 5).unwrap();
        let rp = derived.droplet.particle_radius_um;
        let mut compared = 0;
        for tick in 0..=derived.total_ticks {
            if tick > 0 {
                sim.step();
            }
            let particles = sim.particles();
            let before = sampler.front.len();
            sampler.sample(tick, scene.time_step_s, &particles, None);
            if sampler.front.len() == before {
                continue;
            }
            let mut afresh = vec![0.0; sampler.run_front.r_in_um().len()];
            roughness::angular_front(
                particles.points(),
                |_| std::f64::consts::PI * rp * rp,
                |i| particles.states[i] != ColourState::Green,
                crate::sim::run_front::windows(&derived.droplet),
                &mut afresh,
            );
            assert_eq!(afresh, sampler.run_front.r_in_um(), "tick {tick}");
            compared += 1;
        }
        let reds = sim
            .particles()
            .states
            .iter()
            .filter(|s| **s == ColourState::Red)
            .count();
        assert!(
            compared > 90 && reds > 100,
            "{compared} samples, {reds} red"
        );
    }
}
