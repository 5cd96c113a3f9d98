//! A run's angular front (MODEL.md "The front's roughness"), kept from
//! sample to sample: the red discs' shares of the sub-cells are added once,
//! as each turns red (a red particle never moves again); at each sample a
//! copy of them takes the loose (yellow and black) discs too, and gives
//! the front. The shares are computed on the run's crew, rows in chunks
//! side by side, a wave of chunks at a time (so that the buffers stay a
//! few megabytes at any size), and put in afterwards on the caller: they
//! are integers, so their sums do not depend on the order or the thread,
//! and the sectors are the bits of the front measured afresh.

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

/// Chunks shared out before their shares are put in: at most 16 x 1024
/// discs' shares held at once (about 1 MB).
const CHUNKS_PER_WAVE: usize = 16;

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
    /// The sub-cells of the red discs so far.
    reds: FrontCells,
    /// A copy of `reds` with the loose discs of the last sample added.
    sample: FrontCells,
    /// Per particle id: whether its disc is in `reds`.
    red_added: Vec<bool>,
    /// Each sector's `r_in` at the last sample, um.
    r_in_um: Vec<f64>,
    /// The shares of a wave's chunks (reused from wave to wave).
    wave: Vec<ChunkShares>,
    /// The area of each disc, um^2.
    disc_um2: f64,
}

impl RunFront {
    /// An empty front of `droplet`'s run: around the drop's centre,
    /// windows one diameter wide from the initial fixing radius inward.
    pub(crate) fn new(droplet: &Droplet) -> Self {
        let rp = droplet.particle_radius_um;
        let sectors = roughness::sector_count(droplet.initial_fixing_radius_um, 2.0 * rp);
        let reds = FrontCells::new(windows(droplet), sectors);
        Self {
            sample: reds.clone(),
            reds,
            red_added: Vec::new(),
            r_in_um: vec![0.0; sectors],
            wave: Vec::new(),
            disc_um2: std::f64::consts::PI * rp * rp,
        }
    }

    /// Each sector's `r_in` of the discs of `particles` that are not
    /// green, um (exact in integers; no sub-cell of a run nears
    /// saturation, as its discs do not overlap in the plane).
    pub(crate) fn measure(&mut self, particles: &Particles, crew: Option<&Crew>) -> &[f64] {
        self.red_added.resize(particles.len(), false);
        self.sample.copy_from(&self.reds);
        let chunks = particles.len().div_ceil(ROWS_PER_CHUNK);
        for first in (0..chunks).step_by(CHUNKS_PER_WAVE) {
            let wave = first..chunks.min(first + CHUNKS_PER_WAVE);
            self.share_wave(particles, wave, crew);
        }
        self.sample.front(&mut self.r_in_um);
        &self.r_in_um
    }

    /// The shares of the chunks `wave` computed on `crew`, then put in:
    /// the new red discs into `reds` and the sample, the loose ones into
    /// the sample.
    fn share_wave(
        &mut self,
        particles: &Particles,
        wave: std::ops::Range<usize>,
        crew: Option<&Crew>,
    ) {
        if self.wave.len() < wave.len() {
            self.wave.resize_with(wave.len(), ChunkShares::default);
        }
        let (cells, red_added, disc_um2) = (&self.reds, &self.red_added, self.disc_um2);
        let buffers = &mut self.wave[..wave.len()];
        // One buffer to each of the wave's chunks.
        map_chunks(
            crew,
            (buffers, &mut [] as &mut [()]),
            1,
            |k, buffer, _| {
                let chunk = wave.start + k;
                let rows =
                    chunk * ROWS_PER_CHUNK..particles.len().min((chunk + 1) * ROWS_PER_CHUNK);
                buffer[0].share(cells, red_added, disc_um2, particles, rows);
            },
            |(), ()| (),
        );
        for chunk in &self.wave[..wave.len()] {
            self.reds.add_shares(&chunk.red);
            self.sample.add_shares(&chunk.red);
            for &id in &chunk.red_ids {
                self.red_added[id as usize] = true;
            }
            self.sample.add_shares(&chunk.loose);
        }
    }

