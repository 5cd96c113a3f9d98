//! One repeat's world and its tick schedule, advanced one tick at a time. The
//! only place where the clock moves: callers never set `Clock.tick` (like
//! Avian, whose schedule runner advances physics time, not its users).

use bevy_ecs::prelude::*;

use crate::model::components::ColourState;
use crate::model::particle::ParticleQuery;
pub use crate::model::particle::Particles;
use crate::model::resources::{Clock, NumericsCounters, TickActivity};
use crate::scene::ValidScene;
use crate::sim::setup::{SetupError, build_world};
use crate::systems::schedule::build_schedule;

/// A world and the schedule that advances it.
pub struct Simulation {
    world: World,
    schedule: Schedule,
    columns: QueryState<ParticleQuery>,
}

impl Simulation {
    /// The world of `scene`'s repeat with seed `seed` (random placement) and
    /// the schedule of its effects.
    pub fn new(scene: &ValidScene, seed: u64) -> Result<Self, SetupError> {
        Ok(Self::from_parts(
            build_world(scene, seed)?,
            build_schedule(scene),
        ))
    }

    /// A simulation of a world built by [`crate::sim::setup`] and a schedule
    /// (a study may run only some systems, e.g. advection alone for tracers).
    pub fn from_parts(mut world: World, schedule: Schedule) -> Self {
        let columns = world.query();
        Self {
            world,
            schedule,
            columns,
        }
    }

    /// The particle columns (empty in a world without particles).
    pub fn particles(&mut self) -> Particles<'_> {
        self.particles_and_world().0
    }

    /// The particle columns and the world (to read resources beside them).
    pub fn particles_and_world(&mut self) -> (Particles<'_>, &World) {
        (Particles::of(&mut self.columns, &self.world), &self.world)
    }

    /// Runs the next tick: advances the clock to it, clears the tick's change
    /// count, counts the particles that may move in it (green or yellow
    /// after the last tick's transitions) and runs every system of the
    /// schedule once, in order.
    pub fn step(&mut self) {
        self.world.resource_mut::<Clock>().tick += 1;
        let mut activity = self.world.resource_mut::<TickActivity>();
        activity.changes = 0;
        let mobile = activity.count(ColourState::Green) + activity.count(ColourState::Yellow);
        self.world
            .resource_mut::<NumericsCounters>()
            .mobile_particle_steps += mobile;
        self.schedule.run(&mut self.world);
    }

    /// Steps until the clock has completed `tick` (no-op if it already has).
    pub fn step_to(&mut self, tick: u64) {
        while self.tick() < tick {
            self.step();
        }
    }

    /// The last completed tick (0 before the first).
    pub fn tick(&self) -> u64 {
        self.world.resource::<Clock>().tick
    }

    /// The world, to read resources and components.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, to insert optional resources before the run (e.g. capture ticks).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The world's resource `R`.
    pub fn resource<R: Resource>(&self) -> &R {
        self.world.resource::<R>()
    }

    /// The schedule (initialised after the first step).
    pub fn schedule_mut(&mut self) -> &mut Schedule {
        &mut self.schedule
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::resources::NumericsCounters;
    use crate::scene::parse_scene;

    #[test]
    fn mobile_particle_steps_sum_the_green_and_yellow_particles_of_each_tick() {
        // A small ADC drop dried fast, so that particles turn black and red
        // within the ticks stepped and the sum is not just N_p x ticks.
        let text = "Scene(name: \"mobile\", droplet: (contact_radius_um: 20.0, contact_angle_deg: 10.0, drying_time_s: 0.02), \
             particles: (count: 600, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 3)";
        let scene = parse_scene(text, "test").unwrap();
        let mut sim = Simulation::new(&scene, 3).unwrap();
        let mut expected = 0;
        for _ in 0..200 {
            let counts = sim.resource::<TickActivity>();
            expected += counts.count(ColourState::Green) + counts.count(ColourState::Yellow);
            sim.step();
        }
        let mobile = sim.resource::<NumericsCounters>().mobile_particle_steps;
        assert_eq!(mobile, expected);
        assert!(mobile < 600 * 200, "some particles froze: {mobile}");
    }
}

#[cfg(test)]
mod vertical_tests {
    //! Whole small runs of the vertical (MODEL.md "The vertical"): the
    //! physics shows, and stiff scenes keep every height in its range.

    use super::*;
    use crate::model::resources::Droplet;
    use crate::scene::parse_scene;

    /// The paper's drop with 1500 particles, advection and diffusion, and
    /// the vertical section `vertical` ("" for none).
    fn scene(vertical: &str, dt: f64, density: f64) -> crate::scene::ValidScene {
        let text = format!(
            "Scene(name: \"v\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 1500, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: false), \
             diffusion: (diffusivity_um2_per_s: 0.2), time_step_s: {dt}, seed: 7, \
             materials: (particle_density_kg_m3: {density}){vertical})"
        );
        parse_scene(&text, "vertical test").unwrap()
    }

