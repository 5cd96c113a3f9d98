//! Where the cells are: the grid's geometry, its sizes and contact
//! distances, and the cell of a point.

use glam::DVec2;

use super::occupancy::Occupancy;
use super::{MAX_BLOCK_CELLS, MAX_SPECIES, OVERLAP_TOLERANCE};

/// Where the cells are: the pure geometry of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    pub(super) origin_um: DVec2,
    /// The smallest radius, um.
    pub(super) particle_radius_um: f64,
    pub(super) side_um: f64,
    pub(super) inverse_side: f64,
    pub(super) cells_per_side: usize,
    /// Contact distance of two smallest discs (of the one size), um.
    pub(super) contact_um: f64,
    pub(super) contact_squared: f64,
    /// Radius of each species, um (unused entries 0).
    pub(super) radii_um: [f64; MAX_SPECIES],
    /// Number of species (1: the fixed 5 x 5 scans).
    pub(super) species: usize,
    /// The largest radius, um.
    pub(super) largest_radius_um: f64,
    /// How many cells out from its centre a scan's block reaches: 2 for one
    /// size, `ceil(2 r_max / s)` for several; also the empty margin.
    pub(super) block_half: usize,
    /// The cell coordinates a block's centre is clamped to, `block_half`
    /// cells inside the border (as floats: the hot scans clamp without a
    /// conversion).
    pub(super) inner_lo: f64,
    pub(super) inner_hi: f64,
    /// The last cell coordinate, `cells_per_side - 1`, as a float (the hot
    /// clamps compare without a conversion).
    pub(super) last_coordinate: f64,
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
        // The cell coordinates are `i32`s in the hot conversions
        // (`clamped_index`); a grid that wide could not be allocated anyway.
        assert!(cells_per_side < 1 << 31, "grid too wide");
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
            last_coordinate: (cells_per_side - 1) as f64,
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
        let c = (p - self.origin_um) * self.inverse_side;
        let last = self.last_coordinate;
        (clamped_index(c.x, 0.0, last), clamped_index(c.y, 0.0, last))
    }

    /// Cell coordinates clamped `block_half` cells inside the border, so that
    /// the block around them always exists. The border cells are the empty
    /// margin, so the block still covers every disc that can overlap the point.
    #[inline]
    pub(super) fn inner_coords(&self, p: DVec2) -> (usize, usize) {
        let (lo, hi) = (self.inner_lo, self.inner_hi);
        let c = (p - self.origin_um) * self.inverse_side;
        (clamped_index(c.x, lo, hi), clamped_index(c.y, lo, hi))
    }

    /// Index of the cell holding `p`.
    #[inline]
    pub fn cell_of(&self, p: DVec2) -> usize {
        let (cx, cy) = self.coords(p);
        cy * self.cells_per_side + cx
    }
}

/// `x` clamped to `[lo, hi]` and truncated to an index (a NaN gives `lo`):
/// one conversion instruction where `x.clamp(lo, hi) as usize` takes about a
/// dozen (the saturating float-to-integer cast and the clamp's NaN rules),
/// twice per coordinate pair on every move and scan. `lo` and `hi` are cell
/// coordinates of a grid, so `0 <= lo <= hi < 2^31`.
#[inline(always)]
fn clamped_index(x: f64, lo: f64, hi: f64) -> usize {
    debug_assert!(0.0 <= lo && lo <= hi && hi < 2_147_483_648.0);
    // Written so that a NaN fails the first test and becomes `lo`.
    let x = if x >= lo { x } else { lo };
    let x = if x <= hi { x } else { hi };
    // SAFETY: `x` lies in `[lo, hi]`, within `[0, 2^31)`, and is not NaN, so
    // its truncation is a representable `i32`.
    (unsafe { x.to_int_unchecked::<i32>() }) as usize
}
