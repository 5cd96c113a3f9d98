//! Diffusion in `z` (MODEL.md "The vertical", tick step 3b, after the
//! planar diffusion): a fixed step up or down for green and yellow particles,
//! reflected at the substrate and at the free surface.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

use crate::engine::parallel::Crew;
use crate::model::components::{ColourState, Height};
use crate::model::contact_line::ContactLine;
use crate::model::lubrication::{VerticalStream, film_now, reflected};
use crate::model::resources::{Clock, DiffusionStep, Droplet};
use crate::model::species::{SpeciesTable, StepLengths};
use crate::systems::{HeightColumns, for_each_height};

/// What the walk reads: the tick's film (clock, drop, line) and the step
/// lengths (the planar step, the species).
#[derive(SystemParam)]
pub struct WalkInputs<'w> {
    clock: Res<'w, Clock>,
    droplet: Res<'w, Droplet>,
    line: Option<Res<'w, ContactLine>>,
    step: Res<'w, DiffusionStep>,
    species: Option<Res<'w, SpeciesTable>>,
}

/// Steps each green or yellow particle that the surface has not captured
/// by `+-l / sqrt(2)` um in `z` (`l` its planar step, so that every axis
/// has the same variance), the sign one draw of the vertical stream, rows in
/// sweep order; reflected at `r_p` and `h - r_p` of the tick's film. The
/// signs are drawn first, in that order; the steps then run in chunks of
/// rows side by side on the crew (each row's from its own sign and place).
pub fn diffuse_vertical(
    inputs: WalkInputs,
    crew: Option<Res<Crew>>,
    mut stream: ResMut<VerticalStream>,
    mut particles: HeightColumns,
    mut upward: Local<Vec<bool>>,
) {
    let WalkInputs {
        clock,
        droplet,
        line,
        step,
        species,
    } = inputs;
    let film = film_now(&droplet, clock.tick_time_s(), line.as_deref());
    let lengths = StepLengths::of(step.length_um, species.as_deref());
    let radius = |kind: usize| {
        species
            .as_deref()
            .map_or(droplet.particle_radius_um, |t| t.radius_um[kind])
    };
    // One draw per walking row, in row order: the stream's order. Kept in
    // the system's state, so a tick allocates nothing once it has grown.
    upward.clear();
    upward.extend(
        particles
            .iter()
            .map(|(_, state, _, height)| walks(*state, height) && stream.sign()),
    );
    let upward = &*upward;
    for_each_height(
        crew.as_deref(),
        &mut particles,
        |row, position, state, kind, height| {
            if !walks(state, height) {
                return;
            }
            let kind = kind.map_or(0, |s| s.0 as usize);
            let z_step = lengths.get(kind) * std::f64::consts::FRAC_1_SQRT_2;
            let range = film.range_at_squared(position.length_squared(), radius(kind));
            let z = if upward[row] {
                height.z_um + z_step
            } else {
                height.z_um - z_step
            };
            height.z_um = reflected(z, range);
        },
    );
}

/// Whether a particle walks in `z`: green or yellow, and not held by the
/// surface.
#[inline]
fn walks(state: ColourState, height: &Height) -> bool {
    matches!(state, ColourState::Green | ColourState::Yellow) && !height.captured
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    /// What `diffuse_vertical` reads: `start` at heights `heights_um`, at
    /// tick 1, the test droplet's step, the vertical stream seeded 1.
    fn vertical_walk(start: &[(f64, f64, ColourState)], heights_um: &[f64]) -> World {
        BareWorld::vertical("()")
            .particles(start)
            .heights(heights_um)
            .clock(1)
            .droplet()
            .diffusion_step()
            .vertical_stream(1)
            .build()
    }

    #[test]
    fn free_particles_step_the_fixed_length_and_stay_in_the_film() {
        // The test droplet: R = 20 um, 30 degrees: h(0) = 5.24 um; r_p = 0.5.
        let start = [(0.0, 0.0, Green), (3.0, 0.0, Yellow), (-3.0, 0.0, Red)];
        let mut world = vertical_walk(&start, &[2.0, 4.61, 0.5]);
        let step = world.resource::<DiffusionStep>().length_um * std::f64::consts::FRAC_1_SQRT_2;
        for _ in 0..2000 {
            let before = heights(&mut world);
            world.run_system_once(diffuse_vertical).unwrap();
            let after = heights(&mut world);
            let top = |r: f64| 30f64.to_radians() * (400.0 - r * r) / 40.0 - 0.5;
            for (k, r) in [(0usize, 0.0), (1, 3.0)] {
                assert!((0.5..=top(r)).contains(&after[k]), "{k}: {}", after[k]);
                let moved = (after[k] - before[k]).abs();
                // a full step, or a reflected one (shorter) at an end
                assert!(moved <= step * (1.0 + 1e-12), "{k}: {moved}");
            }
            assert_eq!(after[2], 0.5, "red does not diffuse");
        }
    }

    #[test]
    fn every_chunk_steps_its_own_rows_by_the_signs_drawn_in_row_order() {
        // More rows than three chunks, every third one red (no draw): each
        // walking row steps by the sign of its own draw, taken in row order,
        // on one thread and on a crew of two.
        let count = 3 * crate::systems::HEIGHT_CHUNK_ROWS + 17;
        let mut start = lattice_within(count, 19.4);
        for disc in start.iter_mut().step_by(3) {
            disc.2 = Red;
        }
        let z0: Vec<f64> = (0..count).map(|k| 0.5 + (k % 10) as f64 * 0.4).collect();
        for crew in [None, Some(Crew::new(2))] {
            let mut world = vertical_walk(&start, &z0);
            if let Some(crew) = crew {
                world.insert_resource(crew);
            }
            let step =
                world.resource::<DiffusionStep>().length_um * std::f64::consts::FRAC_1_SQRT_2;
            let film = film_now(world.resource::<Droplet>(), 0.0, None);
            world.run_system_once(diffuse_vertical).unwrap();
            let mut stream = VerticalStream::seeded(1);
            for (k, z) in heights(&mut world).into_iter().enumerate() {
                let (x, y, state) = start[k];
                if state == Red {
                    assert_eq!(z, z0[k], "{k}: red does not walk");
                    continue;
                }
                let up = stream.sign();
                let moved = if up { z0[k] + step } else { z0[k] - step };
                let expected = reflected(moved, film.range_at_squared(x * x + y * y, 0.5));
                assert_eq!(z, expected, "{k} at ({x}, {y}) um");
            }
        }
    }

    #[test]
    fn the_walk_has_the_planar_variance_per_axis_in_z() {
        // Far from both ends, n steps of l / sqrt(2): variance n l^2 / 2.
        let n = 400;
        let mut sum2 = 0.0;
        let runs = 200;
        let mut world = vertical_walk(&[(0.0, 0.0, Green)], &[2.6]);
        let l = world.resource::<DiffusionStep>().length_um;
        for _ in 0..runs {
            set_heights(&mut world, &[2.6]);
            for _ in 0..n {
                world.run_system_once(diffuse_vertical).unwrap();
            }
            sum2 += (heights(&mut world)[0] - 2.6).powi(2);
        }
        let var = sum2 / runs as f64;
        let expected = n as f64 * l * l / 2.0;
        // the sample variance of 200 runs has a relative sd of sqrt(2/200) = 0.1
        assert!((var / expected - 1.0).abs() < 0.4, "{var} vs {expected}");
    }
}
