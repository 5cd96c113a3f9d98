//! Building the world of one repeat from a scene: resources (only those the
//! scene's systems need), and the particles placed by random sequential
//! addition (MODEL.md "Initial state").

use std::fmt;

use bevy_ecs::prelude::*;
use glam::DVec2;
use rand::RngExt;

use bevy_ecs::system::RunSystemOnce;

use crate::systems::sort_rows_by_domain::{RenumberParams, RowOrder, renumber};

use crate::engine::clearance::Clearances;
use crate::engine::domains::Domains;
use crate::engine::domains::ranks::Ranks;
use crate::engine::grid::CellGrid;
use crate::model::components::{ColourState, Position, Species};
use crate::model::lubrication::{Vertical, VerticalStream, film_now};
use crate::model::particle::{self, OptionalColumns, ParticlesMut};
use crate::model::physics;
use crate::model::resources::*;
use crate::model::species::SpeciesTable;
use crate::scene::derived::initial_fixing_radius_of;
use crate::scene::{Derived, Scene, ValidScene};
use crate::systems::settle_layer::Layer;

/// Consecutive rejected placement attempts after which placement gives up.
const MAX_CONSECUTIVE_REJECTIONS: u64 = 2_000_000;

/// A scene that passed validation but cannot be set up.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupError {
    /// More particles than random sequential addition can place.
    TooManyParticles {
        /// Requested `N_p`.
        requested: u32,
        /// How many were placed, or fit by the jamming estimate.
        fit: u64,
        /// Radius of the disc holding the centres, um.
        placement_radius_um: f64,
    },
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::TooManyParticles {
                requested,
                fit,
                placement_radius_um,
            } => write!(
                f,
                "{requested} particles do not fit: random sequential addition places at most about {fit} \
                 non-overlapping discs with centres in r <= R_f(0) - r_p = {placement_radius_um:.3} um; \
                 lower particles.count to {fit} or fewer"
            ),
        }
    }
}

impl std::error::Error for SetupError {}

/// The resources of the scene's effects, each only when its effect is on.
fn insert_effect_resources(
    world: &mut World,
    scene: &ValidScene,
    domain_count: usize,
    count: usize,
    seed: u64,
) {
    let derived = scene.derived();
    if scene.effects.diffusion {
        world.insert_resource(DiffusionStep {
            length_um: derived.diffusion_step_um,
        });
    }
    if let Some(a) = scene.adsorption {
        world.insert_resource(Adsorption {
            probability_per_tick: -(-a.rate_per_s * scene.time_step_s).exp_m1(),
            rate_per_s: a.rate_per_s,
        });
    }
    if scene.effects.diffusion || scene.adsorption.is_some() {
        world.insert_resource(DomainStreams::seeded(seed, domain_count));
    }
    if scene.effects.diffusion || scene.effects.advection {
        world.insert_resource(Clearances::new(count, domain_count));
    }
    if scene.effects.advection {
        world.insert_resource(
            scene
                .droplet
                .evaporation
                .flow(scene.droplet.contact_angle_deg.to_radians()),
        );
    }
    if let Some(table) = &derived.species {
        world.insert_resource(table.clone());
    }
    if let Some(vertical) = derived.vertical {
        world.insert_resource(vertical);
        world.insert_resource(VerticalStream::seeded(seed));
    }
    if scene.effects.capillary_attraction {
        let reach = scene
            .capillary
            .expect("validated: capillary section present")
            .reach_um;
        world.insert_resource(CapillaryReach { reach_um: reach });
    }
}

