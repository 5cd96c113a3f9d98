//! A run's angular front (MODEL.md "The front's roughness"), kept from
//! sample to sample: the red discs' shares of the sub-cells are added once,
//! as each turns red (a red particle never moves again); the loose
//! (yellow and black) discs' shares are added for the sample and taken
//! away after it. The shares are computed on the run's crew, rows in
//! chunks side by side, and put in afterwards on the caller: they are
//! integers, so their sums do not depend on the order or the thread, and
//! the sectors are the bits of the front measured afresh.

use crate::analysis::radial;
use crate::analysis::roughness::{self, DiscShares, FrontCells};
use crate::engine::parallel::{Crew, map_chunks};
use crate::model::components::ColourState;
use crate::model::resources::Droplet;
use crate::sim::Particles;

/// Rows whose discs one thread shares out at a time: a few hundred
/// microseconds of work at the paper's loose fraction, so that a sample of
/// the paper's 9000 rows is split in 9 and the crew's hand-over (a few
/// microseconds a chunk) costs little beside it.
const ROWS_PER_CHUNK: usize = 1024;

/// The shares of one chunk of rows.
#[derive(Debug, Default)]
struct ChunkShares {
    /// The discs that turned red since the last sample.
    red: DiscShares,
    /// Their ids, in the order of `red`.
    red_ids: Vec<u32>,
    /// The yellow and black discs.
    loose: DiscShares,
}

/// The sub-cells of a run's angular front and the buffers of its samples.
#[derive(Debug)]
pub(crate) struct RunFront {
    /// The sub-cells holding the red discs so far (and, during a sample,
    /// the loose ones).
    cells: FrontCells,
    /// Per particle id: whether its disc is in `cells` for good.
    red_added: Vec<bool>,
    /// The sectors' `r_in` of the last sample, um.
    sectors: Vec<f64>,
    /// Per chunk of rows, its shares (reused from sample to sample).
    chunks: Vec<ChunkShares>,
    /// The area of each disc, um^2.
    disc_um2: f64,
}

impl RunFront {
    /// An empty front of `droplet`'s run: around the drop's centre,
    /// windows one diameter wide from the initial fixing radius inward.
    pub(crate) fn new(droplet: &Droplet) -> Self {
        let rp = droplet.particle_radius_um;
        let sectors = roughness::sector_count(droplet.initial_fixing_radius_um, 2.0 * rp);
        Self {
            cells: FrontCells::new(windows(droplet), sectors),
            red_added: Vec::new(),
            sectors: vec![0.0; sectors],
            chunks: Vec::new(),
            disc_um2: std::f64::consts::PI * rp * rp,
        }
    }

    /// The sectors' `r_in` of the discs of `particles` that are not green
    /// (exact in integers; no sub-cell of a run nears saturation, as its
    /// discs do not overlap in the plane).
    pub(crate) fn measure(&mut self, particles: &Particles, crew: Option<&Crew>) -> &[f64] {
        self.red_added.resize(particles.len(), false);
        let chunks = particles.len().div_ceil(ROWS_PER_CHUNK);
        if self.chunks.len() < chunks {
            self.chunks.resize_with(chunks, ChunkShares::default);
        }
        let (cells, red_added, disc_um2) = (&self.cells, &self.red_added, self.disc_um2);
        map_chunks(
            crew,
            (&mut self.chunks[..chunks], &mut [] as &mut [()]),
            1,
            |k, chunk, _| {
                let rows = k * ROWS_PER_CHUNK..particles.len().min((k + 1) * ROWS_PER_CHUNK);
                chunk[0].share(cells, red_added, disc_um2, particles, rows);
            },
            |(), ()| (),
        );
        for chunk in &self.chunks[..chunks] {
            self.cells.add_shares(&chunk.red);
            for &id in &chunk.red_ids {
                self.red_added[id as usize] = true;
            }
            self.cells.add_shares(&chunk.loose);
        }
        self.cells.front(&mut self.sectors);
        for chunk in &self.chunks[..chunks] {
            self.cells.remove_shares(&chunk.loose);
        }
        &self.sectors
    }

    /// The sectors' `r_in` of the last [`RunFront::measure`], um.
    pub(crate) fn sectors(&self) -> &[f64] {
        &self.sectors
    }
}

