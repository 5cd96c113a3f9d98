//! Advection by the resolved flow (MODEL.md "The vertical", tick step 4 in
//! a scene with a `vertical` section, in place of the flat advection):
//! green particles move radially by `u_r(r, z) dt` and vertically by
//! `u_z(r, z) dt`, the lubrication profile whose depth average is the flat
//! model's `v_r`.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use glam::DVec2;

use crate::engine::parallel::{Crew, DomainTask, Reach, map_chunks};
use crate::model::components::{ColourState, Height, Position, Species};
use crate::model::contact_line::{ContactLine, flow_law};
use crate::model::flow::Flow;
use crate::model::lubrication::{Film, ResolvedFlow, Vertical, film_now, into_range};
use crate::model::resources::Clock;
use crate::systems::movement::{FixingBands, apply_move, displace_as, move_if_aloft};
use crate::systems::{
    HEIGHT_CHUNK_ROWS, MoveContext, ParticleColumns, for_each_height_row, with_columns,
};

/// What the resolved flow of the tick is made from: the clock, the flat
/// flow's law, the moving line (if any) and the vertical's Marangoni stress.
#[derive(SystemParam)]
pub struct FlowInputs<'w> {
    clock: Res<'w, Clock>,
    flow: Res<'w, Flow>,
    line: Option<Res<'w, ContactLine>>,
    vertical: Res<'w, Vertical>,
}

/// Moves each green particle by the resolved flow at its centre, evaluated
/// at the start of the step (explicit Euler at the tick's time): radially by
/// `u_r(r, z) dt`, checked for overlaps as the flat advection is (blocked
/// by a black or red disc it turns yellow), then in `z` by `u_z(r, z) dt`,
/// put back into `[r_p, h - r_p]` at its new radius (a captured particle
/// to the top of it).
pub fn advect_resolved(
    inputs: FlowInputs,
    mut context: MoveContext,
    mut particles: ParticleColumns,
    mut heights: Query<&mut Height>,
    mut plan: Local<RatePlan>,
) {
    let FlowInputs {
        clock,
        flow,
        line,
        vertical,
    } = inputs;
    let droplet = *context.droplet;
    let time_s = clock.tick_time_s();
    let dt = clock.time_step_s;
    let (radius_um, law) = flow_law(&droplet, line.as_deref(), time_s);
    let inverse_radius_squared = 1.0 / (radius_um * radius_um);
    let resolved = ResolvedFlow {
        film: film_now(&droplet, time_s, line.as_deref()),
        mean_over_radius: |s: f64| law.velocity_over_radius(&flow, s * inverse_radius_squared),
        stress_over_viscosity_radius: vertical.stress_over_viscosity_radius,
    };
    let mut column = heights
        .contiguous_iter_mut()
        .expect("heights are table components");
    let Some(mut column) = column.next() else {
        return;
    };
    let heights: &mut [Height] = column.bypass_change_detection();
    let crew = context.crew.as_deref();
    plan_rates(&mut plan, crew, &mut particles, heights, &resolved, dt);
    let radial = RadialSteps {
        bands: context.bands(),
        max_substep_um: context.limits.max_substep_um,
        radial_over_radius: &plan.radial_over_radius,
        aloft: vertical.passing_over.then_some(&*heights),
        dt,
    };
    radial.sweep(&mut context, &mut particles, plan.longest_um);
    // Borrowed only now: the sweep above holds `context` mutably.
    let radii = context.species.as_deref().map(|t| t.radius_um.as_slice());
    let radius_of = |kind: usize| radii.map_or(droplet.particle_radius_um, |r| r[kind]);
    let crew = context.crew.as_deref();
    with_columns(&mut particles, |columns| {
        let settling = Settling {
            positions: columns.positions,
            kinds: columns.species,
            vertical_um_per_s: &plan.vertical_um_per_s,
            film: resolved.film,
            dt,
        };
        settling.run(crew, heights, radius_of);
    });
}

/// The vertical half of the step, after the radial sweep: each green row's
/// height moved by its planned `u_z dt` and put into the range at its new
/// radius.
struct Settling<'a> {
    positions: &'a [Position],
    kinds: &'a [Species],
    /// Each row's `u_z`, um/s (`None` but for the green rows).
    vertical_um_per_s: &'a [Option<f64>],
    film: Film,
    dt: f64,
}

impl Settling<'_> {
    /// Chunks of rows side by side on `crew`: each row's height from its
    /// own inputs alone.
    fn run(
        &self,
        crew: Option<&Crew>,
        heights: &mut [Height],
        radius_of: impl Fn(usize) -> f64 + Sync,
    ) {
        for_each_height_row(crew, heights, |row, height| {
            let Some(w) = self.vertical_um_per_s[row] else {
                return;
            };
            let kind = self.kinds.get(row).map_or(0, |s| s.0 as usize);
            let s = self.positions[row].0.length_squared();
            let range = self.film.range_at_squared(s, radius_of(kind));
            settle(height, w * self.dt, range);
        });
    }
}