/// Each row's height uniform in its range at `t = 0`, one draw of the
/// vertical stream per row in row order (before the first grouping by
/// domain, row order is id order); nothing in a flat world.
fn draw_initial_heights(world: &mut World) {
    let Some(mut stream) = world.remove_resource::<VerticalStream>() else {
        return;
    };
    let droplet = *world.resource::<Droplet>();
    let line = world.get_resource::<crate::model::contact_line::ContactLine>();
    let film = film_now(&droplet, 0.0, line);
    let radii = world
        .get_resource::<SpeciesTable>()
        .map(|t| t.radius_um.clone());
    particle::write(world, |columns| {
        for row in 0..columns.heights.len() {
            let kind = columns.species.get(row).map_or(0, |s| s.0 as usize);
            let radius = radii
                .as_ref()
                .map_or(droplet.particle_radius_um, |r| r[kind]);
            let s = columns.positions[row].0.length_squared();
            let (low, high) = film.range_at_squared(s, radius);
            columns.heights[row].z_um = low + stream.unit() * (high - low);
        }
    });
    world.insert_resource(stream);
    if world.resource::<Vertical>().passing_over {
        let one = [droplet.particle_radius_um];
        let radii = radii.as_deref().unwrap_or(&one);
        let layer = Layer::new(film, radii, droplet.initial_contact_angle_rad);
        lift_out_of_the_layer(world, &layer);
    }
}

/// With passing over, marks every green row whose centre lies above the
/// bottom layer aloft and takes it out of the grid (MODEL.md "Passing
/// over").
fn lift_out_of_the_layer(world: &mut World, layer: &Layer) {
    let mut grid = world.remove_resource::<CellGrid>().expect("built");
    particle::write(world, |columns| {
        for row in 0..columns.heights.len() {
            let kind = columns.species.get(row).map_or(0, |s| s.0 as usize);
            let top = layer.top_um(kind);
            let height = &mut columns.heights[row];
            // Only a free one, and a yellow one leaves at the first tick's
            // end (turning green), with the state counts kept there.
            if height.z_um >= top && columns.states[row] == ColourState::Green {
                height.aloft = true;
                assert!(
                    grid.remove(row as u32, columns.positions[row].0),
                    "row {row} placed"
                );
            }
        }
    });
    world.insert_resource(grid);
}

/// A world with every resource of the scene (the core ones always, each
/// effect's only when the effect is on) and `count` particles spawned with
/// ids `0..count`, all green at the origin, ready to be placed. Resources go in
/// first: inserting one after a large spawn grows the entity table again.
fn empty_world(scene: &ValidScene, count: usize, seed: u64) -> World {
    let derived = scene.derived();
    let droplet = derived.droplet;
    let mut world = World::new();
    // Bevy inserts this one itself at the first run of a schedule: before the
    // particles, it does not grow a table indexed by entity.
    world.init_resource::<bevy_ecs::schedule::Schedules>();
    // Every centre stays within R_f(0) + r_p (MODEL.md); the grid covers that
    // disc with a margin, not the whole contact disc.
    let grid = CellGrid::from_geometry(derived.grid);
    let domains = Domains::new(
        grid.geometry(),
        derived.halo_um,
        scene.numerics.domain_side_um,
        count,
    );
    insert_effect_resources(&mut world, scene, domains.count(), count, seed);
    if let Some(law) = derived.line.clone() {
        let now = law.at(0.0);
        world.insert_resource(crate::model::contact_line::ContactLine { law, now });
    }
    world.insert_resource(grid);
    world.insert_resource(domains);
    world.insert_resource(droplet);
    world.insert_resource(Clock {
        time_step_s: scene.time_step_s,
        tick: 0,
    });
    let rf0 = physics::fixing_radius(
        droplet.contact_radius_um,
        droplet.particle_radius_um,
        droplet.initial_contact_angle_rad,
    );
    world.insert_resource(FixingRadius {
        radius_um: rf0.radius_um,
        contact_angle_rad: droplet.initial_contact_angle_rad,
        clamped: rf0.clamped,
    });
    world.insert_resource(MoveLimits {
        max_substep_um: scene.numerics.max_substep_rp * scene.particles.smallest_radius_um(),
    });
    world.insert_resource(NumericsCounters::default());
    // The threads of the pool this world is built in sweep its colours
    // (the crew's own threads, kept for the run; one thread needs none).
    let threads = rayon::current_num_threads();
    if threads > 1 {
        world.insert_resource(crate::engine::parallel::Crew::new(threads));
    }
    world.insert_resource(TickActivity {
        counts: [count as u64, 0, 0, 0],
        changes: 0,
    });
    let optional = OptionalColumns {
        species: scene.particles.several(),
        capture: scene.outputs.trajectory.is_some(),
        vertical: scene.vertical.is_some(),
    };
    particle::spawn(&mut world, count as u32, optional);
    world
}

