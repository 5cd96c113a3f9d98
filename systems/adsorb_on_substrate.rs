//! Substrate adsorption on contact, with the vertical (beyond the paper;
//! MODEL.md "Substrate adsorption", "On contact, with the vertical"), tick
//! step 4b in place of [`adsorb`](fn@crate::systems::adsorb): only a green or
//! yellow particle that the surface has not captured and whose centre lies
//! within one vertical step of the substrate may adsorb, at the substrate's
//! reaction speed over the layer's thickness.

use bevy_ecs::prelude::*;

use crate::engine::parallel::{Crew, SweepColumns};
use crate::model::components::{CaptureTick, ColourState, Height};
use crate::model::lubrication::film_now;
use crate::model::resources::{Adsorption, Clock, DiffusionStep, DomainStreams, Droplet};
use crate::model::species::{MAX_SPECIES, SpeciesTable, StepLengths};
use crate::systems::adsorb::Pinning;
use crate::systems::{MoveContext, ParticleColumns, for_each_height_row, with_columns};

/// Each species' substrate layer and its adsorption probability in one
/// tick there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubstrateLayers {
    /// `delta`: one vertical diffusion step, `l / sqrt(2)`, um.
    pub thickness_um: [f64; MAX_SPECIES],
    /// `max(h0 - 2 r_p, delta)`, um: the reaction speed is `kappa = k` times it.
    pub depth_um: [f64; MAX_SPECIES],
    /// `-expm1(-kappa dt / delta)`.
    pub probability_per_tick: [f64; MAX_SPECIES],
}

impl SubstrateLayers {
    /// The layers of `droplet` (its film `h0` deep at the axis at the
    /// start), for species of radii `radii_um` and planar steps `steps`, at
    /// the rate `k` (1/s) and step `dt` (s).
    pub fn of(
        droplet: &Droplet,
        radii_um: &[f64],
        steps: &StepLengths,
        rate_per_s: f64,
        dt: f64,
    ) -> Self {
        let h0_um = film_now(droplet, 0.0, None).height_at_squared(0.0);
        let mut layers = Self {
            thickness_um: [0.0; MAX_SPECIES],
            depth_um: [0.0; MAX_SPECIES],
            probability_per_tick: [0.0; MAX_SPECIES],
        };
        for (kind, &radius_um) in radii_um.iter().enumerate() {
            let delta = steps.get(kind) * std::f64::consts::FRAC_1_SQRT_2;
            let depth_um = (h0_um - 2.0 * radius_um).max(delta);
            layers.thickness_um[kind] = delta;
            layers.depth_um[kind] = depth_um;
            layers.probability_per_tick[kind] = -(-rate_per_s * depth_um * dt / delta).exp_m1();
        }
        layers
    }
}

/// Pins each free particle in its substrate layer with its species' layer
/// probability, and puts it down on the substrate (`z = r_p`: a red
/// particle rests there, MODEL.md "Deposition"); those above the layer, and
/// those the surface holds, draw nothing.
pub fn adsorb_on_substrate(
    (adsorption, clock, step): (Res<Adsorption>, Res<Clock>, Res<DiffusionStep>),
    species: Option<Res<SpeciesTable>>,
    mut streams: ResMut<DomainStreams>,
    mut captures: Query<&mut CaptureTick>,
    mut heights: Query<&mut Height>,
    mut context: MoveContext,
    mut particles: ParticleColumns,
) {
    let droplet: Droplet = *context.droplet;
    let one = [droplet.particle_radius_um];
    let radii_um = species.as_deref().map_or(&one[..], |t| &t.radius_um[..]);
    let steps = StepLengths::of(step.length_um, species.as_deref());
    let layers = SubstrateLayers::of(
        &droplet,
        radii_um,
        &steps,
        adsorption.rate_per_s,
        clock.time_step_s,
    );
    // The heights are the particles' table's column, in its row order.
    let mut column = heights
        .contiguous_iter_mut()
        .expect("heights are table components");
    let Some(mut heights) = column.next() else {
        return;
    };
    let heights = heights.bypass_change_detection();
    let pinned = Pinning {
        streams: &mut streams,
        captures: &mut captures,
        tick: clock.tick,
    };
    let layer_heights: &[Height] = heights;
    pinned.run(&mut context, &mut particles, |task, row| {
        let height = &layer_heights[row.index()];
        let kind = task.species(row);
        let above_substrate_um = height.z_um - radii_um[kind];
        let in_layer =
            !height.captured && !height.aloft && above_substrate_um < layers.thickness_um[kind];
        in_layer.then_some(layers.probability_per_tick[kind])
    });
    let crew = context.crew.as_deref();
    with_columns(&mut particles, |columns| {
        put_down_the_red(crew, columns, heights, radii_um)
    });
}

