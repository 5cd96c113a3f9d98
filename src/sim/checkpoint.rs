//! The state a checkpoint holds: everything a repeat in progress needs to go
//! on exactly as if it had never stopped (MODEL.md "Checkpoints"); the files
//! it is written to, and those of the repeats already finished, are
//! `run::checkpoint_files`.
//!
//! A run folder being written (`.<name>.partial-<pid>`) holds a
//! `checkpoint/` folder with:
//! * `scene.ron`, the scene as run, and `target`, the folder the outputs go to;
//! * `repeat-<k>.done`, each finished repeat's outputs, written as it finishes;
//! * `repeat-<k>.state`, the latest checkpoint of each repeat in progress.
//!
//! A state is the tick, every particle row (id, position, state; the sweep
//! order is the row order), the domains' row layout, the clearance
//! certificates, the position of every random stream (see
//! [`crate::model::stream`]), the resources that carry over between ticks,
//! the sampler's samples so far and the trajectory files' lengths. Floats are
//! stored bit for bit (postcard writes an `f64` as its 8 bytes), so a resumed
//! run gives the same bytes as an uninterrupted one. Each file starts with a
//! magic line, a format number and a fingerprint of the scene, and is written
//! to a temporary name, synced, then renamed: a crash leaves the previous
//! checkpoint whole.

use bevy_ecs::prelude::{Resource, World};
use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::analysis::observables::FrontSample;
use crate::analysis::repeat::Snapshot;
use crate::engine::clearance::Clearances;
use crate::engine::domains::Domains;
use crate::engine::grid::CellGrid;
use crate::io::trajectory::TrajectoryMark;
use crate::model::components::{CaptureTick, ParticleId, Species};
use crate::model::lubrication::VerticalStream;
use crate::model::particle::{self, ParticleRow};
use crate::model::resources::{Clock, DomainStreams, FixingRadius, NumericsCounters, TickActivity};
use crate::model::stream::RandomStream;
use crate::scene::{Scene, to_ron};
use crate::sim::Simulation;

/// First bytes of every checkpoint file.
pub(crate) const MAGIC: &[u8] = b"deposit checkpoint\n";

/// Bumped whenever the layout of a checkpoint changes.
pub(crate) const FORMAT: u32 = 8;

/// The world of a repeat between two ticks.
#[derive(Serialize, Deserialize)]
pub(crate) struct WorldState {
    tick: u64,
    /// Every particle's row, in row order.
    rows: Vec<ParticleRow>,
    /// Whether the rows carry capture ticks (a run with a trajectory).
    records_captures: bool,
    row_starts: Vec<u32>,
    renumber_due: bool,
    clearances: Option<Clearances>,
    streams: Option<Vec<Vec<u64>>>,
    /// The vertical's stream (a scene with a `vertical` section).
    vertical_stream: Option<Vec<u64>>,
    fixing: FixingRadius,
    counters: NumericsCounters,
    activity: TickActivity,
}

/// The sampler's samples so far.
#[derive(Serialize, Deserialize)]
pub(crate) struct SamplerState {
    pub profiles: Vec<Vec<f64>>,
    pub front: Vec<FrontSample>,
    pub angular_front: Vec<Vec<f32>>,
    pub next_front: usize,
    pub snapshots: Vec<Snapshot>,
    pub animation: Vec<Snapshot>,
}

/// A repeat in progress.
#[derive(Serialize, Deserialize)]
pub(crate) struct RepeatState {
    pub repeat: u32,
    pub seed: u64,
    /// Wall-clock seconds spent on this repeat before the checkpoint.
    pub wall_s: f64,
    pub world: WorldState,
    pub sampler: SamplerState,
    pub trajectory: TrajectoryMark,
}

impl WorldState {
    /// The state of `sim`'s world after its last tick.
    pub(crate) fn capture(sim: &mut Simulation) -> Self {
        let tick = sim.tick();
        let particles = sim.particles();
        let rows = (0..particles.len()).map(|k| particles.row(k)).collect();
        let records_captures = !particles.capture.is_empty();
        let world = sim.world();
        let (row_starts, renumber_due) = world.resource::<Domains>().row_layout();
        Self {
            tick,
            rows,
            records_captures,
            row_starts: row_starts.to_vec(),
            renumber_due,
            clearances: world.get_resource::<Clearances>().cloned(),
            streams: world
                .get_resource::<DomainStreams>()
                .map(|s| s.0.iter().map(RandomStream::save).collect()),
            vertical_stream: world.get_resource::<VerticalStream>().map(|s| s.0.save()),
            fixing: *world.resource::<FixingRadius>(),
            counters: *world.resource::<NumericsCounters>(),
            activity: *world.resource::<TickActivity>(),
        }
    }

