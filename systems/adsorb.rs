//! Substrate adsorption (beyond the paper; MODEL.md "Substrate adsorption"),
//! tick step 4b, after advection and before capillary attraction: each green
//! or yellow particle adsorbs onto the substrate with probability
//! `1 - exp(-k dt)` per tick and turns red where it stands. The draws come
//! from the domains' random streams, in the sweep order.

use bevy_ecs::prelude::*;

use crate::engine::parallel::{DomainTask, OwnRow, Reach, SweepColumns};
use crate::model::components::{CaptureTick, ColourState};
use crate::model::resources::{Adsorption, Clock, DomainStreams};
use crate::model::stream::RandomStream;
use crate::systems::{MoveContext, ParticleColumns, with_columns};

/// A uniform number in `[0, 1)` from the top 53 bits of one draw.
#[inline]
pub fn uniform(rng: &mut RandomStream) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Pins each green or yellow particle with the tick's adsorption probability.
pub fn adsorb(
    (adsorption, clock): (Res<Adsorption>, Res<Clock>),
    mut streams: ResMut<DomainStreams>,
    mut captures: Query<&mut CaptureTick>,
    mut context: MoveContext,
    mut particles: ParticleColumns,
) {
    let p = adsorption.probability_per_tick;
    let pinned = Pinning {
        streams: &mut streams,
        captures: &mut captures,
        tick: clock.tick,
    };
    pinned.run(&mut context, &mut particles, |_, _| Some(p));
}

/// What a pinning sweep draws from and records into: the domains' streams,
/// and the capture ticks of a trajectory at tick `tick`.
pub(crate) struct Pinning<'a, 'w, 's, 'c> {
    pub streams: &'a mut DomainStreams,
    pub captures: &'a mut Query<'w, 's, &'c mut CaptureTick>,
    pub tick: u64,
}