    /// Runs to the end, checking every height each `every` ticks; returns
    /// the fraction of the particles that end beyond `0.85 R`.
    fn edge_fraction(scene: &crate::scene::ValidScene, every: u64) -> f64 {
        let mut sim = Simulation::new(scene, 7).unwrap();
        let ticks = (1.0 / scene.time_step_s).round() as u64;
        let droplet = *sim.resource::<Droplet>();
        for tick in 1..=ticks {
            sim.step();
            if tick % every == 0 || tick == ticks {
                let t = tick as f64 * scene.time_step_s;
                let theta = droplet.initial_contact_angle_rad * (1.0 - t).max(0.0);
                let particles = sim.particles();
                for (p, h) in particles.positions.iter().zip(particles.heights) {
                    let film = theta * (3600.0 - p.0.length_squared()) / 120.0;
                    let top = (film - 0.35).max(0.35) * (1.0 + 1e-9) + 1e-12;
                    assert!(h.z_um.is_finite() && p.0.is_finite(), "tick {tick}");
                    // the heights were put in the film of the tick's start, which is thicker
                    let top_before =
                        top + droplet.initial_contact_angle_rad * scene.time_step_s * 30.0;
                    assert!(
                        h.z_um >= 0.35 && h.z_um <= top_before,
                        "tick {tick}: z {} top {top}",
                        h.z_um
                    );
                }
            }
        }
        let (positions, _) = sim.particles().by_id();
        positions
            .iter()
            .filter(|p| p.length() > 0.85 * 60.0)
            .count() as f64
            / positions.len() as f64
    }

    #[test]
    fn marangoni_empties_the_ring_and_its_edge_fraction_falls_with_ma() {
        let flat = edge_fraction(&scene("", 2e-4, 2200.0), 1000);
        // Ma (1 - t)^2 > 9/4 keeps the surface inward at the axis: until
        // t = 0.88 t_max (past the band's collapse) at Ma = 150, 0.95 at 1000.
        let fractions: Vec<f64> = [0.0, 150.0, 1000.0]
            .iter()
            .map(|ma| {
                let v = format!(", vertical: (marangoni_number: {ma}, surface_capture: true)");
                edge_fraction(&scene(&v, 2e-4, 2200.0), 250)
            })
            .collect();
        eprintln!("edge fraction beyond 0.85 R: flat {flat}, Ma 0/150/1000 {fractions:?}");
        assert!(flat > 0.3, "the flat ring: {flat}");
        assert!(
            fractions[1] < fractions[0] && fractions[2] < fractions[1],
            "{fractions:?}"
        );
        // 0.555 flat, 0.589 / 0.433 / 0.289 (MODEL.md "What it shows"; one
        // seed, so each a binomial standard error of about 0.012 over 1500
        // particles): 0.6 flat is some 4 of them above Ma 1000's.
        assert!(
            fractions[2] < 0.6 * flat,
            "Ma 1000 empties the ring: {fractions:?}"
        );
    }

    /// The closest approach of two spheres in 3D beyond contact, relative
    /// to the contact distance `2 r_p` (negative: an overlap), and whether
    /// every red particle rests on the substrate (and every black one in
    /// the band within its film).
    fn closest_approach_and_deposit_rests(sim: &mut Simulation) -> (f64, bool) {
        let particles = sim.particles();
        let spheres: Vec<_> = particles
            .positions
            .iter()
            .zip(particles.heights)
            .map(|(p, h)| glam::DVec3::new(p.0.x, p.0.y, h.z_um))
            .collect();
        let mut closest = f64::INFINITY;
        for (i, a) in spheres.iter().enumerate() {
            for b in &spheres[i + 1..] {
                closest = closest.min(a.distance(*b) / 0.7 - 1.0);
            }
        }
        let rests = particles
            .states
            .iter()
            .zip(particles.heights)
            .all(|(s, h)| match s {
                // Red beyond the band, where the film's range is r_p alone.
                ColourState::Red => h.z_um <= 0.35 * (1.0 + 1e-9),
                // Black in the band, whose inner half has h up to 2 r_p +
                // theta0 r_p (theta0 = 10 degrees, 0.175 rad).
                ColourState::Black => h.z_um <= 0.35 * (1.0 + 0.175),
                _ => true,
            });
        (closest, rests)
    }

