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

use bevy_ecs::change_detection::DetectChangesMut;
use glam::DVec2;

use crate::model::cell_list::{Blocker, CellList};
use crate::model::resources::NumericsCounters;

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

/// Moves particle `index` from `from` by `displacement` (um) in collision-checked
/// sub-steps no longer than `max_substep_um`, updating the cell list and the
/// counters; the caller writes the returned end into the ECS component.
#[inline]
pub fn displace(
    cells: &mut CellList,
    counters: &mut NumericsCounters,
    band: FixingBand,
    max_substep_um: f64,
    index: u32,
    from: DVec2,
    displacement: DVec2,
) -> MoveResult {
    let length_squared = displacement.length_squared();
    if length_squared > counters.largest_displacement_squared_um2 {
        counters.largest_displacement_squared_um2 = length_squared;
    }
    if length_squared <= max_substep_um * max_substep_um {
        return displace_in_one_step(cells, index, from + displacement, length_squared.sqrt());
    }
    counters.substepped_moves += 1;
    let (end, blocked_by, band_stop) =
        substepped_end(cells, band, max_substep_um, index, from, displacement);
    if band_stop {
        counters.band_stops += 1;
    }
    if end != from {
        cells.move_particle(index, end);
    }
    // No certificate after a long move; it counts in everybody's drift.
    cells.note_scanned_move(index, length_squared.sqrt(), 0.0);
    MoveResult { end, blocked_by }
}

/// The paper's accept-or-reject move to `trial`, `length` um away; a scan is
/// skipped when the particle's clearance certificate covers the move, and a
/// scan that accepts certifies a new clearance.
#[inline]
fn displace_in_one_step(cells: &mut CellList, index: u32, trial: DVec2, length: f64) -> MoveResult {
    // A certified particle cannot reach anyone: no scan needed.
    if cells.certified_free(index, length) {
        debug_assert_eq!(
            cells.blocker(index, index, trial),
            None,
            "certificate wrong for {index}"
        );
        cells.move_particle(index, trial);
        cells.note_certified_move(index, length);
        return MoveResult {
            end: trial,
            blocked_by: None,
        };
    }
    match cells.blocker_or_clearance(index, trial) {
        Err(blocker) => {
            let from = cells.position(index);
            cells.note_scanned_move(index, 0.0, 0.0);
            MoveResult {
                end: from,
                blocked_by: Some(blocker),
            }
        }
        Ok(clearance) => {
            cells.move_particle(index, trial);
            cells.note_scanned_move(index, length, clearance);
            MoveResult {
                end: trial,
                blocked_by: None,
            }
        }
    }
}

/// Walks a long move in `ceil(|d| / max_substep)` equal sub-steps, each end
/// tested for overlap; returns the last free end, the blocker of the first
/// rejected sub-step, and whether the walk stopped early on entering the band.
fn substepped_end(
    cells: &CellList,
    band: FixingBand,
    max_substep_um: f64,
    index: u32,
    from: DVec2,
    displacement: DVec2,
) -> (DVec2, Option<Blocker>, bool) {
    let substeps = (displacement.length() / max_substep_um).ceil();
    let mut end = from;
    for k in 1..=(substeps as u64) {
        // From the start each time, so that rounding does not accumulate.
        let trial = from + displacement * (k as f64 / substeps);
        if let Some(blocker) = cells.blocker(index, index, trial) {
            return (end, Some(blocker), false);
        }
        end = trial;
        if band.contains(trial) {
            return (end, None, (k as f64) < substeps);
        }
    }
    (end, None, false)
}

