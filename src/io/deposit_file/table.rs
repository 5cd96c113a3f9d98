//! The delimited-text reader of `deposit analyse` (CSV, TSV): the header's
//! columns (ours, in um, or trackpy's, in pixels), the frame chosen, and one
//! disc a row.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::DVec2;

use super::{DepositFile, MAX_TEXT_BYTES, ReadOptions};
use crate::scene::text::sanitize;

/// The fields of one delimited line, RFC 4180 quotes honoured.
pub(super) fn split_fields(line: &str, delimiter: char) -> Vec<String> {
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
pub(super) fn read_table(path: &Path, options: &ReadOptions, size: u64) -> Result<DepositFile> {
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
        row.add_disc(&columns, &names, options, &mut deposit)?;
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
    /// Adds this row's disc to `deposit`: its centre (in um, scaled from
    /// pixels where the columns are trackpy's), its radius (its column's, or
    /// `--radius-um`), its line and its species.
    fn add_disc(
        &self,
        columns: &Columns,
        names: &[String],
        options: &ReadOptions,
        deposit: &mut DepositFile,
    ) -> Result<()> {
        let radius = match columns.radius {
            Some(c) => self.number(c, "radius_um")?,
            None => options.radius_um.expect("checked with the header"),
        };
        let (x, y) = (
            self.number(columns.x, &names[columns.x])?,
            self.number(columns.y, &names[columns.y])?,
        );
        deposit.positions.push(DVec2::new(x, y) * columns.scale);
        deposit.radii.push(radius);
        deposit.lines.push(self.line);
        if let (Some(list), Some(c)) = (deposit.species.as_mut(), columns.species) {
            list.push(sanitize(
                self.fields.get(c).map(String::as_str).unwrap_or(""),
                40,
            ));
        }
        Ok(())
    }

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
