//! Building the world of one repeat from a scene: resources (only those the
//! scene's systems need), and the particles placed by random sequential
//! addition (MODEL.md "Initial state").

use std::fmt;

use bevy_ecs::prelude::*;
use glam::DVec2;
use rand::RngExt;

use crate::model::cell_list::CellList;
use crate::model::components::{ColourState, ParticleIndex, Position};
use crate::model::physics;
use crate::model::resources::*;
use crate::scene::{Derived, Scene, derive};

/// Consecutive rejected placement attempts after which placement gives up.
const MAX_CONSECUTIVE_REJECTIONS: u64 = 2_000_000;

/// A scene that passed validation but cannot be set up.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupError {
    /// More particles than random sequential addition can place.
    TooManyParticles {
        /// Requested `N_p`.
        requested: u32,
        /// How many were placed, or fit by the jamming estimate.
        fit: u64,
        /// Radius of the disc holding the centres, um.
        placement_radius_um: f64,
    },
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::TooManyParticles {
                requested,
                fit,
                placement_radius_um,
            } => write!(
                f,
                "{requested} particles do not fit: random sequential addition places at most about {fit} \
                 non-overlapping discs with centres in r <= R_f(0) - r_p = {placement_radius_um:.3} um; \
                 lower particles.count to {fit} or fewer"
            ),
        }
    }
}

impl std::error::Error for SetupError {}

/// Stores particles with the given positions and states, in index order, in
/// `cells`. Fails with the index of the first particle that does not fit
/// (overlap), leaving `cells` partly filled.
fn store_particles(
    cells: &mut CellList,
    positions: &[DVec2],
    states: &[ColourState],
) -> Result<(), usize> {
    for (k, (&p, &s)) in positions.iter().zip(states).enumerate() {
        if cells.blocker(u32::MAX, u32::MAX, p).is_some() || !cells.push(p, s) {
            return Err(k);
        }
    }
    Ok(())
}

/// Spawns the particle entities, in index order, in one batch (one table, rows
/// in index order: the sweep order of every system).
fn spawn_entities(world: &mut World, positions: &[DVec2], states: &[ColourState]) {
    world.spawn_batch(
        positions
            .iter()
            .zip(states)
            .enumerate()
            .map(|(k, (&p, &s))| (ParticleIndex(k as u32), Position(p), s)),
    );
}

/// Places `count` green discs by random sequential addition with centres
/// uniform in the disc `r <= placement_radius`, into `cells`, using `rng`.
/// Fails with the number placed when placement jams.
pub fn place_particles(
    rng: &mut SimRng,
    cells: &mut CellList,
    count: u32,
    placement_radius_um: f64,
) -> Result<(), u64> {
    let mut rejections = 0u64;
    let rc = placement_radius_um;
    while cells.len() < count as usize {
        let x: f64 = rng.0.random_range(-rc..rc);
        let y: f64 = rng.0.random_range(-rc..rc);
        let p = DVec2::new(x, y);
        if p.length_squared() > rc * rc {
            continue;
        }
        if cells.blocker(u32::MAX, u32::MAX, p).is_some() {
            rejections += 1;
            if rejections >= MAX_CONSECUTIVE_REJECTIONS {
                return Err(cells.len() as u64);
            }
            continue;
        }
        rejections = 0;
        cells.push(p, ColourState::Green);
    }
    Ok(())
}

/// An empty grid for the scene: every centre stays within `R_f(0) + r_p`
/// (MODEL.md), so the grid covers that disc with a margin, not the whole
/// contact disc.
fn empty_grid(derived: &Derived, capacity_particles: usize) -> CellList {
    let droplet = derived.droplet;
    CellList::new(
        droplet.initial_fixing_radius_um + 2.0 * droplet.particle_radius_um,
        droplet.particle_radius_um,
        capacity_particles,
    )
}

/// The world of one repeat, seeded with `seed`: resources for the enabled
/// effects only, and `N_p` green particles placed by random sequential addition.
pub fn build_world(scene: &Scene, seed: u64) -> Result<World, SetupError> {
    let derived = derive(scene);
    let count = scene.particles.count;
    let too_many = |fit| SetupError::TooManyParticles {
        requested: count,
        fit,
        placement_radius_um: derived.placement_radius_um,
    };
    if count as u64 > derived.rsa_capacity {
        return Err(too_many(derived.rsa_capacity));
    }
    let mut rng = SimRng::seeded(seed);
    let mut cells = empty_grid(&derived, count as usize);
    place_particles(&mut rng, &mut cells, count, derived.placement_radius_um).map_err(too_many)?;
    // The stream continues from where placement left it.
    Ok(finish_world(scene, &derived, cells, rng))
}

/// A world of the scene with particles placed by hand (unit tests, tracers):
/// the same resources as [`build_world`], the random stream seeded with
/// `seed`. Fails with the index of the first particle that overlaps another.
pub fn build_world_with(
    scene: &Scene,
    positions: &[DVec2],
    states: &[ColourState],
    seed: u64,
) -> Result<World, usize> {
    let derived = derive(scene);
    let mut cells = empty_grid(&derived, positions.len());
    store_particles(&mut cells, positions, states)?;
    Ok(finish_world(scene, &derived, cells, SimRng::seeded(seed)))
}

/// Spawns the particles stored in `cells` and inserts the resources: the core
/// ones always, each effect's only when the effect is on.
fn finish_world(scene: &Scene, derived: &Derived, cells: CellList, rng: SimRng) -> World {
    let droplet = derived.droplet;
    let mut world = World::new();
    spawn_entities(&mut world, cells.positions(), cells.states());
    let mut counts = [0u64; 4];
    for s in cells.states() {
        counts[*s as usize] += 1;
    }
    world.insert_resource(cells);
    world.insert_resource(droplet);
    world.insert_resource(Clock {
        time_step_s: scene.time_step_s,
        tick: 0,
    });
    let rf0 = physics::fixing_radius(
        droplet.contact_radius_um,
        droplet.particle_radius_um,
        droplet.initial_contact_angle_rad,
    );
    world.insert_resource(FixingRadius {
        radius_um: rf0.radius_um,
        contact_angle_rad: droplet.initial_contact_angle_rad,
        clamped: rf0.clamped,
    });
    world.insert_resource(MoveLimits {
        max_substep_um: scene.numerics.max_substep_rp * droplet.particle_radius_um,
    });
    world.insert_resource(NumericsCounters::default());
    world.insert_resource(TickActivity { counts, changes: 0 });
    if scene.effects.diffusion {
        world.insert_resource(DiffusionStep {
            length_um: derived.diffusion_step_um,
        });
        world.insert_resource(rng);
    }
    if scene.effects.capillary_attraction {
        let reach = scene
            .capillary
            .expect("validated: capillary section present")
            .reach_um;
        world.insert_resource(CapillaryReach { reach_um: reach });
    }
    world
}
