//! The ECS systems of one tick, one file each, in the paper's order (MODEL.md
//! "One tick"), after one bookkeeping step:
//!
//! 0. [`sort_rows_by_domain`](fn@sort_rows_by_domain): regroups the rows by domain when a particle has
//!    strayed from its home domain (no rule of the model: see "Sweep order");
//! 1. [`update_fixing_radius`](fn@update_fixing_radius): `theta(t)` and `R_f(t)`;
//! 2. [`apply_transitions`](fn@apply_transitions): the colour-state rules;
//! 3. [`diffuse`](fn@diffuse): fixed-length random steps of green and yellow particles;
//!    3b. [`diffuse_vertical`](fn@diffuse_vertical): steps in `z` (only with a
//!    `vertical` section, as are 4c and 4d);
//! 4. [`advect`](fn@advect): radial capillary-flow steps of green particles
//!    ([`advect_resolved`](fn@advect_resolved) with the vertical: by `u_r(z)`
//!    and `u_z`);
//!
//!    4c. [`sediment`](fn@sediment): Stokes settling in `z`;
//!
//!    4d. [`follow_free_surface`](fn@follow_free_surface): heights kept in the
//!    film, capture by the surface;
//!
//!    4b. [`adsorb`](fn@adsorb): green and yellow particles adsorb onto the substrate
//!    (beyond the paper; only with an `adsorption` section;
//!    [`adsorb_on_substrate`](fn@adsorb_on_substrate) with the vertical: only
//!    those within one step of it);
//! 5. [`attract_capillary`](fn@attract_capillary): black particles snap to their nearest black or red
//!    neighbour.
//!
//! The moving systems (3-5) sweep the particles in row order, domain by domain
//! (`engine::parallel`), and apply every accepted move at once, so later particles see
//! it; [`movement`] is the collision-checked move of 3 and 4. Every system
//! reads and writes the particle components as the columns of their one table
//! (bevy's contiguous queries): row `k` of every column is one particle.
//!
//! This folder sits beside `src/` and is compiled into the `deposit` library
//! through `#[path]` in `src/lib.rs` (see the README's architecture section).

pub mod adsorb;
pub mod adsorb_on_substrate;
pub mod advect;
pub mod advect_resolved;
pub mod apply_transitions;
pub mod attract_capillary;
pub mod diffuse;
pub mod diffuse_vertical;
pub mod follow_free_surface;
pub mod move_contact_line;
pub mod movement;
pub mod schedule;
pub mod sediment;
pub mod settle_layer;
pub mod sort_rows_by_domain;
pub mod update_fixing_radius;

pub use adsorb::adsorb;
pub use adsorb_on_substrate::adsorb_on_substrate;
pub use advect::advect;
pub use advect_resolved::advect_resolved;
pub use apply_transitions::apply_transitions;
pub use attract_capillary::attract_capillary;
pub use diffuse::diffuse;
pub use diffuse_vertical::diffuse_vertical;
pub use follow_free_surface::follow_free_surface;
pub use move_contact_line::move_contact_line;
pub use sediment::sediment;
pub use settle_layer::settle_layer;
pub use sort_rows_by_domain::sort_rows_by_domain;
pub use update_fixing_radius::update_fixing_radius;

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

use crate::engine::clearance::Clearances;
use crate::engine::domains::Domains;
use crate::engine::grid::CellGrid;
use crate::engine::parallel::{self, Crew, DomainTask, Reach, SweepColumns, SweepParts};
use crate::model::components::{ColourState, Height, Position, Species};
use crate::model::lubrication::Vertical;
use crate::model::resources::{Droplet, FixingRadius, MoveLimits, NumericsCounters, TickActivity};
use crate::model::species::{SizeBands, SpeciesTable};
use crate::systems::movement::FixingBands;

/// The positions and states of the particles, read and written as columns,
/// and their species (in worlds of several species).
pub type ParticleColumns<'w, 's> = Query<
    'w,
    's,
    (
        &'static mut Position,
        &'static mut ColourState,
        Option<&'static Species>,
    ),
