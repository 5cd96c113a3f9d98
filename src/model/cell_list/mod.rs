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

impl CellList {
    /// An empty grid of cells of side `2 r_p` covering the square
    /// `[-half_width_um, half_width_um]^2` plus one cell of margin on each side.
    pub fn new(half_width_um: f64, particle_radius_um: f64, capacity_particles: usize) -> Self {
        let cell_side_um = 2.0 * particle_radius_um;
        let cells_per_side = (2.0 * half_width_um / cell_side_um).ceil() as usize + 2;
        let contact = 2.0 * particle_radius_um * (1.0 - OVERLAP_TOLERANCE);
        Self {
            origin_um: DVec2::splat(-half_width_um - cell_side_um),
            cell_side_um,
            cells_per_side,
            contact_distance_squared: contact * contact,
            cells: vec![[EMPTY; CELL_CAPACITY]; cells_per_side * cells_per_side],
            cell_of: Vec::with_capacity(capacity_particles),
            slot_positions: {
                let mut v = Vec::with_capacity(capacity_particles + 1);
                v.push(DVec2::splat(f64::INFINITY));
                v
            },
            slot_states: {
                let mut v = Vec::with_capacity(capacity_particles + 1);
                v.push(ColourState::Green);
                v
            },
            clearance_um: Vec::with_capacity(capacity_particles),
            certified_at_drift_um: Vec::with_capacity(capacity_particles),
            travel_um: Vec::with_capacity(capacity_particles),
            drift_um: 0.0,
            sweep_longest_um: 0.0,
        }
    }

    /// Number of particles stored.
    pub fn len(&self) -> usize {
        self.slot_positions.len() - 1
    }

    /// True when no particle is stored.
    pub fn is_empty(&self) -> bool {
        self.slot_positions.len() == 1
    }

    /// Heap bytes held (grid, cell index and mirrors), for the memory figures.
    pub fn heap_bytes(&self) -> usize {
        self.cells.capacity() * std::mem::size_of::<[u32; CELL_CAPACITY]>()
            + self.cell_of.capacity() * 4
            + self.slot_positions.capacity() * std::mem::size_of::<DVec2>()
            + self.slot_states.capacity()
            + (self.clearance_um.capacity()
                + self.certified_at_drift_um.capacity()
                + self.travel_um.capacity())
                * 8
    }

    /// Starts a diffusion or advection sweep (each particle moves at most once in it).
    #[inline]
    pub fn begin_sweep(&mut self) {
        self.drift_um += self.sweep_longest_um;
        self.sweep_longest_um = 0.0;
    }

    /// Whether particle `index` can move by `length_um` without a scan: its
    /// certificate still covers its own travel, the step and everybody's drift.
    #[inline]
    pub fn certified_free(&self, index: u32, length_um: f64) -> bool {
        let i = index as usize;
        let drift = self.drift_um + self.sweep_longest_um - self.certified_at_drift_um[i];
        self.travel_um[i] + length_um + drift < self.clearance_um[i]
    }

    /// Records a move of `length_um` made under a certificate.
    #[inline]
    pub fn note_certified_move(&mut self, index: u32, length_um: f64) {
        self.travel_um[index as usize] += length_um;
        self.sweep_longest_um = self.sweep_longest_um.max(length_um);
    }

    /// Records a scanned move of `length_um` (0 when it was rejected) and the
    /// clearance the scan certified at the particle's (new) position.
    #[inline]
    pub fn note_scanned_move(&mut self, index: u32, length_um: f64, clearance_um: f64) {
        let i = index as usize;
        self.sweep_longest_um = self.sweep_longest_um.max(length_um);
        self.clearance_um[i] = clearance_um;
        // The whole current sweep counts as "since the certificate": others may
        // still move in it, by up to its longest move, which the drift of the
        // completed sweeps does not hold yet.
        self.certified_at_drift_um[i] = self.drift_um;
        self.travel_um[i] = 0.0;
    }

    /// Drops the certificates of every particle within `radius_um` of `centre`
    /// (after a capillary jump landed there), and of `index` itself.
    pub fn clear_certificates_near(&mut self, index: u32, centre: DVec2, radius_um: f64) {
        self.clearance_um[index as usize] = 0.0;
        let mut near = [0u32; 64];
        let mut count = 0;
        self.for_each_within(index, centre, radius_um, |other, _| {
            if count < near.len() {
                near[count] = other;
            }
            count += 1;
        });
        if count > near.len() {
            // Cannot happen for hard discs in a disc of radius 4 r_p; be safe anyway.
            self.clearance_um.iter_mut().for_each(|c| *c = 0.0);
            return;
        }
        for &other in &near[..count] {
            self.clearance_um[other as usize] = 0.0;
        }
    }