/// Runs `fill(grid, columns)` on the particle columns and the grid of a
/// fresh world, counts the states, then groups the rows by domain (the first
/// sweep order), ordered within a domain as `order` says.
fn fill_world<E>(
    world: &mut World,
    order: RowOrder,
    fill: impl FnOnce(&mut CellGrid, ParticlesMut) -> Result<(), E>,
) -> Result<(), E> {
    let mut grid = world
        .remove_resource::<CellGrid>()
        .expect("inserted by empty_world");
    let result = particle::write(world, |columns| fill(&mut grid, columns));
    let mut counts = [0u64; 4];
    particle::read(world, |p| {
        for s in p.states {
            counts[*s as usize] += 1;
        }
    });
    world.insert_resource(grid);
    result?;
    draw_initial_heights(world);
    world.resource_mut::<TickActivity>().counts = counts;
    world
        .run_system_once(move |params: RenumberParams| renumber(params, order))
        .expect("the renumbering runs on any world");
    Ok(())
}

/// What random sequential addition places: each species' count and the
/// radius of the disc its centres are drawn in, `R_f,i(0) - r_i`, um.
pub type PlacementPlan = Vec<(u64, f64)>;

/// The placement plan of a scene, species by species.
pub fn placement_plan(scene: &Scene, derived: &Derived) -> PlacementPlan {
    if !scene.particles.several() {
        return vec![(
            scene.particles.total_count() as u64,
            derived.placement_radius_um,
        )];
    }
    scene
        .particles
        .kinds()
        .iter()
        .map(|k| {
            let rf0 = initial_fixing_radius_of(&derived.droplet, k.radius_um);
            (k.count as u64, rf0 - k.radius_um)
        })
        .collect()
}

/// How the initial centres spread over their disc (MODEL.md "Initial state").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// Uniform in the disc (the paper's).
    UniformArea,
    /// With an areal density proportional to the thin cap's height, `1 -
    /// (r / R)^2`: a drawn centre is kept with that probability (one more
    /// uniform draw).
    UniformVolume {
        /// The contact radius `R`, um.
        contact_radius_um: f64,
    },
}

impl Spread {
    /// The spread a scene asks for.
    pub fn of(scene: &Scene) -> Self {
        match scene.particles.start {
            crate::scene::ParticleStart::UniformArea => Spread::UniformArea,
            crate::scene::ParticleStart::UniformVolume => Spread::UniformVolume {
                contact_radius_um: scene.droplet.contact_radius_um,
            },
        }
    }

    /// Whether a centre drawn uniformly in the disc at `p` is kept.
    fn keeps(self, rng: &mut SimRng, p: DVec2) -> bool {
        match self {
            Spread::UniformArea => true,
            Spread::UniformVolume { contact_radius_um } => {
                let height = 1.0 - p.length_squared() / (contact_radius_um * contact_radius_um);
                rng.0.random_range(0.0..1.0) < height
            }
        }
    }
}

