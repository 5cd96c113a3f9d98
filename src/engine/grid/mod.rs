//! The spatial grid, the one acceleration structure of the simulation: which
//! particle (by row) occupies which small square cell.
//!
//! **One particle per cell.** Cells are squares of side `s = sqrt(2) r_p (1 -
//! 1e-6)`: two centres in one cell would be closer than its diagonal `s
//! sqrt(2) < 2 r_p (1 - 1e-9)`, the overlap threshold, so a cell of a valid
//! configuration holds at most one particle. A cell is one `u32` (the row plus
//! one, 0 when empty): at the paper's area fraction about 18 bytes per
//! particle, no slots to keep in order, and a move is two stores.
//!
//! **Neighbourhoods.** Every centre within the contact distance `2 r_p` of a
//! point lies in the 5 x 5 block of cells around the point's cell (a cell three
//! away is more than `2 s > 2 r_p` away), so the overlap test scans 25 cells,
//! five contiguous words per grid row. The capillary search walks square rings
//! of cells outwards and stops as soon as no unvisited cell can hold anything
//! closer. Two cells of empty margin surround the covered square, so a block
//! never leaves the grid. A bitmap of the occupied cells beside them lets a
//! scan visit only the occupied ones (about five of the 25), without a branch
//! per cell.
//!
//! **Several sizes** (MODEL.md "Particle sizes"). One occupant per cell still
//! holds when the cells are sized from the smallest radius `r_min`: two
//! centres in one cell would be closer than `2 r_min`, below every contact
//! distance `r_i + r_j`. So a cell stays one word and a move two stores, and
//! nothing depends on how many discs of which size crowd together (a slot
//! count per cell would have to be derived from the size ratio and would
//! waste memory on the common small-disc cells). What grows is the scan: a
//! centre within `r_i + r_max <= 2 r_max` of a point lies within `k` cells of
//! its cell for `k = ceil(2 r_max / s)`, so the overlap scan reads the `(2k +
//! 1)^2` block (49 cells for a size ratio of 2), row by row, and compares each
//! candidate with its own contact distance. One species is `k = 2`, the 5 x 5
//! block read above with one fixed contact distance: the single-size scans
//! are those of a one-size grid, chosen once per call by one predictable branch.
//!
//! The grid stores rows only: positions, states and species are read from
//! the particle columns of the ECS, through the [`Occupancy`] trait (a plain
//! borrow in observers, a shared view of the columns in the systems' sweeps).

use bevy_ecs::prelude::Resource;
use glam::DVec2;

use crate::model::components::{ColourState, Position, Species};

/// An empty cell.
pub const EMPTY: u32 = 0;

/// Relative tolerance of the overlap test: discs overlap when their centres are
/// closer than `2 r_p (1 - OVERLAP_TOLERANCE)`, so touching discs are allowed.
pub const OVERLAP_TOLERANCE: f64 = 1e-9;

pub use crate::model::species::MAX_SPECIES;

/// Widest block a scan reads, cells (its rows are read as one bit field of
/// at most 57 bits, the most a shifted 64-bit read of two words can hold).
pub const MAX_BLOCK_CELLS: usize = 57;

/// Margin kept off every clearance for rounding, um (distances are exact to
/// about 1e-14 um; steps are 1e-3 um and more).
pub const CLEARANCE_SAFETY_UM: f64 = 1e-9;

/// What stops a trial position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// Only green or yellow discs overlap it.
    Free,
    /// At least one black or red disc overlaps it.
    Pinned,
}

/// What a full scan of the block around a trial position found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    /// What overlaps the trial position, if anything.
    pub blocker: Option<Blocker>,
    /// The row of the nearest other disc in the block, if any.
    pub nearest: Option<u32>,
    /// How far beyond the contact distance every other disc but `nearest`
    /// keeps from the trial position, um (0 when two overlap it).
    pub margin_um: f64,
}

/// A disc near a long move's path (see [`GridGeometry::gather_along`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Candidate {
    /// Its centre, um.
    pub position: DVec2,
    /// The square of its contact distance with the moving disc, um^2.
    pub contact_squared: f64,
    /// Black or red.
    pub pinned: bool,
}