    /// Puts this state into `sim`, a freshly built world of the same scene
    /// and repeat. Errors say what does not fit (a checkpoint of another
    /// scene, or a damaged file).
    pub(crate) fn restore(self, sim: &mut Simulation) -> Result<(), String> {
        let world = sim.world_mut();
        let count = self.rows.len();
        let resident = world.query::<&ParticleId>().iter(world).len();
        if resident != count {
            return Err(format!(
                "it holds {count} particle rows, the scene has {resident}"
            ));
        }
        write_rows(world, &self.rows, self.records_captures)?;
        let positions: Vec<DVec2> = self.rows.iter().map(|r| r.position.0).collect();
        rebuild_grid(world, &self.rows)?;
        world
            .resource_mut::<Domains>()
            .restore_row_layout(&self.row_starts, self.renumber_due, &positions)
            .map_err(|e| e.to_string())?;
        restore_optional(world, self.clearances, "clearance certificates")?;
        let vertical = match self.vertical_stream {
            Some(words) => Some(VerticalStream(
                RandomStream::restore(&words).ok_or("the vertical random stream is damaged")?,
            )),
            None => None,
        };
        restore_optional(world, vertical, "vertical random stream")?;
        let streams = match self.streams {
            Some(saved) => Some(DomainStreams(
                saved
                    .iter()
                    .map(|words| RandomStream::restore(words))
                    .collect::<Option<Vec<_>>>()
                    .ok_or("a random stream is damaged")?,
            )),
            None => None,
        };
        restore_optional(world, streams, "random streams")?;
        *world.resource_mut::<FixingRadius>() = self.fixing;
        *world.resource_mut::<NumericsCounters>() = self.counters;
        *world.resource_mut::<TickActivity>() = self.activity;
        world.resource_mut::<Clock>().tick = self.tick;
        Ok(())
    }
}

/// What a checkpoint over MPI ranks takes from the rank that ran each
/// domain: the domain's random stream and its rows' certificates, which
/// only that rank's tasks advance. Everything else of the world is the same
/// on every rank (the phase exchanges and the merged records keep it so).
#[derive(Serialize, Deserialize, Default)]
struct RankShare {
    /// The streams of the rank's domains, in domain order.
    streams: Vec<Vec<u64>>,
    /// The certificates of their rows, domain by domain, in row order.
    certificates: Vec<(f64, u32)>,
}

/// The domains rank `rank` runs, in order (every domain in one process).
fn domains_of(domains: &Domains, rank: usize) -> impl Iterator<Item = usize> + '_ {
    (0..domains.count()).filter(move |&d| domains.ranks().is_none_or(|r| r.owner(d) == rank))
}

impl WorldState {
    /// This rank's share of a checkpoint over MPI ranks (its domains'
    /// streams and certificates), for rank 0 to merge with
    /// [`Self::take_shares`].
    pub(crate) fn rank_share(sim: &mut Simulation) -> Vec<u8> {
        let world = sim.world();
        let domains = world.resource::<Domains>();
        let rank = domains.ranks().map_or(0, |r| r.rank());
        let mut share = RankShare::default();
        for d in domains_of(domains, rank) {
            if let Some(s) = world.get_resource::<DomainStreams>() {
                share.streams.push(s.0[d].save());
            }
            if let Some(c) = world.get_resource::<Clearances>() {
                share
                    .certificates
                    .extend(domains.rows(d).map(|row| c.certificate(row)));
            }
        }
        postcard::to_stdvec(&share).expect("a share encodes")
    }

    /// Puts each rank's share (`shares[r]` from rank `r`, as
    /// [`Self::rank_share`] made it) into this capture: the streams and
    /// certificates of each domain as the rank that ran it holds them, so
    /// that the checkpoint is the one a single process would write.
    pub(crate) fn take_shares(
        &mut self,
        sim: &mut Simulation,
        shares: &[Vec<u8>],
    ) -> Result<(), String> {
        let domains = sim.world().resource::<Domains>();
        for (rank, bytes) in shares.iter().enumerate() {
            let share: RankShare =
                postcard::from_bytes(bytes).map_err(|e| format!("rank {rank}'s share: {e}"))?;
            let short = || format!("rank {rank}'s share is short");
            let mut streams = share.streams.into_iter();
            let mut certificates = share.certificates.into_iter();
            for d in domains_of(domains, rank) {
                if let Some(saved) = self.streams.as_mut() {
                    saved[d] = streams.next().ok_or_else(short)?;
                }
                if let Some(c) = self.clearances.as_mut() {
                    for row in domains.rows(d) {
                        let certificate = certificates.next().ok_or_else(short)?;
                        c.set_certificate(row, certificate);
                    }
                }
            }
        }
        Ok(())
    }
}

