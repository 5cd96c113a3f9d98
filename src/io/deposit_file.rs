//! Reading a deposit from a file as experiments and simulations have them
//! (`deposit analyse`): particle centres and radii, in micrometres.
//!
//! * **Delimited text** (CSV, or TSV when the header holds a tab): a header
//!   naming `x_um, y_um` (um), or trackpy's `x, y` (pixels: give the scale
//!   with `--pixel-um`), as `DataFrame.to_csv` writes it (an unnamed index
//!   column first, `y` before `x`, `mass, size, ...`, an optional `frame`,
//!   choose one with `--frame`). `radius_um` gives each disc's radius,
//!   otherwise `--radius-um` must; `species` is kept. `#` comment lines, a
//!   byte-order mark, RFC 4180 quoting and blank lines are taken.
//! * **Our trajectories**: a frame (`--frame K`, default the last) of an
//!   extended XYZ (`.xyz`: `pos`, `radius`) or GSD (`.gsd`:
//!   `particles/position`, `particles/diameter`) file.
//!
//! Every value must be a finite number, coordinates within 1e9 um, radii
//! between 1e-6 and 1e6 um and within a factor 10 of each other (as a
//! scene's species). Files are read only when they are regular files, text
//! files only up to 1 GiB, and any text quoted in a message is escaped and
//! cut short.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec2;

use crate::scene::text::sanitize;

/// Largest text file read, bytes (about thirty million particles).
pub const MAX_TEXT_BYTES: u64 = 1 << 30;

/// Largest coordinate magnitude, um (a kilometre).
pub const MAX_COORDINATE_UM: f64 = 1e9;

/// Radii outside `[MIN_RADIUS_UM, MAX_RADIUS_UM]` are refused.
pub const MIN_RADIUS_UM: f64 = 1e-6;
/// See [`MIN_RADIUS_UM`].
pub const MAX_RADIUS_UM: f64 = 1e6;

/// Largest ratio of the largest radius to the smallest.
pub const MAX_RADIUS_RATIO: f64 = 10.0;

/// How to read a deposit file.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ReadOptions {
    /// Radius of every disc, um, when the file has none.
    pub radius_um: Option<f64>,
    /// Micrometres per pixel, for coordinates in pixels (trackpy's `x, y`).
    pub pixel_um: Option<f64>,
    /// The frame to take (trackpy's `frame` column; a trajectory's frame,
    /// default the last).
    pub frame: Option<u64>,
}

/// A deposit read from a file.
#[derive(Debug, Clone)]
pub struct DepositFile {
    /// Where it came from.
    pub path: PathBuf,
    /// How it was read, for the report ("trackpy CSV, x, y in pixels of 0.1 um").
    pub read_as: String,
    /// Centres, um.
    pub positions: Vec<DVec2>,
    /// Radii, um.
    pub radii: Vec<f64>,
    /// Each disc's species name, when the file has them.
    pub species: Option<Vec<String>>,
    /// Each disc's line in a text file, from 1 (empty for a trajectory's frame).
    pub lines: Vec<usize>,
}

impl DepositFile {
    /// Where disc `k` is in the file, for a message: "line 12", or "particle
    /// 7 of the frame".
    pub fn locate(&self, k: usize) -> String {
        match self.lines.get(k) {
            Some(line) => format!("line {line}"),
            None => format!("particle {} of the frame", k + 1),
        }
    }
}

/// Reads the deposit in `path` (see the module docs).
pub fn read_deposit(path: &Path, options: &ReadOptions) -> Result<DepositFile> {
    let meta =
        std::fs::metadata(path).with_context(|| format!("cannot read {}", path.display()))?;
    if !meta.is_file() {
        bail!(
            "{}: it is a folder, device or pipe, not a regular file: give a CSV, TSV, .xyz or .gsd file",
            path.display()
        );
    }
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let deposit = match extension.to_ascii_lowercase().as_str() {
        "gsd" => read_gsd(path, options)?,
        "xyz" | "extxyz" => read_xyz(path, options)?,
        _ => read_table(path, options, meta.len())?,
    };
    check_values(&deposit)?;
    Ok(deposit)
}

