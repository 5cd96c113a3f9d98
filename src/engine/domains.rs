//! The domain decomposition that lets one repeat use every core, with the
//! same results on any number of threads (MODEL.md "Sweep order").
//!
//! The droplet is cut into square domains of side `L`, aligned with the grid's
//! cells, and coloured like a 2 x 2 checkerboard: colour `(ix mod 2) + 2 (iy
//! mod 2)`. Domains are numbered colour by colour, and the particles' rows
//! are grouped by domain in that order, so **the sweep order is the row
//! order**: colour 0's domains, then colour 1's, and so on, each domain's rows
//! in turn.
//!
//! Two domains of one colour are at least `L` apart. Every particle stays
//! within the *allowance* `a = L / 4 - s` (`s` a cell's side) of its home
//! domain (further, and the rows are renumbered before the next tick), and no
//! update reads or writes farther than `a` from the particle it moves (the
//! halo: a step plus the reach of the overlap scan's block, or the capillary
//! reach plus the landing's neighbourhood). So the region one domain's updates
//! touch lies within `2 a` of it, two cells short of the next domain of its
//! colour's, and two domains of one colour never touch the same particle,
//! cell or certificate: they can run concurrently, and running them
//! concurrently gives exactly the sequential result. When a sweep's halo is larger than the allowance, the
//! sweep runs sequentially, in the same order: the results never depend on the
//! thread count, only the speed does.
//!
//! Within a domain, the rows follow the grid cell by cell when they are
//! grouped, so that consecutive rows are neighbours in space and a domain's
//! sweep reads a compact patch of memory (flat cost per particle-step however
//! large the droplet).

use std::ops::Range;

use bevy_ecs::prelude::Resource;
use glam::DVec2;

use crate::engine::grid::GridGeometry;
use ranks::Ranks;

mod blocks;
mod grouping;
pub mod ranks;
mod records;

pub use grouping::{Grouped, LayoutError, RowMover};
pub use records::DomainTally;
pub(crate) use records::{SweepRecord, SweepScratch};

/// The smallest domain side, um: a domain then holds about 250 particles
/// at the paper's area fraction, enough work per task, and the paper's drop
/// (a grid 113 um wide) is cut into 7 x 7 domains, so that two cores have
/// work beside each other in every colour.
pub const MIN_DOMAIN_SIDE_UM: f64 = 16.0;

/// Domains per side beyond which a drop gets larger domains, not more: 8
/// per side is 16 per colour, work for several threads to balance. The
/// default layout only: a scene's `numerics.domain_side_um` lifts it.
pub const MAX_DOMAINS_PER_SIDE: usize = 8;

/// The colour (0..4) of square `(x, y)` of a 2 x 2-coloured checkerboard,
/// of domains or of blocks of them: `(x mod 2) + 2 (y mod 2)`.
fn checkerboard(x: usize, y: usize) -> usize {
    (x & 1) | ((y & 1) << 1)
}

