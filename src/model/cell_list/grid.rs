//! The grid itself: cells of side `2 r_p` with [`CELL_CAPACITY`] slots each,
//! and the dense position and state mirrors by particle index.

use glam::DVec2;

use super::*;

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
    pub(super) fn cell_coords(&self, p: DVec2) -> (usize, usize) {
        let max = (self.cells_per_side - 1) as f64;
        let c = (p - self.origin_um) / self.cell_side_um;
        (c.x.clamp(0.0, max) as usize, c.y.clamp(0.0, max) as usize)
    }

    /// Cell coordinates clamped one cell inside the border, so that the 3 x 3
    /// block around them always exists. The border cells are the empty margin,
    /// so the block still covers every disc that can overlap the point.
    #[inline]
    pub(super) fn inner_cell_coords(&self, p: DVec2) -> (usize, usize) {
        let max = (self.cells_per_side - 2) as f64;
        let c = (p - self.origin_um) / self.cell_side_um;
        (c.x.clamp(1.0, max) as usize, c.y.clamp(1.0, max) as usize)
    }

    #[inline]
    pub(super) fn cell_id(&self, p: DVec2) -> usize {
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

    /// `None` when the grid is consistent with the mirrors: every particle sits
    /// in exactly one slot, of the cell that holds its mirrored position, and
    /// every cell's occupied slots come first. Otherwise what is wrong (for
    /// tests and debug checks; it walks the whole grid).
    pub fn consistency_error(&self) -> Option<String> {
        let mut seen = vec![0u32; self.len()];
        for (cell_id, cell) in self.cells.iter().enumerate() {
            let occupied = cell.iter().take_while(|s| **s != EMPTY).count();
            if cell[occupied..].iter().any(|s| *s != EMPTY) {
                return Some(format!("cell {cell_id} has a gap before an occupied slot"));
            }
            for &slot in &cell[..occupied] {
                let index = slot as usize - 1;
                seen[index] += 1;
                if self.cell_id(self.slot_positions[slot as usize]) != cell_id {
                    return Some(format!(
                        "particle {index} is in cell {cell_id}, not its position's"
                    ));
                }
            }
        }
        seen.iter()
            .position(|&n| n != 1)
            .map(|i| format!("particle {i} is in {} slots", seen[i]))
    }
}
