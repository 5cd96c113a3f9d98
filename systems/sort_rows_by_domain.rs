//! Sorting the rows by domain (bookkeeping before tick step 1, MODEL.md
//! "Sweep order"): when a particle has strayed beyond its home domain's
//! allowance, the rows are regrouped so that each domain's particles are
//! contiguous again, which is what lets one domain's sweep run beside
//! another's and keeps each domain's data together in memory. No rule of the
//! model is involved: the particles, their states and positions are the same
//! after it, only their order in the sweep changes.

use bevy_ecs::prelude::*;

use crate::engine::clearance::Clearances;
use crate::engine::domains::{Domains, RowMover};
use crate::engine::grid::CellGrid;
use crate::model::components::Position;
use crate::model::particle::{ParticleQueryMut, ParticleRow, ParticlesMut};

/// Every particle column, for a renumbering: moves whole rows.
struct ParticleRows<'a> {
    columns: ParticlesMut<'a>,
    saved: ParticleRow,
}

impl RowMover for ParticleRows<'_> {
    fn save(&mut self, row: usize) {
        self.saved = self.columns.row(row);
    }

    fn copy(&mut self, dst: usize, src: usize) {
        self.columns.copy_row(dst, src);
    }

    fn restore(&mut self, dst: usize) {
        self.columns.set_row(dst, self.saved);
    }
}

/// How the rows of one domain are ordered when they are grouped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowOrder {
    /// Cell by cell through the grid (row-major within the domain): neighbours
    /// in space are neighbours in memory. What the runs use.
    Spatial,
    /// The previous order within each domain (hand-built worlds keep the
    /// order their particles were given in).
    Kept,
}

/// The resources and columns a renumbering touches.
pub type RenumberParams<'w, 's> = (
    ResMut<'w, Domains>,
    ResMut<'w, CellGrid>,
    Option<ResMut<'w, Clearances>>,
    Query<'w, 's, ParticleQueryMut>,
);

/// When the rows are no longer grouped ([`Domains::grouping`]), renumbers the rows by domain, in grid
/// order within each domain, moving every particle column with them, rebuilds the grid and drops the clearance certificates
/// (they are kept by row).
pub fn sort_rows_by_domain(params: RenumberParams) {
    renumber(params, RowOrder::Spatial);
}

