//! The moving contact line (MODEL.md "The moving contact line"), tick step
//! 1a, before the fixing radius: sets the line's radius `R(t)` and angle
//! `theta(t)`, and their rates, at the tick's time. Only in scenes whose line
//! moves (constant angle, stick-slide, stick-jump); a pinned drop's schedule
//! does not have it. A jump moves no particle: those the line leaves behind
//! are outside the new `R_f + r_p` and turn red at the transitions.

use bevy_ecs::prelude::*;

use crate::model::contact_line::ContactLine;
use crate::model::resources::Clock;

/// Sets [`ContactLine::now`] to the line at `t = (j - 1) dt`.
pub fn move_contact_line(clock: Res<Clock>, mut line: ResMut<ContactLine>) {
    let now = line.law.at(clock.tick_time_s());
    line.now = now;
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::contact_line::{LineLaw, LineMode};
    use crate::systems::test_support::*;

    #[test]
    fn the_line_is_set_at_the_tick_time() {
        let law = LineLaw::new(
            LineMode::ConstantAngle,
            2,
            (R, THETA0_DEG.to_radians()),
            1.0,
            RP,
        );
        let now = law.at(0.0);
        // Tick 251 is evaluated at t = 0.25 s: a uniform CA drop has R = R0 (1 - t).
        let mut world = BareWorld::new()
            .clock(251)
            .with_resource(ContactLine { law, now })
            .build();
        world.run_system_once(move_contact_line).unwrap();
        let line = world.resource::<ContactLine>().now;
        assert!((line.radius_um - 0.75 * R).abs() < 1e-12);
        assert_eq!(line.angle_rad, THETA0_DEG.to_radians());
    }
}
