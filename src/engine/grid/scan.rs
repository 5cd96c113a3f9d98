//! The grid's searches: the overlap tests and scans of a trial position
//! (the 5 x 5 block for one size, the wide block for several), the discs
//! along a long move's path, and the capillary ring walk.

use glam::DVec2;

use super::geometry::GridGeometry;
use super::occupancy::Occupancy;
use super::{Blocker, CLEARANCE_SAFETY_UM, Candidate, EMPTY, Scan};
use crate::model::components::ColourState;

impl GridGeometry {
    /// The 5 x 5 block around `trial`: the index of its first (lowest, left)
    /// cell, and which of its cells are occupied, as bits `5 dy + dx`.
    #[inline]
    pub(super) fn block(&self, o: &impl Occupancy, trial: DVec2) -> (usize, u32, (usize, usize)) {
        let (cx, cy) = self.inner_coords(trial);
        let n = self.cells_per_side;
        let first = (cy - 2) * n + cx - 2;
        let mut mask = 0u32;
        for dy in 0..5 {
            mask |= o.five_bits(first + dy * n) << (5 * dy);
        }
        (first, mask, (cx, cy))
    }

    /// The cell of bit `bit` of a block whose first cell is `first`.
    #[inline]
    pub(super) fn block_cell(&self, first: usize, bit: u32) -> usize {
        first + (bit / 5) as usize * self.cells_per_side + (bit % 5) as usize
    }

    /// Whether a disc of row `own` at `trial` would overlap another disc
    /// (other than `own` and `ignored`; pass `u32::MAX` to ignore none), and
    /// if so whether any overlapping disc is black or red: visits the occupied
    /// cells of the 5 x 5 block, stopping at the first black or red overlap
    /// (the wide block, each disc at its own contact distance, with several
    /// sizes).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// use deposit::engine::grid::Blocker;
    ///
    /// // Row 0 may not move to within 1 um (two radii) of the red disc ...
    /// assert_eq!(g.blocker(&view, 0, 0, DVec2::new(0.6, 0.0)), Some(Blocker::Pinned));
    /// // ... and may move away; it never blocks itself.
    /// assert_eq!(g.blocker(&view, 0, 0, DVec2::new(-0.2, 0.0)), None);
    /// // A disc not in the grid (row u32::MAX) on top of the green one.
    /// let outsider = g.blocker(&view, u32::MAX, u32::MAX, DVec2::new(0.4, 0.0));
    /// assert_eq!(outsider, Some(Blocker::Free));
    /// // Ignoring row 1 (the partner of a capillary jump, say), nothing pins it.
    /// assert_eq!(g.blocker(&view, 0, 1, DVec2::new(0.6, 0.0)), None);
    /// ```
    #[inline]
    pub fn blocker(
        &self,
        o: &impl Occupancy,
        own: u32,
        ignored: u32,
        trial: DVec2,
    ) -> Option<Blocker> {
        if self.sized() {
            self.blocker_as::<true>(o, own, ignored, trial)
        } else {
            self.blocker_as::<false>(o, own, ignored, trial)
        }
    }

    /// [`blocker`](Self::blocker) for a grid known to be of several sizes
    /// (`SIZED`) or of one: the hot loops are compiled once for each, so
    /// that one size pays nothing for the other.
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// use deposit::engine::grid::Blocker;
    ///
    /// // One size: the grid is not sized, and the answer is `blocker`'s.
    /// assert!(!g.sized());
    /// let trial = DVec2::new(0.6, 0.0);
    /// assert_eq!(g.blocker_as::<false>(&view, 0, 0, trial), Some(Blocker::Pinned));
    /// assert_eq!(g.blocker_as::<false>(&view, 0, 0, trial), g.blocker(&view, 0, 0, trial));
    /// ```
    #[inline]
    pub fn blocker_as<const SIZED: bool>(
        &self,
        o: &impl Occupancy,
        own: u32,
        ignored: u32,
        trial: DVec2,
    ) -> Option<Blocker> {
        if SIZED {
            let own_radius = self.radii_um[o.species(own)];
            return self.sized_blocker(o, own_radius, (own, ignored), trial);
        }
        let (first, mut mask, _) = self.block(o, trial);
        let (own, ignored) = (own.wrapping_add(1), ignored.wrapping_add(1));
        let mut found = None;
        while mask != 0 {
            let bit = mask.trailing_zeros();
            mask &= mask - 1;
            let slot = o.occupant(self.block_cell(first, bit));
            if slot == own || slot == ignored {
                continue;
            }
            let d2 = (o.position(slot - 1) - trial).length_squared();
            if d2 < self.contact_squared {
                if o.state(slot - 1).is_pinned() {
                    return Some(Blocker::Pinned);
                }
                found = Some(Blocker::Free);
            }
        }
        found
    }