impl Pinning<'_, '_, '_, '_> {
    /// Pins each green or yellow particle `row` of the sweep with the
    /// probability `probability(task, row)` gives it this tick (`None`: no
    /// draw, it cannot adsorb), one draw of its domain's stream in the sweep
    /// order; then, with a trajectory, records the tick of each new red one.
    pub fn run(
        self,
        context: &mut MoveContext,
        particles: &mut ParticleColumns,
        probability: impl for<'t, 'v> Fn(&DomainTask<'t, 'v>, OwnRow<'t>) -> Option<f64> + Sync,
    ) {
        // Nothing moves: the sweep needs no halo and adds no drift.
        context.sweep(
            particles,
            Reach::InPlace,
            &mut self.streams.0,
            |task, rng| {
                for row in task.rows() {
                    let from = match task.state(row) {
                        ColourState::Green => 0,
                        ColourState::Yellow => 1,
                        _ => continue,
                    };
                    let Some(p) = probability(task, row) else {
                        continue;
                    };
                    // `<` and `<=` differ only when the draw equals `p` exactly
                    // (probability 2^-53): an equivalent mutant.
                    if uniform(rng) < p {
                        task.set_state(row, ColourState::Red);
                        task.tally().adsorbed[from] += 1;
                        task.tally().changes += 1;
                    }
                }
            },
        );
        // The capture column is the same table's, in the same row order.
        let tick = CaptureTick(self.tick as u32);
        let mut capture = self
            .captures
            .contiguous_iter_mut()
            .expect("particle components are table components");
        if let Some(mut capture) = capture.next() {
            with_columns(particles, |SweepColumns { states, .. }| {
                let capture = capture.bypass_change_detection();
                for (c, s) in capture.iter_mut().zip(states.iter()) {
                    if *s == ColourState::Red && *c == CaptureTick::FREE {
                        *c = tick;
                    }
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::model::resources::TickActivity;
    use crate::systems::test_support::*;

    /// A world of `n` green discs on a grid, with adsorption at probability
    /// `p` per tick.
    fn world_of(n: usize, p: f64, seed: u64) -> World {
        adsorbing_world(&green_lattice(n), p, seed)
    }

    /// What `adsorb` reads: `discs`, adsorbing with probability `p` per
    /// tick at tick 1, one random stream seeded `seed`, `R_f` = 25 um.
    fn adsorbing(discs: &[(f64, f64, ColourState)], p: f64, seed: u64) -> BareWorld {
        BareWorld::new()
            .particles(discs)
            .with_resource(Adsorption {
                probability_per_tick: p,
                // `k` with `p = 1 - exp(-k dt)` at the test droplet's step.
                rate_per_s: -(-p).ln_1p() / test_scene(1).time_step_s,
            })
            .clock(1)
            .with_resource(DomainStreams::seeded(seed, 1))
            .move_context(25.0)
    }

    fn adsorbing_world(discs: &[(f64, f64, ColourState)], p: f64, seed: u64) -> World {
        adsorbing(discs, p, seed).build()
    }

    fn red_count(world: &mut World) -> usize {
        particles(world).iter().filter(|(_, s)| *s == Red).count()
    }

    #[test]
    fn no_rate_pins_nobody_and_a_huge_one_pins_everybody_at_once() {
        let mut world = world_of(300, 0.0, 1);
        world.run_system_once(adsorb).unwrap();
        assert_eq!(red_count(&mut world), 0);
        assert_eq!(world.resource::<TickActivity>().changes, 0);
        // k dt = 1e12 x 1e-4: probability 1 - exp(-1e8) = 1.
        let mut world = world_of(300, 1.0 - (-1e8f64).exp(), 1);
        let before = particles(&mut world);
        world.run_system_once(adsorb).unwrap();
        let after = particles(&mut world);
        assert!(after.iter().all(|(_, s)| *s == Red));
        // They turn red where they stand.
        assert!(before.iter().zip(&after).all(|(a, b)| a.0 == b.0));
        let activity = world.resource::<TickActivity>();
        assert_eq!(activity.counts, [0, 0, 0, 300]);
        assert_eq!(activity.changes, 300);
    }

    #[test]
    fn black_and_red_particles_are_left_alone_and_yellow_ones_adsorb() {
        let discs = [(0.0, 0.0, Black), (3.0, 0.0, Red), (6.0, 0.0, Yellow)];
        let mut world = adsorbing_world(&discs, 1.0, 3);
        assert_eq!(world.resource::<TickActivity>().counts, [0, 1, 1, 1]);
        world.run_system_once(adsorb).unwrap();
        let states: Vec<ColourState> = particles(&mut world).iter().map(|p| p.1).collect();
        assert_eq!(states, [Black, Red, Red]);
        assert_eq!(world.resource::<TickActivity>().counts, [0, 0, 1, 2]);
    }

    #[test]
    fn an_adsorbed_particle_records_its_capture_tick_and_an_earlier_red_keeps_its_own() {
        let discs = [(0.0, 0.0, Green), (3.0, 0.0, Red)];
        let mut world = adsorbing(&discs, 1.0, 3).capture_ticks().build();
        crate::model::particle::write(&mut world, |p| p.capture[1] = CaptureTick(5));
        world.resource_mut::<Clock>().tick = 7;
        world.run_system_once(adsorb).unwrap();
        let captured = crate::model::particle::rows_by_id(&mut world);
        let ticks: Vec<u32> = captured.iter().map(|r| r.capture.0).collect();
        assert_eq!(ticks, [7, 5]);
    }

    #[test]
    fn the_fraction_pinned_follows_one_minus_exp_of_minus_k_t() {
        // k = 50 / s, dt = 1e-3 s: after 20 ticks, 1 - exp(-1) = 0.632 of
        // 361 particles, within four binomial standard errors.
        let (k, dt, ticks, n): (f64, f64, u32, usize) = (50.0, 1e-3, 20, 361);
        let mut world = world_of(n, 1.0 - (-k * dt).exp(), 7);
        for _ in 0..ticks {
            world.run_system_once(adsorb).unwrap();
        }
        let expected = 1.0 - (-k * dt * ticks as f64).exp();
        let fraction = red_count(&mut world) as f64 / n as f64;
        let se = (expected * (1.0 - expected) / n as f64).sqrt();
        assert!(
            (fraction - expected).abs() < 4.0 * se,
            "{fraction} vs {expected} (se {se})"
        );
    }

    #[test]
    fn uniform_numbers_lie_in_the_unit_interval_with_mean_one_half() {
        let mut rng = RandomStream::seeded(9);
        let draws: Vec<f64> = (0..100_000).map(|_| uniform(&mut rng)).collect();
        assert!(draws.iter().all(|u| (0.0..1.0).contains(u)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        // sd of the mean: 1 / sqrt(12 n) = 9.1e-4.
        assert!((mean - 0.5).abs() < 4.0 * 9.1e-4, "{mean}");
    }
}