/// Places green discs by random sequential addition, one per row, into
/// `grid`, using `rng` (MODEL.md "Initial state", "Particle sizes"): each
/// particle's species first, drawn with probability proportional to the
/// counts still to be placed (one draw; none for one species), then its
/// centre, uniform in its species' disc of `plan` (kept with the
/// probability of `spread`), rejecting overlaps. Fails with the number
/// placed when placement jams.
pub fn place_particles(
    rng: &mut SimRng,
    grid: &mut CellGrid,
    columns: ParticlesMut,
    plan: &[(u64, f64)],
    spread: Spread,
) -> Result<(), u64> {
    let ParticlesMut {
        positions, species, ..
    } = columns;
    let mut remaining: Vec<u64> = plan.iter().map(|k| k.0).collect();
    let mut left: u64 = remaining.iter().sum();
    assert_eq!(left, positions.len() as u64, "the plan places every row");
    for row in 0..positions.len() {
        let kind = if species.is_empty() {
            0
        } else {
            draw_species(rng, &remaining, left)
        };
        remaining[kind] -= 1;
        left -= 1;
        let rc = plan[kind].1;
        let mut rejections = 0u64;
        let p = loop {
            let x: f64 = rng.0.random_range(-rc..rc);
            let y: f64 = rng.0.random_range(-rc..rc);
            let p = DVec2::new(x, y);
            if p.length_squared() > rc * rc || !spread.keeps(rng, p) {
                continue;
            }
            let placed = (&positions[..row], &species[..row.min(species.len())]);
            if grid.overlaps_placed(placed, p, kind) {
                rejections += 1;
                if rejections >= MAX_CONSECUTIVE_REJECTIONS {
                    return Err(row as u64);
                }
                continue;
            }
            break p;
        };
        positions[row] = Position(p);
        if !species.is_empty() {
            species[row] = Species(kind as u8);
        }
        assert!(grid.insert(row as u32, p), "a free position's cell is free");
    }
    Ok(())
}

/// A species index drawn with probability `remaining[k] / left` (one
/// uniform integer in `[0, left)` of the placement stream).
fn draw_species(rng: &mut SimRng, remaining: &[u64], left: u64) -> usize {
    let mut draw = rng.0.random_range(0..left);
    for (k, &n) in remaining.iter().enumerate() {
        if draw < n {
            return k;
        }
        draw -= n;
    }
    unreachable!("the draw is below the sum of the remaining counts")
}

/// The world of one repeat, seeded with `seed`: resources for the enabled
/// effects only, and `N_p` green particles placed by random sequential
/// addition, their rows sorted by domain.
pub fn build_world(scene: &ValidScene, seed: u64) -> Result<World, SetupError> {
    let derived = scene.derived();
    let count = scene.particles.total_count();
    let too_many = |fit| SetupError::TooManyParticles {
        requested: count,
        fit,
        placement_radius_um: derived.placement_radius_um,
    };
    if count as u64 > derived.rsa_capacity {
        return Err(too_many(derived.rsa_capacity));
    }
    let mut world = empty_world(scene, count as usize, seed);
    let mut rng = SimRng::seeded(seed);
    let plan = placement_plan(scene, derived);
    let spread = Spread::of(scene);
    fill_world(&mut world, RowOrder::Spatial, |grid, columns| {
        place_particles(&mut rng, grid, columns, &plan, spread)
    })
    .map_err(too_many)?;
    distribute(&mut world, scene);
    Ok(world)
}

/// A world of the scene with particles placed by hand (unit tests, tracers):
/// the same resources as [`build_world`]. Particle `k` of the lists gets id
/// `k`; rows are sorted by domain, keeping the given order within a domain.
/// Fails with the index of the first particle that overlaps another.
pub fn build_world_with(
    scene: &ValidScene,
    positions: &[DVec2],
    states: &[ColourState],
    seed: u64,
) -> Result<World, usize> {
    build_world_with_species(scene, positions, states, &[], seed)
}

/// [`build_world_with`] for a scene of several species, particle `k` of
/// species `species[k]` (empty for one species).
pub fn build_world_with_species(
    scene: &ValidScene,
    positions: &[DVec2],
    states: &[ColourState],
    species: &[u8],
    seed: u64,
) -> Result<World, usize> {
    let mut world = empty_world(scene, positions.len(), seed);
    fill_world(&mut world, RowOrder::Kept, |grid, columns| {
        assert_eq!(
            columns.species.len(),
            species.len(),
            "one species per particle"
        );
        for (k, (&p, &s)) in positions.iter().zip(states).enumerate() {
            if let Some(&kind) = species.get(k) {
                columns.species[k] = Species(kind);
            }
            let kind = species.get(k).map_or(0, |&s| s as usize);
            let placed = (
                &columns.positions[..k],
                &columns.species[..k.min(species.len())],
            );
            if grid.overlaps_placed(placed, p, kind) || !grid.insert(k as u32, p) {
                return Err(k);
            }
            columns.positions[k] = Position(p);
            columns.states[k] = s;
        }
        Ok(())
    })?;
    distribute(&mut world, scene);
    Ok(world)
}

