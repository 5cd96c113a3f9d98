//! Diffusion (MODEL.md tick step 3): a fixed-length random step for green and
//! yellow particles, rejected on overlap.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::engine::parallel::{DomainTask, Reach};
use crate::model::components::{ColourState, Height};
use crate::model::resources::{DiffusionStep, DomainStreams};
use crate::model::species::StepLengths;
use crate::model::stream::RandomStream;
use crate::systems::movement::{FixingBands, apply_move, displace_as, move_if_aloft};
use crate::systems::{AloftRows, MoveContext, ParticleColumns};

/// `1 / 2^53`: 53 random bits to a fraction in `[0, 1)`.
const UNIT_53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// A direction uniform on the circle from one 64-bit draw, without a
/// rejection loop, a square root, a division or a branch: the top two bits
/// pick the quadrant, the next 53 an angle `theta` uniform in
/// `[-pi/4, pi/4)` within it (2^55 equally spaced angles in all, 1.7e-16 rad
/// apart), whose cosine and sine come from their Taylor polynomials through
/// `theta^14` and `theta^15` (truncation below 1.1e-15 on the interval, so
/// `|d| = 1` to 1e-15: the step length and the mean square displacement stay
/// exact). Plain multiplications and additions only (no `sin`/`cos` from a
/// maths library, whose last bit differs between machines, and no fused
/// multiply-add), so runs stay bit-identical on every machine. Quarter
/// turns are exact: a swap and sign flips of the bits.
#[inline]
pub fn random_direction(rng: &mut RandomStream) -> DVec2 {
    let bits = rng.next_u64();
    let quadrant = bits >> 62;
    let fraction = ((bits << 2) >> 11) as f64 * UNIT_53;
    let theta = (fraction - 0.5) * std::f64::consts::FRAC_PI_2;
    let (cos, sin) = cos_sin_quarter(theta);
    // (cos, sin) of quadrant * pi/2 + theta: (c, s), (-s, c), (-c, -s), (s, -c).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (c, s) = (cos.to_bits(), sin.to_bits());
    let first = (c & !swap) | (s & swap);
    let second = (s & !swap) | (c & swap);
    let flip_first = ((quadrant & 1) ^ (quadrant >> 1)) << 63;
    let flip_second = (quadrant >> 1) << 63;
    DVec2::new(
        f64::from_bits(first ^ flip_first),
        f64::from_bits(second ^ flip_second),
    )
}

/// `(cos theta, sin theta)` for `|theta| <= pi/4` from the Taylor series
/// through `theta^14` and `theta^15`, evaluated in `z = theta^2` by
/// Estrin's scheme (pairs, then pairs of pairs: a dependency chain of four
/// multiplications instead of Horner's eight).
#[inline]
fn cos_sin_quarter(theta: f64) -> (f64, f64) {
    const COS: [f64; 8] = [
        1.0,
        -1.0 / 2.0,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
    ];
    const SIN: [f64; 8] = [
        1.0,
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5_040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
    ];
    let z = theta * theta;
    let z2 = z * z;
    let z4 = z2 * z2;
    let estrin = |a: &[f64; 8]| {
        let low = (a[0] + a[1] * z) + (a[2] + a[3] * z) * z2;
        let high = (a[4] + a[5] * z) + (a[6] + a[7] * z) * z2;
        low + high * z4
    };
    (estrin(&COS), theta * estrin(&SIN))
}

/// Moves each green or yellow particle `sqrt(2 D dt)` um (or `sqrt(4 D dt)`
/// with the planar convention; `D_i`, its species', with several sizes) in
/// a uniform random direction drawn from its
/// domain's stream, unless the new disc would overlap another. A green
/// particle blocked by a black or red disc turns yellow.
/// A particle aloft (passing over, MODEL.md "Passing over") takes its step
/// unchecked: nothing in the grid can meet it.
pub fn diffuse(
    step: Res<DiffusionStep>,
    mut streams: ResMut<DomainStreams>,
    mut context: MoveContext,
    mut particles: ParticleColumns,
    aloft: AloftRows,
) {
    let bands = context.bands();
    let max_substep_um = context.limits.max_substep_um;
    let lengths = StepLengths::of(step.length_um, context.species.as_deref());
    let reach = Reach::Steps {
        longest_um: lengths.longest_um(),
    };
    let aloft = aloft.heights();
    context.sweep(&mut particles, reach, &mut streams.0, |task, rng| {
        let moves = Moves {
            bands: &bands,
            lengths: &lengths,
            max_substep_um,
            aloft,
        };
        if task.grid().sized() {
            diffuse_domain::<true>(task, rng, &moves);
        } else {
            diffuse_domain::<false>(task, rng, &moves);
        }
    });
}