/// The decomposition, the rows of each domain, and the per-domain records
/// of a sweep.
///
/// ```
/// use deposit::engine::domains::{Domains, MIN_DOMAIN_SIDE_UM, RowMover};
/// use deposit::engine::grid::GridGeometry;
/// use glam::DVec2;
///
/// // A grid 200 um wide, updates that reach 1 um, three particles.
/// let grid = GridGeometry::new(100.0, 0.35);
/// let mut domains = Domains::new(&grid, 1.0, None, 3);
/// assert!(domains.side_um() >= MIN_DOMAIN_SIDE_UM && domains.allowance_um() >= 1.0);
/// // Two domains of one colour are never neighbours: they may run side by side.
/// let colour_0: Vec<usize> = domains.colour(0).collect();
/// for d in &colour_0 {
///     let mut others = domains.neighbourhood(*d).filter(|n| n != d);
///     assert!(others.all(|n| domains.colour_of(n) != 0));
/// }
/// // The rows start all in domain 0, not grouped; renumbering groups them
/// // (here the particle columns are one column of old row numbers).
/// struct OldRows(Vec<usize>, usize);
/// impl RowMover for OldRows {
///     fn save(&mut self, row: usize) { self.1 = self.0[row]; }
///     fn copy(&mut self, dst: usize, src: usize) { self.0[dst] = self.0[src]; }
///     fn restore(&mut self, dst: usize) { self.0[dst] = self.1; }
/// }
/// let positions = [DVec2::new(90.0, 90.0), DVec2::new(-90.0, -90.0), DVec2::ZERO];
/// assert!(domains.grouping().is_none());
/// let mut rows = OldRows(vec![0, 1, 2], 0);
/// domains.renumber(&positions, &mut rows);
/// assert!(domains.grouping().is_some());
/// for d in 0..domains.count() {
///     let (lo, hi) = domains.home(d);
///     for row in domains.rows(d) {
///         let p = positions[rows.0[row]];
///         assert!(p.cmpge(lo).all() && p.cmplt(hi).all(), "row {row} is home");
///         assert_eq!(domains.domain_of(p), d);
///     }
/// }
/// assert_eq!(domains.rows(domains.count() - 1).end, 3);
/// ```
#[derive(Resource, Debug, Clone)]
pub struct Domains {
    grid: GridGeometry,
    cells_per_domain: usize,
    per_side: usize,
    allowance_um: f64,
    /// Colour-major index of the domain at `(ix, iy)`, at `iy * per_side + ix`.
    index_of: Vec<u32>,
    /// `(ix, iy)` of each domain index.
    position_of: Vec<(u32, u32)>,
    /// Domain indices of each colour.
    colour_ranges: [Range<usize>; 4],
    /// First row of each domain, then the number of rows.
    row_starts: Vec<u32>,
    /// Per-domain records and per-row landings of the current sweep (lent
    /// to the tasks).
    scratch: SweepScratch,
    /// Whether the rows are grouped by domain; `None` when a particle has
    /// left its home domain's allowance: the rows are renumbered at the
    /// start of the next tick.
    grouped: Option<Grouped>,
    /// Scratch of the renumbering (kept: no allocation in a tick).
    permutation: Vec<u32>,
    /// Over several MPI ranks: which rank runs which domain, and the
    /// exchange after each phase of a sweep (`None`: one process).
    ranks: Option<Box<Ranks>>,
}

impl Domains {
    /// The decomposition of `grid` for updates that reach at most `halo_um`
    /// (the allowance is at least that, and at least a quarter of
    /// [`MIN_DOMAIN_SIDE_UM`]), for `count` particles, all rows in domain 0
    /// until the first [`renumber`](Self::renumber); `side_um` is the
    /// scene's `numerics.domain_side_um` (see [`Self::per_side_for`]).
    pub fn new(grid: &GridGeometry, halo_um: f64, side_um: Option<f64>, count: usize) -> Self {
        let per_side = Self::per_side_for(
            grid.cells_per_side() as f64,
            grid.side_um(),
            halo_um,
            side_um,
        ) as usize;
        Self::with_per_side(grid, per_side, count)
    }

    /// One domain over the whole grid (the unit tests' worlds: every sweep
    /// is then one pass over the rows in order).
    pub fn whole(grid: &GridGeometry, count: usize) -> Self {
        Self::with_per_side(grid, 1, count)
    }

    fn with_per_side(grid: &GridGeometry, per_side: usize, count: usize) -> Self {
        let cells_per_domain = grid.cells_per_side().div_ceil(per_side);
        let mut position_of = Vec::with_capacity(per_side * per_side);
        let mut colour_ranges: [Range<usize>; 4] = Default::default();
        for (colour, range) in colour_ranges.iter_mut().enumerate() {
            let start = position_of.len();
            for iy in 0..per_side {
                for ix in 0..per_side {
                    if checkerboard(ix, iy) == colour {
                        position_of.push((ix as u32, iy as u32));
                    }
                }
            }
            *range = start..position_of.len();
        }
        let mut index_of = vec![0u32; per_side * per_side];
        for (d, &(ix, iy)) in position_of.iter().enumerate() {
            index_of[iy as usize * per_side + ix as usize] = d as u32;
        }
        let domains = position_of.len();
        let mut row_starts = vec![count as u32; domains + 1];
        row_starts[0] = 0;
        Self {
            grid: *grid,
            cells_per_domain,
            per_side,
            // A quarter of the side, less a cell: two domains of one colour
            // then keep two cells between their regions on every side.
            allowance_um: (cells_per_domain as f64 / 4.0 - 1.0) * grid.side_um(),
            index_of,
            position_of,
            colour_ranges,
            row_starts,
            scratch: SweepScratch {
                records: vec![SweepRecord::default(); domains],
                landed: vec![false; count],
            },
            grouped: None,
            permutation: Vec::with_capacity(count),
            ranks: None,
        }
    }

