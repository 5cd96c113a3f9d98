//! Advection (MODEL.md tick step 4): green particles are carried radially
//! outward by the height-averaged capillary flow, rejected on overlap.

use bevy_ecs::prelude::*;

use glam::DVec2;

use crate::engine::parallel::{DomainTask, Reach};
use crate::model::components::ColourState;
use crate::model::contact_line::{ContactLine, FlowClock, flow_law};
use crate::model::flow::Flow;
use crate::model::resources::{Clock, DiffusionStep};
use crate::model::species::{SizeBands, StepLengths};
use crate::systems::movement::{FixingBands, apply_move, displace_as};
use crate::systems::{MoveContext, ParticleColumns};

/// Moves each green particle radially by `v_r(r, t) dt` (um), with the
/// [`Flow`] of the scene's evaporation flux (Deegan's: `v_r = R / (4 rt
/// (t_max - t)) [1/sqrt(1 - rt^2) - (1 - rt^2)]`) evaluated at the tick's time
/// `t = (j - 1) dt`, unless the new disc would overlap another; blocked by a
/// black or red disc, it turns yellow. Exactly zero on the axis.
pub fn advect(
    clock: Res<Clock>,
    flow: Res<Flow>,
    line: Option<Res<ContactLine>>,
    diffusion: Option<Res<DiffusionStep>>,
    mut context: MoveContext,
    mut particles: ParticleColumns,
) {
    let droplet = *context.droplet;
    let sizes = SizeBands::of(&droplet, &context.fixing, context.species.as_deref());
    let bands = FixingBands::new(&sizes);
    let diffusion_um = diffusion.map_or(0.0, |d| {
        StepLengths::of(d.length_um, context.species.as_deref()).longest_um()
    });
    let max_substep_um = context.limits.max_substep_um;
    let time_s = clock.tick_time_s();
    let dt = clock.time_step_s;
    let (radius_um, law) = flow_law(&droplet, line.as_deref(), time_s);
    let inverse_radius_squared = 1.0 / (radius_um * radius_um);
    let reach = sizes.widest_inner_edge_um() + diffusion_um;
    let longest_um = longest_step_um(&flow, law, reach, radius_um, dt);
    let tick = AdvectionTick {
        flow: &flow,
        bands,
        max_substep_um,
        dt,
        law,
        inverse_radius_squared,
        longest_um,
    };
    let mut units = vec![(); context.domains.count()];
    let reach = Reach::Steps { longest_um };
    context.sweep(&mut particles, reach, &mut units, |task, _| {
        if task.grid().sized() {
            advect_domain::<true>(task, &tick);
        } else {
            advect_domain::<false>(task, &tick);
        }
    });
}

/// What one tick's advection needs besides the domain's task.
struct AdvectionTick<'a> {
    flow: &'a Flow,
    bands: FixingBands,
    max_substep_um: f64,
    dt: f64,
    law: FlowClock,
    /// `1 / R^2`, 1/um^2.
    inverse_radius_squared: f64,
    /// The bound of the tick's steps, um.
    longest_um: f64,
}

/// One domain's advection sweep, compiled for several sizes (`SIZED`: each
/// particle's own band) or for one.
#[inline]
fn advect_domain<const SIZED: bool>(task: &mut DomainTask, tick: &AdvectionTick) {
    for row in task.rows() {
        if task.state(row) != ColourState::Green {
            continue;
        }
        let from = task.position(row);
        let rate = tick.law.velocity_over_radius(
            tick.flow,
            from.length_squared() * tick.inverse_radius_squared,
        );
        let displacement = from * (rate * tick.dt);
        if displacement == DVec2::ZERO {
            continue;
        }
        debug_assert!(
            displacement.length() <= tick.longest_um * (1.0 + 1e-12),
            "advection step beyond its bound"
        );
        let band = tick
            .bands
            .of_species(if SIZED { task.species(row) } else { 0 });
        let result = displace_as::<SIZED>(task, band, tick.max_substep_um, row, from, displacement);
        apply_move(task, row, from, result);
    }
}

