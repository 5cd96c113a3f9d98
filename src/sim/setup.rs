//! Building the world of one repeat from a scene: resources (only those the
//! scene's systems need), and the particles placed by random sequential
//! addition (MODEL.md "Initial state").

use std::fmt;

use bevy_ecs::prelude::*;
use glam::DVec2;
use rand::RngExt;

use bevy_ecs::system::RunSystemOnce;

use crate::systems::sort_rows_by_domain::{RenumberParams, RowOrder, renumber};

use crate::model::clearance::Clearances;
use crate::model::components::{ColourState, ParticleId, Position};
use crate::model::domains::Domains;
use crate::model::grid::{CellGrid, GridGeometry};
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

/// How far an update of this scene may reach from the particle it moves,
/// whatever the tick, um: a capillary jump's reach and landing, or one
/// diffusion step plus the overlap scan's block. The domains are sized for
/// it (advection's reach depends on the tick and is checked at each sweep).
pub(crate) fn static_halo_um(scene: &Scene, derived: &Derived, cell_um: f64) -> f64 {
    let contact = 2.0 * scene.particles.radius_um;
    let capillary = match (scene.effects.capillary_attraction, scene.capillary) {
        (true, Some(c)) => {
            crate::systems::attract_capillary::capillary_halo_um(c.reach_um, contact, cell_um)
        }
        _ => 0.0,
    };
    capillary.max(derived.diffusion_step_um + GridGeometry::block_reach_for(cell_um))
}

/// The resources of the scene's effects, each only when its effect is on.
fn insert_effect_resources(
    world: &mut World,
    scene: &Scene,
    derived: &Derived,
    domain_count: usize,
    count: usize,
    seed: u64,
) {
    if scene.effects.diffusion {
        world.insert_resource(DiffusionStep {
            length_um: derived.diffusion_step_um,
        });
    }
    if let Some(a) = scene.adsorption {
        world.insert_resource(Adsorption {
            probability_per_tick: -(-a.rate_per_s * scene.time_step_s).exp_m1(),
        });
    }
    if scene.effects.diffusion || scene.adsorption.is_some() {
        world.insert_resource(DomainStreams::seeded(seed, domain_count));
    }
    if scene.effects.diffusion || scene.effects.advection {
        world.insert_resource(Clearances::new(count, domain_count));
    }
    if scene.effects.advection {
        world.insert_resource(scene.droplet.evaporation.flow());
    }
    if scene.effects.capillary_attraction {
        let reach = scene
            .capillary
            .expect("validated: capillary section present")
            .reach_um;
        world.insert_resource(CapillaryReach { reach_um: reach });
    }
}

/// A world with every resource of the scene (the core ones always, each
/// effect's only when the effect is on) and `count` particles spawned with
/// ids `0..count`, all green at the origin, ready to be placed. Resources go in
/// first: inserting one after a large spawn grows the entity table again.
fn empty_world(scene: &Scene, derived: &Derived, count: usize, seed: u64) -> World {
    let droplet = derived.droplet;
    let mut world = World::new();
    // Bevy inserts this one itself at the first run of a schedule: before the
    // particles, it does not grow a table indexed by entity.
    world.init_resource::<bevy_ecs::schedule::Schedules>();
    // Every centre stays within R_f(0) + r_p (MODEL.md); the grid covers that
    // disc with a margin, not the whole contact disc.
    let grid = CellGrid::new(
        droplet.initial_fixing_radius_um + 2.0 * droplet.particle_radius_um,
        droplet.particle_radius_um,
    );
    let halo_um = static_halo_um(scene, derived, grid.geometry().side_um());
    let domains = Domains::new(grid.geometry(), halo_um, count);
    insert_effect_resources(&mut world, scene, derived, domains.count(), count, seed);
    world.insert_resource(grid);
    world.insert_resource(domains);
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
    world.insert_resource(TickActivity {
        counts: [count as u64, 0, 0, 0],
        changes: 0,
    });
    world.spawn_batch(
        (0..count as u32).map(|k| (ParticleId(k), Position::default(), ColourState::Green)),
    );
    world
}