    #[test]
    fn no_two_spheres_overlap_in_3d_and_the_deposit_rests_on_the_substrate() {
        // 1500 particles, every vertical process on, a step 25 times the
        // paper's, checked every 10 ticks to the end (all pairs).
        let v = ", vertical: (marangoni_number: 150.0, sedimentation: true, surface_capture: true)";
        let scene = scene(v, 5e-3, 2200.0);
        let mut sim = Simulation::new(&scene, 7).unwrap();
        for tick in 1..=200 {
            sim.step();
            if tick % 10 == 0 {
                let (closest, rests) = closest_approach_and_deposit_rests(&mut sim);
                assert!(closest > -1e-9, "tick {tick}: overlap {closest}");
                assert!(rests, "tick {tick}: a pinned particle above the substrate");
            }
        }
        let pinned = sim
            .particles()
            .states
            .iter()
            .filter(|s| s.is_pinned())
            .count();
        assert!(pinned > 100, "a deposit formed: {pinned}");
    }

    #[test]
    fn stiff_vertical_scenes_keep_every_height_in_range() {
        // Ma huge, gold-heavy particles, a step 50 times the paper's.
        for vertical in [
            ", vertical: (marangoni_number: 1e6, sedimentation: true, surface_capture: true)",
            ", vertical: (marangoni_number: -1e6, sedimentation: true)",
        ] {
            edge_fraction(&scene(vertical, 5e-3, 19300.0), 1);
        }
    }
}

#[cfg(test)]
mod passing_over_tests {
    //! A whole small run with passing over (MODEL.md "Passing over"): the
    //! layer's discs exclude each other in the plane, the deposit excludes
    //! every sphere in 3D, and the grid holds exactly the rows not aloft.

    use super::*;
    use crate::engine::grid::CellGrid;
    use crate::scene::parse_scene;
    use crate::systems::settle_layer::layer_top_um;

    const RP: f64 = 0.35;

    /// What is wrong with the layer and the grid now, if anything; and how
    /// many rows aloft lie over a disc of the layer in the plane (passing
    /// over it).
    fn layer_error(sim: &mut Simulation) -> (Option<String>, usize) {
        let grid = sim.resource::<CellGrid>().clone();
        let theta0 = sim
            .resource::<crate::model::resources::Droplet>()
            .initial_contact_angle_rad;
        let top = layer_top_um(RP, RP, theta0);
        let p = sim.particles();
        let g = grid.geometry();
        let mut over = 0;
        for row in 0..p.len() {
            let (a, h, s) = (p.positions[row].0, p.heights[row], p.states[row]);
            let held = grid.occupant(g.cell_of(a)) == row as u32 + 1;
            if held == h.aloft {
                return (
                    Some(format!(
                        "row {row}: aloft {} but in the grid {held}",
                        h.aloft
                    )),
                    over,
                );
            }
            if h.aloft && !(s == ColourState::Green || s == ColourState::Red && h.z_um == top) {
                return (
                    Some(format!("row {row} aloft: {s:?} at z {}", h.z_um)),
                    over,
                );
            }
            for other in row + 1..p.len() {
                let (b, k) = (p.positions[other].0, p.heights[other]);
                let planar = a.distance(b) / (2.0 * RP) - 1.0;
                let spatial = glam::DVec3::new(a.x - b.x, a.y - b.y, h.z_um - k.z_um).length()
                    / (2.0 * RP)
                    - 1.0;
                let pinned =
                    (s.is_pinned() && !h.aloft) || (p.states[other].is_pinned() && !k.aloft);
                if !h.aloft && !k.aloft && planar < -1e-9 {
                    return (
                        Some(format!("rows {row}, {other} overlap in the layer")),
                        over,
                    );
                }
                if pinned && spatial < -1e-9 {
                    return (
                        Some(format!("rows {row}, {other}: a pinned sphere overlapped")),
                        over,
                    );
                }
                over += usize::from(planar < 0.0 && h.aloft != k.aloft);
            }
        }
        (None, over)
    }

    #[test]
    fn the_layer_excludes_in_the_plane_the_deposit_in_3d_and_the_grid_holds_the_layer() {
        // 1500 particles on the paper's drop, every vertical process, a
        // step 50 times the paper's: checked every 10 ticks to the end.
        let text = "Scene(name: \"po\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 1500, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 5e-3, seed: 7, \
             vertical: (marangoni_number: 150.0, sedimentation: true, surface_capture: true, passing_over: true))";
        let scene = parse_scene(text, "passing over test").unwrap();
        let mut sim = Simulation::new(&scene, 7).unwrap();
        let aloft_at_start = sim.particles().heights.iter().filter(|h| h.aloft).count();
        assert!(
            aloft_at_start > 500,
            "most start above the layer: {aloft_at_start}"
        );
        let mut passed_over = 0;
        for tick in 1..=200 {
            sim.step();
            if tick % 10 == 0 {
                let (error, over) = layer_error(&mut sim);
                assert_eq!(error, None, "tick {tick}");
                passed_over += over;
            }
        }
        assert!(passed_over > 0, "no particle ever passed over the layer");
        let pinned = sim
            .particles()
            .states
            .iter()
            .filter(|s| s.is_pinned())
            .count();
        assert!(pinned > 100, "a deposit formed: {pinned}");
    }
}