    /// Like [`blocker`](Self::blocker) for particle `index` at `trial`, but on
    /// no overlap also returns the clearance it certifies there: the smaller of
    /// the nearest other centre's distance and the distance to the scanned
    /// block's edge, minus the contact distance (0 if not positive).
    #[inline]
    pub fn blocker_or_clearance(&self, index: u32, trial: DVec2) -> Result<f64, Blocker> {
        let (cx, cy) = self.inner_cell_coords(trial);
        let n = self.cells_per_side;
        let own = index.wrapping_add(1);
        let mut found = None;
        let mut nearest_squared = f64::INFINITY;
        for y in cy - 1..=cy + 1 {
            for cell in &self.cells[y * n + cx - 1..y * n + cx + 2] {
                for &slot in cell {
                    if slot == EMPTY {
                        break;
                    }
                    if slot == own {
                        continue;
                    }
                    let d2 = (self.slot_positions[slot as usize] - trial).length_squared();
                    if d2 < self.contact_distance_squared {
                        if self.slot_states[slot as usize].is_pinned() {
                            return Err(Blocker::Pinned);
                        }
                        found = Some(Blocker::Free);
                    }
                    nearest_squared = nearest_squared.min(d2);
                }
            }
        }
        if let Some(blocker) = found {
            return Err(blocker);
        }
        let lo = self.origin_um + DVec2::new((cx - 1) as f64, (cy - 1) as f64) * self.cell_side_um;
        let hi = lo + DVec2::splat(3.0 * self.cell_side_um);
        let to_edge = (trial - lo).min(hi - trial).min_element();
        let reach = nearest_squared.sqrt().min(to_edge);
        let contact = self.contact_distance_squared.sqrt();
        Ok((reach - contact - CLEARANCE_SAFETY_UM).max(0.0))
    }

    /// Side of one cell, um.
    pub fn cell_side_um(&self) -> f64 {
        self.cell_side_um
    }

    /// Mirrored position of particle `index`, um.
    #[inline]
    pub fn position(&self, index: u32) -> DVec2 {
        self.slot_positions[index as usize + 1]
    }

    /// Mirrored state of particle `index`.
    #[inline]
    pub fn state(&self, index: u32) -> ColourState {
        self.slot_states[index as usize + 1]
    }

    /// All mirrored positions, by particle index.
    pub fn positions(&self) -> &[DVec2] {
        &self.slot_positions[1..]
    }

    /// All mirrored states, by particle index.
    pub fn states(&self) -> &[ColourState] {
        &self.slot_states[1..]
    }

    /// Cell coordinates of a point, clamped to the grid.
    #[inline]
    fn cell_coords(&self, p: DVec2) -> (usize, usize) {
        let max = (self.cells_per_side - 1) as f64;
        let c = (p - self.origin_um) / self.cell_side_um;
        (c.x.clamp(0.0, max) as usize, c.y.clamp(0.0, max) as usize)
    }

    /// Cell coordinates clamped one cell inside the border, so that the 3 x 3
    /// block around them always exists. The border cells are the empty margin,
    /// so the block still covers every disc that can overlap the point.
    #[inline]
    fn inner_cell_coords(&self, p: DVec2) -> (usize, usize) {
        let max = (self.cells_per_side - 2) as f64;
        let c = (p - self.origin_um) / self.cell_side_um;
        (c.x.clamp(1.0, max) as usize, c.y.clamp(1.0, max) as usize)
    }

    #[inline]
    fn cell_id(&self, p: DVec2) -> usize {
        let (cx, cy) = self.cell_coords(p);
        cy * self.cells_per_side + cx
    }

    /// Adds the next particle (its index is the current length). Returns `false`
    /// and stores nothing if its cell is full, which only an overlapping
    /// configuration can cause.
    pub fn push(&mut self, position: DVec2, state: ColourState) -> bool {
        let slot_id = self.slot_positions.len() as u32;
        let cell = self.cell_id(position);
        let Some(slot) = self.cells[cell].iter_mut().find(|s| **s == EMPTY) else {
            return false;
        };
        *slot = slot_id;
        self.cell_of.push(cell as u32);
        self.clearance_um.push(0.0);
        self.certified_at_drift_um.push(0.0);
        self.travel_um.push(0.0);
        self.slot_positions.push(position);
        self.slot_states.push(state);
        true
    }

    /// Moves particle `index` to `to`, updating its cell if it changed.
    #[inline]
    pub fn move_particle(&mut self, index: u32, to: DVec2) {
        let i = index as usize;
        let slot_id = index + 1;
        let new_cell = self.cell_id(to);
        let old_cell = self.cell_of[i] as usize;
        if new_cell != old_cell {
            // Keep the occupied slots first: swap the last one into the gap.
            let cell = &mut self.cells[old_cell];
            let last = cell
                .iter()
                .rposition(|s| *s != EMPTY)
                .expect("the particle is in its cell");
            let at = cell
                .iter()
                .position(|s| *s == slot_id)
                .expect("the particle is in its cell");
            cell[at] = cell[last];
            cell[last] = EMPTY;
            let slot = self.cells[new_cell]
                .iter_mut()
                .find(|s| **s == EMPTY)
                .expect(
                    "cell overflow: only possible if discs overlap, which every move rules out",
                );
            *slot = slot_id;
            self.cell_of[i] = new_cell as u32;
        }
        self.slot_positions[i + 1] = to;
    }