    /// Domains per side of a grid of `cells_per_side` cells of side
    /// `cell_um`, for updates that reach `halo_um`: as many as fit at the
    /// smallest side, then equal domains tiling the grid. The smallest side
    /// is at least four times the halo plus a cell (the allowance), and is
    /// either the scene's `requested_side_um` (`numerics.domain_side_um`,
    /// for the many domains of many MPI ranks) or, by default, at least
    /// [`MIN_DOMAIN_SIDE_UM`] and the grid over [`MAX_DOMAINS_PER_SIDE`].
    /// A function of the scene alone, never of the threads or ranks. In
    /// `f64`, for the pre-flight estimate of grids too large to build.
    pub fn per_side_for(
        cells_per_side: f64,
        cell_um: f64,
        halo_um: f64,
        requested_side_um: Option<f64>,
    ) -> f64 {
        let least = 4.0 * (halo_um + cell_um);
        let side = match requested_side_um {
            Some(requested) => requested.max(least),
            None => {
                // No more domains than balance needs: larger domains in a
                // large drop mean fewer particles leaving their home's
                // allowance, so fewer regroupings (each drops the clearance
                // certificates).
                let balanced = cells_per_side * cell_um / MAX_DOMAINS_PER_SIDE as f64;
                least.max(MIN_DOMAIN_SIDE_UM).max(balanced)
            }
        };
        let smallest = (side / cell_um).ceil();
        (cells_per_side / smallest).floor().max(1.0)
    }

    /// The square of domain `d` widened by the allowance, `(low, high)`, um:
    /// a particle of the domain may stray that far before a renumbering.
    pub fn home_with_allowance(&self, d: usize) -> (DVec2, DVec2) {
        let (lo, hi) = self.home(d);
        let a = DVec2::splat(self.allowance_um);
        (lo - a, hi + a)
    }

    /// Whether `p` lies within the allowance of domain `d`.
    #[inline]
    pub fn within_allowance(&self, d: usize, p: DVec2) -> bool {
        let (lo, hi) = self.home_with_allowance(d);
        p.cmpge(lo).all() && p.cmplt(hi).all()
    }

    /// Domains per side of the grid.
    pub fn per_side(&self) -> usize {
        self.per_side
    }

    /// `(ix, iy)` of domain `d` in the grid of domains.
    pub fn position(&self, d: usize) -> (usize, usize) {
        let (ix, iy) = self.position_of[d];
        (ix as usize, iy as usize)
    }

    /// Shares the domains out over MPI ranks as `ranks` says: the sweeps
    /// then run this rank's domains and exchange the rows they change.
    pub fn distribute(&mut self, ranks: Ranks) {
        self.ranks = Some(Box::new(ranks));
    }

    /// Lends the ranks to a sweep ([`Self::put_ranks`] takes them back).
    pub(crate) fn take_ranks(&mut self) -> Option<Box<Ranks>> {
        self.ranks.take()
    }

    /// Takes back what [`Self::take_ranks`] lent.
    pub(crate) fn put_ranks(&mut self, ranks: Option<Box<Ranks>>) {
        self.ranks = ranks;
    }

    /// The ranks the domains are shared out over, if several.
    pub fn ranks(&self) -> Option<&Ranks> {
        self.ranks.as_deref()
    }

    /// Number of domains.
    pub fn count(&self) -> usize {
        self.position_of.len()
    }

