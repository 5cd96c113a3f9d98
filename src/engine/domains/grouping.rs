//! The rows grouped by domain: the row layout a checkpoint keeps, the
//! [`Grouped`] proof the concurrent sweep takes, and the renumbering that
//! makes it.

use std::ops::Range;

use glam::DVec2;

use super::Domains;

/// The proof that every particle's row lies in its home domain's rows and
/// the particle within that domain's allowance: what lets the domains of one
/// colour run concurrently. Only [`Domains::renumber`] (and
/// [`Domains::restore_row_layout`], after checking every row) makes one, and
/// a sweep in which a particle leaves its home's allowance drops it. (A
/// clone of the [`Domains`] holding it is a proof for the same rows.)
#[derive(Debug, Clone)]
pub struct Grouped(());

/// Why a saved row layout was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum LayoutError {
    /// The layout does not fit this decomposition and particle count.
    Shape,
    /// The layout says the rows are grouped, and row `row` is not.
    NotGrouped {
        /// The first row outside its domain's allowance.
        row: usize,
        /// The domain whose rows hold it.
        domain: usize,
    },
}

impl std::fmt::Display for LayoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Self::Shape => write!(f, "its domain layout does not fit the scene's domains"),
            Self::NotGrouped { row, domain } => write!(
                f,
                "its row layout fails the domain grouping check: row {row} lies outside the \
                 allowance of domain {domain}, whose rows hold it (regrouping it here would \
                 not resume the run exactly)"
            ),
        }
    }
}

impl Domains {
    /// The first row of each domain, then the number of rows, and whether a
    /// renumbering is due: the state a checkpoint keeps.
    pub fn row_layout(&self) -> (&[u32], bool) {
        (&self.row_starts, self.grouped.is_none())
    }

    /// Restores a layout saved by [`Self::row_layout`] for rows at
    /// `positions`, refused (and nothing changed) unless it fits this
    /// decomposition and, when it says no renumbering is due, every row
    /// lies within the allowance of the domain whose rows hold it (checked
    /// once, O(N): the grouping the concurrent sweep relies on).
    pub fn restore_row_layout(
        &mut self,
        row_starts: &[u32],
        renumber_due: bool,
        positions: &[DVec2],
    ) -> Result<(), LayoutError> {
        let fits = row_starts.len() == self.row_starts.len()
            && row_starts.first() == Some(&0)
            && row_starts.last() == Some(&(positions.len() as u32))
            && row_starts.windows(2).all(|w| w[0] <= w[1]);
        if !fits {
            return Err(LayoutError::Shape);
        }
        if !renumber_due {
            for domain in 0..self.count() {
                let rows = row_starts[domain] as usize..row_starts[domain + 1] as usize;
                if let Some(row) = rows
                    .into_iter()
                    .find(|&row| !self.within_allowance(domain, positions[row]))
                {
                    return Err(LayoutError::NotGrouped { row, domain });
                }
            }
        }
        self.row_starts.copy_from_slice(row_starts);
        self.grouped = (!renumber_due).then_some(Grouped(()));
        Ok(())
    }

    /// The proof that the rows are grouped by domain, if they are.
    pub fn grouping(&self) -> Option<&Grouped> {
        self.grouped.as_ref()
    }

    /// Drops the grouping: the rows are renumbered at the next
    /// `sort_rows_by_domain` (tick bookkeeping, in `systems`).
    pub fn regroup(&mut self) {
        self.grouped = None;
    }

    /// Rows of domain `d`.
    pub fn rows(&self, d: usize) -> Range<usize> {
        self.row_starts[d] as usize..self.row_starts[d + 1] as usize
    }

    /// The domain whose rows hold `row` (rows are grouped in domain order).
    pub fn domain_of_row(&self, row: usize) -> usize {
        self.row_starts
            .partition_point(|&start| start as usize <= row)
            - 1
    }

    /// Renumbers the rows so that each domain's particles are contiguous, in
    /// domain order, keeping the previous order within a domain (a stable
    /// counting sort by the domain of each position): plans the new order from
    /// `positions`, then moves every column through `rows`. The caller
    /// rebuilds the grid afterwards. Returns the proof of the grouping.
    pub fn renumber(&mut self, positions: &[DVec2], rows: &mut impl RowMover) -> &Grouped {
        self.plan_renumbering(positions);
        self.apply_renumbering(rows)
    }

    /// [`renumber`](Self::renumber) in the order that, within a domain,
    /// follows the grid cell by cell (row-major), so that consecutive rows
    /// are neighbours in space: a walk over the grid's `occupant`s (row plus
    /// one, 0 when empty) in that order: every one of the `count` rows must
    /// be in exactly one cell (the grid's invariant).
    pub fn renumber_spatially(
        &mut self,
        occupant: impl Fn(usize) -> u32,
        count: usize,
        rows: &mut impl RowMover,
    ) -> &Grouped {
        self.plan_spatial_renumbering(occupant);
        assert_eq!(self.permutation.len(), count, "the grid misses rows");
        self.apply_renumbering(rows)
    }