/// Runs `fill(grid, positions, states)` on the particle columns and the grid
/// of a fresh world, counts the states, then groups the rows by domain (the
/// first sweep order), ordered within a domain as `order` says.
fn fill_world<E>(
    world: &mut World,
    order: RowOrder,
    fill: impl FnOnce(&mut CellGrid, &mut [Position], &mut [ColourState]) -> Result<(), E>,
) -> Result<(), E> {
    let mut grid = world
        .remove_resource::<CellGrid>()
        .expect("inserted by empty_world");
    let mut query = world.query::<(&mut Position, &mut ColourState)>();
    let mut counts = [0u64; 4];
    let mut tables = query
        .contiguous_iter_mut(world)
        .expect("particle components are table components");
    let result = match tables.next() {
        Some((mut positions, mut states)) => {
            let states = states.bypass_change_detection();
            let result = fill(&mut grid, positions.bypass_change_detection(), states);
            for s in states.iter() {
                counts[*s as usize] += 1;
            }
            result
        }
        None => fill(&mut grid, &mut [], &mut []),
    };

    world.insert_resource(grid);
    result?;
    world.resource_mut::<TickActivity>().counts = counts;
    world
        .run_system_once(move |params: RenumberParams| renumber(params, order))
        .expect("the renumbering runs on any world");
    Ok(())
}

/// Places green discs by random sequential addition with centres uniform in
/// the disc `r <= placement_radius`, one per row of `positions`, into `grid`,
/// using `rng`. Fails with the number placed when placement jams.
pub fn place_particles(
    rng: &mut SimRng,
    grid: &mut CellGrid,
    positions: &mut [Position],
    placement_radius_um: f64,
) -> Result<(), u64> {
    let rc = placement_radius_um;
    for row in 0..positions.len() {
        let mut rejections = 0u64;
        let p = loop {
            let x: f64 = rng.0.random_range(-rc..rc);
            let y: f64 = rng.0.random_range(-rc..rc);
            let p = DVec2::new(x, y);
            if p.length_squared() > rc * rc {
                continue;
            }
            if grid.overlaps_placed(&positions[..row], p) {
                rejections += 1;
                if rejections >= MAX_CONSECUTIVE_REJECTIONS {
                    return Err(row as u64);
                }
                continue;
            }
            break p;
        };
        positions[row] = Position(p);
        assert!(grid.insert(row as u32, p), "a free position's cell is free");
    }
    Ok(())
}

/// The world of one repeat, seeded with `seed`: resources for the enabled
/// effects only, and `N_p` green particles placed by random sequential
/// addition, their rows sorted by domain.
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
    let mut world = empty_world(scene, &derived, count as usize, seed);
    let mut rng = SimRng::seeded(seed);
    fill_world(&mut world, RowOrder::Spatial, |grid, positions, _| {
        place_particles(&mut rng, grid, positions, derived.placement_radius_um)
    })
    .map_err(too_many)?;
    Ok(world)
}

/// A world of the scene with particles placed by hand (unit tests, tracers):
/// the same resources as [`build_world`]. Particle `k` of the lists gets id
/// `k`; rows are sorted by domain, keeping the given order within a domain.
/// Fails with the index of the first particle that overlaps another.
pub fn build_world_with(
    scene: &Scene,
    positions: &[DVec2],
    states: &[ColourState],
    seed: u64,
) -> Result<World, usize> {
    let derived = derive(scene);
    let mut world = empty_world(scene, &derived, positions.len(), seed);
    fill_world(&mut world, RowOrder::Kept, |grid, column, state_column| {
        for (k, (&p, &s)) in positions.iter().zip(states).enumerate() {
            if grid.overlaps_placed(&column[..k], p) || !grid.insert(k as u32, p) {
                return Err(k);
            }
            column[k] = Position(p);
            state_column[k] = s;
        }
        Ok(())
    })?;
    Ok(world)
}
