//! One repeat's world and its tick schedule, advanced one tick at a time. The
//! only place where the clock moves: callers never set `Clock.tick` (like
//! Avian, whose schedule runner advances physics time, not its users).

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::engine::grid::{CellGrid, GridView};
use crate::model::components::{ColourState, ParticleId, Position, Species};
use crate::model::resources::{Clock, TickActivity};
use crate::model::species::SpeciesTable;
use crate::scene::Scene;
use crate::sim::setup::{SetupError, build_world};
use crate::systems::schedule::build_schedule;

/// A world and the schedule that advances it.
pub struct Simulation {
    world: World,
    schedule: Schedule,
    columns: QueryState<(
        &'static ParticleId,
        &'static Position,
        &'static ColourState,
        Option<&'static Species>,
    )>,
}

/// The particle columns of a world, row by row (the sweep order).
#[derive(Clone, Copy)]
pub struct Particles<'a> {
    /// Each row's particle id.
    pub ids: &'a [ParticleId],
    /// Each row's position.
    pub positions: &'a [Position],
    /// Each row's state.
    pub states: &'a [ColourState],
    /// Each row's species (empty for one species).
    pub species: &'a [Species],
}

impl<'a> Particles<'a> {
    /// The positions as points, in row order.
    pub fn points(&self) -> &'a [DVec2] {
        Position::points(self.positions)
    }

    /// Positions and states in id order (the order of the outputs).
    pub fn by_id(&self) -> (Vec<DVec2>, Vec<ColourState>) {
        let mut positions = vec![DVec2::ZERO; self.ids.len()];
        let mut states = vec![ColourState::Green; self.ids.len()];
        for ((id, p), s) in self.ids.iter().zip(self.positions).zip(self.states) {
            positions[id.0 as usize] = p.0;
            states[id.0 as usize] = *s;
        }
        (positions, states)
    }

    /// Each particle's species index in id order; empty for one species.
    pub fn species_by_id(&self) -> Vec<u8> {
        let mut species = vec![0; self.species.len()];
        for (id, s) in self.ids.iter().zip(self.species) {
            species[id.0 as usize] = s.0;
        }
        species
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
            None => vec![one_um; self.ids.len()],
        }
    }

    /// The grid over these columns, for neighbour queries.
    pub fn view(&self, grid: &'a CellGrid) -> GridView<'a> {
        grid.view(self.positions, self.states, self.species)
    }
}

impl Simulation {
    /// The world of `scene`'s repeat with seed `seed` (random placement) and
    /// the schedule of its effects.
    pub fn new(scene: &Scene, seed: u64) -> Result<Self, SetupError> {
        Ok(Self::from_parts(
            build_world(scene, seed)?,
            build_schedule(scene),
        ))
    }

    /// A simulation of a world built by [`crate::sim::setup`] and a schedule
    /// (a study may run only some systems, e.g. advection alone for tracers).
    pub fn from_parts(mut world: World, schedule: Schedule) -> Self {
        let columns = world.query();
        Self {
            world,
            schedule,
            columns,
        }
    }

    /// The particle columns (empty in a world without particles).
    pub fn particles(&mut self) -> Particles<'_> {
        self.particles_and_world().0
    }

    /// The particle columns and the world (to read resources beside them).
    pub fn particles_and_world(&mut self) -> (Particles<'_>, &World) {
        let mut tables = self
            .columns
            .contiguous_iter(&self.world)
            .expect("particle components are table components");
        let (ids, positions, states, species) = tables.next().unwrap_or((&[], &[], &[], None));
        (
            Particles {
                ids,
                positions,
                states,
                species: species.unwrap_or(&[]),
            },
            &self.world,
        )
    }

    /// Runs the next tick: advances the clock to it, clears the tick's change
    /// count, and runs every system of the schedule once, in order.
    pub fn step(&mut self) {
        self.world.resource_mut::<Clock>().tick += 1;
        self.world.resource_mut::<TickActivity>().changes = 0;
        self.schedule.run(&mut self.world);
    }

    /// Steps until the clock has completed `tick` (no-op if it already has).
    pub fn step_to(&mut self, tick: u64) {
        while self.tick() < tick {
            self.step();
        }
    }

    /// The last completed tick (0 before the first).
    pub fn tick(&self) -> u64 {
        self.world.resource::<Clock>().tick
    }

    /// The world, to read resources and components.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, to insert optional resources before the run (e.g. capture ticks).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The world's resource `R`.
    pub fn resource<R: Resource>(&self) -> &R {
        self.world.resource::<R>()
    }

    /// The schedule (initialised after the first step).
    pub fn schedule_mut(&mut self) -> &mut Schedule {
        &mut self.schedule
    }
}
