//! The collision-checked move shared by diffusion and advection (MODEL.md
//! "Where the numerics bite").
//!
//! A move of displacement `d` is cut into `k = ceil(|d| / max_substep)` equal
//! sub-steps (one, for the paper's parameters: there every step is about 1% of
//! `r_p`). Each sub-step's end is tested for overlap; the particle advances to
//! the last free sub-step end. When it has more than one sub-step, the move also
//! ends at the first sub-step end inside the fixing band `|r - R_f| <= r_p`, so
//! the particle turns black at the next transitions instead of jumping over the
//! band. With one sub-step this is exactly the paper's accept-or-reject move.
//!
//! Why sub-steps of at most `r_p / 2` (the default `max_substep_rp = 0.5`): a
//! straight path whose chord through another disc's exclusion circle (radius
//! `2 r_p`) is longer than a sub-step is always caught, so a missed graze passes
//! at more than `sqrt(4 - 1/16) r_p = 1.98 r_p` from the other centre, an
//! overlap depth below 1% of `r_p` that lasts only inside the move. And a
//! sub-step changes `r` by at most `r_p / 2`, a quarter of the band's width
//! `2 r_p`, so no sub-step can cross the band.

use glam::DVec2;

use crate::engine::grid::{Blocker, Candidate, MAX_SPECIES};
use crate::engine::{CertifiedOutcome, DomainTask, OwnRow};
use crate::model::components::{ColourState, Height};
use crate::model::species::SizeBands;

/// Every species' [`FixingBand`] of the tick (species 0 alone for one size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixingBands([FixingBand; MAX_SPECIES]);

impl FixingBands {
    /// The annuli of `sizes`' bands.
    pub fn new(sizes: &SizeBands) -> Self {
        let mut bands = [FixingBand::new(0.0, 0.0); MAX_SPECIES];
        for (band, b) in bands.iter_mut().zip(sizes.all()) {
            *band = FixingBand::new(b.fixing_radius_um, b.particle_radius_um);
        }
        Self(bands)
    }

    /// The band of species `species`.
    #[inline]
    pub fn of_species(&self, species: usize) -> FixingBand {
        self.0[species]
    }
}

/// The annulus `|r - R_f| <= r_p` of the current tick, as squared radii.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixingBand {
    inner_squared: f64,
    outer_squared: f64,
}

impl FixingBand {
    /// The band around `fixing_radius_um` of half-width `particle_radius_um`.
    pub fn new(fixing_radius_um: f64, particle_radius_um: f64) -> Self {
        let inner = (fixing_radius_um - particle_radius_um).max(0.0);
        let outer = fixing_radius_um + particle_radius_um;
        Self {
            inner_squared: inner * inner,
            outer_squared: outer * outer,
        }
    }

    /// Whether `p` lies in the band.
    #[inline]
    pub fn contains(&self, p: DVec2) -> bool {
        let r2 = p.length_squared();
        r2 >= self.inner_squared && r2 <= self.outer_squared
    }
}

/// Where a move ended and what, if anything, stopped it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveResult {
    /// Final centre, um (equal to the start if the first sub-step was blocked).
    pub end: DVec2,
    /// The blocker of the first rejected sub-step, if one was rejected.
    pub blocked_by: Option<Blocker>,
}

/// Where a move aloft (passing over, MODEL.md "Passing over": nothing to
/// test for overlap) of `displacement` from `from` ends: as a checked move,
/// at the first of its `ceil(|d| / max_substep)` equal sub-step ends inside
/// the band when it has more than one, so that it cannot jump over the
/// band; otherwise at its end.
pub fn aloft_end(band: FixingBand, max_substep_um: f64, from: DVec2, displacement: DVec2) -> DVec2 {
    let length_squared = displacement.length_squared();
    if length_squared > max_substep_um * max_substep_um {
        let pieces = (length_squared.sqrt() / max_substep_um).ceil();
        for k in 1..pieces as usize {
            let end = from + displacement * (k as f64 / pieces);
            if band.contains(end) {
                return end;
            }
        }
    }
    from + displacement
}