>;

/// Runs `f` on the particle columns, the species column empty with one
/// species (all particles are in one table: they are spawned in one batch
/// and never change archetype); does nothing in a world without particles.
pub(crate) fn with_columns(particles: &mut ParticleColumns, f: impl FnOnce(SweepColumns)) {
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    if let Some((mut positions, mut states, species)) = tables.next() {
        f(SweepColumns {
            positions: positions.bypass_change_detection(),
            states: states.bypass_change_detection(),
            species: species.unwrap_or(&[]),
        });
    }
    assert!(tables.next().is_none(), "particles span several tables");
}

/// The particles' places, states and species, read, and their heights,
/// written: what the vertical's passes over every row use.
pub type HeightColumns<'w, 's> = Query<
    'w,
    's,
    (
        &'static Position,
        &'static ColourState,
        Option<&'static Species>,
        &'static mut Height,
    ),
>;

/// Every row's height, for the moving systems to tell the rows aloft
/// (MODEL.md "Passing over"): present only in a scene that passes over.
#[derive(SystemParam)]
pub struct AloftRows<'w, 's> {
    vertical: Option<Res<'w, Vertical>>,
    heights: Query<'w, 's, &'static Height>,
}

impl AloftRows<'_, '_> {
    /// The heights in row order when some rows may be aloft (`None` in a
    /// flat scene and in a vertical one without passing over).
    pub fn heights(&self) -> Option<&[Height]> {
        if !self.vertical.as_ref().is_some_and(|v| v.passing_over) {
            return None;
        }
        let mut tables = self
            .heights
            .contiguous_iter()
            .expect("heights are table components");
        tables.next()
    }
}

/// Rows a chunk of a pass over every height, side by side on the crew.
pub(crate) const HEIGHT_CHUNK_ROWS: usize = 256;

/// Runs `each(row, position, state, species, height)` on every particle, chunks
/// of rows side by side on `crew` (one after another without one): for a
/// pass in which each row's new height follows from its own inputs alone,
/// so that the order, and the thread count, change no bit.
pub(crate) fn for_each_height(
    crew: Option<&Crew>,
    particles: &mut HeightColumns,
    each: impl Fn(usize, glam::DVec2, ColourState, Option<&Species>, &mut Height) + Sync,
) {
    let mut tables = particles
        .contiguous_iter_mut()
        .expect("particle components are table components");
    let Some((positions, states, kinds, mut heights)) = tables.next() else {
        return;
    };
    for_each_height_row(crew, heights.bypass_change_detection(), |row, height| {
        let kind = kinds.and_then(|kinds| kinds.get(row));
        each(row, positions[row].0, states[row], kind, height);
    });
    assert!(tables.next().is_none(), "particles span several tables");
}

/// Runs `each(row, height)` on every row of `heights`, chunks of
/// [`HEIGHT_CHUNK_ROWS`] side by side on `crew` (one after another without
/// one); `each` must read nothing another row's call writes.
pub(crate) fn for_each_height_row(
    crew: Option<&Crew>,
    heights: &mut [Height],
    each: impl Fn(usize, &mut Height) + Sync,
) {
    let no_second: &mut [()] = &mut [];
    parallel::map_chunks(
        crew,
        (heights, no_second),
        HEIGHT_CHUNK_ROWS,
        |k, chunk, _| {
            for (row, height) in (k * HEIGHT_CHUNK_ROWS..).zip(chunk) {
                each(row, height);
            }
        },
        |(), ()| (),
    );
}