/// A height moved by `step_um` and put into `range` at the particle's new
/// radius; a captured one to the top of it.
fn settle(height: &mut Height, step_um: f64, range: (f64, f64)) {
    height.z_um = if height.captured {
        range.1
    } else {
        into_range(height.z_um + step_um, range)
    };
}

/// Each row's radial rate `u_r / r` (1/s; 0 but for green rows) and
/// vertical velocity (um/s; `None` but for green rows) at the start of the
/// step, and the longest radial step of the tick, um. Kept in the system's
/// state and refilled in place, so a tick allocates nothing once the vectors
/// have grown to the row count.
#[derive(Default)]
pub struct RatePlan {
    radial_over_radius: Vec<f64>,
    vertical_um_per_s: Vec<Option<f64>>,
    longest_um: f64,
}

/// Fills `plan` for the rows of `heights`, chunks of rows side by side on
/// `crew`: each row's rates depend on its own position and height alone,
/// and the longest step is a maximum, the same in any order.
fn plan_rates<F: Fn(f64) -> f64 + Sync>(
    plan: &mut RatePlan,
    crew: Option<&Crew>,
    particles: &mut ParticleColumns,
    heights: &[Height],
    resolved: &ResolvedFlow<F>,
    dt: f64,
) {
    let RatePlan {
        radial_over_radius,
        vertical_um_per_s,
        longest_um,
    } = plan;
    radial_over_radius.clear();
    radial_over_radius.resize(heights.len(), 0.0);
    vertical_um_per_s.clear();
    vertical_um_per_s.resize(heights.len(), None);
    *longest_um = 0.0;
    with_columns(particles, |columns| {
        let (positions, states) = (&*columns.positions, &*columns.states);
        *longest_um = map_chunks(
            crew,
            (
                radial_over_radius.as_mut_slice(),
                vertical_um_per_s.as_mut_slice(),
            ),
            HEIGHT_CHUNK_ROWS,
            |k, radial, vertical| {
                let mut longest = 0.0f64;
                for (row, (rate, w)) in
                    (k * HEIGHT_CHUNK_ROWS..).zip(radial.iter_mut().zip(vertical))
                {
                    if states[row] != ColourState::Green {
                        continue;
                    }
                    let s = positions[row].0.length_squared();
                    let z = heights[row].z_um;
                    *rate = resolved.radial_over_radius(s, z);
                    *w = Some(resolved.vertical(s, z));
                    longest = longest.max((*rate * dt).abs() * s.sqrt());
                }
                longest
            },
            f64::max,
        );
    });
}

/// The radial half of the step: what each domain's sweep reads.
struct RadialSteps<'a> {
    bands: FixingBands,
    max_substep_um: f64,
    /// Each row's `u_r / r`, 1/s.
    radial_over_radius: &'a [f64],
    /// Every row's height, when passing over keeps some rows aloft.
    aloft: Option<&'a [Height]>,
    dt: f64,
}

