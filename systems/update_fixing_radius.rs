//! Fixing radius (MODEL.md tick step 1): the contact angle and the radius
//! `R_f(t)` where the film is one particle diameter thick.

use bevy_ecs::prelude::*;

use crate::model::contact_line::ContactLine;
use crate::model::physics;
use crate::model::resources::{Clock, Droplet, FixingRadius};
use crate::model::species::SpeciesTable;

/// Sets [`FixingRadius`] to `theta(t) = theta0 (1 - t / t_max)` and
/// `R_f(t) = sqrt(R^2 - 4 r_p R / theta)`, clamped to `r_p`, at the tick's
/// time `t = (j - 1) dt`; with several species, each one's `R_f,i` of its
/// own radius too (the first species' is [`FixingRadius`]). With a moving
/// line, `R` and `theta` are the line's ([`ContactLine::now`]).
pub fn update_fixing_radius(
    droplet: Res<Droplet>,
    clock: Res<Clock>,
    line: Option<Res<ContactLine>>,
    mut fixing: ResMut<FixingRadius>,
    species: Option<ResMut<SpeciesTable>>,
) {
    let (radius, angle) = match line {
        Some(line) => (line.now.radius_um, line.now.angle_rad),
        None => (
            droplet.contact_radius_um,
            physics::contact_angle_rad(
                droplet.initial_contact_angle_rad,
                clock.tick_time_s(),
                droplet.drying_time_s,
            ),
        ),
    };
    let value = physics::fixing_radius(radius, droplet.particle_radius_um, angle);
    *fixing = FixingRadius {
        radius_um: value.radius_um,
        contact_angle_rad: angle,
        clamped: value.clamped,
    };
    if let Some(mut table) = species {
        table.update_fixing_radii(radius, angle);
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::systems::test_support::*;

    fn fixing_at_tick(tick: u64) -> (FixingRadius, f64) {
        let mut world = BareWorld::new()
            .droplet()
            .clock(tick)
            .fixing_radius(18.0)
            .build();
        world.run_system_once(update_fixing_radius).unwrap();
        let theta0 = world.resource::<Droplet>().initial_contact_angle_rad;
        (*world.resource::<FixingRadius>(), theta0)
    }

    #[test]
    fn follows_the_formula_at_the_tick_time() {
        // Tick 251 is evaluated at t = 0.25 s (dt = 1e-3 s, t_max = 1 s).
        let (f, theta0) = fixing_at_tick(251);
        let theta = theta0 * (1.0 - 0.25);
        assert_eq!(f.contact_angle_rad, theta);
        let expected = (R * R - 4.0 * RP * R / theta).sqrt();
        assert_eq!(f.radius_um, expected);
        assert!(!f.clamped);
        // Tick 1 is evaluated at t = 0.
        let (f, theta0) = fixing_at_tick(1);
        assert_eq!(f.contact_angle_rad, theta0);
    }

    #[test]
    fn clamps_to_the_particle_radius_late_in_drying() {
        // The radicand R^2 - 4 r_p R / theta drops below r_p^2 once
        // theta < 4 r_p R / (R^2 - r_p^2), i.e. after t = t_max (1 - that / theta0);
        // theta reaches 0 at t_max.
        let (_, theta0) = fixing_at_tick(1);
        let t_clamp = 1.0 - 4.0 * RP * R / (R * R - RP * RP) / theta0;
        let first_clamped = (t_clamp / 1e-3).ceil() as u64 + 1;
        for tick in [first_clamped, first_clamped + 50, 1000, 1001] {
            let (f, _) = fixing_at_tick(tick);
            assert!(f.clamped, "tick {tick}");
            assert_eq!(f.radius_um, RP);
        }
        assert!(!fixing_at_tick(first_clamped - 1).0.clamped);
    }

    #[test]
    fn each_species_gets_the_fixing_radius_of_its_own_size() {
        use crate::model::species::SpeciesTable;
        let mut world = BareWorld::sized()
            .droplet()
            .clock(501)
            .with_species_table([0.0, 0.0])
            .build();
        world.run_system_once(update_fixing_radius).unwrap();
        let theta = world.resource::<Droplet>().initial_contact_angle_rad * 0.5;
        let table = world.resource::<SpeciesTable>().clone();
        for (k, r) in [SMALL, LARGE].into_iter().enumerate() {
            assert_eq!(
                table.fixing_radius_um[k],
                (R * R - 4.0 * r * R / theta).sqrt(),
                "species {k}"
            );
        }
        // The scene's R_f is the first species'.
        assert_eq!(
            world.resource::<FixingRadius>().radius_um,
            table.fixing_radius_um[0]
        );
    }
}