/// Read access to the grid and the particle columns it indexes.
pub trait Occupancy {
    /// The occupant of cell `cell`: its row plus one, or [`EMPTY`].
    fn occupant(&self, cell: usize) -> u32;
    /// Which of the five cells `first..first + 5` are occupied, as the low
    /// five bits (bit `k` for cell `first + k`).
    fn five_bits(&self, first: usize) -> u32;
    /// Centre of the particle in `row`, um.
    fn position(&self, row: u32) -> DVec2;
    /// State of the particle in `row`.
    fn state(&self, row: u32) -> ColourState;
    /// Which of the cells `first..first + width` are occupied, as the low
    /// `width` bits (`width` at most [`MAX_BLOCK_CELLS`]); for blocks of
    /// several sizes.
    fn row_bits(&self, first: usize, width: usize) -> u64;
    /// Species index of the particle in `row` (0 with one species).
    fn species(&self, row: u32) -> usize;
}

/// Bits `bit..bit + 5` of a bitmap of `u64` words (one spare word at the end,
/// so the word after the last is always there).
#[inline]
pub fn five_bits_of(words: &[u64], bit: usize) -> u32 {
    let (word, offset) = (bit / 64, bit % 64);
    let low = words[word] >> offset;
    // The five bits straddle two words only for the last four offsets.
    let bits = if offset > 59 {
        low | words[word + 1] << (64 - offset)
    } else {
        low
    };
    (bits & 0x1f) as u32
}

/// Bits `bit..bit + width` of a bitmap of `u64` words (`width` at most
/// [`MAX_BLOCK_CELLS`], one spare word at the end).
#[inline]
pub fn row_bits_of(words: &[u64], bit: usize, width: usize) -> u64 {
    let (word, offset) = (bit / 64, bit % 64);
    let low = words[word] >> offset;
    let bits = if offset + width > 64 {
        low | words[word + 1] << (64 - offset)
    } else {
        low
    };
    bits & ((1u64 << width) - 1)
}

/// Words of the occupancy bitmap of `cells` cells.
fn bitmap_words(cells: usize) -> usize {
    cells.div_ceil(64) + 1
}

/// Where the cells are: the pure geometry of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    origin_um: DVec2,
    /// The smallest radius, um.
    particle_radius_um: f64,
    side_um: f64,
    inverse_side: f64,
    cells_per_side: usize,
    /// Contact distance of two smallest discs (of the one size), um.
    contact_um: f64,
    contact_squared: f64,
    /// Radius of each species, um (unused entries 0).
    radii_um: [f64; MAX_SPECIES],
    /// Number of species (1: the fixed 5 x 5 scans).
    species: usize,
    /// The largest radius, um.
    largest_radius_um: f64,
    /// How many cells out from its centre a scan's block reaches: 2 for one
    /// size, `ceil(2 r_max / s)` for several; also the empty margin.
    block_half: usize,
    /// The cell coordinates a block's centre is clamped to, `block_half`
    /// cells inside the border (as floats: the hot scans clamp without a
    /// conversion).
    inner_lo: f64,
    inner_hi: f64,
}

impl GridGeometry {
    /// Cells covering the square `[-half_width_um, half_width_um]^2`, plus the
    /// margin, for discs of radius `particle_radius_um`.
    pub fn new(half_width_um: f64, particle_radius_um: f64) -> Self {
        Self::with_sizes(half_width_um, &[particle_radius_um])
    }