/// What one domain's diffusion moves are made of.
struct Moves<'a> {
    bands: &'a FixingBands,
    lengths: &'a StepLengths,
    max_substep_um: f64,
    /// Every row's height, when passing over keeps some rows aloft.
    aloft: Option<&'a [Height]>,
}

/// One domain's diffusion sweep, compiled for several sizes (`SIZED`: each
/// particle's own step and band) or for one.
#[inline]
fn diffuse_domain<const SIZED: bool>(task: &mut DomainTask, rng: &mut RandomStream, moves: &Moves) {
    for row in task.rows() {
        if !matches!(task.state(row), ColourState::Green | ColourState::Yellow) {
            continue;
        }
        let from = task.position(row);
        let species = if SIZED { task.species(row) } else { 0 };
        let displacement = random_direction(rng) * moves.lengths.get(species);
        let band = moves.bands.of_species(species);
        if move_if_aloft(
            task,
            moves.aloft,
            (band, moves.max_substep_um),
            row,
            from,
            displacement,
        ) {
            continue;
        }
        let result =
            displace_as::<SIZED>(task, band, moves.max_substep_um, row, from, displacement);
        apply_move(task, row, from, result);
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::model::resources::TickActivity;
    use crate::systems::test_support::*;

    const STEP: f64 = 0.2;

    /// What `diffuse` reads: `start`, steps of `STEP`, one random stream
    /// seeded `seed`, `R_f` = 15 um.
    fn diffusing(start: &[(f64, f64, ColourState)], seed: u64) -> BareWorld {
        BareWorld::new()
            .particles(start)
            .with_resource(DiffusionStep { length_um: STEP })
            .with_resource(DomainStreams::seeded(seed, 1))
            .move_context(15.0)
    }

    fn diffuse_once(
        particles_in: &[(f64, f64, ColourState)],
        seed: u64,
    ) -> Vec<(DVec2, ColourState)> {
        let mut world = diffusing(particles_in, seed).build();
        world.run_system_once(diffuse).unwrap();
        particles(&mut world)
    }

    #[test]
    fn free_particles_move_exactly_one_step_length() {
        let start = [(0.0, 0.0, Green), (5.0, 0.0, Yellow), (-5.0, 0.0, Green)];
        for seed in 0..20 {
            for (k, (p, s)) in diffuse_once(&start, seed).into_iter().enumerate() {
                let d = (p - DVec2::new(start[k].0, start[k].1)).length();
                assert!(
                    (d - STEP).abs() < 1e-12,
                    "seed {seed}, particle {k}: moved {d}"
                );
                assert_eq!(s, start[k].2);
            }
        }
    }

    #[test]
    fn black_and_red_particles_do_not_diffuse() {
        let start = [(0.0, 0.0, Black), (5.0, 0.0, Red)];
        let after = diffuse_once(&start, 1);
        assert_eq!(
            after,
            vec![(DVec2::ZERO, Black), (DVec2::new(5.0, 0.0), Red)]
        );
    }

    #[test]
    fn green_blocked_by_pinned_turns_yellow_blocked_by_green_does_not() {
        // Discs at distance 1.0 + 1e-6 (touching, r_p = 0.5): any step of 0.2 in a
        // direction within about 84 degrees of the neighbour overlaps it. Over many
        // seeds some steps are rejected; the state after a rejection tells the rule.
        let mut saw_pinned_rejection = false;
        let mut saw_free_rejection = false;
        for seed in 0..40 {
            for (neighbour, expect) in [
                (Red, Yellow),
                (Black, Yellow),
                (Green, Green),
                (Yellow, Green),
            ] {
                let start = [(0.0, 0.0, Green), (1.0 + 1e-6, 0.0, neighbour)];
                let after = diffuse_once(&start, seed);
                let (p, s) = after[0];
                if p == DVec2::ZERO {
                    assert_eq!(s, expect, "seed {seed}, neighbour {neighbour:?}");
                    if neighbour.is_pinned() {
                        saw_pinned_rejection = true;
                    } else {
                        saw_free_rejection = true;
                    }
                } else {
                    assert_eq!(s, Green);
                    let gap = (p - after[1].0).length();
                    assert!(gap >= 1.0 - 1e-9, "moved into its neighbour: gap {gap}");
                }
            }
        }
        assert!(saw_pinned_rejection && saw_free_rejection);
    }

    #[test]
    fn same_seed_same_moves() {
        let start = [(0.0, 0.0, Green), (3.0, 0.0, Yellow)];
        assert_eq!(diffuse_once(&start, 7), diffuse_once(&start, 7));
        assert_ne!(diffuse_once(&start, 7), diffuse_once(&start, 8));
    }

    #[test]
    fn direction_angles_fill_the_circle_evenly() {
        // A chi-square test of the angle histogram (36 bins of 10 degrees):
        // normalising a point of the square without the rejection step would
        // put twice the density on the diagonals as on the axes.
        let mut rng = RandomStream::seeded(5);
        let (n, bins) = (180_000, 36);
        let mut counts = vec![0u32; bins];
        for _ in 0..n {
            let d = random_direction(&mut rng);
            let turn = (d.y.atan2(d.x) / std::f64::consts::TAU).rem_euclid(1.0);
            counts[((turn * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let expected = n as f64 / bins as f64;
        let chi2: f64 = counts
            .iter()
            .map(|&c| (c as f64 - expected).powi(2) / expected)
            .sum();
        // 35 degrees of freedom: the 99.9% quantile is 66.6.
        assert!(chi2 < 66.6, "chi^2 = {chi2:.1}, counts {counts:?}");
    }

    #[test]
    fn changes_count_accepted_moves_and_recolourings() {
        // Three free discs far apart: three moves. A green disc touching a red
        // one from the inside, stepping into it in some direction: one rejected
        // move that recolours it yellow, over enough seeds.
        let start = [(0.0, 0.0, Green), (5.0, 0.0, Yellow), (-5.0, 0.0, Green)];
        let mut world = diffusing(&start, 2).build();
        world.run_system_once(diffuse).unwrap();
        assert_eq!(world.resource::<TickActivity>().changes, 3);
        for seed in 0..40 {
            let start = [(0.0, 0.0, Green), (1.0 + 1e-6, 0.0, Red)];
            let mut world = diffusing(&start, seed).build();
            world.run_system_once(diffuse).unwrap();
            let moved = particles(&mut world)[0].0 != DVec2::ZERO;
            // Moved: one change. Blocked by the red disc: recoloured, one change.
            assert_eq!(
                world.resource::<TickActivity>().changes,
                1,
                "seed {seed}, moved {moved}"
            );
        }
    }

    /// The Kolmogorov-Smirnov distance between the angles of `n`
    /// directions of `draw` (as fractions of a turn) and the uniform law.
    fn ks_distance_of_angles(n: usize, mut draw: impl FnMut() -> DVec2) -> f64 {
        let mut turns: Vec<f64> = (0..n)
            .map(|_| {
                let d = draw();
                (d.y.atan2(d.x) / std::f64::consts::TAU).rem_euclid(1.0)
            })
            .collect();
        turns.sort_by(f64::total_cmp);
        turns
            .iter()
            .enumerate()
            .map(|(k, &u)| (u - k as f64 / n as f64).max((k + 1) as f64 / n as f64 - u))
            .fold(0.0, f64::max)
    }

    #[test]
    fn direction_angles_pass_kolmogorov_smirnov_on_a_million_draws() {
        // The 0.1% critical value of the KS distance is 1.949 / sqrt(n).
        let n = 1_000_000;
        let critical = 1.949 / (n as f64).sqrt();
        let mut rng = RandomStream::seeded(11);
        let d = ks_distance_of_angles(n, || random_direction(&mut rng));
        assert!(d < critical, "KS distance {d:.2e} >= {critical:.2e}");
        // The test has the power to see a wrong law: a point of the square
        // normalised without rejection (denser towards the diagonals).
        let mut rng = RandomStream::seeded(11);
        let skewed = ks_distance_of_angles(n, || {
            let bits = rng.next_u64();
            let x = (bits as u32 as i32) as f64;
            let y = ((bits >> 32) as u32 as i32) as f64;
            DVec2::new(x, y).normalize()
        });
        assert!(skewed > 3.0 * critical, "skewed law: KS {skewed:.2e}");
    }

    #[test]
    fn every_direction_is_a_unit_vector_to_1e_12() {
        let mut rng = RandomStream::seeded(3);
        let n = 1_000_000;
        let (mut sx, mut sy) = (0.0, 0.0);
        for _ in 0..n {
            let d = random_direction(&mut rng);
            assert!((d.length_squared() - 1.0).abs() < 1e-12, "{d:?}");
            sx += d.x;
            sy += d.y;
        }
        // The mean of cos and sin vanishes within 5 standard errors.
        let se = (0.5 / n as f64).sqrt();
        assert!((sx / n as f64).abs() < 5.0 * se && (sy / n as f64).abs() < 5.0 * se);
        // And at the ends of the quarter-turn interval and its middle.
        for theta in [
            -std::f64::consts::FRAC_PI_4,
            0.0,
            std::f64::consts::FRAC_PI_4,
            0.3,
        ] {
            let (c, s) = cos_sin_quarter(theta);
            assert!((c * c + s * s - 1.0).abs() < 5e-15, "theta {theta}");
            assert!((c - theta.cos()).abs() < 2e-15 && (s - theta.sin()).abs() < 2e-15);
        }
    }

    #[test]
    fn the_quadrant_bits_turn_the_direction_by_quarter_turns() {
        // The same 62 angle bits under each of the four quadrant codes.
        let angle_bits = 0x1234_5678_9abc_def0u64 >> 2;
        let directions: Vec<DVec2> = (0..4u64)
            .map(|q| {
                let mut rng = RandomStream::restore(&[(q << 62) | angle_bits; 312]).unwrap();
                random_direction(&mut rng)
            })
            .collect();
        for k in 1..4 {
            let turned = directions[0].perp();
            let expected = (0..k - 1).fold(turned, |d, _| d.perp());
            assert_eq!(directions[k], expected, "quadrant {k}");
        }
    }

    #[test]
    fn each_species_steps_its_own_length() {
        use crate::model::species::SpeciesTable;
        let start = [(0.0, 0.0, Green), (5.0, 0.0, Green)];
        let mut world = BareWorld::sized()
            .particles(&start)
            .species(&[0, 1])
            .with_resource(DiffusionStep { length_um: STEP })
            .with_resource(DomainStreams::seeded(3, 1))
            .move_context(15.0)
            .with_species_table([15.0, 15.0])
            .build();
        world.resource_mut::<SpeciesTable>().diffusion_step_um = vec![0.2, 0.1];
        world.run_system_once(diffuse).unwrap();
        let after = particles(&mut world);
        let moved = |k: usize| (after[k].0 - DVec2::new(start[k].0, start[k].1)).length();
        assert!((moved(0) - 0.2).abs() < 1e-12, "small moved {}", moved(0));
        assert!((moved(1) - 0.1).abs() < 1e-12, "large moved {}", moved(1));
    }

    #[test]
    fn stokes_einstein_sets_the_species_steps() {
        // D = 0.2 um^2/s for the first species (r 0.25), so 0.1 for r 0.5:
        // steps sqrt(2 D dt) with dt = 1e-3 s.
        let world = BareWorld::sized().with_species_table([15.0, 15.0]).build();
        let table = world.resource::<crate::model::species::SpeciesTable>();
        let expected = [(2.0f64 * 0.2 * 1e-3).sqrt(), (2.0f64 * 0.1 * 1e-3).sqrt()];
        for (k, e) in expected.iter().enumerate() {
            assert!(
                (table.diffusion_step_um[k] - e).abs() < 1e-15,
                "species {k}"
            );
        }
    }
}
