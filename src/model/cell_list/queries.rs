//! Neighbour queries on the grid: the overlap test of a trial position (one
//! 3 x 3 block scan, with or without the clearance it certifies), the nearest
//! particle within a reach, and every particle within a radius.

use glam::DVec2;

use super::*;

impl CellList {
    /// Scans the 3 x 3 block of cells around `trial` for discs (other than the
    /// slots `own` and `ignored`) closer than the contact distance. Returns the
    /// worst blocker found (stopping at the first black or red one) and, when
    /// `NEAREST` is asked for and nothing blocks, the squared distance of the
    /// nearest other centre in the block. The one overlap scan of the model.
    #[inline]
    fn scan_block<const NEAREST: bool>(
        &self,
        own: u32,
        ignored: u32,
        trial: DVec2,
    ) -> (Option<Blocker>, f64) {
        let (cx, cy) = self.inner_cell_coords(trial);
        let n = self.cells_per_side;
        let mut found = None;
        let mut nearest_squared = f64::INFINITY;
        for y in cy - 1..=cy + 1 {
            for cell in &self.cells[y * n + cx - 1..y * n + cx + 2] {
                // Occupied slots come first; most cells are empty.
                for &slot in cell {
                    if slot == EMPTY {
                        break;
                    }
                    if slot == own || slot == ignored {
                        continue;
                    }
                    let d2 = (self.slot_positions[slot as usize] - trial).length_squared();
                    if d2 < self.contact_distance_squared {
                        if self.slot_states[slot as usize].is_pinned() {
                            return (Some(Blocker::Pinned), 0.0);
                        }
                        found = Some(Blocker::Free);
                    }
                    if NEAREST {
                        nearest_squared = nearest_squared.min(d2);
                    }
                }
            }
        }
        (found, nearest_squared)
    }

    /// Whether a disc of particle `index` at `trial` would overlap another disc
    /// (other than `index` and `ignore`; pass `u32::MAX` to ignore none), and
    /// if so whether any overlapping disc is black or red.
    #[inline]
    pub fn blocker(&self, index: u32, ignore: u32, trial: DVec2) -> Option<Blocker> {
        self.scan_block::<false>(index.wrapping_add(1), ignore.wrapping_add(1), trial)
            .0
    }

    /// Like [`blocker`](Self::blocker) for particle `index` at `trial`, but on
    /// no overlap also returns the clearance it certifies there: the smaller of
    /// the nearest other centre's distance and the distance to the scanned
    /// block's edge, minus the contact distance (0 if not positive).
    #[inline]
    pub fn blocker_or_clearance(&self, index: u32, trial: DVec2) -> Result<f64, Blocker> {
        let own = index.wrapping_add(1);
        let (found, nearest_squared) = self.scan_block::<true>(own, own, trial);
        if let Some(blocker) = found {
            return Err(blocker);
        }
        let (cx, cy) = self.inner_cell_coords(trial);
        let lo = self.origin_um + DVec2::new((cx - 1) as f64, (cy - 1) as f64) * self.cell_side_um;
        let hi = lo + DVec2::splat(3.0 * self.cell_side_um);
        let to_edge = (trial - lo).min(hi - trial).min_element();
        let reach = nearest_squared.sqrt().min(to_edge);
        let contact = self.contact_distance_squared.sqrt();
        Ok((reach - contact - CLEARANCE_SAFETY_UM).max(0.0))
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