    /// Cells covering the square `[-half_width_um, half_width_um]^2`, plus the
    /// margin, for discs of the radii `radii_um` (one per species, at most
    /// [`MAX_SPECIES`], each positive; validated scenes keep the block within
    /// [`MAX_BLOCK_CELLS`]).
    pub fn with_sizes(half_width_um: f64, radii_um: &[f64]) -> Self {
        assert!((1..=MAX_SPECIES).contains(&radii_um.len()));
        let smallest = radii_um.iter().copied().fold(f64::INFINITY, f64::min);
        let largest = radii_um.iter().copied().fold(0.0, f64::max);
        let side_um = Self::cell_side_for(smallest);
        let block_half = Self::block_half_for(radii_um);
        assert!(
            2 * block_half < MAX_BLOCK_CELLS,
            "size ratio too large for the grid"
        );
        let cells_per_side = (2.0 * half_width_um / side_um).ceil() as usize + 2 * block_half;
        let contact_um = 2.0 * smallest * (1.0 - OVERLAP_TOLERANCE);
        let mut radii = [0.0; MAX_SPECIES];
        radii[..radii_um.len()].copy_from_slice(radii_um);
        Self {
            origin_um: DVec2::splat(-half_width_um - block_half as f64 * side_um),
            particle_radius_um: smallest,
            side_um,
            inverse_side: 1.0 / side_um,
            cells_per_side,
            contact_um,
            contact_squared: contact_um * contact_um,
            radii_um: radii,
            species: radii_um.len(),
            largest_radius_um: largest,
            block_half,
            inner_lo: block_half as f64,
            inner_hi: (cells_per_side - 1 - block_half) as f64,
        }
    }

    /// How many cells out a scan reads for discs of radii `radii_um`: 2 for
    /// one size (a cell three away is more than `2 s > 2 r_p` away), else the
    /// smallest `k` with `k s >= 2 r_max` (a cell `k + 1` away is more than
    /// `k s` away), at least 2.
    pub fn block_half_for(radii_um: &[f64]) -> usize {
        if radii_um.len() <= 1 {
            return 2;
        }
        let smallest = radii_um.iter().copied().fold(f64::INFINITY, f64::min);
        let largest = radii_um.iter().copied().fold(0.0, f64::max);
        let cells = (2.0 * largest / Self::cell_side_for(smallest)).ceil();
        (cells.min(MAX_BLOCK_CELLS as f64) as usize).max(2)
    }

    /// Whether the discs have several sizes.
    #[inline]
    pub fn sized(&self) -> bool {
        self.species > 1
    }

    /// Radius of species `species`, um.
    #[inline]
    pub fn radius_of(&self, species: usize) -> f64 {
        self.radii_um[species]
    }

    /// The largest radius, um.
    pub fn largest_radius_um(&self) -> f64 {
        self.largest_radius_um
    }

    /// The smallest centre distance of discs of radii `a_um` and `b_um` that
    /// is not an overlap, um.
    #[inline]
    pub fn contact_of_radii(a_um: f64, b_um: f64) -> f64 {
        (a_um + b_um) * (1.0 - OVERLAP_TOLERANCE)
    }

    /// The square of the contact distance of the particles in rows `a` and
    /// `b`, um^2.
    #[inline]
    pub fn contact_squared_between<const SIZED: bool>(
        &self,
        o: &impl Occupancy,
        a: u32,
        b: u32,
    ) -> f64 {
        if SIZED {
            let c =
                Self::contact_of_radii(self.radii_um[o.species(a)], self.radii_um[o.species(b)]);
            c * c
        } else {
            self.contact_squared
        }
    }

    /// The side of a cell for discs of radius `particle_radius_um`, um: just
    /// under `sqrt(2) r_p`, so a cell holds at most one disc.
    pub fn cell_side_for(particle_radius_um: f64) -> f64 {
        std::f64::consts::SQRT_2 * particle_radius_um * (1.0 - 1e-6)
    }

    /// Number of cells along one side.
    pub fn cells_per_side(&self) -> usize {
        self.cells_per_side
    }

    /// Side of one cell, um.
    pub fn side_um(&self) -> f64 {
        self.side_um
    }

    /// Corner of cell (0, 0), um.
    pub fn origin_um(&self) -> DVec2 {
        self.origin_um
    }

    /// How far (along each axis) the overlap scan of a trial position reads,
    /// um: its block (5 x 5 for one size) lies within `block_half + 1` cells
    /// of the point.
    pub fn block_reach_um(&self) -> f64 {
        (self.block_half + 1) as f64 * self.side_um
    }

    /// The largest margin a certificate may promise, um: `r_min` (`r_p` for
    /// one size), so that a capillary landing can break only certificates
    /// within `2 r_max + 2 r_min` of it (`4 r_p`).
    pub fn certificate_cap_um(&self) -> f64 {
        self.particle_radius_um
    }