/// Records a move's outcome in the ECS components and the cell list's state
/// mirror: the new centre, and green turning yellow when a black or red disc
/// blocked it (MODEL.md "Particle states"). Returns the number of changes
/// (moved, recoloured) for the fixed-point stop.
#[inline]
pub fn apply_move(
    result: MoveResult,
    index: u32,
    position: &mut bevy_ecs::change_detection::Mut<crate::model::components::Position>,
    state: &mut bevy_ecs::change_detection::Mut<crate::model::components::ColourState>,
    cells: &mut CellList,
) -> u64 {
    use crate::model::components::ColourState;
    let mut changes = 0;
    if result.end != position.0 {
        position.bypass_change_detection().0 = result.end;
        changes += 1;
    }
    if result.blocked_by == Some(Blocker::Pinned) && **state == ColourState::Green {
        *state.bypass_change_detection() = ColourState::Yellow;
        cells.set_state(index, ColourState::Yellow);
        changes += 1;
    }
    changes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::components::ColourState;

    fn single(at: DVec2) -> CellList {
        let mut cells = CellList::new(20.0, 0.5, 2);
        assert!(cells.push(at, ColourState::Green));
        cells
    }

    #[test]
    fn long_move_is_stopped_before_a_disc_it_would_jump_over() {
        let mut cells = single(DVec2::ZERO);
        assert!(cells.push(DVec2::new(3.0, 0.0), ColourState::Red));
        let mut counters = NumericsCounters::default();
        let band = FixingBand::new(15.0, 0.5);
        // A 6 um jump would land beyond the red disc at x = 3 without overlapping it.
        let result = displace(
            &mut cells,
            &mut counters,
            band,
            0.25,
            0,
            DVec2::ZERO,
            DVec2::new(6.0, 0.0),
        );
        assert_eq!(result.blocked_by, Some(Blocker::Pinned));
        // Sub-steps of 0.25 um: the 8th ends at x = 2.0, touching the red disc
        // (centres 1.0 = 2 r_p apart); the 9th would overlap it.
        assert_eq!(result.end, DVec2::new(2.0, 0.0));
        assert_eq!(cells.position(0), result.end, "the grid follows the move");
        assert_eq!(cells.consistency_error(), None);
        assert_eq!(counters.substepped_moves, 1);
        assert_eq!(counters.largest_displacement_um(), 6.0);
    }

    #[test]
    fn long_move_ends_in_the_fixing_band() {
        let mut cells = single(DVec2::new(10.0, 0.0));
        let mut counters = NumericsCounters::default();
        let band = FixingBand::new(14.0, 0.5);
        let result = displace(
            &mut cells,
            &mut counters,
            band,
            0.25,
            0,
            DVec2::new(10.0, 0.0),
            DVec2::new(8.0, 0.0),
        );
        assert!(band.contains(result.end));
        assert_eq!(result.end, DVec2::new(13.5, 0.0));
        assert_eq!(counters.band_stops, 1);
        assert_eq!(counters.substepped_moves, 1);
        assert_eq!(cells.position(0), result.end, "the grid follows the move");
        assert_eq!(cells.consistency_error(), None);
    }

    #[test]
    fn a_free_long_move_goes_all_the_way_and_is_no_band_stop() {
        let mut cells = single(DVec2::ZERO);
        let mut counters = NumericsCounters::default();
        // The band's inner edge (13.5) is reached by the last sub-step only.
        let band = FixingBand::new(14.0, 0.5);
        let result = displace(
            &mut cells,
            &mut counters,
            band,
            0.25,
            0,
            DVec2::new(10.0, 0.0),
            DVec2::new(3.5, 0.0),
        );
        assert_eq!(
            result,
            MoveResult {
                end: DVec2::new(13.5, 0.0),
                blocked_by: None
            }
        );
        assert_eq!((counters.substepped_moves, counters.band_stops), (1, 0));
    }

    #[test]
    fn short_move_is_all_or_nothing() {
        let mut cells = single(DVec2::ZERO);
        assert!(cells.push(DVec2::new(1.05, 0.0), ColourState::Green));
        let mut counters = NumericsCounters::default();
        let band = FixingBand::new(15.0, 0.5);
        let result = displace(
            &mut cells,
            &mut counters,
            band,
            0.25,
            0,
            DVec2::ZERO,
            DVec2::new(0.1, 0.0),
        );
        assert_eq!(
            result,
            MoveResult {
                end: DVec2::ZERO,
                blocked_by: Some(Blocker::Free)
            }
        );
        assert_eq!(counters.substepped_moves, 0);
    }
}
