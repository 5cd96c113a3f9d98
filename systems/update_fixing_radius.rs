//! Fixing radius (MODEL.md tick step 1): the contact angle and the radius
//! `R_f(t)` where the film is one particle diameter thick.

use bevy_ecs::prelude::*;

use crate::model::physics;
use crate::model::resources::{Clock, Droplet, FixingRadius};

/// Sets [`FixingRadius`] to `theta(t) = theta0 (1 - t / t_max)` and
/// `R_f(t) = sqrt(R^2 - 4 r_p R / theta)`, clamped to `r_p`, at the tick's
/// time `t = (j - 1) dt`.
pub fn update_fixing_radius(
    droplet: Res<Droplet>,
    clock: Res<Clock>,
    mut fixing: ResMut<FixingRadius>,
) {
    let angle = physics::contact_angle_rad(
        droplet.initial_contact_angle_rad,
        clock.tick_time_s(),
        droplet.drying_time_s,
    );
    let value =
        physics::fixing_radius(droplet.contact_radius_um, droplet.particle_radius_um, angle);
    *fixing = FixingRadius {
        radius_um: value.radius_um,
        contact_angle_rad: angle,
        clamped: value.clamped,
    };
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::systems::test_support::*;

    fn fixing_at_tick(tick: u64) -> FixingRadius {
        let mut world = world_with(18.0, &[]);
        world.resource_mut::<Clock>().tick = tick;
        world.run_system_once(update_fixing_radius).unwrap();
        *world.resource::<FixingRadius>()
    }

    #[test]
    fn follows_the_formula_at_the_tick_time() {
        // Tick 251 is evaluated at t = 0.25 s: theta = 0.5 * 0.75 = 0.375 rad.
        let f = fixing_at_tick(251);
        assert_eq!(f.contact_angle_rad, 0.5 * (1.0 - 0.25));
        let expected = (400.0_f64 - 4.0 * RP * 20.0 / 0.375).sqrt();
        assert_eq!(f.radius_um, expected);
        assert!(!f.clamped);
        // Tick 1 is evaluated at t = 0.
        assert_eq!(fixing_at_tick(1).contact_angle_rad, 0.5);
    }

    #[test]
    fn clamps_to_the_particle_radius_late_in_drying() {
        // Radicand 400 - 40 / theta drops below r_p^2 = 0.25 once theta < 0.1001 rad,
        // i.e. after t = 0.7998 s; and theta reaches 0 at t_max.
        for tick in [801, 900, 1000, 1001] {
            let f = fixing_at_tick(tick);
            assert!(f.clamped, "tick {tick}");
            assert_eq!(f.radius_um, RP);
        }
        assert!(!fixing_at_tick(799).clamped);
    }
}