    /// Records a new state for particle `index`.
    #[inline]
    pub fn set_state(&mut self, index: u32, state: ColourState) {
        self.slot_states[index as usize + 1] = state;
    }

    /// Whether a disc of particle `index` at `trial` would overlap another disc
    /// (other than `index` and `ignore`; pass `u32::MAX` to ignore none), and
    /// if so whether any overlapping disc is black or red.
    #[inline]
    pub fn blocker(&self, index: u32, ignore: u32, trial: DVec2) -> Option<Blocker> {
        let (cx, cy) = self.inner_cell_coords(trial);
        let n = self.cells_per_side;
        let (own, ignored) = (index.wrapping_add(1), ignore.wrapping_add(1));
        let mut found = None;
        for y in cy - 1..=cy + 1 {
            for cell in &self.cells[y * n + cx - 1..y * n + cx + 2] {
                // Occupied slots come first; most cells are empty.
                for &slot in cell {
                    if slot == EMPTY {
                        break;
                    }
                    let d = self.slot_positions[slot as usize] - trial;
                    if d.length_squared() < self.contact_distance_squared
                        && slot != own
                        && slot != ignored
                    {
                        if self.slot_states[slot as usize].is_pinned() {
                            return Some(Blocker::Pinned);
                        }
                        found = Some(Blocker::Free);
                    }
                }
            }
        }
        found
    }

    /// The particle nearest to `centre` (excluding `index`) among those for which
    /// `accept(state)` holds, with centre distance at most `reach_um`; returns its
    /// index and distance. Walks square rings of cells outwards and stops as soon
    /// as no unvisited cell can hold anything closer. Ties go to the lower index.
    pub fn nearest_within(
        &self,
        index: u32,
        centre: DVec2,
        reach_um: f64,
        accept: impl Fn(ColourState) -> bool,
    ) -> Option<(u32, f64)> {
        let (cx, cy) = self.cell_coords(centre);
        let n = self.cells_per_side as isize;
        let (cx, cy) = (cx as isize, cy as isize);
        let max_ring = (reach_um / self.cell_side_um).ceil() as isize + 1;
        let reach_squared = reach_um * reach_um;
        let mut best: Option<(u32, f64)> = None;
        for ring in 0..=max_ring {
            // Any point of a cell in ring k is more than (k - 1) cell sides away.
            if let Some((_, d2)) = best {
                let bound = (ring - 1).max(0) as f64 * self.cell_side_um;
                if d2 <= bound * bound {
                    break;
                }
            }
            let visit = |x: isize, y: isize, best: &mut Option<(u32, f64)>| {
                if x < 0 || y < 0 || x >= n || y >= n {
                    return;
                }
                for &slot in &self.cells[(y * n + x) as usize] {
                    let other = slot.wrapping_sub(1);
                    if slot == EMPTY || other == index || !accept(self.slot_states[slot as usize]) {
                        continue;
                    }
                    let d2 = (self.slot_positions[slot as usize] - centre).length_squared();
                    if d2 > reach_squared {
                        continue;
                    }
                    let better = match *best {
                        None => true,
                        Some((b, bd2)) => d2 < bd2 || (d2 == bd2 && other < b),
                    };
                    if better {
                        *best = Some((other, d2));
                    }
                }
            };
            if ring == 0 {
                visit(cx, cy, &mut best);
                continue;
            }
            for dx in -ring..=ring {
                visit(cx + dx, cy - ring, &mut best);
                visit(cx + dx, cy + ring, &mut best);
            }
            for dy in (-ring + 1)..ring {
                visit(cx - ring, cy + dy, &mut best);
                visit(cx + ring, cy + dy, &mut best);
            }
        }
        best.map(|(i, d2)| (i, d2.sqrt()))
    }

    /// Calls `f(other_index, offset)` for every particle other than `index`
    /// whose centre lies within `radius_um` of `centre` (`offset = other - centre`).
    pub fn for_each_within(
        &self,
        index: u32,
        centre: DVec2,
        radius_um: f64,
        mut f: impl FnMut(u32, DVec2),
    ) {
        let (cx, cy) = self.cell_coords(centre);
        let n = self.cells_per_side;
        let reach = (radius_um / self.cell_side_um).ceil() as usize;
        let r2 = radius_um * radius_um;
        for y in cy.saturating_sub(reach)..=(cy + reach).min(n - 1) {
            for x in cx.saturating_sub(reach)..=(cx + reach).min(n - 1) {
                for &slot in &self.cells[y * n + x] {
                    let other = slot.wrapping_sub(1);
                    if slot == EMPTY || other == index {
                        continue;
                    }
                    let d = self.slot_positions[slot as usize] - centre;
                    if d.length_squared() <= r2 {
                        f(other, d);
                    }
                }
            }
        }
    }
}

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