    /// Side of a domain, um.
    pub fn side_um(&self) -> f64 {
        self.cells_per_domain as f64 * self.grid.side_um()
    }

    /// How far a particle may stray from its home domain, and how far an
    /// update may reach, for domains of one colour to run concurrently, um.
    pub fn allowance_um(&self) -> f64 {
        self.allowance_um
    }

    /// Domain indices of colour `colour` (0..4).
    pub fn colour(&self, colour: usize) -> Range<usize> {
        self.colour_ranges[colour].clone()
    }

    /// The square of domain `d`, `(low corner, high corner)`, um.
    pub fn home(&self, d: usize) -> (DVec2, DVec2) {
        let (ix, iy) = self.position_of[d];
        let side = self.side_um();
        let lo = self.grid.origin_um() + DVec2::new(ix as f64, iy as f64) * side;
        (lo, lo + DVec2::splat(side))
    }

    /// Domain `d` and the domains around it (up to nine), by index.
    pub fn neighbourhood(&self, d: usize) -> impl Iterator<Item = usize> + '_ {
        let (ix, iy) = self.position_of[d];
        let n = self.per_side as i64;
        (-1i64..=1)
            .flat_map(move |dy| (-1i64..=1).map(move |dx| (ix as i64 + dx, iy as i64 + dy)))
            .filter(move |&(x, y)| x >= 0 && y >= 0 && x < n && y < n)
            .map(move |(x, y)| self.index_of[(y * n + x) as usize] as usize)
    }

    /// Colour of domain `d` (0..4).
    pub fn colour_of(&self, d: usize) -> usize {
        let (ix, iy) = self.position_of[d];
        checkerboard(ix as usize, iy as usize)
    }

    /// Index of the domain holding `p`.
    #[inline]
    pub fn domain_of(&self, p: DVec2) -> usize {
        let (cx, cy) = self.grid.coords(p);
        let (ix, iy) = (cx / self.cells_per_domain, cy / self.cells_per_domain);
        self.index_of[iy * self.per_side + ix] as usize
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.index_of.capacity() * 4
            + self.position_of.capacity() * 8
            + self.row_starts.capacity() * 4
            + self.scratch.records.capacity() * std::mem::size_of::<SweepRecord>()
            + self.scratch.landed.capacity()
            + self.permutation.capacity() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_alternate_and_same_colour_domains_are_a_side_apart() {
        let grid = GridGeometry::new(100.0, 0.35);
        let domains = Domains::new(&grid, 7.7, None, 0);
        assert!(domains.side_um() >= 4.0 * 7.7 && domains.allowance_um() >= 7.7);
        for c in 0..4 {
            let members: Vec<_> = domains.colour(c).map(|d| domains.position_of[d]).collect();
            for (k, a) in members.iter().enumerate() {
                for b in &members[k + 1..] {
                    let gap = (a.0 as i64 - b.0 as i64)
                        .abs()
                        .max((a.1 as i64 - b.1 as i64).abs());
                    assert!(gap >= 2, "colour {c}: {a:?} and {b:?} are neighbours");
                }
            }
        }
    }

    #[test]
    fn a_requested_side_lifts_the_cap_and_the_default_layout_is_kept() {
        // A 1 mm grid of 0.35 um cells: the default layout stops at 8 per
        // side; domains of 20 um cut it into 50 per side.
        let (cells, cell) = (2858.0, 0.35);
        let default = Domains::per_side_for(cells, cell, 1.0, None);
        assert!(
            (7.0..=MAX_DOMAINS_PER_SIDE as f64).contains(&default),
            "{default}"
        );
        let fine = Domains::per_side_for(cells, cell, 1.0, Some(20.0));
        assert_eq!(fine, (cells / (20.0f64 / cell).ceil()).floor());
        assert!(fine > MAX_DOMAINS_PER_SIDE as f64);
        // Never below four times the halo plus a cell (the allowance).
        let floor = Domains::per_side_for(cells, cell, 5.0, Some(1.0));
        assert_eq!(floor, (cells / (4.0 * 5.35f64 / cell).ceil()).floor());
    }
}
