//! The grid's storage, a resource: one `u32` per cell (the occupant's row
//! plus one) and the occupancy bitmap, with its two writers.

use bevy_ecs::prelude::Resource;
use glam::DVec2;

use super::EMPTY;
use super::geometry::GridGeometry;
use super::occupancy::{GridView, Placed};
use crate::model::components::{ColourState, Position, Species};

/// Words of the occupancy bitmap of `cells` cells.
pub(super) fn bitmap_words(cells: usize) -> usize {
    cells.div_ceil(64) + 1
}

/// The grid resource: its geometry and one word per cell.
///
/// ```
/// use deposit::engine::grid::{Blocker, CellGrid, EMPTY};
/// use deposit::model::components::{ColourState, Position};
/// use glam::DVec2;
///
/// // A drop 10 um in half-width, discs of radius 0.5 um: cells of side
/// // sqrt(2) r_p, so one centre per cell.
/// let mut grid = CellGrid::new(10.0, 0.5);
/// assert!(grid.geometry().side_um() < 2f64.sqrt() * 0.5);
/// let positions = [Position(DVec2::ZERO), Position(DVec2::new(1.5, 0.0))];
/// let states = [ColourState::Green, ColourState::Red];
/// for (row, p) in positions.iter().enumerate() {
///     assert!(grid.insert(row as u32, p.0));
/// }
/// assert!(!grid.insert(2, DVec2::new(0.1, 0.0)), "that cell is taken");
/// assert_eq!(grid.consistency_error(&positions), None);
/// let cell = grid.geometry().cell_of(positions[1].0);
/// assert_eq!(grid.occupant(cell), 2, "row 1, plus one");
/// // Read through a view of the columns: row 0 may not step into the red disc.
/// let view = grid.view(&positions, &states, &[]);
/// let trial = DVec2::new(0.6, 0.0);
/// assert_eq!(grid.geometry().blocker(&view, 0, 0, trial), Some(Blocker::Pinned));
/// grid.clear();
/// assert_eq!(grid.occupant(cell), EMPTY);
/// ```
#[derive(Resource, Debug, Clone)]
pub struct CellGrid {
    pub(super) geometry: GridGeometry,
    pub(super) cells: Vec<u32>,
    /// One bit per cell, set when occupied (so scans visit occupied cells only).
    pub(super) bits: Vec<u64>,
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

    /// Takes row `row` out of the cell of `p`, its position; `false` (and
    /// nothing changed) if that cell does not hold it.
    pub fn remove(&mut self, row: u32, p: DVec2) -> bool {
        let cell = self.geometry.cell_of(p);
        if self.cells[cell] != row + 1 {
            return false;
        }
        self.cells[cell] = EMPTY;
        self.bits[cell / 64] &= !(1 << (cell % 64));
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
    ///
    /// ```
    /// use deposit::engine::grid::CellGrid;
    /// use deposit::model::components::Position;
    /// use glam::DVec2;
    ///
    /// // Placing discs of radius 0.5 um one by one, as a world is built.
    /// let mut grid = CellGrid::new(10.0, 0.5);
    /// let placed = [Position(DVec2::ZERO)];
    /// assert!(grid.insert(0, placed[0].0));
    /// assert!(grid.overlaps_placed((&placed, &[]), DVec2::new(0.5, 0.0), 0));
    /// assert!(!grid.overlaps_placed((&placed, &[]), DVec2::new(1.0, 0.0), 0), "touching");
    /// ```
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
