//! The free surface (MODEL.md "The vertical", tick step 4d, always in a
//! scene with a `vertical` section): the descending surface pushes down what
//! lies against it, the band's particles rest on the substrate, and with
//! `surface_capture` the surface keeps the particles that reach it.

use bevy_ecs::prelude::*;

use glam::DVec2;

use crate::engine::parallel::Crew;
use crate::model::components::{ColourState, Height, Species};
use crate::model::contact_line::ContactLine;
use crate::model::lubrication::{Film, Vertical, film_now, into_range};
use crate::model::resources::{Clock, Droplet};
use crate::model::species::{SpeciesTable, radius_of};
use crate::systems::{HeightColumns, for_each_height};

/// Relative distance to the top of the range, of `h`, within which the
/// surface captures a particle.
const CAPTURE_TOLERANCE: f64 = 1e-9;

/// Puts every particle's `z` into `[r_p, h - r_p]` of the tick's film;
/// with capture on, a green or yellow particle at the top (within `1e-9 h`)
/// is captured and a captured one held at the top; where `h < 2 r_p` the
/// range is `r_p` alone and a captured particle is released onto the
/// substrate.
pub fn follow_free_surface(
    clock: Res<Clock>,
    droplet: Res<Droplet>,
    line: Option<Res<ContactLine>>,
    vertical: Res<Vertical>,
    species: Option<Res<SpeciesTable>>,
    crew: Option<Res<Crew>>,
    mut particles: HeightColumns,
) {
    let surface = Surface {
        film: film_now(&droplet, clock.tick_time_s(), line.as_deref()),
        capture: vertical.surface_capture,
        droplet: &droplet,
        species: species.as_deref(),
    };
    for_each_height(
        crew.as_deref(),
        &mut particles,
        |_, position, state, kind, height| surface.follow(position, state, kind, height),
    );
}

/// The tick's film and what the surface does at it.
struct Surface<'a> {
    film: Film,
    /// Whether the surface captures what reaches it.
    capture: bool,
    droplet: &'a Droplet,
    species: Option<&'a SpeciesTable>,
}

impl Surface<'_> {
    /// Puts the height of a particle at `position` (um) into the range.
    #[inline]
    fn follow(
        &self,
        position: DVec2,
        state: ColourState,
        kind: Option<&Species>,
        height: &mut Height,
    ) {
        if height.aloft && state == ColourState::Red {
            // Stacked on the layer (passing over): it rests there for good.
            return;
        }
        let radius = radius_of(self.droplet, self.species, kind);
        let s = position.length_squared();
        let (low, high) = self.film.range_at_squared(s, radius);
        let free = matches!(state, ColourState::Green | ColourState::Yellow);
        let at_top = height.z_um >= high - CAPTURE_TOLERANCE * self.film.height_at_squared(s);
        if self.capture && free && at_top {
            height.captured = true;
            height.surface_carried = true;
        }
        if high <= low {
            height.captured = false;
        }
        height.z_um = if height.captured {
            high
        } else {
            into_range(height.z_um, (low, high))
        };
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    fn captured(world: &mut World) -> Vec<bool> {
        crate::model::particle::rows_by_id(world)
            .iter()
            .map(|r| r.height.captured)
            .collect()
    }

    /// What `follow_free_surface` reads: `start` at heights `heights_um` in
    /// the scene of the `vertical` section `section`, at tick `tick`.
    fn surface_world(
        start: &[(f64, f64, ColourState)],
        section: &str,
        heights_um: &[f64],
        tick: u64,
    ) -> World {
        BareWorld::vertical(section)
            .particles(start)
            .heights(heights_um)
            .clock(tick)
            .droplet()
            .vertical_flow()
            .build()
    }

    #[test]
    fn the_descending_surface_pushes_down_and_the_band_rests_on_the_substrate() {
        // At t = 0.5 s the film at the axis is half its initial 5.24 um.
        let start = [(0.0, 0.0, Green), (19.0, 0.0, Black)];
        let mut world = surface_world(&start, "()", &[4.5, 0.9], 501);
        world.run_system_once(follow_free_surface).unwrap();
        let z = heights(&mut world);
        let top = 30f64.to_radians() * 0.5 * 20.0 / 2.0 - RP;
        assert!((z[0] - top).abs() < 1e-12, "{}", z[0]);
        assert_eq!(z[1], RP, "h < 2 r_p at r = 19 um");
        assert_eq!(captured(&mut world), [false, false], "no capture asked");
    }

    #[test]
    fn each_row_of_every_chunk_takes_its_own_range_on_any_crew() {
        // More rows than three chunks, each at its own radius, all above the
        // film: each comes down to the top of its own range, on one thread and
        // on a crew of two.
        let count = 3 * crate::systems::HEIGHT_CHUNK_ROWS + 17;
        let start = lattice_within(count, 19.4);
        for crew in [None, Some(Crew::new(2))] {
            let mut world = surface_world(&start, "()", &vec![100.0; count], 1);
            let film = film_now(world.resource::<Droplet>(), 0.0, None);
            if let Some(crew) = crew {
                world.insert_resource(crew);
            }
            world.run_system_once(follow_free_surface).unwrap();
            for (k, z) in heights(&mut world).into_iter().enumerate() {
                let (x, y, _) = start[k];
                let top = film.range_at_squared(x * x + y * y, RP).1;
                assert_eq!(z, top, "particle {k} at ({x}, {y}) um");
            }
        }
    }

    #[test]
    fn with_capture_the_surface_keeps_what_reaches_it() {
        let start = [(0.0, 0.0, Green), (5.0, 0.0, Green), (-5.0, 0.0, Red)];
        let mut world = surface_world(&start, "(surface_capture: true)", &[4.9, 2.0, 0.5], 1);
        world.run_system_once(follow_free_surface).unwrap();
        assert_eq!(captured(&mut world), [true, false, false]);
        // Held at the top as the film thins.
        world.resource_mut::<Clock>().tick = 301;
        world.run_system_once(follow_free_surface).unwrap();
        let top = 30f64.to_radians() * 0.7 * 20.0 / 2.0 - RP;
        assert!((heights(&mut world)[0] - top).abs() < 1e-12);
        // Released onto the substrate once the film is thinner than it.
        world.resource_mut::<Clock>().tick = 950;
        world.run_system_once(follow_free_surface).unwrap();
        assert_eq!(heights(&mut world)[0], RP);
        assert_eq!(captured(&mut world), [false, false, false]);
        // Each stays marked as carried by the surface: the first, and the
        // second, which the descending surface reached by tick 301; the red
        // one never.
        let carried: Vec<bool> = crate::model::particle::rows_by_id(&mut world)
            .iter()
            .map(|r| r.height.surface_carried)
            .collect();
        assert_eq!(carried, [true, true, false]);
    }
}
