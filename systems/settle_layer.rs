//! The bottom layer's edge (MODEL.md "Passing over", tick step 6, in a
//! scene whose `vertical` section asks for `passing_over`): after every
//! move and pinning of the tick, a particle that rose to the layer's top leaves the
//! exclusion grid (it is aloft: it passes over the deposit and the other
//! particles), and one aloft that came down below it enters the grid where
//! its disc is free, is held at the top where it is not, and is stacked on
//! the deposit for good where the film is too thin to hold it above.
//!
//! One pass in row order on every rank and thread count alike: the grid's
//! membership changes outside the sweeps, so no sweep's reach bounds it.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use glam::DVec2;

use crate::engine::clearance::{self, Clearances, NO_CERTIFICATE, NO_PARTNER};
use crate::engine::grid::{Blocker, CellGrid};
use crate::model::components::{CaptureTick, ColourState};
use crate::model::contact_line::ContactLine;
use crate::model::lubrication::{Film, film_now};
use crate::model::particle::{ParticleQueryMut, ParticlesMut};
use crate::model::resources::{Clock, Droplet, TickActivity};
use crate::model::species::{MAX_SPECIES, SpeciesTable};

/// The top of the bottom layer for a sphere of radius `radius_um`, um
/// (MODEL.md "Passing over"): a centre at least this high clears every
/// pinned sphere, of radius at most `largest_radius_um` and centre at most
/// `r_j (1 + theta0)` above the substrate, by a contact distance.
pub fn layer_top_um(radius_um: f64, largest_radius_um: f64, initial_angle_rad: f64) -> f64 {
    radius_um + largest_radius_um * (2.0 + initial_angle_rad)
}

/// What a row did at the layer's edge this tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// Nothing: in the layer below its top, or aloft above it.
    Stays,
    /// Rose to the top: out of the grid (a yellow one turned green:
    /// `recoloured`).
    Left {
        /// It was yellow.
        recoloured: bool,
    },
    /// Came down onto a free disc: into the grid.
    Entered,
    /// Came down onto a taken disc: held at the top (or at the film's top,
    /// if lower, over a free disc), aloft, to try again at the next tick.
    Held,
    /// Came down onto a pinned disc where the film cannot hold it above the
    /// layer: red for good, resting on the layer.
    Stacked,
}

/// The film of the tick and each species' layer top.
#[derive(Debug, Clone, Copy)]
pub struct Layer {
    film: Film,
    radius_um: [f64; MAX_SPECIES],
    top_um: [f64; MAX_SPECIES],
}

impl Layer {
    /// The layer of species of radii `radii_um` in `film`, on a drop of
    /// initial angle `initial_angle_rad`.
    pub fn new(film: Film, radii_um: &[f64], initial_angle_rad: f64) -> Self {
        let largest = radii_um.iter().copied().fold(0.0, f64::max);
        let mut layer = Self {
            film,
            radius_um: [0.0; MAX_SPECIES],
            top_um: [0.0; MAX_SPECIES],
        };
        for (kind, &r) in radii_um.iter().enumerate() {
            layer.radius_um[kind] = r;
            layer.top_um[kind] = layer_top_um(r, largest, initial_angle_rad);
        }
        layer
    }

    /// The layer top of species `kind`, um.
    pub fn top_um(&self, kind: usize) -> f64 {
        self.top_um[kind]
    }

    /// Settles row `row` of `columns` (in `grid` unless aloft) at the edge.
    pub fn settle(&self, grid: &mut CellGrid, columns: &mut ParticlesMut, row: usize) -> Crossing {
        let kind = columns.species.get(row).map_or(0, |s| s.0 as usize);
        let top = self.top_um[kind];
        let p = columns.positions[row].0;
        let state = columns.states[row];
        let height = columns.heights[row];
        match (height.aloft, height.z_um >= top) {
            (false, false) | (true, true) => Crossing::Stays,
            // Stacked: it rests on the layer, out of the grid, for good; and
            // a pinned disc never leaves the layer (a hand-built world may
            // put one above its top).
            _ if state.is_pinned() => Crossing::Stays,
            (false, true) => {
                assert!(grid.remove(row as u32, p), "row {row} was in its cell");
                columns.heights[row].aloft = true;
                let recoloured = state == ColourState::Yellow;
                if recoloured {
                    columns.states[row] = ColourState::Green;
                }
                Crossing::Left { recoloured }
            }
            (true, false) => self.come_down(grid, columns, row, kind),
        }
    }

