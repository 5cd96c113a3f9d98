//! State transitions (MODEL.md tick step 2, "Particle states"): the fixing band
//! captures particles, the receding band pins them, and blocked particles that
//! diffused back into the bulk rejoin the flow.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

use crate::model::cell_list::CellList;
use crate::model::components::ColourState;
use crate::model::resources::CaptureTicks;
use crate::model::resources::{Clock, Droplet, FixingRadius, NumericsCounters, TickActivity};
use crate::systems::ParticleQuery;

/// How far inside the band, in particle diameters, a blocked (yellow)
/// particle must have diffused to rejoin the flow (MODEL.md rule 3: `5 d_p`).
pub const YELLOW_TO_GREEN_DIAMETERS: f64 = 5.0;

/// The rules, in order, for a particle that is not red, at centre distance
/// `radius_um` from the axis:
/// 1. `r > R_f + r_p` -> red (for good);
/// 2. else `|r - R_f| <= r_p` -> black;
/// 3. else yellow with `r < R_f - 5 d_p` -> green;
/// 4. otherwise unchanged (a black particle stays black until rule 1).
#[inline]
pub fn next_state(
    state: ColourState,
    radius_um: f64,
    fixing_radius_um: f64,
    particle_radius_um: f64,
) -> ColourState {
    match state {
        ColourState::Red => ColourState::Red,
        _ if radius_um > fixing_radius_um + particle_radius_um => ColourState::Red,
        // Redundant with the arms below (black then falls to `other`), kept to
        // state rule 4: deleting it is an equivalent mutant.
        ColourState::Black => ColourState::Black,
        _ if (radius_um - fixing_radius_um).abs() <= particle_radius_um => ColourState::Black,
        ColourState::Yellow
            if radius_um
                < fixing_radius_um - YELLOW_TO_GREEN_DIAMETERS * 2.0 * particle_radius_um =>
        {
            ColourState::Green
        }
        other => other,
    }
}

/// The bookkeeping the transitions update besides the particles.
#[derive(SystemParam)]
pub struct TransitionRecords<'w> {
    /// The state mirror.
    cells: ResMut<'w, CellList>,
    /// Counts per state and changes, for the fixed-point stop.
    activity: ResMut<'w, TickActivity>,
    /// Band pass-overs.
    counters: ResMut<'w, NumericsCounters>,
    /// The tick each particle turned red, when a trajectory is written.
    capture: Option<ResMut<'w, CaptureTicks>>,
}