/// Refuses what no deposit holds: no particles, non-finite or huge
/// coordinates, radii out of range or too unequal.
pub fn check_values(deposit: &DepositFile) -> Result<()> {
    let path = deposit.path.display();
    if deposit.positions.is_empty() {
        bail!("{path}: no particles in it");
    }
    if let Some(k) = deposit
        .positions
        .iter()
        .position(|p| !(p.is_finite() && p.abs().max_element() <= MAX_COORDINATE_UM))
    {
        bail!(
            "{path}: {} at ({}, {}) um: coordinates must be finite and within {MAX_COORDINATE_UM:e} um",
            deposit.locate(k),
            deposit.positions[k].x,
            deposit.positions[k].y
        );
    }
    if let Some(k) = deposit
        .radii
        .iter()
        .position(|r| !(*r >= MIN_RADIUS_UM && *r <= MAX_RADIUS_UM))
    {
        bail!(
            "{path}: {}: radius {} um must lie between {MIN_RADIUS_UM:e} and {MAX_RADIUS_UM:e} um",
            deposit.locate(k),
            deposit.radii[k]
        );
    }
    let (lo, hi) = deposit
        .radii
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    if hi > MAX_RADIUS_RATIO * lo {
        bail!(
            "{path}: radii from {lo} to {hi} um differ by more than a factor {MAX_RADIUS_RATIO} (the bound of a scene's species)"
        );
    }
    Ok(())
}

/// The fields of one delimited line, RFC 4180 quotes honoured.
fn split_fields(line: &str, delimiter: char) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if field.trim().is_empty() => {
                field.clear();
                quoted = true;
            }
            (false, c) if c == delimiter => fields.push(std::mem::take(&mut field)),
            (_, c) => field.push(c),
        }
    }
    fields.push(field);
    fields.into_iter().map(|f| f.trim().to_string()).collect()
}

/// Where the columns are, and the unit of the coordinates.
struct Columns {
    x: usize,
    y: usize,
    /// Micrometres per coordinate unit (1 for `x_um`, the pixel size for `x`).
    scale: f64,
    radius: Option<usize>,
    frame: Option<usize>,
    species: Option<usize>,
    read_as: String,
}

fn find_columns(path: &Path, names: &[String], options: &ReadOptions) -> Result<Columns> {
    let column = |name: &str| names.iter().position(|n| n == name);
    let shown = || sanitize(&names.join(","), 120);
    let (x, y, scale, read_as) = match (column("x_um"), column("y_um"), column("x"), column("y")) {
        (Some(x), Some(y), _, _) => (x, y, 1.0, "centres x_um, y_um in um".to_string()),
        (_, _, Some(x), Some(y)) => match options.pixel_um {
            Some(s) => (x, y, s, format!("trackpy's x, y in pixels of {s} um")),
            None => bail!(
                "{}:1: the columns x and y are in pixels (trackpy's); give the pixel size with --pixel-um (header: {})",
                path.display(),
                shown()
            ),
        },
        _ => bail!(
            "{}:1: the header lacks the columns x_um and y_um (centres in um) or x and y (pixels, with --pixel-um); it reads: {}",
            path.display(),
            shown()
        ),
    };
    let radius = column("radius_um");
    if radius.is_none() && options.radius_um.is_none() {
        bail!(
            "{}:1: no radius_um column; give the particles' radius with --radius-um",
            path.display()
        );
    }
    Ok(Columns {
        x,
        y,
        scale,
        radius,
        frame: column("frame"),
        species: column("species"),
        read_as,
    })
}

/// The lines of a text file, read with bounded memory: a regular file of at
/// most [`MAX_TEXT_BYTES`], UTF-8, a byte-order mark dropped.
fn read_text(path: &Path, size: u64) -> Result<String> {
    if size > MAX_TEXT_BYTES {
        bail!(
            "{}: {size} bytes is more than the {MAX_TEXT_BYTES} this reads",
            path.display()
        );
    }
    let mut bytes = Vec::new();
    File::open(path)
        .and_then(|f| f.take(MAX_TEXT_BYTES + 1).read_to_end(&mut bytes))
        .with_context(|| format!("cannot read {}", path.display()))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: not UTF-8 text (byte {} is invalid): give a CSV, TSV, .xyz or .gsd file",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })?;
    Ok(text
        .strip_prefix('\u{feff}')
        .map(str::to_string)
        .unwrap_or(text))
}

