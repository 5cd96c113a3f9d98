//! The frame readers of our own trajectories for `deposit analyse`: one
//! frame of an extended XYZ file (`pos`, `radius`) or of a GSD file
//! (`particles/position`, `particles/diameter`).

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::DVec2;

use super::{DepositFile, ReadOptions};
use crate::scene::text::sanitize;

/// Longest line of a trajectory read, bytes (a particle line is ~60).
const MAX_XYZ_LINE: u64 = 1 << 16;

/// Most particles a trajectory frame may claim.
const MAX_FRAME_PARTICLES: u64 = 100_000_000;

/// Reads one line of at most [`MAX_XYZ_LINE`] bytes (`None` at the end).
fn next_line(reader: &mut impl BufRead, path: &Path, line: &mut String) -> Result<Option<()>> {
    line.clear();
    let read = reader
        .take(MAX_XYZ_LINE)
        .read_line(line)
        .with_context(|| format!("cannot read {}", path.display()))?;
    if read as u64 >= MAX_XYZ_LINE {
        bail!(
            "{}: a line longer than {MAX_XYZ_LINE} bytes: not an extended XYZ file",
            path.display()
        );
    }
    Ok((read > 0).then_some(()))
}

/// Reads frame `options.frame` (default the last) of an extended XYZ file:
/// the columns `pos` and `radius` of its `Properties`.
pub(super) fn read_xyz(path: &Path, options: &ReadOptions) -> Result<DepositFile> {
    let file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut reader = BufReader::new(file);
    let mut line = String::new();
    let mut frame = 0u64;
    let mut taken: Option<DepositFile> = None;
    while next_line(&mut reader, path, &mut line)?.is_some() {
        if line.trim().is_empty() {
            continue;
        }
        let count = frame_count(path, frame, &line)?;
        next_line(&mut reader, path, &mut line)?
            .with_context(|| format!("{}: frame {frame} ends after its count", path.display()))?;
        let columns = xyz_columns(path, frame, &line)?;
        let wanted = options.frame.is_none_or(|f| f == frame);
        let xyz = XyzFrame {
            path,
            frame,
            count,
            columns,
        };
        let deposit = xyz.read(&mut reader, &mut line, wanted.then_some(options))?;
        if let Some(deposit) = deposit {
            taken = Some(deposit);
            if options.frame.is_some() {
                break;
            }
        }
        frame += 1;
    }
    taken.with_context(|| match options.frame {
        Some(f) => format!("{}: no frame {f} (it has {frame})", path.display()),
        None => format!("{}: no frame in it", path.display()),
    })
}

/// One frame of an extended XYZ file, after its count and comment lines.
struct XyzFrame<'a> {
    path: &'a Path,
    frame: u64,
    /// Particles the frame says it holds.
    count: u64,
    /// The position's and the radius's columns, from the comment line.
    columns: XyzColumns,
}

impl XyzFrame<'_> {
    /// Reads the frame's particle lines: kept (`Some`) when `wanted` gives
    /// the options to read them with, skipped otherwise.
    fn read(
        &self,
        reader: &mut impl BufRead,
        line: &mut String,
        wanted: Option<&ReadOptions>,
    ) -> Result<Option<DepositFile>> {
        let (path, frame, count) = (self.path, self.frame, self.count);
        let capacity = wanted.map_or(0, |_| count.min(1 << 20) as usize);
        let mut deposit = DepositFile {
            path: path.to_path_buf(),
            read_as: format!("extended XYZ, frame {frame}"),
            positions: Vec::with_capacity(capacity),
            radii: Vec::new(),
            species: None,
            lines: Vec::new(),
        };
        for k in 0..count {
            next_line(reader, path, line)?.with_context(|| {
                format!(
                    "{}: frame {frame} ends after {k} of its {count} particles",
                    path.display()
                )
            })?;
            let Some(options) = wanted else {
                continue;
            };
            let (p, r) =
                xyz_particle(line, self.columns, options.radius_um).map_err(
                    |column| match column {
                        Some(c) => anyhow::anyhow!(
                            "{}: frame {frame}, particle {k}: column {c} is not a number",
                            path.display()
                        ),
                        None => {
                            anyhow::anyhow!(
                                "{}: no radius column; give --radius-um",
                                path.display()
                            )
                        }
                    },
                )?;
            deposit.positions.push(p);
            deposit.radii.push(r);
        }
        Ok(wanted.map(|_| deposit))
    }
}

/// The particle count that opens frame `frame` (at most
/// [`MAX_FRAME_PARTICLES`]).
fn frame_count(path: &Path, frame: u64, line: &str) -> Result<u64> {
    line.trim()
        .parse()
        .ok()
        .filter(|n| *n <= MAX_FRAME_PARTICLES)
        .with_context(|| {
            format!(
                "{}: frame {frame}: `{}` is not a particle count",
                path.display(),
                sanitize(line.trim(), 40)
            )
        })
}

