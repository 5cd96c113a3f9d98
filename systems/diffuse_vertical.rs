//! Diffusion in `z` (MODEL.md "The vertical", tick step 3b, after the
//! planar diffusion): a fixed step up or down for green and yellow particles,
//! reflected at the substrate and at the free surface.

use bevy_ecs::prelude::*;

use crate::model::components::{ColourState, Height, Position, Species};
use crate::model::contact_line::ContactLine;
use crate::model::lubrication::{VerticalStream, film_now, reflected};
use crate::model::resources::{Clock, DiffusionStep, Droplet};
use crate::model::species::{SpeciesTable, StepLengths};

/// Steps each green or yellow particle that the surface has not captured
/// by `+-l / sqrt(2)` um in `z` (`l` its planar step, so that every axis
/// has the same variance), the sign one draw of the vertical stream, rows in
/// sweep order; reflected at `r_p` and `h - r_p` of the tick's film.
pub fn diffuse_vertical(
    clock: Res<Clock>,
    droplet: Res<Droplet>,
    line: Option<Res<ContactLine>>,
    step: Res<DiffusionStep>,
    species: Option<Res<SpeciesTable>>,
    mut stream: ResMut<VerticalStream>,
    mut particles: Query<(&Position, &ColourState, Option<&Species>, &mut Height)>,
) {
    let film = film_now(&droplet, clock.tick_time_s(), line.as_deref());
    let lengths = StepLengths::of(step.length_um, species.as_deref());
    let radius = |kind: usize| {
        species
            .as_deref()
            .map_or(droplet.particle_radius_um, |t| t.radius_um[kind])
    };
    for (position, state, kind, mut height) in particles.iter_mut() {
        if !matches!(state, ColourState::Green | ColourState::Yellow) || height.captured {
            continue;
        }
        let kind = kind.map_or(0, |s| s.0 as usize);
        let z_step = lengths.get(kind) * std::f64::consts::FRAC_1_SQRT_2;
        let range = film.range_at_squared(position.0.length_squared(), radius(kind));
        let z = if stream.sign() {
            height.z_um + z_step
        } else {
            height.z_um - z_step
        };
        height.z_um = reflected(z, range);
    }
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