    /// The full scan of the 5 x 5 block around `trial` for row `row`: what
    /// blocks it, the nearest other disc, and the free margin that every
    /// other disc but that nearest one keeps beyond the contact distance
    /// (limited by the block's reach, and at most `cap_um`), for a
    /// certificate (see `crate::engine::clearance`).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// use deposit::engine::grid::Blocker;
    ///
    /// let cap = g.certificate_cap_um();
    /// // Short of the red disc: free, the red one nearest, a positive margin
    /// // that a certificate may spend on later moves without a scan.
    /// let free = g.scan(&view, 0, DVec2::new(0.4, 0.0), cap);
    /// assert_eq!((free.blocker, free.nearest), (None, Some(1)));
    /// assert!(free.margin_um > 0.0 && free.margin_um <= cap);
    /// // Into it: pinned.
    /// let into = g.scan(&view, 0, DVec2::new(0.6, 0.0), cap);
    /// assert_eq!((into.blocker, into.nearest), (Some(Blocker::Pinned), Some(1)));
    /// ```
    #[inline]
    pub fn scan(&self, o: &impl Occupancy, row: u32, trial: DVec2, cap_um: f64) -> Scan {
        if self.sized() {
            self.scan_as::<true>(o, row, trial, cap_um)
        } else {
            self.scan_as::<false>(o, row, trial, cap_um)
        }
    }

    /// [`scan`](Self::scan) for a grid known to be of several sizes or of
    /// one (see [`blocker_as`](Self::blocker_as)).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// let cap = g.certificate_cap_um();
    /// let trial = DVec2::new(0.4, 0.0);
    /// assert_eq!(g.scan_as::<false>(&view, 0, trial, cap), g.scan(&view, 0, trial, cap));
    /// assert_eq!(g.scan_as::<false>(&view, 0, trial, cap).nearest, Some(1));
    /// ```
    #[inline]
    pub fn scan_as<const SIZED: bool>(
        &self,
        o: &impl Occupancy,
        row: u32,
        trial: DVec2,
        cap_um: f64,
    ) -> Scan {
        if SIZED {
            return self.sized_scan(o, row, trial, cap_um);
        }
        let (first, mut mask, (cx, cy)) = self.block(o, trial);
        let own = row.wrapping_add(1);
        let (mut overlaps, mut pinned_overlaps) = (false, false);
        let (mut nearest, mut nearest_squared, mut second_squared) =
            (EMPTY, f64::INFINITY, f64::INFINITY);
        while mask != 0 {
            let bit = mask.trailing_zeros();
            mask &= mask - 1;
            // Every cell of the mask is occupied (slot >= 1). The mover's
            // own cell counts as infinitely far, without a branch: its
            // place in the block is different on every move, so a branch
            // on it is mispredicted about once a scan.
            let slot = o.occupant(self.block_cell(first, bit));
            let d2 = (o.position(slot - 1) - trial).length_squared();
            let d2 = if slot == own { f64::INFINITY } else { d2 };
            let overlap = d2 < self.contact_squared;
            overlaps |= overlap;
            pinned_overlaps |= overlap & o.state(slot - 1).is_pinned();
            // Branch-free: the two smallest distances and the nearest's slot
            // (plain selects: no distance is NaN, so `f64::min`'s NaN rule
            // would only cost instructions).
            let larger = if d2 > nearest_squared {
                d2
            } else {
                nearest_squared
            };
            second_squared = if larger < second_squared {
                larger
            } else {
                second_squared
            };
            let closer = d2 < nearest_squared;
            nearest = if closer { slot } else { nearest };
            nearest_squared = if closer { d2 } else { nearest_squared };
        }
        let reach = second_squared
            .sqrt()
            .min(self.horizon_um(trial, (cx, cy), 2));
        let blocker = match (pinned_overlaps, overlaps) {
            (true, _) => Some(Blocker::Pinned),
            (false, true) => Some(Blocker::Free),
            (false, false) => None,
        };
        Scan {
            blocker,
            nearest: (nearest != EMPTY).then(|| nearest - 1),
            margin_um: (reach - self.contact_um - CLEARANCE_SAFETY_UM).clamp(0.0, cap_um),
        }
    }

