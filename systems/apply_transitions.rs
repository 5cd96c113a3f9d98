//! State transitions (MODEL.md tick step 2, "Particle states"): the fixing band
//! captures particles, the receding band pins them, and blocked particles that
//! diffused back into the bulk rejoin the flow.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

use crate::engine::parallel::{Crew, map_chunks};
use crate::model::components::{CaptureTick, ColourState, Height, Position, Species};
use crate::model::resources::{Clock, Droplet, FixingRadius, NumericsCounters, TickActivity};
use crate::model::species::{SizeBands, SpeciesTable};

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
    /// Counts per state and changes, for the fixed-point stop.
    activity: ResMut<'w, TickActivity>,
    /// Band pass-overs.
    counters: ResMut<'w, NumericsCounters>,
}

/// The columns the transitions read and write: position, state, species,
/// capture tick and height (the last three only where the world has them).
type TransitionColumns = (
    &'static Position,
    &'static mut ColourState,
    Option<&'static Species>,
    Option<&'static mut CaptureTick>,
    Option<&'static Height>,
);

/// Rows per parallel chunk of the transitions (each row is independent).
const CHUNK_ROWS: usize = 2048;

/// What one chunk of rows did: counts per state, changes, pass-overs.
#[derive(Default, Clone, Copy)]
struct ChunkTally {
    counts: [u64; 4],
    changes: u64,
    passovers: u64,
}

impl ChunkTally {
    fn add(mut self, other: Self) -> Self {
        for (a, b) in self.counts.iter_mut().zip(other.counts) {
            *a += b;
        }
        self.changes += other.changes;
        self.passovers += other.passovers;
        self
    }
}

/// Chunk `k` of a column of rows (empty if the column is).
fn chunk<T>(column: &[T], k: usize) -> &[T] {
    column
        .get(k * CHUNK_ROWS..)
        .map_or(&[][..], |rest| &rest[..rest.len().min(CHUNK_ROWS)])
}

/// One chunk of rows: positions, species (empty for one species) and
/// heights (empty in a flat world).
struct Chunk<'a> {
    positions: &'a [Position],
    species: &'a [Species],
    heights: &'a [Height],
}

/// Applies [`next_state`] to the non-red particles of one chunk of rows
/// (not to those aloft, which passing over keeps out of the layer: MODEL.md
/// "Passing over"), recording the tick of each capture when `capture` is
/// given.
fn transition_chunk(
    chunk: Chunk,
    states: &mut [ColourState],
    capture: Option<&mut [CaptureTick]>,
    bands: &SizeBands,
    tick: u32,
) -> ChunkTally {
    if chunk.species.is_empty() {
        transition_rows::<false>(chunk, states, capture, bands, tick)
    } else {
        transition_rows::<true>(chunk, states, capture, bands, tick)
    }
}

/// [`transition_chunk`] compiled for several sizes (`SIZED`: each
/// particle's own band) or for one.
#[inline]
fn transition_rows<const SIZED: bool>(
    Chunk {
        positions,
        species,
        heights,
    }: Chunk,
    states: &mut [ColourState],
    mut capture: Option<&mut [CaptureTick]>,
    bands: &SizeBands,
    tick: u32,
) -> ChunkTally {
    let mut tally = ChunkTally::default();
    for (row, (position, state)) in positions.iter().zip(states.iter_mut()).enumerate() {
        let old = *state;
        if old != ColourState::Red && !heights.get(row).is_some_and(|h| h.aloft) {
            let band = bands.get(if SIZED { species[row].0 as usize } else { 0 });
            let (rf, rp) = (band.fixing_radius_um, band.particle_radius_um);
            let new = next_state(old, position.0.length(), rf, rp);
            if new != old {
                if new == ColourState::Red {
                    if old != ColourState::Black {
                        tally.passovers += 1;
                    }
                    if let Some(capture) = capture.as_mut() {
                        capture[row] = CaptureTick(tick);
                    }
                }
                *state = new;
                tally.changes += 1;
            }
        }
        tally.counts[*state as usize] += 1;
    }
    tally
}