impl ChunkShares {
    /// The shares of the discs of `rows` that turned red since the last
    /// sample and of the loose ones.
    fn share(
        &mut self,
        cells: &FrontCells,
        red_added: &[bool],
        disc_um2: f64,
        particles: &Particles,
        rows: std::ops::Range<usize>,
    ) {
        self.red.clear();
        self.red_ids.clear();
        self.loose.clear();
        for row in rows {
            let (id, p) = (particles.ids[row].0, particles.positions[row].0);
            match particles.states[row] {
                ColourState::Red if !red_added[id as usize] => {
                    cells.shares(p, disc_um2, &mut self.red);
                    self.red_ids.push(id);
                }
                ColourState::Yellow | ColourState::Black => {
                    cells.shares(p, disc_um2, &mut self.loose)
                }
                _ => {}
            }
        }
    }
}

/// Where a run reads its angular front: around the drop's centre, windows
/// one diameter wide from the initial fixing radius inward.
pub(crate) fn windows(droplet: &Droplet) -> roughness::FrontWindows {
    roughness::FrontWindows {
        centre: glam::DVec2::ZERO,
        outer_um: droplet.initial_fixing_radius_um,
        width_um: 2.0 * droplet.particle_radius_um,
        threshold: radial::FRONT_AREA_FRACTION,
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::model::components::{ParticleId, Position};

    /// A drop of radius 40 um with particles of radius 0.35 um.
    const DROPLET: Droplet = Droplet {
        contact_radius_um: 40.0,
        initial_contact_angle_rad: 0.17,
        drying_time_s: 1.0,
        particle_radius_um: 0.35,
        initial_fixing_radius_um: 39.3,
    };

    /// The front of every disc of `states` that is not green, measured
    /// afresh.
    fn afresh(positions: &[Position], states: &[ColourState]) -> Vec<f64> {
        let rp = DROPLET.particle_radius_um;
        let points: Vec<DVec2> = positions.iter().map(|p| p.0).collect();
        let mut front = vec![0.0; RunFront::new(&DROPLET).sectors().len()];
        roughness::angular_front(
            &points,
            |_| std::f64::consts::PI * rp * rp,
            |i| states[i] != ColourState::Green,
            windows(&DROPLET),
            &mut front,
        );
        front
    }

    #[test]
    fn a_front_kept_over_samples_on_a_crew_is_the_front_measured_afresh() {
        // 3000 rows (three chunks) in an annulus, ids shuffled against the
        // rows; between samples some green discs turn red or loose and the
        // loose ones move. Each sample, on one thread and on a crew of two,
        // must give the bits of the front of all non-green discs measured
        // afresh (a red disc added twice or never, a loose one left in, or
        // a chunk's rows dropped, breaks it).
        let rows = 3000;
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let ids: Vec<ParticleId> = (0..rows as u32)
            .map(|k| ParticleId((k * 7) % rows as u32))
            .collect();
        let mut positions: Vec<Position> = (0..rows)
            .map(|_| {
                let r = 25.0 + 14.0 * next();
                Position(DVec2::from_angle(std::f64::consts::TAU * next()) * r)
            })
            .collect();
        let mut states = vec![ColourState::Green; rows];
        let crew = Crew::new(2);
        let (mut alone, mut crewed) = (RunFront::new(&DROPLET), RunFront::new(&DROPLET));
        for sample in 0..6 {
            for (p, s) in positions.iter_mut().zip(states.iter_mut()) {
                let u = next();
                *s = match *s {
                    ColourState::Green if u < 0.08 => ColourState::Red,
                    ColourState::Green if u < 0.16 => ColourState::Yellow,
                    ColourState::Green if u < 0.2 => ColourState::Black,
                    other => other,
                };
                if matches!(*s, ColourState::Yellow | ColourState::Black) {
                    p.0 += DVec2::new(next() - 0.5, next() - 0.5) * 0.4;
                }
            }
            let particles = Particles {
                ids: &ids,
                positions: &positions,
                states: &states,
                ..Particles::default()
            };
            let expected = afresh(&positions, &states);
            assert_eq!(
                alone.measure(&particles, None),
                &expected[..],
                "sample {sample}"
            );
            assert_eq!(
                crewed.measure(&particles, Some(&crew)),
                &expected[..],
                "sample {sample}"
            );
        }
        let dense = afresh(&positions, &states)
            .iter()
            .filter(|&&r| r < 39.0)
            .count();
        assert!(dense > 0, "the test's discs give no front");
    }
}
