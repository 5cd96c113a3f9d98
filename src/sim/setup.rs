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
use crate::scene::Scene;

/// Random sequential addition in a bounded region jams at an area fraction of
/// about 0.547 (Feder 1980); no scene asking for more can be placed.
pub const RSA_JAMMING_FRACTION: f64 = 0.547;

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

/// Quantities derived from a scene that the setup and `deposit check` share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// The droplet resource.
    pub droplet: Droplet,
    /// Number of ticks `round(t_max / dt)`.
    pub total_ticks: u64,
    /// Diffusion step length, um (0 when diffusion is off).
    pub diffusion_step_um: f64,
    /// Radius of the disc holding the initial centres, `R_f(0) - r_p`, um.
    pub placement_radius_um: f64,
    /// Estimated RSA capacity of that disc.
    pub rsa_capacity: u64,
}

/// Derives the resources' numbers from a validated scene.
pub fn derive(scene: &Scene) -> Derived {
    let theta0 = scene.droplet.contact_angle_deg.to_radians();
    let rp = scene.particles.radius_um;
    let rf0 = physics::initial_fixing_radius(scene.droplet.contact_radius_um, rp, theta0)
        .expect("validated scenes have a real R_f(0)");
    let placement = rf0 - rp;
    // Discs may reach r_p beyond the centres' disc; count that area too.
    let capacity = (RSA_JAMMING_FRACTION * (placement + rp).powi(2) / (rp * rp)).floor() as u64;
    let diffusion_step_um = match (&scene.diffusion, scene.effects.diffusion) {
        (Some(d), true) => {
            (d.step.msd_factor() * d.diffusivity_um2_per_s * scene.time_step_s).sqrt()
        }
        _ => 0.0,
    };
    Derived {
        droplet: Droplet {
            contact_radius_um: scene.droplet.contact_radius_um,
            initial_contact_angle_rad: theta0,
            drying_time_s: scene.droplet.drying_time_s,
            particle_radius_um: rp,
            initial_fixing_radius_um: rf0,
        },
        total_ticks: (scene.droplet.drying_time_s / scene.time_step_s)
            .round()
            .max(1.0) as u64,
        diffusion_step_um,
        placement_radius_um: placement,
        rsa_capacity: capacity,
    }
}

/// Spawns particles with the given positions and states, in index order, and
/// stores them in `cells`. Fails with the index of the first particle that does
/// not fit (overlap), spawning nothing.
pub fn spawn_particles(
    world: &mut World,
    cells: &mut CellList,
    positions: &[DVec2],
    states: &[ColourState],
) -> Result<(), usize> {
    for (k, (&p, &s)) in positions.iter().zip(states).enumerate() {
        if cells.blocker(u32::MAX, u32::MAX, p).is_some() || !cells.push(p, s) {
            return Err(k);
        }
    }
    spawn_entities(world, positions, states);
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

/// The world of one repeat, seeded with `seed`: resources for the enabled
/// effects only, and `N_p` green particles placed by random sequential addition.
pub fn build_world(scene: &Scene, seed: u64) -> Result<World, SetupError> {
    let derived = derive(scene);
    let count = scene.particles.count;
    if count as u64 > derived.rsa_capacity {
        return Err(SetupError::TooManyParticles {
            requested: count,
            fit: derived.rsa_capacity,
            placement_radius_um: derived.placement_radius_um,
        });
    }
    let droplet = derived.droplet;
    let mut rng = SimRng::seeded(seed);
    // Every centre stays within R_f(0) + r_p (MODEL.md); the grid covers that
    // disc with a margin, not the whole contact disc.
    let mut cells = CellList::new(
        droplet.initial_fixing_radius_um + 2.0 * droplet.particle_radius_um,
        droplet.particle_radius_um,
        count as usize,
    );
    place_particles(&mut rng, &mut cells, count, derived.placement_radius_um).map_err(|fit| {
        SetupError::TooManyParticles {
            requested: count,
            fit,
            placement_radius_um: derived.placement_radius_um,
        }
    })?;
    let mut world = World::new();
    spawn_entities(&mut world, cells.positions(), cells.states());
    world.insert_resource(cells);
    world.insert_resource(droplet);
    world.insert_resource(Clock {
        time_step_s: scene.time_step_s,
        tick: 0,
        total_ticks: derived.total_ticks,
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
    if scene.effects.diffusion {
        world.insert_resource(DiffusionStep {
            length_um: derived.diffusion_step_um,
        });
        // The stream continues from where placement left it.
        world.insert_resource(rng);
    }
    if scene.effects.capillary_attraction {
        let reach = scene
            .capillary
            .expect("validated: capillary section present")
            .reach_um;
        world.insert_resource(CapillaryReach { reach_um: reach });
    }
    Ok(world)
}