/// Renumbers the rows by domain (when due), ordered within a domain as `order` says.
pub fn renumber(
    (mut domains, mut grid, clearances, mut particles): RenumberParams,
    order: RowOrder,
) {
    if domains.grouping().is_some() {
        return;
    }
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    if let Some(mut table) = tables.next() {
        let mut rows = ParticleRows {
            columns: ParticlesMut::of_table(&mut table),
            saved: ParticleRow::default(),
        };
        let count = rows.columns.positions.len();
        // Rows aloft (passing over) are in no cell, so the grid's walk
        // would miss them: their order is then the previous one.
        let any_aloft = rows.columns.heights.iter().any(|h| h.aloft);
        match order {
            RowOrder::Spatial if !any_aloft => {
                domains.renumber_spatially(|cell| grid.occupant(cell), count, &mut rows)
            }
            RowOrder::Spatial => {
                // Planned from the columns it then moves: no copy a tick.
                domains.plan_renumbering(Position::points(rows.columns.positions));
                domains.apply_renumbering(&mut rows)
            }
            RowOrder::Kept => {
                // The renumbering moves the columns it would read the
                // positions from: a copy (hand-built worlds, at setup only).
                let positions = Position::points(rows.columns.positions).to_vec();
                domains.renumber(&positions, &mut rows)
            }
        };
        grid.clear();
        let aloft = |row: usize| rows.columns.heights.get(row).is_some_and(|h| h.aloft);
        for (row, p) in rows.columns.positions.iter().enumerate() {
            if !aloft(row) {
                assert!(grid.insert(row as u32, p.0), "row {row} overlaps another");
            }
        }
    }
    assert!(tables.next().is_none(), "particles span several tables");
    if let Some(mut c) = clearances {
        c.clear_all();
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;
    use glam::DVec2;

    use super::*;
    use crate::model::components::{CaptureTick, ColourState};
    use crate::model::particle;
    use crate::scene::parse_scene;
    use crate::sim::setup::build_world_with;

    /// A 60 um droplet (nine domains) with discs on a coarse lattice.
    fn world() -> (World, Vec<DVec2>) {
        // With a trajectory, so that the rows carry capture ticks too.
        let text = "Scene(name: \"sort\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 100, radius_um: 0.35), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-4, seed: 1, \
             outputs: (trajectory: Some((every_ticks: 10))))";
        let scene = parse_scene(text, "sort").unwrap();
        let points: Vec<DVec2> = (0..100)
            .map(|k| DVec2::new((k % 10) as f64 * 9.0 - 40.0, (k / 10) as f64 * 9.0 - 40.0))
            .collect();
        let states = vec![ColourState::Green; points.len()];
        let world = build_world_with(&scene, &points, &states, 1).unwrap();
        (world, points)
    }

    /// `(id, position, capture tick)` by row, and whether rows are grouped by domain.
    fn rows(world: &mut World) -> (Vec<(u32, DVec2, u32)>, bool) {
        let rows: Vec<(u32, DVec2, u32)> = particle::read(world, |p| {
            (0..p.len())
                .map(|k| p.row(k))
                .map(|r| (r.id.0, r.position.0, r.capture.0))
                .collect()
        });
        let domains = world.resource::<Domains>();
        let grouped = (0..domains.count()).all(|d| {
            domains
                .rows(d)
                .all(|row| domains.domain_of(rows[row].1) == d)
        });
        (rows, grouped)
    }

    #[test]
    fn setup_groups_rows_by_domain_and_keeps_ids() {
        let (mut world, points) = world();
        assert!(world.resource::<Domains>().count() > 1);
        let (rows, grouped) = rows(&mut world);
        assert!(grouped);
        for (id, p, _) in &rows {
            assert_eq!(points[*id as usize], *p, "id {id} kept its particle");
        }
    }

    #[test]
    fn a_strayed_particle_is_regrouped_with_its_columns() {
        let (mut world, _) = world();
        particle::write(&mut world, |p| {
            for (row, c) in p.capture.iter_mut().enumerate() {
                *c = CaptureTick(1000 + row as u32);
            }
        });
        // Move row 0's particle across the droplet, by hand, grid included.
        let (before, _) = rows(&mut world);
        let far = DVec2::new(-before[0].1.x + 4.5, -before[0].1.y);
        let mut q = world.query::<&mut Position>();
        q.iter_mut(&mut world).next().unwrap().0 = far;
        let mut grid = world.resource_mut::<CellGrid>();
        grid.clear();
        let positions: Vec<DVec2> = std::iter::once(far)
            .chain(before[1..].iter().map(|r| r.1))
            .collect();
        for (row, p) in positions.iter().enumerate() {
            assert!(grid.insert(row as u32, *p));
        }
        world.resource_mut::<Domains>().regroup();
        world.run_system_once(sort_rows_by_domain).unwrap();
        let (after, grouped) = rows(&mut world);
        assert!(grouped, "rows regrouped");
        assert!(world.resource::<Domains>().grouping().is_some());
        // Every particle is still there with its own capture tick.
        let mut ids: Vec<(u32, u32)> = after.iter().map(|r| (r.0, r.2)).collect();
        ids.sort();
        // The capture ticks were set by row before: each travels with its particle.
        let mut expected: Vec<(u32, u32)> = before
            .iter()
            .enumerate()
            .map(|(row, r)| (r.0, 1000 + row as u32))
            .collect();
        expected.sort();
        assert_eq!(ids, expected);
        let moved = after.iter().find(|r| r.0 == before[0].0).unwrap();
        assert_eq!(moved.1, far);
        let columns: Vec<Position> = after.iter().map(|r| Position(r.1)).collect();
        assert_eq!(
            world.resource::<CellGrid>().consistency_error(&columns),
            None
        );
    }
}