    /// The smallest centre distance that is not an overlap of two smallest
    /// discs, um (of any two, for one size).
    pub fn contact_um(&self) -> f64 {
        self.contact_um
    }

    /// Cell coordinates of a point, clamped to the grid.
    #[inline]
    pub fn coords(&self, p: DVec2) -> (usize, usize) {
        let max = (self.cells_per_side - 1) as f64;
        let c = (p - self.origin_um) * self.inverse_side;
        (c.x.clamp(0.0, max) as usize, c.y.clamp(0.0, max) as usize)
    }

    /// Cell coordinates clamped `block_half` cells inside the border, so that
    /// the block around them always exists. The border cells are the empty
    /// margin, so the block still covers every disc that can overlap the point.
    #[inline]
    fn inner_coords(&self, p: DVec2) -> (usize, usize) {
        let (lo, hi) = (self.inner_lo, self.inner_hi);
        let c = (p - self.origin_um) * self.inverse_side;
        (c.x.clamp(lo, hi) as usize, c.y.clamp(lo, hi) as usize)
    }

    /// Index of the cell holding `p`.
    #[inline]
    pub fn cell_of(&self, p: DVec2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.cells_per_side + cx
    }

    /// The 5 x 5 block around `trial`: the index of its first (lowest, left)
    /// cell, and which of its cells are occupied, as bits `5 dy + dx`.
    #[inline]
    fn block(&self, o: &impl Occupancy, trial: DVec2) -> (usize, u32, (usize, usize)) {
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
    fn block_cell(&self, first: usize, bit: u32) -> usize {
        first + (bit / 5) as usize * self.cells_per_side + (bit % 5) as usize
    }

    /// Whether a disc of row `own` at `trial` would overlap another disc
    /// (other than `own` and `ignored`; pass `u32::MAX` to ignore none), and
    /// if so whether any overlapping disc is black or red: visits the occupied
    /// cells of the 5 x 5 block, stopping at the first black or red overlap
    /// (the wide block, each disc at its own contact distance, with several
    /// sizes).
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
        let mut blocker = None;
        let (mut nearest, mut nearest_squared, mut second_squared) =
            (EMPTY, f64::INFINITY, f64::INFINITY);
        while mask != 0 {
            let bit = mask.trailing_zeros();
            mask &= mask - 1;
            let slot = o.occupant(self.block_cell(first, bit));
            if slot == own {
                continue;
            }
            let d2 = (o.position(slot - 1) - trial).length_squared();
            if d2 < self.contact_squared && blocker != Some(Blocker::Pinned) {
                blocker = Some(if o.state(slot - 1).is_pinned() {
                    Blocker::Pinned
                } else {
                    Blocker::Free
                });
            }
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
        let lo = self.origin_um + DVec2::new((cx - 2) as f64, (cy - 2) as f64) * self.side_um;
        let hi = lo + DVec2::splat(5.0 * self.side_um);
        let to_edge = (trial - lo).min(hi - trial).min_element();
        let reach = second_squared.sqrt().min(to_edge);
        Scan {
            blocker,
            nearest: (nearest != EMPTY).then(|| nearest - 1),
            margin_um: (reach - self.contact_um - CLEARANCE_SAFETY_UM).clamp(0.0, cap_um),
        }
    }

    /// The first (lowest, left) cell of the `(2k + 1)^2` block around `trial`
    /// (`k = block_half`) and the cell coordinates of its centre.
    #[inline]
    fn wide_block(&self, trial: DVec2) -> (usize, (usize, usize)) {
        let (cx, cy) = self.inner_coords(trial);
        let k = self.block_half;
        ((cy - k) * self.cells_per_side + cx - k, (cx, cy))
    }

    /// Calls `visit(slot, cell)` for every occupied cell of the wide block
    /// whose first cell is `first`; stops when `visit` returns `false`.
    #[inline]
    fn visit_wide_block(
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
    fn sized_blocker(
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
    fn sized_scan(&self, o: &impl Occupancy, row: u32, trial: DVec2, cap_um: f64) -> Scan {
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
        let k = self.block_half;
        let lo = self.origin_um + DVec2::new((cx - k) as f64, (cy - k) as f64) * self.side_um;
        let hi = lo + DVec2::splat((2 * k + 1) as f64 * self.side_um);
        let to_edge = (trial - lo).min(hi - trial).min_element();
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
                    let contact_squared = if self.sized() {
                        let c =
                            Self::contact_of_radii(own_radius, self.radii_um[o.species(slot - 1)]);
                        c * c
                    } else {
                        self.contact_squared
                    };
                    out[count] = Candidate {
                        position: o.position(slot - 1),
                        contact_squared,
                        pinned: o.state(slot - 1).is_pinned(),
                    };
                    count += 1;
                }
                x += 5;
            }
        }
        Some(count)
    }