/// In one of several MPI ranks: shares the world's domains out over the
/// ranks ([`Ranks::along_curve`], by the particles each unit holds now). The
/// rank count was checked against the layout before the run.
fn distribute(world: &mut World, scene: &ValidScene) {
    let Some((rank, size)) = crate::engine::domains::ranks::process() else {
        return;
    };
    let mut domains = world.resource_mut::<Domains>();
    let unit = scene.derived().ownership_unit(&domains);
    let weights: Vec<u64> = (0..domains.count())
        .map(|d| domains.rows(d).len() as u64)
        .collect();
    let ranks = Ranks::along_curve(&domains, unit, rank, size, &weights)
        .unwrap_or_else(|e| panic!("checked before the run: {e}"));
    domains.distribute(ranks);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    /// A 40 um bidisperse drop with `small` 0.25 um and `large` 0.5 um discs.
    fn bidisperse(small: u32, large: u32) -> ValidScene {
        let text = format!(
            "Scene(name: \"mix\", droplet: (contact_radius_um: 40.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (species: [(name: \"small\", count: {small}, radius_um: 0.25), (name: \"large\", count: {large}, radius_um: 0.5)]), \
             effects: (diffusion: false, advection: true, capillary_attraction: false), time_step_s: 1e-3, seed: 4)"
        );
        parse_scene(&text, "test").unwrap()
    }

    /// A dilute drop (area fraction 0.14%, so that overlaps hardly bias
    /// where the centres go) starting as `start`.
    fn dilute(start: &str) -> ValidScene {
        let text = format!(
            "Scene(name: \"dilute\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, drying_time_s: 1.0), \
             particles: (count: 2000, radius_um: 0.05, start: {start}), \
             effects: (diffusion: false, advection: true, capillary_attraction: false), time_step_s: 1e-3, seed: 4)"
        );
        parse_scene(&text, "test").unwrap()
    }

    /// The share of the centres in each of `bins` equal annuli of `r <= r_c`,
    /// one row per seed.
    fn radial_shares(scene: &ValidScene, bins: usize, seeds: u64) -> (Vec<Vec<f64>>, f64) {
        let rc = scene.derived().placement_radius_um;
        let shares = (0..seeds)
            .map(|seed| {
                let mut world = build_world(scene, seed).unwrap();
                let rows = placed(&mut world);
                let mut counts = vec![0.0; bins];
                for (_, p, _) in &rows {
                    let bin = ((p.length() / rc) * bins as f64) as usize;
                    counts[bin.min(bins - 1)] += 1.0 / rows.len() as f64;
                }
                counts
            })
            .collect();
        (shares, rc)
    }

    #[test]
    fn a_uniform_volume_start_puts_the_centres_where_the_drop_is_deep() {
        // Density ~ 1 - (r/R)^2 on r <= r_c: the share of annulus [a, b] is
        // F(b) - F(a), F(x) = (x^2/2 - x^4/(4 R^2)) / (r_c^2/2 - r_c^4/(4 R^2)).
        // Each annulus' mean share over 8 seeds must lie within 4 standard
        // errors of the seeds' own spread; the uniform-area start (F(x) =
        // x^2 / r_c^2) must not.
        let r = 60.0;
        let (bins, seeds) = (5, 8);
        let (volume, rc) = radial_shares(&dilute("UniformVolume"), bins, seeds);
        let (area, _) = radial_shares(&dilute("UniformArea"), bins, seeds);
        let f = |x: f64| {
            (x * x / 2.0 - x.powi(4) / (4.0 * r * r)) / (rc * rc / 2.0 - rc.powi(4) / (4.0 * r * r))
        };
        let stats = |rows: &[Vec<f64>], k: usize| {
            let n = rows.len() as f64;
            let mean = rows.iter().map(|s| s[k]).sum::<f64>() / n;
            let var = rows.iter().map(|s| (s[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
            (mean, (var / n).sqrt())
        };
        for k in 0..bins {
            let (a, b) = (
                rc * k as f64 / bins as f64,
                rc * (k + 1) as f64 / bins as f64,
            );
            let want = f(b) - f(a);
            let (mean, se) = stats(&volume, k);
            assert!(
                (mean - want).abs() < 4.0 * se,
                "annulus {k}: {mean} +- {se} vs {want}"
            );
            let (uniform, se_u) = stats(&area, k);
            let uniform_want = (b * b - a * a) / (rc * rc);
            assert!(
                (uniform - uniform_want).abs() < 4.0 * se_u,
                "area {k}: {uniform} vs {uniform_want}"
            );
            if k == 0 || k == bins - 1 {
                // The axis and the rim tell the two apart (they cross between).
                assert!(
                    (uniform - want).abs() > 4.0 * se_u,
                    "annulus {k}: the two starts agree"
                );
            }
        }
    }

    #[test]
    fn the_uniform_area_start_is_the_papers_placement_bit_for_bit() {
        // A scene that does not name its start places as before: the same
        // draws, so the same positions as a scene that says UniformArea.
        let plain = bidisperse(300, 100);
        let mut text = crate::scene::to_ron(&plain);
        assert!(!text.contains("start"), "{text}");
        text = text.replace("particles: (", "particles: (start: UniformArea, ");
        let named = parse_scene(&text, "named").unwrap();
        let (mut a, mut b) = (
            build_world(&plain, 3).unwrap(),
            build_world(&named, 3).unwrap(),
        );
        assert_eq!(placed(&mut a), placed(&mut b));
    }

    /// (id, position, species) of every particle, by id.
    fn placed(world: &mut World) -> Vec<(u32, DVec2, u8)> {
        particle::rows_by_id(world)
            .iter()
            .map(|r| (r.id.0, r.position.0, r.species.0))
            .collect()
    }

    #[test]
    fn mixed_placement_places_each_species_count_in_its_own_disc_without_overlap() {
        let scene = bidisperse(1500, 500);
        let derived = scene.derived();
        let mut world = build_world(&scene, 9).unwrap();
        let rows = placed(&mut world);
        let count = |s: u8| rows.iter().filter(|r| r.2 == s).count();
        assert_eq!((count(0), count(1)), (1500, 500));
        let plan = placement_plan(&scene, derived);
        let radius = [0.25, 0.5];
        for &(id, p, s) in &rows {
            assert!(
                p.length() <= plan[s as usize].1,
                "particle {id} beyond its disc"
            );
        }
        for (a, &(i, p, s)) in rows.iter().enumerate() {
            for &(j, q, t) in &rows[a + 1..] {
                let contact = (radius[s as usize] + radius[t as usize]) * (1.0 - 1e-9);
                assert!((p - q).length() >= contact, "{i} and {j} overlap");
            }
        }
        // The larger discs' disc is the smaller one (R_f falls with r).
        assert!(plan[1].1 < plan[0].1);
    }

    #[test]
    fn the_species_are_drawn_in_proportion_to_the_counts_left() {
        // Drawing by the counts still to place mixes the species along the
        // placement order: among the first half of the ids, the large ones
        // follow the hypergeometric law (mean 250, sd about 9.7 for 500 of
        // 2000 drawn 1000 times); a species placed after the other would put
        // 0 or 500 there.
        let scene = bidisperse(1500, 500);
        let mut early = Vec::new();
        for seed in 0..8 {
            let mut world = build_world(&scene, seed).unwrap();
            let rows = placed(&mut world);
            early.push(rows[..1000].iter().filter(|r| r.2 == 1).count() as f64);
        }
        let sd = (1000.0f64 * 0.25 * 0.75 * (1000.0 / 1999.0)).sqrt();
        for n in &early {
            assert!(
                (n - 250.0).abs() < 5.0 * sd,
                "{n} large ones among the first 1000 ({early:?})"
            );
        }
        let mean = early.iter().sum::<f64>() / early.len() as f64;
        assert!(
            (mean - 250.0).abs() < 4.0 * sd / (early.len() as f64).sqrt(),
            "mean {mean}"
        );
    }
}
