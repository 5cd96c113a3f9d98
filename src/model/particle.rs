//! A particle's columns, declared once. Every per-particle component is
//! listed here and nowhere else: a particle's row by value
//! ([`ParticleRow`]), the columns of a world read-only ([`Particles`]) and
//! writable ([`ParticlesMut`]), the queries that reach them, and the spawn
//! of fresh particles. The renumbering moves rows through
//! [`ParticlesMut::copy_row`], the checkpoint saves [`ParticleRow`]s, the
//! outputs and the tests read [`Particles`]; adding a component means adding
//! it here.
//!
//! The optional columns ([`Species`] with several species, [`CaptureTick`]
//! with a trajectory) are empty slices in a world where no particle has
//! them; a row then reads their default (species 0, not captured).

use bevy_ecs::change_detection::ContiguousMut;
use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::model::components::{CaptureTick, ColourState, Height, ParticleId, Position, Species};
use crate::model::species::SpeciesTable;

/// One particle: every component of its row, by value.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ParticleRow {
    /// Its permanent identity.
    pub id: ParticleId,
    /// Its disc centre, um.
    pub position: Position,
    /// Its colour state.
    pub state: ColourState,
    /// Its species (0 in a world of one species).
    pub species: Species,
    /// When it was captured ([`CaptureTick::FREE`] without a trajectory).
    pub capture: CaptureTick,
    /// Its height (zero in a flat world).
    pub height: Height,
}

/// The query of every particle column, read-only.
pub type ParticleQuery = (
    &'static ParticleId,
    &'static Position,
    &'static ColourState,
    Option<&'static Species>,
    Option<&'static CaptureTick>,
    Option<&'static Height>,
);

/// The query of every particle column, writable.
pub type ParticleQueryMut = (
    &'static mut ParticleId,
    &'static mut Position,
    &'static mut ColourState,
    Option<&'static mut Species>,
    Option<&'static mut CaptureTick>,
    Option<&'static mut Height>,
);

/// Every particle column of a world, read-only, in row order (the sweep
/// order). All particles live in one table: they are spawned in one batch
/// and never change archetype.
#[derive(Debug, Clone, Copy, Default)]
pub struct Particles<'a> {
    /// Each row's particle id.
    pub ids: &'a [ParticleId],
    /// Each row's position.
    pub positions: &'a [Position],
    /// Each row's state.
    pub states: &'a [ColourState],
    /// Each row's species (empty for one species).
    pub species: &'a [Species],
    /// Each row's capture tick (empty without a trajectory).
    pub capture: &'a [CaptureTick],
    /// Each row's height (empty in a flat world).
    pub heights: &'a [Height],
}

/// Every particle column of a world, writable, in row order.
#[derive(Debug, Default)]
pub struct ParticlesMut<'a> {
    /// Each row's particle id.
    pub ids: &'a mut [ParticleId],
    /// Each row's position.
    pub positions: &'a mut [Position],
    /// Each row's state.
    pub states: &'a mut [ColourState],
    /// Each row's species (empty for one species).
    pub species: &'a mut [Species],
    /// Each row's capture tick (empty without a trajectory).
    pub capture: &'a mut [CaptureTick],
    /// Each row's height (empty in a flat world).
    pub heights: &'a mut [Height],
}