/// One particle line of an extended XYZ frame: its position (columns `pos`
/// and `pos + 1`) and radius (column `radius`, or `radius_um` without one).
/// The error names the column that is not a number, or none when there is
/// no radius at all.
fn xyz_particle(
    line: &str,
    columns: XyzColumns,
    radius_um: Option<f64>,
) -> std::result::Result<(DVec2, f64), Option<usize>> {
    let XyzColumns { pos, radius } = columns;
    let words: Vec<&str> = line.split_whitespace().collect();
    let number = |c: usize| {
        words
            .get(c)
            .and_then(|w| w.parse::<f64>().ok())
            .ok_or(Some(c))
    };
    let position = DVec2::new(number(pos)?, number(pos + 1)?);
    let r = match (radius, radius_um) {
        (Some(c), _) => number(c)?,
        (None, Some(r)) => r,
        (None, None) => return Err(None),
    };
    Ok((position, r))
}

/// Where a particle line of an extended XYZ frame holds its numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct XyzColumns {
    /// The word column of `pos` (x; y follows).
    pos: usize,
    /// The word column of `radius`, if the frame has one.
    radius: Option<usize>,
}

/// The word columns of `pos` and `radius` in an extended XYZ comment line.
fn xyz_columns(path: &Path, frame: u64, comment: &str) -> Result<XyzColumns> {
    let properties = comment
        .split_whitespace()
        .find_map(|w| w.strip_prefix("Properties="))
        .with_context(|| {
            format!(
                "{}: frame {frame} has no Properties= in its comment line",
                path.display()
            )
        })?;
    let parts: Vec<&str> = properties.split(':').collect();
    let (mut column, mut pos, mut radius) = (0usize, None, None);
    for spec in parts.chunks(3) {
        let [name, _, width] = spec else {
            bail!(
                "{}: frame {frame}: Properties={} is malformed",
                path.display(),
                sanitize(properties, 80)
            );
        };
        match *name {
            "pos" => pos = Some(column),
            "radius" => radius = Some(column),
            _ => {}
        }
        column += width
            .parse::<usize>()
            .ok()
            .filter(|w| *w <= 64)
            .with_context(|| {
                format!(
                    "{}: frame {frame}: Properties={} is malformed",
                    path.display(),
                    sanitize(properties, 80)
                )
            })?;
    }
    let pos =
        pos.with_context(|| format!("{}: frame {frame}: no pos in Properties", path.display()))?;
    Ok(XyzColumns { pos, radius })
}

/// Reads frame `options.frame` (default the last) of a GSD (HOOMD) file:
/// `particles/position` and `particles/diameter` (from frame 0 when the
/// frame has none, as GSD readers do; radius 0.5 when none has, unless
/// `--radius-um`).
pub(super) fn read_gsd(path: &Path, options: &ReadOptions) -> Result<DepositFile> {
    use hoomd_gsd::file_layer::{GsdFile, Mode};
    crate::io::trajectory::check_gsd_file(path)?;
    let gsd = GsdFile::open(path, Mode::Read)
        .map_err(|e| anyhow::anyhow!("{}: not a readable GSD file: {e}", path.display()))?;
    let frames = gsd.n_frames();
    if frames == 0 {
        bail!("{}: the GSD file has no frame", path.display());
    }
    let frame = options.frame.unwrap_or(frames - 1);
    if frame >= frames {
        bail!("{}: no frame {frame} (it has {frames})", path.display());
    }
    let bad = |e: &dyn std::fmt::Display| anyhow::anyhow!("{}: frame {frame}: {e}", path.display());
    let positions: Vec<DVec2> = gsd
        .iter_arrays::<f32, 3>(frame, "particles/position")
        .map_err(|e| bad(&e))?
        .map(|p| DVec2::new(p[0] as f64, p[1] as f64))
        .collect();
    let diameters: Option<Vec<f64>> = [frame, 0].iter().find_map(|&f| {
        gsd.iter_scalars::<f32>(f, "particles/diameter")
            .ok()
            .map(|d| d.map(|v| v as f64).collect())
    });
    let radii = match (options.radius_um, diameters) {
        (Some(r), _) => vec![r; positions.len()],
        (None, Some(d)) if d.len() == positions.len() => d.iter().map(|d| d / 2.0).collect(),
        (None, Some(d)) => bail!(
            "{}: frame {frame}: {} diameters for {} positions",
            path.display(),
            d.len(),
            positions.len()
        ),
        (None, None) => vec![0.5; positions.len()],
    };
    Ok(DepositFile {
        path: path.to_path_buf(),
        read_as: format!("GSD, frame {frame} of {frames}"),
        positions,
        radii,
        species: None,
        lines: Vec::new(),
    })
}
