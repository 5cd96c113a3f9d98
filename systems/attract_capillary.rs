//! Capillary attraction (MODEL.md tick step 5): a black particle, held in the
//! thin film, jumps into contact with its nearest black or red neighbour; this
//! is what grows the chains ("snakes") and dendrites of the deposit.

use bevy_ecs::prelude::*;

use crate::engine::grid::OVERLAP_TOLERANCE;
use crate::engine::parallel::Reach;
use crate::model::components::ColourState;
use crate::model::resources::CapillaryReach;
use crate::systems::{MoveContext, ParticleColumns};

/// For each black particle `i`, finds the nearest other black or red particle
/// `j` with centre distance `<= R_n`. If there is one and they do not already
/// touch, the trial position is `p_j + (r_i + r_j) unit(p_i - p_j)` (`2 r_p`
/// for one size: touching `j` on the line between them); it is accepted if it
/// overlaps no disc but `j`.
pub fn attract_capillary(
    reach: Res<CapillaryReach>,
    mut context: MoveContext,
    mut particles: ParticleColumns,
) {
    let reach_um = reach.reach_um;
    let geometry = *context.grid.geometry();
    // Centre distance of touching discs of two species (the radii summed;
    // `2 r_p`).
    let contact_of = |a: usize, b: usize| geometry.radius_of(a) + geometry.radius_of(b);
    // A jump reads within R_n (the ring walk one cell beyond), checks its
    // landing's block and clears certificates around it.
    let mut units = vec![(); context.domains.count()];
    context.sweep(
        &mut particles,
        Reach::Jumps { reach_um },
        &mut units,
        |task, _| {
            for row in task.rows() {
                if task.state(row) != ColourState::Black {
                    continue;
                }
                let p = task.position(row);
                // Touching a black or red disc, the particle cannot jump: its
                // nearest black or red neighbour is at most that far. The disc it
                // touched last tick (pinned for good) usually still does.
                if let Some(w) = task.witness(row) {
                    let d2 = (task.position(w) - p).length_squared();
                    let contact_um = contact_of(task.species(row), task.species(w));
                    let touching_um = contact_um * (1.0 + OVERLAP_TOLERANCE);
                    if task.state(w).is_pinned() && d2 <= touching_um * touching_um {
                        continue;
                    }
                }
                let Some((partner, distance)) =
                    task.nearest_within(row, reach_um, ColourState::is_pinned)
                else {
                    continue;
                };
                let contact_um = contact_of(task.species(row), task.species(partner));
                if distance <= contact_um * (1.0 + OVERLAP_TOLERANCE) {
                    task.set_witness(row, partner);
                    continue;
                }
                let anchor = task.position(partner);
                let target = anchor + (p - anchor) * (contact_um / distance);
                if task.blocker(row, partner, target).is_none() {
                    task.move_to(row, p, target, distance - contact_um);
                    task.drop_certificates_near(row);
                    task.set_witness(row, partner);
                    task.tally().capillary_jumps += 1;
                    task.tally().changes += 1;
                }
            }
        },
    );
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;
    use glam::DVec2;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::model::resources::{NumericsCounters, TickActivity};
    use crate::systems::test_support::*;

    /// What `attract_capillary` reads: `start`, the reach `reach_um`, `R_f`
    /// = 10 um.
    fn attracting(start: &[(f64, f64, ColourState)], reach_um: f64) -> World {
        BareWorld::new()
            .particles(start)
            .with_resource(CapillaryReach { reach_um })
            .move_context(10.0)
            .build()
    }

    /// [`attracting`] of two species, particle `k` of `kinds[k]`, `R_f` =
    /// 10 um for both.
    fn sized_attracting(start: &[(f64, f64, ColourState)], kinds: &[u8], reach_um: f64) -> World {
        BareWorld::sized()
            .particles(start)
            .species(kinds)
            .with_resource(CapillaryReach { reach_um })
            .move_context(10.0)
            .with_species_table([10.0, 10.0])
            .build()
    }

    fn attract_once(start: &[(f64, f64, ColourState)], reach_um: f64) -> Vec<(DVec2, ColourState)> {
        let mut world = attracting(start, reach_um);
        world.run_system_once(attract_capillary).unwrap();
        particles(&mut world)
    }

    #[test]
    fn snaps_into_contact_with_the_nearest_pinned_particle() {
        let after = attract_once(
            &[(0.0, 0.0, Black), (4.0, 0.0, Red), (0.0, -6.0, Black)],
            7.0,
        );
        assert_eq!(after[0], (DVec2::new(3.0, 0.0), Black));
        assert_eq!(after[1], (DVec2::new(4.0, 0.0), Red));
        // The third particle then sees particle 0 at its new place, 6.7 um away,
        // nearer than the red one at 7.2 um.
        let anchor = DVec2::new(3.0, 0.0);
        let expected = anchor + (DVec2::new(0.0, -6.0) - anchor).normalize();
        assert!((after[2].0 - expected).length() < 1e-12, "{:?}", after[2].0);
    }

    #[test]
    fn ignores_green_and_yellow_and_anything_beyond_the_reach() {
        let after = attract_once(
            &[
                (0.0, 0.0, Black),
                (2.0, 0.0, Green),
                (0.0, 2.0, Yellow),
                (-7.01, 0.0, Red),
            ],
            7.0,
        );
        assert_eq!(after[0].0, DVec2::ZERO);
    }

    #[test]
    fn the_nearest_pinned_particle_wins_not_the_lowest_index() {
        // Particle 0 (red, 5 um away) has the lower index; particle 1 (red,
        // 3 um away) is nearer: the black particle 2 snaps to particle 1.
        let after = attract_once(&[(5.0, 0.0, Red), (0.0, 3.0, Red), (0.0, 0.0, Black)], 7.0);
        assert_eq!(after[2].0, DVec2::new(0.0, 2.0));
    }

    #[test]
    fn jumps_are_counted_as_jumps_and_as_changes() {
        let start = [(0.0, 0.0, Black), (4.0, 0.0, Red), (-8.0, 8.0, Black)];
        let mut world = attracting(&start, 7.0);
        world.run_system_once(attract_capillary).unwrap();
        // Particle 0 jumps; particle 2 has nobody within reach.
        assert_eq!(world.resource::<NumericsCounters>().capillary_jumps, 1);
        assert_eq!(world.resource::<TickActivity>().changes, 1);
        world.run_system_once(attract_capillary).unwrap();
        assert_eq!(
            world.resource::<NumericsCounters>().capillary_jumps,
            1,
            "touching: no jump"
        );
    }

    #[test]
    fn a_jump_clears_certificates_within_2_25_contacts_of_its_landing_only() {
        // r_p = 0.35 um (a contact of 0.7 um, so 2.25 contacts = 1.575 um is
        // told apart from 2.25 + contact and 2.25 / contact): the black disc
        // at the origin jumps onto the red one at (2, 0), landing at (1.3, 0).
        let scene = test_scene(1)
            .with(|s| s.particles.radius_um = 0.35)
            .unwrap();
        let discs = [
            (0.0, 0.0, Black),
            (2.0, 0.0, Red),
            (1.3, 1.5, Green),  // 1.5 um from the landing: cleared
            (1.3, -2.0, Green), // 2.0 um from it: kept
        ];
        let mut world = BareWorld::of(scene)
            .particles(&discs)
            .with_resource(CapillaryReach { reach_um: 7.0 })
            .move_context(15.0)
            .build();
        {
            let mut clearances = world.resource_mut::<crate::engine::clearance::Clearances>();
            let (_, certificates) = clearances.parts_mut();
            certificates.budget_um.copy_from_slice(&[0.3; 4]);
        }
        world.run_system_once(attract_capillary).unwrap();
        assert_eq!(particles(&mut world)[0].0, DVec2::new(1.3, 0.0));
        let mut clearances = world.resource_mut::<crate::engine::clearance::Clearances>();
        let (_, certificates) = clearances.parts_mut();
        let none = crate::engine::clearance::NO_CERTIFICATE;
        // The red partner, 0.7 um from the landing, is within reach too.
        let budgets = certificates.budget_um.to_vec();
        let ids: Vec<u32> = world
            .query::<&crate::model::components::ParticleId>()
            .iter(&world)
            .map(|id| id.0)
            .collect();
        let mut by_id = [0.0; 4];
        for (row, id) in ids.iter().enumerate() {
            by_id[*id as usize] = budgets[row];
        }
        assert_eq!(by_id, [none, none, none, 0.3]);
    }

    #[test]
    fn reach_is_inclusive() {
        let after = attract_once(&[(0.0, 0.0, Black), (-7.0, 0.0, Red)], 7.0);
        assert_eq!(after[0].0, DVec2::new(-6.0, 0.0));
    }

    #[test]
    fn does_not_move_into_a_third_particle() {
        // The contact point (3, 0) next to the red disc at (4, 0) is taken by a green disc.
        let start = [(0.0, 0.0, Black), (4.0, 0.0, Red), (2.5, 0.0, Green)];
        let after = attract_once(&start, 7.0);
        assert_eq!(after[0].0, DVec2::ZERO);
    }

    #[test]
    fn particles_already_touching_do_not_jump_even_by_rounding() {
        // At exactly the contact distance (and within its 1e-9 tolerance) the
        // pair already touches: no jump, no change counted.
        for gap in [1.0, 1.0 + 0.5e-9] {
            let mut world = attracting(&[(0.0, 0.0, Black), (gap, 0.0, Red)], 7.0);
            world.run_system_once(attract_capillary).unwrap();
            assert_eq!(particles(&mut world)[0].0, DVec2::ZERO, "gap {gap}");
            assert_eq!(world.resource::<NumericsCounters>().capillary_jumps, 0);
        }
        // Just beyond the tolerance it jumps into exact contact.
        let after = attract_once(&[(0.0, 0.0, Black), (1.0 + 2e-9, 0.0, Red)], 7.0);
        assert!(
            (after[0].0 - DVec2::new(2e-9, 0.0)).length() < 1e-15,
            "{:?}",
            after[0].0
        );
    }

    #[test]
    fn touching_particles_stay_and_green_and_red_never_jump() {
        let start = [
            (0.0, 0.0, Black),
            (1.0, 0.0, Red),
            (5.0, 5.0, Green),
            (5.0, 3.0, Red),
        ];
        let after = attract_once(&start, 7.0);
        for (k, &(x, y, s)) in start.iter().enumerate() {
            assert_eq!(after[k], (DVec2::new(x, y), s), "particle {k}");
        }
    }

    #[test]
    fn a_small_disc_lands_touching_a_large_one_at_the_sum_of_the_radii() {
        // Small black at the origin, large red 4 um away: it lands 0.75 um
        // (0.25 + 0.5) from the red centre; then a large black lands 1.0 um
        // from the other large red one.
        let start = [
            (0.0, 0.0, Black),
            (4.0, 0.0, Red),
            (0.0, -6.0, Red),
            (3.0, -6.0, Black),
        ];
        let mut world = sized_attracting(&start, &[0, 1, 1, 1], 5.0);
        world.run_system_once(attract_capillary).unwrap();
        let after = particles(&mut world);
        assert!(
            (after[0].0 - DVec2::new(3.25, 0.0)).length() < 1e-12,
            "{:?}",
            after[0].0
        );
        assert!(
            (after[3].0 - DVec2::new(1.0, -6.0)).length() < 1e-12,
            "{:?}",
            after[3].0
        );
        // Touching now: a second pass moves nobody.
        world.run_system_once(attract_capillary).unwrap();
        assert_eq!(particles(&mut world), after);
    }

    #[test]
    fn a_short_jump_of_a_sized_disc_is_not_blocked_by_the_disc_itself() {
        // A small black disc 0.9 um from a large red one lands 0.15 um away,
        // well inside its own old disc: the scan of the landing skips it.
        let start = [(0.0, 0.0, Black), (0.9, 0.0, Red)];
        let mut world = sized_attracting(&start, &[0, 1], 5.0);
        world.run_system_once(attract_capillary).unwrap();
        let after = particles(&mut world);
        assert!(
            (after[0].0 - DVec2::new(0.15, 0.0)).length() < 1e-12,
            "{:?}",
            after[0].0
        );
    }
}
