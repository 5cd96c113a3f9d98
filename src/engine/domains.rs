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

pub mod ranks;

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

/// What one domain's updates did during the current sweep, as the systems
/// count it (summed over domains after the sweep: sums and maxima, so the
/// order does not matter).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DomainTally {
    /// Accepted moves plus state changes.
    pub changes: u64,
    /// Moves split into sub-steps.
    pub substepped_moves: u64,
    /// Sub-stepped moves that stopped early in the fixing band.
    pub band_stops: u64,
    /// Accepted capillary jumps.
    pub capillary_jumps: u64,
    /// Green, then yellow, particles adsorbed onto the substrate (now red).
    pub adsorbed: [u64; 2],
    /// Square of the largest displacement asked for, um^2.
    pub largest_displacement_squared_um2: f64,
}

impl DomainTally {
    /// Adds `other` to this tally (sums, and the larger maximum).
    pub fn merge(&mut self, other: &Self) {
        self.changes += other.changes;
        self.substepped_moves += other.substepped_moves;
        self.band_stops += other.band_stops;
        self.capillary_jumps += other.capillary_jumps;
        self.adsorbed[0] += other.adsorbed[0];
        self.adsorbed[1] += other.adsorbed[1];
        self.largest_displacement_squared_um2 = self
            .largest_displacement_squared_um2
            .max(other.largest_displacement_squared_um2);
    }
}

/// One task's side outputs of a sweep: the systems' tally and what the
/// engine itself records of its moves (which no system may write: they
/// decide the certificates' drift and whether the grouping still holds).
/// Each task fills its own; they are merged after the sweep.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SweepRecord {
    /// What the systems counted.
    pub(crate) tally: DomainTally,
    /// Longest accepted move of the sweep, um (for the clearance certificates).
    pub(crate) longest_move_um: f64,
    /// A particle ended a move beyond its home domain's allowance.
    pub(crate) left_home: bool,
    /// A capillary jump landed: certificates around it are to be dropped.
    pub(crate) landed: bool,
}

impl SweepRecord {
    /// Adds `other` to this record (sums, maxima, any).
    pub(crate) fn merge(&mut self, other: &Self) {
        self.tally.merge(&other.tally);
        self.longest_move_um = self.longest_move_um.max(other.longest_move_um);
        self.left_home |= other.left_home;
        self.landed |= other.landed;
    }
}

/// What a sweep borrows of the decomposition to write: each domain's
/// record, and each row's flag of a capillary landing (kept: no allocation
/// in a tick).
#[derive(Debug, Clone, Default)]
pub(crate) struct SweepScratch {
    /// Each domain's record of the current sweep.
    pub(crate) records: Vec<SweepRecord>,
    /// Each row's flag: it landed by a capillary jump in this sweep.
    pub(crate) landed: Vec<bool>,
}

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

    /// The domain whose rows hold `row` (rows are grouped in domain order).
    pub fn domain_of_row(&self, row: usize) -> usize {
        self.row_starts
            .partition_point(|&start| start as usize <= row)
            - 1
    }

    /// Lends the per-domain records (all cleared) and the landing flags
    /// (all down) to a sweep; [`Self::close_sweep`] takes them back.
    pub(crate) fn take_scratch(&mut self) -> SweepScratch {
        std::mem::take(&mut self.scratch)
    }

    /// The longest move of domain `d` and its neighbours in `records`, um.
    pub(crate) fn longest_move_around(&self, records: &[SweepRecord], d: usize) -> f64 {
        self.neighbourhood(d)
            .map(|k| records[k].longest_move_um)
            .fold(0.0, f64::max)
    }

    /// Takes back what [`Self::take_scratch`] lent (the landing flags
    /// down again): the sum of the records, the grouping dropped if a
    /// particle left its home's allowance, the records cleared for the next
    /// sweep.
    pub(crate) fn close_sweep(&mut self, mut scratch: SweepScratch) -> SweepRecord {
        let mut total = SweepRecord::default();
        for record in scratch.records.iter_mut() {
            total.merge(record);
            *record = SweepRecord::default();
        }
        if total.left_home {
            self.grouped = None;
        }
        debug_assert!(!scratch.landed.contains(&true));
        self.scratch = scratch;
        total
    }

    /// The block of `block x block` domains holding domain `d`.
    pub fn block_of_domain(&self, d: usize, block: usize) -> usize {
        let (ix, iy) = self.position_of[d];
        (iy as usize / block) * self.blocks_per_side(block) + ix as usize / block
    }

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

    /// Rows of domain `d`.
    pub fn rows(&self, d: usize) -> Range<usize> {
        self.row_starts[d] as usize..self.row_starts[d + 1] as usize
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

    /// The block side (in domains) of a sweep whose updates reach `halo_um`
    /// from the particle they move (MODEL.md "Sweep order"): 1 (the domains'
    /// own colours) when the halo fits the allowance, otherwise the smallest
    /// `k` whose blocks of `k x k` domains, coloured like the domains, keep
    /// the reach of two blocks of one colour apart; `None` when none does.
    pub fn block_for(&self, halo_um: f64) -> Option<usize> {
        (1..=self.per_side).find(|&k| halo_um <= self.reach_allowance_um(k))
    }

    /// How far an update may reach from its particle when the blocks of
    /// `k x k` domains of one colour run concurrently, um: half the gap `k L`
    /// between two of them, less the allowance their particles may stray and
    /// two cells (the allowance itself for `k = 1`).
    pub fn reach_allowance_um(&self, block: usize) -> f64 {
        // k L / 2 - a - 2 s, written as a + (k - 1) L / 2 (a = L / 4 - s):
        // exactly the allowance for k = 1, with no rounding between them.
        self.allowance_um + (block as f64 - 1.0) * self.side_um() / 2.0
    }

    /// Blocks of `block x block` domains per side.
    pub fn blocks_per_side(&self, block: usize) -> usize {
        self.per_side.div_ceil(block)
    }

    /// Colour (0..4) of block `b` (`by * blocks_per_side + bx`).
    pub fn block_colour(&self, b: usize, block: usize) -> usize {
        let n = self.blocks_per_side(block);
        checkerboard(b % n, b / n)
    }

    /// The domains of block `b` of `block x block` domains, in index order
    /// (colour by colour, then row by row, as the domains are numbered).
    pub fn domains_of_block(&self, b: usize, block: usize) -> impl Iterator<Item = usize> + '_ {
        let n = self.blocks_per_side(block);
        let (x0, y0) = ((b % n) * block, (b / n) * block);
        let (x1, y1) = (
            (x0 + block).min(self.per_side),
            (y0 + block).min(self.per_side),
        );
        (0..4).flat_map(move |colour| {
            (y0..y1)
                .flat_map(move |iy| (x0..x1).map(move |ix| (ix, iy)))
                .filter(move |&(ix, iy)| checkerboard(ix, iy) == colour)
                .map(move |(ix, iy)| self.index_of[iy * self.per_side + ix] as usize)
        })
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
    /// the permutation, from the rows' positions (apart, so that a caller can
    /// read the positions from the columns it then moves, without a copy).
    pub(crate) fn plan_renumbering(&mut self, positions: &[DVec2]) {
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
    pub(crate) fn apply_renumbering(&mut self, rows: &mut impl RowMover) -> &Grouped {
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
mod tests;
