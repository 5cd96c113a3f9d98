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

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec2;

mod table;
mod trajectory_frame;

use table::read_table;
use trajectory_frame::{read_gsd, read_xyz};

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

#[cfg(test)]
mod tests {
    use super::table::split_fields;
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