impl RadialSteps<'_> {
    /// The radial sweep over every domain, no step longer than `longest_um`.
    fn sweep(&self, context: &mut MoveContext, particles: &mut ParticleColumns, longest_um: f64) {
        let mut units = vec![(); context.domains.count()];
        let reach = Reach::Steps { longest_um };
        context.sweep(particles, reach, &mut units, |task, _| {
            if task.grid().sized() {
                self.advect_domain::<true>(task);
            } else {
                self.advect_domain::<false>(task);
            }
        });
    }

    /// One domain's radial sweep with each green row's own rate; a row
    /// aloft moves unchecked (nothing in the grid can meet it).
    #[inline]
    fn advect_domain<const SIZED: bool>(&self, task: &mut DomainTask) {
        for row in task.rows() {
            if task.state(row) != ColourState::Green {
                continue;
            }
            let from = task.position(row);
            let displacement = from * (self.radial_over_radius[row.index()] * self.dt);
            if displacement == DVec2::ZERO || !displacement.is_finite() {
                continue;
            }
            let band = self
                .bands
                .of_species(if SIZED { task.species(row) } else { 0 });
            let limits = (band, self.max_substep_um);
            if move_if_aloft(task, self.aloft, limits, row, from, displacement) {
                continue;
            }
            let result =
                displace_as::<SIZED>(task, band, self.max_substep_um, row, from, displacement);
            apply_move(task, row, from, result);
        }
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::systems::test_support::*;

    /// The test droplet's resolved flow at tick 1 (t = 0), Marangoni `ma`.
    fn resolved(ma: f64) -> ResolvedFlow<impl Fn(f64) -> f64> {
        let theta0 = THETA0_DEG.to_radians();
        ResolvedFlow {
            film: crate::model::lubrication::Film {
                contact_radius_um: R,
                angle_rad: theta0,
            },
            mean_over_radius: |s: f64| Flow::Deegan.velocity_over_radius(s / (R * R), 0.0, 1.0),
            stress_over_viscosity_radius: Vertical::stress_of(ma, theta0, 1.0, R),
        }
    }

    /// What `advect_resolved` reads: `start` at heights `heights_um` in the
    /// scene of the `vertical` section `section`, at tick `tick`, the flow,
    /// `R_f` = 18 um.
    fn resolved_world(
        start: &[(f64, f64, ColourState)],
        section: &str,
        heights_um: &[f64],
        tick: u64,
    ) -> World {
        BareWorld::vertical(section)
            .particles(start)
            .heights(heights_um)
            .clock(tick)
            .flow()
            .vertical_flow()
            .move_context(18.0)
            .build()
    }

    #[test]
    fn moves_by_the_resolved_velocity_at_the_particles_height() {
        // Same radius, three heights: the one near the substrate moves least,
        // each by exactly u_r(r, z) dt outward and u_z(r, z) dt up.
        let start = [(6.0, 0.0, Green), (0.0, 6.0, Green), (-6.0, 0.0, Green)];
        let z0 = [0.6, 2.0, 3.9];
        let mut world = resolved_world(&start, "()", &z0, 1);
        world.run_system_once(advect_resolved).unwrap();
        let after = particles(&mut world);
        let z1 = heights(&mut world);
        let flow = resolved(0.0);
        let mut moved = vec![];
        for k in 0..3 {
            let r0 = 6.0;
            let r1 = after[k].0.length();
            let expected = flow.radial(r0, z0[k]) * 1e-3;
            assert!(
                (r1 - r0 - expected).abs() < 1e-13,
                "{k}: {} vs {expected}",
                r1 - r0
            );
            let w = flow.vertical(r0 * r0, z0[k]) * 1e-3;
            assert!((z1[k] - z0[k] - w).abs() < 1e-13, "{k}");
            moved.push(r1 - r0);
        }
        assert!(moved[0] < moved[1] && moved[1] < moved[2], "{moved:?}");
    }

    #[test]
    fn every_chunk_plans_and_settles_its_own_rows_on_any_crew() {
        // More rows than two chunks at their own radii and heights: each moves
        // by its own u_r and u_z, on one thread and on a crew of two, to the
        // same bits on both.
        let count = 2 * HEIGHT_CHUNK_ROWS + 17;
        let mut outcomes = Vec::new();
        let start = lattice_within(count, 14.5);
        let z0: Vec<f64> = (0..count)
            .map(|k| 0.6 + ((k * 37) % 100) as f64 / 100.0)
            .collect();
        let flow = resolved(0.0);
        for crew in [None, Some(Crew::new(2))] {
            let mut world = resolved_world(&start, "()", &z0, 1);
            if let Some(crew) = crew {
                world.insert_resource(crew);
            }
            world.run_system_once(advect_resolved).unwrap();
            let (after, z1) = (particles(&mut world), heights(&mut world));
            for k in 0..count {
                let r0 = DVec2::new(start[k].0, start[k].1).length();
                let dr = flow.radial(r0, z0[k]) * 1e-3;
                let dz = flow.vertical(r0 * r0, z0[k]) * 1e-3;
                assert!((after[k].0.length() - r0 - dr).abs() < 1e-13, "{k}: r");
                assert!((z1[k] - z0[k] - dz).abs() < 1e-13, "{k}: z");
            }
            outcomes.push((after, z1));
        }
        assert_eq!(outcomes[0], outcomes[1], "one thread against a crew of two");
    }

    #[test]
    fn marangoni_carries_the_top_inward_and_the_bottom_outward() {
        let start = [(6.0, 0.0, Green), (-6.0, 0.0, Green)];
        let mut world = resolved_world(&start, "(marangoni_number: 20.0)", &[0.6, 4.2], 1);
        world.run_system_once(advect_resolved).unwrap();
        let after = particles(&mut world);
        assert!(after[0].0.length() > 6.0, "bottom outward");
        assert!(after[1].0.length() < 6.0, "top inward");
    }

    #[test]
    fn only_green_particles_move_and_heights_stay_in_range_when_stiff() {
        // Tick 1000 (t = 0.999 s): the flow is 1000 times faster; Ma huge.
        let start = [(5.0, 0.0, Yellow), (0.0, 8.0, Green), (-12.0, 3.0, Green)];
        let mut world = resolved_world(&start, "(marangoni_number: 1e6)", &[1.0, 1.0, 1.0], 1000);
        world.run_system_once(advect_resolved).unwrap();
        let after = particles(&mut world);
        assert_eq!(after[0].0, glam::DVec2::new(5.0, 0.0));
        let theta = THETA0_DEG.to_radians() * (1.0 - 0.999);
        // (the yellow one's height is the free surface's to keep, step 4d)
        for (k, (p, _)) in after.iter().enumerate().skip(1) {
            let z = heights(&mut world)[k];
            let h = theta * (R * R - p.length_squared()) / (2.0 * R);
            assert!(
                z.is_finite() && z >= RP && z <= (h - RP).max(RP),
                "{k}: z {z}, h {h}"
            );
            assert!(p.is_finite());
        }
    }
}