/// Applies [`next_state`] to every non-red particle, counts the particles per
/// state into [`TickActivity`], and counts band pass-overs (green or yellow
/// straight to red) into [`NumericsCounters`]. When a trajectory is written,
/// records the tick each particle turns red in [`CaptureTicks`].
pub fn apply_transitions(
    droplet: Res<Droplet>,
    fixing: Res<FixingRadius>,
    clock: Res<Clock>,
    mut records: TransitionRecords,
    mut particles: ParticleQuery,
) {
    let rp = droplet.particle_radius_um;
    let rf = fixing.radius_um;
    let mut counts = [0u64; 4];
    let mut changes = 0;
    let mut passovers = 0;
    for (index, position, mut state) in particles.iter_mut() {
        let old = *state;
        if old != ColourState::Red {
            let new = next_state(old, position.0.length(), rf, rp);
            if new != old {
                if new == ColourState::Red {
                    if old != ColourState::Black {
                        passovers += 1;
                    }
                    if let Some(capture) = records.capture.as_mut() {
                        capture.0[index.0 as usize] = clock.tick as u32;
                    }
                }
                *state.bypass_change_detection() = new;
                records.cells.set_state(index.0, new);
                changes += 1;
            }
        }
        counts[*state as usize] += 1;
    }
    records.activity.counts = counts;
    records.activity.changes += changes;
    records.counters.band_passovers += passovers;
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    const RF: f64 = 10.0;
    const EPS: f64 = 1e-9;

    /// Runs the system once on particles at (x, 0) and returns their new states.
    fn after_transitions(particles: &[(f64, ColourState)]) -> Vec<ColourState> {
        // Spread the particles over y so that they never overlap.
        let placed: Vec<_> = particles
            .iter()
            .enumerate()
            .map(|(k, &(r, s))| {
                let angle_step = 0.4 * k as f64;
                (r * angle_step.cos(), r * angle_step.sin(), s)
            })
            .collect();
        let mut world = world_with(RF, &placed);
        world.run_system_once(apply_transitions).unwrap();
        particles_of(&mut world)
    }

    fn particles_of(world: &mut World) -> Vec<ColourState> {
        particles(world).into_iter().map(|(_, s)| s).collect()
    }

    #[test]
    fn outside_the_band_is_red_just_inside_its_outer_edge_is_black() {
        let states = after_transitions(&[
            (RF + RP + EPS, Green),
            (RF + RP - EPS, Green),
            (RF + RP + EPS, Black),
            (RF + RP - EPS, Yellow),
        ]);
        assert_eq!(states, vec![Red, Black, Red, Black]);
    }

    #[test]
    fn inner_edge_of_the_band() {
        let states = after_transitions(&[
            (RF - RP + EPS, Green),
            (RF - RP - EPS, Green),
            (RF - RP - EPS, Yellow),
        ]);
        assert_eq!(states, vec![Black, Green, Yellow]);
    }

    #[test]
    fn yellow_turns_green_only_five_diameters_inside() {
        let states = after_transitions(&[
            (RF - 5.0 * 2.0 * RP - EPS, Yellow),
            (RF - 5.0 * 2.0 * RP + EPS, Yellow),
        ]);
        assert_eq!(states, vec![Green, Yellow]);
    }

    /// Runs the system once on up to four particles placed on the axes at
    /// exactly the radii given (so that `|p| = r` holds to the last bit).
    fn on_axes(particles: &[(f64, ColourState)]) -> Vec<ColourState> {
        let directions = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)];
        let placed: Vec<_> = particles
            .iter()
            .zip(directions)
            .map(|(&(r, s), (x, y))| (r * x, r * y, s))
            .collect();
        let mut world = world_with(RF, &placed);
        world.run_system_once(apply_transitions).unwrap();
        particles_of(&mut world)
    }

    #[test]
    fn the_band_edges_themselves_are_black() {
        // |r - R_f| <= r_p is black, and only r > R_f + r_p is red.
        for state in [Green, Yellow, Black] {
            assert_eq!(
                on_axes(&[(RF + RP, state), (RF - RP, state)]),
                vec![Black, Black],
                "{state:?} on the band's edges"
            );
        }
        assert_eq!(on_axes(&[(RF + RP + EPS, Black)]), vec![Red]);
    }

    #[test]
    fn yellow_exactly_five_diameters_inside_stays_yellow() {
        // Rule 3 is strict: r < R_f - 5 d_p.
        assert_eq!(
            on_axes(&[(RF - 5.0 * 2.0 * RP, Yellow), (RF - 5.0 * 2.0 * RP, Green)]),
            vec![Yellow, Green]
        );
    }

    #[test]
    fn black_stays_black_until_outside_and_red_is_final() {
        // Black inside the band's inner edge (where green would stay green and
        // yellow would turn green) stays black; red stays red wherever it is,
        // even where any other state would turn black.
        let states = on_axes(&[
            (2.0, Black),
            (RF, Red),
            (RF - RP - EPS, Black),
            (RF + RP, Red),
        ]);
        assert_eq!(states, vec![Black, Red, Black, Red]);
        // The rule itself, for states the system never passes to it.
        for r in [0.0, RF - RP, RF, RF + RP, RF + 2.0 * RP] {
            assert_eq!(next_state(Red, r, RF, RP), Red, "red at r = {r}");
        }
    }

    #[test]
    fn changes_count_every_recolouring_and_nothing_else() {
        let mut world = world_with(
            RF,
            &[(RF, 0.0, Green), (0.0, 2.0, Black), (-3.0, 0.0, Green)],
        );
        world.run_system_once(apply_transitions).unwrap();
        let activity = *world.resource::<TickActivity>();
        assert_eq!(activity.changes, 1, "only the green disc on R_f changed");
        assert_eq!(activity.counts, [1, 0, 2, 0]);
        world.run_system_once(apply_transitions).unwrap();
        assert_eq!(
            world.resource::<TickActivity>().changes,
            1,
            "nothing more changed"
        );
        assert_eq!(world.resource::<NumericsCounters>().band_passovers, 0);
    }

    #[test]
    fn counts_states_and_pass_overs() {
        let mut world = world_with(
            RF,
            &[
                (RF + 2.0, 0.0, Green),
                (0.0, RF + 2.0, Black),
                (0.0, 0.0, Yellow),
                (-RF, 0.0, Green),
            ],
        );
        world.run_system_once(apply_transitions).unwrap();
        let activity = *world.resource::<TickActivity>();
        // yellow on the axis -> green, green on R_f -> black, the two outside -> red
        assert_eq!(activity.counts, [1, 0, 1, 2]);
        assert_eq!(activity.changes, 4);
        assert_eq!(world.resource::<NumericsCounters>().band_passovers, 1);
    }
}