    /// What of `candidates` (from [`gather_along`](Self::gather_along))
    /// overlaps a disc at `trial`: like [`blocker`](Self::blocker).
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

/// The grid resource: its geometry and one word per cell.
#[derive(Resource, Debug, Clone)]
pub struct CellGrid {
    geometry: GridGeometry,
    cells: Vec<u32>,
    /// One bit per cell, set when occupied (so scans visit occupied cells only).
    bits: Vec<u64>,
}

impl CellGrid {
    /// An empty grid covering `[-half_width_um, half_width_um]^2` plus the margin.
    pub fn new(half_width_um: f64, particle_radius_um: f64) -> Self {
        Self::with_sizes(half_width_um, &[particle_radius_um])
    }

    /// An empty grid for discs of the radii `radii_um`, one per species (see
    /// [`GridGeometry::with_sizes`]).
    pub fn with_sizes(half_width_um: f64, radii_um: &[f64]) -> Self {
        Self::from_geometry(GridGeometry::with_sizes(half_width_um, radii_um))
    }

    /// An empty grid of the geometry `geometry`.
    pub fn from_geometry(geometry: GridGeometry) -> Self {
        let n = geometry.cells_per_side;
        Self {
            geometry,
            cells: vec![EMPTY; n * n],
            bits: vec![0; bitmap_words(n * n)],
        }
    }

    /// The geometry.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// The cells and the occupancy bitmap, for the shared view of a sweep.
    pub(in crate::engine) fn cells_mut(&mut self) -> (&mut [u32], &mut [u64]) {
        (&mut self.cells, &mut self.bits)
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.cells.capacity() * std::mem::size_of::<u32>() + self.bits.capacity() * 8
    }

    /// Stores row `row` at `p`; `false` (and nothing stored) if the cell is
    /// taken, which only an overlapping configuration can cause.
    pub fn insert(&mut self, row: u32, p: DVec2) -> bool {
        let cell = self.geometry.cell_of(p);
        if self.cells[cell] != EMPTY {
            return false;
        }
        self.cells[cell] = row + 1;
        self.bits[cell / 64] |= 1 << (cell % 64);
        true
    }

    /// The occupant of cell `cell`: its row plus one, or [`EMPTY`].
    pub fn occupant(&self, cell: usize) -> u32 {
        self.cells[cell]
    }

    /// Empties every cell.
    pub fn clear(&mut self) {
        self.cells.fill(EMPTY);
        self.bits.fill(0);
    }

    /// Whether a disc of species `species` at `trial` would overlap one of
    /// the particles placed so far (the rows of `placed`, of the species
    /// `placed_species`, empty for one species; all in the grid), whatever
    /// their states.
    pub fn overlaps_placed(
        &self,
        (placed, placed_species): (&[Position], &[Species]),
        trial: DVec2,
        species: usize,
    ) -> bool {
        let view = Placed {
            cells: &self.cells,
            bits: &self.bits,
            positions: placed,
            species: placed_species,
        };
        let g = &self.geometry;
        if g.sized() {
            let own = (u32::MAX, u32::MAX);
            g.sized_blocker(&view, g.radius_of(species), own, trial)
                .is_some()
        } else {
            g.blocker(&view, u32::MAX, u32::MAX, trial).is_some()
        }
    }

