//! Sorting the rows by domain (bookkeeping before tick step 1, MODEL.md
//! "Sweep order"): when a particle has strayed beyond its home domain's
//! allowance, the rows are regrouped so that each domain's particles are
//! contiguous again, which is what lets one domain's sweep run beside
//! another's and keeps each domain's data together in memory. No rule of the
//! model is involved: the particles, their states and positions are the same
//! after it, only their order in the sweep changes.

use bevy_ecs::prelude::*;

use crate::model::clearance::Clearances;
use crate::model::components::{ColourState, ParticleId, Position};
use crate::model::domains::{Domains, RowMover};
use crate::model::grid::CellGrid;
use crate::model::resources::CaptureTicks;

/// Every particle column, for a renumbering: moves whole rows.
struct ParticleRows<'a> {
    ids: &'a mut [ParticleId],
    positions: &'a mut [Position],
    states: &'a mut [ColourState],
    capture: Option<&'a mut [u32]>,
    saved: (ParticleId, Position, ColourState, u32),
}

impl RowMover for ParticleRows<'_> {
    fn save(&mut self, row: usize) {
        let capture = self.capture.as_ref().map_or(0, |c| c[row]);
        self.saved = (
            self.ids[row],
            self.positions[row],
            self.states[row],
            capture,
        );
    }

    fn copy(&mut self, dst: usize, src: usize) {
        self.ids[dst] = self.ids[src];
        self.positions[dst] = self.positions[src];
        self.states[dst] = self.states[src];
        if let Some(c) = self.capture.as_mut() {
            c[dst] = c[src];
        }
    }

    fn restore(&mut self, dst: usize) {
        let (id, position, state, capture) = self.saved;
        self.ids[dst] = id;
        self.positions[dst] = position;
        self.states[dst] = state;
        if let Some(c) = self.capture.as_mut() {
            c[dst] = capture;
        }
    }
}

/// When [`Domains::renumber_due`], renumbers the rows by domain (stably),
/// moving every particle column and the capture ticks with them, rebuilds
/// the grid and drops the clearance certificates (they are kept by row).
pub fn sort_rows_by_domain(
    mut domains: ResMut<Domains>,
    mut grid: ResMut<CellGrid>,
    clearances: Option<ResMut<Clearances>>,
    mut capture: Option<ResMut<CaptureTicks>>,
    mut particles: Query<(&mut ParticleId, &mut Position, &mut ColourState)>,
) {
    if !domains.renumber_due {
        return;
    }
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    if let Some((mut ids, mut positions, mut states)) = tables.next() {
        let positions = positions.bypass_change_detection();
        domains.plan_renumbering(Position::points(positions));
        let mut rows = ParticleRows {
            ids: ids.bypass_change_detection(),
            positions,
            states: states.bypass_change_detection(),
            capture: capture.as_mut().map(|c| c.0.as_mut_slice()),
            saved: Default::default(),
        };
        domains.apply_renumbering(&mut rows);
        grid.clear();
        for (row, p) in rows.positions.iter().enumerate() {
            assert!(grid.insert(row as u32, p.0), "row {row} overlaps another");
        }
    }
    assert!(tables.next().is_none(), "particles span several tables");
    domains.renumber_due = false;
    if let Some(mut c) = clearances {
        c.clear_all();
    }
}
