//! Trajectory output, streamed frame by frame (nothing held in memory), in the
//! two formats the soft-matter toolchain reads natively:
//!
//! * extended XYZ (`trajectory-<k>.xyz`, OVITO, ASE): per frame the particle
//!   count, then a comment line with `Lattice=`, `Origin=`, `Properties=`,
//!   `Time=` (s) and `Step=` (tick); per particle `x y z` in um (z = 0), the
//!   state as an integer (`state`: 0 green, 1 yellow, 2 black, 3 red) and by
//!   name (`state_name`). There is no `species` column: ASE accepts only
//!   chemical symbols there, so the state's name has a column of its own;
//! * GSD with the HOOMD schema (`trajectory-<k>.gsd`, OVITO, freud, the `gsd`
//!   Python package), written with the `hoomd-gsd` crate:
//!   `configuration/dimensions = 2`, a square box enclosing the droplet with
//!   margin, `particles/typeid` = state with `particles/types` named,
//!   `particles/diameter = 2 r_p`, and logged `log/time_s` and per particle
//!   `log/particles/capture_tick` (the tick it turned red; -1 while it has not).
//!
//! Frames are written after ticks 0, K, 2K, ... and after the last tick.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};
use glam::DVec2;
use hoomd_gsd::hoomd::{Dimensions, HoomdGsdFile};

use crate::model::components::{ColourState, ParticleId, Position};
use crate::scene::{TrajectoryFormat, TrajectorySpec};

/// Open trajectory files of one repeat.
pub struct TrajectoryWriter {
    xyz: Option<BufWriter<File>>,
    gsd: Option<HoomdGsdFile>,
    box_side_um: f64,
    diameter_um: f64,
    every_ticks: u64,
    total_ticks: u64,
    /// The frame in particle-id order (reused).
    frame: Frame,
}

/// One frame's columns in particle-id order.
#[derive(Default)]
struct Frame {
    positions: Vec<DVec2>,
    states: Vec<ColourState>,
    capture_ticks: Vec<u32>,
}

impl Frame {
    /// Scatters rows into id order.
    fn fill(
        &mut self,
        ids: &[ParticleId],
        positions: &[Position],
        states: &[ColourState],
        capture: &[u32],
    ) {
        let n = ids.len();
        self.positions.resize(n, DVec2::ZERO);
        self.states.resize(n, ColourState::Green);
        self.capture_ticks.resize(n, u32::MAX);
        for (row, id) in ids.iter().enumerate() {
            let k = id.0 as usize;
            self.positions[k] = positions[row].0;
            self.states[k] = states[row];
            self.capture_ticks[k] = capture[row];
        }
    }
}

impl TrajectoryWriter {
    /// Creates the files of repeat `repeat` in `dir`.
    pub fn create(
        dir: &Path,
        repeat: u32,
        spec: &TrajectorySpec,
        contact_radius_um: f64,
        particle_radius_um: f64,
        total_ticks: u64,
    ) -> Result<Self> {
        let xyz = if spec.formats.contains(&TrajectoryFormat::Xyz) {
            let path = dir.join(format!("trajectory-{repeat}.xyz"));
            Some(BufWriter::new(File::create(&path).with_context(|| {
                format!("cannot create {}", path.display())
            })?))
        } else {
            None
        };
        let gsd = if spec.formats.contains(&TrajectoryFormat::Gsd) {
            let path = dir.join(format!("trajectory-{repeat}.gsd"));
            Some(
                HoomdGsdFile::create(&path)
                    .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?,
            )
        } else {
            None
        };
        Ok(Self {
            xyz,
            gsd,
            box_side_um: 2.2 * contact_radius_um,
            diameter_um: 2.0 * particle_radius_um,
            every_ticks: spec.every_ticks,
            total_ticks,
            frame: Frame::default(),
        })
    }

    /// Whether a frame is due after `tick`.
    pub fn due(&self, tick: u64) -> bool {
        tick.is_multiple_of(self.every_ticks) || tick == self.total_ticks
    }

    /// Appends one frame of the particle columns (rows in any order: the frame
    /// lists the particles by id), with each row's capture tick.
    pub fn write_frame(
        &mut self,
        tick: u64,
        time_s: f64,
        (ids, positions, states): (&[ParticleId], &[Position], &[ColourState]),
        capture_by_row: &[u32],
    ) -> Result<()> {
        let mut frame = std::mem::take(&mut self.frame);
        frame.fill(ids, positions, states, capture_by_row);
        let written = self.write_ordered(tick, time_s, &frame);
        self.frame = frame;
        written
    }

    /// Appends one frame already in id order.
    fn write_ordered(&mut self, tick: u64, time_s: f64, frame: &Frame) -> Result<()> {
        let (positions, states, capture_ticks) =
            (&frame.positions, &frame.states, &frame.capture_ticks);
        let l = self.box_side_um;
        if let Some(out) = &mut self.xyz {
            writeln!(out, "{}", positions.len())?;
            writeln!(
                out,
                "Lattice=\"{l} 0.0 0.0 0.0 {l} 0.0 0.0 0.0 1.0\" Origin=\"{} {} -0.5\" \
                 Properties=pos:R:3:state:I:1:state_name:S:1 Time={time_s:?} Step={tick} pbc=\"F F F\"",
                -l / 2.0,
                -l / 2.0
            )?;
            for (p, s) in positions.iter().zip(states) {
                writeln!(out, "{} {} 0 {} {}", p.x, p.y, *s as u8, s.name())?;
            }
        }
        if let Some(gsd) = &mut self.gsd {
            let gsd_error = |e: hoomd_gsd::hoomd::AppendError| {
                anyhow::anyhow!("writing the GSD frame of tick {tick}: {e}")
            };
            gsd.append_frame(tick)
                .map_err(|e| anyhow::anyhow!("writing the GSD frame of tick {tick}: {e}"))?
                .configuration_dimensions(Dimensions::Two)
                .map_err(gsd_error)?
                .configuration_box([l, l, 0.0, 0.0, 0.0, 0.0])
                .map_err(gsd_error)?
                .particles_position(positions.iter().map(|p| [p.x, p.y, 0.0].into()))
                .map_err(gsd_error)?
                .particles_type_id(states.iter().map(|s| *s as u32))
                .map_err(gsd_error)?
                .particles_types(ColourState::ALL.iter().map(|s| s.name()))
                .map_err(gsd_error)?
                .particles_diameter(std::iter::repeat_n(self.diameter_um, positions.len()))
                .map_err(gsd_error)?
                .log_scalar("time_s", time_s)
                .map_err(gsd_error)?
                .log_scalars(
                    "particles/capture_tick",
                    capture_ticks
                        .iter()
                        .map(|&t| if t == u32::MAX { -1i64 } else { t as i64 }),
                )
                .map_err(gsd_error)?
                .end()
                .map_err(gsd_error)?;
        }
        Ok(())
    }

    /// Flushes and closes the files.
    pub fn finish(self) -> Result<()> {
        if let Some(mut out) = self.xyz {
            out.flush()?;
        }
        if let Some(mut gsd) = self.gsd {
            gsd.sync_all()
                .map_err(|e| anyhow::anyhow!("closing the GSD file: {e}"))?;
        }
        Ok(())
    }
}