/// The longest advection step of the tick, um: `|v_r|` at `reach_um` (the
/// band's widest inner edge plus a diffusion step: no green particle is
/// beyond it) times `dt`, or the pinned flow's own bound (a tabulated flux's
/// running maximum); unbounded when the reach passes the line.
pub(crate) fn longest_step_um(
    flow: &Flow,
    law: FlowClock,
    reach_um: f64,
    radius_um: f64,
    dt: f64,
) -> f64 {
    let r = reach_um.clamp(0.0, radius_um);
    if r >= radius_um {
        return f64::INFINITY;
    }
    match law {
        FlowClock::Pinned {
            time_s,
            drying_time_s,
        } => flow.fastest_within(r, radius_um, time_s, drying_time_s) * dt,
        // Both moving flows grow in magnitude with r (MODEL.md).
        FlowClock::Moving { .. } => {
            let x2 = (r / radius_um) * (r / radius_um);
            (r * law.velocity_over_radius(flow, x2)).abs() * dt
        }
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;
    use glam::DVec2;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::model::resources::TickActivity;
    use crate::scene::Evaporation;
    use crate::systems::test_support::*;

    /// What `advect` reads (without a moving line or diffusion): `start` at
    /// tick `tick`, the Deegan flow, `R_f` = 18 um.
    fn advecting(start: &[(f64, f64, ColourState)], tick: u64) -> BareWorld {
        BareWorld::new()
            .particles(start)
            .clock(tick)
            .flow()
            .move_context(18.0)
    }

    fn advect_once(start: &[(f64, f64, ColourState)], tick: u64) -> Vec<(DVec2, ColourState)> {
        let mut world = advecting(start, tick).build();
        world.run_system_once(advect).unwrap();
        particles(&mut world)
    }

    #[test]
    fn moves_exactly_v_r_dt_outward_at_the_tick_time() {
        let start = [(6.0, 8.0, Green), (-3.0, 0.0, Green)];
        // Tick 501 is evaluated at t = 0.5 s; dt = 1e-3 s; R = 20 um; t_max = 1 s.
        let after = advect_once(&start, 501);
        for (k, &(x, y, _)) in start.iter().enumerate() {
            let p0 = DVec2::new(x, y);
            let v = Flow::Deegan.velocity(p0.length(), 20.0, 0.5, 1.0);
            let moved = after[k].0 - p0;
            assert!((moved.length() - v * 1e-3).abs() < 1e-15, "particle {k}");
            assert!(
                (moved.normalize() - p0.normalize()).length() < 1e-12,
                "radial"
            );
            assert_eq!(after[k].1, Green);
        }
    }

    #[test]
    fn a_uniform_flux_moves_exactly_r_over_4_t_max_minus_t_dt() {
        // Uniform evaporation: v_r = r / (4 (t_max - t)) at every radius.
        let start = [(6.0, 8.0, Green), (-3.0, 0.0, Green), (0.0, 0.0, Green)];
        for flow in [
            Flow::Uniform,
            Evaporation::Profile {
                flux: vec![(0.0, 3.0), (1.0, 3.0)],
            }
            .flow(0.0),
        ] {
            let mut world = advecting(&start, 501).with_resource(flow.clone()).build();
            world.run_system_once(advect).unwrap();
            let after = particles(&mut world);
            for (k, &(x, y, _)) in start.iter().enumerate() {
                let p0 = DVec2::new(x, y);
                let expected = p0 * (1e-3 / (4.0 * (1.0 - 0.5)));
                assert!(
                    ((after[k].0 - p0) - expected).length() < 1e-15,
                    "{flow:?} particle {k}"
                );
            }
        }
    }

    #[test]
    fn a_flux_concentrated_on_the_axis_drives_the_liquid_inward_there() {
        // j = 10 within rt = 0.2, 1 beyond: g(0) = 2 - j(0) / (2 I) < 0.
        let flux = vec![(0.0, 10.0), (0.2, 10.0), (0.21, 1.0), (1.0, 1.0)];
        let flow = Evaporation::Profile { flux }.flow(0.0);
        let start = [(2.0, 0.0, Green)];
        let mut world = advecting(&start, 1).with_resource(flow.clone()).build();
        world.run_system_once(advect).unwrap();
        let moved = particles(&mut world)[0].0.x - 2.0;
        let expected = flow.velocity(2.0, 20.0, 0.0, 1.0) * 1e-3;
        assert!(expected < 0.0);
        assert!((moved - expected).abs() < 1e-15, "{moved} vs {expected}");
    }

    #[test]
    fn changes_count_moves_and_recolourings() {
        // One free disc moves; one blocked by a red disc turns yellow; the disc
        // on the axis does not move.
        let start = [
            (6.0, 8.0, Green),
            (10.0, 0.0, Green),
            (11.0, 0.0, Red),
            (0.0, 0.0, Green),
        ];
        let mut world = advecting(&start, 1).build();
        world.run_system_once(advect).unwrap();
        assert_eq!(world.resource::<TickActivity>().changes, 2);
    }

    #[test]
    fn the_axis_does_not_move_and_gives_no_nan() {
        let after = advect_once(&[(0.0, 0.0, Green)], 999);
        assert_eq!(after[0].0, DVec2::ZERO);
    }

    #[test]
    fn only_green_particles_are_advected() {
        let start = [(5.0, 0.0, Yellow), (-5.0, 0.0, Black), (0.0, 5.0, Red)];
        let after = advect_once(&start, 1);
        for (k, &(x, y, s)) in start.iter().enumerate() {
            assert_eq!(after[k], (DVec2::new(x, y), s));
        }
    }

    #[test]
    fn blocked_by_pinned_turns_yellow_blocked_by_green_stays_green() {
        for (front, expect) in [
            (Red, Yellow),
            (Black, Yellow),
            (Green, Green),
            (Yellow, Green),
        ] {
            // Touching discs on the x axis; the outer one is in front of the flow.
            let start = [(10.0, 0.0, Green), (11.0, 0.0, front)];
            let after = advect_once(&start, 1);
            assert_eq!(after[0].0, DVec2::new(10.0, 0.0), "front {front:?}");
            assert_eq!(after[0].1, expect, "front {front:?}");
        }
    }

    #[test]
    fn a_long_move_stops_in_each_particles_own_band() {
        // Near t_max (tick 1000, t = 0.999 s) the flow at r = 11 um moves a
        // green particle about 4.5 um in one tick, in sub-steps of an eighth of
        // a micrometre. The large one (band 12 +- 0.5 um) stops on entering
        // its band; the small one (band 18 +- 0.25 um) goes the whole way.
        let start = [(11.0, 0.0, Green), (0.0, 11.0, Green)];
        let mut world = BareWorld::sized()
            .particles(&start)
            .species(&[1, 0])
            .clock(1000)
            .flow()
            .move_context(18.0)
            .with_species_table([18.0, 12.0])
            .build();
        world.run_system_once(advect).unwrap();
        let after = particles(&mut world);
        let large = after[0].0.length();
        assert!(
            (11.5..11.5 + 0.13).contains(&large),
            "large stopped at {large}"
        );
        let small = after[1].0.length();
        assert!(small > 15.0 && small < 17.75, "small went to {small}");
        assert_eq!(
            world
                .resource::<crate::model::resources::NumericsCounters>()
                .band_stops,
            1
        );
    }
}