/// What the moving systems share: the band and sub-step limit every move
/// obeys, the grid, the domains, the certificates, and the counters.
#[derive(SystemParam)]
pub struct MoveContext<'w> {
    /// `R`, `r_p`, `t_max`.
    pub droplet: Res<'w, Droplet>,
    /// `R_f` of the tick.
    pub fixing: Res<'w, FixingRadius>,
    /// Longest sub-step.
    pub limits: Res<'w, MoveLimits>,
    /// Which particle occupies which cell.
    pub grid: ResMut<'w, CellGrid>,
    /// The decomposition and its tallies.
    pub domains: ResMut<'w, Domains>,
    /// Clearance certificates (with diffusion or advection only).
    pub clearances: Option<ResMut<'w, Clearances>>,
    /// What the numerics had to do.
    pub counters: ResMut<'w, NumericsCounters>,
    /// Changes of the tick, for the fixed-point stop.
    pub activity: ResMut<'w, TickActivity>,
    /// The species, in worlds of several.
    pub species: Option<Res<'w, SpeciesTable>>,
    /// The threads of a world swept on several.
    pub crew: Option<Res<'w, Crew>>,
}

impl MoveContext<'_> {
    /// Every species' band of the tick.
    pub fn bands(&self) -> FixingBands {
        FixingBands::new(&SizeBands::of(
            &self.droplet,
            &self.fixing,
            self.species.as_deref(),
        ))
    }

    /// One sweep of `visit` over every domain ([`parallel::sweep`]), for
    /// updates that do what `reach` says; `extras` holds one value per domain.
    pub(crate) fn sweep<E: Send>(
        &mut self,
        particles: &mut ParticleColumns,
        reach: Reach,
        extras: &mut [E],
        visit: impl Fn(&mut DomainTask, &mut E) + Sync,
    ) {
        let context = &mut *self;
        with_columns(particles, |columns| {
            let parts = SweepParts {
                grid: &mut context.grid,
                domains: &mut context.domains,
                clearances: context.clearances.as_deref_mut(),
                counters: &mut context.counters,
                activity: &mut context.activity,
                crew: context.crew.as_deref(),
            };
            parallel::sweep(parts, columns, reach, extras, visit);
        });
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Tiny hand-built worlds for the systems' unit tests: a [`BareWorld`]
    //! holds only what a system reads, so that its test shows what it needs;
    //! [`world_with`] is the whole world of a run (for the schedule).

    use bevy_ecs::prelude::*;
    use glam::DVec2;

    use crate::engine::grid::CellGrid;
    use crate::model::components::{ColourState, Position, Species};
    use crate::model::resources::*;
    use crate::scene::{ValidScene, parse_scene};
    use crate::sim::setup::build_world_with;

    /// Particle radius of the test worlds, um.
    pub const RP: f64 = 0.5;
    /// Contact radius of the test droplet, um.
    pub const R: f64 = 20.0;
    /// Initial contact angle of the test droplet, degrees.
    pub const THETA0_DEG: f64 = 30.0;

    /// The test droplet: `R` = 20 um, 30 degrees, `t_max` = 1 s, `dt` = 1e-3 s,
    /// `r_p` = 0.5 um, every effect on: the values of every [`BareWorld`].
    pub fn test_scene(count: usize) -> ValidScene {
        let text = format!(
            "Scene(name: \"unit\", droplet: (contact_radius_um: {R}, contact_angle_deg: {THETA0_DEG}, drying_time_s: 1.0), \
             particles: (count: {}, radius_um: {RP}), effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-3, seed: 1)",
            count.max(1)
        );
        parse_scene(&text, "unit test").unwrap()
    }

    /// The whole world a run of the test droplet builds (every resource of
    /// every effect: what a schedule needs, where a system's test needs only
    /// a [`BareWorld`]) with the given particles, at tick 1 (`t` = 0), and
    /// the fixing radius set by hand to `fixing_radius_um`.
    pub fn world_with(fixing_radius_um: f64, particles: &[(f64, f64, ColourState)]) -> World {
        let positions: Vec<DVec2> = particles
            .iter()
            .map(|&(x, y, _)| DVec2::new(x, y))
            .collect();
        let states: Vec<ColourState> = particles.iter().map(|&(_, _, s)| s).collect();
        let scene = test_scene(particles.len());
        let mut world =
            build_world_with(&scene, &positions, &states, 1).expect("test particles overlap");
        one_domain(&mut world, 1);
        world.resource_mut::<Clock>().tick = 1;
        world.resource_mut::<FixingRadius>().radius_um = fixing_radius_um;
        world
    }

    /// Makes `world` (built with `seed`) one domain, with its random stream
    /// and certificates: each system is then one pass over the rows in order.
    fn one_domain(world: &mut World, seed: u64) {
        use crate::engine::{clearance::Clearances, domains::Domains, grid::CellGrid};
        let grid = *world.resource::<CellGrid>().geometry();
        let count = world.query::<&Position>().iter(world).count();
        world.insert_resource(Domains::whole(&grid, count));
        if world.contains_resource::<DomainStreams>() {
            world.insert_resource(DomainStreams::seeded(seed, 1));
        }
        if world.contains_resource::<Clearances>() {
            world.insert_resource(Clearances::new(count, 1));
        }
    }

    /// `n` green discs on a lattice of 19 columns, 1.5 um apart, from
    /// (-14, -14) um: apart from each other, inside the test droplet.
    pub fn green_lattice(n: usize) -> Vec<(f64, f64, ColourState)> {
        (0..n)
            .map(|k| {
                let (column, row) = ((k % 19) as f64, (k / 19) as f64);
                (-14.0 + 1.5 * column, -14.0 + 1.5 * row, ColourState::Green)
            })
            .collect()
    }

    /// `count` green particles on a square lattice of 1.01 um (the test
    /// discs are 1 um across) inside `radius_um` of the centre.
    pub fn lattice_within(count: usize, radius_um: f64) -> Vec<(f64, f64, ColourState)> {
        let side = (radius_um / 1.01) as i32;
        let discs: Vec<_> = (-side..=side)
            .flat_map(|i| {
                (-side..=side).map(move |j| (1.01 * i as f64, 1.01 * j as f64, ColourState::Green))
            })
            .filter(|&(x, y, _)| x * x + y * y < radius_um * radius_um)
            .take(count)
            .collect();
        assert_eq!(
            discs.len(),
            count,
            "{count} discs do not fit in {radius_um} um"
        );
        discs
    }

    /// Sets the heights of the particles, by id, um.
    pub fn set_heights(world: &mut World, heights_um: &[f64]) {
        crate::model::particle::write(world, |columns| {
            for (row, id) in columns.ids.iter().enumerate() {
                columns.heights[row].z_um = heights_um[id.0 as usize];
            }
        });
    }

    /// The heights of the particles, by id, um.
    pub fn heights(world: &mut World) -> Vec<f64> {
        crate::model::particle::rows_by_id(world)
            .iter()
            .map(|r| r.height.z_um)
            .collect()
    }

    /// Radii of the two species of the sized test worlds, um.
    pub const SMALL: f64 = 0.25;
    /// See [`SMALL`].
    pub const LARGE: f64 = 0.5;

    /// The test droplet with two species, `small` (0.25 um) and `large`
    /// (0.5 um), `count` particles of each.
    pub fn sized_test_scene(count: usize) -> ValidScene {
        let n = count.max(1);
        let text = format!(
            "Scene(name: \"unit\", droplet: (contact_radius_um: {R}, contact_angle_deg: {THETA0_DEG}, drying_time_s: 1.0), \
             particles: (species: [(name: \"small\", count: {n}, radius_um: {SMALL}), (name: \"large\", count: {n}, radius_um: {LARGE})]), \
             effects: (diffusion: true, advection: true, capillary_attraction: true), \
             diffusion: (diffusivity_um2_per_s: 0.2), capillary: (reach_um: 7.0), time_step_s: 1e-3, seed: 1)"
        );
        parse_scene(&text, "unit test").unwrap()
    }

    /// A world that holds only what a test puts in it, so that a system's
    /// test names what the system reads: `BareWorld::new().particles(..)
    /// .move_context(r_f).with_resource(..).build()`. A resource left out
    /// makes `run_system_once` refuse the system (see the test
    /// `a_bare_world_refuses_a_system_whose_resource_is_missing`). The values
    /// are the test droplet's ([`test_scene`]), derived as every run derives
    /// them; the particles are one table, rows in the order given, in one
    /// domain.
    pub struct BareWorld {
        scene: ValidScene,
        world: World,
        discs: Option<Vec<(f64, f64, ColourState)>>,
        species: Vec<u8>,
        heights_um: Option<Vec<f64>>,
        capture_ticks: bool,
        clearances: bool,
        activity: bool,
    }

    impl BareWorld {
        /// An empty world of the test droplet (one species).
        pub fn new() -> Self {
            Self::of(test_scene(1))
        }

        /// An empty world of the sized test droplet ([`sized_test_scene`]).
        pub fn sized() -> Self {
            Self::of(sized_test_scene(1))
        }

        /// An empty world of the test droplet with the `vertical` section
        /// `section` (RON, e.g. `"(marangoni_number: 3.0)"`).
        pub fn vertical(section: &str) -> Self {
            let vertical = Some(ron::from_str(section).expect("a vertical section"));
            Self::of(test_scene(1).with(|s| s.vertical = vertical).unwrap())
        }

        /// An empty world whose values come from `scene`.
        pub fn of(scene: ValidScene) -> Self {
            Self {
                scene,
                world: World::new(),
                discs: None,
                species: vec![],
                heights_um: None,
                capture_ticks: false,
                clearances: false,
                activity: false,
            }
        }

        /// The particle columns (id, position, state) of `discs`, particle
        /// `k` with id `k`, the cell grid that holds them and one domain.
        pub fn particles(mut self, discs: &[(f64, f64, ColourState)]) -> Self {
            self.discs = Some(discs.to_vec());
            self
        }

        /// A species column: particle `k` of species `kinds[k]`.
        pub fn species(mut self, kinds: &[u8]) -> Self {
            self.species = kinds.to_vec();
            self
        }

        /// A height column, by id, um.
        pub fn heights(mut self, heights_um: &[f64]) -> Self {
            self.heights_um = Some(heights_um.to_vec());
            self
        }

        /// A capture-tick column (a run writing a trajectory), all free.
        pub fn capture_ticks(mut self) -> Self {
            self.capture_ticks = true;
            self
        }

        /// Any resource, as given.
        pub fn with_resource<T: Resource>(mut self, resource: T) -> Self {
            self.world.insert_resource(resource);
            self
        }

        /// [`Droplet`]: `R`, `theta0`, `t_max`, `r_p`, `R_f(0)`.
        pub fn droplet(self) -> Self {
            let droplet = self.scene.derived().droplet;
            self.with_resource(droplet)
        }

        /// [`Clock`] at tick `tick` (evaluated at `t = (tick - 1) dt`).
        pub fn clock(self, tick: u64) -> Self {
            let time_step_s = self.scene.time_step_s;
            self.with_resource(Clock { time_step_s, tick })
        }

        /// [`FixingRadius`], `R_f` set by hand to `radius_um`, the angle
        /// `theta0`.
        pub fn fixing_radius(self, radius_um: f64) -> Self {
            let d = self.scene.derived().droplet;
            let rf0 = crate::model::physics::fixing_radius(
                d.contact_radius_um,
                d.particle_radius_um,
                d.initial_contact_angle_rad,
            );
            self.with_resource(FixingRadius {
                radius_um,
                contact_angle_rad: d.initial_contact_angle_rad,
                clamped: rf0.clamped,
            })
        }

        /// [`NumericsCounters`] and [`TickActivity`] (the states counted):
        /// the transitions' records.
        pub fn transition_records(mut self) -> Self {
            self.activity = true;
            self.with_resource(NumericsCounters::default())
        }

        /// What a domain's task ([`with_task`]) works on besides the grid
        /// and the domain that come with the particles: the certificates and
        /// the counters.
        pub fn domain_task(mut self) -> Self {
            self.clearances = true;
            self.transition_records()
        }

        /// What [`MoveContext`](super::MoveContext) reads: the droplet, `R_f`
        /// = `fixing_radius_um`, the sub-step limit and a domain's task (the
        /// species table is [`Self::with_species_table`]).
        pub fn move_context(self, fixing_radius_um: f64) -> Self {
            let max_substep_um =
                self.scene.numerics.max_substep_rp * self.scene.particles.smallest_radius_um();
            self.droplet()
                .fixing_radius(fixing_radius_um)
                .domain_task()
                .with_resource(MoveLimits { max_substep_um })
        }

        /// The sized droplet's [`SpeciesTable`], the species' fixing radii
        /// set by hand (and [`FixingRadius`] to the first's, as the scene's
        /// `R_f` is).
        pub fn with_species_table(self, fixing_radii_um: [f64; 2]) -> Self {
            let mut table = self.scene.derived().species.clone().expect("a sized scene");
            table.fixing_radius_um = fixing_radii_um.to_vec();
            self.fixing_radius(fixing_radii_um[0]).with_resource(table)
        }

        /// The advection's [`Flow`] (the test droplet's Deegan flux).
        pub fn flow(self) -> Self {
            let theta0 = self.scene.droplet.contact_angle_deg.to_radians();
            let flow = self.scene.droplet.evaporation.flow(theta0);
            self.with_resource(flow)
        }

        /// [`DiffusionStep`], the test droplet's step length.
        pub fn diffusion_step(self) -> Self {
            let length_um = self.scene.derived().diffusion_step_um;
            self.with_resource(DiffusionStep { length_um })
        }

        /// The vertical scene's [`Vertical`](crate::model::lubrication::Vertical).
        pub fn vertical_flow(self) -> Self {
            let vertical = self.scene.derived().vertical.expect("a vertical scene");
            self.with_resource(vertical)
        }

        /// The vertical walk's random stream, seeded `seed`.
        pub fn vertical_stream(self, seed: u64) -> Self {
            self.with_resource(crate::model::lubrication::VerticalStream::seeded(seed))
        }

        /// The world, its particles spawned last (one table, as in a run).
        pub fn build(mut self) -> World {
            if let Some(discs) = self.discs.take() {
                self.spawn(&discs);
            }
            if self.activity {
                let mut counts = [0u64; 4];
                crate::model::particle::read(&mut self.world, |p| {
                    for s in p.states {
                        counts[*s as usize] += 1;
                    }
                });
                self.world
                    .insert_resource(TickActivity { counts, changes: 0 });
            }
            if self.clearances {
                let count = self.world.query::<&Position>().iter(&self.world).count();
                let certificates = crate::engine::clearance::Clearances::new(count, 1);
                self.world.insert_resource(certificates);
            }
            self.world
        }

        /// Spawns `discs` (with the optional columns asked for), and inserts
        /// the grid holding them and one domain over it.
        fn spawn(&mut self, discs: &[(f64, f64, ColourState)]) {
            use crate::model::particle::{self, OptionalColumns};
            let geometry = self.scene.derived().grid;
            let mut grid = CellGrid::from_geometry(geometry);
            let optional = OptionalColumns {
                species: !self.species.is_empty(),
                capture: self.capture_ticks,
                vertical: self.heights_um.is_some(),
            };
            particle::spawn(&mut self.world, discs.len() as u32, optional);
            let (kinds, heights) = (&self.species, &self.heights_um);
            particle::write(&mut self.world, |columns| {
                for (k, &(x, y, state)) in discs.iter().enumerate() {
                    let p = DVec2::new(x, y);
                    if let Some(&kind) = kinds.get(k) {
                        columns.species[k] = Species(kind);
                    }
                    let kind = kinds.get(k).map_or(0, |&s| s as usize);
                    let placed = (
                        &columns.positions[..k],
                        &columns.species[..k.min(kinds.len())],
                    );
                    assert!(
                        !grid.overlaps_placed(placed, p, kind) && grid.insert(k as u32, p),
                        "test particle {k} overlaps another or lies off the grid"
                    );
                    columns.positions[k] = Position(p);
                    columns.states[k] = state;
                    if let Some(z) = heights {
                        columns.heights[k].z_um = z[k];
                    }
                }
            });
            let domains = crate::engine::domains::Domains::whole(&geometry, discs.len());
            self.world.insert_resource(grid);
            self.world.insert_resource(domains);
        }
    }

    /// Positions and states of all particles, by particle id, after checking
    /// that the grid (in a world with one) agrees with the columns.
    pub fn particles(world: &mut World) -> Vec<(DVec2, ColourState)> {
        let positions: Vec<Position> =
            crate::model::particle::read(world, |p| p.positions.to_vec());
        if let Some(grid) = world.get_resource::<CellGrid>() {
            assert_eq!(grid.consistency_error(&positions), None);
        }
        crate::model::particle::rows_by_id(world)
            .into_iter()
            .map(|r| (r.position.0, r.state))
            .collect()
    }

    /// Runs `f` on the one domain's task of a test world (as a moving system's
    /// sweep would, with an unbounded reach: one domain after another), then
    /// adds its tally to the world's counters.
    pub fn with_task<R: Send>(
        world: &mut World,
        f: impl FnOnce(&mut crate::engine::DomainTask) -> R + Send,
    ) -> R {
        use crate::engine::clearance::Clearances;
        use crate::engine::domains::Domains;
        use crate::engine::parallel::{Reach, SweepColumns, SweepParts, sweep};
        let mut grid = world.remove_resource::<CellGrid>().unwrap();
        let mut domains = world.remove_resource::<Domains>().unwrap();
        let mut clearances = world.remove_resource::<Clearances>();
        let mut counters = *world.resource::<NumericsCounters>();
        let mut activity = *world.resource::<TickActivity>();
        let f = std::sync::Mutex::new(Some(f));
        let out = std::sync::Mutex::new(None);
        let mut query = world.query::<(&mut Position, &mut ColourState, Option<&Species>)>();
        for (mut p, mut s, species) in query.contiguous_iter_mut(world).unwrap() {
            let columns = SweepColumns {
                positions: p.bypass_change_detection(),
                states: s.bypass_change_detection(),
                species: species.unwrap_or(&[]),
            };
            let parts = SweepParts {
                grid: &mut grid,
                domains: &mut domains,
                clearances: clearances.as_mut(),
                counters: &mut counters,
                activity: &mut activity,
                crew: None,
            };
            let reach = Reach::Steps {
                longest_um: f64::INFINITY,
            };
            let mut units = vec![(); parts.domains.count()];
            sweep(parts, columns, reach, &mut units, |task, _| {
                if let Some(f) = f.lock().unwrap().take() {
                    *out.lock().unwrap() = Some(f(task));
                }
            });
        }
        world.insert_resource(counters);
        world.insert_resource(activity);
        world.insert_resource(grid);
        world.insert_resource(domains);
        if let Some(c) = clearances {
            world.insert_resource(c);
        }
        out.into_inner()
            .unwrap()
            .expect("the test world has one domain")
    }

    #[test]
    fn a_bare_world_holds_only_what_it_is_given_and_refuses_a_system_missing_one() {
        use bevy_ecs::system::RunSystemOnce;
        let resources = |world: &World| world.iter_resources().count();
        assert_eq!(
            resources(&BareWorld::new().build()),
            resources(&World::new())
        );
        let discs = [(0.0, 0.0, ColourState::Green)];
        let moving = || BareWorld::new().particles(&discs).move_context(15.0);
        let mut world = moving().diffusion_step().build();
        let refused = world.run_system_once(super::diffuse);
        assert!(refused.is_err(), "diffuse ran without its random streams");
        let mut world = moving()
            .diffusion_step()
            .with_resource(DomainStreams::seeded(1, 1))
            .build();
        world.run_system_once(super::diffuse).unwrap();
    }
}