impl<'a> Particles<'a> {
    /// The columns of a read-only query's one table (empty without particles).
    pub fn of(query: &'a mut QueryState<ParticleQuery>, world: &'a World) -> Self {
        let mut tables = query
            .contiguous_iter(world)
            .expect("particle components are table components");
        match tables.next() {
            Some((ids, positions, states, species, capture, heights)) => Self {
                ids,
                positions,
                states,
                species: species.unwrap_or(&[]),
                capture: capture.unwrap_or(&[]),
                heights: heights.unwrap_or(&[]),
            },
            None => Self::default(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the world has no particles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Row `row`, every column.
    pub fn row(&self, row: usize) -> ParticleRow {
        ParticleRow {
            id: self.ids[row],
            position: self.positions[row],
            state: self.states[row],
            species: self.species.get(row).copied().unwrap_or_default(),
            capture: self.capture.get(row).copied().unwrap_or_default(),
            height: self.heights.get(row).copied().unwrap_or_default(),
        }
    }

    /// Every row, in id order (the order of the outputs).
    pub fn rows_by_id(&self) -> Vec<ParticleRow> {
        let mut rows: Vec<ParticleRow> = (0..self.len()).map(|k| self.row(k)).collect();
        rows.sort_unstable_by_key(|r| r.id);
        rows
    }

    /// The positions as points, in row order.
    pub fn points(&self) -> &'a [DVec2] {
        Position::points(self.positions)
    }

    /// Positions and states in id order.
    pub fn by_id(&self) -> (Vec<DVec2>, Vec<ColourState>) {
        let mut positions = vec![DVec2::ZERO; self.len()];
        let mut states = vec![ColourState::Green; self.len()];
        for ((id, p), s) in self.ids.iter().zip(self.positions).zip(self.states) {
            positions[id.0 as usize] = p.0;
            states[id.0 as usize] = *s;
        }
        (positions, states)
    }

    /// `value` of each row's entry of `column` (a column as long as the
    /// rows, or empty), put in id order.
    fn in_id_order<C, T: Copy + Default>(&self, column: &[C], value: impl Fn(&C) -> T) -> Vec<T> {
        let mut ordered = vec![T::default(); column.len()];
        for (id, entry) in self.ids.iter().zip(column) {
            ordered[id.0 as usize] = value(entry);
        }
        ordered
    }

    /// Each particle's species index in id order; empty for one species.
    pub fn species_by_id(&self) -> Vec<u8> {
        self.in_id_order(self.species, |s| s.0)
    }

    /// Each particle's height `z` in id order, um; empty in a flat world.
    pub fn heights_by_id(&self) -> Vec<f64> {
        self.in_id_order(self.heights, |h| h.z_um)
    }

    /// Whether each particle was ever captured by the free surface, in id
    /// order; empty in a flat world.
    pub fn surface_carried_by_id(&self) -> Vec<bool> {
        self.in_id_order(self.heights, |h| h.surface_carried)
    }

    /// Each particle's radius in id order, um: `table`'s radius of its
    /// species, or `one_um` for every particle of a one-species world.
    pub fn radii_by_id(&self, table: Option<&SpeciesTable>, one_um: f64) -> Vec<f64> {
        match table {
            Some(t) => self
                .species_by_id()
                .iter()
                .map(|&s| t.radius_um[s as usize])
                .collect(),
            None => vec![one_um; self.len()],
        }
    }
}

/// One table of a [`ParticleQueryMut`], as its contiguous iterator yields it.
pub type ParticleTableMut<'w> = (
    ContiguousMut<'w, ParticleId>,
    ContiguousMut<'w, Position>,
    ContiguousMut<'w, ColourState>,
    Option<ContiguousMut<'w, Species>>,
    Option<ContiguousMut<'w, CaptureTick>>,
    Option<ContiguousMut<'w, Height>>,
);

impl<'a> ParticlesMut<'a> {
    /// The columns of one table of a [`ParticleQueryMut`], without change
    /// detection (nothing in the program reads it).
    pub fn of_table(table: &'a mut ParticleTableMut<'_>) -> Self {
        let (ids, positions, states, species, capture, heights) = table;
        Self {
            ids: ids.bypass_change_detection(),
            positions: positions.bypass_change_detection(),
            states: states.bypass_change_detection(),
            species: species
                .as_mut()
                .map_or(&mut [][..], |s| s.bypass_change_detection()),
            capture: capture
                .as_mut()
                .map_or(&mut [][..], |c| c.bypass_change_detection()),
            heights: heights
                .as_mut()
                .map_or(&mut [][..], |h| h.bypass_change_detection()),
        }
    }
}

impl ParticlesMut<'_> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the world has no particles.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Row `row`, every column.
    pub fn row(&self, row: usize) -> ParticleRow {
        self.as_ref().row(row)
    }

    /// The same columns, read-only.
    pub fn as_ref(&self) -> Particles<'_> {
        Particles {
            ids: self.ids,
            positions: self.positions,
            states: self.states,
            species: self.species,
            capture: self.capture,
            heights: self.heights,
        }
    }

    /// Writes `value` into row `row`; an optional column the world lacks
    /// keeps nothing.
    pub fn set_row(&mut self, row: usize, value: ParticleRow) {
        self.ids[row] = value.id;
        self.positions[row] = value.position;
        self.states[row] = value.state;
        if let Some(s) = self.species.get_mut(row) {
            *s = value.species;
        }
        if let Some(c) = self.capture.get_mut(row) {
            *c = value.capture;
        }
        if let Some(h) = self.heights.get_mut(row) {
            *h = value.height;
        }
    }

    /// Copies row `src` over row `dst`, every column.
    pub fn copy_row(&mut self, dst: usize, src: usize) {
        let value = self.row(src);
        self.set_row(dst, value);
    }
}

