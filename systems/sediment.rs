//! Sedimentation (MODEL.md "The vertical", tick step 4c, with
//! `sedimentation: true`): green and yellow particles settle at their Stokes
//! velocity onto the substrate.

use bevy_ecs::prelude::*;

use crate::engine::parallel::Crew;
use crate::model::components::ColourState;
use crate::model::contact_line::ContactLine;
use crate::model::lubrication::{Vertical, film_now, into_range};
use crate::model::resources::{Clock, Droplet};
use crate::model::species::{SpeciesTable, radius_of};
use crate::systems::{HeightColumns, for_each_height};

/// Lowers each green or yellow particle not captured by the surface by
/// `v_s,i dt` um (`v_s,i = v_s (a_i / a_1)^2`; a lighter-than-liquid
/// particle rises), and puts it back into `[r_p, h - r_p]`: it stops on the
/// substrate at `z = r_p`.
pub fn sediment(
    clock: Res<Clock>,
    droplet: Res<Droplet>,
    line: Option<Res<ContactLine>>,
    vertical: Res<Vertical>,
    species: Option<Res<SpeciesTable>>,
    crew: Option<Res<Crew>>,
    mut particles: HeightColumns,
) {
    let film = film_now(&droplet, clock.tick_time_s(), line.as_deref());
    let first_um = droplet.particle_radius_um;
    let drop_um = vertical.settling_um_per_s * clock.time_step_s;
    let species = species.as_deref();
    for_each_height(
        crew.as_deref(),
        &mut particles,
        |_, position, state, kind, height| {
            if !matches!(state, ColourState::Green | ColourState::Yellow) || height.captured {
                return;
            }
            let radius = radius_of(&droplet, species, kind);
            let scale = (radius / first_um) * (radius / first_um);
            let range = film.range_at_squared(position.length_squared(), radius);
            height.z_um = into_range(height.z_um - drop_um * scale, range);
        },
    );
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    /// What `sediment` reads: `start` at heights `heights_um`, settling, at
    /// tick 1.
    fn settling_world(start: &[(f64, f64, ColourState)], heights_um: &[f64]) -> World {
        BareWorld::vertical("(sedimentation: true)")
            .particles(start)
            .heights(heights_um)
            .clock(1)
            .droplet()
            .vertical_flow()
            .build()
    }

    #[test]
    fn free_particles_sink_at_the_stokes_velocity_and_stop_on_the_substrate() {
        // Silica of 0.5 um in water: v_s = 0.655 um/s, 6.55e-4 um per tick.
        let start = [(0.0, 0.0, Green), (3.0, 0.0, Yellow), (-3.0, 0.0, Black)];
        let mut world = settling_world(&start, &[3.0, 0.5002, 0.5]);
        let v = world.resource::<Vertical>().settling_um_per_s;
        assert!((v - 0.6548).abs() < 1e-3, "{v}");
        world.run_system_once(sediment).unwrap();
        let z = heights(&mut world);
        assert!((z[0] - (3.0 - v * 1e-3)).abs() < 1e-15);
        assert_eq!(z[1], 0.5, "stops at r_p");
        assert_eq!(z[2], 0.5);
    }

    #[test]
    fn a_huge_time_step_lands_on_the_substrate_not_below() {
        let mut world = settling_world(&[(0.0, 0.0, Green)], &[4.0]);
        world.resource_mut::<Clock>().time_step_s = 1e6;
        world.run_system_once(sediment).unwrap();
        assert_eq!(heights(&mut world)[0], 0.5);
    }
}