    /// How far `trial` lies inside the `(2k + 1)^2` block of cells centred
    /// on cell `(cx, cy)` (`k = half`), um: a scan of that block sees every
    /// disc closer than this, and none beyond it can be ruled out.
    #[inline(always)]
    fn horizon_um(&self, trial: DVec2, (cx, cy): (usize, usize), half: usize) -> f64 {
        let lo = self.origin_um + DVec2::new((cx - half) as f64, (cy - half) as f64) * self.side_um;
        let hi = lo + DVec2::splat((2 * half + 1) as f64 * self.side_um);
        (trial - lo).min(hi - trial).min_element()
    }

    /// The first (lowest, left) cell of the `(2k + 1)^2` block around `trial`
    /// (`k = block_half`) and the cell coordinates of its centre.
    #[inline]
    pub(super) fn wide_block(&self, trial: DVec2) -> (usize, (usize, usize)) {
        let (cx, cy) = self.inner_coords(trial);
        let k = self.block_half;
        ((cy - k) * self.cells_per_side + cx - k, (cx, cy))
    }

    /// Calls `visit(slot, cell)` for every occupied cell of the wide block
    /// whose first cell is `first`; stops when `visit` returns `false`.
    #[inline]
    pub(super) fn visit_wide_block(
        &self,
        o: &impl Occupancy,
        first: usize,
        mut visit: impl FnMut(u32) -> bool,
    ) {
        let width = 2 * self.block_half + 1;
        for dy in 0..width {
            let row_first = first + dy * self.cells_per_side;
            let mut bits = o.row_bits(row_first, width);
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if !visit(o.occupant(row_first + b)) {
                    return;
                }
            }
        }
    }

    /// [`blocker`](Self::blocker) with several sizes, for a disc of radius
    /// `own_radius_um`: every disc of the wide block against its own contact
    /// distance.
    #[inline]
    pub(super) fn sized_blocker(
        &self,
        o: &impl Occupancy,
        own_radius_um: f64,
        (own, ignored): (u32, u32),
        trial: DVec2,
    ) -> Option<Blocker> {
        let (own, ignored) = (own.wrapping_add(1), ignored.wrapping_add(1));
        let mut found = None;
        let (first, _) = self.wide_block(trial);
        self.visit_wide_block(o, first, |slot| {
            if slot == own || slot == ignored {
                return true;
            }
            let other = slot - 1;
            let contact = Self::contact_of_radii(own_radius_um, self.radii_um[o.species(other)]);
            if (o.position(other) - trial).length_squared() < contact * contact {
                if o.state(other).is_pinned() {
                    found = Some(Blocker::Pinned);
                    return false;
                }
                found = Some(Blocker::Free);
            }
            true
        });
        found
    }

    /// [`scan`](Self::scan) with several sizes: the nearest other disc is the
    /// one with the smallest gap (centre distance less their contact
    /// distance), and the margin is the second smallest gap, or the gap a
    /// largest disc just beyond the block would leave.
    #[inline]
    pub(super) fn sized_scan(
        &self,
        o: &impl Occupancy,
        row: u32,
        trial: DVec2,
        cap_um: f64,
    ) -> Scan {
        let own_radius = self.radii_um[o.species(row)];
        let own = row.wrapping_add(1);
        let mut blocker = None;
        let (mut nearest, mut nearest_gap, mut second_gap) = (EMPTY, f64::INFINITY, f64::INFINITY);
        let (first, (cx, cy)) = self.wide_block(trial);
        self.visit_wide_block(o, first, |slot| {
            if slot == own {
                return true;
            }
            let other = slot - 1;
            let contact = Self::contact_of_radii(own_radius, self.radii_um[o.species(other)]);
            let d2 = (o.position(other) - trial).length_squared();
            if d2 < contact * contact && blocker != Some(Blocker::Pinned) {
                blocker = Some(if o.state(other).is_pinned() {
                    Blocker::Pinned
                } else {
                    Blocker::Free
                });
            }
            let gap = d2.sqrt() - contact;
            if gap < nearest_gap {
                (second_gap, nearest_gap, nearest) = (nearest_gap, gap, slot);
            } else if gap < second_gap {
                second_gap = gap;
            }
            true
        });
        let to_edge = self.horizon_um(trial, (cx, cy), self.block_half);
        let beyond_gap = to_edge - Self::contact_of_radii(own_radius, self.largest_radius_um);
        Scan {
            blocker,
            nearest: (nearest != EMPTY).then(|| nearest - 1),
            margin_um: (second_gap.min(beyond_gap) - CLEARANCE_SAFETY_UM).clamp(0.0, cap_um),
        }
    }

    /// The discs (other than row `own`) that could overlap a disc anywhere on
    /// the segment from `from` to `to`: those in the cells of the segment's
    /// bounding box widened by the largest contact distance, written into
    /// `out` as `(position, squared contact distance with own, pinned)`.
    /// Returns how many, or `None` when the box is too wide for one word of
    /// the bitmap or they do not fit in `out` (then test each point with
    /// [`blocker`](Self::blocker)).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// use deposit::engine::grid::{Blocker, Candidate};
    ///
    /// // Row 0's long move towards the red disc: the discs near its path, once.
    /// let mut near = [Candidate::default(); 8];
    /// let path = (DVec2::ZERO, DVec2::new(0.8, 0.0));
    /// let count = g.gather_along(&view, 0, path, &mut near).expect("a short path");
    /// assert_eq!(count, 1, "the red disc; never the mover itself");
    /// assert!(near[0].pinned && near[0].position == DVec2::new(1.5, 0.0));
    /// // Then each sub-step tests only those.
    /// assert_eq!(g.blocker_among(&near[..count], DVec2::new(0.3, 0.0)), None);
    /// let blocked = g.blocker_among(&near[..count], DVec2::new(0.6, 0.0));
    /// assert_eq!(blocked, Some(Blocker::Pinned));
    /// ```
    pub fn gather_along(
        &self,
        o: &impl Occupancy,
        own: u32,
        (from, to): (DVec2, DVec2),
        out: &mut [Candidate],
    ) -> Option<usize> {
        let own_radius = self.radii_um[o.species(own)];
        let widen = if self.sized() {
            DVec2::splat(Self::contact_of_radii(own_radius, self.largest_radius_um))
        } else {
            DVec2::splat(self.contact_um)
        };
        let (lo_x, lo_y) = self.coords(from.min(to) - widen);
        let (hi_x, hi_y) = self.coords(from.max(to) + widen);
        let width = hi_x - lo_x + 1;
        if width > 57 {
            return None;
        }
        let n = self.cells_per_side;
        let mut count = 0;
        for y in lo_y..=hi_y {
            let first = y * n + lo_x;
            // Up to 57 bits as twelve five-bit reads would cost more: read the
            // row segment five cells at a time.
            let mut x = 0;
            while x < width {
                let mut bits = o.five_bits(first + x) & ((1u32 << (width - x).min(5)) - 1);
                while bits != 0 {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let slot = o.occupant(first + x + b);
                    if slot == own.wrapping_add(1) {
                        continue;
                    }
                    if count == out.len() {
                        return None;
                    }
                    out[count] = self.candidate(o, own_radius, slot - 1);
                    count += 1;
                }
                x += 5;
            }
        }
        Some(count)
    }

    /// The disc in row `other` as a candidate of [`gather_along`](Self::gather_along),
    /// for a moving disc of radius `own_radius_um`.
    #[inline(always)]
    fn candidate(&self, o: &impl Occupancy, own_radius_um: f64, other: u32) -> Candidate {
        let contact_squared = if self.sized() {
            let c = Self::contact_of_radii(own_radius_um, self.radii_um[o.species(other)]);
            c * c
        } else {
            self.contact_squared
        };
        Candidate {
            position: o.position(other),
            contact_squared,
            pinned: o.state(other).is_pinned(),
        }
    }

    /// What of `candidates` (from [`gather_along`](Self::gather_along))
    /// overlaps a disc at `trial`: like [`blocker`](Self::blocker).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// use deposit::engine::grid::{Blocker, Candidate};
    ///
    /// // A candidate by hand: a pinned disc at 1.5 um, contact at 1 um.
    /// let red = Candidate { position: DVec2::new(1.5, 0.0), contact_squared: 1.0, pinned: true };
    /// assert_eq!(g.blocker_among(&[red], DVec2::new(0.6, 0.0)), Some(Blocker::Pinned));
    /// assert_eq!(g.blocker_among(&[red], DVec2::new(0.4, 0.0)), None);
    /// assert_eq!(g.blocker_among(&[], DVec2::new(0.6, 0.0)), None);
    /// ```
    #[inline]
    pub fn blocker_among(&self, candidates: &[Candidate], trial: DVec2) -> Option<Blocker> {
        let mut found = None;
        for c in candidates {
            if (c.position - trial).length_squared() < c.contact_squared {
                if c.pinned {
                    return Some(Blocker::Pinned);
                }
                found = Some(Blocker::Free);
            }
        }
        found
    }

    /// The particle nearest to `centre` (excluding row `row`) among those for
    /// which `accept(state)` holds, with centre distance at most `reach_um`;
    /// returns its row and distance. Walks square rings of cells outwards and
    /// stops as soon as no unvisited cell can hold anything closer. Ties go to
    /// the lower row.
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// // The capillary search of row 0: the nearest pinned disc within 7 um.
    /// let found = g.nearest_within(&view, 0, DVec2::ZERO, 7.0, |s| s.is_pinned());
    /// assert_eq!(found, Some((1, 1.5)));
    /// // None within 1 um, and no other green disc at all.
    /// assert_eq!(g.nearest_within(&view, 0, DVec2::ZERO, 1.0, |s| s.is_pinned()), None);
    /// let greens = g.nearest_within(&view, 0, DVec2::ZERO, 7.0, |s| s == ColourState::Green);
    /// assert_eq!(greens, None);
    /// ```
    pub fn nearest_within(
        &self,
        o: &impl Occupancy,
        row: u32,
        centre: DVec2,
        reach_um: f64,
        accept: impl Fn(ColourState) -> bool,
    ) -> Option<(u32, f64)> {
        let (cx, cy) = self.coords(centre);
        let n = self.cells_per_side as isize;
        let (cx, cy) = (cx as isize, cy as isize);
        let max_ring = (reach_um * self.inverse_side).ceil() as isize + 1;
        let reach_squared = reach_um * reach_um;
        let mut best: Option<(u32, f64)> = None;
        let visit = |x: isize, y: isize, best: &mut Option<(u32, f64)>| {
            if x < 0 || y < 0 || x >= n || y >= n {
                return;
            }
            let slot = o.occupant((y * n + x) as usize);
            if slot == EMPTY || slot - 1 == row || !accept(o.state(slot - 1)) {
                return;
            }
            let other = slot - 1;
            let d2 = (o.position(other) - centre).length_squared();
            let better = d2 <= reach_squared
                && match *best {
                    None => true,
                    Some((b, bd2)) => d2 < bd2 || (d2 == bd2 && other < b),
                };
            if better {
                *best = Some((other, d2));
            }
        };
        for ring in 0..=max_ring {
            // Any point of a cell in ring k is more than (k - 1) cell sides away.
            if let Some((_, d2)) = best {
                let bound = (ring - 1).max(0) as f64 * self.side_um;
                if d2 <= bound * bound {
                    break;
                }
            }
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

    /// Calls `f(other_row, offset)` for every particle other than row `row`
    /// whose centre lies within `radius_um` of `centre` (`offset = other - centre`).
    ///
    /// ```
    /// # use deposit::engine::grid::CellGrid;
    /// # use deposit::model::components::{ColourState, Position};
    /// # use glam::DVec2;
    /// // Discs of radius 0.5 um: a green one (row 0) at the origin, a red one
    /// // (row 1) 1.5 um to its right.
    /// # let mut grid = CellGrid::new(10.0, 0.5);
    /// # let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
    /// # let states = [ColourState::Green, ColourState::Red];
    /// # for (row, p) in positions.iter().enumerate() {
    /// #     assert!(grid.insert(row as u32, p.0));
    /// # }
    /// # let (g, view) = (grid.geometry(), grid.view(&positions, &states, &[]));
    /// let mut seen = Vec::new();
    /// g.for_each_within(&view, 0, DVec2::ZERO, 2.0, |row, offset| seen.push((row, offset)));
    /// assert_eq!(seen, [(1, DVec2::new(1.5, 0.0))], "row 0 itself is left out");
    /// let mut none = 0;
    /// g.for_each_within(&view, 0, DVec2::ZERO, 1.4, |_, _| none += 1);
    /// assert_eq!(none, 0);
    /// ```
    pub fn for_each_within(
        &self,
        o: &impl Occupancy,
        row: u32,
        centre: DVec2,
        radius_um: f64,
        mut f: impl FnMut(u32, DVec2),
    ) {
        let (cx, cy) = self.coords(centre);
        let n = self.cells_per_side;
        let reach = (radius_um * self.inverse_side).ceil() as usize;
        let r2 = radius_um * radius_um;
        for y in cy.saturating_sub(reach)..=(cy + reach).min(n - 1) {
            for x in cx.saturating_sub(reach)..=(cx + reach).min(n - 1) {
                let slot = o.occupant(y * n + x);
                if slot == EMPTY || slot - 1 == row {
                    continue;
                }
                let d = o.position(slot - 1) - centre;
                if d.length_squared() <= r2 {
                    f(slot - 1, d);
                }
            }
        }
    }
}