/// When particle `row` is aloft (`aloft`: every row's height, given only
/// when passing over keeps some rows aloft), moves it unchecked by
/// `displacement` from `from`, stopping in the band as [`aloft_end`] says,
/// and counts the move; returns whether it did (otherwise nothing changed,
/// and the checked move is the caller's).
#[inline]
pub fn move_if_aloft<'t>(
    task: &mut DomainTask<'t, '_>,
    aloft: Option<&[Height]>,
    (band, max_substep_um): (FixingBand, f64),
    row: OwnRow<'t>,
    from: DVec2,
    displacement: DVec2,
) -> bool {
    if !aloft.is_some_and(|heights| heights[row.index()].aloft) {
        return false;
    }
    let end = aloft_end(band, max_substep_um, from, displacement);
    task.move_aloft(row, from, end);
    task.tally().changes += 1;
    true
}

/// Moves particle `row` (of the task's domain) from `from` by `displacement`
/// (um) in collision-checked sub-steps no longer than `max_substep_um`,
/// updating the columns, the grid and the task's tally.
pub fn displace<'t>(
    task: &mut DomainTask<'t, '_>,
    band: FixingBand,
    max_substep_um: f64,
    row: OwnRow<'t>,
    from: DVec2,
    displacement: DVec2,
) -> MoveResult {
    if task.grid().sized() {
        displace_as::<true>(task, band, max_substep_um, row, from, displacement)
    } else {
        displace_as::<false>(task, band, max_substep_um, row, from, displacement)
    }
}

/// [`displace`] in a grid known to be of several sizes (`SIZED`) or of one
/// (the systems choose once per domain, so that each size's moves are
/// compiled for it).
#[inline]
pub fn displace_as<'t, const SIZED: bool>(
    task: &mut DomainTask<'t, '_>,
    band: FixingBand,
    max_substep_um: f64,
    row: OwnRow<'t>,
    from: DVec2,
    displacement: DVec2,
) -> MoveResult {
    let length_squared = displacement.length_squared();
    let tally = task.tally();
    if length_squared > tally.largest_displacement_squared_um2 {
        tally.largest_displacement_squared_um2 = length_squared;
    }
    if length_squared <= max_substep_um * max_substep_um {
        return displace_in_one_step::<SIZED>(task, row, from, from + displacement, length_squared);
    }
    task.tally().substepped_moves += 1;
    let (end, blocked_by, band_stop) =
        substepped_end::<SIZED>(task, band, max_substep_um, row, from, displacement);
    if band_stop {
        task.tally().band_stops += 1;
    }
    if end != from {
        task.move_to(row, from, end, (end - from).length());
    }
    // No certificate after a long move; it counts in everybody's drift.
    task.uncertify(row);
    MoveResult { end, blocked_by }
}

/// The paper's accept-or-reject move to `trial`, at squared distance
/// `length_squared`. When the particle's certificate covers the move, it
/// decides it (no scan); otherwise a scan decides it and certifies the
/// particle afresh.
#[inline]
fn displace_in_one_step<'t, const SIZED: bool>(
    task: &mut DomainTask<'t, '_>,
    row: OwnRow<'t>,
    from: DVec2,
    trial: DVec2,
    length_squared: f64,
) -> MoveResult {
    let accepted = MoveResult {
        end: trial,
        blocked_by: None,
    };
    match task.certified_outcome_as::<SIZED>(row, trial, length_squared) {
        CertifiedOutcome::Blocked(blocker) => {
            debug_assert_eq!(
                task.blocker(row, row, trial),
                Some(blocker),
                "certificate wrong for row {row:?}"
            );
            return MoveResult {
                end: from,
                blocked_by: Some(blocker),
            };
        }
        CertifiedOutcome::Free => {
            debug_assert_eq!(
                task.blocker(row, row, trial),
                None,
                "certificate wrong for row {row:?}"
            );
            let length = length_squared.sqrt();
            task.move_to(row, from, trial, length);
            task.spend_certificate(row, length);
            return accepted;
        }
        CertifiedOutcome::Uncovered => {}
    }
    let length = length_squared.sqrt();
    let cap = task.grid().certificate_cap_um();
    let scan = task.scan_as::<SIZED>(row, trial, cap);
    if scan.blocker.is_some() {
        // Certified around the trial point, `length` from the particle.
        task.certify(row, &scan, length);
        return MoveResult {
            end: from,
            blocked_by: scan.blocker,
        };
    }
    task.move_to(row, from, trial, length);
    task.certify(row, &scan, 0.0);
    accepted
}

