//! The five ECS systems of one tick, one file each, in the paper's order
//! (MODEL.md "One tick"):
//!
//! 1. [`update_fixing_radius`]: `theta(t)` and `R_f(t)`;
//! 2. [`apply_transitions`]: the colour-state rules;
//! 3. [`diffuse`]: fixed-length random steps of green and yellow particles;
//! 4. [`advect`]: radial capillary-flow steps of green particles;
//! 5. [`attract_capillary`]: black particles snap to their nearest black or red
//!    neighbour.
//!
//! Each system sweeps the particles in their spawn order (the query's table
//! order, which never changes because no system changes an archetype) and
//! applies every accepted move at once, so later particles see it.
//!
//! This folder sits beside `src/` and is compiled into the `deposit` library
//! through `#[path]` in `src/lib.rs` (see the README's architecture section).

pub mod advect;
pub mod apply_transitions;
pub mod movement;
pub mod schedule;
pub mod attract_capillary;
pub mod diffuse;
pub mod update_fixing_radius;

pub use advect::advect;
pub use apply_transitions::apply_transitions;
pub use attract_capillary::attract_capillary;
pub use diffuse::diffuse;
pub use update_fixing_radius::update_fixing_radius;

/// The query every moving system sweeps.
pub type ParticleQuery<'w, 's> = bevy_ecs::prelude::Query<
    'w,
    's,
    (
        &'static crate::model::components::ParticleIndex,
        &'static mut crate::model::components::Position,
        &'static mut crate::model::components::ColourState,
    ),
>;

#[cfg(test)]
pub(crate) mod test_support {
    //! Tiny hand-built worlds for the systems' unit tests.

    use bevy_ecs::prelude::*;
    use glam::DVec2;

    use crate::model::cell_list::CellList;
    use crate::model::components::{ColourState, ParticleIndex, Position};
    use crate::model::resources::*;
    use crate::sim::setup::spawn_particles;

    /// Particle radius of the test worlds, um.
    pub const RP: f64 = 0.5;

    /// A droplet of contact radius 20 um with the fixing radius set by hand to
    /// `fixing_radius_um`, and the given particles.
    pub fn world_with(fixing_radius_um: f64, particles: &[(f64, f64, ColourState)]) -> World {
        let mut world = World::new();
        world.insert_resource(Droplet {
            contact_radius_um: 20.0,
            initial_contact_angle_rad: 0.5,
            drying_time_s: 1.0,
            particle_radius_um: RP,
            initial_fixing_radius_um: 18.0,
        });
        world.insert_resource(Clock {
            time_step_s: 1e-3,
            tick: 1,
            total_ticks: 1000,
        });
        world.insert_resource(FixingRadius {
            radius_um: fixing_radius_um,
            contact_angle_rad: 0.5,
            clamped: false,
        });
        world.insert_resource(MoveLimits {
            max_substep_um: 0.25,
        });
        world.insert_resource(NumericsCounters::default());
        world.insert_resource(TickActivity::default());
        let positions: Vec<DVec2> = particles
            .iter()
            .map(|&(x, y, _)| DVec2::new(x, y))
            .collect();
        let states: Vec<ColourState> = particles.iter().map(|&(_, _, s)| s).collect();
        let mut cells = CellList::new(20.0, RP, particles.len());
        spawn_particles(&mut world, &mut cells, &positions, &states)
            .expect("test particles overlap");
        world.insert_resource(cells);
        world
    }

    /// Positions and states of all particles, by index.
    pub fn particles(world: &mut World) -> Vec<(DVec2, ColourState)> {
        let mut q = world.query::<(&ParticleIndex, &Position, &ColourState)>();
        let mut all: Vec<_> = q.iter(world).map(|(i, p, s)| (i.0, p.0, *s)).collect();
        all.sort_by_key(|(i, _, _)| *i);
        let cells = world.resource::<CellList>();
        for &(i, p, s) in &all {
            assert_eq!(
                cells.position(i),
                p,
                "cell-list mirror out of date for particle {i}"
            );
            assert_eq!(
                cells.state(i),
                s,
                "cell-list state mirror out of date for particle {i}"
            );
        }
        all.into_iter().map(|(_, p, s)| (p, s)).collect()
    }
}