    /// A read view of the grid over the particle columns (`species` empty
    /// for one species).
    pub fn view<'a>(
        &'a self,
        positions: &'a [Position],
        states: &'a [ColourState],
        species: &'a [Species],
    ) -> GridView<'a> {
        GridView {
            cells: &self.cells,
            bits: &self.bits,
            positions,
            states,
            species,
        }
    }

    /// `None` when the grid agrees with the columns: every row sits in the
    /// cell of its position, and no cell names a row that is not there.
    /// Otherwise what is wrong (for tests and debug checks; it walks the whole grid).
    pub fn consistency_error(&self, positions: &[Position]) -> Option<String> {
        for (row, p) in positions.iter().enumerate() {
            let cell = self.geometry.cell_of(p.0);
            if self.cells[cell] != row as u32 + 1 {
                return Some(format!(
                    "row {row} at {:?} is not in its cell {cell} (which holds {})",
                    p.0, self.cells[cell]
                ));
            }
        }
        for (cell, &slot) in self.cells.iter().enumerate() {
            let bit = self.bits[cell / 64] >> (cell % 64) & 1 == 1;
            if bit != (slot != EMPTY) {
                return Some(format!("cell {cell}: occupancy bit {bit} but slot {slot}"));
            }
        }
        let occupied = self.cells.iter().filter(|c| **c != EMPTY).count();
        (occupied != positions.len()).then(|| {
            format!(
                "{occupied} cells occupied for {} particles: a slot was left behind",
                positions.len()
            )
        })
    }
}

/// The grid with the columns it indexes, for reading (observers, tests).
#[derive(Clone, Copy)]
pub struct GridView<'a> {
    cells: &'a [u32],
    bits: &'a [u64],
    positions: &'a [Position],
    states: &'a [ColourState],
    species: &'a [Species],
}

/// The species of `row` in a column that is empty for one species.
#[inline]
fn species_in(column: &[Species], row: u32) -> usize {
    column.get(row as usize).map_or(0, |s| s.0 as usize)
}

impl Occupancy for GridView<'_> {
    #[inline]
    fn occupant(&self, cell: usize) -> u32 {
        self.cells[cell]
    }
    #[inline]
    fn five_bits(&self, first: usize) -> u32 {
        five_bits_of(self.bits, first)
    }
    #[inline]
    fn position(&self, row: u32) -> DVec2 {
        self.positions[row as usize].0
    }
    #[inline]
    fn state(&self, row: u32) -> ColourState {
        self.states[row as usize]
    }
    #[inline]
    fn row_bits(&self, first: usize, width: usize) -> u64 {
        row_bits_of(self.bits, first, width)
    }
    #[inline]
    fn species(&self, row: u32) -> usize {
        species_in(self.species, row)
    }
}

/// The grid over the positions placed so far (states do not matter there).
struct Placed<'a> {
    cells: &'a [u32],
    bits: &'a [u64],
    positions: &'a [Position],
    species: &'a [Species],
}