/// Writes the saved rows into the world's rows, in order. A particle's
/// species was fixed at placement, which the fresh world of the same seed
/// repeated: a saved row of another species is another scene's.
fn write_rows(
    world: &mut World,
    rows: &[ParticleRow],
    records_captures: bool,
) -> Result<(), String> {
    let mut seen = vec![false; rows.len()];
    for row in rows {
        let id = row.id.0;
        match seen.get_mut(id as usize) {
            Some(s) if !*s => *s = true,
            _ => return Err(format!("particle id {id} is out of range or repeated")),
        }
    }
    let placed: Vec<Species> = particle::rows_by_id(world)
        .iter()
        .map(|r| r.species)
        .collect();
    if let Some(r) = rows.iter().find(|r| r.species != placed[r.id.0 as usize]) {
        return Err(format!(
            "particle {} is of species {}, the scene placed species {}",
            r.id.0, r.species.0, placed[r.id.0 as usize].0
        ));
    }
    particle::write(world, |mut columns| {
        let free = rows.iter().all(|r| r.capture == CaptureTick::FREE);
        let world_records = !columns.capture.is_empty();
        if records_captures != world_records || (!records_captures && !free) {
            return Err("its capture ticks do not match the scene's outputs".to_string());
        }
        for (k, row) in rows.iter().enumerate() {
            columns.set_row(k, *row);
        }
        Ok(())
    })
}

/// Refills the cell grid from the rows' positions (but for the rows
/// aloft, which passing over keeps out of it).
fn rebuild_grid(world: &mut World, rows: &[ParticleRow]) -> Result<(), String> {
    let mut grid = world.resource_mut::<CellGrid>();
    grid.clear();
    for (row, r) in rows.iter().enumerate() {
        let p = r.position.0;
        if !p.is_finite() {
            return Err(format!("row {row} at {p} does not fit the grid"));
        }
        if !r.height.aloft && !grid.insert(row as u32, p) {
            return Err(format!("row {row} at {p} does not fit the grid"));
        }
    }
    Ok(())
}

/// Replaces resource `R` when the checkpoint has it; the world and the
/// checkpoint must agree on whether it exists.
fn restore_optional<R: Resource>(
    world: &mut World,
    saved: Option<R>,
    what: &str,
) -> Result<(), String> {
    match (saved, world.contains_resource::<R>()) {
        (Some(value), true) => {
            world.insert_resource(value);
            Ok(())
        }
        (None, false) => Ok(()),
        _ => Err(format!("its {what} do not match the scene's effects")),
    }
}

/// A number that changes whenever the scene (or this program's version)
/// does: a checkpoint is only resumed with the scene it was made with.
/// FNV-1a over the scene's canonical RON text.
pub fn fingerprint(scene: &Scene) -> u64 {
    let text = format!("{}\n{}", env!("CARGO_PKG_VERSION"), to_ron(scene));
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |hash, byte| {
        (hash ^ byte as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A state of a run of nine domains after 20 ticks, and a fresh
    /// simulation of the same scene to restore it into.
    fn state_and_fresh() -> (WorldState, Simulation) {
        let text = "Scene(name: \"resume\", droplet: (contact_radius_um: 60.0, contact_angle_deg: 10.0, \
             drying_time_s: 1.0), particles: (count: 3000, radius_um: 0.35), \
             effects: (diffusion: false, advection: true, capillary_attraction: false), time_step_s: 1e-4, seed: 3)";
        let scene = crate::scene::parse_scene(text, "resume test").unwrap();
        let mut sim = Simulation::new(&scene, 3).unwrap();
        sim.step_to(20);
        let state = WorldState::capture(&mut sim);
        (state, Simulation::new(&scene, 3).unwrap())
    }

    #[test]
    fn a_checkpoint_whose_rows_are_not_grouped_is_refused_by_name() {
        let (state, mut fresh) = state_and_fresh();
        assert!(state.row_starts.len() > 2 && !state.renumber_due);
        let mut shifted = WorldState::capture(&mut fresh);
        // The saved rows with every domain's rows shifted by 60.
        let count = state.rows.len() as u32;
        let last = state.row_starts.len() - 1;
        shifted.rows = state.rows.clone();
        shifted.row_starts = state.row_starts.clone();
        for start in &mut shifted.row_starts[1..last] {
            *start = (*start + 60).min(count);
        }
        shifted.renumber_due = false;
        let error = shifted.restore(&mut fresh).unwrap_err();
        assert!(error.contains("fails the domain grouping check"), "{error}");
        assert!(state.restore(&mut fresh).is_ok());
    }
}