    /// Each sector's `r_in` at the last [`RunFront::measure`], um.
    pub(crate) fn r_in_um(&self) -> &[f64] {
        &self.r_in_um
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
    use crate::analysis::Lcg;
    use crate::model::components::{ParticleId, Position};

    /// A drop of radius 40 um with particles of radius 0.35 um.
    const DROPLET: Droplet = Droplet {
        contact_radius_um: 40.0,
        initial_contact_angle_rad: 0.17,
        drying_time_s: 1.0,
        particle_radius_um: 0.35,
        initial_fixing_radius_um: 39.3,
    };

    /// Rows of a run: ids, positions and states side by side.
    struct Rows {
        ids: Vec<ParticleId>,
        positions: Vec<Position>,
        states: Vec<ColourState>,
    }

    impl Rows {
        /// `rows` green discs in an annulus 25 to 39 um out, ids
        /// shuffled against the rows.
        fn new(rows: u32, rng: &mut Lcg) -> Self {
            let positions = (0..rows)
                .map(|_| {
                    let r = 25.0 + 14.0 * rng.next();
                    Position(DVec2::from_angle(std::f64::consts::TAU * rng.next()) * r)
                })
                .collect();
            Self {
                ids: (0..rows).map(|k| ParticleId((k * 7) % rows)).collect(),
                positions,
                states: vec![ColourState::Green; rows as usize],
            }
        }

        /// Some green discs turn red or loose, the loose ones move, and the
        /// rows are reversed (as a regrouping moves rows, not ids).
        fn evolve(&mut self, rng: &mut Lcg) {
            for (p, s) in self.positions.iter_mut().zip(self.states.iter_mut()) {
                let u = rng.next();
                *s = match *s {
                    ColourState::Green if u < 0.08 => ColourState::Red,
                    ColourState::Green if u < 0.16 => ColourState::Yellow,
                    ColourState::Green if u < 0.2 => ColourState::Black,
                    other => other,
                };
                if matches!(*s, ColourState::Yellow | ColourState::Black) {
                    p.0 += DVec2::new(rng.next() - 0.5, rng.next() - 0.5) * 0.4;
                }
            }
            self.ids.reverse();
            self.positions.reverse();
            self.states.reverse();
        }

        fn particles(&self) -> Particles<'_> {
            Particles {
                ids: &self.ids,
                positions: &self.positions,
                states: &self.states,
                ..Particles::default()
            }
        }

        /// The front of every disc that is not green, measured afresh.
        fn front_afresh(&self) -> Vec<f64> {
            let rp = DROPLET.particle_radius_um;
            let points: Vec<DVec2> = self.positions.iter().map(|p| p.0).collect();
            let mut front = vec![0.0; RunFront::new(&DROPLET).r_in_um().len()];
            roughness::angular_front(
                &points,
                |_| std::f64::consts::PI * rp * rp,
                |i| self.states[i] != ColourState::Green,
                windows(&DROPLET),
                &mut front,
            );
            front
        }
    }

    #[test]
    fn a_front_kept_over_samples_on_a_crew_is_the_front_measured_afresh() {
        // 40 000 rows (40 chunks, three waves); between samples some green
        // discs turn red or loose, the loose ones move and the rows are
        // reordered. Each sample, on one thread and on a crew of two, must
        // give the bits of the front of all non-green discs measured afresh
        // (a red disc added twice or never, a loose one left from the last
        // sample, a chunk's rows dropped, or a red disc known by its row
        // instead of its id, breaks it).
        let mut rng = Lcg(7);
        let mut rows = Rows::new(40_000, &mut rng);
        let crew = Crew::new(2);
        let (mut alone, mut crewed) = (RunFront::new(&DROPLET), RunFront::new(&DROPLET));
        for sample in 0..5 {
            rows.evolve(&mut rng);
            let expected = rows.front_afresh();
            let particles = rows.particles();
            assert_eq!(
                alone.measure(&particles, None),
                &expected[..],
                "sample {sample}"
            );
            let on_crew = crewed.measure(&particles, Some(&crew));
            assert_eq!(on_crew, &expected[..], "sample {sample}");
        }
        let dense = rows.front_afresh().iter().filter(|&&r| r < 39.0).count();
        assert!(dense > 0, "the test's discs give no front");
    }
}
