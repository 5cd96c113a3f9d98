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
pub mod attract_capillary;
pub mod diffuse;
pub mod movement;
pub mod schedule;
pub mod update_fixing_radius;

pub use advect::advect;
pub use apply_transitions::apply_transitions;
pub use attract_capillary::attract_capillary;
pub use diffuse::diffuse;
pub use update_fixing_radius::update_fixing_radius;

/// What diffusion and advection share: the band and sub-step limit every move
/// obeys, the cell list it updates, and the counters it feeds.
#[derive(bevy_ecs::system::SystemParam)]
pub struct MoveContext<'w> {
    /// `r_p`, for the band's half-width.
    pub droplet: bevy_ecs::prelude::Res<'w, crate::model::resources::Droplet>,
    /// `R_f` of the tick.
    pub fixing: bevy_ecs::prelude::Res<'w, crate::model::resources::FixingRadius>,
    /// Longest sub-step.
    pub limits: bevy_ecs::prelude::Res<'w, crate::model::resources::MoveLimits>,
    /// The grid and mirrors.
    pub cells: bevy_ecs::prelude::ResMut<'w, crate::model::cell_list::CellList>,
    /// What the numerics had to do.
    pub counters: bevy_ecs::prelude::ResMut<'w, crate::model::resources::NumericsCounters>,
    /// Changes of the tick, for the fixed-point stop.
    pub activity: bevy_ecs::prelude::ResMut<'w, crate::model::resources::TickActivity>,
}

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
    //! Tiny hand-built worlds for the systems' unit tests, built through
    //! [`crate::sim::setup`] like every world.

    use bevy_ecs::prelude::*;
    use glam::DVec2;

    use crate::model::cell_list::CellList;
    use crate::model::components::{ColourState, ParticleIndex, Position};
    use crate::model::resources::*;
    use crate::scene::{Scene, parse_scene};
    use crate::sim::setup::build_world_with;

    /// Particle radius of the test worlds, um.
    pub const RP: f64 = 0.5;
    /// Contact radius of the test droplet, um.
    pub const R: f64 = 20.0;
    /// Initial contact angle of the test droplet, degrees.
    pub const THETA0_DEG: f64 = 30.0;

    /// The test droplet: `R` = 20 um, 30 degrees, `t_max` = 1 s, `dt` = 1e-3 s,
    /// `r_p` = 0.5 um, every effect on.
    pub fn test_scene(count: usize) -> Scene {
        let text = format!(
            "Scene(name: \"unit\", droplet: (contact_radius_um: {R}, contact_angle_deg: {THETA0_DEG}, drying_time_s: 1.0), \
             particles: (count: {}, radius_um: {RP}), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-3, seed: 1)",
            count.max(1)
        );
        parse_scene(&text, "unit test").unwrap().scene
    }

    /// The test droplet with the given particles, at tick 1 (`t` = 0), and
    /// the fixing radius set by hand to `fixing_radius_um`.
    pub fn world_with(fixing_radius_um: f64, particles: &[(f64, f64, ColourState)]) -> World {
        let positions: Vec<DVec2> = particles
            .iter()
            .map(|&(x, y, _)| DVec2::new(x, y))
            .collect();
        let states: Vec<ColourState> = particles.iter().map(|&(_, _, s)| s).collect();
        let mut world = build_world_with(&test_scene(particles.len()), &positions, &states, 1)
            .expect("test particles overlap");
        world.resource_mut::<Clock>().tick = 1;
        world.resource_mut::<FixingRadius>().radius_um = fixing_radius_um;
        world
    }

    /// Positions and states of all particles, by index.
    pub fn particles(world: &mut World) -> Vec<(DVec2, ColourState)> {
        let mut q = world.query::<(&ParticleIndex, &Position, &ColourState)>();
        let mut all: Vec<_> = q.iter(world).map(|(i, p, s)| (i.0, p.0, *s)).collect();
        all.sort_by_key(|(i, _, _)| *i);
        let cells = world.resource::<CellList>();
        assert_eq!(cells.consistency_error(), None);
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