/// Walks a long move in `ceil(|d| / max_substep)` equal sub-steps, each end
/// tested for overlap; returns the last free end, the blocker of the first
/// rejected sub-step, and whether the walk stopped early on entering the band.
fn substepped_end<'t, const SIZED: bool>(
    task: &DomainTask<'t, '_>,
    band: FixingBand,
    max_substep_um: f64,
    row: OwnRow<'t>,
    from: DVec2,
    displacement: DVec2,
) -> (DVec2, Option<Blocker>, bool) {
    let substeps = (displacement.length() / max_substep_um).ceil();
    // The discs near the whole path, gathered once (the grid does not change
    // while the particle walks); a very long path scans at every sub-step.
    let mut near = [Candidate::default(); 48];
    debug_assert_eq!(from, task.position(row));
    let gathered = task.gather_along(row, from + displacement, &mut near);
    let mut end = from;
    for k in 1..=(substeps as u64) {
        // From the start each time, so that rounding does not accumulate.
        let trial = from + displacement * (k as f64 / substeps);
        let blocker = match gathered {
            Some(count) => task.grid().blocker_among(&near[..count], trial),
            None => task.blocker_as::<SIZED>(row, row, trial),
        };
        debug_assert_eq!(
            blocker,
            task.blocker(row, row, trial),
            "the gathered discs miss one"
        );
        if let Some(blocker) = blocker {
            return (end, Some(blocker), false);
        }
        end = trial;
        if band.contains(trial) {
            return (end, None, (k as f64) < substeps);
        }
    }
    (end, None, false)
}