/// Runs `f` on the particle columns of `world`, writable (empty columns in a
/// world without particles). No change detection is triggered: nothing in
/// the program reads it.
pub fn write<R>(world: &mut World, f: impl FnOnce(ParticlesMut) -> R) -> R {
    let mut query = world.query::<ParticleQueryMut>();
    let mut tables = query
        .contiguous_iter_mut(world)
        .expect("particle components are table components");
    match tables.next() {
        Some(mut table) => f(ParticlesMut::of_table(&mut table)),
        None => f(ParticlesMut::default()),
    }
}

/// Runs `f` on the particle columns of `world`, read-only.
pub fn read<R>(world: &mut World, f: impl FnOnce(Particles) -> R) -> R {
    let mut query = world.query::<ParticleQuery>();
    f(Particles::of(&mut query, world))
}

/// Every particle of `world`, in id order.
pub fn rows_by_id(world: &mut World) -> Vec<ParticleRow> {
    read(world, |p| p.rows_by_id())
}

/// Which optional columns the particles of a world carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OptionalColumns {
    /// A species column (a drop of several sizes).
    pub species: bool,
    /// A capture-tick column (a run that writes a trajectory).
    pub capture: bool,
    /// A height column (a scene with a `vertical` section).
    pub vertical: bool,
}

/// Spawns `count` fresh particles, ids `0..count`, green at the origin,
/// with the optional columns `optional` asks for, in one batch (one table).
pub fn spawn(world: &mut World, count: u32, optional: OptionalColumns) {
    let fresh = |k| (ParticleId(k), Position::default(), ColourState::Green);
    let ids = 0..count;
    match (optional.species, optional.capture) {
        (false, false) => {
            world.spawn_batch(ids.map(fresh));
        }
        (true, false) => {
            world.spawn_batch(ids.map(|k| (fresh(k), Species(0))));
        }
        (false, true) => {
            world.spawn_batch(ids.map(|k| (fresh(k), CaptureTick::FREE)));
        }
        (true, true) => {
            world.spawn_batch(ids.map(|k| (fresh(k), Species(0), CaptureTick::FREE)));
        }
    }
    if optional.vertical {
        // Moved to the table with heights one by one, in spawn order: the
        // rows keep their order and end in one table.
        let entities: Vec<Entity> = world
            .query_filtered::<Entity, With<ParticleId>>()
            .iter(world)
            .collect();
        for entity in entities {
            world.entity_mut(entity).insert(Height::default());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(optional: OptionalColumns) -> World {
        let mut world = World::new();
        spawn(&mut world, 3, optional);
        world
    }

    #[test]
    fn a_copied_row_carries_every_column_the_world_has() {
        let all = OptionalColumns {
            species: true,
            capture: true,
            vertical: true,
        };
        let mut w = world(all);
        let moved = ParticleRow {
            id: ParticleId(7),
            position: Position(DVec2::new(1.0, 2.0)),
            state: ColourState::Red,
            species: Species(1),
            capture: CaptureTick(42),
            height: Height {
                z_um: 1.5,
                captured: true,
                surface_carried: true,
                aloft: true,
            },
        };
        write(&mut w, |mut p| {
            p.set_row(2, moved);
            p.copy_row(0, 2);
        });
        assert_eq!(read(&mut w, |p| p.row(0)), moved);
    }

    #[test]
    fn absent_columns_read_their_defaults_and_keep_nothing() {
        let none = OptionalColumns {
            species: false,
            capture: false,
            vertical: false,
        };
        let mut w = world(none);
        let row = ParticleRow {
            id: ParticleId(2),
            species: Species(1),
            capture: CaptureTick(5),
            ..Default::default()
        };
        write(&mut w, |mut p| p.set_row(0, row));
        let back = read(&mut w, |p| p.row(0));
        assert_eq!(back.species, Species(0));
        assert_eq!(back.capture, CaptureTick::FREE);
        assert_eq!(back.id, ParticleId(2));
        let ids: Vec<u32> = rows_by_id(&mut w).iter().map(|r| r.id.0).collect();
        assert_eq!(ids, [1, 2, 2]);
    }
}
