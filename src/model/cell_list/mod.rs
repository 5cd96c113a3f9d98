//! Uniform spatial grid over the droplet, the one acceleration structure of the
//! simulation: overlap tests look at the 3 x 3 cells around a trial position,
//! the capillary search and the observers walk rings of cells outwards.
//!
//! Cells are squares of side `2 r_p` (the contact distance), so every disc that
//! can overlap a trial position lies in the 3 x 3 block around it. Hard discs at
//! least `2 r_p (1 - 1e-9)` apart fit at most four to such a square (five need a
//! side of `sqrt(2)` times their distance), so each cell is a fixed array of
//! [`CELL_CAPACITY`] slots: no allocation after construction, one contiguous
//! `Vec` for the whole grid.
//!
//! The grid also mirrors each particle's position and state by
//! [`ParticleIndex`](crate::model::components::ParticleIndex), so that a neighbour test
//! reads two dense arrays instead of querying the ECS. Systems that move a
//! particle or change its state update the component and the mirror together.
//!
//! **Clearance certificates.** Most diffusion steps are 2% of `r_p` long and
//! cannot reach any neighbour, yet each would cost a 3 x 3 scan. So a scan that
//! accepts a move also certifies a clearance `c`: every other centre is at least
//! the contact distance plus `c` away (within the scanned block, and the block
//! reaches at least that far). Later moves of that particle skip the scan while
//! its own travel since the certificate, plus the trial step, plus the drift of
//! everybody else (the sum over diffusion and advection sweeps of the longest
//! move in each, an upper bound for any one particle, who moves at most once a
//! sweep) stays below `c`. A capillary jump, which can land anywhere, clears
//! the certificates around its landing point. A skipped scan is one that would
//! have found no overlap, so results are unchanged, bit for bit.
//!
//! Slots hold `index + 1`, 0 marks an empty slot, and a cell's occupied slots
//! always come first, so a scan stops at the first empty one. Entry 0 of the
//! mirror arrays is a sentinel disc at infinity (never close to anything).

mod certificates;
mod grid;
mod queries;

use bevy_ecs::prelude::Resource;
use glam::DVec2;

use crate::model::components::ColourState;

/// Slots per cell (see the module docs for why four always suffice).
pub const CELL_CAPACITY: usize = 4;
/// An empty slot: it refers to the sentinel at infinity.
const EMPTY: u32 = 0;

/// Relative tolerance of the overlap test: discs overlap when their centres are
/// closer than `2 r_p (1 - OVERLAP_TOLERANCE)`, so touching discs are allowed.
pub const OVERLAP_TOLERANCE: f64 = 1e-9;

/// What stops a trial position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// Only green or yellow discs overlap it.
    Free,
    /// At least one black or red disc overlaps it.
    Pinned,
}

/// Grid of particle indices plus mirrored positions and states (see module docs).
#[derive(Resource, Debug, Clone)]
pub struct CellList {
    origin_um: DVec2,
    cell_side_um: f64,
    cells_per_side: usize,
    contact_distance_squared: f64,
    cells: Vec<[u32; CELL_CAPACITY]>,
    /// Cell of each particle, by index (kept: recomputing it from the old
    /// position costs a division and two clamps per move).
    cell_of: Vec<u32>,
    /// Slot-numbered (index + 1) positions, entry 0 the sentinel at infinity.
    slot_positions: Vec<DVec2>,
    /// Slot-numbered states, entry 0 the sentinel's (green: never pinned).
    slot_states: Vec<ColourState>,
    /// Per particle: certified clearance (0: none), um.
    clearance_um: Vec<f64>,
    /// Per particle: everybody's drift bound when the certificate was made, um.
    certified_at_drift_um: Vec<f64>,
    /// Per particle: own travel since the certificate, um.
    travel_um: Vec<f64>,
    /// Drift bound of the completed sweeps, um.
    drift_um: f64,
    /// Longest move of the current sweep so far, um.
    sweep_longest_um: f64,
}

/// Margin kept off every certificate for rounding, um (distances are exact to
/// about 1e-14 um; steps are 1e-3 um and more).
const CLEARANCE_SAFETY_UM: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_with(points: &[(f64, f64, ColourState)]) -> CellList {
        let mut cells = CellList::new(10.0, 0.5, points.len());
        for &(x, y, s) in points {
            assert!(cells.push(DVec2::new(x, y), s));
        }
        cells
    }

    #[test]
    fn touching_is_allowed_overlap_is_not() {
        let cells = grid_with(&[(0.0, 0.0, ColourState::Green)]);
        assert_eq!(cells.blocker(99, 99, DVec2::new(1.0, 0.0)), None);
        assert_eq!(
            cells.blocker(99, 99, DVec2::new(0.999, 0.0)),
            Some(Blocker::Free)
        );
        assert_eq!(
            cells.blocker(0, 0, DVec2::new(0.5, 0.0)),
            None,
            "a particle never blocks itself"
        );
    }

    #[test]
    fn pinned_blocker_wins_over_free_one() {
        let cells = grid_with(&[(0.0, 0.0, ColourState::Green), (1.6, 0.0, ColourState::Red)]);
        assert_eq!(
            cells.blocker(99, 99, DVec2::new(0.8, 0.0)),
            Some(Blocker::Pinned)
        );
    }

    #[test]
    fn moving_across_cells_keeps_the_grid_consistent() {
        let mut cells = grid_with(&[(0.0, 0.0, ColourState::Green)]);
        cells.move_particle(0, DVec2::new(5.0, -3.0));
        // No slot left behind in the old cell, one in the new.
        assert_eq!(cells.consistency_error(), None);
        assert_eq!(cells.blocker(99, 99, DVec2::new(0.0, 0.0)), None);
        assert_eq!(
            cells.blocker(99, 99, DVec2::new(5.2, -3.0)),
            Some(Blocker::Free)
        );
    }

    #[test]
    fn nearest_within_respects_reach_filter_and_ties() {
        let cells = grid_with(&[
            (0.0, 0.0, ColourState::Black),
            (3.0, 0.0, ColourState::Green),
            (0.0, 4.0, ColourState::Red),
            (0.0, -4.0, ColourState::Red),
        ]);
        let pinned = |s: ColourState| s.is_pinned();
        assert_eq!(
            cells.nearest_within(0, DVec2::ZERO, 5.0, pinned),
            Some((2, 4.0))
        );
        assert_eq!(cells.nearest_within(0, DVec2::ZERO, 3.9, pinned), None);
        assert_eq!(
            cells.nearest_within(0, DVec2::ZERO, 5.0, |_| true),
            Some((1, 3.0))
        );
    }
}