/// Every red particle of the layer at `z = r_p`: the adsorbed ones come down
/// by less than one layer (planar exclusion implies the spheres', so no move
/// in z needs a check); every other red one of the layer is there already
/// (beyond the band the range is that one point), and a stacked one (aloft,
/// MODEL.md "Passing over") rests on the layer instead. Like the vertical's
/// other passes over every row, on the crew.
fn put_down_the_red(
    crew: Option<&Crew>,
    SweepColumns {
        states, species, ..
    }: SweepColumns,
    heights: &mut [Height],
    radii_um: &[f64],
) {
    for_each_height_row(crew, heights, |row, height| {
        if states[row] == ColourState::Red && !height.aloft {
            let kind = species.get(row).map_or(0, |s| s.0 as usize);
            height.z_um = radii_um[kind];
        }
    });
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::{self, *};
    use crate::model::resources::TickActivity;
    use crate::systems::test_support::*;

    /// What `adsorb_on_substrate` reads: `discs` at heights `heights_um` on
    /// the vertical test droplet (R = 20 um, 30 degrees: h0 = 5.24 um,
    /// r_p = 0.5 um), at tick 1, adsorbing at `k` per s, one stream
    /// seeded `seed`, `R_f` = 25 um.
    fn on_substrate(
        discs: &[(f64, f64, ColourState)],
        heights_um: &[f64],
        k: f64,
        seed: u64,
    ) -> World {
        let mut world = BareWorld::vertical("()")
            .particles(discs)
            .heights(heights_um)
            .clock(1)
            .droplet()
            .diffusion_step()
            .with_resource(DomainStreams::seeded(seed, 1))
            .move_context(25.0)
            .build();
        set_rate(&mut world, k);
        world
    }

    /// Adsorption at `k` per s at the world's step.
    fn set_rate(world: &mut World, k: f64) {
        let dt = world.resource::<Clock>().time_step_s;
        world.insert_resource(Adsorption {
            probability_per_tick: -(-k * dt).exp_m1(),
            rate_per_s: k,
        });
    }

    /// The test world's layer thickness (one vertical step, `l / sqrt(2)`,
    /// from the diffusion step itself) and its probability per tick, from
    /// the formula of MODEL.md.
    fn layer_of(world: &World) -> (f64, f64) {
        let droplet = world.resource::<Droplet>();
        let h0 = droplet.initial_contact_angle_rad * droplet.contact_radius_um / 2.0;
        let delta = world.resource::<DiffusionStep>().length_um / 2f64.sqrt();
        let dt = world.resource::<Clock>().time_step_s;
        let k = world.resource::<Adsorption>().rate_per_s;
        let kappa = k * (h0 - 2.0 * droplet.particle_radius_um).max(delta);
        (delta, -(-kappa * dt / delta).exp_m1())
    }

    fn states(world: &mut World) -> Vec<ColourState> {
        particles(world).iter().map(|p| p.1).collect()
    }

    #[test]
    fn only_free_uncaptured_particles_within_one_step_of_the_substrate_adsorb() {
        // A rate whose layer probability is 1: every particle in the layer
        // adsorbs in one tick, none above it.
        let discs = [
            (0.0, 0.0, Green),
            (2.0, 0.0, Yellow),
            (4.0, 0.0, Green),
            (6.0, 0.0, Green),
            (8.0, 0.0, Black),
        ];
        let mut world = on_substrate(&discs, &[0.5; 5], 1e12, 1);
        let (delta, p) = layer_of(&world);
        assert_eq!(p, 1.0);
        let start = [0.5, 0.5 + 0.999 * delta, 0.5 + 1.001 * delta, 0.5, 0.5];
        set_heights(&mut world, &start);
        crate::model::particle::write(&mut world, |columns| {
            for (row, id) in columns.ids.iter().enumerate() {
                columns.heights[row].captured = id.0 == 3;
            }
        });
        world.run_system_once(adsorb_on_substrate).unwrap();
        assert_eq!(states(&mut world), [Red, Red, Green, Green, Black]);
        assert_eq!(world.resource::<TickActivity>().changes, 2);
        // The adsorbed rest on the substrate; nobody else moves.
        let put_down = [0.5, 0.5, start[2], start[3], start[4]];
        assert_eq!(heights(&mut world), put_down);
    }

    #[test]
    fn a_particle_in_the_layer_adsorbs_at_kappa_over_delta() {
        // 361 particles held on the substrate for 20 ticks: the fraction
        // left free is (1 - P)^20, within four binomial standard errors.
        let n = 361;
        let discs = green_lattice(n);
        // k chosen so that the layer's probability is about 0.05 a tick.
        let mut world = on_substrate(&discs, &vec![0.5; n], 1.0, 7);
        let (delta, p1) = layer_of(&world);
        let k = 0.05 / p1;
        set_rate(&mut world, k);
        let (_, p) = layer_of(&world);
        let ticks = 20;
        for _ in 0..ticks {
            world.run_system_once(adsorb_on_substrate).unwrap();
        }
        let expected = 1.0 - (1.0 - p).powi(ticks);
        let red = states(&mut world).iter().filter(|s| **s == Red).count();
        let fraction = red as f64 / n as f64;
        let se = (expected * (1.0 - expected) / n as f64).sqrt();
        assert!(
            (fraction - expected).abs() < 4.0 * se,
            "{fraction} vs {expected} (se {se})"
        );
        // kappa = k (h0 - 2 r_p): P = 1 - exp(-kappa dt / delta).
        let dt = world.resource::<Clock>().time_step_s;
        let kappa = k * (30f64.to_radians() * 20.0 / 2.0 - 1.0);
        assert!(
            (p - -(-kappa * dt / delta).exp_m1()).abs() < 1e-12 * p,
            "{p}"
        );
    }

    #[test]
    fn the_layer_is_one_vertical_step_at_k_times_the_film_s_range_at_the_axis() {
        // The system's layer against MODEL.md's formula: delta = l / sqrt(2),
        // kappa = k (h0 - 2 r_p) with h0 = 5.24 um here, not k h0.
        let world = on_substrate(&[(0.0, 0.0, Green)], &[0.5], 3.0, 1);
        let (delta, p) = layer_of(&world);
        let step = world.resource::<DiffusionStep>().length_um;
        let dt = world.resource::<Clock>().time_step_s;
        let droplet = world.resource::<Droplet>();
        let layers = SubstrateLayers::of(droplet, &[0.5], &StepLengths::of(step, None), 3.0, dt);
        assert!((layers.thickness_um[0] - delta).abs() < 1e-15 * delta);
        let h0 = 30f64.to_radians() * 20.0 / 2.0;
        assert!(
            (layers.depth_um[0] - (h0 - 1.0)).abs() < 1e-12,
            "{layers:?}"
        );
        assert!(
            (layers.probability_per_tick[0] / p - 1.0).abs() < 1e-12,
            "{layers:?}"
        );
    }

    #[test]
    fn a_particle_uniform_over_the_film_at_the_axis_adsorbs_at_k() {
        // Heights spread evenly over the range [r_p, h0 - r_p] at the axis:
        // the fraction in the layer times the layer's probability is k dt,
        // at a rate slow enough that one visit rarely adsorbs (the layer's
        // probability 4e-5 here, so its exponential's saturation is 2e-5).
        let droplet_h0 = 30f64.to_radians() * 20.0 / 2.0;
        let (n, k) = (200_000, 0.01);
        let world = on_substrate(&[(0.0, 0.0, Green)], &[0.5], k, 3);
        // The layer the system uses, not the test's own formula.
        let step = world.resource::<DiffusionStep>().length_um;
        let layers = SubstrateLayers::of(
            world.resource::<Droplet>(),
            &[0.5],
            &StepLengths::of(step, None),
            k,
            world.resource::<Clock>().time_step_s,
        );
        let (delta, p) = (layers.thickness_um[0], layers.probability_per_tick[0]);
        let range = droplet_h0 - 1.0;
        let in_layer = (0..n)
            .map(|i| 0.5 + range * (i as f64 + 0.5) / n as f64)
            .filter(|z| z - 0.5 < delta)
            .count();
        // Evenly spread: the count in the layer is exact to one height.
        let rate = in_layer as f64 / n as f64 * p;
        let dt = world.resource::<Clock>().time_step_s;
        let k_dt = -(-k * dt).exp_m1();
        let tolerance = 1.0 / in_layer as f64 + 1e-4;
        assert!((rate / k_dt - 1.0).abs() < tolerance, "{rate} vs {k_dt}");
    }

    #[test]
    fn each_species_has_its_own_layer_above_its_own_radius() {
        // Radii 0.25 and 0.5 um, each species with its own step: a large
        // particle 0.9 of its layer above its own r_p adsorbs, a small one
        // 1.1 of its layer above its own r_p does not (with one species'
        // radius or step for both, one of the two would go the other way).
        let scene = sized_test_scene(1)
            .with(|s| s.vertical = Some(ron::from_str("()").unwrap()))
            .unwrap();
        let steps = scene.derived().diffusion_steps_um.clone();
        let delta = |kind: usize| steps[kind] / 2f64.sqrt();
        let start = [SMALL + 1.1 * delta(0), LARGE + 0.9 * delta(1)];
        let mut world = BareWorld::of(scene)
            .particles(&[(0.0, 0.0, Green), (3.0, 0.0, Green)])
            .species(&[0, 1])
            .heights(&start)
            .clock(1)
            .droplet()
            .diffusion_step()
            .with_species_table([25.0, 25.0])
            .with_resource(DomainStreams::seeded(1, 1))
            .move_context(25.0)
            .build();
        set_rate(&mut world, 1e12);
        world.run_system_once(adsorb_on_substrate).unwrap();
        assert_eq!(states(&mut world), [Green, Red]);
    }
}