    /// Row `row`, aloft and of species `kind`, came down below its layer top.
    fn come_down(
        &self,
        grid: &mut CellGrid,
        columns: &mut ParticlesMut,
        row: usize,
        kind: usize,
    ) -> Crossing {
        let top_um = self.top_um[kind];
        let p = columns.positions[row].0;
        let view = grid.view(columns.positions, columns.states, columns.species);
        let own = row as u32;
        let blocker: Option<Blocker> = grid.geometry().blocker(&view, own, own, p);
        let height = &mut columns.heights[row];
        if blocker.is_none() {
            assert!(grid.insert(own, p), "a free disc's cell is empty");
            height.aloft = false;
            return Crossing::Entered;
        }
        let (_, highest) = self
            .film
            .range_at_squared(p.length_squared(), self.radius_um[kind]);
        height.captured = false;
        if blocker == Some(Blocker::Pinned) && highest < top_um {
            height.z_um = top_um;
            columns.states[row] = ColourState::Red;
            return Crossing::Stacked;
        }
        // Over the deposit where the film holds it, or over a free disc of
        // the layer (within the film, which it keeps following).
        height.z_um = top_um.min(highest);
        Crossing::Held
    }
}

/// The bookkeeping a crossing touches besides the row.
#[derive(SystemParam)]
pub struct LayerRecords<'w> {
    clearances: Option<ResMut<'w, Clearances>>,
    activity: ResMut<'w, TickActivity>,
    clock: Res<'w, Clock>,
}

/// Settles every row at the layer's edge, in row order ([`Layer::settle`]);
/// drops the clearance certificates a crossing may break and keeps the
/// state counts, the tick's changes and the capture ticks.
pub fn settle_layer(
    (droplet, line, species): (
        Res<Droplet>,
        Option<Res<ContactLine>>,
        Option<Res<SpeciesTable>>,
    ),
    mut grid: ResMut<CellGrid>,
    mut records: LayerRecords,
    mut particles: Query<ParticleQueryMut>,
) {
    let film = film_now(&droplet, records.clock.tick_time_s(), line.as_deref());
    let one = [droplet.particle_radius_um];
    let radii = species.as_deref().map_or(&one[..], |t| &t.radius_um[..]);
    let layer = Layer::new(film, radii, droplet.initial_contact_angle_rad);
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    let Some(mut table) = tables.next() else {
        return;
    };
    let mut columns = ParticlesMut::of_table(&mut table);
    for row in 0..columns.heights.len() {
        let crossing = layer.settle(&mut grid, &mut columns, row);
        records.note(&grid, &mut columns, row, crossing);
    }
}