impl Occupancy for Placed<'_> {
    fn occupant(&self, cell: usize) -> u32 {
        self.cells[cell]
    }
    fn five_bits(&self, first: usize) -> u32 {
        five_bits_of(self.bits, first)
    }
    fn position(&self, row: u32) -> DVec2 {
        self.positions[row as usize].0
    }
    fn state(&self, _row: u32) -> ColourState {
        ColourState::Green
    }
    fn row_bits(&self, first: usize, width: usize) -> u64 {
        row_bits_of(self.bits, first, width)
    }
    fn species(&self, row: u32) -> usize {
        species_in(self.species, row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_with(
        points: &[(f64, f64, ColourState)],
    ) -> (CellGrid, Vec<Position>, Vec<ColourState>) {
        let mut grid = CellGrid::new(10.0, 0.5);
        let positions: Vec<Position> = points
            .iter()
            .map(|&(x, y, _)| Position(DVec2::new(x, y)))
            .collect();
        let states: Vec<ColourState> = points.iter().map(|p| p.2).collect();
        for (row, p) in positions.iter().enumerate() {
            assert!(grid.insert(row as u32, p.0));
        }
        (grid, positions, states)
    }

    #[test]
    fn touching_is_allowed_overlap_is_not() {
        let (grid, p, s) = grid_with(&[(0.0, 0.0, ColourState::Green)]);
        let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
        assert_eq!(g.blocker(&v, 99, 99, DVec2::new(1.0, 0.0)), None);
        assert_eq!(
            g.blocker(&v, 99, 99, DVec2::new(0.999, 0.0)),
            Some(Blocker::Free)
        );
        assert_eq!(
            g.blocker(&v, 0, 0, DVec2::new(0.5, 0.0)),
            None,
            "never blocks itself"
        );
        // At every angle: the 5 x 5 block sees a disc just inside contact.
        for k in 0..64 {
            let a = k as f64 * std::f64::consts::TAU / 64.0;
            let trial = DVec2::new(a.cos(), a.sin()) * 0.999_999;
            assert_eq!(
                g.blocker(&v, 99, 99, trial),
                Some(Blocker::Free),
                "angle {a}"
            );
        }
    }

    #[test]
    fn pinned_blocker_wins_over_free_one() {
        let (grid, p, s) =
            grid_with(&[(0.0, 0.0, ColourState::Green), (1.6, 0.0, ColourState::Red)]);
        let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
        assert_eq!(
            g.blocker(&v, 99, 99, DVec2::new(0.8, 0.0)),
            Some(Blocker::Pinned)
        );
    }

    #[test]
    fn a_cell_holds_one_particle_and_overlaps_are_refused() {
        let mut grid = CellGrid::new(10.0, 0.5);
        assert!(grid.insert(0, DVec2::new(0.1, 0.1)));
        // Closer than contact, in the same cell: refused.
        assert!(!grid.insert(1, DVec2::new(0.2, 0.15)));
    }

    #[test]
    fn nearest_within_respects_reach_filter_and_ties() {
        let (grid, p, s) = grid_with(&[
            (0.0, 0.0, ColourState::Black),
            (3.0, 0.0, ColourState::Green),
            (0.0, 4.0, ColourState::Red),
            (0.0, -4.0, ColourState::Red),
        ]);
        let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
        let pinned = |s: ColourState| s.is_pinned();
        assert_eq!(
            g.nearest_within(&v, 0, DVec2::ZERO, 5.0, pinned),
            Some((2, 4.0))
        );
        assert_eq!(g.nearest_within(&v, 0, DVec2::ZERO, 3.9, pinned), None);
        assert_eq!(
            g.nearest_within(&v, 0, DVec2::ZERO, 5.0, |_| true),
            Some((1, 3.0))
        );
    }

    #[test]
    fn consistency_catches_a_slot_left_behind() {
        let (mut grid, mut p, _) = grid_with(&[(0.0, 0.0, ColourState::Green)]);
        assert_eq!(grid.consistency_error(&p), None);
        // Move the particle but only write its new cell.
        p[0].0 = DVec2::new(5.0, -3.0);
        assert!(grid.insert(0, p[0].0));
        assert!(grid.consistency_error(&p).unwrap().contains("left behind"));
    }

    /// A grid of 0.25 um and 0.5 um discs with the given `(x, y, state,
    /// species)` particles.
    fn sized_grid_with(
        points: &[(f64, f64, ColourState, u8)],
    ) -> (CellGrid, Vec<Position>, Vec<ColourState>, Vec<Species>) {
        let mut grid = CellGrid::with_sizes(10.0, &[0.25, 0.5]);
        let positions: Vec<Position> = points
            .iter()
            .map(|&(x, y, _, _)| Position(DVec2::new(x, y)))
            .collect();
        let states = points.iter().map(|p| p.2).collect();
        let species = points.iter().map(|p| Species(p.3)).collect();
        for (row, p) in positions.iter().enumerate() {
            assert!(grid.insert(row as u32, p.0));
        }
        (grid, positions, states, species)
    }

    #[test]
    fn sized_grids_scan_a_block_reaching_the_largest_contact() {
        // Cells of sqrt(2) 0.25 um; two large discs touch at 1.0 um = 2.83
        // cells, so the block reaches three cells out (7 x 7).
        assert_eq!(GridGeometry::block_half_for(&[0.25, 0.5]), 3);
        assert_eq!(GridGeometry::block_half_for(&[0.35]), 2);
        let g = GridGeometry::with_sizes(10.0, &[0.25, 0.5]);
        assert!(g.sized());
        assert!((g.block_reach_um() - 4.0 * g.side_um()).abs() < 1e-15);
        assert!(!GridGeometry::new(10.0, 0.35).sized());
    }

    #[test]
    fn each_pair_overlaps_below_its_own_contact_distance() {
        // Row 0 small, row 1 large, both at the origin's neighbourhood in turn.
        for (other_species, other_radius) in [(0u8, 0.25), (1u8, 0.5)] {
            let (grid, p, s, sp) =
                sized_grid_with(&[(0.0, 0.0, ColourState::Green, other_species)]);
            let (g, v) = (grid.geometry(), grid.view(&p, &s, &sp));
            for (own_species, own_radius) in [(0usize, 0.25), (1usize, 0.5)] {
                let contact = other_radius + own_radius;
                for k in 0..64 {
                    let a = k as f64 * std::f64::consts::TAU / 64.0;
                    let unit = DVec2::new(a.cos(), a.sin());
                    let blocker = |d: f64| {
                        g.sized_blocker(
                            &v,
                            g.radius_of(own_species),
                            (u32::MAX, u32::MAX),
                            unit * d,
                        )
                    };
                    assert_eq!(
                        blocker(contact * 0.999_999),
                        Some(Blocker::Free),
                        "angle {a}"
                    );
                    assert_eq!(blocker(contact * 1.000_001), None, "angle {a}");
                }
                // Placement asks the same question.
                let placed = (&p[..], &sp[..]);
                assert!(grid.overlaps_placed(
                    placed,
                    DVec2::new(contact * 0.999, 0.0),
                    own_species
                ));
                assert!(!grid.overlaps_placed(
                    placed,
                    DVec2::new(contact * 1.001, 0.0),
                    own_species
                ));
            }
        }
    }

    #[test]
    fn a_sized_scan_agrees_with_brute_force() {
        // Random non-overlapping mixtures: the scan's blocker, nearest disc
        // (smallest gap) and margin against every pair computed directly.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for round in 0..200 {
            let mut points: Vec<(f64, f64, ColourState, u8)> = Vec::new();
            let radius = |s: u8| if s == 0 { 0.25 } else { 0.5 };
            while points.len() < 40 {
                let (x, y): (f64, f64) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                let s = rng.random_range(0..2u8);
                let state = if rng.random_range(0..3) == 0 {
                    ColourState::Red
                } else {
                    ColourState::Green
                };
                let free = points.iter().all(|q| {
                    (DVec2::new(q.0, q.1) - DVec2::new(x, y)).length() >= radius(q.3) + radius(s)
                });
                if free {
                    points.push((x, y, state, s));
                }
            }
            let (grid, p, st, sp) = sized_grid_with(&points);
            let (g, v) = (grid.geometry(), grid.view(&p, &st, &sp));
            let row = 0u32;
            let trial =
                p[0].0 + DVec2::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
            let scan = g.scan(&v, row, trial, 10.0);
            let own = radius(points[0].3);
            let mut gaps: Vec<(f64, u32)> = (1..points.len())
                .map(|j| {
                    let c = (own + radius(points[j].3)) * (1.0 - OVERLAP_TOLERANCE);
                    ((p[j].0 - trial).length() - c, j as u32)
                })
                .collect();
            gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
            let overlapping: Vec<_> = gaps.iter().filter(|g| g.0 < 0.0).collect();
            let expected_blocker = if overlapping.iter().any(|g| st[g.1 as usize].is_pinned()) {
                Some(Blocker::Pinned)
            } else if overlapping.is_empty() {
                None
            } else {
                Some(Blocker::Free)
            };
            assert_eq!(scan.blocker, expected_blocker, "round {round}");
            assert_eq!(
                g.blocker(&v, row, row, trial),
                expected_blocker,
                "round {round}"
            );
            // The nearest (when in the block) is the smallest gap; the margin
            // never exceeds the second smallest gap.
            let in_block = |j: u32| (p[j as usize].0 - trial).length() < 3.0 * g.side_um();
            if in_block(gaps[0].1) {
                assert_eq!(scan.nearest, Some(gaps[0].1), "round {round}");
            }
            assert!(
                scan.margin_um <= gaps[1].0.max(0.0) + 1e-12,
                "round {round}: margin {} beyond gap {}",
                scan.margin_um,
                gaps[1].0
            );
        }
    }
}