/// Records a move's outcome in the tally and the state: green turns yellow
/// when a black or red disc blocked it (MODEL.md "Particle states"). Counts a
/// change for the move and one for the recolouring (the fixed-point stop).
#[inline]
pub fn apply_move<'t>(
    task: &mut DomainTask<'t, '_>,
    row: OwnRow<'t>,
    from: DVec2,
    result: MoveResult,
) {
    if result.end != from {
        task.tally().changes += 1;
    }
    if result.blocked_by == Some(Blocker::Pinned) && task.state(row) == ColourState::Green {
        task.set_state(row, ColourState::Yellow);
        task.tally().changes += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_support::*;

    #[test]
    fn a_move_aloft_stops_in_the_band_as_a_checked_move_does() {
        // The band 9.5-10.5 um; sub-steps of 0.25 um.
        let band = FixingBand::new(10.0, 0.5);
        let from = DVec2::new(8.0, 0.0);
        // 4 um in 16 pieces: the first end inside is 9.5 um.
        assert_eq!(
            aloft_end(band, 0.25, from, DVec2::new(4.0, 0.0)),
            DVec2::new(9.5, 0.0)
        );
        // One piece: the end, wherever it is.
        assert_eq!(
            aloft_end(band, 2.0, from, DVec2::new(2.0, 0.0)),
            DVec2::new(10.0, 0.0)
        );
        // Away from the band: the end.
        let inward = DVec2::new(-4.0, 0.0);
        assert_eq!(aloft_end(band, 0.25, from, inward), from + inward);
    }

    /// What `displace` works on: a domain's task over `discs`.
    fn task_world(discs: &[(f64, f64, ColourState)]) -> bevy_ecs::world::World {
        BareWorld::new().particles(discs).domain_task().build()
    }

    /// Runs one `displace` of particle 0 in a world of the given discs (band
    /// around `fixing_um`, sub-steps of 0.25 um) and returns the result, the
    /// particle's position afterwards and the tally.
    fn displace_first(
        discs: &[(f64, f64, ColourState)],
        fixing_um: f64,
        displacement: DVec2,
    ) -> (
        MoveResult,
        Vec<(DVec2, ColourState)>,
        crate::engine::domains::DomainTally,
    ) {
        let mut world = task_world(discs);
        let band = FixingBand::new(fixing_um, RP);
        let from = DVec2::new(discs[0].0, discs[0].1);
        let (result, tally) = with_task(&mut world, |task| {
            let first = task.rows().next().unwrap();
            let r = displace(task, band, 0.25, first, from, displacement);
            (r, *task.tally())
        });
        (result, particles(&mut world), tally)
    }

    #[test]
    fn long_move_is_stopped_before_a_disc_it_would_jump_over() {
        // A 6 um jump would land beyond the red disc at x = 3 without overlapping it.
        let (result, after, tally) = displace_first(
            &[(0.0, 0.0, ColourState::Green), (3.0, 0.0, ColourState::Red)],
            15.0,
            DVec2::new(6.0, 0.0),
        );
        assert_eq!(result.blocked_by, Some(Blocker::Pinned));
        // Sub-steps of 0.25 um: the 8th ends at x = 2.0, touching the red disc
        // (centres 1.0 = 2 r_p apart); the 9th would overlap it.
        assert_eq!(result.end, DVec2::new(2.0, 0.0));
        assert_eq!(
            after[0].0, result.end,
            "the columns and grid follow the move"
        );
        assert_eq!(tally.substepped_moves, 1);
        assert_eq!(tally.largest_displacement_squared_um2, 36.0);
    }

    #[test]
    fn long_move_ends_in_the_fixing_band() {
        let (result, after, tally) = displace_first(
            &[(10.0, 0.0, ColourState::Green)],
            14.0,
            DVec2::new(8.0, 0.0),
        );
        assert!(FixingBand::new(14.0, RP).contains(result.end));
        assert_eq!(result.end, DVec2::new(13.5, 0.0));
        assert_eq!((tally.band_stops, tally.substepped_moves), (1, 1));
        assert_eq!(
            after[0].0, result.end,
            "the columns and grid follow the move"
        );
    }

    #[test]
    fn a_free_long_move_goes_all_the_way_and_is_no_band_stop() {
        // The band's inner edge (13.5) is reached by the last sub-step only.
        let (result, _, tally) = displace_first(
            &[(10.0, 0.0, ColourState::Green)],
            14.0,
            DVec2::new(3.5, 0.0),
        );
        assert_eq!(
            result,
            MoveResult {
                end: DVec2::new(13.5, 0.0),
                blocked_by: None
            }
        );
        assert_eq!((tally.substepped_moves, tally.band_stops), (1, 0));
    }

    #[test]
    fn a_move_is_split_exactly_when_it_is_longer_than_one_sub_step() {
        // Sub-steps of 0.25 um: a 0.5 um move takes two; one of exactly 0.25 um
        // is a single step.
        for (length, split) in [(0.5, 1), (0.25, 0), (0.26, 1)] {
            let (result, _, tally) = displace_first(
                &[(0.0, 0.0, ColourState::Green)],
                15.0,
                DVec2::new(length, 0.0),
            );
            assert_eq!(result.end, DVec2::new(length, 0.0));
            assert_eq!(tally.substepped_moves, split, "a move of {length} um");
        }
    }

    #[test]
    fn short_move_is_all_or_nothing() {
        let (result, after, tally) = displace_first(
            &[
                (0.0, 0.0, ColourState::Green),
                (1.05, 0.0, ColourState::Green),
            ],
            15.0,
            DVec2::new(0.1, 0.0),
        );
        assert_eq!(
            result,
            MoveResult {
                end: DVec2::ZERO,
                blocked_by: Some(Blocker::Free)
            }
        );
        assert_eq!(after[0].0, DVec2::ZERO);
        assert_eq!(tally.substepped_moves, 0);
    }

    #[test]
    fn a_scan_certifies_and_certified_moves_skip_scans_until_spent() {
        // Neighbours 1.1 um (the partner) and 1.3 um away (contact 1.0): the
        // first move's scan certifies the margin of all but the partner; moves
        // of 0.01 um away from both then need no scan until it is spent, each
        // landing exactly where a scan would have let it.
        let mut world = task_world(&[
            (0.0, 0.0, ColourState::Green),
            (1.1, 0.0, ColourState::Green),
            (0.0, 1.3, ColourState::Green),
        ]);
        let band = FixingBand::new(15.0, RP);
        with_task(&mut world, |task| {
            let first = task.rows().next().unwrap();
            let step = DVec2::new(-0.01, 0.0);
            let mut from = DVec2::ZERO;
            let squared = step.length_squared();
            assert_eq!(
                task.certified_outcome(first, from + step, squared),
                CertifiedOutcome::Uncovered,
                "no certificate yet"
            );
            let mut certified = 0;
            for _ in 0..40 {
                if task.certified_outcome(first, from + step, squared)
                    != CertifiedOutcome::Uncovered
                {
                    certified += 1;
                }
                let r = displace(task, band, 0.25, first, from, step);
                assert_eq!(r.end, from + step);
                from = r.end;
            }
            assert!(certified >= 20, "only {certified} moves were certified");
        });
    }

    #[test]
    fn a_certificate_decides_moves_into_its_partner_exactly() {
        // A green disc pressed against a red partner, a free margin elsewhere:
        // after one scan, a step into the partner is rejected as pinned without
        // a scan and a step away is accepted, as a scan would decide.
        let mut world = task_world(&[
            (0.0, 0.0, ColourState::Green),
            (1.0 + 1e-7, 0.0, ColourState::Red),
        ]);
        let band = FixingBand::new(15.0, RP);
        with_task(&mut world, |task| {
            let first = task.rows().next().unwrap();
            let into = DVec2::new(0.01, 0.0);
            let r = displace(task, band, 0.25, first, DVec2::ZERO, into);
            assert_eq!(r.blocked_by, Some(Blocker::Pinned), "the scan rejects it");
            assert_eq!(
                task.certified_outcome(first, into, 1e-4),
                CertifiedOutcome::Blocked(Blocker::Pinned)
            );
            let away = DVec2::new(-0.01, 0.0);
            assert_eq!(
                task.certified_outcome(first, away, 1e-4),
                CertifiedOutcome::Free
            );
            let r = displace(task, band, 0.25, first, DVec2::ZERO, away);
            assert_eq!(
                r,
                MoveResult {
                    end: away,
                    blocked_by: None
                }
            );
        });
    }

    #[test]
    fn a_certificate_decides_a_partner_of_another_size_at_their_own_contact() {
        // A small green disc (0.25 um) 0.76 um from a large red one (0.5 um):
        // their contact is 0.75 um, so a step of 0.02 um towards it overlaps
        // (the small-small contact, 0.5 um, would not) and one away does not.
        let mut world = BareWorld::sized()
            .particles(&[
                (0.0, 0.0, ColourState::Green),
                (0.76, 0.0, ColourState::Red),
            ])
            .species(&[0, 1])
            .domain_task()
            .build();
        let band = FixingBand::new(15.0, SMALL);
        with_task(&mut world, |task| {
            let first = task.rows().next().unwrap();
            let into = DVec2::new(0.02, 0.0);
            let r = displace(task, band, 0.125, first, DVec2::ZERO, into);
            assert_eq!(r.blocked_by, Some(Blocker::Pinned), "the scan rejects it");
            // Certified now, with the large disc as its partner.
            assert_eq!(
                task.certified_outcome(first, into, 4e-4),
                CertifiedOutcome::Blocked(Blocker::Pinned)
            );
            let short = DVec2::new(0.005, 0.0);
            assert_eq!(
                task.certified_outcome(first, short, 2.5e-5),
                CertifiedOutcome::Free
            );
            let away = DVec2::new(-0.02, 0.0);
            assert_eq!(
                task.certified_outcome(first, away, 4e-4),
                CertifiedOutcome::Free
            );
        });
    }
}