impl LayerRecords<'_> {
    /// What `crossing` of row `row` changes besides the row.
    fn note(
        &mut self,
        grid: &CellGrid,
        columns: &mut ParticlesMut,
        row: usize,
        crossing: Crossing,
    ) {
        match crossing {
            Crossing::Stays | Crossing::Held => return,
            Crossing::Left { recoloured } => {
                // A certificate whose partner it was named a disc now gone.
                self.drop_certificates_near(grid, columns, row, true);
                if recoloured {
                    let counts = &mut self.activity.counts;
                    counts[ColourState::Yellow as usize] -= 1;
                    counts[ColourState::Green as usize] += 1;
                }
            }
            Crossing::Entered => self.drop_certificates_near(grid, columns, row, false),
            Crossing::Stacked => {
                let counts = &mut self.activity.counts;
                counts[ColourState::Green as usize] -= 1;
                counts[ColourState::Red as usize] += 1;
                if let Some(capture) = columns.capture.get_mut(row) {
                    *capture = CaptureTick(self.clock.tick as u32);
                }
            }
        }
        self.activity.changes += 1;
    }

    /// Drops the certificates of the particles near row `row`'s position
    /// (and its own): a disc that appears there may break any of them
    /// within [`clearance::certificate_reach_um`], as a capillary landing
    /// does; one that leaves (`leaving`) only those that named it as their
    /// partner, found within a block's reach more.
    fn drop_certificates_near(
        &mut self,
        grid: &CellGrid,
        columns: &ParticlesMut,
        row: usize,
        leaving: bool,
    ) {
        let Some(c) = self.clearances.as_deref_mut() else {
            return;
        };
        let (_, certificates) = c.parts_mut();
        // Its own partner too: kept from before it crossed, it would name a
        // disc it no longer shares the grid with (and a black particle's
        // witness is kept in that column).
        certificates.budget_um[row] = NO_CERTIFICATE;
        certificates.partner[row] = NO_PARTNER;
        let geometry = grid.geometry();
        let mut radius_um = clearance::certificate_reach_um(geometry);
        if leaving {
            radius_um += geometry.block_reach_um();
        }
        let centre: DVec2 = columns.positions[row].0;
        let view = grid.view(columns.positions, columns.states, columns.species);
        geometry.for_each_within(&view, row as u32, centre, radius_um, |other, _| {
            let other = other as usize;
            if !leaving {
                certificates.budget_um[other] = NO_CERTIFICATE;
            } else if certificates.partner[other] == row as u32 {
                // Nor may a certificate or a witness name a disc gone aloft.
                certificates.budget_um[other] = NO_CERTIFICATE;
                certificates.partner[other] = NO_PARTNER;
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use bevy_ecs::system::RunSystemOnce;

    use super::*;
    use crate::model::components::ColourState::*;
    use crate::model::particle;
    use crate::systems::test_support::*;

    /// The layer top of the test discs: `r_p + r_p (2 + theta0)`, um.
    fn top_um() -> f64 {
        RP + RP * (2.0 + THETA0_DEG.to_radians())
    }

    /// What `settle_layer` reads: `start` at heights `heights_um`, the
    /// rows `aloft` out of the grid, at `t` = 0 (the film 5.24 um deep at
    /// the axis).
    fn layer_world(
        start: &[(f64, f64, ColourState)],
        heights_um: &[f64],
        aloft: &[usize],
    ) -> World {
        layer_world_over(start, heights_um, aloft, &[])
    }

    /// [`layer_world`], then the rows aloft of `over` moved to where they
    /// would overlap a disc in the plane: `(row, x, y)`.
    fn layer_world_over(
        start: &[(f64, f64, ColourState)],
        heights_um: &[f64],
        aloft: &[usize],
        over: &[(usize, f64, f64)],
    ) -> World {
        let mut world = BareWorld::new()
            .particles(start)
            .heights(heights_um)
            .domain_task()
            .clock(1)
            .droplet()
            .build();
        let mut grid = world.remove_resource::<CellGrid>().unwrap();
        particle::write(&mut world, |columns| {
            for &row in aloft {
                columns.heights[row].aloft = true;
                assert!(grid.remove(row as u32, columns.positions[row].0));
            }
            for &(row, x, y) in over {
                assert!(columns.heights[row].aloft);
                columns.positions[row].0 = glam::DVec2::new(x, y);
            }
        });
        world.insert_resource(grid);
        world
    }

    /// Each row's state, height, whether it is aloft and whether the grid
    /// holds it in its cell.
    fn rows(world: &mut World) -> Vec<(ColourState, f64, bool, bool)> {
        let grid = world.resource::<CellGrid>().clone();
        particle::read(world, |p| {
            (0..p.len())
                .map(|row| {
                    let cell = grid.geometry().cell_of(p.positions[row].0);
                    let held = grid.occupant(cell) == row as u32 + 1;
                    (
                        p.states[row],
                        p.heights[row].z_um,
                        p.heights[row].aloft,
                        held,
                    )
                })
                .collect()
        })
    }

    fn settle(world: &mut World) {
        world.run_system_once(settle_layer).unwrap();
    }

    #[test]
    fn a_particle_at_the_layer_top_leaves_the_grid_and_a_yellow_one_turns_green() {
        let top = top_um();
        let start = [(0.0, 0.0, Yellow), (3.0, 0.0, Green), (6.0, 0.0, Green)];
        let mut world = layer_world(&start, &[top, top - 1e-9, top + 0.5], &[2]);
        world.resource_mut::<TickActivity>().counts = [2, 1, 0, 0];
        settle(&mut world);
        let after = rows(&mut world);
        assert_eq!(after[0], (Green, top, true, false), "at the top: out");
        assert_eq!(after[1], (Green, top - 1e-9, false, true), "just below: in");
        assert_eq!(
            after[2],
            (Green, top + 0.5, true, false),
            "aloft stays aloft"
        );
        let activity = world.resource::<TickActivity>();
        assert_eq!(activity.counts, [3, 0, 0, 0]);
        assert_eq!(activity.changes, 1);
    }

    #[test]
    fn one_that_comes_down_onto_a_free_disc_enters_and_clears_the_certificates_near_it() {
        // Row 0 comes down at the axis; row 1, 1.5 um away, and row 2,
        // 9 um away, hold certificates.
        let start = [(0.0, 0.0, Green), (1.5, 0.0, Green), (9.0, 0.0, Green)];
        let mut world = layer_world(&start, &[1.0, 1.0, 1.0], &[0]);
        for row in [1, 2] {
            world
                .resource_mut::<Clearances>()
                .set_certificate(row, (0.3, NO_PARTNER));
        }
        settle(&mut world);
        assert_eq!(rows(&mut world)[0], (Green, 1.0, false, true));
        let c = world.resource::<Clearances>();
        assert_eq!(c.certificate(1).0, NO_CERTIFICATE, "within the reach");
        assert_eq!(c.certificate(2).0, 0.3, "far from it");
        assert_eq!(world.resource::<TickActivity>().changes, 1);
    }

    #[test]
    fn one_that_leaves_clears_only_the_certificates_that_named_it() {
        let top = top_um();
        let start = [(0.0, 0.0, Green), (1.5, 0.0, Green), (-1.5, 0.0, Green)];
        let mut world = layer_world(&start, &[top, 1.0, 1.0], &[]);
        let mut c = world.resource_mut::<Clearances>();
        c.set_certificate(1, (0.3, 0));
        c.set_certificate(2, (0.3, NO_PARTNER));
        settle(&mut world);
        let c = world.resource::<Clearances>();
        assert_eq!(
            c.certificate(1),
            (NO_CERTIFICATE, NO_PARTNER),
            "its partner left"
        );
        assert_eq!(c.certificate(2).0, 0.3, "it covered every disc there is");
        assert_eq!(c.certificate(0), (NO_CERTIFICATE, NO_PARTNER), "its own");
    }

    #[test]
    fn onto_a_pinned_disc_it_is_held_above_in_a_deep_film_and_stacked_in_a_thin_one() {
        let top = top_um();
        // Over a red disc at the axis (film 5.24 um) and at r = 17 um (film
        // 1.45 um: its range ends at 0.95 um, below the top).
        let start = [
            (0.0, 0.0, Red),
            (5.0, 0.0, Green),
            (17.0, 0.0, Black),
            (-5.0, 0.0, Green),
        ];
        let over = [(1, 0.3, 0.0), (3, 17.0, 0.3)];
        let mut world = layer_world_over(&start, &[RP, 1.2, RP, 0.95], &[1, 3], &over);
        world.resource_mut::<TickActivity>().counts = [2, 0, 1, 1];
        settle(&mut world);
        let after = rows(&mut world);
        assert_eq!(after[1], (Green, top, true, false), "held at the top");
        assert_eq!(after[3], (Red, top, true, false), "stacked on the deposit");
        assert_eq!(world.resource::<TickActivity>().counts, [1, 0, 1, 2]);
        // For good: the next tick leaves it there.
        settle(&mut world);
        assert_eq!(rows(&mut world)[3], (Red, top, true, false));
        // Over a free disc it is held too: at the top in a deep film, at
        // the film's top in a thin one (at r = 17 um, 0.95 um).
        let start = [
            (0.0, 0.0, Green),
            (5.0, 0.0, Green),
            (17.0, 0.0, Yellow),
            (-5.0, 0.0, Green),
        ];
        let over = [(1, 0.3, 0.0), (3, 17.0, 0.3)];
        let mut world = layer_world_over(&start, &[1.0, 1.2, RP, 0.9], &[1, 3], &over);
        settle(&mut world);
        let after = rows(&mut world);
        assert_eq!(after[1], (Green, top, true, false));
        let film_top = 30f64.to_radians() * (400.0 - 17.0 * 17.0 - 0.09) / 40.0 - RP;
        assert!((after[3].1 - film_top).abs() < 1e-12, "{}", after[3].1);
        assert_eq!((after[3].0, after[3].2, after[3].3), (Green, true, false));
    }

    #[test]
    fn the_layer_top_clears_a_pinned_sphere_by_a_contact() {
        // A pinned sphere's centre is at most r_p (1 + theta0) high; one at
        // the top right above it touches it at worst.
        let layer = Layer::new(
            Film {
                contact_radius_um: R,
                angle_rad: THETA0_DEG.to_radians(),
            },
            &[RP],
            THETA0_DEG.to_radians(),
        );
        let highest_pinned = RP * (1.0 + THETA0_DEG.to_radians());
        assert!((layer.top_um[0] - highest_pinned - 2.0 * RP).abs() < 1e-12);
        // With two sizes, each clears the largest.
        let two = Layer::new(layer.film, &[0.25, 0.5], 0.5);
        assert_eq!(two.top_um[0], 0.25 + 0.5 * 2.5);
        assert_eq!(two.top_um[1], 0.5 + 0.5 * 2.5);
    }
}