/// Applies [`next_state`] to every non-red particle, counts the particles per
/// state into [`TickActivity`], and counts band pass-overs (green or yellow
/// straight to red) into [`NumericsCounters`]. When a trajectory is written,
/// records the tick each particle turns red in its [`CaptureTick`] (with a trajectory). Each row is
/// independent, so chunks of rows run in parallel.
pub fn apply_transitions(
    droplet: Res<Droplet>,
    fixing: Res<FixingRadius>,
    clock: Res<Clock>,
    species: Option<Res<SpeciesTable>>,
    crew: Option<Res<Crew>>,
    mut records: TransitionRecords,
    mut particles: Query<TransitionColumns>,
) {
    let bands = SizeBands::of(&droplet, &fixing, species.as_deref());
    let tick = clock.tick as u32;
    let mut total = ChunkTally::default();
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    if let Some((positions, mut states, kinds, mut capture, heights)) = tables.next() {
        let states = states.bypass_change_detection();
        // One chunk of the species and height columns per chunk of rows
        // (none for one species, none in a flat world).
        let (kinds, heights) = (kinds.unwrap_or(&[]), heights.unwrap_or(&[]));
        let bands = &bands;
        let capture = match capture.as_mut() {
            Some(capture) => capture.bypass_change_detection(),
            None => &mut [][..],
        };
        total = map_chunks(
            crew.as_deref(),
            (states, capture),
            CHUNK_ROWS,
            |k, s, c| {
                let rows = Chunk {
                    positions: &positions[k * CHUNK_ROWS..k * CHUNK_ROWS + s.len()],
                    species: chunk(kinds, k),
                    heights: chunk(heights, k),
                };
                let c = (!c.is_empty()).then_some(c);
                transition_chunk(rows, s, c, bands, tick)
            },
            ChunkTally::add,
        );
    }
    records.activity.counts = total.counts;
    records.activity.changes += total.changes;
    records.counters.band_passovers += total.passovers;
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    const RF: f64 = 10.0;
    const EPS: f64 = 1e-9;

    /// What `apply_transitions` reads: `discs` at tick 1, `R_f` = `RF`.
    fn transitions_world(discs: &[(f64, f64, ColourState)]) -> World {
        BareWorld::new()
            .particles(discs)
            .droplet()
            .fixing_radius(RF)
            .clock(1)
            .transition_records()
            .build()
    }

    #[test]
    fn a_particle_aloft_keeps_its_state_and_is_counted() {
        // In the band and beyond it: the one in the layer turns black, the
        // one aloft (passing over) stays green; each counted in its state.
        let discs = [(RF, 0.0, Green), (0.0, RF, Green), (RF + 1.0, 0.0, Green)];
        let mut world = BareWorld::new()
            .particles(&discs)
            .heights(&[0.5, 2.0, 2.0])
            .droplet()
            .fixing_radius(RF)
            .clock(1)
            .transition_records()
            .build();
        crate::model::particle::write(&mut world, |columns| {
            columns.heights[1].aloft = true;
            columns.heights[2].aloft = true;
        });
        world.run_system_once(apply_transitions).unwrap();
        let states = crate::model::particle::read(&mut world, |p| p.states.to_vec());
        assert_eq!(states, [Black, Green, Green]);
        let activity = world.resource::<TickActivity>();
        assert_eq!((activity.counts, activity.changes), ([2, 0, 1, 0], 1));
    }

    /// [`transitions_world`] of two species, particle `k` of `kinds[k]`, the
    /// species' fixing radii `fixing_radii_um`.
    fn sized_transitions_world(
        discs: &[(f64, f64, ColourState)],
        kinds: &[u8],
        fixing_radii_um: [f64; 2],
    ) -> World {
        BareWorld::sized()
            .particles(discs)
            .species(kinds)
            .droplet()
            .clock(1)
            .with_species_table(fixing_radii_um)
            .transition_records()
            .build()
    }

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
        let mut world = transitions_world(&placed);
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
        let mut world = transitions_world(&placed);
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
        let mut world =
            transitions_world(&[(RF, 0.0, Green), (0.0, 2.0, Black), (-3.0, 0.0, Green)]);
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
        let mut world = transitions_world(&[
            (RF + 2.0, 0.0, Green),
            (0.0, RF + 2.0, Black),
            (0.0, 0.0, Yellow),
            (-RF, 0.0, Green),
            (0.0, -RF - 2.0, Yellow),
        ]);
        world.run_system_once(apply_transitions).unwrap();
        let activity = *world.resource::<TickActivity>();
        // yellow on the axis -> green, green on R_f -> black, the three outside -> red
        assert_eq!(activity.counts, [1, 0, 1, 3]);
        assert_eq!(activity.changes, 5);
        // Green and yellow straight to red pass over the band; black to red does not.
        assert_eq!(world.resource::<NumericsCounters>().band_passovers, 2);
    }

    #[test]
    fn each_species_is_captured_by_its_own_band() {
        // Small (r 0.25) band around 10, large (r 0.5) band around 9: at r =
        // 9.4 a large disc is black (|9.4 - 9| <= 0.5) and a small one green;
        // at r = 9.55 + 0.5 (beyond 9 + 0.5) a large one is red, a small one
        // black (|10.05 - 10| <= 0.25).
        let start = [
            (9.4, 0.0, Green),
            (0.0, 9.4, Green),
            (-10.05, 0.0, Green),
            (0.0, -10.05, Green),
        ];
        let mut world = sized_transitions_world(&start, &[1, 0, 1, 0], [10.0, 9.0]);
        world.run_system_once(apply_transitions).unwrap();
        assert_eq!(particles_of(&mut world), vec![Black, Green, Red, Black]);
        // Yellow turns green five of its own diameters inside its band.
        let start = [
            (10.0 - 2.5 - EPS, 0.0, Yellow),
            (0.0, 9.0 - 5.0 + EPS, Yellow),
        ];
        let mut world = sized_transitions_world(&start, &[0, 1], [10.0, 9.0]);
        world.run_system_once(apply_transitions).unwrap();
        assert_eq!(particles_of(&mut world), vec![Green, Yellow]);
    }

    #[test]
    fn each_chunk_of_rows_reads_its_own_species() {
        // More rows than one chunk, in the order given: rows 0..CHUNK_ROWS
        // small (r 0.25), the rest large (r 0.5). The first row of the second
        // chunk is a large disc at r = 89.8: black in the large band (around
        // 90), green if it were read with the first chunk's species (small,
        // band around 100).
        let count = CHUNK_ROWS + 101;
        let scene = crate::scene::parse_scene(
            &format!(
                "Scene(name: \"chunks\", droplet: (contact_radius_um: 150.0, contact_angle_deg: 30.0, \
                 drying_time_s: 1.0), particles: (species: [(name: \"small\", count: {CHUNK_ROWS}, radius_um: 0.25), \
                 (name: \"large\", count: 101, radius_um: 0.5)]), effects: (diffusion: false, \
                 advection: false, capillary_attraction: false), time_step_s: 1e-3, seed: 1)"
            ),
            "unit test",
        )
        .unwrap();
        let mut discs: Vec<(f64, f64, ColourState)> = (-60..=60)
            .flat_map(|i| (-60..=60).map(move |j| (i as f64 * 1.2, j as f64 * 1.2, Green)))
            .filter(|&(x, y, _)| (x * x + y * y).sqrt() < 70.0)
            .take(count)
            .collect();
        discs[CHUNK_ROWS] = (89.8, 0.0, Green);
        let mut species = vec![0u8; CHUNK_ROWS];
        species.resize(count, 1);
        let mut world = BareWorld::of(scene)
            .particles(&discs)
            .species(&species)
            .droplet()
            .clock(1)
            .with_species_table([100.0, 90.0])
            .transition_records()
            .build();
        world.run_system_once(apply_transitions).unwrap();
        let mut states = world.query::<&ColourState>();
        let after: Vec<ColourState> = states.iter(&world).copied().collect();
        assert_eq!(
            after[CHUNK_ROWS], Black,
            "the large probe in the second chunk"
        );
        assert!(
            after
                .iter()
                .enumerate()
                .all(|(k, s)| k == CHUNK_ROWS || *s == Green)
        );
    }
}