/// Reads a delimited table (see the module docs).
fn read_table(path: &Path, options: &ReadOptions, size: u64) -> Result<DepositFile> {
    let text = read_text(path, size)?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        bail!(
            "{}: the file has no header; expected one naming x_um and y_um",
            path.display()
        );
    };
    let delimiter = if header.contains('\t') { '\t' } else { ',' };
    let names = split_fields(header, delimiter);
    let columns = find_columns(path, &names, options)?;
    let frames = frame_choice(path, &text, header_line, delimiter, &columns, options)?;
    let mut deposit = DepositFile {
        path: path.to_path_buf(),
        read_as: match frames {
            Some(f) => format!("{}, frame {f}", columns.read_as),
            None => columns.read_as.clone(),
        },
        positions: Vec::new(),
        radii: Vec::new(),
        species: columns.species.map(|_| Vec::new()),
        lines: Vec::new(),
    };
    for (k, line) in lines {
        let row = TableRow {
            path,
            line: k + 1,
            fields: split_fields(line, delimiter),
        };
        if let (Some(c), Some(want)) = (columns.frame, frames)
            && row.number(c, "frame")? != want as f64
        {
            continue;
        }
        let radius = match columns.radius {
            Some(c) => row.number(c, "radius_um")?,
            None => options.radius_um.expect("checked with the header"),
        };
        let (x, y) = (
            row.number(columns.x, &names[columns.x])?,
            row.number(columns.y, &names[columns.y])?,
        );
        deposit.positions.push(DVec2::new(x, y) * columns.scale);
        deposit.radii.push(radius);
        deposit.lines.push(row.line);
        if let (Some(list), Some(c)) = (deposit.species.as_mut(), columns.species) {
            list.push(sanitize(
                row.fields.get(c).map(String::as_str).unwrap_or(""),
                40,
            ));
        }
    }
    Ok(deposit)
}

/// One data line of a table, for located errors.
struct TableRow<'a> {
    path: &'a Path,
    /// Line number, from 1.
    line: usize,
    fields: Vec<String>,
}

impl TableRow<'_> {
    /// Column `c` (named `name`) as a finite number, or an error naming the
    /// file, the line and the column.
    fn number(&self, c: usize, name: &str) -> Result<f64> {
        let text = self.fields.get(c).map(String::as_str).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => bail!(
                "{}:{}: column {name}: `{}` is not a finite number",
                self.path.display(),
                self.line,
                sanitize(text, 40)
            ),
        }
    }
}