    /// Plans [`renumber_spatially`](Self::renumber_spatially)'s order.
    fn plan_spatial_renumbering(&mut self, occupant: impl Fn(usize) -> u32) {
        let n = self.grid.cells_per_side();
        let k = self.cells_per_domain;
        self.permutation.clear();
        self.row_starts.clear();
        for d in 0..self.count() {
            self.row_starts.push(self.permutation.len() as u32);
            let (ix, iy) = self.position_of[d];
            let (x0, y0) = (ix as usize * k, iy as usize * k);
            for y in y0..(y0 + k).min(n) {
                for x in x0..(x0 + k).min(n) {
                    let slot = occupant(y * n + x);
                    if slot != 0 {
                        self.permutation.push(slot - 1);
                    }
                }
            }
        }
        self.row_starts.push(self.permutation.len() as u32);
    }

    /// The first half of [`renumber`](Self::renumber): the new row ranges and
    /// the permutation, from the rows' positions.
    fn plan_renumbering(&mut self, positions: &[DVec2]) {
        let domains = self.count();
        self.row_starts.clear();
        self.row_starts.resize(domains + 1, 0);
        for p in positions {
            let d = self.domain_of(*p);
            self.row_starts[d + 1] += 1;
        }
        for d in 0..domains {
            self.row_starts[d + 1] += self.row_starts[d];
        }
        // `permutation[new] = old`, filled with cursors that start at each
        // domain's first row; the cursors end at the next domain's first row.
        self.permutation.clear();
        self.permutation.resize(positions.len(), 0);
        let mut cursor: Vec<u32> = Vec::new();
        std::mem::swap(&mut cursor, &mut self.row_starts);
        for (old, p) in positions.iter().enumerate() {
            let d = self.domain_of(*p);
            self.permutation[cursor[d] as usize] = old as u32;
            cursor[d] += 1;
        }
        // Each cursor now points at the next domain's start: shift back.
        for d in (1..=domains).rev() {
            cursor[d] = cursor[d - 1];
        }
        cursor[0] = 0;
        self.row_starts = cursor;
    }

    /// The second half of [`renumber`](Self::renumber): moves the rows.
    fn apply_renumbering(&mut self, rows: &mut impl RowMover) -> &Grouped {
        permute_in_place(&mut self.permutation, rows);
        self.grouped.insert(Grouped(()))
    }
}

/// Moves particle rows around: the columns of a renumbering.
pub trait RowMover {
    /// Remembers row `row` (the start of a cycle).
    fn save(&mut self, row: usize);
    /// Copies row `src` to row `dst`.
    fn copy(&mut self, dst: usize, src: usize);
    /// Writes the remembered row to `dst`.
    fn restore(&mut self, dst: usize);
}

/// Applies `permutation` (`new[i] = old[permutation[i]]`) to the rows in
/// place, cycle by cycle, marking visited entries with the top bit (rows are
/// below `2^31`) and clearing the marks afterwards.
fn permute_in_place(permutation: &mut [u32], rows: &mut impl RowMover) {
    const VISITED: u32 = 1 << 31;
    for start in 0..permutation.len() {
        if permutation[start] & VISITED != 0 {
            continue;
        }
        if permutation[start] as usize == start {
            permutation[start] |= VISITED;
            continue;
        }
        rows.save(start);
        let mut dst = start;
        loop {
            let src = permutation[dst] as usize;
            permutation[dst] |= VISITED;
            if src == start {
                rows.restore(dst);
                break;
            }
            rows.copy(dst, src);
            dst = src;
        }
    }
    for entry in permutation.iter_mut() {
        *entry &= !VISITED;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::grid::GridGeometry;

    struct Labels(Vec<u32>, u32);

    impl RowMover for Labels {
        fn save(&mut self, row: usize) {
            self.1 = self.0[row];
        }
        fn copy(&mut self, dst: usize, src: usize) {
            self.0[dst] = self.0[src];
        }
        fn restore(&mut self, dst: usize) {
            self.0[dst] = self.1;
        }
    }

    #[test]
    fn renumbering_groups_rows_by_domain_stably() {
        let grid = GridGeometry::new(100.0, 0.35);
        let mut domains = Domains::new(&grid, 7.7, None, 6);
        let points = [
            DVec2::new(90.0, 90.0),
            DVec2::new(-90.0, -90.0),
            DVec2::new(91.0, 90.0),
            DVec2::new(-91.0, -90.0),
            DVec2::new(0.0, 0.0),
            DVec2::new(-92.0, -90.0),
        ];
        let mut labels = Labels((0..6).collect(), 0);
        domains.renumber(&points, &mut labels);
        // Rows are grouped by domain in domain order; within a domain, in the old order.
        let order: Vec<usize> = labels
            .0
            .iter()
            .map(|&old| domains.domain_of(points[old as usize]))
            .collect();
        assert!(order.windows(2).all(|w| w[0] <= w[1]), "{order:?}");
        let corner: Vec<u32> = labels
            .0
            .iter()
            .copied()
            .filter(|&o| points[o as usize].x < -50.0)
            .collect();
        assert_eq!(corner, vec![1, 3, 5]);
        for d in 0..domains.count() {
            for row in domains.rows(d) {
                assert_eq!(domains.domain_of(points[labels.0[row] as usize]), d);
            }
        }
        assert_eq!(domains.rows(domains.count() - 1).end, 6);
    }
}