/// The frame of a table with a `frame` column: `--frame`, or the one frame
/// it holds; several frames without `--frame` are refused.
fn frame_choice(
    path: &Path,
    text: &str,
    header_line: usize,
    delimiter: char,
    columns: &Columns,
    options: &ReadOptions,
) -> Result<Option<u64>> {
    let Some(c) = columns.frame else {
        return match options.frame {
            Some(_) => bail!(
                "{}: --frame given, but the file has no frame column",
                path.display()
            ),
            None => Ok(None),
        };
    };
    if let Some(f) = options.frame {
        return Ok(Some(f));
    }
    let mut seen: Option<String> = None;
    for line in text.lines().skip(header_line + 1) {
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let field = split_fields(line, delimiter)
            .get(c)
            .cloned()
            .unwrap_or_default();
        match &seen {
            None => seen = Some(field),
            Some(first) if *first != field => bail!(
                "{}: the frame column holds several frames ({} and {}, at least); choose one with --frame",
                path.display(),
                sanitize(first, 20),
                sanitize(&field, 20)
            ),
            Some(_) => {}
        }
    }
    Ok(seen.and_then(|f| f.parse::<f64>().ok()).map(|f| f as u64))
}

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
fn read_xyz(path: &Path, options: &ReadOptions) -> Result<DepositFile> {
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
fn read_gsd(path: &Path, options: &ReadOptions) -> Result<DepositFile> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("deposit-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn trackpys_csv_is_read_in_pixels_with_its_frame() {
        // As pandas writes it: an unnamed index, y before x.
        let text = ",y,x,mass,size,ecc,signal,raw_mass,ep,frame\n\
                    0,10.0,20.0,5.1,1.2,0.1,3.0,9.0,0.01,0\n\
                    1,30.0,40.0,5.1,1.2,0.1,3.0,9.0,0.01,0\n";
        let path = scratch("trackpy.csv", text);
        let options = ReadOptions {
            radius_um: Some(0.35),
            pixel_um: Some(0.1),
            frame: None,
        };
        let deposit = read_deposit(&path, &options).unwrap();
        assert_eq!(
            deposit.positions,
            [DVec2::new(2.0, 1.0), DVec2::new(4.0, 3.0)]
        );
        assert!(
            deposit.read_as.contains("pixels of 0.1"),
            "{}",
            deposit.read_as
        );
        let e = read_deposit(
            &path,
            &ReadOptions {
                pixel_um: None,
                ..options
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("--pixel-um"), "{e}");
        // Two frames: one must be chosen.
        let two = format!("{text}2,50.0,60.0,5.1,1.2,0.1,3.0,9.0,0.01,1\n");
        let path = scratch("frames.csv", &two);
        let e = read_deposit(&path, &options).unwrap_err();
        assert!(e.to_string().contains("--frame"), "{e}");
        let one = read_deposit(
            &path,
            &ReadOptions {
                frame: Some(1),
                ..options
            },
        )
        .unwrap();
        assert_eq!(one.positions, [DVec2::new(6.0, 5.0)]);
    }

    #[test]
    fn tsv_comments_a_bom_and_quoted_headers_are_taken() {
        let text = "\u{feff}# located by hand\n\"x_um\"\t\"y_um\"\t\"radius_um\"\n1\t2\t0.5\n\n3\t4\t0.5\n";
        let deposit = read_deposit(&scratch("quoted.tsv", text), &ReadOptions::default()).unwrap();
        assert_eq!(
            deposit.positions,
            [DVec2::new(1.0, 2.0), DVec2::new(3.0, 4.0)]
        );
        assert_eq!(
            split_fields("\"a,b\",\"say \"\"hi\"\"\",c", ','),
            ["a,b", "say \"hi\"", "c"]
        );
    }

    #[test]
    fn hostile_values_and_files_are_refused_by_name() {
        let options = ReadOptions::default();
        for (name, text, expect) in [
            (
                "far.csv",
                "x_um,y_um,radius_um\n0,0,0.5\n1e300,0,0.5\n",
                "within 1e9",
            ),
            (
                "tiny.csv",
                "x_um,y_um,radius_um\n0,0,1e-9\n",
                "between 1e-6",
            ),
            (
                "huge.csv",
                "x_um,y_um,radius_um\n0,0,1e300\n",
                "between 1e-6",
            ),
            (
                "ratio.csv",
                "x_um,y_um,radius_um\n0,0,0.1\n5,0,2\n",
                "factor 10",
            ),
            (
                "nan.csv",
                "x_um,y_um,radius_um\n0,NaN,0.5\n",
                "not a finite number",
            ),
            ("none.csv", "x_um,y_um,radius_um\n", "no particles"),
            ("escape.csv", "\u{1b}[31mx,y\n1,2\n", "\\u{1b}"),
        ] {
            let e = read_deposit(&scratch(name, text), &options)
                .unwrap_err()
                .to_string();
            assert!(e.contains(expect), "{name}: {e}");
            assert!(
                !e.contains('\u{1b}'),
                "{name}: a raw escape reached the message"
            );
        }
        for special in ["/dev/zero", "/tmp"] {
            let e = read_deposit(Path::new(special), &options)
                .unwrap_err()
                .to_string();
            assert!(e.contains("not a regular file"), "{special}: {e}");
        }
    }
}
